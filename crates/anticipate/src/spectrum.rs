//! Several desired (or avoided) sensations at once, one per k (section 2).

use crate::forgetting::Rule;
#[cfg(feature = "serde")]
use crate::normalizer::recorded;
use crate::normalizer::{blend, concentrate_lane, push_lane, Decay, Normalizer};
#[cfg(feature = "serde")]
use crate::snapshot::{self, MeanState, SnapshotError, SnapshotField, SpectrumSnapshot};
#[cfg(feature = "serde")]
use crate::SoftmaxMean;
use crate::{check, Error, Float, Forgetting};

/// `N` softmax-weighted means of one sensation stream, one per value of k, sharing one
/// forgetting rule: "a range of desired sensations, from the ones often obtained but
/// predicting small rewards to the ones rarely obtained but predicting high reward"
/// (section 2). Negative k give avoided sensations.
///
/// What `N` [`SoftmaxMean`](crate::SoftmaxMean)s fed the same samples compute, but the
/// input is checked and γ^dt computed once per sample, not once per k, and the normalisers
/// of all k are updated in one loop that the compiler vectorises. In f64 that loop computes each weight
/// with the crate's own exp (within 1 ulp of libm's), so the means differ from separate
/// ones by rounding: at most 1e-12 of the largest |S| seen (`tests/spectrum.rs` states the
/// largest measured). In f32 they are the same bits. k = 0 (the plain mean), k = ±∞ (the
/// sensations of the best or worst reward, ties averaged) and the first sample are exact
/// in both.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum<F, V, const N: usize> {
    rule: Rule<F>,
    ks: [F; N],
    // One normaliser per k, as two arrays (`Normalizer`'s lead and mass), so that the loop
    // over k reads and writes each as a vector.
    leads: [F; N],
    masses: [F; N],
    /// Per k, as `SoftmaxMean`'s concentration (Σ a_i², NaN when unknown).
    concentrations: [F; N],
    means: [V; N],
    samples: u64,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone, const N: usize> Spectrum<F, V, N> {
    /// One mean per entry of `ks`; `storage`'s length is the dimension.
    /// Errors: a NaN k, or γ outside (0, 1].
    pub fn new(ks: [f64; N], forgetting: Forgetting, storage: V) -> Result<Self, Error> {
        // Checked in the order N `SoftmaxMean::new`s check them: the first k, the rule, the
        // other ks. An empty spectrum checks nothing and has no rule (it forgets nothing).
        let mut rule = Rule::Power { gamma: F::ONE };
        let mut checked = [F::ZERO; N];
        for (i, (slot, &k)) in checked.iter_mut().zip(ks.iter()).enumerate() {
            *slot = check::scale("k", k)?;
            if i == 0 {
                rule = forgetting.validate()?;
            }
        }
        Ok(Spectrum {
            rule,
            ks: checked,
            leads: [F::ZERO; N],
            masses: [F::ZERO; N],
            concentrations: [F::ZERO; N],
            means: core::array::from_fn(|_| storage.clone()),
            samples: 0,
        })
    }
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> Spectrum<F, V, N> {
    /// Learns one sample of duration 1. On error nothing has changed.
    pub fn update(&mut self, sensation: &[F], reward: F) -> Result<(), Error> {
        self.update_dt(sensation, reward, F::ONE)
    }

    /// Learns one sample that lasted `dt > 0`. On error nothing has changed.
    pub fn update_dt(&mut self, sensation: &[F], reward: F, dt: F) -> Result<(), Error> {
        check::sample(sensation, self.dim(), reward, dt)?;
        // One rule for all: γ^dt once per sample.
        let decay = self.rule.decay(dt);
        let mut rates = [F::ONE; N];
        if self.samples == 0 {
            // Eq. (3)'s first step, η_0 = 1, as `SoftmaxMean::update_unchecked` takes it.
            for i in 0..N {
                let mut normalizer = Normalizer::default();
                normalizer.start(self.ks[i], reward, dt);
                (self.leads[i], self.masses[i]) = (normalizer.lead, normalizer.mass);
            }
        } else {
            self.push_all(reward, dt, decay, &mut rates);
        }
        for (c, &eta) in self.concentrations.iter_mut().zip(&rates) {
            *c = concentrate_lane(*c, eta);
        }
        for (mean, &eta) in self.means.iter_mut().zip(&rates) {
            blend(mean.as_mut(), sensation, eta);
        }
        // Saturating: a restored count may be the largest, and updates never panic.
        self.samples = self.samples.saturating_add(1);
        Ok(())
    }

    /// Eqs. (4)–(6) for every k: each normaliser takes the sample, and `rates` its η.
    #[inline]
    fn push_all(&mut self, reward: F, dt: F, decay: Decay<F>, rates: &mut [F; N]) {
        // The vectorised loop: the usual step of every normaliser.
        let (leads, masses) = (self.leads, self.masses);
        let mut unusual = false;
        for i in 0..N {
            let (lead, mass, ratio, usual) =
                push_lane(leads[i], masses[i], self.ks[i], reward, dt, decay.factor);
            (self.leads[i], self.masses[i], rates[i]) = (lead, mass, ratio);
            unusual |= !usual;
        }
        if unusual {
            // Redone from the state before, where the mass left its bounds.
            for i in 0..N {
                let (k, lead, mass) = (self.ks[i], leads[i], masses[i]);
                if !push_lane(lead, mass, k, reward, dt, decay.factor).3 {
                    let mut normalizer = Normalizer { lead, mass };
                    rates[i] = normalizer.push_lane_slow(k, reward, dt, decay);
                    (self.leads[i], self.masses[i]) = (normalizer.lead, normalizer.mass);
                }
            }
        }
        // Eq. (6)'s power: a ln and an exp per k, libm's (no vectorised pair here).
        if let Rule::Power { gamma } = self.rule {
            if gamma != F::ONE {
                for eta in rates.iter_mut() {
                    *eta = self.rule.rate(*eta);
                }
            }
        }
    }

    /// The mean for the `i`-th k; `None` if `i ≥ N`.
    pub fn mean(&self, i: usize) -> Option<&[F]> {
        self.means.get(i).map(|m| m.as_ref())
    }

    /// The k of each mean, in the order given.
    pub fn ks(&self) -> [F; N] {
        self.ks
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.means.first().map_or(0, |m| m.as_ref().len())
    }

    /// Samples learned so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

#[cfg(feature = "serde")]
impl<F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> Spectrum<F, V, N> {
    /// What a snapshot stores: the one rule, each k, and the running state of each mean, as
    /// a `SoftmaxMean` of that k would (the format is that of separate means).
    pub(crate) fn snapshot(&self) -> SpectrumSnapshot<F, &V, N> {
        SpectrumSnapshot {
            version: snapshot::VERSION,
            forgetting: self.rule.forgetting(),
            ks: self.ks.map(crate::serde_scale::Scale::from_float),
            means: core::array::from_fn(|i| MeanState {
                lead: self.leads[i],
                mass: self.masses[i],
                mean: &self.means[i],
                samples: self.samples,
                concentration: recorded(self.concentrations[i]),
            }),
        }
    }

    /// The spectrum a snapshot stands for, rebuilt as [`Spectrum::new`] builds it, if updates
    /// could have produced it; errors name the first field out of range or in disagreement.
    pub(crate) fn restore(saved: SpectrumSnapshot<F, V, N>) -> Result<Self, SnapshotError> {
        snapshot::check_version(saved.version)?;
        let rule = snapshot::parameter(
            SnapshotField::part("forgetting", None),
            saved.forgetting.validate(),
        )?;
        // Each mean is checked as a `SoftmaxMean` of its k is, then taken apart.
        let mut means: [Option<SoftmaxMean<F, V>>; N] = core::array::from_fn(|_| None);
        let parts = means.iter_mut().zip(saved.ks).zip(saved.means);
        for (i, ((slot, k), state)) in parts.enumerate() {
            let at = SnapshotField::part("means", Some(i));
            let k = snapshot::parameter(
                SnapshotField::part("ks", Some(i)),
                check::scale("k", k.value()),
            )?;
            *slot = Some(SoftmaxMean::restore(k, rule, state, at)?);
        }
        let means = means.map(|m| m.expect("filled"));
        if let Some(first) = means.first() {
            let field = |i, name| SnapshotField::part("means", Some(i)).field(name);
            for (i, m) in means.iter().enumerate().skip(1) {
                snapshot::same(
                    (field(i, "mean"), m.dim() as u64),
                    (field(0, "mean"), first.dim() as u64),
                )?;
                snapshot::same(
                    (field(i, "samples"), m.samples()),
                    (field(0, "samples"), first.samples()),
                )?;
            }
        }
        let samples = means.first().map_or(0, |m| m.samples());
        let parts = means.map(|m| m.into_parts());
        Ok(Spectrum {
            rule,
            ks: core::array::from_fn(|i| parts[i].0),
            leads: core::array::from_fn(|i| parts[i].1.lead),
            masses: core::array::from_fn(|i| parts[i].1.mass),
            concentrations: core::array::from_fn(|i| parts[i].2),
            means: parts.map(|p| p.3),
            samples,
        })
    }
}
