//! The README's main job, end to end: `dualtile run jobs/camel-dog.toml`
//! tiles camel/dog, makes the panel, slices it for the MK3S in PLA and
//! streams the G-code to the built-in simulated printer.
mod support;

use support::{arg, dualtile, stderr, stdout};

#[test]
#[ignore = "the whole main job: tiling, panel, slicing and streaming (release mode in CI)"]
fn the_camel_dog_job_runs_end_to_end_and_streams_to_the_simulator() {
    let job = concat!(env!("CARGO_MANIFEST_DIR"), "/../../jobs/camel-dog.toml");
    let out = tempfile::tempdir().unwrap();
    let output = dualtile(&["run", job, "--out", arg(out.path())]);
    let (stdout, stderr) = (stdout(&output), stderr(&output));
    assert!(output.status.success(), "{stdout}\n{stderr}");
    for line in ["tiling:     camel / dog", "print:      ", "printed "] {
        assert!(stdout.contains(line), "`{line}` missing from:\n{stdout}");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap()).unwrap();
    assert!(report["print"]["time_s"].as_f64().unwrap() > 0.0, "{report}");
    assert!(report["print"]["filament_g"].as_f64().unwrap() > 0.0, "{report}");
    let gcode = std::fs::read_to_string(out.path().join("print.gcode")).unwrap();
    // Every command of the file was acknowledged by the simulated firmware
    // through the Marlin protocol: the count it reports.
    let commands = gcode.lines().filter_map(dualtile_gcode::command_text).count();
    assert!(stdout.contains(&format!("{commands} lines acknowledged")), "{commands} lines expected in:\n{stdout}");
    assert!(stdout.contains("sent with line numbers and checksums"), "{stdout}");
    for name in ["panel.stl", "tiling.json", "layers.png"] {
        assert!(out.path().join(name).is_file(), "{name}");
    }
}
