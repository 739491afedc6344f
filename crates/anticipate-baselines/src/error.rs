//! The one error type of the crate.

use core::fmt;

/// Why a baseline cannot be built. Every variant carries the offending values (counts widened
/// to f64, as the core's `anticipate::Error` does) so the message names them.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside its valid range.
    InvalidParameter {
        /// The parameter's name, as in the constructor (`alpha`, `gamma`, `bins`, `tau`, …).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words.
        expected: &'static str,
    },
    /// `lo` and `hi` have different numbers of components, or none.
    InvalidDimensions {
        /// Components of `lo`.
        lo: usize,
        /// Components of `hi`.
        hi: usize,
    },
    /// Along one dimension the bounds make no box: not both finite, `lo ≥ hi`, or a width
    /// `hi − lo` too large for an f64.
    InvalidBounds {
        /// The dimension (0-based).
        dim: usize,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// The representation needs more entries than its cap allows.
    TooLarge {
        /// What is counted: `cells`, `values`, `weights` or `bases`.
        what: &'static str,
        /// How many it would need, widened to f64 (it may not fit a usize).
        needed: f64,
        /// The cap: the caller's, or what a usize index or a `Vec<f64>` can hold.
        max: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidParameter {
                name,
                value,
                expected,
            } => write!(f, "invalid parameter {name} = {value}: expected {expected}"),
            Error::InvalidDimensions { lo, hi } => write!(
                f,
                "lo has {lo} components and hi {hi}: expected the same number, at least 1"
            ),
            Error::InvalidBounds { dim, lo, hi } => write!(
                f,
                "invalid bounds [{lo}, {hi}] along dimension {dim}: expected finite lo < hi"
            ),
            Error::TooLarge { what, needed, max } => {
                // Exact while it is an integer an f64 holds exactly, then in scientific form.
                if needed < 9_007_199_254_740_992.0 {
                    write!(f, "{needed} {what} needed: over the cap of {max}")
                } else {
                    write!(f, "{needed:e} {what} needed: over the cap of {max}")
                }
            }
        }
    }
}

impl core::error::Error for Error {}
