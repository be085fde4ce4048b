//! `dualtile panel`: a tiling made fabricable, clipped to an outline and extruded.
use std::path::PathBuf;

use dualtile_pattern::{
    BorderIslands, DEFAULT_SOLID_TILES, MAX_TILES, Outline, PanelError, PanelOptions, PatternError, PatternOptions,
    fabricate, panel, scale_for_tiles,
};

use crate::failure::Failure;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutlineArg {
    Rect,
    Circle,
}

/// `W×H` in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Size(f64, f64);

fn parse_size(text: &str) -> Result<Size, String> {
    let (w, h) = text
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("`{text}` is not WxH (two sizes in mm, e.g. 150x100)"))?;
    let parse = |s: &str, what: &str| match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("the {what} must be a positive size in mm, got {v}")),
        Err(_) => Err(format!("the {what} `{s}` is not a number")),
    };
    Ok(Size(parse(w, "width")?, parse(h, "height")?))
}

#[derive(Debug, clap::Args)]
pub struct PanelArgs {
    #[command(flatten)]
    pub source: super::tiling_source::TilingSource,
    /// Printer profile: sets the connector width and the default thickness.
    #[arg(long)]
    pub profile: String,
    /// Sheet material, for a laser profile's bridge width.
    #[arg(long)]
    pub material: Option<String>,
    /// Outline size in mm, `WxH`.
    #[arg(long, value_parser = parse_size, allow_hyphen_values = true)]
    pub size: Size,
    #[arg(long, value_enum, default_value_t = OutlineArg::Rect)]
    pub outline: OutlineArg,
    /// Panel thickness in mm [default: the profile's wall_thickness_mm].
    #[arg(long, allow_hyphen_values = true)]
    pub thickness: Option<f64>,
    /// Solid border inside the outline, mm.
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub border: f64,
    /// Scale the tiling by this factor before making it fabricable (connector widths stay as they are)
    /// [default: the scale that puts about 16 solid tiles inside the outline].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "tiles")]
    pub scale: Option<f64>,
    /// Pick the scale so that about N solid tiles fall inside the outline.
    #[arg(long, value_name = "N", value_parser = tile_count, allow_hyphen_values = true)]
    pub tiles: Option<usize>,
    /// Hollow islands the border cuts: `clip` them to the inner outline so the pattern runs to the frame, or leave
    /// them `solid`.
    #[arg(long, value_enum, default_value_t = BorderIslands::Clip)]
    pub border_islands: BorderIslands,
    /// Connector width in mm [default: from the profile].
    #[arg(long, allow_hyphen_values = true)]
    pub connector_width: Option<f64>,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Also load the profiles in this file or folder.
    #[arg(long)]
    pub profiles_dir: Option<PathBuf>,
}

/// A tile count for `--tiles`, 1 to [`MAX_TILES`].
pub(crate) fn tile_count(text: &str) -> Result<usize, String> {
    match text.trim().parse::<i64>() {
        Ok(n) if (1..=MAX_TILES as i64).contains(&n) => Ok(n as usize),
        Ok(n) => Err(format!("must be 1 to {MAX_TILES} tiles, got {n}")),
        Err(_) => Err(format!("`{text}` is not a whole number of tiles")),
    }
}

pub fn run(args: &PanelArgs) -> Result<(), Failure> {
    let set = super::profiles::load(args.profiles_dir.as_deref())?;
    let printer = &set.printer(&args.profile).map_err(Failure::user)?.profile;
    let material = match &args.material {
        Some(name) => Some(&set.material(name).map_err(Failure::user)?.profile),
        None => None,
    };
    let tiling = args.source.load(Some(&args.out))?;
    let outline = match args.outline {
        OutlineArg::Rect => Outline::Rect,
        OutlineArg::Circle => Outline::Circle,
    };
    let mut options = PanelOptions::sized(outline, args.size.0, args.size.1).for_profile(printer);
    if let Some(thickness) = args.thickness {
        options.thickness_mm = thickness;
    }
    options.border_mm = args.border;
    options.border_islands = args.border_islands;
    let panel_failure = |e: PanelError| match e {
        PanelError::Field { field, message } => {
            let flag = match field {
                "width_mm" | "height_mm" => "--size",
                "thickness_mm" => "--thickness",
                "border_mm" => "--border",
                "tiles" => "--tiles",
                _ => field,
            };
            Failure::user(format!("{flag}: {message}"))
        }
        other => Failure::user(other),
    };
    let mut pattern_options = PatternOptions::for_profile(printer, material);
    if let Some(width) = args.connector_width {
        pattern_options.connector_width_mm = width;
    }
    pattern_options.scale = if let Some(scale) = args.scale {
        scale
    } else {
        scale_for_tiles(&tiling, &options, args.tiles.unwrap_or(DEFAULT_SOLID_TILES)).map_err(panel_failure)?.0
    };
    let pattern = fabricate(&tiling, &pattern_options).map_err(|e| match e {
        PatternError::Scale(_) => Failure::user(format!("--scale: {e}")),
        other if args.scale.is_none() && args.connector_width.is_none() => Failure::user(format!(
            "{other} (at scale {:.3}, chosen for {} solid tiles: ask for fewer with --tiles)",
            pattern_options.scale,
            args.tiles.unwrap_or(DEFAULT_SOLID_TILES)
        )),
        other => Failure::user(format!("--connector-width: {other}")),
    })?;
    let made = panel(&pattern, &options).map_err(panel_failure)?;
    made.write(&args.out).map_err(|e| Failure::user(format!("{}: cannot write: {e}", args.out.display())))?;
    pattern
        .write_previews(&args.out)
        .map_err(|e| Failure::user(format!("{}: cannot write: {e}", args.out.display())))?;
    let summary = made.summary();
    println!(
        "{}/{}: {}×{} mm {} at scale {:.3}, {} holes ({} islands clipped by the border, {} left solid), {:.0} mm³ -> {}",
        tiling.primary,
        tiling.secondary,
        summary.width_mm,
        summary.height_mm,
        if outline == Outline::Rect { "rectangle" } else { "circle" },
        pattern_options.scale,
        summary.holes,
        summary.clipped_islands,
        summary.dropped_islands,
        summary.volume_mm3,
        args.out.join("panel.stl").display()
    );
    Ok(())
}
