//! Every FDM printer of the farm: our printer task contract (see
//! [`crate::printer`]) on top of `dualtile-marlin`'s print driver, which owns
//! the link and does the Marlin host protocol (line numbers, checksums,
//! resends, timeouts, pause/resume and the cancel G-code). The link is a
//! serial port for a real printer and an in-memory pipe to the simulated
//! Marlin firmware for a `sim` one: the same code path either way.
use std::time::{Duration, Instant};

use dualtile_marlin::driver::{self, Printer};
use dualtile_marlin::sim::SimConfig;
use dualtile_marlin::sim::memory::{self, SimLog};
use dualtile_marlin::transport::Transport;
use dualtile_marlin::{Event, Failure, FlowControl, HostConfig, PrintJob};
use dualtile_profiles::FdmPrinter;
use tokio::sync::{broadcast, mpsc, watch};

use crate::printer::{
    Command, Outcome, PrinterHandle, PrinterSetup, PrinterState, PrinterStatus, Report, Temperatures,
};

/// Host settings from the printer's profile: buffer size, line length and
/// the pause/resume/cancel G-code (templates with placeholders are refused,
/// only the G-code writer can fill those in).
pub fn host_config(profile: &FdmPrinter) -> Result<HostConfig, String> {
    let mut config = HostConfig::default();
    config.max_line_bytes = profile.firmware.max_line_bytes as usize;
    config.flow = match profile.firmware.flow_control {
        dualtile_profiles::FlowControl::SendAhead => {
            FlowControl::SendAhead { window: profile.firmware.command_buffer_lines as usize }
        }
        dualtile_profiles::FlowControl::PingPong => FlowControl::PingPong,
    };
    for (field, template, target) in [
        ("gcode.pause", &profile.gcode.pause, &mut config.pause_gcode),
        ("gcode.resume", &profile.gcode.resume, &mut config.resume_gcode),
        ("gcode.cancel", &profile.gcode.cancel, &mut config.cancel_gcode),
    ] {
        let lines = dualtile_marlin::host::gcode_lines(template);
        if let Some(line) = lines.iter().find(|l| l.contains('{')) {
            return Err(format!("profile {field}: `{line}` has a placeholder the daemon cannot fill in"));
        }
        if field != "gcode.cancel" || !lines.is_empty() {
            *target = lines;
        }
    }
    config.validate().map_err(|e| e.to_string())?;
    Ok(config)
}

/// Start a printer task that drives `transport` with the Marlin driver.
pub fn spawn(
    setup: PrinterSetup,
    transport: Box<dyn Transport>,
    config: HostConfig,
    reports: mpsc::Sender<Report>,
) -> std::io::Result<PrinterHandle> {
    let max_line_bytes = config.max_line_bytes;
    let printer = Printer::spawn(transport, config)?;
    let status = PrinterStatus::idle(&setup, Temperatures::default());
    let (status_tx, status_rx) = watch::channel(status);
    let (commands, rx) = mpsc::channel(16);
    let handle = PrinterHandle::from_parts(setup.name.clone(), commands, status_rx);
    tokio::spawn(run(setup, printer, max_line_bytes, rx, status_tx, reports));
    Ok(handle)
}

/// How a `sim` printer behaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimPace {
    /// `Some(k)`: moves take their planned time from the G-code's feedrates,
    /// divided by `k` (1 is real time). `None`: moves take no time.
    pub speed: Option<f64>,
    /// Every command takes at least this long.
    pub per_command: Duration,
}

/// The simulated firmware for `profile`: its command buffer and line limit,
/// paced as asked.
pub fn sim_config(profile: &FdmPrinter, pace: SimPace) -> SimConfig {
    let mut sim = SimConfig::default();
    sim.buffer = profile.firmware.command_buffer_lines as usize;
    sim.max_line_bytes = profile.firmware.max_line_bytes as usize;
    // Unpaced, homing and heating still take a (short) time, so a test sees the busy protocol.
    sim.time_scale = pace.speed.map_or(0.01, |k| 1.0 / k);
    sim.pace_moves = pace.speed.is_some();
    sim.command_s = (pace.per_command.as_secs_f64() / sim.time_scale).min(60.0);
    sim
}

/// Start a printer task on a new simulated Marlin printer; its log of
/// executed lines is returned with the handle.
pub fn spawn_sim(
    setup: PrinterSetup,
    config: HostConfig,
    sim: SimConfig,
    reports: mpsc::Sender<Report>,
) -> Result<(PrinterHandle, SimLog), String> {
    let (transport, simulator) = memory::spawn(sim).map_err(|e| format!("simulated printer: {e}"))?;
    let log = simulator.log();
    let handle = spawn(setup, Box::new(transport), config, reports).map_err(|e| e.to_string())?;
    Ok((handle, log))
}

/// Failures that leave the job's result unknown rather than wrong: the
/// printer went away under it.
fn outcome_of(failure: &Failure) -> Outcome {
    match failure {
        Failure::FirmwareReset | Failure::Disconnected(_) => Outcome::Interrupted(failure.to_string()),
        _ => Outcome::Failed(failure.to_string()),
    }
}

const PROGRESS_EVERY: Duration = Duration::from_millis(250);

async fn run(
    setup: PrinterSetup,
    printer: Printer,
    max_line_bytes: usize,
    mut commands: mpsc::Receiver<Command>,
    status: watch::Sender<PrinterStatus>,
    reports: mpsc::Sender<Report>,
) {
    let mut events = printer.subscribe();
    let mut telemetry = printer.telemetry();
    let mut current: Option<i64> = None;
    let mut last_progress = Instant::now();
    let finish = |status: &watch::Sender<PrinterStatus>, outcome: &Outcome| {
        let clear = setup.auto_clear || *outcome != Outcome::Done;
        status.send_modify(|s| {
            s.job = None;
            s.progress = 0.0;
            s.state = if clear { PrinterState::Idle } else { PrinterState::AwaitingClear };
            s.message = match outcome {
                Outcome::Failed(m) | Outcome::Interrupted(m) => Some(m.clone()),
                _ if !clear => Some("clear the bed, then confirm".into()),
                _ => None,
            };
        });
    };
    loop {
        tokio::select! {
            command = commands.recv() => {
                let Some(command) = command else { break };
                match command {
                    Command::Start { job, gcode } => {
                        let busy = current.is_some() || status.borrow().state != PrinterState::Idle;
                        let started = if busy {
                            Err(format!("printer `{}` is not idle", setup.name))
                        } else {
                            start(&printer, &gcode, max_line_bytes).await
                        };
                        match started {
                            Ok(()) => {
                                current = Some(job);
                                status.send_modify(|s| {
                                    s.state = PrinterState::Printing;
                                    s.job = Some(job);
                                    s.progress = 0.0;
                                    s.message = None;
                                });
                            }
                            Err(message) => {
                                let outcome = Outcome::Failed(message);
                                let _ = reports.send(Report::Finished { printer: setup.name.clone(), job, outcome }).await;
                            }
                        }
                    }
                    Command::Pause => { let _ = printer.request(driver::Command::Pause).await; }
                    Command::Resume => { let _ = printer.request(driver::Command::Resume).await; }
                    Command::Cancel => { let _ = printer.request(driver::Command::Cancel).await; }
                    Command::Cleared => status.send_modify(|s| {
                        if s.state == PrinterState::AwaitingClear {
                            s.state = PrinterState::Idle;
                            s.message = None;
                        }
                    }),
                }
            }
            event = events.recv() => {
                let event = match event {
                    Ok(event) => event,
                    Err(broadcast::error::RecvError::Lagged(_)) => continue,
                    Err(broadcast::error::RecvError::Closed) => break,
                };
                let outcome = match event {
                    Event::PrintFinished => Some(Outcome::Done),
                    Event::PrintCancelled => Some(Outcome::Cancelled),
                    Event::Failed(failure) => {
                        status.send_modify(|s| s.message = Some(failure.to_string()));
                        Some(outcome_of(&failure))
                    }
                    Event::Paused => { status.send_modify(|s| s.state = PrinterState::Paused); None }
                    Event::Resumed => { status.send_modify(|s| s.state = PrinterState::Printing); None }
                    _ => None,
                };
                if let Some(outcome) = outcome
                    && let Some(job) = current.take()
                {
                    let failed = matches!(outcome, Outcome::Failed(_) | Outcome::Interrupted(_));
                    finish(&status, &outcome);
                    if failed && telemetry.borrow().failure.is_some() {
                        status.send_modify(|s| s.state = PrinterState::Offline);
                    }
                    let _ = reports.send(Report::Finished { printer: setup.name.clone(), job, outcome }).await;
                }
            }
            changed = telemetry.changed() => {
                if changed.is_err() {
                    break;
                }
                let t = telemetry.borrow_and_update().clone();
                status.send_modify(|s| {
                    if let Some(temps) = &t.temperatures {
                        let hotend = temps.hotends.first();
                        s.temperatures = Temperatures {
                            nozzle_c: hotend.map_or(0.0, |h| h.actual_c),
                            nozzle_target_c: hotend.and_then(|h| h.target_c).unwrap_or(0.0),
                            bed_c: temps.bed.as_ref().map_or(0.0, |h| h.actual_c),
                            bed_target_c: temps.bed.as_ref().and_then(|h| h.target_c).unwrap_or(0.0),
                        };
                    }
                    if let Some(p) = &t.progress && current.is_some() {
                        s.progress = (p.percent / 100.0).clamp(0.0, 1.0);
                    }
                    if let Some(f) = &t.failure {
                        s.state = PrinterState::Offline;
                        s.message = Some(f.to_string());
                    }
                });
                if let (Some(job), Some(p)) = (current, &t.progress)
                    && last_progress.elapsed() >= PROGRESS_EVERY
                {
                    last_progress = Instant::now();
                    let progress = (p.percent / 100.0).clamp(0.0, 1.0);
                    let _ = reports.send(Report::Progress { printer: setup.name.clone(), job, progress }).await;
                }
            }
        }
    }
    if let Some(job) = current {
        let outcome = Outcome::Interrupted("the printer connection ended".into());
        let _ = reports.send(Report::Finished { printer: setup.name.clone(), job, outcome }).await;
    }
    printer.close().await;
}

async fn start(printer: &Printer, gcode: &std::path::Path, max_line_bytes: usize) -> Result<(), String> {
    let text = tokio::fs::read_to_string(gcode).await.map_err(|e| format!("cannot read {}: {e}", gcode.display()))?;
    let job = tokio::task::spawn_blocking(move || PrintJob::from_gcode(&text, max_line_bytes))
        .await
        .map_err(|e| e.to_string())?
        .map_err(|e| format!("{}: {e}", gcode.display()))?;
    printer.request(driver::Command::Print(job)).await.map_err(|e| e.to_string())
}
