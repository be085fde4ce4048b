//! The JSON API under `/api`.
use std::convert::Infallible;
use std::sync::Arc;

use axum::Json;
use axum::extract::{FromRequest, Multipart, Path, Query, Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use dualtile_queue::store::Change;
use dualtile_queue::{Job, JobFilter, JobSpec, JobState, NewJob};

use crate::events::Event;
use serde::{Deserialize, Serialize};
use tokio_stream::StreamExt as _;

use crate::auth::Caller;
use crate::error::ApiError;
use crate::printer::{Command, PrinterStatus};
use crate::scheduler::Notice;
use crate::server::App;
use crate::upload::{Staged, next_field, text_field};

/// One line of `GET /api/jobs` (and the job of a `job` event): the stored
/// job as it is, whose JSON leaves the spec out (see [`Job::spec`]).
#[derive(Debug, Clone, Serialize)]
#[serde(transparent)]
pub struct JobSummary(pub Job);

impl From<&Job> for JobSummary {
    fn from(job: &Job) -> Self {
        Self(job.clone())
    }
}

impl JobSummary {
    /// The line as `caller` may see it: a member sees every job's place in
    /// the queue (owner, state, printer, progress) but the name and message
    /// of their own jobs only; admins see everything.
    pub fn for_caller(job: &Job, caller: &Caller) -> Self {
        let mut line = job.clone();
        if !caller.may_manage(job) {
            line.name = String::new();
            line.message = None;
        }
        Self(line)
    }
}

#[derive(Debug, Serialize)]
pub struct JobDetail {
    #[serde(flatten)]
    pub summary: JobSummary,
    pub spec: JobSpec,
    pub artifacts: Vec<String>,
}

/// Accept a validated spec with its staged files: the job is durable when
/// this returns.
pub async fn accept(app: &App, caller: &Caller, spec: JobSpec, staged: Option<Staged>) -> Result<Job, ApiError> {
    accept_as(app, caller, spec, staged, false).await
}

/// [`accept`], storing the job `held` (waiting for `POST /api/jobs/{id}/start`) when `held`.
pub async fn accept_as(
    app: &App,
    caller: &Caller,
    spec: JobSpec,
    staged: Option<Staged>,
    held: bool,
) -> Result<Job, ApiError> {
    let uploaded: Vec<String> = staged.as_ref().map(|s| s.files.clone()).unwrap_or_default();
    let required: Vec<String> = spec.required_files().into_iter().map(str::to_owned).collect();
    for file in &required {
        if !uploaded.contains(file) {
            return Err(ApiError::bad("files", format!("the spec uses file `{file}`, which was not uploaded")));
        }
    }
    if let Some(extra) = uploaded.iter().find(|f| !required.contains(f)) {
        return Err(ApiError::bad("files", format!("file `{extra}` was uploaded but the spec does not use it")));
    }
    if let Some(printer) = spec.printer()
        && !app.shared.printers.contains_key(printer)
    {
        let names: Vec<_> = app.shared.printers.keys().map(String::as_str).collect();
        return Err(ApiError::bad("printer", format!("no printer named `{printer}`; printers: {}", names.join(", "))));
    }
    if let JobSpec::Design(d) = &spec {
        app.check_design(d)?;
    }
    let files = staged.map(Staged::keep);
    let new = NewJob { spec, owner: caller.0.name.clone(), files: files.clone(), held };
    let result = app.shared.db(move |s| s.insert(&new)).await;
    if result.is_err()
        && let Some(files) = files
    {
        let _ = std::fs::remove_dir_all(files);
    }
    let job = result?;
    tracing::info!(job = job.id, owner = %job.owner, name = %job.name, "job accepted");
    app.shared.job_event(&job);
    app.shared.wake.notify_one();
    Ok(job)
}

/// `POST /api/jobs`: a JSON spec, or multipart with a `spec` part (TOML or
/// JSON) and `file` parts.
pub async fn submit(State(app): State<Arc<App>>, caller: Caller, request: Request) -> Result<Response, ApiError> {
    let content_type =
        request.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("").to_ascii_lowercase();
    let (spec, staged) = if content_type.starts_with("application/json") {
        let Json(value) = Json::<serde_json::Value>::from_request(request, &app)
            .await
            .map_err(|e| ApiError::bad("", format!("not a JSON job spec: {}", e.body_text())))?;
        (dualtile_pipeline::spec::from_value(value)?, None)
    } else if content_type.starts_with("multipart/form-data") {
        let mut multipart = Multipart::from_request(request, &app)
            .await
            .map_err(|e| ApiError::new(StatusCode::BAD_REQUEST, e.body_text()))?;
        let mut staged = Staged::new(app.staging().await?);
        let mut spec = None;
        while let Some(field) = next_field(&mut multipart).await? {
            match field.name().unwrap_or("") {
                "spec" => spec = Some(dualtile_pipeline::spec::parse(&text_field(field, "spec").await?)?),
                "file" | "files" => {
                    staged.receive(field, "file").await?;
                }
                other => return Err(ApiError::bad(other, "unknown part; expected `spec` and `file` parts")),
            }
        }
        let spec = spec.ok_or_else(|| ApiError::bad("spec", "missing the `spec` part"))?;
        (spec, Some(staged))
    } else {
        return Err(ApiError::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "send a job as application/json or multipart/form-data",
        ));
    };
    let job = accept(&app, &caller, spec, staged).await?;
    Ok(created(&job))
}

pub fn created(job: &Job) -> Response {
    let location = format!("/api/jobs/{}", job.id);
    (StatusCode::CREATED, [(header::LOCATION, location)], Json(detail(job, Vec::new()))).into_response()
}

fn detail(job: &Job, artifacts: Vec<String>) -> JobDetail {
    JobDetail { summary: JobSummary::from(job), spec: job.spec.clone(), artifacts }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListQuery {
    state: Option<String>,
    owner: Option<String>,
    kind: Option<String>,
    printer: Option<String>,
    limit: Option<u32>,
}

pub async fn list(
    State(app): State<Arc<App>>,
    caller: Caller,
    query: Result<Query<ListQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Json<serde_json::Value>, ApiError> {
    let Query(q) = query.map_err(|e| ApiError::bad("query", e.body_text()))?;
    let state = q.state.map(|s| s.parse::<JobState>()).transpose().map_err(|e| ApiError::bad("state", e))?;
    if let Some(kind) = &q.kind
        && kind != "design"
        && kind != "print"
    {
        return Err(ApiError::bad("kind", format!("unknown kind `{kind}`; expected `design` or `print`")));
    }
    let filter = JobFilter { state, owner: q.owner, kind: q.kind, printer: q.printer, limit: q.limit };
    let jobs = app.shared.db(move |s| s.list(&filter)).await?;
    let jobs: Vec<JobSummary> = jobs.iter().map(|j| JobSummary::for_caller(j, &caller)).collect();
    Ok(Json(serde_json::json!({ "jobs": jobs })))
}

pub async fn show(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path(id): Path<i64>,
) -> Result<Json<JobDetail>, ApiError> {
    let (job, artifacts) = app.shared.db(move |s| Ok((s.get(id)?, s.artifacts().list(id)))).await?;
    caller.check_manage(&job)?;
    Ok(Json(detail(&job, artifacts)))
}

pub async fn cancel(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path(id): Path<i64>,
) -> Result<Json<JobDetail>, ApiError> {
    let job = app.shared.db(move |s| s.get(id)).await?;
    caller.check_manage(&job)?;
    if job.state.is_terminal() {
        return Err(ApiError::conflict(format!("job {id} is already {}", job.state)));
    }
    let message = format!("cancelled by {}", caller.0.name);
    let job = app.shared.db(move |s| s.transition(id, JobState::Cancelled, Change::message(message))).await?;
    // Durable first, then stop the work: a crash in between leaves a
    // cancelled job, never a resumed one.
    let _ = app.shared.notices.send(Notice::Cancelled(id)).await;
    app.shared.job_event(&job);
    Ok(Json(detail(&job, Vec::new())))
}

/// `POST /api/jobs/{id}/start`: a person starts a held job (an upload that
/// did not ask to print); it joins the queue.
pub async fn start(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path(id): Path<i64>,
) -> Result<Json<JobDetail>, ApiError> {
    let job = app.shared.db(move |s| s.get(id)).await?;
    caller.check_manage(&job)?;
    if job.state != JobState::Held {
        return Err(ApiError::conflict(format!("job {id} is {}; only a held job can be started", job.state)));
    }
    let message = format!("started by {}", caller.0.name);
    let job = app.shared.db(move |s| s.transition(id, JobState::Queued, Change::message(message))).await?;
    app.shared.job_event(&job);
    app.shared.wake.notify_one();
    Ok(Json(detail(&job, Vec::new())))
}

pub async fn retry(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path(id): Path<i64>,
) -> Result<Json<JobDetail>, ApiError> {
    let job = app.shared.db(move |s| s.get(id)).await?;
    caller.check_manage(&job)?;
    if !matches!(job.state, JobState::Failed | JobState::Cancelled | JobState::Interrupted) {
        return Err(ApiError::conflict(format!(
            "job {id} is {}; only failed, cancelled or interrupted jobs can be retried",
            job.state
        )));
    }
    let change = Change { message: Some(None), progress: Some(0.0), printer: Some(None), ..Change::default() };
    let job = app.shared.db(move |s| s.transition(id, JobState::Queued, change)).await?;
    app.shared.job_event(&job);
    app.shared.wake.notify_one();
    Ok(Json(detail(&job, Vec::new())))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoveRequest {
    priority: Option<i32>,
    /// Put the job just before this one.
    before: Option<i64>,
}

pub async fn reorder(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path(id): Path<i64>,
    body: Result<Json<MoveRequest>, axum::extract::rejection::JsonRejection>,
) -> Result<Json<JobDetail>, ApiError> {
    let Json(body) = body.map_err(|e| ApiError::bad("", e.body_text()))?;
    let job = app.shared.db(move |s| s.get(id)).await?;
    caller.check_manage(&job)?;
    if body.before.is_some() && !caller.0.admin {
        return Err(ApiError::forbidden("only an admin may move a job ahead of others"));
    }
    let job = app.shared.db(move |s| s.reorder(id, body.priority, body.before)).await?;
    app.shared.wake.notify_one();
    Ok(Json(detail(&job, Vec::new())))
}

/// A job's file with its real content type (pictures inline, the rest as
/// downloads), byte ranges and a sandboxing CSP: see [`crate::web::files`].
pub async fn artifact(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path((id, name)): Path<(i64, String)>,
    request: Request,
) -> Result<Response, ApiError> {
    let (path, uploaded) = crate::web::files::job_file_path(&app, &caller.0, id, &name).await?;
    Ok(crate::web::files::serve(&path, &name, uploaded, request).await)
}

pub async fn printers(State(app): State<Arc<App>>, _caller: Caller) -> Json<serde_json::Value> {
    let printers: Vec<PrinterStatus> =
        app.shared.printers.values().map(crate::printer::PrinterHandle::status).collect();
    Json(serde_json::json!({ "printers": printers }))
}

pub async fn printer_action(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path((name, action)): Path<(String, String)>,
) -> Result<Json<PrinterStatus>, ApiError> {
    let handle =
        app.shared.printers.get(&name).ok_or_else(|| ApiError::not_found(format!("no printer named `{name}`")))?;
    let status = handle.status();
    let current = match status.job {
        Some(id) => Some(app.shared.db(move |s| s.get(id)).await?),
        None => None,
    };
    let allowed = caller.0.admin || current.as_ref().is_some_and(|j| caller.may_manage(j));
    if !allowed {
        return Err(ApiError::forbidden(format!(
            "only an admin or the owner of the current print may {action} `{name}`"
        )));
    }
    match action.as_str() {
        "pause" => {
            handle.send(Command::Pause).await;
        }
        "resume" => {
            handle.send(Command::Resume).await;
        }
        "clear" => {
            handle.send(Command::Cleared).await;
            app.shared.wake.notify_one();
        }
        "cancel" => {
            let Some(job) = current else { return Err(ApiError::conflict(format!("`{name}` is not printing"))) };
            let id = job.id;
            let message = format!("cancelled on printer `{name}` by {}", caller.0.name);
            let job = app.shared.db(move |s| s.transition(id, JobState::Cancelled, Change::message(message))).await?;
            let _ = app.shared.notices.send(Notice::Cancelled(id)).await;
            app.shared.job_event(&job);
        }
        other => {
            return Err(ApiError::not_found(format!(
                "unknown printer action `{other}`; expected pause, resume, cancel or clear"
            )));
        }
    }
    Ok(Json(handle.status()))
}

pub async fn queue_action(
    State(app): State<Arc<App>>,
    caller: Caller,
    Path(action): Path<String>,
) -> Result<Json<serde_json::Value>, ApiError> {
    if !caller.0.admin {
        return Err(ApiError::forbidden("only an admin may pause or resume the queue"));
    }
    let paused = match action.as_str() {
        "pause" => true,
        "resume" => false,
        other => return Err(ApiError::not_found(format!("unknown queue action `{other}`"))),
    };
    app.shared.db(move |s| s.set_queue_paused(paused)).await?;
    app.shared.wake.notify_one();
    Ok(Json(serde_json::json!({ "paused": paused })))
}

pub async fn events(
    State(app): State<Arc<App>>,
    caller: Caller,
) -> Result<Sse<impl tokio_stream::Stream<Item = Result<SseEvent, Infallible>>>, ApiError> {
    // Subscribe first, then read the owners: a job made in between is in
    // both, never in neither.
    let receiver = app.shared.events.subscribe();
    let owners: std::collections::HashMap<i64, String> =
        app.shared.db(|s| s.list(&JobFilter::default())).await?.into_iter().map(|j| (j.id, j.owner)).collect();
    let mut owners = owners;
    let events = tokio_stream::wrappers::BroadcastStream::new(receiver).filter_map(move |event| {
        // A slow reader that lagged behind skips events; it can re-read the
        // state from /api/jobs.
        let event = event.ok()?;
        let event = visible(event, &caller, &mut owners);
        let data = serde_json::to_string(&event).ok()?;
        Some(Some(SseEvent::default().event(event.name()).data(data)))
    });
    // The stream ends when the daemon stops: graceful shutdown waits for
    // open responses, and this one would otherwise never end.
    let stop = tokio_stream::wrappers::WatchStream::new(app.stop.clone()).filter(|stop| *stop).map(|_| None);
    let stream = events.merge(stop).take_while(Option::is_some).filter_map(|e| e.map(Ok));
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

/// An event as `caller` may see it: another member's job without its name,
/// message or stage (as in `GET /api/jobs`). `owners` follows the jobs seen.
fn visible(event: Event, caller: &Caller, owners: &mut std::collections::HashMap<i64, String>) -> Event {
    match event {
        Event::Job { job } => {
            owners.insert(job.0.id, job.0.owner.clone());
            Event::Job { job: Box::new(JobSummary::for_caller(&job.0, caller)) }
        }
        Event::Progress { job, printer, progress, stage, stage_progress } => {
            let mine = caller.0.admin || owners.get(&job).is_some_and(|o| *o == caller.0.name);
            if mine {
                Event::Progress { job, printer, progress, stage, stage_progress }
            } else {
                Event::Progress { job, printer, progress, stage: None, stage_progress: None }
            }
        }
        printer @ Event::Printer { .. } => printer,
    }
}

/// Unknown paths: JSON under `/api`, a page elsewhere.
pub async fn not_found(uri: axum::http::Uri, headers: HeaderMap) -> Response {
    let _ = headers;
    if uri.path().starts_with("/api") {
        ApiError::not_found("no such API path").into_response()
    } else {
        crate::web::pages::message_page(None, StatusCode::NOT_FOUND, "Not found", "There is no page here.")
    }
}

#[cfg(test)]
mod tests {
    use dualtile_queue::PrintSpec;

    use super::*;

    fn job() -> Job {
        let spec = JobSpec::Print(PrintSpec {
            name: "bracket".into(),
            gcode: "bracket.gcode".into(),
            printer: Some("mk3s-1".into()),
            copies: 3,
            priority: 2,
            material: None,
        });
        Job {
            id: 7,
            name: "bracket".into(),
            owner: "ada".into(),
            kind: "print".into(),
            state: JobState::Printing,
            printer: Some("mk3s-1".into()),
            progress: 0.25,
            message: None,
            copies: 3,
            copies_done: 1,
            priority: 2,
            created_ms: 1_000,
            updated_ms: 2_000,
            spec,
        }
    }

    /// The job line of `GET /api/jobs` and of `job` events, pinned field by field and in order:
    /// clients and the OctoPrint shim read it.
    const SUMMARY: &str = concat!(
        r#"{"id":7,"name":"bracket","owner":"ada","kind":"print","state":"printing","printer":"mk3s-1","#,
        r#""progress":0.25,"message":null,"copies":3,"copies_done":1,"priority":2,"created_ms":1000,"#,
        r#""updated_ms":2000"#,
    );

    #[test]
    fn a_job_line_is_every_stored_field_but_the_spec() {
        let text = serde_json::to_string(&JobSummary::from(&job())).unwrap();
        assert_eq!(text, format!("{SUMMARY}}}"));
    }

    #[test]
    fn a_job_detail_is_the_line_then_the_spec_then_the_artifacts() {
        let job = job();
        let text = serde_json::to_string(&detail(&job, vec!["bracket.gcode".into()])).unwrap();
        let spec = serde_json::to_string(&job.spec).unwrap();
        assert_eq!(text, format!(r#"{SUMMARY},"spec":{spec},"artifacts":["bracket.gcode"]}}"#));
        let event = serde_json::to_string(&Event::job(&job)).unwrap();
        assert_eq!(event, format!(r#"{{"type":"job","job":{SUMMARY}}}}}"#));
    }
}
