//! Learning where the rewards are from a stream of rows: a log file or a pipe, CSV with a
//! header or JSON Lines, with state files that resume bit-identically.
//!
//! # How the parts relate
//!
//! - [`input`] reads rows ([`input::Row`]: sensation, reward, time stamp) one at a time from
//!   CSV ([`input::CsvRows`]) or JSON Lines ([`input::JsonlRows`]), with errors that name
//!   the line and column.
//! - [`session`] learns them with the paper's whole system ([`anticipate::Anticipator`]):
//!   [`session::run_on`] drives one run (trace, online lines, checkpoints, signals) and
//!   returns its summary; [`session::State`] is what a state file holds.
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
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! The library never reads flags: [`session::Options`] is plain data, and parameter errors
//! are the core's [`anticipate::Error`], which names the parameter.

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]

pub mod input;
pub mod session;
