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

pub use dualtile_queue::users::LOCAL_USER;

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

/// How a caller proved who they are.
enum Credential {
    Key(String),
    /// The dashboard's session cookie, and the CSRF token sent beside it
    /// (header `X-CSRF-Token`), which a state-changing request must carry.
    Session {
        secret: String,
        csrf: Option<String>,
    },
    None,
}

fn credential(parts: &Parts) -> Credential {
    if let Some(key) = key_from(parts) {
        return Credential::Key(key);
    }
    match crate::web::session::cookie_secret(&parts.headers) {
        Some(secret) => {
            let csrf = parts.headers.get("x-csrf-token").and_then(|v| v.to_str().ok()).map(str::to_owned);
            Credential::Session { secret, csrf }
        }
        None => Credential::None,
    }
}

impl FromRequestParts<Arc<App>> for Caller {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, app: &Arc<App>) -> Result<Self, Self::Rejection> {
        let credential = credential(parts);
        let safe = parts.method == axum::http::Method::GET || parts.method == axum::http::Method::HEAD;
        let found = app
            .shared
            .db(move |store| {
                if !store.has_users()? {
                    return Ok(Ok(User { name: LOCAL_USER.into(), admin: true }));
                }
                Ok(match credential {
                    Credential::Key(key) => store.user_by_key(&key)?.ok_or(StatusCode::UNAUTHORIZED),
                    Credential::Session { secret, csrf } => match store.session(&secret)? {
                        None => Err(StatusCode::UNAUTHORIZED),
                        // A browser sends the cookie with any request; only
                        // one that also carries the session's token was made
                        // by the dashboard's own page.
                        Some(session) if safe || crate::web::session::same_token(csrf.as_deref(), &session.csrf) => {
                            Ok(session.user)
                        }
                        Some(_) => Err(StatusCode::FORBIDDEN),
                    },
                    Credential::None => Err(StatusCode::UNAUTHORIZED),
                })
            })
            .await?;
        match found {
            Ok(user) => Ok(Self(user)),
            Err(StatusCode::FORBIDDEN) => {
                Err(ApiError::forbidden("a request with the session cookie must carry its CSRF token (X-CSRF-Token)"))
            }
            Err(status) => Err(ApiError::new(status, "a valid API key is required (header X-Api-Key)")),
        }
    }
}
