//! A printer that goes away mid-print: its firmware restarts (the boot
//! banner) or its port vanishes. The job ends `interrupted` within 5 s with a
//! message that says why, and where the firmware still listens it is sent
//! the heaters-off G-code.
use std::fmt::Write as _;
use std::time::{Duration, Instant};

use dualtile_api::marlin::{self, SimPace};
use dualtile_api::printer::{Command, Outcome, PrinterSetup, Report};
use dualtile_marlin::sim::SimConfig;
use dualtile_marlin::sim::memory::{self, SimLog};

fn setup() -> PrinterSetup {
    PrinterSetup {
        name: "sim".into(),
        profile: "prusa-mk3s".into(),
        port: "sim".into(),
        bed_mm: [250.0, 210.0, 210.0],
        material: None,
        auto_clear: true,
    }
}

/// Prints 400 moves on a simulated firmware changed by `fault`; how it ended,
/// how long after the fault's line was reached, and the firmware's log.
async fn print_with(fault: impl FnOnce(&mut SimConfig)) -> (Outcome, Duration, SimLog) {
    let profiles = dualtile_profiles::ProfileSet::builtin().unwrap();
    let profile = profiles.fdm_printer("prusa-mk3s").unwrap();
    let host = marlin::host_config(profile).unwrap();
    let mut sim = marlin::sim_config(profile, SimPace { speed: Some(50.0), per_command: Duration::ZERO });
    fault(&mut sim);
    let (transport, simulator) = memory::spawn(sim).unwrap();
    let log = simulator.log();
    let (reports_tx, mut reports) = tokio::sync::mpsc::channel(64);
    let handle = marlin::spawn(setup(), Box::new(transport), host, reports_tx).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let gcode = dir.path().join("part.gcode");
    let mut text = String::from("M104 S215\nM140 S60\nG28\nG1 F3000\n");
    for i in 0..400 {
        let _ = writeln!(text, "G1 X{} Y{} E0.05", i % 100, i / 100);
    }
    std::fs::write(&gcode, text).unwrap();
    assert!(handle.send(Command::Start { job: 7, gcode }).await);
    let start = Instant::now();
    let mut faulted_at = None;
    loop {
        let report = tokio::time::timeout(Duration::from_secs(20), reports.recv()).await.expect("a report").unwrap();
        if faulted_at.is_none() && log.executed().iter().any(|e| e.line.is_some_and(|n| n >= 100)) {
            faulted_at = Some(Instant::now());
        }
        if let Report::Finished { job, outcome, .. } = report {
            assert_eq!(job, 7);
            let after = faulted_at.map_or_else(|| start.elapsed(), |t| t.elapsed());
            return (outcome, after, log);
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_firmware_reset_mid_print_interrupts_the_job_and_turns_the_heaters_off() {
    let (outcome, after, log) = print_with(|c| c.reset_at_line = Some(120)).await;
    let Outcome::Interrupted(message) = outcome else { panic!("{outcome:?}") };
    assert!(message.contains("restarted"), "{message}");
    assert!(after < Duration::from_secs(5), "took {after:?}");
    // After the reboot, the firmware runs the heaters-off G-code, unnumbered
    // (sent at once, and again once lines still on their way have been refused).
    let start = Instant::now();
    loop {
        let executed = log.executed();
        let last_numbered = executed.iter().rposition(|e| e.line.is_some()).unwrap();
        assert!(executed[last_numbered].line.unwrap() < 120, "nothing numbered ran after the reset");
        let tail: Vec<&str> = executed[last_numbered + 1..].iter().map(|e| e.command.as_str()).collect();
        if tail.contains(&"M104 S0") && tail.contains(&"M140 S0") {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(3), "no heaters-off after the reset: {tail:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_vanished_port_interrupts_the_job_within_five_seconds() {
    let (outcome, after, log) = print_with(|c| c.disconnect_at_line = Some(150)).await;
    let Outcome::Interrupted(message) = outcome else { panic!("{outcome:?}") };
    assert!(message.contains("connection to the printer was lost"), "{message}");
    assert!(after < Duration::from_secs(5), "took {after:?}");
    assert!(log.executed().iter().all(|e| e.line.is_none_or(|n| n < 150)));
}
