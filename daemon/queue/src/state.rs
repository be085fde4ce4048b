//! The job state machine. Transitions are checked here, once, so no caller
//! can move a job from `done` back to `printing` by accident.
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// Where a job is. Serialised as the lower-case word (`"printing"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    /// Stored and waiting for a person to start it (an upload that did not
    /// ask to print, like PrusaSlicer's "Upload" or Cura's default).
    Held,
    /// Accepted and durable; waiting for a worker (design) or a printer (print).
    Queued,
    /// A worker is running the pipeline stages.
    Computing,
    /// Artifacts are ready; waiting for a printer.
    Ready,
    /// Streaming to a printer.
    Printing,
    Done,
    Failed,
    Cancelled,
    /// A print was cut short by a crash or power loss. Never resumed by
    /// itself: the part on the bed is in an unknown state, a person decides.
    Interrupted,
}

impl JobState {
    pub const ALL: [Self; 9] = [
        Self::Held,
        Self::Queued,
        Self::Computing,
        Self::Ready,
        Self::Printing,
        Self::Done,
        Self::Failed,
        Self::Cancelled,
        Self::Interrupted,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Held => "held",
            Self::Queued => "queued",
            Self::Computing => "computing",
            Self::Ready => "ready",
            Self::Printing => "printing",
            Self::Done => "done",
            Self::Failed => "failed",
            Self::Cancelled => "cancelled",
            Self::Interrupted => "interrupted",
        }
    }

    /// No further transition happens by itself from a terminal state (retry
    /// makes an explicit new start).
    pub fn is_terminal(self) -> bool {
        matches!(self, Self::Done | Self::Failed | Self::Cancelled | Self::Interrupted)
    }

    /// Whether `self -> to` is a legal step.
    pub fn can_become(self, to: Self) -> bool {
        use JobState::{Cancelled, Computing, Done, Failed, Held, Interrupted, Printing, Queued, Ready};
        matches!(
            (self, to),
            // Cancel is allowed from every live state.
            (Held | Queued | Computing | Ready | Printing, Cancelled)
                | (Queued, Computing | Ready | Failed)
                // Back to queued: a restart found the computation half done.
                | (Computing, Ready | Done | Failed | Queued)
                | (Ready, Printing | Failed)
                // Printing -> ready: one copy finished, more to print.
                | (Printing, Done | Failed | Interrupted | Ready)
                // Retry: an explicit, user-requested fresh start; or a person starts a held job.
                | (Failed | Cancelled | Interrupted | Held, Queued)
        )
    }

    /// `Ok(())` for a legal step, otherwise an error naming both states.
    pub fn check(self, to: Self) -> Result<(), TransitionError> {
        if self.can_become(to) { Ok(()) } else { Err(TransitionError { from: self, to }) }
    }
}

impl fmt::Display for JobState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for JobState {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|state| state.as_str() == s).ok_or_else(|| {
            let words: Vec<_> = Self::ALL.iter().map(|s| s.as_str()).collect();
            format!("unknown job state `{s}`; expected one of {}", words.join(", "))
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a job cannot go from `{from}` to `{to}`")]
pub struct TransitionError {
    pub from: JobState,
    pub to: JobState,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminal_states_only_leave_through_retry() {
        for from in JobState::ALL.into_iter().filter(|s| s.is_terminal()) {
            for to in JobState::ALL {
                let expected = to == JobState::Queued && from != JobState::Done;
                assert_eq!(from.can_become(to), expected, "{from} -> {to}");
            }
        }
    }

    #[test]
    fn a_held_job_only_starts_or_is_cancelled_and_nothing_comes_back_to_held() {
        for to in JobState::ALL {
            let expected = matches!(to, JobState::Queued | JobState::Cancelled);
            assert_eq!(JobState::Held.can_become(to), expected, "held -> {to}");
            assert!(!to.can_become(JobState::Held), "{to} -> held");
        }
        assert!(!JobState::Held.is_terminal());
    }

    #[test]
    fn only_a_print_can_be_interrupted() {
        for from in JobState::ALL {
            assert_eq!(from.can_become(JobState::Interrupted), from == JobState::Printing, "{from}");
        }
    }

    #[test]
    fn names_round_trip_and_unknown_names_are_explained() {
        for state in JobState::ALL {
            assert_eq!(state.as_str().parse::<JobState>(), Ok(state));
            assert_eq!(serde_json::to_string(&state).unwrap(), format!("\"{state}\""));
        }
        let err = "paused".parse::<JobState>().unwrap_err();
        assert!(err.contains("paused") && err.contains("interrupted"), "{err}");
    }
}
