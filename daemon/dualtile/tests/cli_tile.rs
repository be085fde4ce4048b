//! `dualtile tile` and `dualtile suggest` as a user runs them.
mod support;

use support::{LIBRARY, arg, assert_success, assert_user_error, dualtile, read_json};

#[test]
fn tile_writes_the_three_files_for_library_names() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("camel-dog");
    assert_success(&dualtile(&["tile", "--primary", "camel", "--secondary", "dog", "--out", arg(&dir)]));
    for f in ["tiling.json", "tiling.svg", "tiling.png", "fidelity.png"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let json = read_json(&dir.join("tiling.json"));
    assert_eq!(json["primary"], "camel");
    assert_eq!(json["secondary"], "dog");
    // The default search balances both shapes.
    let (solid, hollow) = (json["fidelity"]["solid"].as_f64().unwrap(), json["fidelity"]["hollow"].as_f64().unwrap());
    assert!(solid <= 0.15 && hollow <= 0.30, "φ solid {solid}, φ hollow {hollow}");
}

#[test]
fn tile_takes_files_and_a_fixed_rule() {
    let out = tempfile::tempdir().unwrap();
    let (s1, s2) = (format!("{LIBRARY}/bird.json"), format!("{LIBRARY}/fish.json"));
    let dir = out.path().join("t");
    assert_success(&dualtile(&[
        "tile",
        "--primary",
        &s1,
        "--secondary",
        &s2,
        "--out",
        arg(&dir),
        "--rule",
        "translation",
        "--lambda",
        "0.5",
    ]));
    let json = read_json(&dir.join("tiling.json"));
    assert_eq!(json["rule"], "translation");
    assert_eq!(json["lambda"], 0.5, "a fixed λ is reported as given");
    assert_eq!(json["tiles"].as_array().unwrap().len(), 2);
}

#[test]
fn bad_input_exits_2_with_one_line_naming_the_file() {
    let out = tempfile::tempdir().unwrap();
    let convex = out.path().join("ellipse.json");
    let pts: Vec<String> = (0..40)
        .map(|i| {
            let t = f64::from(i) * std::f64::consts::TAU / 40.0;
            format!("[{}, {}]", 30.0 * t.cos(), 20.0 * t.sin())
        })
        .collect();
    std::fs::write(&convex, format!("{{\"points\": [{}]}}", pts.join(","))).unwrap();
    let o_dir = out.path().join("o");
    let o_dir = arg(&o_dir);
    let cases: [(&[&str], &str); 5] = [
        (&["tile", "--primary", arg(&convex), "--secondary", "dog", "--out", o_dir], "ellipse.json: shape is convex"),
        (
            &["tile", "--primary", "nope.svg", "--secondary", "dog", "--out", o_dir],
            "nope.svg: cannot read: no such file",
        ),
        (
            &["tile", "--primary", "camel", "--secondary", "dog", "--out", o_dir, "--lambda", "2"],
            "--lambda must be between 0 and 1",
        ),
        (
            &["tile", "--primary", "camel", "--secondary", "dog", "--out", o_dir, "--lambda", "often"],
            "--lambda must be between 0 and 1 or `auto`, got often",
        ),
        (&["suggest", "--primary", "camel", "--library", o_dir, "--out", o_dir], "cannot read"),
    ];
    for (args, expected) in cases {
        let err = assert_user_error(&dualtile(args), expected, &args);
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn suggest_ranks_a_library_folder() {
    let out = tempfile::tempdir().unwrap();
    let lib = out.path().join("lib");
    std::fs::create_dir(&lib).unwrap();
    for name in ["dog", "fish", "lily"] {
        std::fs::copy(format!("{LIBRARY}/{name}.json"), lib.join(format!("{name}.json"))).unwrap();
    }
    let dir = out.path().join("s");
    let o = dualtile(&["suggest", "--primary", "camel", "--library", arg(&lib), "--top", "2", "--out", arg(&dir)]);
    assert_success(&o);
    let json = read_json(&dir.join("suggestions.json"));
    let ranked = json["ranked"].as_array().unwrap();
    let rejected = json["rejected"].as_array().unwrap();
    assert_eq!(ranked.len() + rejected.len(), 3, "every library shape is ranked or rejected");
    assert!(ranked.len() >= 2);
    let energies: Vec<f64> = ranked.iter().map(|r| r["energy"].as_f64().unwrap()).collect();
    assert!(energies.windows(2).all(|w| w[0] <= w[1]), "{energies:?}");
    for r in &ranked[..2] {
        let folder = r["tiling"].as_str().unwrap();
        assert!(dir.join(folder).join("tiling.json").is_file(), "{folder}");
    }
    assert!(ranked[2..].iter().all(|r| r["tiling"].is_null()));
}
