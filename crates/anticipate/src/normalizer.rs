//! The online log-normaliser shared by every learner, and the convex update of a mean.
//!
//! A normaliser stands for `r̃ = Σ_i decay_i · dt_i · e^{scale·key_i}`, which overflows as
//! soon as `scale·key` passes ~709 (f64) or ~88 (f32). It is kept as a pair
//! `(lead, mass)` with `ln r̃ = scale·lead + ln(mass)`: `lead` is a key (usually the heaviest
//! one seen), `mass` a bounded mantissa. A new sample heavier than the lead re-anchors the
//! pair at it, the "online normalizer" of Milakov & Gimelshein (2018),
//! <https://arxiv.org/abs/1805.02867>. So each step costs one `exp` and never forms
//! `e^{scale·key}` itself, yet it is exact: no term is dropped, only rescaled.

use crate::float::{exp_or_zero, neg_abs, pair_exp_or_zero};
use crate::Float;

/// How much the past normaliser keeps before a sample: the factor `γ^dt` of the `Discount`
/// rule (1 for `Power`, and for eq. (7), which forgets nothing), with its logarithm for the
/// rare log-domain step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Decay<F> {
    /// γ^dt.
    pub(crate) factor: F,
    /// ln(γ^dt) = dt·ln γ.
    pub(crate) ln: F,
}

impl<F: Float> Decay<F> {
    /// Keeps the whole past: eqs. (4), (6) and (7).
    pub(crate) const NONE: Decay<F> = Decay {
        factor: F::ONE,
        ln: F::ZERO,
    };
}

/// `r̃ = Σ_i decay_i · dt_i · e^{scale·key_i}`, kept as `ln r̃ = scale·lead + ln(mass)`.
///
/// The scale is not stored: the memories of eq. (7) share one scale over many components.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Normalizer<F> {
    /// A key: the heaviest seen, or one the mass was re-anchored at.
    pub(crate) lead: F,
    /// The bounded mantissa; `r̃ = e^{scale·lead}·mass`.
    pub(crate) mass: F,
}

impl<F: Float> Normalizer<F> {
    /// Starts at the first sample: `r̃_0 = dt·e^{scale·key}`, so `η_0 = 1`.
    #[inline]
    pub(crate) fn start(&mut self, scale: F, key: F, dt: F) {
        self.lead = key;
        self.mass = dt;
        if !(dt >= F::MASS_MIN && dt <= F::MASS_MAX) {
            self.rebalance(scale);
        }
    }

    /// Adds one sample of key `key` and duration `dt` after decaying the past by `decay`,
    /// and returns the ratio `w_t / r̃_t ∈ [0, 1]` of eqs. (4)–(5) (`η_t` before eq. (6)'s
    /// power γ).
    #[inline]
    pub(crate) fn push(&mut self, scale: F, key: F, dt: F, decay: Decay<F>) -> F {
        let d = self.offset(scale, key);
        self.push_with(scale, key, dt, decay, d, exp_or_zero(neg_abs(d)))
    }

    /// `d = scale·(key − lead)`, the log-weight of a sample relative to the lead.
    #[inline]
    pub(crate) fn offset(&self, scale: F, key: F) -> F {
        // ∞·0 would be NaN: a key equal to the lead weighs the same, whatever the scale.
        if key == self.lead || scale == F::ZERO {
            F::ZERO
        } else {
            scale * (key - self.lead)
        }
    }

    /// [`Normalizer::push`] of a sample whose offset [`Normalizer::offset`] is `d`, given
    /// `e = e^{−|d|}` (what `exp_or_zero(neg_abs(d))` returns, or a value within rounding of
    /// it: see [`push_pair`]).
    #[inline]
    pub(crate) fn push_with(&mut self, scale: F, key: F, dt: F, decay: Decay<F>, d: F, e: F) -> F {
        let old = *self;
        let kept = old.mass * decay.factor;
        let w;
        if d > F::ZERO {
            // Heavier than the lead: re-anchor there; the past is rescaled by e^{−d}.
            w = dt;
            self.mass = kept * e + dt;
            self.lead = key;
        } else {
            w = dt * e;
            self.mass = kept + w;
        }
        if !(self.mass >= F::MASS_MIN && self.mass <= F::MASS_MAX) {
            return if scale.is_finite() && scale != F::ZERO {
                let log_w = dt.ln() + d;
                let log_kept = old.mass.ln() + decay.ln;
                self.push_log(old.lead, scale, key, dt, log_w, log_kept)
            } else {
                self.saturate(w)
            };
        }
        // The mass is within its bounds here, so > 0: a sample that weighs nothing next to
        // the past (w = 0: d = −∞, or underflow) has ratio 0 without a test.
        w / self.mass
    }

    /// The step when the mass left its bounds, redone in the log domain from the lead
    /// before it (`old_lead`), the sample's `log_w = ln(dt) + scale·(key − old_lead)` and the
    /// past's `log_kept = ln(old mass·γ^dt)`; then re-anchored so that the mass is 1 again.
    /// Rare: only after long decay or extreme durations.
    #[cold]
    fn push_log(&mut self, old_lead: F, scale: F, key: F, dt: F, log_w: F, log_kept: F) -> F {
        let (hi, lo) = if log_w > log_kept {
            (log_w, log_kept)
        } else {
            (log_kept, log_w)
        };
        if hi == F::NEG_INFINITY {
            // Both terms vanish next to the old lead: the past decayed beyond any precision.
            self.start(scale, key, dt);
            return F::ONE;
        }
        let log_total = hi + (lo - hi).exp().ln_1p();
        let new_lead = old_lead + log_total / scale;
        if !new_lead.is_finite() {
            self.start(scale, key, dt);
            return F::ONE;
        }
        self.lead = new_lead;
        self.mass = F::ONE;
        (log_w - log_total).exp()
    }

    /// The step when the mass left its bounds at a scale of 0 or ±∞, where shifting the lead
    /// cannot rescale the normaliser: the ratio `w / mass` is still right, only the mass is
    /// clamped to stay finite (it then stands for Σ dt past `MASS_MAX`).
    #[cold]
    fn saturate(&mut self, w: F) -> F {
        if self.mass > F::MASS_MAX {
            self.mass = F::MASS_MAX;
        }
        if w == F::ZERO || self.mass == F::ZERO {
            F::ZERO
        } else {
            w / self.mass
        }
    }

    /// Moves the lead so that the mass is 1, keeping `scale·lead + ln(mass)`.
    #[inline]
    fn rebalance(&mut self, scale: F) {
        if scale.is_finite() && scale != F::ZERO {
            let shifted = self.lead + self.mass.ln() / scale;
            if shifted.is_finite() {
                self.lead = shifted;
                self.mass = F::ONE;
            }
        }
    }
}

/// [`Normalizer::push`] of many normalisers in a loop the compiler vectorises (a
/// [`Spectrum`](crate::Spectrum)'s k, eq. (7)'s components): without a branch, and with
/// `Tuning::lane_weight`. Returns the new `(lead, mass)`, the ratio, and whether the mass
/// stayed within its bounds; where it did not, the caller redoes the push from the old
/// state with [`Normalizer::push_lane_slow`] (rare: long decay, extreme durations).
#[inline(always)]
pub(crate) fn push_lane<F: Float>(
    lead: F,
    mass: F,
    scale: F,
    key: F,
    dt: F,
    decay: F,
) -> (F, F, F, bool) {
    let d = offset_lane(lead, scale, key);
    push_lane_with(lead, mass, key, dt, decay, d, d.lane_weight())
}

/// [`Normalizer::offset`] without a branch: `scale·(key − lead)`, 0 where that is ∞·0 (the
/// key is the lead, which weighs the same whatever the scale).
#[inline(always)]
pub(crate) fn offset_lane<F: Float>(lead: F, scale: F, key: F) -> F {
    let d = scale * (key - lead);
    if d.is_nan() {
        F::ZERO
    } else {
        d
    }
}

/// [`push_lane`] of a sample whose offset [`offset_lane`] is `d`, given `e = e^{−|d|}` (or
/// a value within rounding of it: see `ExtremumMemory::update_pair_lanes`).
#[inline(always)]
pub(crate) fn push_lane_with<F: Float>(
    lead: F,
    mass: F,
    key: F,
    dt: F,
    decay: F,
    d: F,
    e: F,
) -> (F, F, F, bool) {
    // As `push_with`, every case computed and then chosen.
    let kept = mass * decay;
    let up = d > F::ZERO;
    let w = if up { dt } else { dt * e };
    let new_mass = if up { kept * e + dt } else { kept + w };
    let new_lead = if up { key } else { lead };
    let usual = (new_mass >= F::MASS_MIN) & (new_mass <= F::MASS_MAX);
    (new_lead, new_mass, w / new_mass, usual)
}

impl<F: Float> Normalizer<F> {
    /// [`push_lane`] where the mass left its bounds: [`Normalizer::push`] with the weight
    /// from `Tuning::lane_weight`, so that where `push_lane` is usual this computes its bits.
    #[cold]
    pub(crate) fn push_lane_slow(&mut self, scale: F, key: F, dt: F, decay: Decay<F>) -> F {
        let d = self.offset(scale, key);
        self.push_with(scale, key, dt, decay, d, d.lane_weight())
    }
}

/// Pushes one key into a pair of normalisers of opposite scales, `hi` at `scale` and `lo` at
/// `−scale`: the desired and avoided means (k and −k, eq. (6)), the maxima and minima of
/// eq. (7) (l and −l). Returns the ratio of each, as [`Normalizer::push`] does.
///
/// Their offsets add up to a constant of the leads, `d_hi + d_lo = −Δ` with
/// `Δ = scale·(lead_hi − lead_lo)`, so the usual case (the key between the leads, or above
/// both) needs one exp, not two: `e^{d_lo} = e^{−Δ}/e^{d_hi}`, or `e^{−Δ}·e^{−d_hi}` when
/// `hi` re-anchors. `factor` caches `e^{−Δ}` (NaN: not known for these leads; ∞: Δ out of
/// range) and is reset when a lead moves. Only where every term is in the normal range
/// (`|d_hi|, |Δ|, |d_lo| ≤ F::SHARED_EXP_RANGE`): against libm's `e^{d_lo}` the
/// difference is then within ~2ε·(|Δ| + |d_hi| + |d_lo|) (the rounding of the arguments,
/// through exp's condition number |x|) and a few ulps. Every exp of a pair is
/// `Tuning::pair_exp`: in f64 the crate's own (`fast_exp`, within 1 ulp of libm's, without
/// its division and call), libm's in f32, where nothing is shared.
#[inline(always)]
pub(crate) fn push_pair<F: Float>(
    hi: &mut Normalizer<F>,
    lo: &mut Normalizer<F>,
    scale: F,
    key: F,
    dt: F,
    decay: Decay<F>,
    factor: &mut F,
) -> (F, F) {
    let d_hi = hi.offset(scale, key);
    let d_lo = lo.offset(-scale, key);
    let e_hi = pair_exp_or_zero(neg_abs(d_hi));
    let range = F::SHARED_EXP_RANGE;
    let shared = d_lo < F::ZERO && d_lo >= -range && d_hi >= -range && d_hi <= range && {
        if factor.is_nan() {
            let delta = scale * (hi.lead - lo.lead);
            *factor = if delta >= -range && delta <= range {
                (-delta).pair_exp()
            } else {
                F::INFINITY
            };
        }
        factor.is_finite()
    };
    let e_lo = if !shared {
        pair_exp_or_zero(neg_abs(d_lo))
    } else if d_hi > F::ZERO {
        *factor * e_hi
    } else {
        *factor / e_hi
    };
    let leads = (hi.lead, lo.lead);
    let ratios = (
        hi.push_with(scale, key, dt, decay, d_hi, e_hi),
        lo.push_with(-scale, key, dt, decay, d_lo, e_lo),
    );
    if (hi.lead, lo.lead) != leads {
        *factor = F::NAN;
    }
    ratios
}

/// The caches of [`push_pair`] for the pairs of an [`Anticipator`](crate::Anticipator): its
/// two means, and per component the extremes of each. A cache, not part of a learner's
/// value: any two compare equal, and a snapshot does not store them (each factor is a
/// function of the leads, recomputed when unknown, so a restored learner continues with
/// the same bits).
#[derive(Clone, Debug)]
pub(crate) struct PairFactors<F, V> {
    pub(crate) means: F,
    pub(crate) desired: V,
    pub(crate) avoided: V,
}

impl<F: Float, V: AsMut<[F]> + Clone> PairFactors<F, V> {
    /// All unknown, in storage like `like`.
    pub(crate) fn unknown(like: &V) -> Self {
        let mut desired = like.clone();
        desired.as_mut().fill(F::NAN);
        PairFactors {
            means: F::NAN,
            avoided: desired.clone(),
            desired,
        }
    }
}

impl<F, V> PartialEq for PairFactors<F, V> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The concentration `Σ a_i²` of a mean after the update `mean ← (1 − η)·mean + η·x`: every
/// past coefficient is scaled by 1 − η and the new one is η. Kish (1965), *Survey Sampling*,
/// §11.7: the effective sample size of weights a_i is (Σ a_i)² / Σ a_i², here 1 / Σ a_i².
#[inline]
pub(crate) fn concentrate<F: Float>(concentration: F, eta: F) -> F {
    if eta == F::ONE {
        return F::ONE;
    }
    // A rate that changes nothing, exactly: skipped because η² would be subnormal, which
    // costs a microcode assist on x86 (a third of the means' time on `learn`'s bench file,
    // whose rewards of 1 next to 0 give η ~ e^{−400}; BENCHMARKS.md, issue 14).
    if eta < F::NEGLIGIBLE_RATE && concentration >= F::CONCENTRATION_ABSORBS {
        return concentration;
    }
    let keep = F::ONE - eta;
    let c = keep * keep * concentration + eta * eta;
    // At most 1 exactly (a convex combination's Σ a² is), whatever rounding or an extreme dt
    // did to η: a snapshot refuses more.
    if c > F::ONE {
        F::ONE
    } else {
        c
    }
}

/// [`concentrate`] with selects instead of branches, the same bits: for the loops that
/// vectorise (in scalar code the branches are faster, measured).
#[inline(always)]
pub(crate) fn concentrate_lane<F: Float>(concentration: F, eta: F) -> F {
    // As `concentrate`'s shortcut: a negligible rate is taken as 0, which gives the same
    // bits (1 − η is 1 either way, and η² is absorbed) without a subnormal η².
    let negligible = (eta < F::NEGLIGIBLE_RATE) & (concentration >= F::CONCENTRATION_ABSORBS);
    let eta = if negligible { F::ZERO } else { eta };
    let keep = F::ONE - eta;
    let c = keep * keep * concentration + eta * eta;
    let c = if c > F::ONE { F::ONE } else { c };
    if eta == F::ONE {
        F::ONE
    } else {
        c
    }
}

/// `1 / concentration`, or `None` before any sample or when it is unknown (NaN).
#[inline]
pub(crate) fn effective_samples<F: Float>(samples: u64, concentration: F) -> Option<F> {
    (samples > 0 && concentration > F::ZERO).then(|| F::ONE / concentration)
}

/// A concentration as a snapshot records it: `None` when unknown.
#[cfg(feature = "serde")]
pub(crate) fn recorded<F: Float>(concentration: F) -> Option<F> {
    (!concentration.is_nan()).then_some(concentration)
}

/// `mean ← mean + η·(x − mean)`, component by component (eq. (3)).
#[inline]
pub(crate) fn blend<F: Float>(mean: &mut [F], x: &[F], eta: F) {
    if eta != F::ZERO {
        for (m, &xi) in mean.iter_mut().zip(x) {
            *m = toward(*m, xi, eta);
        }
    }
}

/// One step of a running mean, `m + η·(x − m)` for η in [0, 1] (eq. (3)), in a form that
/// cannot overflow: exactly `x` at η = 1, a convex combination of `m` and `x` otherwise
/// (never outside them, even where `x − m` is ∞). One component of `blend`, for memories
/// whose rate differs per component; public for the crates built on this one (the agent's
/// running means).
#[inline]
pub fn toward<F: Float>(m: F, x: F, eta: F) -> F {
    // η = 1 replaces the memory (a new extreme, or the first sample): exactly, not m + (x − m).
    if eta == F::ONE {
        return x;
    }
    let diff = x - m;
    let moved = if diff.is_finite() {
        m + eta * diff
    } else {
        m - m * eta + x * eta
    };
    // The exact result is a convex combination of m and x; rounding must not leave it.
    let (lo, hi) = if m <= x { (m, x) } else { (x, m) };
    if moved < lo {
        lo
    } else if moved > hi {
        hi
    } else {
        moved
    }
}

/// [`toward`] with selects instead of branches, the same bits: for the loops that vectorise
/// (in scalar code the branches are faster, measured).
#[inline(always)]
pub(crate) fn toward_lane<F: Float>(m: F, x: F, eta: F) -> F {
    let diff = x - m;
    let moved = if diff.is_finite() {
        m + eta * diff
    } else {
        m - m * eta + x * eta
    };
    let (lo, hi) = if m <= x { (m, x) } else { (x, m) };
    let kept = if moved < lo {
        lo
    } else if moved > hi {
        hi
    } else {
        moved
    };
    if eta == F::ONE {
        x
    } else {
        kept
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::float::tuning::Tuning;

    /// The lane versions are the scalar ones bit for bit, on rates and values of every kind.
    #[test]
    fn lane_versions_are_the_same_bits() {
        let values: [f64; 10] = [
            0.0, -0.0, 1.0, -3.5, 1e-300, -1e300, 1.7e308, -1.7e308, 425.0, 2.5e-320,
        ];
        let rates: [f64; 8] = [0.0, 1.0, 0.5, 1e-17, 1.0 - 1e-16, 0.999, 3e-300, 0.25];
        let mut n = 0;
        for &m in &values {
            for &x in &values {
                for &eta in &rates {
                    let (a, b) = (toward(m, x, eta), toward_lane(m, x, eta));
                    assert_eq!(a.to_bits(), b.to_bits(), "toward({m}, {x}, {eta})");
                    let c = [0.0, 0.3, 1.0, 1e-300][n % 4];
                    let (a, b) = (concentrate(c, eta), concentrate_lane(c, eta));
                    assert_eq!(a.to_bits(), b.to_bits(), "concentrate({c}, {eta})");
                    n += 1;
                }
            }
        }
        assert_eq!(concentrate_lane(f64::NAN, 1.0), 1.0);
        assert!(concentrate_lane(f64::NAN, 1e-300).is_nan());
        assert!(concentrate_lane(f64::NAN, 0.5).is_nan());
        assert_eq!(n, 800);
    }

    /// `concentrate`'s shortcut for negligible rates gives the bits of the whole formula,
    /// on both sides of its two thresholds, in both precisions.
    #[test]
    fn negligible_rates_leave_the_bits_of_the_formula() {
        fn formula<F: Float>(c: F, eta: F) -> F {
            if eta == F::ONE {
                return F::ONE;
            }
            let keep = F::ONE - eta;
            let c = keep * keep * c + eta * eta;
            if c > F::ONE {
                F::ONE
            } else {
                c
            }
        }
        fn around<F: Float>(x: F) -> [F; 5] {
            let (two, half) = (F::from_f64(2.0), F::from_f64(0.5));
            [
                x * half,
                x * F::from_f64(0.999_999),
                x,
                x * F::from_f64(1.000_001),
                x * two,
            ]
        }
        fn check<F: Float>() -> usize {
            let some_rates = [
                F::ZERO,
                F::from_f64(1e-300),
                F::from_f64(1e-30),
                F::from_f64(1e-10),
            ];
            let some_concentrations = [
                F::ZERO,
                F::from_f64(1e-300),
                F::from_f64(1e-20),
                F::from_f64(0.3),
                F::ONE,
            ];
            let mut shortcuts = 0;
            for &eta in some_rates.iter().chain(&around(F::NEGLIGIBLE_RATE)) {
                for &c in some_concentrations
                    .iter()
                    .chain(&around(F::CONCENTRATION_ABSORBS))
                {
                    let (a, b) = (concentrate(c, eta), formula(c, eta));
                    assert!(
                        a == b || (a.is_nan() && b.is_nan()),
                        "concentrate({c}, {eta}): {a} against {b}"
                    );
                    let lane = concentrate_lane(c, eta);
                    assert!(
                        lane == b || (lane.is_nan() && b.is_nan()),
                        "concentrate_lane({c}, {eta}): {lane} against {b}"
                    );
                    shortcuts +=
                        usize::from(eta < F::NEGLIGIBLE_RATE && c >= F::CONCENTRATION_ABSORBS);
                }
            }
            shortcuts
        }
        // Every precision takes the shortcut in some cases and not in others.
        assert!((1..130).contains(&check::<f64>()));
        assert!((1..130).contains(&check::<f32>()));
        // The thresholds are what their comments say.
        assert_eq!(<f64 as Tuning>::NEGLIGIBLE_RATE, 2.983336292480083e-154); // 2^−510
        assert_eq!(
            <f64 as Tuning>::CONCENTRATION_ABSORBS,
            1.0261342003245941e-289
        ); // 2^−960
        let f32_rate = f64::from(<f32 as Tuning>::NEGLIGIBLE_RATE);
        let f32_absorbs = f64::from(<f32 as Tuning>::CONCENTRATION_ABSORBS);
        assert_eq!(f32_rate, 2.168404344971009e-19); // 2^−62
        assert_eq!(f32_absorbs, 7.888609052210118e-31); // 2^−100
    }
}
