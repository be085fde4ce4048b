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
