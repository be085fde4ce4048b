//! `dualtile slice` with an SLA printer profile, as a user runs it.
mod support;

use std::io::Read as _;

use dualtile_mesh::{Vec3, shapes};
use support::{arg, assert_success, assert_user_error, slice, write_stl};

/// An SL1S-derived profile with a 20 × 24 mm window, so the test stays fast.
const TINY_SL1S: &str = r#"
inherits = "prusa-sl1s"
display_name = "SL1S window for tests"

[display]
pixels_x = 400
pixels_y = 480
width_mm = 20.4
height_mm = 24.48

[layers]
layer_height_mm = 0.1
"#;

#[test]
fn slice_writes_an_sl1_archive_and_a_preview() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_stl(dir.path(), "t-part.stl", &shapes::t_shape(3.0, 12.0, 4.0, 2.0, 4.0));
    let profile = dir.path().join("tiny-sl1s.toml");
    std::fs::write(&profile, TINY_SL1S).unwrap();
    let out = dir.path().join("out");
    assert_success(&slice(&mesh, "tiny-sl1s", &["--profiles-dir", arg(&profile), "--out", arg(&out)]));
    let preview = std::fs::read(out.join("t-part-preview.png")).unwrap();
    assert_eq!(&preview[1..4], b"PNG");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(out.join("t-part.sl1")).unwrap()).unwrap();
    let mut config = String::new();
    zip.by_name("config.ini").unwrap().read_to_string(&mut config).unwrap();
    let get = |key: &str| {
        config.lines().find_map(|l| l.strip_prefix(&format!("{key} = "))).unwrap_or_else(|| panic!("{key}")).to_owned()
    };
    assert_eq!(get("jobDir"), "t-part");
    assert_eq!(get("materialName"), "standard-resin");
    let layers = get("numFast").parse::<usize>().unwrap() + get("numSlow").parse::<usize>().unwrap();
    // 1 mm pad + 5 mm elevation + 6 mm part at 0.1 mm.
    assert_eq!(layers, 120);
    let pngs = zip.file_names().filter(|n| n.starts_with("t-part") && n.to_ascii_lowercase().ends_with(".png")).count();
    assert_eq!(pngs, layers);
}

#[test]
fn a_part_too_big_for_the_display_is_a_user_error() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_stl(dir.path(), "big.stl", &shapes::cuboid(Vec3::ZERO, Vec3::new(200.0, 10.0, 10.0)));
    let output = slice(&mesh, "prusa-sl1s", &["--out", arg(dir.path())]);
    let err = assert_user_error(&output, "the part does not fit the display", &mesh);
    assert!(err.starts_with("error: the part does not fit the display: it needs 200.00"), "{err}");
}
