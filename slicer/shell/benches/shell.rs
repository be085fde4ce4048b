//! Time from tiling + model to written shell for the sphere (100 mm, about 150 hollow tiles, 1.2 mm wall,
//! 1.5 mm connectors, 2 mm re-mesh edges): `cargo bench -p dualtile-shell`. Target: under 5 s on the 2-core build machine.
use std::path::Path;
use std::time::Instant;

use dualtile_shell::{Primitive, Scale, ShellOptions, choose_placement, shell_with_connector_widths};
use dualtile_tiling::Tiling;

/// CPU time of this thread so far (s), from Linux's schedstat; the bench is single-threaded, and on a machine shared
/// with other builds the CPU time is what a quiet machine's wall time would be.
fn cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(text.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

fn main() {
    let tiling = Tiling::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/camel-dog.tiling.json"))
        .expect("the fixture tiling reads");
    let mut options = ShellOptions::default();
    options.scale = Scale::Tiles(150);
    // The README command's profile (prusa-mk3s): 1.5 mm connectors.
    options.connector_width_mm = 1.5;
    let out = tempfile::tempdir().expect("a temporary folder");
    let (mut times, mut cpu_times) = (Vec::new(), Vec::new());
    // SHELL_BENCH_RUNS=1 for profiling one run.
    let runs: usize = std::env::var("SHELL_BENCH_RUNS").ok().and_then(|r| r.parse().ok()).unwrap_or(3).max(1);
    for run in 0..runs {
        let start = Instant::now();
        let cpu_start = cpu_seconds();
        let surface = Primitive::parse("sphere:100").expect("a valid primitive").surface(options.cut.edge_mm);
        // make_shell's two steps, timed apart.
        let placement = choose_placement(&surface, &tiling, &options).expect("a placement");
        let placed = start.elapsed().as_secs_f64();
        let cpu_placed = cpu_seconds();
        let widths = vec![options.connector_width_mm; tiling.tiling_vertices.len()];
        let shell = shell_with_connector_widths(&surface, &tiling, placement, &widths, &options).expect("the shell");
        let built = start.elapsed().as_secs_f64();
        let cpu_built = cpu_seconds();
        shell.write(out.path(), options.render_px).expect("files written");
        let seconds = start.elapsed().as_secs_f64();
        let cpu = cpu_start.zip(cpu_seconds()).map_or(f64::NAN, |(a, b)| b - a);
        cpu_times.push(cpu);
        let cpu_now = cpu_seconds();
        let span = |a: Option<f64>, b: Option<f64>| a.zip(b).map_or(f64::NAN, |(a, b)| b - a);
        println!(
            "run {run}: placement {placed:.2} s ({:.2} s CPU), cut + thicken + checks {:.2} s ({:.2} s CPU), files \
             {:.2} s ({:.2} s CPU)",
            span(cpu_start, cpu_placed),
            built - placed,
            span(cpu_placed, cpu_built),
            seconds - built,
            span(cpu_built, cpu_now),
        );
        times.push(seconds);
        let r = &shell.report;
        println!(
            "run {run}: {seconds:.2} s wall, {cpu:.2} s CPU  tiles {} (left solid {})  volume {:.1} cm³  {} triangles  thinnest wall {:.3} mm",
            r.tiles_cut, r.tiles_left_solid, r.volume_cm3, r.body.triangles, r.min_wall_mm
        );
    }
    times.sort_by(f64::total_cmp);
    cpu_times.sort_by(f64::total_cmp);
    println!(
        "sphere:100, 150 tiles, tiling + model -> written shell: median {:.2} s wall, {:.2} s CPU (target < 5 s)",
        times[times.len() / 2],
        cpu_times[cpu_times.len() / 2]
    );
}
