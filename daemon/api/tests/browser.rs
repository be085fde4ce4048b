//! The dashboard in a real browser: Debian's headless Chromium driven over
//! WebDriver (chromedriver), against a daemon this test starts on a
//! loopback port with a simulated printer.
//!
//! Without Chromium the test fails when `CI` is set (CI installs it in
//! `.ci/run`) and is skipped with a printed reason elsewhere. Screenshots
//! of each page are written to `target/screenshots/`.
//!
//! Two variants: the full one (ignored by default; CI runs it in release)
//! computes and prints the camel/dog panel with the real pipeline; the dev
//! one walks the same pages with the real preview but a stand-in pipeline
//! for the job, so the dev-profile suite stays fast.
mod common;

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{Daemon, gcode, sim};
use dualtile_api::pipeline::{DesignOutput, PRINT_GCODE, Pipeline, RunContext};
use dualtile_pipeline::{Progress, Stage};
use dualtile_queue::DesignSpec;
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::json;

/// A running chromedriver and the browser session it drives.
struct Browser {
    client: Client,
    driver: Child,
    _profile: tempfile::TempDir,
    shots: PathBuf,
    prefix: &'static str,
}

impl Drop for Browser {
    fn drop(&mut self) {
        // The driver is our child: end it (and with it the browser) by its handle.
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

fn find(env: &str, candidates: &[&str]) -> Option<PathBuf> {
    if let Some(path) = std::env::var_os(env) {
        return Some(PathBuf::from(path)).filter(|p| p.is_file());
    }
    candidates.iter().map(PathBuf::from).find(|p| p.is_file())
}

/// Start chromedriver and a headless Chromium, or say why not: `None`
/// outside CI, a failure in CI.
async fn browser(prefix: &'static str) -> Option<Browser> {
    let chromium = find("DUALTILE_CHROMIUM", &["/usr/bin/chromium", "/usr/bin/chromium-browser"]);
    let driver = find("DUALTILE_CHROMEDRIVER", &["/usr/bin/chromedriver"]);
    let (Some(chromium), Some(driver)) = (chromium, driver) else {
        let why = "Chromium or chromedriver not found (apt-get install chromium chromium-driver, \
                   or set DUALTILE_CHROMIUM / DUALTILE_CHROMEDRIVER)";
        assert!(std::env::var_os("CI").is_none(), "{why}: the browser test must run in CI");
        eprintln!("SKIPPED browser test: {why}");
        return None;
    };
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let child = Command::new(&driver)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("starting {}: {e}", driver.display()));
    let profile = tempfile::tempdir().unwrap();
    let args = vec![
        "--headless".to_owned(),
        "--no-sandbox".into(),
        "--disable-gpu".into(),
        "--disable-quic".into(),
        "--no-first-run".into(),
        "--disable-background-networking".into(),
        "--disable-component-update".into(),
        "--disable-sync".into(),
        "--disable-dev-shm-usage".into(),
        "--window-size=1280,1000".into(),
        format!("--user-data-dir={}", profile.path().display()),
    ];
    let caps = json!({ "goog:chromeOptions": { "binary": chromium, "args": args } });
    let serde_json::Value::Object(caps) = caps else { unreachable!() };
    let url = format!("http://127.0.0.1:{port}");
    let started = Instant::now();
    let client = loop {
        let connector = hyper_util::client::legacy::connect::HttpConnector::new();
        match ClientBuilder::new(connector).capabilities(caps.clone()).connect(&url).await {
            Ok(client) => break client,
            Err(e) if started.elapsed() < Duration::from_secs(20) => {
                let _ = e;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(e) => panic!("cannot start a browser session through {}: {e}", driver.display()),
        }
    };
    let shots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/screenshots");
    std::fs::create_dir_all(&shots).unwrap();
    Some(Browser { client, driver: child, _profile: profile, shots, prefix })
}

impl Browser {
    async fn goto(&self, url: &str) {
        self.client.goto(url).await.unwrap_or_else(|e| panic!("{url}: {e}"));
    }

    async fn shot(&self, name: &str) {
        let png = self.client.screenshot().await.unwrap();
        let path = self.shots.join(format!("{}-{name}.png", self.prefix));
        std::fs::write(&path, png).unwrap();
        eprintln!("screenshot {}", path.display());
    }

    async fn css(&self, selector: &str) -> fantoccini::elements::Element {
        match self.client.wait().at_most(Duration::from_secs(20)).for_element(Locator::Css(selector)).await {
            Ok(element) => element,
            Err(e) => panic!("no `{selector}` on {:?}: {e}", self.client.current_url().await.ok()),
        }
    }

    /// Click `selector`; a live update may replace the element between
    /// finding and clicking it, so a stale element is looked up again.
    async fn click(&self, selector: &str) {
        for attempt in 1.. {
            match self.css(selector).await.click().await {
                Ok(()) => return,
                Err(e) if attempt < 5 && e.to_string().contains("stale element") => {
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
                Err(e) => panic!("clicking `{selector}`: {e}"),
            }
        }
    }

    async fn type_into(&self, selector: &str, text: &str) {
        let field = self.css(selector).await;
        field.clear().await.unwrap();
        field.send_keys(text).await.unwrap();
    }

    async fn js(&self, script: &str) -> serde_json::Value {
        self.client.execute(script, Vec::new()).await.unwrap_or_else(|e| panic!("{script}: {e}"))
    }

    /// Wait until `script` returns true.
    async fn until(&self, what: &str, timeout: Duration, script: &str) {
        let start = Instant::now();
        while self.js(script).await != json!(true) {
            if start.elapsed() > timeout {
                self.shot("failed").await;
                let text = self
                    .js("return document.querySelector('main') ? document.querySelector('main').innerText : '';")
                    .await;
                panic!("{what}: not within {timeout:?}; the page says:\n{}", text.as_str().unwrap_or(""));
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    async fn path(&self) -> String {
        self.client.current_url().await.unwrap().path().to_owned()
    }

    async fn sign_in(&self, base: &str, key: &str) {
        self.goto(&format!("{base}/signin")).await;
        self.type_into("#key", key).await;
        self.click("#signin").await;
        self.until(
            "the sign-in answer",
            Duration::from_secs(10),
            "return location.pathname !== '/signin' || !!document.getElementById('signin-error');",
        )
        .await;
    }
}

/// A stand-in pipeline for the dev variant: a tiling picture, a report and
/// a short G-code, in a second.
#[derive(Debug)]
struct Quick;

impl Pipeline for Quick {
    fn run(&self, spec: &DesignSpec, ctx: &RunContext<'_>) -> Result<DesignOutput, String> {
        for i in 1..=5 {
            (ctx.progress)(Progress {
                stage: Stage::Tiling,
                fraction: f64::from(i) / 5.0,
                overall: f64::from(i) / 10.0,
            });
            std::thread::sleep(Duration::from_millis(200));
        }
        let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
        let profiles = dualtile_profiles::ProfileSet::builtin().map_err(|e| e.to_string())?;
        let inputs = dualtile_pipeline::Inputs { files: ctx.job_dir, profiles: &profiles };
        let cancel = dualtile_pipeline::Cancel::new();
        let quiet = |_: Progress| {};
        let report = dualtile_pipeline::preview::preview(
            spec,
            &inputs,
            dir.path(),
            dualtile_pipeline::Control::new(&quiet, &cancel),
        )
        .map_err(|e| e.to_string())?;
        std::fs::copy(dir.path().join("tiling.png"), ctx.job_dir.join("tiling.png")).map_err(|e| e.to_string())?;
        let text =
            format!("; filament used [g] = 1.20\n; estimated printing time (normal mode) = 2m 0s\n{}", gcode(2000));
        std::fs::write(ctx.job_dir.join(PRINT_GCODE), text).map_err(|e| e.to_string())?;
        let summary = report.one_line();
        Ok(DesignOutput { artifacts: vec!["tiling.png".into(), PRINT_GCODE.into()], summary, print_size_mm: None })
    }
}

/// The whole walk through the dashboard.
async fn scenario(pipeline: Arc<dyn Pipeline>, prefix: &'static str, job_timeout: Duration) {
    let Some(b) = browser(prefix).await else { return };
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
        |options| options.workers = 1,
    )
    .await;
    let (root, ann, bob) = (keys[0].clone(), keys[1].clone(), keys[2].clone());
    let base = daemon.base.clone();

    // A wrong key is answered on the sign-in page.
    b.goto(&format!("{base}/")).await;
    assert_eq!(b.path().await, "/signin");
    b.shot("signin").await;
    b.sign_in(&base, "dtk_not-a-key").await;
    let error = b.css("#signin-error").await.text().await.unwrap();
    assert!(error.contains("not valid"), "{error}");
    b.shot("signin-error").await;

    // Ann signs in and designs the camel/dog panel through the form.
    b.sign_in(&base, &ann).await;
    assert_eq!(b.path().await, "/");
    b.goto(&format!("{base}/new")).await;
    b.click("#s1-camel").await;
    b.click("#s2-dog").await;
    b.click("input[name=target][value=panel]").await;
    b.type_into("#width_mm", "150").await;
    b.type_into("#height_mm", "100").await;
    b.type_into("#name", "camel and dog panel").await;
    b.click("#preview-button").await;
    let started = Instant::now();
    b.until("the preview is computed", job_timeout, "return !!document.querySelector('#preview[data-ok]');").await;
    let problems = b.js("return document.getElementById('preview').dataset.ok === 'true' ? '' : document.getElementById('preview').innerText;").await;
    assert_eq!(problems, json!(""), "the preview failed");
    b.until(
        "the preview picture loads",
        Duration::from_secs(10),
        "const i = document.querySelector('#preview img.preview'); return !!i && i.complete && i.naturalWidth > 0;",
    )
    .await;
    eprintln!("{prefix}: preview shown after {:.1} s", started.elapsed().as_secs_f64());
    let fidelity = b.css("#fidelity").await.text().await.unwrap();
    assert!(fidelity.contains("camel + dog") && fidelity.contains("fidelity"), "{fidelity}");
    // The target, the machine and the preview in one picture.
    b.js("document.querySelectorAll('fieldset')[1].scrollIntoView(); return true;").await;
    b.shot("new").await;
    // The admin pauses the queue so that the job page opens on a queued
    // job: every later state must then arrive over the event stream.
    assert_eq!(daemon.post("/api/queue/pause", Some(&root)).await.0, 200);
    b.click("#submit-button").await;
    b.until("the job page", Duration::from_secs(10), "return location.pathname.startsWith('/jobs/');").await;
    let id: i64 = b.path().await.trim_start_matches("/jobs/").parse().unwrap();
    b.js("window.__notReloaded = true; return true;").await;
    b.until(
        "the queued job page listens to the events",
        Duration::from_secs(10),
        "return document.documentElement.dataset.live === 'open' && document.getElementById('job-state').textContent === 'queued';",
    )
    .await;
    assert_eq!(daemon.post("/api/queue/resume", Some(&root)).await.0, 200);

    // The job goes through its states on the page, live.
    let started = Instant::now();
    b.until(
        "the job is done",
        job_timeout,
        "const s = document.getElementById('job-state'); return !!s && s.textContent === 'done';",
    )
    .await;
    eprintln!("{prefix}: job {id} done {:.1} s after submission", started.elapsed().as_secs_f64());
    assert_eq!(b.js("return window.__notReloaded === true;").await, json!(true), "the page was reloaded");
    let history = b.js("return [...document.querySelectorAll('#history li')].map(l => l.dataset.state);").await;
    assert_eq!(history, json!(["queued", "computing", "ready", "printing", "done"]));
    let live = b.js("return document.documentElement.dataset.liveStates || '';").await;
    let live: Vec<String> = live
        .as_str()
        .unwrap()
        .split_whitespace()
        .filter_map(|s| s.strip_prefix(&format!("{id}:")))
        .map(str::to_owned)
        .collect();
    let mut seen: Vec<&str> = live.iter().map(String::as_str).collect();
    seen.dedup();
    assert_eq!(seen, ["computing", "ready", "printing", "done"], "states seen live after `queued`: {live:?}");
    b.until(
        "the tiling picture on the job page",
        Duration::from_secs(10),
        "const i = document.querySelector('.pictures img'); return !!i && i.complete && i.naturalWidth > 0;",
    )
    .await;
    b.shot("job").await;

    // A second job of Ann's, cancelled from the queue; one of Bob's she cannot touch.
    // With the queue paused both wait, queued, whatever the simulated
    // printer's speed: Ann cancels hers from the queue page.
    assert_eq!(daemon.post("/api/queue/pause", Some(&root)).await.0, 200);
    let slow = "M104 S200\nG4 S8\nM104 S0\n";
    let (status, second) = daemon.submit_print("ann-second", slow, "", Some(&ann)).await;
    assert_eq!(status, 201, "{second}");
    let second = second["id"].as_i64().unwrap();
    let (status, bobs) = daemon.submit_print("bob-part", slow, "", Some(&bob)).await;
    assert_eq!(status, 201, "{bobs}");
    let bobs = bobs["id"].as_i64().unwrap();
    b.goto(&format!("{base}/")).await;
    b.until(
        "the second job waits",
        Duration::from_secs(20),
        &format!("const r = document.getElementById('job-{second}'); return !!r && r.dataset.state === 'queued';"),
    )
    .await;
    // Read in one script: live updates replace rows between WebDriver calls.
    let bob_row = b
        .js(&format!(
            "const r = document.getElementById('job-{bobs}'); return [r.querySelectorAll('button').length, r.innerText];"
        ))
        .await;
    assert_eq!(bob_row[0], json!(0), "Ann has buttons on Bob's job");
    let row = bob_row[1].as_str().unwrap();
    assert!(row.contains("bob") && !row.contains("bob-part"), "{row}");
    let response = reqwest::Client::new()
        .post(daemon.url(&format!("/api/jobs/{bobs}/cancel")))
        .header("x-api-key", &ann)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 403, "the API lets Ann cancel Bob's job");
    b.click(&format!("#job-{second} button.cancel")).await;
    b.until(
        "the second job is cancelled",
        Duration::from_secs(20),
        &format!("const r = document.getElementById('job-{second}'); return !!r && r.dataset.state === 'cancelled';"),
    )
    .await;
    b.shot("queue").await;
    assert_eq!(daemon.post("/api/queue/resume", Some(&root)).await.0, 200);
    b.goto(&format!("{base}/printers")).await;
    b.css("#printers").await;
    b.shot("printers").await;

    // Signing out ends the session: the old cookie gets 401.
    let cookie = b
        .client
        .get_named_cookie(dualtile_api::web::session::COOKIE)
        .await
        .expect("the session cookie (HttpOnly, but WebDriver sees it)");
    assert_eq!(cookie.http_only(), Some(true));
    assert_eq!(cookie.same_site(), Some(cookie::SameSite::Strict));
    let old = format!("{}={}", cookie.name(), cookie.value());
    b.click("#signout").await;
    b.until("signed out", Duration::from_secs(10), "return location.pathname === '/signin';").await;
    let response = reqwest::Client::new().get(daemon.url("/api/jobs")).header("cookie", &old).send().await.unwrap();
    assert_eq!(response.status(), 401, "the old cookie still works");

    // The admin's pages.
    b.sign_in(&base, &root).await;
    b.goto(&format!("{base}/admin")).await;
    b.css("#users").await;
    b.shot("admin").await;
    b.goto(&format!("{base}/jobs/{id}")).await;
    b.css("#history").await;
    daemon.post(&format!("/api/jobs/{bobs}/cancel"), Some(&root)).await;
    daemon.stop().await;
}

/// The dev-profile walk: real preview, stand-in job pipeline.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_dashboard_in_chromium() {
    scenario(Arc::new(Quick), "dev", Duration::from_secs(120)).await;
}

/// The walk: the camel/dog panel computed by the real pipeline and
/// printed on the simulated printer (CI runs it in release).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "computes a real panel: run in release (`cargo test --release -p dualtile-api --test browser -- --ignored`)"]
async fn the_camel_dog_panel_through_the_dashboard_in_chromium() {
    scenario(common::fabrication(), "release", Duration::from_secs(600)).await;
}
