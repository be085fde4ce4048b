//! `dualtile shell … --optimize` as a user runs it: the shell and the FEM files in one folder, and the load case
//! checked before any work.
mod support;

use std::path::{Path, PathBuf};

use support::{arg, assert_success, assert_user_error, dualtile, read_json, stdout};

fn tiling() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../slicer/shell/tests/data/camel-dog.tiling.json")
}

/// `dualtile shell` of a small lampshade into `out`, then `extra`.
fn shell_args<'a>(tiling: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["shell", "--tiling", arg(tiling), "--primitive", "cylinder:60x40", "--profile", "prusa-mk3s"];
    args.extend_from_slice(&["--tiles", "12", "--edge", "3", "--out", arg(out)]);
    args.extend_from_slice(extra);
    args
}

#[test]
fn optimize_writes_the_shell_and_the_fem_report_together() {
    let tmp = tempfile::tempdir().unwrap();
    let (t, out) = (tiling(), tmp.path().join("out"));
    let run = dualtile(&shell_args(&t, &out, &["--optimize", "--fix", "z<=2", "--load", "force=0.5,0,0@z>=38"]));
    assert_success(&run);
    let text = stdout(&run);
    assert!(text.contains("iteration 0") && text.contains("stopped: below the stress limit"), "{text}");
    for name in ["shell.stl", "shell.3mf", "shell.json", "shell.png", "midsurface.json", "fem.json", "fem.vtu"] {
        assert!(out.join(name).is_file(), "{name} missing; {text}");
    }
    let json = read_json(&out.join("fem.json"));
    assert!(json["passes"].as_bool().unwrap());
    assert_eq!(json["iterations"][0]["phase"], "initial");
    assert_eq!(json["stop"], "below the stress limit");
}

#[test]
fn optimize_without_a_load_case_and_fem_flags_without_optimize_are_user_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let (t, out) = (tiling(), tmp.path().join("out"));
    let run = dualtile(&shell_args(&t, &out, &["--optimize", "--fix", "z<=2"]));
    assert_user_error(&run, "--load", &"no --load");
    let run = dualtile(&shell_args(&t, &out, &["--load", "gravity"]));
    assert_user_error(&run, "--optimize", &"--load without --optimize");
    assert!(!out.join("shell.stl").exists(), "nothing is written on a user error");
}
