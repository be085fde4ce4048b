//! The dashboard over real HTTP: sessions and their cookie, CSRF, what a
//! member may see, files with their types and ranges, uploads that are
//! refused whole, and an uploaded SVG that stays inert.
mod common;

use std::sync::Arc;

use common::{Daemon, gcode, sim, state};
use dualtile_api::pipeline::{DesignOutput, PRINT_GCODE, Pipeline, RunContext};
use dualtile_pipeline::{Progress, Stage};
use dualtile_queue::DesignSpec;
use reqwest::header::{CONTENT_DISPOSITION, CONTENT_SECURITY_POLICY, CONTENT_TYPE, SET_COOKIE};
use reqwest::multipart::{Form, Part};
use tokio_stream::StreamExt as _;

/// A stand-in pipeline: writes a real PNG, a report and a short G-code
/// with the comments slicers write, so the files' handling is tested apart
/// from the slicer's speed.
#[derive(Debug)]
struct Files;

/// The smallest PNG: one transparent pixel.
const PNG: &[u8] = &[
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00,
    0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x06, 0x00, 0x00, 0x00, 0x1f, 0x15, 0xc4, 0x89, 0x00, 0x00, 0x00, 0x0d, 0x49,
    0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x00, 0x01, 0x00, 0x00, 0x05, 0x00, 0x01, 0x0d, 0x0a, 0x2d, 0xb4, 0x00, 0x00,
    0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
];

impl Pipeline for Files {
    fn run(&self, spec: &DesignSpec, ctx: &RunContext<'_>) -> Result<DesignOutput, String> {
        (ctx.progress)(Progress { stage: Stage::Tiling, fraction: 0.5, overall: 0.2 });
        let write = |name: &str, bytes: &[u8]| std::fs::write(ctx.job_dir.join(name), bytes).map_err(|e| e.to_string());
        write("tiling.png", PNG)?;
        write("tiling.svg", b"<svg xmlns=\"http://www.w3.org/2000/svg\"/>")?;
        write("report.json", format!("{{\"name\": \"{}\"}}", spec.name).as_bytes())?;
        // PrusaSlicer's thumbnail block: base64 of a PNG in comment lines.
        let thumb = base64::Engine::encode(&base64::engine::general_purpose::STANDARD, PNG);
        let text = format!(
            "; thumbnail begin 1x1 {}\n; {thumb}\n; thumbnail end\n\
             ; filament used [g] = 2.50\n; estimated printing time (normal mode) = 3m 4s\n{}",
            thumb.len(),
            gcode(20)
        );
        write(PRINT_GCODE, text.as_bytes())?;
        Ok(DesignOutput {
            artifacts: vec!["tiling.png".into(), "tiling.svg".into(), "report.json".into(), PRINT_GCODE.into()],
            summary: "test files".into(),
            print_size_mm: Some([10.0, 10.0, 1.0]),
        })
    }
}

struct Keys {
    root: String,
    ann: String,
    bob: String,
}

async fn daemon(pipeline: Arc<dyn Pipeline>, max_upload: Option<usize>) -> (Daemon, Keys) {
    let mut keys = Vec::new();
    let daemon = Daemon::start_configured(
        vec![sim("sim", 0)],
        pipeline,
        |data| {
            let store = dualtile_queue::Store::open_shared(data).unwrap();
            for (name, admin) in [("root", true), ("ann", false), ("bob", false)] {
                keys.push(store.add_user(name, admin).unwrap().secret);
            }
        },
        |options| {
            if let Some(max) = max_upload {
                options.max_upload_bytes = max;
            }
        },
    )
    .await;
    let keys = Keys { root: keys[0].clone(), ann: keys[1].clone(), bob: keys[2].clone() };
    (daemon, keys)
}

/// A client that does not follow redirects (to see them) and keeps no cookies (the tests send them).
fn client() -> reqwest::Client {
    reqwest::Client::builder().redirect(reqwest::redirect::Policy::none()).build().unwrap()
}

/// A signed-in browser, as far as HTTP goes.
struct Session {
    cookie: String,
    csrf: String,
}

async fn sign_in(daemon: &Daemon, key: &str) -> Session {
    let http = client();
    let response = http.post(daemon.url("/signin")).form(&[("key", key)]).send().await.unwrap();
    assert_eq!(response.status(), 303);
    let set = response.headers()[SET_COOKIE].to_str().unwrap().to_owned();
    let cookie = set.split(';').next().unwrap().to_owned();
    let page = http.get(daemon.url("/")).header("cookie", &cookie).send().await.unwrap().text().await.unwrap();
    Session { csrf: csrf_of(&page), cookie }
}

fn csrf_of(page: &str) -> String {
    let at = page.find(r#"name="csrf" value=""#).expect("a CSRF field in the page") + r#"name="csrf" value=""#.len();
    page[at..].split('"').next().unwrap().to_owned()
}

impl Session {
    async fn get(&self, daemon: &Daemon, path: &str) -> reqwest::Response {
        client().get(daemon.url(path)).header("cookie", &self.cookie).send().await.unwrap()
    }

    async fn page(&self, daemon: &Daemon, path: &str) -> (u16, String) {
        let response = self.get(daemon, path).await;
        (response.status().as_u16(), response.text().await.unwrap())
    }

    async fn post(&self, daemon: &Daemon, path: &str, fields: &[(&str, &str)]) -> (u16, String) {
        let response =
            client().post(daemon.url(path)).header("cookie", &self.cookie).form(fields).send().await.unwrap();
        (response.status().as_u16(), response.text().await.unwrap())
    }

    async fn post_form(&self, daemon: &Daemon, path: &str, form: Form) -> (u16, String) {
        let response =
            client().post(daemon.url(path)).header("cookie", &self.cookie).multipart(form).send().await.unwrap();
        (response.status().as_u16(), response.text().await.unwrap())
    }
}

fn design_form(csrf: &str, fields: &[(&str, &str)]) -> Form {
    let mut form = Form::new().text("csrf", csrf.to_owned());
    let defaults = [
        ("shape1", "camel"),
        ("shape2", "dog"),
        ("target", "panel"),
        ("width_mm", "80"),
        ("height_mm", "60"),
        ("profile", "prusa-mk3s"),
        ("material", "pla"),
        ("copies", "1"),
        ("print", "on"),
    ];
    for (name, value) in defaults {
        let value = fields.iter().find(|(n, _)| *n == name).map_or(value, |(_, v)| *v);
        form = form.text(name, value.to_owned());
    }
    for (name, value) in fields.iter().filter(|(n, _)| !defaults.iter().any(|(d, _)| d == n)) {
        form = form.text((*name).to_owned(), (*value).to_owned());
    }
    form
}

fn file(name: &str, bytes: &[u8], mime: &str) -> Part {
    Part::bytes(bytes.to_vec()).file_name(name.to_owned()).mime_str(mime).unwrap()
}

/// The text of the field error shown next to form field `field`.
fn field_error<'a>(page: &'a str, field: &str) -> &'a str {
    let marker = format!(r#"data-for="{field}""#);
    let at = page.find(&marker).unwrap_or_else(|| panic!("no error slot for {field}")) + marker.len();
    let rest = &page[at..];
    let start = rest.find('>').unwrap() + 1;
    &rest[start..start + rest[start..].find("</span>").unwrap()]
}

fn nothing_stored(daemon: &Daemon) {
    let incoming = daemon.data.path().join("incoming");
    let left: Vec<_> = std::fs::read_dir(&incoming).map(|d| d.filter_map(Result::ok).collect()).unwrap_or_default();
    assert!(left.is_empty(), "uploads left in {}: {left:?}", incoming.display());
    let jobs = daemon.data.path().join("jobs");
    let dirs: Vec<_> = std::fs::read_dir(&jobs).map(|d| d.filter_map(Result::ok).collect()).unwrap_or_default();
    assert!(dirs.is_empty(), "job folders in {}: {dirs:?}", jobs.display());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn signing_in_sets_a_strict_http_only_cookie_and_signing_out_ends_the_session() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let http = client();
    // No session: the pages send you to sign in.
    let response = http.get(daemon.url("/")).send().await.unwrap();
    assert_eq!((response.status().as_u16(), response.headers()["location"].to_str().unwrap()), (303, "/signin"));
    let response = http.get(daemon.url("/signin")).send().await.unwrap();
    let csp = response.headers()[CONTENT_SECURITY_POLICY].to_str().unwrap().to_owned();
    assert!(csp.contains("script-src 'self'") && csp.contains("frame-ancestors 'none'"), "{csp}");

    // A wrong key is answered on the page.
    let response = http.post(daemon.url("/signin")).form(&[("key", "dtk_wrong")]).send().await.unwrap();
    assert_eq!(response.status(), 401);
    assert!(response.headers().get(SET_COOKIE).is_none());
    assert!(response.text().await.unwrap().contains("That key is not valid"));

    let response = http.post(daemon.url("/signin")).form(&[("key", keys.ann.as_str())]).send().await.unwrap();
    assert_eq!(response.status(), 303);
    let set = response.headers()[SET_COOKIE].to_str().unwrap().to_owned();
    for flag in ["HttpOnly", "SameSite=Strict", "Path=/", "Max-Age=43200"] {
        assert!(set.contains(flag), "{flag} missing from {set}");
    }
    assert!(!set.contains("Secure"), "not behind TLS by default: {set}");
    assert!(!set.contains(&keys.ann), "the key is not the cookie");
    assert!(!response.headers()["location"].to_str().unwrap().contains("dtk_"));
    let cookie = set.split(';').next().unwrap().to_owned();

    // The page knows who you are and never shows the key.
    let page = http.get(daemon.url("/")).header("cookie", &cookie).send().await.unwrap().text().await.unwrap();
    assert!(page.contains("ann") && !page.contains(&keys.ann), "the key is in the page");
    // The JSON API takes the session for reading, as the page's script does.
    let response = http.get(daemon.url("/api/jobs")).header("cookie", &cookie).send().await.unwrap();
    assert_eq!(response.status(), 200);

    let session = Session { csrf: csrf_of(&page), cookie: cookie.clone() };
    // Signing out needs the token too.
    assert_eq!(session.post(&daemon, "/signout", &[]).await.0, 403);
    let response = client()
        .post(daemon.url("/signout"))
        .header("cookie", &cookie)
        .form(&[("csrf", session.csrf.as_str())])
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 303);
    assert!(response.headers()[SET_COOKIE].to_str().unwrap().contains("Max-Age=0"));
    // The old cookie is dead for the API and the pages.
    let response = http.get(daemon.url("/api/jobs")).header("cookie", &cookie).send().await.unwrap();
    assert_eq!(response.status(), 401);
    let response = http.get(daemon.url("/")).header("cookie", &cookie).send().await.unwrap();
    assert_eq!(response.status(), 401);
    assert!(response.text().await.unwrap().contains("Your session has ended"));
    // Keys keep working as before.
    assert_eq!(daemon.get("/api/jobs", Some(&keys.root)).await.0, 200);
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_survives_a_restart_of_the_daemon() {
    let data = tempfile::tempdir().unwrap();
    let key = dualtile_queue::Store::open_shared(data.path()).unwrap().add_user("ann", false).unwrap().secret;
    let start = || dualtile_api::start(common::options(data.path(), vec![sim("sim", 0)]), Arc::new(Files));
    let running = start().await.unwrap();
    let base = format!("http://{}", running.addr);
    let response = client().post(format!("{base}/signin")).form(&[("key", key.as_str())]).send().await.unwrap();
    let cookie = response.headers()[SET_COOKIE].to_str().unwrap().split(';').next().unwrap().to_owned();
    running.shutdown().await;
    let running = start().await.unwrap();
    let base = format!("http://{}", running.addr);
    let response = client().get(format!("{base}/")).header("cookie", &cookie).send().await.unwrap();
    assert_eq!(response.status(), 200);
    running.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_state_changing_request_without_the_sessions_csrf_token_is_refused() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    let bob = sign_in(&daemon, &keys.bob).await;
    let (status, job) = daemon.submit_print("slow", "G4 S6\n", "", Some(&keys.ann)).await;
    assert_eq!(status, 201, "{job}");
    let id = job["id"].as_i64().unwrap();
    let cancel = format!("/jobs/{id}/cancel");
    assert_eq!(ann.post(&daemon, &cancel, &[]).await.0, 403, "no token");
    assert_eq!(ann.post(&daemon, &cancel, &[("csrf", "0123")]).await.0, 403, "a made-up token");
    assert_eq!(ann.post(&daemon, &cancel, &[("csrf", bob.csrf.as_str())]).await.0, 403, "another session's token");
    // The API with the cookie instead of a key wants the token in a header.
    let api = format!("/api/jobs/{id}/cancel");
    let response = client().post(daemon.url(&api)).header("cookie", &ann.cookie).send().await.unwrap();
    assert_eq!(response.status(), 403);
    let (_, job) = daemon.get(&format!("/api/jobs/{id}"), Some(&keys.ann)).await;
    assert_ne!(state(&job), "cancelled", "a refused request changed nothing");
    // Bob, with his own valid token, still may not cancel Ann's job.
    let (status, page) = bob.post(&daemon, &cancel, &[("csrf", bob.csrf.as_str())]).await;
    assert_eq!(status, 403);
    assert!(page.contains("belongs to `ann`"), "{page}");
    let (status, _) = ann.post(&daemon, &cancel, &[("csrf", ann.csrf.as_str())]).await;
    assert_eq!(status, 303);
    let (_, job) = daemon.get(&format!("/api/jobs/{id}"), Some(&keys.ann)).await;
    assert_eq!(state(&job), "cancelled");
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_member_sees_other_members_jobs_as_lines_without_details_on_the_page_and_in_the_api() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let (_, job) = daemon.submit_print("anns-secret-part", "G4 S6\n", "", Some(&keys.ann)).await;
    let id = job["id"].as_i64().unwrap();
    daemon.wait_job(id, Some(&keys.ann), |j| state(j) == "printing").await;
    let bob = sign_in(&daemon, &keys.bob).await;
    let (status, page) = bob.page(&daemon, "/").await;
    assert_eq!(status, 200);
    let row_at = page.find(&format!(r#"id="job-{id}""#)).expect("ann's job is in bob's queue");
    let row = &page[row_at..row_at + page[row_at..].find("</tr>").unwrap()];
    assert!(row.contains("ann") && row.contains("printing"), "{row}");
    assert!(!page.contains("anns-secret-part"), "bob sees the name of ann's job");
    assert!(!row.contains("cancel"), "bob has a cancel button on ann's job: {row}");
    assert_eq!(bob.page(&daemon, &format!("/jobs/{id}")).await.0, 403);
    assert_eq!(bob.get(&daemon, &format!("/jobs/{id}/files/anns-secret-part.gcode")).await.status(), 403);
    // The API agrees.
    let (_, list) = daemon.get("/api/jobs", Some(&keys.bob)).await;
    assert_eq!((list["jobs"][0]["id"].as_i64(), list["jobs"][0]["name"].as_str()), (Some(id), Some("")));
    assert_eq!(daemon.get(&format!("/api/jobs/{id}"), Some(&keys.bob)).await.0, 403);
    assert_eq!(daemon.post(&format!("/api/jobs/{id}/cancel"), Some(&keys.bob)).await.0, 403);
    // Ann sees her own.
    let ann = sign_in(&daemon, &keys.ann).await;
    let (_, page) = ann.page(&daemon, "/").await;
    assert!(page.contains("anns-secret-part") && page.contains(&format!("/jobs/{id}/cancel")));
    daemon.post(&format!("/api/jobs/{id}/cancel"), Some(&keys.root)).await;
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn files_have_their_types_pictures_are_inline_and_ranges_are_served() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    let (status, page) = ann.post_form(&daemon, "/new", design_form(&ann.csrf, &[("name", "files")])).await;
    assert_eq!(status, 303, "{page}");
    let id = 1;
    daemon.wait_job(id, Some(&keys.ann), |j| state(j) == "done").await;
    for (path, content_type, disposition) in [
        ("tiling.png", "image/png", "inline"),
        ("tiling.svg", "image/svg+xml", "inline"),
        ("report.json", "application/json", "attachment"),
        ("print.gcode", "text/x-gcode; charset=utf-8", "attachment"),
    ] {
        for url in [format!("/jobs/{id}/files/{path}"), format!("/api/jobs/{id}/artifacts/{path}")] {
            let response = ann.get(&daemon, &url).await;
            assert_eq!(response.status(), 200, "{url}");
            let h = response.headers();
            assert_eq!(h[CONTENT_TYPE], content_type, "{url}");
            assert!(
                h[CONTENT_DISPOSITION].to_str().unwrap().starts_with(disposition),
                "{url}: {:?}",
                h[CONTENT_DISPOSITION]
            );
            assert!(h[CONTENT_SECURITY_POLICY].to_str().unwrap().starts_with("sandbox"), "{url}");
            assert_eq!(h["x-content-type-options"], "nosniff");
        }
    }
    let png = ann.get(&daemon, &format!("/jobs/{id}/files/tiling.png")).await.bytes().await.unwrap();
    assert_eq!(&png[..], PNG);
    // A range: the PNG signature alone.
    let response = client()
        .get(daemon.url(&format!("/api/jobs/{id}/artifacts/tiling.png")))
        .header("x-api-key", &keys.ann)
        .header("range", "bytes=0-7")
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 206);
    assert_eq!(response.headers()["content-range"], format!("bytes 0-7/{}", PNG.len()));
    assert_eq!(&response.bytes().await.unwrap()[..], &PNG[..8]);
    let response = ann.get(&daemon, &format!("/jobs/{id}/files/nope.png")).await;
    assert_eq!(response.status(), 404);
    // The job page shows the pictures, the G-code's figures and the history.
    let (_, page) = ann.page(&daemon, &format!("/jobs/{id}")).await;
    assert!(page.contains(&format!(r#"src="/jobs/{id}/files/tiling.png""#)), "{page}");
    assert!(page.contains("3m 4s") && page.contains("2.5 g"), "print time and filament from the G-code");
    assert!(page.contains(&format!(r#"src="/jobs/{id}/gcode-thumbnail.png""#)), "no G-code thumbnail: {page}");
    let response = ann.get(&daemon, &format!("/jobs/{id}/gcode-thumbnail.png")).await;
    assert_eq!(response.headers()[CONTENT_TYPE], "image/png");
    assert_eq!(&response.bytes().await.unwrap()[..], PNG, "the thumbnail the G-code carries");
    // The page's own file route serves ranges too.
    let response = client()
        .get(daemon.url(&format!("/jobs/{id}/files/print.gcode")))
        .header("cookie", &ann.cookie)
        .header("range", "bytes=2-10")
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 206);
    assert_eq!(response.bytes().await.unwrap().len(), 9);
    for s in ["queued", "computing", "ready", "printing", "done"] {
        assert!(page.contains(&format!(r#"<li data-state="{s}">"#)), "{s} missing from the history");
    }
    daemon.stop().await;
}

/// A shape with a script in it, as someone might upload one.
const EVIL_SVG: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
<script>document.title = 'pwned'; fetch('/api/queue/pause', {method: 'POST'});</script>
<path d="M 10 10 L 90 10 L 90 90 L 50 60 L 10 90 Z" onload="alert('pwned')"/></svg>"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_uploaded_svg_is_served_inert_and_shown_as_the_outline_we_read() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    let form = design_form(&ann.csrf, &[("shape1", "upload"), ("print", "")])
        .part("shape1_file", file("evil.svg", EVIL_SVG.as_bytes(), "image/svg+xml"));
    let (status, page) = ann.post_form(&daemon, "/new", form).await;
    assert_eq!(status, 303, "{page}");
    let id = 1;
    let response = ann.get(&daemon, &format!("/jobs/{id}/files/evil.svg")).await;
    assert_eq!(response.status(), 200);
    let h = response.headers();
    let csp = h[CONTENT_SECURITY_POLICY].to_str().unwrap();
    assert!(csp.starts_with("sandbox") && csp.contains("default-src 'none'"), "{csp}");
    assert!(!csp.contains("script-src"), "no script source allowed: {csp}");
    assert!(h[CONTENT_DISPOSITION].to_str().unwrap().starts_with("attachment"), "an upload is never shown inline");
    let (_, page) = ann.page(&daemon, &format!("/jobs/{id}")).await;
    assert!(!page.contains("pwned"), "the upload's text reached the page");
    assert!(page.contains("<polygon points="), "the shape is drawn from its outline");
    assert_eq!(page.matches("<script").count(), 1, "only the dashboard's own script");
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_gets_a_message_on_the_page_and_nothing_is_half_stored() {
    let (daemon, keys) = daemon(Arc::new(Files), Some(64 * 1024)).await;
    let ann = sign_in(&daemon, &keys.ann).await;

    // A spec field out of range, beside its field.
    let (status, page) = ann.post_form(&daemon, "/new", design_form(&ann.csrf, &[("copies", "1000")])).await;
    assert_eq!(status, 422);
    assert!(field_error(&page, "copies").contains("must be 1 to 100"), "{}", field_error(&page, "copies"));
    let (status, page) = ann.post_form(&daemon, "/new", design_form(&ann.csrf, &[("width_mm", "-3")])).await;
    assert_eq!(status, 422);
    assert!(field_error(&page, "size").contains("positive"), "{}", field_error(&page, "size"));
    nothing_stored(&daemon);

    // A file of the wrong type: by name, and by content.
    let form =
        design_form(&ann.csrf, &[("shape1", "upload")]).part("shape1_file", file("notes.txt", b"hello", "text/plain"));
    let (status, page) = ann.post_form(&daemon, "/new", form).await;
    assert_eq!(status, 415);
    assert!(field_error(&page, "shape1_file").contains("`notes.txt` is not a SVG, PNG, JSON file"), "{page}");
    let form = design_form(&ann.csrf, &[("shape1", "upload")])
        .part("shape1_file", file("fake.png", b"GIF89a....", "image/png"));
    let (status, page) = ann.post_form(&daemon, "/new", form).await;
    assert_eq!(status, 415);
    assert!(field_error(&page, "shape1_file").contains("does not look like a PNG"), "{page}");
    nothing_stored(&daemon);

    // An upload over the daemon's limit.
    let big = format!("<svg xmlns=\"http://www.w3.org/2000/svg\"><!-- {} --></svg>", "x".repeat(100 * 1024));
    let form = design_form(&ann.csrf, &[("shape1", "upload")])
        .part("shape1_file", file("big.svg", big.as_bytes(), "image/svg+xml"));
    let (status, page) = ann.post_form(&daemon, "/new", form).await;
    assert_eq!(status, 413, "{page}");
    assert!(page.contains("larger than this daemon accepts") && page.contains("nothing was stored"), "{page}");
    nothing_stored(&daemon);

    let (_, list) = daemon.get("/api/jobs", Some(&keys.root)).await;
    assert_eq!(list["jobs"].as_array().unwrap().len(), 0);
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn admins_add_users_with_the_key_shown_once_and_revoke_them() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let root = sign_in(&daemon, &keys.root).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    assert_eq!(ann.page(&daemon, "/admin").await.0, 403, "members have no admin page");
    let (status, page) = root.post(&daemon, "/admin/users", &[("csrf", root.csrf.as_str()), ("name", "cy")]).await;
    assert_eq!(status, 200);
    let at = page.find(r#"id="key-once">"#).unwrap() + r#"id="key-once">"#.len();
    let key = page[at..].split('<').next().unwrap().to_owned();
    assert!(key.starts_with("dtk_"), "{key}");
    assert_eq!(daemon.get("/api/jobs", Some(&key)).await.0, 200, "the new key works");
    let (_, page) = root.page(&daemon, "/admin").await;
    assert!(page.contains("cy") && !page.contains(&key), "the key is shown only once");
    let (status, page) = root.post(&daemon, "/admin/users", &[("csrf", root.csrf.as_str()), ("name", "cy")]).await;
    assert_eq!(status, 422);
    assert!(page.contains("already exists"));
    // Revoking ends the key and the sessions.
    let cy = sign_in(&daemon, &key).await;
    assert_eq!(root.post(&daemon, "/admin/users/cy/revoke", &[("csrf", root.csrf.as_str())]).await.0, 303);
    assert_eq!(daemon.get("/api/jobs", Some(&key)).await.0, 401);
    assert_eq!(cy.page(&daemon, "/").await.0, 401);
    // The printers from the configuration, with their profile, port and build volume.
    let (_, page) = root.page(&daemon, "/admin").await;
    let table = &page[page.find(r#"id="config-printers""#).expect("the printers table")..];
    let table = &table[..table.find("</table>").unwrap()];
    assert!(table.contains("<td>sim</td>") && table.contains("prusa-mk3s") && table.contains(" mm"), "{table}");
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_printers_page_shows_the_schedulers_reasons_and_the_events_hide_other_members_details() {
    let mut keys = Vec::new();
    let mut ender = sim("ender", 0);
    ender.profile = "creality-ender3".into();
    let daemon = Daemon::start_with(vec![sim("sim", 0), ender], Arc::new(Files), |data| {
        let store = dualtile_queue::Store::open_shared(data).unwrap();
        for name in ["ann", "bob"] {
            keys.push(store.add_user(name, false).unwrap().secret);
        }
    })
    .await;
    let (ann_key, bob_key) = (keys[0].clone(), keys[1].clone());
    let mut bob_events =
        daemon.http.get(daemon.url("/api/events")).header("x-api-key", &bob_key).send().await.unwrap().bytes_stream();
    // Ann's print holds `sim`; her design for a Prusa then waits for it.
    let (_, job) = daemon.submit_print("ann-print", "G4 S6\n", r#", "printer": "sim""#, Some(&ann_key)).await;
    let print = job["id"].as_i64().unwrap();
    daemon.wait_job(print, Some(&ann_key), |j| state(j) == "printing").await;
    let ann = sign_in(&daemon, &ann_key).await;
    let (status, page) = ann.post_form(&daemon, "/new", design_form(&ann.csrf, &[("name", "ann-design")])).await;
    assert_eq!(status, 303, "{page}");
    let design = print + 1;
    daemon.wait_job(design, Some(&ann_key), |j| state(j) == "ready").await;
    let (status, page) = ann.page(&daemon, "/printers").await;
    assert_eq!(status, 200);
    assert!(page.contains(&format!("/jobs/{print}")) && page.contains("/printers/sim/pause"), "{page}");
    let fit = &page[page.find(r#"id="fit""#).expect("the fit table")..];
    let row = &fit[fit.find(&format!("/jobs/{design}")).unwrap()..];
    let row = &row[..row.find("</tr>").unwrap()];
    assert!(row.contains("can take it"), "sim fits: {row}");
    assert!(row.contains("`ender` is a creality-ender3, the G-code is for a prusa-mk3s"), "{row}");
    let bob = sign_in(&daemon, &bob_key).await;
    let (_, page) = bob.page(&daemon, "/printers").await;
    assert!(!page.contains("/printers/sim/pause"), "bob may not pause ann's print");
    assert!(!page.contains("ann-print") && !page.contains("ann-design"));

    // Bob's event stream had Ann's jobs, without their names.
    let mut text = String::new();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(5);
    while !text.contains(r#""state":"ready""#) && std::time::Instant::now() < deadline {
        match tokio::time::timeout(std::time::Duration::from_secs(5), bob_events.next()).await {
            Ok(Some(Ok(chunk))) => text.push_str(&String::from_utf8_lossy(&chunk)),
            _ => break,
        }
    }
    assert!(text.contains(r#""owner":"ann""#) && text.contains(r#""state":"ready""#), "{text}");
    assert!(!text.contains("ann-print") && !text.contains("ann-design"), "{text}");
    assert!(!text.contains(r#""stage":"#), "no stage of another member's computation: {text}");
    daemon.post(&format!("/api/jobs/{print}/cancel"), Some(&ann_key)).await;
    daemon.stop().await;
}

/// A slicer's "Upload" (no print) is stored `held`: the queue and the job
/// page show it with a Start button for its owner (CSRF-checked), none for
/// another member, and starting it puts it in the queue, where it prints.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_held_upload_shows_a_start_button_to_its_owner_and_starts_from_the_page() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let form = Form::new().text("print", "false").part("file", file("part.gcode", gcode(20).as_bytes(), "text/plain"));
    let (status, body) =
        daemon.send_form(daemon.http.post(daemon.url("/api/files/local")), form, Some(&keys.ann)).await;
    assert_eq!(status, 201, "{body}");
    let id = body["job"]["id"].as_i64().unwrap();
    assert_eq!(body["job"]["state"], "held");

    let ann = sign_in(&daemon, &keys.ann).await;
    let (_, page) = ann.page(&daemon, "/").await;
    let row = &page[page.find(&format!(r#"id="job-{id}""#)).expect("the held job's row")..];
    let row = &row[..row.find("</tr>").unwrap()];
    assert!(row.contains(r#"data-state="held""#) && row.contains("state-held"), "{row}");
    assert!(row.contains(&format!(r#"formaction="/jobs/{id}/start""#)), "no Start button: {row}");
    assert!(row.contains(&format!(r#"formaction="/jobs/{id}/cancel""#)), "no Cancel button: {row}");
    let (_, page) = ann.page(&daemon, &format!("/jobs/{id}")).await;
    assert!(page.contains(r#"id="start""#) && page.contains("held"), "no Start on the job page: {page}");

    // Bob sees the line, no button, and may not start it.
    let bob = sign_in(&daemon, &keys.bob).await;
    let (_, page) = bob.page(&daemon, "/").await;
    let row = &page[page.find(&format!(r#"id="job-{id}""#)).unwrap()..];
    let row = &row[..row.find("</tr>").unwrap()];
    assert!(!row.contains("<button"), "bob has buttons on ann's job: {row}");
    let (status, _) = bob.post(&daemon, &format!("/jobs/{id}/start"), &[("csrf", bob.csrf.as_str())]).await;
    assert_eq!(status, 403);
    assert_eq!(daemon.post(&format!("/api/jobs/{id}/start"), Some(&keys.bob)).await.0, 403);
    // Without the token nothing happens either.
    assert_eq!(ann.post(&daemon, &format!("/jobs/{id}/start"), &[]).await.0, 403);
    assert_eq!(state(&daemon.get(&format!("/api/jobs/{id}"), Some(&keys.ann)).await.1), "held");

    let (status, _) = ann.post(&daemon, &format!("/jobs/{id}/start"), &[("csrf", ann.csrf.as_str())]).await;
    assert_eq!(status, 303);
    let job = daemon.wait_job(id, Some(&keys.ann), |j| state(j) == "done").await;
    assert_eq!(job["owner"], "ann");
    let (_, page) = ann.page(&daemon, &format!("/jobs/{id}")).await;
    assert!(page.contains("started by ann") && !page.contains(r#"id="start""#), "{page}");
    // A job that is not held cannot be started (409, said on the page).
    let (status, page) = ann.post(&daemon, &format!("/jobs/{id}/start"), &[("csrf", ann.csrf.as_str())]).await;
    assert_eq!(status, 409);
    assert!(page.contains("only a held job can be started"), "{page}");
    daemon.stop().await;
}

/// A library shape's outline (from its JSON) drawn as a dark silhouette on
/// white: a PNG shape as a member would upload one.
fn silhouette_png(json: &str, size: u32) -> Vec<u8> {
    let shape: serde_json::Value = serde_json::from_str(json).unwrap();
    let points: Vec<[f64; 2]> =
        shape["points"].as_array().unwrap().iter().map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]).collect();
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for [x, y] in &points {
        (x0, y0, x1, y1) = (x0.min(*x), y0.min(*y), x1.max(*x), y1.max(*y));
    }
    let span = (x1 - x0).max(y1 - y0);
    let margin = 4.0;
    let scale = (f64::from(size) - 2.0 * margin) / span;
    let mut pixels = vec![255u8; (size * size) as usize];
    for py in 0..size {
        for px in 0..size {
            // Pixel centre in shape units (y up in the shape, down in the picture).
            let x = x0 + (f64::from(px) + 0.5 - margin) / scale;
            let y = y1 - (f64::from(py) + 0.5 - margin) / scale;
            let mut inside = false;
            for (i, a) in points.iter().enumerate() {
                let b = points[(i + 1) % points.len()];
                if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) {
                    inside = !inside;
                }
            }
            if inside {
                pixels[(py * size + px) as usize] = 0;
            }
        }
    }
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, size, size);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header().unwrap().write_image_data(&pixels).unwrap();
    out
}

fn library_json(name: &str) -> String {
    let path = format!("{}/../../slicer/tiling/library/{name}.json", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The `src` of every preview picture in a page or fragment.
fn preview_pictures(page: &str) -> Vec<String> {
    page.match_indices(r#"src="/previews/"#)
        .map(|(at, _)| page[at + 5..].split('"').next().unwrap().to_owned())
        .collect()
}

/// After a preview: no job folder, and in the staging area only the
/// previews' own pictures (kept an hour for the page), none of the uploads
/// (the tests' uploads are named `my-*`).
fn only_preview_pictures_kept(daemon: &Daemon) {
    let jobs = daemon.data.path().join("jobs");
    let dirs: Vec<_> = std::fs::read_dir(&jobs).map(|d| d.filter_map(Result::ok).collect()).unwrap_or_default();
    assert!(dirs.is_empty(), "job folders in {}: {dirs:?}", jobs.display());
    let incoming = daemon.data.path().join("incoming");
    for dir in std::fs::read_dir(&incoming).unwrap().filter_map(Result::ok) {
        for file in std::fs::read_dir(dir.path()).unwrap().filter_map(Result::ok) {
            let name = file.file_name().to_string_lossy().into_owned();
            assert!(!name.starts_with("my-"), "an upload was kept after a preview: {}", file.path().display());
        }
    }
}

/// Preview computes the tiling and the panel of uploaded shapes (a JSON
/// outline and a PNG silhouette) and shows them with the fidelity, before
/// anything is submitted: no job, nothing stored; the pictures are the
/// previewer's own (another member gets 404); a bad field is named.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn preview_shows_the_tiling_and_fidelity_of_uploaded_shapes_and_stores_no_job() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    let form = design_form(&ann.csrf, &[("shape1", "upload"), ("shape2", "upload")])
        .part("shape1_file", file("my-camel.json", library_json("camel").as_bytes(), "application/json"))
        .part("shape2_file", file("my-dog.png", &silhouette_png(&library_json("dog"), 160), "image/png"));
    let (status, fragment) = ann.post_form(&daemon, "/new/preview?fragment=1", form).await;
    assert_eq!(status, 200, "{fragment}");
    assert!(fragment.contains(r#"data-ok="true""#), "{fragment}");
    let fidelity = &fragment[fragment.find(r#"id="fidelity""#).expect("the fidelity line")..];
    let fidelity = &fidelity[..fidelity.find("</p>").unwrap()];
    assert!(fidelity.contains("fidelity φ solid"), "{fidelity}");
    let pictures = preview_pictures(&fragment);
    assert!(pictures.iter().any(|p| p.ends_with("/tiling.png")), "{pictures:?}");
    assert!(pictures.iter().any(|p| p.ends_with("/panel.png")), "a panel preview shows the panel: {pictures:?}");
    for src in &pictures {
        let response = ann.get(&daemon, src).await;
        assert_eq!(response.status(), 200, "{src}");
        assert_eq!(response.headers()[CONTENT_TYPE], "image/png");
        assert!(response.headers()[CONTENT_DISPOSITION].to_str().unwrap().starts_with("inline"));
        assert!(response.bytes().await.unwrap().starts_with(b"\x89PNG"), "{src}");
    }
    let bob = sign_in(&daemon, &keys.bob).await;
    assert_eq!(bob.get(&daemon, &pictures[0]).await.status(), 404, "bob sees ann's preview");
    only_preview_pictures_kept(&daemon);

    // A field out of range is named beside its field, and nothing is computed.
    let (status, fragment) =
        ann.post_form(&daemon, "/new/preview?fragment=1", design_form(&ann.csrf, &[("scale", "0")])).await;
    assert_eq!(status, 422, "{fragment}");
    assert!(fragment.contains(r#"data-field="scale""#) && preview_pictures(&fragment).is_empty(), "{fragment}");
    // Without the script the whole form comes back with the error in its slot.
    let (status, page) = ann.post_form(&daemon, "/new/preview", design_form(&ann.csrf, &[("scale", "0")])).await;
    assert_eq!(status, 422);
    assert!(!field_error(&page, "scale").is_empty(), "{page}");
    // A preview without the form's token is refused.
    let form = design_form("made-up", &[]);
    assert_eq!(ann.post_form(&daemon, "/new/preview?fragment=1", form).await.0, 403);
    only_preview_pictures_kept(&daemon);
    let (_, list) = daemon.get("/api/jobs", Some(&keys.root)).await;
    assert_eq!(list["jobs"].as_array().unwrap().len(), 0, "a preview makes no job");
    daemon.stop().await;
}

/// One shape and "suggest partners": the `suggest` ranking's top three,
/// each with its tiling picture and a control that picks it as the 2nd shape.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn suggest_partners_shows_the_top_three_with_their_tilings() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    let started = std::time::Instant::now();
    let form = design_form(&ann.csrf, &[("shape1", "camel"), ("shape2", "suggest")]);
    let (status, fragment) = ann.post_form(&daemon, "/new/suggest?fragment=1", form).await;
    eprintln!("suggest answered in {:.1} s", started.elapsed().as_secs_f64());
    assert_eq!(status, 200, "{fragment}");
    let partners: Vec<&str> =
        fragment.match_indices(r#"for="s2-"#).map(|(at, _)| fragment[at + 8..].split('"').next().unwrap()).collect();
    assert_eq!(partners.len(), 3, "{fragment}");
    assert!(!partners.contains(&"camel"), "a shape is not its own partner: {partners:?}");
    let (_, page) = ann.page(&daemon, "/new").await;
    for name in &partners {
        assert!(page.contains(&format!(r#"id="s2-{name}""#)), "`{name}` has no 2nd-shape choice on the form");
    }
    let pictures = preview_pictures(&fragment);
    assert_eq!(pictures.len(), 3, "{fragment}");
    for src in &pictures {
        let response = ann.get(&daemon, src).await;
        assert_eq!(response.status(), 200, "{src}");
        assert!(response.bytes().await.unwrap().starts_with(b"\x89PNG"));
    }
    assert!(fragment.contains("φ"), "the fidelity of each partner: {fragment}");
    only_preview_pictures_kept(&daemon);
    daemon.stop().await;
}

/// Uploaded shapes (SVG, PNG, JSON) and models (STL, OBJ, 3MF) are
/// accepted through the form, kept with the job and offered for download
/// with their types, never inline.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shapes_and_models_of_every_accepted_type_are_submitted_through_the_form() {
    // (form fields, file parts, the files the job keeps with their types)
    type Case<'a> = (Vec<(&'a str, &'a str)>, Vec<(&'a str, Part)>, Vec<(&'a str, &'a str)>);
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    let root = format!("{}/../..", env!("CARGO_MANIFEST_DIR"));
    let read = |path: &str| std::fs::read(format!("{root}/{path}")).unwrap_or_else(|e| panic!("{path}: {e}"));
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100"><path d="M10 10 L90 10 L90 60 L50 90 L10 60 Z"/></svg>"#;
    let stl = "solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 10 0\nvertex 10 0 0\nendloop\nendfacet\n\
               facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 10 0 0\nvertex 0 0 10\nendloop\nendfacet\n\
               facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 10\nvertex 0 10 0\nendloop\nendfacet\n\
               facet normal 1 1 1\nouter loop\nvertex 10 0 0\nvertex 0 10 0\nvertex 0 0 10\nendloop\nendfacet\nendsolid t\n";
    let cases: Vec<Case<'_>> = vec![
        (
            vec![("shape1", "upload"), ("shape2", "upload"), ("print", "")],
            vec![
                ("shape1_file", file("pentagon.svg", svg.as_bytes(), "image/svg+xml")),
                ("shape2_file", file("dog.png", &silhouette_png(&library_json("dog"), 96), "image/png")),
            ],
            vec![("pentagon.svg", "image/svg+xml"), ("dog.png", "image/png")],
        ),
        (
            vec![("shape1", "upload"), ("target", "shell"), ("shell_on", "model"), ("print", "")],
            vec![
                ("shape1_file", file("heart.json", library_json("heart").as_bytes(), "application/json")),
                ("model_file", file("tetra.stl", stl.as_bytes(), "model/stl")),
            ],
            vec![("heart.json", "application/json"), ("tetra.stl", "model/stl")],
        ),
        (
            vec![("target", "shell"), ("shell_on", "model"), ("print", "")],
            vec![("model_file", file("pebble.obj", &read("models/pebble.obj"), "model/obj"))],
            vec![("pebble.obj", "model/obj")],
        ),
        (
            vec![("target", "shell"), ("shell_on", "model"), ("print", "")],
            vec![("model_file", file("box.3mf", &read("slicer/mesh/tests/fixtures/prusaslicer-box.3mf"), "model/3mf"))],
            vec![("box.3mf", "model/3mf")],
        ),
    ];
    for (i, (fields, parts, expect)) in cases.into_iter().enumerate() {
        let mut form = design_form(&ann.csrf, &fields);
        for (name, part) in parts {
            form = form.part(name, part);
        }
        let (status, page) = ann.post_form(&daemon, "/new", form).await;
        assert_eq!(status, 303, "case {i}: {page}");
        let id = i64::try_from(i).unwrap() + 1;
        let job = daemon.wait_job(id, Some(&keys.ann), |j| state(j) == "done").await;
        let (_, page) = ann.page(&daemon, &format!("/jobs/{id}")).await;
        for (name, content_type) in expect {
            assert!(
                page.contains(&format!(r#"href="/jobs/{id}/files/{name}" download"#)),
                "case {i}: `{name}` is not offered: {job}"
            );
            let response = ann.get(&daemon, &format!("/jobs/{id}/files/{name}")).await;
            assert_eq!(response.status(), 200, "case {i}: {name}");
            assert!(response.headers()[CONTENT_TYPE].to_str().unwrap().starts_with(content_type), "{name}");
            assert!(response.headers()[CONTENT_DISPOSITION].to_str().unwrap().starts_with("attachment"), "{name}");
        }
    }
    // A model in a shape's place, and a shape in the model's, are refused by name.
    let form = design_form(&ann.csrf, &[("shape1", "upload")])
        .part("shape1_file", file("tetra.stl", stl.as_bytes(), "model/stl"));
    let (status, page) = ann.post_form(&daemon, "/new", form).await;
    assert_eq!(status, 415);
    assert!(field_error(&page, "shape1_file").contains("`tetra.stl` is not a SVG, PNG, JSON file"), "{page}");
    let form = design_form(&ann.csrf, &[("target", "shell"), ("shell_on", "model")])
        .part("model_file", file("pentagon.svg", svg.as_bytes(), "image/svg+xml"));
    let (status, page) = ann.post_form(&daemon, "/new", form).await;
    assert_eq!(status, 415);
    assert!(field_error(&page, "model_file").contains("is not a STL, OBJ, 3MF file"), "{page}");
    let form = design_form(&ann.csrf, &[("target", "shell"), ("shell_on", "model")])
        .part("model_file", file("fake.3mf", b"solid not a zip", "model/3mf"));
    let (status, page) = ann.post_form(&daemon, "/new", form).await;
    assert_eq!(status, 415);
    assert!(field_error(&page, "model_file").contains("does not look like a 3MF"), "{page}");
    let (_, list) = daemon.get("/api/jobs", Some(&keys.root)).await;
    assert_eq!(list["jobs"].as_array().unwrap().len(), 4, "the refused forms made no job");
    daemon.stop().await;
}

/// The queue's buttons: a member raises and lowers their own job, cancels
/// and retries it, but may not move it to the front nor pause the queue;
/// an admin may both, and the queue page says it is paused.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn queue_buttons_move_cancel_and_retry_own_jobs_and_admins_pause_the_queue() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let root = sign_in(&daemon, &keys.root).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    // Members cannot pause the queue; admins can, with the token.
    assert_eq!(ann.post(&daemon, "/queue/pause", &[("csrf", ann.csrf.as_str())]).await.0, 403);
    assert_eq!(root.post(&daemon, "/queue/pause", &[]).await.0, 403, "no token");
    assert_eq!(root.post(&daemon, "/queue/pause", &[("csrf", root.csrf.as_str())]).await.0, 303);
    let (_, page) = root.page(&daemon, "/").await;
    assert!(page.contains(r#"id="paused""#) && page.contains("Resume the queue"), "{page}");
    let (_, page) = ann.page(&daemon, "/").await;
    assert!(page.contains(r#"id="paused""#) && !page.contains("queue-toggle"), "members see it, without the button");

    let mut ids = Vec::new();
    for name in ["a", "b"] {
        let (status, job) = daemon.submit_print(name, "G4 S1\n", "", Some(&keys.ann)).await;
        assert_eq!(status, 201, "{job}");
        ids.push(job["id"].as_i64().unwrap());
    }
    let (a, b) = (ids[0], ids[1]);
    let priority = |id: i64| {
        let daemon = &daemon;
        let key = keys.ann.clone();
        async move { daemon.get(&format!("/api/jobs/{id}"), Some(&key)).await.1["priority"].as_i64().unwrap() }
    };
    let before = priority(b).await;
    let (_, page) = ann.page(&daemon, "/").await;
    assert!(page.contains(&format!(r#"formaction="/jobs/{b}/up""#)) && !page.contains("/front\""), "{page}");
    assert_eq!(ann.post(&daemon, &format!("/jobs/{b}/up"), &[("csrf", ann.csrf.as_str())]).await.0, 303);
    assert_eq!(priority(b).await, before + 1);
    assert_eq!(ann.post(&daemon, &format!("/jobs/{b}/down"), &[("csrf", ann.csrf.as_str())]).await.0, 303);
    assert_eq!(priority(b).await, before);
    let (status, page) = ann.post(&daemon, &format!("/jobs/{b}/front"), &[("csrf", ann.csrf.as_str())]).await;
    assert_eq!(status, 403, "{page}");
    assert!(page.contains("only an admin"), "{page}");
    let (_, page) = root.page(&daemon, "/").await;
    assert!(page.contains(&format!(r#"formaction="/jobs/{b}/front""#)), "admins have to front: {page}");
    assert_eq!(root.post(&daemon, &format!("/jobs/{b}/front"), &[("csrf", root.csrf.as_str())]).await.0, 303);
    let (_, list) = daemon.get("/api/jobs?state=queued", Some(&keys.root)).await;
    let order: Vec<i64> = list["jobs"].as_array().unwrap().iter().map(|j| j["id"].as_i64().unwrap()).collect();
    assert_eq!(order, [b, a], "b is now first in the queue");

    // Cancel, then retry, from the page.
    assert_eq!(ann.post(&daemon, &format!("/jobs/{a}/cancel"), &[("csrf", ann.csrf.as_str())]).await.0, 303);
    let (_, page) = ann.page(&daemon, "/").await;
    assert!(page.contains(&format!(r#"formaction="/jobs/{a}/retry""#)), "a cancelled job can be retried: {page}");
    assert_eq!(ann.post(&daemon, &format!("/jobs/{a}/retry"), &[("csrf", ann.csrf.as_str())]).await.0, 303);
    assert_eq!(state(&daemon.get(&format!("/api/jobs/{a}"), Some(&keys.ann)).await.1), "queued");
    // Nothing printed while paused; resuming lets both through.
    assert!(daemon.sim_log("sim").is_empty(), "a paused queue printed");
    assert_eq!(root.post(&daemon, "/queue/resume", &[("csrf", root.csrf.as_str())]).await.0, 303);
    for id in [a, b] {
        daemon.wait_job(id, Some(&keys.ann), |j| state(j) == "done").await;
    }
    daemon.stop().await;
}

/// The new-design form offers only what fits: for a panel the FDM/SLA
/// profiles (laser ones disabled), and the materials of the chosen profile.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_new_design_form_offers_only_compatible_profiles_and_materials() {
    let (daemon, keys) = daemon(Arc::new(Files), None).await;
    let ann = sign_in(&daemon, &keys.ann).await;
    let (status, page) = ann.page(&daemon, "/new").await;
    assert_eq!(status, 200);
    let options = |select: &str| -> Vec<(String, String, bool)> {
        let at = page.find(&format!(r#"id="{select}""#)).unwrap();
        let block = &page[at..at + page[at..].find("</select>").unwrap()];
        block
            .split("<option ")
            .skip(1)
            .map(|o| {
                let attr = |name: &str| {
                    let key = format!(r#"{name}=""#);
                    o.find(&key).map(|i| o[i + key.len()..].split('"').next().unwrap().to_owned()).unwrap_or_default()
                };
                (attr("value"), attr("data-kind"), o.split('>').next().unwrap().contains("disabled"))
            })
            .collect()
    };
    let profiles = options("profile");
    assert!(profiles.iter().any(|(_, kind, _)| kind == "laser"), "the shipped profiles include a laser: {profiles:?}");
    for (name, kind, disabled) in &profiles {
        assert_eq!(*disabled, kind == "laser", "profile {name} ({kind}) for a panel");
    }
    let materials = options("material");
    for (name, kind, disabled) in &materials {
        assert_eq!(*disabled, kind != "filament", "material {name} ({kind}) for the default FDM profile");
    }
    // The library grid: a thumbnail and a 1st/2nd choice per shipped shape.
    assert!(page.matches(r#"<div class="shape">"#).count() >= 40, "the library grid");
    assert!(page.contains(r#"id="s1-camel""#) && page.contains(r#"id="s2-dog""#));
    daemon.stop().await;
}
