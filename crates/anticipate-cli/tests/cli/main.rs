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
//! - `act`: `anticipate act` writes its files with every method and seed; its bad flags;
//! - `simulate`: `anticipate simulate` writes each simulator's log and its description, the
//!   same for a seed, the robot's as `anticipate koala` runs it; `learn` reads them; bad flags.

mod act;
mod compare;
mod errors;
mod files;
mod learn;
mod many;
mod parameters;
mod simulate;

use std::process::{Command, Output};

pub fn anticipate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_anticipate"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A PNG that shows something: not nearly all white, and more than a few colours (the
/// curves, not just the axes).
pub fn not_blank(path: &std::path::Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert!(img.width() >= 800 && img.height() >= 400);
    let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    let total = (img.width() * img.height()) as usize;
    assert!(
        white < total * 98 / 100,
        "{} is nearly blank",
        path.display()
    );
    // Several colours: the curves, not just axes.
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort();
    colours.dedup();
    assert!(
        colours.len() > 20,
        "{}: {} colours",
        path.display(),
        colours.len()
    );
}
