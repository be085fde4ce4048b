//! Golden files for the writers, on a small input whose every number is known.
use dualtile_geom::{BoundingBox, Point};
use dualtile_laser::{CutPath, Operation, dxf, svg};
use dualtile_profiles::OperationColors;

fn paths() -> Vec<CutPath> {
    let p = |x: f64, y: f64| Point::new(x, y);
    vec![
        CutPath { operation: Operation::Score, points: vec![p(2.0, 2.0), p(8.0, 2.5)], closed: false },
        CutPath {
            operation: Operation::Cut,
            points: vec![p(3.0, 3.0), p(7.0, 3.0), p(7.0, 6.0), p(3.0, 6.0)],
            closed: true,
        },
        CutPath { operation: Operation::Cut, points: vec![p(0.0, 5.0), p(5.0, 7.5), p(10.0, 5.0)], closed: false },
        CutPath {
            operation: Operation::Cut,
            points: vec![p(-0.1, -0.1), p(10.1, -0.1), p(10.1, 8.1), p(-0.1, 8.1)],
            closed: true,
        },
    ]
}

fn colours() -> OperationColors {
    OperationColors { cut: "#ff0000".into(), score: "#0000ff".into(), engrave: "#000000".into() }
}

#[test]
fn svg_golden() {
    let extent = BoundingBox { min: Point::new(-0.1, -0.1), max: Point::new(10.1, 8.1) };
    insta::assert_snapshot!(svg::write(&paths(), extent, &colours(), 0.025));
}

#[test]
fn dxf_golden() {
    insta::assert_snapshot!(dxf::write(&paths()));
}

#[test]
fn numbers_are_micrometres_without_noise() {
    assert_eq!(svg::num(-4e-7), "0");
    assert_eq!(svg::num(1.23456), "1.235");
    assert_eq!(svg::num(10.0), "10");
    assert_eq!(svg::num(-2.5), "-2.5");
}
