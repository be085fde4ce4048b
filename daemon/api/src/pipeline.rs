//! The seam to the fabrication pipeline. Design jobs are computed by a
//! [`Pipeline`] on a blocking thread; the daemon's is [`Fabrication`], which
//! is `slicer/pipeline` (the only way the daemon reaches the slicer stages).
//! Tests plug in their own.
use dualtile_pipeline::{Cancel, Control, Inputs, Progress, SpecErrors};
use dualtile_profiles::ProfileSet;
use dualtile_queue::DesignSpec;

/// The artifact a design job prints, when it prints.
pub use dualtile_pipeline::PRINT_GCODE;
pub use dualtile_pipeline::Report;

/// What a computed design job produced.
#[derive(Debug, Default)]
pub struct DesignOutput {
    /// Names of the files written to the job's folder (`print.gcode` among
    /// them when there is something to print).
    pub artifacts: Vec<String>,
    /// A one-line summary for the job's message.
    pub summary: String,
    /// The model's size on the bed (x, y, z mm), when it is printed.
    pub print_size_mm: Option<[f64; 3]>,
}

/// Everything a pipeline run gets besides the spec.
pub struct RunContext<'a> {
    /// The job's folder: its uploaded files are read from it and its
    /// artifacts written to it (each atomically).
    pub job_dir: &'a std::path::Path,
    /// Set when the job is cancelled; a stage should stop soon after.
    pub cancelled: &'a Cancel,
    pub progress: &'a (dyn Fn(Progress) + Sync),
}

impl std::fmt::Debug for RunContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunContext").field("job_dir", &self.job_dir).finish_non_exhaustive()
    }
}

pub trait Pipeline: Send + Sync + std::fmt::Debug + 'static {
    /// Refuse at submission what `run` cannot make (a target whose stages
    /// this build lacks, bad stage options). Profiles are checked by the
    /// daemon itself.
    fn check(&self, _spec: &DesignSpec) -> Result<(), SpecErrors> {
        Ok(())
    }

    /// Compute a design job. Runs on a blocking thread; may take minutes.
    fn run(&self, spec: &DesignSpec, ctx: &RunContext<'_>) -> Result<DesignOutput, String>;
}

/// The fabrication pipeline of this build, over a set of profiles.
#[derive(Debug, Clone)]
pub struct Fabrication {
    profiles: ProfileSet,
}

impl Fabrication {
    pub fn new(profiles: ProfileSet) -> Self {
        Self { profiles }
    }
}

impl Pipeline for Fabrication {
    fn check(&self, spec: &DesignSpec) -> Result<(), SpecErrors> {
        dualtile_pipeline::validate(spec, &self.profiles)
    }

    fn run(&self, spec: &DesignSpec, ctx: &RunContext<'_>) -> Result<DesignOutput, String> {
        let inputs = Inputs { files: ctx.job_dir, profiles: &self.profiles };
        let control = Control::new(ctx.progress, ctx.cancelled);
        let report = dualtile_pipeline::run(spec, &inputs, ctx.job_dir, control).map_err(|e| e.to_string())?;
        Ok(DesignOutput {
            summary: report.one_line(),
            print_size_mm: report.print.as_ref().map(|p| p.size_mm),
            artifacts: report.artifacts,
        })
    }
}
