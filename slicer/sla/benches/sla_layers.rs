//! Layers per second for a 75 mm sphere shell (1.2 mm wall) at the shipped
//! SL1S profile's full resolution (1620 × 2560 px, 0.05 mm layers).
//!
//! 75 mm is the largest "100 mm class" sphere whose pad fits the SL1S's
//! 82.6 mm short side. Run: `cargo bench -p dualtile-sla --bench sla_layers`
//! (set `SLA_BENCH_DIAMETER_MM` to try another size).
use std::io::Cursor;
use std::time::Instant;

use dualtile_mesh::{Vec3, shapes};
use dualtile_profiles::{Material, ProfileSet};
use dualtile_sla::archive::{ArchiveMeta, write_sl1};
use dualtile_sla::{SlaOptions, plan, rasterize_layer, render};

fn main() {
    // Stage timings from the library's debug events: RUST_LOG=dualtile_sla=debug.
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let diameter: f64 = std::env::var("SLA_BENCH_DIAMETER_MM").ok().and_then(|s| s.parse().ok()).unwrap_or(75.0);
    let set = ProfileSet::builtin().expect("shipped profiles load");
    let printer = set.sla_printer("prusa-sl1s").expect("SL1S profile").clone();
    let Material::Resin(resin) = set.material("standard-resin").expect("resin").profile.clone() else {
        panic!("standard-resin is not a resin")
    };
    let shell = shapes::sphere_shell(Vec3::ZERO, diameter / 2.0, 1.2, 128, 256);
    println!(
        "sphere shell: {diameter} mm, wall 1.2 mm, {} triangles; display {}×{} px; threads {}",
        shell.triangles.len(),
        printer.display.pixels_x,
        printer.display.pixels_y,
        rayon::current_num_threads()
    );

    let t = Instant::now();
    let planned = plan(&shell, &printer, &SlaOptions::default()).expect("the shell fits the SL1S");
    let plan_s = t.elapsed().as_secs_f64();
    let n = planned.layers.len();
    println!(
        "plan (sections, {} support points, {} pillars, {} braces, layer regions): {plan_s:.2} s",
        planned.points.len(),
        planned.tree.pillars.len(),
        planned.tree.braces.len()
    );

    // Rasterisation alone, on one thread, over a spread of layers.
    let sample: Vec<usize> = (0..n).step_by((n / 64).max(1)).collect();
    let t = Instant::now();
    let mut lit = 0.0;
    for &i in &sample {
        lit += rasterize_layer(&planned, &planned.layers[i]).lit_pixels();
    }
    let raster_s = t.elapsed().as_secs_f64();
    println!(
        "rasterise only, 1 thread: {:.1} layers/s ({} layers sampled, lit {lit:.0} px)",
        sample.len() as f64 / raster_s,
        sample.len()
    );

    let t = Instant::now();
    let layers = render(&planned).expect("renders");
    let render_s = t.elapsed().as_secs_f64();
    let bytes: usize = layers.iter().map(|l| l.png.len()).sum();
    println!(
        "rasterise + PNG, all threads: {n} layers in {render_s:.2} s = {:.1} layers/s ({:.1} KiB/layer)",
        n as f64 / render_s,
        bytes as f64 / n as f64 / 1024.0
    );

    let t = Instant::now();
    let mut out = Cursor::new(Vec::with_capacity(bytes + (1 << 20)));
    let stats = write_sl1(
        &mut out,
        &planned,
        &layers,
        &printer,
        &resin,
        &ArchiveMeta::new("shell", "prusa-sl1s", "standard-resin"),
    )
    .expect("writes");
    let write_s = t.elapsed().as_secs_f64();
    println!(
        "zip + thumbnails: {write_s:.2} s, {:.1} MiB; est. print {:.1} h, {:.1} ml",
        out.get_ref().len() as f64 / (1 << 20) as f64,
        stats.print_time_s / 3600.0,
        stats.used_material_ml
    );
    let total = plan_s + render_s + write_s;
    println!("end to end: {total:.2} s = {:.1} layers/s", n as f64 / total);
}
