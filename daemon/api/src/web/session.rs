//! Dashboard sessions: an API key is exchanged once, at sign-in, for a
//! random session id kept in an HttpOnly, SameSite=Strict cookie; the store
//! keeps its hash, the user and a CSRF token (see `dualtile_queue::sessions`).
//! The key itself is never put in a page, a URL or a cookie.
//!
//! Every state-changing form carries the session's token (a synchronizer
//! token); a request without it, or with another session's, gets 403.
use std::sync::Arc;

use axum::extract::FromRequestParts;
use axum::http::request::Parts;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Redirect, Response};
use cookie::{Cookie, SameSite};
use dualtile_queue::User;
use sha2::{Digest as _, Sha256};

use crate::server::App;

/// The session cookie's name.
pub const COOKIE: &str = "dualtile_session";
/// The CSRF token's form field.
pub const CSRF_FIELD: &str = "csrf";

/// Session cookie settings.
#[derive(Debug, Clone)]
pub struct WebOptions {
    /// How long a session lasts from sign-in.
    pub session_ttl: std::time::Duration,
    /// Mark the cookie `Secure` (only sent over HTTPS): set this when the
    /// dashboard is reached through a TLS proxy.
    pub secure_cookie: bool,
}

impl Default for WebOptions {
    fn default() -> Self {
        Self { session_ttl: std::time::Duration::from_secs(12 * 3600), secure_cookie: false }
    }
}

/// The session id from the request's `Cookie` headers, if any.
pub fn cookie_secret(headers: &HeaderMap) -> Option<String> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(Cookie::split_parse)
        .filter_map(Result::ok)
        .find(|c| c.name() == COOKIE)
        .map(|c| c.value().to_owned())
        .filter(|v| !v.is_empty())
}

/// Whether `given` is the session's token. Hashes are compared, so the
/// time taken says nothing about how much of the token was right.
pub fn same_token(given: Option<&str>, expected: &str) -> bool {
    given.is_some_and(|g| Sha256::digest(g.as_bytes()) == Sha256::digest(expected.as_bytes()))
}

/// `Set-Cookie` for a new session.
pub fn set_cookie(secret: &str, options: &WebOptions) -> HeaderValue {
    let max_age = cookie::time::Duration::seconds(i64::try_from(options.session_ttl.as_secs()).unwrap_or(i64::MAX));
    let cookie = Cookie::build((COOKIE, secret.to_owned()))
        .http_only(true)
        .same_site(SameSite::Strict)
        .path("/")
        .max_age(max_age)
        .secure(options.secure_cookie)
        .build();
    HeaderValue::from_str(&cookie.to_string()).unwrap_or_else(|_| HeaderValue::from_static(""))
}

/// `Set-Cookie` that removes the session cookie.
pub fn clear_cookie(options: &WebOptions) -> HeaderValue {
    let cookie = Cookie::build((COOKIE, ""))
        .http_only(true)
        .same_site(SameSite::Strict)
        .path("/")
        .max_age(cookie::time::Duration::ZERO)
        .secure(options.secure_cookie)
        .build();
    HeaderValue::from_str(&cookie.to_string()).unwrap_or_else(|_| HeaderValue::from_static(""))
}

/// Who is looking at a page: a signed-in user and their session's token.
#[derive(Debug, Clone)]
pub struct Viewer {
    pub user: User,
    pub csrf: String,
    /// The cookie's value, to end the session at sign-out.
    pub secret: String,
}

impl Viewer {
    pub fn may_manage(&self, job: &dualtile_queue::Job) -> bool {
        self.user.admin || self.user.name == job.owner
    }

    /// 403 unless `token` is this session's CSRF token.
    pub fn check_csrf(&self, token: Option<&str>) -> Result<(), Response> {
        if same_token(token, &self.csrf) {
            Ok(())
        } else {
            Err(super::pages::message_page(
                Some(self),
                StatusCode::FORBIDDEN,
                "Refused",
                "This form was not sent from a page of this session (its CSRF token is missing or wrong). \
                 Reload the page and try again.",
            ))
        }
    }
}

impl FromRequestParts<Arc<App>> for Viewer {
    type Rejection = Response;

    async fn from_request_parts(parts: &mut Parts, app: &Arc<App>) -> Result<Self, Self::Rejection> {
        let Some(secret) = cookie_secret(&parts.headers) else {
            return Err(Redirect::to("/signin").into_response());
        };
        let lookup = secret.clone();
        let session = app.shared.db(move |s| s.session(&lookup)).await.map_err(|e| {
            super::pages::message_page(None, StatusCode::INTERNAL_SERVER_ERROR, "Error", &e.to_string())
        })?;
        if let Some(session) = session {
            Ok(Self { user: session.user, csrf: session.csrf, secret })
        } else {
            {
                let mut page = super::pages::signin_page(
                    StatusCode::UNAUTHORIZED,
                    Some("Your session has ended (signed out, expired or revoked). Sign in again."),
                    super::open_daemon(app).await,
                );
                page.headers_mut().append(header::SET_COOKIE, clear_cookie(&app.web.options));
                Err(page)
            }
        }
    }
}
