//! `dualtile stream FILE.gcode --port PATH`: send a print to a Marlin printer.
use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context as _;
use clap::Args;
use dualtile_marlin::driver::{self, Command, PrintError, Printer};
use dualtile_marlin::transport::SerialTransport;
use dualtile_marlin::{FlowControl, HostConfig, PrintJob, Progress};
use dualtile_profiles::{FdmPrinter, Printer as Machine};

use crate::failure::Failure;

#[derive(Debug, Args)]
pub struct StreamArgs {
    /// The G-code file to print.
    pub file: PathBuf,
    /// Serial port: `/dev/ttyACM0`, `/dev/serial/by-id/…`, or a simulator's link.
    #[arg(long)]
    pub port: PathBuf,
    /// Baud rate; defaults to the profile's, else 115200.
    #[arg(long)]
    pub baud: Option<u32>,
    /// FDM printer profile: baud, command buffer, line limit, pause and cancel G-code.
    #[arg(long)]
    pub profile: Option<String>,
    /// Also load profiles from this file or folder.
    #[arg(long)]
    pub profiles_dir: Option<PathBuf>,
    /// Keep up to the firmware's command buffer in flight instead of one line
    /// at a time (the default with a `--profile`, whose
    /// `firmware.command_buffer_lines` sets the window; 4 without one).
    #[arg(long, conflicts_with = "ping_pong")]
    pub send_ahead: bool,
    /// One line at a time, each waiting for its `ok` (the default without a `--profile`).
    #[arg(long)]
    pub ping_pong: bool,
    /// Seconds without an answer before the printer is poked with M105.
    #[arg(long, default_value_t = 10.0)]
    pub timeout_s: f64,
}

pub fn run(args: &StreamArgs) -> Result<(), Failure> {
    let profile = match &args.profile {
        Some(name) => Some(fdm_profile(args, name)?),
        None => None,
    };
    let config = host_config(args, profile.as_ref())?;
    let max_line_bytes = profile.as_ref().map_or(96, |p| p.firmware.max_line_bytes as usize);
    let baud = args.baud.or(profile.as_ref().map(|p| p.firmware.baud_rate)).unwrap_or(115_200);
    let text = std::fs::read_to_string(&args.file)
        .map_err(|e| Failure::user(format!("{}: cannot read: {e}", args.file.display())))?;
    let job = PrintJob::from_gcode(&text, max_line_bytes)
        .map_err(|e| Failure::user(format!("{}: {e}", args.file.display())))?;
    let transport = SerialTransport::open(&args.port, baud).map_err(Failure::user)?;
    let runtime =
        tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().context("starting tokio")?;
    runtime.block_on(stream(transport, config, job))
}

fn fdm_profile(args: &StreamArgs, name: &str) -> Result<FdmPrinter, Failure> {
    let set = super::profiles::load(args.profiles_dir.as_deref())?;
    let named = set.printer(name).map_err(Failure::user)?;
    match &named.profile {
        Machine::Fdm(p) => Ok(p.clone()),
        other => Err(Failure::user(format!(
            "profile `{name}` is not an FDM printer (its kind is {}); only FDM printers take streamed G-code",
            other.kind()
        ))),
    }
}

fn host_config(args: &StreamArgs, profile: Option<&FdmPrinter>) -> Result<HostConfig, Failure> {
    if !(args.timeout_s.is_finite() && (0.1..=3600.0).contains(&args.timeout_s)) {
        return Err(Failure::user(format!("--timeout-s must be between 0.1 and 3600, got {}", args.timeout_s)));
    }
    // The profile's flow control, line limit and pause/resume/cancel G-code, as the daemon uses them.
    let mut config = match profile {
        Some(p) => dualtile_api::marlin::host_config(p).map_err(Failure::user)?,
        None => HostConfig::default(),
    };
    config.response_timeout = Duration::from_secs_f64(args.timeout_s);
    let window = profile.map_or(4, |p| p.firmware.command_buffer_lines as usize);
    if args.send_ahead {
        config.flow = FlowControl::SendAhead { window };
    }
    if args.ping_pong {
        config.flow = FlowControl::PingPong;
    }
    config.validate().map_err(Failure::user)?;
    Ok(config)
}

async fn stream(transport: SerialTransport, config: HostConfig, job: PrintJob) -> Result<(), Failure> {
    let port = dualtile_marlin::transport::Transport::describe(&transport);
    let printer = Printer::spawn(Box::new(transport), config).map_err(Failure::user)?;
    let lines = job.len();
    let terminal = std::io::stderr().is_terminal();
    let bar = terminal.then(|| {
        let bar = indicatif::ProgressBar::new(lines as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{percent:>3}% [{bar:40}] {pos}/{len} lines, {msg}")
                .expect("the template is valid")
                .progress_chars("=> "),
        );
        bar
    });
    let report = |p: &Progress| match &bar {
        Some(bar) => {
            bar.set_position(p.lines_done as u64);
            bar.set_message(format!("elapsed {}, left {}", clock(Some(p.elapsed)), clock(p.remaining)));
        }
        None => eprintln!(
            "progress: {:.1}% ({}/{} lines), elapsed {}, left {}",
            p.percent,
            p.lines_done,
            p.lines_total,
            clock(Some(p.elapsed)),
            clock(p.remaining)
        ),
    };
    eprintln!("streaming {lines} lines to {port}");
    let every = if terminal { Duration::from_millis(200) } else { Duration::from_secs(10) };
    let result = {
        let print = driver::print(&printer, job, every, report);
        tokio::pin!(print);
        tokio::select! {
            result = &mut print => result,
            _ = tokio::signal::ctrl_c() => {
                eprintln!("interrupted: cancelling the print (Ctrl-C again to quit at once)");
                let _ = printer.request(Command::Cancel).await;
                tokio::select! {
                    result = &mut print => result,
                    _ = tokio::signal::ctrl_c() => Err(PrintError::Cancelled),
                    () = tokio::time::sleep(Duration::from_secs(30)) => Err(PrintError::Cancelled),
                }
            }
        }
    };
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    printer.close().await;
    match result {
        Ok(summary) => {
            println!(
                "done: the printer acknowledged all {} lines in {} ({} resend requests, {} lost answers recovered)",
                summary.lines,
                clock(Some(summary.elapsed)),
                summary.stats.resends,
                summary.stats.stalls
            );
            Ok(())
        }
        Err(e) => Err(Failure::user(format!("print failed: {e}"))),
    }
}

fn clock(d: Option<Duration>) -> String {
    let Some(d) = d else { return "?".into() };
    let s = d.as_secs();
    if s >= 3600 {
        format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
    } else {
        format!("{}:{:02}", s / 60, s % 60)
    }
}
