//! A design job from spec to files: `spec` (shapes, target, machine,
//! material, per-stage options) → the stages of its target → artifacts in an
//! output folder, each written atomically, with a report.
//!
//! Synchronous and free of I/O beyond the output folder and the job's own
//! input files; the daemon runs it on a blocking thread and `dualtile run`
//! on the main one. Progress goes to a callback per stage ([`Progress`]),
//! and a caller stops a run by setting the cancel flag of its [`Control`]
//! (checked between stages and inside the long ones).
//!
//! Targets ([`targets`]): `tiling` (tiling.json/svg/png, fidelity.png), `panel` (the
//! tiling's connectors and a flat panel, panel.stl/3mf/svg/png/json, then
//! the machine stage), and — as their stage crates land — `laser`, `shell`. The machine stages
//! ([`stages::fdm`], [`stages::sla`]) turn any finished mesh into
//! `print.gcode` or `part.sl1`; [`run_mesh`] runs them alone.
pub mod options;
pub mod out;
pub mod preview;
pub mod progress;
pub mod report;
pub mod spec;
pub mod stages;
pub mod targets;

use std::path::{Path, PathBuf};

use dualtile_mesh::Mesh;
use dualtile_profiles::{Material, Named, Printer, ProfileSet};

/// What the scheduler reads of a G-code file it did not make; re-exported so
/// the daemon needs the pipeline alone.
pub use dualtile_gcode::{Extent, gcode_extent};
pub use options::StageOptions;
pub use out::OutDir;
pub use progress::{Cancel, Control, Progress, Stage, Tracker};
pub use report::{PrintSummary, Report, SlaSummary, StageTime, TilingSummary};
pub use spec::{DesignSpec, FieldError, JobSpec, PrintSpec, SpecErrors, Target, TargetKind};

/// The G-code a job prints, when it prints.
pub const PRINT_GCODE: &str = "print.gcode";
/// The run's [`Report`] as JSON, beside the artifacts.
pub const REPORT_JSON: &str = "report.json";
/// Names the pipeline writes; an uploaded input may not take one.
pub const RESERVED_NAMES: &[&str] = &[
    "tiling.json",
    "tiling.svg",
    "tiling.png",
    dualtile_tiling::output::FIDELITY_PNG,
    PRINT_GCODE,
    REPORT_JSON,
    stages::LAYERS_PNG,
    stages::SLA_ARCHIVE,
    stages::SLA_PREVIEW,
    "panel.stl",
    "panel.3mf",
    "panel.svg",
    "panel.png",
    "panel.json",
    "shell.stl",
    "shell.3mf",
    "shell.json",
    "shell.png",
    "midsurface.json",
    "optimized_midsurface.json",
    targets::OPTIMIZED_PANEL_STL,
    "fem.json",
    "fem.vtu",
    "stress.png",
];

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The spec is wrong (field by field).
    #[error("{0}")]
    Spec(SpecErrors),
    /// The input cannot be made: a shape that does not tile, a model too
    /// large for the bed. The user can fix it.
    #[error("{stage}: {field}: {message}")]
    Input { stage: Stage, field: String, message: String },
    /// A stage failed on input it should have handled.
    #[error("{stage}: {message}")]
    Stage { stage: Stage, message: String },
    #[error("cancelled before the {0} stage finished")]
    Cancelled(Stage),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
}

impl PipelineError {
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io { path: path.to_owned(), source }
    }

    /// The user's mistake (fix the spec or the input), not a fault.
    pub fn is_input(&self) -> bool {
        matches!(self, Self::Spec(_) | Self::Input { .. } | Self::Cancelled(_))
    }
}

/// Where a run finds what the spec refers to.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// Folder of the job's uploaded files (`file:NAME` shapes, models).
    pub files: &'a Path,
    pub profiles: &'a ProfileSet,
}

/// A spec checked against the profiles, with its options decoded.
#[derive(Debug)]
pub struct Resolved<'a> {
    pub printer: &'a Named<Printer>,
    pub material: &'a Named<Material>,
    pub options: StageOptions,
    pub out: &'a OutDir,
}

/// Check a spec completely, as at submission: fields and stage options,
/// and the profile and material against `profiles` (for a `[fem]` check, a
/// material the FEM stage can read as elastic).
pub fn validate(spec: &DesignSpec, profiles: &ProfileSet) -> Result<(), SpecErrors> {
    spec::check(&JobSpec::Design(spec.clone()))?;
    check_profiles(spec, profiles)
}

/// [`DesignSpec::check_profiles`] and what the stages ask of the material.
fn check_profiles(spec: &DesignSpec, profiles: &ProfileSet) -> Result<(), SpecErrors> {
    spec.check_profiles(profiles)?;
    if spec.fem.is_some() {
        let material = profiles.material(&spec.material).map_err(|e| one("material", e.to_string()))?;
        if let Err(e) = dualtile_fem::Elastic::from_material(&spec.material, &material.profile) {
            return Err(one("material", format!("the [fem] check needs an elastic material: {e}")));
        }
    }
    Ok(())
}

/// The stages `spec` will pass through.
pub fn plan(spec: &DesignSpec, profiles: &ProfileSet) -> Result<Vec<Stage>, SpecErrors> {
    validate(spec, profiles)?;
    let printer = profiles.printer(&spec.profile).map_err(|e| one("profile", e.to_string()))?;
    Ok(targets::plan(spec, &printer.profile))
}

/// Run a design job: every stage of its target, artifacts into `out_dir`
/// (created if missing), then `report.json`.
pub fn run(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    out_dir: &Path,
    control: Control<'_>,
) -> Result<Report, PipelineError> {
    let stages = plan(spec, inputs.profiles).map_err(PipelineError::Spec)?;
    execute(spec, inputs, out_dir, control, stages, |spec, inputs, job, run| match spec.target.kind {
        TargetKind::Tiling => targets::tiling(spec, inputs, job, run),
        TargetKind::Panel => targets::panel(spec, inputs, job, run),
        TargetKind::Laser => targets::laser(spec, inputs, job, run),
        TargetKind::Shell => targets::shell(spec, inputs, job, run),
    })
}

/// The machine stages alone on a finished mesh, for the spec's profile and
/// material: FDM slicing and G-code, or SLA layers and archive. The spec's
/// target and shapes are not used.
pub fn run_mesh(
    spec: &DesignSpec,
    mesh: &Mesh,
    inputs: &Inputs<'_>,
    out_dir: &Path,
    control: Control<'_>,
) -> Result<Report, PipelineError> {
    check_profiles(spec, inputs.profiles).map_err(PipelineError::Spec)?;
    let printer =
        inputs.profiles.printer(&spec.profile).map_err(|e| PipelineError::Spec(one("profile", e.to_string())))?;
    let stages = match printer.profile {
        Printer::Fdm(_) => vec![Stage::Slice, Stage::Gcode],
        _ => vec![Stage::Sla],
    };
    execute(spec, inputs, out_dir, control, stages, |spec, _, job, run| {
        let mut report = Report::empty(spec);
        targets::make(spec, mesh, "", false, job, &mut report, run)?;
        Ok(report)
    })
}

fn execute(
    spec: &DesignSpec,
    inputs: &Inputs<'_>,
    out_dir: &Path,
    control: Control<'_>,
    stages: Vec<Stage>,
    body: impl FnOnce(&DesignSpec, &Inputs<'_>, &Resolved<'_>, &mut Tracker<'_>) -> Result<Report, PipelineError>,
) -> Result<Report, PipelineError> {
    let options = StageOptions::from_spec(spec).map_err(PipelineError::Spec)?;
    let printer =
        inputs.profiles.printer(&spec.profile).map_err(|e| PipelineError::Spec(one("profile", e.to_string())))?;
    let material =
        inputs.profiles.material(&spec.material).map_err(|e| PipelineError::Spec(one("material", e.to_string())))?;
    let out = OutDir::create(out_dir)?;
    let job = Resolved { printer, material, options, out: &out };
    let mut tracker = Tracker::new(control, stages);
    let mut report = body(spec, inputs, &job, &mut tracker)?;
    tracker.finish();
    report.stages = tracker.timings.iter().map(|&(stage, seconds)| StageTime { stage, seconds }).collect();
    let json = serde_json::to_string_pretty(&report).map_err(|e| PipelineError::Stage {
        stage: report.stages.last().map_or(Stage::Tiling, |s| s.stage),
        message: format!("report.json: {e}"),
    })? + "\n";
    out.write(REPORT_JSON, json.as_bytes())?;
    report.artifacts.push(REPORT_JSON.to_owned());
    // Cancelled at the last moment: still nothing published.
    if control.cancel.is_cancelled() {
        return Err(PipelineError::Cancelled(report.stages.last().map_or(Stage::Tiling, |s| s.stage)));
    }
    out.publish()?;
    Ok(report)
}

fn one(field: &str, message: String) -> SpecErrors {
    SpecErrors(vec![FieldError::new(field, message)])
}
