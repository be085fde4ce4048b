//! The seam to the fabrication pipeline. Design jobs are computed by a
//! [`Pipeline`] on a blocking thread. Until `slicer/pipeline` lands, the
//! daemon uses [`MissingStages`], which fails every design job with a message
//! that names the missing stage — never a made-up artifact.
use std::sync::atomic::AtomicBool;

use dualtile_queue::{DesignSpec, TargetKind};

/// The artifact a design job prints, when it prints.
pub const PRINT_GCODE: &str = "print.gcode";

/// What a computed design job produced.
#[derive(Debug, Default)]
pub struct DesignOutput {
    /// Files to store with the job (`print.gcode` among them when the job
    /// is to be printed).
    pub artifacts: Vec<(String, Vec<u8>)>,
    /// A one-line summary for the job's message.
    pub summary: String,
}

/// Everything a pipeline run gets besides the spec.
pub struct RunContext<'a> {
    /// The job's folder, holding its uploaded files.
    pub job_dir: &'a std::path::Path,
    /// Set when the job is cancelled; a stage should stop soon after.
    pub cancelled: &'a AtomicBool,
    pub progress: &'a (dyn Fn(f64) + Sync),
}

impl std::fmt::Debug for RunContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunContext").field("job_dir", &self.job_dir).finish_non_exhaustive()
    }
}

pub trait Pipeline: Send + Sync + 'static {
    /// Compute a design job. Runs on a blocking thread; may take minutes.
    fn run(&self, spec: &DesignSpec, ctx: &RunContext<'_>) -> Result<DesignOutput, String>;
}

/// The pipeline of this build: no fabrication stage has landed in it yet.
#[derive(Debug, Default, Clone, Copy)]
pub struct MissingStages;

impl Pipeline for MissingStages {
    fn run(&self, spec: &DesignSpec, _ctx: &RunContext<'_>) -> Result<DesignOutput, String> {
        let stages = match spec.target.kind {
            TargetKind::Panel => "tiling, shell, slice",
            TargetKind::Laser => "tiling, laser",
            TargetKind::Shell => "tiling, shell, fem, slice",
        };
        Err(format!(
            "this build of dualtile has no `tiling` stage yet, so design jobs cannot be computed \
             (a `{}` job needs: {stages}); print jobs (a G-code file) work",
            target_word(spec.target.kind)
        ))
    }
}

fn target_word(kind: TargetKind) -> &'static str {
    match kind {
        TargetKind::Panel => "panel",
        TargetKind::Laser => "laser",
        TargetKind::Shell => "shell",
    }
}
