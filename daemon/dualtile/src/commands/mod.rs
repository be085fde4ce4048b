//! One module per subcommand; each turns parsed arguments into library calls.
mod profiles;
pub mod slice;
mod slice_sla;

use crate::cli::Command;
use crate::failure::Failure;

pub fn run(command: Command) -> Result<(), Failure> {
    match command {
        Command::Profiles(command) => profiles::run(command),
        Command::Slice(args) => slice::run(&args),
    }
}
