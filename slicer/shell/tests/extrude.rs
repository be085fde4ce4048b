//! The FEM's extrusion of cut mid-surfaces: every shell the shell stage cuts must also extrude into a closed solid
//! of positively oriented tetrahedra (`dualtile_fem::extrude_shell`), as its written STL is one closed body.
mod support;

use dualtile_fem::{ShellOptions as SolidOptions, ShellSolid, SurfaceMesh, extrude_shell};
use dualtile_shell::{Primitive, Shell, ShellOptions, body_report, make_shell};
use support::{coarse, tiling};

/// The shell of `spec` with about `tiles` tiles of connectors `width` mm wide on `edge` mm facets, and its FEM
/// solid, both checked; returns a one-line summary for the sweep's report.
fn check(spec: &str, tiles: usize, width: f64, edge: f64) -> String {
    let mut options: ShellOptions = coarse(tiles);
    options.connector_width_mm = width;
    options.cut.edge_mm = edge;
    let surface = Primitive::parse(spec).unwrap().surface(edge);
    let shell: Shell = match make_shell(&surface, &tiling(), &options) {
        Ok(s) => s,
        // Not this test's concern (e.g. too few tiles fit): say so in the sweep rather than hide it.
        Err(e) => return format!("{spec} tiles {tiles} w {width} edge {edge}: no shell ({e})"),
    };
    assert!(body_report(&shell.mesh).is_one_closed_outward_body());
    let surface = SurfaceMesh {
        positions: shell.mid.vertices.iter().map(dualtile_mesh::Vec3::to_array).collect(),
        triangles: shell.mid.triangles.clone(),
    };
    let solid: ShellSolid = extrude_shell(&surface, &shell.thickness_mm, &SolidOptions::default())
        .unwrap_or_else(|e| panic!("{spec} tiles {tiles} w {width} edge {edge}: {e}"));
    let mesh = &solid.mesh;
    mesh.check_watertight().unwrap_or_else(|e| panic!("{spec} tiles {tiles}: {e}"));
    // Relative to the straight prism over its triangle, every element keeps a positive volume: none inverted and
    // silently re-oriented.
    assert!(solid.min_volume_ratio > 0.0, "{spec} tiles {tiles}: volume ratio {}", solid.min_volume_ratio);
    for t in 0..mesh.tets.len() {
        let p = mesh.tet_points(t);
        assert!(dualtile_fem::element::signed_volume(p[0], p[1], p[2], p[3]) > 0.0);
    }
    let q = mesh.quality();
    assert!(q.min_radius_ratio > 0.0 && q.min_radius_ratio.is_finite(), "{q:?}");
    // The solid is the wall: its volume is the shell's, up to the shell's lean and curvature corrections.
    let shell_volume = shell.report.volume_cm3 * 1000.0;
    assert!((mesh.volume() / shell_volume - 1.0).abs() < 0.05, "{} vs {shell_volume} mm³", mesh.volume());
    format!(
        "{spec} tiles {tiles} (cut {}) w {width} edge {edge}: {} tets, watertight, min volume ratio {:.3}, smoothed {}, relaxed {}, \
         radius ratio min {:.4} mean {:.3}, dihedral {:.1}..{:.1}°, slivers {}",
        shell.report.tiles_cut,
        q.tets,
        solid.min_volume_ratio,
        solid.smoothed_vertices,
        solid.relaxed_vertices,
        q.min_radius_ratio,
        q.mean_radius_ratio,
        q.min_dihedral_deg,
        q.max_dihedral_deg,
        q.slivers
    )
}

/// The cut mid-surfaces whose extrusion used to fail its own watertightness check (inverted prisms at triangles
/// far smaller than the wall, where a hole outline passes close to a facet's corner).
#[test]
#[ignore = "several shells on 4 mm facets; release only"]
fn the_known_reproducers_extrude_watertight() {
    for (spec, tiles, width) in [
        ("sphere:60", 12, 1.5),
        ("sphere:60", 12, 0.4),
        ("cylinder:60x40", 14, 0.4),
        ("cylinder:60x40", 15, 0.4),
        ("cylinder:60x40", 16, 0.4),
        ("cylinder:60x40", 14, 1.5),
        ("cylinder:60x40", 16, 1.5),
    ] {
        eprintln!("{}", check(spec, tiles, width, 4.0));
    }
}

/// Surfaces × tile counts × connector widths; `SWEEP_EDGE` (mm, default 4) sets the facets.
#[test]
#[ignore = "a sweep of about a hundred shells; release only, run by hand"]
fn sweep_surfaces_and_tile_counts() {
    let edge: f64 = std::env::var("SWEEP_EDGE").map_or(4.0, |e| e.parse().unwrap());
    let specs = ["sphere:60", "sphere:100", "cylinder:60x40", "cylinder:80x120", "bowl:100", "vase:60x70"];
    let (mut passed, mut failed) = (Vec::new(), Vec::new());
    for spec in specs {
        for tiles in (8..=40).step_by(2) {
            for width in [0.4, 1.5] {
                // Every case runs, so the report lists all failures, not the first.
                match std::panic::catch_unwind(|| check(spec, tiles, width, edge)) {
                    Ok(line) => {
                        eprintln!("{line}");
                        passed.push(line);
                    }
                    Err(_) => failed.push(format!("{spec} tiles {tiles} w {width} edge {edge}")),
                }
            }
        }
    }
    eprintln!("{} cases passed, {} failed: {failed:?}", passed.len(), failed.len());
    assert!(failed.is_empty(), "{failed:?}");
}
