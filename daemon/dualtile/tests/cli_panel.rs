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
        "--scale",
        "0.5",
        "--out",
        arg(&again),
    ]);
    assert_success(&o);
    let summary = read_json(&again.join("panel.json"));
    assert_eq!(summary["outline"], "circle");
    assert_eq!(summary["thickness_mm"], 2.0);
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
    ];
    for (mut args, needle) in cases {
        args.extend_from_slice(&["--out", d]);
        assert_user_error(&dualtile(&args), needle, &args);
    }
}
