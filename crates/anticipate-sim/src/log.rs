//! What the simulators of other scales have in common: a [`Row`] of a log, the
//! [`RewardedState`] that is their ground truth, and the clock and the draws they share.

use rand::{Rng, RngCore};

/// One row of a simulator's log: what `anticipate simulate` writes, one CSV line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row<const N: usize> {
    /// Time of the row in the simulator's unit (seconds, or steps where the model has no
    /// clock): the row index times the step `dt`, continuous across episodes.
    pub t: f64,
    /// The sensation components, in the order of the simulator's `COLUMNS`.
    pub sensation: [f64; N],
    /// The reward of the row.
    pub reward: f64,
    /// Episode index, from 0: +1 at each reset.
    pub episode: u64,
}

/// A region of sensation space where the reward is highest: the box `low`…`high`, one
/// interval per sensation component (a point where `low == high`). The ground truth against
/// which what a learner finds is measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardedState<const N: usize> {
    /// Lower end of each component's interval.
    pub low: [f64; N],
    /// Upper end of each component's interval.
    pub high: [f64; N],
    /// The (noiseless) reward received there.
    pub reward: f64,
}

impl<const N: usize> RewardedState<N> {
    /// The single point `s`, where the reward is `reward`.
    pub fn point(s: [f64; N], reward: f64) -> Self {
        RewardedState {
            low: s,
            high: s,
            reward,
        }
    }

    /// Whether `s` lies in the region (ends included).
    pub fn contains(&self, s: &[f64; N]) -> bool {
        (0..N).all(|i| self.low[i] <= s[i] && s[i] <= self.high[i])
    }

    /// The error of `s` on each component: its distance to that component's interval, 0
    /// inside it. Per component, since components have different units.
    pub fn error(&self, s: &[f64; N]) -> [f64; N] {
        core::array::from_fn(|i| {
            if s[i] < self.low[i] {
                self.low[i] - s[i]
            } else if s[i] > self.high[i] {
                s[i] - self.high[i]
            } else {
                0.0
            }
        })
    }
}

/// The time of row `n` for a step of `dt`: n·dt, computed as n/(1/dt) when 1/dt is a whole
/// number (a rate in hertz), so that the value is the double nearest to the decimal n·dt
/// and prints as written (`0.15`, where 3·0.05 gives `0.15000000000000002`).
pub(crate) fn time_of(n: u64, dt: f64) -> f64 {
    let rate = 1.0 / dt;
    if rate >= 1.0 && rate.fract() == 0.0 {
        n as f64 / rate
    } else {
        n as f64 * dt
    }
}

/// A draw from the uniform distribution on [lo, hi), as numpy's `uniform(low, high)`
/// computes it: lo + (hi − lo)·u.
pub(crate) fn uniform<R: RngCore + ?Sized>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// Whether `v` is a finite number > 0.
pub(crate) fn positive(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// Whether `v` is a finite number ≥ 0.
pub(crate) fn non_negative(v: f64) -> bool {
    v >= 0.0 && v.is_finite()
}

/// A fingerprint of a log, for the simulators' value-stability tests: every bit of every
/// sensation, time and reward, in that order, folded in (rotate by 5, xor).
#[cfg(test)]
pub(crate) fn fingerprint<const N: usize>(rows: impl Iterator<Item = Row<N>>) -> u64 {
    rows.fold(0_u64, |h, r| {
        r.sensation
            .iter()
            .chain([r.t, r.reward].iter())
            .fold(h, |h, v| h.rotate_left(5) ^ v.to_bits())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_prints_as_written() {
        assert_eq!(time_of(3, 0.05), 0.15);
        assert_eq!(time_of(3, 0.05).to_string(), "0.15");
        assert_eq!(time_of(7, 0.02).to_string(), "0.14");
        assert_eq!(time_of(3, 10.0), 30.0);
        assert_eq!(time_of(3, 1.0), 3.0);
        // Neither a rate nor a whole step: n·dt.
        assert_eq!(time_of(3, 0.3), 3.0 * 0.3);
        // Strictly increasing, far out.
        let n = 1_u64 << 40;
        assert!(time_of(n + 1, 0.05) > time_of(n, 0.05));
    }

    #[test]
    fn errors_are_distances_to_the_region() {
        let goal = RewardedState {
            low: [0.45, 0.0],
            high: [0.6, 0.07],
            reward: 100.0,
        };
        assert!(goal.contains(&[0.5, 0.01]));
        assert!(!goal.contains(&[0.4, 0.01]));
        assert_eq!(goal.error(&[0.5, 0.01]), [0.0, 0.0]);
        let e = goal.error(&[0.25, 0.1]);
        assert!(
            (e[0] - 0.2).abs() < 1e-15 && (e[1] - 0.03).abs() < 1e-15,
            "{e:?}"
        );
        let up = RewardedState::point([1.0, 0.0, 0.0], 0.0);
        assert_eq!(up.error(&[0.5, -0.25, 2.0]), [0.5, 0.25, 2.0]);
    }
}
