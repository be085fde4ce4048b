//! Uploads: what slicers send, and what an attacker or a broken client sends.
mod common;

use common::{Daemon, gcode, sim, state};
use reqwest::multipart::{Form, Part};

fn file(name: &str, bytes: &[u8], mime: &str) -> Part {
    Part::bytes(bytes.to_vec()).file_name(name.to_owned()).mime_str(mime).unwrap()
}

/// Exactly PrusaSlicer's "send to printer" for an OctoPrint host: it checks
/// `GET /api/version`, then posts `print`, `path` and `file` (in that order)
/// with the key in `X-Api-Key`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn prusaslicer_upload_becomes_a_print_job() {
    let mut key = String::new();
    let daemon = Daemon::start_with(vec![sim("sim", 0)], common::fabrication(), |data| {
        key = dualtile_queue::Store::open_shared(data).unwrap().add_user("slicer", false).unwrap().secret;
    })
    .await;
    let (status, version) = daemon.get("/api/version", Some(&key)).await;
    assert_eq!(status, 200);
    assert!(version["text"].as_str().unwrap().starts_with("OctoPrint"), "{version}");
    assert!(version["api"].is_string(), "{version}");

    let text = gcode(50);
    let form = Form::new()
        .text("print", "true")
        .text("path", "")
        .part("file", file("camel_dog_0.2mm_PLA_MK3S_12m.gcode", text.as_bytes(), "application/octet-stream"));
    let response = daemon
        .http
        .post(daemon.url("/api/files/local"))
        .header("X-Api-Key", &key)
        .multipart(form)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 201);
    let location = response.headers()["location"].to_str().unwrap().to_owned();
    let body: serde_json::Value = response.json().await.unwrap();
    assert_eq!(body["files"]["local"]["name"], "camel_dog_0.2mm_PLA_MK3S_12m.gcode");
    let id = body["job"]["id"].as_i64().unwrap();
    assert_eq!(location, format!("/api/jobs/{id}"));

    let (_, list) = daemon.get("/api/jobs", Some(&key)).await;
    let job = &list["jobs"][0];
    assert_eq!(
        (job["id"].as_i64(), job["kind"].as_str(), job["owner"].as_str()),
        (Some(id), Some("print"), Some("slicer"))
    );
    assert_eq!(job["name"], "camel_dog_0.2mm_PLA_MK3S_12m");
    daemon.wait_job(id, Some(&key), |j| state(j) == "done").await;

    // Without the key, nothing.
    let form = Form::new().part("file", file("x.gcode", b"G28\n", "application/octet-stream"));
    let (status, _) = daemon.send_form(daemon.http.post(daemon.url("/api/files/local")), form, None).await;
    assert_eq!(status, 401);
    daemon.stop().await;
}

/// PrusaSlicer's "Upload" (and Cura's default) sends `print=false`: the
/// file is stored as a held job that prints only once a person starts it;
/// `select=true` alone queues it like `print=true`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_upload_without_print_is_held_until_a_person_starts_it() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    let text = gcode(20);
    let upload = |print: &'static str, select: &'static str, name: &'static str| {
        let form = Form::new()
            .text("print", print)
            .text("select", select)
            .part("file", file(name, text.as_bytes(), "application/octet-stream"));
        daemon.send_form(daemon.http.post(daemon.url("/api/files/local")), form, None)
    };
    let (status, body) = upload("false", "false", "held.gcode").await;
    assert_eq!(status, 201, "{body}");
    let held = body["job"]["id"].as_i64().unwrap();
    assert_eq!(body["job"]["state"], "held", "{body}");
    tokio::time::sleep(std::time::Duration::from_millis(800)).await;
    let (_, job) = daemon.get(&format!("/api/jobs/{held}"), None).await;
    assert_eq!(state(&job), "held", "an upload that did not ask to print waits: {job}");
    assert!(daemon.sim_log("sim").is_empty(), "nothing was printed");

    let (status, body) = upload("false", "true", "selected.gcode").await;
    assert_eq!(status, 201, "{body}");
    let selected = body["job"]["id"].as_i64().unwrap();
    daemon.wait_job(selected, None, |j| state(j) == "done").await;
    assert_eq!(state(&daemon.get(&format!("/api/jobs/{held}"), None).await.1), "held");

    let (status, job) = daemon.post(&format!("/api/jobs/{held}/start"), None).await;
    assert_eq!((status, state(&job)), (200, "queued"), "{job}");
    daemon.wait_job(held, None, |j| state(j) == "done").await;
    let (status, body) = daemon.post(&format!("/api/jobs/{held}/start"), None).await;
    assert_eq!(status, 409, "a done job cannot be started: {body}");
    daemon.stop().await;
}

/// Every hostile or broken submission gets a 4xx with a JSON error, and
/// nothing of it is stored.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_oversized_and_hostile_uploads_are_refused_and_leave_nothing() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    let spec = |name: &str| format!(r#"{{"kind": "print", "name": "p", "gcode": "{name}"}}"#);
    let big = "G1 X1 Y1\n".repeat(35_000); // 315 kB, over the test limit of 256 KiB
    let png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR";
    let cases: Vec<(&str, Form, &str)> = vec![
        (
            "traversal in the file name",
            Form::new().text("spec", spec("p.gcode")).part("file", file("../../p.gcode", b"G28\n", "text/plain")),
            "/api/jobs",
        ),
        (
            "traversal in the spec",
            Form::new().text("spec", spec("../p.gcode")).part("file", file("p.gcode", b"G28\n", "text/plain")),
            "/api/jobs",
        ),
        (
            "absolute file name",
            Form::new().text("spec", spec("p.gcode")).part("file", file("/etc/p.gcode", b"G28\n", "text/plain")),
            "/api/jobs",
        ),
        (
            "hidden file name",
            Form::new().text("spec", spec(".p.gcode")).part("file", file(".p.gcode", b"G28\n", "text/plain")),
            "/api/jobs",
        ),
        (
            "an image as G-code",
            Form::new().text("spec", spec("p.gcode")).part("file", file("p.gcode", png, "image/png")),
            "/api/jobs",
        ),
        (
            "binary under a G-code name",
            Form::new().text("spec", spec("p.gcode")).part("file", file("p.gcode", png, "application/octet-stream")),
            "/api/jobs",
        ),
        (
            "too large",
            Form::new().text("spec", spec("p.gcode")).part("file", file("p.gcode", big.as_bytes(), "text/plain")),
            "/api/jobs",
        ),
        ("file missing", Form::new().text("spec", spec("p.gcode")), "/api/jobs"),
        (
            "extra file",
            Form::new()
                .text("spec", spec("p.gcode"))
                .part("file", file("p.gcode", b"G28\n", "text/plain"))
                .part("file", file("q.gcode", b"G28\n", "text/plain")),
            "/api/jobs",
        ),
        (
            "broken spec",
            Form::new().text("spec", "{\"kind\": \"print\", ").part("file", file("p.gcode", b"G28\n", "text/plain")),
            "/api/jobs",
        ),
        ("unknown part", Form::new().text("spec", spec("p.gcode")).text("shell", "rm -rf /"), "/api/jobs"),
        (
            "octoprint traversal",
            Form::new().part("file", file("../x.gcode", b"G28\n", "text/plain")),
            "/api/files/local",
        ),
        (
            "octoprint path climbing out",
            Form::new().text("path", "../../etc").part("file", file("x.gcode", b"G28\n", "text/plain")),
            "/api/files/local",
        ),
        (
            "octoprint not G-code",
            Form::new().part("file", file("x.stl", b"solid x\n", "application/octet-stream")),
            "/api/files/local",
        ),
        (
            "octoprint too large",
            Form::new().part("file", file("x.gcode", big.as_bytes(), "text/plain")),
            "/api/files/local",
        ),
        (
            "octoprint bad print flag",
            Form::new().text("print", "yes please").part("file", file("x.gcode", b"G28\n", "text/plain")),
            "/api/files/local",
        ),
    ];
    for (what, form, path) in cases {
        let (status, body) = daemon.send_form(daemon.http.post(daemon.url(path)), form, None).await;
        assert!((400..500).contains(&status), "{what}: {status} {body}");
        assert!(body["error"].is_string(), "{what}: not a JSON error: {body}");
    }
    // Not JSON, not multipart.
    for (content_type, body) in
        [("text/plain", "kind = \"print\""), ("application/json", "{\"kind\": 3}"), ("application/json", "[1")]
    {
        let (status, _) = daemon.post_body("/api/jobs", content_type, body).await;
        assert!((400..500).contains(&status), "{content_type} {body}: {status}");
    }
    let (status, _) = daemon.post_body("/api/files/local", "application/json", "{}").await;
    assert!((400..500).contains(&status), "{status}");

    let (_, list) = daemon.get("/api/jobs", None).await;
    assert_eq!(list["jobs"], serde_json::json!([]));
    let jobs_dir = daemon.data.path().join("jobs");
    assert!(!jobs_dir.exists() || std::fs::read_dir(&jobs_dir).unwrap().count() == 0);
    let incoming = daemon.data.path().join("incoming");
    assert!(!incoming.exists() || std::fs::read_dir(&incoming).unwrap().count() == 0, "staging left behind");
    for escaped in ["p.gcode", "x.gcode", "../p.gcode"] {
        assert!(!daemon.data.path().join(escaped).exists());
        assert!(!daemon.data.path().parent().unwrap().join(escaped).exists());
    }
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn spec_errors_name_the_field() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    let bad = r#"{"kind": "design", "name": "x", "shapes": ["camel"], "target": {"kind": "panel"},
        "profile": "generic-co2-40w", "material": "pla"}"#;
    let (status, body) = daemon.submit_json(bad).await;
    assert_eq!(status, 422);
    assert_eq!(body["field"], "profile", "{body}");
    let bad = r#"{"kind": "design", "name": "x", "shapes": [], "target": {"kind": "panel"}, "profile": "prusa-mk3s", "material": "pla", "copies": 0}"#;
    let (_, body) = daemon.submit_json(bad).await;
    let fields: Vec<_> =
        body["errors"].as_array().unwrap().iter().map(|e| e["field"].as_str().unwrap().to_owned()).collect();
    assert_eq!(fields, ["copies", "shapes"], "{body}");
    daemon.stop().await;
}
