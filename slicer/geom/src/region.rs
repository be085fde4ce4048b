//! Areas with holes, and the boolean and offset operations on them, all on
//! the fixed integer grid of [`GRID_MM`].
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::ShapeType;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::overlay::FloatOverlay;
use i_overlay::i_float::adapter::FloatPointAdapter;
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};
use serde::{Deserialize, Serialize};

use crate::tolerance::{AREA_EPS_MM2, GRID_MM, MAX_COORDINATE_MM};
use crate::{BoundingBox, DAffine2, Point, Polygon};

/// One connected area: a counter-clockwise outer ring and clockwise holes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolygonWithHoles {
    pub outer: Polygon,
    pub holes: Vec<Polygon>,
}

impl PolygonWithHoles {
    pub fn area(&self) -> f64 {
        self.outer.area() - self.holes.iter().map(Polygon::area).sum::<f64>()
    }

    /// Inside the outer ring and not strictly inside a hole (boundaries count as inside).
    pub fn contains(&self, p: Point) -> bool {
        self.outer.contains(p) && !self.holes.iter().any(|h| h.contains(p) && !on_boundary(h, p))
    }

    pub fn rings(&self) -> impl Iterator<Item = &Polygon> {
        std::iter::once(&self.outer).chain(&self.holes)
    }
}

fn on_boundary(polygon: &Polygon, p: Point) -> bool {
    polygon.edges().any(|(a, b)| crate::polygon::orient(a, b, p) == 0.0 && (p - a).dot(p - b) <= 0.0)
}

/// How offset corners are joined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Join {
    /// Round arcs whose chords deviate from the true arc by at most this many mm.
    Round {
        max_error_mm: f64,
    },
    /// Sharp corners, clipped where the interior angle is below `min_angle_rad`.
    Miter {
        min_angle_rad: f64,
    },
    Bevel,
}

impl Default for Join {
    fn default() -> Self {
        Self::Round { max_error_mm: 0.005 }
    }
}

/// Any area: disjoint parts, each possibly with holes. The empty region is valid.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Region {
    pub parts: Vec<PolygonWithHoles>,
}

type Shapes = Vec<Vec<Vec<[f64; 2]>>>;

impl Region {
    pub fn empty() -> Self {
        Self::default()
    }

    /// The area enclosed by one ring, whatever its orientation. A
    /// self-intersecting ring is resolved by the non-zero winding rule.
    pub fn from_polygon(polygon: &Polygon) -> Self {
        Self::from_rings(std::slice::from_ref(&polygon.to_ccw()), FillRule::NonZero)
    }

    /// The union of several rings, each taken counter-clockwise.
    pub fn union_of(polygons: &[Polygon]) -> Self {
        let rings: Vec<Polygon> = polygons.iter().map(Polygon::to_ccw).collect();
        Self::from_rings(&rings, FillRule::NonZero)
    }

    /// Rings combined by the even-odd rule: nested rings become holes. This is
    /// what a slice through a mesh gives, where orientation cannot be trusted.
    pub fn from_even_odd(rings: &[Polygon]) -> Self {
        Self::from_rings(rings, FillRule::EvenOdd)
    }

    fn from_rings(rings: &[Polygon], fill: FillRule) -> Self {
        let subject: Vec<Vec<[f64; 2]>> = rings.iter().map(to_contour).collect();
        Self::from_shapes(overlay(&subject, &[], OverlayRule::Subject, fill))
    }

    pub(crate) fn to_shapes(&self) -> Vec<Vec<[f64; 2]>> {
        self.parts.iter().flat_map(PolygonWithHoles::rings).map(to_contour).collect()
    }

    fn from_shapes(shapes: Shapes) -> Self {
        let parts = shapes
            .into_iter()
            .filter_map(|shape| {
                let mut rings =
                    shape.into_iter().map(|c| Polygon::from_points_unchecked(c.into_iter().map(Point::from).collect()));
                let outer = rings.next()?;
                let holes: Vec<Polygon> = rings.filter(|h| h.area() > AREA_EPS_MM2).collect();
                (outer.area() > AREA_EPS_MM2).then_some(PolygonWithHoles { outer, holes })
            })
            .collect();
        Self { parts }
    }

    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    pub fn area(&self) -> f64 {
        self.parts.iter().map(PolygonWithHoles::area).sum()
    }

    pub fn contains(&self, p: Point) -> bool {
        self.parts.iter().any(|part| part.contains(p))
    }

    pub fn bbox(&self) -> BoundingBox {
        self.parts.iter().fold(BoundingBox::EMPTY, |b, part| b.union(part.outer.bbox()))
    }

    /// Every ring: outer boundaries counter-clockwise, holes clockwise.
    pub fn rings(&self) -> impl Iterator<Item = &Polygon> {
        self.parts.iter().flat_map(PolygonWithHoles::rings)
    }

    /// Number of holes over all parts.
    pub fn hole_count(&self) -> usize {
        self.parts.iter().map(|p| p.holes.len()).sum()
    }

    fn boolean(&self, other: &Self, rule: OverlayRule) -> Self {
        Self::from_shapes(overlay(&self.to_shapes(), &other.to_shapes(), rule, FillRule::NonZero))
    }

    #[must_use]
    pub fn union(&self, other: &Self) -> Self {
        self.boolean(other, OverlayRule::Union)
    }

    #[must_use]
    pub fn intersection(&self, other: &Self) -> Self {
        self.boolean(other, OverlayRule::Intersect)
    }

    #[must_use]
    pub fn difference(&self, other: &Self) -> Self {
        self.boolean(other, OverlayRule::Difference)
    }

    #[must_use]
    pub fn xor(&self, other: &Self) -> Self {
        self.boolean(other, OverlayRule::Xor)
    }

    /// Grown (positive `distance_mm`) or shrunk (negative) by a distance, on the grid.
    #[must_use]
    pub fn offset(&self, distance_mm: f64, join: Join) -> Self {
        if self.is_empty() || distance_mm == 0.0 {
            return self.clone();
        }
        let line_join = match join {
            // i_overlay's arc parameter is chord length over radius; a chord of
            // length L on radius R deviates by about L²/8R, so L/R = sqrt(8e/R).
            Join::Round { max_error_mm } => {
                LineJoin::Round((8.0 * max_error_mm.max(GRID_MM) / distance_mm.abs()).sqrt().min(0.5))
            }
            Join::Miter { min_angle_rad } => LineJoin::Miter(min_angle_rad),
            Join::Bevel => LineJoin::Bevel,
        };
        let style = OutlineStyle::new(distance_mm).line_join(line_join);
        let shapes = self.to_shapes();
        match shapes.outline_fixed_scale(&style, 1.0 / GRID_MM) {
            // i_overlay anchors an offset's grid at the input's centre; snap the
            // result back onto the absolute grid every other operation uses.
            Ok(result) => {
                let contours: Vec<Vec<[f64; 2]>> = result.into_iter().flatten().collect();
                Self::from_shapes(overlay(&contours, &[], OverlayRule::Subject, FillRule::NonZero))
            }
            Err(error) => panic!("offset outside the supported coordinate range: {error:?}"),
        }
    }

    #[must_use]
    pub fn transformed(&self, transform: DAffine2) -> Self {
        Self {
            parts: self
                .parts
                .iter()
                .map(|part| PolygonWithHoles {
                    outer: part.outer.transformed(transform),
                    holes: part.holes.iter().map(|h| h.transformed(transform)).collect(),
                })
                .collect(),
        }
    }

    #[must_use]
    pub fn translated(&self, offset: Point) -> Self {
        self.transformed(DAffine2::from_translation(offset))
    }
}

fn to_contour(polygon: &Polygon) -> Vec<[f64; 2]> {
    polygon.points().iter().map(|p| [p.x, p.y]).collect()
}

fn overlay(subject: &[Vec<[f64; 2]>], clip: &[Vec<[f64; 2]>], rule: OverlayRule, fill: FillRule) -> Shapes {
    if subject.is_empty() && clip.is_empty() {
        return Vec::new();
    }
    // One absolute grid (centred on the origin, pitch GRID_MM) for every
    // operation, so that edges shared by separately computed regions snap to
    // the same integer points and never open slivers between them.
    // Coordinates were range-checked when the polygons were made.
    let adapter = FloatPointAdapter::<[f64; 2], i32>::with_radius_and_scale(MAX_COORDINATE_MM, 1.0 / GRID_MM);
    let capacity = subject.iter().chain(clip).map(Vec::len).sum();
    let mut overlay = FloatOverlay::with_adapter(adapter, capacity);
    for contour in subject {
        overlay = overlay.unsafe_add_contour(contour, ShapeType::Subject);
    }
    for contour in clip {
        overlay = overlay.unsafe_add_contour(contour, ShapeType::Clip);
    }
    overlay.overlay(rule, fill)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
        Polygon::new(vec![Point::new(x0, y0), Point::new(x1, y0), Point::new(x1, y1), Point::new(x0, y1)]).unwrap()
    }

    #[test]
    fn booleans_of_two_squares() {
        let a = Region::from_polygon(&rect(0.0, 0.0, 2.0, 2.0));
        let b = Region::from_polygon(&rect(1.0, 1.0, 3.0, 3.0));
        assert!((a.union(&b).area() - 7.0).abs() < 1e-6);
        assert!((a.intersection(&b).area() - 1.0).abs() < 1e-6);
        assert!((a.difference(&b).area() - 3.0).abs() < 1e-6);
        assert!((a.xor(&b).area() - 6.0).abs() < 1e-6);
    }

    #[test]
    fn holes_come_out_clockwise() {
        let outer = Region::from_polygon(&rect(0.0, 0.0, 4.0, 4.0));
        let hole = Region::from_polygon(&rect(1.0, 1.0, 3.0, 3.0));
        let ring = outer.difference(&hole);
        assert_eq!(ring.parts.len(), 1);
        assert_eq!(ring.hole_count(), 1);
        assert!(ring.parts[0].outer.is_ccw());
        assert!(!ring.parts[0].holes[0].is_ccw());
        assert!((ring.area() - 12.0).abs() < 1e-6);
        assert!(!ring.contains(Point::new(2.0, 2.0)));
        assert!(ring.contains(Point::new(0.5, 2.0)));
    }

    #[test]
    fn even_odd_nests_rings_as_holes() {
        let r = Region::from_even_odd(&[rect(0.0, 0.0, 4.0, 4.0), rect(1.0, 1.0, 3.0, 3.0)]);
        assert_eq!(r.hole_count(), 1);
        assert!((r.area() - 12.0).abs() < 1e-6);
    }

    #[test]
    fn offset_of_a_square_grows_by_the_rounded_corner_area() {
        let square = Region::from_polygon(&rect(0.0, 0.0, 10.0, 10.0));
        let grown = square.offset(1.0, Join::default());
        let exact = 100.0 + 4.0 * 10.0 + std::f64::consts::PI;
        assert!((grown.area() - exact).abs() < 0.05, "{}", grown.area());
        let shrunk = square.offset(-1.0, Join::default());
        assert!((shrunk.area() - 64.0).abs() < 1e-3, "{}", shrunk.area());
        assert!(square.offset(-6.0, Join::default()).is_empty());
    }

    #[test]
    fn results_land_on_the_grid() {
        let a = Region::from_polygon(&rect(0.123_456_789, 0.0, 1.0, 1.0));
        let u = a.union(&Region::empty());
        for p in u.rings().flat_map(Polygon::points) {
            let steps = p.x / GRID_MM;
            assert!((steps - steps.round()).abs() < 1e-6, "{p}");
        }
    }
}
