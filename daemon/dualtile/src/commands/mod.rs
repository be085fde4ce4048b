//! One module per subcommand; each turns parsed arguments into library calls.
mod profiles;
pub mod sim_printer;
pub mod stream;
pub mod tile;

use crate::cli::Command;
use crate::failure::Failure;

pub fn run(command: Command) -> Result<(), Failure> {
    match command {
        Command::Profiles(command) => profiles::run(command),
        Command::Tile(args) => tile::run_tile(&args),
        Command::Suggest(args) => tile::run_suggest(&args),
        Command::Stream(args) => stream::run(&args),
        Command::SimPrinter(args) => sim_printer::run(&args),
    }
}
