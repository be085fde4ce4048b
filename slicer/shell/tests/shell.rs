//! End-to-end: a tiling and a primitive in, the written shell read back and checked.
use std::path::Path;

use dualtile_mesh::Mesh;
use dualtile_shell::{Primitive, Scale, ShellOptions, body_report, make_shell, min_thickness};
use dualtile_tiling::Tiling;

fn tiling() -> Tiling {
    Tiling::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/camel-dog.tiling.json")).unwrap()
}

fn coarse(tiles: usize) -> ShellOptions {
    let mut options = ShellOptions::default();
    options.scale = Scale::Tiles(tiles);
    // Bridges at least as wide as the wall, as on the FDM profiles, so the thinnest material is the wall.
    options.connector_width_mm = 1.5;
    options.cut.edge_mm = 4.0;
    options.render_px = 120;
    options
}

/// Reads the STL back and checks what the issue asks of the written mesh.
fn check_written(dir: &Path, wall: f64, tiles_cut: usize, rims: usize) {
    let mesh = Mesh::read(&dir.join("shell.stl")).unwrap();
    let body = body_report(&mesh);
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    // A wall with H holes through it and R rims of its own is a closed surface of genus H + R − 1.
    assert_eq!(body.genus, (tiles_cut + rims) as i64 - 1, "{body:?}");
    let thinnest = min_thickness(&mesh, 3.0 * wall);
    assert!(thinnest >= 0.95 * wall, "thinnest wall {thinnest} mm");
    let three = Mesh::read(&dir.join("shell.3mf")).unwrap();
    assert_eq!(three.triangles.len(), mesh.triangles.len());
    let mid = dualtile_fem::MidSurface::read(&dir.join("midsurface.json")).unwrap();
    assert!(!mid.connectors.is_empty());
    assert!(mid.thickness_mm.iter().all(|&t| (t - wall).abs() < 1e-12));
    let png = std::fs::read(dir.join("shell.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn an_open_cylinder_lampshade_becomes_one_closed_shell_with_a_tunnel_per_tile() {
    let surface = Primitive::parse("cylinder:80x60").unwrap().surface(4.0);
    let shell = make_shell(&surface, &tiling(), &coarse(30)).unwrap();
    let r = &shell.report;
    assert!(r.tiles_cut >= 20 && r.tiles_cut <= 40, "{r:?}");
    assert_eq!(r.boundary_loops, r.tiles_cut + 2);
    let dir = tempfile::tempdir().unwrap();
    shell.write(dir.path(), 120).unwrap();
    check_written(dir.path(), 1.2, r.tiles_cut, 2);
    // The wall is 1.2 mm of a 40 mm radius tube less the holes.
    let solid = std::f64::consts::TAU * 40.0 * 60.0 * 1.2 / 1000.0;
    assert!(r.volume_cm3 < solid && r.volume_cm3 > 0.4 * solid, "{} of {solid}", r.volume_cm3);
}
