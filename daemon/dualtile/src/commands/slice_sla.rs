//! The SLA branch of `dualtile slice`: mesh → `DIR/<name>.sl1` + `DIR/<name>-preview.png`.
use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use dualtile_mesh::Mesh;
use dualtile_profiles::{Material, ProfileSet, SlaPrinter};
use dualtile_sla::archive::{ArchiveMeta, write_sl1};
use dualtile_sla::{Orient, SlaError, SlaOptions};

use super::slice::{SliceArgs, Supports};
use crate::failure::Failure;

/// `--orient`: how an SLA part is turned before printing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OrientArg {
    /// As modelled.
    Keep,
    /// The candidate needing the least supported area.
    Auto,
}

pub fn run(args: &SliceArgs, set: &ProfileSet, printer: &SlaPrinter) -> Result<(), Failure> {
    if args.center.is_some() {
        return Err(Failure::user("--center is for FDM beds; an SLA part is always centred on the display"));
    }
    let material_name = args.material.as_deref().unwrap_or("standard-resin");
    let material = set.material(material_name).map_err(Failure::user)?;
    let Material::Resin(resin) = &material.profile else {
        return Err(Failure::user(format!(
            "`{material_name}` is a {} material; an SLA print needs a resin",
            material.profile.kind()
        )));
    };
    let mut options = SlaOptions::default();
    options.orient = match args.orient {
        OrientArg::Keep => Orient::Keep,
        OrientArg::Auto => Orient::Auto,
    };
    options.supports = match args.supports {
        Supports::Auto => true,
        Supports::Off => false,
        Supports::Buildplate => {
            return Err(Failure::user(
                "--supports buildplate is FDM-only: SLA pillars may land on the part; use auto or off",
            ));
        }
    };
    let mesh = Mesh::read(&args.mesh).map_err(|e| Failure::user(format!("{}: {e}", args.mesh.display())))?;

    let started = Instant::now();
    let plan = dualtile_sla::plan(&mesh, printer, &options).map_err(sla_failure)?;
    let layers = dualtile_sla::render(&plan).map_err(sla_failure)?;
    let name = stem(&args.mesh);
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let archive_path = args.out.join(format!("{name}.sl1"));
    let file = std::fs::File::create(&archive_path).with_context(|| format!("creating {}", archive_path.display()))?;
    let meta = ArchiveMeta::new(&name, &args.profile, material_name);
    let stats = write_sl1(std::io::BufWriter::new(file), &plan, &layers, printer, resin, &meta).map_err(sla_failure)?;
    let preview_path = args.out.join(format!("{name}-preview.png"));
    let preview = dualtile_sla::preview::render(&plan, 1200, 900).map_err(sla_failure)?;
    std::fs::write(&preview_path, preview).with_context(|| format!("writing {}", preview_path.display()))?;

    let tree = &plan.tree;
    println!("{}", archive_path.display());
    println!("{}", preview_path.display());
    println!(
        "{} layers, {} support points, {} pillars, {} braces; estimated {:.0} min, resin {:.2} ml; {:.1} s",
        stats.layers,
        plan.points.len(),
        tree.pillars.len(),
        tree.braces.len(),
        stats.print_time_s / 60.0,
        stats.used_material_ml,
        started.elapsed().as_secs_f64()
    );
    if tree.dropped_points > 0 {
        tracing::warn!("{} support points could not be reached without passing through the part", tree.dropped_points);
    }
    Ok(())
}

fn stem(path: &Path) -> String {
    path.file_stem().map_or_else(|| "part".to_owned(), |s| s.to_string_lossy().into_owned())
}

/// Placement and option problems are the user's; the rest are faults.
fn sla_failure(error: SlaError) -> Failure {
    match error {
        SlaError::EmptyMesh | SlaError::TooWide { .. } | SlaError::TooTall { .. } | SlaError::Option { .. } => {
            Failure::user(error)
        }
        other => Failure::Internal(anyhow::Error::new(other)),
    }
}
