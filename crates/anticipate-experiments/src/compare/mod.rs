//! `anticipate compare`: the paper's learner against the discretized and function-
//! approximation methods it argues against, on the same seeded streams (issue 5).
//!
//! Every method sees the same transitions (x_t, a_t, r_t, x_{t+1}) and is read out from its
//! own representation over the informative dimensions (1 on the corridors, 2 in the arena):
//! the paper's system by the points its desired (and avoided) extremes name; `many` by its
//! entries of at least [`readout::LEVEL_FLOOR`] in |reward|; value and reward maps by their
//! prominent local maxima (and minima), averaged over the other dimensions. A read-out
//! *anticipates* the rewards when every bump has a read-out of its kind within the task's
//! tolerance ([`TOLERANCE`] on the corridors, 20 in the arena) and no read-out is farther
//! than that from every bump of its kind.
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
//! assert_eq!(comparison.runs.len(), 3 * 8, "3 tasks × 8 methods");
//! let dir = tempfile::tempdir().unwrap();
//! comparison.write(dir.path())?;
//! assert!(dir.path().join("compare.csv").is_file());
//! # Ok::<(), anticipate_experiments::Error>(())
//! ```
//!
//! The modules: [`task`] and [`setting`] say what is run; `learner` puts every method
//! behind one interface; [`readout`] finds a map's peaks and scores them; `harness` runs
//! and aggregates; `report` writes the files, drawing with `curves`, `map` and `memory`, in
//! each method's colour and stroke from `style`.

mod curves;
mod harness;
mod learner;
mod map;
mod memory;
pub mod readout;
mod report;
pub mod setting;
mod style;
pub mod task;

pub use harness::{run, run_one, stream, Comparison, Measured, Options, Run, Stream, Summary};
pub use learner::TooBig;
pub use memory::bytes;
pub use readout::{peaks, peaks2, score, Found};
pub use setting::{settings, Method, Setting};
pub use task::{tasks, Target, Task};

/// How close a read-out must be to a bump on the corridors, in S units.
pub const TOLERANCE: f64 = 15.0;
/// Read-outs are taken every this many samples.
pub const EVERY: usize = 100;
/// The largest budget: a run's samples are drawn before they are learned, so memory grows
/// with it (at 10^6, the arena's 5 × 10^6 samples of 8 components take 320 MB).
pub const MAX_BUDGET: usize = 1_000_000;
/// A map's local maximum counts as a read-out when its prominence is at least this share of
/// the map's maximum.
pub const PEAK_SHARE: f64 = 0.2;
/// Tables, weights or bases beyond this many entries are not run (their size is reported).
pub const MAX_ENTRIES: usize = 1 << 22;
/// Doya's networks beyond this many bases are not run: the cost of an update grows like
/// M^D (61 µs per update measured at 8000 bases).
pub const DOYA_MAX_BASES: usize = 5000;
