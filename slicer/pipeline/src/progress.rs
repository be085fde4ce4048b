//! Progress reports and cooperative cancellation. A run knows its stages in
//! advance (from the target and the profile), so every report carries both
//! the fraction of its own stage and of the whole run.
use std::fmt;
use std::time::Instant;

pub use dualtile_cancel::Cancel;

use serde::{Deserialize, Serialize};

/// A stage of the pipeline, in the order a run may pass through them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Tiling,
    Pattern,
    Panel,
    Laser,
    Shell,
    Fem,
    Slice,
    Gcode,
    Sla,
}

impl Stage {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Tiling => "tiling",
            Self::Pattern => "pattern",
            Self::Panel => "panel",
            Self::Laser => "laser",
            Self::Shell => "shell",
            Self::Fem => "fem",
            Self::Slice => "slice",
            Self::Gcode => "gcode",
            Self::Sla => "sla",
        }
    }

    /// Rough share of a run's time, for the overall fraction: slicing and
    /// the FEM solve dominate, writing files is quick.
    fn weight(self) -> f64 {
        match self {
            Self::Tiling | Self::Slice | Self::Sla | Self::Fem => 4.0,
            Self::Pattern | Self::Panel | Self::Laser | Self::Shell => 2.0,
            Self::Gcode => 1.0,
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One progress report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Progress {
    pub stage: Stage,
    /// Done share of this stage, 0 to 1.
    pub fraction: f64,
    /// Done share of the whole run, 0 to 1.
    pub overall: f64,
}

/// What a run reports to and is stopped by.
#[derive(Clone, Copy)]
pub struct Control<'a> {
    /// Called at least at the start (0) and end (1) of every stage.
    pub progress: &'a (dyn Fn(Progress) + Sync),
    /// Set by the caller to stop the run; checked between stages and, handed
    /// to the stage crates in their options, inside the long ones.
    pub cancel: &'a Cancel,
}

impl fmt::Debug for Control<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Control").field("cancel", &self.cancel).finish_non_exhaustive()
    }
}

impl<'a> Control<'a> {
    pub fn new(progress: &'a (dyn Fn(Progress) + Sync), cancel: &'a Cancel) -> Self {
        Self { progress, cancel }
    }
}

/// The stages of one run and how far it has come; the stage functions
/// report through it.
pub struct Tracker<'a> {
    control: Control<'a>,
    plan: Vec<Stage>,
    current: Option<(Stage, Instant)>,
    done_weight: f64,
    /// Seconds each finished stage took.
    pub timings: Vec<(Stage, f64)>,
}

impl fmt::Debug for Tracker<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Tracker").field("plan", &self.plan).field("current", &self.current).finish_non_exhaustive()
    }
}

impl<'a> Tracker<'a> {
    pub fn new(control: Control<'a>, plan: Vec<Stage>) -> Self {
        Self { control, plan, current: None, done_weight: 0.0, timings: Vec::new() }
    }

    fn total(&self) -> f64 {
        self.plan.iter().map(|s| s.weight()).sum::<f64>().max(f64::MIN_POSITIVE)
    }

    /// Start `stage`, unless the run was cancelled.
    pub fn begin(&mut self, stage: Stage) -> Result<(), crate::PipelineError> {
        self.finish();
        if self.control.cancel.is_cancelled() {
            return Err(crate::PipelineError::Cancelled(stage));
        }
        tracing::debug!(stage = %stage, "stage");
        self.current = Some((stage, Instant::now()));
        self.report(stage, 0.0);
        Ok(())
    }

    /// Report a fraction of the current stage.
    pub fn at(&self, fraction: f64) {
        if let Some((stage, _)) = self.current {
            self.report(stage, fraction.clamp(0.0, 1.0));
        }
    }

    /// Close the current stage (also done by the next `begin`).
    pub fn finish(&mut self) {
        if let Some((stage, started)) = self.current.take() {
            self.report(stage, 1.0);
            self.done_weight += stage.weight();
            self.timings.push((stage, started.elapsed().as_secs_f64()));
        }
    }

    pub fn cancelled(&self) -> bool {
        self.control.cancel.is_cancelled()
    }

    /// The run's token, for a stage's options.
    pub fn cancel(&self) -> Cancel {
        self.control.cancel.clone()
    }

    /// The stage running now (the first of the plan before any has begun).
    pub fn stage(&self) -> Stage {
        self.current.map(|(s, _)| s).or_else(|| self.plan.first().copied()).unwrap_or(Stage::Tiling)
    }

    /// `Err(Cancelled)` for the current stage once the run is cancelled.
    pub fn check(&self) -> Result<(), crate::PipelineError> {
        if self.cancelled() { Err(crate::PipelineError::Cancelled(self.stage())) } else { Ok(()) }
    }

    fn report(&self, stage: Stage, fraction: f64) {
        let overall = ((self.done_weight + stage.weight() * fraction) / self.total()).clamp(0.0, 1.0);
        (self.control.progress)(Progress { stage, fraction, overall });
    }
}
