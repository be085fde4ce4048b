//! Times the tiling of shape pairs and the library suggestion.
//!
//! `cargo bench -p dualtile-tiling --bench tiling` times the shipped pairs
//! under Liu's E at λ = 0.5 and under the balanced default, and `suggest`;
//! `-- S1 S2 [OUT]` times one pair of files (balanced) and optionally writes
//! its outputs. The fidelity table over all measured pairs is the
//! `fidelity` bench.
use std::path::{Path, PathBuf};
use std::time::Instant;

use dualtile_tiling::{SearchOptions, Shape, ShapeOptions, Tiling, load_shape, suggest, tile};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let opts = SearchOptions::liu(0.5);
    let shape_opts = ShapeOptions::default();
    if args.len() >= 2 {
        let s1 = load_shape(Path::new(&args[0]), &shape_opts).expect("primary");
        let s2 = load_shape(Path::new(&args[1]), &shape_opts).expect("secondary");
        let t = Instant::now();
        let result = tile(&s1, &s2, 1, &SearchOptions::default()).expect("tiling");
        let dt = t.elapsed();
        let tiling = Tiling::from_candidate(&result[0], &s1.name, &s2.name, result[0].coupled.lambda);
        println!(
            "pair {}/{}: {:.3} s, rule {}, E {:.4}, phi solid {:.3}, hollow {:.3}, w {:?}",
            s1.name,
            s2.name,
            dt.as_secs_f64(),
            tiling.rule.name(),
            tiling.energy,
            tiling.fidelity.solid,
            tiling.fidelity.hollow,
            tiling.arc_weights
        );
        if let Some(out) = args.get(2) {
            tiling.write(&PathBuf::from(out)).expect("write");
            let c = &result[0].coupled;
            let view = c.t1.bbox().union(c.t2.bbox()).union(c.s2_aligned.bbox()).expanded(5.0);
            let mut r = dualtile_geom::raster::Raster::new(view, 4.0, [255; 4]).unwrap();
            r.fill_polygon(&c.t1, [0x1f, 0x4e, 0x5f, 0x80]);
            r.fill_polygon(&c.t2, [0xf2, 0xa8, 0x47, 0x80]);
            r.stroke_polygon(&c.s2_aligned, [200, 0, 0, 255], 0.4);
            r.stroke_polygon(&result[0].scheme.hollow, [0, 150, 0, 255], 0.3);
            std::fs::write(PathBuf::from(out).join("debug.png"), r.encode_png().unwrap()).unwrap();
        }
        return;
    }
    let library_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("library");
    let library: Vec<Shape> = dualtile_tiling::library::builtin();
    if library.is_empty() {
        println!("no shipped library at {}: nothing to time", library_dir.display());
        return;
    }
    let find = |n: &str| library.iter().find(|s| s.name == n).cloned();
    for (a, b) in [("camel", "dog"), ("swan", "lily"), ("bird", "fish"), ("camel", "cat"), ("swan", "bell")] {
        let (Some(s1), Some(s2)) = (find(a), find(b)) else { continue };
        let t = Instant::now();
        let enumerated = dualtile_tiling::search::schemes(&s1, &opts).len();
        println!("  {a}: {enumerated} valid schemes enumerated in {:.3} s", t.elapsed().as_secs_f64());
        let t = Instant::now();
        let result = tile(&s1, &s2, 1, &opts).expect("tiling");
        let c = &result[0];
        println!(
            "pair {a}/{b} at lambda 0.5: {:.3} s, rule {}, E {:.4}, phi solid {:.3}, hollow {:.3}",
            t.elapsed().as_secs_f64(),
            c.scheme.rule.name(),
            c.coupled.energy,
            c.coupled.solid.phi,
            c.coupled.hollow.phi
        );
        // The balanced default (`--lambda auto`).
        let auto = SearchOptions::default();
        let t = Instant::now();
        let result = tile(&s1, &s2, 1, &auto).expect("tiling");
        let c = &result[0];
        println!(
            "  auto lambda: {:.3} s, rule {}, lambda {}, E {:.4}, phi solid {:.3}, hollow {:.3}",
            t.elapsed().as_secs_f64(),
            c.scheme.rule.name(),
            c.coupled.lambda,
            c.coupled.energy,
            c.coupled.solid.phi,
            c.coupled.hollow.phi
        );
        // The pipeline before the phi-alignment polish, timed in the same
        // conditions (this machine's load varies by 2-3x between runs).
        let mut before = opts.clone();
        before.polish = 0;
        let t = Instant::now();
        let result = tile(&s1, &s2, 1, &before).expect("tiling");
        println!(
            "  without polish: {:.3} s, phi solid {:.3}, hollow {:.3}",
            t.elapsed().as_secs_f64(),
            result[0].coupled.solid.phi,
            result[0].coupled.hollow.phi
        );
    }
    for name in ["camel", "swan", "bird"] {
        let Some(s1) = find(name) else { continue };
        let t = Instant::now();
        let ranked = suggest(&s1, &library, 3, &SearchOptions::default()).expect("suggest");
        let dt = t.elapsed().as_secs_f64();
        println!(
            "suggest {name} over {} shapes (top 3 balanced): {dt:.3} s ({:.1} ms per library shape); best {} (E {:.4})",
            library.len(),
            1000.0 * dt / library.len() as f64,
            ranked[0].shape.name,
            ranked[0].energy
        );
    }
}
