//! `dualtile panel` as a user runs it.
mod support;

use support::{arg, assert_success, assert_user_error, dualtile, read_json};

/// `panel` of the library's swan and lily for `profile`, then `extra`: where most cases start.
fn swan_lily<'a>(profile: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["panel", "--primary", "swan", "--secondary", "lily", "--profile", profile];
    args.extend_from_slice(extra);
    args
}

#[test]
fn swan_and_lily_from_the_library_writes_the_panel_files() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("panel");
    assert_success(&dualtile(&swan_lily("prusa-mk3s", &["--size", "200x150", "--scale", "0.6", "--out", arg(&dir)])));
    for f in
        ["panel.stl", "panel.3mf", "panel.svg", "panel.png", "panel.json", "tiling.json", "pattern.png", "fidelity.png"]
    {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let summary = read_json(&dir.join("panel.json"));
    assert!(summary["holes"].as_u64().unwrap() >= 2, "{summary}");
    // The profile's wall thickness is the default thickness.
    assert_eq!(summary["thickness_mm"], 1.2);

    // The tiling it wrote feeds the --tiling form, here as a circle with its own thickness.
    let tiling = dir.join("tiling.json");
    let again = out.path().join("circle");
    let o = dualtile(&[
        "panel",
        "--tiling",
        arg(&tiling),
        "--profile",
        "prusa-mk3s",
        "--size",
        "150x150",
        "--outline",
        "circle",
        "--thickness",
        "2",
        "--border",
        "4",
        "--tiles",
        "10",
        "--out",
        arg(&again),
    ]);
    assert_success(&o);
    let summary = read_json(&again.join("panel.json"));
    assert_eq!(summary["outline"], "circle");
    assert_eq!(summary["thickness_mm"], 2.0);
    // Islands the border cuts are clipped by default, and the line says how the scale came out.
    assert_eq!(summary["border_islands"], "clip");
    assert!(summary["holes"].as_u64().unwrap() >= 8, "{summary}");
    assert!(String::from_utf8_lossy(&o.stdout).contains(" at scale "), "{o:?}");
}

#[test]
fn bad_input_exits_2_with_an_error_naming_the_field() {
    let out = tempfile::tempdir().unwrap();
    let d = out.path().join("x");
    let d = arg(&d);
    let broken = out.path().join("tiling.json");
    std::fs::write(&broken, "{\"rule\": \"translation\", \"lattice\": 3}").unwrap();
    let b = arg(&broken);
    let cases = [
        (vec!["panel", "--tiling", b, "--profile", "prusa-mk3s", "--size", "100x100"], "--tiling"),
        (swan_lily("nope", &["--size", "100x100"]), "nope"),
        (swan_lily("prusa-mk3s", &["--size", "0x100"]), "--size"),
        (swan_lily("prusa-mk3s", &["--size", "100"]), "--size"),
        (swan_lily("prusa-mk3s", &["--size", "100x100", "--border", "60"]), "--border"),
        (swan_lily("prusa-mk3s", &["--size", "100x100", "--thickness", "-1"]), "--thickness"),
        (swan_lily("prusa-mk3s", &["--size", "100x100", "--tiles", "0"]), "--tiles"),
        (swan_lily("prusa-mk3s", &["--size", "100x100", "--tiles", "-3"]), "--tiles"),
        (swan_lily("prusa-mk3s", &["--size", "100x100", "--tiles", "many"]), "--tiles"),
        (swan_lily("prusa-mk3s", &["--size", "100x100", "--border-islands", "maybe"]), "--border-islands"),
        (vec!["laser", "--tiling", b, "--material", "plywood-3mm", "--tiles", "0"], "--tiles"),
        (vec!["laser", "--tiling", b, "--material", "plywood-3mm", "--border-islands", "x"], "--border-islands"),
    ];
    for (mut args, needle) in cases {
        args.extend_from_slice(&["--out", d]);
        assert_user_error(&dualtile(&args), needle, &args);
    }
    // A scale and a tile count together: the error names both.
    for command in ["panel", "laser"] {
        let mut args = vec![command, "--tiling", b, "--tiles", "12", "--scale", "0.5", "--out", d];
        args.extend_from_slice(if command == "panel" {
            &["--profile", "prusa-mk3s", "--size", "100x100"][..]
        } else {
            &["--material", "plywood-3mm"][..]
        });
        let err = assert_user_error(&dualtile(&args), "--tiles", &args);
        assert!(err.contains("--scale"), "{err}");
    }
}
