//! Fewer points for the same line: Douglas–Peucker within a stated deviation.
use crate::{Point, point_segment_distance};

/// The polyline with every point dropped whose removal moves the line by at
/// most `tolerance_mm`. The ends are kept; a closed path (first point equal
/// to the last) stays closed.
pub fn simplify_polyline(points: &[Point], tolerance_mm: f64) -> Vec<Point> {
    if points.len() <= 2 || tolerance_mm <= 0.0 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    // A closed path's chord is a point: split it at its farthest point first.
    let first = points[0];
    let far = (1..points.len() - 1)
        .max_by(|&a, &b| points[a].distance(first).total_cmp(&points[b].distance(first)))
        .unwrap_or(0);
    let mut stack = if points[0].distance(points[points.len() - 1]) < 1e-12 && far > 0 {
        keep[far] = true;
        vec![(0, far), (far, points.len() - 1)]
    } else {
        vec![(0, points.len() - 1)]
    };
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (points[a], points[b]);
        let (mut worst, mut worst_d) = (a, -1.0);
        for (i, p) in points.iter().enumerate().take(b).skip(a + 1) {
            let d = point_segment_distance(*p, pa, pb);
            if d > worst_d {
                (worst, worst_d) = (i, d);
            }
        }
        if worst_d > tolerance_mm {
            keep[worst] = true;
            stack.push((a, worst));
            stack.push((worst, b));
        }
    }
    points.iter().zip(keep).filter_map(|(p, k)| k.then_some(*p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fine_arc_keeps_its_shape_with_fewer_points() {
        let arc: Vec<Point> = (0..=1000)
            .map(|i| {
                let a = std::f64::consts::PI * f64::from(i) / 1000.0;
                Point::new(10.0 * a.cos(), 10.0 * a.sin())
            })
            .collect();
        let simple = simplify_polyline(&arc, 0.01);
        // At least 35 chords are needed for 0.01 mm on a semicircle of radius 10.
        assert!(simple.len() < 80, "{}", simple.len());
        assert_eq!((simple[0], *simple.last().unwrap()), (arc[0], arc[1000]));
        for p in &arc {
            let d = simple.windows(2).map(|w| point_segment_distance(*p, w[0], w[1])).fold(f64::MAX, f64::min);
            assert!(d <= 0.01 + 1e-12);
        }
    }

    #[test]
    fn a_closed_square_stays_closed() {
        let mut ring: Vec<Point> = Vec::new();
        for (x, y) in [(0.0, 0.0), (5.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0), (0.0, 0.0)] {
            ring.push(Point::new(x, y));
        }
        let simple = simplify_polyline(&ring, 0.01);
        assert_eq!(simple.len(), 5);
        assert_eq!(simple[0], simple[4]);
    }
}
