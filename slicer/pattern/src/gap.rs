//! Distances between rings, for checking that connectors came out wide enough.
use dualtile_geom::{BoundingBox, Point, Polygon};

fn point_segment(p: Point, a: Point, b: Point) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

/// Distance between two segments; zero when they cross.
pub(crate) fn segment_segment(a: Point, b: Point, c: Point, d: Point) -> f64 {
    let side = |p: Point, q: Point, r: Point| (q - p).perp_dot(r - p);
    let (d1, d2, d3, d4) = (side(c, d, a), side(c, d, b), side(a, b, c), side(a, b, d));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    point_segment(a, c, d).min(point_segment(b, c, d)).min(point_segment(c, a, b)).min(point_segment(d, a, b))
}

fn segment_box(a: Point, b: Point) -> BoundingBox {
    BoundingBox { min: a.min(b), max: a.max(b) }
}

/// The smallest distance between the boundaries of `p` and `q`, or `None`
/// when it is at least `cutoff` (only edges that could come closer are compared).
pub(crate) fn boundary_distance_below(p: &Polygon, q: &Polygon, cutoff: f64) -> Option<f64> {
    let (pb, qb) = (p.bbox().expanded(cutoff), q.bbox().expanded(cutoff));
    if !pb.overlaps(&qb) {
        return None;
    }
    let near = |ring: &Polygon, other: BoundingBox| -> Vec<(Point, Point)> {
        ring.edges().filter(|&(a, b)| segment_box(a, b).overlaps(&other)).collect()
    };
    let (pe, qe) = (near(p, qb), near(q, pb));
    let mut best = cutoff;
    for &(a, b) in &pe {
        let reach = segment_box(a, b).expanded(best);
        for &(c, d) in &qe {
            if segment_box(c, d).overlaps(&reach) {
                best = best.min(segment_segment(a, b, c, d));
            }
        }
    }
    (best < cutoff).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_parallel_and_end_to_end_segments() {
        let p = Point::new;
        assert_eq!(segment_segment(p(0.0, 0.0), p(2.0, 2.0), p(0.0, 2.0), p(2.0, 0.0)), 0.0);
        assert!((segment_segment(p(0.0, 0.0), p(2.0, 0.0), p(0.0, 1.0), p(2.0, 1.0)) - 1.0).abs() < 1e-12);
        assert!((segment_segment(p(0.0, 0.0), p(1.0, 0.0), p(4.0, 4.0), p(4.0, 9.0)) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn two_squares_three_apart() {
        let square = |x: f64| {
            Polygon::new(vec![
                Point::new(x, 0.0),
                Point::new(x + 1.0, 0.0),
                Point::new(x + 1.0, 1.0),
                Point::new(x, 1.0),
            ])
            .unwrap()
        };
        let (a, b) = (square(0.0), square(4.0));
        assert!((boundary_distance_below(&a, &b, 10.0).unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(boundary_distance_below(&a, &b, 3.0), None);
    }
}
