//! Connector widths per placed copy: the FEM loop widens only the connectors near over-stressed nodes, not every
//! lattice copy of their tiling vertex, so the holes are no longer strictly periodic.
//!
//! `dualtile_pattern::fabricate` widens a connector wider than the pattern's base width by a local cut confined to
//! a disc of [`dualtile_pattern::LOCAL_REACH_WIDTHS`] widths around it: inside the disc the hollow tile loses the
//! points within w/2 of the solid and within w of another hollow, which is exactly where the pattern fabricated
//! with *every* connector w wide differs from the base one. So a copy at plane point p widened to w is the same
//! edit on the placed holes: inside the disc, a hole keeps only what the uniform-w pattern keeps; outside it, the
//! hole is the base pattern's. Holes not within a disc are left exactly as they were (the same polygon), so an
//! unchanged hole re-meshes alike and the base shell's volume only grows next to the widened copies.
//!
//! Widths are in the plane, as the base pattern's are; the cut's stretch compensation
//! ([`crate::CutOptions::bridge_mm`]) is the base width's for every hole, so on a map that shrinks the plane a
//! widened copy is `w` times the local stretch on the surface (a cylinder or cone: exactly `w`).
use std::f64::consts::TAU;

use dualtile_geom::simplify::simplify_polyline;
use dualtile_geom::{BoundingBox, PeriodicPattern, Point, Polygon, Region};

/// The discs' chord error (mm): they only bound where the edit applies.
const DISC_ERROR_MM: f64 = 0.01;

/// Widened connector copies and, per width they use, the placed pattern fabricated with every connector that wide.
#[derive(Debug, Clone, Default)]
pub struct LocalWidening {
    /// Per distinct width (mm): the placed, simplified hollows at that uniform width.
    pub patterns: Vec<(f64, PeriodicPattern)>,
    /// Widened copies: their point in the map's plane and the index of their width in `patterns`.
    pub sites: Vec<(Point, usize)>,
    /// A wrapping map's period in u: a copy near u = 0 also edits the holes seen one period over.
    pub u_period: Option<f64>,
    /// Pieces smaller than a square of this side (the base connector width) are no printable hole.
    pub min_side_mm: f64,
}

impl LocalWidening {
    pub fn is_empty(&self) -> bool {
        self.sites.is_empty()
    }

    /// The hole with every widened copy near it applied: unchanged if none is near, `None` if nothing printable
    /// is left (the hole stays solid). A hole split by the edit keeps its largest piece, so one hole stays one.
    pub fn apply(&self, hole: Polygon) -> Option<Polygon> {
        let bbox = hole.bbox();
        let shifts: &[f64] = if self.u_period.is_some() { &[-1.0, 0.0, 1.0] } else { &[0.0] };
        let mut region: Option<Region> = None;
        for &(p, k) in &self.sites {
            let (w, pattern) = &self.patterns[k];
            let reach = dualtile_pattern::LOCAL_REACH_WIDTHS * w;
            for &s in shifts {
                let at = p + Point::new(s * self.u_period.unwrap_or(0.0), 0.0);
                if !bbox.expanded(reach).contains(at) {
                    continue;
                }
                let zone_box = BoundingBox { min: at - Point::splat(reach), max: at + Point::splat(reach) };
                let zone = Region::from_polygon(&disc(at, reach));
                let keep = Region::union_of(&pattern.instances_within(zone_box.expanded(1e-6)));
                let current = region.take().unwrap_or_else(|| Region::from_polygon(&hole));
                region = Some(current.difference(&zone.difference(&keep)));
            }
        }
        let Some(region) = region else { return Some(hole) };
        let ring = region.parts.into_iter().map(|part| part.outer).max_by(|a, b| a.area().total_cmp(&b.area()))?;
        let mut closed = ring.points().to_vec();
        closed.push(closed[0]);
        let mut simple = simplify_polyline(&closed, crate::pattern::SIMPLIFY_MM);
        simple.pop();
        let ring = Polygon::new(simple).ok().filter(Polygon::is_simple).unwrap_or(ring);
        (ring.area() >= self.min_side_mm * self.min_side_mm).then_some(ring)
    }
}

/// A regular polygon inscribed in the circle, its chords within [`DISC_ERROR_MM`] of it.
fn disc(centre: Point, radius: f64) -> Polygon {
    let ratio = (1.0 - DISC_ERROR_MM / radius).clamp(-1.0, 1.0);
    let n = ((TAU / (2.0 * ratio.acos())).ceil() as usize).clamp(16, 1024);
    Polygon::from_points_unchecked(
        (0..n).map(|i| centre + radius * Point::from_angle(TAU * i as f64 / n as f64)).collect(),
    )
}
