//! The driver over a real pseudo-terminal against the simulated printer.
use std::time::{Duration, Instant};

use dualtile_marlin::driver::{self, Command, PrintError, Printer};
use dualtile_marlin::sim::pty::{PtyOptions, PtySimulator};
use dualtile_marlin::sim::{Executed, SimConfig};
use dualtile_marlin::transport::SerialTransport;
use dualtile_marlin::{Event, Failure, FlowControl, HostConfig, PrintJob};
use serialport::SerialPort as _;

fn gcode(lines: usize) -> String {
    (0..lines).map(|i| format!("G1 X{}.{} Y{} E{}", i % 200, i % 10, i / 200, i % 7)).collect::<Vec<_>>().join("\n")
}

fn simulator(config: SimConfig) -> PtySimulator {
    let mut options = PtyOptions::default();
    options.keep_log = true;
    PtySimulator::spawn(config, options).unwrap()
}

fn sim(change: impl FnOnce(&mut SimConfig)) -> SimConfig {
    let mut config = SimConfig::default();
    change(&mut config);
    config
}

fn host(flow: FlowControl) -> HostConfig {
    let mut config = HostConfig::default();
    config.flow = flow;
    config.response_timeout = Duration::from_millis(150);
    // A pty or a pipe delivers in microseconds: repeated requests come at once or never.
    config.resend_settle = Duration::from_millis(15);
    config.temperature_report_s = Some(1);
    config
}

fn connect(sim: &PtySimulator, config: HostConfig) -> Printer {
    let transport = SerialTransport::open(sim.path(), 115_200).unwrap();
    Printer::spawn(Box::new(transport), config).unwrap()
}

/// The job's commands as the simulator executed them, pokes and setup left out.
fn executed_job(executed: &[Executed]) -> Vec<String> {
    executed.iter().filter(|e| e.command.starts_with("G1 ")).map(|e| e.command.clone()).collect()
}

async fn stream_exactly_once(lines: usize, corrupt_rate: f64, drop_ok_rate: f64, flow: FlowControl) {
    stream_exactly_once_with(lines, corrupt_rate, drop_ok_rate, flow, |_| {}).await;
}

async fn stream_exactly_once_with(
    lines: usize,
    corrupt_rate: f64,
    drop_ok_rate: f64,
    flow: FlowControl,
    firmware: impl FnOnce(&mut SimConfig),
) {
    let printer_sim = simulator(sim(|c| {
        c.corrupt_rate = corrupt_rate;
        c.drop_ok_rate = drop_ok_rate;
        c.seed = 11;
        firmware(c);
    }));
    let printer = connect(&printer_sim, host(flow));
    let source = gcode(lines);
    let job = PrintJob::from_gcode(&source, 96).unwrap();
    let summary = driver::print(&printer, job, Duration::from_secs(1), |_| {}).await.unwrap();
    printer.close().await;
    let executed = printer_sim.executed();
    printer_sim.stop().unwrap();
    let expected: Vec<&str> = source.lines().collect();
    let got = executed_job(&executed);
    assert_eq!(got.len(), expected.len(), "{flow:?}: count");
    assert!(got.iter().zip(&expected).all(|(a, b)| a == b), "{flow:?}: every line once, in order");
    // Line numbers in the log rise by one between consecutive numbered commands
    // (the firmware's own guarantee, checked independently here).
    let numbers: Vec<i64> = executed.iter().filter_map(|e| e.line).skip_while(|&n| n == 0).collect();
    assert!(numbers.windows(2).all(|w| w[1] == w[0] + 1), "{flow:?}: numbering");
    if corrupt_rate > 0.0 {
        assert!(summary.stats.resends > 0, "{flow:?}: corruption was exercised: {:?}", summary.stats);
    }
    if drop_ok_rate > 0.0 && flow == FlowControl::PingPong {
        assert!(summary.stats.stalls > 0, "{flow:?}: lost oks were exercised: {:?}", summary.stats);
    }
}

#[tokio::test]
async fn five_thousand_lines_with_faults_arrive_exactly_once_ping_pong() {
    stream_exactly_once(5_000, 0.02, 0.002, FlowControl::PingPong).await;
}

#[tokio::test]
async fn five_thousand_lines_with_faults_arrive_exactly_once_send_ahead() {
    stream_exactly_once(5_000, 0.02, 0.002, FlowControl::SendAhead { window: 4 }).await;
}

#[tokio::test]
async fn advanced_ok_firmware_with_a_big_buffer() {
    stream_exactly_once_with(3_000, 0.02, 0.002, FlowControl::SendAhead { window: 16 }, |c| {
        c.advanced_ok = true;
        c.buffer = 16;
    })
    .await;
}

#[tokio::test]
async fn firmware_without_ok_after_resend() {
    for flow in [FlowControl::PingPong, FlowControl::SendAhead { window: 4 }] {
        stream_exactly_once_with(2_000, 0.02, 0.002, flow, |c| c.ok_after_resend = false).await;
    }
}

/// The acceptance case. About 80 s, nearly all of it waiting out the lost
/// oks (~100 per run at 150 ms each) and settling after resends, so it is
/// ignored by default; CI runs it
/// with `cargo test -p dualtile-marlin --test pty -- --ignored` (the dev
/// profile is fine: the host's CPU is not what takes the time).
#[tokio::test]
#[ignore = "100,000 lines twice, ~80 s: run explicitly (see above)"]
async fn hundred_thousand_lines_at_one_percent_corruption_arrive_exactly_once() {
    stream_exactly_once(100_000, 0.01, 0.001, FlowControl::PingPong).await;
    stream_exactly_once(100_000, 0.01, 0.001, FlowControl::SendAhead { window: 4 }).await;
}

#[tokio::test]
async fn a_firmware_reset_mid_print_is_reported() {
    let printer_sim = simulator(sim(|c| c.reset_at_line = Some(300)));
    let printer = connect(&printer_sim, host(FlowControl::PingPong));
    let job = PrintJob::from_gcode(&gcode(1000), 96).unwrap();
    let started = Instant::now();
    let result = driver::print(&printer, job, Duration::from_secs(1), |_| {}).await;
    assert!(matches!(result, Err(PrintError::Failed(Failure::FirmwareReset))), "{result:?}");
    assert!(started.elapsed() < Duration::from_secs(5));
    printer.close().await;
    let executed = executed_job(&printer_sim.executed());
    assert!(executed.len() < 300, "nothing was sent blindly after the reset");
}

#[tokio::test]
async fn a_vanished_port_is_reported_within_five_seconds() {
    let printer_sim = simulator(sim(|c| c.disconnect_at_line = Some(200)));
    let mut config = host(FlowControl::PingPong);
    // A long timeout, so only disconnect detection can end this quickly.
    config.response_timeout = Duration::from_secs(30);
    let printer = connect(&printer_sim, config);
    let job = PrintJob::from_gcode(&gcode(1000), 96).unwrap();
    let started = Instant::now();
    let result =
        tokio::time::timeout(Duration::from_secs(10), driver::print(&printer, job, Duration::from_secs(1), |_| {}))
            .await
            .expect("the driver hung");
    assert!(matches!(result, Err(PrintError::Failed(Failure::Disconnected(_)))), "{result:?}");
    assert!(started.elapsed() < Duration::from_secs(5), "took {:?}", started.elapsed());
    printer.close().await;
}

#[tokio::test]
async fn a_silent_port_ends_in_printer_not_responding() {
    // A pty nobody answers on.
    let (_master, slave) = serialport::TTYPort::pair().unwrap();
    let path = slave.name().unwrap();
    let mut config = host(FlowControl::PingPong);
    config.response_timeout = Duration::from_millis(100);
    config.max_pokes = 2;
    let transport = SerialTransport::open(path.as_ref(), 115_200).unwrap();
    let printer = Printer::spawn(Box::new(transport), config).unwrap();
    let job = PrintJob::from_gcode("G28\n", 96).unwrap();
    let result = driver::print(&printer, job, Duration::from_secs(1), |_| {}).await;
    let Err(PrintError::Failed(failure)) = result else { panic!("{result:?}") };
    assert!(matches!(failure, Failure::NotResponding { pokes: 2, .. }), "{failure:?}");
    assert!(failure.to_string().contains("printer not responding"));
}

#[tokio::test]
async fn long_heating_and_homing_do_not_trip_the_timeout() {
    // M109 from 25 to 215 °C at 5 °C/s is 38 simulated seconds: 1.9 s here,
    // with busy and temperature lines every 0.1 s and 0.05 s.
    let printer_sim = simulator(sim(|c| c.time_scale = 0.05));
    let mut config = host(FlowControl::PingPong);
    // Well under the 1.9 s of heating, with room for a loaded CI machine.
    config.response_timeout = Duration::from_millis(800);
    config.temperature_report_s = None;
    let printer = connect(&printer_sim, config);
    let job = PrintJob::from_gcode("M109 S215\nG28\nG1 X1\n", 96).unwrap();
    let mut events = printer.subscribe();
    let summary = driver::print(&printer, job, Duration::from_secs(1), |_| {}).await.unwrap();
    assert_eq!(summary.stats.stalls, 0, "no poke while the printer said it was busy");
    assert!(summary.elapsed > Duration::from_millis(1500));
    let mut saw_busy = false;
    let mut saw_heating = false;
    while let Ok(event) = events.try_recv() {
        saw_busy |= matches!(event, Event::Busy(_));
        saw_heating |= matches!(&event, Event::Temperatures(t) if t.hotends[0].target_c == Some(215.0));
    }
    assert!(saw_busy && saw_heating);
    printer.close().await;
    let executed: Vec<String> = printer_sim.executed().into_iter().map(|e| e.command).collect();
    assert!(!executed.iter().any(|c| c == "M105"));
}

#[tokio::test]
async fn pause_resume_and_cancel_over_the_port() {
    let printer_sim = simulator(SimConfig::default());
    let mut config = host(FlowControl::PingPong);
    config.pause_gcode = vec!["G91".into(), "G1 Z5".into(), "G90".into()];
    config.cancel_gcode = vec!["M104 S0".into(), "M140 S0".into(), "M84".into()];
    let printer = connect(&printer_sim, config);
    let mut events = printer.subscribe();
    let job = PrintJob::from_gcode(&gcode(200_000), 96).unwrap();
    let print = driver::print(&printer, job, Duration::from_millis(10), |_| {});
    let control = async {
        tokio::time::sleep(Duration::from_millis(300)).await;
        printer.request(Command::Pause).await.unwrap();
        loop {
            if let Ok(Event::Paused) = events.recv().await {
                break;
            }
        }
        let before = printer.telemetry().borrow().progress.clone().unwrap();
        tokio::time::sleep(Duration::from_millis(300)).await;
        let after = printer.telemetry().borrow().progress.clone().unwrap();
        assert_eq!(before.lines_done, after.lines_done, "nothing is fed while paused");
        assert!(before.lines_done > 0 && before.percent > 0.0 && before.remaining.is_some());
        printer.request(Command::Resume).await.unwrap();
        tokio::time::sleep(Duration::from_millis(200)).await;
        let resumed = printer.telemetry().borrow().progress.clone().unwrap();
        assert!(resumed.lines_done > after.lines_done);
        printer.request(Command::Cancel).await.unwrap();
    };
    let (result, ()) = tokio::join!(print, control);
    assert!(matches!(result, Err(PrintError::Cancelled)), "{result:?}");
    printer.close().await;
    let executed: Vec<String> = printer_sim.executed().into_iter().map(|e| e.command).collect();
    let park = executed.iter().position(|c| c == "G1 Z5").unwrap();
    assert_eq!(executed[park - 1], "G91");
    assert_eq!(&executed[executed.len() - 3..], ["M104 S0", "M140 S0", "M84"]);
    assert!(executed.len() < 200_000);
}

#[tokio::test]
async fn emergency_stop_halts_the_printer() {
    let printer_sim = simulator(SimConfig::default());
    let printer = connect(&printer_sim, host(FlowControl::PingPong));
    let job = PrintJob::from_gcode(&gcode(100_000), 96).unwrap();
    let print = driver::print(&printer, job, Duration::from_millis(10), |_| {});
    let stop = async {
        tokio::time::sleep(Duration::from_millis(200)).await;
        printer.request(Command::EmergencyStop).await.unwrap();
    };
    let (result, ()) = tokio::join!(print, stop);
    assert!(matches!(result, Err(PrintError::Failed(Failure::EmergencyStop))), "{result:?}");
    printer.close().await;
    let deadline = Instant::now() + Duration::from_secs(2);
    while !printer_sim.executed().iter().any(|e| e.command == "M112") {
        assert!(Instant::now() < deadline, "M112 never reached the printer");
        std::thread::sleep(Duration::from_millis(10));
    }
}
