//! Who is calling. Keys come in `X-Api-Key` (what slicers send) or
//! `Authorization: Bearer`. With no users in the store the daemon is open,
//! which [`crate::server`] allows only on a loopback address.
use std::sync::Arc;

use axum::extract::FromRequestParts;
use axum::http::StatusCode;
use axum::http::request::Parts;
use dualtile_queue::{Job, User};

use crate::error::ApiError;
use crate::server::App;

/// The name jobs get when nobody has to log in (a loopback daemon with no users).
pub const LOCAL_USER: &str = "local";

#[derive(Debug, Clone)]
pub struct Caller(pub User);

impl Caller {
    pub fn may_manage(&self, job: &Job) -> bool {
        self.0.admin || self.0.name == job.owner
    }

    pub fn check_manage(&self, job: &Job) -> Result<(), ApiError> {
        if self.may_manage(job) {
            Ok(())
        } else {
            Err(ApiError::forbidden(format!(
                "job {} belongs to `{}`; only its owner or an admin may do that",
                job.id, job.owner
            )))
        }
    }
}

fn key_from(parts: &Parts) -> Option<String> {
    if let Some(key) = parts.headers.get("x-api-key").and_then(|v| v.to_str().ok()) {
        return Some(key.trim().to_owned());
    }
    let auth = parts.headers.get(axum::http::header::AUTHORIZATION)?.to_str().ok()?;
    auth.strip_prefix("Bearer ").map(|k| k.trim().to_owned())
}

impl FromRequestParts<Arc<App>> for Caller {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, app: &Arc<App>) -> Result<Self, Self::Rejection> {
        let key = key_from(parts);
        let found = app
            .shared
            .db(move |store| {
                if !store.has_users()? {
                    return Ok(Some(User { name: LOCAL_USER.into(), admin: true }));
                }
                match key {
                    Some(key) => store.user_by_key(&key),
                    None => Ok(None),
                }
            })
            .await?;
        match found {
            Some(user) => Ok(Self(user)),
            None => Err(ApiError::new(StatusCode::UNAUTHORIZED, "a valid API key is required (header X-Api-Key)")),
        }
    }
}
