//! How good can the hollow get without a morph? Morphs every valid scheme of
//! S1 at weight 1 (S1 unchanged) with S2 as given and mirrored, takes the
//! hollow's phi after the polish, and prints the best five.
//!
//! `cargo run --release -p dualtile-tiling --example allschemes -- camel dog`
use dualtile_tiling::morph::{morph, polish};
use dualtile_tiling::{SearchOptions, Shape, library, search};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(a), Some(b)) = (args.first(), args.get(1)) else {
        eprintln!("usage: allschemes PRIMARY SECONDARY (shipped shape names)");
        std::process::exit(2);
    };
    let shapes = library::builtin();
    let find = |n: &str| {
        shapes.iter().find(|s| s.name == n).cloned().unwrap_or_else(|| {
            eprintln!("error: no shipped shape `{n}`");
            std::process::exit(2);
        })
    };
    let (s1, s2) = (find(a), find(b));
    let mut options = SearchOptions::liu(0.5);
    options.morph.weights = vec![1.0];
    let all = search::schemes(&s1, &options);
    let flip = dualtile_geom::DAffine2::from_scale(dualtile_geom::Point::new(-1.0, 1.0));
    let mirrored = Shape { name: s2.name.clone(), outline: s2.outline.transformed(flip) };
    let mut found: Vec<(f64, f64, String)> = Vec::new();
    for scheme in &all {
        for (is_mirrored, secondary) in [(false, &s2), (true, &mirrored)] {
            if let Some(mut c) = morph(&scheme.layout, &scheme.arcs, &s1, secondary, &options.morph) {
                polish(&mut c, &options.morph);
                let what = format!(
                    "{} {:?} mirrored {is_mirrored}, hollow/solid area {:.2}",
                    scheme.rule.name(),
                    scheme.indices,
                    c.t2.area() / c.t1.area()
                );
                found.push((c.hollow.phi, c.solid.phi, what));
            }
        }
    }
    found.sort_by(|x, y| x.0.total_cmp(&y.0));
    println!("{a}/{b}: {} valid schemes, each with {b} as given and mirrored", all.len());
    for (hollow, solid, what) in found.iter().take(5) {
        println!("  phi hollow {hollow:.3}, solid {solid:.3}: {what}");
    }
}
