//! `dualtile shell`: a tiling laid over a model or a built-in primitive, hollow tiles cut, a closed shell out.
use std::path::PathBuf;

use clap::Args;
use dualtile_shell::{
    Primitive, Scale, ShellOptions, load_model, make_model_shell, make_shell, map_model, parse_seam_direction,
};

use crate::failure::Failure;

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("surface").required(true).args(["model", "primitive"])))]
pub struct ShellArgs {
    #[command(flatten)]
    pub source: super::tiling_source::TilingSource,
    /// A model to texture: .obj, .stl or .3mf.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// A built-in surface, size in mm after the colon: sphere:100, cylinder:80x120 (open lampshade),
    /// bowl:100 or bowl:100x30 (diameter x depth), vase:80x150.
    #[arg(long)]
    pub primitive: Option<String>,
    /// Printer profile: wall thickness and connector width come from its [fabrication] section.
    #[arg(long)]
    pub profile: String,
    /// About this many hollow tiles cut through the wall.
    #[arg(long, conflicts_with = "period", value_parser = clap::value_parser!(u32).range(1..=20000))]
    pub tiles: Option<u32>,
    /// Length of the tiling's first lattice vector on the surface (mm), instead of --tiles.
    #[arg(long)]
    pub period: Option<f64>,
    /// Wall thickness (mm) instead of the profile's.
    #[arg(long)]
    pub wall: Option<f64>,
    /// Where a closed model's seam goes: an axis (-z, the bottom, is the default; +x, y, ...), bottom, top, or a
    /// direction x,y,z (models only; primitives wrap seamlessly, open models need no seam).
    #[arg(long, default_value = "-z", allow_hyphen_values = true)]
    pub seam: String,
    /// Longest triangle edge of the re-meshed surface (mm).
    #[arg(long, default_value_t = 2.0)]
    pub edge: f64,
    /// Folder for shell.stl, shell.3mf, shell.json, shell.png and midsurface.json (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Also load the profiles in this file or folder.
    #[arg(long = "profiles")]
    pub profiles_dir: Option<PathBuf>,
    #[command(flatten)]
    pub fem: super::shell_optimize::OptimizeArgs,
}

pub fn run(args: &ShellArgs) -> Result<(), Failure> {
    let set = super::profiles::load(args.profiles_dir.as_deref())?;
    let printer = &set.printer(&args.profile).map_err(Failure::user)?.profile;
    let fabrication = printer.fabrication();
    let tiling = args.source.load(Some(&args.out))?;
    let mut options = ShellOptions::default();
    options.wall_mm = args.wall.unwrap_or(fabrication.wall_thickness_mm);
    options.connector_width_mm = fabrication.connector_width_mm;
    options.scale = match (args.tiles, args.period) {
        (_, Some(period)) => Scale::PeriodMm(period),
        (Some(n), None) => Scale::Tiles(n as usize),
        (None, None) => Scale::Tiles(150),
    };
    options.cut.edge_mm = args.edge;
    let shell = match (&args.primitive, &args.model) {
        (Some(spec), _) => {
            let surface = Primitive::parse(spec).map_err(Failure::user)?.surface(args.edge);
            if args.fem.optimize {
                let target = super::shell_optimize::Target::Primitive(&surface);
                return super::shell_optimize::run(&args.fem, &set, target, &tiling, &options, &args.out);
            }
            make_shell(&surface, &tiling, &options).map_err(Failure::user)?
        }
        (None, Some(path)) => {
            let mut param = dualtile_shell::model_param_options();
            param.seam_direction = parse_seam_direction(&args.seam).map_err(Failure::user)?;
            let (mesh, report) = load_model(path).map_err(Failure::user)?;
            if report.unit_scale != 1.0 {
                eprintln!(
                    "note: {} looked like it was not in millimetres; scaled by {}",
                    path.display(),
                    report.unit_scale
                );
            }
            tracing::info!(?report, "model checked");
            let in_file = |e: &dyn std::fmt::Display| Failure::user(format!("{}: {e}", path.display()));
            let model = map_model(&mesh, Some(report), &param, options.wall_mm).map_err(|e| in_file(&e))?;
            if args.fem.optimize {
                let target = super::shell_optimize::Target::Model(&model);
                return super::shell_optimize::run(&args.fem, &set, target, &tiling, &options, &args.out);
            }
            make_model_shell(&model, &tiling, &options).map_err(|e| in_file(&e))?
        }
        (None, None) => unreachable!("clap requires --model or --primitive"),
    };
    shell.write(&args.out, options.render_px).map_err(Failure::user)?;
    let r = &shell.report;
    println!(
        "{} hollow tiles cut ({} of them clipped at a seam or rim; {} left solid, {} of them too near a seam or rim), \
         {:.1} % of the surface uncut, volume {:.1} cm³, size {:.1} x {:.1} x {:.1} mm, thinnest wall {:.2} mm -> {}",
        r.tiles_cut,
        r.tiles_clipped,
        r.tiles_left_solid,
        r.tiles_left_solid_at_boundary,
        100.0 * r.uncut_area_fraction,
        r.volume_cm3,
        r.size_mm[0],
        r.size_mm[1],
        r.size_mm[2],
        r.min_wall_mm,
        args.out.display()
    );
    Ok(())
}
