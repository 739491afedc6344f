//! The memory of the extremes a trajectory reaches (eq. (7)).

use crate::forgetting::Rule;
use crate::normalizer::{push, start, toward};
use crate::{check, Error, Float};

/// Eq. (7): for each component `j`, the mean of a trajectory `m_t[j]` weighted by
/// `dt·e^{l·m_t[j]}`, with no forgetting. `l > 0` tends to the trajectory's maximum,
/// `l < 0` to its minimum; `l = ±∞` is the running max/min exactly.
///
/// It is the same primitive as [`SoftmaxMean`](crate::SoftmaxMean), with the tracked value as
/// its own key, so each component has its own weight. Storage as for `SoftmaxMean`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: Float + serde::Serialize, V: serde::Serialize",
        deserialize = "F: Float + serde::Deserialize<'de>, V: serde::Deserialize<'de>"
    ))
)]
pub struct ExtremumMemory<F, V> {
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_scale"))]
    scale: F,
    leads: V,
    masses: V,
    values: V,
    samples: u64,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone> ExtremumMemory<F, V> {
    /// A memory of the maxima (`l > 0`) or minima (`l < 0`); `storage`'s length is the
    /// dimension. Errors: `l` NaN or 0 (which would be a plain mean, not an extremum).
    pub fn new(l: f64, storage: V) -> Result<Self, Error> {
        let scale = check::scale("l", l)?;
        if scale == F::ZERO {
            return Err(Error::InvalidParameter {
                name: "l",
                value: l,
                expected: "a number ≠ 0 (> 0 for maxima, < 0 for minima)",
            });
        }
        Ok(ExtremumMemory {
            scale,
            leads: storage.clone(),
            masses: storage.clone(),
            values: storage,
            samples: 0,
        })
    }
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> ExtremumMemory<F, V> {
    /// Takes the trajectory's next point, of duration 1.
    pub fn update(&mut self, point: &[F]) -> Result<(), Error> {
        check::sensation(point, self.dim())?;
        self.update_unchecked(point, F::ONE);
        Ok(())
    }

    /// Takes the trajectory's next point, which lasted `dt > 0`.
    pub fn update_dt(&mut self, point: &[F], dt: F) -> Result<(), Error> {
        check::sensation(point, self.dim())?;
        check::duration(dt)?;
        self.update_unchecked(point, dt);
        Ok(())
    }

    #[inline]
    pub(crate) fn update_unchecked(&mut self, point: &[F], dt: F) {
        let leads = self.leads.as_mut();
        let masses = self.masses.as_mut();
        let values = self.values.as_mut();
        if self.samples == 0 {
            for j in 0..values.len() {
                start(&mut leads[j], &mut masses[j], self.scale, point[j], dt);
                values[j] = point[j];
            }
        } else {
            let none = Rule::Power { gamma: F::ONE };
            for j in 0..values.len() {
                let eta = push(
                    &mut leads[j],
                    &mut masses[j],
                    self.scale,
                    point[j],
                    dt,
                    F::ONE,
                    none,
                );
                values[j] = toward(values[j], point[j], eta);
            }
        }
        self.samples += 1;
    }

    /// Whether the state is one an update could have produced (see
    /// [`SoftmaxMean::is_consistent`](crate::SoftmaxMean::is_consistent)).
    pub fn is_consistent(&self) -> bool {
        let (l, m, v) = (
            self.leads.as_ref(),
            self.masses.as_ref(),
            self.values.as_ref(),
        );
        self.scale != F::ZERO
            && !self.scale.is_nan()
            && l.len() == v.len()
            && m.len() == v.len()
            && (self.samples == 0
                || (l.iter().all(|x| x.is_finite())
                    && m.iter().all(|x| x.is_finite() && *x >= F::ZERO)
                    && v.iter().all(|x| x.is_finite())))
    }

    /// The remembered extremes, one per component.
    pub fn value(&self) -> &[F] {
        self.values.as_ref()
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.values.as_ref().len()
    }

    /// The scale l.
    pub fn scale(&self) -> F {
        self.scale
    }

    /// Points taken so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }
}
