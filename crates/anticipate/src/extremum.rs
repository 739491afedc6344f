//! The memory of the extremes a trajectory reaches (eq. (7)).

use crate::normalizer::{
    concentrate, concentrate_lane, effective_samples, offset_lane, push_lane, push_lane_with,
    push_pair, toward, toward_lane, Decay, Normalizer,
};
#[cfg(feature = "serde")]
use crate::snapshot::{self, ExtremumState, SnapshotError, SnapshotField};
use crate::{check, Error, Float};

/// Eq. (7): for each component `j`, the mean of a trajectory `m_t[j]` weighted by
/// `dt·e^{l_j·m_t[j]}`, with no forgetting. `l > 0` tends to the trajectory's maximum,
/// `l < 0` to its minimum; `l = ±∞` is the running max/min exactly.
///
/// It is the same primitive as [`SoftmaxMean`](crate::SoftmaxMean), with the tracked value as
/// its own key, so each component has its own weight. One `l` serves every component (the
/// paper's); an [`Anticipator`](crate::Anticipator) built with one l per column
/// ([`Params::build_per_column`](crate::Params::build_per_column)) keeps those l itself and
/// gives them to its extremes at each update, so that they cost no memory here. Storage as
/// for `SoftmaxMean`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremumMemory<F, V> {
    /// The one l (the owner's per-column l, when it has them, are given at each update).
    scale: F,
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

    /// [`ExtremumMemory::new`] of a checked scale.
    pub(crate) fn with_scale(scale: F, storage: V) -> Self {
        // The normalisers start at 0, as a mean's does; the values are the storage's.
        let mut leads = storage.clone();
        leads.as_mut().fill(F::ZERO);
        ExtremumMemory {
            scale,
            masses: leads.clone(),
            concentrations: leads.clone(),
            leads,
            values: storage,
            samples: 0,
        }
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
        self.update_scaled(point, dt, None);
    }

    /// The update with, if `columns` is given, `sign·columns[j]` as component `j`'s scale
    /// instead of the one l (`sign` is that of the one l: maxima or minima).
    #[inline]
    pub(crate) fn update_scaled(&mut self, point: &[F], dt: F, columns: Option<&[F]>) {
        let leads = self.leads.as_mut();
        let masses = self.masses.as_mut();
        let values = self.values.as_mut();
        let concentrations = self.concentrations.as_mut();
        let scale = self.scale;
        let scale_of = |j: usize| match columns {
            Some(l) if scale < F::ZERO => -l[j],
            Some(l) => l[j],
            None => scale,
        };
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

    /// [`ExtremumMemory::update_scaled`] of a memory of maxima (`max`, scale l) and one of
    /// minima (`min`, scale −l) of the same trajectory, each component's pair sharing exps
    /// through [`push_pair`] and its cache `factors[j]`.
    #[inline]
    pub(crate) fn update_pair(
        max: &mut Self,
        min: &mut Self,
        point: &[F],
        dt: F,
        columns: Option<&[F]>,
        factors: &mut [F],
    ) {
        if max.samples == 0 || min.samples == 0 {
            max.update_scaled(point, dt, columns);
            min.update_scaled(point, dt, columns);
            factors.fill(F::NAN);
            return;
        }
        if max.dim() >= WIDE && F::SHARED_EXP_RANGE > F::ZERO {
            // Wide: the pair in loops the compiler vectorises, sharing exps.
            let scale = max.scale;
            match columns {
                Some(l) => Self::update_pair_lanes(max, min, point, dt, factors, |j| l[j]),
                None => Self::update_pair_lanes(max, min, point, dt, factors, |_| scale),
            }
            return;
        }
        if max.dim() >= WIDE {
            // Wide where nothing is shared (f32): each memory in vectorised loops.
            for memory in [max, min] {
                match columns {
                    Some(l) if memory.scale < F::ZERO => memory.update_lanes(point, dt, |j| -l[j]),
                    Some(l) => memory.update_lanes(point, dt, |j| l[j]),
                    None => {
                        let scale = memory.scale;
                        memory.update_lanes(point, dt, |_| scale)
                    }
                }
            }
            return;
        }
        let scale = max.scale;
        let (hi, lo) = (&mut *max, &mut *min);
        let (hi_leads, hi_masses) = (hi.leads.as_mut(), hi.masses.as_mut());
        let (hi_values, hi_conc) = (hi.values.as_mut(), hi.concentrations.as_mut());
        let (lo_leads, lo_masses) = (lo.leads.as_mut(), lo.masses.as_mut());
        let (lo_values, lo_conc) = (lo.values.as_mut(), lo.concentrations.as_mut());
        for j in 0..hi_values.len() {
            let mut up = Normalizer {
                lead: hi_leads[j],
                mass: hi_masses[j],
            };
            let mut down = Normalizer {
                lead: lo_leads[j],
                mass: lo_masses[j],
            };
            let l = columns.map_or(scale, |l| l[j]);
            // Eq. (7) forgets nothing.
            let (eta_hi, eta_lo) = push_pair(
                &mut up,
                &mut down,
                l,
                point[j],
                dt,
                Decay::NONE,
                &mut factors[j],
            );
            (hi_leads[j], hi_masses[j]) = (up.lead, up.mass);
            (lo_leads[j], lo_masses[j]) = (down.lead, down.mass);
            hi_values[j] = toward(hi_values[j], point[j], eta_hi);
            lo_values[j] = toward(lo_values[j], point[j], eta_lo);
            hi_conc[j] = concentrate(hi_conc[j], eta_hi);
            lo_conc[j] = concentrate(lo_conc[j], eta_lo);
        }
        max.samples = max.samples.saturating_add(1);
        min.samples = min.samples.saturating_add(1);
    }

    /// [`ExtremumMemory::update_pair`] of a wide pair (component `j` at scales
    /// `±scale_of(j)`), chunk by chunk in loops the compiler vectorises: the exps of
    /// [`push_pair`], shared as there, then both normalisers' steps ([`push_lane_with`]),
    /// then the values and concentrations.
    ///
    /// Where the key lies strictly between the leads (`d_hi ≤ 0`, `d_lo < 0`: the usual case
    /// once a trajectory has spread) the minimum's weight is `e^{−Δ}/e^{d_hi}`, one exp for
    /// the pair, with `factors[j] = e^{−Δ}` a function of the leads: `g(Δ) = e^{−Δ}` (by
    /// `Tuning::lane_weight`) where `0 ≤ Δ ≤ F::SHARED_EXP_RANGE` and l is finite, else ∞
    /// (never shared), NaN when not known. When one lead moves to the key, the exp computed
    /// for the other normaliser is `g` of the new leads, bit for bit (`Δ' = −d_lo` or
    /// `−d_hi`), so the cache is kept without another exp; it is recomputed only where it is
    /// NaN (the first update, after a restore, after both leads or a mass bound moved). So
    /// the results do not depend on whether the cache was known, and a restored learner
    /// continues with the same bits. (Not `push_pair`'s cache, whose exp and range differ: a
    /// learner's dimension decides which of the two it uses.) A chunk computes the second exp
    /// only if one of its components needs it.
    #[inline]
    fn update_pair_lanes(
        max: &mut Self,
        min: &mut Self,
        point: &[F],
        dt: F,
        factors: &mut [F],
        scale_of: impl Fn(usize) -> F,
    ) {
        // Chunks of 16, then of 8; a last one of fewer is padded to 8.
        let (dim, mut start) = (max.dim(), 0);
        while start < dim {
            let rest = dim - start;
            let n = if rest >= CHUNK {
                Self::pair_chunk_at::<CHUNK>(max, min, point, dt, factors, &scale_of, start, CHUNK);
                CHUNK
            } else {
                let n = rest.min(CHUNK / 2);
                Self::pair_chunk_at::<{ CHUNK / 2 }>(
                    max, min, point, dt, factors, &scale_of, start, n,
                );
                n
            };
            start += n;
        }
        // Saturating: a restored count may be the largest, and updates never panic.
        max.samples = max.samples.saturating_add(1);
        min.samples = min.samples.saturating_add(1);
    }

    /// Components `start..start + n` (`n ≤ N`) of [`ExtremumMemory::update_pair_lanes`]:
    /// in place when `n = N`, else in copies padded with zeros, which are computed and not
    /// kept.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn pair_chunk_at<const N: usize>(
        max: &mut Self,
        min: &mut Self,
        point: &[F],
        dt: F,
        factors: &mut [F],
        scale_of: &impl Fn(usize) -> F,
        start: usize,
        n: usize,
    ) {
        let end = start + n;
        let (hi_leads, hi_masses) = (max.leads.as_mut(), max.masses.as_mut());
        let (hi_values, hi_conc) = (max.values.as_mut(), max.concentrations.as_mut());
        let (lo_leads, lo_masses) = (min.leads.as_mut(), min.masses.as_mut());
        let (lo_values, lo_conc) = (min.values.as_mut(), min.concentrations.as_mut());
        if n == N {
            fn lanes<F, const N: usize>(v: &mut [F]) -> &mut [F; N] {
                v.try_into().expect("a whole chunk")
            }
            let mut scale = [F::ZERO; N];
            for (c, s) in scale.iter_mut().enumerate() {
                *s = scale_of(start + c);
            }
            let key = (&point[start..end]).try_into().expect("a whole chunk");
            pair_chunk(
                Lanes {
                    leads: lanes(&mut hi_leads[start..end]),
                    masses: lanes(&mut hi_masses[start..end]),
                    values: lanes(&mut hi_values[start..end]),
                    concentrations: lanes(&mut hi_conc[start..end]),
                },
                Lanes {
                    leads: lanes(&mut lo_leads[start..end]),
                    masses: lanes(&mut lo_masses[start..end]),
                    values: lanes(&mut lo_values[start..end]),
                    concentrations: lanes(&mut lo_conc[start..end]),
                },
                key,
                &scale,
                lanes(&mut factors[start..end]),
                dt,
                n,
            );
            return;
        }
        // Copied lane by lane: `copy_from_slice` of a length not known calls `memmove`,
        // which cost more than the chunk's arithmetic (measured).
        let pad = |v: &[F]| -> [F; N] {
            let mut copy = [F::ZERO; N];
            for (c, x) in copy.iter_mut().enumerate().take(n) {
                *x = v[start + c];
            }
            copy
        };
        let (mut a, mut b) = (pad(hi_leads), pad(hi_masses));
        let (mut c, mut d) = (pad(hi_values), pad(hi_conc));
        let (mut e, mut f) = (pad(lo_leads), pad(lo_masses));
        let (mut g, mut h) = (pad(lo_values), pad(lo_conc));
        let mut factor = pad(factors);
        let mut scale = [F::ONE; N];
        for (c, s) in scale.iter_mut().enumerate().take(n) {
            *s = scale_of(start + c);
        }
        pair_chunk(
            Lanes {
                leads: &mut a,
                masses: &mut b,
                values: &mut c,
                concentrations: &mut d,
            },
            Lanes {
                leads: &mut e,
                masses: &mut f,
                values: &mut g,
                concentrations: &mut h,
            },
            &pad(point),
            &scale,
            &mut factor,
            dt,
            n,
        );
        for i in 0..n {
            let j = start + i;
            (hi_leads[j], hi_masses[j], hi_values[j], hi_conc[j]) = (a[i], b[i], c[i], d[i]);
            (lo_leads[j], lo_masses[j], lo_values[j], lo_conc[j]) = (e[i], f[i], g[i], h[i]);
            factors[j] = factor[i];
        }
    }

    /// Eq. (7) after the first point, component `j` at the scale `scale_of(j)`, chunk by
    /// chunk: the normalisers in one loop the compiler vectorises ([`push_lane`]), then the
    /// values and concentrations in another.
    #[inline]
    fn update_lanes(&mut self, point: &[F], dt: F, scale_of: impl Fn(usize) -> F) {
        const CHUNK: usize = 16;
        let leads = self.leads.as_mut();
        let masses = self.masses.as_mut();
        let values = self.values.as_mut();
        let concentrations = self.concentrations.as_mut();
        for start in (0..values.len()).step_by(CHUNK) {
            let end = values.len().min(start + CHUNK);
            let (old_leads, old_masses) = (chunk(&leads[start..end]), chunk(&masses[start..end]));
            let mut rates = [F::ZERO; CHUNK];
            let mut unusual = false;
            for (c, j) in (start..end).enumerate() {
                // Eq. (7) forgets nothing: a decay of 1.
                let (lead, mass, ratio, usual) = push_lane(
                    old_leads[c],
                    old_masses[c],
                    scale_of(j),
                    point[j],
                    dt,
                    F::ONE,
                );
                (leads[j], masses[j], rates[c]) = (lead, mass, ratio);
                unusual |= !usual;
            }
            if unusual {
                // Redone from the state before, where the mass left its bounds.
                for (c, j) in (start..end).enumerate() {
                    let (scale, lead, mass) = (scale_of(j), old_leads[c], old_masses[c]);
                    if !push_lane(lead, mass, scale, point[j], dt, F::ONE).3 {
                        let mut normalizer = Normalizer { lead, mass };
                        rates[c] = normalizer.push_lane_slow(scale, point[j], dt, Decay::NONE);
                        (leads[j], masses[j]) = (normalizer.lead, normalizer.mass);
                    }
                }
            }
            for (c, j) in (start..end).enumerate() {
                values[j] = toward_lane(values[j], point[j], rates[c]);
                concentrations[j] = concentrate_lane(concentrations[j], rates[c]);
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

    /// The scale l (of every component, unless its owner gives one per column).
    pub fn scale(&self) -> F {
        self.scale
    }

    /// Points taken so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// `ln S̃_j`, the log of component `j`'s normaliser of eq. (7) (`Σ_i dt_i·e^{l·m_i[j]}`);
    /// `None` before any point, past the dimension, or at l = ±∞ (where the normaliser is
    /// kept relative to the extreme). Eq. (7) forgets nothing, so the weight of a stretch of
    /// the trajectory stays what it was: its share of the whole is `e^{ln S̃_then − ln S̃_now}`.
    pub fn log_normalizer(&self, j: usize) -> Option<F> {
        self.log_normalizer_at(j, self.scale)
    }

    /// [`ExtremumMemory::log_normalizer`] of a component whose scale is `scale`.
    pub(crate) fn log_normalizer_at(&self, j: usize, scale: F) -> Option<F> {
        if self.samples == 0 || j >= self.dim() || !scale.is_finite() {
            return None;
        }
        Some(scale * self.leads.as_ref()[j] + self.masses.as_ref()[j].ln())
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

/// From this many components on, [`ExtremumMemory::update_pair`] updates the pair in
/// vectorised loops ([`ExtremumMemory::update_pair_lanes`], or in f32, where nothing is
/// shared, each memory by [`ExtremumMemory::update_lanes`]) instead of component by
/// component (`push_pair`), which is faster for a few components and slower for many.
const WIDE: usize = 8;

/// The lanes of an [`ExtremumMemory`]'s state for one chunk of `N` components.
struct Lanes<'a, F, const N: usize> {
    leads: &'a mut [F; N],
    masses: &'a mut [F; N],
    values: &'a mut [F; N],
    concentrations: &'a mut [F; N],
}

/// Components per chunk of [`ExtremumMemory::update_pair_lanes`] (and half as many for the
/// last ones).
const CHUNK: usize = 16;

/// One chunk of [`ExtremumMemory::update_pair_lanes`]: the maxima `hi` (scales `scale`)
/// and minima `lo` (scales `−scale`) of the points `key`, the pairs' caches `factor`; the
/// first `n` lanes are components (the others are computed and not kept). Every loop runs
/// over the whole chunk, so that it vectorises without a remainder.
#[inline(always)]
fn pair_chunk<F: Float, const N: usize>(
    hi: Lanes<'_, F, N>,
    lo: Lanes<'_, F, N>,
    key: &[F; N],
    scale: &[F; N],
    factor: &mut [F; N],
    dt: F,
    n: usize,
) {
    let (range, infinity) = (F::SHARED_EXP_RANGE, F::INFINITY);
    // g(Δ) of new leads whose Δ is `minus_delta`'s negation, given e^{minus_delta}. The
    // tests are float compares (l > 0 here), not `is_finite`'s integer one, which SSE2
    // cannot do on two lanes.
    let cached = |e: F, minus_delta: F, scale: F| {
        if (minus_delta <= F::ZERO) & (minus_delta >= -range) & (scale < infinity) {
            e
        } else {
            infinity
        }
    };
    // (Loops, not `array::from_fn`, which is not always inlined.)
    let (mut d_hi, mut d_lo, mut e_hi) = ([F::ZERO; N], [F::ZERO; N], [F::ZERO; N]);
    let mut unknown = false;
    for c in 0..N {
        d_hi[c] = offset_lane(hi.leads[c], scale[c], key[c]);
        d_lo[c] = offset_lane(lo.leads[c], -scale[c], key[c]);
        e_hi[c] = d_hi[c].lane_weight();
        unknown |= factor[c].is_nan();
    }
    if unknown {
        for c in 0..N {
            let delta = scale[c] * (hi.leads[c] - lo.leads[c]);
            let fresh = cached(delta.lane_weight(), -delta, scale[c]);
            factor[c] = if factor[c].is_nan() { fresh } else { factor[c] };
        }
    }
    // Where the minimum's weight needs no exp of its own: shared, or 1 (the key at its lead).
    let shared = |c: usize| (d_hi[c] <= F::ZERO) & (d_lo[c] < F::ZERO) & (factor[c] < infinity);
    let mut all_shared = true;
    for (c, &d) in d_lo.iter().enumerate() {
        all_shared &= shared(c) | (d == F::ZERO);
    }
    let mut e_lo = [F::ZERO; N];
    if all_shared {
        for c in 0..N {
            let quotient = factor[c] / e_hi[c];
            e_lo[c] = if d_lo[c] == F::ZERO { F::ONE } else { quotient };
        }
    } else {
        for c in 0..N {
            let quotient = factor[c] / e_hi[c];
            let own = d_lo[c].lane_weight();
            e_lo[c] = if shared(c) { quotient } else { own };
        }
    }
    // The state before, for the rare step redone below.
    let old = (*hi.leads, *hi.masses, *lo.leads, *lo.masses);
    let (mut rate_hi, mut rate_lo) = ([F::ZERO; N], [F::ZERO; N]);
    let (mut unusual, mut moved) = (false, false);
    for c in 0..N {
        // Eq. (7) forgets nothing: a decay of 1.
        let (x, one) = (key[c], F::ONE);
        let up = push_lane_with(old.0[c], old.1[c], x, dt, one, d_hi[c], e_hi[c]);
        let down = push_lane_with(old.2[c], old.3[c], x, dt, one, d_lo[c], e_lo[c]);
        (hi.leads[c], hi.masses[c], rate_hi[c]) = (up.0, up.1, up.2);
        (lo.leads[c], lo.masses[c], rate_lo[c]) = (down.0, down.1, down.2);
        // (Lanes past `n` may set it too: the check below is of the components.)
        unusual |= !(up.3 & down.3);
        moved |= (d_hi[c] > F::ZERO) | (d_lo[c] > F::ZERO);
    }
    if moved {
        for c in 0..N {
            let (up, down) = (d_hi[c] > F::ZERO, d_lo[c] > F::ZERO);
            let moved_lo = cached(e_hi[c], d_hi[c], scale[c]);
            let moved_hi = cached(e_lo[c], d_lo[c], scale[c]);
            let kept = if down { moved_lo } else { factor[c] };
            let kept = if up { moved_hi } else { kept };
            factor[c] = if up & down { F::NAN } else { kept };
        }
    }
    if unusual {
        // Redone from the state before, with its own exp, where a mass left its bounds.
        for c in 0..n {
            let (s, x, one) = (scale[c], key[c], F::ONE);
            let usual_hi = push_lane_with(old.0[c], old.1[c], x, dt, one, d_hi[c], e_hi[c]).3;
            let usual_lo = push_lane_with(old.2[c], old.3[c], x, dt, one, d_lo[c], e_lo[c]).3;
            if !usual_hi {
                let mut normalizer = Normalizer {
                    lead: old.0[c],
                    mass: old.1[c],
                };
                rate_hi[c] = normalizer.push_lane_slow(s, x, dt, Decay::NONE);
                (hi.leads[c], hi.masses[c]) = (normalizer.lead, normalizer.mass);
            }
            if !usual_lo {
                let mut normalizer = Normalizer {
                    lead: old.2[c],
                    mass: old.3[c],
                };
                rate_lo[c] = normalizer.push_lane_slow(-s, x, dt, Decay::NONE);
                (lo.leads[c], lo.masses[c]) = (normalizer.lead, normalizer.mass);
            }
            if !(usual_hi & usual_lo) {
                factor[c] = F::NAN;
            }
        }
    }
    for c in 0..N {
        hi.values[c] = toward_lane(hi.values[c], key[c], rate_hi[c]);
        lo.values[c] = toward_lane(lo.values[c], key[c], rate_lo[c]);
        hi.concentrations[c] = concentrate_lane(hi.concentrations[c], rate_hi[c]);
        lo.concentrations[c] = concentrate_lane(lo.concentrations[c], rate_lo[c]);
    }
}

/// Up to 16 values, copied into an array.
#[inline]
fn chunk<F: Float>(values: &[F]) -> [F; 16] {
    let mut copy = [F::ZERO; 16];
    copy[..values.len()].copy_from_slice(values);
    copy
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

    /// The memory of a checked scale (and, when its owner has them, of the per-column l
    /// `columns`, whose sign it takes) in the state `state`, if updates could have produced
    /// that state; errors name the field, in the part `at`.
    pub(crate) fn restore(
        scale: F,
        columns: Option<&[F]>,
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
        let scale_of = |j: usize| columns.map_or(scale, |l| l[j]);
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
        Ok(ExtremumMemory {
            scale,
            leads,
            masses,
            values,
            samples,
            concentrations: known,
        })
    }
}
