//! Open lines clipped by a region: what infill and support patterns need.
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::clip::FloatClip;
use i_overlay::string::clip::ClipRule;

use crate::tolerance::POINT_EPS_MM;
use crate::{Point, Region};

impl Region {
    /// The pieces of `polyline` inside the region (boundary included). Pieces
    /// shorter than [`POINT_EPS_MM`] are dropped; each piece runs in the
    /// polyline's direction.
    pub fn clip_polyline(&self, polyline: &[Point]) -> Vec<Vec<Point>> {
        if self.is_empty() || polyline.len() < 2 {
            return Vec::new();
        }
        let shapes = self.to_shapes();
        let path: Vec<[f64; 2]> = polyline.iter().map(|p| [p.x, p.y]).collect();
        let rule = ClipRule { invert: false, boundary_included: true };
        let pieces = path.clip_by(&shapes, FillRule::NonZero, rule);
        pieces
            .into_iter()
            .map(|piece| orient_like(piece.into_iter().map(Point::from).collect(), polyline))
            .filter(|piece: &Vec<Point>| length(piece) > POINT_EPS_MM)
            .collect()
    }

    /// Straight segments clipped by the region, in one call for many lines.
    pub fn clip_segments(&self, segments: &[[Point; 2]]) -> Vec<[Point; 2]> {
        if self.is_empty() || segments.is_empty() {
            return Vec::new();
        }
        let shapes = self.to_shapes();
        let paths: Vec<Vec<[f64; 2]>> = segments.iter().map(|[a, b]| vec![[a.x, a.y], [b.x, b.y]]).collect();
        let rule = ClipRule { invert: false, boundary_included: true };
        let pieces = paths.clip_by(&shapes, FillRule::NonZero, rule);
        pieces
            .into_iter()
            .filter_map(|piece| {
                let (first, last) = (Point::from(*piece.first()?), Point::from(*piece.last()?));
                (first.distance(last) > POINT_EPS_MM).then_some([first, last])
            })
            .collect()
    }

    /// Whether the segment from `a` to `b` stays inside the region (touching
    /// the boundary counts as inside).
    pub fn contains_segment(&self, a: Point, b: Point) -> bool {
        if !self.contains(a) || !self.contains(b) {
            return false;
        }
        let inside: f64 = self.clip_segments(&[[a, b]]).iter().map(|[p, q]| p.distance(*q)).sum();
        inside >= a.distance(b) - 10.0 * POINT_EPS_MM
    }
}

fn length(points: &[Point]) -> f64 {
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// Clipping may return a piece reversed; put it back along the source's direction.
fn orient_like(mut piece: Vec<Point>, source: &[Point]) -> Vec<Point> {
    if piece.len() >= 2 && source.len() >= 2 {
        let along = |p: Point| arc_position(source, p);
        if along(piece[0]) > along(piece[piece.len() - 1]) {
            piece.reverse();
        }
    }
    piece
}

/// Arc-length position of the point of `polyline` nearest to `p`.
fn arc_position(polyline: &[Point], p: Point) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    let mut s = 0.0;
    for w in polyline.windows(2) {
        let d = w[1] - w[0];
        let len = d.length();
        let t = if len > 0.0 { ((p - w[0]).dot(d) / (len * len)).clamp(0.0, 1.0) } else { 0.0 };
        let dist = p.distance(w[0] + d * t);
        if dist < best.0 {
            best = (dist, s + t * len);
        }
        s += len;
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Polygon;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Region {
        Region::from_polygon(
            &Polygon::new(vec![Point::new(x0, y0), Point::new(x1, y0), Point::new(x1, y1), Point::new(x0, y1)])
                .unwrap(),
        )
    }

    #[test]
    fn a_line_through_a_ring_leaves_two_pieces() {
        let ring = rect(0.0, 0.0, 10.0, 10.0).difference(&rect(3.0, 3.0, 7.0, 7.0));
        let pieces = ring.clip_segments(&[[Point::new(-5.0, 5.0), Point::new(15.0, 5.0)]]);
        assert_eq!(pieces.len(), 2);
        let total: f64 = pieces.iter().map(|[a, b]| a.distance(*b)).sum();
        assert!((total - 6.0).abs() < 1e-6, "{total}");
        let polyline = ring.clip_polyline(&[Point::new(15.0, 5.0), Point::new(-5.0, 5.0)]);
        assert_eq!(polyline.len(), 2);
        for piece in &polyline {
            assert!(piece[0].x > piece[piece.len() - 1].x, "direction kept");
        }
    }

    #[test]
    fn segment_containment() {
        let ring = rect(0.0, 0.0, 10.0, 10.0).difference(&rect(3.0, 3.0, 7.0, 7.0));
        assert!(ring.contains_segment(Point::new(1.0, 1.0), Point::new(9.0, 1.0)));
        assert!(!ring.contains_segment(Point::new(1.0, 5.0), Point::new(9.0, 5.0)));
    }
}
