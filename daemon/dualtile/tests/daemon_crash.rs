//! `kill -9` under load: the real binary is killed at random moments while a
//! client submits jobs; after each restart every acknowledged job must be
//! there exactly once, and no print cut short may be resumed.
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde_json::Value;

struct Server {
    child: Child,
    base: String,
}

fn start(data: &Path) -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dualtile"))
        .args(["serve", "--listen", "127.0.0.1:0", "--data"])
        .arg(data)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("dualtile serve starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let base = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_owned();
    Server { child, base }
}

/// A small, seeded generator: the seed is printed so a failure can be rerun.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

fn gcode(lines: usize) -> String {
    let mut text = String::from("M104 S200\n");
    for i in 0..lines {
        let _ = writeln!(text, "G1 X{i} Y1 E0.1");
    }
    text
}

async fn submit(http: &reqwest::Client, base: &str, name: &str, lines: usize) -> Option<i64> {
    let spec = format!(r#"{{"kind": "print", "name": "{name}", "gcode": "{name}.gcode"}}"#);
    let form = reqwest::multipart::Form::new()
        .text("spec", spec)
        .part("file", reqwest::multipart::Part::bytes(gcode(lines).into_bytes()).file_name(format!("{name}.gcode")));
    let response = http.post(format!("{base}/api/jobs")).multipart(form).send().await.ok()?;
    if response.status() != 201 {
        return None;
    }
    // Acknowledged only once the whole answer arrived.
    let body: Value = response.json().await.ok()?;
    body["id"].as_i64()
}

async fn all_jobs(http: &reqwest::Client, base: &str) -> Vec<Value> {
    let body: Value = http.get(format!("{base}/api/jobs")).send().await.unwrap().json().await.unwrap();
    body["jobs"].as_array().unwrap().clone()
}

fn crash_rounds(rounds: usize) {
    let seed = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_nanos() as u64 | 1;
    eprintln!("crash test seed {seed}");
    let mut rng = Rng(seed);
    let data = tempfile::tempdir().unwrap();
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let http = reqwest::Client::builder().timeout(Duration::from_secs(5)).build().unwrap();
    let mut acked: BTreeMap<String, i64> = BTreeMap::new();
    let mut finished: BTreeMap<i64, String> = BTreeMap::new();
    let mut counter = 0;
    for round in 0..rounds {
        let mut server = start(data.path());
        // Recovery happened before the server listened: no job may be printing.
        let jobs = runtime.block_on(all_jobs(&http, &server.base));
        check(&jobs, &acked, &finished);
        remember_finished(&jobs, &mut finished);
        let kill_after = Duration::from_millis(100 + rng.next() % 400);
        let started = Instant::now();
        // Submissions race the kill; several in flight at once.
        runtime.block_on(async {
            let mut pending = tokio::task::JoinSet::new();
            while started.elapsed() < kill_after {
                while pending.len() < 4 {
                    counter += 1;
                    let name = format!("r{round}-{counter}");
                    let lines = 50 + (rng.next() % 400) as usize;
                    let (http, base) = (http.clone(), server.base.clone());
                    pending.spawn(async move { (name.clone(), submit(&http, &base, &name, lines).await) });
                }
                if let Some(Ok((name, Some(id)))) = pending.join_next().await {
                    acked.insert(name, id);
                }
            }
            server.child.kill().expect("SIGKILL");
            server.child.wait().unwrap();
            while let Some(result) = pending.join_next().await {
                if let Ok((name, Some(id))) = result {
                    acked.insert(name, id);
                }
            }
        });
    }
    let mut server = start(data.path());
    let jobs = runtime.block_on(all_jobs(&http, &server.base));
    check(&jobs, &acked, &finished);
    assert!(!acked.is_empty(), "no submission was acknowledged before the kills");
    let mut states: BTreeMap<&str, usize> = BTreeMap::new();
    for job in &jobs {
        *states.entry(job["state"].as_str().unwrap()).or_default() += 1;
    }
    eprintln!("{} acknowledged, {} stored, by state {states:?}", acked.len(), jobs.len());
    let _ = server.child.kill();
    let _ = server.child.wait();
}

fn remember_finished(jobs: &[Value], finished: &mut BTreeMap<i64, String>) {
    for job in jobs {
        let state = job["state"].as_str().unwrap();
        if matches!(state, "done" | "interrupted" | "failed" | "cancelled") {
            finished.insert(job["id"].as_i64().unwrap(), state.to_owned());
        }
    }
}

/// Every acknowledged job exactly once under its id; names never repeat;
/// nothing printing right after recovery; a finished or interrupted job
/// never runs again.
fn check(jobs: &[Value], acked: &BTreeMap<String, i64>, finished: &BTreeMap<i64, String>) {
    let mut by_name: BTreeMap<&str, Vec<i64>> = BTreeMap::new();
    for job in jobs {
        by_name.entry(job["name"].as_str().unwrap()).or_default().push(job["id"].as_i64().unwrap());
        assert_ne!(job["state"], "printing", "a print survived a kill: {job}");
        assert_ne!(job["state"], "computing", "a computation survived a kill: {job}");
    }
    for (name, ids) in &by_name {
        assert_eq!(ids.len(), 1, "job `{name}` stored {} times", ids.len());
    }
    for (name, id) in acked {
        assert_eq!(by_name.get(name.as_str()), Some(&vec![*id]), "acknowledged job `{name}` ({id}) lost");
    }
    for (id, state) in finished {
        let job = jobs.iter().find(|j| j["id"] == *id).unwrap();
        assert_eq!(job["state"], state.as_str(), "job {id} ran again after it was {state}: {job}");
    }
}

#[test]
fn no_acknowledged_job_is_lost_or_duplicated_across_kill_9() {
    crash_rounds(3);
}

#[test]
#[ignore = "heavy: 25 kill rounds; run in release mode in CI"]
fn many_kill_9_rounds() {
    crash_rounds(25);
}

#[test]
fn sigterm_stops_cleanly() {
    let data = tempfile::tempdir().unwrap();
    let mut server = start(data.path());
    let status = Command::new("kill").args(["-TERM", &server.child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        if let Some(status) = server.child.try_wait().unwrap() {
            assert!(status.success(), "{status}");
            break;
        }
        assert!(Instant::now() < deadline, "did not stop on SIGTERM");
        std::thread::sleep(Duration::from_millis(20));
    }
}
