//! Distances and crossings of line segments: one definition for every stage
//! (connector gaps, laser bridges, SLA pillars, shell seams, simplification).

use crate::Point;

/// Distance from `p` to the segment `a`–`b` (to `a` when the segment is a
/// point).
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

/// Whether `a`–`b` and `c`–`d` cross at a point inside both: touching at an
/// end point or overlapping collinearly does not count.
pub fn segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool {
    let side = |p: Point, q: Point, r: Point| (q - p).perp_dot(r - p);
    let (d1, d2, d3, d4) = (side(c, d, a), side(c, d, b), side(a, b, c), side(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Distance between the segments `a`–`b` and `c`–`d`: zero where they cross,
/// otherwise the least distance from an end point of one to the other.
pub fn segment_distance(a: Point, b: Point, c: Point, d: Point) -> f64 {
    if segments_cross(a, b, c, d) {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    #[test]
    fn point_to_segment_measures_to_the_nearest_point_of_the_segment() {
        assert_eq!(point_segment_distance(p(1.0, 2.0), p(0.0, 0.0), p(4.0, 0.0)), 2.0);
        assert_eq!(point_segment_distance(p(-3.0, 4.0), p(0.0, 0.0), p(4.0, 0.0)), 5.0, "beyond an end");
        assert_eq!(point_segment_distance(p(3.0, 4.0), p(0.0, 0.0), p(0.0, 0.0)), 5.0, "a point segment");
    }

    #[test]
    fn crossings_are_proper_only() {
        assert!(segments_cross(p(0.0, 0.0), p(2.0, 2.0), p(0.0, 2.0), p(2.0, 0.0)));
        assert!(!segments_cross(p(0.0, 0.0), p(1.0, 1.0), p(1.0, 1.0), p(2.0, 0.0)), "shared end point");
        assert!(!segments_cross(p(0.0, 0.0), p(2.0, 0.0), p(1.0, 0.0), p(3.0, 0.0)), "collinear overlap");
        assert!(!segments_cross(p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0), p(1.0, 1.0)), "parallel");
        assert_eq!(segment_distance(p(0.0, 0.0), p(2.0, 2.0), p(0.0, 2.0), p(2.0, 0.0)), 0.0);
        assert_eq!(segment_distance(p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0), p(1.0, 1.0)), 1.0);
    }

    proptest! {
        /// The segment distance is symmetric, never more than any sampled
        /// pair of points on the two segments, and zero exactly where they cross.
        #[test]
        fn segment_distance_is_the_least_distance_between_the_segments(
            c in prop::array::uniform8(-10.0f64..10.0),
        ) {
            let (a, b, q, r) = (p(c[0], c[1]), p(c[2], c[3]), p(c[4], c[5]), p(c[6], c[7]));
            let d = segment_distance(a, b, q, r);
            prop_assert!((d - segment_distance(q, r, a, b)).abs() < 1e-12);
            let mut sampled = f64::INFINITY;
            for i in 0..=32 {
                let x = a.lerp(b, f64::from(i) / 32.0);
                for j in 0..=32 {
                    sampled = sampled.min(x.distance(q.lerp(r, f64::from(j) / 32.0)));
                }
            }
            prop_assert!(d <= sampled + 1e-9, "{d} > sampled {sampled}");
            if segments_cross(a, b, q, r) { prop_assert_eq!(d, 0.0); }
        }
    }
}
