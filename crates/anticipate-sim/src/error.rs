//! The error of every parameter check in this crate, and how it is made.

use crate::shown::Shown;
use core::fmt;

/// A parameter is invalid ([`KoalaParams`](crate::KoalaParams)'s, or any other parameter
/// struct's of this crate): names it, its value, and what was expected.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ParamError {
    /// The parameter's name.
    pub name: &'static str,
    /// Its value, as given.
    pub value: String,
    /// What it should have been.
    pub expected: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid {} = {}: expected {}",
            self.name, self.value, self.expected
        )
    }
}

impl core::error::Error for ParamError {}

/// The error of parameter `name`, whose `value` was not what was `expected`.
pub(crate) fn bad(
    name: &'static str,
    value: impl Shown,
    expected: impl Into<String>,
) -> ParamError {
    ParamError {
        name,
        value: value.shown(),
        expected: expected.into(),
    }
}
