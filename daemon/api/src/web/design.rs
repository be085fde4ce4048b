//! The new-design form: read it (multipart, with uploads staged as the API
//! stages them), turn it into a job spec checked by the same validator as
//! the API, and either submit it, preview it (tiling, and for a panel the
//! pattern) or rank partners for its first shape.
use std::collections::BTreeMap;
use std::sync::Arc;

use axum::extract::{FromRequest, Multipart, Query, Request, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Redirect, Response};
use dualtile_pipeline::{Cancel, Control, Inputs, Progress};
use dualtile_queue::{FieldError, JobSpec};
use serde_json::json;

use super::FragmentQuery;
use super::pages;
use super::session::Viewer;
use crate::auth::Caller;
use crate::server::App;
use crate::upload::{Staged, text_field};

/// What the member typed and chose, kept to fill the form again.
#[derive(Debug, Clone, Default)]
pub struct FormValues {
    pub fields: BTreeMap<String, String>,
    /// Names of the files that came with the form, by form field.
    pub files: BTreeMap<String, String>,
}

impl FormValues {
    pub fn get(&self, name: &str) -> &str {
        self.fields.get(name).map_or("", String::as_str)
    }

    pub fn or<'a>(&'a self, name: &str, default: &'a str) -> &'a str {
        self.fields.get(name).map(String::as_str).filter(|v| !v.is_empty()).unwrap_or(default)
    }

    pub fn checked(&self, name: &str) -> bool {
        self.fields.contains_key(name)
    }
}

/// Form fields that take a file, with what each may be.
const FILE_FIELDS: [(&str, &[&str]); 3] = [
    ("shape1_file", &["svg", "png", "json"]),
    ("shape2_file", &["svg", "png", "json"]),
    ("model_file", &["stl", "obj", "3mf"]),
];

/// A problem with the form, next to the field it names (`""`: the form).
pub type FormErrors = Vec<FieldError>;

/// The form of one request, read whole; uploads are in `staged` (removed
/// on drop unless the job is accepted).
#[derive(Debug)]
pub struct Submitted {
    pub values: FormValues,
    pub staged: Staged,
    pub csrf: Option<String>,
}

async fn read_form(app: &Arc<App>, request: Request) -> Result<Submitted, (StatusCode, FormErrors)> {
    let too_large = |status: StatusCode, message: String| (status, vec![FieldError::new("", message)]);
    let limit_mb = app.max_upload_bytes as f64 / (1024.0 * 1024.0);
    let mut multipart = Multipart::from_request(request, app)
        .await
        .map_err(|e| too_large(StatusCode::BAD_REQUEST, format!("this form could not be read: {}", e.body_text())))?;
    let staging = app.staging().await.map_err(|e| too_large(e.status, e.message))?;
    let mut submitted = Submitted { values: FormValues::default(), staged: Staged::new(staging), csrf: None };
    loop {
        let field = match multipart.next_field().await {
            Ok(Some(field)) => field,
            Ok(None) => break,
            Err(e) if e.status() == StatusCode::PAYLOAD_TOO_LARGE => {
                return Err(too_large(
                    StatusCode::PAYLOAD_TOO_LARGE,
                    format!(
                        "the upload is larger than this daemon accepts ({limit_mb:.1} MB in all); nothing was stored"
                    ),
                ));
            }
            Err(e) => return Err(too_large(e.status(), format!("reading the form: {}", e.body_text()))),
        };
        let name = field.name().unwrap_or("").to_owned();
        if let Some((_, kinds)) = FILE_FIELDS.iter().find(|(f, _)| *f == name) {
            // A file input left empty still sends a part, with no file name.
            if field.file_name().is_none_or(str::is_empty) {
                continue;
            }
            let file = field.file_name().unwrap_or("").to_owned();
            let ext = file.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase()).unwrap_or_default();
            if !kinds.contains(&ext.as_str()) {
                return Err((
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    vec![FieldError::new(
                        name.as_str(),
                        format!("`{file}` is not a {} file", kinds.join(", ").to_uppercase()),
                    )],
                ));
            }
            let stored = submitted.staged.receive(field, &name).await.map_err(|e| {
                let status = e.status;
                let message = if e.message.contains("length limit") || status == StatusCode::PAYLOAD_TOO_LARGE {
                    format!("the upload is larger than this daemon accepts ({limit_mb:.1} MB); nothing was stored")
                } else {
                    e.message
                };
                (status, vec![FieldError::new(name.as_str(), message)])
            })?;
            if let Err(message) = sniff(&submitted.staged.path().join(&stored), &ext) {
                return Err((StatusCode::UNSUPPORTED_MEDIA_TYPE, vec![FieldError::new(name.as_str(), message)]));
            }
            submitted.values.files.insert(name, stored);
            continue;
        }
        let text =
            text_field(field, &name).await.map_err(|e| (e.status, vec![FieldError::new(name.as_str(), e.message)]))?;
        if name == super::session::CSRF_FIELD {
            submitted.csrf = Some(text);
        } else {
            submitted.values.fields.insert(name, text);
        }
    }
    Ok(submitted)
}

/// The file's first bytes must be what its extension says: a PNG named
/// `.svg` is refused here, with its name, not deep in the tiling stage.
fn sniff(path: &std::path::Path, ext: &str) -> Result<(), String> {
    use std::io::Read as _;
    let mut head = [0u8; 512];
    let n = std::fs::File::open(path).and_then(|mut f| f.read(&mut head)).map_err(|e| e.to_string())?;
    let head = &head[..n];
    let text = String::from_utf8_lossy(head);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let ok = match ext {
        "png" => head.starts_with(b"\x89PNG\r\n\x1a\n"),
        "svg" => text.contains("<svg") || text.trim_start().starts_with("<?xml"),
        "json" => text.trim_start().starts_with('{'),
        "stl" => n > 0,
        "obj" => !head.contains(&0),
        "3mf" => head.starts_with(b"PK"),
        _ => false,
    };
    if n == 0 {
        return Err(format!("`{name}` is empty"));
    }
    if ok { Ok(()) } else { Err(format!("`{name}` does not look like a {} file", ext.to_uppercase())) }
}

/// The spec field a form field's problem is shown beside.
pub fn form_field(spec_field: &str) -> &'static str {
    let head = spec_field.split(['.', '[']).next().unwrap_or("");
    match spec_field {
        f if f.starts_with("shapes[0]") => "shape1",
        f if f.starts_with("shapes[1]") => "shape2",
        "target.size_mm" => "size",
        "options.pattern.scale" => "scale",
        "target.primitive" => "primitive",
        "target.model" => "model_file",
        "target" | "target.kind" => "target",
        _ => match head {
            "name" => "name",
            "shapes" | "files" => "shape1",
            "profile" => "profile",
            "material" => "material",
            "copies" => "copies",
            "print" => "print",
            "printer" => "printer",
            _ => "",
        },
    }
}

fn number(errors: &mut FormErrors, field: &str, text: &str, what: &str) -> Option<f64> {
    let parsed = text.trim().parse::<f64>().ok();
    if parsed.is_none() {
        errors.push(FieldError::new(field, format!("{what}: `{text}` is not a number")));
    }
    parsed
}

/// Build the job spec the form describes. `suggest`: the second shape is
/// left out (the partner is ranked, not given).
pub fn spec_from(values: &FormValues, for_suggest: bool) -> Result<JobSpec, FormErrors> {
    let mut errors = FormErrors::new();
    let mut shapes = Vec::new();
    for (slot, file_field) in [("shape1", "shape1_file"), ("shape2", "shape2_file")] {
        match values.get(slot) {
            "upload" => match values.files.get(file_field) {
                Some(file) => shapes.push(format!("file:{file}")),
                None => errors.push(FieldError::new(slot, "choose a file to upload (SVG, PNG or JSON)")),
            },
            "suggest" if slot == "shape2" => {}
            "" if slot == "shape1" => errors.push(FieldError::new(slot, "pick the first (solid) shape")),
            "" => errors.push(FieldError::new(slot, "pick the second shape, or “suggest a partner”")),
            name => shapes.push(name.to_owned()),
        }
        if for_suggest {
            break;
        }
    }
    let kind = values.or("target", "panel");
    let mut target = json!({ "kind": kind });
    let mut scale = None;
    match kind {
        "panel" | "laser" => {
            let w = number(&mut errors, "size", values.or("width_mm", "150"), "width");
            let h = number(&mut errors, "size", values.or("height_mm", "100"), "height");
            if let (Some(w), Some(h)) = (w, h) {
                target["size_mm"] = json!([w, h]);
            }
            scale = number(&mut errors, "scale", values.or("scale", "0.5"), "scale");
        }
        "shell" => match values.files.get("model_file") {
            Some(model) if values.get("shell_on") == "model" => target["model"] = json!(model),
            _ if values.get("shell_on") == "model" => {
                errors.push(FieldError::new("model_file", "choose a model to upload (STL, OBJ or 3MF)"));
            }
            _ => {
                let size = values.or("primitive_size", "100");
                target["primitive"] = json!(format!("{}:{}", values.or("primitive", "sphere"), size.trim()));
            }
        },
        _ => {}
    }
    let copies = values.or("copies", "1").trim().parse::<i64>().unwrap_or_else(|_| {
        errors.push(FieldError::new("copies", format!("`{}` is not a whole number", values.get("copies"))));
        1
    });
    if !errors.is_empty() {
        return Err(errors);
    }
    let name = match values.get("name").trim() {
        "" => shapes.join(" and ").replace("file:", ""),
        name => name.to_owned(),
    };
    let mut spec = json!({
        "kind": "design",
        "name": name,
        "shapes": shapes,
        "target": target,
        "profile": values.get("profile"),
        "material": values.get("material"),
        "print": values.checked("print") && !for_suggest,
        "copies": copies,
    });
    if !values.get("printer").is_empty() {
        spec["printer"] = json!(values.get("printer"));
    }
    if let Some(scale) = scale {
        spec["options"] = json!({ "pattern": { "scale": scale } });
    }
    dualtile_pipeline::spec::from_value(spec).map_err(|e| e.0)
}

fn with_form_fields(errors: Vec<FieldError>) -> FormErrors {
    errors.into_iter().map(|e| FieldError::new(form_field(&e.field), e.message.clone())).collect()
}

/// `GET /new`.
pub async fn new_page(State(app): State<Arc<App>>, viewer: Viewer) -> Response {
    pages::new_page(&viewer, &app, &FormValues::default(), &[], None).into_response()
}

/// Render the form again with its problems (the uploads must be chosen again).
fn form_again(viewer: &Viewer, app: &App, values: &FormValues, status: StatusCode, errors: &[FieldError]) -> Response {
    let mut response = pages::new_page(viewer, app, values, errors, None).into_response();
    *response.status_mut() = status;
    response
}

/// `POST /new`: submit the job.
pub async fn submit(State(app): State<Arc<App>>, viewer: Viewer, request: Request) -> Response {
    let form = match read_form(&app, request).await {
        Ok(f) => f,
        Err((status, errors)) => {
            return form_again(&viewer, &app, &FormValues::default(), status, &with_form_fields_keep(errors));
        }
    };
    if let Err(page) = viewer.check_csrf(form.csrf.as_deref()) {
        return page;
    }
    let spec = match spec_from(&form.values, false) {
        Ok(spec) => spec,
        Err(errors) => {
            return form_again(
                &viewer,
                &app,
                &form.values,
                StatusCode::UNPROCESSABLE_ENTITY,
                &with_form_fields(errors),
            );
        }
    };
    let staged = (!form.staged.files.is_empty()).then_some(form.staged);
    match crate::routes::accept(&app, &Caller(viewer.user.clone()), spec, staged).await {
        Ok(job) => Redirect::to(&format!("/jobs/{}", job.id)).into_response(),
        Err(e) => {
            let errors = if e.errors.is_empty() {
                vec![FieldError::new(e.field.as_deref().map_or("", form_field), e.message.clone())]
            } else {
                with_form_fields(e.errors)
            };
            form_again(&viewer, &app, &form.values, e.status, &errors)
        }
    }
}

/// Errors from reading the form already name form fields.
fn with_form_fields_keep(errors: FormErrors) -> FormErrors {
    errors
}

/// What a preview or a suggestion shows.
#[derive(Debug, Default)]
pub struct PreviewView {
    pub token: String,
    /// (file, caption) of each picture.
    pub pictures: Vec<(String, String)>,
    /// Fidelity φ of the solid and hollow tiles (lower is closer), the rule and the partner.
    pub tiling: Option<dualtile_pipeline::TilingSummary>,
    /// Ranked partners: name, energy, fidelity solid/hollow, rule.
    pub partners: Vec<(String, f64, f64, f64, String)>,
    pub seconds: f64,
    pub errors: FormErrors,
}

async fn run_preview(
    app: &Arc<App>,
    viewer: &Viewer,
    request: Request,
    suggest: bool,
) -> Result<(FormValues, PreviewView), (FormValues, StatusCode, FormErrors)> {
    let form = read_form(app, request).await.map_err(|(s, e)| (FormValues::default(), s, e))?;
    if !super::session::same_token(form.csrf.as_deref(), &viewer.csrf) {
        return Err((
            form.values,
            StatusCode::FORBIDDEN,
            vec![FieldError::new("", "this form's CSRF token is missing or wrong; reload the page")],
        ));
    }
    let values = form.values.clone();
    let fail = |status, errors| (values.clone(), status, errors);
    let spec =
        spec_from(&form.values, suggest).map_err(|e| fail(StatusCode::UNPROCESSABLE_ENTITY, with_form_fields(e)))?;
    let JobSpec::Design(mut design) = spec else { return Err(fail(StatusCode::UNPROCESSABLE_ENTITY, Vec::new())) };
    app.check_design(&design).map_err(|e| {
        let errors = if e.errors.is_empty() {
            vec![FieldError::new(e.field.clone().unwrap_or_default(), e.message)]
        } else {
            e.errors
        };
        fail(StatusCode::UNPROCESSABLE_ENTITY, with_form_fields(errors))
    })?;
    // A preview never prints; the machine stages are not run anyway.
    design.print = false;
    let out = app
        .staging()
        .await
        .map_err(|e| fail(StatusCode::INTERNAL_SERVER_ERROR, vec![FieldError::new("", e.message)]))?;
    let _slot = app
        .web
        .compute
        .acquire()
        .await
        .map_err(|e| fail(StatusCode::SERVICE_UNAVAILABLE, vec![FieldError::new("", e.to_string())]))?;
    let profiles = app.profiles.clone();
    let files = form.staged.path();
    let out_path = out.path().to_owned();
    let started = std::time::Instant::now();
    let result = tokio::task::spawn_blocking(move || {
        let inputs = Inputs { files: &files, profiles: &profiles };
        let cancel = Cancel::new();
        let progress = |_: Progress| {};
        if suggest {
            let ranked = dualtile_pipeline::preview::suggest(&design, &inputs, 3)?;
            let mut view = PreviewView::default();
            for (i, s) in ranked.into_iter().enumerate() {
                let file = format!("partner-{}.png", i + 1);
                std::fs::write(out_path.join(&file), &s.png)
                    .map_err(|e| dualtile_pipeline::PipelineError::io(&out_path, e))?;
                view.pictures.push((file, s.name.clone()));
                view.partners.push((s.name, s.energy, s.fidelity_solid, s.fidelity_hollow, s.rule));
            }
            Ok(view)
        } else {
            let report =
                dualtile_pipeline::preview::preview(&design, &inputs, &out_path, Control::new(&progress, &cancel))?;
            let mut view = PreviewView::default();
            for (file, caption) in [("tiling.png", "tiling"), ("panel.png", "panel")] {
                if report.artifacts.iter().any(|a| a == file) {
                    view.pictures.push((file.to_owned(), caption.to_owned()));
                }
            }
            view.tiling = report.tiling;
            Ok(view)
        }
    })
    .await
    .map_err(|e| fail(StatusCode::INTERNAL_SERVER_ERROR, vec![FieldError::new("", e.to_string())]))?;
    let mut view = result.map_err(|e: dualtile_pipeline::PipelineError| {
        let errors = match e {
            dualtile_pipeline::PipelineError::Spec(errors) => with_form_fields(errors.0),
            dualtile_pipeline::PipelineError::Input { field, message, stage } => {
                vec![FieldError::new(form_field(&field), format!("{stage}: {message}"))]
            }
            other => vec![FieldError::new("", other.to_string())],
        };
        fail(StatusCode::UNPROCESSABLE_ENTITY, errors)
    })?;
    view.seconds = started.elapsed().as_secs_f64();
    view.token = hex_token();
    app.web.keep_preview(&view.token, &viewer.user.name, out);
    Ok((form.values, view))
}

fn hex_token() -> String {
    use rand::RngCore as _;
    let mut bytes = [0u8; 16];
    rand::rng().fill_bytes(&mut bytes);
    bytes.iter().fold(String::with_capacity(32), |mut hex, b| {
        use std::fmt::Write as _;
        let _ = write!(hex, "{b:02x}");
        hex
    })
}

async fn preview_or_suggest(
    app: Arc<App>,
    viewer: Viewer,
    fragment: bool,
    request: Request,
    suggest: bool,
) -> Response {
    let (values, status, view) = match run_preview(&app, &viewer, request, suggest).await {
        Ok((values, view)) => (values, StatusCode::OK, view),
        Err((values, status, errors)) => (values, status, PreviewView { errors, ..PreviewView::default() }),
    };
    let mut response = if fragment {
        pages::preview_section(&view).into_response()
    } else {
        pages::new_page(&viewer, &app, &values, &view.errors, Some(&view)).into_response()
    };
    *response.status_mut() = status;
    response
}

/// `POST /new/preview`: the tiling (and, for a panel, the pattern) only.
pub async fn preview(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Query(q): Query<FragmentQuery>,
    request: Request,
) -> Response {
    preview_or_suggest(app, viewer, q.fragment.is_some(), request, false).await
}

/// `POST /new/suggest`: the best partners for the first shape.
pub async fn suggest(
    State(app): State<Arc<App>>,
    viewer: Viewer,
    Query(q): Query<FragmentQuery>,
    request: Request,
) -> Response {
    preview_or_suggest(app, viewer, q.fragment.is_some(), request, true).await
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(pairs: &[(&str, &str)]) -> FormValues {
        FormValues {
            fields: pairs.iter().map(|(k, v)| ((*k).to_owned(), (*v).to_owned())).collect(),
            ..FormValues::default()
        }
    }

    #[test]
    fn the_form_becomes_the_spec_the_api_would_take() {
        let form = values(&[
            ("shape1", "camel"),
            ("shape2", "dog"),
            ("target", "panel"),
            ("width_mm", "80"),
            ("height_mm", "60"),
            ("profile", "prusa-mk3s"),
            ("material", "pla"),
            ("copies", "2"),
            ("print", "on"),
        ]);
        let JobSpec::Design(d) = spec_from(&form, false).unwrap() else { panic!("not a design") };
        assert_eq!(d.shapes, ["camel", "dog"]);
        assert_eq!(d.target.size_mm, Some([80.0, 60.0]));
        assert_eq!((d.copies, d.print, d.name.as_str()), (2, true, "camel and dog"));
    }

    #[test]
    fn field_errors_land_next_to_their_form_field() {
        let form = values(&[
            ("shape1", "camel"),
            ("shape2", "dog"),
            ("target", "panel"),
            ("width_mm", "-5"),
            ("height_mm", "60"),
            ("profile", "prusa-mk3s"),
            ("material", "pla"),
            ("copies", "1000"),
        ]);
        let errors = with_form_fields(spec_from(&form, false).unwrap_err());
        let fields: Vec<_> = errors.iter().map(|e| e.field.as_str()).collect();
        assert!(fields.contains(&"size") && fields.contains(&"copies"), "{errors:?}");
        let form = values(&[("shape1", "camel"), ("shape2", "upload"), ("width_mm", "x")]);
        let errors = spec_from(&form, false).unwrap_err();
        let fields: Vec<_> = errors.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(fields, ["shape2", "size"], "{errors:?}");
    }
}
