//! End-to-end tests of the `anticipate` command and the robot experiment.
//!
//! The libraries' own behaviour is tested in their crates: the robot experiment's claims
//! and the comparison in `anticipate-experiments`, the reader and the session (no input
//! makes it panic) in `anticipate-stream`.
//!
//! - `compare`: `anticipate compare` writes its files, and they parse;
//! - `files`: `anticipate koala` writes every file, and they parse;
//! - `errors`: bad flags give a clear error and a non-zero exit;
//! - `learn`: learning from logs and pipes, checkpoints, resuming, bad input, signals;
//! - `many`: `koala --many` and `arena` write their files, and they parse; their bad flags;
//! - `act`: `anticipate act` writes its files with every method and seed; its bad flags.

mod act;
mod compare;
mod errors;
mod files;
mod learn;
mod many;

use std::process::{Command, Output};

pub fn anticipate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(args)
        .output()
        .expect("the binary runs")
}
