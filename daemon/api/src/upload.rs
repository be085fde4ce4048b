//! Receiving files. Each uploaded file is streamed into a private staging
//! folder under the data dir; only once the whole submission is checked does
//! that folder become the job's folder (see `Store::insert`). A refused
//! submission leaves nothing behind.
use std::path::PathBuf;

use axum::extract::multipart::{Field, Multipart};
use axum::http::StatusCode;
use dualtile_queue::check_file_name;
use tokio::io::AsyncWriteExt as _;

use crate::error::ApiError;

/// Most files one submission may carry.
pub const MAX_FILES: usize = 8;
/// Longest text field (a spec) we read into memory.
pub const MAX_TEXT_FIELD: usize = 256 * 1024;

/// A submission's files, in a staging folder that is removed on drop unless
/// it was handed to the store.
#[derive(Debug)]
pub struct Staged {
    dir: Option<tempfile::TempDir>,
    pub files: Vec<String>,
}

impl Staged {
    pub fn new(dir: tempfile::TempDir) -> Self {
        Self { dir: Some(dir), files: Vec::new() }
    }

    pub fn path(&self) -> PathBuf {
        self.dir.as_ref().map(|d| d.path().to_owned()).unwrap_or_default()
    }

    /// Give the folder up for the store to move into place.
    pub fn keep(mut self) -> PathBuf {
        self.dir.take().map(tempfile::TempDir::keep).unwrap_or_default()
    }

    /// Stream one file field into the staging folder, checking its name, its
    /// content type and that it is text (G-code, SVG, JSON…) or a model.
    pub async fn receive(&mut self, mut field: Field<'_>, field_name: &str) -> Result<String, ApiError> {
        let raw = field.file_name().unwrap_or("").to_owned();
        // Browsers and some clients send a full client-side path; only the
        // last component is a file name. Anything else is refused below.
        let name = raw.rsplit(['/', '\\']).next().unwrap_or("").to_owned();
        if raw.contains("..") || raw.starts_with('/') {
            return Err(ApiError::bad(field_name, format!("file name `{raw}` is not allowed: it looks like a path")));
        }
        check_file_name(&name).map_err(|e| ApiError::bad(field_name, e.to_string()))?;
        if self.files.iter().any(|f| f == &name) {
            return Err(ApiError::bad(field_name, format!("file `{name}` was uploaded twice")));
        }
        if self.files.len() >= MAX_FILES {
            return Err(ApiError::bad(field_name, format!("at most {MAX_FILES} files per job")));
        }
        let content_type = field.content_type().map(str::to_ascii_lowercase);
        if let Some(ct) = &content_type {
            let ok = ct.starts_with("application/octet-stream")
                || ct.starts_with("text/")
                || ct.starts_with("application/json")
                || ct.starts_with("image/svg+xml")
                || ct.starts_with("image/png")
                || ct.starts_with("model/")
                || ct.starts_with("application/sla")
                || ct.starts_with("application/vnd.ms-pki.stl")
                || ct.starts_with("application/x-gcode");
            if !ok {
                return Err(ApiError::field(
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    field_name,
                    format!("file `{name}` has content type `{ct}`; expected G-code, a shape or a model"),
                ));
            }
        }
        let is_gcode = dualtile_queue::spec::has_gcode_extension(&name);
        let path = self.path().join(&name);
        let mut file = tokio::fs::File::create(&path).await.map_err(ApiError::internal)?;
        let mut first = true;
        while let Some(chunk) = field.chunk().await.map_err(|e| multipart_error(&e))? {
            // G-code is text: a NUL byte means someone sent a binary file
            // under a G-code name.
            if is_gcode && chunk.contains(&0) {
                return Err(ApiError::field(
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    field_name,
                    format!("file `{name}` is not G-code text (it contains NUL bytes)"),
                ));
            }
            if first && is_gcode && chunk.starts_with(b"\x89PNG") {
                return Err(ApiError::field(StatusCode::UNSUPPORTED_MEDIA_TYPE, field_name, "not G-code: a PNG image"));
            }
            first = false;
            file.write_all(&chunk).await.map_err(ApiError::internal)?;
        }
        file.sync_all().await.map_err(ApiError::internal)?;
        self.files.push(name.clone());
        Ok(name)
    }
}

/// A text field, bounded in size.
pub async fn text_field(field: Field<'_>, name: &str) -> Result<String, ApiError> {
    let bytes = field.bytes().await.map_err(|e| multipart_error(&e))?;
    if bytes.len() > MAX_TEXT_FIELD {
        return Err(ApiError::field(StatusCode::PAYLOAD_TOO_LARGE, name, "field too large"));
    }
    String::from_utf8(bytes.to_vec()).map_err(|_| ApiError::bad(name, "not UTF-8 text"))
}

pub fn multipart_error(e: &axum::extract::multipart::MultipartError) -> ApiError {
    ApiError::new(e.status(), format!("reading the upload: {}", e.body_text()))
}

/// The next field, with multipart errors made JSON.
pub async fn next_field(multipart: &mut Multipart) -> Result<Option<Field<'_>>, ApiError> {
    multipart.next_field().await.map_err(|e| multipart_error(&e))
}
