//! Arc-length parametrisation of rings and open polylines.
use crate::{Point, Polygon};

impl Polygon {
    /// The point at arc length `s` from vertex 0 (taken modulo the perimeter).
    pub fn point_at(&self, s: f64) -> Point {
        let total = self.perimeter();
        let n = self.len();
        if n == 0 || total <= 0.0 {
            return self.points().first().copied().unwrap_or(Point::ZERO);
        }
        let mut s = s.rem_euclid(total);
        for (a, b) in self.edges() {
            let len = a.distance(b);
            if s <= len {
                return if len > 0.0 { a.lerp(b, s / len) } else { a };
            }
            s -= len;
        }
        self.points()[0]
    }

    /// `count` points evenly spaced by arc length along the ring from arc
    /// length `from` forwards to `to` (wrapping past vertex 0 when `to < from`),
    /// both ends included.
    pub fn sample_arc(&self, from: f64, to: f64, count: usize) -> Vec<Point> {
        let total = self.perimeter();
        if total <= 0.0 || count == 0 {
            return Vec::new();
        }
        let from = from.rem_euclid(total);
        let mut span = to.rem_euclid(total) - from;
        if span <= 0.0 {
            span += total;
        }
        if count == 1 {
            return vec![self.point_at(from)];
        }
        // Walk the ring once, starting at the edge that holds `from`.
        let pts = self.points();
        let n = pts.len();
        let mut cumulative = Vec::with_capacity(n + 1);
        let mut acc = 0.0;
        cumulative.push(0.0);
        for (a, b) in self.edges() {
            acc += a.distance(b);
            cumulative.push(acc);
        }
        let at = |s: f64| {
            let s = s.rem_euclid(total);
            let edge = cumulative.partition_point(|&c| c <= s).saturating_sub(1).min(n - 1);
            let len = cumulative[edge + 1] - cumulative[edge];
            let t = if len > 0.0 { ((s - cumulative[edge]) / len).clamp(0.0, 1.0) } else { 0.0 };
            pts[edge].lerp(pts[(edge + 1) % n], t)
        };
        (0..count).map(|k| at(from + span * k as f64 / (count - 1) as f64)).collect()
    }
}

/// Length of an open polyline.
pub fn polyline_length(points: &[Point]) -> f64 {
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// `count` points (at least 2) evenly spaced along an open polyline, ends included.
pub fn resample_polyline(points: &[Point], count: usize) -> Vec<Point> {
    let count = count.max(2);
    let Some(&first) = points.first() else { return Vec::new() };
    let total = polyline_length(points);
    if total <= 0.0 || points.len() < 2 {
        return vec![first; count];
    }
    let mut out = Vec::with_capacity(count);
    let mut seg = 0;
    let mut seg_start = 0.0;
    for k in 0..count {
        let s = total * k as f64 / (count - 1) as f64;
        while seg + 2 < points.len() && seg_start + points[seg].distance(points[seg + 1]) < s {
            seg_start += points[seg].distance(points[seg + 1]);
            seg += 1;
        }
        let len = points[seg].distance(points[seg + 1]);
        let t = if len > 0.0 { ((s - seg_start) / len).clamp(0.0, 1.0) } else { 0.0 };
        out.push(points[seg].lerp(points[seg + 1], t));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Polygon {
        Polygon::new(vec![Point::new(0.0, 0.0), Point::new(4.0, 0.0), Point::new(4.0, 4.0), Point::new(0.0, 4.0)])
            .unwrap()
    }

    #[test]
    fn arcs_wrap_past_the_start() {
        let s = square();
        assert_eq!(s.point_at(6.0), Point::new(4.0, 2.0));
        assert_eq!(s.point_at(-1.0), Point::new(0.0, 1.0));
        let arc = s.sample_arc(14.0, 2.0, 5);
        assert_eq!(
            arc,
            vec![
                Point::new(0.0, 2.0),
                Point::new(0.0, 1.0),
                Point::new(0.0, 0.0),
                Point::new(1.0, 0.0),
                Point::new(2.0, 0.0)
            ]
        );
    }

    #[test]
    fn polylines_resample_evenly_with_both_ends() {
        let line = [Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(1.0, 3.0)];
        let r = resample_polyline(&line, 5);
        assert_eq!(r.len(), 5);
        assert_eq!(r[0], line[0]);
        assert_eq!(r[4], line[2]);
        assert_eq!(r[1], Point::new(1.0, 0.0));
        assert!((polyline_length(&line) - 4.0).abs() < 1e-12);
    }
}
