//! Parameter checks shared by every constructor, done before anything is allocated.

use crate::Error;

/// Entries a `Vec<f64>` can hold: its size in bytes must fit an isize.
pub(crate) const MAX_F64S: usize = isize::MAX as usize / core::mem::size_of::<f64>();

/// The box `lo`–`hi` of a grid, a tile coder or a basis: as many components in both, at least
/// one, and along each dimension finite bounds with lo < hi and a finite width hi − lo.
pub(crate) fn bounds(lo: &[f64], hi: &[f64]) -> Result<(), Error> {
    if lo.len() != hi.len() || lo.is_empty() {
        return Err(Error::InvalidDimensions {
            lo: lo.len(),
            hi: hi.len(),
        });
    }
    match lo
        .iter()
        .zip(hi)
        .position(|(&a, &b)| !(a < b && (b - a).is_finite()))
    {
        Some(dim) => Err(Error::InvalidBounds {
            dim,
            lo: lo[dim],
            hi: hi[dim],
        }),
        None => Ok(()),
    }
}

/// `per_dim`^`dims` entries (cells, bases), refused above `max`, overflow of usize included.
pub(crate) fn entries(
    what: &'static str,
    per_dim: usize,
    dims: usize,
    max: usize,
) -> Result<usize, Error> {
    u32::try_from(dims)
        .ok()
        .and_then(|d| per_dim.checked_pow(d))
        .filter(|&n| n <= max)
        .ok_or(Error::TooLarge {
            what,
            needed: (0..dims).fold(1.0, |n, _| n * per_dim as f64),
            max,
        })
}

/// A table of `rows × columns` f64 values, refused if a `Vec` cannot hold it.
pub(crate) fn table(what: &'static str, rows: usize, columns: usize) -> Result<usize, Error> {
    rows.checked_mul(columns)
        .filter(|&n| n <= MAX_F64S)
        .ok_or(Error::TooLarge {
            what,
            needed: rows as f64 * columns as f64,
            max: MAX_F64S,
        })
}

/// A count of at least 1.
pub(crate) fn nonzero(name: &'static str, value: usize) -> Result<(), Error> {
    if value >= 1 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value: 0.0,
            expected: "at least 1",
        })
    }
}

/// The step size α ∈ (0, 1] of a constant-step update (Sutton & Barto 2018, §2.5, eq. 2.5):
/// α = 1 replaces the estimate by its target, α > 1 overshoots it.
pub(crate) fn step_size(alpha: f64) -> Result<(), Error> {
    if alpha > 0.0 && alpha <= 1.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "alpha",
            value: alpha,
            expected: "a step size in (0, 1]",
        })
    }
}

/// The discount rate γ ∈ [0, 1] (Sutton & Barto 2018, §3.3, eq. 3.8; γ = 1 only for
/// episodic tasks, §3.4).
pub(crate) fn discount(gamma: f64) -> Result<(), Error> {
    if (0.0..=1.0).contains(&gamma) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "gamma",
            value: gamma,
            expected: "a discount rate in [0, 1]",
        })
    }
}

/// A time constant, width or rate: a finite number > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), Error> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}
