//! Arguments of the daemon and client subcommands (`serve`, `users`,
//! `submit`, `jobs`, `job`, `cancel`, `printers`, `run`).
use std::net::SocketAddr;
use std::path::PathBuf;

use clap::{Args, Subcommand};

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Configuration file (TOML): printers, limits, data folder.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Address to listen on [default: 127.0.0.1:8090]. A non-loopback address needs API keys.
    #[arg(long)]
    pub listen: Option<SocketAddr>,
    /// Data folder [default: $STATE_DIRECTORY under systemd, else the XDG data dir].
    #[arg(long)]
    pub data: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum UsersCommand {
    /// Add a user and print their new API key (shown only this once).
    Add {
        name: String,
        /// May manage every job and printer, not only their own.
        #[arg(long)]
        admin: bool,
        /// Data folder of the daemon [default: as for `serve`].
        #[arg(long)]
        data: Option<PathBuf>,
    },
}

/// How client commands reach the daemon.
#[derive(Debug, Args)]
pub struct ClientArgs {
    /// Daemon URL [default: from --config, else http://127.0.0.1:8090].
    #[arg(long, env = "DUALTILE_SERVER")]
    pub server: Option<String>,
    /// Configuration file with a [client] section (server, api_key).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct SubmitArgs {
    /// A job spec (TOML or JSON) or a G-code file to print.
    pub job: PathBuf,
    /// Print on this printer of the farm.
    #[arg(long)]
    pub printer: Option<String>,
    /// Number of copies to print.
    #[arg(long)]
    pub copies: Option<u32>,
    #[command(flatten)]
    pub client: ClientArgs,
}

#[derive(Debug, Args)]
pub struct JobsArgs {
    /// Only jobs in this state (queued, computing, ready, printing, done, failed, cancelled, interrupted).
    #[arg(long)]
    pub state: Option<String>,
    #[command(flatten)]
    pub client: ClientArgs,
}

#[derive(Debug, Args)]
pub struct JobArgs {
    pub id: i64,
    #[command(flatten)]
    pub client: ClientArgs,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// A job spec (TOML or JSON) or a G-code file.
    pub job: PathBuf,
    /// Folder for the job's artifacts [default: ./<job name>-out].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print on a simulated printer whose moves take their planned time from
    /// the G-code's feedrates, this many times faster than real (1 = real
    /// time). Without it, moves take no time.
    #[arg(long, value_name = "K")]
    pub sim_speed: Option<f64>,
}
