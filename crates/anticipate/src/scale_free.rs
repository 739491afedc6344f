//! Parameters in units of the data's spread, so that one set means the same on any data.

use crate::{check, Anticipator, Error, Float, Forgetting, Params};

/// The paper's k and l in units of the data's spread: `k = k_range / Δr` and, for each
/// sensation column j, `l_j = l_range / ΔS_j`, where Δr is the spread of the reward and ΔS_j
/// that of column j (their ranges, max − min, in the command line: `docs/parameters.md`).
///
/// What the weights see is then unchanged by any rescaling of a column or of the reward:
/// `k·r = k_range·(r/Δr)` and `l_j·S̄_j = l_range·(S̄_j/ΔS_j)`. The defaults are the paper's own
/// parameters in these units: k = 400 on its rewards of height 1 (k·Δr = 400) and l = 0.1
/// on its 0–500 distance sensor (l·ΔS = 50); γ = 0.9, `Discount`.
///
/// ```
/// use anticipate::ScaleFree;
/// let robot = ScaleFree::new().params(1.0, 500.0)?;           // the paper's units
/// assert_eq!((robot.k, robot.l), (400.0, 0.1));
/// let small = ScaleFree::new().params(0.01, 2.0)?;            // rewards of 1e-2, S of order 1
/// assert_eq!((small.k, small.l), (40000.0, 25.0));
/// # Ok::<(), anticipate::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ScaleFree {
    /// k·Δr > 0 (+∞ allowed): how many e-folds the best reward outweighs the worst by.
    pub k_range: f64,
    /// l·ΔS > 0 (+∞ allowed), the same for every column.
    pub l_range: f64,
    /// The forgetting rule of both means.
    pub forgetting: Forgetting,
}

impl Default for ScaleFree {
    fn default() -> Self {
        ScaleFree {
            k_range: 400.0,
            l_range: 50.0,
            forgetting: Params::new().forgetting,
        }
    }
}

impl ScaleFree {
    /// The defaults: the paper's parameters in units of its ranges.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets k·Δr.
    pub fn k_range(mut self, k_range: f64) -> Self {
        self.k_range = k_range;
        self
    }

    /// Sets l·ΔS.
    pub fn l_range(mut self, l_range: f64) -> Self {
        self.l_range = l_range;
        self
    }

    /// Sets the forgetting rule.
    pub fn forgetting(mut self, forgetting: Forgetting) -> Self {
        self.forgetting = forgetting;
        self
    }

    /// k for a reward of spread `reward_range`: `k_range / reward_range`.
    ///
    /// Errors: `k_range` not > 0, a spread not > 0 and finite, or a quotient that underflows
    /// to 0 (k = +∞, from `k_range` = ∞ or an overflow, is the paper's eq. (1) and allowed).
    pub fn k(self, reward_range: f64) -> Result<f64, Error> {
        check::positive_scale::<f64>("k_range", self.k_range)?;
        let k = self.k_range / spread("reward_range", reward_range)?;
        if k > 0.0 {
            Ok(k)
        } else {
            Err(Error::InvalidParameter {
                name: "k_range",
                value: self.k_range,
                expected: "a k·spread that leaves k > 0 for this spread (it underflows to 0)",
            })
        }
    }

    /// l for a column of spread `range`: `l_range / range`.
    ///
    /// Errors: `l_range` not > 0 and finite (one l per column is stored as a number; the exact
    /// extremes of l = ∞ are [`Params::l`]'s), a spread not > 0 and finite, or a quotient that
    /// is not finite and > 0.
    pub fn l(self, range: f64) -> Result<f64, Error> {
        check::positive_scale::<f64>("l_range", self.l_range)?;
        let l = self.l_range / spread("range", range)?;
        if l > 0.0 && l.is_finite() {
            Ok(l)
        } else {
            Err(Error::InvalidParameter {
                name: "l_range",
                value: self.l_range,
                expected: "an l·range that gives a finite l > 0 for this range (l = ∞ is --l inf, without scale-free)",
            })
        }
    }

    /// The absolute [`Params`] for a reward of spread `reward_range` and sensations of one
    /// spread `range` (every column alike); errors name the parameter or spread.
    pub fn params(self, reward_range: f64, range: f64) -> Result<Params, Error> {
        Params::new()
            .k(self.k(reward_range)?)
            .l(self.l(range)?)
            .forgetting(self.forgetting)
            .validate()
    }

    /// A learner for a reward of spread `reward_range` and columns of spreads `ranges`
    /// (one per component of `storage`): k from the reward's, one l per column from each
    /// column's ([`Params::build_per_column`]). [`Params::l`] records the l of column 0.
    pub fn build<F: Float, V>(
        self,
        reward_range: f64,
        ranges: &[f64],
        storage: V,
    ) -> Result<Anticipator<F, V>, Error>
    where
        V: AsRef<[F]> + AsMut<[F]> + Clone,
    {
        let dim = storage.as_ref().len();
        if ranges.len() != dim {
            return Err(Error::DimensionMismatch {
                expected: dim,
                found: ranges.len(),
            });
        }
        for &range in ranges {
            self.l(range)?;
        }
        let l_range = self.l_range;
        let first = ranges.first().map_or(l_range, |&r| l_range / r);
        let params = Params::new()
            .k(self.k(reward_range)?)
            .l(first)
            .forgetting(self.forgetting);
        // The ranges are checked: each l is l_range / range, with no allocation.
        params.build_columns(storage, ranges.iter().map(|&r| l_range / r), dim)
    }
}

/// A spread, checked: finite and > 0.
fn spread(name: &'static str, value: f64) -> Result<f64, Error> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: "a spread > 0 and finite (a column or reward that varies)",
        })
    }
}
