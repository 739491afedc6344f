//! The experiments of `anticipate`, as library functions: each takes typed, checked
//! options, runs, and returns a report value that writes its files.
//!
//! - [`koala`]: the paper's robot experiment (section 3): an [`koala::Experiment`] runs
//!   the simulated robot with one learner per forgetting rule and returns an
//!   [`koala::Outcome`] (the measures of issue 3, Figs. 9–11); run into a
//!   [`koala::Folder`], it streams its trace to `trace.csv`.
//! - [`anticipated`]: the many-rewards learner ([`anticipate::ManyRewards`], Fig. 12) at a
//!   capacity chosen at run time, the record of when each entry appeared, its read-out
//!   against the true bumps; `koala` runs it beside the paper's learners
//!   ([`koala::Experiment::run_many`]).
//! - [`arena`]: the 2-D walk among rewards and punishments, with the many-rewards learner
//!   and the paper's, on the same samples; a map figure.
//! - [`study`]: the reproduction study, the robot over many seeds with one open detail of
//!   the paper varied at a time (`docs/reproduction.md`).
//! - [`compare`]: the paper's learner against tabular TD(0), Q-learning, tile-coded linear
//!   TD and Doya's continuous TD on the same seeded streams (`docs/comparison.md`).
//! - [`plot`]: the line charts they draw, as PNG and SVG.
//! - [`Error`]: what can go wrong, with the path of a file that could not be written.
//!
//! Every CSV file they write has one header row and nothing else (no comment lines), so
//! `anticipate learn` reads it as it is.
//!
//! ```
//! use anticipate::{Forgetting, Params};
//! use anticipate_experiments::koala::Experiment;
//! use anticipate_sim::KoalaParams;
//!
//! let experiment = Experiment {
//!     sim: KoalaParams::default(),
//!     seed: 1,
//!     steps: 2000,
//!     learners: vec![Params::new().forgetting(Forgetting::Discount { gamma: 0.9 })],
//! };
//! let outcome = experiment.run(|_| {})?;
//! // The paper's claim: the desired extremes find both boxes (75 and 425).
//! assert!(outcome.runs[0].checks.desired_extremes_error < 15.0);
//! # Ok::<(), anticipate_experiments::Error>(())
//! ```

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]

pub mod act;
pub mod anticipated;
pub mod arena;
pub mod compare;
mod error;
pub mod koala;
pub mod parameters;
pub mod plot;
pub mod study;
mod table;
mod values;

pub use error::{Error, Result};
pub use table::check_outputs;
