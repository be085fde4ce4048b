//! Diagnostic: where the non-manifold edges of the cut mid-surface are.
use std::collections::HashMap;
use std::path::Path;

use dualtile_shell::{MappedSurface, Primitive, Scale, ShellOptions, cut, pattern};

mod support;

/// The primitive `SPEC` (default sphere:60) on `EDGE` mm facets (default 4) with about `TILES` tiles (default 25).
fn case_from_env() -> (String, MappedSurface, ShellOptions) {
    let spec = std::env::var("SPEC").unwrap_or_else(|_| "sphere:60".into());
    let edge: f64 = std::env::var("EDGE").map_or(4.0, |e| e.parse().unwrap());
    let tiles: usize = std::env::var("TILES").map_or(25, |e| e.parse().unwrap());
    let surface = Primitive::parse(&spec).unwrap().surface(edge);
    (spec, surface, diag_options(tiles, edge))
}

/// About `tiles` tiles with 1.5 mm connectors, cut on `edge` mm facets.
fn diag_options(tiles: usize, edge: f64) -> ShellOptions {
    let mut options = ShellOptions::default();
    options.scale = Scale::Tiles(tiles);
    options.connector_width_mm = 1.5;
    options.cut.edge_mm = edge;
    options
}

#[test]
#[ignore = "diagnostic"]
fn print_non_manifold_edges() {
    let tiling = support::tiling();
    for spec in ["sphere:60", "bowl:70", "vase:60x70"] {
        let surface = Primitive::parse(spec).unwrap().surface(4.0);
        let mut options = diag_options(25, 4.0);
        let p = dualtile_shell::choose_placement(&surface, &tiling, &options).unwrap();
        let pat = pattern::placed_pattern(&tiling, &p, &vec![1.5; tiling.tiling_vertices.len()]).unwrap();
        options.cut.bridge_mm = 1.5;
        let c = cut(&surface, &pat.hollows, &options.cut).unwrap();
        let mut count: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &c.mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let bad: Vec<_> = count.iter().filter(|(_, n)| **n > 2).collect();
        println!("{spec}: {} non-manifold edges of {}", bad.len(), count.len());
        for ((a, b), n) in bad.iter().take(10) {
            println!("  {n}x {:?} {:?}", c.mesh.vertices[*a as usize], c.mesh.vertices[*b as usize]);
        }
    }
}

#[test]
#[ignore = "diagnostic"]
fn print_merged_holes_on_the_100_mm_sphere() {
    let tiling = support::tiling();
    let surface = Primitive::parse("sphere:100").unwrap().surface(2.0);
    let mut options = ShellOptions::default();
    options.connector_width_mm = 1.5;
    let p = dualtile_shell::choose_placement(&surface, &tiling, &options).unwrap();
    let pat = pattern::placed_pattern(&tiling, &p, &vec![1.5; tiling.tiling_vertices.len()]).unwrap();
    options.cut.bridge_mm = 1.5;
    let c = cut(&surface, &pat.hollows, &options.cut).unwrap();
    println!("cut {} loops {} pinches {}", c.holes_cut, c.boundary_loops, c.pinches);
    let h = &c.holes_uv;
    let open = dualtile_shell::thicken::open_edges(&c.mesh);
    let mut out: HashMap<u32, Vec<u32>> = HashMap::new();
    for &(a, b) in &open {
        out.entry(a).or_default().push(b);
    }
    for (v, n) in &out {
        if n.len() > 1 {
            println!("vertex {v} at {:?} has {} outgoing open edges", c.mesh.vertices[*v as usize], n.len());
        }
    }
    let on_seam = |v: u32| {
        let p = c.mesh.vertices[v as usize];
        p.y.abs() < 1e-6 && p.x > 0.0
    };
    for &(a, b) in &open {
        if on_seam(a) && on_seam(b) {
            println!("open seam edge {:?} -> {:?}", c.mesh.vertices[a as usize], c.mesh.vertices[b as usize]);
        }
    }
    let mut small = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for &(a, _) in &open {
        if seen.contains(&a) {
            continue;
        }
        let mut len = 0;
        let mut v = a;
        while seen.insert(v) {
            len += 1;
            v = out[&v][0];
        }
        small.push((len, c.mesh.vertices[a as usize]));
    }
    small.sort_by_key(|x| std::cmp::Reverse(x.0));
    println!("loops {} largest {:?}", small.len(), &small[..3]);
    let u = dualtile_geom::Region::union_of(h);
    println!("union rings {}", u.rings().count());
    for (i, x) in h.iter().enumerate() {
        let b = x.bbox();
        if x.area() < 5.0 || b.min.x < 1.0 || b.max.x > 313.0 {
            println!("hole {i} area {} bbox {:?}", x.area(), b);
        }
    }
    for i in 0..h.len() {
        for j in i + 1..h.len() {
            let a = dualtile_geom::Region::from_polygon(&h[i]);
            let b = dualtile_geom::Region::from_polygon(&h[j]);
            let x = a.intersection(&b).area();
            if x > 0.0 || h[i].points().iter().any(|p| h[j].points().iter().any(|q| p.distance(*q) < 0.01)) {
                println!("holes {i} {j} overlap {x} at {:?}", h[i].centroid());
            }
        }
    }
}

#[test]
#[ignore = "diagnostic"]
fn print_holes_loops_and_genus() {
    let tiling = support::tiling();
    let (spec, surface, options) = case_from_env();
    let shell = dualtile_shell::make_shell(&surface, &tiling, &options).unwrap();
    if let Ok(dir) = std::env::var("OUT") {
        shell.write(Path::new(&dir), 400).unwrap();
    }
    let r = &shell.report;
    println!(
        "{spec}: cut {} solid {} loops {} genus {} thinnest {:.3} placement {:?}",
        r.tiles_cut, r.tiles_left_solid, r.boundary_loops, r.body.genus, r.min_wall_mm, r.placement
    );
}

#[test]
#[ignore = "diagnostic"]
fn print_where_loops_merge() {
    let tiling = support::tiling();
    let (_, surface, mut options) = case_from_env();
    let p = dualtile_shell::choose_placement(&surface, &tiling, &options).unwrap();
    let pat = pattern::placed_pattern(&tiling, &p, &vec![1.5; tiling.tiling_vertices.len()]).unwrap();
    options.cut.bridge_mm = 1.5;
    let c = cut(&surface, &pat.hollows, &options.cut).unwrap();
    let period = surface.u_period.unwrap();
    println!("cut {} loops {} pinches {} period {period}", c.holes_cut, c.boundary_loops, c.pinches);
    let choice = cut::choose_holes(&surface, &pat.hollows, &options.cut);
    for h in &choice.accepted {
        let b = h.bbox();
        if b.min.x < 0.5 || b.max.x > period - 0.5 {
            println!("seam hole centroid {:?} bbox {:?} points {}", h.centroid(), b, h.len());
        }
    }
    // Boundary loops with the holes each runs around.
    let open = dualtile_shell::thicken::open_edges(&c.mesh);
    let mut next: HashMap<u32, u32> = HashMap::new();
    for &(a, b) in &open {
        next.insert(a, b);
    }
    let mut seen = std::collections::HashSet::new();
    for &(a, _) in &open {
        if seen.contains(&a) {
            continue;
        }
        let mut v = a;
        let mut pts = Vec::new();
        while seen.insert(v) {
            pts.push(c.mesh.vertices[v as usize]);
            v = next[&v];
        }
        let len: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
        println!("loop of {} vertices, {:.1} mm, starts at {:?}", pts.len(), len, pts[0]);
        if pts.len() > 300 {
            let mut prev = None;
            for (i, q) in pts.iter().enumerate() {
                let u = q.y.atan2(q.x).rem_euclid(std::f64::consts::TAU) * 30.0;
                let near = q.y.abs() < 0.6 && q.x > 0.0;
                if near || prev.is_some_and(|p: f64| (p - u).abs() > 50.0) {
                    println!("   {i}: u {u:.3} z {:.3}  {q:?}", q.z);
                }
                prev = Some(u);
            }
        }
    }
    for h in &c.holes_uv {
        println!("hole at {:?} perimeter {:.1} (uv)", h.centroid(), h.perimeter());
    }
}

#[test]
#[ignore = "diagnostic"]
fn print_fabricate_by_scale() {
    let tiling = support::tiling();
    for k in 0..16 {
        let scale = 0.15 + 0.02 * f64::from(k);
        let mut o = dualtile_pattern::PatternOptions::with_width(1.5);
        o.scale = scale;
        match dualtile_pattern::fabricate(&tiling, &o) {
            Ok(p) => println!("scale {scale:.2}: {} islands", p.hollows.islands.len()),
            Err(e) => println!("scale {scale:.2}: {e}"),
        }
    }
}
