//! `dualtile panel` as a user runs it.
use std::process::{Command, Output};

fn dualtile(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualtile")).args(args).env_remove("RUST_LOG").output().expect("dualtile runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn swan_and_lily_from_the_library_writes_the_panel_files() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("panel");
    let d = dir.to_str().unwrap();
    let o = dualtile(&[
        "panel",
        "--primary",
        "swan",
        "--secondary",
        "lily",
        "--profile",
        "prusa-mk3s",
        "--size",
        "200x150",
        "--scale",
        "0.6",
        "--out",
        d,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["panel.stl", "panel.3mf", "panel.svg", "panel.png", "panel.json", "tiling.json", "pattern.png"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("panel.json")).unwrap()).unwrap();
    assert!(summary["holes"].as_u64().unwrap() >= 2, "{summary}");
    // The profile's wall thickness is the default thickness.
    assert_eq!(summary["thickness_mm"], 1.2);

    // The tiling it wrote feeds the --tiling form, here as a circle with its own thickness.
    let tiling = dir.join("tiling.json");
    let again = out.path().join("circle");
    let o = dualtile(&[
        "panel",
        "--tiling",
        tiling.to_str().unwrap(),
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
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(again.join("panel.json")).unwrap()).unwrap();
    assert_eq!(summary["outline"], "circle");
    assert_eq!(summary["thickness_mm"], 2.0);
}

#[test]
fn bad_input_exits_2_with_an_error_naming_the_field() {
    let out = tempfile::tempdir().unwrap();
    let d = out.path().join("x");
    let d = d.to_str().unwrap();
    let broken = out.path().join("tiling.json");
    std::fs::write(&broken, "{\"rule\": \"translation\", \"lattice\": 3}").unwrap();
    let b = broken.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["--tiling", b, "--profile", "prusa-mk3s", "--size", "100x100"], "--tiling"),
        (&["--primary", "swan", "--secondary", "lily", "--profile", "nope", "--size", "100x100"], "nope"),
        (&["--primary", "swan", "--secondary", "lily", "--profile", "prusa-mk3s", "--size", "0x100"], "--size"),
        (&["--primary", "swan", "--secondary", "lily", "--profile", "prusa-mk3s", "--size", "100"], "--size"),
        (
            &[
                "--primary",
                "swan",
                "--secondary",
                "lily",
                "--profile",
                "prusa-mk3s",
                "--size",
                "100x100",
                "--border",
                "60",
            ],
            "--border",
        ),
        (
            &[
                "--primary",
                "swan",
                "--secondary",
                "lily",
                "--profile",
                "prusa-mk3s",
                "--size",
                "100x100",
                "--thickness",
                "-1",
            ],
            "--thickness",
        ),
    ];
    for (args, needle) in cases {
        let mut full = vec!["panel"];
        full.extend_from_slice(args);
        full.extend_from_slice(&["--out", d]);
        let o = dualtile(&full);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error:") && err.contains(needle), "{args:?}: {err}");
    }
}
