//! The command line, declared with clap's derive API.
use std::path::PathBuf;

use clap::{Parser, Subcommand};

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
    /// Slice a mesh for an FDM printer: G-code and a PNG of a few layers.
    Slice(crate::commands::slice::SliceArgs),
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
