//! One function per target, each calling its stage crates in order. A
//! target whose stage crate is not in this build is refused by
//! [`available`], at validation, with the missing stage named.
use dualtile_profiles::{Material, Printer};

use crate::progress::{Stage, Tracker};
use crate::report::Report;
use crate::spec::{DesignSpec, TargetKind};
use crate::{Inputs, PipelineError, Resolved, stages};

/// The stages a job passes through, for progress: known before it starts.
pub fn plan(spec: &DesignSpec, printer: &Printer) -> Vec<Stage> {
    let make = match printer {
        Printer::Fdm(_) => vec![Stage::Slice, Stage::Gcode],
        Printer::Sla(_) => vec![Stage::Sla],
        Printer::Laser(_) => vec![],
    };
    let fem: Vec<Stage> = spec.fem.iter().map(|_| Stage::Fem).collect();
    match spec.target.kind {
        TargetKind::Tiling => vec![Stage::Tiling],
        TargetKind::Panel => [vec![Stage::Tiling, Stage::Pattern, Stage::Panel], fem, make].concat(),
        TargetKind::Laser => vec![Stage::Tiling, Stage::Laser],
        // A shell is sliced only when it is to be printed: its files are the result.
        TargetKind::Shell => [vec![Stage::Tiling, Stage::Shell], fem, if spec.print { make } else { vec![] }].concat(),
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
    let (panel, mut report) = panel_only(spec, inputs, job, run)?;
    let checked = if spec.fem.is_some() { fem(spec, &panel.mid_surface(), job, &mut report, run)? } else { None };
    match checked.filter(|_| spec.fem.as_ref().is_some_and(|f| f.optimize)) {
        // What the strength loop chose is what is printed: the panel with its top raised to the final thickness.
        Some(outcome) => {
            let mesh = panel.thickened(&outcome.thickness_mm).map_err(|message| PipelineError::Stage {
                stage: Stage::Fem,
                message: format!("the optimised panel: {message}"),
            })?;
            write_stage_files(Stage::Fem, job, &mut report, |dir| {
                std::fs::write(dir.join(OPTIMIZED_PANEL_STL), mesh.to_binary_stl())
            })?;
            make(spec, &mesh, OPTIMIZED_PANEL_STL, true, job, &mut report, run)?;
        }
        None => make(spec, &panel.mesh, "panel.stl", false, job, &mut report, run)?,
    }
    Ok(report)
}

/// The panel the `[fem] optimize` loop thickened, as printed (`panel.stl` stays the panel as designed).
pub const OPTIMIZED_PANEL_STL: &str = "optimized_panel.stl";

/// The panel's first stages: tiling, connectors and the flat panel with its files, without the strength check or
/// the machine stage (what a preview shows).
pub(crate) fn panel_only(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    job: &Resolved<'_>,
    run: &mut Tracker<'_>,
) -> Result<(dualtile_pattern::Panel, Report), PipelineError> {
    let (tiling, mut report) = tiled(spec, inputs, job, run)?;
    run.begin(Stage::Pattern)?;
    let panel = make_panel(spec, &tiling, &job.printer.profile, &job.material.profile, &job.options, || {
        run.check()?;
        run.begin(Stage::Panel)
    })?;
    run.check()?;
    let files = job.out.write_dir(|dir| panel.write(dir).map_err(|e| PipelineError::io(dir, e)))?;
    report.artifacts.extend(files);
    Ok((panel, report))
}

/// The pattern and panel stages of a `panel` job on its tiling: connectors for the machine, the pattern scaled by
/// `[options.pattern] scale` or to about `[target] tiles` solid tiles (default
/// [`dualtile_pattern::DEFAULT_SOLID_TILES`]), then the panel of `target.size_mm` with its border;
/// `between` runs after the pattern (the caller's progress and cancel check).
pub fn make_panel(
    spec: &DesignSpec,
    tiling: &dualtile_tiling::Tiling,
    printer: &Printer,
    material: &Material,
    stage_options: &crate::StageOptions,
    between: impl FnOnce() -> Result<(), PipelineError>,
) -> Result<dualtile_pattern::Panel, PipelineError> {
    let [width, height] = spec.target.size_mm.unwrap_or([150.0, 100.0]);
    let outline = match stage_options.panel.outline {
        Some(crate::options::OutlineChoice::Circle) => dualtile_pattern::Outline::Circle,
        _ => dualtile_pattern::Outline::Rect,
    };
    let mut panel_options = dualtile_pattern::PanelOptions::sized(outline, width, height).for_profile(printer);
    if let Some(border) = stage_options.panel.border_mm {
        panel_options.border_mm = border;
    }
    if let Some(border_islands) = stage_options.pattern.border_islands {
        panel_options.border_islands = border_islands;
    }
    let mut options = dualtile_pattern::PatternOptions::for_profile(printer, Some(material));
    if let Some(width) = stage_options.pattern.connector_width_mm {
        options.connector_width_mm = width;
    }
    let pattern_error =
        |field: &str, message: String| PipelineError::Input { stage: Stage::Pattern, field: field.into(), message };
    options.scale = if let Some(scale) = stage_options.pattern.scale {
        scale
    } else {
        let n = spec.target.tiles.map_or(dualtile_pattern::DEFAULT_SOLID_TILES, |n| n as usize);
        dualtile_pattern::scale_for_tiles(tiling, &panel_options, n)
            .map_err(|e| pattern_error("target.tiles", e.to_string()))?
            .0
    };
    let pattern = dualtile_pattern::fabricate(tiling, &options).map_err(|e| pattern_error("shapes", e.to_string()))?;
    between()?;
    dualtile_pattern::panel(&pattern, &panel_options).map_err(|e| PipelineError::Input {
        stage: Stage::Panel,
        field: "target.size_mm".into(),
        message: e.to_string(),
    })
}

/// How a target builds the error for a user-fixable problem of `stage` in spec field `field`.
fn input_error(stage: Stage) -> impl Fn(&str, String) -> PipelineError {
    move |field, message| PipelineError::Input { stage, field: field.into(), message }
}

/// Lets `write` fill a folder of `stage`'s files, staged into the job's output and listed in `report`. A writer
/// that fails is the stage's fault, not the user's.
fn write_stage_files<T, E: std::fmt::Display>(
    stage: Stage,
    job: &Resolved<'_>,
    report: &mut Report,
    write: impl FnOnce(&std::path::Path) -> Result<T, E>,
) -> Result<(), PipelineError> {
    let files = job
        .out
        .write_dir(|dir| write(dir).map(|_| ()).map_err(|e| PipelineError::Stage { stage, message: e.to_string() }))?;
    report.artifacts.extend(files);
    Ok(())
}

/// `shell`: the tiling, laid over `target.primitive` with its hollow tiles cut through a wall as thick as the
/// profile's: shell.stl/3mf/json/png and midsurface.json; then the `[fem]` check if asked, and the machine stage
/// when the job is printed. `[options.shell]` sets the tile count and mesh size.
pub fn shell(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    job: &Resolved<'_>,
    run: &mut Tracker<'_>,
) -> Result<Report, PipelineError> {
    let (tiling, mut report) = tiled(spec, inputs, job, run)?;
    run.begin(Stage::Shell)?;
    let input = input_error(Stage::Shell);
    let fabrication = job.printer.profile.fabrication();
    let mut options = dualtile_shell::ShellOptions::default();
    options.wall_mm = fabrication.wall_thickness_mm;
    options.connector_width_mm = fabrication.connector_width_mm;
    if let Some(n) = job.options.shell.tiles {
        options.scale = dualtile_shell::Scale::Tiles(n as usize);
    }
    if let Some(edge) = job.options.shell.edge_mm {
        options.cut.edge_mm = edge;
    }
    options.cancel = run.cancel();
    let surface = match (&spec.target.primitive, &spec.target.model) {
        (Some(p), _) => {
            let text = p.text().map_err(|m| input("target.primitive", m))?;
            let primitive =
                dualtile_shell::Primitive::parse(&text).map_err(|e| input("target.primitive", e.to_string()))?;
            run.at(0.1);
            Surface::Primitive(primitive.surface(options.cut.edge_mm))
        }
        (None, Some(name)) => {
            // An uploaded model: repaired, flattened (ARAP, seam at the bottom), then cut like a primitive.
            let model = |e: dualtile_shell::ShellError| input("target.model", format!("{name}: {e}"));
            let (mesh, repair) = dualtile_shell::load_model(&inputs.files.join(name)).map_err(model)?;
            let param = dualtile_shell::model_param_options();
            let surface = dualtile_shell::map_model(&mesh, Some(repair), &param, options.wall_mm).map_err(model)?;
            run.check()?;
            run.at(0.4);
            Surface::Model(Box::new(surface))
        }
        (None, None) => return Err(input("target", "a shell needs `model` or `primitive`".into())),
    };
    let optimize = spec.fem.as_ref().filter(|f| f.optimize);
    let made = if let Some(f) = optimize {
        // The strength loop on the shell itself, so it can widen connectors before it thickens the wall; what it
        // ends with is the shell written and sliced.
        let fem = FemInput::new(spec, f, job, run)?;
        run.begin(Stage::Fem)?;
        let optimized = match &surface {
            Surface::Primitive(s) => {
                dualtile_shell::optimize_shell(s, &tiling, &options, &fem.case, &fem.elastic, &fem.options)
            }
            Surface::Model(m) => {
                dualtile_shell::optimize_model_shell(m, &tiling, &options, &fem.case, &fem.elastic, &fem.options)
            }
        }
        .map_err(|e| match e {
            dualtile_shell::OptimizeError::Shell(e) => shell_error(e),
            dualtile_shell::OptimizeError::Fem(e) => fem_error(e),
        })?;
        run.check()?;
        write_stage_files(Stage::Fem, job, &mut report, |dir| {
            dualtile_fem::stage::write(dir, &optimized.outcome, None, &fem.options.render)
        })?;
        report.fem = Some(fem_summary(&optimized.outcome));
        optimized.shell
    } else {
        match &surface {
            Surface::Primitive(s) => dualtile_shell::make_shell(s, &tiling, &options),
            Surface::Model(m) => dualtile_shell::make_model_shell(m, &tiling, &options),
        }
        .map_err(shell_error)?
    };
    run.check()?;
    write_stage_files(Stage::Shell, job, &mut report, |dir| made.write(dir, options.render_px))?;
    let r = &made.report;
    report.shell = Some(crate::report::ShellSummary {
        tiles_cut: r.tiles_cut,
        tiles_left_solid: r.tiles_left_solid,
        volume_cm3: r.volume_cm3,
        size_mm: r.size_mm,
        min_wall_mm: r.min_wall_mm,
    });
    if spec.fem.is_some() && optimize.is_none() {
        fem(spec, &made.midsurface(), job, &mut report, run)?;
    }
    if spec.print {
        make(spec, &made.mesh, "shell.stl", optimize.is_some(), job, &mut report, run)?;
    }
    Ok(report)
}

/// What a shell is cut from: a primitive's surface, or an uploaded model with its flattening.
enum Surface {
    Primitive(dualtile_shell::MappedSurface),
    Model(Box<dualtile_shell::ModelSurface>),
}

fn shell_error(e: dualtile_shell::ShellError) -> PipelineError {
    match e {
        dualtile_shell::ShellError::Cancelled => PipelineError::Cancelled(Stage::Shell),
        e @ (dualtile_shell::ShellError::Options(_) | dualtile_shell::ShellError::Placement(_)) => {
            input_error(Stage::Shell)("options.shell", e.to_string())
        }
        e => PipelineError::Stage { stage: Stage::Shell, message: e.to_string() },
    }
}

fn fem_error(e: dualtile_fem::StageError) -> PipelineError {
    use dualtile_fem::enhance::EnhanceError;
    use dualtile_fem::{FemError, StageError};
    match e {
        StageError::Fem(FemError::Cancelled)
        | StageError::Enhance(EnhanceError::Fem { source: FemError::Cancelled, .. }) => {
            PipelineError::Cancelled(Stage::Fem)
        }
        e if e.is_user_error() => input_error(Stage::Fem)("fem", e.to_string()),
        e => PipelineError::Stage { stage: Stage::Fem, message: e.to_string() },
    }
}

/// What the FEM stage needs from a job's `[fem]` table: the material as elastic, the load case, and its options.
struct FemInput {
    elastic: dualtile_fem::Elastic,
    case: dualtile_fem::LoadCase,
    options: dualtile_fem::StageOptions,
}

impl FemInput {
    fn new(
        spec: &DesignSpec,
        f: &crate::spec::FemSpec,
        job: &Resolved<'_>,
        run: &Tracker<'_>,
    ) -> Result<Self, PipelineError> {
        let input = input_error(Stage::Fem);
        let elastic = dualtile_fem::Elastic::from_material(&spec.material, &job.material.profile)
            .map_err(|e| input("material", e.to_string()))?;
        let case = dualtile_fem::LoadCase::parse(&f.fix, &f.load).map_err(|e| input("fem", e.to_string()))?;
        let mut options = dualtile_fem::StageOptions::default();
        options.optimize = f.optimize;
        options.enhance.fem.required_safety_factor = f.safety_factor.unwrap_or(1.0);
        options.enhance.fem.cancel = run.cancel();
        Ok(Self { elastic, case, options })
    }
}

fn fem_summary(outcome: &dualtile_fem::stage::StageOutcome) -> crate::report::FemSummary {
    let r = &outcome.json.report;
    crate::report::FemSummary {
        safety_factor: r.safety_factor,
        required_safety_factor: r.required_safety_factor,
        passes: r.passes,
        max_von_mises_mpa: r.max_von_mises_mpa,
        max_displacement_mm: r.max_displacement_mm,
        iterations: outcome.json.iterations.len(),
        volume_mm3: r.volume_mm3,
    }
}

/// The `[fem]` check of a part's mid-surface: fem.json, fem.vtu, stress.png (and with `optimize` the thickened
/// optimized_midsurface.json), and the safety factor in the report. Returns the outcome (`None` without `[fem]`),
/// whose thickness the caller builds the optimised part from.
fn fem(
    spec: &DesignSpec,
    mid: &dualtile_fem::MidSurface,
    job: &Resolved<'_>,
    report: &mut Report,
    run: &mut Tracker<'_>,
) -> Result<Option<dualtile_fem::stage::StageOutcome>, PipelineError> {
    let Some(f) = &spec.fem else { return Ok(None) };
    run.begin(Stage::Fem)?;
    let fem = FemInput::new(spec, f, job, run)?;
    let outcome = dualtile_fem::stage::run(mid, &fem.case, &fem.elastic, &fem.options).map_err(fem_error)?;
    run.check()?;
    write_stage_files(Stage::Fem, job, report, |dir| {
        dualtile_fem::stage::write(dir, &outcome, f.optimize.then_some(mid), &fem.options.render)
    })?;
    report.fem = Some(fem_summary(&outcome));
    Ok(Some(outcome))
}

/// `laser`: the tiling, then the one-piece sheet of `target.size_mm` (default 300 × 200 mm) with its bridges and
/// kerf-compensated cut paths: cut.svg, cut.dxf, laser.json and preview.png. The laser stage places its own
/// bridges, so the connector stage is not used; `[options.pattern] scale` (or `[target] tiles`) scales the tiling on
/// the sheet and `[options.pattern] border_islands` says what the frames do to the tiles they cut.
pub fn laser(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    job: &Resolved<'_>,
    run: &mut Tracker<'_>,
) -> Result<Report, PipelineError> {
    let (tiling, mut report) = tiled(spec, inputs, job, run)?;
    run.begin(Stage::Laser)?;
    let input = input_error(Stage::Laser);
    let (Printer::Laser(cutter), Material::Sheet(sheet)) = (&job.printer.profile, &job.material.profile) else {
        return Err(input(
            "profile",
            format!("`{}` with `{}` is not a laser cutter and a sheet", spec.profile, spec.material),
        ));
    };
    let sheet_job = make_sheet(spec, &tiling, cutter, sheet, &job.options, run.cancel())?;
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

/// The laser stage of a `laser` job on its tiling: the one-piece sheet of `target.size_mm` (default 300 × 200 mm),
/// the tiling scaled by `[options.pattern] scale` or to about `[target] tiles` solid tiles on the sheet.
pub fn make_sheet(
    spec: &DesignSpec,
    tiling: &dualtile_tiling::Tiling,
    cutter: &dualtile_profiles::LaserCutter,
    sheet: &dualtile_profiles::Sheet,
    stage_options: &crate::StageOptions,
    cancel: dualtile_cancel::Cancel,
) -> Result<dualtile_laser::LaserJob, PipelineError> {
    let input = input_error(Stage::Laser);
    let [width, height] = spec.target.size_mm.unwrap_or([300.0, 200.0]);
    let scale = if let Some(scale) = stage_options.pattern.scale {
        scale
    } else {
        let n = spec.target.tiles.map_or(dualtile_pattern::DEFAULT_SOLID_TILES, |n| n as usize);
        dualtile_laser::scale_for_tiles(tiling, [width, height], n).map_err(|e| input("target.tiles", e.to_string()))?.0
    };
    let mut options = dualtile_laser::LaserOptions::default()
        .with_sheet(width, height)
        .with_scale(scale)
        .with_border_islands(stage_options.pattern.border_islands.unwrap_or_default());
    options.cancel = cancel;
    dualtile_laser::LaserJob::plan(tiling, cutter, &spec.material, sheet, &options).map_err(|e| match e {
        dualtile_laser::LaserError::Cancelled => PipelineError::Cancelled(Stage::Laser),
        other => input("target.size_mm", other.to_string()),
    })
}

/// The stage of the machine the job is for, on a finished mesh: FDM slicing
/// and G-code, or SLA layers and archive. `file` names the mesh among the
/// artifacts, `optimized` says whether the strength loop made it; both go
/// into the report's `sliced`.
pub(crate) fn make(
    spec: &DesignSpec,
    mesh: &dualtile_mesh::Mesh,
    file: &str,
    optimized: bool,
    job: &Resolved<'_>,
    report: &mut Report,
    run: &mut Tracker<'_>,
) -> Result<(), PipelineError> {
    report.sliced =
        Some(crate::report::SlicedPart { mesh: file.to_owned(), volume_cm3: mesh.volume() / 1000.0, optimized });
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
