//! `dualtile sim-printer` and `dualtile stream` as a user runs them, talking
//! over a real pty.
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn dualtile() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_dualtile"));
    command.env_remove("RUST_LOG");
    command
}

struct Sim {
    child: Child,
    link: PathBuf,
    log: PathBuf,
}

impl Sim {
    fn start(dir: &Path, args: &[&str]) -> Self {
        let link = dir.join("printer");
        let log = dir.join("executed.tsv");
        let child = dualtile()
            .arg("sim-printer")
            .arg("--link")
            .arg(&link)
            .arg("--log")
            .arg(&log)
            .args(args)
            .stdout(Stdio::null())
            .spawn()
            .expect("sim-printer runs");
        let deadline = Instant::now() + Duration::from_secs(10);
        while std::fs::symlink_metadata(&link).is_err() {
            assert!(Instant::now() < deadline, "the simulator made no link");
            std::thread::sleep(Duration::from_millis(20));
        }
        Self { child, link, log }
    }

    fn executed(&self) -> Vec<(String, String)> {
        std::fs::read_to_string(&self.log)
            .unwrap()
            .lines()
            .map(|l| {
                let (n, c) = l.split_once('\t').unwrap();
                (n.to_owned(), c.to_owned())
            })
            .collect()
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn stream(file: &Path, port: &Path, extra: &[&str]) -> Output {
    dualtile().arg("stream").arg(file).arg("--port").arg(port).args(extra).output().expect("dualtile runs")
}

fn write_gcode(dir: &Path, lines: usize) -> (PathBuf, Vec<String>) {
    let commands: Vec<String> = (0..lines).map(|i| format!("G1 X{} Y{}", i % 100, i / 100)).collect();
    let text: String = commands.iter().map(|c| format!("{c} ; move\n")).collect::<Vec<_>>().concat();
    let path = dir.join("part.gcode");
    std::fs::write(&path, format!("; made for a test\n\n{text}")).unwrap();
    (path, commands)
}

#[test]
fn streams_a_file_through_faults_and_exits_zero() {
    let dir = tempfile::tempdir().unwrap();
    let (file, commands) = write_gcode(dir.path(), 2000);
    let sim = Sim::start(dir.path(), &["--corrupt-rate", "0.02", "--drop-ok-rate", "0.002", "--seed", "5"]);
    let output = stream(&file, &sim.link, &["--profile", "prusa-mk3s", "--send-ahead", "--timeout-s", "0.3"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stderr}");
    assert!(stdout.contains("acknowledged all 2000 lines"), "{stdout}");
    assert!(stderr.contains("progress:"), "plain progress lines when not on a terminal: {stderr}");
    let executed: Vec<String> = sim.executed().into_iter().map(|(_, c)| c).filter(|c| c.starts_with("G1 ")).collect();
    assert_eq!(executed, commands);
}

#[test]
fn a_vanishing_printer_fails_the_stream() {
    let dir = tempfile::tempdir().unwrap();
    let (file, _) = write_gcode(dir.path(), 2000);
    let sim = Sim::start(dir.path(), &["--disconnect-at-line", "100"]);
    let started = Instant::now();
    let output = stream(&file, &sim.link, &[]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("error: print failed: the connection to the printer was lost"), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(8));
}

#[test]
fn a_printer_reset_fails_the_stream() {
    let dir = tempfile::tempdir().unwrap();
    let (file, _) = write_gcode(dir.path(), 2000);
    let sim = Sim::start(dir.path(), &["--reset-at-line", "100"]);
    let output = stream(&file, &sim.link, &[]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("firmware restarted"), "{stderr}");
    // Nothing numbered ran after the reset; the heaters-off G-code did, unnumbered.
    let executed = sim.executed();
    let numbered: Vec<i64> = executed.iter().filter_map(|(n, _)| n.parse().ok()).collect();
    assert!(numbered.iter().all(|&n| n < 100), "nothing executed after the reset: {numbered:?}");
    let after: Vec<&str> = executed.iter().rev().take_while(|(n, _)| n == "-").map(|(_, c)| c.as_str()).collect();
    assert!(after.contains(&"M104 S0"), "heaters off after the reset: {executed:?}");
}

#[test]
fn bad_input_is_a_user_error() {
    let dir = tempfile::tempdir().unwrap();
    let (file, _) = write_gcode(dir.path(), 10);
    let missing = dir.path().join("no-such-port");
    let output = stream(&file, &missing, &[]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("error: opening"));
    let long = dir.path().join("long.gcode");
    std::fs::write(&long, format!("G28\nM117 {}\n", "x".repeat(120))).unwrap();
    let output = stream(&long, &missing, &[]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("line 2"), "the offending line is named");
    let output = stream(&file, &missing, &["--profile", "prusa-sl1s"]);
    assert!(String::from_utf8_lossy(&output.stderr).contains("not an FDM printer"));
}

#[test]
fn ctrl_c_cancels_with_the_profiles_cancel_gcode() {
    let dir = tempfile::tempdir().unwrap();
    let (file, _) = write_gcode(dir.path(), 200_000);
    let sim = Sim::start(dir.path(), &[]);
    let child = dualtile()
        .arg("stream")
        .arg(&file)
        .arg("--port")
        .arg(&sim.link)
        .args(["--profile", "prusa-mk3s"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until printing is under way, then interrupt as a terminal would.
    let deadline = Instant::now() + Duration::from_secs(10);
    while sim.executed().iter().filter(|(_, c)| c.starts_with("G1 X")).count() < 50 {
        assert!(Instant::now() < deadline, "the print never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = Command::new("kill").arg("-INT").arg(child.id().to_string()).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("cancelled"));
    let executed: Vec<String> = sim.executed().into_iter().map(|(_, c)| c).collect();
    let tail: Vec<&str> = executed.iter().rev().take(7).rev().map(String::as_str).collect();
    assert_eq!(tail, ["M104 S0", "M140 S0", "M107", "G91", "G1 Z10 F720", "G90", "M84"], "the profile's cancel G-code");
    assert!(executed.len() < 200_000);
}
