//! The direct formulas, with plain exponentials: a reference for tests and benchmarks
//! (feature `naive`).
//!
//! These overflow as soon as `k·r` passes ~709 in f64 (~88 in f32): `e^{400·r}` is infinite
//! once r > 1.77. Use [`SoftmaxMean`](crate::SoftmaxMean) for anything but comparison.

use crate::{Float, Forgetting};

/// Eqs. (4)–(6) literally: `r̃_t = decay·r̃_{t−1} + dt·e^{k·r_t}`, `η_t = (dt·e^{k·r_t}/r̃_t)^γ`
/// for `Power`, `η_t = dt·e^{k·r_t}/r̃_t` for `Discount` (decay γ^dt; 1 for `Power`).
#[derive(Clone, Debug, PartialEq)]
pub struct NaiveMean<F, V> {
    k: F,
    forgetting: Forgetting,
    normalizer: F,
    mean: V,
    samples: u64,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> NaiveMean<F, V> {
    /// A naive mean of weight `e^{k·key}`; parameters are not checked.
    pub fn new(k: f64, forgetting: Forgetting, storage: V) -> Self {
        NaiveMean {
            k: F::from_f64(k),
            forgetting,
            normalizer: F::ZERO,
            mean: storage,
            samples: 0,
        }
    }

    /// Adds a sample; returns the learning rate (NaN or 0 once the exponentials overflow).
    pub fn update_dt(&mut self, x: &[F], key: F, dt: F) -> F {
        let w = dt * (self.k * key).exp();
        let gamma = F::from_f64(self.forgetting.gamma());
        // γ^dt without an exp for the usual dt = 1, as the stable learner does.
        let decay = if dt == F::ONE {
            gamma
        } else {
            (dt * gamma.ln()).exp()
        };
        let eta = match self.forgetting {
            Forgetting::Power { .. } => {
                self.normalizer = self.normalizer + w;
                (gamma * (w / self.normalizer).ln()).exp()
            }
            Forgetting::Discount { .. } => {
                self.normalizer = decay * self.normalizer + w;
                w / self.normalizer
            }
        };
        for (m, &xi) in self.mean.as_mut().iter_mut().zip(x) {
            *m = if self.samples == 0 {
                xi
            } else {
                *m + eta * (xi - *m)
            };
        }
        self.samples += 1;
        eta
    }

    /// Adds a sample of duration 1.
    pub fn update(&mut self, x: &[F], key: F) -> F {
        self.update_dt(x, key, F::ONE)
    }

    /// The current mean.
    pub fn mean(&self) -> &[F] {
        self.mean.as_ref()
    }
}

/// Eq. (7) literally, per component `j`: `S̃_t = S̃_{t−1} + dt·e^{l·m_t[j]}`,
/// `Ŝ_t = Ŝ_{t−1} + (dt·e^{l·m_t[j]} / S̃_t)·(m_t[j] − Ŝ_{t−1})`, no forgetting.
///
/// One normaliser per component, in a fixed array: `D` components.
#[derive(Clone, Debug, PartialEq)]
pub struct NaiveExtremum<F, const D: usize> {
    l: F,
    normalizers: [F; D],
    values: [F; D],
    samples: u64,
}

impl<F: Float, const D: usize> NaiveExtremum<F, D> {
    /// A naive memory of weight `e^{l·m}`; `l` is not checked.
    pub fn new(l: f64) -> Self {
        NaiveExtremum {
            l: F::from_f64(l),
            normalizers: [F::ZERO; D],
            values: [F::ZERO; D],
            samples: 0,
        }
    }

    /// Takes the trajectory's next point, which lasted `dt`.
    pub fn update_dt(&mut self, point: &[F; D], dt: F) {
        let first = self.samples == 0;
        let parts = self.normalizers.iter_mut().zip(&mut self.values);
        for ((normalizer, value), &m) in parts.zip(point) {
            let w = dt * (self.l * m).exp();
            *normalizer = *normalizer + w;
            *value = if first {
                m
            } else {
                *value + w / *normalizer * (m - *value)
            };
        }
        self.samples += 1;
    }

    /// Takes the trajectory's next point, of duration 1.
    pub fn update(&mut self, point: &[F; D]) {
        self.update_dt(point, F::ONE)
    }

    /// The remembered extremes.
    pub fn value(&self) -> &[F; D] {
        &self.values
    }
}
