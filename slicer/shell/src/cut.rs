//! Cut-out: the pattern's holes subtracted from the surface in the parameter plane (i_overlay, on geom's grid),
//! the rest re-triangulated by a refined constrained Delaunay triangulation (spade) and mapped back to 3D through
//! the original triangles (barycentric).
//!
//! A hole is cut only where the map is faithful: every face under it (and within `margin_mm` of it) stretches
//! the plane by at least `min_stretch` and no more anisotropically than `max_anisotropy`. Elsewhere (a sphere's
//! polar caps, a rim) the surface stays solid, and the dropped holes are counted in the report.
use std::collections::{HashMap, HashSet};

use dualtile_geom::simplify::simplify_polyline;
use dualtile_geom::{
    BoundingBox, Join, PeriodicPattern, Point, Polygon, Region, point_segment_distance, segment_distance,
};
use dualtile_mesh::{Mesh, Vec3};
use serde::Serialize;
use spade::{AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation};

use crate::ShellError;
use crate::surface::{FaceStretch, Locator, MappedSurface};

/// Points within this of a wrapping map's seam lines are on them (two grid steps of geom's boolean grid).
const SEAM_SNAP_MM: f64 = 2.0e-4;
/// Seam crossings closer than this along the seam are one point (holes' periodic copies cross the two seam
/// lines at the same place up to the boolean grid's rounding).
const SEAM_MERGE_MM: f64 = 0.02;
/// Holes are not shrunk for the map's stretch by less than this (mm): below a printer's resolution.
const COMPENSATION_FLOOR_MM: f64 = 0.002;
/// Clipped holes keep this much more than their margin from the outline, for the boolean grid's rounding.
const CLIP_SLACK_MM: f64 = 0.01;
/// Ring points closer than this to the previous one are dropped before triangulating: they can only make slivers,
/// and 20 µm is far below what any printer resolves.
const MIN_SEGMENT_MM: f64 = 0.02;

/// Options of [`cut`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CutOptions {
    /// Longest triangle edge of the re-triangulated surface in the plane (mm). Default 2.
    pub edge_mm: f64,
    /// Holes need every face under them to stretch the plane by at least this much. Default 0.55.
    pub min_stretch: f64,
    /// ... and by at most this ratio between directions. Default 1.35.
    pub max_anisotropy: f64,
    /// Solid kept between a hole and the surface's boundary or an uncut zone (mm). Default 1.
    pub margin_mm: f64,
    /// The bridges between holes in the plane (the pattern's widest connector, mm); where the map shrinks the
    /// plane (smallest stretch σ < 1 under a hole), the hole is shrunk by `bridge_mm / 2 · (1/σ − 1)` so that
    /// bridges are at least as wide on the surface as in the plane. Default 0: holes cut as given.
    /// [`crate::make_shell`] sets it from the connectors.
    pub bridge_mm: f64,
    /// Holes refused only for coming too near the map's outline (a rim, a closed model's seam, the join of a
    /// cap) are clipped to the map inset by a bridge (`max(bridge_mm, margin_mm)`) instead of left solid, so the
    /// pattern runs up to the rim or seam; pieces narrower than a bridge are dropped. Default true.
    pub clip_at_outline: bool,
}

impl Default for CutOptions {
    fn default() -> Self {
        Self {
            edge_mm: 2.0,
            min_stretch: 0.55,
            max_anisotropy: 1.35,
            margin_mm: 1.0,
            bridge_mm: 0.0,
            clip_at_outline: true,
        }
    }
}

/// The surface after the cut, in 3D, with what the cut did.
#[derive(Debug, Clone)]
pub struct CutSurface {
    /// The mid-surface: counter-clockwise seen from outside, seams of a wrapping map closed.
    pub mesh: Mesh,
    /// Hole instances cut (each counted once around a wrapping map).
    pub holes_cut: usize,
    /// Holes of the pattern over the surface that were left solid (too stretched, or too near a boundary).
    pub holes_dropped: usize,
    /// Of those, the ones too near the map's outline (a rim, or a closed model's seam).
    pub holes_dropped_at_boundary: usize,
    /// Of `holes_cut`, the pieces of holes clipped at the map's outline (see [`CutOptions::clip_at_outline`]).
    pub holes_clipped: usize,
    /// The holes cut, in the parameter plane (one copy each).
    pub holes_uv: Vec<Polygon>,
    /// Boundary loops of the cut surface (holes plus the surface's own).
    pub boundary_loops: usize,
    /// Vertices where two boundary loops touched (the boolean result's rings met at a point), split in two and
    /// moved [`PINCH_GAP_MM`] apart so the side walls do not share an edge.
    pub pinches: usize,
}

/// How far apart the copies of a pinch vertex are moved, each into its own fan of faces (mm).
pub const PINCH_GAP_MM: f64 = 0.05;

/// Splits every vertex whose faces form more than one fan (two boundary loops touching there) into one vertex per
/// fan, each moved [`PINCH_GAP_MM`]/2 (at most a fifth of its shortest edge) toward its fan's middle. Returns how
/// many vertices were split.
pub fn separate_pinches(mesh: &mut Mesh) -> usize {
    let mut faces_of: Vec<Vec<usize>> = vec![Vec::new(); mesh.vertices.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for &v in tri {
            faces_of[v as usize].push(t);
        }
    }
    let mut split = 0;
    for (v, faces) in faces_of.iter().enumerate() {
        if faces.len() < 2 {
            continue;
        }
        // Fans: faces around v joined when they share an edge through v.
        let mut fan: Vec<usize> = (0..faces.len()).collect();
        for i in 0..faces.len() {
            for j in i + 1..faces.len() {
                let (a, b) = (mesh.triangles[faces[i]], mesh.triangles[faces[j]]);
                let shared = a.iter().filter(|&&x| x != v as u32 && b.contains(&x)).count();
                if shared > 0 {
                    let (ri, rj) = (root(&mut fan, i), root(&mut fan, j));
                    fan[ri] = rj;
                }
            }
        }
        let roots: Vec<usize> = (0..faces.len()).map(|i| root(&mut fan, i)).collect();
        let mut distinct: Vec<usize> = roots.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() < 2 {
            continue;
        }
        split += 1;
        let position = mesh.vertices[v];
        for (k, &r) in distinct.iter().enumerate() {
            let members: Vec<usize> = (0..faces.len()).filter(|&i| roots[i] == r).map(|i| faces[i]).collect();
            let others: Vec<Vec3> = members
                .iter()
                .flat_map(|&t| mesh.triangles[t])
                .filter(|&x| x != v as u32)
                .map(|x| mesh.vertices[x as usize])
                .collect();
            let middle = others.iter().fold(Vec3::ZERO, |s, p| s + *p) / others.len().max(1) as f64;
            let shortest = others.iter().map(|p| p.distance(position)).fold(f64::INFINITY, f64::min);
            let step = (0.5 * PINCH_GAP_MM).min(0.2 * shortest);
            let moved = position + (middle - position).normalize_or_zero() * step;
            let index = if k == 0 {
                mesh.vertices[v] = moved;
                v as u32
            } else {
                mesh.vertices.push(moved);
                (mesh.vertices.len() - 1) as u32
            };
            for t in members {
                for x in &mut mesh.triangles[t] {
                    if *x == v as u32 {
                        *x = index;
                    }
                }
            }
        }
    }
    split
}

/// Which holes of `pattern` the surface can take.
#[derive(Debug)]
pub struct HoleChoice {
    pub accepted: Vec<Polygon>,
    /// Accepted holes counted once (a wrapping map sees each hole near the seam twice).
    pub unique: usize,
    pub dropped: usize,
    pub dropped_at_boundary: usize,
    /// Of `unique`, the pieces of holes clipped at the outline (see [`CutOptions::clip_at_outline`]).
    pub clipped: usize,
}

const DIAGONAL: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// Where a hole's margin is sampled around each of its points.
const DIRECTIONS: [Point; 8] = [
    Point::X,
    Point::Y,
    Point::NEG_X,
    Point::NEG_Y,
    Point::new(DIAGONAL, DIAGONAL),
    Point::new(-DIAGONAL, DIAGONAL),
    Point::new(DIAGONAL, -DIAGONAL),
    Point::new(-DIAGONAL, -DIAGONAL),
];

struct Judge<'a> {
    surface: &'a MappedSurface,
    locator: Locator<'a>,
    stretch: Vec<FaceStretch>,
    options: &'a CutOptions,
    /// A non-wrapping map's outline, which no hole may come within the margin of (sampling around the hole
    /// alone can miss a narrow notch of the outline, such as a seam's tip).
    outline: Option<crate::from_model::Outline>,
    /// The map inset by a bridge, which holes near the outline are clipped to (see [`Judge::clipping`]).
    inset: Option<Region>,
}

impl<'a> Judge<'a> {
    fn new(surface: &'a MappedSurface, options: &'a CutOptions) -> Self {
        let outline = surface.u_period.is_none().then(|| crate::from_model::Outline::new(surface));
        Self { surface, locator: Locator::new(surface), stretch: surface.stretch(), options, outline, inset: None }
    }

    /// Clips holes refused at the outline, if the options ask for it (one offset of the whole map: the cut does
    /// it, the placement's hole counts do not).
    fn clipping(mut self) -> Result<Self, ShellError> {
        if !self.options.clip_at_outline {
            return Ok(self);
        }
        let mut outline = Region::from_even_odd(&boundary_rings(self.surface)?);
        if let Some(period) = self.surface.u_period {
            // The wrap is no outline: the map continues across u = 0 and u = period.
            outline = outline
                .union(&outline.translated(Point::new(period, 0.0)))
                .union(&outline.translated(Point::new(-period, 0.0)));
        }
        self.inset = Some(outline.offset(-(self.clip_margin() + CLIP_SLACK_MM), Join::default()));
        Ok(self)
    }

    /// Solid kept between a clipped hole and the outline: at least a bridge.
    fn clip_margin(&self) -> f64 {
        self.options.bridge_mm.max(self.options.margin_mm)
    }

    /// The pieces of a hole refused for coming near the outline: the hole (shrunk for the stretch) inside the
    /// inset map, opened by half a bridge so no part narrower than a bridge is left; each piece at least a bridge
    /// square, without islands of solid inside it, and accepted on its own. Empty for holes refused for the
    /// map's stretch, and when not clipping.
    fn clipped(&self, hole: &Polygon, edit: &dyn Fn(Polygon) -> Option<Polygon>) -> Vec<Polygon> {
        let Some(inset) = &self.inset else { return Vec::new() };
        if !self.near_outline(hole) {
            return Vec::new();
        }
        let Some(shrunk) = self.compensated(hole.clone()) else { return Vec::new() };
        let inside = Region::from_polygon(&shrunk).intersection(inset);
        if inside.is_empty() {
            return Vec::new();
        }
        let w = self.clip_margin();
        let opened = inside.offset(-0.5 * w, Join::default()).offset(0.5 * w, Join::default()).intersection(&inside);
        let mut rings: Vec<Polygon> = opened
            .parts
            .into_iter()
            .filter(|part| part.holes.is_empty())
            .filter_map(|part| {
                let mut closed = part.outer.points().to_vec();
                closed.push(closed[0]);
                let mut simple = simplify_polyline(&closed, crate::pattern::SIMPLIFY_MM);
                simple.pop();
                Polygon::new(simple).ok().filter(Polygon::is_simple)
            })
            .filter(|ring| ring.area() >= w * w && self.accepts(ring))
            .collect();
        // Pieces of one hole can be split by a notch of the hole narrower than a bridge (between a dog's legs):
        // once clipped, that notch would be a bridge between two holes. Keep the larger piece of any such pair.
        rings.sort_by(|a, b| b.area().total_cmp(&a.area()));
        let mut pieces: Vec<Polygon> = Vec::new();
        for ring in rings {
            if pieces.iter().all(|p| polygon_distance(p, &ring) >= w) {
                pieces.push(ring);
            }
        }
        pieces.into_iter().filter_map(edit).collect()
    }

    fn wrap(&self, p: Point) -> Point {
        match self.surface.u_period {
            Some(period) => Point::new(p.x.rem_euclid(period), p.y),
            None => p,
        }
    }

    fn faithful(&self, p: Point) -> bool {
        let Some((face, _)) = self.locator.locate(self.wrap(p), 1e-9) else { return false };
        let s = self.stretch[face];
        s.sigma_min >= self.options.min_stretch && s.sigma_max <= self.options.max_anisotropy * s.sigma_min
    }

    /// The hole shrunk so that bridges of `bridge_mm` in the plane are as wide on the surface (see
    /// [`CutOptions::bridge_mm`]). Periodic copies of a hole see the same faces, so they shrink alike.
    fn compensated(&self, hole: Polygon) -> Option<Polygon> {
        if self.options.bridge_mm <= 0.0 {
            return Some(hole);
        }
        let sigma = hole
            .points()
            .iter()
            .filter_map(|&p| self.locator.locate(self.wrap(p), 1e-9))
            .map(|(face, _)| self.stretch[face].sigma_min)
            .fold(f64::INFINITY, f64::min);
        let inset = 0.5 * self.options.bridge_mm * (1.0 / sigma - 1.0);
        if inset.is_nan() || inset <= COMPENSATION_FLOOR_MM {
            return Some(hole);
        }
        let shrunk = Region::from_polygon(&hole).offset(-inset, Join::default());
        // A narrow limb can pinch off: one hole stays one hole, its largest piece.
        let ring = shrunk.parts.into_iter().map(|part| part.outer).max_by(|a, b| a.area().total_cmp(&b.area()))?;
        let mut closed = ring.points().to_vec();
        closed.push(closed[0]);
        let mut simple = simplify_polyline(&closed, crate::pattern::SIMPLIFY_MM);
        simple.pop();
        let ring = Polygon::new(simple).ok().filter(Polygon::is_simple).unwrap_or(ring);
        // A crumb smaller than a bridge square is no printable hole.
        (ring.area() >= self.options.bridge_mm * self.options.bridge_mm).then_some(ring)
    }

    fn accepts(&self, hole: &Polygon) -> bool {
        let m = self.options.margin_mm;
        let ring: Vec<Point> = hole.points().to_vec();
        ring.iter().all(|&p| self.faithful(p))
            && ring.iter().all(|&p| DIRECTIONS.iter().all(|&d| self.faithful(p + d * m)))
            && self.faithful(hole.centroid())
            && self.outline.as_ref().is_none_or(|o| o.clear(hole, m))
    }

    /// Whether a hole is (also) refused for coming within the margin of the map's outline.
    fn near_outline(&self, hole: &Polygon) -> bool {
        let m = self.options.margin_mm;
        self.outline.as_ref().is_some_and(|o| !o.clear(hole, m))
            || hole
                .points()
                .iter()
                .any(|&p| DIRECTIONS.iter().any(|&d| self.locator.locate(self.wrap(p + d * m), 1e-9).is_none()))
    }

    fn choose(&self, pattern: &PeriodicPattern, edit: &dyn Fn(Polygon) -> Option<Polygon>) -> HoleChoice {
        let bbox = BoundingBox::from_points(&self.surface.uv.iter().map(|p| Point::from_array(*p)).collect::<Vec<_>>());
        let mut accepted = Vec::new();
        let (mut unique, mut dropped, mut dropped_at_boundary, mut clipped) = (0, 0, 0, 0);
        for hole in pattern.instances_within(bbox) {
            let c = hole.centroid();
            let counted = match self.surface.u_period {
                Some(period) => (0.0..period).contains(&c.x),
                None => true,
            };
            let in_period = |p: &Polygon| match self.surface.u_period {
                Some(period) => (0.0..period).contains(&p.centroid().x),
                None => true,
            };
            if let Some(kept) = self.accepts(&hole).then(|| self.compensated(hole.clone())).flatten().and_then(edit) {
                unique += usize::from(counted);
                accepted.push(kept);
                continue;
            }
            let pieces = self.clipped(&hole, edit);
            if !pieces.is_empty() {
                let counted_pieces = pieces.iter().filter(|p| in_period(p)).count();
                clipped += counted_pieces;
                unique += counted_pieces;
                accepted.extend(pieces);
            } else if counted && self.locator.locate(self.wrap(c), 1e-9).is_some() {
                dropped += 1;
                dropped_at_boundary += usize::from(self.near_outline(&hole));
            }
        }
        HoleChoice { accepted, unique, dropped, dropped_at_boundary, clipped }
    }
}

/// The holes of `pattern` that [`cut`] would cut, without cutting: for choosing a scale by tile count.
pub fn choose_holes(surface: &MappedSurface, pattern: &PeriodicPattern, options: &CutOptions) -> HoleChoice {
    Judge::new(surface, options).choose(pattern, &Some)
}

/// Faces of the map where holes may go, and their total area in the plane.
pub fn faithful_area(surface: &MappedSurface, options: &CutOptions) -> f64 {
    surface
        .stretch()
        .iter()
        .enumerate()
        .filter(|(_, s)| s.sigma_min >= options.min_stretch && s.sigma_max <= options.max_anisotropy * s.sigma_min)
        .map(|(t, _)| surface.uv_signed_area(t))
        .sum()
}

/// Subtracts the holes, re-triangulates and maps back to 3D.
pub fn cut(surface: &MappedSurface, pattern: &PeriodicPattern, options: &CutOptions) -> Result<CutSurface, ShellError> {
    cut_edited(surface, pattern, options, &Some)
}

/// [`cut()`] with every accepted hole passed through `edit` first (after the stretch compensation): the holes
/// are chosen as for `pattern`, then each may be changed or, on `None`, left solid. Used to widen single
/// connector copies ([`crate::widen::LocalWidening`]); `edit` must treat a hole and its copy one wrapping period
/// over alike.
pub fn cut_edited(
    surface: &MappedSurface,
    pattern: &PeriodicPattern,
    options: &CutOptions,
    edit: &dyn Fn(Polygon) -> Option<Polygon>,
) -> Result<CutSurface, ShellError> {
    surface.validate()?;
    if !(options.edge_mm.is_finite() && options.edge_mm > 0.0) {
        return Err(ShellError::Options(format!("edge_mm must be positive, got {}", options.edge_mm)));
    }
    let judge = Judge::new(surface, options).clipping()?;
    let choice = judge.choose(pattern, edit);
    let poles = collapsed_rows(surface);
    let outline = Region::from_even_odd(&boundary_rings(surface)?);
    // On a wrapping map the re-meshing's seam can be anywhere around: it goes where the holes cross it cleanly
    // (`seam_u`), and everything below works in the plane shifted by −seam_u so that the seam lines are u = 0 and
    // u = period. A hole edge running along the seam, or a vertex on it, would be cut into slivers narrower than
    // the boolean grid on one side and not on the other, and the two sides would not close.
    let seam_u = surface.u_period.map_or(0.0, |period| choose_seam(&choice.accepted, period));
    let shift = Point::new(-seam_u, 0.0);
    let mut domain = match surface.u_period {
        Some(period) => {
            let bounds = outline.bbox();
            let band = Polygon::new(vec![
                Point::new(0.0, bounds.min.y - 1.0),
                Point::new(period, bounds.min.y - 1.0),
                Point::new(period, bounds.max.y + 1.0),
                Point::new(0.0, bounds.max.y + 1.0),
            ])
            .map_err(|e| ShellError::Surface(format!("the map's band: {e}")))?;
            outline
                .union(&outline.translated(Point::new(period, 0.0)))
                .translated(shift)
                .intersection(&Region::from_polygon(&band))
        }
        None => outline,
    };
    if let (Some(period), false) = (surface.u_period, poles.is_empty()) {
        // The polar strips (between a pole's row and the next row of map points) are not cut or re-meshed: the
        // map degenerates there. They come back below as fans from one pole vertex.
        let strips: Vec<Polygon> = poles
            .iter()
            .filter_map(|pole| {
                let (lo, hi) = if pole.row_v < pole.next_v {
                    (pole.row_v - 1.0, pole.next_v)
                } else {
                    (pole.next_v, pole.row_v + 1.0)
                };
                Polygon::new(vec![
                    Point::new(-1.0, lo),
                    Point::new(period + 1.0, lo),
                    Point::new(period + 1.0, hi),
                    Point::new(-1.0, hi),
                ])
                .ok()
            })
            .collect();
        domain = domain.difference(&Region::union_of(&strips));
    }
    // One copy of each hole (centroid in [0, period)), repeated one period either way: the copies the shifted band
    // sees are exact translates of each other, so both seam lines cut them alike.
    let shifted: Vec<Polygon> = match surface.u_period {
        Some(period) => one_copy_each(&choice.accepted, period)
            .iter()
            .flat_map(|h| [-period, 0.0, period].map(|k| h.translated(shift + Point::new(k, 0.0))))
            .filter(|h| h.bbox().max.x > 0.0 && h.bbox().min.x < period)
            .collect(),
        None => choice.accepted.clone(),
    };
    let holes = Region::union_of(&shifted);
    let remaining = domain.difference(&holes);
    if remaining.is_empty() {
        return Err(ShellError::Pattern("the holes cover the whole surface".into()));
    }
    let mut rings: Vec<Vec<Point>> = remaining.rings().map(|r| drop_close_points(r.points())).collect();
    rings.retain(|r| r.len() >= 3);
    if let Some(period) = surface.u_period {
        match_seams(&mut rings, period);
    }
    // The boolean drops collinear points, so a chart seam that is straight in the plane (a band's join row) loses
    // the map's vertices along it, and its re-triangulated edges would cut the corners of the 3D polygon that the
    // other chart follows: put them back, so both sides of the seam lie on the same 3D edges.
    let seam_points = seam_vertices(surface, shift);
    let rings: Vec<Vec<Point>> =
        rings.iter().map(|r| drop_close_points(&with_points_on_edges(r, &seam_points))).collect();
    let rings: Vec<Vec<Point>> = rings.iter().map(|r| densify(r, options.edge_mm, surface.u_period)).collect();
    let (points, mut triangles) = triangulate(&rings, options.edge_mm, |p| remaining.contains(p))?;
    let mut points = points;
    if let Some(period) = surface.u_period {
        close_seam(&mut points, &mut triangles, period);
    }
    let mut vertices = Vec::with_capacity(points.len());
    for p in &points {
        // Both seam lines map to the same 3D points: wrapping is all it takes.
        let q = judge.wrap(*p - shift);
        // Slack for the boolean grid's rounding at the map's outline (a relative 1e-3 of a face is ~µm).
        let mapped = judge.locator.map(q, 1e-3).ok_or_else(|| {
            ShellError::Internal(format!("re-triangulated point ({:.4}, {:.4}) is off the surface map", p.x, p.y))
        })?;
        vertices.push(mapped);
    }
    for pole in &poles {
        close_pole(&points, &mut vertices, &mut triangles, pole);
    }
    let mut mesh = Mesh { vertices, triangles };
    // Seams of a wrapping map close here (poles were closed by fans above): the mapped copies agree
    // to rounding, far below any distance between distinct vertices of the re-triangulation (≥ the grid step).
    let scale = mesh.bounds().map_or(1.0, |b| b.size().max_element().max(1.0));
    mesh.clean(1e-9 * scale);
    if surface.u_period.is_none() {
        // A closed model's seam: both sides were re-triangulated on their own; close it before anything else.
        crate::from_model::zip_seams(&mut mesh, surface);
    } else {
        // The same for the joins between a surface of revolution's caps and its band.
        crate::from_model::zip_chart_seams(&mut mesh, surface);
    }
    let pinches = separate_pinches(&mut mesh);
    let holes_uv: Vec<Polygon> = match surface.u_period {
        Some(period) => one_copy_each(&choice.accepted, period),
        None => choice.accepted.clone(),
    };
    let boundary_loops = boundary_loop_count(&mesh);
    Ok(CutSurface {
        mesh,
        holes_cut: choice.unique,
        holes_dropped: choice.dropped,
        holes_dropped_at_boundary: choice.dropped_at_boundary,
        holes_clipped: choice.clipped,
        holes_uv,
        boundary_loops,
        pinches,
    })
}

/// The holes of a wrapping map whose centroid is in `[0, period)`: each hole once.
fn one_copy_each(holes: &[Polygon], period: f64) -> Vec<Polygon> {
    holes.iter().filter(|h| (0.0..period).contains(&h.centroid().x)).cloned().collect()
}

/// Where a hole's ring may come to the seam line at the closest (mm), and the smallest sine of the angle at which
/// its edges may cross it: enough for the seam's matching tolerances ([`SEAM_MERGE_MM`], [`MIN_SEGMENT_MM`]) to see
/// one clean crossing on each side.
const SEAM_VERTEX_CLEARANCE_MM: f64 = 0.1;
const SEAM_MIN_CROSSING_SINE: f64 = 0.3;
/// Seam positions tried around a wrapping map.
const SEAM_CANDIDATES: usize = 180;

/// The u of the re-meshing seam on a wrapping map of `period`: of evenly spaced candidates, the one where the
/// holes' rings keep their vertices farthest from the seam line and cross it most steeply (relative to
/// [`SEAM_VERTEX_CLEARANCE_MM`] and [`SEAM_MIN_CROSSING_SINE`]); the first that meets both, else the best.
fn choose_seam(holes: &[Polygon], period: f64) -> f64 {
    let score = |t: f64| {
        // Distance from u to the nearest seam line t + k·period, signed by side.
        let side = |x: f64| {
            let d = (x - t).rem_euclid(period);
            if d > 0.5 * period { d - period } else { d }
        };
        let mut worst = f64::INFINITY;
        for hole in holes {
            for (a, b) in hole.edges() {
                let (da, db) = (side(a.x), side(b.x));
                worst = worst.min(da.abs() / SEAM_VERTEX_CLEARANCE_MM);
                // An edge crossing a seam line (not the half-period line between two of them).
                if da.signum() != db.signum() && (da - db).abs() < 0.5 * period {
                    let sine = (b.x - a.x).abs() / a.distance(b).max(f64::MIN_POSITIVE);
                    worst = worst.min(sine / SEAM_MIN_CROSSING_SINE);
                }
            }
        }
        worst
    };
    let mut best = (f64::NEG_INFINITY, 0.0);
    for k in 0..SEAM_CANDIDATES {
        let t = period * k as f64 / SEAM_CANDIDATES as f64;
        let s = score(t);
        if s >= 1.0 {
            return t;
        }
        if s > best.0 {
            best = (s, t);
        }
    }
    best.1
}

/// A row of map points that is one point in 3D (a pole of a surface of revolution), with the v of the next row.
#[derive(Debug, Clone, Copy)]
struct Pole {
    row_v: f64,
    next_v: f64,
    point: Vec3,
}

/// Boundary rows of the map whose edges have no length in 3D (a sphere's poles, a bowl's bottom): on a wrapping
/// map these are horizontal rows of the plane.
fn collapsed_rows(surface: &MappedSurface) -> Vec<Pole> {
    if surface.u_period.is_none() {
        return Vec::new();
    }
    let scale = surface.mesh.bounds().map_or(1.0, |b| b.size().max_element().max(1.0));
    let mut directed: HashSet<(u32, u32)> = HashSet::new();
    for t in &surface.mesh.triangles {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    let mut poles: Vec<Pole> = Vec::new();
    // In the triangles' order, not the set's: the poles' order is the order their fans are added to the mesh.
    for (a, b) in surface.mesh.triangles.iter().flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]) {
        let (pa, pb) = (surface.mesh.vertices[a as usize], surface.mesh.vertices[b as usize]);
        if directed.contains(&(b, a)) || pa.distance(pb) > 1e-9 * scale {
            continue;
        }
        let (va, vb) = (surface.uv[a as usize][1], surface.uv[b as usize][1]);
        if (va - vb).abs() > 1e-9 * scale || poles.iter().any(|p| (p.row_v - va).abs() < 1e-9 * scale) {
            continue;
        }
        // The nearest other row, on the side the surface is.
        let next_v = surface
            .uv
            .iter()
            .map(|p| p[1])
            .filter(|v| (v - va).abs() > 1e-6 * scale)
            .min_by(|x, y| (x - va).abs().total_cmp(&(y - va).abs()))
            .unwrap_or(va);
        poles.push(Pole { row_v: va, next_v, point: pa });
    }
    poles
}

/// Closes the open row left at a pole's next row by a fan from one new vertex at the pole.
fn close_pole(points: &[Point], vertices: &mut Vec<Vec3>, triangles: &mut Vec<[u32; 3]>, pole: &Pole) {
    let mut directed: HashSet<(u32, u32)> = HashSet::new();
    for t in triangles.iter() {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    let near = |v: u32| points.get(v as usize).is_some_and(|p| (p.y - pole.next_v).abs() < 1e-3);
    let mut open: Vec<(u32, u32)> =
        directed.iter().copied().filter(|&(a, b)| !directed.contains(&(b, a)) && near(a) && near(b)).collect();
    if open.is_empty() {
        return;
    }
    open.sort_unstable();
    let apex = vertices.len() as u32;
    vertices.push(pole.point);
    for (a, b) in open {
        triangles.push([b, a, apex]);
    }
}

fn root(fan: &mut [usize], i: usize) -> usize {
    let mut r = i;
    while fan[r] != r {
        r = fan[r];
    }
    let mut j = i;
    while fan[j] != r {
        let next = fan[j];
        fan[j] = r;
        j = next;
    }
    r
}

/// The map's outline: its boundary edges chained into rings.
fn boundary_rings(surface: &MappedSurface) -> Result<Vec<Polygon>, ShellError> {
    let mut next: HashMap<u32, u32> = HashMap::new();
    let mut directed: HashSet<(u32, u32)> = HashSet::new();
    for t in &surface.mesh.triangles {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) && next.insert(a, b).is_some() {
            return Err(ShellError::Surface(format!("the map's boundary passes twice through vertex {a}")));
        }
    }
    let mut rings = Vec::new();
    let mut seen = HashSet::new();
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    for start in starts {
        if seen.contains(&start) {
            continue;
        }
        let mut ring = Vec::new();
        let mut v = start;
        while seen.insert(v) {
            ring.push(Point::from_array(surface.uv[v as usize]));
            v = *next.get(&v).ok_or_else(|| ShellError::Surface(format!("the map's boundary stops at vertex {v}")))?;
        }
        if let Ok(p) = Polygon::new(ring) {
            rings.push(p);
        }
    }
    if rings.is_empty() {
        return Err(ShellError::Surface("the map has no boundary: a closed surface must be cut open first".into()));
    }
    Ok(rings)
}

fn drop_close_points(ring: &[Point]) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::with_capacity(ring.len());
    for &p in ring {
        if out.last().is_none_or(|q| q.distance(p) >= MIN_SEGMENT_MM) {
            out.push(p);
        }
    }
    while out.len() > 1 && out[0].distance(out[out.len() - 1]) < MIN_SEGMENT_MM {
        out.pop();
    }
    out
}

/// Makes the points on `u = 0` and on `u = period` the same set of v values, so the seam closes vertex to vertex.
fn match_seams(rings: &mut [Vec<Point>], period: f64) {
    let mut seam_v: Vec<f64> = Vec::new();
    for p in rings.iter_mut().flatten() {
        if p.x.abs() < SEAM_SNAP_MM {
            p.x = 0.0;
            seam_v.push(p.y);
        } else if (p.x - period).abs() < SEAM_SNAP_MM {
            p.x = period;
            seam_v.push(p.y);
        }
    }
    seam_v.sort_by(f64::total_cmp);
    let mut merged: Vec<f64> = Vec::new();
    for v in seam_v {
        if merged.last().is_none_or(|&m| v - m > SEAM_MERGE_MM) {
            merged.push(v);
        }
    }
    let snap = |v: f64| {
        let i = merged.partition_point(|&m| m < v);
        [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|k| merged.get(k))
            .copied()
            .min_by(|a, b| (a - v).abs().total_cmp(&(b - v).abs()))
            .unwrap_or(v)
    };
    for ring in rings.iter_mut() {
        for p in ring.iter_mut() {
            if p.x == 0.0 || p.x == period {
                p.y = snap(p.y);
            }
        }
        let mut out = Vec::with_capacity(ring.len());
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            out.push(a);
            if a.x == b.x && (a.x == 0.0 || a.x == period) {
                let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
                let mut between: Vec<f64> = merged.iter().copied().filter(|&v| v > lo && v < hi).collect();
                if b.y < a.y {
                    between.reverse();
                }
                out.extend(between.into_iter().map(|v| Point::new(a.x, v)));
            }
        }
        out.dedup();
        *ring = out;
    }
}

/// A map's vertices on its seams (see [`MappedSurface::outline_edges`]), moved by `shift` and, on a wrapping map,
/// repeated a period either way, in a grid.
fn seam_vertices(surface: &MappedSurface, shift: Point) -> PointGrid {
    let (_, seams) = surface.outline_edges();
    let mut points: Vec<Point> =
        seams.iter().flat_map(|&(a, b)| [a, b]).map(|v| Point::from_array(surface.uv[v as usize])).collect();
    points.sort_by(|p, q| (p.x, p.y).partial_cmp(&(q.x, q.y)).unwrap_or(std::cmp::Ordering::Equal));
    points.dedup();
    let copies: &[f64] = if surface.u_period.is_some() { &[-1.0, 0.0, 1.0] } else { &[0.0] };
    let period = surface.u_period.unwrap_or(0.0);
    let all: Vec<Point> =
        points.iter().flat_map(|&p| copies.iter().map(move |&k| p + shift + Point::new(k * period, 0.0))).collect();
    PointGrid::new(all)
}

/// Points in a uniform grid, for finding those on a segment.
struct PointGrid {
    points: Vec<Point>,
    cell: f64,
    cells: HashMap<(i64, i64), Vec<u32>>,
}

/// A seam vertex this close to a ring edge (mm, in the plane) lies on it: the boolean grid moves points by far less.
const ON_EDGE_MM: f64 = 1e-3;

impl PointGrid {
    fn new(points: Vec<Point>) -> Self {
        let bbox = BoundingBox::from_points(&points);
        let cell = if points.is_empty() {
            1.0
        } else {
            (bbox.size().x * bbox.size().y / points.len() as f64).sqrt().max(1e-3) * 2.0
        };
        let mut grid = Self { points, cell, cells: HashMap::new() };
        for (i, p) in grid.points.iter().enumerate() {
            let k = grid.key(*p);
            grid.cells.entry(k).or_default().push(i as u32);
        }
        grid
    }

    fn key(&self, p: Point) -> (i64, i64) {
        ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64)
    }

    /// The points strictly inside segment `a`–`b` (within [`ON_EDGE_MM`]), ordered from `a`.
    fn on_segment(&self, a: Point, b: Point) -> Vec<Point> {
        if self.points.is_empty() {
            return Vec::new();
        }
        let (lo, hi) = (self.key(a.min(b) - Point::splat(ON_EDGE_MM)), self.key(a.max(b) + Point::splat(ON_EDGE_MM)));
        if (hi.0 - lo.0 + 1) * (hi.1 - lo.1 + 1) > 1_000_000 {
            return Vec::new();
        }
        let d = b - a;
        let length2 = d.length_squared();
        let mut found: Vec<(f64, Point)> = Vec::new();
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                for &i in self.cells.get(&(x, y)).map_or(&[][..], Vec::as_slice) {
                    let p = self.points[i as usize];
                    let t = (p - a).dot(d) / length2.max(f64::MIN_POSITIVE);
                    if t > 0.0
                        && t < 1.0
                        && p.distance(a + d * t) <= ON_EDGE_MM
                        && p.distance(a).min(p.distance(b)) > MIN_SEGMENT_MM
                    {
                        found.push((t, p));
                    }
                }
            }
        }
        found.sort_by(|x, y| x.0.total_cmp(&y.0));
        found.into_iter().map(|(_, p)| p).collect()
    }
}

/// `ring` with the points of `grid` that lie on its edges inserted.
fn with_points_on_edges(ring: &[Point], grid: &PointGrid) -> Vec<Point> {
    let n = ring.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        out.push(a);
        out.extend(grid.on_segment(a, b));
    }
    out
}

/// Splits every edge into pieces no longer than `edge`. Splits of seam edges depend only on their end points, so
/// the two sides of a seam get the same points.
fn densify(ring: &[Point], edge: f64, _period: Option<f64>) -> Vec<Point> {
    let n = ring.len();
    let mut out = Vec::with_capacity(n * 2);
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        out.push(a);
        let pieces = (a.distance(b) / edge).ceil() as usize;
        for k in 1..pieces {
            // Interpolate from the lower end so both directions of the same segment give identical points.
            let (lo, hi, t) = if (a.y, a.x) <= (b.y, b.x) {
                (a, b, k as f64 / pieces as f64)
            } else {
                (b, a, (pieces - k) as f64 / pieces as f64)
            };
            out.push(lo + (hi - lo) * t);
        }
    }
    out
}

/// Refined constrained Delaunay triangulation of the area inside `rings` (odd winding), triangles counter-clockwise.
///
/// Faces are kept by whether their centroid is `inside` the region, not by spade's outer-face flood fill: that fill
/// counts constraint crossings, and rings that touch at a point (a hole notching the seam next to another) can
/// leak it into the region and drop a whole patch of faces.
fn triangulate(
    rings: &[Vec<Point>],
    edge: f64,
    inside: impl Fn(Point) -> bool,
) -> Result<(Vec<Point>, Vec<[u32; 3]>), ShellError> {
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> = ConstrainedDelaunayTriangulation::new();
    let insert_error = |e: spade::InsertionError| ShellError::Internal(format!("triangulation: {e:?}"));
    let mut boundary_points = 0;
    for ring in rings {
        let handles: Vec<_> =
            ring.iter().map(|p| cdt.insert(Point2::new(p.x, p.y))).collect::<Result<_, _>>().map_err(insert_error)?;
        boundary_points += handles.len();
        for i in 0..handles.len() {
            let (a, b) = (handles[i], handles[(i + 1) % handles.len()]);
            if a != b {
                cdt.add_constraint_and_split(a, b, |v| v);
            }
        }
    }
    let max_area = 3f64.sqrt() / 4.0 * edge * edge;
    let area: f64 = rings.iter().map(|r| Polygon::from_points_unchecked(r.clone()).signed_area()).sum::<f64>().abs();
    let budget = boundary_points * 4 + (area / max_area * 4.0) as usize + 1000;
    let result = cdt.refine(
        RefinementParameters::new()
            .with_max_allowed_area(max_area)
            .with_angle_limit(AngleLimit::from_deg(20.0))
            .exclude_outer_faces(true)
            .with_max_additional_vertices(budget),
    );
    let _ = result;
    let points: Vec<Point> = cdt.vertices().map(|v| Point::new(v.position().x, v.position().y)).collect();
    let faces: Vec<[u32; 3]> = cdt.inner_faces().map(|f| f.vertices().map(|v| v.fix().index() as u32)).collect();
    // Region membership only changes across a constraint: faces joined by other edges are one patch, and a few
    // members of each patch say where the whole patch is (one point-in-region test per patch instead of per face,
    // which dominated the cut on a sphere's 160 holes). A patch whose samples disagree (a constraint that did not
    // go in) is tested face by face.
    let mut slot = vec![usize::MAX; cdt.num_all_faces()];
    for (i, f) in cdt.inner_faces().enumerate() {
        slot[f.fix().index()] = i;
    }
    let mut patch: Vec<usize> = (0..faces.len()).collect();
    for (i, f) in cdt.inner_faces().enumerate() {
        for e in f.adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                let (a, b) = (root(&mut patch, i), root(&mut patch, slot[g.fix().index()]));
                patch[a] = b;
            }
        }
    }
    let centroid = |t: &[u32; 3]| (points[t[0] as usize] + points[t[1] as usize] + points[t[2] as usize]) / 3.0;
    let mut members: HashMap<usize, Vec<usize>> = HashMap::new();
    for i in 0..faces.len() {
        members.entry(root(&mut patch, i)).or_default().push(i);
    }
    let mut keep = vec![false; faces.len()];
    for list in members.values() {
        let samples = [list[0], list[list.len() / 2], list[list.len() - 1]].map(|i| inside(centroid(&faces[i])));
        let uniform = samples.iter().all(|&s| s == samples[0]);
        for &i in list {
            keep[i] = if uniform { samples[0] } else { inside(centroid(&faces[i])) };
        }
    }
    let triangles = faces.into_iter().zip(keep).filter_map(|(t, k)| k.then_some(t)).collect();
    Ok((points, triangles))
}

/// Refinement splits seam edges on one side and not the other: split the other side's edges at the same v, so
/// both seam lines carry the same points. Splitting a boundary edge splits the one triangle on it.
fn close_seam(points: &mut Vec<Point>, triangles: &mut Vec<[u32; 3]>, period: f64) {
    let on = |p: Point, x: f64| p.x == x;
    for (from, to) in [(0.0, period), (period, 0.0)] {
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                directed.insert((tri[k], tri[(k + 1) % 3]), t);
            }
        }
        // Sorted: the map's order would decide which edge a split goes to, and so the triangles' order.
        let boundary_on = |x: f64, directed: &HashMap<(u32, u32), usize>| -> Vec<(u32, u32)> {
            let mut edges: Vec<(u32, u32)> = directed
                .keys()
                .copied()
                .filter(|&(a, b)| {
                    !directed.contains_key(&(b, a)) && on(points[a as usize], x) && on(points[b as usize], x)
                })
                .collect();
            edges.sort_unstable();
            edges
        };
        let source: HashSet<u64> = boundary_on(from, &directed)
            .iter()
            .flat_map(|&(a, b)| [a, b])
            .map(|v| points[v as usize].y.to_bits())
            .collect();
        let target_edges = boundary_on(to, &directed);
        let present: HashSet<u64> =
            target_edges.iter().flat_map(|&(a, b)| [a, b]).map(|v| points[v as usize].y.to_bits()).collect();
        let mut missing: Vec<f64> = source.difference(&present).map(|&bits| f64::from_bits(bits)).collect();
        missing.sort_by(f64::total_cmp);
        let mut edges = target_edges;
        for v in missing {
            let Some(k) = edges.iter().position(|&(a, b)| {
                let (ya, yb) = (points[a as usize].y, points[b as usize].y);
                ya.min(yb) < v && v < ya.max(yb)
            }) else {
                continue;
            };
            let (a, b) = edges[k];
            let t = directed[&(a, b)];
            let tri = triangles[t];
            let c = tri[(tri.iter().position(|&x| x == a).expect("edge of its face") + 2) % 3];
            points.push(Point::new(to, v));
            let p = (points.len() - 1) as u32;
            triangles[t] = [a, p, c];
            triangles.push([p, b, c]);
            let new = triangles.len() - 1;
            directed.remove(&(a, b));
            directed.insert((a, p), t);
            directed.insert((p, c), t);
            directed.insert((p, b), new);
            directed.insert((b, c), new);
            directed.insert((c, p), new);
            edges[k] = (a, p);
            edges.push((p, b));
        }
    }
}

/// Boundary loops of a mesh (edges used once, chained).
pub fn boundary_loop_count(mesh: &Mesh) -> usize {
    let mut directed: HashSet<(u32, u32)> = HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    let open: Vec<(u32, u32)> = directed.iter().copied().filter(|&(a, b)| !directed.contains(&(b, a))).collect();
    // Union-find over the open edges' vertices.
    let mut parent: HashMap<u32, u32> = HashMap::new();
    for &(a, b) in &open {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent.insert(ra, rb);
        }
    }
    let vertices: Vec<u32> = parent.keys().copied().collect();
    vertices.into_iter().map(|v| find(&mut parent, v)).collect::<HashSet<_>>().len()
}

fn find(parent: &mut HashMap<u32, u32>, v: u32) -> u32 {
    let p = *parent.entry(v).or_insert(v);
    if p == v {
        return v;
    }
    let root = find(parent, p);
    parent.insert(v, root);
    root
}

/// 3D positions of the points of the plane that lie where holes may be cut (connector sites), on the surface, each
/// with its index in `points`.
pub fn map_points(surface: &MappedSurface, points: &[Point], options: &CutOptions) -> Vec<(usize, Vec3)> {
    let judge = Judge::new(surface, options);
    points
        .iter()
        .enumerate()
        .filter(|(_, p)| judge.faithful(**p))
        .filter_map(|(k, p)| Some((k, judge.locator.map(judge.wrap(*p), 1e-9)?)))
        .collect()
}

/// Whether each of `points` lies within `reach_mm` (in the plane) of the boundary of a hole the cut actually cut
/// (or inside one), counting each hole's copies a period either way on a wrapping map.
pub fn near_cut_holes(cut: &CutSurface, u_period: Option<f64>, points: &[Point], reach_mm: f64) -> Vec<bool> {
    let shifts: &[f64] = if u_period.is_some() { &[-1.0, 0.0, 1.0] } else { &[0.0] };
    let period = u_period.unwrap_or(0.0);
    let holes: Vec<(Polygon, BoundingBox)> = cut
        .holes_uv
        .iter()
        .flat_map(|h| shifts.iter().map(move |&k| h.translated(Point::new(k * period, 0.0))))
        .map(|h| {
            let b = h.bbox();
            let grown = BoundingBox { min: b.min - Point::splat(reach_mm), max: b.max + Point::splat(reach_mm) };
            (h, grown)
        })
        .collect();
    points
        .iter()
        .map(|&p| {
            holes.iter().any(|(hole, grown)| {
                grown.contains(p)
                    && (hole.contains(p) || hole.edges().any(|(a, b)| point_segment_distance(p, a, b) <= reach_mm))
            })
        })
        .collect()
}

/// The distance between two disjoint polygons' outlines (0 if their edges cross).
fn polygon_distance(a: &Polygon, b: &Polygon) -> f64 {
    let mut best = f64::INFINITY;
    for (p, q) in a.edges() {
        for (r, t) in b.edges() {
            best = best.min(segment_distance(p, q, r, t));
        }
    }
    best
}
