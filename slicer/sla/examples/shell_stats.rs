//! Support statistics for a sphere shell on the SL1S, for tuning:
//! `cargo run --release -p dualtile-sla --example shell_stats -- [DIAMETER_MM]`.
use std::time::Instant;

use dualtile_mesh::{Vec3, shapes};
use dualtile_profiles::ProfileSet;
use dualtile_sla::tree::Foot;
use dualtile_sla::{SlaOptions, plan};

fn main() {
    let d: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(30.0);
    let set = ProfileSet::builtin().unwrap();
    let printer = set.sla_printer("prusa-sl1s").unwrap();
    let shell = shapes::sphere_shell(Vec3::ZERO, d / 2.0, 1.2, 64, 128);
    let t = Instant::now();
    let p = plan(&shell, printer, &SlaOptions::default()).unwrap();
    let on_model = p.tree.pillars.iter().filter(|q| matches!(q.foot, Foot::Model { .. })).count();
    let tall = p.tree.pillars.iter().filter(|q| q.shaft.is_some_and(|(lo, hi)| hi - lo > 15.0)).count();
    println!(
        "{} layers, {} points, {} pillars ({} on the model, {} with shafts > 15 mm), {} braces, {} dropped, {} unbraced; {:.2} s",
        p.layers.len(),
        p.points.len(),
        p.tree.pillars.len(),
        on_model,
        tall,
        p.tree.braces.len(),
        p.tree.dropped_points,
        p.tree.unbraced_tall_pillars,
        t.elapsed().as_secs_f64()
    );
    let max_layer = p.points.iter().map(|q| q.layer).max().unwrap_or(0);
    println!("highest point at layer {max_layer} (z {:.2} mm)", max_layer as f64 * p.layer_height_mm);
    let k = p.layers.len() * 7 / 8;
    let l = &p.layers[k];
    println!("layer {k}: {} parts, {} holes, area {:.2}", l.part.parts.len(), l.part.hole_count(), l.part.area());
    let below = &p.layers[k - 1].part;
    let grown = below.offset(0.05, dualtile_geom::Join::Miter { min_angle_rad: 0.5 });
    let u = l.part.difference(&grown);
    println!(
        "holes: {:.4} below, {:.4} here, {:.4} grown; unsupported {:.4} mm² in {} parts",
        below.parts[0].holes[0].area(),
        l.part.parts[0].holes[0].area(),
        grown.parts[0].holes.first().map_or(0.0, dualtile_geom::Polygon::area),
        u.area(),
        u.parts.len()
    );
}
