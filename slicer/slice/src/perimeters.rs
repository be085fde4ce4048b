//! Perimeter loops by inward offsets, and gap fill where the next loop does not fit.
//!
//! Loop `i` runs at `s/2 + i s` from the outline (`s` the line spacing). An
//! area narrower than one spacing cannot take a loop; such parts, and the
//! parts of a loop's band too thin for a loop on each side, become gap fill:
//! one variable-width line along their middle, as wide as the gap is, so a
//! 1.2 mm wall prints solid with a 0.4 mm nozzle without double extrusion.
use dualtile_geom::{Join, Point, Polygon, PolygonWithHoles, Region};

use crate::outline::{lean, offset};

/// One closed perimeter.
#[derive(Debug, Clone)]
pub struct Loop {
    pub ring: Polygon,
    /// 0 is the outermost (external) perimeter.
    pub depth: usize,
}

/// A gap-fill line: an open or closed path and the spacing-equivalent width it must fill.
#[derive(Debug, Clone)]
pub struct GapLine {
    pub points: Vec<Point>,
    pub closed: bool,
    pub spacing_mm: f64,
}

/// The perimeters of one island and what is left inside them.
#[derive(Debug, Clone, Default)]
pub struct Perimeters {
    pub loops: Vec<Loop>,
    pub gaps: Vec<GapLine>,
    /// The area inside the innermost loops, for infill.
    pub inner: Region,
}

/// Offsets use mitred corners kept within this of the true offset, so the
/// loops follow sharp model corners instead of rounding them off.
const JOIN: Join = Join::Miter { min_angle_rad: 0.3 };

/// Perimeters of `island`: `count` loops at spacing `s`.
pub fn perimeters(island: &Region, count: u32, s: f64) -> Perimeters {
    let mut out = Perimeters::default();
    let mut area = lean(island);
    let mut gap = Region::empty();
    for depth in 0..count as usize {
        if area.is_empty() {
            break;
        }
        let centre = offset(&area, -s / 2.0, JOIN);
        // Where the centre region is thinner than one spacing, a loop round it
        // would lay two lines closer than s: leave such parts to gap fill.
        // `core` is also the next loop's area: shrinking the opened centre
        // again gives back `core` (erosion after opening is the erosion).
        let core = offset(&centre, -s / 2.0, JOIN);
        let wide = offset(&core, s / 2.0, JOIN).intersection(&centre);
        for ring in wide.rings() {
            out.loops.push(Loop { ring: ring.clone(), depth });
        }
        let covered = offset(&wide, s / 2.0, JOIN);
        gap = gap.union(&area.difference(&covered));
        area = core;
    }
    out.gaps = gap_lines(&gap, s);
    out.inner = area;
    out
}

/// Centre lines of the thin parts of `gap`.
fn gap_lines(gap: &Region, s: f64) -> Vec<GapLine> {
    let mut lines = Vec::new();
    for part in &gap.parts {
        let area = part.area();
        let boundary: f64 = part.rings().map(Polygon::perimeter).sum();
        if boundary <= 0.0 {
            continue;
        }
        // A thin strip of length L and width g has area L g and boundary ≈ 2 L.
        let width = 2.0 * area / boundary;
        if width < 0.2 * s || area < 0.5 * s * s {
            continue;
        }
        let single = Region { parts: vec![part.clone()] };
        let core = offset(&single, -0.45 * width, Join::default());
        let mut paths: Vec<(Vec<Point>, bool)> = Vec::new();
        for piece in &core.parts {
            paths.push(centre_path(piece));
        }
        let total: f64 = paths.iter().map(|(p, closed)| path_length(p, *closed)).sum();
        if total <= 0.0 {
            continue;
        }
        // Extrude exactly the gap's area, spread over the centre lines.
        let spacing = (area / total).clamp(0.2 * s, 2.0 * s);
        for (points, closed) in paths {
            if points.len() >= 2 {
                lines.push(GapLine { points, closed, spacing_mm: spacing });
            }
        }
    }
    lines
}

/// A thin part shrunk to a sliver: a ring with holes is a closed band, whose
/// outer ring is the centre line; a sliver without holes is a doubled line,
/// of which one side between its two farthest points is the centre line.
fn centre_path(piece: &PolygonWithHoles) -> (Vec<Point>, bool) {
    let ring = piece.outer.points();
    if !piece.holes.is_empty() {
        return (ring.to_vec(), true);
    }
    let far = |from: Point| {
        ring.iter().enumerate().max_by(|a, b| a.1.distance(from).total_cmp(&b.1.distance(from))).map_or(0, |(i, _)| i)
    };
    let a = far(ring[0]);
    let b = far(ring[a]);
    let (lo, hi) = (a.min(b), a.max(b));
    (ring[lo..=hi].to_vec(), false)
}

pub fn path_length(points: &[Point], closed: bool) -> f64 {
    let open = dualtile_geom::polyline_length(points);
    if closed && points.len() > 2 { open + points[points.len() - 1].distance(points[0]) } else { open }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Region {
        Region::from_polygon(
            &Polygon::new(vec![Point::new(x0, y0), Point::new(x1, y0), Point::new(x1, y1), Point::new(x0, y1)])
                .unwrap(),
        )
    }

    fn extruded_area(p: &Perimeters, s: f64) -> f64 {
        let loops: f64 = p.loops.iter().map(|l| l.ring.perimeter() * s).sum();
        let gaps: f64 = p.gaps.iter().map(|g| path_length(&g.points, g.closed) * g.spacing_mm).sum();
        loops + gaps
    }

    #[test]
    fn a_square_gets_its_loops_and_keeps_the_rest_for_infill() {
        let s = 0.4;
        let square = rect(0.0, 0.0, 20.0, 20.0);
        let p = perimeters(&square, 2, s);
        assert_eq!(p.loops.len(), 2);
        assert!((p.inner.area() - (20.0 - 4.0 * s).powi(2)).abs() < 1e-3);
        let total = extruded_area(&p, s) + p.inner.area();
        assert!((total - 400.0).abs() < 0.5, "{total}");
    }

    #[test]
    fn a_wall_of_1_2_mm_is_filled_without_gaps_or_double_lines() {
        // Ring wall 1.2 mm thick, spacing of a 0.45 mm line at 0.2 mm.
        let s = crate::spacing_for_width(0.45, 0.2);
        let wall = rect(0.0, 0.0, 30.0, 30.0).difference(&rect(1.2, 1.2, 28.8, 28.8));
        let p = perimeters(&wall, 2, s);
        assert!(p.inner.is_empty());
        assert!(!p.gaps.is_empty(), "the middle of the wall is gap-filled");
        let extruded = extruded_area(&p, s);
        let relative = (extruded - wall.area()) / wall.area();
        assert!(relative.abs() < 0.03, "extruded {extruded} vs wall {} ({relative})", wall.area());
        for g in &p.gaps {
            assert!(g.spacing_mm < 1.2 * s && g.spacing_mm > 0.5 * s, "{}", g.spacing_mm);
        }
    }

    #[test]
    fn a_wall_thinner_than_a_line_is_one_gap_line() {
        let s = 0.4;
        let fin = rect(0.0, 0.0, 20.0, 0.3);
        let p = perimeters(&fin, 2, s);
        assert!(p.loops.is_empty());
        assert_eq!(p.gaps.len(), 1);
        let extruded = extruded_area(&p, s);
        assert!((extruded - 6.0).abs() < 0.3, "{extruded}");
    }
}
