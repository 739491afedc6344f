//! Learning where the rewards are from a stream of rows: a log file or a pipe, CSV with a
//! header or JSON Lines, with state files that resume bit-identically.
//!
//! # How the parts relate
//!
//! - [`input`] reads rows ([`input::Row`]: sensation, reward, time stamp) one at a time from
//!   CSV ([`input::CsvRows`]) or JSON Lines ([`input::JsonlRows`]), with errors that name
//!   the physical line and the column, and a fingerprint of the rows read.
//! - [`session`] learns them with the paper's whole system ([`anticipate::Anticipator`]):
//!   [`session::run_on`] drives one run (trace, online lines, checkpoints, signals,
//!   resuming) and returns its summary; [`session::State`] is what a state file holds.
//! - [`seen`]: what a run saw beside what it learned (the ranges, the reward's median, eq.
//!   (1)'s best and worst sensations) and the warnings drawn from it; [`scales`]: k and l in
//!   units of the columns' spreads (scale-free learning).
//! - [`error`]: the session's one error type, [`Error`], which names files, lines, columns
//!   and values, and says what the state file holds after a failure.
//! - [`outputs`]: files written whole, and a set of them named together; [`number`]: ±∞ in
//!   JSON, as state files and summaries write it.
//!
//! ```
//! use anticipate_stream::input::Columns;
//! use anticipate_stream::session::{run_on, Options};
//!
//! let log = "t,x,r\n0,100,0\n1,75,1\n2,50,0\n";
//! let columns = Columns {
//!     sensation: vec!["x".into()],
//!     reward: "r".into(),
//!     time: Some("t".into()),
//! };
//! let summary = run_on(
//!     &Options::new(columns),
//!     "log.csv",
//!     Box::new(log.as_bytes()),
//!     Box::new(std::io::sink()),
//! )?;
//! assert_eq!(summary["rows_read"], 3);
//! // k = 400: the desired sensation is where the reward was.
//! let desired = summary["learned"]["desired"]["x"].as_f64().unwrap();
//! assert!((desired - 75.0).abs() < 1e-6);
//! # Ok::<(), anticipate_stream::Error>(())
//! ```
//!
//! The library never reads flags and its messages never name one: [`session::Options`] is
//! plain data, and a program with flags adds its own hints to an [`Error`].

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]

pub mod error;
pub mod input;
pub mod number;
pub mod outputs;
pub mod scales;
pub mod seen;
pub mod session;

pub use error::Error;
