//! A printer of the farm. One tokio task owns each printer's link; commands
//! go in over a channel, status comes out over a `watch`, and the end of each
//! print is reported to the scheduler over an `mpsc`.
//!
//! The link ([`PrinterLink`]) is the seam to the Marlin streaming driver:
//! it sends one command and returns once the printer acknowledged it. The
//! in-memory [`crate::sim::SimLink`] stands in for it in the daemon and tests.
use std::future::Future;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::Serialize;
use tokio::io::AsyncBufReadExt as _;
use tokio::sync::{mpsc, watch};

/// Temperatures as the printer last reported them, in °C.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Temperatures {
    pub nozzle_c: f64,
    pub nozzle_target_c: f64,
    pub bed_c: f64,
    pub bed_target_c: f64,
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct LinkError(pub String);

/// Something that carries G-code commands to one printer.
pub trait PrinterLink: Send + 'static {
    /// Send one command (no comment, no line number) and wait until the
    /// printer acknowledged it.
    fn send(&mut self, line: &str) -> impl Future<Output = Result<(), LinkError>> + Send;
    fn temperatures(&self) -> Temperatures;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PrinterState {
    Idle,
    Printing,
    Paused,
    /// A print finished on a real printer: someone must clear the bed and
    /// confirm before the next print starts.
    AwaitingClear,
    /// Not usable (no driver, port gone); `message` says why.
    Offline,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrinterStatus {
    pub name: String,
    pub kind: String,
    pub profile: String,
    /// `sim` or the serial port path.
    pub port: String,
    /// Build volume x, y, z from the profile.
    pub bed_mm: [f64; 3],
    /// The material loaded, when the configuration says.
    pub material: Option<String>,
    pub state: PrinterState,
    pub job: Option<i64>,
    pub progress: f64,
    pub temperatures: Temperatures,
    pub message: Option<String>,
}

impl PrinterStatus {
    /// A printer that has just been set up: idle, no job, no message.
    pub fn idle(setup: &PrinterSetup, temperatures: Temperatures) -> Self {
        Self {
            name: setup.name.clone(),
            kind: "fdm".into(),
            profile: setup.profile.clone(),
            port: setup.port.clone(),
            bed_mm: setup.bed_mm,
            material: setup.material.clone(),
            state: PrinterState::Idle,
            job: None,
            progress: 0.0,
            temperatures,
            message: None,
        }
    }
}

#[derive(Debug)]
pub enum Command {
    Start {
        job: i64,
        gcode: PathBuf,
    },
    Pause,
    Resume,
    /// Stop the current print and send the profile's cancel G-code.
    Cancel,
    /// The bed is clear: the printer may take the next job.
    Cleared,
}

/// How a print ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    Done,
    Cancelled,
    Failed(String),
}

#[derive(Debug, Clone, PartialEq)]
pub enum Report {
    Progress { printer: String, job: i64, progress: f64 },
    Finished { printer: String, job: i64, outcome: Outcome },
}

/// The daemon's side of one printer task.
#[derive(Debug, Clone)]
pub struct PrinterHandle {
    pub name: String,
    commands: mpsc::Sender<Command>,
    status: watch::Receiver<PrinterStatus>,
}

impl PrinterHandle {
    pub fn status(&self) -> PrinterStatus {
        self.status.borrow().clone()
    }

    pub fn watch(&self) -> watch::Receiver<PrinterStatus> {
        self.status.clone()
    }

    /// Queue a command for the printer task; false if the task is gone.
    pub async fn send(&self, command: Command) -> bool {
        self.commands.send(command).await.is_ok()
    }

    pub(crate) fn from_parts(
        name: String,
        commands: mpsc::Sender<Command>,
        status: watch::Receiver<PrinterStatus>,
    ) -> Self {
        Self { name, commands, status }
    }

    /// A handle for a printer we cannot drive: always offline.
    pub fn offline(status: PrinterStatus) -> Self {
        let (commands, mut rx) = mpsc::channel(1);
        let name = status.name.clone();
        let (_tx, status) = watch::channel(status);
        // Drain commands so senders never block; the task ends with the handle.
        tokio::spawn(async move { while rx.recv().await.is_some() {} });
        Self { name, commands, status }
    }
}

/// Static facts about a printer, fixed for the task's lifetime.
#[derive(Debug, Clone)]
pub struct PrinterSetup {
    pub name: String,
    pub profile: String,
    pub port: String,
    pub bed_mm: [f64; 3],
    pub material: Option<String>,
    /// Sent on cancel and on shutdown, one command per line.
    pub cancel_gcode: String,
    /// The simulator clears its own bed; a real printer waits for a person.
    pub auto_clear: bool,
}

/// Start the task that owns `link`.
pub fn spawn<L: PrinterLink>(setup: PrinterSetup, link: L, reports: mpsc::Sender<Report>) -> PrinterHandle {
    let status = PrinterStatus::idle(&setup, link.temperatures());
    let (status_tx, status_rx) = watch::channel(status);
    let (commands, rx) = mpsc::channel(16);
    let name = setup.name.clone();
    tokio::spawn(Task { setup, link, commands: rx, status: status_tx, reports }.run());
    PrinterHandle { name, commands, status: status_rx }
}

struct Task<L> {
    setup: PrinterSetup,
    link: L,
    commands: mpsc::Receiver<Command>,
    status: watch::Sender<PrinterStatus>,
    reports: mpsc::Sender<Report>,
}

/// How often progress is reported at most.
const PROGRESS_EVERY: Duration = Duration::from_millis(250);

impl<L: PrinterLink> Task<L> {
    async fn run(mut self) {
        while let Some(command) = self.commands.recv().await {
            match command {
                Command::Start { job, gcode } => {
                    if self.status.borrow().state != PrinterState::Idle {
                        let outcome = Outcome::Failed(format!("printer `{}` is not idle", self.setup.name));
                        report(&self.reports, Report::Finished { printer: self.setup.name.clone(), job, outcome })
                            .await;
                        continue;
                    }
                    let outcome = self.print(job, gcode).await;
                    let cleared = self.setup.auto_clear || outcome != Outcome::Done;
                    self.status.send_modify(|s| {
                        s.state = if cleared { PrinterState::Idle } else { PrinterState::AwaitingClear };
                        s.job = None;
                        s.progress = 0.0;
                        s.temperatures = self.link.temperatures();
                        s.message = match &outcome {
                            Outcome::Failed(m) => Some(m.clone()),
                            _ if !cleared => Some("clear the bed, then confirm".into()),
                            _ => None,
                        };
                    });
                    report(&self.reports, Report::Finished { printer: self.setup.name.clone(), job, outcome }).await;
                }
                Command::Cleared => self.status.send_modify(|s| {
                    if s.state == PrinterState::AwaitingClear {
                        s.state = PrinterState::Idle;
                        s.message = None;
                    }
                }),
                // Nothing is printing: pause, resume and cancel have nothing to act on.
                Command::Pause | Command::Resume | Command::Cancel => {}
            }
        }
    }

    async fn print(&mut self, job: i64, gcode: PathBuf) -> Outcome {
        let file = match tokio::fs::File::open(&gcode).await {
            Ok(f) => f,
            Err(e) => return Outcome::Failed(format!("cannot open {}: {e}", gcode.display())),
        };
        let total = file.metadata().await.map_or(0, |m| m.len()).max(1);
        self.status.send_modify(|s| {
            s.state = PrinterState::Printing;
            s.job = Some(job);
            s.progress = 0.0;
            s.message = None;
        });
        let mut lines = tokio::io::BufReader::new(file).lines();
        let mut done_bytes = 0u64;
        let mut last_report = Instant::now();
        loop {
            // Commands are looked at between lines: a cancel takes effect
            // after at most one acknowledged command.
            while let Ok(command) = self.commands.try_recv() {
                match command {
                    Command::Cancel => return self.cancel().await,
                    Command::Pause => {
                        if let Some(outcome) = self.paused().await {
                            return outcome;
                        }
                    }
                    Command::Start { job: other, .. } => {
                        let outcome = Outcome::Failed(format!("printer `{}` is busy", self.setup.name));
                        report(
                            &self.reports,
                            Report::Finished { printer: self.setup.name.clone(), job: other, outcome },
                        )
                        .await;
                    }
                    Command::Resume | Command::Cleared => {}
                }
            }
            let line = match lines.next_line().await {
                Ok(Some(line)) => line,
                Ok(None) => break,
                Err(e) => return self.abort(format!("reading {}: {e}", gcode.display())).await,
            };
            done_bytes += line.len() as u64 + 1;
            let command = strip_comment(&line);
            if command.is_empty() {
                continue;
            }
            if let Err(e) = self.link.send(command).await {
                return self.abort(format!("printer link: {e}")).await;
            }
            if last_report.elapsed() >= PROGRESS_EVERY {
                last_report = Instant::now();
                let progress = (done_bytes as f64 / total as f64).min(1.0);
                let temperatures = self.link.temperatures();
                self.status.send_modify(|s| {
                    s.progress = progress;
                    s.temperatures = temperatures;
                });
                report(&self.reports, Report::Progress { printer: self.setup.name.clone(), job, progress }).await;
            }
        }
        self.status.send_modify(|s| s.progress = 1.0);
        Outcome::Done
    }

    /// Wait while paused. `Some(outcome)` if the print ended meanwhile.
    async fn paused(&mut self) -> Option<Outcome> {
        self.status.send_modify(|s| s.state = PrinterState::Paused);
        loop {
            match self.commands.recv().await {
                Some(Command::Resume) => {
                    self.status.send_modify(|s| s.state = PrinterState::Printing);
                    return None;
                }
                Some(Command::Cancel) | None => return Some(self.cancel().await),
                Some(Command::Start { job, .. }) => {
                    let outcome = Outcome::Failed(format!("printer `{}` is busy", self.setup.name));
                    report(&self.reports, Report::Finished { printer: self.setup.name.clone(), job, outcome }).await;
                }
                Some(Command::Pause | Command::Cleared) => {}
            }
        }
    }

    async fn cancel(&mut self) -> Outcome {
        match self.make_safe().await {
            Ok(()) => Outcome::Cancelled,
            Err(e) => Outcome::Failed(format!("cancelled, but the cancel G-code failed: {e}")),
        }
    }

    /// A fault mid-print: still try to switch the heaters off.
    async fn abort(&mut self, why: String) -> Outcome {
        let safe = match self.make_safe().await {
            Ok(()) => "cancel G-code sent".to_owned(),
            Err(e) => format!("the cancel G-code failed too: {e}"),
        };
        Outcome::Failed(format!("{why} ({safe})"))
    }

    async fn make_safe(&mut self) -> Result<(), LinkError> {
        let cancel = self.setup.cancel_gcode.clone();
        for line in cancel.lines().map(strip_comment).filter(|l| !l.is_empty()) {
            self.link.send(line).await?;
        }
        Ok(())
    }
}

// A free function, not a method: `&Task` is not `Send` (the link need not
// be `Sync`), and this is awaited inside the task.
async fn report(reports: &mpsc::Sender<Report>, report: Report) {
    let _ = reports.send(report).await;
}

/// The command part of a G-code line: comments (`;` to the end) and
/// surrounding blanks removed.
pub fn strip_comment(line: &str) -> &str {
    line.split(';').next().unwrap_or("").trim()
}
