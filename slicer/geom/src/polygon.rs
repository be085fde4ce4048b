//! Closed rings of points: measures, orientation, simplicity, clean-up and resampling.
use serde::{Deserialize, Serialize};

use crate::tolerance::{AREA_EPS_MM2, COLLINEAR_EPS_MM, MAX_COORDINATE_MM, POINT_EPS_MM};
use crate::{BoundingBox, DAffine2, Point};

/// Why a list of points is not a usable polygon.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonError {
    #[error("point {index} is not finite ({x}, {y})")]
    NonFinite { index: usize, x: f64, y: f64 },
    #[error("point {index} is outside the supported range of ±{MAX_COORDINATE_MM} mm")]
    OutOfRange { index: usize },
    #[error("needs at least {needed} distinct points, has {found}")]
    TooFewPoints { needed: usize, found: usize },
    #[error("encloses no area")]
    ZeroArea,
    #[error("crosses itself: edge {first} intersects edge {second}")]
    SelfIntersecting { first: usize, second: usize },
}

/// A closed ring, stored open: the edge from the last point back to the first is implied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Polygon {
    points: Vec<Point>,
}

impl Polygon {
    /// A ring from points as given, after checking they are finite and in range
    /// and that at least three distinct points enclose some area. A repeated
    /// closing point is dropped. Orientation and simplicity are left as given:
    /// see [`Polygon::to_ccw`] and [`Polygon::first_self_intersection`].
    pub fn new(mut points: Vec<Point>) -> Result<Self, PolygonError> {
        for (index, p) in points.iter().enumerate() {
            if !p.is_finite() {
                return Err(PolygonError::NonFinite { index, x: p.x, y: p.y });
            }
            if p.x.abs() > MAX_COORDINATE_MM || p.y.abs() > MAX_COORDINATE_MM {
                return Err(PolygonError::OutOfRange { index });
            }
        }
        if points.len() > 1 && points[0].distance(points[points.len() - 1]) <= POINT_EPS_MM {
            points.pop();
        }
        let polygon = Self { points };
        let distinct = polygon.cleaned().points.len();
        if distinct < 3 {
            return Err(PolygonError::TooFewPoints { needed: 3, found: distinct });
        }
        if polygon.area() <= AREA_EPS_MM2 {
            return Err(PolygonError::ZeroArea);
        }
        Ok(polygon)
    }

    /// A ring from points known to be valid (e.g. produced by a boolean operation).
    pub fn from_points_unchecked(points: Vec<Point>) -> Self {
        Self { points }
    }

    pub fn points(&self) -> &[Point] {
        &self.points
    }

    pub fn into_points(self) -> Vec<Point> {
        self.points
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Edges as (start, end) pairs, the closing edge last.
    pub fn edges(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        let n = self.points.len();
        (0..n).map(move |i| (self.points[i], self.points[(i + 1) % n]))
    }

    /// Shoelace area: positive for counter-clockwise rings.
    pub fn signed_area(&self) -> f64 {
        let Some(&origin) = self.points.first() else { return 0.0 };
        // Relative to the first point, so large offsets do not cost precision.
        self.edges().map(|(a, b)| (a - origin).perp_dot(b - origin)).sum::<f64>() * 0.5
    }

    pub fn area(&self) -> f64 {
        self.signed_area().abs()
    }

    pub fn is_ccw(&self) -> bool {
        self.signed_area() > 0.0
    }

    pub fn perimeter(&self) -> f64 {
        self.edges().map(|(a, b)| a.distance(b)).sum()
    }

    pub fn bbox(&self) -> BoundingBox {
        BoundingBox::from_points(&self.points)
    }

    /// Area centroid (falls back to the vertex mean for degenerate rings).
    pub fn centroid(&self) -> Point {
        let Some(&origin) = self.points.first() else { return Point::ZERO };
        let mut weighted = Point::ZERO;
        let mut twice_area = 0.0;
        for (a, b) in self.edges() {
            let (a, b) = (a - origin, b - origin);
            let cross = a.perp_dot(b);
            twice_area += cross;
            weighted += (a + b) * cross;
        }
        if twice_area.abs() <= f64::EPSILON {
            return self.points.iter().copied().sum::<Point>() / self.points.len() as f64;
        }
        origin + weighted / (3.0 * twice_area)
    }

    /// Isoperimetric quotient 4πA/P²: 1 for a circle, smaller for less compact shapes.
    pub fn compactness(&self) -> f64 {
        let p = self.perimeter();
        if p <= 0.0 { 0.0 } else { 4.0 * std::f64::consts::PI * self.area() / (p * p) }
    }

    #[must_use]
    pub fn reversed(&self) -> Self {
        let mut points = self.points.clone();
        points.reverse();
        Self { points }
    }

    /// The same ring, counter-clockwise.
    #[must_use]
    pub fn to_ccw(&self) -> Self {
        if self.signed_area() < 0.0 { self.reversed() } else { self.clone() }
    }

    /// The same ring starting at vertex `start`.
    #[must_use]
    pub fn rotated_start(&self, start: usize) -> Self {
        let mut points = self.points.clone();
        if !points.is_empty() {
            let k = start % points.len();
            points.rotate_left(k);
        }
        Self { points }
    }

    #[must_use]
    pub fn transformed(&self, transform: DAffine2) -> Self {
        let mut polygon = Self { points: self.points.iter().map(|p| transform.transform_point2(*p)).collect() };
        // A reflection flips the winding; keep the orientation the caller had.
        if transform.matrix2.determinant() < 0.0 {
            polygon.points.reverse();
        }
        polygon
    }

    #[must_use]
    pub fn translated(&self, offset: Point) -> Self {
        Self { points: self.points.iter().map(|p| *p + offset).collect() }
    }

    /// Winding-number point-in-polygon test; points on the boundary count as inside.
    pub fn contains(&self, p: Point) -> bool {
        let mut winding = 0i32;
        for (a, b) in self.edges() {
            if point_on_segment(p, a, b) {
                return true;
            }
            if a.y <= p.y {
                if b.y > p.y && orient(a, b, p) > 0.0 {
                    winding += 1;
                }
            } else if b.y <= p.y && orient(a, b, p) < 0.0 {
                winding -= 1;
            }
        }
        winding != 0
    }

    /// Distance from `p` to the nearest point of the ring (0 on it; the inside is not filled in).
    pub fn boundary_distance(&self, p: Point) -> f64 {
        self.edges().map(|(a, b)| crate::point_segment_distance(p, a, b)).fold(f64::INFINITY, f64::min)
    }

    /// The first pair of non-adjacent edges that touch or cross, if any.
    /// Edges are indexed by their start vertex. Sort-and-sweep over x, so
    /// typical rings of thousands of points are checked in near-linear time.
    pub fn first_self_intersection(&self) -> Option<(usize, usize)> {
        let n = self.points.len();
        if n < 4 {
            return None;
        }
        let edge = |i: usize| (self.points[i], self.points[(i + 1) % n]);
        let mut order: Vec<usize> = (0..n).collect();
        let min_x = |i: usize| edge(i).0.x.min(edge(i).1.x);
        let max_x = |i: usize| edge(i).0.x.max(edge(i).1.x);
        order.sort_by(|&a, &b| min_x(a).total_cmp(&min_x(b)));
        let mut active: Vec<usize> = Vec::new();
        let mut found: Option<(usize, usize)> = None;
        for &i in &order {
            let x = min_x(i);
            active.retain(|&j| max_x(j) >= x);
            for &j in &active {
                let adjacent = (i + 1) % n == j || (j + 1) % n == i;
                let (a, b) = edge(i);
                let (c, d) = edge(j);
                let hit =
                    if adjacent { adjacent_edges_overlap(a, b, c, d, i, j, n) } else { segments_touch(a, b, c, d) };
                if hit {
                    let pair = (i.min(j), i.max(j));
                    found = Some(found.map_or(pair, |f| f.min(pair)));
                }
            }
            active.push(i);
        }
        found
    }

    pub fn is_simple(&self) -> bool {
        self.first_self_intersection().is_none()
    }

    /// Checks everything [`Polygon::new`] does plus simplicity.
    pub fn validate_simple(&self) -> Result<(), PolygonError> {
        match self.first_self_intersection() {
            Some((first, second)) => Err(PolygonError::SelfIntersecting { first, second }),
            None => Ok(()),
        }
    }

    /// Without repeated points (closer than [`POINT_EPS_MM`]) and collinear
    /// vertices (off the line through their neighbours by less than
    /// [`COLLINEAR_EPS_MM`]).
    #[must_use]
    pub fn cleaned(&self) -> Self {
        let mut points: Vec<Point> = Vec::with_capacity(self.points.len());
        for &p in &self.points {
            if points.last().is_none_or(|q: &Point| q.distance(p) > POINT_EPS_MM) {
                points.push(p);
            }
        }
        while points.len() > 1 && points[0].distance(points[points.len() - 1]) <= POINT_EPS_MM {
            points.pop();
        }
        // Repeat until stable: removing one vertex can make its neighbour collinear.
        loop {
            let n = points.len();
            if n < 3 {
                break;
            }
            let keep: Vec<bool> = (0..n)
                .map(|i| {
                    let (prev, cur, next) = (points[(i + n - 1) % n], points[i], points[(i + 1) % n]);
                    let base = next - prev;
                    let len = base.length();
                    if len <= POINT_EPS_MM {
                        // A spike that comes straight back: drop its tip.
                        return false;
                    }
                    let off_line = base.perp_dot(cur - prev).abs() / len;
                    let between = (cur - prev).dot(base) >= 0.0 && (cur - next).dot(-base) >= 0.0;
                    !(off_line <= COLLINEAR_EPS_MM && between)
                })
                .collect();
            if keep.iter().all(|k| *k) {
                break;
            }
            // Never remove two neighbours in one pass: each decision assumed its neighbours stay.
            let mut removed_prev = false;
            let mut next_points = Vec::with_capacity(n);
            for (i, &p) in points.iter().enumerate() {
                if !keep[i] && !removed_prev {
                    removed_prev = true;
                } else {
                    next_points.push(p);
                    removed_prev = false;
                }
            }
            points = next_points;
        }
        Self { points }
    }

    /// `count` points evenly spaced by arc length, starting at vertex 0.
    #[must_use]
    pub fn resampled(&self, count: usize) -> Self {
        let n = self.points.len();
        if n == 0 || count == 0 {
            return Self { points: Vec::new() };
        }
        let total = self.perimeter();
        let step = total / count as f64;
        let mut out = Vec::with_capacity(count);
        let mut edge = 0;
        let mut edge_start_s = 0.0;
        let mut edge_len = self.points[0].distance(self.points[1 % n]);
        for k in 0..count {
            let s = k as f64 * step;
            while s > edge_start_s + edge_len && edge + 1 < n {
                edge_start_s += edge_len;
                edge += 1;
                edge_len = self.points[edge].distance(self.points[(edge + 1) % n]);
            }
            let t = if edge_len > 0.0 { ((s - edge_start_s) / edge_len).clamp(0.0, 1.0) } else { 0.0 };
            out.push(self.points[edge].lerp(self.points[(edge + 1) % n], t));
        }
        Self { points: out }
    }
}

/// Twice the signed area of triangle (a, b, c), with exact sign (Shewchuk's predicate).
pub(crate) fn orient(a: Point, b: Point, c: Point) -> f64 {
    robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    )
}

fn point_on_segment(p: Point, a: Point, b: Point) -> bool {
    orient(a, b, p) == 0.0 && p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Closed segments ab and cd share at least one point.
fn segments_touch(a: Point, b: Point, c: Point, d: Point) -> bool {
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    point_on_segment(a, c, d) || point_on_segment(b, c, d) || point_on_segment(c, a, b) || point_on_segment(d, a, b)
}

/// Consecutive edges share one vertex by construction; they intersect only if
/// they fold back over each other (collinear and overlapping beyond that vertex).
fn adjacent_edges_overlap(a: Point, b: Point, c: Point, d: Point, i: usize, j: usize, n: usize) -> bool {
    if n == 3 {
        return false;
    }
    // Orient so that the shared vertex is `b` == `c`.
    let (p, shared, q) = if (i + 1) % n == j { (a, b, d) } else { (c, d, b) };
    orient(p, shared, q) == 0.0 && (p - shared).dot(q - shared) > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(size: f64) -> Polygon {
        Polygon::new(vec![Point::new(0.0, 0.0), Point::new(size, 0.0), Point::new(size, size), Point::new(0.0, size)])
            .unwrap()
    }

    #[test]
    fn measures_of_a_square() {
        let s = square(2.0);
        assert_eq!(s.signed_area(), 4.0);
        assert!(s.is_ccw());
        assert_eq!(s.perimeter(), 8.0);
        assert_eq!(s.centroid(), Point::new(1.0, 1.0));
        assert!(s.reversed().signed_area() < 0.0);
        assert!((s.compactness() - std::f64::consts::PI / 4.0).abs() < 1e-12);
    }

    #[test]
    fn bow_tie_is_not_simple() {
        let bow =
            Polygon::new(vec![Point::new(0.0, 0.0), Point::new(1.0, 1.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0)]);
        // The two lobes cancel: zero signed area is refused outright.
        assert_eq!(bow, Err(PolygonError::ZeroArea));
        let bow =
            Polygon::new(vec![Point::new(0.0, 0.0), Point::new(2.0, 1.0), Point::new(2.0, 0.0), Point::new(0.0, 2.0)])
                .unwrap();
        assert_eq!(bow.first_self_intersection(), Some((0, 2)));
        assert!(square(1.0).is_simple());
    }

    #[test]
    fn touching_vertex_is_not_simple() {
        // A ring that visits (1,1) twice: touches itself at one point.
        let pts = [(0.0, 0.0), (2.0, 0.0), (1.0, 1.0), (2.0, 2.0), (0.0, 2.0), (1.0, 1.0)];
        let p = Polygon::new(pts.iter().map(|&(x, y)| Point::new(x, y)).collect()).unwrap();
        assert!(!p.is_simple());
    }

    #[test]
    fn cleaning_removes_duplicates_and_collinear_points() {
        let pts = [(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 1.0)];
        let p = Polygon::new(pts.iter().map(|&(x, y)| Point::new(x, y)).collect()).unwrap();
        assert_eq!(p.cleaned().len(), 4);
        assert_eq!(p.cleaned().area(), 4.0);
    }

    #[test]
    fn refuses_non_finite_and_tiny_input() {
        assert!(matches!(
            Polygon::new(vec![Point::new(0.0, f64::NAN), Point::X, Point::Y]),
            Err(PolygonError::NonFinite { index: 0, .. })
        ));
        assert_eq!(
            Polygon::new(vec![Point::ZERO, Point::X, Point::X]),
            Err(PolygonError::TooFewPoints { needed: 3, found: 2 })
        );
    }

    #[test]
    fn resampling_spaces_points_evenly() {
        let r = square(4.0).resampled(16);
        assert_eq!(r.len(), 16);
        for (a, b) in r.edges() {
            assert!((a.distance(b) - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn reflection_keeps_orientation() {
        let s = square(1.0);
        let mirrored = s.transformed(DAffine2::from_scale(Point::new(-1.0, 1.0)));
        assert!(mirrored.is_ccw());
        assert!((mirrored.area() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn contains_inside_boundary_and_outside() {
        let s = square(2.0);
        assert!(s.contains(Point::new(1.0, 1.0)));
        assert!(s.contains(Point::new(2.0, 1.0)));
        assert!(!s.contains(Point::new(3.0, 1.0)));
        assert!(s.reversed().contains(Point::new(1.0, 1.0)));
    }
}
