use std::time::{Duration, Instant};

use super::*;
use crate::frame::frame;

struct Bench {
    sim: SimPrinter,
    t0: Instant,
}

impl Bench {
    fn new(config: SimConfig) -> Self {
        let t0 = Instant::now();
        let mut sim = SimPrinter::new(config, t0).unwrap();
        assert_eq!(sim.poll_output().as_deref(), Some("start"));
        while sim.poll_output().is_some() {}
        Self { sim, t0 }
    }

    fn send(&mut self, line: &str, at_s: f64) -> Vec<String> {
        let mut bytes = line.as_bytes().to_vec();
        bytes.push(b'\n');
        self.sim.receive(&bytes, self.t0 + Duration::from_secs_f64(at_s));
        self.out()
    }

    fn at(&mut self, s: f64) -> Vec<String> {
        self.sim.tick(self.t0 + Duration::from_secs_f64(s));
        self.out()
    }

    fn out(&mut self) -> Vec<String> {
        std::iter::from_fn(|| self.sim.poll_output()).collect()
    }
}

#[test]
fn accepts_numbered_lines_in_order_and_logs_them() {
    let mut b = Bench::new(SimConfig::default());
    assert_eq!(b.send(&frame(0, "M110 N0"), 0.0), ["ok"]);
    assert_eq!(b.send(&frame(1, "G1 X1"), 0.0), ["ok"]);
    assert_eq!(b.send("G1 X2", 0.0), ["ok"], "unnumbered lines are not checked");
    let log: Vec<String> = b.sim.take_executed().iter().map(Executed::log_line).collect();
    assert_eq!(log, ["0\tM110 N0", "1\tG1 X1", "-\tG1 X2"]);
}

#[test]
fn rejects_bad_lines_like_marlin() {
    let mut b = Bench::new(SimConfig::default());
    b.send(&frame(0, "M110 N0"), 0.0);
    assert_eq!(
        b.send(&frame(2, "G1 X1"), 0.0),
        ["Error:Line Number is not Last Line Number+1, Last Line: 0", "Resend: 1", "ok"]
    );
    assert_eq!(b.send("N1 G1 X1", 0.0), ["Error:No Checksum with line number, Last Line: 0", "Resend: 1", "ok"]);
    assert_eq!(b.send("N1 G1 X1*0", 0.0), ["Error:checksum mismatch, Last Line: 0", "Resend: 1", "ok"]);
    let mut b = Bench::new(SimConfig { ok_after_resend: false, ..SimConfig::default() });
    assert_eq!(b.send("N1 G1 X1*0", 0.0), ["Error:checksum mismatch, Last Line: 0", "Resend: 1"]);
}

#[test]
fn truncates_overlong_lines_so_they_never_pass() {
    let mut b = Bench::new(SimConfig::default());
    let long = frame(1, &format!("M117 {}", "x".repeat(100)));
    for _ in 0..3 {
        // The cut takes the checksum with it.
        assert_eq!(b.send(&long, 0.0), ["Error:No Checksum with line number, Last Line: 0", "Resend: 1", "ok"]);
    }
}

#[test]
fn reads_no_more_than_its_buffer_holds() {
    let mut b = Bench::new(SimConfig { buffer: 2, home_s: 1.0, ..SimConfig::default() });
    let lines: String = (1..=5).map(|n| frame(n, if n == 1 { "G28" } else { "G1 X1" }) + "\n").collect();
    b.sim.receive(lines.as_bytes(), b.t0);
    // G28 runs and one more line waits in the buffer; the rest stays unread.
    assert!(b.out().is_empty());
    assert_eq!(b.sim.queue.len(), 1);
    let out = b.at(1.0);
    assert_eq!(out, ["ok", "ok", "ok", "ok", "ok"]);
    assert_eq!(b.sim.take_executed().len(), 5);
}

#[test]
fn homing_sends_busy_keepalives() {
    let mut b = Bench::new(SimConfig { home_s: 5.0, ..SimConfig::default() });
    assert!(b.send(&frame(1, "G28"), 0.0).is_empty());
    assert_eq!(b.at(2.0), ["echo:busy: processing"]);
    assert_eq!(b.at(4.0), ["echo:busy: processing"]);
    assert_eq!(b.at(5.0), ["ok"]);
}

#[test]
fn heating_takes_time_and_reports_temperatures() {
    let mut b = Bench::new(SimConfig { hotend_rate_c_s: 10.0, ..SimConfig::default() });
    assert!(b.send(&frame(1, "M109 S205"), 0.0).is_empty());
    let out = b.at(1.0);
    assert_eq!(out, [" T:35.00 /205.00 B:25.00 /0.00 @:0 B@:0 W:?"]);
    let mut all = Vec::new();
    for s in 2..=18 {
        all.extend(b.at(f64::from(s)));
    }
    assert!(all.contains(&"echo:busy: processing".to_owned()));
    assert_eq!(all.last().map(String::as_str), Some("ok"), "205 °C reached after 18 s at 10 °C/s");
    let out = b.send(&frame(2, "M105"), 18.0);
    assert_eq!(out, ["ok T:205.00 /205.00 B:25.00 /0.00 @:0 B@:0"]);
}

#[test]
fn auto_reports_temperatures() {
    let mut b = Bench::new(SimConfig::default());
    assert_eq!(b.send(&frame(1, "M155 S2"), 0.0), ["ok"]);
    assert!(b.at(1.0).is_empty());
    assert_eq!(b.at(2.0), ["T:25.00 /0.00 B:25.00 /0.00 @:0 B@:0"]);
    assert!(b.at(3.0).is_empty());
    assert_eq!(b.at(4.1).len(), 1);
}

#[test]
fn advanced_ok_reports_line_and_free_slots() {
    let mut b = Bench::new(SimConfig { advanced_ok: true, buffer: 4, ..SimConfig::default() });
    assert_eq!(b.send(&frame(1, "G1 X1"), 0.0), ["ok N1 P15 B3"]);
    assert_eq!(b.send("G1 X2", 0.0), ["ok P15 B3"]);
}

#[test]
fn time_scale_speeds_everything_up() {
    let mut b = Bench::new(SimConfig { home_s: 3.0, time_scale: 0.01, ..SimConfig::default() });
    assert!(b.send(&frame(1, "G28"), 0.0).is_empty());
    assert_eq!(b.at(0.021), ["echo:busy: processing"]);
    assert_eq!(b.at(0.031), ["ok"]);
}

#[test]
fn unknown_commands_are_echoed_and_acknowledged() {
    let mut b = Bench::new(SimConfig::default());
    assert_eq!(b.send(&frame(1, "FOO"), 0.0), ["echo:Unknown command: \"FOO\"", "ok"]);
    assert_eq!(b.send(&frame(2, "G1.5x"), 0.0).len(), 2);
    assert_eq!(b.send(&frame(3, "M115"), 0.0).last().map(String::as_str), Some("ok"));
}

#[test]
fn m112_halts_everything() {
    let mut b = Bench::new(SimConfig::default());
    assert_eq!(b.send("M112", 0.0), ["Error:Printer halted. kill() called!"]);
    assert!(b.sim.is_halted());
    assert!(b.send(&frame(1, "G1 X1"), 0.0).is_empty());
}

#[test]
fn injected_reset_and_disconnect() {
    let mut b = Bench::new(SimConfig { reset_at_line: Some(2), ..SimConfig::default() });
    b.send(&frame(1, "G1 X1"), 0.0);
    assert_eq!(b.send(&frame(2, "G1 X2"), 0.0)[0], "start");
    assert_eq!(b.send(&frame(1, "G1 X2"), 0.0), ["ok"], "line numbers start again after the reset");
    let mut b = Bench::new(SimConfig { disconnect_at_line: Some(2), ..SimConfig::default() });
    b.send(&frame(1, "G1 X1"), 0.0);
    b.send(&frame(2, "G1 X2"), 0.0);
    assert!(b.sim.is_disconnected());
}

#[test]
fn faults_follow_the_seed() {
    let run = |seed| {
        let mut b = Bench::new(SimConfig { corrupt_rate: 0.2, drop_ok_rate: 0.2, seed, ..SimConfig::default() });
        (1..50).map(|n| b.send(&frame(n, "G1 X1"), 0.0).join("|")).collect::<Vec<_>>()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
    let answers = run(3);
    assert!(answers.iter().any(|a| a.contains("Resend")));
    assert!(answers.iter().any(String::is_empty), "some oks were dropped");
}

#[test]
fn config_is_validated() {
    assert!(SimConfig { corrupt_rate: 1.5, ..SimConfig::default() }.validate().is_err());
    assert!(SimConfig { buffer: 0, ..SimConfig::default() }.validate().is_err());
    assert!(SimConfig { time_scale: 0.0, ..SimConfig::default() }.validate().is_err());
}

#[test]
fn paced_moves_take_their_planned_time_through_the_planner() {
    let mut b = Bench::new(SimConfig { pace_moves: true, planner_blocks: 2, buffer: 4, ..SimConfig::default() });
    b.send(&frame(0, "M110 N0"), 0.0);
    // 60 mm at 3600 mm/min: 1 s each. Two fit the planner and are answered at once.
    assert_eq!(b.send(&frame(1, "G1 X60 F3600"), 0.0), ["ok"]);
    assert_eq!(b.send(&frame(2, "G1 X0"), 0.0), ["ok"]);
    assert!((b.sim.planned_s() - 2.0).abs() < 1e-9, "{}", b.sim.planned_s());
    // The third waits for the first move to end.
    assert!(b.send(&frame(3, "G91"), 0.0).contains(&"ok".to_owned()), "not a move: no wait");
    assert!(b.send(&frame(4, "G1 X30 Y40"), 0.5).is_empty(), "the planner is full");
    assert_eq!(b.at(1.01), ["ok"]);
    // Relative now: 50 mm more at the same feedrate, after the 1 s still planned.
    assert!((b.sim.planned_s() - (0.99 + 50.0 / 60.0)).abs() < 1e-6, "{}", b.sim.planned_s());
    // A dwell waits for the planner to drain, then dwells.
    assert!(b.send(&frame(5, "G4 P500"), 1.01).is_empty());
    assert!(b.at(3.3).iter().all(|l| l != "ok"));
    assert!(b.at(3.35).contains(&"ok".to_owned()));
    // An extruder-only move is timed by its length; an arc by its arc length.
    let mut motion = Motion::default();
    assert_eq!(motion.follow("G1 E5 F300"), Some(1.0));
    let half_circle = motion.follow("G2 X20 Y0 I10 J0 F600").unwrap();
    assert!((half_circle - std::f64::consts::PI).abs() < 1e-9, "{half_circle}");
}

#[test]
fn a_minimum_command_time_slows_every_command() {
    let mut b = Bench::new(SimConfig { command_s: 0.5, ..SimConfig::default() });
    b.send(&frame(0, "M110 N0"), 0.0);
    assert!(b.at(0.6).contains(&"ok".to_owned()), "M110 itself took its half second");
    assert!(b.send(&frame(1, "M104 S200"), 0.6).is_empty());
    assert_eq!(b.at(1.11), ["ok"]);
}
