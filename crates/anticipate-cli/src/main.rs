//! `anticipate`: see `anticipate --help`. Flags ([`cli`]) become the libraries' typed
//! options, run, and their reports are written; the terminal ([`terminal`]) shows progress.

mod cli;
mod terminal;

use clap::Parser;
use std::io::Write as _;

fn main() -> std::process::ExitCode {
    match cli::run(cli::Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // Not `eprintln!`, which panics when standard error is closed.
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
