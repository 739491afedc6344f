//! Input and parameter checks, done before any state changes.

use crate::{Error, Float};

pub(crate) fn sensation<F: Float>(x: &[F], expected: usize) -> Result<(), Error> {
    if x.len() != expected {
        return Err(Error::DimensionMismatch {
            expected,
            found: x.len(),
        });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(component) => Err(Error::NonFiniteSensation {
            component,
            value: x[component].to_f64(),
        }),
        None => Ok(()),
    }
}

/// A whole sample: the sensation's length and values, the reward, the duration.
pub(crate) fn sample<F: Float>(x: &[F], expected: usize, r: F, dt: F) -> Result<(), Error> {
    sensation(x, expected)?;
    reward(r)?;
    duration(dt)
}

pub(crate) fn reward<F: Float>(r: F) -> Result<(), Error> {
    if r.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFiniteReward { value: r.to_f64() })
    }
}

pub(crate) fn duration<F: Float>(dt: F) -> Result<(), Error> {
    if dt > F::ZERO && dt.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidDuration { value: dt.to_f64() })
    }
}

/// A weighting scale (k or l): any number, ±∞ included, but not NaN.
pub(crate) fn scale<F: Float>(name: &'static str, value: f64) -> Result<F, Error> {
    if value.is_nan() {
        return Err(Error::InvalidParameter {
            name,
            value,
            expected: "a number (±∞ allowed), not NaN",
        });
    }
    Ok(F::from_f64(value))
}

/// A scale that must be > 0 (±∞ allowed): the magnitude of a pair (+k, −k) or (+l, −l).
pub(crate) fn positive_scale<F: Float>(name: &'static str, value: f64) -> Result<F, Error> {
    let s = F::from_f64(value);
    if !(s > F::ZERO) {
        return Err(Error::InvalidParameter {
            name,
            value,
            expected: "a number > 0 (+∞ allowed)",
        });
    }
    Ok(s)
}

/// A memory of extremes needs l ≠ 0: l = 0 would be a plain mean (eq. (7)).
pub(crate) fn extremum_scale<F: Float>(l: f64) -> Result<F, Error> {
    let scale = scale("l", l)?;
    if scale == F::ZERO {
        return Err(Error::InvalidParameter {
            name: "l",
            value: l,
            expected: "a number ≠ 0 (> 0 for maxima, < 0 for minima)",
        });
    }
    Ok(scale)
}
