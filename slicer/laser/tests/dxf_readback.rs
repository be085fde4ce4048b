//! cut.dxf read back with the independent `dxf` crate, and cut.svg checked
//! for what laser software reads.
mod common;

use common::raster::read_dxf;
use dualtile_laser::LaserOptions;

fn job_dir() -> (tempfile::TempDir, serde_json::Value) {
    let tiling = common::tiling("camel-dog");
    let options = LaserOptions::default().with_scale(0.4).with_sheet(160.0, 120.0);
    let job = common::plan(&tiling, "plywood-3mm", &options).unwrap();
    let dir = tempfile::tempdir().unwrap();
    job.write(dir.path()).unwrap();
    let report = serde_json::from_str(&std::fs::read_to_string(dir.path().join("laser.json")).unwrap()).unwrap();
    (dir, report)
}

#[test]
fn dxf_reads_back_in_mm_with_closed_polylines_and_the_reported_length() {
    let (dir, report) = job_dir();
    let (drawing, paths) = read_dxf(&dir.path().join("cut.dxf"));
    assert_eq!(drawing.header.version, dxf::enums::AcadVersion::R2000);
    assert_eq!(drawing.header.default_drawing_units, dxf::enums::Units::Millimeters);
    let layers: Vec<String> = drawing.layers().map(|l| l.name.clone()).collect();
    assert!(layers.contains(&"cut".to_owned()), "layers: {layers:?}");
    assert!(paths.iter().all(|p| p.layer == "cut"), "only cut paths in this job");
    assert_eq!(paths.len() as u64, report["cut_path_count"].as_u64().unwrap());
    // The outline: closed, half a kerf outside the 160 × 120 mm sheet.
    let kerf = report["kerf_mm"].as_f64().unwrap();
    let outline = paths.iter().find(|p| p.closed && p.points.iter().any(|q| q.x < 0.0)).expect("a closed outline");
    let xs: Vec<f64> = outline.points.iter().map(|p| p.x).collect();
    let width = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max) - xs.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((width - (160.0 + kerf)).abs() < 1e-3, "outline width {width}");
    // Interior cuts start and end on the outline or close on themselves.
    for p in paths.iter().filter(|p| !p.closed) {
        for end in [p.points[0], *p.points.last().unwrap()] {
            let on = [end.x + kerf / 2.0, 160.0 + kerf / 2.0 - end.x, end.y + kerf / 2.0, 120.0 + kerf / 2.0 - end.y]
                .iter()
                .any(|d| d.abs() < 1e-3);
            assert!(on, "open cut ends inside the sheet at {end}");
        }
    }
    let total: f64 = paths.iter().map(common::raster::ReadPath::length).sum();
    let reported = report["total_cut_length_mm"].as_f64().unwrap();
    // Coordinates are written to the micrometre: a relative 1e-4 covers their rounding.
    assert!((total - reported).abs() < 1e-4 * reported, "dxf {total} vs laser.json {reported}");
}

#[test]
fn svg_is_in_mm_with_hairlines_and_one_group_per_operation() {
    let (dir, report) = job_dir();
    let text = std::fs::read_to_string(dir.path().join("cut.svg")).unwrap();
    let kerf = report["kerf_mm"].as_f64().unwrap();
    let (w, h) = (dualtile_laser::svg::num(160.0 + kerf), dualtile_laser::svg::num(120.0 + kerf));
    assert!(text.contains(&format!("width=\"{w}mm\" height=\"{h}mm\" viewBox=\"0 0 {w} {h}\"")), "{}", &text[..300]);
    assert_eq!(text.matches("<g ").count(), 1, "one operation, one group");
    assert!(text.contains("id=\"cut\"") && text.contains("fill=\"none\"") && text.contains("stroke=\"#ff0000\""));
    assert!(text.contains("stroke-width=\"0.025\""));
    assert_eq!(text.matches("<path ").count() as u64, report["cut_path_count"].as_u64().unwrap());
    // A third-party parser takes it, at the size it claims.
    let tree = usvg_parse(&text);
    assert!((tree.0 - (160.0 + kerf)).abs() < 1e-3 && (tree.1 - (120.0 + kerf)).abs() < 1e-3, "{tree:?}");
}

/// The document size in mm as usvg reads it (usvg works in CSS px at 96 dpi).
fn usvg_parse(text: &str) -> (f64, f64) {
    let tree = usvg::Tree::from_str(text, &usvg::Options::default()).expect("usvg parses cut.svg");
    let size = tree.size();
    (f64::from(size.width()) * 25.4 / 96.0, f64::from(size.height()) * 25.4 / 96.0)
}
