//! The stage `dualtile fem` runs: midsurface.json in, fem.json / fem.vtu / stress.png out, read back as a third party
//! would (the VTU through an XML parser, checked the way VTK's reader walks it).
use std::path::Path;

use dualtile_fem::enhance::Phase;
use dualtile_fem::generate::{NeckedStrip, half_cylinder};
use dualtile_fem::stage::{self, MIDSURFACE_FILE, StageOptions};
use dualtile_fem::{Elastic, FemError, LoadCase, MidSurface, StageError};

fn arch() -> MidSurface {
    let surface = half_cylinder(30.0, 60.0, 12, 10);
    let thickness_mm = vec![1.2; surface.positions.len()];
    MidSurface { surface, thickness_mm, connectors: vec![[30.0, 0.0, 30.0]] }
}

fn arch_case() -> LoadCase {
    LoadCase::parse(&["z<=0.7"], &["force=0,0,-20@z>=27"]).unwrap()
}

fn write_shell_dir(dir: &Path, mid: &MidSurface) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(MIDSURFACE_FILE), mid.to_json()).unwrap();
}

#[test]
fn a_check_writes_the_three_files_with_the_issue_fields() {
    let tmp = tempfile::tempdir().unwrap();
    let shell_dir = tmp.path().join("shell");
    write_shell_dir(&shell_dir, &arch());
    let mid = stage::read_shell_dir(&shell_dir).unwrap();
    let out = stage::run(&mid, &arch_case(), &Elastic::pla(), &StageOptions::default()).unwrap();
    let files = stage::write(&tmp.path().join("fem"), &out, None, &StageOptions::default().render).unwrap();
    let names: Vec<_> = files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["fem.json", "fem.vtu", "stress.png"]);
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&files[0]).unwrap()).unwrap();
    for key in ["max_von_mises_mpa", "max_displacement_mm", "safety_factor", "dofs", "solve_s"] {
        assert!(json[key].is_number(), "{key} missing: {json}");
    }
    let vm = json["max_von_mises_mpa"].as_f64().unwrap();
    assert!(vm > 0.0 && (json["safety_factor"].as_f64().unwrap() - 20.0 / vm).abs() < 1e-9);
    assert_eq!(json["max_von_mises_at"].as_array().unwrap().len(), 3);
    assert_eq!(json["iterations"].as_array().unwrap().len(), 1);
    assert!((json["total_force_n"][2].as_f64().unwrap() + 20.0).abs() < 1e-9);
    assert!(json.get("stop").is_none(), "a plain check has no stop reason");
    let png = std::fs::read(&files[2]).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

/// The XML structure ParaView's and meshio's readers walk: one Piece whose PointData arrays have one tuple per
/// point, CellData one per cell, Points three components, and Cells whose offsets, types and connectivity agree.
#[test]
fn fem_vtu_is_a_well_formed_unstructured_grid() {
    let mid = arch();
    let out = stage::run(&mid, &arch_case(), &Elastic::pla(), &StageOptions::default()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let files = stage::write(tmp.path(), &out, None, &StageOptions::default().render).unwrap();
    let text = std::fs::read_to_string(&files[1]).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("fem.vtu is well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "VTKFile");
    assert_eq!(root.attribute("type"), Some("UnstructuredGrid"));
    assert_eq!(root.attribute("byte_order"), Some("LittleEndian"));
    let grid: Vec<_> = root.children().filter(roxmltree::Node::is_element).collect();
    assert_eq!(grid.len(), 1);
    assert_eq!(grid[0].tag_name().name(), "UnstructuredGrid");
    let pieces: Vec<_> = grid[0].children().filter(|n| n.has_tag_name("Piece")).collect();
    assert_eq!(pieces.len(), 1);
    let piece = pieces[0];
    let points: usize = piece.attribute("NumberOfPoints").unwrap().parse().unwrap();
    let cells: usize = piece.attribute("NumberOfCells").unwrap().parse().unwrap();
    assert_eq!(points, out.analysis.disc.nodes.len());
    assert_eq!(cells, out.analysis.disc.elements());
    let section = |name: &str| piece.children().find(|n| n.has_tag_name(name)).unwrap_or_else(|| panic!("no {name}"));
    let arrays = |name: &str| -> Vec<(String, usize, Vec<f64>)> {
        section(name)
            .children()
            .filter(roxmltree::Node::is_element)
            .map(|a| {
                assert_eq!(a.tag_name().name(), "DataArray");
                assert_eq!(a.attribute("format"), Some("ascii"));
                assert!(matches!(a.attribute("type"), Some("Float64" | "Int32" | "Int64" | "UInt8")));
                let comps = a.attribute("NumberOfComponents").map_or(1, |c| c.parse().unwrap());
                let values = a.text().unwrap_or("").split_whitespace().map(|t| t.parse().unwrap()).collect();
                (a.attribute("Name").unwrap().to_owned(), comps, values)
            })
            .collect()
    };
    let point_data = arrays("PointData");
    let names: Vec<&str> = point_data.iter().map(|(n, _, _)| n.as_str()).collect();
    assert_eq!(names, ["displacement", "von_mises", "fixed", "force"]);
    for (name, comps, values) in &point_data {
        assert_eq!(values.len(), comps * points, "{name}");
    }
    assert_eq!(point_data[0].1, 3);
    assert_eq!(point_data[3].1, 3);
    assert!(point_data[2].2.iter().all(|&f| f == 0.0 || f == 1.0));
    assert!(point_data[2].2.contains(&1.0) && point_data[2].2.contains(&0.0));
    let fz: f64 = point_data[3].2.chunks(3).map(|c| c[2]).sum();
    assert!((fz + 20.0).abs() < 1e-9, "force per node sums to the load: {fz}");
    for (name, comps, values) in arrays("CellData") {
        assert_eq!(values.len(), comps * cells, "{name}");
    }
    let pts = arrays("Points");
    assert_eq!((pts.len(), pts[0].1, pts[0].2.len()), (1, 3, 3 * points));
    let cell_arrays = arrays("Cells");
    let get = |n: &str| &cell_arrays.iter().find(|(name, _, _)| name == n).unwrap().2;
    let (conn, offsets, types) = (get("connectivity"), get("offsets"), get("types"));
    assert_eq!((offsets.len(), types.len()), (cells, cells));
    let mut previous = 0.0;
    for (o, t) in offsets.iter().zip(types) {
        let nodes = match *t as u8 {
            10 => 4.0,
            24 => 10.0,
            other => panic!("cell type {other}"),
        };
        assert_eq!(o - previous, nodes, "offsets step by the cell type's node count");
        previous = *o;
    }
    assert_eq!(previous as usize, conn.len());
    assert!(conn.iter().all(|&c| c >= 0.0 && (c as usize) < points));
}

#[test]
fn optimising_a_bare_mid_surface_thickens_the_wall_and_says_connectors_were_not_widened() {
    let strip = NeckedStrip { nx: 32, ny: 6, ..NeckedStrip::default() };
    let surface = strip.surface(strip.connector_width);
    let thickness_mm = vec![strip.thickness; surface.positions.len()];
    let mid = MidSurface { surface, thickness_mm, connectors: vec![[50.0, 0.0, 0.0]] };
    let case = LoadCase::parse(&["x<=0"], &["force=0,0,-0.6@x>=92"]).unwrap();
    let mut options = StageOptions::default();
    options.optimize = true;
    let m = Elastic::pla();
    let out = stage::run(&mid, &case, &m, &options).unwrap();
    let its = &out.json.iterations;
    assert!(its[0].max_von_mises_mpa > 2.0 * m.yield_strength_mpa, "starts weak: {}", its[0].max_von_mises_mpa);
    assert!(its.len() > 1);
    assert!(its[1..].iter().all(|i| i.phase == Phase::Thickness), "no connector phase: {its:?}");
    assert!(out.json.report.max_von_mises_mpa <= m.yield_strength_mpa);
    assert_eq!(out.json.stop.as_deref(), Some("below the stress limit"));
    assert!(out.json.notes.iter().any(|n| n.contains("connector widening skipped")), "{:?}", out.json.notes);
    assert!(its.last().unwrap().volume_mm3 > its[0].volume_mm3);
    // The thickened mid-surface is written for the shell stage to rebuild from, and reads back valid.
    let tmp = tempfile::tempdir().unwrap();
    let files = stage::write(tmp.path(), &out, Some(&mid), &options.render).unwrap();
    let back = MidSurface::read(files.last().unwrap()).unwrap();
    assert_eq!(back.thickness_mm, out.thickness_mm);
    assert!(back.thickness_mm.iter().zip(&mid.thickness_mm).any(|(a, b)| a > b));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&files[0]).unwrap()).unwrap();
    assert!(json["notes"][0].as_str().unwrap().contains("midsurface.json"));
    assert_eq!(json["iterations"].as_array().unwrap().len(), its.len());
}

#[test]
fn under_constrained_and_missing_inputs_are_user_errors_with_a_reason() {
    let mid = arch();
    let m = Elastic::pla();
    let o = StageOptions::default();
    // Held only at the two nodes of one corner of the base (inner and outer sheet): the arch can still turn about
    // the line through them.
    let line = LoadCase::parse(&["z<=0.7&y<=-29&x<=0"], &["force=0,0,-20@z>=27"]).unwrap();
    let Err(err) = stage::run(&mid, &line, &m, &o) else { panic!("a two-node support was accepted") };
    assert!(matches!(err, StageError::Fem(FemError::RigidBodyMotion { .. })), "{err}");
    assert!(err.is_user_error() && err.to_string().contains("under-constrained"), "{err}");
    let none = LoadCase::parse::<&str>(&[], &["force=0,0,-20@z>=27"]).unwrap();
    let Err(err) = stage::run(&mid, &none, &m, &o) else { panic!("no support was accepted") };
    assert!(err.is_user_error() && err.to_string().contains("rigid body"), "{err}");
    let tmp = tempfile::tempdir().unwrap();
    let Err(err) = stage::read_shell_dir(tmp.path()) else { panic!("an empty folder was accepted") };
    assert!(err.is_user_error() && err.to_string().contains("dualtile shell"), "{err}");
}
