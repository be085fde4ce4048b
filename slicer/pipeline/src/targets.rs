//! One function per target, each calling its stage crates in order. A
//! target whose stage crate is not in this build is refused by
//! [`available`], at validation, with the missing stage named.
use dualtile_profiles::{Material, Printer};

use crate::progress::{Stage, Tracker};
use crate::report::Report;
use crate::spec::{DesignSpec, TargetKind};
use crate::{Inputs, PipelineError, Resolved, stages};

/// Whether this build can make `kind`; the error names what is missing.
pub fn available(kind: TargetKind) -> Result<(), String> {
    let missing = match kind {
        TargetKind::Tiling | TargetKind::Panel | TargetKind::Laser => return Ok(()),
        TargetKind::Shell => "the shell stage (dualtile-shell)",
    };
    Err(format!(
        "the `{kind}` target needs {missing}, which this build does not have yet; available targets: tiling, panel, laser"
    ))
}

/// The stages a job passes through, for progress: known before it starts.
pub fn plan(spec: &DesignSpec, printer: &Printer) -> Vec<Stage> {
    let make = match printer {
        Printer::Fdm(_) => vec![Stage::Slice, Stage::Gcode],
        Printer::Sla(_) => vec![Stage::Sla],
        Printer::Laser(_) => vec![],
    };
    match spec.target.kind {
        TargetKind::Tiling => vec![Stage::Tiling],
        TargetKind::Panel => [vec![Stage::Tiling, Stage::Pattern, Stage::Panel], make].concat(),
        TargetKind::Laser => vec![Stage::Tiling, Stage::Laser],
        TargetKind::Shell => [vec![Stage::Tiling, Stage::Pattern, Stage::Shell], make].concat(),
    }
}

/// The first stage of every target: the tiling, its files, and a report that already carries them.
fn tiled(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    job: &Resolved<'_>,
    run: &mut Tracker<'_>,
) -> Result<(dualtile_tiling::Tiling, Report), PipelineError> {
    let (tiling, summary, names) = stages::tiling(&spec.shapes, inputs.files, &job.options.tiling, job.out, run)?;
    let mut report = Report::empty(spec);
    report.tiling = Some(summary);
    report.artifacts = names;
    Ok((tiling, report))
}

/// `tiling`: the tiling files only.
pub fn tiling(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    job: &Resolved<'_>,
    run: &mut Tracker<'_>,
) -> Result<Report, PipelineError> {
    tiled(spec, inputs, job, run).map(|(_, report)| report)
}

/// `panel`: the tiling, its connectors, a flat panel of `target.size_mm`
/// (default 150 × 100 mm) as thick as the profile's wall, then the machine
/// stage on the panel's mesh.
pub fn panel(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    job: &Resolved<'_>,
    run: &mut Tracker<'_>,
) -> Result<Report, PipelineError> {
    let (tiling, mut report) = tiled(spec, inputs, job, run)?;
    run.begin(Stage::Pattern)?;
    let mut options = dualtile_pattern::PatternOptions::for_profile(&job.printer.profile, Some(&job.material.profile));
    if let Some(width) = job.options.pattern.connector_width_mm {
        options.connector_width_mm = width;
    }
    options.scale = job.options.pattern.scale.unwrap_or(1.0);
    let pattern = dualtile_pattern::fabricate(&tiling, &options).map_err(|e| PipelineError::Input {
        stage: Stage::Pattern,
        field: "shapes".into(),
        message: e.to_string(),
    })?;
    run.check()?;
    run.begin(Stage::Panel)?;
    let [width, height] = spec.target.size_mm.unwrap_or([150.0, 100.0]);
    let outline = match job.options.panel.outline {
        Some(crate::options::OutlineChoice::Circle) => dualtile_pattern::Outline::Circle,
        _ => dualtile_pattern::Outline::Rect,
    };
    let mut options = dualtile_pattern::PanelOptions::sized(outline, width, height).for_profile(&job.printer.profile);
    if let Some(border) = job.options.panel.border_mm {
        options.border_mm = border;
    }
    let panel = dualtile_pattern::panel(&pattern, &options).map_err(|e| PipelineError::Input {
        stage: Stage::Panel,
        field: "target.size_mm".into(),
        message: e.to_string(),
    })?;
    run.check()?;
    let files = job.out.write_dir(|dir| panel.write(dir).map_err(|e| PipelineError::io(dir, e)))?;
    report.artifacts.extend(files);
    make(spec, &panel.mesh, job, &mut report, run)?;
    Ok(report)
}

/// `laser`: the tiling, then the one-piece sheet of `target.size_mm` (default 300 × 200 mm) with its bridges and
/// kerf-compensated cut paths: cut.svg, cut.dxf, laser.json and preview.png. The laser stage places its own
/// bridges, so the connector stage is not used; `[options.pattern] scale` scales the tiling on the sheet.
pub fn laser(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    job: &Resolved<'_>,
    run: &mut Tracker<'_>,
) -> Result<Report, PipelineError> {
    let (tiling, mut report) = tiled(spec, inputs, job, run)?;
    run.begin(Stage::Laser)?;
    let input =
        |field: &str, message: String| PipelineError::Input { stage: Stage::Laser, field: field.into(), message };
    let (Printer::Laser(cutter), Material::Sheet(sheet)) = (&job.printer.profile, &job.material.profile) else {
        return Err(input(
            "profile",
            format!("`{}` with `{}` is not a laser cutter and a sheet", spec.profile, spec.material),
        ));
    };
    let [width, height] = spec.target.size_mm.unwrap_or([300.0, 200.0]);
    let mut options = dualtile_laser::LaserOptions::default()
        .with_sheet(width, height)
        .with_scale(job.options.pattern.scale.unwrap_or(1.0));
    options.cancel = run.cancel();
    let sheet_job =
        dualtile_laser::LaserJob::plan(&tiling, cutter, &spec.material, sheet, &options).map_err(|e| match e {
            dualtile_laser::LaserError::Cancelled => PipelineError::Cancelled(Stage::Laser),
            other => input("target.size_mm", other.to_string()),
        })?;
    run.check()?;
    let files = job.out.write_dir(|dir| sheet_job.write(dir).map_err(|e| PipelineError::io(dir, e)))?;
    report.artifacts.extend(files);
    let figures = sheet_job.report();
    report.laser = Some(crate::report::LaserSummary {
        pieces: figures.piece_count,
        bridges: figures.bridge_count,
        min_bridge_width_mm: figures.min_bridge_width_mm,
        cut_length_mm: figures.total_cut_length_mm,
        time_s: figures.estimated_time_s,
    });
    Ok(report)
}

/// The stage of the machine the job is for, on a finished mesh: FDM slicing
/// and G-code, or SLA layers and archive.
pub(crate) fn make(
    spec: &DesignSpec,
    mesh: &dualtile_mesh::Mesh,
    job: &Resolved<'_>,
    report: &mut Report,
    run: &mut Tracker<'_>,
) -> Result<(), PipelineError> {
    match (&job.printer.profile, &job.material.profile) {
        (Printer::Fdm(p), Material::Filament(f)) => {
            let (summary, names) = stages::fdm(mesh, p, f, &job.options.slice, job.out, run)?;
            report.print = Some(summary);
            report.artifacts.extend(names);
        }
        (Printer::Sla(p), Material::Resin(r)) => {
            let meta = dualtile_sla::archive::ArchiveMeta::new(&spec.name, &spec.profile, &spec.material);
            let (summary, files) = stages::sla(mesh, &meta, p, r, &job.options.sla, job.out, run)?;
            report.sla = Some(summary);
            report.artifacts.extend(files);
        }
        _ => {
            return Err(PipelineError::Input {
                stage: Stage::Slice,
                field: "profile".into(),
                message: format!("`{}` with `{}` makes no printable output", spec.profile, spec.material),
            });
        }
    }
    Ok(())
}
