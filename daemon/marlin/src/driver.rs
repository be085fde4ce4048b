//! One tokio task per printer port: it owns a [`Host`], takes [`Command`]s
//! over a channel and publishes [`Telemetry`] on a watch channel and every
//! [`Event`] on a broadcast channel.
//!
//! The port's blocking reads and writes run on two plain threads, bridged to
//! the task by channels; nothing on the runtime ever blocks on the port.
use std::io;
use std::time::{Duration, Instant};

use tokio::sync::{broadcast, mpsc, watch};

use crate::host::{Event, Failure, Host, HostConfig, Progress, RequestError, Stats};
use crate::job::PrintJob;
use crate::reply::Temperatures;
use crate::transport::{Transport, TransportReader, TransportWriter};

/// Requests to the printer task.
#[derive(Debug)]
#[non_exhaustive]
pub enum Command {
    Print(PrintJob),
    /// One command, sent ahead of the print's remaining lines.
    Send(String),
    Pause,
    Resume,
    Cancel,
    EmergencyStop,
    /// Close the port and end the task.
    Close,
}

/// The printer's state as last seen.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Telemetry {
    pub connected: bool,
    pub temperatures: Option<Temperatures>,
    pub progress: Option<Progress>,
    pub failure: Option<Failure>,
    pub stats: Stats,
    /// Prints finished and cancelled since the port was opened, so a
    /// subscriber that lagged behind the events can still tell how one ended.
    pub prints_finished: u64,
    pub prints_cancelled: u64,
}

/// Talks to the printer task.
#[derive(Debug)]
pub struct Printer {
    commands: mpsc::Sender<(Command, Reply)>,
    telemetry: watch::Receiver<Telemetry>,
    events: broadcast::Sender<Event>,
    task: tokio::task::JoinHandle<()>,
}

/// Longest line kept from the printer; longer chatter is cut.
const MAX_REPLY_BYTES: usize = 4096;

impl Printer {
    /// Opens the transport and starts the task (call within a tokio runtime).
    pub fn spawn(transport: Box<dyn Transport>, config: HostConfig) -> io::Result<Self> {
        let host = Host::new(config, Instant::now()).map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        let describe = transport.describe();
        let (reader, writer) = transport.split()?;
        let (bytes_tx, bytes_rx) = mpsc::channel(64);
        let (write_tx, write_rx) = std::sync::mpsc::channel::<Vec<u8>>();
        spawn_reader(reader, bytes_tx.clone(), &describe)?;
        spawn_writer(writer, write_rx, bytes_tx, &describe)?;
        let (commands, commands_rx) = mpsc::channel(16);
        let (telemetry_tx, telemetry) = watch::channel(Telemetry::default());
        let (events, _) = broadcast::channel(1024);
        let task = tokio::spawn(run(host, bytes_rx, write_tx, commands_rx, telemetry_tx, events.clone()));
        Ok(Self { commands, telemetry, events, task })
    }

    /// Sends a request; the answer says whether the host took it.
    pub async fn request(&self, command: Command) -> Result<(), RequestError> {
        let (tx, rx) = tokio::sync::oneshot::channel();
        let gone = || RequestError::Dead(Failure::Disconnected("the printer task has ended".into()));
        self.commands.send((command, Some(tx))).await.map_err(|_| gone())?;
        rx.await.map_err(|_| gone())?
    }

    pub fn telemetry(&self) -> watch::Receiver<Telemetry> {
        self.telemetry.clone()
    }

    /// Every event from now on. A subscriber that falls 1024 events behind
    /// misses the oldest (and is told so by the channel).
    pub fn subscribe(&self) -> broadcast::Receiver<Event> {
        self.events.subscribe()
    }

    /// Closes the port and waits for the task to end.
    pub async fn close(self) {
        let _ = self.commands.send((Command::Close, None)).await;
        let _ = self.task.await;
    }
}

fn spawn_reader(
    mut reader: Box<dyn TransportReader>,
    tx: mpsc::Sender<io::Result<Vec<u8>>>,
    describe: &str,
) -> io::Result<()> {
    std::thread::Builder::new().name(format!("read {describe}")).spawn(move || {
        let mut buf = vec![0u8; 4096];
        loop {
            let result = match reader.read(&mut buf) {
                Ok(0) => Err(io::Error::new(io::ErrorKind::UnexpectedEof, "the port closed")),
                Ok(n) => Ok(buf[..n].to_vec()),
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
                    ) =>
                {
                    if tx.is_closed() {
                        return;
                    }
                    match reader.check_alive() {
                        Ok(()) => continue,
                        Err(e) => Err(e),
                    }
                }
                Err(e) => Err(e),
            };
            let failed = result.is_err();
            if tx.blocking_send(result).is_err() || failed {
                return;
            }
        }
    })?;
    Ok(())
}

fn spawn_writer(
    mut writer: Box<dyn TransportWriter>,
    rx: std::sync::mpsc::Receiver<Vec<u8>>,
    errors: mpsc::Sender<io::Result<Vec<u8>>>,
    describe: &str,
) -> io::Result<()> {
    std::thread::Builder::new().name(format!("write {describe}")).spawn(move || {
        while let Ok(bytes) = rx.recv() {
            if let Err(e) = writer.write_all(&bytes) {
                let _ = errors.blocking_send(Err(e));
                return;
            }
        }
    })?;
    Ok(())
}

type Reply = Option<tokio::sync::oneshot::Sender<Result<(), RequestError>>>;

async fn run(
    mut host: Host,
    mut bytes: mpsc::Receiver<io::Result<Vec<u8>>>,
    write: std::sync::mpsc::Sender<Vec<u8>>,
    mut commands: mpsc::Receiver<(Command, Reply)>,
    telemetry: watch::Sender<Telemetry>,
    events: broadcast::Sender<Event>,
) {
    let mut partial: Vec<u8> = Vec::new();
    let mut closing = false;
    let mut reader_done = false;
    let mut traffic = Traffic::default();
    loop {
        let mut out = Vec::new();
        while let Some(line) = host.poll_transmit() {
            traffic.push(">>", line.trim_end());
            out.extend_from_slice(line.as_bytes());
        }
        if !out.is_empty() && write.send(out).is_err() {
            host.disconnected("the writer thread ended");
        }
        let (mut finished, mut cancelled) = (0, 0);
        while let Some(event) = host.poll_event() {
            finished += u64::from(event == Event::PrintFinished);
            cancelled += u64::from(event == Event::PrintCancelled);
            if let Event::Failed(f) = &event {
                tracing::warn!("printer: {f}");
                tracing::info!("last serial traffic before the failure:\n{}", traffic.dump());
            }
            let _ = events.send(event);
        }
        let now = Instant::now();
        telemetry.send_modify(|t| {
            t.connected = host.is_connected();
            t.temperatures = host.temperatures().cloned();
            t.progress = host.progress(now);
            t.failure = host.failure().cloned();
            t.stats = host.stats();
            t.prints_finished += finished;
            t.prints_cancelled += cancelled;
        });
        // A failed host may still have something to write later (the heaters-off G-code once more).
        if closing || (host.failure().is_some() && host.poll_timeout().is_none()) {
            break;
        }
        let deadline = host.poll_timeout().map(tokio::time::Instant::from_std);
        tokio::select! {
            received = bytes.recv(), if !reader_done => match received {
                Some(Ok(chunk)) => {
                    let now = Instant::now();
                    partial.extend_from_slice(&chunk);
                    let mut start = 0;
                    while let Some(pos) = partial[start..].iter().position(|&b| b == b'\n') {
                        let line = String::from_utf8_lossy(&partial[start..start + pos]).into_owned();
                        tracing::trace!(target: "serial", "<< {line}");
                        traffic.push("<<", &line);
                        host.handle_line(&line, now);
                        start += pos + 1;
                    }
                    partial.drain(..start);
                    partial.truncate(MAX_REPLY_BYTES);
                }
                Some(Err(e)) => {
                    reader_done = true;
                    host.disconnected(e.to_string());
                }
                None => {
                    reader_done = true;
                    host.disconnected("the reader thread ended");
                }
            },
            command = commands.recv() => match command {
                None | Some((Command::Close, _)) => closing = true,
                Some((command, reply)) => {
                    let now = Instant::now();
                    let result = apply(&mut host, command, now);
                    if let Some(reply) = reply {
                        let _ = reply.send(result);
                    }
                }
            },
            () = sleep_until(deadline) => host.handle_timeout(Instant::now()),
        }
    }
    // A short grace so an emergency stop written just now reaches the port.
    tokio::time::sleep(Duration::from_millis(20)).await;
}

/// The most recent lines each way, dumped when the session fails.
#[derive(Default)]
struct Traffic(std::collections::VecDeque<String>);

impl Traffic {
    const KEEP: usize = 32;

    fn push(&mut self, direction: &str, line: &str) {
        if self.0.len() == Self::KEEP {
            self.0.pop_front();
        }
        self.0.push_back(format!("{direction} {line}"));
    }

    fn dump(&self) -> String {
        self.0.iter().map(String::as_str).collect::<Vec<_>>().join("\n")
    }
}

async fn sleep_until(deadline: Option<tokio::time::Instant>) {
    match deadline {
        Some(d) => tokio::time::sleep_until(d).await,
        None => std::future::pending().await,
    }
}

fn apply(host: &mut Host, command: Command, now: Instant) -> Result<(), RequestError> {
    match command {
        Command::Print(job) => host.start_print(job, now),
        Command::Send(text) => host.send_command(&text, now),
        Command::Pause => host.pause(now),
        Command::Resume => host.resume(now),
        Command::Cancel => host.cancel(now),
        Command::EmergencyStop => {
            host.emergency_stop();
            Ok(())
        }
        Command::Close => Ok(()),
    }
}

/// How a print ended.
#[derive(Debug, Clone, PartialEq)]
pub struct PrintSummary {
    pub lines: usize,
    pub elapsed: Duration,
    pub stats: Stats,
}

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PrintError {
    #[error(transparent)]
    Failed(#[from] Failure),
    #[error("the print was cancelled")]
    Cancelled,
    #[error("the print could not start: {0}")]
    Refused(RequestError),
}

/// Connects, streams `job`, and returns once the printer acknowledged its
/// last line, or with why it did not. `on_progress` is called as
/// acknowledgements arrive (at most every `report_every`).
pub async fn print(
    printer: &Printer,
    job: PrintJob,
    report_every: Duration,
    mut on_progress: impl FnMut(&Progress),
) -> Result<PrintSummary, PrintError> {
    let mut events = printer.subscribe();
    let mut telemetry = printer.telemetry();
    // Wait for the line numbers to be synchronised.
    loop {
        let t = telemetry.borrow_and_update().clone();
        if let Some(f) = t.failure {
            return Err(f.into());
        }
        if t.connected {
            break;
        }
        if telemetry.changed().await.is_err() {
            return Err(Failure::Disconnected("the printer task has ended".into()).into());
        }
    }
    let lines = job.len();
    let started = Instant::now();
    let (finished_before, cancelled_before) = {
        let t = telemetry.borrow();
        (t.prints_finished, t.prints_cancelled)
    };
    printer.request(Command::Print(job)).await.map_err(PrintError::Refused)?;
    let mut last_report: Option<Instant> = None;
    loop {
        tokio::select! {
            event = events.recv() => match event {
                Ok(Event::PrintFinished) => break,
                Ok(Event::PrintCancelled) => return Err(PrintError::Cancelled),
                Ok(Event::Failed(f)) => return Err(f.into()),
                Ok(_) => {}
                Err(broadcast::error::RecvError::Lagged(_)) => {
                    // Missed events: the counters and the failure say how it ended.
                    let t = telemetry.borrow().clone();
                    if t.prints_finished > finished_before {
                        break;
                    }
                    if t.prints_cancelled > cancelled_before {
                        return Err(PrintError::Cancelled);
                    }
                    if let Some(f) = t.failure {
                        return Err(f.into());
                    }
                }
                Err(broadcast::error::RecvError::Closed) => {
                    let failure = telemetry.borrow().failure.clone();
                    return Err(failure.unwrap_or_else(|| Failure::Disconnected("the printer task has ended".into())).into());
                }
            },
            changed = telemetry.changed() => {
                if changed.is_err() {
                    let failure = telemetry.borrow().failure.clone();
                    return Err(failure.unwrap_or_else(|| Failure::Disconnected("the printer task has ended".into())).into());
                }
                let (finished, cancelled) = {
                    let t = telemetry.borrow();
                    (t.prints_finished, t.prints_cancelled)
                };
                if finished > finished_before {
                    break;
                }
                if cancelled > cancelled_before {
                    return Err(PrintError::Cancelled);
                }
                if last_report.is_none_or(|t| t.elapsed() >= report_every) {
                    if let Some(p) = telemetry.borrow_and_update().progress.clone() {
                        on_progress(&p);
                        last_report = Some(Instant::now());
                    }
                }
            }
        }
    }
    Ok(PrintSummary { lines, elapsed: started.elapsed(), stats: printer.telemetry.borrow().stats })
}
