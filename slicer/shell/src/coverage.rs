//! How much of the surface the pattern covers: shell.json's `uncut_area_fraction`.
//!
//! A point of the surface is *in the pattern* when a hole cut lies within half a pattern spacing of it in the map's
//! plane, the pattern spacing `s` being the side of the square each hollow tile has to itself
//! (`sqrt(lattice cell area / hollow tiles per cell)`, in plane mm): a solid tile between cut holes is pattern,
//! not uncut material, and so is a connector. Points within `s / 2` of the map's rims and chart seams form the
//! *bands*, where holes are kept clear of the outline by design (a rim band half a tile wide, a seam band one tile
//! wide, half on each side). Everything else is *uncut*: a patch of plain wall at least a tile across, such as
//! the polar caps a single wrapping map leaves, or tiles dropped for the map's stretch.
//!
//! `uncut_area_fraction` = (3D area of the surface's faces whose centroid is uncut) / (3D area of the surface),
//! measured on the map's own faces before the cut. The plane is where the pattern is laid, so "a tile" means a
//! tile as laid; where the map shrinks the plane the same reach is shorter on the surface.
use std::collections::HashMap;

use dualtile_geom::{Point, Polygon, point_segment_distance};
use serde::Serialize;

use crate::surface::MappedSurface;

/// How far from a hole cut (in pattern spacings, in the plane) a point still belongs to the pattern, and how wide
/// the bands along rims and seams are.
pub const COVERAGE_REACH_SPACINGS: f64 = 0.5;

/// shell.json's coverage figures.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Coverage {
    /// Share of the surface area that is neither within reach of a hole cut nor in a rim or seam band.
    pub uncut_area_fraction: f64,
    /// Share of the surface area in the bands along rims and chart or model seams (not counted as uncut).
    pub band_area_fraction: f64,
    /// The pattern spacing `s` in the plane (mm); reach and band width are `s / 2`.
    pub pattern_spacing_mm: f64,
}

/// Coverage of `surface` by the holes cut (`holes_uv`, one copy each on a wrapping map) of a pattern whose spacing
/// in the plane is `spacing_mm` (see the module docs).
pub fn coverage(surface: &MappedSurface, holes_uv: &[Polygon], spacing_mm: f64) -> Coverage {
    let reach = COVERAGE_REACH_SPACINGS * spacing_mm;
    let period = surface.u_period;
    let shifts: &[f64] = if period.is_some() { &[-1.0, 0.0, 1.0] } else { &[0.0] };
    let mut holes = SegmentGrid::new(reach.max(1e-6));
    for hole in holes_uv {
        for &k in shifts {
            let h = hole.translated(Point::new(k * period.unwrap_or(0.0), 0.0));
            holes.add_polygon(h);
        }
    }
    let mut bands = SegmentGrid::new(reach.max(1e-6));
    let (rims, seams) = surface.outline_edges();
    let uv = |v: u32| Point::from_array(surface.uv[v as usize]);
    for (a, b) in rims.into_iter().chain(seams) {
        bands.add_segment(uv(a), uv(b));
    }
    let (mut total, mut band, mut uncut) = (0.0, 0.0, 0.0);
    for (t, tri) in surface.mesh.triangles.iter().enumerate() {
        let [p, q, r] = surface.mesh.triangle(t);
        let area = 0.5 * (q - p).cross(r - p).length();
        if area.is_nan() || area <= 0.0 {
            continue;
        }
        total += area;
        let c = (uv(tri[0]) + uv(tri[1]) + uv(tri[2])) / 3.0;
        if bands.within(c, reach) {
            band += area;
        } else if !(holes.within(c, reach) || holes.inside(c)) {
            uncut += area;
        }
    }
    let share = |a: f64| if total > 0.0 { a / total } else { 0.0 };
    Coverage { uncut_area_fraction: share(uncut), band_area_fraction: share(band), pattern_spacing_mm: spacing_mm }
}

/// Segments (and the polygons they came from) in a uniform grid of cells `cell` mm wide.
struct SegmentGrid {
    cell: f64,
    segments: Vec<(Point, Point)>,
    cells: HashMap<(i64, i64), Vec<u32>>,
    polygons: Vec<Polygon>,
    polygon_cells: HashMap<(i64, i64), Vec<u32>>,
}

impl SegmentGrid {
    fn new(cell: f64) -> Self {
        Self { cell, segments: Vec::new(), cells: HashMap::new(), polygons: Vec::new(), polygon_cells: HashMap::new() }
    }

    fn key(&self, p: Point) -> (i64, i64) {
        ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64)
    }

    fn add_segment(&mut self, a: Point, b: Point) {
        let index = self.segments.len() as u32;
        self.segments.push((a, b));
        let (lo, hi) = (self.key(a.min(b)), self.key(a.max(b)));
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                self.cells.entry((x, y)).or_default().push(index);
            }
        }
    }

    fn add_polygon(&mut self, polygon: Polygon) {
        for (a, b) in polygon.edges() {
            self.add_segment(a, b);
        }
        let index = self.polygons.len() as u32;
        let bbox = polygon.bbox();
        let (lo, hi) = (self.key(bbox.min), self.key(bbox.max));
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                self.polygon_cells.entry((x, y)).or_default().push(index);
            }
        }
        self.polygons.push(polygon);
    }

    /// Whether a segment comes within `reach` (at most one cell) of `p`.
    fn within(&self, p: Point, reach: f64) -> bool {
        let (x, y) = self.key(p);
        (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                self.cells.get(&(x + dx, y + dy)).is_some_and(|list| {
                    list.iter().any(|&i| {
                        let (a, b) = self.segments[i as usize];
                        point_segment_distance(p, a, b) <= reach
                    })
                })
            })
        })
    }

    fn inside(&self, p: Point) -> bool {
        self.polygon_cells
            .get(&self.key(p))
            .is_some_and(|list| list.iter().any(|&i| self.polygons[i as usize].contains(p)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Primitive;

    fn square(x: f64, y: f64, side: f64) -> Polygon {
        Polygon::new(vec![
            Point::new(x, y),
            Point::new(x + side, y),
            Point::new(x + side, y + side),
            Point::new(x, y + side),
        ])
        .unwrap()
    }

    /// Square holes, one per 10 mm cell (25 cells around), over the rows of a cylinder's map with `v` in `rows`.
    fn grid_holes(period: f64, rows: std::ops::Range<f64>) -> Vec<Polygon> {
        let mut holes = Vec::new();
        let (su, sv) = (period / 25.0, 10.0);
        let mut v = rows.start;
        while v + sv <= rows.end + 1e-9 {
            for k in 0..25 {
                holes.push(square(f64::from(k) * su + 0.2 * su, v + 0.2 * sv, 0.6 * sv));
            }
            v += sv;
        }
        holes
    }

    #[test]
    fn a_cylinder_holed_all_over_is_covered_and_half_holed_is_half_uncut() {
        // An isometric map: 40 mm radius, 60 mm high, u in [0, 2π·40), v in [0, 60].
        let surface = Primitive::Cylinder { diameter: 80.0, height: 60.0 }.surface(2.0);
        let period = surface.u_period.unwrap();
        let spacing = 10.0;
        let all = coverage(&surface, &grid_holes(period, 0.0..60.0), spacing);
        assert!(all.uncut_area_fraction < 0.01, "{all:?}");
        // The bands: half a spacing along each rim.
        let bands = 2.0 * 0.5 * spacing / 60.0;
        assert!((all.band_area_fraction - bands).abs() < 0.02, "{all:?} against {bands}");
        // Holes on the lower half only (the last row's tops at v = 28): from there plus the reach up to the rim band
        // is uncut.
        let half = coverage(&surface, &grid_holes(period, 0.0..30.0), spacing);
        let expected = ((60.0 - 0.5 * spacing) - (28.0 + 0.5 * spacing)) / 60.0;
        assert!((half.uncut_area_fraction - expected).abs() < 0.01, "{half:?} against {expected}");
        let none = coverage(&surface, &[], spacing);
        assert!((none.uncut_area_fraction + none.band_area_fraction - 1.0).abs() < 1e-9, "{none:?}");
    }

    #[test]
    fn a_hole_across_the_wrap_covers_both_sides_of_it() {
        let surface = Primitive::Cylinder { diameter: 80.0, height: 60.0 }.surface(2.0);
        let period = surface.u_period.unwrap();
        // One hole whose copy one period over reaches across u = 0: only a wrap-aware measure sees it there.
        let hole = square(period - 3.0, 27.0, 6.0);
        let c = coverage(&surface, &[hole], 20.0);
        let alone = coverage(&surface, &[square(period * 0.5 - 3.0, 27.0, 6.0)], 20.0);
        assert!((c.uncut_area_fraction - alone.uncut_area_fraction).abs() < 0.005, "{c:?} vs {alone:?}");
    }
}
