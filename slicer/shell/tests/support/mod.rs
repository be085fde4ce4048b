//! What the shell test binaries share: the tiling fixture, coarse options that keep a debug run quick, and the
//! checks every written shell gets. Each binary uses only part of it, hence the `dead_code` allowance.
#![allow(dead_code, reason = "each tests/*.rs binary uses a different part of the support module")]

use std::path::Path;

use dualtile_mesh::Mesh;
use dualtile_shell::{Scale, ShellOptions, body_report, min_thickness};
use dualtile_tiling::Tiling;

/// The camel/dog tiling the tests cut with (written by `dualtile tile`, kept as a fixture).
pub fn tiling() -> Tiling {
    Tiling::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/camel-dog.tiling.json")).unwrap()
}

/// About `tiles` hollow tiles on 4 mm facets, previews at 120 px.
pub fn coarse(tiles: usize) -> ShellOptions {
    let mut options = ShellOptions::default();
    options.scale = Scale::Tiles(tiles);
    // Bridges at least as wide as the wall, as on the FDM profiles, so the thinnest material is the wall.
    options.connector_width_mm = 1.5;
    options.cut.edge_mm = 4.0;
    options.render_px = 120;
    options
}

/// Reads `dir`/shell.stl back and checks what the issue asks of the written mesh: one closed outward body whose
/// genus counts the holes, and a wall nowhere thinner than asked. Returns the thinnest wall.
pub fn check_written_stl(dir: &Path, wall: f64, tiles_cut: usize, rims: usize) -> f64 {
    check_body(&Mesh::read(&dir.join("shell.stl")).unwrap(), wall, tiles_cut, rims)
}

/// [`check_written_stl`], and the other files [`dualtile_shell::Shell::write`] writes read back: the 3MF with the
/// same triangles, the mid-surface at the wall's thickness, the PNG preview.
pub fn check_written(dir: &Path, wall: f64, tiles_cut: usize, rims: usize) {
    let mesh = Mesh::read(&dir.join("shell.stl")).unwrap();
    check_body(&mesh, wall, tiles_cut, rims);
    let three = Mesh::read(&dir.join("shell.3mf")).unwrap();
    assert_eq!(three.triangles.len(), mesh.triangles.len());
    let mid = dualtile_fem::MidSurface::read(&dir.join("midsurface.json")).unwrap();
    assert!(!mid.connectors.is_empty());
    assert!(mid.thickness_mm.iter().all(|&t| (t - wall).abs() < 1e-12));
    let png = std::fs::read(dir.join("shell.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

fn check_body(mesh: &Mesh, wall: f64, tiles_cut: usize, rims: usize) -> f64 {
    let body = body_report(mesh);
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    // A wall with H holes through it and R rims of its own is a closed surface of genus H + R − 1 (one hole in a
    // closed shell makes a cup, genus 0; each further hole a handle).
    assert_eq!(body.genus, (tiles_cut + rims) as i64 - 1, "{body:?}");
    let thinnest = min_thickness(mesh, 3.0 * wall);
    assert!(thinnest >= 0.95 * wall, "thinnest wall {thinnest} mm");
    thinnest
}
