//! `dualtile shell … --optimize` as a user runs it: the shell and the FEM files in one folder, and the load case
//! checked before any work.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dualtile(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualtile")).args(args).env_remove("RUST_LOG").output().expect("dualtile runs")
}

fn tiling() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../slicer/shell/tests/data/camel-dog.tiling.json")
}

fn shell_args<'a>(tiling: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "shell",
        "--tiling",
        tiling,
        "--primitive",
        "cylinder:60x40",
        "--profile",
        "prusa-mk3s",
        "--tiles",
        "12",
        "--edge",
        "3",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    args
}

#[test]
fn optimize_writes_the_shell_and_the_fem_report_together() {
    let tmp = tempfile::tempdir().unwrap();
    let (t, out) = (tiling(), tmp.path().join("out"));
    let (t, o) = (t.to_str().unwrap(), out.to_str().unwrap());
    let run = dualtile(&shell_args(t, o, &["--optimize", "--fix", "z<=2", "--load", "force=0.5,0,0@z>=38"]));
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("iteration 0") && stdout.contains("stopped: below the stress limit"), "{stdout}");
    for name in ["shell.stl", "shell.3mf", "shell.json", "shell.png", "midsurface.json", "fem.json", "fem.vtu"] {
        assert!(out.join(name).is_file(), "{name} missing; {stdout}");
    }
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("fem.json")).unwrap()).unwrap();
    assert!(json["passes"].as_bool().unwrap());
    assert_eq!(json["iterations"][0]["phase"], "initial");
    assert_eq!(json["stop"], "below the stress limit");
}

#[test]
fn optimize_without_a_load_case_and_fem_flags_without_optimize_are_user_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let (t, out) = (tiling(), tmp.path().join("out"));
    let (t, o) = (t.to_str().unwrap(), out.to_str().unwrap());
    let run = dualtile(&shell_args(t, o, &["--optimize", "--fix", "z<=2"]));
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("error:") && err.contains("--load"), "{err}");
    let run = dualtile(&shell_args(t, o, &["--load", "gravity"]));
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--optimize"));
    assert!(!out.join("shell.stl").exists(), "nothing is written on a user error");
}
