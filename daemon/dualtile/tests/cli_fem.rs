//! `dualtile fem` as a user runs it, on a `dualtile shell`-style folder whose midsurface.json is written with the
//! fem crate's generators.
mod support;

use std::path::Path;
use std::process::Output;

use dualtile_fem::MidSurface;
use dualtile_fem::generate::half_cylinder;
use support::{arg, assert_success, assert_user_error, dualtile, read_json, stdout};

/// `dualtile fem --shell SHELL --out OUT EXTRA…`.
fn fem(shell: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["fem", "--shell", arg(shell), "--out", arg(out)];
    args.extend_from_slice(extra);
    dualtile(&args)
}

/// A 60 mm half-cylinder arch (radius 30 mm, wall 1.2 mm) standing on its edges at z = 0.
fn shell_dir(dir: &Path) {
    let surface = half_cylinder(30.0, 60.0, 12, 10);
    let thickness_mm = vec![1.2; surface.positions.len()];
    let mid = MidSurface { surface, thickness_mm, connectors: vec![[30.0, 0.0, 30.0]] };
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("midsurface.json"), mid.to_json()).unwrap();
}

#[test]
fn fem_writes_json_vtu_and_png_for_a_shell_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let (shell, out) = (tmp.path().join("shell"), tmp.path().join("fem"));
    shell_dir(&shell);
    let o = fem(
        &shell,
        &out,
        &["--material", "pla", "--fix", "z<=0.7", "--load", "force=0,0,-10@z>=27", "--load", "gravity"],
    );
    assert_success(&o);
    let stdout = stdout(&o);
    assert!(stdout.contains("max von Mises") && stdout.contains("fem.json"), "{stdout}");
    let json = read_json(&out.join("fem.json"));
    assert_eq!(json["yield_strength_mpa"], 20.0, "PLA from the shipped profile");
    assert!(json["max_von_mises_mpa"].as_f64().unwrap() > 0.0);
    assert!(json["dofs"].as_u64().unwrap() > 1000);
    assert_eq!(json["load_case"]["loads"].as_array().unwrap().len(), 2);
    // 10 N down plus the arch's weight.
    assert!(json["total_force_n"][2].as_f64().unwrap() < -10.0);
    let vtu = std::fs::read_to_string(out.join("fem.vtu")).unwrap();
    assert!(vtu.starts_with("<?xml") && vtu.contains("Name=\"von_mises\""));
    assert_eq!(&std::fs::read(out.join("stress.png")).unwrap()[1..4], b"PNG");
}

#[test]
fn fem_optimize_records_the_loop_and_why_connectors_stayed() {
    let tmp = tempfile::tempdir().unwrap();
    let (shell, out) = (tmp.path().join("shell"), tmp.path().join("fem"));
    shell_dir(&shell);
    let o = fem(&shell, &out, &["--fix", "z<=0.7", "--load", "force=0,0,-200@z>=27", "--optimize"]);
    assert_success(&o);
    let json = read_json(&out.join("fem.json"));
    let its = json["iterations"].as_array().unwrap();
    assert!(its.len() > 1, "the arch under 200 N starts above yield: {json}");
    assert!(its[0]["max_von_mises_mpa"].as_f64().unwrap() > 20.0);
    assert!(its[1..].iter().all(|i| i["phase"] == "thickness"));
    assert_eq!(json["stop"], "below the stress limit");
    assert!(json["max_von_mises_mpa"].as_f64().unwrap() <= 20.0);
    assert!(json["notes"][0].as_str().unwrap().contains("connector widening skipped"));
    assert!(out.join("optimized_midsurface.json").is_file());
}

#[test]
fn a_part_that_fails_the_check_exits_3_after_writing_its_report() {
    let tmp = tempfile::tempdir().unwrap();
    let (shell, out) = (tmp.path().join("shell"), tmp.path().join("fem"));
    shell_dir(&shell);
    // 200 N on the 1.2 mm arch is above PLA's yield (the optimize test above starts there).
    let o = fem(&shell, &out, &["--fix", "z<=0.7", "--load", "force=0,0,-200@z>=27"]);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.starts_with("FAILS: ") && stderr.contains("below the required 1.00"), "{stderr}");
    assert!(stdout(&o).contains("FAILS"));
    let json = read_json(&out.join("fem.json"));
    assert!(!json["passes"].as_bool().unwrap());
    assert!(json["max_von_mises_mpa"].as_f64().unwrap() > 20.0);
}

#[test]
fn fem_user_mistakes_exit_2_with_a_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let shell = tmp.path().join("shell");
    shell_dir(&shell);
    let out = tmp.path().join("fem");
    let cases: [(&[&str], &str); 5] = [
        (&["--load", "force=0,0,-10@z>=27"], "rigid body"),
        (&["--fix", "z<=0.7&y<=-29&x<=0", "--load", "force=0,0,-10@z>=27"], "under-constrained"),
        (&["--fix", "z<=0.7"], "no load"),
        (&["--fix", "q<=0.7", "--load", "gravity"], "axis comparison"),
        (&["--fix", "z<=0.7", "--load", "gravity", "--material", "no-such-material"], "no-such-material"),
    ];
    for (extra, expect) in cases {
        assert_user_error(&fem(&shell, &out, extra), expect, &extra);
    }
    // A folder without midsurface.json: the message says which command makes one.
    assert_user_error(&fem(tmp.path(), &out, &["--fix", "z<=0", "--load", "gravity"]), "dualtile shell", &tmp.path());
}
