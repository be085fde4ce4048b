//! The persistent queue: one SQLite file in WAL mode with `synchronous=FULL`,
//! so a call that returns has reached the disk and survives `kill -9` and
//! power loss. Callers acknowledge a job or a state change only after the
//! call returned.
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use std::time::{SystemTime, UNIX_EPOCH};

use rusqlite::{Connection, OptionalExtension as _, Row, params};
use serde::Serialize;

use crate::artifacts::Artifacts;
use crate::spec::JobSpec;
use crate::state::{JobState, TransitionError};
use crate::users::{ApiKey, User, check_user_name, hash_key};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("database {path}: {source}")]
    Open { path: PathBuf, source: rusqlite::Error },
    #[error("data folder {path}: {source}")]
    DataDir { path: PathBuf, source: std::io::Error },
    #[error("database: {0}")]
    Sql(#[from] rusqlite::Error),
    #[error("no job {0}")]
    NoJob(i64),
    #[error("job {id}: {source}")]
    Transition { id: i64, source: TransitionError },
    #[error("job {id} has an unreadable spec in the database: {message}")]
    Corrupt { id: i64, message: String },
    #[error("{0}")]
    User(String),
    #[error("moving the uploaded files of job {id} into place: {source}")]
    Files { id: i64, source: std::io::Error },
}

/// A job as stored.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Job {
    pub id: i64,
    pub name: String,
    pub owner: String,
    pub kind: String,
    pub state: JobState,
    /// The printer printing it, or that printed it last.
    pub printer: Option<String>,
    /// 0 to 1 for the current step (computing or printing the current copy).
    pub progress: f64,
    /// Why it failed, or what it waits for.
    pub message: Option<String>,
    pub copies: u32,
    pub copies_done: u32,
    pub priority: i32,
    pub created_ms: i64,
    pub updated_ms: i64,
    /// Not in the job's JSON: a job line (the API's list and events) leaves
    /// the spec out, and the API's job detail writes it after the line.
    #[serde(skip_serializing)]
    pub spec: JobSpec,
}

/// What to insert: a validated spec, who asked, and optionally a folder of
/// uploaded files that becomes the job's folder.
#[derive(Debug)]
pub struct NewJob {
    pub spec: JobSpec,
    pub owner: String,
    pub files: Option<PathBuf>,
    /// Store it `held` (waiting for a person to start it) instead of `queued`.
    pub held: bool,
}

#[derive(Debug, Clone, Default)]
pub struct JobFilter {
    pub state: Option<JobState>,
    pub owner: Option<String>,
    pub kind: Option<String>,
    pub printer: Option<String>,
    pub limit: Option<u32>,
}

/// What [`Store::open`] changed because the last run did not end cleanly.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Recovery {
    /// Prints cut short: now `interrupted`.
    pub interrupted: Vec<i64>,
    /// Computations cut short: back to `queued`, to be computed once more.
    pub requeued: Vec<i64>,
}

#[derive(Debug)]
pub struct Store {
    conn: Mutex<Connection>,
    artifacts: Artifacts,
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS jobs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    name TEXT NOT NULL,
    owner TEXT NOT NULL,
    kind TEXT NOT NULL,
    spec TEXT NOT NULL,
    state TEXT NOT NULL,
    printer TEXT,
    progress REAL NOT NULL DEFAULT 0,
    message TEXT,
    copies INTEGER NOT NULL,
    copies_done INTEGER NOT NULL DEFAULT 0,
    priority INTEGER NOT NULL,
    position INTEGER NOT NULL,
    created_ms INTEGER NOT NULL,
    updated_ms INTEGER NOT NULL
);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs (state, priority, position);
CREATE TABLE IF NOT EXISTS users (
    name TEXT PRIMARY KEY,
    key_hash TEXT NOT NULL UNIQUE,
    admin INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS settings (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS job_history (
    job INTEGER NOT NULL,
    state TEXT NOT NULL,
    at_ms INTEGER NOT NULL,
    message TEXT
);
CREATE INDEX IF NOT EXISTS job_history_job ON job_history (job);
CREATE TABLE IF NOT EXISTS sessions (
    id_hash TEXT PRIMARY KEY,
    user TEXT NOT NULL,
    csrf TEXT NOT NULL,
    expires_ms INTEGER NOT NULL
);
";

const COLUMNS: &str = "id, name, owner, kind, state, printer, progress, message, copies, copies_done, priority, created_ms, updated_ms, spec";

pub(crate) fn now_ms() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64)
}

impl Store {
    /// Open (or create) `<data_dir>/queue.sqlite3` and recover from an
    /// unclean stop: see [`Recovery`].
    pub fn open(data_dir: &Path) -> Result<(Self, Recovery), StoreError> {
        let store = Self::open_shared(data_dir)?;
        let recovery = store.recover()?;
        let _ = std::fs::remove_dir_all(data_dir.join("incoming"));
        Ok((store, recovery))
    }

    /// Open without recovery, for admin commands (`dualtile users add`) that
    /// may run beside a live daemon: only the daemon may decide that a
    /// `printing` job was cut short.
    pub fn open_shared(data_dir: &Path) -> Result<Self, StoreError> {
        let path = data_dir.join("queue.sqlite3");
        let open_err = |source| StoreError::Open { path: path.clone(), source };
        std::fs::create_dir_all(data_dir)
            .map_err(|source| StoreError::DataDir { path: data_dir.to_owned(), source })?;
        let conn = Connection::open(&path).map_err(open_err)?;
        conn.pragma_update(None, "journal_mode", "WAL").map_err(open_err)?;
        // FULL: in WAL mode NORMAL may lose the last commits on power loss;
        // we promise durability before acknowledging.
        conn.pragma_update(None, "synchronous", "FULL").map_err(open_err)?;
        conn.busy_timeout(std::time::Duration::from_secs(5)).map_err(open_err)?;
        conn.execute_batch(SCHEMA).map_err(open_err)?;
        Ok(Self { conn: Mutex::new(conn), artifacts: Artifacts::new(data_dir) })
    }

    pub fn artifacts(&self) -> &Artifacts {
        &self.artifacts
    }

    pub(crate) fn conn(&self) -> MutexGuard<'_, Connection> {
        // A panic while holding the lock cannot leave SQLite half-written
        // (transactions roll back), so the poisoned guard is safe to reuse.
        self.conn.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn recover(&self) -> Result<Recovery, StoreError> {
        let mut conn = self.conn();
        let tx = conn.transaction()?;
        let ids = |state: JobState| -> Result<Vec<i64>, rusqlite::Error> {
            let mut stmt = tx.prepare("SELECT id FROM jobs WHERE state = ?1 ORDER BY id")?;
            stmt.query_map([state.as_str()], |r| r.get(0))?.collect()
        };
        let recovery = Recovery { interrupted: ids(JobState::Printing)?, requeued: ids(JobState::Computing)? };
        let now = now_ms();
        tx.execute(
            "INSERT INTO job_history (job, state, at_ms, message)
             SELECT id, CASE state WHEN 'printing' THEN 'interrupted' ELSE 'queued' END, ?1, 'the daemon restarted'
             FROM jobs WHERE state IN ('printing', 'computing')",
            [now],
        )?;
        tx.execute(
            "UPDATE jobs SET state = 'interrupted', progress = 0, updated_ms = ?1,
             message = 'the daemon stopped while this was printing; check the printer, then retry or cancel'
             WHERE state = 'printing'",
            [now],
        )?;
        tx.execute(
            "UPDATE jobs SET state = 'queued', progress = 0, updated_ms = ?1, message = NULL WHERE state = 'computing'",
            [now],
        )?;
        tx.commit()?;
        Ok(recovery)
    }

    /// Insert a validated job in state `queued` (or `held`, see
    /// [`NewJob::held`]). When this returns the job is on disk, its uploaded
    /// files in place. States are stored as their words, so a new state
    /// needs no change to an existing database.
    pub fn insert(&self, new: &NewJob) -> Result<Job, StoreError> {
        let spec_json = serde_json::to_string(&new.spec).map_err(|e| StoreError::User(e.to_string()))?;
        let now = now_ms();
        let mut conn = self.conn();
        let tx = conn.transaction()?;
        tx.execute(
            "INSERT INTO jobs (name, owner, kind, spec, state, copies, priority, position, created_ms, updated_ms)
             VALUES (?1, ?2, ?3, ?4, ?8, ?5, ?6, 0, ?7, ?7)",
            params![
                new.spec.name(),
                new.owner,
                new.spec.kind(),
                spec_json,
                new.spec.copies(),
                new.spec.priority(),
                now,
                if new.held { JobState::Held } else { JobState::Queued }.as_str(),
            ],
        )?;
        let id = tx.last_insert_rowid();
        tx.execute("UPDATE jobs SET position = id WHERE id = ?1", [id])?;
        let first = if new.held { JobState::Held } else { JobState::Queued };
        tx.execute(
            "INSERT INTO job_history (job, state, at_ms) VALUES (?1, ?2, ?3)",
            params![id, first.as_str(), now],
        )?;
        let dir = self.artifacts.job_dir(id);
        // A folder with this id can only be left over from an insert whose
        // transaction never committed: it belongs to no job.
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|source| StoreError::Files { id, source })?;
        }
        if let Some(files) = &new.files {
            std::fs::create_dir_all(dir.parent().unwrap_or(&dir)).map_err(|source| StoreError::Files { id, source })?;
            std::fs::rename(files, &dir).map_err(|source| StoreError::Files { id, source })?;
            if let Some(parent) = dir.parent() {
                std::fs::File::open(parent)
                    .and_then(|d| d.sync_all())
                    .map_err(|source| StoreError::Files { id, source })?;
            }
        }
        tx.commit()?;
        drop(conn);
        self.get(id)
    }

    /// A fresh folder under `<data>/incoming` for uploads not yet accepted.
    pub fn staging_dir(&self, data_dir: &Path) -> std::io::Result<tempfile::TempDir> {
        let incoming = data_dir.join("incoming");
        std::fs::create_dir_all(&incoming)?;
        tempfile::Builder::new().prefix("upload-").tempdir_in(incoming)
    }

    pub fn get(&self, id: i64) -> Result<Job, StoreError> {
        let conn = self.conn();
        let mut stmt = conn.prepare_cached(&format!("SELECT {COLUMNS} FROM jobs WHERE id = ?1"))?;
        let job = stmt.query_row([id], read_job).optional()?;
        job.ok_or(StoreError::NoJob(id))?.map_err(|message| StoreError::Corrupt { id, message })
    }

    /// Jobs in queue order: highest priority first, then position.
    pub fn list(&self, filter: &JobFilter) -> Result<Vec<Job>, StoreError> {
        let conn = self.conn();
        let mut stmt = conn.prepare_cached(&format!(
            "SELECT {COLUMNS} FROM jobs
             WHERE (?1 IS NULL OR state = ?1) AND (?2 IS NULL OR owner = ?2) AND (?3 IS NULL OR kind = ?3)
               AND (?4 IS NULL OR printer = ?4)
             ORDER BY priority DESC, position, id LIMIT ?5"
        ))?;
        let limit = filter.limit.map_or(-1, i64::from);
        let rows = stmt.query_map(
            params![filter.state.map(JobState::as_str), filter.owner, filter.kind, filter.printer, limit],
            read_job,
        )?;
        let mut jobs = Vec::new();
        for row in rows {
            jobs.push(row?.map_err(|message| StoreError::Corrupt { id: -1, message })?);
        }
        Ok(jobs)
    }

    /// Move job `id` to `to`, checking the state machine; `update` may set
    /// more columns in the same transaction.
    pub fn transition(&self, id: i64, to: JobState, change: Change) -> Result<Job, StoreError> {
        {
            let mut conn = self.conn();
            let tx = conn.transaction()?;
            let from: Option<String> =
                tx.query_row("SELECT state FROM jobs WHERE id = ?1", [id], |r| r.get(0)).optional()?;
            let from = from.ok_or(StoreError::NoJob(id))?;
            let from: JobState =
                from.parse().map_err(|message: String| StoreError::Corrupt { id, message: message.clone() })?;
            from.check(to).map_err(|source| StoreError::Transition { id, source })?;
            let now = now_ms();
            tx.execute(
                "INSERT INTO job_history (job, state, at_ms, message) VALUES (?1, ?2, ?3, ?4)",
                params![id, to.as_str(), now, change.message.clone().flatten()],
            )?;
            tx.execute(
                "UPDATE jobs SET state = ?2, updated_ms = ?3,
                   message = CASE WHEN ?4 THEN ?5 ELSE message END,
                   printer = CASE WHEN ?6 THEN ?7 ELSE printer END,
                   progress = COALESCE(?8, progress),
                   copies_done = COALESCE(?9, copies_done)
                 WHERE id = ?1",
                params![
                    id,
                    to.as_str(),
                    now,
                    change.message.is_some(),
                    change.message.flatten(),
                    change.printer.is_some(),
                    change.printer.flatten(),
                    change.progress,
                    change.copies_done
                ],
            )?;
            tx.commit()?;
        }
        self.get(id)
    }

    /// Progress is advisory: written without a state change, and callers
    /// throttle it.
    pub fn set_progress(&self, id: i64, progress: f64) -> Result<(), StoreError> {
        self.conn().execute(
            "UPDATE jobs SET progress = ?2, updated_ms = ?3 WHERE id = ?1",
            params![id, progress.clamp(0.0, 1.0), now_ms()],
        )?;
        Ok(())
    }

    /// Progress with a note of what is being done (`computing: slice`),
    /// only while the job computes: a late report cannot touch a job that
    /// moved on.
    pub fn set_computing_progress(&self, id: i64, progress: f64, message: &str) -> Result<(), StoreError> {
        self.conn().execute(
            "UPDATE jobs SET progress = ?2, message = ?3, updated_ms = ?4 WHERE id = ?1 AND state = 'computing'",
            params![id, progress.clamp(0.0, 1.0), message, now_ms()],
        )?;
        Ok(())
    }

    /// Change priority and/or put the job before job `before` in the queue.
    pub fn reorder(&self, id: i64, priority: Option<i32>, before: Option<i64>) -> Result<Job, StoreError> {
        {
            let mut conn = self.conn();
            let tx = conn.transaction()?;
            if tx.execute("UPDATE jobs SET priority = COALESCE(?2, priority) WHERE id = ?1", params![id, priority])?
                == 0
            {
                return Err(StoreError::NoJob(id));
            }
            if let Some(before) = before {
                let pos: i64 = tx
                    .query_row("SELECT position FROM jobs WHERE id = ?1", [before], |r| r.get(0))
                    .optional()?
                    .ok_or(StoreError::NoJob(before))?;
                tx.execute("UPDATE jobs SET position = position + 1 WHERE position >= ?1", [pos])?;
                tx.execute("UPDATE jobs SET position = ?2 WHERE id = ?1", params![id, pos])?;
            }
            tx.commit()?;
        }
        self.get(id)
    }

    pub fn queue_paused(&self) -> Result<bool, StoreError> {
        let v: Option<String> = self
            .conn()
            .query_row("SELECT value FROM settings WHERE key = 'queue_paused'", [], |r| r.get(0))
            .optional()?;
        Ok(v.as_deref() == Some("1"))
    }

    pub fn set_queue_paused(&self, paused: bool) -> Result<(), StoreError> {
        self.conn().execute(
            "INSERT INTO settings (key, value) VALUES ('queue_paused', ?1)
             ON CONFLICT (key) DO UPDATE SET value = excluded.value",
            [if paused { "1" } else { "0" }],
        )?;
        Ok(())
    }

    /// Add a user and return the only copy of their key.
    pub fn add_user(&self, name: &str, admin: bool) -> Result<ApiKey, StoreError> {
        check_user_name(name).map_err(StoreError::User)?;
        let key = ApiKey::generate();
        let inserted = self.conn().execute(
            "INSERT INTO users (name, key_hash, admin) VALUES (?1, ?2, ?3) ON CONFLICT (name) DO NOTHING",
            params![name, hash_key(&key.secret), admin],
        )?;
        if inserted == 0 {
            return Err(StoreError::User(format!("a user named `{name}` already exists")));
        }
        Ok(key)
    }

    /// Make or update a user from the configuration file, whose key is
    /// given by its hash. The hash is the stored form, so it is stored as is.
    pub fn put_user(&self, name: &str, admin: bool, key_hash: &str) -> Result<(), StoreError> {
        check_user_name(name).map_err(StoreError::User)?;
        let conn = self.conn();
        let taken: Option<String> = conn
            .query_row("SELECT name FROM users WHERE key_hash = ?1 AND name != ?2", params![key_hash, name], |r| {
                r.get(0)
            })
            .optional()?;
        if let Some(other) = taken {
            return Err(StoreError::User(format!("user `{name}`: that key already belongs to `{other}`")));
        }
        conn.execute(
            "INSERT INTO users (name, key_hash, admin) VALUES (?1, ?2, ?3)
             ON CONFLICT (name) DO UPDATE SET key_hash = excluded.key_hash, admin = excluded.admin",
            params![name, key_hash, admin],
        )?;
        Ok(())
    }

    pub fn user_by_key(&self, secret: &str) -> Result<Option<User>, StoreError> {
        Ok(self
            .conn()
            .query_row("SELECT name, admin FROM users WHERE key_hash = ?1", [hash_key(secret)], |r| {
                Ok(User { name: r.get(0)?, admin: r.get(1)? })
            })
            .optional()?)
    }

    pub fn has_users(&self) -> Result<bool, StoreError> {
        Ok(self.conn().query_row("SELECT EXISTS (SELECT 1 FROM users)", [], |r| r.get(0))?)
    }
}

/// Columns a transition may change besides the state. `Some(None)` clears a
/// column, `None` leaves it.
#[derive(Debug, Clone, Default)]
pub struct Change {
    pub message: Option<Option<String>>,
    pub printer: Option<Option<String>>,
    pub progress: Option<f64>,
    pub copies_done: Option<u32>,
}

impl Change {
    pub fn message(text: impl Into<String>) -> Self {
        Self { message: Some(Some(text.into())), ..Self::default() }
    }
}

fn read_job(r: &Row<'_>) -> rusqlite::Result<Result<Job, String>> {
    let state: String = r.get(4)?;
    let spec: String = r.get(13)?;
    let state = match state.parse() {
        Ok(s) => s,
        Err(e) => return Ok(Err(e)),
    };
    let spec = match serde_json::from_str(&spec) {
        Ok(s) => s,
        Err(e) => return Ok(Err(e.to_string())),
    };
    Ok(Ok(Job {
        id: r.get(0)?,
        name: r.get(1)?,
        owner: r.get(2)?,
        kind: r.get(3)?,
        state,
        printer: r.get(5)?,
        progress: r.get(6)?,
        message: r.get(7)?,
        copies: r.get(8)?,
        copies_done: r.get(9)?,
        priority: r.get(10)?,
        created_ms: r.get(11)?,
        updated_ms: r.get(12)?,
        spec,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn print_spec(name: &str) -> JobSpec {
        JobSpec::parse(&format!(r#"{{"kind": "print", "name": "{name}", "gcode": "part.gcode"}}"#)).unwrap()
    }

    fn insert(store: &Store, name: &str) -> Job {
        store.insert(&NewJob { spec: print_spec(name), owner: "ann".into(), files: None, held: false }).unwrap()
    }

    #[test]
    fn jobs_survive_reopening_and_recovery_never_resumes_a_print() {
        let dir = tempfile::tempdir().unwrap();
        let (store, recovery) = Store::open(dir.path()).unwrap();
        assert_eq!(recovery, Recovery::default());
        let printing = insert(&store, "a").id;
        let computing = insert(&store, "b").id;
        let queued = insert(&store, "c").id;
        store.transition(printing, JobState::Ready, Change::default()).unwrap();
        store.transition(printing, JobState::Printing, Change::default()).unwrap();
        store.transition(computing, JobState::Computing, Change::default()).unwrap();
        drop(store);

        let (store, recovery) = Store::open(dir.path()).unwrap();
        assert_eq!(recovery, Recovery { interrupted: vec![printing], requeued: vec![computing] });
        assert_eq!(store.get(printing).unwrap().state, JobState::Interrupted);
        assert_eq!(store.get(computing).unwrap().state, JobState::Queued);
        assert_eq!(store.get(queued).unwrap().state, JobState::Queued);
        assert_eq!(store.list(&JobFilter::default()).unwrap().len(), 3);
    }

    #[test]
    fn a_held_job_stays_held_across_a_restart_until_started() {
        let dir = tempfile::tempdir().unwrap();
        // A database made before `held` existed opens, and its jobs keep their states.
        let (store, _) = Store::open(dir.path()).unwrap();
        let old = insert(&store, "old").id;
        let held =
            store.insert(&NewJob { spec: print_spec("h"), owner: "ann".into(), files: None, held: true }).unwrap();
        assert_eq!(held.state, JobState::Held);
        drop(store);
        let (store, recovery) = Store::open(dir.path()).unwrap();
        assert_eq!(recovery, Recovery::default(), "recovery leaves a held job alone");
        assert_eq!(store.get(held.id).unwrap().state, JobState::Held);
        assert_eq!(store.get(old).unwrap().state, JobState::Queued);
        let queued = JobFilter { state: Some(JobState::Queued), ..JobFilter::default() };
        assert_eq!(store.list(&queued).unwrap().iter().map(|j| j.id).collect::<Vec<_>>(), [old]);
        assert!(store.transition(held.id, JobState::Printing, Change::default()).is_err());
        assert_eq!(store.transition(held.id, JobState::Queued, Change::default()).unwrap().state, JobState::Queued);
        // Its history starts where it started: held, then queued.
        let states: Vec<JobState> = store.history(held.id).unwrap().iter().map(|h| h.state).collect();
        assert_eq!(states, [JobState::Held, JobState::Queued]);
        let states: Vec<JobState> = store.history(old).unwrap().iter().map(|h| h.state).collect();
        assert_eq!(states, [JobState::Queued]);
    }

    #[test]
    fn illegal_transitions_are_refused_and_change_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (store, _) = Store::open(dir.path()).unwrap();
        let id = insert(&store, "a").id;
        let err = store.transition(id, JobState::Done, Change::message("x")).unwrap_err();
        assert!(matches!(err, StoreError::Transition { .. }), "{err}");
        let job = store.get(id).unwrap();
        assert_eq!((job.state, job.message), (JobState::Queued, None));
        assert!(matches!(store.transition(999, JobState::Ready, Change::default()), Err(StoreError::NoJob(999))));
    }

    #[test]
    fn priority_and_reorder_decide_the_queue_order() {
        let dir = tempfile::tempdir().unwrap();
        let (store, _) = Store::open(dir.path()).unwrap();
        let [a, b, c] = ["a", "b", "c"].map(|n| insert(&store, n).id);
        let order = || store.list(&JobFilter::default()).unwrap().iter().map(|j| j.id).collect::<Vec<_>>();
        assert_eq!(order(), [a, b, c]);
        store.reorder(c, None, Some(a)).unwrap();
        assert_eq!(order(), [c, a, b]);
        store.reorder(b, Some(5), None).unwrap();
        assert_eq!(order(), [b, c, a]);
        let only_queued = JobFilter { state: Some(JobState::Queued), limit: Some(2), ..JobFilter::default() };
        assert_eq!(store.list(&only_queued).unwrap().len(), 2);
    }

    #[test]
    fn staged_files_become_the_job_folder_and_leftovers_are_cleared() {
        let dir = tempfile::tempdir().unwrap();
        let (store, _) = Store::open(dir.path()).unwrap();
        // A folder left by an insert that never committed.
        std::fs::create_dir_all(dir.path().join("jobs/1")).unwrap();
        std::fs::write(dir.path().join("jobs/1/stale.gcode"), "old").unwrap();
        let staging = store.staging_dir(dir.path()).unwrap().keep();
        std::fs::write(staging.join("part.gcode"), "G28\n").unwrap();
        let job = store
            .insert(&NewJob { spec: print_spec("a"), owner: "ann".into(), files: Some(staging), held: false })
            .unwrap();
        assert_eq!(job.id, 1);
        assert_eq!(store.artifacts().list(1), ["part.gcode"]);
    }

    #[test]
    fn users_are_found_by_key_only() {
        let dir = tempfile::tempdir().unwrap();
        let (store, _) = Store::open(dir.path()).unwrap();
        assert!(!store.has_users().unwrap());
        let key = store.add_user("ann", true).unwrap();
        assert!(store.add_user("ann", false).is_err());
        assert!(store.add_user("../x", false).is_err());
        assert_eq!(store.user_by_key(&key.secret).unwrap(), Some(User { name: "ann".into(), admin: true }));
        assert_eq!(store.user_by_key("dtk_wrong").unwrap(), None);
        store.set_queue_paused(true).unwrap();
        assert!(store.queue_paused().unwrap());
    }
}
