//! The dashboard's HTML, as maud templates: checked by the compiler and
//! escaped by default, so a job name or a message can never become markup.
use std::fmt::Write as _;

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use dualtile_pipeline::preview::Outline;
use dualtile_queue::{Job, JobState, User};
use maud::{DOCTYPE, Markup, PreEscaped, html};

use super::QueueData;
use super::design::{FormValues, PreviewView};
use super::files::{JobFiles, is_picture};
use super::session::{CSRF_FIELD, Viewer};
use crate::printer::{PrinterState, PrinterStatus};
use crate::server::App;

#[allow(clippy::needless_pass_by_value)] // maud's `html!` blocks are values; taking them by value reads best.
fn layout(viewer: Option<&Viewer>, title: &str, current: &str, body: Markup) -> Markup {
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                meta name="viewport" content="width=device-width, initial-scale=1";
                title { (title) " · dualtile" }
                link rel="stylesheet" href="/assets/style.css";
                script src="/assets/app.js" defer {}
            }
            body data-page=(current) {
                header.top {
                    a.brand href="/" { "dualtile" }
                    @if let Some(v) = viewer {
                        nav {
                            a href="/" aria-current=[(current == "queue").then_some("page")] { "Queue" }
                            a href="/new" aria-current=[(current == "new").then_some("page")] { "New design" }
                            a href="/printers" aria-current=[(current == "printers").then_some("page")] { "Printers" }
                            @if v.user.admin {
                                a href="/admin" aria-current=[(current == "admin").then_some("page")] { "Admin" }
                            }
                        }
                        form.signout method="post" action="/signout" {
                            input type="hidden" name=(CSRF_FIELD) value=(v.csrf);
                            span.who { (v.user.name) @if v.user.admin { " (admin)" } }
                            button type="submit" id="signout" { "Sign out" }
                        }
                    }
                }
                main { (body) }
            }
        }
    }
}

fn page(markup: Markup) -> Response {
    (
        [
            (axum::http::header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (axum::http::header::CACHE_CONTROL, "no-store"),
        ],
        markup.into_string(),
    )
        .into_response()
}

/// A page that only says something (an error, a refusal).
pub fn message_page(viewer: Option<&Viewer>, status: StatusCode, title: &str, message: &str) -> Response {
    let mut response = page(layout(
        viewer,
        title,
        "",
        html! {
            h1 { (title) }
            p.message.error role="alert" { (message) }
            p { a href="/" { "Back to the queue" } }
        },
    ));
    *response.status_mut() = status;
    response
}

pub fn signin_page(status: StatusCode, error: Option<&str>, open: bool) -> Response {
    let mut response = page(layout(
        None,
        "Sign in",
        "signin",
        html! {
            section.signin {
                h1 { "Sign in" }
                @if open {
                    p.note { "This daemon has no users yet: sign in with an empty key as the local admin. "
                        "Add users with " code { "dualtile users add NAME" } "." }
                } @else {
                    p.note { "Sign in with your API key (from " code { "dualtile users add" } " or your admin)." }
                }
                @if let Some(error) = error {
                    p.message.error #signin-error role="alert" { (error) }
                }
                form method="post" action="/signin" {
                    label for="key" { "API key" }
                    input #key type="password" name="key" autocomplete="off" spellcheck="false" autofocus;
                    button #signin type="submit" { "Sign in" }
                }
            }
        },
    ));
    *response.status_mut() = status;
    response
}

fn percent(p: f64) -> String {
    format!("{:.0}%", (p * 100.0).clamp(0.0, 100.0))
}

fn live(state: JobState) -> bool {
    !state.is_terminal()
}

/// One row of the queue table. Other members' jobs show who and where, not what.
fn row(viewer: &Viewer, job: &Job, thumb: bool, out: &mut String) {
    let mine = viewer.may_manage(job);
    let state = job.state.as_str();
    let _ = write!(out, r#"<tr id="job-{id}" data-job="{id}" data-state="{state}">"#, id = job.id);
    let markup = html! {
        td.id { @if mine { a href={"/jobs/" (job.id)} { (job.id) } } @else { (job.id) } }
        td.thumb { @if mine && thumb { img src={"/jobs/" (job.id) "/files/tiling.png"} alt="" loading="lazy" width="48" height="48"; } }
        td.name { @if mine { a href={"/jobs/" (job.id)} { (job.name) } } @else { span.muted { "—" } } }
        td.owner { (job.owner) }
        td { span class={"state state-" (state)} { (state) } }
        td.printer { (job.printer.as_deref().unwrap_or("")) }
        td.progress {
            progress max="1" value=(format!("{:.3}", job.progress)) {}
            span.stage { @if mine { (job.message.as_deref().unwrap_or("")) } " " (percent(job.progress)) }
            @if job.copies > 1 { span.copies { " copy " (job.copies_done.min(job.copies - 1) + 1) " of " (job.copies) } }
        }
        td.actions {
            @if mine {
                @if job.state == JobState::Held {
                    button.start type="submit" formaction={"/jobs/" (job.id) "/start"} data-action="start" title="an upload waiting for a person: put it in the queue" { "Start" }
                }
                @if live(job.state) {
                    button.cancel type="submit" formaction={"/jobs/" (job.id) "/cancel"} data-action="cancel" { "Cancel" }
                }
                @if matches!(job.state, JobState::Failed | JobState::Cancelled | JobState::Interrupted) {
                    button type="submit" formaction={"/jobs/" (job.id) "/retry"} data-action="retry" { "Retry" }
                }
                @if matches!(job.state, JobState::Queued | JobState::Ready) {
                    button type="submit" formaction={"/jobs/" (job.id) "/up"} title="raise the priority" { "↑" }
                    button type="submit" formaction={"/jobs/" (job.id) "/down"} title="lower the priority" { "↓" }
                    @if viewer.user.admin && job.state == JobState::Queued {
                        button type="submit" formaction={"/jobs/" (job.id) "/front"} title="before every waiting job" { "to front" }
                    }
                }
            }
        }
    };
    out.push_str(&markup.into_string());
    out.push_str("</tr>");
}

/// `GET /queue/rows/{id}`: one row, for live updates.
pub fn queue_row(viewer: &Viewer, job: &Job, thumb: bool) -> Response {
    let mut out = String::with_capacity(1024);
    row(viewer, job, thumb, &mut out);
    page(PreEscaped(out))
}

/// The queue table's rows, written straight into one string: with a
/// thousand jobs this is the page's cost.
pub fn queue_rows(viewer: &Viewer, data: &QueueData) -> String {
    let mut out = String::with_capacity(data.jobs.len() * 900);
    for job in &data.jobs {
        row(viewer, job, data.thumbs.contains(&job.id), &mut out);
    }
    out
}

pub fn queue_markup(viewer: &Viewer, data: &QueueData) -> Markup {
    let rows = queue_rows(viewer, data);
    let active = data.jobs.iter().filter(|j| live(j.state)).count();
    layout(
        Some(viewer),
        "Queue",
        "queue",
        html! {
            div.heading {
                h1 { "Queue" }
                span.muted { (data.jobs.len()) " jobs, " (active) " waiting or running" }
                @if data.paused { span.badge.paused #paused { "paused" } }
                @if viewer.user.admin {
                    form method="post" action={"/queue/" (if data.paused { "resume" } else { "pause" })} {
                        input type="hidden" name=(CSRF_FIELD) value=(viewer.csrf);
                        button type="submit" #queue-toggle { (if data.paused { "Resume the queue" } else { "Pause the queue" }) }
                    }
                }
                a.button href="/new" { "New design" }
            }
            form #queue-form method="post" action="/" data-live="queue" {
                input type="hidden" name=(CSRF_FIELD) value=(viewer.csrf);
                table #queue {
                    thead { tr { th { "#" } th {} th { "Job" } th { "Owner" } th { "State" } th { "Printer" } th { "Progress" } th {} } }
                    tbody { (PreEscaped(rows)) }
                }
            }
            @if data.jobs.is_empty() { p.muted #empty { "No jobs yet. " a href="/new" { "Make a design" } "." } }
        },
    )
}

pub fn queue_page(viewer: &Viewer, data: &QueueData) -> Response {
    page(queue_markup(viewer, data))
}

fn when(ms: i64) -> String {
    let secs = ms / 1000;
    let (h, m, s) = ((secs / 3600) % 24, (secs / 60) % 60, secs % 60);
    let days = secs / 86_400;
    // Civil date from days since 1970 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year}-{month:02}-{d:02} {h:02}:{m:02}:{s:02} UTC")
}

/// An outline as a small inline SVG drawn by us (never a member's SVG).
pub fn outline_svg(outline: &Outline, size: u32) -> Markup {
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for [x, y] in &outline.points {
        x0 = x0.min(*x);
        y0 = y0.min(*y);
        x1 = x1.max(*x);
        y1 = y1.max(*y);
    }
    let span = (x1 - x0).max(y1 - y0).max(1e-9);
    let step = (outline.points.len() / 96).max(1);
    let mut points = String::new();
    for [x, y] in outline.points.iter().step_by(step) {
        // y up in the shape, y down in SVG.
        let _ = write!(points, "{:.1},{:.1} ", (x - x0) / span * 100.0, (y1 - y) / span * 100.0);
    }
    html! {
        svg.outline xmlns="http://www.w3.org/2000/svg" viewBox="-4 -4 108 108" width=(size) height=(size) role="img" aria-label=(outline.name) {
            polygon points=(points) fill="#1f4e5f" stroke="#0d2a33" stroke-width="1.5" {}
        }
    }
}

fn job_actions(viewer: &Viewer, job: &Job) -> Markup {
    html! {
        form.actions method="post" action={"/jobs/" (job.id) "/cancel"} {
            input type="hidden" name=(CSRF_FIELD) value=(viewer.csrf);
            input type="hidden" name="back" value="job";
            @if job.state == JobState::Held {
                button.start type="submit" #start formaction={"/jobs/" (job.id) "/start"} { "Start" }
                span.muted { " held: uploaded without “print”, it waits for a person to start it" }
            }
            @if live(job.state) { button.cancel type="submit" #cancel { "Cancel" } }
            @if matches!(job.state, JobState::Failed | JobState::Cancelled | JobState::Interrupted) {
                button type="submit" #retry formaction={"/jobs/" (job.id) "/retry"} { "Retry" }
            }
            @if matches!(job.state, JobState::Queued | JobState::Ready) {
                button type="submit" formaction={"/jobs/" (job.id) "/up"} { "Raise priority" }
                button type="submit" formaction={"/jobs/" (job.id) "/down"} { "Lower priority" }
            }
        }
    }
}

fn fmt_seconds(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    if s >= 3600 { format!("{}h {}m", s / 3600, (s / 60) % 60) } else { format!("{}m {}s", s / 60, s % 60) }
}

/// The part of the job page that live updates replace.
pub fn job_body_markup(viewer: &Viewer, d: &JobFiles) -> Markup {
    let job = &d.job;
    let state = job.state.as_str();
    let pictures: Vec<&String> =
        d.artifacts.iter().filter(|a| is_picture(a) && !a.to_ascii_lowercase().ends_with(".svg")).collect();
    html! {
        div #job-body data-job=(job.id) data-state=(state) {
            div.heading {
                h1 { "Job " (job.id) ": " (job.name) }
                span #job-state class={"state state-" (state)} { (state) }
            }
            dl.facts {
                dt { "Owner" } dd { (job.owner) }
                dt { "Kind" } dd { (job.kind) }
                dt { "Printer" } dd { (job.printer.as_deref().unwrap_or("—")) }
                dt { "Copies" } dd { (job.copies_done) " of " (job.copies) " printed" }
                dt { "Progress" } dd.progress {
                    progress max="1" value=(format!("{:.3}", job.progress)) {}
                    span.stage { (job.message.as_deref().unwrap_or("")) " " (percent(job.progress)) }
                }
                @if let Some(meta) = &d.gcode {
                    @if let Some(t) = &meta.time { dt { "Print time" } dd #print-time { (t) } }
                    @if let Some(g) = meta.filament_g { dt { "Filament" } dd #filament { (format!("{g:.1} g")) @if let Some(mm) = meta.filament_mm { (format!(" ({:.2} m)", mm / 1000.0)) } } }
                }
            }
            (job_actions(viewer, job))
            @if !d.shapes.is_empty() {
                h2 { "Shapes" }
                div.shapes {
                    @for (i, s) in d.shapes.iter().enumerate() {
                        figure {
                            @match s {
                                Ok(o) => { (outline_svg(o, 96)) figcaption { (if i == 0 { "solid: " } else { "hollow: " }) (o.name) } }
                                Err(e) => { figcaption.error { (e) } }
                            }
                        }
                    }
                }
            }
            @if !pictures.is_empty() || d.gcode.as_ref().is_some_and(|m| m.thumbnail.is_some()) {
                h2 { "Pictures" }
                div.pictures {
                    @for name in &pictures {
                        figure {
                            a href={"/jobs/" (job.id) "/files/" (name)} { img src={"/jobs/" (job.id) "/files/" (name)} alt=(name) loading="lazy"; }
                            figcaption { (name) }
                        }
                    }
                    @if d.gcode.as_ref().is_some_and(|m| m.thumbnail.is_some()) {
                        figure {
                            img src={"/jobs/" (job.id) "/gcode-thumbnail.png"} alt="G-code thumbnail";
                            figcaption { "G-code thumbnail" }
                        }
                    }
                }
            }
            @if let Some(r) = &d.report {
                h2 { "Report" }
                dl.facts #report {
                    @if let Some(t) = &r.tiling {
                        dt { "Tiling" } dd { (t.primary) " + " (t.secondary) @if t.suggested { " (suggested)" } ", rule " (t.rule) }
                        dt { "Fidelity φ" } dd.fidelity { "solid " (format!("{:.3}", t.fidelity_solid)) ", hollow " (format!("{:.3}", t.fidelity_hollow)) " (lower is closer)" }
                        dt { "Energy" } dd { (format!("{:.4}", t.energy)) }
                    }
                    @if let Some(p) = &r.print {
                        dt { "Layers" } dd { (p.layers) }
                        dt { "Estimated" } dd { (fmt_seconds(p.time_s)) ", " (format!("{:.1} g, {:.2} m", p.filament_g, p.filament_mm / 1000.0)) }
                        dt { "Size" } dd { (format!("{:.1} × {:.1} × {:.1} mm", p.size_mm[0], p.size_mm[1], p.size_mm[2])) }
                    }
                    @if let Some(l) = &r.laser {
                        dt { "Laser" } dd { (l.pieces) " pieces, " (l.bridges) " bridges, " (format!("{:.0} mm cut, {}", l.cut_length_mm, fmt_seconds(l.time_s))) }
                    }
                    @if let Some(s) = &r.shell {
                        dt { "Shell" } dd { (s.tiles_cut) " tiles cut, " (format!("{:.1} cm³, wall ≥ {:.2} mm", s.volume_cm3, s.min_wall_mm)) }
                    }
                    @if let Some(f) = &r.fem {
                        dt { "Strength" } dd { "safety factor " (format!("{:.2}", f.safety_factor)) " (needs " (format!("{:.2}", f.required_safety_factor)) ") " (if f.passes { "passes" } else { "FAILS" }) }
                    }
                    @for s in &r.stages { dt { (s.stage.as_str()) } dd { (format!("{:.2} s", s.seconds)) } }
                }
            }
            h2 { "History" }
            ol #history {
                @for h in &d.history {
                    li data-state=(h.state.as_str()) { span class={"state state-" (h.state.as_str())} { (h.state.as_str()) } " " span.muted { (when(h.at_ms)) } @if let Some(m) = &h.message { " — " (m) } }
                }
            }
            @if !d.artifacts.is_empty() || !d.uploads.is_empty() {
                h2 { "Downloads" }
                ul.downloads {
                    @for name in &d.artifacts { li { a href={"/jobs/" (job.id) "/files/" (name)} download { (name) } } }
                    @for name in &d.uploads { li { a href={"/jobs/" (job.id) "/files/" (name)} download { (name) } " (uploaded)" } }
                }
            }
        }
    }
}

pub fn job_body(viewer: &Viewer, d: &JobFiles) -> Response {
    page(job_body_markup(viewer, d))
}

pub fn job_page(viewer: &Viewer, d: &JobFiles) -> Response {
    page(layout(
        Some(viewer),
        &format!("Job {}", d.job.id),
        "job",
        html! { div data-live="job" { (job_body_markup(viewer, d)) } },
    ))
}

fn field_error(errors: &[dualtile_queue::FieldError], field: &str) -> Markup {
    let messages: Vec<&str> = errors.iter().filter(|e| e.field == field).map(|e| e.message.as_str()).collect();
    html! { span.field-error data-for=(field) role="alert" { (messages.join("; ")) } }
}

fn target_fits(target: &str, printer_kind: &str) -> bool {
    match target {
        "laser" => printer_kind == "laser",
        "panel" | "shell" => printer_kind == "fdm" || printer_kind == "sla",
        _ => true,
    }
}

fn material_fits(printer_kind: &str, material_kind: &str) -> bool {
    matches!((printer_kind, material_kind), ("fdm", "filament") | ("sla", "resin") | ("laser", "sheet"))
}

pub fn new_page(
    viewer: &Viewer,
    app: &App,
    values: &FormValues,
    errors: &[dualtile_queue::FieldError],
    preview: Option<&PreviewView>,
) -> Response {
    let target = values.or("target", "panel");
    let profile = values.or("profile", "prusa-mk3s");
    let profile_kind = app.profiles.printer(profile).map_or("fdm", |p| p.profile.kind());
    let material = values.or("material", "pla");
    let general: Vec<&str> = errors.iter().filter(|e| e.field.is_empty()).map(|e| e.message.as_str()).collect();
    let had_files = !values.files.is_empty() && !errors.is_empty();
    let radio = |group: &str, value: &str| values.get(group) == value;
    page(layout(
        Some(viewer),
        "New design",
        "new",
        html! {
            h1 { "New design" }
            @if !general.is_empty() { p.message.error #form-error role="alert" { (general.join(" ")) } }
            @if had_files { p.message.note { "Choose your uploaded files again: a browser does not keep them when the form comes back." } }
            form #design-form method="post" action="/new" enctype="multipart/form-data" {
                input type="hidden" name=(CSRF_FIELD) value=(viewer.csrf);
                fieldset.shape-picker {
                    legend { "Shapes: the first makes the solid tiles, the second the hollow ones" }
                    (field_error(errors, "shape1"))
                    (field_error(errors, "shape2"))
                    div.library {
                        @for o in app.web.library() {
                            div.shape {
                                (outline_svg(o, 64))
                                span.shape-name { (o.name) }
                                label { input type="radio" name="shape1" value=(o.name) id={"s1-" (o.name)} checked[radio("shape1", &o.name)]; " 1st" }
                                label { input type="radio" name="shape2" value=(o.name) id={"s2-" (o.name)} checked[radio("shape2", &o.name)]; " 2nd" }
                            }
                        }
                    }
                    div.uploads {
                        label { input type="radio" name="shape1" value="upload" checked[radio("shape1", "upload")]; " 1st: upload " }
                        input type="file" name="shape1_file" accept=".svg,.png,.json,image/svg+xml,image/png,application/json";
                        (field_error(errors, "shape1_file"))
                        label { input type="radio" name="shape2" value="upload" checked[radio("shape2", "upload")]; " 2nd: upload " }
                        input type="file" name="shape2_file" accept=".svg,.png,.json,image/svg+xml,image/png,application/json";
                        (field_error(errors, "shape2_file"))
                        label { input type="radio" name="shape2" value="suggest" id="s2-suggest" checked[radio("shape2", "suggest")]; " 2nd: suggest a partner when computing" }
                        button type="submit" #suggest-button formaction="/new/suggest" formnovalidate { "Suggest partners for the 1st shape" }
                    }
                }
                fieldset {
                    legend { "Target" }
                    @for (value, label) in [("panel", "Flat panel"), ("laser", "Laser-cut sheet"), ("shell", "Shell")] {
                        label { input type="radio" name="target" value=(value) checked[target == value]; " " (label) }
                    }
                    (field_error(errors, "target"))
                    div.sizes data-for-target="panel laser" {
                        label { "Width (mm) " input #width_mm type="number" name="width_mm" step="any" value=(values.or("width_mm", "150")); }
                        label { "Height (mm) " input #height_mm type="number" name="height_mm" step="any" value=(values.or("height_mm", "100")); }
                        (field_error(errors, "size"))
                        label { "Tiling scale " input #scale type="number" name="scale" step="any" min="0.05" value=(values.or("scale", "0.5")); }
                        span.muted { " library shapes are about 100 mm across; 0.5 fits several whole tiles in a 150 × 100 mm panel" }
                        (field_error(errors, "scale"))
                    }
                    div.shell data-for-target="shell" {
                        label { input type="radio" name="shell_on" value="primitive" checked[values.get("shell_on") != "model"]; " on a " }
                        select name="primitive" {
                            @for p in ["sphere", "cylinder", "bowl", "vase"] { option value=(p) selected[values.get("primitive") == p] { (p) } }
                        }
                        label { " size " input type="text" name="primitive_size" value=(values.or("primitive_size", "100")) placeholder="100 or 80x120"; }
                        (field_error(errors, "primitive"))
                        label { input type="radio" name="shell_on" value="model" checked[values.get("shell_on") == "model"]; " on my model " }
                        input type="file" name="model_file" accept=".stl,.obj,.3mf";
                        (field_error(errors, "model_file"))
                    }
                }
                fieldset {
                    legend { "Machine" }
                    label { "Profile " select #profile name="profile" {
                        @for p in app.profiles.printers() {
                            option value=(p.name) data-kind=(p.profile.kind()) selected[p.name == profile] disabled[!target_fits(target, p.profile.kind())] { (p.profile.display_name()) " (" (p.name) ")" }
                        }
                    } }
                    (field_error(errors, "profile"))
                    label { "Material " select #material name="material" {
                        @for m in app.profiles.materials() {
                            option value=(m.name) data-kind=(m.profile.kind()) selected[m.name == material] disabled[!material_fits(profile_kind, m.profile.kind())] { (m.profile.display_name()) " (" (m.name) ")" }
                        }
                    } }
                    (field_error(errors, "material"))
                    label { "Copies " input #copies type="number" name="copies" min="1" max=(dualtile_pipeline::spec::MAX_COPIES) value=(values.or("copies", "1")); }
                    (field_error(errors, "copies"))
                    label { input #print type="checkbox" name="print" checked[values.checked("print") || values.fields.is_empty()]; " print when ready" }
                    (field_error(errors, "print"))
                    label { "Printer " select name="printer" {
                        option value="" { "any that fits" }
                        @for name in app.shared.printers.keys() { option value=(name) selected[values.get("printer") == name] { (name) } }
                    } }
                    (field_error(errors, "printer"))
                    label { "Name " input #name type="text" name="name" maxlength="120" value=(values.get("name")) placeholder="camel and dog"; }
                    (field_error(errors, "name"))
                }
                div.buttons {
                    button type="submit" #preview-button formaction="/new/preview" { "Preview" }
                    button type="submit" #submit-button { "Submit job" }
                }
            }
            @match preview { Some(p) => (preview_markup(p)), None => section #preview {} }
        },
    ))
}

fn preview_markup(view: &PreviewView) -> Markup {
    html! {
        section #preview data-ok=(view.errors.is_empty()) {
            @if !view.errors.is_empty() {
                h2 { "Cannot preview" }
                ul.errors {
                    @for e in &view.errors { li data-field=(e.field) { @if !e.field.is_empty() { b { (e.field) ": " } } (e.message) } }
                }
            } @else {
                h2 { "Preview" span.muted { (format!(" computed in {:.1} s", view.seconds)) } }
                @if let Some(t) = &view.tiling {
                    p #fidelity { (t.primary) " + " (t.secondary) @if t.suggested { " (suggested)" } ", rule " (t.rule) ": fidelity φ solid "
                        b { (format!("{:.3}", t.fidelity_solid)) } ", hollow " b { (format!("{:.3}", t.fidelity_hollow)) } " (lower is closer)" }
                }
                div.pictures {
                    @for (i, (file, caption)) in view.pictures.iter().enumerate() {
                        figure {
                            img.preview src={"/previews/" (view.token) "/" (file)} alt=(caption);
                            figcaption {
                                (caption)
                                @if let Some((name, energy, solid, hollow, rule)) = view.partners.get(i) {
                                    (format!(": energy {energy:.4}, φ {solid:.3} / {hollow:.3}, {rule} "))
                                    label.use-partner for={"s2-" (name)} { "use " (name) }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

pub fn preview_section(view: &PreviewView) -> Response {
    page(preview_markup(view))
}

/// A printer's name and why it cannot take a job (`None`: it can).
pub type Fit = (String, Option<String>);

/// The printers page's data.
#[derive(Debug)]
pub struct PrintersData {
    pub printers: Vec<PrinterStatus>,
    /// Waiting jobs and, per printer, why it cannot take the job (`None`: it can).
    pub fit: Vec<(Job, Vec<Fit>)>,
    pub jobs: std::collections::HashMap<i64, Job>,
}

impl PrintersData {
    pub async fn load(app: &std::sync::Arc<App>) -> Result<Self, dualtile_queue::StoreError> {
        let printers: Vec<PrinterStatus> =
            app.shared.printers.values().map(crate::printer::PrinterHandle::status).collect();
        let waiting = app
            .shared
            .db(|s| {
                let mut jobs = Vec::new();
                for state in [JobState::Ready, JobState::Queued] {
                    let filter =
                        dualtile_queue::JobFilter { state: Some(state), limit: Some(50), ..Default::default() };
                    jobs.extend(s.list(&filter)?);
                }
                Ok(jobs)
            })
            .await?;
        let mut fit = Vec::new();
        for job in waiting {
            let reasons = crate::scheduler::fits(&app.shared, &job).await;
            fit.push((job, reasons));
        }
        let ids: Vec<i64> = printers.iter().filter_map(|p| p.job).collect();
        let jobs =
            app.shared.db(move |s| Ok(ids.iter().filter_map(|id| s.get(*id).ok().map(|j| (*id, j))).collect())).await?;
        Ok(Self { printers, fit, jobs })
    }
}

fn printer_actions(viewer: &Viewer, p: &PrinterStatus, job: Option<&Job>) -> Markup {
    let allowed = viewer.user.admin || job.is_some_and(|j| viewer.may_manage(j));
    html! {
        @if allowed {
            @match p.state {
                PrinterState::Printing => {
                    button type="submit" formaction={"/printers/" (p.name) "/pause"} { "Pause" }
                    button.cancel type="submit" formaction={"/printers/" (p.name) "/cancel"} { "Cancel print" }
                }
                PrinterState::Paused => {
                    button type="submit" formaction={"/printers/" (p.name) "/resume"} { "Resume" }
                    button.cancel type="submit" formaction={"/printers/" (p.name) "/cancel"} { "Cancel print" }
                }
                PrinterState::AwaitingClear => {
                    button type="submit" formaction={"/printers/" (p.name) "/clear"} { "Bed is clear" }
                }
                _ => {}
            }
        }
    }
}

pub fn printers_body_markup(viewer: &Viewer, d: &PrintersData) -> Markup {
    html! {
        div #printers-body {
            form method="post" action="/printers" {
                input type="hidden" name=(CSRF_FIELD) value=(viewer.csrf);
                table #printers {
                    thead { tr { th { "Printer" } th { "Profile" } th { "State" } th { "Nozzle" } th { "Bed" } th { "Job" } th { "Progress" } th {} } }
                    tbody {
                        @for p in &d.printers {
                            @let job = p.job.and_then(|id| d.jobs.get(&id));
                            tr id={"printer-" (p.name)} data-state=(format!("{:?}", p.state)) {
                                td { b { (p.name) } br; span.muted { (p.port) } }
                                td { (p.profile) @if let Some(m) = &p.material { br; span.muted { (m) " loaded" } } }
                                td { span class={"pstate pstate-" (format!("{:?}", p.state).to_lowercase())} { (format!("{:?}", p.state).to_lowercase().replace("awaitingclear", "awaiting clear")) }
                                     @if let Some(m) = &p.message { br; span.muted { (m) } } }
                                td { (format!("{:.0} / {:.0} °C", p.temperatures.nozzle_c, p.temperatures.nozzle_target_c)) }
                                td { (format!("{:.0} / {:.0} °C", p.temperatures.bed_c, p.temperatures.bed_target_c)) }
                                td { @match job {
                                    Some(j) if viewer.may_manage(j) => a href={"/jobs/" (j.id)} { (j.id) ": " (j.name) },
                                    Some(j) => { (j.id) " (" (j.owner) ")" },
                                    None => span.muted { "—" },
                                } }
                                td { @if p.job.is_some() { progress max="1" value=(format!("{:.3}", p.progress)) {} " " (percent(p.progress)) } }
                                td.actions { (printer_actions(viewer, p, job)) }
                            }
                        }
                    }
                }
            }
            h2 { "Which printer can take which waiting job" }
            @if d.fit.is_empty() { p.muted { "No job is waiting." } } @else {
                table #fit {
                    thead { tr { th { "Job" } @for p in &d.printers { th { (p.name) } } } }
                    tbody {
                        @for (job, reasons) in &d.fit {
                            tr {
                                td { @if viewer.may_manage(job) { a href={"/jobs/" (job.id)} { (job.id) ": " (job.name) } } @else { (job.id) " (" (job.owner) ")" } br; span class={"state state-" (job.state.as_str())} { (job.state.as_str()) } }
                                @for (_, why) in reasons {
                                    @match why { None => td.fits { "can take it" }, Some(why) => td.nofit { (why) } }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

pub fn printers_body(viewer: &Viewer, d: &PrintersData) -> Response {
    page(printers_body_markup(viewer, d))
}

pub fn printers_page(viewer: &Viewer, d: &PrintersData) -> Response {
    page(layout(
        Some(viewer),
        "Printers",
        "printers",
        html! { h1 { "Printers" } div data-live="printers" { (printers_body_markup(viewer, d)) } },
    ))
}

pub fn admin_page(
    viewer: &Viewer,
    app: &App,
    users: &[User],
    new_key: Option<(&str, &str)>,
    error: Option<&str>,
) -> Markup {
    html! {
        (layout(Some(viewer), "Admin", "admin", html! {
            h1 { "Admin" }
            h2 { "Users" }
            @if let Some((name, key)) = new_key {
                div.message.note #new-key role="status" {
                    p { "Added " b { (name) } ". Their key is shown only now; give it to them:" }
                    p { code #key-once { (key) } }
                }
            }
            @if let Some(e) = error { p.message.error role="alert" #admin-error { (e) } }
            form method="post" action="/admin/users" {
                input type="hidden" name=(CSRF_FIELD) value=(viewer.csrf);
                table #users {
                    thead { tr { th { "Name" } th { "Role" } th {} } }
                    tbody {
                        @for u in users {
                            tr { td { (u.name) } td { (if u.admin { "admin" } else { "member" }) }
                                 td { @if u.name != viewer.user.name { button.cancel type="submit" formaction={"/admin/users/" (u.name) "/revoke"} { "Revoke" } } } }
                        }
                    }
                }
                p.add {
                    label { "New user " input type="text" name="name" maxlength="32" pattern="[A-Za-z0-9][A-Za-z0-9._-]*"; }
                    label { input type="checkbox" name="admin"; " admin" }
                    button type="submit" #add-user { "Add user" }
                }
            }
            p.muted { "Users from the configuration file are made again at the daemon's next start." }
            h2 { "Printers from the configuration" }
            table #config-printers {
                thead { tr { th { "Name" } th { "Profile" } th { "Port" } th { "Material" } th { "Build volume" } } }
                tbody {
                    @for p in app.shared.printers.values().map(crate::printer::PrinterHandle::status) {
                        tr { td { (p.name) } td { (p.profile) } td { (p.port) } td { (p.material.as_deref().unwrap_or("any")) }
                             td { (format!("{:.0} × {:.0} × {:.0} mm", p.bed_mm[0], p.bed_mm[1], p.bed_mm[2])) } }
                    }
                }
            }
        }))
    }
}
