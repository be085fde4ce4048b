//! Server time to render the dashboard's queue page with 1,000 jobs (goal:
//! under 50 ms). The page reports its own time in `Server-Timing` (store
//! read, thumbnail checks and render); the wall time of each request as the
//! client saw it is printed beside it.
//!
//!     cargo bench -p dualtile-api --bench queue_page
use std::time::Instant;

use dualtile_queue::store::Change;
use dualtile_queue::{JobSpec, JobState, NewJob, Store};

const JOBS: usize = 1000;
const ROUNDS: usize = 30;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let data = tempfile::tempdir().unwrap();
    let root = {
        let store = Store::open_shared(data.path()).unwrap();
        let root = store.add_user("root", true).unwrap().secret;
        for name in ["ann", "bob", "cy"] {
            store.add_user(name, false).unwrap();
        }
        let owners = ["ann", "bob", "cy", "root"];
        for i in 0..JOBS {
            let text =
                format!(r#"{{"kind": "print", "name": "part number {i} for the shelf", "gcode": "p{i}.gcode"}}"#);
            let spec = JobSpec::parse(&text).unwrap();
            // A mix of states, as a busy queue has (held: slicer uploads waiting for a Start).
            let held = i % 10 == 5;
            let job = store.insert(&NewJob { spec, owner: owners[i % 4].into(), files: None, held }).unwrap();
            let path: &[JobState] = match i % 5 {
                0 => &[],
                _ if held => &[],
                1 => &[JobState::Ready],
                2 => &[JobState::Ready, JobState::Printing, JobState::Done],
                3 => &[JobState::Failed],
                _ => &[JobState::Cancelled],
            };
            for &state in path {
                store.transition(job.id, state, Change::message(format!("step to {state}"))).unwrap();
            }
        }
        store.set_queue_paused(true).unwrap();
        root
    };
    let options = dualtile_api::Options {
        listen: "127.0.0.1:0".parse().unwrap(),
        data_dir: data.path().to_owned(),
        printers: Vec::new(),
        workers: 1,
        max_upload_bytes: 1 << 20,
        profiles: dualtile_profiles::ProfileSet::builtin().unwrap(),
        users: Vec::new(),
        web: dualtile_api::web::session::WebOptions::default(),
    };
    let pipeline = std::sync::Arc::new(dualtile_api::Fabrication::new(options.profiles.clone()));
    let running = dualtile_api::start(options, pipeline).await.unwrap();
    let base = format!("http://{}", running.addr);
    let http = reqwest::Client::builder().redirect(reqwest::redirect::Policy::none()).build().unwrap();
    let response = http.post(format!("{base}/signin")).form(&[("key", root.as_str())]).send().await.unwrap();
    let cookie = response.headers()["set-cookie"].to_str().unwrap().split(';').next().unwrap().to_owned();
    let (mut server, mut wall, mut size) = (Vec::new(), Vec::new(), 0);
    for round in 0..=ROUNDS {
        let start = Instant::now();
        let response = http.get(format!("{base}/")).header("cookie", &cookie).send().await.unwrap();
        assert_eq!(response.status(), 200);
        let timing = response.headers()["server-timing"].to_str().unwrap().to_owned();
        let body = response.text().await.unwrap();
        let elapsed = start.elapsed().as_secs_f64() * 1000.0;
        assert_eq!(body.matches("<tr id=\"job-").count(), JOBS);
        if round == 0 {
            continue; // warm-up: first statements prepared, pages faulted in
        }
        size = body.len();
        server.push(timing.trim_start_matches("queue;dur=").parse::<f64>().unwrap());
        wall.push(elapsed);
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "queue page, {JOBS} jobs, {} KB: server median {:.1} ms (min {:.1}, max {:.1}); request wall median {:.1} ms; {ROUNDS} rounds; load {}",
        size / 1024,
        median(server.clone()),
        server.iter().copied().fold(f64::MAX, f64::min),
        server.iter().copied().fold(0.0, f64::max),
        median(wall),
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    running.shutdown().await;
}
