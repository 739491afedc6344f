//! The one error type of the crate.

use std::fmt;
use std::path::{Path, PathBuf};

/// What can go wrong when running an experiment or writing its files.
///
/// Parameter errors name the parameter as the libraries spell it (`seeds`, `max_dims`,
/// `steps_per_sweep`), never a command-line flag: the binary maps them.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// An option of an experiment is outside its valid range.
    InvalidOption {
        /// The option's name (`seeds`, `budget`, `max_dims`, `steps`, `sweeps`).
        name: &'static str,
        /// The value given.
        value: String,
        /// The valid range, in words.
        expected: String,
    },
    /// A learner's parameter (k, γ, l) is invalid, or a learner refused a sample.
    Learner(anticipate::Error),
    /// A parameter of the simulated robot is invalid.
    Simulator(anticipate_sim::ParamError),
    /// Reading or writing a file or folder failed.
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// Drawing a figure failed.
    Plot {
        /// The figure's file.
        path: PathBuf,
        /// What the plotting library said.
        message: String,
    },
}

impl Error {
    /// An [`Error::Io`] on `path`.
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
        move |source| Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// An [`Error::Io`] on `path` from the CSV writer.
    pub(crate) fn csv(path: &Path) -> impl FnOnce(csv::Error) -> Error + '_ {
        move |e| Error::Io {
            path: path.to_path_buf(),
            source: e.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidOption {
                name,
                value,
                expected,
            } => write!(f, "invalid {name} = {value}: expected {expected}"),
            Error::Learner(e) => write!(f, "{e}"),
            Error::Simulator(e) => write!(f, "{e}"),
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Plot { path, message } => write!(f, "drawing {}: {message}", path.display()),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Learner(e) => Some(e),
            Error::Simulator(e) => Some(e),
            Error::Io { source, .. } => Some(source),
            Error::InvalidOption { .. } | Error::Plot { .. } => None,
        }
    }
}

impl From<anticipate::Error> for Error {
    fn from(e: anticipate::Error) -> Error {
        Error::Learner(e)
    }
}

impl From<anticipate_sim::ParamError> for Error {
    fn from(e: anticipate_sim::ParamError) -> Error {
        Error::Simulator(e)
    }
}

/// The crate's results.
pub type Result<T, E = Error> = std::result::Result<T, E>;
