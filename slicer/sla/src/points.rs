//! Where the part needs support: overhangs and new islands, layer by layer.
//!
//! Layer i is supported by layer i−1 grown by the self-supporting overhang
//! (`layer height / tan(critical angle)`) and by the support points already
//! placed below it, each of which holds a disk of radius `max_spacing / 2`
//! around it. What is left of layer i needs new points: a shallow surface thus
//! gets points about `max_spacing` apart, and every island that starts in
//! mid-air gets at least one point inside it.
use dualtile_geom::{BoundingBox, Join, Point, Polygon, PolygonWithHoles, Region};

/// A place under the part where a support tip touches it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportPoint {
    pub x: f64,
    pub y: f64,
    /// The layer whose underside the tip touches.
    pub layer: usize,
    /// True when the point holds an island that starts in mid-air.
    pub island: bool,
}

impl SupportPoint {
    pub fn xy(&self) -> Point {
        Point::new(self.x, self.y)
    }
}

/// Inputs of the point search, in mm.
#[derive(Debug, Clone, Copy)]
pub struct PointRules {
    /// Overhang a layer may have over the one below without support.
    pub self_support_mm: f64,
    /// Radius of the area one point holds.
    pub cover_radius_mm: f64,
    /// Leftover overhang smaller than this is ignored (islands never are).
    pub min_area_mm2: f64,
    pub layer_height_mm: f64,
    /// The first layer that may get points (the layers below are the pad or
    /// sit on the platform).
    pub first_layer: usize,
}

/// Support points for `layers` (part regions, bottom first).
pub fn support_points(layers: &[Region], rules: &PointRules) -> Vec<SupportPoint> {
    let mut points: Vec<SupportPoint> = Vec::new();
    let empty = Region::empty();
    for (i, layer) in layers.iter().enumerate().skip(rules.first_layer) {
        if layer.is_empty() {
            continue;
        }
        let below = if i == 0 { &empty } else { &layers[i - 1] };
        let held_by_layer = below.offset(rules.self_support_mm, Join::Miter { min_angle_rad: 0.5 });
        let mut unsupported = layer.difference(&held_by_layer);
        if unsupported.is_empty() {
            continue;
        }
        let bbox = unsupported.bbox().expanded(rules.cover_radius_mm);
        // A point holds the surface it touches, and a surface needing support
        // is flatter than the critical angle (≤ 45° by default): one that climbed
        // more than the cover radius since has left the point's disk.
        let recent = (rules.cover_radius_mm / rules.layer_height_mm).ceil() as usize;
        let near: Vec<Point> =
            points.iter().filter(|p| p.layer + recent >= i && bbox.contains(p.xy())).map(SupportPoint::xy).collect();
        if !near.is_empty() {
            unsupported = unsupported.difference(&disks(&near, rules.cover_radius_mm));
        }
        let mut new_points = Vec::new();
        for part in &layer.parts {
            // A part touching nothing below is an island: it must get a point.
            let alone = Region { parts: vec![part.clone()] };
            if below.intersection(&alone).is_empty() && !near.iter().any(|p| part.contains(*p)) {
                new_points.push(interior_point(part));
            }
        }
        let islands = new_points.len();
        place_points(&unsupported, rules, &mut new_points);
        points.extend(new_points.into_iter().enumerate().map(|(k, p)| SupportPoint {
            x: p.x,
            y: p.y,
            layer: i,
            island: k < islands,
        }));
    }
    points
}

/// Greedy cover of `unsupported`: candidates along every boundary (nudged
/// inside) and on a grid, kept when farther than the cover radius from the
/// points already chosen; repeated on what is still left.
fn place_points(unsupported: &Region, rules: &PointRules, chosen: &mut Vec<Point>) {
    let r = rules.cover_radius_mm;
    let mut left = if chosen.is_empty() { unsupported.clone() } else { unsupported.difference(&disks(chosen, r)) };
    for _round in 0..4 {
        left.parts.retain(|p| p.area() >= rules.min_area_mm2);
        if left.is_empty() {
            return;
        }
        let before = chosen.len();
        for part in &left.parts {
            let mut candidates = boundary_candidates(&part.outer, r, part);
            candidates.extend(grid_candidates(part, r * std::f64::consts::SQRT_2));
            if candidates.is_empty() {
                candidates.push(interior_point(part));
            }
            for c in candidates {
                if chosen.iter().all(|q| q.distance(c) >= r) {
                    chosen.push(c);
                }
            }
        }
        if chosen.len() == before {
            // Every candidate is already near a point: force one per part.
            chosen.extend(left.parts.iter().map(interior_point));
        }
        left = left.difference(&disks(&chosen[before..], r));
    }
}

fn boundary_candidates(ring: &Polygon, spacing: f64, part: &PolygonWithHoles) -> Vec<Point> {
    let mut out = Vec::new();
    let mut carried = spacing / 2.0;
    let inward_sign = if ring.is_ccw() { 1.0 } else { -1.0 };
    for (a, b) in ring.edges() {
        let len = a.distance(b);
        if len <= 0.0 {
            continue;
        }
        let dir = (b - a) / len;
        let normal = Point::new(-dir.y, dir.x) * inward_sign;
        let mut s = carried;
        while s < len {
            let on = a + dir * s;
            // The deepest nudge that stays inside (slivers can be very thin).
            for depth in [spacing / 4.0, spacing / 16.0, spacing / 64.0, 1e-3] {
                let p = on + normal * depth;
                if part.contains(p) {
                    out.push(p);
                    break;
                }
            }
            s += spacing;
        }
        carried = s - len;
    }
    out
}

fn grid_candidates(part: &PolygonWithHoles, step: f64) -> Vec<Point> {
    let b = part.outer.bbox();
    let mut out = Vec::new();
    let (i0, i1) = ((b.min.x / step).ceil() as i64, (b.max.x / step).floor() as i64);
    let (j0, j1) = ((b.min.y / step).ceil() as i64, (b.max.y / step).floor() as i64);
    for i in i0..=i1 {
        for j in j0..=j1 {
            let p = Point::new(i as f64 * step, j as f64 * step);
            if part.contains(p) {
                out.push(p);
            }
        }
    }
    out
}

/// A point inside a polygon with holes: the centroid if it is inside, else
/// the middle of the widest inside stretch of a horizontal line through it.
pub fn interior_point(part: &PolygonWithHoles) -> Point {
    let c = part.outer.centroid();
    if part.contains(c) {
        return c;
    }
    let b: BoundingBox = part.outer.bbox();
    for k in [0.5, 0.25, 0.75, 0.125, 0.875, 0.375, 0.625] {
        let y = b.min.y + k * (b.max.y - b.min.y);
        let mut xs: Vec<f64> = part
            .rings()
            .flat_map(Polygon::edges)
            .filter(|(a, b)| (a.y <= y) != (b.y <= y))
            .map(|(a, b)| a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x))
            .collect();
        xs.sort_by(f64::total_cmp);
        let best = xs.chunks_exact(2).max_by(|p, q| (p[1] - p[0]).total_cmp(&(q[1] - q[0])));
        if let Some(pair) = best {
            let p = Point::new(0.5 * (pair[0] + pair[1]), y);
            if part.contains(p) {
                return p;
            }
        }
    }
    part.outer.points()[0]
}

/// The union of disks (as 24-gons) around `centres`.
pub fn disks(centres: &[Point], radius: f64) -> Region {
    let polygons: Vec<Polygon> = centres.iter().map(|&c| disk(c, radius, 24)).collect();
    Region::union_of(&polygons)
}

/// A regular `n`-gon with circumradius `radius` (counter-clockwise).
pub fn disk(centre: Point, radius: f64, n: usize) -> Polygon {
    Polygon::from_points_unchecked(
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                centre + Point::new(a.cos(), a.sin()) * radius
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Region {
        Region::from_polygon(&Polygon::from_points_unchecked(vec![
            Point::new(x0, y0),
            Point::new(x1, y0),
            Point::new(x1, y1),
            Point::new(x0, y1),
        ]))
    }

    fn rules() -> PointRules {
        PointRules {
            self_support_mm: 0.05,
            cover_radius_mm: 1.5,
            min_area_mm2: 0.01,
            layer_height_mm: 0.05,
            first_layer: 0,
        }
    }

    #[test]
    fn a_floating_slab_gets_points_over_its_whole_underside() {
        let layers = vec![square(0.0, 0.0, 10.0, 6.0); 5];
        let pts = support_points(&layers, &rules());
        assert!(pts.iter().all(|p| p.layer == 0));
        // Every spot of the underside lies within the cover radius of a point.
        for i in 0..=20 {
            for j in 0..=12 {
                let q = Point::new(i as f64 * 0.5, j as f64 * 0.5);
                let d = pts.iter().map(|p| p.xy().distance(q)).fold(f64::INFINITY, f64::min);
                assert!(d <= 1.5 + 1e-6, "{q:?} is {d} from the nearest point");
            }
        }
        assert!(pts.len() < 60, "{} points for 60 mm²", pts.len());
    }

    #[test]
    fn points_far_below_do_not_hold_a_higher_overhang() {
        // Two slabs with one footprint, the upper one 5 mm above the lower.
        let mut layers = vec![square(0.0, 0.0, 10.0, 6.0); 5];
        layers.extend(vec![Region::empty(); 95]);
        layers.extend(vec![square(0.0, 0.0, 10.0, 6.0); 5]);
        let pts = support_points(&layers, &rules());
        let lower = pts.iter().filter(|p| p.layer == 0).count();
        let upper = pts.iter().filter(|p| p.layer == 100).count();
        assert!(lower > 0 && upper == lower, "{lower} points under the lower slab, {upper} under the upper");
    }

    #[test]
    fn a_straight_column_needs_only_its_first_layer() {
        let mut layers = vec![Region::empty(); 2];
        layers.extend(vec![square(0.0, 0.0, 2.0, 2.0); 10]);
        let pts = support_points(&layers, &rules());
        assert!(!pts.is_empty());
        assert!(pts.iter().all(|p| p.layer == 2));
    }

    #[test]
    fn an_island_starting_in_mid_air_gets_a_point_inside_it() {
        let mut layers = vec![square(0.0, 0.0, 2.0, 2.0); 4];
        // A second, separate part appears at layer 4 beside the column.
        for _ in 0..4 {
            layers.push(square(0.0, 0.0, 2.0, 2.0).union(&square(5.0, 0.0, 5.3, 0.3)));
        }
        let pts = support_points(&layers, &PointRules { first_layer: 1, ..rules() });
        let on_island: Vec<_> = pts.iter().filter(|p| p.layer == 4).collect();
        assert!(!on_island.is_empty());
        assert!(on_island.iter().any(|p| square(5.0, 0.0, 5.3, 0.3).contains(p.xy())));
    }

    #[test]
    fn interior_points_are_inside_even_for_a_ring() {
        let ring = square(0.0, 0.0, 10.0, 10.0).difference(&square(1.0, 1.0, 9.0, 9.0));
        let p = interior_point(&ring.parts[0]);
        assert!(ring.contains(p));
    }
}
