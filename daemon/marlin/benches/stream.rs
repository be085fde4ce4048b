//! Streams a large G-code file through the pty simulator and prints lines/s
//! for ping-pong and send-ahead, and the host's CPU time per line.
//!
//! `cargo bench -p dualtile-marlin --bench stream` (set `BENCH_LINES` to change
//! the size, default 100000). The host's CPU time is read per thread from
//! /proc/self/task (the simulator's thread excluded), so it counts the driver
//! task, the port's reader and writer threads and the runtime, not the
//! simulated printer. A pty has no baud rate: this measures the host and the
//! kernel's tty layer, the ceiling a fast USB link could reach.
use std::time::{Duration, Instant};

use dualtile_marlin::driver::{self, Printer};
use dualtile_marlin::sim::SimConfig;
use dualtile_marlin::sim::pty::{PtyOptions, PtySimulator};
use dualtile_marlin::transport::SerialTransport;
use dualtile_marlin::{FlowControl, Host, HostConfig, PrintJob};

fn gcode(lines: usize) -> String {
    (0..lines)
        .map(|i| format!("G1 X{:.3} Y{:.3} E{:.5} F1800", (i % 2000) as f64 * 0.1, (i / 2000) as f64 * 0.2, 0.0321))
        .collect::<Vec<_>>()
        .join("\n")
}

/// CPU seconds used so far by this process's threads, except the simulator's.
fn host_cpu_seconds() -> f64 {
    let ticks_per_s = 100.0; // USER_HZ on Linux
    let mut total = 0u64;
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return f64::NAN };
    for task in tasks.flatten() {
        let comm = std::fs::read_to_string(task.path().join("comm")).unwrap_or_default();
        if comm.trim() == "sim-printer" {
            continue;
        }
        let stat = std::fs::read_to_string(task.path().join("stat")).unwrap_or_default();
        // Fields after the parenthesised name: state is field 3, utime 14, stime 15.
        let Some((_, rest)) = stat.rsplit_once(')') else { continue };
        let fields: Vec<&str> = rest.split_whitespace().collect();
        let utime: u64 = fields.get(11).and_then(|f| f.parse().ok()).unwrap_or(0);
        let stime: u64 = fields.get(12).and_then(|f| f.parse().ok()).unwrap_or(0);
        total += utime + stime;
    }
    total as f64 / ticks_per_s
}

fn over_pty(runtime: &tokio::runtime::Runtime, name: &str, flow: FlowControl, buffer: usize, source: &str) {
    let mut sim_config = SimConfig::default();
    sim_config.buffer = buffer;
    let sim = PtySimulator::spawn(sim_config, PtyOptions::default()).expect("a pty");
    let job = PrintJob::from_gcode(source, 96).expect("valid G-code");
    let lines = job.len();
    let mut config = HostConfig::default();
    config.flow = flow;
    config.temperature_report_s = None;
    let (elapsed, cpu, stats) = runtime.block_on(async {
        let transport = SerialTransport::open(sim.path(), 115_200).expect("the pty opens");
        let printer = Printer::spawn(Box::new(transport), config).expect("the driver starts");
        let cpu_before = host_cpu_seconds();
        let summary =
            driver::print(&printer, job, Duration::from_secs(3600), |_| {}).await.expect("the print completes");
        let cpu = host_cpu_seconds() - cpu_before;
        printer.close().await;
        (summary.elapsed, cpu, summary.stats)
    });
    sim.stop().expect("the simulator stops");
    let per_s = lines as f64 / elapsed.as_secs_f64();
    println!(
        "{name:<28} {lines:>8} lines in {:>6.2} s: {per_s:>9.0} lines/s, host CPU {:>5.1} µs/line ({} sent)",
        elapsed.as_secs_f64(),
        cpu * 1e6 / lines as f64,
        stats.transmitted
    );
}

/// The state machine alone, each line answered with `ok` at once.
fn protocol_only(source: &str) {
    let job = PrintJob::from_gcode(source, 96).expect("valid G-code");
    let lines = job.len();
    let mut config = HostConfig::default();
    config.temperature_report_s = None;
    let now = Instant::now();
    let mut host = Host::new(config, now).expect("valid config");
    let _ = host.poll_transmit();
    host.handle_line("ok", now);
    let started = Instant::now();
    host.start_print(job, now).expect("connected");
    let mut bytes = 0usize;
    while let Some(line) = host.poll_transmit() {
        bytes += line.len();
        host.handle_line("ok", now);
    }
    let elapsed = started.elapsed();
    assert_eq!(host.progress(now).map(|p| p.lines_done), None, "the print finished");
    println!(
        "{:<28} {lines:>8} lines in {:>6.3} s: {:>5.2} µs/line ({bytes} bytes framed)",
        "protocol only (no I/O)",
        elapsed.as_secs_f64(),
        elapsed.as_secs_f64() * 1e6 / lines as f64
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument is not supported.
    let lines: usize = std::env::var("BENCH_LINES").ok().and_then(|v| v.parse().ok()).unwrap_or(100_000);
    let source = gcode(lines);
    let runtime = tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().expect("tokio");
    protocol_only(&source);
    over_pty(&runtime, "pty, ping-pong", FlowControl::PingPong, 4, &source);
    over_pty(&runtime, "pty, send-ahead 4", FlowControl::SendAhead { window: 4 }, 4, &source);
    over_pty(&runtime, "pty, send-ahead 16 (BUFSIZE 16)", FlowControl::SendAhead { window: 16 }, 16, &source);
}
