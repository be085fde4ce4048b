//! Events for the server-sent event stream (`GET /api/events`).
use dualtile_queue::Job;
use serde::Serialize;

use crate::printer::PrinterStatus;

#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum Event {
    /// A job changed state (the whole summary, as in `GET /api/jobs`).
    Job {
        // Boxed: a job carries its whole spec, much larger than the other events.
        job: Box<crate::routes::JobSummary>,
    },
    /// Progress of a computation or print.
    Progress {
        job: i64,
        printer: Option<String>,
        /// Done share of the whole computation or print, 0 to 1.
        progress: f64,
        /// While computing: the pipeline stage (`tiling`, `slice`, …).
        #[serde(skip_serializing_if = "Option::is_none")]
        stage: Option<String>,
        /// While computing: the done share of that stage.
        #[serde(skip_serializing_if = "Option::is_none")]
        stage_progress: Option<f64>,
    },
    Printer {
        printer: PrinterStatus,
    },
}

impl Event {
    pub fn job(job: &Job) -> Self {
        Self::Job { job: Box::new(crate::routes::JobSummary::from(job)) }
    }

    /// The SSE `event:` name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Job { .. } => "job",
            Self::Progress { .. } => "progress",
            Self::Printer { .. } => "printer",
        }
    }
}
