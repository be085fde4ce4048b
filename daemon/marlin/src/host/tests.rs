//! The host against scripted firmware replies, one message at a time, and
//! against the simulator in lock-step on a synthetic clock.
use std::time::{Duration, Instant};

use super::*;
use crate::frame::{self, Received};
use crate::sim::{SimConfig, SimPrinter};

struct Script {
    host: Host,
    now: Instant,
}

fn ms(n: u64) -> Duration {
    Duration::from_millis(n)
}

fn quiet() -> HostConfig {
    HostConfig { temperature_report_s: None, ..HostConfig::default() }
}

impl Script {
    /// A host that has sent its M110 and had it acknowledged.
    fn connected(config: HostConfig) -> Self {
        let now = Instant::now();
        let host = Host::new(config, now).unwrap();
        let mut s = Self { host, now };
        assert_eq!(s.sent(), vec![frame::frame(0, "M110 N0")]);
        s.reply("ok");
        assert!(s.events().contains(&Event::Connected));
        s
    }

    fn job(&mut self, commands: &[&str]) {
        let job = PrintJob::from_gcode(&commands.join("\n"), 96).unwrap();
        self.host.start_print(job, self.now).unwrap();
    }

    /// Framed lines written since the last call.
    fn sent(&mut self) -> Vec<String> {
        std::iter::from_fn(|| self.host.poll_transmit()).map(|l| l.trim_end().to_owned()).collect()
    }

    /// `(line, command)` of the numbered lines written since the last call.
    fn sent_lines(&mut self) -> Vec<(i64, String)> {
        self.sent()
            .iter()
            .map(|l| match frame::check(l, -1) {
                Ok(Received::Numbered { line, command }) => (line, command.to_owned()),
                other => {
                    // Line-number checks do not matter here; only the framing.
                    let n: i64 = l[1..l.find(' ').unwrap()].parse().unwrap();
                    match frame::check(l, n - 1) {
                        Ok(Received::Numbered { line, command }) => (line, command.to_owned()),
                        _ => panic!("badly framed {l}: {other:?}"),
                    }
                }
            })
            .collect()
    }

    fn reply(&mut self, line: &str) {
        self.host.handle_line(line, self.now);
    }

    fn wait(&mut self, d: Duration) {
        self.now += d;
        if self.host.poll_timeout().is_some_and(|t| t <= self.now) {
            self.host.handle_timeout(self.now);
        }
    }

    fn events(&mut self) -> Vec<Event> {
        std::iter::from_fn(|| self.host.poll_event()).collect()
    }
}

fn numbers(lines: &[(i64, String)]) -> Vec<i64> {
    lines.iter().map(|(n, _)| *n).collect()
}

#[test]
fn connect_sends_m110_then_enables_auto_report() {
    let now = Instant::now();
    let mut s = Script { host: Host::new(HostConfig::default(), now).unwrap(), now };
    assert_eq!(s.sent(), vec!["N0 M110 N0*125"]);
    s.reply("start");
    // The board rebooted: if no ok follows soon, the M110 was lost in the reset.
    assert!(s.sent().is_empty());
    s.wait(ms(1999));
    assert!(s.sent().is_empty());
    s.wait(ms(2));
    assert_eq!(s.sent(), vec!["N0 M110 N0*125"]);
    s.reply("ok");
    assert_eq!(s.events(), vec![Event::Connected]);
    assert_eq!(s.sent_lines(), vec![(1, "M155 S2".into())]);
}

#[test]
fn ping_pong_sends_one_line_per_ok_and_finishes_on_the_last() {
    let mut s = Script::connected(quiet());
    s.job(&["G28", "; comment", "G1 X1", "", "G1 X2"]);
    assert_eq!(s.sent_lines(), vec![(1, "G28".into())]);
    assert!(s.sent().is_empty());
    s.reply("ok");
    assert_eq!(s.sent_lines(), vec![(2, "G1 X1".into())]);
    s.reply("ok");
    assert_eq!(s.sent_lines(), vec![(3, "G1 X2".into())]);
    assert!(!s.events().contains(&Event::PrintFinished));
    s.reply("ok");
    assert!(s.events().contains(&Event::PrintFinished));
    assert!(s.sent().is_empty());
    assert_eq!(s.host.job_state(), None);
}

#[test]
fn resend_with_several_lines_in_flight_rewinds_once() {
    let mut s = Script::connected(HostConfig {
        flow: FlowControl::SendAhead { window: 4 },
        resend_ok: ResendOk::Expected,
        ..quiet()
    });
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4", "G1 X5", "G1 X6"]);
    assert_eq!(numbers(&s.sent_lines()), [1, 2, 3, 4]);
    s.reply("ok"); // line 1
    assert_eq!(numbers(&s.sent_lines()), [5]);
    // Line 2 arrived garbled; 3, 4 and 5 were already on their way.
    s.reply("Error:checksum mismatch, Last Line: 1");
    s.reply("Resend: 2");
    s.reply("ok");
    assert!(s.sent().is_empty(), "waits for the lines already on their way to be refused");
    for _ in 0..3 {
        s.reply("Error:Line Number is not Last Line Number+1, Last Line: 1");
        s.reply("Resend: 2");
        s.reply("ok");
    }
    let resent = s.sent_lines();
    assert_eq!(numbers(&resent), [2, 3, 4, 5], "one rewind to 2, the window filled again");
    assert_eq!(resent[0].1, "G1 X2");
    assert_eq!(s.host.stats().resends, 1);
    for _ in 0..4 {
        s.reply("ok");
    }
    assert_eq!(numbers(&s.sent_lines()), [6]);
    s.reply("ok");
    assert!(s.events().contains(&Event::PrintFinished));
}

#[test]
fn lines_flushed_by_the_firmware_do_not_hold_up_the_resend() {
    let mut s = Script::connected(HostConfig {
        flow: FlowControl::SendAhead { window: 3 },
        resend_ok: ResendOk::Expected,
        ..quiet()
    });
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4"]);
    assert_eq!(numbers(&s.sent_lines()), [1, 2, 3]);
    // Marlin flushed lines 2 and 3 with its receive buffer: no more requests come.
    s.reply("Error:checksum mismatch, Last Line: 0");
    s.reply("Resend: 1");
    s.reply("ok");
    s.wait(ms(99));
    assert!(s.sent().is_empty());
    s.wait(ms(2));
    assert_eq!(numbers(&s.sent_lines()), [1, 2, 3]);
}

#[test]
fn stale_requests_are_ignored_once_advanced_ok_says_the_firmware_moved_on() {
    let mut s = Script::connected(HostConfig { flow: FlowControl::SendAhead { window: 2 }, ..quiet() });
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4"]);
    assert_eq!(numbers(&s.sent_lines()), [1, 2]);
    s.reply("ok N2 P15 B3");
    s.reply("ok N2 P15 B3");
    assert_eq!(numbers(&s.sent_lines()), [3, 4]);
    s.reply("Resend: 2");
    assert!(s.sent().is_empty(), "line 2 is known to be accepted");
    assert_eq!(s.host.stats().resends, 0);
}

#[test]
fn resend_without_trailing_ok_is_detected_and_does_not_stall() {
    let mut s = Script::connected(HostConfig { flow: FlowControl::SendAhead { window: 3 }, ..quiet() });
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4"]);
    assert_eq!(numbers(&s.sent_lines()), [1, 2, 3]);
    s.reply("Error:checksum mismatch, Last Line: 0");
    s.reply("Resend: 1");
    // Detecting: nothing is sent until the next line tells whether an ok follows.
    assert!(s.sent().is_empty());
    s.reply("Error:Line Number is not Last Line Number+1, Last Line: 0");
    s.reply("Resend: 1");
    assert!(s.sent().is_empty(), "no ok after the resend: learned; one repeat still due");
    s.reply("Error:Line Number is not Last Line Number+1, Last Line: 0");
    s.reply("Resend: 1");
    assert_eq!(numbers(&s.sent_lines()), [1, 2, 3], "every line in flight accounted for: resend at once");
    for _ in 0..3 {
        s.reply("ok");
    }
    assert_eq!(numbers(&s.sent_lines()), [4]);
    s.reply("ok");
    assert!(s.events().contains(&Event::PrintFinished));
}

#[test]
fn resend_detection_times_out_when_the_firmware_goes_quiet() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2"]);
    assert_eq!(numbers(&s.sent_lines()), [1]);
    s.reply("Error:checksum mismatch, Last Line: 0");
    s.reply("Resend: 1");
    assert!(s.sent().is_empty());
    s.wait(ms(600));
    assert_eq!(numbers(&s.sent_lines()), [1]);
}

#[test]
fn trailing_ok_is_learned_in_detect_mode() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2", "G1 X3"]);
    s.sent();
    s.reply("Resend: 1");
    s.reply("ok"); // the resend's own ok: acknowledges nothing
    assert_eq!(numbers(&s.sent_lines()), [1]);
    s.reply("ok");
    assert_eq!(numbers(&s.sent_lines()), [2]);
    s.reply("Resend: 2");
    s.reply("ok");
    assert_eq!(numbers(&s.sent_lines()), [2], "the learned trailing ok is skipped without waiting");
    s.reply("ok");
    s.reply("ok");
    assert!(s.events().contains(&Event::PrintFinished));
}

#[test]
fn resend_of_a_line_never_sent_is_an_error() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2"]);
    s.sent();
    s.reply("Resend: 7");
    let events = s.events();
    assert!(
        events.iter().any(|e| matches!(e, Event::Failed(Failure::ResendOutOfRange { requested: 7, .. }))),
        "{events:?}"
    );
    assert!(s.host.failure().is_some());
    // The firmware still listens: the machine is made safe, outside the numbered stream.
    assert_eq!(s.sent(), HostConfig::default().cancel_gcode);
    s.reply("ok");
    assert!(s.sent().is_empty(), "nothing more is sent after the failure");
}

#[test]
fn resend_of_a_line_no_longer_kept_fails_clearly_and_sends_no_wrong_line() {
    let mut s = Script::connected(HostConfig { history: 16, ..quiet() });
    let commands: Vec<String> = (0..100).map(|i| format!("G1 X{i}")).collect();
    s.job(&commands.iter().map(String::as_str).collect::<Vec<_>>());
    for _ in 0..60 {
        assert_eq!(s.sent_lines().len(), 1);
        s.reply("ok");
    }
    s.sent();
    s.reply("Resend: 3");
    let failure = s.host.failure().cloned().expect("the print fails");
    assert!(matches!(failure, Failure::ResendOutOfRange { requested: 3, .. }), "{failure:?}");
    assert!(failure.to_string().contains("resend line 3"), "{failure}");
    let sent = s.sent();
    assert!(sent.iter().all(|l| !l.starts_with('N')), "no numbered line after the failure: {sent:?}");
    assert_eq!(sent, HostConfig::default().cancel_gcode);
}

#[test]
fn a_dropped_line_with_send_ahead_is_resent_on_the_next_lines_error_not_the_timeout() {
    let mut s = Script::connected(HostConfig {
        flow: FlowControl::SendAhead { window: 4 },
        resend_ok: ResendOk::Expected,
        response_timeout: Duration::from_secs(10),
        ..quiet()
    });
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4", "G1 X5"]);
    assert_eq!(numbers(&s.sent_lines()), [1, 2, 3, 4]);
    s.reply("ok"); // line 1
    assert_eq!(numbers(&s.sent_lines()), [5]);
    // Line 2 never reached the firmware: line 3 is refused, and Marlin flushes 4 and 5.
    s.reply("Error:Line Number is not Last Line Number+1, Last Line: 1");
    s.reply("Resend: 2");
    s.reply("ok");
    s.wait(ms(150));
    assert_eq!(numbers(&s.sent_lines()), [2, 3, 4, 5], "resent within the settle time, not after 10 s");
    for _ in 0..4 {
        s.reply("ok");
    }
    assert!(s.events().contains(&Event::PrintFinished));
    assert_eq!(s.host.stats().stalls, 0, "no timeout was needed");
}

#[test]
fn pokes_answered_by_temperature_reports_are_not_a_dead_printer() {
    let mut s = Script::connected(HostConfig {
        flow: FlowControl::SendAhead { window: 4 },
        response_timeout: ms(1000),
        max_pokes: 3,
        ..quiet()
    });
    s.job(&["G1 X1", "G1 X2"]);
    s.sent();
    for _ in 0..6 {
        s.wait(ms(1001));
        assert!(s.sent_lines().iter().any(|(_, c)| c == "M105"), "poked");
        // The firmware answers with a bare report (its `ok` came apart, or never comes).
        s.reply("T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0");
    }
    assert!(s.host.failure().is_none(), "{:?}", s.host.failure());
}

#[test]
fn a_printer_that_only_chatters_fails_after_the_blocking_timeout_and_is_made_safe() {
    let mut s = Script::connected(HostConfig { response_timeout: ms(1000), blocking_timeout: ms(5000), ..quiet() });
    s.job(&["G1 X1"]);
    s.sent();
    for _ in 0..6 {
        s.wait(ms(1001));
        s.reply("T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0");
    }
    let failure = s.host.failure().cloned().expect("fails");
    assert!(matches!(failure, Failure::NotAccepting { .. }), "{failure:?}");
    let sent = s.sent();
    assert!(sent.ends_with(&HostConfig::default().cancel_gcode), "{sent:?}");
}

#[test]
fn firmware_without_auto_report_is_polled_with_m105() {
    let now = Instant::now();
    let mut s = Script { host: Host::new(HostConfig::default(), now).unwrap(), now };
    s.sent();
    s.reply("ok");
    assert_eq!(s.sent_lines(), vec![(1, "M155 S2".into())]);
    s.reply("echo:Unknown command: \"M155 S2\"");
    s.reply("ok");
    assert_eq!(s.sent_lines(), vec![(2, "M105".into())], "polled at once");
    s.reply("ok T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0");
    s.wait(ms(1000));
    assert!(s.sent().is_empty());
    s.wait(ms(1001));
    assert_eq!(s.sent_lines(), vec![(3, "M105".into())], "and every 2 s");
}

#[test]
fn auto_report_that_never_comes_falls_back_to_polling() {
    let now = Instant::now();
    let mut s = Script { host: Host::new(HostConfig::default(), now).unwrap(), now };
    s.sent();
    s.reply("ok");
    assert_eq!(s.sent_lines(), vec![(1, "M155 S2".into())]);
    s.reply("ok");
    s.wait(ms(5900));
    assert!(s.sent().is_empty(), "three intervals' grace");
    s.wait(ms(200));
    assert_eq!(s.sent_lines(), vec![(2, "M105".into())]);

    // A firmware that does report is never polled.
    let mut s = Script { host: Host::new(HostConfig::default(), now).unwrap(), now };
    s.sent();
    s.reply("ok");
    s.sent();
    s.reply("ok");
    s.reply("T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0");
    for _ in 0..10 {
        s.wait(ms(1000));
    }
    assert!(s.sent().is_empty());
}

#[test]
fn resend_of_the_next_line_only_moves_on() {
    let mut s = Script::connected(HostConfig { resend_ok: ResendOk::Never, ..quiet() });
    s.job(&["G1 X1", "G1 X2"]);
    assert_eq!(numbers(&s.sent_lines()), [1]);
    // Line 1 was accepted but its ok lost; a later probe drew `Resend: 2`.
    s.reply("Resend: 2");
    assert_eq!(numbers(&s.sent_lines()), [2]);
    assert!(s.host.failure().is_none());
}

#[test]
fn interleaved_temperature_reports_do_not_acknowledge() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2"]);
    s.sent();
    s.reply("T:200.0 /210.0 B:59.0 /60.0 @:127 B@:0");
    assert!(s.sent().is_empty());
    let events = s.events();
    assert!(events.iter().any(|e| matches!(e, Event::Temperatures(t) if t.bed.unwrap().target_c == Some(60.0))));
    s.reply("ok T:201.0 /210.0 B:59.5 /60.0 @:127 B@:0");
    assert_eq!(numbers(&s.sent_lines()), [2]);
    assert_eq!(s.host.temperatures().unwrap().hotends[0].actual_c, 201.0);
}

#[test]
fn busy_and_heating_reports_keep_a_blocking_command_alive() {
    let mut s = Script::connected(HostConfig { blocking_timeout: ms(1000), response_timeout: ms(1000), ..quiet() });
    s.job(&["M109 S210", "G28", "G1 X1"]);
    assert_eq!(numbers(&s.sent_lines()), [1]);
    for _ in 0..10 {
        s.wait(ms(800));
        s.reply(" T:150.0 /210.0 B:25.0 /0.0 @:127 B@:0 W:?");
    }
    assert!(s.sent().is_empty(), "8 s of heating reports: no poke");
    s.reply("ok");
    assert_eq!(numbers(&s.sent_lines()), [2]);
    for _ in 0..10 {
        s.wait(ms(800));
        s.reply("echo:busy: processing");
    }
    assert!(s.sent().is_empty(), "8 s of busy: no poke");
    assert!(s.events().iter().any(|e| matches!(e, Event::Busy(_))));
    s.reply("ok");
    assert_eq!(numbers(&s.sent_lines()), [3]);
}

#[test]
fn auto_reports_do_not_hide_a_lost_ok() {
    let mut s = Script::connected(HostConfig { response_timeout: ms(1000), ..quiet() });
    s.job(&["G1 X1", "G1 X2"]);
    s.sent();
    s.wait(ms(600));
    s.reply("T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0");
    s.wait(ms(600));
    assert_eq!(s.sent_lines(), vec![(2, "M105".into())], "poked despite the temperature chatter");
}

#[test]
fn silence_is_poked_then_reported_as_not_responding() {
    let mut s = Script::connected(HostConfig { response_timeout: ms(1000), max_pokes: 3, ..quiet() });
    s.job(&["G1 X1"]);
    assert_eq!(numbers(&s.sent_lines()), [1]);
    let mut pokes = 0;
    for _ in 0..3 {
        s.wait(ms(1001));
        let sent = s.sent_lines();
        assert_eq!(sent.len(), 1);
        assert_eq!(sent[0].1, "M105");
        pokes += 1;
    }
    assert_eq!(pokes, 3);
    assert!(s.host.failure().is_none());
    s.wait(ms(1001));
    let failure = s.host.failure().cloned().unwrap();
    assert!(matches!(failure, Failure::NotResponding { pokes: 3, waited_s: 4 }), "{failure:?}");
    assert!(failure.to_string().starts_with("printer not responding"));
    assert_eq!(s.host.poll_timeout(), None, "nothing left to wait for");
}

#[test]
fn a_lost_ok_is_recovered_by_the_poke() {
    let mut s = Script::connected(HostConfig { response_timeout: ms(1000), ..quiet() });
    s.job(&["G1 X1", "G1 X2"]);
    assert_eq!(numbers(&s.sent_lines()), [1]);
    s.wait(ms(1001)); // line 1's ok went missing
    assert_eq!(s.sent_lines(), vec![(2, "M105".into())]);
    s.reply("ok T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0");
    assert_eq!(s.sent_lines(), vec![(3, "G1 X2".into())]);
    s.reply("ok");
    assert!(s.events().contains(&Event::PrintFinished));
}

#[test]
fn wait_means_the_answer_was_lost() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2"]);
    assert_eq!(numbers(&s.sent_lines()), [1]);
    s.reply("wait");
    assert_eq!(s.sent_lines(), vec![(2, "M105".into())]);
}

#[test]
fn firmware_reset_mid_print_stops_and_reports() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2", "G1 X3"]);
    s.sent();
    s.reply("ok");
    s.sent();
    s.reply("start");
    assert!(s.events().contains(&Event::Failed(Failure::FirmwareReset)));
    // Heaters off, unnumbered: the rebooted firmware expects line numbers from scratch.
    assert_eq!(s.sent(), HostConfig::default().cancel_gcode);
    s.reply("ok");
    assert!(s.sent().is_empty());
    assert!(matches!(s.host.start_print(PrintJob::default(), s.now), Err(RequestError::Dead(_))));
}

#[test]
fn halted_stops_at_once() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2"]);
    s.sent();
    s.reply("Error:Printer halted. kill() called!");
    let events = s.events();
    assert!(events.iter().any(|e| matches!(e, Event::Failed(Failure::Halted(m)) if m.contains("halted"))));
    s.reply("ok");
    assert!(s.sent().is_empty());
}

#[test]
fn unknown_command_is_reported_and_the_print_goes_on() {
    let mut s = Script::connected(quiet());
    s.job(&["FOO", "G1 X1"]);
    s.sent();
    s.reply("echo:Unknown command: \"FOO\"");
    s.reply("ok");
    assert_eq!(numbers(&s.sent_lines()), [2]);
    assert!(s.events().contains(&Event::UnknownCommand("FOO".into())));
}

#[test]
fn other_errors_are_reported_not_fatal() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2"]);
    s.sent();
    s.reply("Error:Something unusual");
    s.reply("ok");
    assert_eq!(numbers(&s.sent_lines()), [2]);
    assert!(s.events().contains(&Event::FirmwareError("Something unusual".into())));
}

#[test]
fn pause_parks_resume_unparks_cancel_makes_safe() {
    let mut s = Script::connected(HostConfig {
        pause_gcode: vec!["G91".into(), "G1 Z5".into()],
        resume_gcode: vec!["G1 Z-5".into(), "G90".into()],
        cancel_gcode: vec!["M104 S0".into(), "M84".into()],
        ..quiet()
    });
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4"]);
    assert_eq!(s.sent_lines()[0].1, "G1 X1");
    s.host.pause(s.now).unwrap();
    s.reply("ok");
    let mut park = Vec::new();
    for _ in 0..2 {
        park.extend(s.sent_lines());
        s.reply("ok");
    }
    assert_eq!(park.iter().map(|p| p.1.as_str()).collect::<Vec<_>>(), ["G91", "G1 Z5"]);
    assert!(s.events().contains(&Event::Paused));
    assert_eq!(s.host.job_state(), Some(JobState::Paused));
    s.wait(Duration::from_secs(60));
    assert!(s.sent().is_empty(), "nothing is fed or poked while paused");
    s.host.resume(s.now).unwrap();
    let mut after = Vec::new();
    for _ in 0..3 {
        after.extend(s.sent_lines());
        s.reply("ok");
    }
    assert_eq!(after.iter().map(|p| p.1.as_str()).collect::<Vec<_>>(), ["G1 Z-5", "G90", "G1 X2"]);
    let progress = s.host.progress(s.now).unwrap();
    assert_eq!((progress.lines_done, progress.lines_total), (2, 4));
    assert!(progress.elapsed < Duration::from_secs(1), "the pause does not count as printing time");
    s.host.cancel(s.now).unwrap();
    let mut cancel = Vec::new();
    for _ in 0..3 {
        cancel.extend(s.sent_lines());
        s.reply("ok");
    }
    assert_eq!(cancel.iter().map(|p| p.1.as_str()).collect::<Vec<_>>(), ["G1 X3", "M104 S0", "M84"]);
    let events = s.events();
    assert!(events.contains(&Event::PrintCancelled));
    assert!(!events.contains(&Event::PrintFinished));
    assert!(s.sent().is_empty(), "G1 X4 is never sent");
}

#[test]
fn host_actions_pause_resume_and_cancel() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2", "G1 X3"]);
    s.sent();
    s.reply("//action:pause");
    s.reply("ok");
    assert!(s.sent().is_empty());
    assert_eq!(s.host.job_state(), Some(JobState::Paused));
    s.reply("//action:resume");
    assert_eq!(numbers(&s.sent_lines()), [2]);
    s.reply("//action:cancel");
    s.reply("ok");
    assert_eq!(s.sent_lines().iter().map(|l| l.1.as_str()).collect::<Vec<_>>(), ["M104 S0"]);
    s.reply("//action:notification hello");
    assert!(s.events().contains(&Event::HostAction("notification hello".into())));
}

#[test]
fn emergency_stop_goes_out_first_and_unnumbered() {
    let mut s = Script::connected(HostConfig { flow: FlowControl::SendAhead { window: 4 }, ..quiet() });
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4", "G1 X5"]);
    s.host.emergency_stop();
    assert_eq!(s.sent()[0], "M112");
    assert!(s.host.failure() == Some(&Failure::EmergencyStop));
}

#[test]
fn advanced_ok_limits_send_ahead_to_free_slots() {
    let mut s = Script::connected(HostConfig { flow: FlowControl::SendAhead { window: 8 }, ..quiet() });
    s.job(&(1..=20).map(|i| format!("G1 X{i}")).collect::<Vec<_>>().iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(s.sent_lines().len(), 8);
    // The firmware has one free slot after line 1: with 7 still in flight, none may follow.
    s.reply("ok N1 P15 B1");
    assert!(s.sent().is_empty());
    s.reply("ok N2 P15 B4");
    // Four free, six in flight: still nothing.
    assert!(s.sent().is_empty());
    for n in 3..=8 {
        s.reply(&format!("ok N{n} P15 B4"));
    }
    // Every line acknowledged with four free: four go out.
    assert_eq!(numbers(&s.sent_lines()), [9, 10, 11, 12]);
}

#[test]
fn commands_that_would_be_truncated_are_refused() {
    let mut s = Script::connected(quiet());
    let long = format!("M117 {}", "x".repeat(90));
    assert!(matches!(s.host.send_command(&long, s.now), Err(RequestError::TooLong { .. })));
    assert!(matches!(s.host.send_command("M117 a*b", s.now), Err(RequestError::Unframeable(_))));
    assert!(matches!(s.host.send_command("; nothing", s.now), Err(RequestError::Unframeable(_))));
    s.host.send_command("M105", s.now).unwrap();
    assert_eq!(s.sent_lines(), vec![(1, "M105".into())]);
}

#[test]
fn progress_counts_acknowledged_lines_and_estimates_time() {
    let mut s = Script::connected(quiet());
    s.job(&["G1 X1", "G1 X2", "G1 X3", "G1 X4"]);
    let p = s.host.progress(s.now).unwrap();
    assert_eq!((p.lines_done, p.percent, p.remaining), (0, 0.0, None));
    for _ in 0..2 {
        s.sent();
        s.wait(Duration::from_secs(1));
        s.reply("ok");
    }
    let p = s.host.progress(s.now).unwrap();
    assert_eq!(p.lines_done, 2);
    assert_eq!(p.bytes_done, 10);
    assert!((p.percent - 100.0 * 12.0 / 23.0).abs() < 1e-9, "{}", p.percent);
    let remaining = p.remaining.unwrap().as_secs_f64();
    assert!((remaining - 2.0 * 11.0 / 12.0).abs() < 1e-6, "{remaining}");
}

#[test]
fn config_is_validated() {
    let bad = HostConfig { flow: FlowControl::SendAhead { window: 0 }, ..HostConfig::default() };
    assert_eq!(Host::new(bad, Instant::now()).unwrap_err(), ConfigError::Window(0));
    let bad = HostConfig { response_timeout: Duration::ZERO, ..HostConfig::default() };
    assert!(Host::new(bad, Instant::now()).is_err());
}

/// Host and simulator in lock-step on a synthetic clock: every byte the
/// host writes reaches the simulator and back, with no threads.
fn lockstep(
    host: HostConfig,
    sim: SimConfig,
    gcode: &str,
    limit: Duration,
) -> (Vec<Event>, Vec<crate::sim::Executed>, Stats) {
    let start = Instant::now();
    let mut now = start;
    let mut host = Host::new(host, now).unwrap();
    let mut sim = SimPrinter::new(sim, now).unwrap();
    let mut events = Vec::new();
    let mut executed = Vec::new();
    let mut job = Some(PrintJob::from_gcode(gcode, 96).unwrap());
    while now < start + limit {
        while let Some(line) = host.poll_transmit() {
            sim.receive(line.as_bytes(), now);
        }
        sim.tick(now);
        while let Some(line) = sim.poll_output() {
            host.handle_line(&line, now);
        }
        if host.poll_timeout().is_some_and(|t| t <= now) {
            host.handle_timeout(now);
        }
        executed.extend(sim.take_executed());
        while let Some(e) = host.poll_event() {
            events.push(e);
        }
        if host.is_connected() {
            if let Some(job) = job.take() {
                host.start_print(job, now).unwrap();
            }
        }
        if events.iter().any(|e| matches!(e, Event::PrintFinished | Event::Failed(_) | Event::PrintCancelled)) {
            break;
        }
        now += ms(1);
    }
    (events, executed, host.stats())
}

fn job_lines(executed: &[crate::sim::Executed]) -> Vec<String> {
    executed.iter().map(|e| e.command.clone()).filter(|c| c.starts_with("G1 ")).collect()
}

#[test]
fn line_numbers_wrap_with_m110() {
    let gcode = (0..35).map(|i| format!("G1 X{i}")).collect::<Vec<_>>().join("\n");
    let config = HostConfig { line_number_wrap: 10, flow: FlowControl::SendAhead { window: 3 }, ..quiet() };
    let (events, executed, _) = lockstep(config, SimConfig::default(), &gcode, Duration::from_secs(10));
    assert!(events.contains(&Event::PrintFinished), "{events:?}");
    let expected: Vec<String> = (0..35).map(|i| format!("G1 X{i}")).collect();
    assert_eq!(job_lines(&executed), expected);
    let wraps = executed.iter().filter(|e| e.command == "M110 N0" && e.line == Some(11)).count();
    assert_eq!(wraps, 3, "35 lines at 10 per round wrap three times");
    assert!(executed.iter().filter_map(|e| e.line).all(|n| n <= 11));
}

#[test]
fn faults_in_lockstep_lose_and_duplicate_nothing() {
    let gcode = (0..3000).map(|i| format!("G1 X{} Y{}", i % 200, i / 200)).collect::<Vec<_>>().join("\n");
    for (flow, ok_after_resend) in [
        (FlowControl::PingPong, true),
        (FlowControl::SendAhead { window: 4 }, true),
        (FlowControl::SendAhead { window: 4 }, false),
    ] {
        let host = HostConfig { flow, response_timeout: ms(200), ..quiet() };
        let sim =
            SimConfig { corrupt_rate: 0.02, drop_ok_rate: 0.005, ok_after_resend, seed: 7, ..SimConfig::default() };
        let (events, executed, stats) = lockstep(host, sim, &gcode, Duration::from_secs(600));
        assert!(events.contains(&Event::PrintFinished), "{flow:?}: {:?}", events.last());
        assert!(stats.resends > 20, "corruption was exercised: {stats:?}");
        // In ping-pong every lost ok stalls the link until the poke; with
        // send-ahead the next ok (or a rewind) covers for it.
        if flow == FlowControl::PingPong {
            assert!(stats.stalls >= 5, "lost oks were exercised: {stats:?}");
        }
        let expected: Vec<String> = gcode.lines().map(str::to_owned).collect();
        assert_eq!(job_lines(&executed), expected, "{flow:?}, ok after resend: {ok_after_resend}");
    }
}

mod fuzz {
    use proptest::prelude::*;

    use super::*;

    fn reply() -> impl Strategy<Value = String> {
        prop_oneof![
            Just("ok".to_owned()),
            (0i64..40).prop_map(|n| format!("ok N{n} P15 B{}", n % 5)),
            (-3i64..40).prop_map(|n| format!("Resend: {n}")),
            (0i64..40).prop_map(|n| format!("rs {n}")),
            Just("start".to_owned()),
            Just("wait".to_owned()),
            Just("echo:busy: processing".to_owned()),
            Just("T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0".to_owned()),
            Just("Error:checksum mismatch, Last Line: 3".to_owned()),
            Just("//action:pause".to_owned()),
            Just("//action:resume".to_owned()),
            Just("//action:cancel".to_owned()),
            any::<String>(),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Whatever the printer says, in whatever order and timing, the host
        /// never panics, never exceeds its window, and only ever writes
        /// well-framed lines (or M112).
        #[test]
        fn host_survives_any_replies(
            replies in prop::collection::vec((reply(), 0u64..3000), 1..80),
            window in 1usize..6,
        ) {
            let flow = if window == 1 { FlowControl::PingPong } else { FlowControl::SendAhead { window } };
            let now = Instant::now();
            let mut s = Script { host: Host::new(HostConfig { flow, response_timeout: ms(1000), ..quiet() }, now).unwrap(), now };
            s.reply("ok");
            s.job(&["G28", "G1 X1", "G1 X2", "M109 S200", "G1 X3", "G1 X4", "G1 X5"]);
            for (line, wait) in replies {
                s.reply(&line);
                s.wait(ms(wait));
                prop_assert!(s.host.in_flight.len() <= window, "{} in flight", s.host.in_flight.len());
                for sent in s.sent() {
                    let n: i64 = sent.get(1..sent.find(' ').unwrap_or(1)).and_then(|d| d.parse().ok()).unwrap_or(-1);
                    prop_assert!(sent == "M112" || frame::check(&sent, n - 1).is_ok(), "{sent}");
                }
            }
        }

        #[test]
        fn simulator_survives_any_bytes(chunks in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..200), 0..20)) {
            let now = Instant::now();
            let mut sim = SimPrinter::new(SimConfig::default(), now).unwrap();
            for (i, chunk) in chunks.iter().enumerate() {
                sim.receive(chunk, now + Duration::from_secs(i as u64));
                while sim.poll_output().is_some() {}
            }
        }
    }
}

#[test]
fn a_big_window_with_advanced_ok_does_not_storm() {
    let gcode = (0..3000).map(|i| format!("G1 X{} Y{}", i % 200, i / 200)).collect::<Vec<_>>().join("\n");
    let host = HostConfig { flow: FlowControl::SendAhead { window: 16 }, response_timeout: ms(150), ..quiet() };
    let sim = SimConfig {
        corrupt_rate: 0.02,
        drop_ok_rate: 0.002,
        advanced_ok: true,
        buffer: 16,
        seed: 11,
        ..SimConfig::default()
    };
    let (events, executed, stats) = lockstep(host, sim, &gcode, Duration::from_secs(120));
    assert!(events.contains(&Event::PrintFinished));
    assert_eq!(job_lines(&executed), gcode.lines().collect::<Vec<_>>());
    // Each rewind resends at most a window's worth: repeats of one request
    // must not each rewind again.
    assert!(stats.transmitted < 3000 + 17 * stats.resends + 100, "{stats:?}");
}
