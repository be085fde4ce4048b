//! One module per subcommand; each turns parsed arguments into library calls.
mod client;
pub mod fem;
pub mod laser;
pub mod panel;
mod profiles;
mod run;
mod serve;
pub mod shell;
mod shell_optimize;
pub mod sim_printer;
pub mod slice;
mod slice_sla;
pub mod stream;
pub mod tile;
mod tiling_source;

use crate::cli::Command;
use crate::failure::Failure;

pub fn run(command: Command) -> Result<(), Failure> {
    match command {
        Command::Profiles(command) => profiles::run(command),
        Command::Tile(args) => tile::run_tile(&args),
        Command::Suggest(args) => tile::run_suggest(&args),
        Command::Serve(args) => serve::serve(&args),
        Command::Users(command) => serve::users(command),
        Command::Submit(args) => client::submit(args),
        Command::Jobs(args) => client::jobs(&args),
        Command::Job(args) => client::job(&args),
        Command::Cancel(args) => client::cancel(&args),
        Command::Printers(args) => client::printers(&args),
        Command::Run(args) => run::run(args),
        Command::Stream(args) => stream::run(&args),
        Command::SimPrinter(args) => sim_printer::run(&args),
        Command::Slice(args) => slice::run(&args),
        Command::Panel(args) => panel::run(&args),
        Command::Fem(args) => fem::run(&args),
        Command::Laser(args) => laser::run(&args),
        Command::Shell(args) => shell::run(&args),
    }
}
