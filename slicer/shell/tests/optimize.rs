//! The shell as the FEM loop's design: connectors re-cut wider, then the wall thickened, and the written shell
//! still one closed body with a tunnel per hole.
mod support;

use dualtile_fem::enhance::Phase;
use dualtile_fem::stage::StageOptions;
use dualtile_fem::{Design, Elastic, LoadCase};
use dualtile_mesh::Mesh;
use dualtile_shell::{Primitive, Scale, ShellDesign, ShellOptions, body_report, optimize_shell};
use support::tiling;

/// A lampshade with deliberately thin (0.4 mm) connectors.
fn weak(tiles: usize, edge: f64) -> ShellOptions {
    let mut options = ShellOptions::default();
    options.scale = Scale::Tiles(tiles);
    options.connector_width_mm = 0.4;
    options.cut.edge_mm = edge;
    options.render_px = 100;
    options
}

/// Wider connectors re-cut the holes smaller: more material, a different mid-surface, every vertex's thickness
/// taken from the nearest initial vertex, and still a closed solid.
#[test]
fn a_shell_design_recuts_wider_connectors() {
    let surface = Primitive::parse("cylinder:60x40").unwrap().surface(4.0);
    let design = ShellDesign::new(&surface, &tiling(), &weak(12, 4.0), dualtile_fem::ShellOptions::default()).unwrap();
    let initial = design.initial();
    assert_eq!(initial.connector_width_mm.len(), tiling().tiling_vertices.len());
    assert_eq!(initial.thickness_mm.len(), design.vertex_positions().len());
    let sites = design.connector_sites();
    assert!(sites.iter().all(|s| !s.is_empty()), "every tiling vertex has copies on the tube");
    let before = design.build(&initial).unwrap();
    let mut wider = initial.clone();
    wider.connector_width_mm.iter_mut().for_each(|w| *w = 1.2);
    let after = design.build(&wider).unwrap();
    before.mesh.check_watertight().unwrap();
    after.mesh.check_watertight().unwrap();
    assert!(after.mesh.volume() > before.mesh.volume() * 1.001, "{} vs {}", after.mesh.volume(), before.mesh.volume());
    assert_eq!(after.vertex_of_node.len(), after.mesh.nodes.len());
    assert!(after.vertex_of_node.iter().all(|&v| (v as usize) < initial.thickness_mm.len()));
    // Thickness follows the nearest initial vertex: doubling it everywhere doubles the wall everywhere.
    let mut thick = wider.clone();
    thick.thickness_mm.iter_mut().for_each(|t| *t *= 2.0);
    let doubled = design.build(&thick).unwrap();
    assert!((doubled.mesh.volume() / after.mesh.volume() - 2.0).abs() < 0.02);
    let shell = design.shell(&thick).unwrap();
    let body = body_report(&shell.mesh);
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    assert_eq!(body.genus, (shell.report.tiles_cut + 2) as i64 - 1, "{body:?}");
    assert!(shell.thickness_mm.iter().all(|&t| (t - 2.4).abs() < 1e-12));
}

#[test]
#[ignore = "a dozen FEM solves of a lampshade; release only"]
fn a_weak_lampshade_is_widened_then_thickened_below_yield() {
    let surface = Primitive::parse("cylinder:60x40").unwrap().surface(3.0);
    let options = weak(12, 3.0);
    let case = LoadCase::parse(&["z<=2"], &["force=16,0,0@z>=38"]).unwrap();
    let material = Elastic::pla();
    let mut fem = StageOptions::default();
    fem.enhance.max_iterations = 24;
    let out = optimize_shell(&surface, &tiling(), &options, &case, &material, &fem).unwrap();
    let history = &out.outcome.json.iterations;
    for it in history {
        eprintln!(
            "{} {:?} changed {} volume {:.0} mm³ max vM {:.2} MPa at {:?} dofs {} {:.2} s",
            it.index,
            it.phase,
            it.changed,
            it.volume_mm3,
            it.max_von_mises_mpa,
            it.max_von_mises_at,
            it.dofs,
            it.solve_s
        );
    }
    eprintln!("{:?} {:?}", out.outcome.json.stop, out.outcome.json.notes);
    let first = &history[0];
    assert!(first.max_von_mises_mpa > 1.5 * material.yield_strength_mpa, "not weak enough: {first:?}");
    let r = &out.outcome.json.report;
    assert!(r.passes && r.max_von_mises_mpa <= material.yield_strength_mpa, "{r:?}");
    // Connectors first: the first change widened them, and no widening came after a thickening.
    assert_eq!(history[1].phase, Phase::Connectors, "{history:?}");
    let first_thickening = history.iter().position(|it| it.phase == Phase::Thickness).unwrap_or(history.len());
    assert!(history[first_thickening..].iter().all(|it| it.phase != Phase::Connectors));
    assert!(out.outcome.params.connector_width_mm.iter().any(|&w| w > 0.4));
    let dir = tempfile::tempdir().unwrap();
    let files = out.write(dir.path(), 100, &fem.render).unwrap();
    for name in ["shell.stl", "shell.3mf", "midsurface.json", "fem.json", "fem.vtu", "stress.png"] {
        assert!(files.iter().any(|f| f.ends_with(name)), "{name} not written: {files:?}");
    }
    let mesh = Mesh::read(&dir.path().join("shell.stl")).unwrap();
    let body = body_report(&mesh);
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    assert_eq!(body.genus, (out.shell.report.tiles_cut + 2) as i64 - 1, "{body:?}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("fem.json")).unwrap()).unwrap();
    assert_eq!(json["iterations"].as_array().unwrap().len(), history.len());
    assert_eq!(json["iterations"][1]["phase"], "connectors");
}
