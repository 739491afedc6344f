//! The six sensations an [`Anticipator`](crate::Anticipator) learns, as one list.

use core::fmt;
use core::str::FromStr;

/// One of the six sensations an [`Anticipator`](crate::Anticipator) learns: the desired and
/// avoided sensations (eq. (6)) and the extremes each reaches (eq. (7)). Read one with
/// [`Anticipator::get`](crate::Anticipator::get).
///
/// Its [`name`](Output::name) is the name the command line and its files use; [`Display`]
/// writes it and [`FromStr`] reads it back.
///
/// ```
/// use anticipate::Output;
/// assert_eq!(Output::DesiredMax.name(), "desired_max");
/// assert_eq!("avoided_min".parse(), Ok(Output::AvoidedMin));
/// assert_eq!(Output::ALL.map(|o| o.to_string()).join(","),
///            "desired,avoided,desired_max,desired_min,avoided_max,avoided_min");
/// ```
///
/// [`Display`]: fmt::Display
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Output {
    /// The desired sensation `S̄^{k,γ}`.
    Desired,
    /// The avoided sensation `S̄^{−k,γ}`.
    Avoided,
    /// The largest value the desired sensation reached, `Ŝ^{k,γ,l}`.
    DesiredMax,
    /// The smallest value the desired sensation reached, `Ŝ^{k,γ,−l}`.
    DesiredMin,
    /// The largest value the avoided sensation reached, `Ŝ^{−k,γ,l}`.
    AvoidedMax,
    /// The smallest value the avoided sensation reached, `Ŝ^{−k,γ,−l}`.
    AvoidedMin,
}

impl Output {
    /// All six, in the order of [`Anticipator::outputs`](crate::Anticipator::outputs) and
    /// [`OUTPUTS`](crate::OUTPUTS).
    pub const ALL: [Output; 6] = [
        Output::Desired,
        Output::Avoided,
        Output::DesiredMax,
        Output::DesiredMin,
        Output::AvoidedMax,
        Output::AvoidedMin,
    ];

    /// The name the command line and its files use: `desired`, `avoided`, `desired_max`,
    /// `desired_min`, `avoided_max`, `avoided_min`.
    pub const fn name(self) -> &'static str {
        match self {
            Output::Desired => "desired",
            Output::Avoided => "avoided",
            Output::DesiredMax => "desired_max",
            Output::DesiredMin => "desired_min",
            Output::AvoidedMax => "avoided_max",
            Output::AvoidedMin => "avoided_min",
        }
    }
}

impl fmt::Display for Output {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Output {
    type Err = UnknownOutput;

    /// The output of that [`name`](Output::name), exactly (case matters).
    fn from_str(s: &str) -> Result<Output, UnknownOutput> {
        Output::ALL
            .into_iter()
            .find(|o| o.name() == s)
            .ok_or(UnknownOutput)
    }
}

/// A name that is not one of the six [`Output`] names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct UnknownOutput;

impl fmt::Display for UnknownOutput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("unknown output: expected one of ")?;
        for (i, o) in Output::ALL.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(o.name())?;
        }
        Ok(())
    }
}

impl core::error::Error for UnknownOutput {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_reads_back_and_nothing_else_does() {
        for o in Output::ALL {
            assert_eq!(o.name().parse(), Ok(o));
        }
        for bad in ["", "Desired", "desired ", "max", "desired-max"] {
            assert_eq!(bad.parse::<Output>(), Err(UnknownOutput), "{bad:?}");
        }
    }

    /// The names are an interface (CSV columns, JSON keys): pinned.
    #[test]
    fn outputs_const_is_the_names_of_all() {
        assert_eq!(
            crate::OUTPUTS,
            [
                "desired",
                "avoided",
                "desired_max",
                "desired_min",
                "avoided_max",
                "avoided_min"
            ]
        );
        assert_eq!(crate::OUTPUTS, Output::ALL.map(Output::name));
    }

    #[test]
    fn all_lists_each_variant_once() {
        for (i, a) in Output::ALL.iter().enumerate() {
            for b in &Output::ALL[i + 1..] {
                assert_ne!(a, b);
                assert_ne!(a.name(), b.name());
            }
        }
    }
}
