//! The primitive: an online softmax-weighted running mean (eqs. (3)–(6)).

use crate::forgetting::Rule;
#[cfg(feature = "serde")]
use crate::normalizer::recorded;
use crate::normalizer::{blend, concentrate, effective_samples, push_pair, Decay, Normalizer};
#[cfg(feature = "serde")]
use crate::snapshot::{self, MeanState, SnapshotError, SnapshotField};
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
pub struct SoftmaxMean<F, V> {
    scale: F,
    rule: Rule<F>,
    normalizer: Normalizer<F>,
    mean: V,
    samples: u64,
    /// Σ a_i² over the coefficients a_i of the samples in the mean (Σ a_i = 1): Kish's
    /// effective sample size is its inverse. 0 before any sample; NaN when unknown (a
    /// learner restored from a snapshot that did not record it).
    concentration: F,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> SoftmaxMean<F, V> {
    /// A mean of weight `e^{scale·key}` that forgets by `forgetting`, stored in `storage`
    /// (whose length is the dimension; its contents are ignored).
    ///
    /// Errors: `scale` NaN, or γ outside (0, 1].
    pub fn new(scale: f64, forgetting: Forgetting, storage: V) -> Result<Self, Error> {
        let scale = check::scale("k", scale)?;
        Ok(Self::with_rule(scale, forgetting.validate()?, storage))
    }

    /// [`SoftmaxMean::new`] of a checked scale and rule.
    pub(crate) fn with_rule(scale: F, rule: Rule<F>, storage: V) -> Self {
        SoftmaxMean {
            scale,
            rule,
            normalizer: Normalizer::default(),
            mean: storage,
            samples: 0,
            concentration: F::ZERO,
        }
    }

    /// Adds a sample of duration 1; returns the learning rate η_t used.
    pub fn update(&mut self, x: &[F], key: F) -> Result<F, Error> {
        check::sensation(x, self.dim())?;
        check::reward(key)?;
        Ok(self.update_unchecked(x, key, F::ONE, self.rule.decay(F::ONE)))
    }

    /// Adds a sample that lasted `dt > 0` units of time; returns the learning rate η_t used.
    pub fn update_dt(&mut self, x: &[F], key: F, dt: F) -> Result<F, Error> {
        check::sample(x, self.dim(), key, dt)?;
        Ok(self.update_unchecked(x, key, dt, self.rule.decay(dt)))
    }

    /// The update on checked inputs; `decay` is `rule.decay(dt)`, shared by callers that
    /// update several means with one sample.
    #[inline]
    pub(crate) fn update_unchecked(&mut self, x: &[F], key: F, dt: F, decay: Decay<F>) -> F {
        // Eq. (3) with the rate of eq. (5) (`Discount`) or (6) (`Power`); η_0 = 1.
        let eta = if self.samples == 0 {
            self.normalizer.start(self.scale, key, dt);
            F::ONE
        } else {
            let ratio = self.normalizer.push(self.scale, key, dt, decay);
            self.rule.rate(ratio)
        };
        self.learn(x, eta);
        eta
    }

    /// [`SoftmaxMean::update_unchecked`] of a pair of means of opposite scales (`lo`'s is
    /// minus `hi`'s) and one rule fed the same sample, the desired and avoided sensations of
    /// eq. (6): their normalisers share exps through [`push_pair`] and its cache `factor`.
    #[inline]
    pub(crate) fn update_pair(
        hi: &mut Self,
        lo: &mut Self,
        x: &[F],
        key: F,
        dt: F,
        decay: Decay<F>,
        factor: &mut F,
    ) {
        if hi.samples == 0 || lo.samples == 0 {
            hi.update_unchecked(x, key, dt, decay);
            lo.update_unchecked(x, key, dt, decay);
            *factor = F::NAN;
            return;
        }
        let (ratio_hi, ratio_lo) = push_pair(
            &mut hi.normalizer,
            &mut lo.normalizer,
            hi.scale,
            key,
            dt,
            decay,
            factor,
        );
        hi.learn(x, hi.rule.rate(ratio_hi));
        lo.learn(x, lo.rule.rate(ratio_lo));
    }

    /// Eq. (3) at the rate `eta`.
    #[inline]
    fn learn(&mut self, x: &[F], eta: F) {
        blend(self.mean.as_mut(), x, eta);
        self.concentration = concentrate(self.concentration, eta);
        // Saturating: a restored count may be the largest, and updates never panic.
        self.samples = self.samples.saturating_add(1);
    }

    /// Forgets every sample and takes a new scale, keeping the storage (no allocation).
    pub(crate) fn reset(&mut self, scale: f64) {
        self.scale = F::from_f64(scale);
        self.normalizer = Normalizer::default();
        self.samples = 0;
        self.concentration = F::ZERO;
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

    /// Kish's effective sample size `1 / Σ a_i²` of the mean `Σ a_i·x_i` (`Σ a_i = 1`): how
    /// many equally weighted samples would carry as much evidence. 1 after one sample, t
    /// after t samples of equal weight with no forgetting, about (1 + γ)/(1 − γ) under
    /// `Discount` at equal weights. `None` before any sample, or for a learner restored from
    /// a snapshot written before it was recorded.
    pub fn effective_samples(&self) -> Option<F> {
        effective_samples(self.samples, self.concentration)
    }

    /// Whether `other` was fed as this mean was: the same scale, rule, normaliser, samples
    /// and concentration, so that its rates were this mean's, whatever it averaged. A
    /// learner that keeps several means of one stream of keys stores one of them whole and
    /// the others as mean vectors blended at its rates; this checks them as they are read.
    #[cfg(feature = "serde")]
    pub(crate) fn fed_like<W: AsRef<[F]> + AsMut<[F]>>(&self, other: &SoftmaxMean<F, W>) -> bool {
        let same = |a: F, b: F| a == b || (a.is_nan() && b.is_nan());
        self.scale == other.scale
            && self.rule == other.rule
            && self.normalizer == other.normalizer
            && self.samples == other.samples
            && same(self.concentration, other.concentration)
    }

    /// Its scale, normaliser, concentration and mean vector, for a learner that keeps many
    /// means' parts in arrays of its own (`Spectrum`).
    #[cfg(feature = "serde")]
    pub(crate) fn into_parts(self) -> (F, Normalizer<F>, F, V) {
        (self.scale, self.normalizer, self.concentration, self.mean)
    }

    /// The mean vector, giving up the rest.
    #[cfg(feature = "serde")]
    pub(crate) fn into_mean(self) -> V {
        self.mean
    }

    /// `ln r̃_t`, the log of the (decayed) normaliser; `None` before any sample, or when the
    /// scale is infinite or zero (where the normaliser is kept relative to the best key).
    pub fn log_normalizer(&self) -> Option<F> {
        if self.samples == 0 || !self.scale.is_finite() {
            return None;
        }
        Some(self.scale * self.normalizer.lead + self.normalizer.mass.ln())
    }
}

#[cfg(feature = "serde")]
impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> SoftmaxMean<F, V> {
    /// The running state, for a snapshot.
    pub(crate) fn state(&self) -> MeanState<F, &V> {
        MeanState {
            lead: self.normalizer.lead,
            mass: self.normalizer.mass,
            mean: &self.mean,
            samples: self.samples,
            concentration: recorded(self.concentration),
        }
    }

    /// The mean of a checked scale and rule in the state `state`, if updates could have
    /// produced that state; errors name the field, in the part `at`.
    pub(crate) fn restore(
        scale: F,
        rule: Rule<F>,
        state: MeanState<F, V>,
        at: SnapshotField,
    ) -> Result<Self, SnapshotError> {
        let MeanState {
            lead,
            mass,
            mean,
            samples,
            concentration,
        } = state;
        if samples == 0 {
            // As `with_rule` leaves them; the mean is the storage's contents.
            let initial = "0 before any sample";
            snapshot::value(at.field("lead"), lead, lead == F::ZERO, initial)?;
            snapshot::value(at.field("mass"), mass, mass == F::ZERO, initial)?;
        } else {
            snapshot::value(at.field("lead"), lead, lead.is_finite(), "a finite number")?;
            snapshot::mass(at.field("mass"), None, mass, scale)?;
            snapshot::finite(at.field("mean"), mean.as_ref())?;
        }
        let concentration =
            snapshot::concentration(at.field("concentration"), None, concentration, samples)?;
        Ok(SoftmaxMean {
            scale,
            rule,
            normalizer: Normalizer { lead, mass },
            mean,
            samples,
            concentration,
        })
    }
}
