//! Probe: the area flow over every valid scheme.
use dualtile_tiling::flow::{FlowOptions, flow};
use dualtile_tiling::morph::{morph, polish};
use dualtile_tiling::{SearchOptions, Shape, library, search};
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shapes = library::builtin();
    let find = |n: &str| shapes.iter().find(|s| s.name == n).cloned().unwrap();
    let (s1, s2) = (find(&args[0]), find(&args[1]));
    let lambda: f64 = args.get(2).map_or(0.3, |v| v.parse().unwrap());
    let mut options = SearchOptions::liu(0.5);
    if let Some(v) = args.get(3) {
        options.candidates = v.parse().unwrap();
    }
    options.morph.weights = vec![1.0];
    let all = search::schemes(&s1, &options);
    let flip = dualtile_geom::DAffine2::from_scale(dualtile_geom::Point::new(-1.0, 1.0));
    let mirrored = Shape { name: s2.name.clone(), outline: s2.outline.transformed(flip) };
    let f = FlowOptions::default();
    let mut found: Vec<(f64, f64, f64, f64, f64, String)> = all
        .par_iter()
        .flat_map(|scheme| {
            let mut out = Vec::new();
            for (is_mirrored, secondary) in [(false, &s2), (true, &mirrored)] {
                if let Some(mut c) = morph(&scheme.layout, &scheme.arcs, &s1, secondary, &options.morph) {
                    polish(&mut c, &options.morph);
                    let mut layout = scheme.layout.clone();
                    let r = flow(&mut layout, &c, &s1.outline, &c.s2_aligned, lambda, 64, &f);
                    let (p1, p2) = r.as_ref().map_or((c.solid.phi, c.hollow.phi), |r| (r.solid.phi, r.hollow.phi));
                    let what = format!(
                        "{} {:?} m {is_mirrored} area ratio {:.2}",
                        scheme.rule.name(),
                        scheme.indices,
                        c.t2.area() / c.t1.area()
                    );
                    out.push(((p1 / 0.15).max(p2 / 0.30), p1, p2, c.solid.phi, c.hollow.phi, what));
                }
            }
            out
        })
        .collect();
    found.sort_by(|x, y| x.0.total_cmp(&y.0));
    println!("{} schemes", all.len());
    for (s, p1, p2, q1, q2, what) in found.iter().take(8) {
        println!("  score {s:.3}: flow {p1:.3}/{p2:.3} from {q1:.3}/{q2:.3} {what}");
    }
    found.sort_by(|x, y| x.4.total_cmp(&y.4));
    for (s, p1, p2, q1, q2, what) in found.iter().take(3) {
        println!("  best start hollow: score {s:.3}: flow {p1:.3}/{p2:.3} from {q1:.3}/{q2:.3} {what}");
    }
}
