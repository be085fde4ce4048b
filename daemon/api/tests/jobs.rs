//! Jobs through the HTTP API, end to end, against simulated printers.
mod common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{Daemon, commands, gcode, sim, state};
use dualtile_api::pipeline::{DesignOutput, PRINT_GCODE, Pipeline, RunContext};
use dualtile_pipeline::{Progress, Stage};
use dualtile_queue::DesignSpec;
use tokio_stream::StreamExt as _;

/// A stand-in pipeline for the tests: makes a small G-code file from the
/// spec, so the compute → print path is exercised apart from the slicer's
/// speed (a real panel takes minutes in the dev profile).
#[derive(Debug)]
struct TestPipeline;

impl Pipeline for TestPipeline {
    fn run(&self, spec: &DesignSpec, ctx: &RunContext<'_>) -> Result<DesignOutput, String> {
        (ctx.progress)(Progress { stage: Stage::Slice, fraction: 0.5, overall: 0.5 });
        let text = format!("; {}\n{}", spec.name, gcode(20));
        std::fs::write(ctx.job_dir.join(PRINT_GCODE), text).map_err(|e| e.to_string())?;
        std::fs::write(ctx.job_dir.join("preview.svg"), "<svg/>").map_err(|e| e.to_string())?;
        Ok(DesignOutput {
            artifacts: vec![PRINT_GCODE.into(), "preview.svg".into()],
            summary: "test pipeline".into(),
            print_size_mm: Some([10.0, 10.0, 1.0]),
        })
    }
}

const DESIGN: &str = r#"{"kind": "design", "name": "camel dog", "shapes": ["camel", "dog"],
    "target": {"kind": "panel"}, "profile": "prusa-mk3s", "material": "pla", "print": true}"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_print_job_goes_queued_ready_printing_done_and_every_command_reaches_the_printer() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    let mut events = daemon.http.get(daemon.url("/api/events")).send().await.unwrap().bytes_stream();
    let text = gcode(300);
    let (status, job) = daemon.submit_print("part", &text, "", None).await;
    assert_eq!(status, 201, "{job}");
    let id = job["id"].as_i64().unwrap();
    let job = daemon.wait_job(id, None, |j| state(j) == "done").await;
    assert_eq!(job["printer"], "sim");
    assert_eq!(job["progress"], 1.0);
    assert_eq!(job["artifacts"], serde_json::json!(["part.gcode"]));
    // The simulated firmware executed every G-code line exactly once, in
    // order, each under its own line number: the Marlin protocol carried it.
    let executed: Vec<_> =
        daemon.sim_executed("sim").into_iter().filter(|e| !common::is_protocol(&e.command)).collect();
    let executed_commands: Vec<String> = executed.iter().map(|e| e.command.clone()).collect();
    assert_eq!(executed_commands, commands(&text));
    let numbers: Vec<i64> = executed.iter().map(|e| e.line.expect("every job line is numbered")).collect();
    assert!(numbers.windows(2).all(|w| w[0] < w[1]), "line numbers not increasing: {numbers:?}");

    // The event stream told the same story, in order.
    let mut seen = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut buffer = String::new();
    while !seen.contains(&"done".to_owned()) && Instant::now() < deadline {
        let chunk = tokio::time::timeout(Duration::from_secs(5), events.next()).await.unwrap().unwrap().unwrap();
        buffer.push_str(&String::from_utf8_lossy(&chunk));
        while let Some(end) = buffer.find("\n\n") {
            let message: String = buffer.drain(..end + 2).collect();
            if let Some(data) = message.lines().find_map(|l| l.strip_prefix("data: "))
                && message.contains("event: job")
            {
                let event: serde_json::Value = serde_json::from_str(data).unwrap();
                if event["job"]["id"] == id {
                    seen.push(event["job"]["state"].as_str().unwrap().to_owned());
                }
            }
        }
    }
    assert_eq!(seen, ["queued", "ready", "printing", "done"]);
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_design_job_is_computed_then_printed() {
    let daemon = Daemon::start_with(vec![sim("sim", 0)], Arc::new(TestPipeline), |_| {}).await;
    let id = daemon.submit_accepted(DESIGN).await;
    let job = daemon.wait_job(id, None, |j| state(j) == "done").await;
    assert_eq!(job["artifacts"], serde_json::json!(["preview.svg", "print.gcode"]));
    assert_eq!(daemon.sim_log("sim")[0], "M104 S215");
    let svg =
        daemon.http.get(daemon.url(&format!("/api/jobs/{}/artifacts/preview.svg", job["id"]))).send().await.unwrap();
    assert_eq!(svg.status(), 200);
    assert_eq!(svg.bytes().await.unwrap().as_ref(), b"<svg/>");
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_option_section_no_stage_reads_is_refused_at_submission_and_nothing_is_stored() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    for section in ["fem", "gcode", "laser", "magic"] {
        let body = format!(
            r#"{{"kind": "design", "name": "x", "shapes": ["camel", "dog"], "target": {{"kind": "tiling"}}, "profile": "prusa-mk3s", "material": "pla", "options": {{"{section}": {{"x": 1}}}}}}"#
        );
        let (status, error) = daemon.submit_json(body).await;
        assert_eq!(status, 422, "{section}");
        assert_eq!(error["field"], format!("options.{section}"), "{error}");
    }
    let (_, jobs) = daemon.get("/api/jobs", None).await;
    assert_eq!(jobs["jobs"], serde_json::json!([]));
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_tiling_job_is_computed_by_the_real_pipeline_with_stage_progress() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    let mut events = daemon.http.get(daemon.url("/api/events")).send().await.unwrap().bytes_stream();
    let body = r#"{"kind": "design", "name": "camel dog", "shapes": ["camel", "dog"],
        "target": {"kind": "tiling"}, "profile": "prusa-mk3s", "material": "pla",
        "options": {"tiling": {"rule": "flip1"}}}"#;
    let id = daemon.submit_accepted(body).await;
    let job = daemon.wait_job(id, None, |j| state(j) == "done" || state(j) == "failed").await;
    assert_eq!(state(&job), "done", "{job}");
    assert_eq!(
        job["artifacts"],
        serde_json::json!(["fidelity.png", "report.json", "tiling.json", "tiling.png", "tiling.svg"])
    );
    assert!(job["message"].as_str().unwrap().contains("flip1 tiling"), "{job}");
    let tiling = daemon.http.get(daemon.url(&format!("/api/jobs/{id}/artifacts/tiling.json"))).send().await.unwrap();
    let tiling: serde_json::Value = tiling.json().await.unwrap();
    assert_eq!(
        (&tiling["primary"], &tiling["secondary"], &tiling["rule"]),
        (&"camel".into(), &"dog".into(), &"flip1".into())
    );
    assert!(daemon.sim_log("sim").is_empty(), "a tiling job prints nothing");

    // The event stream carried the stage's start and end.
    let mut fractions = Vec::new();
    let mut buffer = String::new();
    while !fractions.contains(&1.0) {
        let chunk = tokio::time::timeout(Duration::from_secs(5), events.next()).await.unwrap().unwrap().unwrap();
        buffer.push_str(&String::from_utf8_lossy(&chunk));
        while let Some(end) = buffer.find("\n\n") {
            let message: String = buffer.drain(..end + 2).collect();
            if let Some(data) = message.lines().find_map(|l| l.strip_prefix("data: "))
                && message.contains("event: progress")
            {
                let event: serde_json::Value = serde_json::from_str(data).unwrap();
                assert_eq!(event["stage"], "tiling", "{event}");
                fractions.push(event["stage_progress"].as_f64().unwrap());
            }
        }
    }
    assert_eq!(fractions.first(), Some(&0.0), "{fractions:?}");
    assert!(fractions.windows(2).all(|w| w[0] <= w[1]), "{fractions:?}");
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_printers_print_at_the_same_time() {
    let daemon = Daemon::start(vec![sim("a", 3), sim("b", 3)]).await;
    let text = gcode(150);
    let (_, one) = daemon.submit_print("one", &text, "", None).await;
    let (_, two) = daemon.submit_print("two", &text, "", None).await;
    let start = Instant::now();
    let mut both = false;
    while !both && start.elapsed() < Duration::from_secs(10) {
        let (_, printers) = daemon.get("/api/printers", None).await;
        both = printers["printers"].as_array().unwrap().iter().all(|p| p["state"] == "printing");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    assert!(both, "never saw both printers printing");
    for job in [one, two] {
        daemon.wait_job(job["id"].as_i64().unwrap(), None, |j| state(j) == "done").await;
    }
    assert_eq!(daemon.sim_log("a"), commands(&text));
    assert_eq!(daemon.sim_log("b"), commands(&text));
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_mid_print_stops_streaming_and_sends_the_cancel_gcode() {
    let daemon = Daemon::start(vec![sim("sim", 2)]).await;
    let text = gcode(2000);
    let (_, job) = daemon.submit_print("long", &text, "", None).await;
    let id = job["id"].as_i64().unwrap();
    daemon.wait_job(id, None, |j| state(j) == "printing").await;
    tokio::time::sleep(Duration::from_millis(100)).await;
    let (status, job) = daemon.post(&format!("/api/jobs/{id}/cancel"), None).await;
    assert_eq!((status, state(&job)), (200, "cancelled"), "{job}");
    // The printer task finishes the command in flight, then makes the machine safe.
    let start = Instant::now();
    let profile_cancel =
        commands(dualtile_profiles::ProfileSet::builtin().unwrap().fdm_printer("prusa-mk3s").unwrap().cancel_gcode());
    let log = loop {
        let log = daemon.sim_log("sim");
        if log.ends_with(&profile_cancel) {
            break log;
        }
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "no cancel G-code: {:?}",
            &log[log.len().saturating_sub(5)..]
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    };
    let streamed = log.len() - profile_cancel.len();
    assert!(streamed > 3 && streamed < commands(&text).len(), "streamed {streamed} commands");
    assert_eq!(log[..streamed], commands(&text)[..streamed]);
    assert!(profile_cancel.iter().any(|c| c.starts_with("M104 S0")));
    let (_, printers) = daemon.get("/api/printers", None).await;
    assert_eq!(printers["printers"][0]["temperatures"]["nozzle_target_c"], 0.0);
    // Cancelling again is a conflict, and the job stays cancelled.
    assert_eq!(daemon.post(&format!("/api/jobs/{id}/cancel"), None).await.0, 409);
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn copies_print_in_turn_and_a_paused_queue_starts_nothing() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    assert_eq!(daemon.post("/api/queue/pause", None).await.0, 200);
    let text = gcode(10);
    let (status, job) = daemon.submit_print("twice", &text, r#", "copies": 2"#, None).await;
    assert_eq!(status, 201, "{job}");
    let id = job["id"].as_i64().unwrap();
    tokio::time::sleep(Duration::from_millis(1500)).await;
    assert_eq!(state(&daemon.get(&format!("/api/jobs/{id}"), None).await.1), "queued");
    assert_eq!(daemon.post("/api/queue/resume", None).await.0, 200);
    let job = daemon.wait_job(id, None, |j| state(j) == "done").await;
    assert_eq!(job["copies_done"], 2);
    let once = commands(&text);
    assert_eq!(daemon.sim_log("sim"), [once.clone(), once].concat());
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_for_an_unknown_printer_is_refused_and_retry_restarts_a_failed_job() {
    let daemon = Daemon::start(vec![sim("sim", 0)]).await;
    let (status, body) = daemon.submit_print("p", &gcode(5), r#", "printer": "nope""#, None).await;
    assert_eq!((status, body["field"].as_str()), (422, Some("printer")), "{body}");
    let (status, body) = daemon.post("/api/jobs/1/retry", None).await;
    assert_eq!(status, 404, "{body}");
    let (_, job) = daemon.submit_print("p", &gcode(5), "", None).await;
    let id = job["id"].as_i64().unwrap();
    daemon.wait_job(id, None, |j| state(j) == "done").await;
    assert_eq!(daemon.post(&format!("/api/jobs/{id}/retry"), None).await.0, 409);
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stopping_the_daemon_mid_print_sends_the_cancel_gcode_and_marks_the_job_interrupted() {
    let daemon = Daemon::start(vec![sim("sim", 2)]).await;
    let (_, job) = daemon.submit_print("long", &gcode(2000), "", None).await;
    let id = job["id"].as_i64().unwrap();
    daemon.wait_job(id, None, |j| state(j) == "printing").await;
    tokio::time::sleep(Duration::from_millis(50)).await;
    let log = daemon.running.as_ref().unwrap().sim_logs["sim"].clone();
    let data = daemon.data.path().to_owned();
    let Daemon { running, data: _keep, .. } = daemon;
    // What SIGTERM does in `dualtile serve`.
    running.unwrap().shutdown().await;
    let cancel =
        commands(dualtile_profiles::ProfileSet::builtin().unwrap().fdm_printer("prusa-mk3s").unwrap().cancel_gcode());
    let log: Vec<String> = log.commands().into_iter().filter(|c| !common::is_protocol(c)).collect();
    assert!(log.ends_with(&cancel), "no cancel G-code at shutdown");
    let (store, recovery) = dualtile_queue::Store::open(&data).unwrap();
    assert!(recovery.interrupted.is_empty(), "the stop should have recorded the job itself: {recovery:?}");
    let job = store.get(id).unwrap();
    assert_eq!(job.state, dualtile_queue::JobState::Interrupted, "{job:?}");
    assert!(job.message.unwrap().contains("cancel G-code was sent"));
}

fn with(
    mut printer: dualtile_api::PrinterConfig,
    profile: &str,
    material: Option<&str>,
) -> dualtile_api::PrinterConfig {
    printer.profile = profile.into();
    printer.material = material.map(str::to_owned);
    printer
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_print_goes_to_a_printer_whose_bed_and_loaded_material_fit() {
    let printers = vec![
        with(sim("mk3-petg", 0), "prusa-mk3s", Some("petg")),
        with(sim("mk3-pla", 0), "prusa-mk3s", Some("pla")),
        with(sim("ender", 0), "creality-ender3", None),
    ];
    let daemon = Daemon::start(printers).await;
    // PLA: mk3-petg is out; the Ender does not say what it has loaded, so
    // it may take it, and is the first idle fitting printer in name order.
    let (_, job) = daemon.submit_print("pla-part", &gcode(30), r#", "material": "pla""#, None).await;
    let job = daemon.wait_job(job["id"].as_i64().unwrap(), None, |j| state(j) == "done").await;
    assert_eq!(job["printer"], "ender", "{job}");
    let (_, job) =
        daemon.submit_print("petg-part", &gcode(30), r#", "material": "petg", "printer": "mk3-petg""#, None).await;
    let job = daemon.wait_job(job["id"].as_i64().unwrap(), None, |j| state(j) == "done").await;
    assert_eq!(job["printer"], "mk3-petg");

    // 215 mm deep: beyond the MK3S's 210 mm, within the Ender's 220 mm.
    let deep = "G90\nM83\nG1 X10 Y5 Z0.2\nG1 X10 Y215 E5\n";
    let (_, job) = daemon.submit_print("deep", deep, r#", "material": "pla""#, None).await;
    let job = daemon.wait_job(job["id"].as_i64().unwrap(), None, |j| state(j) == "done").await;
    assert_eq!(job["printer"], "ender");
    // Wanting the MK3S with PLA for it cannot work: refused with the reason.
    let (_, job) = daemon.submit_print("deep2", deep, r#", "material": "pla", "printer": "mk3-pla""#, None).await;
    let job = daemon.wait_job(job["id"].as_i64().unwrap(), None, |j| state(j) == "failed").await;
    let message = job["message"].as_str().unwrap();
    assert!(message.contains("beyond `mk3-pla`'s 250 × 210 × 210 mm"), "{message}");
    // 300 mm wide fits no bed of the farm.
    let huge = "G90\nM83\nG1 X10 Y5 Z0.2\nG1 X300 Y5 E5\n";
    let (_, job) = daemon.submit_print("huge", huge, "", None).await;
    let job = daemon.wait_job(job["id"].as_i64().unwrap(), None, |j| state(j) == "failed").await;
    assert!(job["message"].as_str().unwrap().starts_with("no printer can take this job"), "{job}");
    assert_eq!(daemon.sim_log("mk3-pla"), Vec::<String>::new(), "nothing reached the refused printer");
    daemon.stop().await;
}
