//! The daemon driving a simulated Marlin printer over a real pty, through
//! the Marlin host protocol: the same path a USB printer takes.
mod common;

use std::time::{Duration, Instant};

use common::{Daemon, gcode, state};
use dualtile_api::PrinterConfig;
use dualtile_marlin::sim::SimConfig;
use dualtile_marlin::sim::pty::{PtyOptions, PtySimulator};

fn simulator(time_scale: f64) -> PtySimulator {
    let mut config = SimConfig::default();
    config.time_scale = time_scale;
    let mut options = PtyOptions::default();
    options.keep_log = true;
    PtySimulator::spawn(config, options).unwrap()
}

fn serial(name: &str, sim: &PtySimulator) -> PrinterConfig {
    PrinterConfig {
        name: name.into(),
        profile: "prusa-mk3s".into(),
        port: sim.path().display().to_string(),
        baud: None,
        sim_ms_per_line: None,
        sim_speed: None,
        material: None,
    }
}

fn executed(sim: &PtySimulator) -> Vec<String> {
    sim.executed().into_iter().map(|e| e.command).collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn prints_over_a_pty_and_waits_for_the_bed_to_be_cleared() {
    let sim = simulator(0.001);
    let daemon = Daemon::start(vec![serial("mk3s", &sim)]).await;
    let text = gcode(40);
    let (_, first) = daemon.submit_print("first", &text, "", None).await;
    let (_, second) = daemon.submit_print("second", &text, "", None).await;
    let first = daemon.wait_job(first["id"].as_i64().unwrap(), None, |j| state(j) == "done").await;
    assert_eq!(first["printer"], "mk3s");
    let sent = executed(&sim);
    for command in common::commands(&text) {
        assert!(sent.contains(&command), "{command} never reached the printer");
    }
    // A real printer: the next print waits for a person to clear the bed.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let (_, printers) = daemon.get("/api/printers", None).await;
    assert_eq!(printers["printers"][0]["state"], "awaiting_clear", "{printers}");
    let second_id = second["id"].as_i64().unwrap();
    assert_eq!(state(&daemon.get(&format!("/api/jobs/{second_id}"), None).await.1), "ready");
    assert_eq!(daemon.post("/api/printers/mk3s/clear", None).await.0, 200);
    daemon.wait_job(second_id, None, |j| state(j) == "done").await;
    daemon.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_over_a_pty_sends_the_profiles_cancel_gcode() {
    let sim = simulator(0.05);
    let daemon = Daemon::start(vec![serial("mk3s", &sim)]).await;
    let (_, job) = daemon.submit_print("long", &gcode(3000), "", None).await;
    let id = job["id"].as_i64().unwrap();
    daemon.wait_job(id, None, |j| state(j) == "printing").await;
    let start = Instant::now();
    while executed(&sim).len() < 10 {
        assert!(start.elapsed() < Duration::from_secs(10), "the print never got going");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let (status, job) = daemon.post(&format!("/api/jobs/{id}/cancel"), None).await;
    assert_eq!((status, state(&job)), (200, "cancelled"));
    let cancel = dualtile_marlin::host::gcode_lines(
        dualtile_profiles::ProfileSet::builtin().unwrap().fdm_printer("prusa-mk3s").unwrap().cancel_gcode(),
    );
    let start = Instant::now();
    loop {
        let sent = executed(&sim);
        if sent.ends_with(&cancel) {
            assert!(sent.len() < 3000, "the whole file was sent before the cancel");
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no cancel G-code; last: {:?}",
            &sent[sent.len().saturating_sub(8)..]
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // A cancelled print needs no bed clearing.
    let start = Instant::now();
    loop {
        let (_, printers) = daemon.get("/api/printers", None).await;
        if printers["printers"][0]["state"] == "idle" {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(5), "{printers}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    daemon.stop().await;
}
