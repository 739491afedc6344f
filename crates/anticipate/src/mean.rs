//! The primitive: an online softmax-weighted running mean (eqs. (3)–(6)).

use crate::forgetting::Rule;
use crate::normalizer::{blend, push, start};
use crate::{check, Error, Float, Forgetting};

/// An online mean of vectors `x_t` weighted by `dt_t·e^{scale·key_t}`, with partial
/// forgetting: the paper's `S̄^{k,γ}` when `key = r` and `scale = k` (eqs. (4)–(6)).
///
/// `scale = 0` is the plain mean (eqs. (2)–(3)); `scale = ±∞` keeps the `x` of the
/// largest/smallest key so far (eq. (1)), averaging exact ties as the limit k → ∞ of eq. (4)
/// does. Conventions: the normaliser includes the current sample, so `η_0 = 1` and the mean
/// starts at `x_0`; the learning rate of each update is returned.
///
/// `V` is the storage of the mean: `[F; D]` for a fixed dimension without allocation, or
/// `Vec<F>` when the dimension is known only at run time. It is never resized.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: Float + serde::Serialize, V: serde::Serialize",
        deserialize = "F: Float + serde::Deserialize<'de>, V: serde::Deserialize<'de>"
    ))
)]
pub struct SoftmaxMean<F, V> {
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_scale"))]
    scale: F,
    rule: Rule<F>,
    lead: F,
    mass: F,
    mean: V,
    samples: u64,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> SoftmaxMean<F, V> {
    /// A mean of weight `e^{scale·key}` that forgets by `forgetting`, stored in `storage`
    /// (whose length is the dimension; its contents are ignored).
    ///
    /// Errors: `scale` NaN, or γ outside (0, 1].
    pub fn new(scale: f64, forgetting: Forgetting, storage: V) -> Result<Self, Error> {
        Ok(SoftmaxMean {
            scale: check::scale("k", scale)?,
            rule: forgetting.validate()?,
            lead: F::ZERO,
            mass: F::ZERO,
            mean: storage,
            samples: 0,
        })
    }

    /// Adds a sample of duration 1; returns the learning rate η_t used.
    pub fn update(&mut self, x: &[F], key: F) -> Result<F, Error> {
        check::sensation(x, self.dim())?;
        check::reward(key)?;
        Ok(self.update_unchecked(x, key, F::ONE, self.rule.decay(F::ONE)))
    }

    /// Adds a sample that lasted `dt > 0` units of time; returns the learning rate η_t used.
    pub fn update_dt(&mut self, x: &[F], key: F, dt: F) -> Result<F, Error> {
        check::sensation(x, self.dim())?;
        check::reward(key)?;
        check::duration(dt)?;
        Ok(self.update_unchecked(x, key, dt, self.rule.decay(dt)))
    }

    /// The update on checked inputs; `decay` is `rule.decay(dt)`, shared by callers that
    /// update several means with one sample.
    #[inline]
    pub(crate) fn update_unchecked(&mut self, x: &[F], key: F, dt: F, decay: F) -> F {
        let eta = if self.samples == 0 {
            start(&mut self.lead, &mut self.mass, self.scale, key, dt);
            F::ONE
        } else {
            let ratio = push(
                &mut self.lead,
                &mut self.mass,
                self.scale,
                key,
                dt,
                decay,
                self.rule,
            );
            self.rule.rate(ratio)
        };
        blend(self.mean.as_mut(), x, eta);
        self.samples += 1;
        eta
    }

    /// Forgets every sample and takes a new scale, keeping the storage (no allocation).
    pub(crate) fn reset(&mut self, scale: f64) {
        self.scale = F::from_f64(scale);
        self.lead = F::ZERO;
        self.mass = F::ZERO;
        self.samples = 0;
    }

    pub(crate) fn rule(&self) -> Rule<F> {
        self.rule
    }

    /// The current mean; meaningless (the storage's initial contents) before any sample.
    pub fn mean(&self) -> &[F] {
        self.mean.as_ref()
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.mean.as_ref().len()
    }

    /// Samples learned so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The weighting scale (k, or l for an extremum).
    pub fn scale(&self) -> F {
        self.scale
    }

    /// The forgetting rule.
    pub fn forgetting(&self) -> Forgetting {
        self.rule.forgetting()
    }

    /// Whether the state is one an update could have produced: finite lead, mean and
    /// scale-or-∞, a mass ≥ 0. Worth checking on a snapshot read from outside.
    pub fn is_consistent(&self) -> bool {
        !self.scale.is_nan()
            && self.lead.is_finite()
            && self.mass.is_finite()
            && self.mass >= F::ZERO
            && (self.samples == 0 || self.mean().iter().all(|v| v.is_finite()))
    }

    /// `ln r̃_t`, the log of the (decayed) normaliser; `None` before any sample, or when the
    /// scale is infinite or zero (where the normaliser is kept relative to the best key).
    pub fn log_normalizer(&self) -> Option<F> {
        if self.samples == 0 || !self.scale.is_finite() {
            return None;
        }
        Some(self.scale * self.lead + self.mass.ln())
    }
}
