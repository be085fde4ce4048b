//! `dualtile slice` as a user runs it.
use std::process::{Command, Output};

use dualtile_mesh::{Vec3, shapes};

fn dualtile(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualtile")).args(args).env_remove("RUST_LOG").output().expect("dualtile runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn slices_an_stl_into_gcode_and_a_layer_preview() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("tee.stl");
    std::fs::write(&mesh, shapes::t_shape(4.0, 16.0, 4.0, 2.0, 6.0).to_binary_stl()).unwrap();
    let out = dir.path().join("out");
    let output = dualtile(&[
        "slice",
        "--mesh",
        mesh.to_str().unwrap(),
        "--profile",
        "prusa-mk3s",
        "--center",
        "60,50",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let gcode = std::fs::read_to_string(out.join("tee.gcode")).unwrap();
    let png = std::fs::read(out.join("tee-layers.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(gcode.contains(";TYPE:Support material"));
    assert!(gcode.contains("; thumbnail begin 220x124 "));
    // Placed where asked: the model's extrusions centre on (60, 50).
    let mut xs = (f64::MAX, f64::MIN);
    let mut in_part = false;
    for line in dualtile_gcode::parse(&gcode).into_iter().flatten() {
        if let Some(t) = line.comment.as_deref().and_then(|c| c.strip_prefix("TYPE:")) {
            in_part = t == "External perimeter";
        }
        if let (true, Some(c)) = (in_part, &line.command) {
            if let (Some(x), true) = (c.get('X'), c.has('E')) {
                xs = (xs.0.min(x), xs.1.max(x));
            }
        }
    }
    assert!((f64::midpoint(xs.0, xs.1) - 60.0).abs() < 0.05, "{xs:?}");
}

#[test]
fn an_sla_profile_with_a_filament_is_a_clear_user_error() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("cube.stl");
    std::fs::write(&mesh, shapes::cuboid(Vec3::ZERO, Vec3::splat(10.0)).to_binary_stl()).unwrap();
    let output = dualtile(&[
        "slice",
        "--mesh",
        mesh.to_str().unwrap(),
        "--profile",
        "prusa-sl1s",
        "--material",
        "pla",
        "--out",
        "/nonexistent",
    ]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("error: `pla` is a filament material; an SLA print needs a resin"));
}

#[test]
fn a_model_larger_than_the_bed_is_a_user_error_naming_the_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("plank.stl");
    std::fs::write(&mesh, shapes::cuboid(Vec3::ZERO, Vec3::new(260.0, 10.0, 5.0)).to_binary_stl()).unwrap();
    let output =
        dualtile(&["slice", "--mesh", mesh.to_str().unwrap(), "--profile", "prusa-mk3s", "--out", "/nonexistent"]);
    assert_eq!(output.status.code(), Some(2));
    let text = stderr(&output);
    assert!(text.contains("260.0 × 10.0 × 5.0") && text.contains("250.0 × 210.0 × 210.0"), "{text}");
}

#[test]
fn a_broken_mesh_file_is_a_user_error() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("broken.stl");
    std::fs::write(&mesh, b"not an stl at all").unwrap();
    let output =
        dualtile(&["slice", "--mesh", mesh.to_str().unwrap(), "--profile", "prusa-mk3s", "--out", "/nonexistent"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("broken.stl: STL:"), "{}", stderr(&output));
}
