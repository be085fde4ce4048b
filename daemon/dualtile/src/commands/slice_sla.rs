//! `dualtile slice` for SLA printer profiles: mesh → `.sl1` archive + preview.
//! (FDM profiles are dispatched by the FDM slice command; until it is merged,
//! they are refused here with a clear message.)
use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use dualtile_mesh::Mesh;
use dualtile_profiles::{Material, Printer};
use dualtile_sla::archive::{ArchiveMeta, write_sl1};
use dualtile_sla::{Orient, SlaError, SlaOptions};

use crate::cli::{OrientArg, SliceArgs};
use crate::commands::profiles::load;
use crate::failure::Failure;

pub fn run(args: &SliceArgs) -> Result<(), Failure> {
    let set = load(args.dir.as_deref())?;
    let printer = set.printer(&args.profile).map_err(Failure::user)?;
    let Printer::Sla(sla) = &printer.profile else {
        return Err(Failure::user(format!(
            "`{}` is a {} profile; this build slices SLA profiles only",
            args.profile,
            printer.profile.kind()
        )));
    };
    let material_name = args.material.as_deref().unwrap_or("standard-resin");
    let material = set.material(material_name).map_err(Failure::user)?;
    let Material::Resin(resin) = &material.profile else {
        return Err(Failure::user(format!(
            "`{material_name}` is a {} profile; an SLA print needs a resin",
            material.profile.kind()
        )));
    };
    let mesh = Mesh::read(&args.mesh).map_err(|e| Failure::user(format!("{}: {e}", args.mesh.display())))?;
    let mut options = SlaOptions::default();
    options.orient = match args.orient {
        OrientArg::Keep => Orient::Keep,
        OrientArg::Auto => Orient::Auto,
    };
    options.supports = !args.no_supports;

    let started = Instant::now();
    let plan = dualtile_sla::plan(&mesh, sla, &options).map_err(sla_failure)?;
    let layers = dualtile_sla::render(&plan).map_err(sla_failure)?;
    let name = stem(&args.mesh);
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let archive_path = args.out.join(format!("{name}.sl1"));
    let file = std::fs::File::create(&archive_path).with_context(|| format!("creating {}", archive_path.display()))?;
    let meta = ArchiveMeta::new(&name, &printer.name, &material.name);
    let stats = write_sl1(std::io::BufWriter::new(file), &plan, &layers, sla, resin, &meta).map_err(sla_failure)?;
    let preview_path = args.out.join(format!("{name}-preview.png"));
    let preview = dualtile_sla::preview::render(&plan, 1200, 900).map_err(sla_failure)?;
    std::fs::write(&preview_path, preview).with_context(|| format!("writing {}", preview_path.display()))?;

    let tree = &plan.tree;
    println!("wrote {}", archive_path.display());
    println!("wrote {}", preview_path.display());
    println!(
        "{} layers, {} support points, {} pillars, {} braces; est. {:.0} min, {:.2} ml resin; {:.1} s",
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
