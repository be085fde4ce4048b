//! The maker-space job queue: what a job is ([`spec`]), the states it moves
//! through ([`state`]), and a store that makes every accepted job and every
//! state change durable before anyone is told about it ([`store`]).
//!
//! The store is synchronous (rusqlite); the daemon calls it from blocking
//! threads so the async runtime never waits on the disk.
pub mod artifacts;
pub mod sessions;
pub mod state;
pub mod store;
pub mod users;

pub use artifacts::{ArtifactError, Artifacts, check_file_name};
/// Job specs: their types, farm fields and upload file names. What only the
/// stages can judge is checked by `dualtile_pipeline::spec`, not here.
pub use dualtile_spec as spec;
pub use dualtile_spec::{DesignSpec, FieldError, JobSpec, PrintSpec, SpecErrors, Target, TargetKind};
pub use sessions::{HistoryEntry, NewSession, Session};
pub use state::{JobState, TransitionError};
pub use store::{Job, JobFilter, NewJob, Store, StoreError};
pub use users::{ApiKey, User};
