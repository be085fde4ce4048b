//! The host side of Marlin's serial protocol as a state machine with no I/O.
//!
//! It is fed the printer's lines ([`Host::handle_line`]) and the clock
//! ([`Host::handle_timeout`] at [`Host::poll_timeout`]), and says what to write
//! ([`Host::poll_transmit`]) and what happened ([`Host::poll_event`]).
//!
//! Correctness rests on the firmware's own checks: every line carries a
//! number and a checksum, and Marlin accepts only `last + 1`. So the host may
//! guess wrong about a missing `ok` (and send the next line early) without
//! ever causing a lost or doubled command: the firmware refuses a gap or a
//! repeat with `Resend: N`, and the host rewinds to N from its history.
mod config;
#[cfg(test)]
mod tests;

use std::collections::VecDeque;
use std::time::{Duration, Instant};

pub use config::{ConfigError, FlowControl, HostConfig, ResendOk, gcode_lines};

use crate::frame;
use crate::job::PrintJob;
use crate::reply::{FirmwareError, HostAction, Reply, Temperatures};

/// Why the host stopped talking to the printer; each ends the print.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Failure {
    #[error("printer not responding: no answer to {pokes} status requests (M105) in {waited_s} s")]
    NotResponding { pokes: u32, waited_s: u64 },
    #[error(
        "the printer reports temperatures but has acknowledged no command for {waited_s} s; the print cannot go on"
    )]
    NotAccepting { waited_s: u64 },
    #[error("the printer's firmware restarted (it said `start`) mid-session; the print cannot continue")]
    FirmwareReset,
    #[error("the printer halted: {0}")]
    Halted(String),
    #[error(
        "the printer asked to resend line {requested}, but lines {oldest}..={newest} are all that were sent and kept"
    )]
    ResendOutOfRange { requested: i64, oldest: u32, newest: u32 },
    #[error("emergency stop (M112) sent")]
    EmergencyStop,
    #[error("the connection to the printer was lost: {0}")]
    Disconnected(String),
}

/// Why a request could not be taken.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RequestError {
    #[error("the printer connection has ended: {0}")]
    Dead(Failure),
    #[error("a print is already running")]
    Busy,
    #[error("no print is running")]
    NoPrint,
    #[error("the print is not paused")]
    NotPaused,
    #[error("`{0}` cannot be framed (it contains `*` or a line break) or is empty")]
    Unframeable(String),
    #[error("`{command}` is {framed} bytes once framed; the firmware keeps at most {limit}")]
    TooLong { command: String, framed: usize, limit: usize },
}

/// What the host reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// Line numbers are synchronised (`M110 N0` acknowledged).
    Connected,
    Temperatures(Temperatures),
    /// The firmware said it is busy with a long command.
    Busy(String),
    /// The firmware asked for lines again from this number.
    ResendRequested(i64),
    /// The firmware did not know a command; the print goes on.
    UnknownCommand(String),
    /// An `Error:` line that is neither a line rejection nor fatal.
    FirmwareError(String),
    /// A host action the host does not act on itself.
    HostAction(String),
    /// Other firmware chatter (`echo:…`).
    Message(String),
    PrintStarted {
        lines: usize,
    },
    Paused,
    Resumed,
    /// Every line of the print was acknowledged by the printer.
    PrintFinished,
    /// The cancel G-code was acknowledged.
    PrintCancelled,
    /// The connection ended; an unfinished print failed with it.
    Failed(Failure),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobState {
    Running,
    /// Feeding stopped; the pause G-code is being sent.
    Pausing,
    Paused,
    /// Feeding stopped for good; the cancel G-code is being sent.
    Cancelling,
}

/// How far a print has come, counted by what the printer acknowledged.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    pub state: JobState,
    pub lines_done: usize,
    pub lines_total: usize,
    pub bytes_done: u64,
    pub bytes_total: u64,
    /// 0–100, by position in the original file.
    pub percent: f64,
    /// Time spent printing, pauses excluded.
    pub elapsed: Duration,
    /// Linear extrapolation from file position; `None` until something is done.
    pub remaining: Option<Duration>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Payload {
    Job(usize),
    Text(String),
}

#[derive(Debug, Clone, PartialEq, Eq)]
struct Sent {
    line: u32,
    payload: Payload,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Settle {
    target: i64,
    remaining: usize,
    quiet_until: Instant,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct InFlight {
    line: u32,
    blocking: bool,
}

/// How the host learns temperatures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reports {
    /// Not asked for (no `temperature_report_s`), or not connected yet.
    Off,
    /// `M155` sent; an unsolicited report must come before this.
    Awaiting(Option<Instant>),
    /// The firmware reports by itself.
    Auto,
    /// The firmware has no auto-report: the host sends `M105` at this time.
    Polling(Instant),
}

#[derive(Debug, Clone, PartialEq)]
enum Link {
    /// `N0 M110 N0` sent (or about to be); waiting for its `ok`.
    Syncing,
    Ready,
    Dead(Failure),
}

#[derive(Debug)]
struct Run {
    job: PrintJob,
    state: JobState,
    /// Next job command to put into the stream.
    next: usize,
    /// Job commands the printer acknowledged.
    acked: usize,
    started: Instant,
    paused_total: Duration,
    paused_since: Option<Instant>,
}

/// The host protocol. See the module documentation.
#[derive(Debug)]
pub struct Host {
    config: HostConfig,
    window: usize,
    link: Link,
    /// Lines sent and kept for resends, contiguous numbers.
    history: VecDeque<Sent>,
    /// Number the next new line gets.
    next_line: u32,
    /// Next line number to transmit; below `next_line` while rewinding.
    cursor: u32,
    /// Highest line number the printer acknowledged.
    acked_line: u32,
    in_flight: VecDeque<InFlight>,
    /// Commands waiting to enter the numbered stream ahead of job lines.
    pending: VecDeque<String>,
    /// An `M110 N0` sent to restart numbering; nothing else is sent until it is acknowledged.
    barrier: Option<u32>,
    resend_ok: ResendOk,
    /// `ok`s that trail resend requests and acknowledge nothing.
    trailing_oks: usize,
    /// While detecting [`ResendOk`]: when to stop waiting for the trailing `ok`.
    deciding_until: Option<Instant>,
    /// After a rewind with other lines in flight: their repeated requests for
    /// the same line are still coming (or were flushed by the firmware).
    settling: Option<Settle>,
    /// Last line the firmware said it accepted (ADVANCED_OK's `N`), exact.
    firmware_has: u32,
    /// After a boot message while connecting: when to send M110 again.
    sync_retry: Option<Instant>,
    /// Free command slots from ADVANCED_OK, minus lines sent since.
    credit: Option<usize>,
    last_progress: Instant,
    pokes: u32,
    silent_since: Instant,
    run: Option<Run>,
    urgent: VecDeque<String>,
    transmit: VecDeque<String>,
    events: VecDeque<Event>,
    temperatures: Option<Temperatures>,
    stats: Stats,
    reports: Reports,
    /// Last `ok` or resend request: a printer that only chatters is not taking commands.
    last_answer: Instant,
    /// The latest time the host was given.
    clock: Instant,
    /// The heaters-off G-code once more, at this time: lines that were on
    /// their way when the firmware restarted draw errors, and Marlin flushes
    /// its receive buffer on each, the first copy with it maybe.
    safe_again: Option<(Instant, Vec<String>)>,
}

/// Counters for diagnostics and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Numbered lines written, resent ones included.
    pub transmitted: u64,
    /// Resend requests acted on (repeats for the same rewind not counted).
    pub resends: u64,
    /// Times an answer was presumed lost (timeouts and `wait`).
    pub stalls: u64,
}

const BLOCKING: [&str; 14] =
    ["G28", "G29", "G4", "G80", "M109", "M190", "M191", "M400", "M303", "M600", "M0", "M1", "M226", "G76"];

fn is_blocking(command: &str) -> bool {
    let word = command.split_whitespace().next().unwrap_or("");
    BLOCKING.contains(&word)
}

impl Host {
    /// A host that starts synchronising line numbers at once: the first thing
    /// [`Host::poll_transmit`] gives is `N0 M110 N0`.
    pub fn new(config: HostConfig, now: Instant) -> Result<Self, ConfigError> {
        config.validate()?;
        let mut host = Self {
            window: config.window(),
            resend_ok: config.resend_ok,
            config,
            link: Link::Syncing,
            history: VecDeque::new(),
            next_line: 1,
            cursor: 1,
            acked_line: 0,
            in_flight: VecDeque::new(),
            pending: VecDeque::new(),
            barrier: None,
            trailing_oks: 0,
            deciding_until: None,
            settling: None,
            firmware_has: 0,
            sync_retry: None,
            credit: None,
            last_progress: now,
            pokes: 0,
            silent_since: now,
            run: None,
            urgent: VecDeque::new(),
            transmit: VecDeque::new(),
            events: VecDeque::new(),
            temperatures: None,
            stats: Stats::default(),
            reports: Reports::Off,
            last_answer: now,
            clock: now,
            safe_again: None,
        };
        host.send_sync();
        Ok(host)
    }

    pub fn is_connected(&self) -> bool {
        self.link == Link::Ready
    }

    /// Why the connection ended, once it has.
    pub fn failure(&self) -> Option<&Failure> {
        match &self.link {
            Link::Dead(f) => Some(f),
            _ => None,
        }
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    pub fn temperatures(&self) -> Option<&Temperatures> {
        self.temperatures.as_ref()
    }

    /// The running print's state; `None` when no print is running (it
    /// finished, was cancelled, or never started).
    pub fn job_state(&self) -> Option<JobState> {
        self.run.as_ref().map(|r| r.state)
    }

    pub fn progress(&self, now: Instant) -> Option<Progress> {
        let run = self.run.as_ref()?;
        let paused = run.paused_total + run.paused_since.map_or(Duration::ZERO, |p| now.saturating_duration_since(p));
        let elapsed = now.saturating_duration_since(run.started).saturating_sub(paused);
        let position = if run.acked == 0 { 0 } else { run.job.file_position(run.acked - 1) };
        let total = run.job.file_bytes().max(1);
        let done = position as f64 / total as f64;
        let remaining = (position > 0).then(|| elapsed.mul_f64((1.0 - done) / done));
        Some(Progress {
            state: run.state,
            lines_done: run.acked,
            lines_total: run.job.len(),
            bytes_done: run.job.command_bytes(run.acked),
            bytes_total: run.job.command_bytes(run.job.len()),
            percent: 100.0 * done,
            elapsed,
            remaining,
        })
    }

    fn alive(&self) -> Result<(), RequestError> {
        match &self.link {
            Link::Dead(f) => Err(RequestError::Dead(f.clone())),
            _ => Ok(()),
        }
    }

    /// Starts feeding a print (after the connection is synchronised).
    pub fn start_print(&mut self, job: PrintJob, now: Instant) -> Result<(), RequestError> {
        self.alive()?;
        if self.run.is_some() {
            return Err(RequestError::Busy);
        }
        self.events.push_back(Event::PrintStarted { lines: job.len() });
        self.run = Some(Run {
            job,
            state: JobState::Running,
            next: 0,
            acked: 0,
            started: now,
            paused_total: Duration::ZERO,
            paused_since: None,
        });
        self.pump(now);
        Ok(())
    }

    /// Queues one command ahead of the print's remaining lines.
    pub fn send_command(&mut self, command: &str, now: Instant) -> Result<(), RequestError> {
        self.alive()?;
        let command = self.checked(command)?;
        self.pending.push_back(command);
        self.pump(now);
        Ok(())
    }

    fn checked(&self, command: &str) -> Result<String, RequestError> {
        let stripped = frame::strip(command).filter(|c| !c.contains(['*', '\n', '\r']));
        let Some(stripped) = stripped else { return Err(RequestError::Unframeable(command.to_owned())) };
        let framed = frame::worst_case_len(self.config.line_number_wrap + 1, stripped);
        let limit = self.config.max_line_bytes.saturating_sub(1);
        if framed > limit {
            return Err(RequestError::TooLong { command: stripped.to_owned(), framed, limit });
        }
        Ok(stripped.to_owned())
    }

    /// Stops feeding the print and sends the pause G-code.
    pub fn pause(&mut self, now: Instant) -> Result<(), RequestError> {
        self.alive()?;
        let run = self.run.as_mut().ok_or(RequestError::NoPrint)?;
        if run.state != JobState::Running {
            return Ok(());
        }
        run.state = JobState::Pausing;
        run.paused_since = Some(now);
        self.pending.extend(self.config.pause_gcode.iter().cloned());
        self.pump(now);
        Ok(())
    }

    /// Sends the resume G-code and feeds the print again.
    pub fn resume(&mut self, now: Instant) -> Result<(), RequestError> {
        self.alive()?;
        let run = self.run.as_mut().ok_or(RequestError::NoPrint)?;
        if !matches!(run.state, JobState::Paused | JobState::Pausing) {
            return Err(RequestError::NotPaused);
        }
        run.state = JobState::Running;
        if let Some(since) = run.paused_since.take() {
            run.paused_total += now.saturating_duration_since(since);
        }
        self.pending.extend(self.config.resume_gcode.iter().cloned());
        self.events.push_back(Event::Resumed);
        self.pump(now);
        Ok(())
    }

    /// Stops feeding for good and sends the cancel G-code. Lines already in
    /// the numbered stream are still delivered (the firmware needs them in
    /// order), nothing after them.
    pub fn cancel(&mut self, now: Instant) -> Result<(), RequestError> {
        self.alive()?;
        let run = self.run.as_mut().ok_or(RequestError::NoPrint)?;
        if run.state == JobState::Cancelling {
            return Ok(());
        }
        run.state = JobState::Cancelling;
        self.pending.clear();
        self.pending.extend(self.config.cancel_gcode.iter().cloned());
        self.pump(now);
        Ok(())
    }

    /// Sends `M112` at once, outside the numbered stream (Marlin's emergency
    /// parser acts on it even with a full queue), and ends the session.
    pub fn emergency_stop(&mut self) {
        self.urgent.push_back("M112".to_owned());
        self.die(Failure::EmergencyStop);
    }

    /// The transport failed: the print, if any, fails with it.
    pub fn disconnected(&mut self, reason: impl Into<String>) {
        self.die(Failure::Disconnected(reason.into()));
    }

    /// Next bytes to write, newline included.
    pub fn poll_transmit(&mut self) -> Option<String> {
        self.urgent
            .pop_front()
            .map(|mut u| {
                u.push('\n');
                u
            })
            .or_else(|| self.transmit.pop_front())
    }

    pub fn poll_event(&mut self) -> Option<Event> {
        self.events.pop_front()
    }

    /// When [`Host::handle_timeout`] must be called next, if ever.
    pub fn poll_timeout(&self) -> Option<Instant> {
        if matches!(self.link, Link::Dead(_)) {
            return self.safe_again.as_ref().map(|(at, _)| *at);
        }
        let response = self.in_flight.front().map(|head| {
            let limit = if head.blocking { self.config.blocking_timeout } else { self.config.response_timeout };
            self.last_progress + limit
        });
        let settle = self.settling.as_ref().map(|s| s.quiet_until);
        let reports = match self.reports {
            Reports::Awaiting(deadline) => deadline,
            Reports::Polling(at) => Some(at),
            Reports::Off | Reports::Auto => None,
        };
        [response, self.deciding_until, self.sync_retry, settle, reports].into_iter().flatten().min()
    }

    pub fn handle_timeout(&mut self, now: Instant) {
        self.clock = self.clock.max(now);
        if matches!(self.link, Link::Dead(_)) {
            if self.safe_again.as_ref().is_some_and(|(at, _)| now >= *at)
                && let Some((_, lines)) = self.safe_again.take()
            {
                self.urgent.extend(lines);
            }
            return;
        }
        if self.sync_retry.is_some_and(|d| now >= d) && self.link == Link::Syncing {
            self.sync_retry = None;
            self.in_flight.clear();
            self.last_progress = now;
            self.transmit_line(0);
        }
        if self.settling.as_ref().is_some_and(|s| now >= s.quiet_until) {
            self.settling = None;
        }
        if self.deciding_until.is_some_and(|d| now >= d) {
            // No `ok` came right after the resend request: this firmware sends none.
            self.decide(ResendOk::Never);
        }
        self.report_timers(now);
        if self.poll_timeout().is_some_and(|d| now >= d) && !self.in_flight.is_empty() {
            self.stalled(now, true);
        }
        self.pump(now);
    }

    /// An answer went missing (or never comes): presume the oldest line's
    /// `ok` lost, and poke with `M105`. The next numbered line tells the
    /// firmware's truth: accepted, or a resend.
    fn stalled(&mut self, now: Instant, counts_as_poke: bool) {
        let unanswered = now.saturating_duration_since(self.last_answer);
        if counts_as_poke && unanswered >= self.config.blocking_timeout {
            self.die(Failure::NotAccepting { waited_s: unanswered.as_secs_f64().round() as u64 });
            return;
        }
        if counts_as_poke {
            if self.pokes >= self.config.max_pokes {
                let waited_s = now.saturating_duration_since(self.silent_since).as_secs_f64().round() as u64;
                self.die(Failure::NotResponding { pokes: self.pokes, waited_s });
                return;
            }
            if self.pokes == 0 {
                self.silent_since = self.last_progress;
            }
            self.pokes += 1;
        }
        tracing::debug!(pokes = self.pokes, "no answer from the printer; poking with M105");
        self.stats.stalls += 1;
        self.settling = None;
        self.last_progress = now;
        if let Some(barrier) = self.barrier.or((self.link == Link::Syncing).then_some(0)) {
            // The M110 itself is the poke: it is harmless to repeat.
            self.in_flight.clear();
            self.cursor = barrier;
            self.transmit_line(barrier);
            return;
        }
        self.in_flight.pop_front();
        self.pending.push_front("M105".to_owned());
    }

    /// Feeds one line received from the printer.
    pub fn handle_line(&mut self, raw: &str, now: Instant) {
        self.clock = self.clock.max(now);
        if matches!(self.link, Link::Dead(_)) {
            return;
        }
        let reply = Reply::parse(raw);
        if self.deciding_until.is_some() {
            self.decide(if matches!(reply, Reply::Ok { .. }) { ResendOk::Expected } else { ResendOk::Never });
            if matches!(reply, Reply::Ok { .. }) {
                // This was the resend's own ok; it acknowledges nothing.
                self.trailing_oks = self.trailing_oks.saturating_sub(1);
                self.progressed(now);
                self.pump(now);
                return;
            }
        }
        match reply {
            Reply::Ok { advanced, temperatures } => {
                self.progressed(now);
                if let Some(t) = temperatures {
                    self.temperatures = Some(t.clone());
                    self.events.push_back(Event::Temperatures(t));
                }
                if self.trailing_oks > 0 {
                    self.trailing_oks -= 1;
                } else {
                    self.acknowledge(advanced.and_then(|a| a.line));
                    if let Some(free) = advanced.and_then(|a| a.buffer_free) {
                        self.credit = Some((free as usize).saturating_sub(self.in_flight.len()));
                    }
                }
            }
            Reply::Resend(line) => {
                self.progressed(now);
                self.resend_requested(line, now);
            }
            Reply::Error(FirmwareError::LineRejected { message, .. }) => {
                tracing::debug!(%message, "line rejected by the firmware");
            }
            Reply::Error(FirmwareError::Halted(message)) => self.die(Failure::Halted(message)),
            Reply::Error(FirmwareError::Other(message)) => self.events.push_back(Event::FirmwareError(message)),
            Reply::Busy(what) => {
                self.last_progress = now;
                self.events.push_back(Event::Busy(what));
            }
            Reply::Wait => {
                // The firmware's queue is empty while we wait for an answer:
                // the answer was lost. The printer is alive, so no poke is counted.
                if !self.in_flight.is_empty() && self.barrier.is_none() && self.link == Link::Ready {
                    self.stalled(now, false);
                }
            }
            Reply::Start => {
                if self.link == Link::Syncing {
                    // The board booted (opening the port resets most). Our
                    // M110 may have been lost in the reset, or read just
                    // after it: give its ok a moment before sending another,
                    // lest two oks answer one expected.
                    self.sync_retry = Some(now + self.config.boot_wait);
                } else {
                    self.die(Failure::FirmwareReset);
                }
            }
            Reply::UnknownCommand(command) => {
                if command.split_whitespace().next() == Some("M155") && self.reports != Reports::Off {
                    tracing::debug!("the firmware has no temperature auto-report; polling with M105");
                    self.reports = Reports::Polling(now);
                }
                self.events.push_back(Event::UnknownCommand(command));
            }
            Reply::Action(action) => self.host_action(action, now),
            Reply::Temperatures(t) => {
                if self.in_flight.front().is_some_and(|h| h.blocking) {
                    // Marlin reports temperatures instead of `busy` while it heats.
                    self.last_progress = now;
                }
                // The printer is there: pokes it answered this way were not
                // lost on a dead link. (Not progress: a lost `ok` is still
                // found by the timeout, however much the firmware chatters.)
                self.pokes = 0;
                if matches!(self.reports, Reports::Awaiting(_)) {
                    self.reports = Reports::Auto;
                }
                self.temperatures = Some(t.clone());
                self.events.push_back(Event::Temperatures(t));
            }
            Reply::Other(text) => self.events.push_back(Event::Message(text)),
        }
        self.report_timers(now);
        self.pump(now);
    }

    fn host_action(&mut self, action: HostAction, now: Instant) {
        let result = match action {
            HostAction::Pause => self.pause(now),
            HostAction::Resume => self.resume(now),
            HostAction::Cancel => self.cancel(now),
            HostAction::Other(text) => {
                self.events.push_back(Event::HostAction(text));
                Ok(())
            }
        };
        if let Err(e) = result {
            tracing::debug!("printer-requested action not taken: {e}");
        }
    }

    fn progressed(&mut self, now: Instant) {
        self.last_progress = now;
        self.last_answer = now;
        self.pokes = 0;
    }

    /// Starts waiting for auto-reports, or polls when they do not come.
    fn report_timers(&mut self, now: Instant) {
        let Some(interval) = self.config.temperature_report_s.map(|s| Duration::from_secs(u64::from(s.max(1)))) else {
            return;
        };
        match self.reports {
            Reports::Awaiting(None) => self.reports = Reports::Awaiting(Some(now + 3 * interval)),
            Reports::Awaiting(Some(deadline)) if now >= deadline => {
                tracing::debug!("no temperature auto-report came; polling with M105");
                self.reports = Reports::Polling(now);
                self.report_timers(now);
            }
            Reports::Polling(at) if now >= at && self.link == Link::Ready => {
                self.reports = Reports::Polling(now + interval);
                // One poll at a time, and none while a blocking command runs:
                // the firmware reports temperatures by itself then.
                let waiting =
                    self.pending.iter().any(|p| p == "M105") || self.in_flight.front().is_some_and(|h| h.blocking);
                if !waiting {
                    self.pending.push_back("M105".to_owned());
                }
            }
            _ => {}
        }
    }

    fn decide(&mut self, mode: ResendOk) {
        tracing::debug!(?mode, "learned whether the firmware sends ok after a resend request");
        self.resend_ok = mode;
        self.deciding_until = None;
        if mode == ResendOk::Never {
            self.trailing_oks = 0;
        }
    }

    fn acknowledge(&mut self, reported: Option<i64>) {
        let Some(head) = self.in_flight.pop_front() else {
            // A late ok for a line already presumed lost.
            return;
        };
        let mut line = head.line;
        if let Some(n) = reported.and_then(|n| u32::try_from(n).ok()) {
            // ADVANCED_OK names the firmware's last accepted line: trust it.
            if n >= self.history.front().map_or(0, |s| s.line) && n < self.next_line {
                line = n;
                self.firmware_has = self.firmware_has.max(n);
            }
        }
        if self.barrier == Some(head.line) || (self.link == Link::Syncing && head.line == 0) {
            self.sync_retry = None;
            self.restart_numbering();
            if self.link == Link::Syncing {
                self.link = Link::Ready;
                self.events.push_back(Event::Connected);
                if let Some(s) = self.config.temperature_report_s {
                    self.pending.push_front(format!("M155 S{s}"));
                    self.reports = Reports::Awaiting(None);
                }
            }
            return;
        }
        if line > self.acked_line {
            self.mark_acked(line);
        }
        self.finish_if_done();
    }

    fn mark_acked(&mut self, line: u32) {
        if let Some(run) = self.run.as_mut() {
            // Newest first: the acknowledged job line with the highest index wins.
            let mut newest =
                self.history.iter().rev().skip_while(|s| s.line > line).take_while(|s| s.line > self.acked_line);
            if let Some(i) = newest.find_map(|s| if let Payload::Job(i) = s.payload { Some(i) } else { None }) {
                run.acked = run.acked.max(i + 1);
            }
        }
        self.acked_line = line;
        while self.history.len() > self.config.history
            && self.history.front().is_some_and(|s| s.line + (self.config.history as u32) < self.acked_line)
        {
            self.history.pop_front();
        }
    }

    fn restart_numbering(&mut self) {
        self.barrier = None;
        self.firmware_has = 0;
        self.history.clear();
        self.next_line = 1;
        self.cursor = 1;
        self.acked_line = 0;
        self.in_flight.clear();
    }

    fn resend_requested(&mut self, requested: i64, now: Instant) {
        if self.resend_ok == ResendOk::Expected {
            self.trailing_oks += 1;
        }
        if let Some(settle) = self.settling.as_mut() {
            if settle.target == requested {
                // The firmware answers each line that was already on its way
                // with the same request; one rewind serves them all.
                settle.remaining = settle.remaining.saturating_sub(1);
                settle.quiet_until = now + self.config.resend_settle;
                if settle.remaining == 0 {
                    self.settling = None;
                }
                return;
            }
        }
        if u32::try_from(requested).is_ok_and(|r| r <= self.firmware_has) {
            // A request the firmware has since moved past (it said so with ADVANCED_OK).
            return;
        }
        self.events.push_back(Event::ResendRequested(requested));
        self.stats.resends += 1;
        if self.link == Link::Syncing || self.barrier.is_some() {
            // The M110 itself was garbled: send it again.
            let barrier = self.barrier.unwrap_or(0);
            self.in_flight.clear();
            self.transmit_line(barrier);
            return;
        }
        let oldest = self.history.front().map_or(self.next_line, |s| s.line);
        let in_range = u32::try_from(requested).ok().filter(|r| (oldest..=self.next_line).contains(r));
        let Some(target) = in_range else {
            self.die(Failure::ResendOutOfRange { requested, oldest, newest: self.next_line.saturating_sub(1) });
            return;
        };
        // Lines after the rejected one are refused too, or flushed by the
        // firmware with its receive buffer. Resending before they are all
        // accounted for would feed the flush, so wait until their repeated
        // requests have come or the link has been quiet for a moment.
        let others = self.in_flight.len().saturating_sub(1);
        self.settling = (others > 0).then(|| Settle {
            target: requested,
            remaining: others,
            quiet_until: now + self.config.resend_settle,
        });
        self.in_flight.clear();
        self.credit = None;
        self.cursor = target;
        if self.resend_ok == ResendOk::Detect {
            self.deciding_until = Some(self.last_progress + self.config.resend_ok_window);
        }
    }

    fn die(&mut self, failure: Failure) {
        if matches!(self.link, Link::Dead(_)) {
            return;
        }
        tracing::debug!(%failure, "printer session ended");
        self.link = Link::Dead(failure.clone());
        self.transmit.clear();
        self.pending.clear();
        self.in_flight.clear();
        if matches!(failure, Failure::FirmwareReset | Failure::ResendOutOfRange { .. } | Failure::NotAccepting { .. }) {
            // The firmware still listens: make the machine safe, unnumbered
            // (Marlin runs a line without N whatever line it expects).
            self.urgent.extend(self.config.cancel_gcode.iter().cloned());
            self.safe_again = Some((self.clock + self.config.resend_ok_window, self.config.cancel_gcode.clone()));
        }
        self.events.push_back(Event::Failed(failure));
    }

    fn send_sync(&mut self) {
        self.history.clear();
        self.cursor = 0;
        self.transmit_line(0);
    }

    /// Writes history line `line` (0 is the connect-time M110) and counts it in flight.
    fn transmit_line(&mut self, line: u32) {
        let (command, blocking) = if line == 0 {
            ("M110 N0".to_owned(), false)
        } else {
            let Some(sent) = self.history_index(line).map(|i| &self.history[i]) else { return };
            let command = match &sent.payload {
                Payload::Job(i) => self.run.as_ref().map_or("M105", |r| r.job.command(*i)).to_owned(),
                Payload::Text(t) => t.clone(),
            };
            let blocking = is_blocking(&command);
            (command, blocking)
        };
        let mut framed = frame::frame(line, &command);
        framed.push('\n');
        self.transmit.push_back(framed);
        self.in_flight.push_back(InFlight { line, blocking });
        self.credit = self.credit.map(|c| c.saturating_sub(1));
        self.stats.transmitted += 1;
    }

    fn history_index(&self, line: u32) -> Option<usize> {
        let front = self.history.front()?.line;
        let index = line.checked_sub(front)? as usize;
        (index < self.history.len()).then_some(index)
    }

    /// The print is over: history keeps its lines as text, for any late resend.
    fn end_run(&mut self, event: Event) {
        if let Some(run) = self.run.take() {
            for sent in &mut self.history {
                if let Payload::Job(i) = sent.payload {
                    sent.payload = Payload::Text(run.job.command(i).to_owned());
                }
            }
        }
        self.events.push_back(event);
    }

    /// Sends what the window allows.
    fn pump(&mut self, now: Instant) {
        if self.link != Link::Ready
            || self.barrier.is_some()
            || self.deciding_until.is_some()
            || self.settling.is_some()
        {
            return;
        }
        if self.in_flight.is_empty() {
            self.last_progress = now;
        }
        loop {
            let room =
                self.in_flight.len() < self.window && (self.in_flight.is_empty() || self.credit.is_none_or(|c| c > 0));
            if !room {
                break;
            }
            if self.cursor < self.next_line {
                let line = self.cursor;
                self.cursor += 1;
                self.transmit_line(line);
                continue;
            }
            if self.next_line > self.config.line_number_wrap {
                if !self.in_flight.is_empty() || !self.has_new_line() {
                    break;
                }
                // Every line so far is acknowledged: restart the numbering.
                let line = self.next_line;
                self.history.push_back(Sent { line, payload: Payload::Text("M110 N0".into()) });
                self.next_line += 1;
                self.cursor = self.next_line;
                self.barrier = Some(line);
                self.transmit_line(line);
                break;
            }
            let Some(payload) = self.next_payload() else { break };
            let line = self.next_line;
            self.history.push_back(Sent { line, payload });
            self.next_line += 1;
            self.cursor = self.next_line;
            self.transmit_line(line);
        }
        self.finish_if_done();
    }

    fn has_new_line(&self) -> bool {
        !self.pending.is_empty()
            || self.run.as_ref().is_some_and(|r| r.state == JobState::Running && r.next < r.job.len())
    }

    fn next_payload(&mut self) -> Option<Payload> {
        if let Some(text) = self.pending.pop_front() {
            return Some(Payload::Text(text));
        }
        let run = self.run.as_mut()?;
        if run.state != JobState::Running || run.next >= run.job.len() {
            return None;
        }
        run.next += 1;
        Some(Payload::Job(run.next - 1))
    }

    fn finish_if_done(&mut self) {
        let drained = self.pending.is_empty() && self.in_flight.is_empty() && self.cursor >= self.next_line;
        let Some(run) = self.run.as_mut() else { return };
        match run.state {
            JobState::Running if run.acked == run.job.len() && run.next == run.job.len() => {
                self.end_run(Event::PrintFinished);
            }
            JobState::Pausing if drained => {
                run.state = JobState::Paused;
                self.events.push_back(Event::Paused);
            }
            JobState::Cancelling if drained => self.end_run(Event::PrintCancelled),
            _ => {}
        }
    }
}
