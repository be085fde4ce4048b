//! `dualtile shell … --optimize`: the FEM loop run on the shell itself, so connectors can be re-cut wider before
//! the wall is thickened; writes fem.json (with the iteration history), fem.vtu and stress.png next to the
//! optimised shell.stl, shell.3mf, shell.json, shell.png and midsurface.json.
use std::path::Path;

use clap::Args;
use dualtile_fem::stage::StageOptions;
use dualtile_fem::{Elastic, LoadCase};
use dualtile_shell::{MappedSurface, ModelSurface, ShellOptions, optimize_model_shell, optimize_shell};
use dualtile_tiling::Tiling;

use crate::commands::fem::strength_verdict;
use crate::failure::Failure;

#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Widen connectors, then thicken the wall, until the von Mises stress is below yield / safety factor (or a
    /// bound is hit); needs --fix and --load, as `dualtile fem` takes them.
    #[arg(long)]
    pub optimize: bool,
    /// Material profile for the FEM (with --optimize); it must carry E, ν and yield.
    #[arg(long, default_value = "pla", requires = "optimize")]
    pub material: String,
    /// Support for the FEM, e.g. `z<=2` (with --optimize; repeat for several).
    #[arg(long, value_name = "REGION", requires = "optimize")]
    pub fix: Vec<String>,
    /// Load for the FEM: `force=FX,FY,FZ@REGION`, `pressure=P[@REGION]` or `gravity` (with --optimize; repeat).
    #[arg(long, value_name = "LOAD", requires = "optimize")]
    pub load: Vec<String>,
    /// Required safety factor (with --optimize).
    #[arg(long, default_value_t = 1.0, requires = "optimize")]
    pub safety_factor: f64,
}

/// What the loop re-cuts: a primitive's surface, or a user's model with its flattening (computed once, reused by
/// every re-cut).
#[derive(Debug, Clone, Copy)]
pub enum Target<'a> {
    Primitive(&'a MappedSurface),
    Model(&'a ModelSurface),
}

pub fn run(
    args: &OptimizeArgs,
    set: &dualtile_profiles::ProfileSet,
    target: Target<'_>,
    tiling: &Tiling,
    options: &ShellOptions,
    out: &Path,
) -> Result<(), Failure> {
    let material = set.material(&args.material).map_err(Failure::user)?;
    let elastic = Elastic::from_material(&args.material, &material.profile).map_err(Failure::user)?;
    let case = LoadCase::parse(&args.fix, &args.load).map_err(Failure::user)?;
    if case.loads.is_empty() || case.supports.is_empty() {
        return Err(Failure::user(
            "--optimize needs a load case: add --fix (e.g. \"z<=2\") and --load (e.g. \"force=0,0,-100@z>=90\")",
        ));
    }
    let mut fem = StageOptions::default();
    fem.enhance.fem.required_safety_factor = args.safety_factor;
    let failure = |e: dualtile_shell::OptimizeError| {
        if e.is_user_error() { Failure::user(e) } else { Failure::Internal(anyhow::Error::new(e)) }
    };
    let optimized = match target {
        Target::Primitive(surface) => optimize_shell(surface, tiling, options, &case, &elastic, &fem),
        Target::Model(model) => optimize_model_shell(model, tiling, options, &case, &elastic, &fem),
    }
    .map_err(failure)?;
    let files = optimized.write(out, options.render_px, &fem.render).map_err(failure)?;
    for it in &optimized.outcome.json.iterations {
        println!(
            "iteration {}: {:?} ({} changed), volume {:.1} mm³, max von Mises {:.2} MPa",
            it.index, it.phase, it.changed, it.volume_mm3, it.max_von_mises_mpa
        );
    }
    if let Some(stop) = &optimized.outcome.json.stop {
        println!("stopped: {stop}");
    }
    let (r, s) = (&optimized.outcome.json.report, &optimized.shell.report);
    println!(
        "max von Mises {:.3} MPa, safety factor {:.2} (required {:.2}: {}); {} hollow tiles cut, volume {:.1} cm³ -> {}",
        r.max_von_mises_mpa,
        r.safety_factor,
        r.required_safety_factor,
        if r.passes { "passes" } else { "FAILS" },
        s.tiles_cut,
        s.volume_cm3,
        out.display()
    );
    for f in files {
        println!("{}", f.display());
    }
    strength_verdict(r)
}
