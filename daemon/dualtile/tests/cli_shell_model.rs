//! `dualtile shell --model` as a user runs it: the shipped pebble model, and inputs it must refuse.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dualtile_mesh::Mesh;

fn dualtile(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualtile")).args(args).env_remove("RUST_LOG").output().expect("dualtile runs")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tiling() -> String {
    root().join("slicer/shell/tests/data/camel-dog.tiling.json").display().to_string()
}

fn shell(model: &Path, out: &Path, extra: &[&str]) -> Output {
    let (model, out, tiling) = (model.display().to_string(), out.display().to_string(), tiling());
    let mut args =
        vec!["shell", "--tiling", &tiling, "--model", &model, "--profile", "prusa-mk3s", "--edge", "4", "--out", &out];
    args.extend_from_slice(extra);
    dualtile(&args)
}

#[test]
fn the_shipped_pebble_becomes_one_closed_shell() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("pebble");
    let o = shell(&root().join("models/pebble.obj"), &out, &["--tiles", "25", "--seam", "-z"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("hollow tiles cut") && stdout.contains("too near a seam or rim"), "{stdout}");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("shell.json")).unwrap()).unwrap();
    let tiles = json["tiles_cut"].as_i64().unwrap();
    assert!(tiles >= 10, "{json}");
    assert_eq!(json["model"]["closed"], true);
    let mesh = Mesh::read(&out.join("shell.stl")).unwrap();
    let body = dualtile_shell::body_report(&mesh);
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    // A closed wall with H holes through it: genus H − 1.
    assert_eq!(body.genus, tiles - 1, "{body:?}");
    let wall = json["wall_mm"].as_f64().unwrap();
    assert!(dualtile_shell::min_thickness(&mesh, 3.0 * wall) >= 0.95 * wall);
}

/// `--optimize` on a model: the loop's files next to the shell's, the model's summary kept in shell.json, and the
/// written shell still one closed body with a tunnel per hole. A light load passes on the first solve (the loop's
/// re-cuts of a model are exercised in release by dualtile-shell's tests/optimize.rs).
#[test]
fn a_model_shell_can_be_optimised() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("pebble");
    let pebble = root().join("models/pebble.obj");
    let extra = ["--tiles", "25", "--optimize", "--fix", "z<=-22", "--load", "force=1,0,0@z>=22"];
    let o = shell(&pebble, &out, &extra);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("iteration 0") && stdout.contains("passes"), "{stdout}");
    for name in ["shell.stl", "shell.3mf", "shell.json", "midsurface.json", "fem.json", "fem.vtu", "stress.png"] {
        assert!(out.join(name).is_file(), "{name} missing; {stdout}");
    }
    let fem: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("fem.json")).unwrap()).unwrap();
    assert_eq!(fem["iterations"][0]["phase"], "initial");
    assert!(fem["max_von_mises_mpa"].as_f64().unwrap() <= 20.0, "{fem}");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("shell.json")).unwrap()).unwrap();
    assert_eq!(json["model"]["closed"], true, "{json}");
    let tiles = json["tiles_cut"].as_i64().unwrap();
    let body = dualtile_shell::body_report(&Mesh::read(&out.join("shell.stl")).unwrap());
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    assert_eq!(body.genus, tiles - 1, "{body:?}");

    let o = shell(&pebble, &tmp.path().join("b"), &["--optimize", "--fix", "z<=-22"]);
    assert_eq!(o.status.code(), Some(2), "a model without a load is a user error");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--load"));
}

#[test]
fn a_bad_seam_direction_and_a_torus_are_user_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let o = shell(&root().join("models/pebble.obj"), &tmp.path().join("a"), &["--seam", "sideways"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.starts_with("error: ") && err.contains("seam direction \"sideways\""), "{err}");

    let mut text = String::new();
    let (nu, nv) = (24, 12);
    for i in 0..nu {
        let u = std::f64::consts::TAU * f64::from(i) / f64::from(nu);
        for j in 0..nv {
            let v = std::f64::consts::TAU * f64::from(j) / f64::from(nv);
            let r = 30.0 + 12.0 * v.cos();
            writeln!(text, "v {} {} {}", r * u.cos(), r * u.sin(), 12.0 * v.sin()).unwrap();
        }
    }
    let at = |i: u32, j: u32| (i % nu) * nv + j % nv + 1;
    for i in 0..nu {
        for j in 0..nv {
            writeln!(text, "f {} {} {}", at(i, j), at(i + 1, j), at(i + 1, j + 1)).unwrap();
            writeln!(text, "f {} {} {}", at(i, j), at(i + 1, j + 1), at(i, j + 1)).unwrap();
        }
    }
    let torus = tmp.path().join("torus.obj");
    std::fs::write(&torus, text).unwrap();
    let o = shell(&torus, &tmp.path().join("b"), &[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("torus.obj") && err.contains("genus 1"), "{err}");
}

/// Like `panel` and `laser`, `shell` takes two shapes instead of a tiling.json: it tiles them with the balanced
/// search, keeps the tiling it used beside the shell (so the run can be repeated with --tiling), and refuses to be
/// given neither or both.
#[test]
fn a_shell_can_start_from_two_shapes_and_keeps_the_tiling_it_used() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sphere");
    let out_arg = out.display().to_string();
    let common = ["shell", "--primitive", "sphere:80", "--profile", "prusa-mk3s", "--tiles", "20", "--edge", "4"];
    let mut args = common.to_vec();
    args.extend(["--primary", "bird", "--secondary", "fish", "--out", &out_arg]);
    let o = dualtile(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written = dualtile_tiling::Tiling::read(&out.join("tiling.json")).expect("the tiling used is kept");
    assert_eq!((written.primary.as_str(), written.secondary.as_str()), ("bird", "fish"));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("shell.json")).unwrap()).unwrap();
    assert!(json["tiles_cut"].as_i64().unwrap() >= 5, "{json}");
    let body = dualtile_shell::body_report(&Mesh::read(&out.join("shell.stl")).unwrap());
    assert!(body.is_one_closed_outward_body(), "{body:?}");

    let tiling = tiling();
    for (extra, says) in [
        (vec![], "--tiling"),
        (vec!["--tiling", tiling.as_str(), "--primary", "bird", "--secondary", "fish"], "cannot be used with"),
        (vec!["--primary", "bird"], "--secondary"),
    ] {
        let mut args = common.to_vec();
        args.extend(extra);
        args.extend(["--out", &out_arg]);
        let o = dualtile(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
