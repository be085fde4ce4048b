//! Slicing benchmark: a 100 mm sphere shell with a 1.2 mm wall, about 100k
//! triangles, on the Prusa MK3S profile with PLA and automatic supports.
//! Prints the time of each stage and the peak resident memory (VmHWM).
//!
//! `cargo bench -p dualtile-tests --bench slice_sphere`
//! Set `DUALTILE_BENCH_STL=path.stl` to also write the mesh, e.g. to slice
//! the same part with another slicer.
use std::time::Instant;

use dualtile_gcode::{WriterOptions, write};
use dualtile_mesh::{Vec3, shapes};
use dualtile_profiles::{Material, ProfileSet};
use dualtile_slice::{SliceOptions, layers, place::place_on_bed, regions, slice, toolpath};

fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn main() {
    let set = ProfileSet::builtin().expect("profiles");
    let printer = set.fdm_printer("prusa-mk3s").expect("mk3s");
    let Material::Filament(filament) = &set.material("pla").expect("pla").profile else { panic!("pla is a filament") };
    let started = Instant::now();
    let shell = shapes::sphere_shell(Vec3::ZERO, 50.0, 1.2, 112, 224);
    println!("mesh: {} triangles, {:.0} mm³", shell.triangles.len(), shell.volume());
    if let Ok(path) = std::env::var("DUALTILE_BENCH_STL") {
        std::fs::write(&path, shell.to_binary_stl()).expect("write STL");
        println!("wrote {path}");
    }
    let placed = place_on_bed(&shell, &printer.bed, None).expect("fits");
    // The stages one by one, for their times; then the whole `slice` as users call it.
    let options = SliceOptions::default();
    let config = dualtile_slice::Config { printer, filament, options: &options };
    let t = Instant::now();
    let stack = layers::slice_mesh(&placed, printer.layers.first_layer_height_mm, printer.layers.layer_height_mm, 0.5);
    println!("  layers: {:.2} s", t.elapsed().as_secs_f64());
    let t = Instant::now();
    let regions = regions::classify(&stack, &config);
    println!("  perimeters, surfaces and supports: {:.2} s", t.elapsed().as_secs_f64());
    let t = Instant::now();
    let _ = toolpath::plan(&stack, &regions, &config);
    println!("  move plan: {:.2} s", t.elapsed().as_secs_f64());
    drop(regions);
    let t0 = Instant::now();
    let sliced = slice(&placed, printer, filament, &options).expect("slices");
    let slicing = t0.elapsed();
    let t1 = Instant::now();
    let gcode = write(&sliced.plan, printer, filament, &WriterOptions::default()).expect("writes");
    let writing = t1.elapsed();
    println!("layers: {}", sliced.plan.layers.len());
    println!("slice (layers, regions, supports, moves): {:.2} s", slicing.as_secs_f64());
    println!("G-code + estimate: {:.2} s ({} MB)", writing.as_secs_f64(), gcode.text.len() / 1_000_000);
    println!("total including mesh generation: {:.2} s", started.elapsed().as_secs_f64());
    println!("estimated print time: {}", dualtile_gcode::writer::duration(gcode.time_s));
    println!("filament: {:.2} m, {:.1} g", gcode.filament_mm / 1000.0, gcode.filament_g);
    if let Some(peak) = peak_rss_mib() {
        println!("peak memory (VmHWM): {peak:.0} MiB");
    }
}
