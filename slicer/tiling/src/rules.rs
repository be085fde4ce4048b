//! The four dihedral tiling rules (Liu §4.1, Fig. 3) as exact isometries.
//!
//! S1 is cut at four tiling vertices v1..v4 (counter-clockwise) into arcs
//! `arc[k]` from v(k+1) to v(k+2). A rule places copies of the solid tile
//! around one hollow tile M whose boundary is four of those copies' arcs, one
//! of each. Each arc of a solid is thus shared with exactly one hollow, so
//! changing an arc changes both tiles at once: that is the coupling the morph
//! works in.
//!
//! Why the result tiles the plane: the tiling group maps every arc of T1 onto
//! an arc of some copy of T2 traversed the other way, so the boundaries of all
//! tiles cancel and the sum of their winding numbers is a constant, equal to
//! (area(T1) + area(T2)) × tiles per period / cell area. If T1 and T2 are
//! simple and counter-clockwise and that constant is 1, every point of the
//! plane is covered exactly once. [`Layout::couple`] checks exactly that.
use dualtile_geom::{DAffine2, DVec2, Point, Polygon};
use serde::{Deserialize, Serialize};

/// Relative tolerance of the area identity area(T1) + area(T2) = cell / solids.
pub const AREA_IDENTITY_REL_TOL: f64 = 1e-6;

/// A tiling rule, named as in tiling.json.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// IH01: translations along the diagonals 13 and 24.
    Translation,
    /// IH03: translation along 24, a glide reflection carrying v1 to v3.
    Flip1,
    /// IH03: translation along 13, a glide reflection carrying v2 to v4.
    Flip2,
    /// IH47: half turns about the tiling vertices; parallelograms only.
    Rotation,
}

impl Rule {
    pub const ALL: [Rule; 4] = [Rule::Translation, Rule::Flip1, Rule::Flip2, Rule::Rotation];

    pub fn name(self) -> &'static str {
        match self {
            Rule::Translation => "translation",
            Rule::Flip1 => "flip1",
            Rule::Flip2 => "flip2",
            Rule::Rotation => "rotation",
        }
    }
}

impl std::str::FromStr for Rule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Rule::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown rule `{s}` (expected translation, flip1, flip2 or rotation)"))
    }
}

/// One piece of M's boundary: `arc` of T1 placed by `placement`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub arc: usize,
    pub placement: DAffine2,
}

impl Piece {
    /// Whether the piece runs against the arc's own direction when M is
    /// walked counter-clockwise (it does for orientation-preserving placements).
    pub fn reversed(&self) -> bool {
        self.placement.matrix2.determinant() > 0.0
    }
}

/// Where the copies of a tile go for one rule and one choice of vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub rule: Rule,
    pub vertices: [Point; 4],
    /// The whole tiling is the period's tiles translated by i·a + j·b.
    pub lattice: [Point; 2],
    /// M's boundary, counter-clockwise, starting at its first corner.
    pub pieces: [Piece; 4],
    /// Placements of the tiles in one period: each applies to T1 and to T2.
    pub period: Vec<DAffine2>,
}

fn reflection_negating(v: DVec2) -> glam::DMat2 {
    let u = v.normalize();
    // I − 2uuᵀ: mirror whose line is perpendicular to `v`.
    glam::DMat2::from_cols(
        DVec2::new(1.0 - 2.0 * u.x * u.x, -2.0 * u.x * u.y),
        DVec2::new(-2.0 * u.x * u.y, 1.0 - 2.0 * u.y * u.y),
    )
}

fn half_turn(about: Point) -> DAffine2 {
    DAffine2::from_mat2_translation(-glam::DMat2::IDENTITY, 2.0 * about)
}

/// The nearest parallelogram (least-squares change of the four points).
pub fn nearest_parallelogram(v: [Point; 4]) -> [Point; 4] {
    let d = (v[0] + v[2] - v[1] - v[3]) * 0.25;
    [v[0] - d, v[1] + d, v[2] - d, v[3] + d]
}

impl Layout {
    /// `None` when the vertices are degenerate for the rule (parallel
    /// diagonals; for rotation, not a parallelogram).
    pub fn new(rule: Rule, v: [Point; 4]) -> Option<Self> {
        let a = v[2] - v[0];
        let b = v[3] - v[1];
        let scale = a.length().max(b.length());
        if scale <= 0.0 || a.perp_dot(b).abs() <= 1e-9 * scale * scale {
            return None;
        }
        let t = DAffine2::from_translation;
        let id = DAffine2::IDENTITY;
        // Each rule's walk is derived in the module docs' terms: the clockwise
        // walk around M lists (arc, placement); `pieces` is that walk reversed.
        let (cw, lattice, second) = match rule {
            Rule::Translation => ([(2, id), (1, t(b)), (0, t(a + b)), (3, t(a))], [a, b], None),
            Rule::Flip1 => {
                let l = reflection_negating(b);
                let g = DAffine2::from_mat2_translation(l, v[2] - l * v[0]);
                ([(2, id), (1, t(b)), (3, t(b) * g), (0, g)], [b, a + l * a], Some(g))
            }
            Rule::Flip2 => {
                let l = reflection_negating(a);
                let g = DAffine2::from_mat2_translation(l, v[3] - l * v[1]);
                ([(3, id), (2, t(-a)), (0, t(-a) * g), (1, g)], [a, b + l * b], Some(g))
            }
            Rule::Rotation => {
                let gap = v[0] + v[2] - v[1] - v[3];
                if gap.length() > 1e-9 * scale {
                    return None;
                }
                let (e, f) = (v[0] - v[1], v[1] - v[2]);
                let r1 = half_turn(v[0]);
                ([(3, id), (0, r1), (1, t(2.0 * e)), (2, half_turn(v[3]))], [2.0 * e, 2.0 * f], Some(r1))
            }
        };
        let mut pieces = cw.map(|(arc, placement)| Piece { arc, placement });
        pieces.reverse();
        let period = std::iter::once(id).chain(second).collect();
        Some(Self { rule, vertices: v, lattice, pieces, period })
    }

    pub fn cell_area(&self) -> f64 {
        self.lattice[0].perp_dot(self.lattice[1]).abs()
    }

    /// T1 from its four arcs (each from v(k+1) to v(k+2), ends included).
    pub fn solid(arcs: &[Vec<Point>; 4]) -> Polygon {
        let points = arcs.iter().flat_map(|arc| arc[..arc.len() - 1].iter().copied()).collect();
        Polygon::from_points_unchecked(points)
    }

    /// M (or T2) from T1's arcs: the four placed pieces, counter-clockwise.
    pub fn hollow(&self, arcs: &[Vec<Point>; 4]) -> Polygon {
        let mut points = Vec::with_capacity(arcs.iter().map(Vec::len).sum());
        for piece in &self.pieces {
            let placed = self.piece_points(piece, &arcs[piece.arc]);
            points.extend_from_slice(&placed[..placed.len() - 1]);
        }
        Polygon::from_points_unchecked(points)
    }

    /// A piece's points in the order M's counter-clockwise walk visits them.
    pub fn piece_points(&self, piece: &Piece, arc: &[Point]) -> Vec<Point> {
        let mut placed: Vec<Point> = arc.iter().map(|p| piece.placement.transform_point2(*p)).collect();
        if piece.reversed() {
            placed.reverse();
        }
        placed
    }

    /// Maps points given along M's piece (in M's walk order) back to T1's
    /// frame, running along the arc's own direction.
    pub fn unplace(&self, piece: &Piece, along_m: &[Point]) -> Vec<Point> {
        let inverse = piece.placement.inverse();
        let mut back: Vec<Point> = along_m.iter().map(|p| inverse.transform_point2(*p)).collect();
        if piece.reversed() {
            back.reverse();
        }
        back
    }

    /// T1 and T2 if they make a valid tiling: both simple and
    /// counter-clockwise, and areas adding up to one cover of the plane.
    pub fn couple(&self, arcs: &[Vec<Point>; 4]) -> Result<(Polygon, Polygon), Invalid> {
        if arcs.iter().any(|a| a.len() < 2) {
            return Err(Invalid::Degenerate);
        }
        let t1 = Self::solid(arcs);
        if t1.len() < 4 || t1.signed_area() <= 0.0 {
            return Err(Invalid::SolidOrientation);
        }
        let t2 = self.hollow(arcs);
        if t2.len() < 4 || t2.signed_area() <= 0.0 {
            return Err(Invalid::HollowOrientation);
        }
        let expected = self.cell_area() / self.period.len() as f64;
        if ((t1.area() + t2.area()) - expected).abs() > AREA_IDENTITY_REL_TOL * expected {
            return Err(Invalid::Cover);
        }
        if !t1.is_simple() {
            return Err(Invalid::SolidNotSimple);
        }
        if !t2.is_simple() {
            return Err(Invalid::HollowNotSimple);
        }
        // The placed copies are what gets emitted; a mirrored copy of a tile
        // with a near-cusp can round into a touching one, so check them as placed.
        for g in &self.period[1..] {
            if !t1.transformed(*g).is_simple() {
                return Err(Invalid::SolidNotSimple);
            }
            if !t2.transformed(*g).is_simple() {
                return Err(Invalid::HollowNotSimple);
            }
        }
        Ok((t1, t2))
    }

    /// The tiles of one period, placed: solid then hollow for each placement.
    pub fn period_tiles(&self, t1: &Polygon, t2: &Polygon) -> Vec<(TileKind, Polygon)> {
        self.period
            .iter()
            .flat_map(|g| [(TileKind::Solid, t1.transformed(*g)), (TileKind::Hollow, t2.transformed(*g))])
            .collect()
    }

    /// Every tiling vertex of one period (the corners of its solid tiles).
    pub fn period_vertices(&self) -> Vec<Point> {
        let mut out: Vec<Point> = Vec::new();
        for g in &self.period {
            for v in self.vertices {
                let p = g.transform_point2(v);
                if !out.iter().any(|q| q.distance(p) < 1e-6) {
                    out.push(p);
                }
            }
        }
        out
    }
}

/// Solid or hollow tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TileKind {
    Solid,
    Hollow,
}

/// Why a choice of arcs does not tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Invalid {
    #[error("an arc is degenerate")]
    Degenerate,
    #[error("the solid tile is not counter-clockwise")]
    SolidOrientation,
    #[error("the copies overlap: the hollow tile comes out inside-out")]
    HollowOrientation,
    #[error("the copies overlap: the tiles do not cover the plane exactly once")]
    Cover,
    #[error("the solid tile is not simple")]
    SolidNotSimple,
    #[error("the copies overlap: the hollow tile is not simple")]
    HollowNotSimple,
}

/// Splits a ring at four increasing vertex indices into the four arcs.
pub fn split_arcs(ring: &Polygon, idx: [usize; 4]) -> [Vec<Point>; 4] {
    let pts = ring.points();
    let n = pts.len();
    std::array::from_fn(|k| {
        let (from, to) = (idx[k], idx[(k + 1) % 4]);
        let len = (to + n - from) % n;
        (0..=len).map(|d| pts[(from + d) % n]).collect()
    })
}

/// Moves each arc's ends onto new vertices, spreading the shift linearly
/// along the arc (the least-squares change of its edge vectors).
pub fn pin_arcs(arcs: &[Vec<Point>; 4], vertices: [Point; 4]) -> [Vec<Point>; 4] {
    std::array::from_fn(|k| pin(&arcs[k], vertices[k], vertices[(k + 1) % 4]))
}

pub(crate) fn pin(arc: &[Point], start: Point, end: Point) -> Vec<Point> {
    let m = arc.len();
    let (d0, d1) = (start - arc[0], end - arc[m - 1]);
    arc.iter()
        .enumerate()
        .map(|(j, p)| {
            let t = if m > 1 { j as f64 / (m - 1) as f64 } else { 0.0 };
            // The ends exactly, so that copies meet at bit-identical vertices.
            if j == 0 {
                start
            } else if j == m - 1 {
                end
            } else {
                *p + d0.lerp(d1, t)
            }
        })
        .collect()
}
