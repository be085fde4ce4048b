//! Ctrl-C in `dualtile run`: SIGINT sent to the child process. During the
//! computation the running stage stops and nothing is published; during a
//! print the printer gets its cancel G-code. Either way the exit is 130
//! with a message that says what happened.
use std::fmt::Write as _;
use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn sigint(child: &Child) {
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill runs");
    assert!(status.success());
}

/// Waits for the child, killing it (and failing) after `limit`.
fn wait(mut child: Child, limit: Duration) -> (std::process::ExitStatus, String, String) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stdout = String::new();
            let mut stderr = String::new();
            std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut stdout).unwrap();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
            return (status, stdout, stderr);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("dualtile run did not stop within {limit:?} of Ctrl-C");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn visible(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| !n.starts_with('.')))
        .map(Iterator::collect)
        .unwrap_or_default()
}

#[test]
fn ctrl_c_during_the_computation_stops_the_stage_and_publishes_nothing() {
    let job = concat!(env!("CARGO_MANIFEST_DIR"), "/../../jobs/camel-dog.toml");
    let out = tempfile::tempdir().unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_dualtile"))
        .args(["run", job, "--out"])
        .arg(out.path())
        .env_remove("RUST_LOG")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dualtile runs");
    // The pipeline has begun once its staging folder exists.
    let start = Instant::now();
    while !std::fs::read_dir(out.path())
        .is_ok_and(|mut r| r.any(|e| e.unwrap().file_name().to_string_lossy().starts_with(".partial-run-")))
    {
        assert!(start.elapsed() < Duration::from_secs(30), "the run never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(100));
    sigint(&child);
    let (status, stdout, stderr) = wait(child, Duration::from_secs(10));
    assert_eq!(status.code(), Some(130), "{stdout}\n{stderr}");
    // Which stage was running depends on the machine's speed (the tiling takes about half a second in the dev
    // profile); whichever it was, it stops and publishes nothing.
    let stopped = stderr.lines().any(|l| {
        l.strip_prefix("interrupted: the ")
            .and_then(|rest| rest.split_once(" stage was stopped; nothing was published"))
            .is_some_and(|(stage, _)| !stage.is_empty() && !stage.contains(' '))
    });
    assert!(stopped, "{stderr}");
    assert!(!stdout.contains("artifacts:"), "no summary for a stopped run: {stdout}");
    let left: Vec<_> = std::fs::read_dir(out.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "the stopped run left {left:?}");
}

#[test]
fn ctrl_c_during_a_print_sends_the_cancel_gcode_and_exits_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    let part = dir.path().join("part.gcode");
    // Half a minute of dwells between the moves at real pace: the print is surely running when Ctrl-C comes.
    let mut text = String::from("M104 S215\nM140 S60\nG28\n");
    for i in 0..300 {
        let _ = writeln!(text, "G1 X{} Y{} E0.01\nG4 P100", i % 200, i / 200);
    }
    std::fs::write(&part, text).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_dualtile"))
        .args(["run", "--sim-speed", "1"])
        .arg(&part)
        .env_remove("RUST_LOG")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dualtile runs");
    // Off a terminal the print reports each tenth on stderr: wait for the first.
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut first = String::new();
    stderr.read_line(&mut first).unwrap();
    assert!(first.contains("printing on the simulated"), "{first}");
    sigint(&child);
    child.stderr = None;
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "the print did not stop");
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    let mut stdout = String::new();
    std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut stdout).unwrap();
    assert_eq!(status.code(), Some(130), "{stdout}\n{rest}");
    assert!(rest.contains("the printer received its cancel G-code (M104 S0"), "{rest}");
    assert!(!stdout.contains("printed "), "{stdout}");
    assert!(visible(dir.path()) == ["part.gcode"], "{:?}", visible(dir.path()));
}
