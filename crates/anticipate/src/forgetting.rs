//! The two forgetting rules, checked once and kept in the learner's precision.

use crate::normalizer::Decay;
use crate::{Error, Float};

/// How a learner partly forgets the past (section 2, "partly forget the past").
///
/// Both rules take γ ∈ (0, 1]; at γ = 1 both are eq. (4)/(5) with no forgetting at all.
/// With a duration `dt` per sample, each sample weighs `dt·e^{k·r}`.
///
/// Which to pick: `Power` is the paper's eq. (6) exactly as printed. Its learning rate decays
/// like t^−γ, so after a few sweeps the mean barely moves and settles between two rewards
/// rather than oscillating between them. `Discount` keeps a constant memory length
/// (1/(1−γ) samples, or τ time units): the mean keeps moving from reward to reward, as the
/// paper describes for its Fig. 10, and what it learns from a continuous signal does not
/// depend on the sampling rate.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Forgetting {
    /// Eq. (6) as written: `r̃_t = r̃_{t−1} + w_t`, `η_t = (w_t / r̃_t)^γ`.
    Power {
        /// γ ∈ (0, 1]; smaller forgets faster.
        gamma: f64,
    },
    /// A leaky normaliser: `r̃_t = γ^dt·r̃_{t−1} + w_t`, `η_t = w_t / r̃_t`.
    Discount {
        /// γ ∈ (0, 1] per unit of time; smaller forgets faster.
        gamma: f64,
    },
}

impl Forgetting {
    /// No forgetting: the exact weighted mean of eq. (4).
    pub const NONE: Forgetting = Forgetting::Power { gamma: 1.0 };

    /// `Discount` with a time constant τ > 0 instead of γ: γ = e^{−1/τ}, so the weight of a
    /// sample falls by e after τ units of time.
    pub fn discount_time_constant(tau: f64) -> Result<Forgetting, Error> {
        if !(tau > 0.0) {
            return Err(Error::InvalidParameter {
                name: "tau",
                value: tau,
                expected: "a time constant > 0",
            });
        }
        Ok(Forgetting::Discount {
            gamma: libm::exp(-1.0 / tau),
        })
    }

    /// γ, whichever the rule.
    pub fn gamma(self) -> f64 {
        match self {
            Forgetting::Power { gamma } | Forgetting::Discount { gamma } => gamma,
        }
    }

    /// The rule's name: `"power"` or `"discount"`, as the command line and its files spell it.
    pub fn name(self) -> &'static str {
        match self {
            Forgetting::Power { .. } => "power",
            Forgetting::Discount { .. } => "discount",
        }
    }

    /// The rule called `name` (see [`Forgetting::name`]) with this γ; `None` for another name.
    /// γ is checked when a learner is built.
    pub fn from_name(name: &str, gamma: f64) -> Option<Forgetting> {
        match name {
            "power" => Some(Forgetting::Power { gamma }),
            "discount" => Some(Forgetting::Discount { gamma }),
            _ => None,
        }
    }

    /// The same rule with another γ.
    pub fn with_gamma(self, gamma: f64) -> Forgetting {
        match self {
            Forgetting::Power { .. } => Forgetting::Power { gamma },
            Forgetting::Discount { .. } => Forgetting::Discount { gamma },
        }
    }

    pub(crate) fn validate<F: Float>(self) -> Result<Rule<F>, Error> {
        let gamma = self.gamma();
        if !(gamma > 0.0 && gamma <= 1.0) {
            return Err(Error::InvalidParameter {
                name: "gamma",
                value: gamma,
                expected: "a number in (0, 1]",
            });
        }
        let g = F::from_f64(gamma);
        // γ so close to 0 that it is 0 in f32 would make every weight vanish.
        if !(g > F::ZERO) {
            return Err(Error::InvalidParameter {
                name: "gamma",
                value: gamma,
                expected: "a number in (0, 1] representable in this precision",
            });
        }
        Ok(match self {
            Forgetting::Power { .. } => Rule::Power { gamma: g },
            Forgetting::Discount { .. } => Rule::Discount {
                gamma: g,
                ln_gamma: g.ln(),
            },
        })
    }
}

/// A validated [`Forgetting`] in the learner's precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Rule<F> {
    Power { gamma: F },
    Discount { gamma: F, ln_gamma: F },
}

/// The last two `dt`s a [`Rule::decay_memo`] saw and their γ^dt, the latest first; `dt = 0`
/// (never a duration) before any.
///
/// Two, because durations differenced from a time column alternate: stamps written with
/// two decimals (0.01 s apart) give 23 distinct differences over 3 M rows of `learn`'s
/// bench file, two at a time, so one entry held for 39 % of the rows and two hold for all
/// but 8 in a million.
///
/// A cache, not part of a learner's value: any two compare equal, so a learner restored
/// from a snapshot (which does not store it) equals the one saved.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct DecayMemo<F> {
    latest: (F, F),
    before: (F, F),
}

impl<F> PartialEq for DecayMemo<F> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl<F: Float> Rule<F> {
    pub(crate) fn forgetting(self) -> Forgetting {
        match self {
            Rule::Power { gamma } => Forgetting::Power {
                gamma: gamma.to_f64(),
            },
            Rule::Discount { gamma, .. } => Forgetting::Discount {
                gamma: gamma.to_f64(),
            },
        }
    }

    /// How the past normaliser decays before a sample of duration `dt`: by γ^dt under
    /// `Discount`, not at all under `Power` (eq. (6) forgets through its exponent γ instead).
    #[inline]
    pub(crate) fn decay(self, dt: F) -> Decay<F> {
        match self {
            Rule::Power { .. } => Decay::NONE,
            Rule::Discount { gamma, ln_gamma } => Decay {
                factor: if dt == F::ONE {
                    gamma
                } else {
                    (dt * ln_gamma).exp()
                },
                ln: dt * ln_gamma,
            },
        }
    }

    /// [`Rule::decay`] through a two-entry memo: a sensor of steady rate gives the same dt
    /// every time (or one of two, from a time column), and then the exp is skipped (the
    /// value is the same bits either way).
    #[inline]
    pub(crate) fn decay_memo(self, dt: F, memo: &mut DecayMemo<F>) -> Decay<F> {
        match self {
            Rule::Discount { ln_gamma, .. } if dt != F::ONE => {
                if dt != memo.latest.0 {
                    let known = if dt == memo.before.0 {
                        memo.before
                    } else {
                        (dt, self.decay(dt).factor)
                    };
                    memo.before = memo.latest;
                    memo.latest = known;
                }
                Decay {
                    factor: memo.latest.1,
                    ln: dt * ln_gamma,
                }
            }
            _ => self.decay(dt),
        }
    }

    /// The learning rate from the raw ratio `w_t / r̃_t`: eq. (6) raises it to γ.
    #[inline]
    pub(crate) fn rate(self, ratio: F) -> F {
        match self {
            Rule::Power { gamma } if gamma != F::ONE => (gamma * ratio.ln()).exp(),
            _ => ratio,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memo answers what `decay` computes, bit for bit, whatever the order of the
    /// durations: repeated, alternating between two, cycling through three, and new.
    #[test]
    fn the_memo_gives_the_decay_it_stands_for() {
        let rule = Forgetting::Discount { gamma: 0.9 }
            .validate::<f64>()
            .unwrap();
        let (a, b, c) = (0.01, 0.010000000000000009, 0.009999999999990905);
        let order = [
            a, a, b, a, b, b, c, a, b, c, c, 1.0, a, 2.5, 1e-300, 1e300, b, a,
        ];
        let mut memo = DecayMemo::default();
        for (i, &dt) in order.iter().chain(order.iter().rev()).enumerate() {
            let (memo_d, plain) = (rule.decay_memo(dt, &mut memo), rule.decay(dt));
            assert_eq!(
                memo_d.factor.to_bits(),
                plain.factor.to_bits(),
                "step {i}, dt {dt}"
            );
            assert_eq!(memo_d.ln.to_bits(), plain.ln.to_bits(), "step {i}, dt {dt}");
        }
        // Power forgets through its exponent: nothing decays, memo or not.
        let power = Forgetting::Power { gamma: 0.9 }.validate::<f64>().unwrap();
        assert_eq!(power.decay_memo(0.5, &mut memo), Decay::NONE);
    }
}
