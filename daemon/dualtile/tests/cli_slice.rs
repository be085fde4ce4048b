//! `dualtile slice` as a user runs it.
mod support;

use dualtile_mesh::{Vec3, shapes};
use support::{arg, assert_success, assert_user_error, slice, write_stl};

#[test]
fn slices_an_stl_into_gcode_and_a_layer_preview() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_stl(dir.path(), "tee.stl", &shapes::t_shape(4.0, 16.0, 4.0, 2.0, 6.0));
    let out = dir.path().join("out");
    assert_success(&slice(&mesh, "prusa-mk3s", &["--center", "60,50", "--out", arg(&out)]));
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
    let mesh = write_stl(dir.path(), "cube.stl", &shapes::cuboid(Vec3::ZERO, Vec3::splat(10.0)));
    let output = slice(&mesh, "prusa-sl1s", &["--material", "pla", "--out", "/nonexistent"]);
    let err = assert_user_error(&output, "`pla` is a filament material; an SLA print needs a resin", &mesh);
    assert!(err.contains("error: `pla` is a filament material"), "{err}");
}

#[test]
fn a_model_larger_than_the_bed_is_a_user_error_naming_the_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_stl(dir.path(), "plank.stl", &shapes::cuboid(Vec3::ZERO, Vec3::new(260.0, 10.0, 5.0)));
    let text = assert_user_error(&slice(&mesh, "prusa-mk3s", &["--out", "/nonexistent"]), "260.0 × 10.0 × 5.0", &mesh);
    assert!(text.contains("250.0 × 210.0 × 210.0"), "{text}");
}

#[test]
fn a_broken_mesh_file_is_a_user_error() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("broken.stl");
    std::fs::write(&mesh, b"not an stl at all").unwrap();
    assert_user_error(&slice(&mesh, "prusa-mk3s", &["--out", "/nonexistent"]), "broken.stl: STL:", &mesh);
}
