//! The driver over the in-memory transport against the simulator on a thread.
use std::time::Duration;

use dualtile_marlin::driver::{self, PrintError, Printer};
use dualtile_marlin::sim::{SimConfig, memory};
use dualtile_marlin::{Failure, FlowControl, HostConfig, PrintJob};

fn config(flow: FlowControl) -> HostConfig {
    let mut config = HostConfig::default();
    config.flow = flow;
    config.response_timeout = Duration::from_millis(100);
    // A pty or a pipe delivers in microseconds: repeated requests come at once or never.
    config.resend_settle = Duration::from_millis(15);
    config
}

#[tokio::test]
async fn memory_link_delivers_everything_once() {
    let mut sim = SimConfig::default();
    sim.corrupt_rate = 0.03;
    sim.drop_ok_rate = 0.003;
    sim.seed = 9;
    let (transport, printer_sim) = memory::spawn(sim).unwrap();
    let printer = Printer::spawn(Box::new(transport), config(FlowControl::SendAhead { window: 4 })).unwrap();
    let source: Vec<String> = (0..3000).map(|i| format!("G1 X{i} Y1")).collect();
    let job = PrintJob::from_gcode(&source.join("\n"), 96).unwrap();
    let summary = driver::print(&printer, job, Duration::from_secs(1), |_| {}).await.unwrap();
    assert!(summary.stats.resends > 0);
    printer.close().await;
    let executed: Vec<String> =
        printer_sim.stop().into_iter().map(|e| e.command).filter(|c| c.starts_with("G1 ")).collect();
    assert_eq!(executed, source);
}

#[tokio::test]
async fn memory_link_reports_the_other_end_going_away() {
    let (transport, printer_sim) = memory::spawn(SimConfig::default()).unwrap();
    let printer = Printer::spawn(Box::new(transport), config(FlowControl::PingPong)).unwrap();
    let mut telemetry = printer.telemetry();
    while !telemetry.borrow_and_update().connected {
        telemetry.changed().await.unwrap();
    }
    printer_sim.stop();
    let failure = tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            if let Some(f) = telemetry.borrow_and_update().failure.clone() {
                return f;
            }
            if telemetry.changed().await.is_err() {
                return telemetry.borrow().failure.clone().unwrap();
            }
        }
    })
    .await
    .expect("reported within 5 s");
    assert!(matches!(failure, Failure::Disconnected(_)), "{failure:?}");
    let job = PrintJob::from_gcode("G28", 96).unwrap();
    let result = driver::print(&printer, job, Duration::from_secs(1), |_| {}).await;
    assert!(matches!(result, Err(PrintError::Failed(Failure::Disconnected(_)))), "{result:?}");
}
