//! Shared helpers: tilings from the shipped library and geometry checks
//! written independently of the crate's own code.
#![allow(dead_code)]
use dualtile_geom::{BoundingBox, Point, Polygon, point_segment_distance, segment_distance};
use dualtile_tiling::{Rule, SearchOptions, ShapeOptions, Tiling, library, tile};

/// The best tiling of two shipped shapes under one rule, at λ = 0.5.
pub fn tiling(primary: &str, secondary: &str, rule: Rule) -> Tiling {
    let shape = |name: &str| library::resolve(name, &ShapeOptions::default()).expect("a shipped shape");
    let (s1, s2) = (shape(primary), shape(secondary));
    // Liu's E at λ = 0.5: the fixed tilings these tests were written
    // against (the bounds below depend on the tiles' shapes), and faster
    // than the balanced default.
    let mut options = SearchOptions::liu(0.5);
    options.rules = vec![rule];
    let found = tile(&s1, &s2, 1, &options).expect("the pair tiles under this rule");
    Tiling::from_candidate(&found[0], primary, secondary, found[0].coupled.lambda)
}

/// Distance between two disjoint rings (0 if their edges cross), by brute force over
/// the edges that are near each other at all; points inside `only_within` (if given) only.
pub fn ring_gap(p: &Polygon, q: &Polygon, only_within: Option<(Point, f64)>) -> f64 {
    // Edges farther than this from the other ring's box cannot be the closest
    // pair when the rings are this close; larger gaps are reported as at least it.
    const FAR_MM: f64 = 10.0;
    let keep = |a: Point, b: Point, other: &Polygon| {
        let near_box = other.bbox().expanded(FAR_MM);
        let seg = BoundingBox::from_points([&a, &b]);
        seg.overlaps(&near_box) && only_within.is_none_or(|(c, r)| point_segment_distance(c, a, b) <= r)
    };
    let pe: Vec<_> = p.edges().filter(|&(a, b)| keep(a, b, q)).collect();
    let qe: Vec<_> = q.edges().filter(|&(a, b)| keep(a, b, p)).collect();
    let mut best = f64::INFINITY;
    for &(a, b) in &pe {
        for &(c, d) in &qe {
            let near = segment_distance(a, b, c, d);
            if near == 0.0 {
                return 0.0;
            }
            best = best.min(near);
        }
    }
    best
}

/// Every island copy near `window` with its (period, island) identity.
pub fn copies(lattice: [Point; 2], islands: &[Polygon], range: i32) -> Vec<((i32, i32, usize), Polygon)> {
    let mut out = Vec::new();
    for i in -range..=range {
        for j in -range..=range {
            let offset = lattice[0] * f64::from(i) + lattice[1] * f64::from(j);
            for (k, island) in islands.iter().enumerate() {
                out.push(((i, j, k), island.translated(offset)));
            }
        }
    }
    out
}

/// Smallest gap between an island of the period and any other island copy.
pub fn min_gap(lattice: [Point; 2], islands: &[Polygon]) -> f64 {
    let all = copies(lattice, islands, 2);
    let mut best = f64::INFINITY;
    for (k, island) in islands.iter().enumerate() {
        let reach = island.bbox().expanded(10.0);
        for (id, other) in &all {
            if *id == (0, 0, k) || !other.bbox().overlaps(&reach) {
                continue;
            }
            best = best.min(ring_gap(island, other, None));
        }
    }
    best
}

pub fn window_around(centre: Point, half: f64) -> BoundingBox {
    BoundingBox { min: centre - Point::splat(half), max: centre + Point::splat(half) }
}

/// The solid of a pattern, seen in a window: the part holding the connectors
/// of the inner window must hold all of them, and every other part must be a
/// fragment cut off by the window's edge (in the plane it joins the rest).
pub fn assert_solid_connected(pattern: &dualtile_pattern::Pattern) {
    let [a, b] = pattern.lattice;
    let span = (a.abs() + b.abs()).max_element();
    let centre = pattern.solid_tiles[0].centroid();
    let window = window_around(centre, 2.0 * span);
    let inner = window_around(centre, span);
    let solid = pattern.solid_within(window);
    let connectors: Vec<Point> = pattern.connectors_within(inner).into_iter().map(|c| c.position).collect();
    assert!(connectors.len() >= pattern.connectors.len(), "the inner window holds a period's connectors");
    let holder = |p: Point| solid.parts.iter().position(|part| part.contains(p));
    let main = holder(connectors[0]).expect("a connector is solid");
    for &c in &connectors {
        assert_eq!(holder(c), Some(main), "connector at {c} is not in the main solid part");
    }
    for (i, part) in solid.parts.iter().enumerate() {
        if i == main {
            continue;
        }
        let bb = part.outer.bbox();
        let touches = (bb.min.x - window.min.x).abs() < 1e-3
            || (bb.min.y - window.min.y).abs() < 1e-3
            || (bb.max.x - window.max.x).abs() < 1e-3
            || (bb.max.y - window.max.y).abs() < 1e-3;
        assert!(touches, "solid part {i} (bbox {bb:?}) is an island of solid inside the pattern");
    }
}

/// Simple, counter-clockwise, and one region without holes of the same area.
pub fn assert_simple_ccw(island: &Polygon) {
    assert!(island.is_ccw(), "island is clockwise");
    assert_eq!(island.first_self_intersection(), None, "island crosses itself");
    let region = dualtile_geom::Region::from_polygon(island);
    assert_eq!(region.parts.len(), 1);
    assert_eq!(region.hole_count(), 0);
    assert!((region.area() - island.area()).abs() < 1e-3 * island.area().max(1.0));
}
