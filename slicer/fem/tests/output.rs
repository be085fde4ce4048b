//! fem.json, fem.vtu and stress.png, read back as a third party would.
use dualtile_fem::enhance::{Iteration, Phase};
use dualtile_fem::generate::box_mesh;
use dualtile_fem::output::{FemJson, RenderOptions, render_png, vtu_string, write_all};
use dualtile_fem::{Elastic, ElementOrder, FemOptions, LoadCase, analyse};

fn cantilever(order: ElementOrder) -> (dualtile_fem::Analysis, LoadCase) {
    let case = LoadCase::parse(&["x<=0"], &["force=0,0,-20@x>=40"]).unwrap();
    let mut o = FemOptions::default();
    o.order = order;
    (analyse(&box_mesh([0.0; 3], [40.0, 6.0, 4.0], [10, 2, 2]), &case, &Elastic::pla(), &o).unwrap(), case)
}

/// The whitespace-separated numbers of the DataArray named `name`.
fn data_array(xml: &str, name: &str) -> Vec<f64> {
    let tag = format!("Name=\"{name}\"");
    let start = xml.find(&tag).unwrap_or_else(|| panic!("no array {name}"));
    let body = &xml[start..];
    let open = body.find('>').unwrap() + 1;
    let close = body.find("</DataArray>").unwrap();
    body[open..close].split_whitespace().map(|t| t.parse().unwrap()).collect()
}

#[test]
fn vtu_carries_the_fields_and_reads_back() {
    for order in [ElementOrder::Linear, ElementOrder::Quadratic] {
        let (a, _) = cantilever(order);
        let xml = vtu_string(&a);
        let n = a.disc.nodes.len();
        let ne = a.disc.elements();
        assert!(xml.contains(&format!("NumberOfPoints=\"{n}\" NumberOfCells=\"{ne}\"")));
        let disp = data_array(&xml, "displacement");
        assert_eq!(disp.len(), 3 * n);
        for (i, u) in a.solution.displacement.iter().enumerate() {
            assert_eq!([disp[3 * i], disp[3 * i + 1], disp[3 * i + 2]], *u, "exact round trip");
        }
        assert_eq!(data_array(&xml, "von_mises"), a.solution.nodal_von_mises);
        let fixed = data_array(&xml, "fixed");
        assert_eq!(fixed.len(), n);
        for (p, f) in a.disc.nodes.iter().zip(&fixed) {
            assert_eq!(*f, if p[0] <= 1e-9 { 1.0 } else { 0.0 });
        }
        let force = data_array(&xml, "force");
        let fz: f64 = force.chunks(3).map(|c| c[2]).sum();
        assert!((fz + 20.0).abs() < 1e-9);
        let conn = data_array(&xml, "connectivity");
        let types = data_array(&xml, "types");
        let npe = if order == ElementOrder::Quadratic { 10 } else { 4 };
        assert_eq!(conn.len(), ne * npe);
        assert!(types.iter().all(|&t| t == if npe == 10 { 24.0 } else { 10.0 }));
        assert_eq!(*data_array(&xml, "offsets").last().unwrap(), (ne * npe) as f64);
        assert!(conn.iter().all(|&c| c >= 0.0 && (c as usize) < n));
    }
}

#[test]
fn json_and_png_are_written_and_readable() {
    let (a, case) = cantilever(ElementOrder::Quadratic);
    let dir = tempfile::tempdir().unwrap();
    let json = FemJson {
        report: a.report.clone(),
        material: Elastic::pla(),
        load_case: case,
        iterations: vec![Iteration::from_analysis(0, Phase::Initial, 0, &a)],
        stop: None,
        notes: Vec::new(),
    };
    write_all(dir.path(), &a, &json).unwrap();
    let text = std::fs::read_to_string(dir.path().join("fem.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "max_von_mises_mpa",
        "max_von_mises_at",
        "max_displacement_mm",
        "safety_factor",
        "dofs",
        "solve_s",
        "iterations",
    ] {
        assert!(v.get(key).is_some(), "fem.json lacks {key}");
    }
    assert_eq!(v["max_von_mises_mpa"].as_f64().unwrap(), a.report.max_von_mises_mpa);
    let back: FemJson = serde_json::from_str(&text).unwrap();
    assert_eq!(back.report.dofs, a.report.dofs);
    assert!(dir.path().join("fem.vtu").exists());

    let png = std::fs::read(dir.path().join("stress.png")).unwrap();
    let img = tiny_skia::Pixmap::decode_png(&png).unwrap();
    let o = RenderOptions::default();
    assert_eq!((img.width(), img.height()), (o.width, o.height));
    // The beam covers a good part of the frame and shows both ends of the colour scale (clamp red, tip blue).
    let px = img.data().chunks(4).filter(|p| p[..3] != [255, 255, 255]).count();
    assert!(px > (o.width * o.height / 20) as usize, "{px} coloured pixels");
    let reddish = img.data().chunks(4).filter(|p| p[0] > 120 && p[1] < 60 && p[2] < 60).count();
    let blueish = img.data().chunks(4).filter(|p| p[2] > 120 && p[0] < 60 && p[1] < 100).count();
    assert!(reddish > 50 && blueish > 50, "red {reddish} blue {blueish}");
    assert_eq!(render_png(&a, &o).unwrap(), png, "rendering is deterministic");
}
