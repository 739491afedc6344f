//! The one error type of a learning session: what went wrong, where, and what was saved.
//! Messages name files, lines, columns and values, never a command-line flag: a program
//! that has flags adds its own hints (see the `anticipate` binary).

use crate::input::{ColumnsError, InputError};
use std::fmt;
use std::path::PathBuf;

/// A file the session reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The input log.
    Input,
    /// The trace CSV.
    Trace,
    /// The state file.
    State,
}

impl Role {
    /// `input`, `trace` or `state file`.
    pub fn name(self) -> &'static str {
        match self {
            Role::Input => "input",
            Role::Trace => "trace",
            Role::State => "state file",
        }
    }
}

/// What a failed run left in its state file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Saved {
    /// The run has no state file.
    NoStateFile,
    /// Nothing was learned yet: the state file, if any, is as it was.
    Unchanged,
    /// Every row consumed before the error is saved.
    Saved {
        /// The state file.
        path: PathBuf,
        /// Rows of this run in it.
        rows: u64,
        /// Rows over all runs.
        rows_total: u64,
        /// The physical line of the input where the last row consumed ends (0: none yet).
        after_line: u64,
        /// The run learned its input from the first row on top of the state
        /// ([`Options::from_start`](crate::session::Options::from_start)): a rerun that asks
        /// for that again learns the rows saved here a second time.
        from_start: bool,
    },
    /// Saving failed too.
    Failed {
        /// The state file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

impl fmt::Display for Saved {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Saved::NoStateFile | Saved::Unchanged => Ok(()),
            Saved::Saved {
                path,
                rows,
                rows_total,
                after_line,
                from_start,
            } => {
                let what = if *rows == 1 {
                    "row of this run before it is"
                } else {
                    "rows of this run before it are"
                };
                write!(
                    f,
                    "\nthe {rows} {what} learned and saved in {} ({rows_total} in all); ",
                    path.display()
                )?;
                // A run asked to start at the first row would start there again, and learn
                // the rows saved a second time (a cold test).
                let rerun = if *from_start {
                    "rerunning the command without asking to start at the first row"
                } else {
                    "rerunning the same command"
                };
                if *after_line == 0 {
                    write!(f, "{rerun} starts at the first row")
                } else {
                    write!(f, "{rerun} resumes after line {after_line}")
                }
            }
            Saved::Failed { path, reason } => {
                write!(
                    f,
                    "\nand saving the state to {} failed: {reason}",
                    path.display()
                )
            }
        }
    }
}

/// Why a state file is not resumed from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum StateProblem {
    /// It cannot be read, is not JSON, or not a state file.
    Unreadable,
    /// Written by another version of the format.
    Version,
    /// Saved with other parameters.
    Parameters,
    /// Saved for other columns.
    Columns,
    /// A field is out of range or contradicts another (edited or corrupted).
    Field,
}

/// What can go wrong in a learning session.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// The columns do not say one thing.
    Columns(ColumnsError),
    /// Checkpoints every 0 rows.
    CheckpointEveryZero,
    /// A parameter of the learner is invalid (the core's error names it).
    Parameter(anticipate::Error),
    /// Two roles name the same file: writing one would destroy the other.
    SameFile {
        /// The first role.
        first: Role,
        /// The second role.
        second: Role,
        /// The path given for the second.
        path: PathBuf,
    },
    /// An output's folder does not exist (or is not a folder).
    NoFolder {
        /// Which output.
        role: Role,
        /// Its path.
        path: PathBuf,
    },
    /// The state file is in use by another run (its lock is held), or its lock cannot be
    /// made in its folder (which then cannot take the state either).
    StateLock {
        /// The state file.
        path: PathBuf,
        /// The lock file beside it.
        lock: PathBuf,
        /// `None`: another run holds it; else why it could not be made.
        error: Option<std::io::Error>,
    },
    /// The state's path leads to no file a state can be (a loop of links, a device).
    StateUnusable {
        /// The state file as given.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The input cannot be opened.
    Open {
        /// Its path.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The state file is not one to resume from.
    State {
        /// Its path.
        path: PathBuf,
        /// What kind of problem.
        problem: StateProblem,
        /// What is wrong, in words.
        message: String,
    },
    /// The input is not the one the state was learning, or the rows learned from it changed.
    OtherInput {
        /// The input's name.
        input: String,
        /// The state file.
        state: PathBuf,
        /// What differs.
        message: String,
    },
    /// The trace's header would name a column twice: a sensation column is named like one
    /// the trace adds (`t`, `reward`, `desired_<col>`, …, `anticipated`).
    TraceColumns {
        /// The name that would stand twice.
        name: String,
    },
    /// The trace exists but is not the one the state was writing.
    OtherTrace {
        /// Its path.
        path: PathBuf,
        /// What differs.
        message: String,
    },
    /// The input is bad: a row, or the input as a whole.
    Input {
        /// The input's name.
        input: String,
        /// What and where.
        error: InputError,
        /// What the state file holds now.
        saved: Box<Saved>,
    },
    /// The spreads of scale-free learning cannot be known.
    Spreads(crate::scales::SpreadError),
    /// The signal handlers cannot be installed.
    Signals(std::io::Error),
    /// Writing an output failed.
    Output {
        /// The output: a path, or `standard output`.
        what: String,
        /// Why.
        error: std::io::Error,
        /// What the state file holds now.
        saved: Box<Saved>,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Columns(e) => write!(f, "{e}"),
            Error::CheckpointEveryZero => {
                write!(f, "checkpoints every 0 rows: expected a number of rows ≥ 1")
            }
            Error::Parameter(e) => write!(f, "{e}"),
            Error::SameFile {
                first,
                second,
                path,
            } => write!(
                f,
                "the {} {} is the same file as the {}: writing it would destroy the {}; refusing before anything is written",
                second.name(),
                path.display(),
                first.name(),
                first.name()
            ),
            Error::StateLock {
                path,
                lock,
                error: None,
            } => write!(
                f,
                "the state file {} is in use by another run (it holds {}): two runs saving one state would lose the learning of the first to finish; refusing before anything is read",
                path.display(),
                lock.display()
            ),
            Error::StateUnusable { path, error } => write!(
                f,
                "the state file {} cannot be used: {error}; refusing before anything is read",
                path.display()
            ),
            Error::StateLock {
                path,
                lock,
                error: Some(e),
            } => write!(
                f,
                "the state file {} could not be saved in its folder (making {} failed: {e}); refusing before anything is read",
                path.display(),
                lock.display()
            ),
            Error::NoFolder { role, path } => write!(
                f,
                "the folder of the {} {} does not exist",
                role.name(),
                path.display()
            ),
            Error::Open { path, error } => {
                write!(f, "opening the input {}: {error}", path.display())
            }
            Error::State { path, message, .. } => write!(f, "{}: {message}", path.display()),
            Error::OtherInput {
                input,
                state,
                message,
            } => write!(
                f,
                "{input}: not the input {} was learning: {message}; refusing to learn it twice or out of order",
                state.display()
            ),
            Error::OtherTrace { path, message } => write!(f, "the trace {}: {message}", path.display()),
            Error::TraceColumns { name } => write!(
                f,
                "the trace would have two columns named {}: a sensation column has the name of one the trace adds (t, reward, desired_<column>, …, anticipated); rename it in the input, or learn without a trace",
                crate::input::quote(name)
            ),
            Error::Input {
                input,
                error,
                saved,
            } => write!(f, "{input}: {error}{saved}"),
            Error::Spreads(e) => write!(f, "{e}"),
            Error::Signals(e) => write!(f, "installing the signal handlers: {e}"),
            Error::Output { what, error, saved } => write!(f, "writing {what}: {error}{saved}"),
        }
    }
}

// Each message already holds its cause's: no `source`, so a chain printer repeats nothing.
impl std::error::Error for Error {}

impl From<anticipate::Error> for Error {
    fn from(e: anticipate::Error) -> Self {
        Error::Parameter(e)
    }
}

impl From<ColumnsError> for Error {
    fn from(e: ColumnsError) -> Self {
        Error::Columns(e)
    }
}
