//! Several desired (or avoided) sensations at once, one per k (section 2).

#[cfg(feature = "serde")]
use crate::snapshot::{self, SnapshotError, SnapshotField, SpectrumSnapshot};
use crate::{check, Error, Float, Forgetting, SoftmaxMean};

/// `N` softmax-weighted means of one sensation stream, one per value of k, sharing one
/// forgetting rule: "a range of desired sensations, from the ones often obtained but
/// predicting small rewards to the ones rarely obtained but predicting high reward"
/// (section 2). Negative k give avoided sensations.
///
/// The same as `N` [`SoftmaxMean`]s fed the same samples, bit for bit, but the input is
/// checked and γ^dt computed once per sample, not once per k.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum<F, V, const N: usize> {
    means: [SoftmaxMean<F, V>; N],
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone, const N: usize> Spectrum<F, V, N> {
    /// One mean per entry of `ks`; `storage`'s length is the dimension.
    /// Errors: a NaN k, or γ outside (0, 1].
    pub fn new(ks: [f64; N], forgetting: Forgetting, storage: V) -> Result<Self, Error> {
        let mut means: [Option<SoftmaxMean<F, V>>; N] = core::array::from_fn(|_| None);
        for (slot, &k) in means.iter_mut().zip(ks.iter()) {
            *slot = Some(SoftmaxMean::new(k, forgetting, storage.clone())?);
        }
        Ok(Spectrum {
            means: filled(means),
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
        if let Some(first) = self.means.first() {
            // One rule for all: γ^dt once per sample.
            let decay = first.rule().decay(dt);
            for m in &mut self.means {
                m.update_unchecked(sensation, reward, dt, decay);
            }
        }
        Ok(())
    }

    /// The mean for the `i`-th k; `None` if `i ≥ N`.
    pub fn mean(&self, i: usize) -> Option<&[F]> {
        self.means.get(i).map(|m| m.mean())
    }

    /// The k of each mean, in the order given.
    pub fn ks(&self) -> [F; N] {
        core::array::from_fn(|i| self.means[i].scale())
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.means.first().map_or(0, |m| m.dim())
    }

    /// Samples learned so far.
    pub fn samples(&self) -> u64 {
        self.means.first().map_or(0, |m| m.samples())
    }
}

/// The array of a loop that filled every slot or returned an error.
fn filled<T, const N: usize>(slots: [Option<T>; N]) -> [T; N] {
    slots.map(|m| m.expect("filled"))
}

#[cfg(feature = "serde")]
impl<F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> Spectrum<F, V, N> {
    /// What a snapshot stores: the one rule, each k, and the running state of each mean.
    pub(crate) fn snapshot(&self) -> SpectrumSnapshot<F, &V, N> {
        SpectrumSnapshot {
            version: snapshot::VERSION,
            forgetting: self
                .means
                .first()
                .map_or(Forgetting::NONE, |m| m.forgetting()),
            ks: self.ks().map(crate::serde_scale::Scale::from_float),
            means: core::array::from_fn(|i| self.means[i].state()),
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
        let means = filled(means);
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
        Ok(Spectrum { means })
    }
}
