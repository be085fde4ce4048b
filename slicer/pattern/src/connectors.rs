//! Connectors at the tiling vertices (Liu §4.3): the solid grown locally so
//! that the hollow tiles become islands at least a connector width apart.
//!
//! Why the construction guarantees the gap. Every hollow tile H is bounded by
//! solid arcs only, so a straight path from a point p of H to a point q of any
//! other hollow H' leaves H at a point of the solid and enters H' at one. If p
//! and q both lie at least w/2 from the solid, |pq| ≥ w. So it is enough to
//! take away from H the points that are within w/2 of the solid *and* within w
//! of another hollow tile:
//!
//! ```text
//! H' = erode(H, w/2) ∪ (H − dilate(other hollows, w))
//! ```
//!
//! Then two kept points less than w apart would both be within w of the other
//! tile, hence both at least w/2 from the solid, hence at least w apart. The
//! cut is local by itself: it only bites where two hollow tiles come within w
//! of each other, which is at the tiling vertices (and at any neck of solid
//! thinner than w, which needs widening as much). A connector asking for more
//! than the smallest width repeats the cut with its own width, confined to a
//! disc of three widths around it.
//!
//! The islands stay inside their tiles, so they are disjoint; each is a simple
//! ring without holes, so the solid, the plane minus those islands, is one
//! connected region.
use std::f64::consts::TAU;

use dualtile_geom::tolerance::POINT_EPS_MM;
use dualtile_geom::{BoundingBox, DAffine2, Join, PeriodicPattern, Point, Polygon, Region, lattice_translations};
use dualtile_profiles::{Material, Printer};
use dualtile_tiling::{TileKind, Tiling};
use serde::{Deserialize, Serialize};

use crate::gap::boundary_distance_below;
use crate::tolerance::GAP_TOLERANCE_MM;

/// Default connector width: the shipped FDM profiles' `connector_width_mm`
/// (a little over three 0.45 mm extrusions).
pub const DEFAULT_CONNECTOR_WIDTH_MM: f64 = 1.5;

/// How a wider connector's own cut is confined: a disc of this many of its widths. Public so that a caller
/// widening single placed copies (the shell's FEM loop) confines its edit alike.
pub const LOCAL_REACH_WIDTHS: f64 = 3.0;

/// Options of [`fabricate`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PatternOptions {
    /// Width of every connector, mm (default [`DEFAULT_CONNECTOR_WIDTH_MM`];
    /// [`PatternOptions::for_profile`] takes it from a machine profile).
    pub connector_width_mm: f64,
    /// One width per tiling vertex, in the order of `Tiling::tiling_vertices`;
    /// when given it replaces `connector_width_mm`. Entries that are the same
    /// vertex modulo the lattice are one connector, which gets the widest.
    pub connector_widths_mm: Option<Vec<f64>>,
    /// The tiling is scaled by this factor first (default 1), so the same
    /// tiling.json makes coarser or finer panels; connector widths are not scaled.
    pub scale: f64,
}

impl Default for PatternOptions {
    fn default() -> Self {
        Self { connector_width_mm: DEFAULT_CONNECTOR_WIDTH_MM, connector_widths_mm: None, scale: 1.0 }
    }
}

impl PatternOptions {
    /// Every connector `width_mm` wide.
    pub fn with_width(width_mm: f64) -> Self {
        Self { connector_width_mm: width_mm, ..Self::default() }
    }

    /// The width a machine (and, for a laser, its sheet) needs: see [`crate::connector_width_for`].
    pub fn for_profile(printer: &Printer, material: Option<&Material>) -> Self {
        Self::with_width(crate::connector_width_for(printer, material))
    }

    /// One width per tiling vertex.
    #[must_use]
    pub fn with_widths(mut self, widths_mm: Vec<f64>) -> Self {
        self.connector_widths_mm = Some(widths_mm);
        self
    }

    fn widths(&self, vertices: usize) -> Result<Vec<f64>, PatternError> {
        let check = |field: String, value: f64| {
            if value.is_finite() && value > 0.0 { Ok(value) } else { Err(PatternError::Width { field, value }) }
        };
        match &self.connector_widths_mm {
            None => Ok(vec![check("connector_width_mm".into(), self.connector_width_mm)?; vertices]),
            Some(widths) if widths.len() != vertices => {
                Err(PatternError::WidthCount { expected: vertices, found: widths.len() })
            }
            Some(widths) => {
                widths.iter().enumerate().map(|(i, &w)| check(format!("connector_widths_mm[{i}]"), w)).collect()
            }
        }
    }
}

/// Why a tiling could not be made fabricable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatternError {
    #[error("{field}: must be a positive finite width in mm, got {value}")]
    Width { field: String, value: f64 },
    #[error("scale: must be a positive finite factor, got {0}")]
    Scale(f64),
    #[error("connector_widths_mm: {found} widths given for the tiling's {expected} tiling vertices")]
    WidthCount { expected: usize, found: usize },
    #[error(
        "{field}: {value} mm is wider than a connector can be in this tiling (at most {limit_mm:.1} mm, a third of its shorter period)"
    )]
    TooWide { field: String, value: f64, limit_mm: f64 },
    #[error("the tiling has no tiling vertices to grow connectors at")]
    NoVertices,
    #[error("connectors {width_mm} mm wide leave nothing of hollow tile {tile}; use narrower connectors")]
    HollowVanished { tile: usize, width_mm: f64 },
    #[error("hollow islands {first} and {second} came out {gap_mm:.4} mm apart, below the {width_mm} mm connectors")]
    GapTooSmall { first: usize, second: usize, gap_mm: f64, width_mm: f64 },
    #[error("hollow island {0} came out self-touching")]
    NotSimple(usize),
}

/// A connector: a tiling vertex of the period and the width of solid it keeps between hollow islands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Connector {
    pub position: Point,
    pub width_mm: f64,
}

/// A fabricable pattern: hollow islands in one connected solid, repeated over a lattice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pattern {
    pub lattice: [Point; 2],
    /// The hollow islands of one period: counter-clockwise, simple, pairwise at
    /// least the narrowest connector apart (also from every lattice copy).
    pub hollows: PeriodicPattern,
    /// One per `Tiling::tiling_vertices` entry, in that order.
    pub connectors: Vec<Connector>,
    /// The tiling's solid tiles of one period, as they were before the connectors grew (for previews).
    pub solid_tiles: Vec<Polygon>,
}

impl Pattern {
    /// The narrowest connector (mm): no two hollow islands are closer than this.
    pub fn min_connector_width_mm(&self) -> f64 {
        self.connectors.iter().map(|c| c.width_mm).fold(f64::INFINITY, f64::min)
    }

    /// Every hollow island whose bounding box overlaps `window`.
    pub fn hollows_within(&self, window: BoundingBox) -> Vec<Polygon> {
        self.hollows.instances_within(window)
    }

    /// The solid inside `window`: the window minus every hollow island.
    pub fn solid_within(&self, window: BoundingBox) -> Region {
        if window.is_empty() {
            return Region::empty();
        }
        let rect = rectangle(window);
        rect.difference(&Region::union_of(&self.hollows_within(window)))
    }

    /// Every connector copy inside `window`.
    pub fn connectors_within(&self, window: BoundingBox) -> Vec<Connector> {
        let mut out = Vec::new();
        for c in &self.connectors {
            for (_, offset) in lattice_offsets(self.lattice, BoundingBox::from_points([&c.position]), window) {
                out.push(Connector { position: c.position + offset, ..*c });
            }
        }
        out
    }
}

/// An axis-aligned rectangle as a region.
pub(crate) fn rectangle(b: BoundingBox) -> Region {
    Region::from_polygon(&Polygon::from_points_unchecked(vec![
        b.min,
        Point::new(b.max.x, b.min.y),
        b.max,
        Point::new(b.min.x, b.max.y),
    ]))
}

/// A regular polygon through points of the circle, fine enough that its
/// chords stay within `max_error_mm` of the circle.
pub(crate) fn disc(centre: Point, radius: f64, max_error_mm: f64) -> Polygon {
    let ratio = (1.0 - max_error_mm / radius).clamp(-1.0, 1.0);
    let n = ((TAU / (2.0 * ratio.acos())).ceil() as usize).clamp(16, 4096);
    Polygon::from_points_unchecked(
        (0..n).map(|i| centre + radius * Point::from_angle(TAU * i as f64 / n as f64)).collect(),
    )
}

/// Lattice translations (with their indices) that move something with bounding
/// box `item` onto `window`.
pub(crate) fn lattice_offsets(lattice: [Point; 2], item: BoundingBox, window: BoundingBox) -> Vec<((i64, i64), Point)> {
    if item.is_empty() || window.is_empty() {
        return Vec::new();
    }
    // Offsets o with item + o overlapping window form this box.
    let reach = BoundingBox { min: window.min - item.max, max: window.max - item.min };
    lattice_translations(lattice, reach).into_iter().filter(|&(_, offset)| reach.contains(offset)).collect()
}

/// Per vertex, the widest width asked for any entry that is the same point modulo the lattice.
fn merge_equivalent(vertices: &[Point], widths: &[f64], lattice: [Point; 2]) -> Vec<f64> {
    let [a, b] = lattice;
    let det = a.perp_dot(b);
    let same = |p: Point, q: Point| {
        let d = q - p;
        let (u, v) = (d.perp_dot(b) / det, a.perp_dot(d) / det);
        let residual = d - a * u.round() - b * v.round();
        residual.length() <= POINT_EPS_MM
    };
    vertices
        .iter()
        .map(|&p| vertices.iter().zip(widths).filter(|&(&q, _)| same(p, q)).map(|(_, &w)| w).fold(0.0, f64::max))
        .collect()
}

fn ring_distance(polygon: &Polygon, p: Point) -> f64 {
    polygon
        .edges()
        .map(|(a, b)| {
            let ab = b - a;
            let t =
                if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            p.distance(a + ab * t)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A circle's polygon error for the confining discs; their edges only bound where a cut may go.
const DISC_ERROR_MM: f64 = 0.01;

/// Grows connectors at every tiling vertex; see the module docs for the construction and why it holds.
pub fn fabricate(tiling: &Tiling, options: &PatternOptions) -> Result<Pattern, PatternError> {
    let scale = options.scale;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(PatternError::Scale(scale));
    }
    let vertices: Vec<Point> = tiling.tiling_vertices.iter().map(|&[x, y]| Point::new(x, y) * scale).collect();
    if vertices.is_empty() {
        return Err(PatternError::NoVertices);
    }
    let lattice = tiling.lattice().map(|v| v * scale);
    let asked = options.widths(vertices.len())?;
    // A connector as wide as the period would swallow whole tiles; refuse
    // before the offsets are asked to reach across hundreds of copies.
    let limit_mm = lattice[0].length().min(lattice[1].length()) / 3.0;
    if let Some((i, &value)) = asked.iter().enumerate().find(|&(_, &w)| w > limit_mm) {
        let field = if options.connector_widths_mm.is_some() {
            format!("connector_widths_mm[{i}]")
        } else {
            "connector_width_mm".to_owned()
        };
        return Err(PatternError::TooWide { field, value, limit_mm });
    }
    let widths = merge_equivalent(&vertices, &asked, lattice);
    let base = widths.iter().copied().fold(f64::INFINITY, f64::min);
    let widest = widths.iter().copied().fold(0.0, f64::max);
    let scaling = DAffine2::from_scale(Point::splat(scale));
    let tiles: Vec<(TileKind, Polygon)> =
        tiling.period_polygons().into_iter().map(|(k, p)| (k, p.transformed(scaling))).collect();
    let sources: Vec<Polygon> = tiles.iter().filter(|(k, _)| *k == TileKind::Hollow).map(|(_, p)| p.to_ccw()).collect();
    let solid_tiles = tiles.iter().filter(|(k, _)| *k == TileKind::Solid).map(|(_, p)| p.to_ccw()).collect();

    let mut islands = Vec::new();
    for (h, hollow) in sources.iter().enumerate() {
        // Only copies within the widest width of this tile can bite into it.
        let window = hollow.bbox().expanded(widest + 1.0);
        let mut others = Vec::new();
        for (k, other) in sources.iter().enumerate() {
            for (ij, offset) in lattice_offsets(lattice, other.bbox(), window) {
                if !(k == h && ij == (0, 0)) {
                    others.push(other.translated(offset));
                }
            }
        }
        let others = Region::union_of(&others);
        let region = Region::from_polygon(hollow);
        let join = Join::default();
        let mut keep = region.offset(-base / 2.0, join).union(&region.difference(&others.offset(base, join)));
        for (v, &w) in vertices.iter().zip(&widths) {
            if w <= base {
                continue;
            }
            for (_, offset) in lattice_offsets(lattice, BoundingBox::from_points([v]), hollow.bbox().expanded(1.0)) {
                let at = *v + offset;
                if ring_distance(hollow, at) > POINT_EPS_MM {
                    continue;
                }
                let reach = LOCAL_REACH_WIDTHS * w;
                let zone = Region::from_polygon(&disc(at, reach, DISC_ERROR_MM));
                let near = others.intersection(&Region::from_polygon(&disc(at, reach + 2.0 * w, DISC_ERROR_MM)));
                let band = region.difference(&region.offset(-w / 2.0, join));
                let cut = band.intersection(&near.offset(w, join)).intersection(&zone);
                keep = keep.difference(&cut);
            }
        }
        let before = islands.len();
        // Crumbs smaller than a connector square are no printable hole; they stay solid. Where the erosion splits
        // a tile at a neck of the hollow, its pieces can be closer than a connector (the construction only keeps
        // *different* tiles apart): a piece that near a bigger one of the same tile stays solid too.
        let mut pieces: Vec<Polygon> =
            keep.parts.into_iter().map(|p| p.outer).filter(|p| p.area() >= base * base).collect();
        pieces.sort_by(|a, b| b.area().total_cmp(&a.area()));
        let mut kept: Vec<Polygon> = Vec::new();
        for piece in pieces {
            let cutoff = base - GAP_TOLERANCE_MM;
            if kept.iter().all(|k| boundary_distance_below(k, &piece, cutoff).is_none()) {
                kept.push(piece);
            }
        }
        islands.extend(kept);
        if islands.len() == before {
            return Err(PatternError::HollowVanished { tile: h, width_mm: base });
        }
    }

    let hollows = PeriodicPattern { lattice, islands };
    verify(&hollows, base)?;
    let connectors =
        vertices.into_iter().zip(widths).map(|(position, width_mm)| Connector { position, width_mm }).collect();
    Ok(Pattern { lattice, hollows, connectors, solid_tiles })
}

/// Every island simple and at least `width` from every other island copy.
fn verify(hollows: &PeriodicPattern, width: f64) -> Result<(), PatternError> {
    let cutoff = width - GAP_TOLERANCE_MM;
    for (i, island) in hollows.islands.iter().enumerate() {
        if !island.is_simple() {
            return Err(PatternError::NotSimple(i));
        }
        for (j, other) in hollows.islands.iter().enumerate() {
            for (ij, offset) in lattice_offsets(hollows.lattice, other.bbox(), island.bbox().expanded(width)) {
                if j == i && ij == (0, 0) {
                    continue;
                }
                if let Some(gap_mm) = boundary_distance_below(island, &other.translated(offset), cutoff) {
                    return Err(PatternError::GapTooSmall { first: i, second: j, gap_mm, width_mm: width });
                }
            }
        }
    }
    Ok(())
}
