//! Prints how much of a shell the pattern covers (shell.json's `uncut_area_fraction` and what it comes from) for
//! a primitive or a model, with the camel/dog tiling of the tests.
//!
//! `cargo run --release -p dualtile-shell --example coverage -- sphere:100 150 [EDGE_MM] [OUT_DIR]`
//! `cargo run --release -p dualtile-shell --example coverage -- models/pebble.obj 60`
use std::path::Path;
use std::time::Instant;

use dualtile_shell::{Primitive, Scale, ShellOptions, load_model, make_model_shell, make_shell, map_model};
use dualtile_tiling::Tiling;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let what = args.first().map_or("sphere:100", String::as_str);
    let tiles: usize = args.get(1).map_or(Ok(150), |s| s.parse())?;
    let edge: f64 = args.get(2).map_or(Ok(2.0), |s| s.parse())?;
    let tiling = Tiling::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/camel-dog.tiling.json"))?;
    let mut options = ShellOptions::default();
    options.scale = Scale::Tiles(tiles);
    options.connector_width_mm = 1.5;
    options.cut.edge_mm = edge;
    // Overrides for measuring what the stretch limits cost.
    let env = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(a) = env("MAX_ANISOTROPY") {
        options.cut.max_anisotropy = a;
    }
    if let Some(m) = env("MIN_STRETCH") {
        options.cut.min_stretch = m;
    }
    let started = Instant::now();
    let shell = if what.contains(':') {
        make_shell(&Primitive::parse(what)?.surface(edge), &tiling, &options)?
    } else {
        let (mesh, repair) = load_model(Path::new(what))?;
        let mut param = dualtile_shell::model_param_options();
        if let Some(b) = env("SEAM_BRANCHES") {
            param.max_seam_branches = b as usize;
        }
        let model = map_model(&mesh, Some(repair), &param, options.wall_mm)?;
        make_model_shell(&model, &tiling, &options)?
    };
    let seconds = started.elapsed().as_secs_f64();
    let r = &shell.report;
    println!(
        "{what} tiles {tiles} edge {edge}: cut {} (clipped {}), left solid {} ({} at the outline), uncut {:.3}, \
         bands {:.3}, spacing {:.2} mm, genus {}, volume {:.1} cm3, thinnest {:.3} mm, {seconds:.2} s",
        r.tiles_cut,
        r.tiles_clipped,
        r.tiles_left_solid,
        r.tiles_left_solid_at_boundary,
        r.uncut_area_fraction,
        r.coverage.band_area_fraction,
        r.coverage.pattern_spacing_mm,
        r.body.genus,
        r.volume_cm3,
        r.min_wall_mm,
    );
    if let Some(out) = args.get(3) {
        shell.write(Path::new(out), 400)?;
    }
    Ok(())
}
