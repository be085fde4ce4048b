//! A daemon on an ephemeral port with simulated printers, and helpers to
//! talk to it over real HTTP.
#![allow(dead_code)]
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use dualtile_api::pipeline::Pipeline;
use dualtile_api::{Fabrication, Options, PrinterConfig, Running};
use serde_json::Value;

#[derive(Debug)]
pub struct Daemon {
    pub running: Option<Running>,
    pub base: String,
    pub http: reqwest::Client,
    pub data: tempfile::TempDir,
}

pub fn sim(name: &str, ms_per_line: u64) -> PrinterConfig {
    PrinterConfig {
        name: name.into(),
        profile: "prusa-mk3s".into(),
        port: "sim".into(),
        baud: None,
        sim_ms_per_line: Some(ms_per_line),
        sim_speed: None,
        material: None,
    }
}

pub fn options(data: &Path, printers: Vec<PrinterConfig>) -> Options {
    Options {
        listen: "127.0.0.1:0".parse().unwrap(),
        data_dir: data.to_owned(),
        printers,
        workers: 2,
        max_upload_bytes: 256 * 1024,
        profiles: dualtile_profiles::ProfileSet::builtin().unwrap(),
        users: Vec::new(),
        web: dualtile_api::web::session::WebOptions::default(),
    }
}

/// The daemon's real pipeline over the shipped profiles.
pub fn fabrication() -> Arc<dyn Pipeline> {
    Arc::new(Fabrication::new(dualtile_profiles::ProfileSet::builtin().unwrap()))
}

impl Daemon {
    pub async fn start(printers: Vec<PrinterConfig>) -> Self {
        Self::start_with(printers, fabrication(), |_| {}).await
    }

    /// Start with `pipeline`; `prepare` runs on the data folder first (to add users, say).
    pub async fn start_with(
        printers: Vec<PrinterConfig>,
        pipeline: Arc<dyn Pipeline>,
        prepare: impl FnOnce(&Path),
    ) -> Self {
        Self::start_configured(printers, pipeline, prepare, |_| {}).await
    }

    /// [`Daemon::start_with`], with `configure` changing the options last (the worker count, say).
    pub async fn start_configured(
        printers: Vec<PrinterConfig>,
        pipeline: Arc<dyn Pipeline>,
        prepare: impl FnOnce(&Path),
        configure: impl FnOnce(&mut Options),
    ) -> Self {
        let data = tempfile::tempdir().unwrap();
        prepare(data.path());
        let mut options = options(data.path(), printers);
        configure(&mut options);
        let running = dualtile_api::start(options, pipeline).await.unwrap();
        let base = format!("http://{}", running.addr);
        Self { running: Some(running), base, http: reqwest::Client::new(), data }
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// What the simulated firmware of `printer` executed, with the line numbers it came under.
    pub fn sim_executed(&self, printer: &str) -> Vec<dualtile_marlin::sim::Executed> {
        self.running.as_ref().unwrap().sim_logs[printer].executed()
    }

    /// The G-code the simulated firmware of `printer` executed, without the
    /// host protocol's own commands (line-number reset, temperature reports).
    pub fn sim_log(&self, printer: &str) -> Vec<String> {
        self.sim_executed(printer).into_iter().map(|e| e.command).filter(|c| !is_protocol(c)).collect()
    }

    pub async fn get(&self, path: &str, key: Option<&str>) -> (u16, Value) {
        reply(self.http.get(self.url(path)), key).await
    }

    pub async fn post(&self, path: &str, key: Option<&str>) -> (u16, Value) {
        reply(self.http.post(self.url(path)), key).await
    }

    /// POST `body` to `path` as `content_type`.
    pub async fn post_body(&self, path: &str, content_type: &str, body: impl Into<reqwest::Body>) -> (u16, Value) {
        reply(self.http.post(self.url(path)).header("content-type", content_type).body(body), None).await
    }

    /// Submit a job spec as JSON.
    pub async fn submit_json(&self, spec: impl Into<reqwest::Body>) -> (u16, Value) {
        self.post_body("/api/jobs", "application/json", spec).await
    }

    /// Submit a job spec as JSON that the daemon must accept; the new job's id.
    pub async fn submit_accepted(&self, spec: impl Into<reqwest::Body>) -> i64 {
        let (status, job) = self.submit_json(spec).await;
        assert_eq!(status, 201);
        job["id"].as_i64().unwrap()
    }

    /// Submit a print job: spec and G-code as multipart.
    pub async fn submit_print(&self, name: &str, gcode: &str, extra: &str, key: Option<&str>) -> (u16, Value) {
        let spec = format!(r#"{{"kind": "print", "name": "{name}", "gcode": "{name}.gcode"{extra}}}"#);
        let form = reqwest::multipart::Form::new().text("spec", spec).part(
            "file",
            reqwest::multipart::Part::bytes(gcode.as_bytes().to_vec())
                .file_name(format!("{name}.gcode"))
                .mime_str("application/octet-stream")
                .unwrap(),
        );
        self.send_form(self.http.post(self.url("/api/jobs")), form, key).await
    }

    pub async fn send_form(
        &self,
        request: reqwest::RequestBuilder,
        form: reqwest::multipart::Form,
        key: Option<&str>,
    ) -> (u16, Value) {
        reply(request.multipart(form), key).await
    }

    /// Poll job `id` until `done(job)` holds; panics after 20 s.
    pub async fn wait_job(&self, id: i64, key: Option<&str>, done: impl Fn(&Value) -> bool) -> Value {
        let start = Instant::now();
        loop {
            let (status, job) = self.get(&format!("/api/jobs/{id}"), key).await;
            assert_eq!(status, 200, "{job}");
            if done(&job) {
                return job;
            }
            assert!(start.elapsed() < Duration::from_secs(20), "job {id} stuck: {job}");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    pub async fn stop(mut self) {
        if let Some(running) = self.running.take() {
            running.shutdown().await;
        }
    }
}

/// Send `request`, as the user with `key` if given: the status and the JSON reply (`Null` if it is not JSON).
async fn reply(request: reqwest::RequestBuilder, key: Option<&str>) -> (u16, Value) {
    let request = match key {
        Some(key) => request.header("X-Api-Key", key),
        None => request,
    };
    let response = request.send().await.unwrap();
    let status = response.status().as_u16();
    (status, response.json().await.unwrap_or(Value::Null))
}

/// `lines` G-code moves after a heat-up, each distinct so order can be checked.
pub fn gcode(lines: usize) -> String {
    let mut text = String::from("; test part\nM104 S215 ; nozzle\nM140 S60\nG28\n");
    for i in 0..lines {
        let _ = writeln!(text, "G1 X{:.1} Y{:.1} E0.05 ; move {i}", (i % 200) as f64, (i / 200) as f64);
    }
    text.push_str("M104 S0\nM140 S0\n");
    text
}

/// The G-code commands a printer should receive for `text`.
pub fn commands(text: &str) -> Vec<String> {
    dualtile_marlin::host::gcode_lines(text)
}

/// Commands the host sends on its own: `M110` (line numbers), `M155`
/// (temperature auto-report) and `M105` (status pokes and polls).
pub fn is_protocol(command: &str) -> bool {
    matches!(command.split_whitespace().next(), Some("M110" | "M155" | "M105"))
}

pub fn state(job: &Value) -> &str {
    job["state"].as_str().unwrap_or("")
}
