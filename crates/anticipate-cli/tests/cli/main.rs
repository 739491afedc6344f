//! End-to-end tests of the `anticipate` command and the robot experiment.
//!
//! - `arbitrary`: no input makes `learn` panic (property tests);
//! - `compare`: the comparison with the discretized methods, on small seeded runs;
//!
//! - `koala`: the experiment's claims on seeded runs, with tolerances from
//!   `docs/reproduction.md` (the study: `anticipate study`);
//! - `files`: `anticipate koala` writes every file, and they parse;
//! - `errors`: bad flags give a clear error and a non-zero exit;
//! - `learn`: learning from logs and pipes, checkpoints, resuming, bad input, signals.

mod arbitrary;
mod compare;
mod errors;
mod files;
mod koala;
mod learn;

use std::process::{Command, Output};

pub fn anticipate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(args)
        .output()
        .expect("the binary runs")
}
