//! The one error type of the crate.

use core::fmt;

/// What can go wrong when building or updating a learner.
///
/// Every variant carries the offending value (widened to f64) so the message names it.
/// An update that returns an error has left the learner exactly as it was.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside its valid range; refused when the learner is built.
    InvalidParameter {
        /// The parameter's name, as in the paper (`k`, `l`, `gamma`, `tau`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words.
        expected: &'static str,
    },
    /// A component of the sensation is NaN or infinite.
    NonFiniteSensation {
        /// Index of the component (0-based).
        component: usize,
        /// The value given.
        value: f64,
    },
    /// The reward (or, for a bare [`SoftmaxMean`](crate::SoftmaxMean), the key) is NaN or
    /// infinite.
    NonFiniteReward {
        /// The value given.
        value: f64,
    },
    /// A duration is not a finite number > 0.
    InvalidDuration {
        /// The value given.
        value: f64,
    },
    /// The sensation has a different number of components from the learner.
    DimensionMismatch {
        /// Components the learner was built with.
        expected: usize,
        /// Components given.
        found: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidParameter {
                name,
                value,
                expected,
            } => {
                write!(
                    f,
                    "invalid parameter {name} = {}: expected {expected}",
                    Short(value)
                )
            }
            Error::NonFiniteSensation { component, value } => {
                write!(
                    f,
                    "sensation component {component} is {value}: expected a finite number"
                )
            }
            Error::NonFiniteReward { value } => {
                write!(f, "reward is {value}: expected a finite number")
            }
            Error::InvalidDuration { value } => {
                write!(f, "duration dt = {value}: expected a finite number > 0")
            }
            Error::DimensionMismatch { expected, found } => {
                write!(
                    f,
                    "sensation has {found} components, the learner {expected}"
                )
            }
        }
    }
}

impl core::error::Error for Error {}

/// A number as a message shows it: as `{}` does, but in exponent form far from 1, where
/// `{}` writes every digit (`model_forgetting = 1000…000`, 309 digits: a cold test).
struct Short(f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v.is_finite() && v != 0.0 && !(1e-5..1e16).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;

    #[test]
    fn parameters_far_from_1_are_shown_in_exponent_form() {
        let shown = |value| {
            format!(
                "{}",
                Error::InvalidParameter {
                    name: "k",
                    value,
                    expected: "x"
                }
            )
        };
        assert_eq!(shown(1e308), "invalid parameter k = 1e308: expected x");
        assert_eq!(
            shown(-2.5e-300),
            "invalid parameter k = -2.5e-300: expected x"
        );
        assert_eq!(shown(1.5), "invalid parameter k = 1.5: expected x");
        assert_eq!(shown(-400.0), "invalid parameter k = -400: expected x");
        assert_eq!(shown(0.0), "invalid parameter k = 0: expected x");
        assert_eq!(shown(f64::NAN), "invalid parameter k = NaN: expected x");
        assert_eq!(
            shown(f64::NEG_INFINITY),
            "invalid parameter k = -inf: expected x"
        );
    }
}
