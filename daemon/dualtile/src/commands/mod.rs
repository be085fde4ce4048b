//! One module per subcommand; each turns parsed arguments into library calls.
mod profiles;

use crate::cli::Command;
use crate::failure::Failure;

pub fn run(command: Command) -> Result<(), Failure> {
    match command {
        Command::Profiles(command) => profiles::run(command),
    }
}
