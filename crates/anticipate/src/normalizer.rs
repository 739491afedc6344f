//! The online log-normaliser shared by every learner, and the convex update of a mean.
//!
//! A normaliser stands for `r̃ = Σ_i decay_i · dt_i · e^{scale·key_i}`, which overflows as
//! soon as `scale·key` passes ~709 (f64) or ~88 (f32). It is kept as a pair
//! `(lead, mass)` with `ln r̃ = scale·lead + ln(mass)`: `lead` is a key (usually the heaviest
//! one seen), `mass` a bounded mantissa. A new sample heavier than the lead re-anchors the
//! pair at it, the "online normalizer" of Milakov & Gimelshein (2018),
//! <https://arxiv.org/abs/1805.02867>. So each step costs one `exp` and never forms
//! `e^{scale·key}` itself, yet it is exact: no term is dropped, only rescaled.

use crate::float::exp_or_zero;
use crate::forgetting::Rule;
use crate::Float;

/// Starts a normaliser at its first sample: `r̃_0 = dt·e^{scale·key}`, so `η_0 = 1`.
#[inline]
pub(crate) fn start<F: Float>(lead: &mut F, mass: &mut F, scale: F, key: F, dt: F) {
    *lead = key;
    *mass = dt;
    if !(dt >= F::MASS_MIN && dt <= F::MASS_MAX) {
        rebalance(lead, mass, scale);
    }
}

/// Adds one sample of key `key` and duration `dt` after decaying the past by `decay`
/// (= γ^dt, or 1), and returns the ratio `w_t / r̃_t ∈ [0, 1]` of eqs. (4)–(5).
#[inline]
pub(crate) fn push<F: Float>(
    lead: &mut F,
    mass: &mut F,
    scale: F,
    key: F,
    dt: F,
    decay: F,
    rule: Rule<F>,
) -> F {
    let (old_lead, old_mass) = (*lead, *mass);
    // ∞·0 would be NaN: a key equal to the lead weighs the same, whatever the scale.
    let d = if key == old_lead || scale == F::ZERO {
        F::ZERO
    } else {
        scale * (key - old_lead)
    };
    let kept = old_mass * decay;
    let w;
    if d > F::ZERO {
        // Heavier than the lead: re-anchor there; the past is rescaled by e^{−d}.
        w = dt;
        *mass = kept * exp_or_zero(-d) + dt;
        *lead = key;
    } else {
        w = dt * exp_or_zero(d);
        *mass = kept + w;
    }
    if !(*mass >= F::MASS_MIN && *mass <= F::MASS_MAX) {
        return push_cold(lead, mass, old_lead, old_mass, scale, key, d, dt, w, rule);
    }
    // w = 0 only when the sample weighs nothing next to the past (d = −∞, or underflow).
    if w == F::ZERO {
        F::ZERO
    } else {
        w / *mass
    }
}

/// The same step when the mass left its bounds: redone in the log domain, then re-anchored
/// so that the mass is 1 again. Rare: only after long decay or extreme durations.
#[cold]
#[allow(clippy::too_many_arguments)]
fn push_cold<F: Float>(
    lead: &mut F,
    mass: &mut F,
    old_lead: F,
    old_mass: F,
    scale: F,
    key: F,
    d: F,
    dt: F,
    w: F,
    rule: Rule<F>,
) -> F {
    if !scale.is_finite() || scale == F::ZERO {
        // Shifting the lead cannot rescale these normalisers; the ratio is still right,
        // only the mass is clamped to stay finite (it then stands for Σ dt past 1e30).
        if *mass > F::MASS_MAX {
            *mass = F::MASS_MAX;
        }
        return if w == F::ZERO || *mass == F::ZERO {
            F::ZERO
        } else {
            w / *mass
        };
    }
    let log_w = dt.ln() + d;
    let log_kept = old_mass.ln() + rule.ln_decay(dt);
    let (hi, lo) = if log_w > log_kept {
        (log_w, log_kept)
    } else {
        (log_kept, log_w)
    };
    if hi == F::NEG_INFINITY {
        // Both terms vanish next to the old lead: the past decayed beyond any precision.
        start(lead, mass, scale, key, dt);
        return F::ONE;
    }
    let log_total = hi + (lo - hi).exp().ln_1p();
    let new_lead = old_lead + log_total / scale;
    if !new_lead.is_finite() {
        start(lead, mass, scale, key, dt);
        return F::ONE;
    }
    *lead = new_lead;
    *mass = F::ONE;
    (log_w - log_total).exp()
}

/// Moves the lead so that the mass is 1, keeping `scale·lead + ln(mass)`.
#[inline]
fn rebalance<F: Float>(lead: &mut F, mass: &mut F, scale: F) {
    if scale.is_finite() && scale != F::ZERO {
        let shifted = *lead + mass.ln() / scale;
        if shifted.is_finite() {
            *lead = shifted;
            *mass = F::ONE;
        }
    }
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

/// One component of [`blend`], for memories whose rate differs per component.
#[inline]
pub(crate) fn toward<F: Float>(m: F, x: F, eta: F) -> F {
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
