//! `dualtile fem`: the strength check (and with `--optimize` the thickening loop) of a `dualtile shell` output.
use std::path::PathBuf;

use clap::Args;
use dualtile_fem::stage::{self, StageError, StageOptions};
use dualtile_fem::{Elastic, ElementOrder, LoadCase, ShellOptions};

use crate::failure::Failure;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OrderArg {
    /// 10-node tetrahedra, one layer through the wall (accurate in bending).
    Quadratic,
    /// 4-node tetrahedra, two layers through the wall (fast, but stiff in bending).
    Linear,
}

#[derive(Debug, Args)]
pub struct FemArgs {
    /// A `dualtile shell` output folder; its midsurface.json (mid-surface, wall thickness, connectors) is analysed.
    #[arg(long)]
    pub shell: PathBuf,
    /// Material profile name; it must carry elastic properties (E, ν, yield).
    #[arg(long, default_value = "pla")]
    pub material: String,
    /// Support: nodes where an axis comparison holds are held, e.g. `z<=2` or `x>=0&x<=10`; append `:xy` to hold only
    /// some components. Repeat for several supports.
    #[arg(long, value_name = "REGION")]
    pub fix: Vec<String>,
    /// Load: `force=FX,FY,FZ@REGION` (N, spread over the region's outer surface), `pressure=P[@REGION]` (MPa on
    /// the outer surface) or `gravity`. Repeat for several loads.
    #[arg(long, value_name = "LOAD")]
    pub load: Vec<String>,
    /// Thicken the wall where the stress exceeds yield / safety factor until it does not (or a bound is hit).
    #[arg(long)]
    pub optimize: bool,
    /// Required safety factor: the part passes when yield / max von Mises reaches it.
    #[arg(long, default_value_t = 1.0)]
    pub safety_factor: f64,
    /// Element order.
    #[arg(long, value_enum, default_value_t = OrderArg::Quadratic)]
    pub order: OrderArg,
    /// Output folder for fem.json, fem.vtu and stress.png (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Also load the profiles in this file or folder.
    #[arg(long)]
    pub profiles_dir: Option<PathBuf>,
}

fn failure(e: StageError) -> Failure {
    if e.is_user_error() { Failure::user(e) } else { Failure::Internal(anyhow::Error::new(e)) }
}

pub fn run(args: &FemArgs) -> Result<(), Failure> {
    let set = super::profiles::load(args.profiles_dir.as_deref())?;
    let material = set.material(&args.material).map_err(Failure::user)?;
    let elastic = Elastic::from_material(&args.material, &material.profile).map_err(Failure::user)?;
    let case = LoadCase::parse(&args.fix, &args.load).map_err(Failure::user)?;
    if case.loads.is_empty() {
        return Err(Failure::user("no load given: add one such as `--load \"force=0,0,-1000@z>=90\"`"));
    }
    let mid = stage::read_shell_dir(&args.shell).map_err(failure)?;
    let mut options = StageOptions::default();
    options.optimize = args.optimize;
    options.enhance.fem.required_safety_factor = args.safety_factor;
    (options.enhance.fem.order, options.shell) = match args.order {
        OrderArg::Quadratic => (ElementOrder::Quadratic, ShellOptions::with_layers(1)),
        OrderArg::Linear => (ElementOrder::Linear, ShellOptions::with_layers(2)),
    };
    let outcome = stage::run(&mid, &case, &elastic, &options).map_err(failure)?;
    let files = stage::write(&args.out, &outcome, args.optimize.then_some(&mid), &options.render).map_err(failure)?;
    let r = &outcome.json.report;
    if args.optimize {
        for it in &outcome.json.iterations {
            println!(
                "iteration {}: {:?}, volume {:.1} mm³, max von Mises {:.2} MPa",
                it.index, it.phase, it.volume_mm3, it.max_von_mises_mpa
            );
        }
        if let Some(stop) = &outcome.json.stop {
            println!("stopped: {stop}");
        }
        for note in &outcome.json.notes {
            println!("note: {note}");
        }
    }
    let at = r.max_von_mises_at;
    println!(
        "max von Mises {:.3} MPa at ({:.1}, {:.1}, {:.1}) mm, safety factor {:.2} (required {:.2}: {}), max displacement {:.4} mm, \
         {} dofs, solved in {:.2} s",
        r.max_von_mises_mpa,
        at[0],
        at[1],
        at[2],
        r.safety_factor,
        r.required_safety_factor,
        if r.passes { "passes" } else { "FAILS" },
        r.max_displacement_mm,
        r.dofs,
        r.solve_s
    );
    for f in files {
        println!("{}", f.display());
    }
    strength_verdict(r)
}

/// Exit 3 with `FAILS: …` when the (final) part is weaker than required;
/// the figures and files above are printed and written either way.
pub fn strength_verdict(r: &dualtile_fem::StressReport) -> Result<(), Failure> {
    if r.passes {
        return Ok(());
    }
    Err(Failure::StrengthFails(format!(
        "max von Mises {:.2} MPa gives a safety factor of {:.2}, below the required {:.2}",
        r.max_von_mises_mpa, r.safety_factor, r.required_safety_factor
    )))
}
