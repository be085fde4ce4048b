//! `dualtile sim-printer`: a simulated Marlin 2 printer on a pty.
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context as _;
use clap::Args;
use dualtile_marlin::sim::SimConfig;
use dualtile_marlin::sim::pty::{Ended, PtyOptions, PtySimulator};

use crate::failure::Failure;

#[derive(Debug, Args)]
pub struct SimPrinterArgs {
    /// Make a symlink here to the pty's device (like socat's `link=`); open it as the port.
    #[arg(long)]
    pub link: Option<PathBuf>,
    /// Write every executed command to this file as `<line number>\t<command>` (`-` for none).
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Command buffer size (Marlin's BUFSIZE).
    #[arg(long, default_value_t = 4)]
    pub buffer: usize,
    /// Longest line kept (Marlin's MAX_CMD_SIZE); longer ones are truncated.
    #[arg(long, default_value_t = 96)]
    pub max_line_bytes: usize,
    /// Answer `ok N<line> P<planner> B<buffer>` (ADVANCED_OK).
    #[arg(long)]
    pub advanced_ok: bool,
    /// Send no `ok` after `Resend:`, like some Marlin 2.0.x builds.
    #[arg(long)]
    pub no_ok_after_resend: bool,
    /// Multiply simulated durations (homing, heating, keepalives) by this; 0.01 is 100× faster.
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
    /// Chance (0–1) that a received numbered line arrives with one byte changed.
    #[arg(long, default_value_t = 0.0)]
    pub corrupt_rate: f64,
    /// Chance (0–1) that an executed command's `ok` is never sent.
    #[arg(long, default_value_t = 0.0)]
    pub drop_ok_rate: f64,
    /// Reboot (say `start`) when this line number arrives, once.
    #[arg(long, value_name = "N")]
    pub reset_at_line: Option<i64>,
    /// Close the port and exit when this line number arrives.
    #[arg(long, value_name = "N")]
    pub disconnect_at_line: Option<i64>,
    /// Seed for the fault injection.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

pub fn run(args: &SimPrinterArgs) -> Result<(), Failure> {
    let mut config = SimConfig::default();
    config.buffer = args.buffer;
    config.advanced_ok = args.advanced_ok;
    config.max_line_bytes = args.max_line_bytes;
    config.ok_after_resend = !args.no_ok_after_resend;
    config.time_scale = args.time_scale;
    config.corrupt_rate = args.corrupt_rate;
    config.drop_ok_rate = args.drop_ok_rate;
    config.reset_at_line = args.reset_at_line;
    config.disconnect_at_line = args.disconnect_at_line;
    config.seed = args.seed;
    config.validate().map_err(Failure::user)?;
    let mut options = PtyOptions::default();
    options.link.clone_from(&args.link);
    options.log_file.clone_from(&args.log);
    let sim = PtySimulator::spawn(config, options).map_err(Failure::user)?;
    println!("sim-printer: serving a simulated Marlin printer on {}", sim.path().display());
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().context("starting tokio")?;
    let stop = sim.stop_flag();
    let signalled = runtime.block_on(async {
        let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
            .context("installing the SIGTERM handler")?;
        loop {
            tokio::select! {
                _ = tokio::signal::ctrl_c() => return anyhow::Ok(true),
                _ = term.recv() => return Ok(true),
                () = tokio::time::sleep(Duration::from_millis(100)) => {
                    if sim.is_finished() {
                        return Ok(false);
                    }
                }
            }
        }
    })?;
    if signalled {
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    match sim.wait().context("running the simulator")? {
        Ended::Stopped => println!("sim-printer: stopped"),
        Ended::Disconnected => println!("sim-printer: disconnected as asked (--disconnect-at-line)"),
    }
    Ok(())
}
