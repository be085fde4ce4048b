//! Diagnostic: why the extrusion of a mid-surface is not watertight.
//! `cargo run --release -p dualtile-fem --example extrude_diag -- DIR/midsurface.json...`
use std::collections::HashMap;

use dualtile_fem::{MidSurface, ShellOptions, extrude_shell};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for path in std::env::args().skip(1) {
        let mid = MidSurface::read(std::path::Path::new(&path))?;
        let s = &mid.surface;
        println!("== {path}: {} vertices, {} triangles", s.positions.len(), s.triangles.len());
        // Edge use: undirected count, and directed duplicates (inconsistent orientation).
        let mut und: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        let mut dir: HashMap<(u32, u32), usize> = HashMap::new();
        for (t, tri) in s.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                und.entry((a.min(b), a.max(b))).or_default().push(t);
                *dir.entry((a, b)).or_default() += 1;
            }
        }
        let nm_edges: Vec<_> = und.iter().filter(|(_, t)| t.len() > 2).collect();
        let flipped: Vec<_> = dir.iter().filter(|(_, c)| **c > 1).collect();
        println!("non-manifold edges {}, same-direction edges {}", nm_edges.len(), flipped.len());
        for (e, t) in nm_edges.iter().take(5) {
            println!("  nm edge {e:?} tris {t:?} at {:?}", s.positions[e.0 as usize]);
        }
        // Non-manifold vertices: boundary edges at a vertex > 2.
        let mut bcount: HashMap<u32, usize> = HashMap::new();
        for (e, t) in &und {
            if t.len() == 1 {
                *bcount.entry(e.0).or_default() += 1;
                *bcount.entry(e.1).or_default() += 1;
            }
        }
        let pinch: Vec<_> = bcount.iter().filter(|(_, c)| **c > 2).collect();
        println!("vertices with >2 boundary edges: {}", pinch.len());
        for (v, c) in pinch.iter().take(5) {
            println!("  vertex {v} ({c} boundary edges) at {:?}", s.positions[**v as usize]);
        }
        // Slivers.
        let mut worst = (f64::INFINITY, 0);
        for (t, tri) in s.triangles.iter().enumerate() {
            let p = tri.map(|v| s.positions[v as usize]);
            let e = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
            let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
            let w = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
            let c = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
            let area2 = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            let longest = e(p[0], p[1]).max(e(p[1], p[2])).max(e(p[2], p[0]));
            let q = area2 / longest;
            if q < worst.0 {
                worst = (q, t);
            }
        }
        println!("worst triangle shape (2A/l^2) {:.3e} at triangle {}", worst.0, worst.1);
        match extrude_shell(s, &mid.thickness_mm, &ShellOptions::default()) {
            Err(e) => println!("extrude error: {e}"),
            Ok(solid) => {
                let m = &solid.mesh;
                println!("extruded: {} tets, watertight: {:?}", m.tets.len(), m.check_watertight());
                let q = m.quality();
                println!("quality {q:?}");
                println!(
                    "smoothed {} vertices, relaxed {}, min volume ratio {:.3}",
                    solid.smoothed_vertices, solid.relaxed_vertices, solid.min_volume_ratio
                );
                // Every bad boundary edge.
                let mut edges: HashMap<(u32, u32), (i32, usize)> = HashMap::new();
                for f in m.boundary_faces() {
                    for k in 0..3 {
                        let (a, b) = (f.nodes[k], f.nodes[(k + 1) % 3]);
                        let (key, sg) = if a < b { ((a, b), 1) } else { ((b, a), -1) };
                        let e = edges.entry(key).or_default();
                        e.0 += sg;
                        e.1 += 1;
                    }
                }
                let bad: Vec<_> = edges.iter().filter(|(_, v)| **v != (0, 2)).collect();
                println!("bad boundary edges: {}", bad.len());
                for ((a, b), (sg, n)) in bad.iter().take(12) {
                    let va = solid.vertex_of_node[*a as usize];
                    let vb = solid.vertex_of_node[*b as usize];
                    let kind = if va == vb {
                        "through"
                    } else if m.inner[*a as usize] {
                        "inner"
                    } else if m.outer[*a as usize] {
                        "outer"
                    } else {
                        "mid"
                    };
                    println!(
                        "  edge ({a},{b}) {kind} verts ({va},{vb}) faces {n} sum {sg} at {:?} ; boundary edges at va {:?}",
                        m.nodes[*a as usize],
                        bcount.get(&va)
                    );
                }
            }
        }
    }
    Ok(())
}
