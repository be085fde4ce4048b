//! Cancelling a design job while the real pipeline computes it: the worker
//! stops inside the running stage (not at the next stage boundary), the job
//! stays `cancelled`, nothing it computed is published, and its worker slot
//! takes the next job.
mod common;

use std::time::{Duration, Instant};

use common::{Daemon, fabrication, sim, state};

/// A large panel for the MK3S (the main job's is 150 × 100 mm at half
/// scale and takes about 6 s in the dev profile; this one slices far more),
/// so a cancel lands mid-stage and a worker that ran on would be seen.
fn panel(name: &str) -> String {
    format!(
        r#"{{"kind": "design", "name": "{name}", "shapes": ["camel", "dog"], "target": {{"kind": "panel", "size_mm": [240, 200]}},
            "profile": "prusa-mk3s", "material": "pla"}}"#
    )
}

/// Every entry of the job's folder, hidden ones (a run's staging folder) included.
fn entries(daemon: &Daemon, id: i64) -> Vec<String> {
    let dir = daemon.data.path().join("jobs").join(id.to_string());
    let Ok(read) = std::fs::read_dir(dir) else { return Vec::new() };
    read.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_a_computing_job_stops_its_worker_promptly_and_publishes_nothing() {
    let daemon = Daemon::start_configured(vec![sim("sim", 0)], fabrication(), |_| {}, |o| o.workers = 1).await;
    let first = daemon.submit_accepted(panel("first")).await;
    let second = daemon.submit_accepted(panel("second")).await;
    daemon.wait_job(first, None, |j| state(j) == "computing").await;
    // The run has begun when its staging folder exists; let the search get going.
    let start = Instant::now();
    while !entries(&daemon, first).iter().any(|n| n.starts_with(".partial-run-")) {
        assert!(start.elapsed() < Duration::from_secs(20), "the run never started");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (_, queued) = daemon.get(&format!("/api/jobs/{second}"), None).await;
    assert_eq!(state(&queued), "queued", "one worker: the second job waits");

    let (status, job) = daemon.post(&format!("/api/jobs/{first}/cancel"), None).await;
    assert_eq!(status, 200, "{job}");
    let cancelled_at = Instant::now();
    // The worker is free once the second job computes.
    daemon.wait_job(second, None, |j| state(j) == "computing").await;
    let freed_after = cancelled_at.elapsed();
    assert!(freed_after < Duration::from_secs(5), "the worker took {freed_after:?} to stop");

    let (_, job) = daemon.get(&format!("/api/jobs/{first}"), None).await;
    assert_eq!(state(&job), "cancelled", "{job}");
    assert_eq!(job["artifacts"], serde_json::json!([]), "{job}");
    // The stopped run removed its staging folder too: nothing of it is left.
    assert_eq!(entries(&daemon, first), Vec::<String>::new());
    let (status, _) = daemon.get(&format!("/api/jobs/{first}/artifacts/tiling.json"), None).await;
    assert_eq!(status, 404);

    // A moment later it is still cancelled: the stopped run did not overwrite the state.
    tokio::time::sleep(Duration::from_millis(200)).await;
    let (_, job) = daemon.get(&format!("/api/jobs/{first}"), None).await;
    assert_eq!(state(&job), "cancelled", "{job}");
    let (status, _) = daemon.post(&format!("/api/jobs/{second}/cancel"), None).await;
    assert_eq!(status, 200);
    daemon.stop().await;
}
