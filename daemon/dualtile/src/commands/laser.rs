//! `dualtile laser`: a tiling (or two shapes) → the one-piece laser-cut sheet.
use std::path::PathBuf;

use clap::Args;
use dualtile_laser::{BorderIslands, LaserError, LaserJob, LaserOptions, scale_for_tiles};
use dualtile_pattern::DEFAULT_SOLID_TILES;
use dualtile_profiles::Material;

use crate::failure::Failure;

#[derive(Debug, Args)]
pub struct LaserArgs {
    #[command(flatten)]
    pub source: super::tiling_source::TilingSource,
    /// Sheet size in mm, WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_size, default_value = "300x200")]
    pub sheet: [f64; 2],
    /// Laser cutter profile.
    #[arg(long, default_value = "generic-co2-40w")]
    pub profile: String,
    /// Sheet material profile (the cutter must have settings for it).
    #[arg(long)]
    pub material: String,
    /// Output folder for cut.svg, cut.dxf, laser.json and preview.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Kerf in mm (default: the cutter profile's for the material).
    #[arg(long)]
    pub kerf: Option<f64>,
    /// Bridge width in mm (default and minimum: the material's min_bridge_width_mm).
    #[arg(long)]
    pub bridge: Option<f64>,
    /// Width of the frame strips along the sheet edges, mm.
    #[arg(long, default_value_t = 8.0)]
    pub frame: f64,
    /// Scale of the tiling on the sheet [default: the scale that puts about 16 solid tiles on the sheet].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "tiles")]
    pub scale: Option<f64>,
    /// Pick the scale so that about N solid tiles fall on the sheet.
    #[arg(long, value_name = "N", value_parser = super::panel::tile_count, allow_hyphen_values = true)]
    pub tiles: Option<usize>,
    /// Tiles the frames cut: `clip` them at the frames (each stays joined to its piece by its own bridges, or
    /// changes sides), or join them whole to the frame (`solid`).
    #[arg(long, value_enum, default_value_t = BorderIslands::Clip)]
    pub border_islands: BorderIslands,
    /// Also load the profiles in this file or folder.
    #[arg(long)]
    pub profiles_dir: Option<PathBuf>,
}

fn parse_size(s: &str) -> Result<[f64; 2], String> {
    let (w, h) = s.split_once(['x', 'X', '×']).ok_or_else(|| format!("expected WIDTHxHEIGHT in mm, got `{s}`"))?;
    let num = |t: &str| t.trim().parse::<f64>().map_err(|_| format!("`{t}` is not a number of mm"));
    Ok([num(w)?, num(h)?])
}

pub fn run(args: &LaserArgs) -> Result<(), Failure> {
    let set = super::profiles::load(args.profiles_dir.as_deref())?;
    let cutter = set.laser_cutter(&args.profile).map_err(Failure::user)?;
    let material = set.material(&args.material).map_err(Failure::user)?;
    let Material::Sheet(sheet) = &material.profile else {
        return Err(Failure::user(format!(
            "`{}` is a {} material; a laser cuts sheets",
            args.material,
            material.profile.kind()
        )));
    };
    let tiling = args.source.load(None)?;
    let scale = if let Some(scale) = args.scale {
        scale
    } else {
        scale_for_tiles(&tiling, args.sheet, args.tiles.unwrap_or(DEFAULT_SOLID_TILES)).map_err(laser_failure)?.0
    };
    let options = LaserOptions::default()
        .with_sheet(args.sheet[0], args.sheet[1])
        .with_kerf(args.kerf)
        .with_bridge_width(args.bridge)
        .with_frame(args.frame)
        .with_scale(scale)
        .with_border_islands(args.border_islands);
    let job = LaserJob::plan(&tiling, cutter, &args.material, sheet, &options).map_err(laser_failure)?;
    job.write(&args.out).map_err(|e| Failure::user(format!("{}: cannot write: {e}", args.out.display())))?;
    let report = job.report();
    println!(
        "scale {:.3}: {} pieces, {} bridges (narrowest {:.2} mm), cut {:.0} mm, about {:.1} min -> {}",
        scale,
        report.piece_count,
        report.bridge_count,
        report.min_bridge_width_mm.unwrap_or(0.0),
        report.total_cut_length_mm,
        report.estimated_time_s / 60.0,
        args.out.display()
    );
    Ok(())
}

fn laser_failure(error: LaserError) -> Failure {
    match error {
        LaserError::NotCheckerboard { .. } => Failure::Internal(anyhow::Error::new(error)),
        other => Failure::user(other),
    }
}
