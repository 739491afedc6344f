//! The paper's whole system: desired and avoided sensations and their four extremes.

use crate::forgetting::{DecayMemo, Rule};
use crate::normalizer::PairFactors;
#[cfg(feature = "serde")]
use crate::snapshot::{self, AnticipatorSnapshot, SnapshotError, SnapshotField};
use crate::{check, Error, ExtremumMemory, Float, Forgetting, Output, SoftmaxMean};

/// The [`Output::name`] of each of [`Output::ALL`]: the names of the six sensations an
/// [`Anticipator`] learns, in the order of [`Anticipator::outputs`].
pub const OUTPUTS: [&str; 6] = {
    let mut names = [""; 6];
    let mut i = 0;
    while i < names.len() {
        names[i] = Output::ALL[i].name();
        i += 1;
    }
    names
};

/// Parameters of an [`Anticipator`], checked by [`Params::build`].
///
/// Defaults are the paper's section 3: k = 400, l = 0.1, γ = 0.9, with the `Discount` rule
/// (the one that behaves as the paper's Fig. 10 describes; see [`Forgetting`]).
///
/// Set them with the builder methods, read them (or set them) as fields. Nothing is
/// checked until [`build`](Params::build). The type is `#[non_exhaustive]`, so it is made
/// with [`Params::new`] (or `Default`), not with a struct literal.
///
/// ```
/// use anticipate::{Forgetting, Params};
/// let mut p = Params::new().k(4.0);
/// assert_eq!((p.k, p.l, p.forgetting), (4.0, 0.1, Forgetting::Discount { gamma: 0.9 }));
/// p.l = f64::INFINITY;
/// assert!(p.build::<f32, _>([0.0; 2]).is_ok());
/// assert!(p.k(-1.0).build::<f32, _>([0.0; 2]).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Params {
    /// k, see [`Params::k()`].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_scale"))]
    pub k: f64,
    /// l, see [`Params::l()`].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_scale"))]
    pub l: f64,
    /// The forgetting rule, see [`Params::forgetting()`].
    pub forgetting: Forgetting,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            k: 400.0,
            l: 0.1,
            forgetting: Forgetting::Discount { gamma: 0.9 },
        }
    }
}

impl Params {
    /// The defaults (see the type's docs).
    pub fn new() -> Self {
        Self::default()
    }

    /// k > 0 (+∞ allowed), default 400: desired sensations weigh `e^{k·r}`, avoided ones
    /// `e^{−k·r}`. Larger k trusts rare large rewards over frequent small ones (section 2).
    pub fn k(mut self, k: f64) -> Self {
        self.k = k;
        self
    }

    /// l > 0 (+∞ allowed), default 0.1: the extremes weigh `e^{±l·S̄}` (eq. (7)). Choose
    /// l·(range of S) ≫ 1 for sharp extremes; the paper uses 0.1 for S in 0–500.
    pub fn l(mut self, l: f64) -> Self {
        self.l = l;
        self
    }

    /// The forgetting rule of both means, default `Discount { gamma: 0.9 }`; γ ∈ (0, 1].
    pub fn forgetting(mut self, forgetting: Forgetting) -> Self {
        self.forgetting = forgetting;
        self
    }

    /// Checks the parameters as [`Params::build`] does for `f64`, without building: the
    /// one check a program needs before it starts work. Errors name the parameter and value.
    pub fn validate(self) -> Result<Params, Error> {
        self.check::<f64>()?;
        Ok(self)
    }

    /// Checks the parameters and builds a learner whose sensations have `storage.len()`
    /// components. Errors name the bad parameter and its value.
    pub fn build<F: Float, V>(self, storage: V) -> Result<Anticipator<F, V>, Error>
    where
        V: AsRef<[F]> + AsMut<[F]> + Clone,
    {
        let (k, l, rule) = self.check::<F>()?;
        Ok(Anticipator {
            params: self,
            desired: SoftmaxMean::with_rule(k, rule, storage.clone()),
            avoided: SoftmaxMean::with_rule(-k, rule, storage.clone()),
            desired_max: ExtremumMemory::with_scale(l, storage.clone()),
            desired_min: ExtremumMemory::with_scale(-l, storage.clone()),
            avoided_max: ExtremumMemory::with_scale(l, storage.clone()),
            pair_factors: PairFactors::unknown(&storage),
            avoided_min: ExtremumMemory::with_scale(-l, storage),
            l_columns: None,
            decay_memo: DecayMemo::default(),
        })
    }

    /// Checks the parameters and builds a learner whose extremes have one l per component:
    /// component `j` of the maxima weighs `e^{l[j]·S̄_j}`, of the minima `e^{−l[j]·S̄_j}`
    /// (eq. (7) with its l per column, so columns of different units get the same
    /// `l·range`; `docs/parameters.md`). `l` has one value > 0 (+∞ allowed) per component
    /// of `storage`; [`Params::l`] is then only recorded, not used. Errors name the bad
    /// parameter and its value, or the lengths that differ.
    ///
    /// ```
    /// use anticipate::Params;
    /// let a = Params::new().build_per_column::<f64, _>([0.0; 2], &[0.1, 20.0])?;
    /// assert_eq!((a.l_of(0), a.l_of(1)), (Some(0.1), Some(20.0)));
    /// assert!(Params::new().build_per_column::<f64, _>([0.0; 2], &[0.1]).is_err());
    /// # Ok::<(), anticipate::Error>(())
    /// ```
    pub fn build_per_column<F: Float, V>(
        self,
        storage: V,
        l: &[f64],
    ) -> Result<Anticipator<F, V>, Error>
    where
        V: AsRef<[F]> + AsMut<[F]> + Clone,
    {
        self.build_columns(storage, l.iter().copied(), l.len())
    }

    /// [`Params::build_per_column`] of `len` values of l given one by one.
    pub(crate) fn build_columns<F: Float, V>(
        self,
        storage: V,
        l: impl Iterator<Item = f64>,
        len: usize,
    ) -> Result<Anticipator<F, V>, Error>
    where
        V: AsRef<[F]> + AsMut<[F]> + Clone,
    {
        let columns = column_scales(l, len, &storage)?;
        let mut learner = self.build(storage)?;
        learner.l_columns = Some(columns);
        Ok(learner)
    }

    /// k, l and the rule in the learner's precision, or the first out of range.
    fn check<F: Float>(self) -> Result<(F, F, Rule<F>), Error> {
        let k = check::positive_scale("k", self.k)?;
        let l = check::positive_scale("l", self.l)?;
        Ok((k, l, self.forgetting.validate()?))
    }
}

/// One l per component, checked, in storage like `like`.
fn column_scales<F: Float, V>(
    l: impl Iterator<Item = f64>,
    len: usize,
    like: &V,
) -> Result<V, Error>
where
    V: AsRef<[F]> + AsMut<[F]> + Clone,
{
    let dim = like.as_ref().len();
    if len != dim {
        return Err(Error::DimensionMismatch {
            expected: dim,
            found: len,
        });
    }
    let mut columns = like.clone();
    for (j, lj) in l.enumerate() {
        let l: F = check::positive_scale("l", lj)?;
        if !l.is_finite() {
            // A snapshot stores these as numbers; l = ∞ for every column is `Params::l`.
            return Err(Error::InvalidParameter {
                name: "l",
                value: lj,
                expected: "a finite number > 0 for one l per column",
            });
        }
        columns.as_mut()[j] = l;
    }
    Ok(columns)
}

/// The learning system of the paper: from each (sensation S, reward r[, duration dt]) it
/// updates the desired sensation `S̄^{k,γ}`, the avoided sensation `S̄^{−k,γ}` (eq. (6)),
/// then, at the same step, the extremes each of them reaches, `Ŝ^{±k,γ,±l}` (eq. (7)).
///
/// ```
/// use anticipate::Params;
/// let mut robot = Params::new().build::<f64, _>([0.0; 1])?;
/// for t in 0..2000 {
///     let s = 250.0 + 200.0 * (t as f64 * 0.01).sin();          // sweeping distance
///     let r = (-((s - 425.0) / 20.0_f64).powi(2)).exp();        // a reward near 425
///     robot.update(&[s], r)?;
/// }
/// assert!((robot.desired_max()[0] - 425.0).abs() < 15.0);
/// # Ok::<(), anticipate::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Anticipator<F, V> {
    params: Params,
    desired: SoftmaxMean<F, V>,
    avoided: SoftmaxMean<F, V>,
    desired_max: ExtremumMemory<F, V>,
    desired_min: ExtremumMemory<F, V>,
    avoided_max: ExtremumMemory<F, V>,
    avoided_min: ExtremumMemory<F, V>,
    /// One l per column ([`Params::build_per_column`]), given to the extremes at each
    /// update; `None`: `params.l` for all.
    l_columns: Option<V>,
    decay_memo: DecayMemo<F>,
    pair_factors: PairFactors<F, V>,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> Anticipator<F, V> {
    /// Learns one sample of duration 1. On error nothing has changed.
    pub fn update(&mut self, sensation: &[F], reward: F) -> Result<(), Error> {
        check::sensation(sensation, self.dim())?;
        check::reward(reward)?;
        self.update_unchecked(sensation, reward, F::ONE);
        Ok(())
    }

    /// Learns one sample that lasted `dt > 0`. On error nothing has changed.
    pub fn update_dt(&mut self, sensation: &[F], reward: F, dt: F) -> Result<(), Error> {
        check::sample(sensation, self.dim(), reward, dt)?;
        self.update_unchecked(sensation, reward, dt);
        Ok(())
    }

    fn update_unchecked(&mut self, sensation: &[F], reward: F, dt: F) {
        // One rule for both means, so the decay γ^dt is computed once.
        let decay = self.desired.rule().decay_memo(dt, &mut self.decay_memo);
        // k and −k see the same reward, l and −l the same mean: each pair shares its exps.
        let shared = &mut self.pair_factors;
        SoftmaxMean::update_pair(
            &mut self.desired,
            &mut self.avoided,
            sensation,
            reward,
            dt,
            decay,
            &mut shared.means,
        );
        // Eq. (7) follows the means at the same step, so it sees S̄_t, not S̄_{t−1}.
        let columns = self.l_columns.as_ref().map(|l| l.as_ref());
        ExtremumMemory::update_pair(
            &mut self.desired_max,
            &mut self.desired_min,
            self.desired.mean(),
            dt,
            columns,
            shared.desired.as_mut(),
        );
        ExtremumMemory::update_pair(
            &mut self.avoided_max,
            &mut self.avoided_min,
            self.avoided.mean(),
            dt,
            columns,
            shared.avoided.as_mut(),
        );
    }

    /// The parameters it was built with.
    pub fn params(&self) -> Params {
        self.params
    }

    /// The l of component `j`'s extremes ([`Params::l`], or its own with
    /// [`Params::build_per_column`]); `None` past the dimension.
    pub fn l_of(&self, j: usize) -> Option<F> {
        if j >= self.dim() {
            return None;
        }
        Some(match &self.l_columns {
            Some(l) => l.as_ref()[j],
            None => self.desired_max.scale(),
        })
    }

    /// Whether each component has its own l ([`Params::build_per_column`]).
    pub fn is_per_column(&self) -> bool {
        self.l_columns.is_some()
    }

    /// Kish's effective sample size behind one of the six learned sensations, component
    /// `j` (the means weigh whole sensations, so every `j` gives theirs): how many equally
    /// weighted rows it rests on. `None` before any sample, past the dimension, or for a
    /// learner restored from a snapshot that did not record it.
    pub fn effective_samples(&self, output: Output, j: usize) -> Option<F> {
        if j >= self.dim() {
            return None;
        }
        match output {
            Output::Desired => self.desired.effective_samples(),
            Output::Avoided => self.avoided.effective_samples(),
            Output::DesiredMax => self.desired_max.effective_samples(j),
            Output::DesiredMin => self.desired_min.effective_samples(j),
            Output::AvoidedMax => self.avoided_max.effective_samples(j),
            Output::AvoidedMin => self.avoided_min.effective_samples(j),
        }
    }

    /// `ln S̃`, the log of eq. (7)'s normaliser of one of the four extremes, component `j`
    /// (see [`ExtremumMemory::log_normalizer`]): `None` for the desired and avoided
    /// sensations, before any sample, past the dimension, or at l = ±∞.
    pub fn extreme_log_normalizer(&self, output: Output, j: usize) -> Option<F> {
        let (memory, sign) = match output {
            Output::Desired | Output::Avoided => return None,
            Output::DesiredMax => (&self.desired_max, F::ONE),
            Output::DesiredMin => (&self.desired_min, -F::ONE),
            Output::AvoidedMax => (&self.avoided_max, F::ONE),
            Output::AvoidedMin => (&self.avoided_min, -F::ONE),
        };
        memory.log_normalizer_at(j, sign * self.l_of(j)?)
    }

    /// Number of components of a sensation.
    pub fn dim(&self) -> usize {
        self.desired.dim()
    }

    /// Samples learned so far.
    pub fn samples(&self) -> u64 {
        self.desired.samples()
    }

    /// One of the six learned sensations.
    pub fn get(&self, output: Output) -> &[F] {
        match output {
            Output::Desired => self.desired.mean(),
            Output::Avoided => self.avoided.mean(),
            Output::DesiredMax => self.desired_max.value(),
            Output::DesiredMin => self.desired_min.value(),
            Output::AvoidedMax => self.avoided_max.value(),
            Output::AvoidedMin => self.avoided_min.value(),
        }
    }

    /// The six learned sensations, in the order of [`Output::ALL`] (and of [`OUTPUTS`]).
    pub fn outputs(&self) -> [&[F]; 6] {
        Output::ALL.map(|o| self.get(o))
    }

    /// The desired sensation `S̄^{k,γ}`.
    pub fn desired(&self) -> &[F] {
        self.get(Output::Desired)
    }

    /// The avoided sensation `S̄^{−k,γ}`.
    pub fn avoided(&self) -> &[F] {
        self.get(Output::Avoided)
    }

    /// The largest value the desired sensation reached, `Ŝ^{k,γ,l}`.
    pub fn desired_max(&self) -> &[F] {
        self.get(Output::DesiredMax)
    }

    /// The smallest value the desired sensation reached, `Ŝ^{k,γ,−l}`.
    pub fn desired_min(&self) -> &[F] {
        self.get(Output::DesiredMin)
    }

    /// The largest value the avoided sensation reached, `Ŝ^{−k,γ,l}`.
    pub fn avoided_max(&self) -> &[F] {
        self.get(Output::AvoidedMax)
    }

    /// The smallest value the avoided sensation reached, `Ŝ^{−k,γ,−l}`.
    pub fn avoided_min(&self) -> &[F] {
        self.get(Output::AvoidedMin)
    }

    /// The desired-sensation learner itself.
    pub fn desired_mean(&self) -> &SoftmaxMean<F, V> {
        &self.desired
    }

    /// The avoided-sensation learner itself.
    pub fn avoided_mean(&self) -> &SoftmaxMean<F, V> {
        &self.avoided
    }
}

#[cfg(feature = "serde")]
impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> Anticipator<F, V> {
    /// What a snapshot stores: the parameters as given and the running state of each part.
    pub(crate) fn snapshot(&self) -> AnticipatorSnapshot<F, &V> {
        AnticipatorSnapshot {
            version: snapshot::VERSION,
            params: self.params,
            l_columns: self.l_columns.as_ref(),
            desired: self.desired.state(),
            avoided: self.avoided.state(),
            desired_max: self.desired_max.state(),
            desired_min: self.desired_min.state(),
            avoided_max: self.avoided_max.state(),
            avoided_min: self.avoided_min.state(),
        }
    }

    /// The learner a snapshot stands for, rebuilt as [`Params::build`] builds it, if updates
    /// could have produced it; errors name the first field that is out of range or
    /// disagrees with another.
    pub(crate) fn restore(saved: AnticipatorSnapshot<F, V>) -> Result<Self, SnapshotError>
    where
        V: Clone,
    {
        snapshot::check_version(saved.version)?;
        let params = saved.params;
        let (k, l, rule) =
            snapshot::parameter(SnapshotField::part("params", None), params.check::<F>())?;
        let part = |name| SnapshotField::part(name, None);
        // One l per column when the snapshot has them.
        let l_columns = match &saved.l_columns {
            None => None,
            Some(columns) => {
                let given = columns.as_ref();
                Some(snapshot::parameter(
                    part("l_columns"),
                    column_scales(given.iter().map(|l| l.to_f64()), given.len(), columns),
                )?)
            }
        };
        let columns = l_columns.as_ref().map(|l: &V| l.as_ref());
        for (name, e) in [
            ("desired_max", &saved.desired_max),
            ("desired_min", &saved.desired_min),
            ("avoided_max", &saved.avoided_max),
            ("avoided_min", &saved.avoided_min),
        ] {
            if let Some(c) = columns {
                let values = (part(name).field("values"), e.values.as_ref().len() as u64);
                snapshot::same((part("l_columns"), c.len() as u64), values)?;
            }
        }
        let (hi, lo) = (l, -l);
        let pair_factors = PairFactors::unknown(&saved.desired.mean);
        let learner = Anticipator {
            params,
            desired: SoftmaxMean::restore(k, rule, saved.desired, part("desired"))?,
            avoided: SoftmaxMean::restore(-k, rule, saved.avoided, part("avoided"))?,
            desired_max: ExtremumMemory::restore(
                hi,
                columns,
                saved.desired_max,
                part("desired_max"),
            )?,
            desired_min: ExtremumMemory::restore(
                lo,
                columns,
                saved.desired_min,
                part("desired_min"),
            )?,
            avoided_max: ExtremumMemory::restore(
                hi,
                columns,
                saved.avoided_max,
                part("avoided_max"),
            )?,
            avoided_min: ExtremumMemory::restore(
                lo,
                columns,
                saved.avoided_min,
                part("avoided_min"),
            )?,
            pair_factors,
            l_columns,
            decay_memo: DecayMemo::default(),
        };
        // One dimension and one count for all, those of the desired sensation.
        let field = |part_name, name| part(part_name).field(name);
        let dim = (field("desired", "mean"), learner.dim() as u64);
        let samples = (field("desired", "samples"), learner.samples());
        snapshot::same(
            (field("avoided", "mean"), learner.avoided.dim() as u64),
            dim,
        )?;
        snapshot::same(
            (field("avoided", "samples"), learner.avoided.samples()),
            samples,
        )?;
        for (name, e) in [
            ("desired_max", &learner.desired_max),
            ("desired_min", &learner.desired_min),
            ("avoided_max", &learner.avoided_max),
            ("avoided_min", &learner.avoided_min),
        ] {
            snapshot::same((field(name, "values"), e.dim() as u64), dim)?;
            snapshot::same((field(name, "samples"), e.samples()), samples)?;
        }
        Ok(learner)
    }
}
