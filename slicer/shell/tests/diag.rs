//! Diagnostic: where the non-manifold edges of the cut mid-surface are.
use std::collections::HashMap;
use std::path::Path;

use dualtile_shell::{Primitive, cut, pattern, placement_transform};
use dualtile_tiling::Tiling;

#[test]
#[ignore = "diagnostic"]
fn print_non_manifold_edges() {
    let tiling = Tiling::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/camel-dog.tiling.json")).unwrap();
    for spec in ["sphere:60", "bowl:70", "vase:60x70"] {
        let surface = Primitive::parse(spec).unwrap().surface(4.0);
        let mut options = dualtile_shell::ShellOptions::default();
        options.scale = dualtile_shell::Scale::Tiles(25);
        options.connector_width_mm = 1.5;
        options.cut.edge_mm = 4.0;
        let p = dualtile_shell::choose_placement(&surface, &tiling, &options).unwrap();
        let pat = pattern::hollow_islands(&tiling, placement_transform(&p), 1.5).unwrap();
        let c = cut(&surface, &pat, &options.cut).unwrap();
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
    let tiling = Tiling::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/camel-dog.tiling.json")).unwrap();
    let surface = Primitive::parse("sphere:100").unwrap().surface(2.0);
    let mut options = dualtile_shell::ShellOptions::default();
    options.connector_width_mm = 1.5;
    let p = dualtile_shell::choose_placement(&surface, &tiling, &options).unwrap();
    let pat = pattern::hollow_islands(&tiling, placement_transform(&p), 1.5).unwrap();
    let c = cut(&surface, &pat, &options.cut).unwrap();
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
