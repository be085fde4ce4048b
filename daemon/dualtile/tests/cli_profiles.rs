//! The `dualtile profiles` subcommands as a user runs them.
mod support;

use support::{arg, assert_success, assert_user_error, dualtile, stderr, stdout};

#[test]
fn check_loads_every_shipped_profile() {
    let output = dualtile(&["profiles", "check"]);
    assert_success(&output);
    let shipped_files = ["printers", "materials"]
        .iter()
        .map(|dir| {
            std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../../profiles/").to_owned() + dir).unwrap().count()
        })
        .sum::<usize>();
    let text = stdout(&output);
    let counted: usize = text.split_whitespace().filter_map(|w| w.parse::<usize>().ok()).sum();
    assert_eq!(counted, shipped_files, "{text}");
}

#[test]
fn list_shows_every_kind() {
    let output = dualtile(&["profiles", "list"]);
    assert!(output.status.success());
    let text = stdout(&output);
    for (name, kind) in [
        ("prusa-mk3s", "fdm"),
        ("creality-ender3", "fdm"),
        ("prusa-sl1s", "sla"),
        ("generic-co2-40w", "laser"),
        ("pla", "filament"),
    ] {
        assert!(text.lines().any(|l| l.starts_with(name) && l.contains(kind)), "{name} not listed as {kind}:\n{text}");
    }
}

#[test]
fn show_prints_the_resolved_variant_as_toml() {
    let output = dualtile(&["profiles", "show", "prusa-mk3s-0.6"]);
    assert_success(&output);
    let table: toml::Table = stdout(&output).parse().expect("show prints TOML");
    assert_eq!(table["kind"].as_str(), Some("fdm"));
    assert_eq!(table["extruder"]["nozzle_diameter_mm"].as_float(), Some(0.6));
    // Inherited from prusa-mk3s:
    assert_eq!(table["bed"]["size_x_mm"].as_float(), Some(250.0));
}

#[test]
fn show_of_an_unknown_name_is_a_user_error() {
    let err = assert_user_error(&dualtile(&["profiles", "show", "nope"]), "no profile named `nope`", &"nope");
    assert!(err.starts_with("error: no profile named `nope` (available: "), "{err}");
}

#[test]
fn check_of_a_broken_file_exits_2_naming_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.toml");
    std::fs::write(&path, "inherits = \"prusa-mk3s\"\n[extruder]\nnozzle_diameter_mm = -0.4\n").unwrap();
    let output = dualtile(&["profiles", "check", arg(&path)]);
    assert_eq!(output.status.code(), Some(2));
    let expected = format!("error: {}: extruder.nozzle_diameter_mm: must be > 0, got -0.4\n", path.display());
    assert_eq!(stderr(&output), expected);
}

#[test]
fn check_of_a_missing_path_is_a_user_error() {
    let err = assert_user_error(&dualtile(&["profiles", "check", "/no/such/profiles"]), "cannot read: ", &"missing");
    assert!(err.starts_with("error: /no/such/profiles: cannot read: "), "{err}");
}

#[test]
fn version_and_help_work() {
    let version = dualtile(&["--version"]);
    assert!(stdout(&version).starts_with("dualtile "));
    for args in [&["--help"][..], &["profiles", "--help"], &["profiles", "check", "--help"]] {
        let output = dualtile(args);
        assert!(output.status.success(), "{args:?}");
        assert!(stdout(&output).contains("Usage:"), "{args:?}");
    }
}

#[test]
fn unknown_subcommand_exits_2() {
    assert_user_error(&dualtile(&["frobnicate"]), "frobnicate", &"frobnicate");
}
