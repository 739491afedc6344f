//! `anticipate compare`: the paper's learner against the discretized and function-
//! approximation methods it argues against, on the same seeded streams (issue 5).
//!
//! Every method sees the same transitions (x_t, a_t, r_t, x_{t+1}) and is read out from its
//! own representation: ours by its desired extremes along the informative dimension; value
//! and reward maps by their local maxima along that dimension, averaged over the others.
//! A read-out *anticipates* the rewards when every bump has a read-out within [`TOLERANCE`]
//! and no read-out is farther than that from every bump.
//!
//! [`Options`] (checked) → [`run`] → a [`Comparison`] (every [`Run`] of every [`Task`] and
//! [`Setting`]) → [`Comparison::write`] (compare.csv, compare.md, the figures).
//!
//! ```
//! use anticipate_experiments::compare::{self, Options};
//!
//! // One seed, 100 samples, D = 1, one setting per method.
//! let options = Options::new(1, 100, 1, true)?;
//! let comparison = compare::run(&options, |_, _| {})?;
//! assert_eq!(comparison.runs.len(), 2 * 6, "2 tasks × 6 methods");
//! let dir = tempfile::tempdir().unwrap();
//! comparison.write(dir.path())?;
//! assert!(dir.path().join("compare.csv").is_file());
//! # Ok::<(), anticipate_experiments::Error>(())
//! ```
//!
//! The modules: [`task`] and [`setting`] say what is run; `learner` puts every method
//! behind one interface; [`readout`] finds a map's peaks and scores them; `harness` runs
//! and aggregates; `report` writes the files.

mod harness;
mod learner;
pub mod readout;
mod report;
pub mod setting;
pub mod task;

pub use harness::{run, run_one, Comparison, Measured, Options, Run, Summary};
pub use learner::TooBig;
pub use readout::{peaks, score};
pub use report::bytes;
pub use setting::{settings, Method, Setting};
pub use task::{tasks, Task};

/// How close a read-out must be to a bump, in S units.
pub const TOLERANCE: f64 = 15.0;
/// Read-outs are taken every this many samples.
pub const EVERY: usize = 100;
/// A map's local maximum counts as a read-out when its prominence is at least this share of
/// the map's maximum.
pub const PEAK_SHARE: f64 = 0.2;
/// Tables, weights or bases beyond this many entries are not run (their size is reported).
pub const MAX_ENTRIES: usize = 1 << 22;
/// Doya's networks beyond this many bases are not run: the cost of an update grows like
/// M^D (61 µs per update measured at 8000 bases).
pub const DOYA_MAX_BASES: usize = 5000;
