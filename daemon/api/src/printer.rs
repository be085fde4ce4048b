//! A printer of the farm as the daemon sees it: its status, the commands it
//! takes and how a print ended. One tokio task owns each printer
//! ([`crate::marlin::spawn`]: the Marlin host protocol over a serial port or
//! over the in-memory link to the simulated firmware); commands go in over a
//! channel, status comes out over a `watch`, and the end of each print is
//! reported to the scheduler over an `mpsc`.
use std::path::PathBuf;

use serde::Serialize;
use tokio::sync::{mpsc, watch};

/// Temperatures as the printer last reported them, in °C.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Temperatures {
    pub nozzle_c: f64,
    pub nozzle_target_c: f64,
    pub bed_c: f64,
    pub bed_target_c: f64,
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
    /// The printer went away mid-print (its firmware restarted, the port
    /// vanished): nothing says how much was printed.
    Interrupted(String),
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
    /// The simulator clears its own bed; a real printer waits for a person.
    pub auto_clear: bool,
}
