//! The dashboard: HTML pages served at `/` beside the JSON API.
//!
//! Pages are rendered on the server ([`pages`], maud templates compiled into
//! the binary) and work as plain forms; a small script (`assets/app.js`,
//! embedded like the style sheet) adds live updates from `/api/events` and
//! fetches the preview without leaving the form. Nothing is loaded from
//! elsewhere: the daemon works on a LAN with no internet.
//!
//! Signing in exchanges an API key for a session ([`session`]); every form
//! that changes something carries the session's CSRF token. A member sees
//! the whole queue but the details (name, pictures, files, actions) of
//! their own jobs only, as the JSON API does.
pub mod design;
pub mod files;
pub mod pages;
pub mod session;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use axum::Router;
use axum::extract::{Form, Path, Query, Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Redirect, Response};
use axum::routing::{get, post};
use dualtile_pipeline::preview::Outline;
use dualtile_queue::{Job, JobFilter, JobState, Store};
use serde::Deserialize;

use crate::auth::Caller;
use crate::server::App;
use session::{Viewer, WebOptions};

/// Every page's Content-Security-Policy: this origin only, no inline
/// script, no plugins, no framing.
pub const PAGE_CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; \
     connect-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'";

/// How long a preview's pictures are kept.
const PREVIEW_TTL: Duration = Duration::from_secs(3600);

/// The dashboard's own state inside [`App`].
#[derive(Debug)]
pub struct WebState {
    pub options: WebOptions,
    previews: Mutex<HashMap<String, PreviewDir>>,
    /// One preview or suggestion computes at a time: they use every core.
    pub(crate) compute: tokio::sync::Semaphore,
    library: OnceLock<Vec<Outline>>,
}

#[derive(Debug)]
struct PreviewDir {
    owner: String,
    dir: tempfile::TempDir,
    made: Instant,
}

impl WebState {
    pub fn new(options: WebOptions) -> Self {
        Self {
            options,
            previews: Mutex::new(HashMap::new()),
            compute: tokio::sync::Semaphore::new(1),
            library: OnceLock::new(),
        }
    }

    /// The shipped shapes' outlines, read once.
    pub fn library(&self) -> &[Outline] {
        self.library.get_or_init(dualtile_pipeline::preview::library_outlines)
    }

    /// Keep `dir` as preview `token` of `owner`; old previews are dropped.
    pub(crate) fn keep_preview(&self, token: &str, owner: &str, dir: tempfile::TempDir) {
        let mut previews = self.previews.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        previews.retain(|_, p| p.made.elapsed() < PREVIEW_TTL);
        previews.insert(token.to_owned(), PreviewDir { owner: owner.to_owned(), dir, made: Instant::now() });
    }

    /// The file `name` of preview `token`, if `user` made it.
    fn preview_file(&self, token: &str, user: &str, name: &str) -> Option<PathBuf> {
        dualtile_queue::check_file_name(name).ok()?;
        let previews = self.previews.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let p = previews.get(token).filter(|p| p.owner == user)?;
        Some(p.dir.path().join(name)).filter(|p| p.is_file())
    }
}

/// The dashboard's routes, to be merged into the API router.
pub fn routes() -> Router<Arc<App>> {
    Router::new()
        .route("/", get(queue_page))
        .route("/signin", get(signin_form).post(signin))
        .route("/signout", post(signout))
        .route("/queue/rows/{id}", get(queue_row))
        .route("/queue/{action}", post(queue_action))
        .route("/jobs/{id}", get(job_page))
        .route("/jobs/{id}/{action}", post(job_action))
        .route("/jobs/{id}/files/{name}", get(files::job_file))
        .route("/jobs/{id}/gcode-thumbnail.png", get(files::gcode_thumbnail))
        .route("/new", get(design::new_page).post(design::submit))
        .route("/new/preview", post(design::preview))
        .route("/new/suggest", post(design::suggest))
        .route("/previews/{token}/{name}", get(preview_file))
        .route("/printers", get(printers_page))
        .route("/printers/{name}/{action}", post(printer_action))
        .route("/admin", get(admin_page))
        .route("/admin/users", post(add_user))
        .route("/admin/users/{name}/revoke", post(revoke_user))
        .route("/assets/app.js", get(|| async { asset("text/javascript; charset=utf-8", APP_JS) }))
        .route("/assets/style.css", get(|| async { asset("text/css; charset=utf-8", STYLE_CSS) }))
}

const APP_JS: &str = include_str!("../../assets/app.js");
const STYLE_CSS: &str = include_str!("../../assets/style.css");

fn asset(content_type: &'static str, body: &'static str) -> Response {
    ([(header::CONTENT_TYPE, content_type), (header::CACHE_CONTROL, "no-cache")], body).into_response()
}

/// Security headers on every response that is not an API JSON body: the
/// page CSP unless the handler set its own (artifacts get `sandbox`), no
/// MIME sniffing, no framing, no referrer.
pub async fn security_headers(request: Request, next: Next) -> Response {
    let mut response = next.run(request).await;
    let headers = response.headers_mut();
    if !headers.contains_key(header::CONTENT_SECURITY_POLICY) {
        headers.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(PAGE_CSP));
    }
    headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    headers.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    headers.insert(header::REFERRER_POLICY, HeaderValue::from_static("no-referrer"));
    response
}

/// A store error as a page.
fn failed(viewer: Option<&Viewer>, e: impl std::fmt::Display) -> Response {
    pages::message_page(viewer, StatusCode::INTERNAL_SERVER_ERROR, "Error", &e.to_string())
}

/// An API-style error (status and message) as a page.
fn refused(viewer: &Viewer, e: &crate::error::ApiError) -> Response {
    let title = match e.status {
        StatusCode::FORBIDDEN => "Not allowed",
        StatusCode::NOT_FOUND => "Not found",
        StatusCode::CONFLICT => "Not now",
        _ => "Refused",
    };
    pages::message_page(Some(viewer), e.status, title, &e.message)
}

async fn open_daemon(app: &App) -> bool {
    app.shared.db(Store::has_users).await.is_ok_and(|has| !has)
}

async fn signin_form(State(app): State<Arc<App>>) -> Response {
    pages::signin_page(StatusCode::OK, None, open_daemon(&app).await)
}

#[derive(Debug, Deserialize)]
pub struct SigninForm {
    #[serde(default)]
    key: String,
}

async fn signin(State(app): State<Arc<App>>, Form(form): Form<SigninForm>) -> Response {
    let key = form.key.trim().to_owned();
    let ttl = i64::try_from(app.web.options.session_ttl.as_millis()).unwrap_or(i64::MAX);
    let made = app
        .shared
        .db(move |s| {
            let user = if s.has_users()? {
                s.user_by_key(&key)?
            } else {
                Some(dualtile_queue::User { name: crate::auth::LOCAL_USER.into(), admin: true })
            };
            user.map(|u| s.create_session(&u.name, ttl).map(|session| (u, session))).transpose()
        })
        .await;
    match made {
        Ok(Some((user, session))) => {
            tracing::info!(user = %user.name, "signed in to the dashboard");
            let mut response = Redirect::to("/").into_response();
            response.headers_mut().append(header::SET_COOKIE, session::set_cookie(&session.secret, &app.web.options));
            response
        }
        Ok(None) => pages::signin_page(
            StatusCode::UNAUTHORIZED,
            Some("That key is not valid. Check it and try again (keys start with dtk_)."),
            false,
        ),
        Err(e) => failed(None, e),
    }
}

#[derive(Debug, Deserialize)]
pub struct CsrfForm {
    csrf: Option<String>,
}

async fn signout(State(app): State<Arc<App>>, viewer: Viewer, Form(form): Form<CsrfForm>) -> Response {
    if let Err(page) = viewer.check_csrf(form.csrf.as_deref()) {
        return page;
    }
    let secret = viewer.secret.clone();
    if let Err(e) = app.shared.db(move |s| s.end_session(&secret)).await {
        return failed(Some(&viewer), e);
    }
    let mut response = Redirect::to("/signin").into_response();
    response.headers_mut().append(header::SET_COOKIE, session::clear_cookie(&app.web.options));
    response
}

/// Which jobs have a tiling picture to show as a thumbnail.
fn thumbnails(app: &App, jobs: &[Job]) -> std::collections::HashSet<i64> {
    let artifacts = app.shared.store.artifacts();
    jobs.iter().filter(|j| j.kind == "design" && artifacts.path(j.id, "tiling.png").is_ok()).map(|j| j.id).collect()
}

/// The queue page's data, loaded off the runtime.
#[derive(Debug)]
pub struct QueueData {
    pub jobs: Vec<Job>,
    pub thumbs: std::collections::HashSet<i64>,
    pub paused: bool,
}

pub async fn load_queue(app: &Arc<App>) -> Result<QueueData, dualtile_queue::StoreError> {
    let a = app.clone();
    app.shared
        .db(move |s| {
            let jobs = s.list(&JobFilter::default())?;
            let thumbs = thumbnails(&a, &jobs);
            Ok(QueueData { jobs, thumbs, paused: s.queue_paused()? })
        })
        .await
}

async fn queue_page(State(app): State<Arc<App>>, viewer: Viewer) -> Response {
    let started = Instant::now();
    match load_queue(&app).await {
        Ok(data) => {
            let mut response = pages::queue_page(&viewer, &data);
            // What the server spent on the page (store read and render), for
            // the browser's network panel and the queue-page benchmark.
            let timing = format!("queue;dur={:.2}", started.elapsed().as_secs_f64() * 1000.0);
            if let Ok(v) = HeaderValue::from_str(&timing) {
                response.headers_mut().insert("server-timing", v);
            }
            response
        }
        Err(e) => failed(Some(&viewer), e),
    }
}

async fn queue_row(State(app): State<Arc<App>>, viewer: Viewer, Path(id): Path<i64>) -> Response {
    let a = app.clone();
    match app.shared.db(move |s| s.get(id).map(|j| (thumbnails(&a, std::slice::from_ref(&j)), j))).await {
        Ok((thumbs, job)) => pages::queue_row(&viewer, &job, thumbs.contains(&id)).into_response(),
        Err(e) => refused(&viewer, &e.into()),
    }
}

async fn queue_action(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Path(action): Path<String>,
    Form(form): Form<CsrfForm>,
) -> Response {
    if let Err(page) = viewer.check_csrf(form.csrf.as_deref()) {
        return page;
    }
    let result = crate::routes::queue_action(State(app), Caller(viewer.user.clone()), Path(action)).await;
    match result {
        Ok(_) => Redirect::to("/").into_response(),
        Err(e) => refused(&viewer, &e),
    }
}

#[derive(Debug, Deserialize)]
pub struct FragmentQuery {
    #[serde(default)]
    fragment: Option<u8>,
}

async fn job_page(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Path(id): Path<i64>,
    Query(q): Query<FragmentQuery>,
) -> Response {
    let job = match app.shared.db(move |s| s.get(id)).await {
        Ok(job) => job,
        Err(e) => return refused(&viewer, &e.into()),
    };
    if !viewer.may_manage(&job) {
        return refused(
            &viewer,
            &crate::error::ApiError::forbidden(format!(
                "job {id} belongs to `{}`; only they and admins see it",
                job.owner
            )),
        );
    }
    let detail = match app.shared.db(move |s| files::JobFiles::load(s, &job)).await {
        Ok(d) => d,
        Err(e) => return failed(Some(&viewer), e),
    };
    if q.fragment.is_some() {
        pages::job_body(&viewer, &detail).into_response()
    } else {
        pages::job_page(&viewer, &detail).into_response()
    }
}

#[derive(Debug, Deserialize)]
pub struct ActionForm {
    csrf: Option<String>,
    /// Where to go afterwards (`queue` or `job`).
    #[serde(default)]
    back: Option<String>,
}

async fn job_action(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Path((id, action)): Path<(i64, String)>,
    Form(form): Form<ActionForm>,
) -> Response {
    if let Err(page) = viewer.check_csrf(form.csrf.as_deref()) {
        return page;
    }
    let caller = Caller(viewer.user.clone());
    let result = match action.as_str() {
        "cancel" => crate::routes::cancel(State(app.clone()), caller, Path(id)).await.map(|_| ()),
        "retry" => crate::routes::retry(State(app.clone()), caller, Path(id)).await.map(|_| ()),
        "start" => crate::routes::start(State(app.clone()), caller, Path(id)).await.map(|_| ()),
        "up" | "down" | "front" => move_job(&app, &caller, id, &action).await,
        other => Err(crate::error::ApiError::not_found(format!("unknown job action `{other}`"))),
    };
    match result {
        Ok(()) if form.back.as_deref() == Some("job") => Redirect::to(&format!("/jobs/{id}")).into_response(),
        Ok(()) => Redirect::to("/").into_response(),
        Err(e) => refused(&viewer, &e),
    }
}

/// Up/down change the priority by one; `front` (admins) puts the job before
/// every other waiting job.
async fn move_job(app: &Arc<App>, caller: &Caller, id: i64, action: &str) -> Result<(), crate::error::ApiError> {
    let job = app.shared.db(move |s| s.get(id)).await?;
    caller.check_manage(&job)?;
    let (priority, before) = match action {
        "up" => (Some(job.priority.saturating_add(1)), None),
        "down" => (Some(job.priority.saturating_sub(1)), None),
        _ => {
            if !caller.0.admin {
                return Err(crate::error::ApiError::forbidden("only an admin may move a job ahead of others"));
            }
            let filter = JobFilter { state: Some(JobState::Queued), ..JobFilter::default() };
            let first = app.shared.db(move |s| s.list(&filter)).await?.into_iter().find(|j| j.id != id);
            let top = first.as_ref().map_or(job.priority, |f| f.priority.max(job.priority));
            (Some(top), first.map(|f| f.id))
        }
    };
    let job = app.shared.db(move |s| s.reorder(id, priority, before)).await?;
    app.shared.job_event(&job);
    app.shared.wake.notify_one();
    Ok(())
}

async fn preview_file(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Path((token, name)): Path<(String, String)>,
    request: Request,
) -> Response {
    match app.web.preview_file(&token, &viewer.user.name, &name) {
        Some(path) => files::serve(&path, &name, false, request).await,
        None => pages::message_page(
            Some(&viewer),
            StatusCode::NOT_FOUND,
            "Not found",
            "no such preview (they are kept an hour)",
        ),
    }
}

async fn printers_page(State(app): State<Arc<App>>, viewer: Viewer, Query(q): Query<FragmentQuery>) -> Response {
    let data = match pages::PrintersData::load(&app).await {
        Ok(d) => d,
        Err(e) => return failed(Some(&viewer), e),
    };
    if q.fragment.is_some() {
        pages::printers_body(&viewer, &data).into_response()
    } else {
        pages::printers_page(&viewer, &data).into_response()
    }
}

async fn printer_action(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Path((name, action)): Path<(String, String)>,
    Form(form): Form<CsrfForm>,
) -> Response {
    if let Err(page) = viewer.check_csrf(form.csrf.as_deref()) {
        return page;
    }
    let caller = Caller(viewer.user.clone());
    match crate::routes::printer_action(State(app), caller, Path((name, action))).await {
        Ok(_) => Redirect::to("/printers").into_response(),
        Err(e) => refused(&viewer, &e),
    }
}

fn admin_only(viewer: &Viewer) -> Result<(), Response> {
    if viewer.user.admin {
        Ok(())
    } else {
        Err(refused(viewer, &crate::error::ApiError::forbidden("only admins manage users")))
    }
}

async fn admin_page(State(app): State<Arc<App>>, viewer: Viewer) -> Response {
    if let Err(page) = admin_only(&viewer) {
        return page;
    }
    match app.shared.db(Store::users).await {
        Ok(users) => pages::admin_page(&viewer, &app, &users, None, None).into_response(),
        Err(e) => failed(Some(&viewer), e),
    }
}

#[derive(Debug, Deserialize)]
pub struct AddUserForm {
    csrf: Option<String>,
    #[serde(default)]
    name: String,
    #[serde(default)]
    admin: Option<String>,
}

async fn add_user(State(app): State<Arc<App>>, viewer: Viewer, Form(form): Form<AddUserForm>) -> Response {
    if let Err(page) = viewer.check_csrf(form.csrf.as_deref()).and_then(|()| admin_only(&viewer)) {
        return page;
    }
    let name = form.name.trim().to_owned();
    let admin = form.admin.is_some();
    let added = {
        let name = name.clone();
        app.shared.db(move |s| s.add_user(&name, admin)).await
    };
    let users = app.shared.db(Store::users).await.unwrap_or_default();
    match added {
        Ok(key) => {
            tracing::info!(user = %name, admin, by = %viewer.user.name, "user added on the dashboard");
            let mut page = pages::admin_page(&viewer, &app, &users, Some((&name, &key.secret)), None).into_response();
            // The key is on this one response only: never cache it.
            page.headers_mut().insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
            page
        }
        Err(dualtile_queue::StoreError::User(message)) => {
            let mut page = pages::admin_page(&viewer, &app, &users, None, Some(&message)).into_response();
            *page.status_mut() = StatusCode::UNPROCESSABLE_ENTITY;
            page
        }
        Err(e) => failed(Some(&viewer), e),
    }
}

async fn revoke_user(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Path(name): Path<String>,
    Form(form): Form<CsrfForm>,
) -> Response {
    if let Err(page) = viewer.check_csrf(form.csrf.as_deref()).and_then(|()| admin_only(&viewer)) {
        return page;
    }
    if name == viewer.user.name {
        return refused(&viewer, &crate::error::ApiError::conflict("you cannot revoke yourself while signed in"));
    }
    let target = name.clone();
    match app.shared.db(move |s| s.remove_user(&target)).await {
        Ok(true) => {
            tracing::info!(user = %name, by = %viewer.user.name, "user revoked on the dashboard");
            Redirect::to("/admin").into_response()
        }
        Ok(false) => refused(&viewer, &crate::error::ApiError::not_found(format!("no user `{name}`"))),
        Err(e) => failed(Some(&viewer), e),
    }
}
