//! panel(): the written files read back and checked as geometry.
mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use common::tiling;
use dualtile_geom::{BoundingBox, Join, Point, Polygon, Region};
use dualtile_mesh::{Mesh, Vec3};
use dualtile_pattern::{
    BorderIslands, Outline, Panel, PanelError, PanelOptions, Pattern, PatternOptions, fabricate, panel, scale_for_tiles,
};
use dualtile_tiling::Rule;

fn pattern(primary: &str, secondary: &str, rule: Rule) -> Pattern {
    fabricate(&tiling(primary, secondary, rule), &PatternOptions::with_width(1.5)).unwrap()
}

fn scaled_pattern(t: &dualtile_tiling::Tiling, scale: f64) -> Pattern {
    let mut options = PatternOptions::with_width(1.5);
    options.scale = scale;
    fabricate(t, &options).unwrap()
}

/// Topology of a triangle soup, computed here from scratch.
#[derive(Debug)]
struct Solid {
    vertices: usize,
    edges: usize,
    faces: usize,
    bodies: usize,
    /// Edges not used exactly once in each direction: open, non-manifold or misoriented.
    bad_edges: usize,
    volume: f64,
}

fn find(parent: &mut [usize], x: usize) -> usize {
    let mut root = x;
    while parent[root] != root {
        root = parent[root];
    }
    let mut y = x;
    while parent[y] != root {
        let next = parent[y];
        parent[y] = root;
        y = next;
    }
    root
}

fn analyse(mesh: &Mesh) -> Solid {
    // Exact vertex identity: files store f32 coordinates, so equal bits are one vertex.
    let key = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    let mut ids: BTreeMap<[u64; 3], usize> = BTreeMap::new();
    let mut tris = Vec::new();
    for corners in mesh.corners() {
        tris.push(corners.map(|c| {
            let n = ids.len();
            *ids.entry(key(c)).or_insert(n)
        }));
    }
    let mut directed: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    for t in &tris {
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    let undirected: BTreeSet<(usize, usize)> = directed.keys().map(|&(a, b)| (a.min(b), a.max(b))).collect();
    let once = |e: (usize, usize)| directed.get(&e).copied() == Some(1);
    let bad_edges = undirected.iter().filter(|&&(a, b)| !(once((a, b)) && once((b, a)))).count();
    let mut parent: Vec<usize> = (0..ids.len()).collect();
    for t in &tris {
        let a = find(&mut parent, t[0]);
        for &v in &t[1..] {
            let r = find(&mut parent, v);
            parent[r] = a;
        }
    }
    let roots: BTreeSet<usize> = (0..ids.len()).map(|v| find(&mut parent, v)).collect();
    let volume = mesh.corners().map(|[a, b, c]| a.dot(b.cross(c))).sum::<f64>() / 6.0;
    Solid { vertices: ids.len(), edges: undirected.len(), faces: tris.len(), bodies: roots.len(), bad_edges, volume }
}

/// Islands of the infinite pattern wholly inside the outline shrunk by the
/// border, counted here without the crate's panel code.
fn islands_inside(pattern: &Pattern, options: &PanelOptions, outline: &Polygon) -> usize {
    let size = Point::new(options.width_mm, options.height_mm);
    let shift = size / 2.0 - pattern.solid_tiles[0].centroid();
    let inner = Region::from_polygon(outline).offset(-options.border_mm, Join::Miter { min_angle_rad: 0.1 });
    let window = BoundingBox { min: -shift, max: size - shift };
    pattern
        .hollows_within(window)
        .iter()
        .filter(|h| Region::from_polygon(&h.translated(shift)).difference(&inner).area() < 1e-4)
        .count()
}

/// Writes the panel, reads panel.stl and panel.3mf back and checks each is one
/// closed, outward body with one through-hole per island, of the right volume.
fn check_written(p: &Panel, expected_holes: usize, dir: &Path) {
    p.write(dir).unwrap();
    let mesh = Mesh::read(&dir.join("panel.stl")).unwrap();
    let solid = analyse(&mesh);
    assert_eq!(solid.bad_edges, 0, "closed, manifold, consistently oriented: {solid:?}");
    assert_eq!(solid.bodies, 1, "one body");
    assert!(solid.volume > 0.0, "normals point outwards: volume {}", solid.volume);
    let euler = solid.vertices as i64 - solid.edges as i64 + solid.faces as i64;
    assert_eq!(euler % 2, 0, "an orientable closed surface");
    let genus = (2 - euler) / 2;
    assert_eq!(genus, expected_holes as i64, "through-holes (genus from V − E + F = 2 − 2g)");

    // Volume = area × thickness: the outline's exact area less the holes'.
    let size = p.size();
    let outline_area = match p.outline_kind {
        Outline::Rect => size.x * size.y,
        Outline::Circle => std::f64::consts::PI * size.x * size.y / 4.0,
    };
    let hole_area: f64 = p.holes.iter().map(Polygon::area).sum();
    let expected = (outline_area - hole_area) * p.thickness_mm;
    assert!((solid.volume - expected).abs() < 2e-3 * expected, "volume {} vs {expected}", solid.volume);
    let bounds = mesh.bounds().unwrap();
    assert!((bounds.max.z - bounds.min.z - p.thickness_mm).abs() < 1e-5);

    let three = analyse(&Mesh::read(&dir.join("panel.3mf")).unwrap());
    assert_eq!((three.bad_edges, three.bodies), (0, 1), "3MF: {three:?}");
    assert!((three.volume - solid.volume).abs() < 1e-3 * solid.volume);
    let chi = |s: &Solid| s.vertices as i64 - s.edges as i64 + s.faces as i64;
    assert_eq!(chi(&three), chi(&solid));

    let png = std::fs::read(dir.join("panel.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.join("panel.svg")).unwrap();
    assert!(svg.contains("mm\" height=\"") && svg.contains("viewBox"), "{}", &svg[..300]);
}

#[test]
fn swan_and_lily_rectangle_is_one_closed_body_with_a_hole_per_inner_island() {
    let pattern = pattern("swan", "lily", Rule::Flip1);
    let mut options = PanelOptions::sized(Outline::Rect, 260.0, 200.0);
    options.border_islands = BorderIslands::Solid;
    let p = panel(&pattern, &options).unwrap();
    let inside = islands_inside(&pattern, &options, &p.outline);
    assert!(inside >= 2, "{inside} islands inside");
    assert_eq!(p.holes.len(), inside);
    assert!(p.dropped > 0, "a 260 mm panel of 90 mm islands has islands crossing its border");
    let dir = tempfile::tempdir().unwrap();
    check_written(&p, inside, dir.path());
}

#[test]
fn a_circle_of_camels_and_dogs_too() {
    let pattern = pattern("camel", "dog", Rule::Translation);
    let mut options = PanelOptions::sized(Outline::Circle, 240.0, 240.0);
    options.thickness_mm = 2.0;
    options.border_mm = 3.0;
    options.border_islands = BorderIslands::Solid;
    let p = panel(&pattern, &options).unwrap();
    let inside = islands_inside(&pattern, &options, &p.outline);
    assert_eq!(p.holes.len(), inside);
    let dir = tempfile::tempdir().unwrap();
    check_written(&p, inside, dir.path());
}

#[test]
fn bad_sizes_are_errors_that_name_the_field() {
    let pattern = pattern("swan", "lily", Rule::Flip1);
    let err = |o: &PanelOptions| panel(&pattern, o).unwrap_err().to_string();
    let mut o = PanelOptions::sized(Outline::Rect, -5.0, 100.0);
    assert!(err(&o).starts_with("width_mm:"), "{}", err(&o));
    o.width_mm = 100.0;
    o.height_mm = f64::NAN;
    assert!(err(&o).starts_with("height_mm:"), "{}", err(&o));
    o.height_mm = 100.0;
    o.thickness_mm = 0.0;
    assert!(err(&o).starts_with("thickness_mm:"), "{}", err(&o));
    o.thickness_mm = 1.2;
    o.border_mm = 50.0;
    assert!(err(&o).starts_with("border_mm:") && err(&o).contains("leaves nothing"), "{}", err(&o));
    o.border_mm = 0.5;
    assert!(err(&o).contains("narrower than the pattern's"), "{}", err(&o));
    let mut tiny = PanelOptions::sized(Outline::Rect, 20.0, 20.0);
    tiny.border_islands = BorderIslands::Solid;
    assert!(matches!(panel(&pattern, &tiny).unwrap_err(), PanelError::NoHoles { .. }));
    o.border_mm = 5.0;
    o.min_feature_mm = 0.0;
    assert!(err(&o).starts_with("min_feature_mm:"), "{}", err(&o));
    let t = tiling("swan", "lily", Rule::Flip1);
    let e = scale_for_tiles(&t, &PanelOptions::default(), 0).unwrap_err().to_string();
    assert!(e.starts_with("tiles:"), "{e}");
}

/// Distance from a point to a ring's edges.
fn ring_distance(ring: &Polygon, p: Point) -> f64 {
    ring.edges()
        .map(|(a, b)| {
            let ab = b - a;
            let t =
                if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            p.distance(a + ab * t)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Checks a clipped panel against what clipping promises, measured here: every hole inside the inner outline
/// (so the frame is the border wide), every hole at least the connector width from every other (brute-force
/// segment distance), and every hole that is not a whole island of the pattern at least the minimum feature
/// across: opening it by that feature gives it back (to chord error), so no part of it is thinner.
fn check_clipped(pattern: &Pattern, options: &PanelOptions, p: &Panel) {
    let inner = Region::from_polygon(&p.outline).offset(-options.border_mm, Join::Miter { min_angle_rad: 0.1 });
    let width = pattern.min_connector_width_mm();
    let f = options.min_feature_mm;
    let whole = islands_inside(pattern, options, &p.outline);
    assert!(p.clipped > 0, "the border cuts islands and some are kept");
    assert!(
        p.holes.len() >= whole + p.clipped,
        "{} holes for {whole} whole and {} clipped islands",
        p.holes.len(),
        p.clipped
    );
    for (i, hole) in p.holes.iter().enumerate() {
        let region = Region::from_polygon(hole);
        assert!(region.difference(&inner).area() < 1e-3, "hole {i} reaches into the border");
        // A disc of the minimum feature fits in every hole.
        assert!(!region.offset(-0.48 * f, Join::default()).is_empty(), "hole {i} is narrower than {f} mm");
        if i >= whole {
            let radius = 0.49 * f;
            let opened = region.offset(-radius, Join::default()).offset(radius, Join::default());
            let lost = region.difference(&opened).area();
            assert!(lost < 0.01 * hole.perimeter(), "clipped hole {i} has parts thinner than {f} mm: {lost} mm² lost");
        }
        for other in &p.holes[i + 1..] {
            if hole.bbox().expanded(width).overlaps(&other.bbox()) {
                let gap = common::ring_gap(hole, other, None);
                assert!(gap >= width - 0.03, "holes {gap:.3} mm apart, below the {width} mm connectors");
            }
        }
        let frame_gap = hole.points().iter().map(|&q| ring_distance(&p.outline, q)).fold(f64::INFINITY, f64::min);
        assert!(frame_gap >= options.border_mm - 0.02, "hole {i} is {frame_gap} mm from the outline");
    }
}

#[test]
fn clipped_border_islands_fill_the_panel_and_stay_one_body_of_the_right_genus() {
    for (primary, secondary, rule, outline, size) in [
        ("camel", "dog", Rule::Translation, Outline::Rect, [150.0, 100.0]),
        ("fish", "bird", Rule::Flip2, Outline::Circle, [140.0, 140.0]),
    ] {
        let t = tiling(primary, secondary, rule);
        let options = PanelOptions::sized(outline, size[0], size[1]);
        let (scale, _) = scale_for_tiles(&t, &options, 16).unwrap();
        let pattern = scaled_pattern(&t, scale);
        let p = panel(&pattern, &options).unwrap();
        check_clipped(&pattern, &options, &p);

        let mut solid = options.clone();
        solid.border_islands = BorderIslands::Solid;
        let before = panel(&pattern, &solid).unwrap();
        assert!(
            p.holes.len() > before.holes.len(),
            "{primary}: clipping adds holes to the {} whole ones",
            before.holes.len()
        );
        assert!(p.solid.area() < before.solid.area(), "clipping takes material away near the frame");

        let dir = tempfile::tempdir().unwrap();
        check_written(&p, p.holes.len(), dir.path());
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("panel.json")).unwrap()).unwrap();
        assert_eq!(json["holes"], p.holes.len());
        assert_eq!(json["clipped_islands"], p.clipped);
        assert_eq!(json["border_islands"], "clip");
    }
}

#[test]
fn a_coarse_minimum_feature_drops_the_slivers_a_fine_one_keeps() {
    let t = tiling("camel", "dog", Rule::Translation);
    let mut options = PanelOptions::sized(Outline::Circle, 130.0, 130.0);
    let (scale, _) = scale_for_tiles(&t, &options, 12).unwrap();
    let pattern = scaled_pattern(&t, scale);
    options.min_feature_mm = 0.4;
    let fine = panel(&pattern, &options).unwrap();
    check_clipped(&pattern, &options, &fine);
    options.min_feature_mm = 4.0;
    let coarse = panel(&pattern, &options).unwrap();
    check_clipped(&pattern, &options, &coarse);
    let clipped_area = |p: &Panel| p.holes.iter().map(Polygon::area).sum::<f64>();
    assert!(clipped_area(&coarse) < clipped_area(&fine), "a coarser feature keeps less hole area");
}

/// Solid tiles of `t` at `scale` whose centroid the panel puts inside its outline, counted by brute force.
fn solid_tiles_inside(t: &dualtile_tiling::Tiling, scale: f64, options: &PanelOptions) -> usize {
    let solids: Vec<Polygon> = t
        .period_polygons()
        .into_iter()
        .filter(|(k, _)| *k == dualtile_tiling::TileKind::Solid)
        .map(|(_, p)| p.transformed(dualtile_geom::DAffine2::from_scale(Point::splat(scale))).to_ccw())
        .collect();
    let size = Point::new(options.width_mm, options.height_mm);
    let shift = size / 2.0 - solids[0].centroid();
    // The exact outline, not the panel's polygon of it.
    let inside = |p: Point| match options.outline {
        Outline::Rect => p.x >= 0.0 && p.y >= 0.0 && p.x <= size.x && p.y <= size.y,
        Outline::Circle => ((p - size / 2.0) / (size / 2.0)).length_squared() <= 1.0,
    };
    let centroids: Vec<Point> = solids.iter().map(Polygon::centroid).collect();
    let [a, b] = t.lattice().map(|v| v * scale);
    let mut count = 0;
    for i in -60..=60 {
        for j in -60..=60 {
            for &c in &centroids {
                count += usize::from(inside(c + a * f64::from(i) + b * f64::from(j) + shift));
            }
        }
    }
    count
}

#[test]
fn tiles_n_puts_about_n_solid_tiles_inside_any_outline() {
    for (primary, secondary, rule) in
        [("camel", "dog", Rule::Translation), ("swan", "lily", Rule::Flip1), ("fish", "bird", Rule::Rotation)]
    {
        let t = tiling(primary, secondary, rule);
        for (outline, size) in [(Outline::Rect, [150.0, 100.0]), (Outline::Circle, [200.0, 200.0])] {
            let options = PanelOptions::sized(outline, size[0], size[1]);
            for n in [6, 16, 40] {
                let (scale, count) = scale_for_tiles(&t, &options, n).unwrap();
                let counted = solid_tiles_inside(&t, scale, &options);
                assert_eq!(counted, count, "{primary}/{secondary} {outline:?} n = {n}: reported count");
                assert!(counted.abs_diff(n) <= 1 + n / 8, "{primary}/{secondary} {outline:?}: {counted} tiles for {n}");
            }
        }
    }
}

#[test]
#[ignore = "400 × 300 mm blinds under every rule: tens of thousands of cap triangles, about 6 s in release"]
fn heavy_large_panels_of_every_rule() {
    for rule in Rule::ALL {
        let pattern = pattern("swan", "lily", rule);
        let mut options = PanelOptions::sized(Outline::Rect, 400.0, 300.0);
        options.border_islands = BorderIslands::Solid;
        let p = panel(&pattern, &options).unwrap();
        let inside = islands_inside(&pattern, &options, &p.outline);
        assert_eq!(p.holes.len(), inside);
        let dir = tempfile::tempdir().unwrap();
        check_written(&p, inside, dir.path());
    }
}
