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
    assert_eq!(initial.connector_width_mm.len(), design.base().connectors.len(), "one width per placed copy");
    assert!(initial.connector_width_mm.len() > tiling().tiling_vertices.len(), "copies over the tube");
    assert_eq!(initial.thickness_mm.len(), design.vertex_positions().len());
    let sites = design.connector_sites();
    assert!(sites.iter().all(|s| s.len() == 1), "each width applies at its one copy");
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

/// Widening one placed copy re-cuts only the holes around it: every hole outline point farther than the edit's
/// reach from the copy is where it was, some near it moved, and the volume grows by less than widening every copy
/// of the same tiling vertex does.
#[test]
fn widening_one_copy_changes_only_the_holes_around_it() {
    let surface = Primitive::parse("cylinder:60x40").unwrap().surface(4.0);
    let design = ShellDesign::new(&surface, &tiling(), &weak(12, 4.0), dualtile_fem::ShellOptions::default()).unwrap();
    let base = design.base().clone();
    let initial = design.initial();
    // A copy of the tiling vertex with the most copies on the tube, so that "all copies" differs from "one".
    let vertex = (0..tiling().tiling_vertices.len())
        .max_by_key(|&v| base.connector_vertex.iter().filter(|&&u| u == v).count())
        .unwrap();
    let copies: Vec<usize> = (0..base.connectors.len()).filter(|&k| base.connector_vertex[k] == vertex).collect();
    assert!(copies.len() >= 2, "{copies:?}");
    let (one, w) = (copies[0], 1.2);
    let mut single = initial.clone();
    single.connector_width_mm[one] = w;
    let mut every = initial.clone();
    for &k in &copies {
        every.connector_width_mm[k] = w;
    }
    let (s1, sall) = (design.shell(&single).unwrap(), design.shell(&every).unwrap());
    let v0 = base.report.volume_cm3;
    let (d1, dall) = (s1.report.volume_cm3 - v0, sall.report.volume_cm3 - v0);
    assert!(d1 > 0.0 && dall > 1.5 * d1, "one copy +{d1} cm³, all {} copies +{dall} cm³", copies.len());
    for shell in [&s1, &sall] {
        let body = body_report(&shell.mesh);
        assert!(body.is_one_closed_outward_body(), "{body:?}");
        assert_eq!(body.genus, (shell.report.tiles_cut + 2) as i64 - 1, "{body:?}");
    }
    // Hole outlines of the mid-surface: far from the widened copy, on the base shell's outline. Re-cut rings pass
    // through the boolean grid and the simplification again, so their points may move along the outline (by up to
    // `SIMPLIFY_MM`), and a new point sits on a mapped chord of the old one: within its sag on the 30 mm tube
    // (3 mm edges: under 0.04 mm).
    let outline = |mesh: &Mesh| -> Vec<(dualtile_mesh::Vec3, dualtile_mesh::Vec3)> {
        let open = dualtile_shell::thicken::open_edges(mesh);
        open.iter().map(|&(a, b)| (mesh.vertices[a as usize], mesh.vertices[b as usize])).collect()
    };
    let site = base.connectors[one];
    let reach = dualtile_pattern::LOCAL_REACH_WIDTHS * w + 0.5;
    let (before, after) = (outline(&base.mid), outline(&s1.mid));
    let off = |p: dualtile_mesh::Vec3| {
        before
            .iter()
            .map(|&(a, b)| {
                let d = b - a;
                let t = ((p - a).dot(d) / d.length_squared().max(1e-30)).clamp(0.0, 1.0);
                p.distance(a + d * t)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let tolerance = 0.05;
    let far_moved: Vec<f64> =
        after.iter().map(|e| e.0).filter(|&p| p.distance(site) > reach).map(off).filter(|&d| d > tolerance).collect();
    assert!(far_moved.is_empty(), "outline points moved far from the widened copy: {far_moved:?}");
    let near_moved =
        after.iter().map(|e| e.0).filter(|&p| p.distance(site) <= reach).filter(|&p| off(p) > tolerance).count();
    assert!(near_moved > 0, "the holes by the widened copy were re-cut");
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

/// The shipped pebble with thin connectors, fixed at its bottom and pushed sideways at its top by a load scaled
/// (the analysis is linear) to about 2.5 times yield on the first solve: the loop re-cuts the model's shell from
/// its one flattening, and the written shell passes and is still one closed body with a tunnel per hole.
#[test]
#[ignore = "several FEM solves of a pebble shell; release only"]
fn a_weak_pebble_is_optimised_below_yield_from_one_flattening() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/pebble.obj");
    let (mesh, report) = dualtile_shell::load_model(&path).unwrap();
    let model = dualtile_shell::map_model(&mesh, Some(report), &dualtile_shell::model_param_options(), 1.2).unwrap();
    let options = weak(25, 4.0);
    let material = Elastic::pla();
    let (fix, top) = ("z<=-22", "z>=22");
    let unit = LoadCase::parse(&[fix], &[&format!("force=1,0,0@{top}")]).unwrap();
    let design = ShellDesign::new(
        &model.surface,
        &tiling(),
        &dualtile_shell::model_shell_options(&options),
        dualtile_fem::ShellOptions::default(),
    )
    .unwrap();
    let built = design.build(&design.initial()).unwrap();
    let per_newton = dualtile_fem::analyse(&built.mesh, &unit, &material, &dualtile_fem::FemOptions::default())
        .unwrap()
        .report
        .max_von_mises_mpa;
    let force = 2.5 * material.yield_strength_mpa / per_newton;
    eprintln!("pebble: {per_newton:.3} MPa per N sideways; loading with {force:.1} N");
    let case = LoadCase::parse(&[fix], &[&format!("force={force},0,0@{top}")]).unwrap();
    let mut fem = StageOptions::default();
    fem.enhance.max_iterations = 24;
    let out = dualtile_shell::optimize_model_shell(&model, &tiling(), &options, &case, &material, &fem).unwrap();
    let history = &out.outcome.json.iterations;
    for it in history {
        eprintln!(
            "{} {:?} changed {} volume {:.0} mm³ max vM {:.2} MPa at {:?}",
            it.index, it.phase, it.changed, it.volume_mm3, it.max_von_mises_mpa, it.max_von_mises_at
        );
    }
    eprintln!("{:?} {:?}", out.outcome.json.stop, out.outcome.json.notes);
    assert!(history[0].max_von_mises_mpa > 2.0 * material.yield_strength_mpa, "{:?}", history[0]);
    let r = &out.outcome.json.report;
    assert!(r.passes && r.max_von_mises_mpa <= material.yield_strength_mpa, "{r:?}");
    assert!(history.len() > 1);
    assert!(out.shell.report.model.as_ref().is_some_and(|m| m.closed), "the model's summary is kept");
    let dir = tempfile::tempdir().unwrap();
    out.write(dir.path(), 100, &fem.render).unwrap();
    let written = Mesh::read(&dir.path().join("shell.stl")).unwrap();
    let body = body_report(&written);
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    // A closed wall with H holes through it: genus H − 1.
    assert_eq!(body.genus, out.shell.report.tiles_cut as i64 - 1, "{body:?}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("fem.json")).unwrap()).unwrap();
    assert_eq!(json["iterations"].as_array().unwrap().len(), history.len());
}
