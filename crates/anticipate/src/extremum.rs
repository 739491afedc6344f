//! The memory of the extremes a trajectory reaches (eq. (7)).

use crate::normalizer::{concentrate, effective_samples, toward, Decay, Normalizer};
#[cfg(feature = "serde")]
use crate::snapshot::{self, ExtremumState, SnapshotError, SnapshotField};
use crate::{check, Error, Float};

/// Eq. (7): for each component `j`, the mean of a trajectory `m_t[j]` weighted by
/// `dt·e^{l_j·m_t[j]}`, with no forgetting. `l > 0` tends to the trajectory's maximum,
/// `l < 0` to its minimum; `l = ±∞` is the running max/min exactly.
///
/// It is the same primitive as [`SoftmaxMean`](crate::SoftmaxMean), with the tracked value as
/// its own key, so each component has its own weight. One `l` serves every component
/// ([`ExtremumMemory::new`], the paper's), or each has its own
/// ([`ExtremumMemory::per_component`]: a sensation whose columns have different units needs
/// l·(range of the column) alike in each, see `docs/parameters.md`). Storage as for
/// `SoftmaxMean`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremumMemory<F, V> {
    /// The one l, or that of component 0 when `scales` holds one per component.
    scale: F,
    /// One l per component, when they differ (`per_component`).
    scales: Option<V>,
    leads: V,
    masses: V,
    values: V,
    samples: u64,
    /// Per component, as `SoftmaxMean`'s concentration (Σ a_i², NaN when unknown).
    concentrations: V,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone> ExtremumMemory<F, V> {
    /// A memory of the maxima (`l > 0`) or minima (`l < 0`); `storage`'s length is the
    /// dimension. Errors: `l` NaN or 0 (which would be a plain mean, not an extremum).
    pub fn new(l: f64, storage: V) -> Result<Self, Error> {
        Ok(Self::with_scale(check::extremum_scale(l)?, storage))
    }

    /// A memory whose component `j` weighs `e^{l[j]·m[j]}`: `l` has one value per
    /// component of `storage`, all of one sign (all maxima or all minima). Errors: a
    /// length other than the dimension, an `l[j]` NaN or 0, or signs that differ.
    pub fn per_component(l: &[f64], storage: V) -> Result<Self, Error> {
        let dim = storage.as_ref().len();
        if l.len() != dim {
            return Err(Error::DimensionMismatch {
                expected: dim,
                found: l.len(),
            });
        }
        let mut scales = storage.clone();
        for (s, &lj) in scales.as_mut().iter_mut().zip(l) {
            *s = check::extremum_scale(lj)?;
        }
        if let Some(&first) = l.first() {
            if let Some(&other) = l.iter().find(|&&lj| (lj > 0.0) != (first > 0.0)) {
                return Err(Error::InvalidParameter {
                    name: "l",
                    value: other,
                    expected: "the sign of every other component's l (all maxima or all minima)",
                });
            }
        }
        Ok(Self::with_scales(scales, storage))
    }

    /// [`ExtremumMemory::new`] of a checked scale.
    pub(crate) fn with_scale(scale: F, storage: V) -> Self {
        // The normalisers start at 0, as a mean's does; the values are the storage's.
        let mut leads = storage.clone();
        leads.as_mut().fill(F::ZERO);
        ExtremumMemory {
            scale,
            scales: None,
            masses: leads.clone(),
            concentrations: leads.clone(),
            leads,
            values: storage,
            samples: 0,
        }
    }

    /// [`ExtremumMemory::per_component`] of checked scales (`scales` as long as `storage`).
    pub(crate) fn with_scales(scales: V, storage: V) -> Self {
        let first = scales.as_ref().first().copied().unwrap_or(F::ONE);
        let mut memory = Self::with_scale(first, storage);
        memory.scales = Some(scales);
        memory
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
        let concentrations = self.concentrations.as_mut();
        let scales = self.scales.as_ref().map(|s| s.as_ref());
        let scale_of = |j: usize| scales.map_or(self.scale, |s| s[j]);
        // Each component has a normaliser of its own, its (lead, mass) kept in two `V`s.
        if self.samples == 0 {
            for j in 0..values.len() {
                let mut normalizer = Normalizer::default();
                normalizer.start(scale_of(j), point[j], dt);
                (leads[j], masses[j]) = (normalizer.lead, normalizer.mass);
                values[j] = point[j];
                concentrations[j] = F::ONE;
            }
        } else {
            for j in 0..values.len() {
                let mut normalizer = Normalizer {
                    lead: leads[j],
                    mass: masses[j],
                };
                // Eq. (7) forgets nothing.
                let eta = normalizer.push(scale_of(j), point[j], dt, Decay::NONE);
                (leads[j], masses[j]) = (normalizer.lead, normalizer.mass);
                values[j] = toward(values[j], point[j], eta);
                concentrations[j] = concentrate(concentrations[j], eta);
            }
        }
        // Saturating: a restored count may be the largest, and updates never panic.
        self.samples = self.samples.saturating_add(1);
    }

    /// The remembered extremes, one per component.
    pub fn value(&self) -> &[F] {
        self.values.as_ref()
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.values.as_ref().len()
    }

    /// The scale l (that of component 0 when each component has its own: see
    /// [`ExtremumMemory::scale_of`]).
    pub fn scale(&self) -> F {
        self.scale
    }

    /// The scale l of component `j` (`None` past the dimension).
    pub fn scale_of(&self, j: usize) -> Option<F> {
        if j >= self.dim() {
            return None;
        }
        Some(self.scales.as_ref().map_or(self.scale, |s| s.as_ref()[j]))
    }

    /// Whether each component has its own l ([`ExtremumMemory::per_component`]).
    pub fn is_per_component(&self) -> bool {
        self.scales.is_some()
    }

    /// Points taken so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Kish's effective sample size of component `j`'s extreme (as
    /// [`SoftmaxMean::effective_samples`](crate::SoftmaxMean::effective_samples)): how many
    /// points of the trajectory it rests on. `None` before any point, past the dimension, or
    /// when restored from a snapshot that did not record it.
    pub fn effective_samples(&self, j: usize) -> Option<F> {
        let c = *self.concentrations.as_ref().get(j)?;
        effective_samples(self.samples, c)
    }
}

#[cfg(feature = "serde")]
impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> ExtremumMemory<F, V> {
    /// The running state, for a snapshot.
    pub(crate) fn state(&self) -> ExtremumState<&V> {
        let known = !self.concentrations.as_ref().iter().any(|c| c.is_nan());
        ExtremumState {
            leads: &self.leads,
            masses: &self.masses,
            values: &self.values,
            samples: self.samples,
            concentrations: known.then_some(&self.concentrations),
        }
    }

    /// The per-component scales, for a snapshot (`None` when one l serves all).
    pub(crate) fn scales(&self) -> Option<&V> {
        self.scales.as_ref()
    }

    /// The memory of checked scales (one, or `scales` per component) in the state `state`,
    /// if updates could have produced that state; errors name the field, in the part `at`.
    pub(crate) fn restore(
        scale: F,
        scales: Option<V>,
        state: ExtremumState<V>,
        at: SnapshotField,
    ) -> Result<Self, SnapshotError>
    where
        V: Clone,
    {
        let ExtremumState {
            leads,
            masses,
            values,
            samples,
            concentrations,
        } = state;
        let dim = (at.field("values"), values.as_ref().len() as u64);
        for (name, v) in [("leads", &leads), ("masses", &masses)] {
            snapshot::same((at.field(name), v.as_ref().len() as u64), dim)?;
        }
        if let Some(c) = &concentrations {
            snapshot::same((at.field("concentrations"), c.as_ref().len() as u64), dim)?;
        }
        let scale_of = |j: usize| scales.as_ref().map_or(scale, |s| s.as_ref()[j]);
        if samples == 0 {
            // As `with_scale` leaves them; the values are the storage's contents.
            snapshot::zeros(at.field("leads"), leads.as_ref())?;
            snapshot::zeros(at.field("masses"), masses.as_ref())?;
        } else {
            snapshot::finite(at.field("leads"), leads.as_ref())?;
            for (j, &mass) in masses.as_ref().iter().enumerate() {
                snapshot::mass(at.field("masses"), Some(j), mass, scale_of(j))?;
            }
            snapshot::finite(at.field("values"), values.as_ref())?;
        }
        let mut known = leads.clone();
        for j in 0..known.as_ref().len() {
            let recorded = concentrations.as_ref().map(|c| c.as_ref()[j]);
            known.as_mut()[j] =
                snapshot::concentration(at.field("concentrations"), Some(j), recorded, samples)?;
        }
        // As `with_scales` keeps it: the one l, or that of component 0.
        let scale = scales
            .as_ref()
            .and_then(|s| s.as_ref().first().copied())
            .unwrap_or(scale);
        Ok(ExtremumMemory {
            scale,
            scales,
            leads,
            masses,
            values,
            samples,
            concentrations: known,
        })
    }
}
