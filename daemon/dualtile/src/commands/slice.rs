//! `dualtile slice`: a mesh file to `<name>.gcode` and `<name>-layers.png`.
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use dualtile_gcode::{Thumbnail, WriterOptions};
use dualtile_geom::Point;
use dualtile_mesh::Mesh;
use dualtile_profiles::{Material, Printer};
use dualtile_slice::{SliceError, SliceOptions, SupportMode, place::place_on_bed, preview};

use crate::failure::Failure;

#[derive(Debug, clap::Args)]
pub struct SliceArgs {
    /// The mesh: .stl (binary or ASCII), .obj or .3mf.
    #[arg(long)]
    pub mesh: PathBuf,
    /// Printer profile name, e.g. `prusa-mk3s` (FDM) or `prusa-sl1s` (SLA).
    #[arg(long)]
    pub profile: String,
    /// Material profile name [default: `pla` for FDM, `standard-resin` for SLA].
    #[arg(long)]
    pub material: Option<String>,
    /// Where supports may be generated.
    #[arg(long, value_enum, default_value_t = Supports::Auto)]
    pub supports: Supports,
    /// Where the model's XY bounding-box centre goes, in bed millimetres (`X,Y`); default the bed centre.
    #[arg(long, value_parser = parse_point)]
    pub center: Option<Point>,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Also load the profiles in this file or folder.
    #[arg(long)]
    pub profiles_dir: Option<PathBuf>,
    /// SLA: keep the mesh's orientation or choose the one needing least support.
    #[arg(long, value_enum, default_value_t = super::slice_sla::OrientArg::Keep)]
    pub orient: super::slice_sla::OrientArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Supports {
    Auto,
    Off,
    Buildplate,
}

fn parse_point(text: &str) -> Result<Point, String> {
    let (x, y) = text.split_once(',').ok_or_else(|| format!("`{text}` is not X,Y"))?;
    let parse = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match (parse(x), parse(y)) {
        (Some(x), Some(y)) => Ok(Point::new(x, y)),
        _ => Err(format!("`{text}` is not two numbers X,Y")),
    }
}

pub fn run(args: &SliceArgs) -> Result<(), Failure> {
    let set = super::profiles::load(args.profiles_dir.as_deref())?;
    let printer = match &set.printer(&args.profile).map_err(Failure::user)?.profile {
        Printer::Fdm(p) => p,
        Printer::Sla(sla) => return super::slice_sla::run(args, &set, sla),
        other @ Printer::Laser(_) => {
            return Err(Failure::user(format!("`{}` is a {} profile, not an FDM printer", args.profile, other.kind())));
        }
    };
    let material = args.material.as_deref().unwrap_or("pla");
    let filament = match &set.material(material).map_err(Failure::user)?.profile {
        Material::Filament(f) => f,
        other => {
            return Err(Failure::user(format!(
                "`{}` is a {} material; an FDM print needs a filament",
                material,
                other.kind()
            )));
        }
    };
    let mesh = Mesh::read(&args.mesh).map_err(|e| Failure::user(format!("{}: {e}", args.mesh.display())))?;
    let placed = place_on_bed(&mesh, &printer.bed, args.center).map_err(Failure::user)?;
    let mut options = SliceOptions::default();
    options.supports = match args.supports {
        Supports::Auto => SupportMode::Auto,
        Supports::Off => SupportMode::Off,
        Supports::Buildplate => SupportMode::BuildplateOnly,
    };
    let sliced = dualtile_slice::slice(&placed, printer, filament, &options).map_err(|e| match e {
        SliceError::EmptyMesh | SliceError::NothingToPrint | SliceError::DoesNotFit { .. } => Failure::user(e),
        other => Failure::Internal(anyhow::Error::new(other)),
    })?;
    let mut writer = WriterOptions::default();
    for (width, height) in [(16, 16), (220, 124)] {
        let png = preview::thumbnail_png(&sliced.plan, width, height).context("rendering a thumbnail")?;
        writer.thumbnails.push(Thumbnail { width, height, png });
    }
    let gcode = dualtile_gcode::write(&sliced.plan, printer, filament, &writer).map_err(Failure::user)?;
    let layers_png = preview::layers_png(&sliced.plan, &preview::chosen_layers(&sliced.plan), 400)
        .context("rendering the layer preview")?;

    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let name = stem(&args.mesh);
    let gcode_path = args.out.join(format!("{name}.gcode"));
    let png_path = args.out.join(format!("{name}-layers.png"));
    std::fs::write(&gcode_path, &gcode.text).with_context(|| format!("writing {}", gcode_path.display()))?;
    std::fs::write(&png_path, layers_png).with_context(|| format!("writing {}", png_path.display()))?;
    println!("{}", gcode_path.display());
    println!("{}", png_path.display());
    println!(
        "{} layers, estimated {} , filament {:.2} m ({:.1} g)",
        sliced.plan.layers.len(),
        dualtile_gcode::writer::duration(gcode.time_s),
        gcode.filament_mm / 1000.0,
        gcode.filament_g
    );
    Ok(())
}

fn stem(path: &Path) -> String {
    path.file_stem().map_or_else(|| "model".to_owned(), |s| s.to_string_lossy().into_owned())
}
