//! Client commands: talk to a running daemon over its HTTP API.
use std::path::Path;

use anyhow::Context as _;
use dualtile_queue::{JobSpec, PrintSpec};
use serde_json::Value;

use crate::daemon_cli::{ClientArgs, JobArgs, JobsArgs, SubmitArgs};
use crate::failure::Failure;

const DEFAULT_SERVER: &str = "http://127.0.0.1:8090";

struct Client {
    base: String,
    key: Option<String>,
    http: reqwest::Client,
    runtime: tokio::runtime::Runtime,
}

impl Client {
    fn new(args: &ClientArgs) -> Result<Self, Failure> {
        let config = super::serve::load_config(args.config.as_deref())?;
        let base = args
            .server
            .clone()
            .or(config.client.server)
            .unwrap_or_else(|| DEFAULT_SERVER.to_owned())
            .trim_end_matches('/')
            .to_owned();
        if !base.starts_with("http://") {
            return Err(Failure::user(format!("--server `{base}`: expected an http:// URL")));
        }
        let key = std::env::var("DUALTILE_API_KEY").ok().filter(|k| !k.is_empty()).or(config.client.api_key);
        let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().context("runtime")?;
        Ok(Self { base, key, http: reqwest::Client::new(), runtime })
    }

    fn call(&self, request: reqwest::RequestBuilder) -> Result<Value, Failure> {
        let request = match &self.key {
            Some(key) => request.header("X-Api-Key", key),
            None => request,
        };
        self.runtime.block_on(async {
            let response = request
                .send()
                .await
                .map_err(|e| Failure::user(format!("cannot reach the daemon at {}: {e}", self.base)))?;
            let status = response.status();
            let body: Value = response.json().await.unwrap_or(Value::Null);
            if status.is_success() {
                return Ok(body);
            }
            let message = body.get("error").and_then(Value::as_str).unwrap_or("no message").to_owned();
            let field = body.get("field").and_then(Value::as_str).filter(|f| !f.is_empty());
            let line = match field {
                Some(field) => format!("{status}: {field}: {message}"),
                None => format!("{status}: {message}"),
            };
            if status.is_client_error() {
                Err(Failure::user(line))
            } else {
                Err(Failure::Internal(anyhow::anyhow!(line)))
            }
        })
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }
}

/// A file to upload: its name and contents.
type Upload = (String, Vec<u8>);

/// The spec to submit and the files it needs, read from `path`.
fn read_job(path: &Path, printer: Option<String>, copies: Option<u32>) -> Result<(JobSpec, Vec<Upload>), Failure> {
    let file_name = path.file_name().and_then(|n| n.to_str()).unwrap_or("").to_owned();
    let is_gcode = dualtile_queue::spec::has_gcode_extension(&file_name);
    let mut spec = if is_gcode {
        let name = path.file_stem().and_then(|n| n.to_str()).unwrap_or("print").to_owned();
        JobSpec::Print(PrintSpec { name, gcode: file_name, printer: None, copies: 1, priority: 0, material: None })
    } else {
        let text = std::fs::read_to_string(path).map_err(|e| Failure::user(format!("{}: {e}", path.display())))?;
        dualtile_pipeline::spec::parse(&text).map_err(|e| Failure::user(format!("{}: {e}", path.display())))?
    };
    match &mut spec {
        JobSpec::Print(p) => {
            p.printer = printer.or(p.printer.take());
            p.copies = copies.unwrap_or(p.copies);
        }
        JobSpec::Design(d) => {
            d.printer = printer.or(d.printer.take());
            d.copies = copies.unwrap_or(d.copies);
        }
    }
    spec.validate().map_err(|e| Failure::user(format!("{}: {e}", path.display())))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut files = Vec::new();
    for name in spec.required_files() {
        // A bare G-code file is its own only file; a spec names files beside it.
        let file = if is_gcode { path.to_owned() } else { folder.join(name) };
        let bytes = std::fs::read(&file).map_err(|e| Failure::user(format!("{}: {e}", file.display())))?;
        files.push((name.to_owned(), bytes));
    }
    Ok((spec, files))
}

pub fn submit(args: SubmitArgs) -> Result<(), Failure> {
    let client = Client::new(&args.client)?;
    let (spec, files) = read_job(&args.job, args.printer, args.copies)?;
    let spec_json = serde_json::to_string(&spec).context("encoding the spec")?;
    let mut form = reqwest::multipart::Form::new().text("spec", spec_json);
    for (name, bytes) in files {
        let part = reqwest::multipart::Part::bytes(bytes)
            .file_name(name)
            .mime_str("application/octet-stream")
            .context("mime")?;
        form = form.part("file", part);
    }
    let job = client.call(client.http.post(client.url("/api/jobs")).multipart(form))?;
    println!("{}", job["id"]);
    eprintln!("job {} `{}` is {}", job["id"], job["name"].as_str().unwrap_or(""), job["state"].as_str().unwrap_or(""));
    Ok(())
}

pub fn jobs(args: &JobsArgs) -> Result<(), Failure> {
    let client = Client::new(&args.client)?;
    let mut request = client.http.get(client.url("/api/jobs"));
    if let Some(state) = &args.state {
        request = request.query(&[("state", state)]);
    }
    let body = client.call(request)?;
    println!("{:>5}  {:<11} {:>5}  {:<12} {:<12} NAME", "ID", "STATE", "DONE", "OWNER", "PRINTER");
    for job in body["jobs"].as_array().into_iter().flatten() {
        println!(
            "{:>5}  {:<11} {:>4}%  {:<12} {:<12} {}",
            job["id"],
            job["state"].as_str().unwrap_or("?"),
            (job["progress"].as_f64().unwrap_or(0.0) * 100.0).round(),
            job["owner"].as_str().unwrap_or(""),
            job["printer"].as_str().unwrap_or("-"),
            job["name"].as_str().unwrap_or(""),
        );
    }
    Ok(())
}

pub fn job(args: &JobArgs) -> Result<(), Failure> {
    let client = Client::new(&args.client)?;
    let body = client.call(client.http.get(client.url(&format!("/api/jobs/{}", args.id))))?;
    println!("{}", serde_json::to_string_pretty(&body).context("printing")?);
    Ok(())
}

pub fn cancel(args: &JobArgs) -> Result<(), Failure> {
    let client = Client::new(&args.client)?;
    let body = client.call(client.http.post(client.url(&format!("/api/jobs/{}/cancel", args.id))))?;
    println!("job {} is {}", body["id"], body["state"].as_str().unwrap_or("?"));
    Ok(())
}

pub fn printers(args: &ClientArgs) -> Result<(), Failure> {
    let client = Client::new(args)?;
    let body = client.call(client.http.get(client.url("/api/printers")))?;
    println!(
        "{:<12} {:<14} {:<15} {:>5} {:>5}  {:>13}  {:>11}",
        "NAME", "STATE", "PROFILE", "JOB", "DONE", "NOZZLE °C", "BED °C"
    );
    for p in body["printers"].as_array().into_iter().flatten() {
        let t = &p["temperatures"];
        println!(
            "{:<12} {:<14} {:<15} {:>5} {:>4}%  {:>6.1}/{:<6.1}  {:>5.1}/{:<5.1}",
            p["name"].as_str().unwrap_or(""),
            p["state"].as_str().unwrap_or(""),
            p["profile"].as_str().unwrap_or(""),
            p["job"].as_i64().map_or_else(|| "-".to_owned(), |j| j.to_string()),
            (p["progress"].as_f64().unwrap_or(0.0) * 100.0).round(),
            t["nozzle_c"].as_f64().unwrap_or(0.0),
            t["nozzle_target_c"].as_f64().unwrap_or(0.0),
            t["bed_c"].as_f64().unwrap_or(0.0),
            t["bed_target_c"].as_f64().unwrap_or(0.0),
        );
        if let Some(message) = p["message"].as_str() {
            println!("{:<12} {message}", "");
        }
    }
    Ok(())
}
