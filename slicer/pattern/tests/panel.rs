//! panel(): the written files read back and checked as geometry.
mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use common::tiling;
use dualtile_geom::{BoundingBox, Join, Point, Polygon, Region};
use dualtile_mesh::{Mesh, Vec3};
use dualtile_pattern::{Outline, Panel, PanelError, PanelOptions, Pattern, PatternOptions, fabricate, panel};
use dualtile_tiling::Rule;

fn pattern(primary: &str, secondary: &str, rule: Rule) -> Pattern {
    fabricate(&tiling(primary, secondary, rule), &PatternOptions::with_width(1.5)).unwrap()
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
    let options = PanelOptions::sized(Outline::Rect, 260.0, 200.0);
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
    let tiny = PanelOptions::sized(Outline::Rect, 20.0, 20.0);
    assert!(matches!(panel(&pattern, &tiny).unwrap_err(), PanelError::NoHoles { .. }));
}

#[test]
#[ignore = "400 × 300 mm blinds under every rule: tens of thousands of cap triangles, about 6 s in release"]
fn heavy_large_panels_of_every_rule() {
    for rule in Rule::ALL {
        let pattern = pattern("swan", "lily", rule);
        let options = PanelOptions::sized(Outline::Rect, 400.0, 300.0);
        let p = panel(&pattern, &options).unwrap();
        let inside = islands_inside(&pattern, &options, &p.outline);
        assert_eq!(p.holes.len(), inside);
        let dir = tempfile::tempdir().unwrap();
        check_written(&p, inside, dir.path());
    }
}
