//! Cooperative cancellation for the long stages (tiling search, slicing,
//! G-code, FEM, laser planning, shell cut). A stage cannot be stopped from
//! outside its thread, so it polls a [`Cancel`] at points where stopping is
//! cheap and safe (per scheme, per layer, between solves) and returns its
//! crate's `Cancelled` error.
//!
//! A crate of its own with no dependencies, so that every stage crate can
//! take it without a cycle: `fem` depends on nothing of ours but profiles,
//! `tiling` only on geom.
//!
//! The token lives in each stage's options struct with a no-op default
//! ([`Cancel::never`]), so callers that do not cancel are unchanged. It
//! compares equal to every other token: options are compared for their
//! settings, and whether a run may be stopped is not one of them.
use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A shared flag: set once by whoever owns the run, polled by the stages.
/// Clones share the flag.
#[derive(Clone, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

/// The error a stage returns when it stopped because it was asked to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

impl Cancel {
    /// A token nobody can set: the default for callers that never cancel.
    pub fn never() -> Self {
        Self(None)
    }

    /// A fresh token, not yet set.
    pub fn new() -> Self {
        Self(Some(Arc::new(AtomicBool::new(false))))
    }

    /// A token over an existing flag (the daemon keeps one per job).
    pub fn from_flag(flag: Arc<AtomicBool>) -> Self {
        Self(Some(flag))
    }

    /// Ask every holder to stop. A no-op on [`Cancel::never`].
    pub fn cancel(&self) {
        if let Some(flag) = &self.0 {
            flag.store(true, Ordering::Relaxed);
        }
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// `Err(Cancelled)` once the token is set, for `?` at a poll point.
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.is_cancelled() { Err(Cancelled) } else { Ok(()) }
    }
}

impl PartialEq for Cancel {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl fmt::Debug for Cancel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            None => f.write_str("Cancel(never)"),
            Some(flag) => write!(f, "Cancel({})", if flag.load(Ordering::Relaxed) { "set" } else { "clear" }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag_and_never_stays_clear() {
        let token = Cancel::new();
        let held = token.clone();
        assert_eq!(held.check(), Ok(()));
        token.cancel();
        assert!(held.is_cancelled());
        assert_eq!(held.check(), Err(Cancelled));

        let never = Cancel::never();
        never.cancel();
        assert!(!never.is_cancelled());
        assert_eq!(never, token, "tokens do not take part in comparing options");

        let flag = Arc::new(AtomicBool::new(false));
        let shared = Cancel::from_flag(flag.clone());
        flag.store(true, Ordering::Relaxed);
        assert!(shared.is_cancelled());
    }
}
