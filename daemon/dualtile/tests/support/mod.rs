//! What the `dualtile` CLI tests share: the binary run as a user runs it,
//! the checks every subcommand's output gets, and the files they feed it.
//! Each test binary uses only part of this, hence the `dead_code` allowance.
#![allow(dead_code, reason = "each tests/*.rs binary uses a different part of the support module")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dualtile_mesh::Mesh;

/// The shipped shape library, for tests that pass shape files by path.
pub const LIBRARY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../slicer/tiling/library");

/// `dualtile ARGS…` with the log level a user's shell might set taken away, so stderr holds only what we print.
pub fn dualtile(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualtile")).args(args).env_remove("RUST_LOG").output().expect("dualtile runs")
}

pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A path as a command-line argument (the temporary folders tests use are UTF-8).
pub fn arg(path: &Path) -> &str {
    path.to_str().expect("test paths are UTF-8")
}

/// The run succeeded; its stderr is the failure message otherwise.
pub fn assert_success(output: &Output) {
    assert!(output.status.success(), "{}", stderr(output));
}

/// The house rule for a user's mistake: exit status 2 and an `error: …` line that says `needle`.
/// Returns stderr for further checks; `case` names the input in the failure message.
pub fn assert_user_error(output: &Output, needle: &str, case: &dyn std::fmt::Debug) -> String {
    let err = stderr(output);
    assert_eq!(output.status.code(), Some(2), "{case:?}: {err}");
    assert!(err.starts_with("error: ") && err.contains(needle), "{case:?}: {err}");
    err
}

/// A JSON file the command wrote.
pub fn read_json(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_slice(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `mesh` written as a binary STL named `name` in `dir`: the input of `dualtile slice`.
pub fn write_stl(dir: &Path, name: &str, mesh: &Mesh) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, mesh.to_binary_stl()).unwrap();
    path
}

/// `dualtile slice --mesh MESH --profile PROFILE EXTRA…`.
pub fn slice(mesh: &Path, profile: &str, extra: &[&str]) -> Output {
    let mut args = vec!["slice", "--mesh", arg(mesh), "--profile", profile];
    args.extend_from_slice(extra);
    dualtile(&args)
}
