//! The scheduler: one task that moves jobs through their states. It alone
//! starts computations and sends `Start`/`Cancel` to printers, so a cancel
//! can never overtake the start it cancels.
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::time::{Duration, Instant};

use dualtile_queue::store::Change;
use dualtile_queue::{Job, JobFilter, JobSpec, JobState, Store, StoreError};
use tokio::sync::{Notify, Semaphore, broadcast, mpsc, watch};

use crate::events::Event;
use dualtile_pipeline::{Cancel, Progress};

use crate::pipeline::{DesignOutput, PRINT_GCODE, Pipeline, RunContext};
use crate::printer::{Command, Outcome, PrinterHandle, PrinterState, PrinterStatus, Report};

/// How long SIGTERM waits for printers to confirm their cancel G-code.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(20);
/// Progress is written to the database at most this often per job.
const PROGRESS_WRITE_EVERY: Duration = Duration::from_secs(2);

/// Messages from the API to the scheduler.
#[derive(Debug)]
pub enum Notice {
    /// The job was cancelled in the store; stop its print or computation.
    Cancelled(i64),
}

/// State shared between the API handlers and the scheduler.
#[derive(Debug)]
pub struct Shared {
    pub store: Arc<Store>,
    pub printers: BTreeMap<String, PrinterHandle>,
    pub events: broadcast::Sender<Event>,
    pub wake: Notify,
    pub notices: mpsc::Sender<Notice>,
}

impl Shared {
    /// Run a store call on a blocking thread.
    pub async fn db<T: Send + 'static>(
        &self,
        f: impl FnOnce(&Store) -> Result<T, StoreError> + Send + 'static,
    ) -> Result<T, StoreError> {
        let store = self.store.clone();
        match tokio::task::spawn_blocking(move || f(&store)).await {
            Ok(result) => result,
            Err(e) => Err(StoreError::User(format!("database call failed: {e}"))),
        }
    }

    pub fn job_event(&self, job: &Job) {
        let _ = self.events.send(Event::job(job));
    }
}

pub struct Scheduler {
    shared: Arc<Shared>,
    pipeline: Arc<dyn Pipeline>,
    workers: Arc<Semaphore>,
    reports: mpsc::Receiver<Report>,
    notices: mpsc::Receiver<Notice>,
    computed_tx: mpsc::Sender<(i64, Result<DesignOutput, String>)>,
    computed: mpsc::Receiver<(i64, Result<DesignOutput, String>)>,
    /// Printers we sent `Start` to and have not heard `Finished` from.
    busy: HashMap<String, i64>,
    cancel_flags: HashMap<i64, Cancel>,
    progress_written: HashMap<i64, Instant>,
    /// What each ready job asks of a printer, read from its G-code once.
    needs: HashMap<i64, Needs>,
    shutting_down: bool,
}

/// What a print asks of the printer that takes it.
#[derive(Debug, Clone)]
struct Needs {
    /// A design job's G-code is made for its profile's machine.
    profile: Option<String>,
    material: Option<String>,
    /// Where the G-code extrudes, in bed coordinates.
    extent: Option<dualtile_pipeline::Extent>,
}

/// Bed coordinates may overshoot the profile's size by this much (purge
/// lines at the edge, rounding).
const BED_SLACK_MM: f64 = 1.0;

impl Needs {
    /// Why `printer` can never take this print, or `None` if it can.
    fn refusal(&self, printer: &PrinterStatus) -> Option<String> {
        let name = &printer.name;
        if printer.kind != "fdm" {
            return Some(format!("`{name}` is a {} machine, not an FDM printer", printer.kind));
        }
        if let Some(profile) = &self.profile
            && &printer.profile != profile
        {
            return Some(format!("`{name}` is a {}, the G-code is for a {profile}", printer.profile));
        }
        if let (Some(wanted), Some(loaded)) = (&self.material, &printer.material)
            && wanted != loaded
        {
            return Some(format!("`{name}` has {loaded} loaded, the job needs {wanted}"));
        }
        if let Some(e) = self.extent
            && !e.fits(printer.bed_mm, BED_SLACK_MM)
        {
            let [x, y, z] = printer.bed_mm;
            return Some(format!(
                "the print spans x {:.1}..{:.1}, y {:.1}..{:.1}, z up to {:.1} mm, beyond `{name}`'s {x:.0} × {y:.0} × {z:.0} mm",
                e.min_mm[0], e.max_mm[0], e.min_mm[1], e.max_mm[1], e.max_mm[2]
            ));
        }
        None
    }
}

/// What `job`'s G-code asks of a printer (profile, material, where it extrudes).
async fn read_needs(shared: &Shared, job: &Job) -> Needs {
    let (gcode_name, profile, material) = match &job.spec {
        JobSpec::Print(p) => (p.gcode.clone(), None, p.material.clone()),
        JobSpec::Design(d) => (PRINT_GCODE.to_owned(), Some(d.profile.clone()), Some(d.material.clone())),
    };
    let id = job.id;
    let extent = shared
        .db(move |s| {
            let path = s.artifacts().job_dir(id).join(&gcode_name);
            Ok(std::fs::read_to_string(path).ok().and_then(|text| dualtile_pipeline::gcode_extent(&text)))
        })
        .await
        .ok()
        .flatten();
    Needs { profile, material, extent }
}

/// For each printer of the farm, why it cannot take `job` (`None`: it can,
/// once idle): the scheduler's own reasons, for the dashboard.
pub async fn fits(shared: &Shared, job: &Job) -> Vec<(String, Option<String>)> {
    let needs = read_needs(shared, job).await;
    shared
        .printers
        .iter()
        .map(|(name, handle)| {
            let why = match job.spec.printer() {
                Some(wanted) if wanted != name => Some(format!("the job asks for `{wanted}`")),
                _ => needs.refusal(&handle.status()),
            };
            (name.clone(), why)
        })
        .collect()
}

impl std::fmt::Debug for Scheduler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scheduler").field("busy", &self.busy).finish_non_exhaustive()
    }
}

impl Scheduler {
    pub fn new(
        shared: Arc<Shared>,
        pipeline: Arc<dyn Pipeline>,
        workers: usize,
        reports: mpsc::Receiver<Report>,
        notices: mpsc::Receiver<Notice>,
    ) -> Self {
        let (computed_tx, computed) = mpsc::channel(64);
        Self {
            shared,
            pipeline,
            workers: Arc::new(Semaphore::new(workers.max(1))),
            reports,
            notices,
            computed_tx,
            computed,
            busy: HashMap::new(),
            cancel_flags: HashMap::new(),
            progress_written: HashMap::new(),
            needs: HashMap::new(),
            shutting_down: false,
        }
    }

    /// Run until `stop` turns true, then make running prints safe.
    pub async fn run(mut self, mut stop: watch::Receiver<bool>) {
        let mut tick = tokio::time::interval(Duration::from_secs(1));
        let shared = self.shared.clone();
        loop {
            if let Err(e) = self.schedule().await {
                tracing::error!("scheduling: {e}");
            }
            tokio::select! {
                () = shared.wake.notified() => {}
                Some(report) = self.reports.recv() => self.on_report(report).await,
                Some(notice) = self.notices.recv() => self.on_notice(notice).await,
                Some((id, result)) = self.computed.recv() => self.on_computed(id, result).await,
                _ = tick.tick() => {}
                _ = stop.changed() => break,
            }
            if *stop.borrow() {
                break;
            }
        }
        self.shutdown().await;
    }

    async fn schedule(&mut self) -> Result<(), StoreError> {
        if self.shutting_down || self.shared.db(Store::queue_paused).await? {
            return Ok(());
        }
        let queued = self.list(JobState::Queued).await?;
        for job in queued {
            match &job.spec {
                JobSpec::Print(p) => {
                    let name = p.gcode.clone();
                    let has_file = self.shared.db(move |s| Ok(s.artifacts().path(job.id, &name).is_ok())).await?;
                    if has_file {
                        self.step(job.id, JobState::Ready, Change::default()).await;
                    } else {
                        let message = format!("the G-code file `{}` is missing from the job's folder", p.gcode);
                        self.step(job.id, JobState::Failed, Change::message(message)).await;
                    }
                }
                JobSpec::Design(_) => {
                    let Ok(permit) = self.workers.clone().try_acquire_owned() else { continue };
                    if self.step(job.id, JobState::Computing, Change::message("computing")).await.is_some() {
                        self.compute(job, permit);
                    }
                }
            }
        }
        for job in self.list(JobState::Ready).await? {
            let Some(printer) = self.pick_printer(&job).await else { continue };
            let gcode_name = match &job.spec {
                JobSpec::Print(p) => p.gcode.clone(),
                JobSpec::Design(_) => PRINT_GCODE.to_owned(),
            };
            let change = Change {
                printer: Some(Some(printer.clone())),
                progress: Some(0.0),
                message: Some(None),
                ..Change::default()
            };
            self.needs.remove(&job.id);
            if self.step(job.id, JobState::Printing, change).await.is_none() {
                continue;
            }
            let id = job.id;
            let gcode = self.shared.db(move |s| Ok(s.artifacts().job_dir(id).join(gcode_name))).await?;
            let handle = &self.shared.printers[&printer];
            if handle.send(Command::Start { job: id, gcode }).await {
                self.busy.insert(printer, id);
            } else {
                self.step(id, JobState::Failed, Change::message(format!("printer `{printer}` stopped"))).await;
            }
        }
        Ok(())
    }

    async fn list(&self, state: JobState) -> Result<Vec<Job>, StoreError> {
        let filter = JobFilter { state: Some(state), ..JobFilter::default() };
        self.shared.db(move |s| s.list(&filter)).await
    }

    /// The printer for a ready job, or `None` to leave it waiting. A job no
    /// printer of the farm can ever take (wrong profile, too large for every
    /// bed, a material none has loaded, a printer name that does not exist)
    /// fails with the reasons.
    async fn pick_printer(&mut self, job: &Job) -> Option<String> {
        let needs = if let Some(needs) = self.needs.get(&job.id) {
            needs.clone()
        } else {
            let needs = self.read_needs(job).await;
            self.needs.insert(job.id, needs.clone());
            needs
        };
        let candidates: Vec<(&String, &PrinterHandle)> = match job.spec.printer() {
            Some(wanted) => self.shared.printers.get_key_value(wanted).into_iter().collect(),
            None => self.shared.printers.iter().collect(),
        };
        if candidates.is_empty() {
            let names: Vec<_> = self.shared.printers.keys().map(String::as_str).collect();
            let wanted = job.spec.printer().unwrap_or_default();
            let message = format!("no printer named `{wanted}`; printers: {}", names.join(", "));
            self.step(job.id, JobState::Failed, Change::message(message)).await;
            return None;
        }
        let count = candidates.len();
        let mut reasons = Vec::new();
        let mut chosen = None;
        for (name, handle) in candidates {
            let status = handle.status();
            match needs.refusal(&status) {
                Some(why) => reasons.push(why),
                None if chosen.is_none() && !self.busy.contains_key(name) && status.state == PrinterState::Idle => {
                    chosen = Some(name.clone());
                }
                None => {}
            }
        }
        if reasons.len() == count {
            self.needs.remove(&job.id);
            let message = format!("no printer can take this job: {}", reasons.join("; "));
            self.step(job.id, JobState::Failed, Change::message(message)).await;
        }
        chosen
    }

    /// What `job`'s G-code asks of a printer: read once per job.
    async fn read_needs(&self, job: &Job) -> Needs {
        read_needs(&self.shared, job).await
    }

    /// Make one durable transition and tell the event stream. `None` if the
    /// job moved on meanwhile (cancelled by a user, say).
    async fn step(&self, id: i64, to: JobState, change: Change) -> Option<Job> {
        match self.shared.db(move |s| s.transition(id, to, change)).await {
            Ok(job) => {
                tracing::info!(job = id, state = %to, "job state");
                self.shared.job_event(&job);
                Some(job)
            }
            Err(StoreError::Transition { .. }) => None,
            Err(e) => {
                tracing::error!(job = id, "cannot record `{to}`: {e}");
                None
            }
        }
    }

    fn compute(&mut self, job: Job, permit: tokio::sync::OwnedSemaphorePermit) {
        let JobSpec::Design(spec) = job.spec else { return };
        let cancelled = Cancel::new();
        self.cancel_flags.insert(job.id, cancelled.clone());
        let pipeline = self.pipeline.clone();
        let done = self.computed_tx.clone();
        let store = self.shared.store.clone();
        let job_dir = store.artifacts().job_dir(job.id);
        let events = self.shared.events.clone();
        let id = job.id;
        tokio::spawn(async move {
            let result = tokio::task::spawn_blocking(move || {
                // Every report goes to the event stream; the database gets
                // one at each stage boundary and otherwise at most every
                // PROGRESS_WRITE_EVERY (this is a blocking thread: the store
                // may be called directly).
                let last_write = std::sync::Mutex::new((None, Instant::now()));
                let progress = move |p: Progress| {
                    let _ = events.send(Event::Progress {
                        job: id,
                        printer: None,
                        progress: p.overall,
                        stage: Some(p.stage.as_str().to_owned()),
                        stage_progress: Some(p.fraction),
                    });
                    let mut last = last_write.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                    if last.0 != Some(p.stage) || last.1.elapsed() >= PROGRESS_WRITE_EVERY {
                        *last = (Some(p.stage), Instant::now());
                        let message = format!("computing: {}", p.stage);
                        if let Err(e) = store.set_computing_progress(id, p.overall, &message) {
                            tracing::warn!(job = id, "recording progress: {e}");
                        }
                    }
                };
                std::fs::create_dir_all(&job_dir).map_err(|e| format!("{}: {e}", job_dir.display()))?;
                let ctx = RunContext { job_dir: &job_dir, cancelled: &cancelled, progress: &progress };
                pipeline.run(&spec, &ctx)
            })
            .await
            .unwrap_or_else(|e| Err(format!("the pipeline crashed: {e}")));
            drop(permit);
            let _ = done.send((id, result)).await;
        });
    }

    async fn on_computed(&mut self, id: i64, result: Result<DesignOutput, String>) {
        self.cancel_flags.remove(&id);
        let output = match result {
            Ok(output) => output,
            Err(message) => {
                self.step(id, JobState::Failed, Change::message(message)).await;
                return;
            }
        };
        // The pipeline wrote its artifacts into the job's folder, each
        // atomically, before it returned.
        let has_gcode = output.artifacts.iter().any(|name| name == PRINT_GCODE);
        match self.shared.db(move |s| s.get(id)).await {
            Err(e) => tracing::error!(job = id, "reading a computed job: {e}"),
            Ok(job) => {
                let print = matches!(&job.spec, JobSpec::Design(d) if d.print) && has_gcode;
                let to = if print { JobState::Ready } else { JobState::Done };
                let change = Change { message: Some(Some(output.summary)), progress: Some(1.0), ..Change::default() };
                self.step(id, to, change).await;
            }
        }
    }

    async fn on_report(&mut self, report: Report) {
        match report {
            Report::Progress { printer, job, progress } => {
                let _ = self.shared.events.send(Event::Progress {
                    job,
                    printer: Some(printer),
                    progress,
                    stage: None,
                    stage_progress: None,
                });
                let due = self.progress_written.get(&job).is_none_or(|t| t.elapsed() >= PROGRESS_WRITE_EVERY);
                if due {
                    self.progress_written.insert(job, Instant::now());
                    let _ = self.shared.db(move |s| s.set_progress(job, progress)).await;
                }
            }
            Report::Finished { printer, job, outcome } => {
                if self.busy.get(&printer) == Some(&job) {
                    self.busy.remove(&printer);
                }
                self.progress_written.remove(&job);
                self.finished(job, outcome).await;
            }
        }
    }

    async fn finished(&self, id: i64, outcome: Outcome) {
        let Ok(job) = self.shared.db(move |s| s.get(id)).await else { return };
        if job.state != JobState::Printing {
            return; // cancelled through the API: already recorded
        }
        match outcome {
            Outcome::Done => {
                let copies_done = job.copies_done + 1;
                let (to, message) = if copies_done < job.copies {
                    (JobState::Ready, Some(format!("printed {copies_done} of {} copies", job.copies)))
                } else {
                    (JobState::Done, None)
                };
                let progress = if to == JobState::Done { 1.0 } else { 0.0 };
                let change = Change {
                    copies_done: Some(copies_done),
                    progress: Some(progress),
                    message: Some(message),
                    ..Change::default()
                };
                self.step(id, to, change).await;
            }
            Outcome::Cancelled if self.shutting_down => {
                let message = "the daemon was stopped during this print; the cancel G-code was sent";
                self.step(id, JobState::Interrupted, Change::message(message)).await;
            }
            Outcome::Cancelled => {
                self.step(id, JobState::Cancelled, Change::message("cancelled on the printer")).await;
            }
            Outcome::Failed(message) => {
                self.step(id, JobState::Failed, Change::message(message)).await;
            }
            Outcome::Interrupted(message) => {
                self.step(id, JobState::Interrupted, Change::message(message)).await;
            }
        }
    }

    async fn on_notice(&mut self, notice: Notice) {
        match notice {
            Notice::Cancelled(id) => {
                if let Some(flag) = self.cancel_flags.get(&id) {
                    flag.cancel();
                }
                let printer = self.busy.iter().find(|(_, j)| **j == id).map(|(p, _)| p.clone());
                if let Some(printer) = printer {
                    self.shared.printers[&printer].send(Command::Cancel).await;
                }
            }
        }
    }

    /// SIGTERM: start nothing new, cancel running prints (the cancel G-code
    /// switches the heaters off) and wait for the printers to confirm.
    async fn shutdown(&mut self) {
        self.shutting_down = true;
        for flag in self.cancel_flags.values() {
            flag.cancel();
        }
        for printer in self.busy.keys() {
            tracing::warn!(printer, "stopping: cancelling the running print");
            self.shared.printers[printer].send(Command::Cancel).await;
        }
        let deadline = tokio::time::Instant::now() + SHUTDOWN_GRACE;
        while !self.busy.is_empty() {
            match tokio::time::timeout_at(deadline, self.reports.recv()).await {
                Ok(Some(report)) => self.on_report(report).await,
                Ok(None) => break,
                Err(_) => {
                    tracing::error!(printers = ?self.busy.keys().collect::<Vec<_>>(), "printers did not confirm the cancel");
                    break;
                }
            }
        }
    }
}
