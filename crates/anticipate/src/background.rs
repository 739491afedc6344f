//! The background reward of the many-rewards learner: the level its peaks and troughs are
//! measured against.
//!
//! Where the middle half of the smoothed reward's values lie within one prominence (its
//! interquartile range at most `prominence`: a plateau, as the paper's corridor between its
//! boxes, an arena with a few bumps, a cost of −1 per step with goals at 0), the background
//! is that plateau: the median of the smoothed reward (P², [`Quantile`]). Where bumps cover
//! the time instead (seven rewards of width 20 along a corridor of 500), the median sits
//! among them (0.32–0.53 on the comparison's corridor of seven, seeds 1–10) and the lowest
//! (0.3) stand out from nothing, while the reward is below 0.12–0.19 a tenth of the time,
//! between the bumps: the background is then a low quantile (`background`, default 0.1),
//! raised by what noise alone would lower it by. Where punishments cover the time, the
//! mirror: the high quantile (1 − `background`), lowered by the same. Which of the two: the
//! bumps make the longer tail, the background the shorter; rewards are taken to be the
//! bumps unless the median is less than half as far from the high quantile as from the low
//! one. (Seven tall rewards that fill a corridor leave a distribution much like six dips
//! below a plateau: nearly as far from both quantiles, 0.31 and 0.27 from them on the
//! comparison's seed 12; the equal-distance rule read its dips as the punishments and found
//! 38 of seeds 11–50, this one 40.)
//! Why not the low quantile always: punishments that take more than a tenth of the time
//! pull it into them, and the plateau around would stand out from it as a reward.
//!
//! A learner whose owner chooses where it samples (an agent at its goal) can hold the
//! background ([`Background::hold`]): the samples it chose then do not move it.
//!
//! A limit, measured: the low quantile is that of the *smoothed* reward, whose dips the
//! smoothing fills when a bump takes few samples. Seven bumps of width 20 (heights 0.31 to
//! 1, 75 apart) swept at 2.5 a step are all found; at 5 a step (4 samples per width) the
//! smoothed dips rise to 0.21, the 0.31 bumps' smoothed peaks reach only 0.28, and those
//! two are missed (5 of 7; the Python test `test_the_background_share_is_a_parameter_of_many_rewards_and_the_agent`
//! states the case).
//!
//! Why the correction: with reward noise, a low quantile of the
//! smoothed reward lies `z·σ_m` below its median (z = Φ⁻¹(1 − q), σ_m the smoothed noise's
//! standard deviation), so peaks of noise would stand out from it; adding `z·σ_m` back
//! gives the median on pure noise, as before, and the low quantile on clean bumps.
//!
//! The noise is measured by the median absolute second difference of the raw reward, a
//! robust estimate that a smooth profile barely moves (for white noise of deviation σ,
//! Δ²r ~ N(0, 6σ²), whose median absolute value is 0.6745·√6·σ = 1.652σ; cf. the MAD
//! noise estimate of Donoho & Johnstone 1994, "Ideal spatial adaptation by wavelet
//! shrinkage", Biometrika 81(3), on the finest-scale differences). The smoothing by the
//! leaky mean of γ_s (one sample per unit of time) divides the deviation by
//! √((1 + γ_s)/(1 − γ_s)).

use crate::quantile::Quantile;

/// The median |Δ²r| of white noise of unit deviation: Φ⁻¹(3/4)·√6.
const MEDIAN_ABS_SECOND_DIFFERENCE: f64 = 0.674_489_750_196_081_7 * 2.449_489_742_783_178;

/// The background of a stream of smoothed rewards (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Background {
    /// The `q`-quantile of the smoothed reward.
    level: Quantile,
    /// Its `1 − q`-quantile.
    upper: Quantile,
    /// Its median (with its quartiles).
    middle: Quantile,
    /// The interquartile range at or below which the median is a plateau: the prominence.
    plateau: f64,
    /// The median of |Δ²r| of the raw reward.
    curvature: Quantile,
    /// The last two raw rewards (most recent first), once seen.
    last: [f64; 2],
    /// Φ⁻¹(1 − q) times the smoothing's noise reduction √((1 − γ_s)/(1 + γ_s)).
    scale: f64,
}

impl Background {
    /// The background at the share `q` of the samples, for smoothed rewards of leaky
    /// memory `smoothing`, plateaus within `prominence` (all checked by the parameters).
    pub(crate) fn new(q: f64, smoothing: f64, prominence: f64) -> Background {
        let reduction = libm::sqrt((1.0 - smoothing) / (1.0 + smoothing));
        Background {
            level: Quantile::new(q),
            upper: Quantile::new(1.0 - q),
            middle: Quantile::new(0.5),
            plateau: prominence,
            curvature: Quantile::new(0.5),
            last: [0.0; 2],
            scale: normal_quantile(1.0 - q) * reduction / MEDIAN_ABS_SECOND_DIFFERENCE,
        }
    }

    /// Takes the raw reward and the smoothed one of the same sample.
    pub(crate) fn push(&mut self, raw: f64, smoothed: f64) {
        let n = self.level.count();
        if n >= 2 {
            let mut second = raw - 2.0 * self.last[0] + self.last[1];
            if !second.is_finite() {
                // Rewards near ±f64::MAX: from quarters, saturated (the same bits otherwise).
                second = ((raw / 4.0 - self.last[0] / 2.0 + self.last[1] / 4.0) * 4.0)
                    .clamp(-f64::MAX, f64::MAX);
            }
            self.curvature.push(libm::fabs(second));
        }
        self.last = [raw, self.last[0]];
        self.level.push(smoothed);
        self.upper.push(smoothed);
        self.middle.push(smoothed);
    }

    /// Takes the raw reward of a sample that is not to move the background: only the noise
    /// estimate's memory of the last two rewards follows it.
    pub(crate) fn hold(&mut self, raw: f64) {
        self.last = [raw, self.last[0]];
    }

    /// The background: the median on a plateau, else the low quantile plus what noise
    /// alone lowers it by, or the high one less that, whichever is nearer the median.
    pub(crate) fn value(&self) -> f64 {
        let (low, high) = self.middle.flanks();
        if high - low <= self.plateau {
            return self.middle.value();
        }
        let noise = if self.curvature.count() == 0 {
            0.0
        } else {
            self.curvature.value()
        };
        let median = self.middle.value();
        let low = self.level.value() + self.scale * noise;
        let high = self.upper.value() - self.scale * noise;
        // Rewards are the bumps unless the punishments clearly are: the high side only where
        // the median is less than half as far from it as from the low side.
        let v = if median - low <= 2.0 * (high - median) {
            low
        } else {
            high
        };
        if v.is_finite() {
            v
        } else {
            // The correction overflowed (rewards near ±f64::MAX): the smoothed rewards' range.
            let seen = self.middle.heights();
            match (seen.first(), seen.last()) {
                (Some(&lo), Some(&hi)) if v > 0.0 => hi.max(lo),
                (Some(&lo), Some(_)) if v < 0.0 => lo,
                _ => median,
            }
        }
    }

    /// Which quantile.
    #[cfg(feature = "serde")]
    pub(crate) fn share(&self) -> f64 {
        self.level.p()
    }

    /// Samples taken.
    #[cfg(feature = "serde")]
    pub(crate) fn count(&self) -> u64 {
        self.level.count()
    }

    /// Whether pushes of finite values, with these parameters, could have made it.
    #[cfg(feature = "serde")]
    pub(crate) fn is_consistent(&self, q: f64, smoothing: f64, prominence: f64) -> bool {
        let n = self.level.count();
        self.level.p() == q
            && self.level.is_consistent()
            && self.upper.p() == 1.0 - q
            && self.upper.count() == n
            && self.upper.is_consistent()
            && self.middle.p() == 0.5
            && self.middle.count() == n
            && self.middle.is_consistent()
            && self.plateau == prominence
            && self.curvature.p() == 0.5
            && self.curvature.is_consistent()
            && self.curvature.count() == n.saturating_sub(2)
            && self.last.iter().all(|v| v.is_finite())
            && self.scale == Background::new(q, smoothing, prominence).scale
    }
}

/// Φ⁻¹(p) for p in (0, 1), by bisection on Φ(x) = (1 + erf(x/√2))/2: to f64's precision,
/// once per learner built.
fn normal_quantile(p: f64) -> f64 {
    let (mut lo, mut hi) = (-40.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if 0.5 * (1.0 + libm::erf(mid / core::f64::consts::SQRT_2)) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::{normal_quantile, Background};

    #[test]
    fn normal_quantiles_are_the_tables() {
        // Φ⁻¹ from the standard tables.
        for (p, z) in [(0.5, 0.0), (0.9, 1.281_551_565_5), (0.975, 1.959_963_984_5)] {
            assert!((normal_quantile(p) - z).abs() < 1e-9, "{p}");
        }
    }

    /// A deterministic normal sample (Box–Muller on a linear congruential stream).
    struct Normal(u64);

    impl Normal {
        fn uniform(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }

        fn next(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            libm::sqrt(-2.0 * libm::log(u)) * libm::cos(2.0 * core::f64::consts::PI * v)
        }
    }

    #[test]
    fn on_pure_noise_it_is_the_median() {
        // Noise of deviation 0.05 smoothed by γ_s = 0.7: the 10 % quantile alone would be
        // 1.28·σ_m below the median (0); corrected, it is within a tenth of σ_m of it.
        let (gamma, sigma) = (0.7, 0.05);
        let sigma_m = sigma * libm::sqrt((1.0 - gamma) / (1.0 + gamma));
        // A prominence of 0 makes no plateau: the quantile and its correction are tested.
        let mut b = Background::new(0.1, gamma, 0.0);
        let mut noise = Normal(7);
        let mut smoothed = (0.0, 0.0);
        for _ in 0..50_000 {
            let r = sigma * noise.next();
            smoothed = (gamma * smoothed.0 + r, gamma * smoothed.1 + 1.0);
            b.push(r, smoothed.0 / smoothed.1);
        }
        assert!(b.level.value() < -1.1 * sigma_m, "{}", b.level.value());
        assert!(
            b.value().abs() < 0.1 * sigma_m,
            "{} vs σ_m {sigma_m}",
            b.value()
        );
        // (What a snapshot checks, so only with `serde`.)
        #[cfg(feature = "serde")]
        assert!(b.is_consistent(0.1, gamma, 0.0));
        // At the default prominence, noise of this size is a plateau: the median.
        let mut p = Background::new(0.1, gamma, 0.1);
        let mut noise = Normal(7);
        for _ in 0..1000 {
            let r = sigma * noise.next();
            p.push(r, r);
        }
        assert_eq!(p.value(), p.middle.value());
    }

    #[test]
    fn on_a_smooth_profile_it_is_the_quantile() {
        // A slow sine, no noise: the correction is a small share of the quantile's level.
        let mut b = Background::new(0.1, 0.7, 0.1);
        for t in 0..10_000 {
            let r = libm::sin(t as f64 / 20.0);
            b.push(r, r);
        }
        // The 10 % quantile of a sine is −cos(π/10)·… = sin(−0.4π) = −0.951.
        assert!(
            (b.level.value() + 0.951).abs() < 0.01,
            "{}",
            b.level.value()
        );
        // Symmetric: the 90 % quantile is as near the median; either is the background, and
        // the noise correction moves it by less than 0.01.
        assert!((b.value().abs() - 0.951).abs() < 0.01, "{}", b.value());
    }
}

#[cfg(test)]
mod plateau {
    use super::Background;

    #[test]
    fn a_punishment_that_takes_a_fifth_of_the_time_leaves_the_plateau_the_background() {
        // 20 % of the samples at −0.8, the rest at 0: the 10 % quantile is −0.8, the
        // background 0.
        let mut b = Background::new(0.1, 0.7, 0.1);
        for t in 0..1000 {
            let r = if t % 5 == 0 { -0.8 } else { 0.0 };
            b.push(r, r);
        }
        assert!((b.level.value() + 0.8).abs() < 1e-3, "{}", b.level.value());
        assert_eq!(b.value(), 0.0);
    }

    #[test]
    fn punishments_that_take_a_third_of_the_time_leave_the_plateau_the_background() {
        // No plateau by the quartiles (a third of the samples at −0.8, a tenth at −0.3, in
        // long stretches: no noise), so the nearer of the two quantiles to the median: the
        // high one, 0.
        let level = |t: u32, sign: f64| match t % 600 {
            0..200 => 0.8 * sign,
            200..260 => 0.3 * sign,
            _ => 0.0,
        };
        let mut b = Background::new(0.1, 0.7, 0.1);
        for t in 0..6000 {
            let r = level(t, -1.0);
            b.push(r, r);
        }
        assert!(b.middle.flanks().1 - b.middle.flanks().0 > 0.1);
        assert!(b.value().abs() < 1e-3, "{}", b.value());
        // And the mirror, rewards a third of the time: the low one, 0.
        let mut b = Background::new(0.1, 0.7, 0.1);
        for t in 0..6000 {
            let r = level(t, 1.0);
            b.push(r, r);
        }
        assert!(b.value().abs() < 1e-3, "{}", b.value());
    }
}
