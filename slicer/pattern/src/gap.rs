//! Distances between rings, for checking that connectors came out wide enough.
use dualtile_geom::{BoundingBox, Point, Polygon, segment_distance};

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
                best = best.min(segment_distance(a, b, c, d));
            }
        }
    }
    (best < cutoff).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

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
