//! Job files as the browser gets them: their real content type, pictures
//! inline and everything else as a download, byte ranges and conditional
//! requests by tower-http's `ServeFile`, and every one under a sandboxing
//! Content-Security-Policy, so an SVG (ours or one a member uploaded) opened
//! on its own is an inert picture: no script runs, nothing is fetched.
use std::io::Read as _;
use std::path::Path as FsPath;
use std::sync::Arc;

use axum::body::Body;
use axum::extract::{Path, Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use base64::Engine as _;
use dualtile_pipeline::Report;
use dualtile_pipeline::preview::Outline;
use dualtile_queue::{HistoryEntry, Job, JobSpec, Store, StoreError};
use tower::ServiceExt as _;

use super::session::Viewer;
use crate::server::App;

/// The CSP of every served file.
pub const FILE_CSP: &str = "sandbox; default-src 'none'; img-src 'self' data:; style-src 'unsafe-inline'";

/// The content type of a job file, by its extension.
pub fn content_type(name: &str) -> &'static str {
    let ext = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase()).unwrap_or_default();
    match ext.as_str() {
        "png" => "image/png",
        "jpg" | "jpeg" => "image/jpeg",
        "svg" => "image/svg+xml",
        "json" => "application/json",
        "gcode" | "gco" | "g" => "text/x-gcode; charset=utf-8",
        "stl" => "model/stl",
        "3mf" => "model/3mf",
        "obj" => "model/obj",
        "dxf" => "image/vnd.dxf",
        "vtu" => "application/xml",
        "sl1" => "application/zip",
        "txt" | "log" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// Pictures are shown in the page; everything else is downloaded.
pub fn is_picture(name: &str) -> bool {
    matches!(content_type(name), "image/png" | "image/jpeg" | "image/svg+xml")
}

/// Serve `path` as `name`. `download` forces `attachment` (files a member
/// uploaded are never shown inline).
pub async fn serve(path: &FsPath, name: &str, download: bool, request: Request) -> Response {
    let response = match tower_http::services::ServeFile::new(path).oneshot(request).await {
        Ok(r) => r.map(Body::new),
        Err(e) => return (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
    };
    let mut response = response.into_response();
    if response.status().is_success() || response.status() == StatusCode::NOT_MODIFIED {
        let headers = response.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type(name)));
        let inline = is_picture(name) && !download;
        let safe_name: String = name
            .chars()
            .map(|c| if c.is_ascii_graphic() && c != '"' && c != '\\' || c == ' ' { c } else { '_' })
            .collect();
        let disposition = format!("{}; filename=\"{safe_name}\"", if inline { "inline" } else { "attachment" });
        if let Ok(v) = HeaderValue::from_str(&disposition) {
            headers.insert(header::CONTENT_DISPOSITION, v);
        }
        headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("private, no-cache"));
    }
    let headers = response.headers_mut();
    headers.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(FILE_CSP));
    headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    response
}

/// The files of `job` a member uploaded (shapes, a model, the G-code of a print job).
pub fn uploaded(job: &Job) -> Vec<String> {
    job.spec.required_files().into_iter().map(str::to_owned).collect()
}

/// A job's file for a caller who may see it: the path, or the error to answer.
pub async fn job_file_path(
    app: &App,
    user: &dualtile_queue::User,
    id: i64,
    name: &str,
) -> Result<(std::path::PathBuf, bool), crate::error::ApiError> {
    let job = app.shared.db(move |s| s.get(id)).await?;
    crate::auth::Caller(user.clone()).check_manage(&job)?;
    let lookup = name.to_owned();
    let path = app
        .shared
        .db(move |s| s.artifacts().path(id, &lookup).map_err(|e| StoreError::User(e.to_string())))
        .await
        .map_err(|e| crate::error::ApiError::not_found(e.to_string().trim_start_matches(": ").to_owned()))?;
    Ok((path, uploaded(&job).iter().any(|f| f == name)))
}

/// `GET /jobs/{id}/files/{name}`.
pub async fn job_file(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Path((id, name)): Path<(i64, String)>,
    request: Request,
) -> Response {
    match job_file_path(&app, &viewer.user, id, &name).await {
        Ok((path, is_upload)) => serve(&path, &name, is_upload, request).await,
        Err(e) => super::refused(&viewer, &e),
    }
}

/// `GET /jobs/{id}/gcode-thumbnail.png`: the largest thumbnail embedded in
/// the job's G-code (PrusaSlicer's `; thumbnail begin` blocks).
pub async fn gcode_thumbnail(State(app): State<Arc<App>>, viewer: Viewer, Path(id): Path<i64>) -> Response {
    let job = match app.shared.db(move |s| s.get(id)).await {
        Ok(job) => job,
        Err(e) => return super::refused(&viewer, &e.into()),
    };
    if !viewer.may_manage(&job) {
        return super::refused(&viewer, &crate::error::ApiError::forbidden(format!("job {id} is not yours")));
    }
    let png = app
        .shared
        .db(move |s| Ok(gcode_path(s, &job).and_then(|p| read_gcode_meta(&p)).and_then(|m| m.thumbnail)))
        .await
        .ok()
        .flatten();
    match png {
        Some(png) => (
            [
                (header::CONTENT_TYPE, "image/png"),
                (header::CONTENT_DISPOSITION, "inline; filename=\"gcode-thumbnail.png\""),
                (header::CONTENT_SECURITY_POLICY, FILE_CSP),
            ],
            png,
        )
            .into_response(),
        None => super::pages::message_page(
            Some(&viewer),
            StatusCode::NOT_FOUND,
            "Not found",
            "this G-code has no thumbnail",
        ),
    }
}

/// What the G-code says about itself in its comments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GcodeMeta {
    /// `; estimated printing time (normal mode) = 1h 2m 3s`.
    pub time: Option<String>,
    pub filament_g: Option<f64>,
    pub filament_mm: Option<f64>,
    pub thumbnail: Option<Vec<u8>>,
}

/// How much of the head and of the tail of a G-code file is read for its
/// comments: slicers write them at one end or the other.
const META_HEAD: usize = 512 * 1024;
const META_TAIL: u64 = 64 * 1024;

fn gcode_path(store: &Store, job: &Job) -> Option<std::path::PathBuf> {
    let name = match &job.spec {
        JobSpec::Print(p) => p.gcode.clone(),
        JobSpec::Design(_) => dualtile_pipeline::PRINT_GCODE.to_owned(),
    };
    store.artifacts().path(job.id, &name).ok()
}

pub fn read_gcode_meta(path: &FsPath) -> Option<GcodeMeta> {
    use std::io::{Seek as _, SeekFrom};
    let mut file = std::fs::File::open(path).ok()?;
    let mut head = Vec::new();
    (&mut file).take(META_HEAD as u64).read_to_end(&mut head).ok()?;
    let len = file.metadata().ok()?.len();
    let mut text = String::from_utf8_lossy(&head).into_owned();
    if len > META_HEAD as u64 {
        let start = len.saturating_sub(META_TAIL).max(META_HEAD as u64);
        file.seek(SeekFrom::Start(start)).ok()?;
        let mut tail = Vec::new();
        file.read_to_end(&mut tail).ok()?;
        text.push('\n');
        text.push_str(&String::from_utf8_lossy(&tail));
    }
    Some(parse_gcode_meta(&text))
}

/// The comments of `text` that a person wants to see before printing.
pub fn parse_gcode_meta(text: &str) -> GcodeMeta {
    let mut meta = GcodeMeta::default();
    let mut best: Option<(u64, Vec<u8>)> = None;
    let mut block: Option<(u64, String)> = None;
    for line in text.lines() {
        let Some(comment) = line.trim().strip_prefix(';') else { continue };
        let comment = comment.trim();
        if let Some(rest) = comment.strip_prefix("thumbnail begin") {
            let size = rest.split_whitespace().next().and_then(|wh| {
                let (w, h) = wh.split_once('x')?;
                Some(w.parse::<u64>().ok()? * h.parse::<u64>().ok()?)
            });
            block = Some((size.unwrap_or(0), String::new()));
            continue;
        }
        if comment == "thumbnail end" {
            if let Some((size, data)) = block.take()
                && let Ok(png) = base64::engine::general_purpose::STANDARD.decode(data.as_bytes())
                && best.as_ref().is_none_or(|(s, _)| size > *s)
            {
                best = Some((size, png));
            }
            continue;
        }
        if let Some((_, data)) = &mut block {
            data.push_str(comment);
            continue;
        }
        let Some((key, value)) = comment.split_once('=') else { continue };
        let (key, value) = (key.trim(), value.trim());
        match key {
            "estimated printing time (normal mode)" | "estimated printing time" => meta.time = Some(value.to_owned()),
            "filament used [g]" | "total filament used [g]" => meta.filament_g = value.parse().ok().or(meta.filament_g),
            "filament used [mm]" => meta.filament_mm = value.parse().ok(),
            _ => {}
        }
    }
    meta.thumbnail = best.map(|(_, png)| png);
    meta
}

/// Everything the job page shows, read off the runtime.
#[derive(Debug)]
pub struct JobFiles {
    pub job: Job,
    /// Files the pipeline made (not the uploads), sorted.
    pub artifacts: Vec<String>,
    pub uploads: Vec<String>,
    pub history: Vec<HistoryEntry>,
    pub report: Option<Report>,
    pub gcode: Option<GcodeMeta>,
    /// Outlines of the job's shapes, drawn in the page (an uploaded SVG is
    /// shown as the outline we read from it, never as itself).
    pub shapes: Vec<Result<Outline, String>>,
}

impl JobFiles {
    pub fn load(store: &Store, job: &Job) -> Result<Self, StoreError> {
        let uploads = uploaded(job);
        let artifacts: Vec<String> =
            store.artifacts().list(job.id).into_iter().filter(|n| !uploads.contains(n)).collect();
        let dir = store.artifacts().job_dir(job.id);
        let report = artifacts
            .iter()
            .any(|n| n == dualtile_pipeline::REPORT_JSON)
            .then(|| std::fs::read_to_string(dir.join(dualtile_pipeline::REPORT_JSON)).ok())
            .flatten()
            .and_then(|text| serde_json::from_str(&text).ok());
        let gcode = gcode_path(store, job).and_then(|p| read_gcode_meta(&p));
        let shapes = match &job.spec {
            JobSpec::Design(d) => d
                .shapes
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    dualtile_pipeline::preview::shape_outline(&format!("shapes[{i}]"), s, &dir)
                        .map_err(|e| e.to_string())
                })
                .collect(),
            JobSpec::Print(_) => Vec::new(),
        };
        Ok(Self { history: store.history(job.id)?, job: job.clone(), artifacts, uploads, report, gcode, shapes })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gcode_comments_give_time_filament_and_the_largest_thumbnail() {
        let small = base64::engine::general_purpose::STANDARD.encode(b"small");
        let large = base64::engine::general_purpose::STANDARD.encode(b"the large one");
        let (a, b) = large.split_at(8);
        let text = format!(
            "; thumbnail begin 16x16 {}\n; {small}\n; thumbnail end\n; thumbnail begin 220x124 {}\n; {a}\n; {b}\n; thumbnail end\n\
             G28\n; filament used [mm] = 1234.50\n; filament used [g] = 3.70\n; estimated printing time (normal mode) = 1h 2m 3s\n",
            small.len(),
            large.len()
        );
        let meta = parse_gcode_meta(&text);
        assert_eq!(meta.time.as_deref(), Some("1h 2m 3s"));
        assert_eq!(meta.filament_g, Some(3.7));
        assert_eq!(meta.filament_mm, Some(1234.5));
        assert_eq!(meta.thumbnail.as_deref(), Some(&b"the large one"[..]));
        assert_eq!(parse_gcode_meta("G28\nG1 X1\n"), GcodeMeta::default());
    }

    #[test]
    fn pictures_are_inline_and_files_have_their_types() {
        assert_eq!(content_type("tiling.png"), "image/png");
        assert_eq!(content_type("Camel.SVG"), "image/svg+xml");
        assert_eq!(content_type("print.gcode"), "text/x-gcode; charset=utf-8");
        assert_eq!(content_type("panel.3mf"), "model/3mf");
        assert_eq!(content_type("noext"), "application/octet-stream");
        assert!(is_picture("stress.png") && !is_picture("report.json"));
    }
}
