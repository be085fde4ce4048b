//! A simulated Marlin 2 printer: a state machine fed bytes and the clock,
//! answering as Marlin's serial queue does, with faults injected on demand.
//!
//! Modelled: line number and checksum checks with `Error:` + `Resend:`
//! (optionally without the trailing `ok`, like some 2.0.x builds), a command
//! buffer of BUFSIZE lines that stops reading when full, `ok` after each
//! executed command (ADVANCED_OK optional), `busy` keepalives during G28,
//! G29, M109, M190 and G4, heaters that take time to heat, temperature
//! auto-report (M155), M112 halting, and a firmware reset. With
//! [`SimConfig::pace_moves`] moves take their planned time (length at the
//! commanded feedrate) through a planner buffer, as on a real machine: the
//! `ok` comes when a move enters the planner, and a full planner holds the
//! command queue up. Simplification:
//! after a rejected line the real firmware drains its whole receive buffer,
//! possibly mid-line; the simulator drops only the complete lines waiting,
//! so it never executes a fragment of a line.
pub mod memory;
pub mod pty;
#[cfg(test)]
mod tests;

use std::collections::VecDeque;
use std::fmt::Write as _;
use std::time::{Duration, Instant};

use crate::frame::{self, Received};

#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SimConfig {
    /// Marlin's BUFSIZE. Default 4.
    pub buffer: usize,
    /// Marlin's MAX_CMD_SIZE: longer lines are truncated. Default 96.
    pub max_line_bytes: usize,
    /// `ok N.. P.. B..`. Default off.
    pub advanced_ok: bool,
    /// Send `ok` after `Resend: N`. Default on; off reproduces the 2.0.x quirk.
    pub ok_after_resend: bool,
    /// Simulated durations are multiplied by this (0.01 runs 100× faster). Default 1.
    pub time_scale: f64,
    /// Chance that a received numbered line arrives with one byte changed. Default 0.
    pub corrupt_rate: f64,
    /// Chance that an executed command's `ok` is never sent. Default 0.
    pub drop_ok_rate: f64,
    /// Reboot (print `start`) when this line number arrives.
    pub reset_at_line: Option<i64>,
    /// Vanish (close the port) when this line number arrives.
    pub disconnect_at_line: Option<i64>,
    /// Seed for the fault injection. Default 1.
    pub seed: u64,
    /// Seconds between `busy` keepalives. Default 2 (Marlin's).
    pub busy_interval_s: f64,
    /// G28 duration in seconds. Default 3.
    pub home_s: f64,
    /// G29 duration in seconds. Default 10.
    pub probe_s: f64,
    /// Hotend and bed heating rates, °C/s. Defaults 5 and 1.5.
    pub hotend_rate_c_s: f64,
    pub bed_rate_c_s: f64,
    /// Moves (G0–G3) take their length at the commanded feedrate (G-code
    /// `F`, mm/min; Marlin starts at 1500), times `time_scale`, and queue in a
    /// planner of [`SimConfig::planner_blocks`]. G4, M400, G28 and G29 wait for
    /// the planner to drain. Default off: moves take no time.
    pub pace_moves: bool,
    /// Marlin's BLOCK_BUFFER_SIZE. Default 16.
    pub planner_blocks: usize,
    /// Every command takes at least this many seconds (times `time_scale`). Default 0.
    pub command_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            buffer: 4,
            max_line_bytes: 96,
            advanced_ok: false,
            ok_after_resend: true,
            time_scale: 1.0,
            corrupt_rate: 0.0,
            drop_ok_rate: 0.0,
            reset_at_line: None,
            disconnect_at_line: None,
            seed: 1,
            busy_interval_s: 2.0,
            home_s: 3.0,
            probe_s: 10.0,
            hotend_rate_c_s: 5.0,
            bed_rate_c_s: 1.5,
            pace_moves: false,
            planner_blocks: 16,
            command_s: 0.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SimConfigError {
    #[error("{name} must be between 0 and 1, got {value}")]
    Rate { name: &'static str, value: String },
    #[error("command buffer must hold 1 to 256 lines, got {0}")]
    Buffer(usize),
    #[error("time scale must be a positive number, got {0}")]
    TimeScale(String),
    #[error("max line bytes must be between 16 and 1024, got {0}")]
    MaxLineBytes(usize),
    #[error("planner must hold 1 to 256 moves, got {0}")]
    PlannerBlocks(usize),
    #[error("command time must be a number of seconds from 0 to 60, got {0}")]
    CommandTime(String),
}

impl SimConfig {
    pub fn validate(&self) -> Result<(), SimConfigError> {
        for (name, value) in [("corrupt rate", self.corrupt_rate), ("drop-ok rate", self.drop_ok_rate)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(SimConfigError::Rate { name, value: value.to_string() });
            }
        }
        if !(1..=256).contains(&self.buffer) {
            return Err(SimConfigError::Buffer(self.buffer));
        }
        if !(self.time_scale.is_finite() && self.time_scale > 0.0) {
            return Err(SimConfigError::TimeScale(self.time_scale.to_string()));
        }
        if !(16..=1024).contains(&self.max_line_bytes) {
            return Err(SimConfigError::MaxLineBytes(self.max_line_bytes));
        }
        if !(1..=256).contains(&self.planner_blocks) {
            return Err(SimConfigError::PlannerBlocks(self.planner_blocks));
        }
        if !(self.command_s.is_finite() && (0.0..=60.0).contains(&self.command_s)) {
            return Err(SimConfigError::CommandTime(self.command_s.to_string()));
        }
        Ok(())
    }
}

/// One command the simulator executed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Executed {
    /// The line number it came with; `None` for an unnumbered command.
    pub line: Option<i64>,
    pub command: String,
}

impl Executed {
    /// `<line>\t<command>`, `-` for no line number: the log file's format.
    pub fn log_line(&self) -> String {
        match self.line {
            Some(n) => format!("{n}\t{}", self.command),
            None => format!("-\t{}", self.command),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Heater {
    actual: f64,
    target: f64,
}

const AMBIENT_C: f64 = 25.0;

impl Heater {
    fn step(&mut self, dt: f64, rate: f64) {
        let goal = if self.target > 0.0 { self.target } else { AMBIENT_C };
        let rate = if goal > self.actual { rate } else { rate / 3.0 };
        let delta = (goal - self.actual).clamp(-rate * dt, rate * dt);
        self.actual += delta;
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Wait {
    Until(f64),
    Hotend,
    Bed,
    /// A move of this many seconds waits for a free planner block.
    Planner(f64),
}

/// Where the head is and how moves are read: what pacing needs of G-code state.
#[derive(Debug, Clone, Copy)]
struct Motion {
    position: [f64; 4],
    relative_xyz: bool,
    relative_e: bool,
    /// mm/min, modal like Marlin's.
    feedrate: f64,
}

impl Default for Motion {
    fn default() -> Self {
        Self { position: [0.0; 4], relative_xyz: false, relative_e: false, feedrate: 1500.0 }
    }
}

impl Motion {
    /// Follows one command's effect on position and modes; for a move, its
    /// duration in seconds at the commanded feedrate.
    fn follow(&mut self, command: &str) -> Option<f64> {
        let code = word(command);
        match code {
            "G90" => (self.relative_xyz, self.relative_e) = (false, false),
            "G91" => (self.relative_xyz, self.relative_e) = (true, true),
            "M82" => self.relative_e = false,
            "M83" => self.relative_e = true,
            "G92" => {
                for (i, axis) in ['X', 'Y', 'Z', 'E'].into_iter().enumerate() {
                    if let Some(v) = param(command, axis) {
                        self.position[i] = v;
                    }
                }
            }
            "G28" => {
                let named: Vec<usize> = (0..3).filter(|&i| param_present(command, ['X', 'Y', 'Z'][i])).collect();
                for i in if named.is_empty() { vec![0, 1, 2] } else { named } {
                    self.position[i] = 0.0;
                }
            }
            "G0" | "G1" | "G2" | "G3" => {
                if let Some(f) = param(command, 'F').filter(|f| *f > 0.0) {
                    self.feedrate = f;
                }
                let start = self.position;
                for (i, axis) in ['X', 'Y', 'Z', 'E'].into_iter().enumerate() {
                    if let Some(v) = param(command, axis) {
                        let relative = if i == 3 { self.relative_e } else { self.relative_xyz };
                        self.position[i] = if relative { self.position[i] + v } else { v };
                    }
                }
                let d: Vec<f64> = (0..4).map(|i| self.position[i] - start[i]).collect();
                let chord = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let length = if matches!(code, "G2" | "G3") {
                    arc_length(command, start, self.position, code == "G2").unwrap_or(chord)
                } else {
                    chord
                };
                // Marlin times an extruder-only move by its E length.
                let length = if length > 0.0 { length } else { d[3].abs() };
                return Some(length / (self.feedrate / 60.0));
            }
            _ => {}
        }
        None
    }
}

/// The length of a G2/G3 arc given by its centre offset `I`/`J` (the `R`
/// form falls back to the chord).
fn arc_length(command: &str, start: [f64; 4], end: [f64; 4], clockwise: bool) -> Option<f64> {
    let (i, j) = (param(command, 'I').unwrap_or(0.0), param(command, 'J').unwrap_or(0.0));
    if i == 0.0 && j == 0.0 {
        return None;
    }
    let (cx, cy) = (start[0] + i, start[1] + j);
    let radius = i.hypot(j);
    let a0 = (start[1] - cy).atan2(start[0] - cx);
    let a1 = (end[1] - cy).atan2(end[0] - cx);
    let mut sweep = if clockwise { a0 - a1 } else { a1 - a0 };
    if sweep <= 1e-9 {
        sweep += std::f64::consts::TAU;
    }
    Some((radius * sweep).hypot(end[2] - start[2]))
}

#[derive(Debug)]
struct Running {
    line: Option<i64>,
    command: String,
    wait: Wait,
    next_busy: f64,
    next_report: f64,
}

/// The simulated printer. See the module documentation.
#[derive(Debug)]
pub struct SimPrinter {
    config: SimConfig,
    rng: fastrand::Rng,
    epoch: Instant,
    clock: f64,
    rx: Vec<u8>,
    queue: VecDeque<(Option<i64>, String)>,
    current: Option<Running>,
    last_n: i64,
    hotend: Heater,
    bed: Heater,
    auto_report_s: f64,
    next_auto_report: f64,
    out: VecDeque<String>,
    executed: Vec<Executed>,
    halted: bool,
    disconnected: bool,
    reset_done: bool,
    motion: Motion,
    /// End times of the moves in the planner, oldest first.
    planner: VecDeque<f64>,
}

impl SimPrinter {
    pub fn new(config: SimConfig, now: Instant) -> Result<Self, SimConfigError> {
        config.validate()?;
        let mut sim = Self {
            rng: fastrand::Rng::with_seed(config.seed),
            config,
            epoch: now,
            clock: 0.0,
            rx: Vec::new(),
            queue: VecDeque::new(),
            current: None,
            last_n: 0,
            hotend: Heater { actual: AMBIENT_C, target: 0.0 },
            bed: Heater { actual: AMBIENT_C, target: 0.0 },
            auto_report_s: 0.0,
            next_auto_report: 0.0,
            out: VecDeque::new(),
            executed: Vec::new(),
            halted: false,
            disconnected: false,
            reset_done: false,
            motion: Motion::default(),
            planner: VecDeque::new(),
        };
        sim.boot();
        Ok(sim)
    }

    fn boot(&mut self) {
        self.out.push_back("start".into());
        self.out.push_back("echo:Marlin 2.1 (dualtile simulator)".into());
        self.out
            .push_back(format!("echo: Free Memory: 4096  PlannerBufferBytes: 1344  BUFSIZE: {}", self.config.buffer));
    }

    /// Bytes arrived from the host.
    pub fn receive(&mut self, bytes: &[u8], now: Instant) {
        self.rx.extend_from_slice(bytes);
        self.advance(now);
    }

    /// Time passed with nothing received.
    pub fn tick(&mut self, now: Instant) {
        self.advance(now);
    }

    /// Next line to send to the host (without the newline).
    pub fn poll_output(&mut self) -> Option<String> {
        self.out.pop_front()
    }

    /// Commands executed since the last call, in order.
    pub fn take_executed(&mut self) -> Vec<Executed> {
        std::mem::take(&mut self.executed)
    }

    /// The simulator has vanished (fault injection): close the port.
    pub fn is_disconnected(&self) -> bool {
        self.disconnected
    }

    pub fn is_halted(&self) -> bool {
        self.halted
    }

    /// How long the adapter may sleep before [`SimPrinter::tick`] matters.
    pub fn idle_for(&self) -> Duration {
        if self.current.is_some() || self.auto_report_s > 0.0 || !self.planner.is_empty() {
            Duration::from_secs_f64((0.05 * self.config.time_scale).clamp(0.001, 0.05))
        } else {
            Duration::from_millis(50)
        }
    }

    fn sim_time(&self, now: Instant) -> f64 {
        now.saturating_duration_since(self.epoch).as_secs_f64() / self.config.time_scale
    }

    fn advance(&mut self, now: Instant) {
        let t = self.sim_time(now).max(self.clock);
        let dt = t - self.clock;
        self.clock = t;
        self.hotend.step(dt, self.config.hotend_rate_c_s);
        self.bed.step(dt, self.config.bed_rate_c_s);
        if self.halted || self.disconnected {
            return;
        }
        loop {
            let mut progressed = false;
            // Marlin reads lines only while its command buffer has room; the
            // command being executed still occupies its slot.
            while self.queue.len() + usize::from(self.current.is_some()) < self.config.buffer {
                let Some(line) = self.take_line() else { break };
                progressed = true;
                self.process_line(&line);
                if self.halted || self.disconnected {
                    return;
                }
            }
            progressed |= self.execute();
            if !progressed {
                break;
            }
        }
        if self.auto_report_s > 0.0 && t >= self.next_auto_report {
            let report = self.report();
            self.out.push_back(report);
            self.next_auto_report = t + self.auto_report_s;
        }
    }

    fn take_line(&mut self) -> Option<Vec<u8>> {
        let end = self.rx.iter().position(|&b| b == b'\n' || b == b'\r')?;
        let mut line: Vec<u8> = self.rx.drain(..=end).collect();
        line.pop();
        // Marlin keeps MAX_CMD_SIZE - 1 characters and drops the rest.
        line.truncate(self.config.max_line_bytes - 1);
        Some(line)
    }

    fn process_line(&mut self, bytes: &[u8]) {
        let mut bytes = bytes.to_vec();
        let numbered = bytes.iter().find(|b| **b != b' ') == Some(&b'N');
        if !numbered && bytes.iter().all(|b| *b == b' ') {
            return;
        }
        let raw_number = numbered
            .then(|| {
                let text = String::from_utf8_lossy(&bytes);
                let digits: String = text.trim_start().chars().skip(1).take_while(char::is_ascii_digit).collect();
                digits.parse::<i64>().ok()
            })
            .flatten();
        if let Some(n) = raw_number {
            if self.config.reset_at_line == Some(n) && !self.reset_done {
                self.reset_done = true;
                self.reset();
                return;
            }
            if self.config.disconnect_at_line == Some(n) {
                self.disconnected = true;
                return;
            }
        }
        if numbered && self.config.corrupt_rate > 0.0 && self.rng.f64() < self.config.corrupt_rate {
            let i = self.rng.usize(..bytes.len());
            let old = bytes[i];
            bytes[i] = loop {
                let c = self.rng.u8(0x21..0x7f);
                if c != old {
                    break c;
                }
            };
        }
        let text = String::from_utf8_lossy(&bytes).into_owned();
        match frame::check(&text, self.last_n) {
            Err(error) => {
                self.out.push_back(format!("Error:{}, Last Line: {}", error.message(), self.last_n));
                // Marlin flushes what it has received so far.
                while self.take_line().is_some() {}
                self.out.push_back(format!("Resend: {}", self.last_n + 1));
                if self.config.ok_after_resend {
                    self.out.push_back("ok".into());
                }
            }
            Ok(Received::Plain(command)) => self.accept(None, command),
            Ok(Received::Numbered { line, command }) => {
                self.last_n =
                    if word(command) == "M110" { param(command, 'N').map_or(line, |n| n as i64) } else { line };
                self.accept(Some(line), command);
            }
        }
    }

    fn accept(&mut self, line: Option<i64>, command: &str) {
        if word(command) == "M112" {
            // The emergency parser acts on M112 as it arrives.
            self.executed.push(Executed { line, command: command.to_owned() });
            self.out.push_back("Error:Printer halted. kill() called!".into());
            self.halted = true;
            return;
        }
        self.queue.push_back((line, command.to_owned()));
    }

    fn reset(&mut self) {
        self.rx.clear();
        self.queue.clear();
        self.current = None;
        self.last_n = 0;
        self.hotend.target = 0.0;
        self.bed.target = 0.0;
        self.auto_report_s = 0.0;
        self.out.clear();
        self.motion = Motion::default();
        self.planner.clear();
        self.boot();
    }

    fn report(&self) -> String {
        format!(
            "T:{:.2} /{:.2} B:{:.2} /{:.2} @:0 B@:0",
            self.hotend.actual, self.hotend.target, self.bed.actual, self.bed.target
        )
    }

    /// Runs or finishes one command; whether anything happened.
    fn execute(&mut self) -> bool {
        if let Some(running) = self.current.as_mut() {
            let t = self.clock;
            while self.planner.front().is_some_and(|&end| end <= t) {
                self.planner.pop_front();
            }
            let done = match running.wait {
                Wait::Until(end) => t >= end,
                Wait::Hotend => self.hotend.actual >= self.hotend.target - 0.5,
                Wait::Bed => self.bed.actual >= self.bed.target - 0.5,
                Wait::Planner(_) => self.planner.len() < self.config.planner_blocks,
            };
            if done {
                let running = self.current.take().expect("checked above");
                if let Wait::Planner(seconds) = running.wait {
                    self.plan(seconds);
                }
                self.finish(running.line, running.command, Vec::new());
                return true;
            }
            if t >= running.next_busy {
                running.next_busy = t + self.config.busy_interval_s;
                self.out.push_back("echo:busy: processing".into());
            }
            if matches!(running.wait, Wait::Hotend | Wait::Bed) && t >= running.next_report {
                running.next_report = t + 1.0;
                let report = format!(" {} W:?", self.report());
                self.out.push_back(report);
            }
            return false;
        }
        let Some((line, command)) = self.queue.pop_front() else { return false };
        let t = self.clock;
        while self.planner.front().is_some_and(|&end| end <= t) {
            self.planner.pop_front();
        }
        let move_s = self.motion.follow(&command).filter(|_| self.config.pace_moves);
        // Homing, probing and dwelling wait for the moves before them.
        let drained = if self.config.pace_moves { self.planner.back().map_or(t, |&end| end.max(t)) } else { t };
        let s_param = param(&command, 'S');
        let wait = match word(&command) {
            _ if move_s.is_some() => {
                let seconds = move_s.unwrap_or(0.0).max(self.config.command_s);
                if self.planner.len() < self.config.planner_blocks {
                    self.plan(seconds);
                    None
                } else {
                    Some(Wait::Planner(seconds))
                }
            }
            "G28" => Some(Wait::Until(drained + self.config.home_s)),
            "G29" => Some(Wait::Until(drained + self.config.probe_s)),
            "M400" if self.config.pace_moves => Some(Wait::Until(drained)),
            "G4" => {
                let secs = param(&command, 'P').map(|ms| ms / 1000.0).or(s_param).unwrap_or(0.0);
                Some(Wait::Until(drained + secs.max(0.0)))
            }
            "M109" => {
                self.hotend.target = param(&command, 'S').or(param(&command, 'R')).unwrap_or(self.hotend.target);
                Some(Wait::Hotend)
            }
            "M190" => {
                self.bed.target = param(&command, 'S').or(param(&command, 'R')).unwrap_or(self.bed.target);
                Some(Wait::Bed)
            }
            _ if self.config.command_s > 0.0 => Some(Wait::Until(t + self.config.command_s)),
            _ => None,
        };
        if let Some(wait) = wait {
            let interval = self.config.busy_interval_s;
            self.current = Some(Running { line, command, wait, next_busy: t + interval, next_report: t + 1.0 });
            return true;
        }
        let mut extra = Vec::new();
        let mut ok_suffix = String::new();
        match word(&command) {
            "M104" => self.hotend.target = s_param.unwrap_or(0.0),
            "M140" => self.bed.target = s_param.unwrap_or(0.0),
            "M105" => ok_suffix = format!(" {}", self.report()),
            "M155" => {
                self.auto_report_s = s_param.unwrap_or(0.0).max(0.0);
                self.next_auto_report = t + self.auto_report_s;
            }
            "M114" => extra.push("X:0.00 Y:0.00 Z:0.00 E:0.00 Count X:0 Y:0 Z:0".to_owned()),
            "M115" => {
                extra
                    .push("FIRMWARE_NAME:Marlin 2.1 (dualtile simulator) PROTOCOL_VERSION:1.0 EXTRUDER_COUNT:1".into());
                extra.push("Cap:AUTOREPORT_TEMP:1".into());
                extra.push(format!("Cap:ADVANCED_OK:{}", u8::from(self.config.advanced_ok)));
                extra.push("Cap:EMERGENCY_PARSER:1".into());
            }
            w if !is_gcode_word(w) => extra.push(format!("echo:Unknown command: \"{command}\"")),
            _ => {}
        }
        let mut finish_lines = extra;
        finish_lines.push(ok_suffix);
        self.finish_with(line, command, finish_lines);
        true
    }

    /// Puts a move of `seconds` into the planner, after the ones there.
    fn plan(&mut self, seconds: f64) {
        let start = self.planner.back().map_or(self.clock, |&end| end.max(self.clock));
        self.planner.push_back(start + seconds);
    }

    /// Seconds of moves still in the planner.
    pub fn planned_s(&self) -> f64 {
        self.planner.back().map_or(0.0, |&end| (end - self.clock).max(0.0))
    }

    fn finish(&mut self, line: Option<i64>, command: String, mut extra: Vec<String>) {
        extra.push(String::new());
        self.finish_with(line, command, extra);
    }

    /// Logs the command and answers: `extra` lines, the last one being what follows `ok`.
    fn finish_with(&mut self, line: Option<i64>, command: String, mut lines: Vec<String>) {
        let ok_suffix = lines.pop().unwrap_or_default();
        self.out.extend(lines);
        self.executed.push(Executed { line, command });
        if self.config.drop_ok_rate > 0.0 && self.rng.f64() < self.config.drop_ok_rate {
            return;
        }
        let mut ok = String::from("ok");
        if self.config.advanced_ok {
            if let Some(n) = line {
                let _ = write!(ok, " N{n}");
            }
            let free = self.config.buffer.saturating_sub(self.queue.len() + 1);
            let _ = write!(ok, " P15 B{free}");
        }
        ok.push_str(&ok_suffix);
        self.out.push_back(ok);
    }
}

fn word(command: &str) -> &str {
    command.split_whitespace().next().unwrap_or("")
}

fn is_gcode_word(word: &str) -> bool {
    let mut chars = word.chars();
    matches!(chars.next(), Some('G' | 'M' | 'T'))
        && !chars.as_str().is_empty()
        && chars.as_str().split('.').all(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
}

fn param_present(command: &str, letter: char) -> bool {
    command.split_whitespace().skip(1).any(|w| w.starts_with(letter))
}

fn param(command: &str, letter: char) -> Option<f64> {
    command.split_whitespace().skip(1).find_map(|w| w.strip_prefix(letter)?.parse::<f64>().ok())
}
