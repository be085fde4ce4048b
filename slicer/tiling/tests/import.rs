//! Shape import: every accepted format, and every rejection with its message.
use std::path::Path;

use dualtile_geom::Point;
use dualtile_tiling::import::{Format, PNG_DIAGONAL_MM};
use dualtile_tiling::{ShapeOptions, library, load_shape, parse_shape};

const CROSS: &str = "0,0 10,0 10,-10 20,-10 20,0 30,0 30,10 20,10 20,20 10,20 10,10 0,10";

fn parse(bytes: &[u8], format: Format) -> Result<dualtile_tiling::Shape, String> {
    parse_shape(bytes, Some(format), "t", &ShapeOptions::default()).map_err(|e| e.to_string())
}

fn json(points: &[(f64, f64)]) -> String {
    let pts: Vec<String> = points.iter().map(|(x, y)| format!("[{x}, {y}]")).collect();
    format!("{{\"name\": \"x\", \"points\": [{}]}}", pts.join(", "))
}

#[test]
fn svg_polygon_with_transform_and_mm_units() {
    let svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="60mm" height="60mm" viewBox="0 0 30 30">
             <g transform="translate(0 10)"><polygon points="{CROSS}" transform="scale(1)"/></g></svg>"#
    );
    let shape = parse(svg.as_bytes(), Format::Svg).unwrap();
    // viewBox units are 2 mm each: the cross (5 unit squares of 100) is 5 × 400 mm².
    assert!((shape.area() - 2000.0).abs() < 1.0, "{}", shape.area());
    assert!(shape.outline.is_ccw());
    assert_eq!(shape.outline.len(), ShapeOptions::default().resample_points);
    let bbox = shape.outline.bbox();
    assert!((bbox.size().x - 60.0).abs() < 0.5 && (bbox.size().y - 60.0).abs() < 0.5, "{bbox:?}");
}

#[test]
fn svg_curves_are_flattened_and_the_first_closed_path_wins() {
    // An open path first (skipped), then a closed one with cubic bulges and a notch.
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">
        <path d="M 0 0 L 50 50"/>
        <path d="M 10 10 C 30 -10 70 -10 90 10 L 90 90 C 70 110 30 110 10 90 L 50 50 Z"/></svg>"#;
    let shape = parse(svg.as_bytes(), Format::Svg).unwrap();
    assert!(shape.outline.is_simple());
    // Curves bulge outside the 80 px box: the flattened outline reaches beyond it (px = 25.4/96 mm).
    let height_mm = shape.outline.bbox().size().y;
    assert!(height_mm > 80.0 * 25.4 / 96.0 + 1.0, "{height_mm}");
}

#[test]
fn json_library_shapes_and_png_silhouettes_load() {
    let camel = library::builtin_shape("camel", &ShapeOptions::default()).expect("camel is shipped").unwrap();
    assert!(camel.outline.is_simple() && camel.outline.is_ccw());
    // A PNG: a dark cross, and a smaller dark square that must be ignored.
    let mut pixmap = tiny_skia::Pixmap::new(200, 120).unwrap();
    pixmap.fill(tiny_skia::Color::WHITE);
    let mut paint = tiny_skia::Paint::default();
    paint.set_color_rgba8(20, 20, 20, 255);
    let cross = [
        (40.0, 20.0),
        (60.0, 20.0),
        (60.0, 50.0),
        (90.0, 50.0),
        (90.0, 70.0),
        (60.0, 70.0),
        (60.0, 100.0),
        (40.0, 100.0),
        (40.0, 70.0),
        (10.0, 70.0),
        (10.0, 50.0),
        (40.0, 50.0),
    ];
    let mut pb = tiny_skia::PathBuilder::new();
    pb.move_to(cross[0].0, cross[0].1);
    for (x, y) in &cross[1..] {
        pb.line_to(*x, *y);
    }
    pb.close();
    pixmap.fill_path(
        &pb.finish().unwrap(),
        &paint,
        tiny_skia::FillRule::Winding,
        tiny_skia::Transform::identity(),
        None,
    );
    pixmap.fill_rect(
        tiny_skia::Rect::from_xywh(150.0, 20.0, 20.0, 20.0).unwrap(),
        &paint,
        tiny_skia::Transform::identity(),
        None,
    );
    let png = pixmap.encode_png().unwrap();
    let shape = parse(&png, Format::Png).unwrap();
    assert!((shape.outline.bbox().diagonal() - PNG_DIAGONAL_MM).abs() < 1.0);
    // The cross's aspect is 1:1 (80 × 80 px); the square alone would not reach the solidity.
    let size = shape.outline.bbox().size();
    assert!((size.x / size.y - 1.0).abs() < 0.05, "{size}");
    assert!(shape.outline.solidity() < 0.7);
}

#[test]
fn every_rejection_names_the_problem() {
    let svg = |body: &str| format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10">{body}</svg>"#);
    let cases: Vec<(Vec<u8>, Format, &str)> = vec![
        (b"   \n".to_vec(), Format::Json, "file is empty"),
        (b"{\"points\": [[0, 0], [1".to_vec(), Format::Json, "cannot decode as JSON"),
        (b"<svg><unclosed".to_vec(), Format::Svg, "cannot decode as SVG"),
        (b"\x89PNG\r\n\x1a\nnot really".to_vec(), Format::Png, "cannot decode as PNG"),
        (svg(r#"<path d="M0 0 L5 5 L0 5"/>"#).into_bytes(), Format::Svg, "no closed <path> or <polygon> found"),
        (
            json(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]).into_bytes(),
            Format::Json,
            "has 4 distinct points, needs at least 8",
        ),
        (b"{\"points\": [[0, 0], [1e999, 0]]}".to_vec(), Format::Json, "cannot decode as JSON: number out of range"),
        (
            json(&(0..16).map(|i| (f64::from(i), 0.0)).collect::<Vec<_>>()).into_bytes(),
            Format::Json,
            "has 2 distinct points, needs at least 8",
        ),
        (
            json(
                &(0..32)
                    .map(|i| {
                        let t = f64::from(i) * std::f64::consts::TAU / 32.0;
                        (40.0 * t.sin(), 20.0 * (2.0 * t).sin())
                    })
                    .collect::<Vec<_>>(),
            )
            .into_bytes(),
            Format::Json,
            "encloses zero area",
        ),
        (
            json(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, -2.0), (1.0, 3.0), (0.0, 3.0), (-1.0, 2.0), (-1.0, 1.0)])
                .into_bytes(),
            Format::Json,
            "contour intersects itself",
        ),
        (
            json(
                &(0..40)
                    .map(|i| {
                        let t = f64::from(i) * std::f64::consts::TAU / 40.0;
                        (30.0 * t.cos(), 20.0 * t.sin())
                    })
                    .collect::<Vec<_>>(),
            )
            .into_bytes(),
            Format::Json,
            "needs concavities",
        ),
    ];
    for (bytes, format, expected) in cases {
        let err = parse(&bytes, format).unwrap_err();
        assert!(err.contains(expected), "expected `{expected}` in `{err}`");
    }
    // Non-finite points cannot be written in JSON at all; a caller's points are checked too.
    let mut pts: Vec<Point> = (0..12).map(|i| Point::from_angle(f64::from(i)) * 10.0).collect();
    pts[5].y = f64::INFINITY;
    let err = dualtile_tiling::Shape::from_points("x", pts, &ShapeOptions::default()).unwrap_err();
    assert_eq!(err.to_string(), "point 5 is not finite");
    // A blank PNG has no silhouette.
    let mut blank = tiny_skia::Pixmap::new(20, 20).unwrap();
    blank.fill(tiny_skia::Color::WHITE);
    let err = parse(&blank.encode_png().unwrap(), Format::Png).unwrap_err();
    assert!(err.starts_with("no dark pixels"), "{err}");
}

#[test]
fn errors_name_the_file_and_library_names_resolve() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("square.json");
    std::fs::write(&path, json(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])).unwrap();
    let err = load_shape(&path, &ShapeOptions::default()).unwrap_err().to_string();
    assert_eq!(err, format!("{}: has 4 distinct points, needs at least 8", path.display()));
    let missing = library::resolve("no-such-shape", &ShapeOptions::default()).unwrap_err().to_string();
    assert!(missing.starts_with("no-such-shape: cannot read: no such file, and no library shape"), "{missing}");
    assert!(library::resolve("dog", &ShapeOptions::default()).is_ok());
    let unknown = load_shape(Path::new(&dir.path().join("x.txt")), &ShapeOptions::default()).unwrap_err();
    assert!(unknown.to_string().contains("cannot read"));
}

#[test]
fn every_shipped_shape_is_a_valid_tiling_shape() {
    let shapes = library::builtin();
    assert!(shapes.len() >= 40, "only {} shipped shapes", shapes.len());
    for s in &shapes {
        assert!(s.outline.is_simple() && s.outline.is_ccw(), "{}", s.name);
    }
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
        /// Arbitrary bytes, and arbitrary bytes after a valid header, give an
        /// answer (a shape or an error), never a panic.
        #[test]
        fn any_bytes_in_any_format(bytes in prop::collection::vec(any::<u8>(), 0..400), format in 0..3usize) {
            let format = [Format::Svg, Format::Json, Format::Png][format];
            let _ = parse_shape(&bytes, Some(format), "f", &ShapeOptions::default());
            let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
            png.extend_from_slice(&bytes);
            let _ = parse_shape(&png, Some(Format::Png), "f", &ShapeOptions::default());
            let svg = format!("<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"{}\"/></svg>", String::from_utf8_lossy(&bytes));
            let _ = parse_shape(svg.as_bytes(), Some(Format::Svg), "f", &ShapeOptions::default());
        }

        #[test]
        fn any_points_in_json(points in prop::collection::vec((-1e6..1e6f64, -1e6..1e6f64), 0..40)) {
            let _ = parse_shape(json(&points).as_bytes(), Some(Format::Json), "f", &ShapeOptions::default());
        }
    }
}

#[test]
fn a_broken_tiling_json_names_the_bad_field() {
    use dualtile_tiling::Tiling;
    let good = r#"{"rule":"translation","lattice":[[10,0],[0,10]],
        "tiles":[{"kind":"solid","points":[[0,0],[5,0],[5,5]]},{"kind":"hollow","points":[[5,5],[10,5],[10,10]]}],
        "tiling_vertices":[[0,0]],"energy":0.1,"fidelity":{"solid":0.1,"hollow":0.2},"primary":"a","secondary":"b",
        "secondary_mirrored":false,"lambda":0.5,"quad":[[0,0],[1,0],[1,1],[0,1]],"match_cost":0.1,
        "tar":{"solid":0.1,"hollow":0.1},"arc_weights":[1,1,1,1]}"#;
    assert!(Tiling::from_json(good).is_ok());
    let cases = [
        (good.replace("[[10,0],[0,10]]", "[[10,0],[20,0]]"), "lattice"),
        (
            good.replace(
                r#"{"kind":"hollow","points":[[5,5],[10,5],[10,10]]}"#,
                r#"{"kind":"hollow","points":[[5,5],[10,5]]}"#,
            ),
            "tiles[1].points",
        ),
        (good.replace(r#""kind":"hollow""#, r#""kind":"solid""#), "no hollow tile"),
        (good.replace("[[5,5],[10,5],[10,10]]", "[[5,5],[10,5],[15,5]]"), "zero area"),
        ("{}".to_owned(), "not a tiling.json"),
    ];
    for (text, expect) in cases {
        let err = Tiling::from_json(&text).unwrap_err().to_string();
        assert!(err.contains(expect), "{expect}: {err}");
    }
}
