//! The command line, declared with clap's derive API.
use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::daemon_cli::{ClientArgs, JobArgs, JobsArgs, RunArgs, ServeArgs, SubmitArgs, UsersCommand};

#[derive(Debug, Parser)]
#[command(name = "dualtile", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// More log output (-v debug, -vv trace). `RUST_LOG` overrides both flags.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// Less log output (-q warnings only, -qq errors only).
    #[arg(short, long, global = true, action = clap::ArgAction::Count, conflicts_with = "verbose")]
    pub quiet: u8,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List, show and check printer, cutter and material profiles.
    #[command(subcommand)]
    Profiles(ProfilesCommand),
    /// Compute a dihedral tiling: PRIMARY as the solid tiles, SECONDARY as the hollow ones.
    Tile(crate::commands::tile::TileArgs),
    /// Rank library shapes as the best hollow partner for PRIMARY and tile the best few.
    Suggest(crate::commands::tile::SuggestArgs),
    /// Run the maker-space daemon: job queue, printers, HTTP API.
    Serve(ServeArgs),
    /// Manage the daemon's users and their API keys.
    #[command(subcommand)]
    Users(UsersCommand),
    /// Send a job spec or a G-code file to the daemon's queue.
    Submit(SubmitArgs),
    /// List the daemon's jobs.
    Jobs(JobsArgs),
    /// Show one job.
    Job(JobArgs),
    /// Cancel a job (stops its print with the profile's cancel G-code).
    Cancel(JobArgs),
    /// List the daemon's printers.
    Printers(ClientArgs),
    /// Run a job locally, without a daemon, with whichever pipeline stages this build has.
    Run(RunArgs),
    /// Stream a G-code file to a Marlin printer over serial.
    Stream(crate::commands::stream::StreamArgs),
    /// Run a simulated Marlin printer on a pseudo-terminal.
    SimPrinter(crate::commands::sim_printer::SimPrinterArgs),
    /// Slice a mesh for an FDM printer: G-code and a PNG of a few layers.
    Slice(crate::commands::slice::SliceArgs),
    /// Make a tiling fabricable and extrude it into a flat panel: STL, 3MF, SVG and PNG.
    Panel(crate::commands::panel::PanelArgs),
    /// Strength check of a shell (von Mises vs yield); `--optimize` thickens its wall until it holds.
    Fem(crate::commands::fem::FemArgs),
}

#[derive(Debug, Subcommand)]
pub enum ProfilesCommand {
    /// List every available profile with its kind.
    List {
        /// Also load the profiles in this file or folder (they replace shipped ones of the same name).
        #[arg(long)]
        dir: Option<PathBuf>,
    },
    /// Print one profile with everything it inherits filled in.
    Show {
        /// Profile name, e.g. `prusa-mk3s` or `pla`.
        name: String,
        /// Also load the profiles in this file or folder.
        #[arg(long)]
        dir: Option<PathBuf>,
    },
    /// Load and validate profiles; without PATH, every shipped profile.
    Check {
        /// A profile file or a folder of them, checked on top of the shipped profiles.
        path: Option<PathBuf>,
    },
}
