//! The part of OctoPrint's API that slicers use for "send to printer", so
//! PrusaSlicer, SuperSlicer, OrcaSlicer and Cura can upload into the queue.
//!
//! PrusaSlicer first calls `GET /api/version` and accepts the host if the
//! answer has an `api` field and a `text` starting with "OctoPrint"; it then
//! posts multipart fields `print` ("true"/"false"), `path` (the folder, often
//! empty) and `file` (with its file name), with the key in `X-Api-Key`.
//! Others add `select`. Every upload becomes a print job. With `print=true`
//! (or `select=true`: OctoPrint selects a file to print it next) the job is
//! queued, and the queue, not the slicer, decides when it prints; without
//! either (PrusaSlicer's "Upload", Cura's default) it is stored `held` until a
//! person starts it (`POST /api/jobs/{id}/start`).
use std::sync::Arc;

use axum::Json;
use axum::extract::{Multipart, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use dualtile_queue::{JobSpec, PrintSpec};

use crate::auth::Caller;
use crate::error::ApiError;
use crate::routes::accept_as;
use crate::server::App;
use crate::upload::{Staged, next_field, text_field};

/// The OctoPrint API version we answer with (the `api` field).
pub const API_VERSION: &str = "0.1";
/// The OctoPrint server version whose behaviour we follow.
pub const SERVER_VERSION: &str = "1.10.0";

pub async fn version(_caller: Caller) -> Json<serde_json::Value> {
    Json(serde_json::json!({
        "api": API_VERSION,
        "server": SERVER_VERSION,
        "text": format!("OctoPrint {SERVER_VERSION} (dualtile {})", env!("CARGO_PKG_VERSION")),
    }))
}

pub async fn upload(
    State(app): State<Arc<App>>,
    caller: Caller,
    multipart: Result<Multipart, axum::extract::multipart::MultipartRejection>,
) -> Result<Response, ApiError> {
    let mut multipart = multipart.map_err(|e| ApiError::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, e.body_text()))?;
    let mut staged = Staged::new(app.staging().await?);
    let mut file = None;
    let mut print = false;
    while let Some(field) = next_field(&mut multipart).await? {
        match field.name().unwrap_or("") {
            "file" => {
                if file.is_some() {
                    return Err(ApiError::bad("file", "one file per upload"));
                }
                file = Some(staged.receive(field, "file").await?);
            }
            // The folder on OctoPrint's storage: the queue has none, but a
            // path that climbs out is still refused.
            "path" => {
                let path = text_field(field, "path").await?;
                if path.split(['/', '\\']).any(|c| c == "..") {
                    return Err(ApiError::bad(
                        "path",
                        format!("`{path}` is not allowed: it climbs out of the storage"),
                    ));
                }
            }
            "select" | "print" => {
                let name = field.name().unwrap_or("").to_owned();
                let value = text_field(field, &name).await?;
                match value.trim() {
                    "true" => print = true,
                    "false" => {}
                    _ => return Err(ApiError::bad(name, format!("expected `true` or `false`, got `{value}`"))),
                }
            }
            // Cura and OctoPrint clients may send these; they mean nothing here.
            "userdata" | "foldername" => {}
            other => return Err(ApiError::bad(other, "unknown field for an OctoPrint upload")),
        }
    }
    let Some(name) = file else { return Err(ApiError::bad("file", "missing the `file` field")) };
    if !dualtile_queue::spec::has_gcode_extension(&name) {
        return Err(ApiError::field(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "file",
            format!("`{name}` is not G-code (.gcode, .gco or .g); this host accepts sliced files only"),
        ));
    }
    let job_name = name.rsplit_once('.').map_or(name.as_str(), |(stem, _)| stem).to_owned();
    let spec = JobSpec::Print(PrintSpec {
        name: job_name,
        gcode: name.clone(),
        printer: None,
        copies: 1,
        priority: 0,
        material: None,
    });
    spec.validate()?;
    let job = accept_as(&app, &caller, spec, Some(staged), !print).await?;
    let location = format!("/api/jobs/{}", job.id);
    let body = serde_json::json!({
        "done": true,
        "files": { "local": {
            "name": name,
            "path": name,
            "origin": "local",
            "refs": { "resource": location },
        }},
        "job": crate::routes::JobSummary::from(&job),
    });
    Ok((StatusCode::CREATED, [(header::LOCATION, location)], Json(body)).into_response())
}
