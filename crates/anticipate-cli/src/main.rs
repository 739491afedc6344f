//! `anticipate`: see `anticipate --help`.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = anticipate_cli::cli::Cli::parse();
    match anticipate_cli::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
