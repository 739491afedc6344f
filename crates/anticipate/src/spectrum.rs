//! Several desired (or avoided) sensations at once, one per k (section 2).

use crate::forgetting::Rule;
use crate::normalizer::{blend, push, start};
use crate::{check, Error, Float, Forgetting};

/// `N` softmax-weighted means of one sensation stream, one per value of k, sharing one
/// forgetting rule: "a range of desired sensations, from the ones often obtained but
/// predicting small rewards to the ones rarely obtained but predicting high reward"
/// (section 2). Negative k give avoided sensations.
///
/// Equivalent to `N` [`SoftmaxMean`](crate::SoftmaxMean)s fed the same samples, bit for bit,
/// but the input is checked and γ^dt computed once per sample, not once per k.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: Float + serde::Serialize, V: serde::Serialize",
        deserialize = "F: Float + serde::Deserialize<'de>, V: serde::Deserialize<'de>"
    ))
)]
pub struct Spectrum<F, V, const N: usize> {
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::scales"))]
    scales: [F; N],
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    leads: [F; N],
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    masses: [F; N],
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    means: [V; N],
    rule: Rule<F>,
    samples: u64,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone, const N: usize> Spectrum<F, V, N> {
    /// One mean per entry of `ks`; `storage`'s length is the dimension.
    /// Errors: a NaN k, or γ outside (0, 1].
    pub fn new(ks: [f64; N], forgetting: Forgetting, storage: V) -> Result<Self, Error> {
        let mut scales = [F::ZERO; N];
        for (s, &k) in scales.iter_mut().zip(ks.iter()) {
            *s = check::scale("k", k)?;
        }
        Ok(Spectrum {
            scales,
            leads: [F::ZERO; N],
            masses: [F::ZERO; N],
            means: core::array::from_fn(|_| storage.clone()),
            rule: forgetting.validate()?,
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
        check::sensation(sensation, self.dim())?;
        check::reward(reward)?;
        check::duration(dt)?;
        let decay = self.rule.decay(dt);
        for i in 0..N {
            let eta = if self.samples == 0 {
                start(
                    &mut self.leads[i],
                    &mut self.masses[i],
                    self.scales[i],
                    reward,
                    dt,
                );
                F::ONE
            } else {
                let ratio = push(
                    &mut self.leads[i],
                    &mut self.masses[i],
                    self.scales[i],
                    reward,
                    dt,
                    decay,
                    self.rule,
                );
                self.rule.rate(ratio)
            };
            blend(self.means[i].as_mut(), sensation, eta);
        }
        self.samples += 1;
        Ok(())
    }

    /// The mean for the `i`-th k; `None` if `i ≥ N`.
    pub fn mean(&self, i: usize) -> Option<&[F]> {
        self.means.get(i).map(|m| m.as_ref())
    }

    /// The k of each mean, in the order given.
    pub fn ks(&self) -> &[F; N] {
        &self.scales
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
