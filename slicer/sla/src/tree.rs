//! Support solids: pillars with tapered tips, cross braces and a base pad,
//! as analytic solids that are cut into regions per layer.
//!
//! A pillar is a vertical stack of frusta: a base cone on the pad (or a foot
//! cone on the model below), a cylindrical shaft and a tip cone narrowing to
//! the profile's tip diameter, pushed `penetration` into the part. The shaft
//! is routed straight down and checked against every part layer it passes:
//! where it would touch the part it lands on it instead, and a point whose
//! pillar can neither reach the pad nor land is dropped (and counted).
use dualtile_geom::{BoundingBox, Join, Point, Polygon, Region, point_segment_distance};
use glam::DVec3;
use rayon::prelude::*;

use crate::points::{SupportPoint, disk};

/// A vertical truncated cone (or cylinder) on the axis through (x, y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    pub x: f64,
    pub y: f64,
    pub z0: f64,
    pub r0: f64,
    pub z1: f64,
    pub r1: f64,
}

impl Frustum {
    pub fn radius_at(&self, z: f64) -> Option<f64> {
        (self.z0 <= z && z <= self.z1 && self.z1 > self.z0)
            .then(|| self.r0 + (self.r1 - self.r0) * (z - self.z0) / (self.z1 - self.z0))
    }
}

/// Where a pillar stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Foot {
    /// On the pad (or the platform when there is no pad).
    Pad,
    /// On the part, at this height (the top of the layer it lands on).
    Model { z: f64 },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Pillar {
    pub point: SupportPoint,
    pub foot: Foot,
    /// Bottom to top.
    pub solids: Vec<Frustum>,
    /// The cylindrical shaft's z-range, when there is one.
    pub shaft: Option<(f64, f64)>,
}

/// A straight rod between two pillar axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brace {
    pub a: DVec3,
    pub b: DVec3,
    pub radius: f64,
}

impl Brace {
    /// The rod's cross-section at height z: an ellipse around the axis point.
    fn section(&self, z: f64, segments: usize) -> Option<Polygon> {
        let (lo, hi) = if self.a.z <= self.b.z { (self.a, self.b) } else { (self.b, self.a) };
        if z < lo.z || z > hi.z || hi.z <= lo.z {
            return None;
        }
        let d = hi - lo;
        let c = lo + d * ((z - lo.z) / d.z);
        let horizontal = Point::new(d.x, d.y);
        let u = horizontal.try_normalize().unwrap_or(Point::X);
        let v = Point::new(-u.y, u.x);
        let major = self.radius * d.length() / d.z;
        Some(Polygon::from_points_unchecked(
            (0..segments)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / segments as f64;
                    Point::new(c.x, c.y) + u * (major * t.cos()) + v * (self.radius * t.sin())
                })
                .collect(),
        ))
    }
}

/// Dimensions the tree is built with, all in mm.
#[derive(Debug, Clone, Copy)]
pub struct TreeRules {
    pub layer_height: f64,
    pub tip_radius: f64,
    pub pillar_radius: f64,
    pub base_radius: f64,
    pub base_height: f64,
    pub tip_length: f64,
    pub penetration: f64,
    pub clearance: f64,
    pub brace_above: f64,
    pub brace_radius: f64,
    pub max_brace_length: f64,
    pub pad_thickness: f64,
    pub pad_margin: f64,
    /// Pillar bases closer than this share one pad.
    pub pad_merge: f64,
    /// Polygon sides of a cut pillar.
    pub segments: usize,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct SupportTree {
    pub pillars: Vec<Pillar>,
    pub braces: Vec<Brace>,
    /// Footprint of the pad, empty without one.
    pub pad: Region,
    pub pad_top_z: f64,
    /// Points whose pillar could not be routed without passing through the part.
    pub dropped_points: usize,
    /// Pillars taller than `brace_above` that found no neighbour to brace to.
    pub unbraced_tall_pillars: usize,
    segments: usize,
}

impl SupportTree {
    /// Every support solid cut at height z.
    pub fn slice(&self, z: f64) -> Region {
        let mut rings: Vec<Polygon> = Vec::new();
        for pillar in &self.pillars {
            for f in &pillar.solids {
                if let Some(r) = f.radius_at(z) {
                    rings.push(disk(Point::new(f.x, f.y), r, self.segments));
                }
            }
        }
        rings.extend(self.braces.iter().filter_map(|b| b.section(z, self.segments)));
        let solids = union_of_convex(rings);
        if z < self.pad_top_z && !self.pad.is_empty() { solids.union(&self.pad) } else { solids }
    }

    /// Footprint of everything, for fit checks and previews.
    pub fn bbox(&self) -> BoundingBox {
        let mut b = self.pad.bbox();
        for f in self.pillars.iter().flat_map(|p| &p.solids) {
            let r = f.r0.max(f.r1);
            b = b.including(Point::new(f.x - r, f.y - r)).including(Point::new(f.x + r, f.y + r));
        }
        b
    }
}

/// The union of convex rings: only rings whose boxes overlap go through the
/// boolean engine; lone ones are taken as they are. Most pillars stand apart,
/// so this is far cheaper than one big union and gives the same region.
pub fn union_of_convex(rings: Vec<Polygon>) -> Region {
    let boxes: Vec<BoundingBox> = rings.iter().map(Polygon::bbox).collect();
    let mut order: Vec<usize> = (0..rings.len()).collect();
    order.sort_by(|&a, &b| boxes[a].min.x.total_cmp(&boxes[b].min.x));
    let mut parent: Vec<usize> = (0..rings.len()).collect();
    let mut active: Vec<usize> = Vec::new();
    for &i in &order {
        active.retain(|&j| boxes[j].max.x >= boxes[i].min.x);
        for &j in &active {
            if boxes[i].overlaps(&boxes[j]) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a] = b;
            }
        }
        active.push(i);
    }
    let mut groups: std::collections::HashMap<usize, Vec<usize>> = std::collections::HashMap::new();
    for i in 0..rings.len() {
        let r = root(&mut parent, i);
        groups.entry(r).or_default().push(i);
    }
    let mut rings: Vec<Option<Polygon>> = rings.into_iter().map(Some).collect();
    let mut region = Region::empty();
    for members in groups.into_values() {
        let mut group: Vec<Polygon> = members.iter().filter_map(|&i| rings[i].take()).collect();
        if group.len() == 1 {
            let outer = group.remove(0).to_ccw();
            region.parts.push(dualtile_geom::PolygonWithHoles { outer, holes: Vec::new() });
        } else {
            region.parts.extend(Region::union_of(&group).parts);
        }
    }
    region
}

/// Union-find root with path halving.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Builds pillars for `points` under the part whose layer regions are `part`
/// (layer k spans [k·h, (k+1)·h] and is cut at its middle).
pub fn build_tree(points: &[SupportPoint], part: &[Region], rules: &TreeRules) -> SupportTree {
    let h = rules.layer_height;
    let pad_top = rules.pad_thickness;
    let index: Vec<EdgeBands> = part.par_iter().map(EdgeBands::new).collect();
    let mut tree = SupportTree { pad_top_z: pad_top, segments: rules.segments, ..SupportTree::default() };
    let routed: Vec<Option<Pillar>> = points.par_iter().map(|&point| route(point, &index, rules)).collect();
    for pillar in routed {
        match pillar {
            Some(pillar) => tree.pillars.push(pillar),
            None => tree.dropped_points += 1,
        }
    }
    brace(&mut tree, &index, rules);
    let bases: Vec<Point> =
        tree.pillars.iter().filter(|p| p.foot == Foot::Pad).map(|p| Point::new(p.point.x, p.point.y)).collect();
    if pad_top > 0.0 {
        let mut footprint = crate::points::disks(&bases, rules.base_radius);
        // A part standing on the pad (no elevation) rests on it too.
        let first_layer_on_pad = (pad_top / h).round() as usize;
        if let Some(bottom) = part.get(first_layer_on_pad) {
            footprint = footprint.union(bottom);
        }
        if !footprint.is_empty() {
            let g = rules.pad_merge / 2.0;
            tree.pad = footprint
                .offset(g, Join::Round { max_error_mm: 0.02 })
                .offset(rules.pad_margin - g, Join::Round { max_error_mm: 0.02 });
        }
    }
    tree
}

fn layer_mid(k: usize, h: f64) -> f64 {
    (k as f64 + 0.5) * h
}

/// A layer's boundary edges bucketed into horizontal bands, so "is the part
/// within r of p" and "is p inside" look at a few edges instead of all.
struct EdgeBands {
    bbox: BoundingBox,
    y0: f64,
    band: f64,
    bands: Vec<Vec<(Point, Point)>>,
}

impl EdgeBands {
    const BAND_MM: f64 = 1.0;

    fn new(region: &Region) -> Self {
        let bbox = region.bbox();
        if region.is_empty() {
            return Self { bbox, y0: 0.0, band: Self::BAND_MM, bands: Vec::new() };
        }
        let count = ((bbox.max.y - bbox.min.y) / Self::BAND_MM).floor() as usize + 1;
        let mut bands = vec![Vec::new(); count];
        for (a, b) in region.rings().flat_map(Polygon::edges) {
            let lo = ((a.y.min(b.y) - bbox.min.y) / Self::BAND_MM).floor() as usize;
            let hi = (((a.y.max(b.y) - bbox.min.y) / Self::BAND_MM).floor() as usize).min(count - 1);
            for band in &mut bands[lo.min(count - 1)..=hi] {
                band.push((a, b));
            }
        }
        Self { bbox, y0: bbox.min.y, band: Self::BAND_MM, bands }
    }

    fn band_of(&self, y: f64) -> usize {
        (((y - self.y0) / self.band).floor().max(0.0) as usize).min(self.bands.len().saturating_sub(1))
    }

    /// Whether the region comes within `limit` of p or contains it.
    fn within(&self, p: Point, limit: f64) -> bool {
        if self.bands.is_empty() || !self.bbox.expanded(limit).contains(p) {
            return false;
        }
        let (lo, hi) = (self.band_of(p.y - limit), self.band_of(p.y + limit));
        let near = self.bands[lo..=hi].iter().flatten().any(|&(a, b)| {
            (a.x.min(b.x) - limit <= p.x && p.x <= a.x.max(b.x) + limit)
                && (a.y.min(b.y) - limit <= p.y && p.y <= a.y.max(b.y) + limit)
                && point_segment_distance(p, a, b) < limit
        });
        near || self.contains(p)
    }

    /// Whether a boundary edge passes within `limit` of p.
    fn within_edges(&self, p: Point, limit: f64) -> bool {
        if self.bands.is_empty() {
            return false;
        }
        let (lo, hi) = (self.band_of(p.y - limit), self.band_of(p.y + limit));
        self.bands[lo..=hi].iter().flatten().any(|&(a, b)| point_segment_distance(p, a, b) < limit)
    }

    /// Even-odd crossing test on the edges of p's band (the region's rings
    /// never overlap, so parity is containment).
    fn contains(&self, p: Point) -> bool {
        if self.bands.is_empty() || !self.bbox.contains(p) {
            return false;
        }
        let crossings = self.bands[self.band_of(p.y)]
            .iter()
            .filter(|(a, b)| (a.y <= p.y) != (b.y <= p.y) && a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) > p.x)
            .count();
        crossings % 2 == 1
    }
}

fn route(point: SupportPoint, index: &[EdgeBands], r: &TreeRules) -> Option<Pillar> {
    let h = r.layer_height;
    let (x, y) = (point.x, point.y);
    let p = Point::new(x, y);
    let contact = point.layer as f64 * h;
    let top = contact + r.penetration;
    let shaft_top = contact - r.tip_length;
    let keep_off = r.pillar_radius + r.clearance;
    // The highest layer below the tip that the shaft would touch.
    let blocked =
        (0..point.layer).rev().filter(|&k| layer_mid(k, h) < shaft_top).find(|&k| index[k].within(p, keep_off));
    let frustum = |z0, r0, z1, r1| Frustum { x, y, z0, r0, z1, r1 };
    let Some(k) = blocked else {
        let base = r.pad_thickness;
        let base_top = base + r.base_height;
        if shaft_top <= base_top {
            // Too low for a shaft: one cone from the base to the tip.
            return Some(Pillar {
                point,
                foot: Foot::Pad,
                solids: vec![frustum(base, r.base_radius, top, r.tip_radius)],
                shaft: None,
            });
        }
        return Some(Pillar {
            point,
            foot: Foot::Pad,
            solids: vec![
                frustum(base, r.base_radius, base_top, r.pillar_radius),
                frustum(base_top, r.pillar_radius, shaft_top, r.pillar_radius),
                frustum(shaft_top, r.pillar_radius, top, r.tip_radius),
            ],
            shaft: Some((base_top, shaft_top)),
        });
    };
    // Land on the part: the first layer at or below the touch whose solid
    // holds the whole foot tip, no deeper than one tip length below it.
    let reach = (r.tip_length / h).ceil() as usize + 1;
    let landing = (k.saturating_sub(reach)..=k)
        .rev()
        .find(|&j| index[j].contains(p) && !index[j].within_edges(p, r.tip_radius))?;
    let foot_z = (landing + 1) as f64 * h;
    let bottom = foot_z - r.penetration;
    let foot = Foot::Model { z: foot_z };
    if shaft_top - foot_z < r.tip_length {
        // A short gap: one thin rod bridges it.
        return Some(Pillar {
            point,
            foot,
            solids: vec![frustum(bottom, r.tip_radius, top, r.tip_radius)],
            shaft: None,
        });
    }
    let shaft_bottom = foot_z + r.tip_length;
    Some(Pillar {
        point,
        foot,
        solids: vec![
            frustum(bottom, r.tip_radius, shaft_bottom, r.pillar_radius),
            frustum(shaft_bottom, r.pillar_radius, shaft_top, r.pillar_radius),
            frustum(shaft_top, r.pillar_radius, top, r.tip_radius),
        ],
        shaft: Some((shaft_bottom, shaft_top)),
    })
}

/// Zig-zag braces at 45° between each tall pillar and its nearest neighbour,
/// over the height their shafts share; a rod that would touch the part is left out.
fn brace(tree: &mut SupportTree, index: &[EdgeBands], r: &TreeRules) {
    let shafts: Vec<(usize, Point, (f64, f64))> = tree
        .pillars
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.shaft.map(|s| (i, Point::new(p.point.x, p.point.y), s)))
        .collect();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for &(i, at, (lo, hi)) in &shafts {
        if hi - lo <= r.brace_above {
            continue;
        }
        let nearest = shafts
            .iter()
            .filter(|&&(j, q, _)| {
                j != i && at.distance(q) <= r.max_brace_length && at.distance(q) > r.pillar_radius * 2.0
            })
            .min_by(|a, b| at.distance(a.1).total_cmp(&at.distance(b.1)));
        match nearest {
            Some(&(j, _, _)) => pairs.push((i.min(j), i.max(j))),
            None => tree.unbraced_tall_pillars += 1,
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let h = r.layer_height;
    for (i, j) in pairs {
        let (pa, pb) = (&tree.pillars[i], &tree.pillars[j]);
        let (Some((alo, ahi)), Some((blo, bhi))) = (pa.shaft, pb.shaft) else { continue };
        let (lo, hi) = (alo.max(blo), ahi.min(bhi));
        let a = Point::new(pa.point.x, pa.point.y);
        let b = Point::new(pb.point.x, pb.point.y);
        let d = a.distance(b);
        let mut z = lo;
        let mut from_a = true;
        while z + d <= hi {
            let (s, e) = if from_a { (a, b) } else { (b, a) };
            let rod = Brace { a: DVec3::new(s.x, s.y, z), b: DVec3::new(e.x, e.y, z + d), radius: r.brace_radius };
            let k0 = (z / h).floor() as usize;
            let k1 = (((z + d) / h).ceil() as usize).min(index.len());
            let clear = (k0..k1).all(|k| {
                let zm = layer_mid(k, h);
                if zm < z || zm > z + d {
                    return true;
                }
                let c = s + (e - s) * ((zm - z) / d);
                let keep_off = r.brace_radius * std::f64::consts::SQRT_2 + r.clearance;
                !index[k].within(c, keep_off)
            });
            if clear {
                tree.braces.push(rod);
            }
            z += d;
            from_a = !from_a;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rules() -> TreeRules {
        TreeRules {
            layer_height: 0.05,
            tip_radius: 0.2,
            pillar_radius: 0.5,
            base_radius: 1.5,
            base_height: 1.0,
            tip_length: 1.0,
            penetration: 0.2,
            clearance: 0.2,
            brace_above: 5.0,
            brace_radius: 0.25,
            max_brace_length: 10.0,
            pad_thickness: 1.0,
            pad_margin: 2.0,
            pad_merge: 6.0,
            segments: 24,
        }
    }

    fn square(c: Point, half: f64) -> Region {
        Region::from_polygon(&Polygon::from_points_unchecked(vec![
            c + Point::new(-half, -half),
            c + Point::new(half, -half),
            c + Point::new(half, half),
            c + Point::new(-half, half),
        ]))
    }

    fn point(x: f64, y: f64, layer: usize) -> SupportPoint {
        SupportPoint { x, y, layer, island: false }
    }

    #[test]
    fn a_free_pillar_stands_on_the_pad_and_tapers_to_the_tip() {
        let part = vec![Region::empty(); 400];
        let tree = build_tree(&[point(0.0, 0.0, 200)], &part, &rules());
        assert_eq!(tree.pillars.len(), 1);
        assert_eq!(tree.pillars[0].foot, Foot::Pad);
        let area = |z: f64| tree.slice(z).area();
        let disk24 = |r: f64| disk(Point::ZERO, r, 24).area();
        // Regions live on the 0.1 µm grid: areas agree to about perimeter × grid.
        assert!((area(5.0) - disk24(0.5)).abs() < 2e-3, "the shaft");
        assert!((area(10.0 + 0.2 - 1e-9) - disk24(0.2)).abs() < 1e-3, "the tip");
        assert!(area(0.5) > disk24(3.0), "the pad spreads beyond the base");
        assert!(area(10.3) < 1e-9, "nothing above the tip");
    }

    #[test]
    fn a_pillar_under_an_overhang_lands_on_the_part_below() {
        // A slab at layers 0..40 under the contact at layer 200.
        let mut part = vec![Region::empty(); 400];
        for layer in part.iter_mut().take(40) {
            *layer = square(Point::ZERO, 5.0);
        }
        let tree = build_tree(&[point(0.0, 0.0, 200)], &part, &rules());
        let pillar = &tree.pillars[0];
        assert_eq!(pillar.foot, Foot::Model { z: 2.0 });
        // Nowhere does the pillar pass through the slab beyond its penetration.
        for k in 0..36 {
            let z = layer_mid(k, 0.05);
            assert!(pillar.solids.iter().all(|f| f.radius_at(z).is_none()), "inside the slab at {z}");
        }
    }

    #[test]
    fn a_pillar_that_cannot_land_is_dropped() {
        // A thin wall right under the point: the shaft would graze it and the
        // wall is too thin to hold the foot.
        let mut part = vec![Region::empty(); 300];
        for layer in part.iter_mut().take(100) {
            *layer = square(Point::new(0.55, 0.0), 0.1);
        }
        let tree = build_tree(&[point(0.0, 0.0, 200)], &part, &rules());
        assert_eq!((tree.pillars.len(), tree.dropped_points), (0, 1));
    }

    #[test]
    fn edge_bands_agree_with_the_region() {
        let ring = square(Point::ZERO, 6.0).difference(&Region::from_polygon(&disk(Point::new(0.5, -0.3), 3.7, 40)));
        let bands = EdgeBands::new(&ring);
        for i in 0..60 {
            for j in 0..60 {
                // Off the grid of the square's edges: on-boundary points may go either way.
                let p = Point::new(-7.5 + f64::from(i) * 0.25 + 0.011, -7.5 + f64::from(j) * 0.25 + 0.013);
                assert_eq!(bands.contains(p), ring.contains(p), "{p:?}");
                let near = ring.rings().flat_map(Polygon::edges).any(|(a, b)| point_segment_distance(p, a, b) < 0.7);
                assert_eq!(bands.within(p, 0.7), near || ring.contains(p), "{p:?}");
            }
        }
        assert!(!EdgeBands::new(&Region::empty()).within(Point::ZERO, 1.0));
    }

    #[test]
    fn the_clustered_union_equals_the_full_union() {
        let rings: Vec<Polygon> = (0..40)
            .map(|k| {
                let k = f64::from(k);
                disk(Point::new((k * 1.7) % 9.0, (k * 2.9) % 7.0), 0.3 + (k % 5.0) * 0.2, 24)
            })
            .collect();
        let fast = union_of_convex(rings.clone());
        let full = Region::union_of(&rings);
        assert!((fast.area() - full.area()).abs() < 1e-3, "{} vs {}", fast.area(), full.area());
        assert!(fast.xor(&full).area() < 1e-3);
        assert!(union_of_convex(Vec::new()).is_empty());
    }

    #[test]
    fn tall_neighbours_are_braced_and_short_ones_not() {
        let part = vec![Region::empty(); 600];
        let tall = build_tree(&[point(0.0, 0.0, 500), point(4.0, 0.0, 500)], &part, &rules());
        assert!(!tall.braces.is_empty());
        for b in &tall.braces {
            let slope = (b.b.z - b.a.z) / Point::new(b.b.x - b.a.x, b.b.y - b.a.y).length();
            assert!((slope - 1.0).abs() < 1e-9, "braces run at 45°");
        }
        let short = build_tree(&[point(0.0, 0.0, 80), point(4.0, 0.0, 80)], &part, &rules());
        assert!(short.braces.is_empty());
        let lonely = build_tree(&[point(0.0, 0.0, 500)], &part, &rules());
        assert_eq!(lonely.unbraced_tall_pillars, 1);
    }
}
