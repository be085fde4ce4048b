//! `dualtile serve` with its client commands, as a user runs them.
use std::io::{BufRead as _, BufReader};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn dualtile(args: &[&str], key: Option<&str>) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_dualtile"));
    command.args(args).env_remove("RUST_LOG").env_remove("DUALTILE_SERVER");
    match key {
        Some(key) => command.env("DUALTILE_API_KEY", key),
        None => command.env_remove("DUALTILE_API_KEY"),
    };
    command.output().expect("dualtile runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn serve(data: &std::path::Path) -> (Server, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dualtile"))
        .args(["serve", "--listen", "127.0.0.1:0", "--data"])
        .arg(data)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let url = line.trim().strip_prefix("listening on ").unwrap().to_owned();
    (Server(child), url)
}

#[test]
fn users_submit_jobs_job_printers_and_cancel_through_the_cli() {
    let data = tempfile::tempdir().unwrap();
    let data_arg = data.path().to_str().unwrap();
    let added = dualtile(&["users", "add", "ann", "--admin", "--data", data_arg], None);
    assert!(added.status.success(), "{}", text(&added.stderr));
    let key = text(&added.stdout).trim().to_owned();
    assert!(key.starts_with("dtk_"), "{key}");
    assert_eq!(dualtile(&["users", "add", "ann", "--data", data_arg], None).status.code(), Some(2));

    let (_server, url) = serve(data.path());
    let part = data.path().join("part.gcode");
    std::fs::write(&part, "M104 S200\nG28\nG1 X10 Y10\n").unwrap();
    let part = part.to_str().unwrap();

    let refused = dualtile(&["submit", part, "--server", &url], None);
    assert_eq!(refused.status.code(), Some(2));
    assert!(text(&refused.stderr).contains("401"), "{}", text(&refused.stderr));

    let submitted = dualtile(&["submit", part, "--copies", "2", "--server", &url], Some(&key));
    assert!(submitted.status.success(), "{}", text(&submitted.stderr));
    let id = text(&submitted.stdout).trim().to_owned();

    let start = Instant::now();
    loop {
        let shown = dualtile(&["job", &id, "--server", &url], Some(&key));
        assert!(shown.status.success(), "{}", text(&shown.stderr));
        let job: serde_json::Value = serde_json::from_slice(&shown.stdout).unwrap();
        if job["state"] == "done" {
            assert_eq!(job["copies_done"], 2);
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "{job}");
        std::thread::sleep(Duration::from_millis(50));
    }
    let jobs = dualtile(&["jobs", "--server", &url], Some(&key));
    let listing = text(&jobs.stdout);
    assert!(listing.lines().any(|l| l.contains("done") && l.contains("part") && l.contains("ann")), "{listing}");
    let printers = dualtile(&["printers", "--server", &url], Some(&key));
    assert!(
        text(&printers.stdout).lines().any(|l| l.starts_with("sim ") && l.contains("idle")),
        "{}",
        text(&printers.stdout)
    );
    let cancel = dualtile(&["cancel", &id, "--server", &url], Some(&key));
    assert_eq!(cancel.status.code(), Some(2), "a done job cannot be cancelled");
    assert!(text(&cancel.stderr).contains("already done"), "{}", text(&cancel.stderr));
    let missing = dualtile(&["job", "999", "--server", &url], Some(&key));
    assert_eq!(missing.status.code(), Some(2));
}

#[test]
fn run_prints_a_gcode_file_locally_and_refuses_a_design_job_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let part = dir.path().join("part.gcode");
    std::fs::write(&part, "M104 S200\nG28\nG1 X10 Y10 ; a move\n").unwrap();
    let output = dualtile(&["run", part.to_str().unwrap()], None);
    assert!(output.status.success(), "{}", text(&output.stderr));
    // The summary comes from the Marlin protocol the print went through.
    let stdout = text(&output.stdout);
    assert!(stdout.contains("3 lines acknowledged"), "{stdout}");
    assert!(stdout.contains("sent with line numbers and checksums, 0 resends"), "{stdout}");

    let spec = dir.path().join("camel.toml");
    std::fs::write(
        &spec,
        "kind = \"design\"\nname = \"camel\"\nshapes = [\"camel\", \"dog\"]\nprofile = \"prusa-mk3s\"\nmaterial = \"pla\"\n[target]\nkind = \"shell\"\nprimitive = { shape = \"box\", size_mm = [40.0, 40.0, 10.0] }\n",
    )
    .unwrap();
    let output = dualtile(&["run", spec.to_str().unwrap()], None);
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output.stderr).contains("tiling"), "{}", text(&output.stderr));
}

#[test]
fn run_computes_a_tiling_job_locally_with_its_files_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("tiling.toml");
    std::fs::write(
        &spec,
        "kind = \"design\"\nname = \"camel dog\"\nshapes = [\"camel\", \"dog\"]\nprofile = \"prusa-mk3s\"\nmaterial = \"pla\"\n[target]\nkind = \"tiling\"\n[options.tiling]\nrule = \"flip1\"\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let output = dualtile(&["run", spec.to_str().unwrap(), "--out", out.to_str().unwrap()], None);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let stdout = text(&output.stdout);
    assert!(stdout.contains("tiling:     camel / dog, rule flip1"), "{stdout}");
    assert!(stdout.contains("fidelity φ solid"), "{stdout}");
    assert!(text(&output.stderr).contains("tiling done"), "{}", text(&output.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["tiling"]["rule"], "flip1");
    for name in ["tiling.json", "tiling.svg", "tiling.png", "fidelity.png"] {
        assert!(out.join(name).is_file(), "{name}");
    }
    // A bad option is the user's mistake, named by its path.
    std::fs::write(&spec, std::fs::read_to_string(&spec).unwrap().replace("rule = ", "rules = ")).unwrap();
    let output = dualtile(&["run", spec.to_str().unwrap(), "--out", out.to_str().unwrap()], None);
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output.stderr).contains("options.tiling.rules"), "{}", text(&output.stderr));
}
