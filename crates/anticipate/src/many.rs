//! As many rewards and punishments as there are: successive detections of desired and
//! avoided sensations (the paper's Fig. 12), each kept as a sensation *vector* with its
//! reward level.
//!
//! # The algorithm
//!
//! The paper's conclusion: "using successive detections of desired and avoided rewards,
//! robots can anticipate as many rewards as we want" (Fig. 12). Its Figs. 5–6 show why the
//! forgetting mean moves from one local maximum to the next: each time it leaves one, that
//! one was a desired sensation. Here the detections are made explicit, one after the other,
//! along the agent's own trajectory:
//!
//! 1. **Smoothing.** The sensation and the reward are smoothed together by the same
//!    primitive with k = 0 (the plain mean of eqs. (2)–(3)) and a short leaky memory
//!    (`smoothing` = γ_s, the `Discount` rule): reward noise then cannot make excursions,
//!    and since both are smoothed alike, a smoothed reward stays paired with the smoothed
//!    sensation it was received at.
//! 2. **Alternating detection.** While the smoothed reward climbs, a *desired* candidate
//!    (eq. (4), k > 0, no forgetting, restarted at each switch) follows the sensation of
//!    the best reward of the climb, and its level (the same weighted mean of the reward).
//!    Once the reward has fallen by `prominence` below that level *and* below half-way down
//!    to the level the climb started from, the peak is detected; an *avoided* candidate
//!    (k < 0) then follows the descent to its trough in the same way, and so on: a
//!    hysteresis on the reward, with the paper's weighted means as the read-out of each
//!    extreme. A run that *begins* on a bump (an agent started at its reward, walking off)
//!    has no climb before its first peak, and its background has seen nothing but the
//!    fall when the reward is one prominence down: that first extreme is judged later,
//!    once the typical reward has come within half a prominence of the fall's bottom (or
//!    at the next extreme, if that comes first), and its width is measured where the fall
//!    passed half-way down to the base then known (`Fall`: the fall's distances at depths
//!    of 1, 2, 4, … 128 prominences). A run that begins in a pit is the mirror: the start
//!    is held as a trough once the reward has risen a prominence above it. Such a first
//!    extreme joins its entry as a detection half as high (its unsmoothed first reward
//!    stands above what passes give), so that passes over the bump replace it. Measured
//!    limit: a run that begins 0.2 above a plateau and dips back to it over 20 steps keeps
//!    its start as a reward (the background settled in the dip); a dip of 10 steps does
//!    not (`tests/many.rs`).
//! 3. **Keeping what is worth it.** A peak at least `prominence` above the typical reward
//!    is an anticipated *reward*; a trough at least `prominence` below it an anticipated
//!    *punishment*. The typical reward is the background the bumps rise from
//!    (`background.rs`): where the smoothed reward spends half of the time within one
//!    prominence (a plateau: the paper's corridor between its boxes, an arena with a few
//!    bumps, a background of −1 per step with goals at 0), its median (P², Jain & Chlamtac
//!    1985); where rewards cover the time instead (a corridor dense with bumps), the level
//!    it is below a tenth of the time (`background`), raised by what reward noise alone
//!    would lower that quantile by. Dips at the typical level are detected but not kept;
//!    in a corridor dense with bumps, a dip between them is kept (as a weak punishment,
//!    as the paper's avoided sensation marks the space between its two boxes, Fig. 10)
//!    only where it lies a prominence below that low background. (States
//!    of snapshot version 1 used a stochastic-approximation median, Robbins & Monro 1951,
//!    which the median of a plateau replaces: it started at the first reward and moved by
//!    steps shrinking like 1/t, so a run that started on a bump kept a typical reward
//!    above the lower bumps for thousands of samples; such states continue with it.)
//! 4. **Merging by the bump's width.** Each detection estimates the width σ of its bump
//!    from the half-height fall (the sensation moved by d while the reward fell to a share
//!    q of its height above the start: σ = d / √(−2 ln q), exact for a Gaussian profile
//!    along a straight path, whatever the offset of the path from the centre). A detection
//!    of level h joins an entry of level H (heights above the typical reward) when their
//!    distance is at most σ·(`merge_widths` + √(2 ln(H/h))): the second term is how far
//!    from the centre a graze of level h can be on a bump of height H. Joining is eq. (4)
//!    again, with the detection's level as the key and k as the scale: the entry moves to
//!    the strongest detection, and averages detections of equal level (two passes over one
//!    peak under sensor noise).
//! 5. **Uninformative sensors.** Each detection also measures how far each component
//!    spreads over its bump (the sensations weighted by the squared height above the
//!    bump's base). A component that spreads over bumps about as much as over the whole run
//!    (a quarter of the run's spread is the bar; decided by the entries' visits once there
//!    are 3) does not tell where rewards are, and is left out of the distances above, so
//!    noise sensors neither split one bump's detections into many entries nor merge
//!    others'. An entry's value on such a component is that of its best detection.
//! 6. **Memory.** A fixed capacity `N`; when it is full, a new entry replaces the weakest
//!    one if it is stronger. Entries that are not confirmed again are kept (the paper's
//!    point: remember what is not recent), with the time they were last confirmed;
//!    `forget_after` drops those older than that.
//!
//! Where this departs from the text: the paper finds extremes of the forgetting means by
//! eq. (7) per component, which in two dimensions pairs coordinates that never occurred
//! together; here each extreme is the weighted mean of whole sensation vectors, and the
//! forgetting of eq. (6) is replaced by the explicit restart of a candidate at each switch.

use crate::background::Background;
use crate::normalizer::{blend, Decay};
use crate::{check, Error, Float, Forgetting, SoftmaxMean};

/// An anticipated reward (a sensation to reach) or punishment (one to avoid).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Kind {
    /// A peak of the reward: a desired sensation.
    Reward,
    /// A trough of the reward: an avoided sensation.
    Punishment,
}

impl Kind {
    /// `"reward"` or `"punishment"`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Reward => "reward",
            Kind::Punishment => "punishment",
        }
    }

    /// +1 for a reward, −1 for a punishment: the sign of its k.
    fn sign(self) -> f64 {
        match self {
            Kind::Reward => 1.0,
            Kind::Punishment => -1.0,
        }
    }
}

/// Parameters of [`ManyRewards`], checked by [`ManyParams::build`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct ManyParams {
    /// k > 0, default 400 (the paper's): the scale of the weights e^{±k·r} of the desired
    /// and avoided candidates, and of the detections merged into an entry.
    pub k: f64,
    /// Reward units, > 0, default 0.1: how far the reward must fall after a peak (rise
    /// after a trough) for it to count, and how far from the typical reward a peak or trough
    /// must be to be kept. Below the smoothed reward noise it would count noise.
    pub prominence: f64,
    /// γ_s ∈ (0, 1), default 0.7: the leaky memory that smooths sensation and reward (a
    /// sample's weight falls by γ_s per unit of time). Larger smooths more and lags more.
    pub smoothing: f64,
    /// The slack, in estimated bump widths, within which two detections of equal level are
    /// one entry: a number > 0, default 1.
    pub merge_widths: f64,
    /// Entries not confirmed for longer than this (in units of time, the sum of the
    /// durations) are forgotten: a number > 0, default +∞ (never).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_scale"))]
    pub forget_after: f64,
    /// The share of the samples whose smoothed reward lies below the *typical* reward
    /// (the background that peaks and troughs are measured against): a number in (0, 1),
    /// default 0.1. States saved before it existed (snapshot version 1) used the median
    /// (0.5), and read back so.
    #[cfg_attr(feature = "serde", serde(default = "ManyParams::median"))]
    pub background: f64,
}

impl Default for ManyParams {
    fn default() -> Self {
        ManyParams {
            k: 400.0,
            prominence: 0.1,
            smoothing: 0.7,
            merge_widths: 1.0,
            forget_after: f64::INFINITY,
            background: 0.1,
        }
    }
}

impl ManyParams {
    /// The defaults (see each field).
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets k.
    pub fn k(mut self, k: f64) -> Self {
        self.k = k;
        self
    }

    /// Sets the prominence.
    pub fn prominence(mut self, prominence: f64) -> Self {
        self.prominence = prominence;
        self
    }

    /// Sets the smoothing γ_s.
    pub fn smoothing(mut self, smoothing: f64) -> Self {
        self.smoothing = smoothing;
        self
    }

    /// Sets the merge slack, in widths.
    pub fn merge_widths(mut self, merge_widths: f64) -> Self {
        self.merge_widths = merge_widths;
        self
    }

    /// Sets the share of the samples below the typical reward.
    pub fn background(mut self, background: f64) -> Self {
        self.background = background;
        self
    }

    /// The background of version-1 states: the median.
    #[cfg(feature = "serde")]
    fn median() -> f64 {
        0.5
    }

    /// Sets the time after which an unconfirmed entry is forgotten.
    pub fn forget_after(mut self, forget_after: f64) -> Self {
        self.forget_after = forget_after;
        self
    }

    /// Checks every parameter; errors name it and its value.
    pub fn validate(self) -> Result<ManyParams, Error> {
        let bad = |name, value, expected| Error::InvalidParameter {
            name,
            value,
            expected,
        };
        if !(self.k > 0.0 && self.k.is_finite()) {
            return Err(bad("k", self.k, "a finite number > 0"));
        }
        if !(self.prominence > 0.0 && self.prominence.is_finite()) {
            return Err(bad("prominence", self.prominence, "a finite number > 0"));
        }
        if !(self.smoothing > 0.0 && self.smoothing < 1.0) {
            return Err(bad("smoothing", self.smoothing, "a number in (0, 1)"));
        }
        if !(self.merge_widths > 0.0 && self.merge_widths.is_finite()) {
            return Err(bad(
                "merge_widths",
                self.merge_widths,
                "a finite number > 0",
            ));
        }
        // 1 − p must differ from 1 too: P²'s markers are placed at p/2, p, (1 + p)/2, and a
        // snapshot of markers that coincide does not read back (1e-20, a cold test).
        if !(self.background > 0.0 && self.background < 1.0 && 1.0 - self.background < 1.0) {
            return Err(bad(
                "background",
                self.background,
                "a number in (0, 1), at least 1.2e-16 (1 − it must differ from 1)",
            ));
        }
        if !(self.forget_after > 0.0) {
            return Err(bad(
                "forget_after",
                self.forget_after,
                "a number > 0 (+∞ allowed)",
            ));
        }
        Ok(self)
    }

    /// Checks the parameters and builds a learner of capacity `N` whose sensations have
    /// `storage.len()` components.
    pub fn build<F: Float, V, const N: usize>(
        self,
        storage: V,
    ) -> Result<ManyRewards<F, V, N>, Error>
    where
        V: AsRef<[F]> + AsMut<[F]> + Clone,
    {
        let p = self.validate()?;
        let smooth = Forgetting::Discount { gamma: p.smoothing };
        Ok(ManyRewards {
            version: SNAPSHOT_VERSION,
            params: p,
            smooth_s: SoftmaxMean::new(0.0, smooth, storage.clone())?,
            smooth_r: F::ZERO,
            typical: F::ZERO,
            typical_estimate: Some(Background::new(p.background, p.smoothing, p.prominence)),
            climbing: true,
            place: SoftmaxMean::new(p.k, Forgetting::NONE, storage.clone())?,
            level: F::ZERO,
            start_level: F::ZERO,
            extreme: F::ZERO,
            extreme_time: F::ZERO,
            clock: F::ZERO,
            pending: None,
            entries: core::array::from_fn(|_| Anticipation::empty(p.k, storage.clone())),
            scratch: storage.clone(),
            pending_spread: storage.clone(),
            global: SoftmaxMean::new(0.0, Forgetting::NONE, storage.clone())?,
            global_sq: storage.clone(),
            origin: storage.clone(),
            bump: SoftmaxMean::new(2.0, Forgetting::NONE, storage.clone())?,
            bump_sq: storage.clone(),
            bump_origin: storage.clone(),
            squares: storage,
        })
    }
}

/// One anticipated reward or punishment.
#[derive(Clone, Debug, PartialEq)]
pub struct Anticipation<F, V> {
    /// Whether the slot holds an entry (slots are allocated once, when the learner is built).
    used: bool,
    kind: Kind,
    /// The detections' sensations, weighted by e^{±k·level} (eq. (4)).
    place: SoftmaxMean<F, V>,
    /// The detections' [level, width], weighted the same way: blended at the place's rates
    /// (the same keys give the same weights, so a mean of its own would repeat its exps).
    level: [F; 2],
    /// The detections' spread of each component over their bump, at the same rates.
    spread: V,
    weight: F,
    visits: u64,
    last_seen: F,
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> Anticipation<F, V> {
    fn empty(k: f64, storage: V) -> Self
    where
        V: Clone,
    {
        Anticipation {
            used: false,
            kind: Kind::Reward,
            spread: storage.clone(),
            place: SoftmaxMean::new(k, Forgetting::NONE, storage).expect("k was checked"),
            level: [F::ZERO; 2],
            weight: F::ZERO,
            visits: 0,
            last_seen: F::ZERO,
        }
    }

    /// Makes the slot a new entry, of the detection `m` at `x`.
    fn start(&mut self, k: f64, x: &[F], spread: &[F], m: &Measured<F>) {
        self.used = true;
        self.kind = m.kind;
        let k = k * m.kind.sign();
        self.place.reset(k);
        self.weight = F::ZERO;
        self.visits = 0;
        self.last_seen = m.time;
        self.confirm(x, spread, m);
    }

    /// One more detection: eq. (4) with the detection's level as the key.
    fn confirm(&mut self, x: &[F], spread: &[F], m: &Measured<F>) {
        let eta = self.place.update_unchecked(x, m.key, F::ONE, Decay::NONE);
        blend(self.spread.as_mut(), spread, eta);
        blend(&mut self.level, &[m.level, m.width], eta);
        self.weight = saturating_add(self.weight, m.height);
        self.visits += 1;
        if m.time > self.last_seen {
            self.last_seen = m.time;
        }
    }

    /// Takes in the evidence of a weaker entry of the same bump, which then goes: the
    /// stronger one's place and level stand (eq. (4) at k = 400 would give the weaker
    /// detections no weight next to them).
    fn absorb(&mut self, other: &mut Self) {
        self.weight = saturating_add(self.weight, other.weight);
        self.visits += other.visits;
        if other.last_seen > self.last_seen {
            self.last_seen = other.last_seen;
        }
        other.used = false;
    }

    /// A reward or a punishment.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// Where it is: the sensation to reach (or avoid).
    pub fn sensation(&self) -> &[F] {
        self.place.mean()
    }

    /// Its reward level, in the reward's units.
    pub fn reward(&self) -> F {
        self.level[0]
    }

    /// The width σ of its bump, in sensation units, as estimated from the detections.
    pub fn width(&self) -> F {
        self.level[1]
    }

    /// How far each component spreads over its bump (the detections' reward-weighted
    /// standard deviation, weighted as the place is): small on the components that tell
    /// where it is, about the whole run's spread on uninformative ones.
    pub fn spread(&self) -> &[F] {
        self.spread.as_ref()
    }

    /// The evidence for it: the sum over its detections of their height above the
    /// typical reward (below, for a punishment).
    pub fn weight(&self) -> F {
        self.weight
    }

    /// How many detections confirmed it.
    pub fn visits(&self) -> u64 {
        self.visits
    }

    /// The time it was last confirmed (the sum of the durations up to that detection's
    /// best sample; with durations of 1, the sample's index from 0).
    pub fn last_seen(&self) -> F {
        self.last_seen
    }
}

/// Many anticipated rewards and punishments, up to `N` of them, each a sensation vector with
/// its reward level (see the module docs for the algorithm).
///
/// ```
/// use anticipate::{Kind, ManyParams};
///
/// // A corridor with four rewards of different sizes, swept back and forth.
/// let bumps = [(60.0, 1.0), (190.0, 0.5), (320.0, 0.8), (450.0, 0.35)];
/// let mut learner = ManyParams::new().build::<f64, _, 16>([0.0])?;
/// for t in 0..800 {
///     let phase = (t * 5) % 1000;
///     let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
///     let r: f64 = bumps
///         .iter()
///         .map(|&(c, h)| h * (-0.5 * ((s - c) / 20.0_f64).powi(2)).exp())
///         .fold(0.0, f64::max);
///     learner.update(&[s], r)?;
/// }
/// let found: Vec<f64> = learner.ranked(Kind::Reward).map(|a| a.sensation()[0]).collect();
/// assert_eq!(found.len(), 4);
/// assert!((found[0] - 60.0).abs() < 10.0); // the largest first
/// # Ok::<(), anticipate::Error>(())
/// ```
///
/// Means fed the same keys at the same times share their rates: each such group keeps one
/// [`SoftmaxMean`] whole and its companions as mean vectors blended at its rates (the
/// smoothed reward with the smoothed sensation, the candidate's level with its place, the
/// mean squares with their means, an entry's level and spread with its place). A snapshot
/// writes every companion as a whole mean, as versions before did (`many/stored.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct ManyRewards<F, V, const N: usize> {
    /// The snapshot format's version (see `many/stored.rs`).
    version: u32,
    params: ManyParams,
    smooth_s: SoftmaxMean<F, V>,
    /// The smoothed reward, at `smooth_s`'s rates.
    smooth_r: F,
    /// The typical reward: the running `background` quantile of the smoothed reward.
    typical: F,
    /// Its estimate (P²); `None` in states of snapshot version 1, whose typical reward is
    /// the stochastic-approximation median of `follow_median`.
    typical_estimate: Option<Background>,
    /// Looking for a peak (desired candidate) or a trough (avoided candidate).
    climbing: bool,
    place: SoftmaxMean<F, V>,
    /// The candidate's level (its mean reward, weighted as its place), at `place`'s rates.
    level: F,
    /// The level of the extreme before this one (the trough a climb started from).
    start_level: F,
    /// The exact best (worst) smoothed reward of the current candidate, and when it was.
    extreme: F,
    extreme_time: F,
    clock: F,
    entries: [Anticipation<F, V>; N],
    /// A detected extreme waiting for its width to be measured; its place is `scratch`,
    /// its spread per component `pending_spread`.
    pending: Option<Detection<F>>,
    /// Room for one sensation, so that no update allocates.
    scratch: V,
    pending_spread: V,
    /// Every smoothed sensation's mean and mean square about `origin` (eqs. (2)–(3)): the
    /// spread of each component over the whole run.
    global: SoftmaxMean<F, V>,
    global_sq: V,
    origin: V,
    /// The current candidate's sensations weighted by how far the reward has risen (or
    /// fallen) from the start of its climb: the spread of each component over one bump.
    bump: SoftmaxMean<F, V>,
    bump_sq: V,
    bump_origin: V,
    /// Room for the squares fed to the two mean squares.
    squares: V,
}

/// The version of [`ManyRewards`]' snapshot format.
const SNAPSHOT_VERSION: u32 = 2;

/// A detection with its width measured, as it joins an entry.
struct Measured<F> {
    kind: Kind,
    /// The key of eq. (4) as it joins an entry: its level, or for the first extreme of a
    /// run that began on its bump, half-way down to its base (`ManyRewards::settle`).
    key: F,
    level: F,
    width: F,
    /// |level − typical reward|.
    height: F,
    time: F,
}

/// An extreme detected but not yet measured.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Detection<F> {
    kind: Kind,
    level: F,
    /// The level of the extreme before it: the bottom of its bump.
    base: F,
    time: F,
    /// Set for the first extreme of a run that began on its bump: when the reward has
    /// fallen by one prominence, the learner has seen neither the bump's bottom nor a
    /// background to judge it by. It is judged once the typical reward has seen the fall
    /// (`ManyRewards::follow_fall`); meanwhile `base` is meaningless.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    fall: Option<Fall<F>>,
}

/// Rungs of a [`Fall`]: depths of one to 2⁷ prominences below the extreme.
const RUNGS: usize = 8;

impl<F: Float> Fall<F> {
    /// No rung reached yet.
    fn unset() -> Self {
        Fall {
            distance: [-F::ONE; RUNGS],
            reward: [F::ZERO; RUNGS],
        }
    }

    /// Whether updates could have recorded this fall from an extreme of `kind` at `level`:
    /// the rungs reached come first, each at a finite distance ≥ 0 and a reward at least
    /// its depth past the level (the test that recorded it); the others are unset.
    #[cfg(feature = "serde")]
    pub(crate) fn recordable(&self, kind: Kind, level: F, prominence: F) -> bool {
        let sign = F::from_f64(kind.sign());
        let mut unset = false;
        for j in 0..RUNGS {
            let (d, r) = (self.distance[j], self.reward[j]);
            if d == -F::ONE && r == F::ZERO {
                unset = true;
            } else if unset
                || !(d >= F::ZERO && d.is_finite() && (level - r) * sign >= rung(prominence, j))
            {
                return false;
            }
        }
        true
    }
}

/// The depth of rung `j` of a [`Fall`]: p·2^j, by doubling (exact in binary floats).
fn rung<F: Float>(p: F, j: usize) -> F {
    (0..j).fold(p, |r, _| r + r)
}

/// The fall from an extreme whose base is not known yet: where the reward first fell
/// p·2^j below it (p the prominence), as the distance from the extreme and the reward then
/// (−1 and 0: not yet). For a bump up to 2⁸ prominences high, whatever its base turns out
/// to be, one rung lies within a factor 2 of half-way down to it, where the width is
/// measured as for other extremes; on a higher bump the deepest rung is nearer its top.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Fall<F> {
    distance: [F; RUNGS],
    reward: [F; RUNGS],
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone, const N: usize> ManyRewards<F, V, N> {
    /// Learns one sample of duration 1. On error nothing has changed.
    pub fn update(&mut self, sensation: &[F], reward: F) -> Result<(), Error> {
        self.update_dt(sensation, reward, F::ONE)
    }

    /// Learns one sample that lasted `dt > 0`. On error nothing has changed.
    pub fn update_dt(&mut self, sensation: &[F], reward: F, dt: F) -> Result<(), Error> {
        self.learn(sensation, reward, dt, true)
    }

    /// Learns one sample that lasted `dt > 0`, as [`update_dt`](Self::update_dt), but
    /// leaves the typical reward where it is: for a learner whose owner chose to be where
    /// the sample was taken (an agent approaching or staying at a goal), so that the
    /// background the peaks and troughs are measured against stays that of the samples it
    /// did not choose. An agent that stays at its best reward would otherwise make that
    /// reward the typical one, and stop seeing it as a reward. On error nothing has changed.
    pub fn update_dt_keeping_background(
        &mut self,
        sensation: &[F],
        reward: F,
        dt: F,
    ) -> Result<(), Error> {
        self.learn(sensation, reward, dt, false)
    }

    fn learn(&mut self, sensation: &[F], reward: F, dt: F, background: bool) -> Result<(), Error> {
        check::sample(sensation, self.dim(), reward, dt)?;
        let decay = self.smooth_s.rule().decay(dt);
        let eta = self
            .smooth_s
            .update_unchecked(sensation, F::ZERO, dt, decay);
        self.smooth_r = blend_one(self.smooth_r, reward, eta);
        let r = self.smooth_r;
        if self.global.samples() == 0 {
            self.origin.as_mut().copy_from_slice(self.smooth_s.mean());
        }
        squares_about(
            self.smooth_s.mean(),
            self.origin.as_ref(),
            self.squares.as_mut(),
        );
        let eta = self
            .global
            .update_unchecked(self.smooth_s.mean(), F::ZERO, dt, Decay::NONE);
        blend(self.global_sq.as_mut(), self.squares.as_ref(), eta);
        if self.place.samples() == 0 {
            self.typical = r;
            self.follow_background(reward, r, dt, background);
            self.start_level = r;
            self.restart(r, dt);
        } else {
            self.follow(r, dt);
            self.follow_background(reward, r, dt, background);
        }
        // The clock is the time at which the next sample starts (the sum of the durations
        // so far): a detection is dated by the start of its best sample.
        // Saturating: durations near the largest float must leave a finite clock.
        self.clock = saturating_add(self.clock, dt);
        self.forget();
        Ok(())
    }

    /// Feeds the current candidate, or detects its extreme and starts the next one; then
    /// measures the width of a detected extreme whose fall has reached half its height.
    fn follow(&mut self, r: F, dt: F) {
        let level = self.level;
        let p = F::from_f64(self.params.prominence);
        let passed = if self.climbing {
            r <= level - p
        } else {
            r >= level + p
        };
        if passed {
            // This sample did not feed the candidate.
            let began_with_run = self.began_with_run(1);
            if self.pending.is_some_and(|d| d.fall.is_some()) {
                // The next extreme came first: this one's base is its level.
                self.judge_fall(Some(level));
            }
            if self.pending.is_some() {
                // The next extreme came before the fall reached half height (two bumps close
                // together): the width is measured down to this extreme instead.
                let d = self.relevant_distance(
                    self.scratch.as_ref(),
                    self.place.mean(),
                    self.pending_spread.as_ref(),
                    self.pending_spread.as_ref(),
                );
                self.settle(d, level, false);
            }
            self.detect(level, began_with_run);
            self.climbing = !self.climbing;
            self.start_level = level;
            self.restart(r, dt);
        } else {
            let x = self.smooth_s.mean();
            let eta = self.place.update_unchecked(x, r, dt, Decay::NONE);
            self.level = blend_one(self.level, r, eta);
            self.feed_bump(r, dt);
            let better = if self.climbing {
                r > self.extreme
            } else {
                r < self.extreme
            };
            if better {
                let before = self.extreme;
                self.extreme = r;
                self.extreme_time = self.clock;
                // The mirror of a first peak: a run that began in a pit and climbs out of
                // it. The first candidate is a climb, so the start is judged as a trough
                // once the reward has risen a prominence above it.
                let began_with_run = self.began_with_run(0);
                let rise = self.start_level + p;
                if self.climbing
                    && began_with_run
                    && self.pending.is_none()
                    && self.typical_estimate.is_some()
                    && before < rise
                    && r >= rise
                {
                    self.hold_start_as_trough();
                }
            }
        }
        self.follow_fall(r);
        if let Some(d) = self.pending.as_ref().filter(|d| d.fall.is_none()) {
            let mid = half(d.level, d.base);
            let fallen = match d.kind {
                Kind::Reward => r <= mid,
                Kind::Punishment => r >= mid,
            };
            if fallen {
                let dist = self.relevant_distance(
                    self.scratch.as_ref(),
                    self.smooth_s.mean(),
                    self.pending_spread.as_ref(),
                    self.pending_spread.as_ref(),
                );
                self.settle(dist, r, false);
            }
        }
    }

    /// The typical reward after the sample of reward `raw`, smoothed `r`: the background
    /// (a low quantile, corrected for noise: `background.rs`), or, in a version-1 state,
    /// the stochastic-approximation median (whose first value is the first reward).
    fn follow_background(&mut self, raw: F, r: F, dt: F, feed: bool) {
        match &mut self.typical_estimate {
            Some(b) if feed => {
                b.push(raw.to_f64(), r.to_f64());
                self.typical = F::from_f64(b.value());
            }
            Some(b) => b.hold(raw.to_f64()),
            None if feed && self.smooth_s.samples() > 1 => self.follow_median(r, dt),
            None => {}
        }
    }

    /// The streaming median of version-1 states: a step towards each new value, never past it, shrinking like
    /// 1/t (the Robbins–Monro schedule) so that it settles on the median of the whole run,
    /// as eq. (2) settles on its mean. The first step is an eighth of the prominence, so
    /// that the first bump cannot lift it by more than about 1.6 prominences.
    fn follow_median(&mut self, r: F, dt: F) {
        let p = F::from_f64(self.params.prominence);
        let eight = F::from_f64(8.0);
        let step = p / eight * (eight / (eight + self.clock)) * dt;
        let t = self.typical;
        self.typical = if r > t {
            if t + step < r {
                t + step
            } else {
                r
            }
        } else if t - step > r {
            t - step
        } else {
            r
        };
    }

    /// Starts a candidate of the current direction at the current sample.
    fn restart(&mut self, r: F, dt: F) {
        let k = self.params.k * if self.climbing { 1.0 } else { -1.0 };
        // Same storage, new scale: the candidate forgets the previous extreme.
        self.place.reset(k);
        let eta = self
            .place
            .update_unchecked(self.smooth_s.mean(), r, dt, Decay::NONE);
        self.level = blend_one(self.level, r, eta);
        self.bump.reset(2.0);
        self.bump_origin
            .as_mut()
            .copy_from_slice(self.smooth_s.mean());
        self.feed_bump(r, dt);
        self.extreme = r;
        self.extreme_time = self.clock;
    }

    /// The candidate's sensation weighted by w², w the reward's height above the bottom of
    /// its bump (the paper's reference \[7\] weighs sensations by the reward itself; squared,
    /// a long stretch of background with a little noise does not add up to a bump): the
    /// primitive with scale 2 and key ln w.
    fn feed_bump(&mut self, r: F, dt: F) {
        let base = self.base();
        let w = if self.climbing { r - base } else { base - r };
        let (tiny, huge) = (F::from_f64(1e-30), F::from_f64(1e30));
        let key = clamp(w, tiny, huge).ln();
        squares_about(
            self.smooth_s.mean(),
            self.bump_origin.as_ref(),
            self.squares.as_mut(),
        );
        let eta = self
            .bump
            .update_unchecked(self.smooth_s.mean(), key, dt, Decay::NONE);
        blend(self.bump_sq.as_mut(), self.squares.as_ref(), eta);
    }

    /// The bottom of the current candidate's bump: where its climb (fall) started, or the
    /// typical reward if that is higher (lower). A climb out of a punishment starts at the
    /// punishment's level, but the bump of the reward only rises from the background.
    fn base(&self) -> F {
        let (s, t) = (self.start_level, self.typical);
        match (self.climbing, s > t) {
            (true, true) | (false, false) => s,
            _ => t,
        }
    }

    /// The standard deviation of component `j`: over the current bump, or the whole run.
    fn spread_of(mean: &SoftmaxMean<F, V>, sq: &V, origin: &[F], j: usize) -> F {
        let m = mean.mean()[j] - origin[j];
        let var = sq.as_ref()[j] - m * m;
        if var > F::ZERO {
            var.sqrt()
        } else {
            F::ZERO
        }
    }

    /// Whether component `j` tells where a reward is. A component that spreads over a bump
    /// about as much as over the whole run (an uninformative sensor) does not; the bar, a
    /// quarter of the run's spread, sits between a bump's width and the spread of a few
    /// noisy samples. Decided by the entries held (by visits, a majority under the bar)
    /// once they have 3 visits between them, so that one wide graze cannot decide it;
    /// before that by the two spreads `a` and `b` being compared.
    fn relevant(&self, j: usize, a: F, b: F) -> bool {
        let (bar, verdict) = self.verdict(j);
        judged(bar, verdict, a, b)
    }

    /// What [`relevant`](Self::relevant) decides for component `j` before the two spreads
    /// are compared: the bar, and the entries' verdict once they have 3 visits.
    fn verdict(&self, j: usize) -> (F, Option<bool>) {
        let run = Self::spread_of(&self.global, &self.global_sq, self.origin.as_ref(), j);
        let bar = run / F::from_f64(4.0);
        let (mut under, mut all) = (0u64, 0u64);
        for e in self.entries.iter().filter(|e| e.used) {
            all = all.saturating_add(e.visits);
            if e.spread.as_ref()[j] < bar {
                under = under.saturating_add(e.visits);
            }
        }
        (bar, (all >= 3).then_some(under > all / 2))
    }

    /// The distance between `x` and `y` over the relevant components (all of them when
    /// none is, as at the start of a run).
    fn relevant_distance(&self, x: &[F], y: &[F], a: &[F], b: &[F]) -> F {
        let d = x.len();
        let any = (0..d).any(|j| self.relevant(j, a[j], b[j]));
        distance_where(x, y, |j| !any || self.relevant(j, a[j], b[j]))
    }

    /// The extreme of the candidate is passed: if it stands out from the typical reward,
    /// it waits (in `pending`, its place in `scratch`) for its width to be measured.
    fn detect(&mut self, level: F, began_with_run: bool) {
        let typical = self.typical;
        let p = F::from_f64(self.params.prominence);
        let kind = if self.climbing {
            Kind::Reward
        } else {
            Kind::Punishment
        };
        let stands_out = match kind {
            Kind::Reward => level >= typical + p,
            Kind::Punishment => level <= typical - p,
        };
        // A first extreme is judged later, against a background that has seen its fall
        // (`Detection::fall`); only the v2 background can see it (v1 states continue as
        // they were).
        let provisional = !stands_out && began_with_run && self.typical_estimate.is_some();
        if stands_out || provisional {
            let fall = provisional.then(Fall::unset);
            self.scratch.as_mut().copy_from_slice(self.place.mean());
            for j in 0..self.scratch.as_ref().len() {
                self.pending_spread.as_mut()[j] =
                    Self::spread_of(&self.bump, &self.bump_sq, self.bump_origin.as_ref(), j);
            }
            self.pending = Some(Detection {
                kind,
                level,
                base: self.base(),
                time: self.extreme_time,
                fall,
            });
        }
    }

    /// Whether the current candidate began with the run (no extreme before it, so no bump
    /// bottom): it has been fed every sample but the last `unfed`.
    fn began_with_run(&self, unfed: u64) -> bool {
        self.place.samples() + unfed >= self.global.samples()
    }

    /// The run's start as a pending trough of unknown base (`Detection::fall`): its place
    /// the first smoothed sensation, its level the first smoothed reward.
    fn hold_start_as_trough(&mut self) {
        self.scratch
            .as_mut()
            .copy_from_slice(self.bump_origin.as_ref());
        for j in 0..self.scratch.as_ref().len() {
            self.pending_spread.as_mut()[j] =
                Self::spread_of(&self.bump, &self.bump_sq, self.bump_origin.as_ref(), j);
        }
        self.pending = Some(Detection {
            kind: Kind::Punishment,
            level: self.start_level,
            base: self.start_level,
            time: F::ZERO,
            fall: Some(Fall::unset()),
        });
    }

    /// Records the fall of a pending extreme whose base is not known yet, and judges it
    /// once the typical reward has come within half a prominence of the fall's bottom so
    /// far (the background has seen the fall).
    fn follow_fall(&mut self, r: F) {
        // Borrowed, not copied: this runs at every sample with a pending extreme.
        let Some((kind, level, fall)) = self
            .pending
            .as_ref()
            .and_then(|d| d.fall.as_ref().map(|f| (d.kind, d.level, f)))
        else {
            return;
        };
        let p = F::from_f64(self.params.prominence);
        let sign = F::from_f64(kind.sign());
        let depth = (level - r) * sign;
        // Rungs are reached in order: only the first one not reached yet can be new.
        let first_unset = fall.distance.iter().position(|d| *d < F::ZERO);
        if let Some(first) = first_unset.filter(|&j| depth >= rung(p, j)) {
            let d = self.relevant_distance(
                self.scratch.as_ref(),
                self.smooth_s.mean(),
                self.pending_spread.as_ref(),
                self.pending_spread.as_ref(),
            );
            if let Some(fall) = self.pending.as_mut().and_then(|d| d.fall.as_mut()) {
                for j in (first..RUNGS).take_while(|&j| depth >= rung(p, j)) {
                    fall.distance[j] = d;
                    fall.reward[j] = r;
                }
            }
        }
        // The bottom of the fall so far is the extreme of the candidate that followed.
        let two = F::ONE + F::ONE;
        if (self.typical - self.extreme) * sign <= p / two {
            self.judge_fall(None);
        }
    }

    /// A pending extreme of unknown base, judged against the typical reward: kept if it
    /// stands out, with the typical reward as its base, or the level of the extreme after
    /// it (`next`) if that is nearer; dropped otherwise. Its width is measured at the rung
    /// nearest half-way down to its base.
    fn judge_fall(&mut self, next: Option<F>) {
        let Some(det) = self.pending.as_mut() else {
            return;
        };
        let Some(fall) = det.fall.take() else { return };
        let (typical, p) = (self.typical, F::from_f64(self.params.prominence));
        let sign = F::from_f64(det.kind.sign());
        if (det.level - typical) * sign < p {
            if next.is_some() {
                // Never stood out from the background: not a bump.
                self.pending = None;
            } else {
                det.fall = Some(fall);
            }
            return;
        }
        let base = match next {
            Some(level) if (level - typical) * sign > F::ZERO => level,
            _ => typical,
        };
        det.base = base;
        let half_way = (det.level - base) * sign / (F::ONE + F::ONE);
        let mut best: Option<(usize, F)> = None;
        for j in 0..RUNGS {
            let depth = (det.level - fall.reward[j]) * sign;
            if fall.distance[j] < F::ZERO || depth <= F::ZERO {
                continue;
            }
            let off = abs((depth / half_way).ln());
            if best.map_or(true, |(_, b)| off < b) {
                best = Some((j, off));
            }
        }
        // Rung 0 is reached at the detection itself but for rounding (`r ≤ level − p`
        // does not imply `level − r ≥ p`); without a rung, the width is measured as for
        // any extreme, once the reward is half-way down.
        if let Some((j, _)) = best {
            self.settle(fall.distance[j], fall.reward[j], true);
        }
    }

    /// The pending detection's width, from the distance `d` over which the reward went from
    /// its level to `now` (for a Gaussian profile above the base, `now − base = (level −
    /// base)·e^{−d²/2σ²}`); then it joins its entry, or makes one.
    ///
    /// A `first` extreme (of a run that began on its bump) joins with the key of a
    /// detection half as high above its base: the run's start may be the bump's flank, and
    /// its first smoothed reward is the raw one (no smoothing yet), higher than a pass
    /// over the top gives by a share of the bump's height; so a later pass over the bump
    /// that rises more than half-way replaces its place and level instead of averaging
    /// with them (at k = 400 even a difference of 0.05 is a factor e²⁰).
    fn settle(&mut self, d: F, now: F, first: bool) {
        let Some(det) = self.pending.take() else {
            return;
        };
        let two = F::ONE + F::ONE;
        let (mut rise, mut span) = (now - det.base, det.level - det.base);
        if !(rise.is_finite() && span.is_finite()) {
            // Rewards near the largest float: the same ratio from halves.
            (rise, span) = (now / two - det.base / two, det.level / two - det.base / two);
        }
        let q = if span == F::ZERO {
            F::ZERO
        } else {
            rise / span
        };
        let q = clamp(q, F::from_f64(0.01), F::from_f64(0.99));
        let width = d / (-(F::ONE + F::ONE) * q.ln()).sqrt();
        let typical = self.typical;
        let m = Measured {
            kind: det.kind,
            level: det.level,
            key: if first {
                half(det.level, det.base)
            } else {
                det.level
            },
            width,
            // Finite, so that the entry's weight (a sum of these) is: levels of opposite
            // signs near the largest float would differ by ∞.
            height: {
                let h = abs(det.level - typical);
                if h.is_finite() {
                    h
                } else {
                    let (a, b) = (abs(det.level), abs(typical));
                    if a > b {
                        a
                    } else {
                        b
                    }
                }
            },
            time: det.time,
        };
        match self.nearest(m.kind, m.height, width, typical, None) {
            Some(i) => {
                self.entries[i].confirm(self.scratch.as_ref(), self.pending_spread.as_ref(), &m);
                self.merge_around(i, typical);
            }
            None => {
                if let Some(i) = self.free_slot(m.height, typical) {
                    self.entries[i].start(
                        self.params.k,
                        self.scratch.as_ref(),
                        self.pending_spread.as_ref(),
                        &m,
                    );
                }
            }
        }
    }

    /// An entry that moved (towards the centre of its bump) may now be within the radius of
    /// another entry of the same bump, made by earlier grazes: the weaker joins the stronger.
    fn merge_around(&mut self, i: usize, typical: F) {
        let e = &self.entries[i];
        let (kind, height, width) = (e.kind, abs(e.reward() - typical), e.width());
        self.scratch.as_mut().copy_from_slice(e.sensation());
        self.pending_spread
            .as_mut()
            .copy_from_slice(e.spread.as_ref());
        while let Some(j) = self.nearest(kind, height, width, typical, Some(i)) {
            let (a, b) = if i < j {
                let (lo, hi) = self.entries.split_at_mut(j);
                (&mut lo[i], &mut hi[0])
            } else {
                let (lo, hi) = self.entries.split_at_mut(i);
                (&mut hi[0], &mut lo[j])
            };
            let (strong, weak) = if abs(b.reward() - typical) > abs(a.reward() - typical) {
                (b, a)
            } else {
                (a, b)
            };
            strong.absorb(weak);
            if !self.entries[i].used {
                return;
            }
        }
    }

    /// The entry of this kind that a detection of `height` and `width` at `self.scratch`
    /// belongs to, if any: the closest within the radius its bump predicts (`except` one).
    fn nearest(
        &self,
        kind: Kind,
        height: F,
        width: F,
        typical: F,
        except: Option<usize>,
    ) -> Option<usize> {
        let slack = F::from_f64(self.params.merge_widths);
        let mut radius: [Option<F>; N] = [None; N];
        for (i, e) in self.entries.iter().enumerate() {
            if !e.used || e.kind != kind || except == Some(i) {
                continue;
            }
            let other = abs(e.reward() - typical);
            let (hi, lo) = if other > height {
                (other, height)
            } else {
                (height, other)
            };
            let graze = if lo > F::ZERO {
                ((F::ONE + F::ONE) * (hi / lo).ln()).sqrt()
            } else {
                F::INFINITY
            };
            let w = if e.width() > width { e.width() } else { width };
            radius[i] = Some(w * (slack + graze));
        }
        // `relevant_distance` from the detection to every candidate at once: component by
        // component, so that each component's verdict over the entries is taken once, not
        // once per candidate (O(N·D) per detection instead of O(N²·D)). Each candidate's
        // sums run over the components in the same order as `distance_where`: the same bits.
        let (x, b) = (self.scratch.as_ref(), self.pending_spread.as_ref());
        let two = F::ONE + F::ONE;
        let keep = |i: usize, j: usize, bar: F, verdict: Option<bool>| {
            judged(bar, verdict, self.entries[i].spread.as_ref()[j], b[j])
        };
        let mut any = [false; N];
        for j in 0..x.len() {
            let (bar, verdict) = self.verdict(j);
            for i in 0..N {
                if radius[i].is_some() && !any[i] {
                    any[i] = keep(i, j, bar, verdict);
                }
            }
        }
        let mut most = [F::ZERO; N];
        for (j, &y) in x.iter().enumerate() {
            let (bar, verdict) = self.verdict(j);
            for i in (0..N).filter(|&i| radius[i].is_some()) {
                let d = abs(self.entries[i].sensation()[j] / two - y / two);
                if (!any[i] || keep(i, j, bar, verdict)) && d > most[i] {
                    most[i] = d;
                }
            }
        }
        let mut sum = [F::ZERO; N];
        for (j, &y) in x.iter().enumerate() {
            let (bar, verdict) = self.verdict(j);
            for i in (0..N).filter(|&i| radius[i].is_some() && most[i] != F::ZERO) {
                if !any[i] || keep(i, j, bar, verdict) {
                    let d = (self.entries[i].sensation()[j] / two - y / two) / most[i];
                    sum[i] = sum[i] + d * d;
                }
            }
        }
        let mut best: Option<(usize, F)> = None;
        for i in 0..N {
            let Some(r) = radius[i] else { continue };
            let d = if most[i] == F::ZERO {
                F::ZERO
            } else {
                unscaled(most[i], sum[i])
            };
            if d <= r && best.map_or(true, |(_, b)| d < b) {
                best = Some((i, d));
            }
        }
        best.map(|(i, _)| i)
    }

    /// A free slot for a new entry of `height`, or the weakest entry's if it is weaker.
    fn free_slot(&self, height: F, typical: F) -> Option<usize> {
        if let Some(i) = self.entries.iter().position(|e| !e.used) {
            return Some(i);
        }
        let mut weakest: Option<(usize, F)> = None;
        for (i, e) in self.entries.iter().enumerate() {
            let s = abs(e.reward() - typical);
            if weakest.map_or(true, |(_, b)| s < b) {
                weakest = Some((i, s));
            }
        }
        weakest.filter(|&(_, s)| height > s).map(|(i, _)| i)
    }

    /// Drops the entries not confirmed within `forget_after`.
    fn forget(&mut self) {
        let limit = self.params.forget_after;
        if limit.is_finite() {
            let now = self.clock.to_f64();
            for e in &mut self.entries {
                if e.used && now - e.last_seen.to_f64() > limit {
                    e.used = false;
                }
            }
        }
    }
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> ManyRewards<F, V, N> {
    /// How many vectors of [`ManyRewards::dim`] components it keeps in its storage `V`:
    /// eleven for the smoothing, the candidate, the spreads and scratch, two per entry
    /// (place and spread). With `Vec` storage these are its heap; with arrays they are
    /// inside `size_of::<Self>()`.
    pub fn vectors_stored(&self) -> usize {
        11 + 2 * N
    }

    /// The parameters it was built with.
    pub fn params(&self) -> ManyParams {
        self.params
    }

    /// Number of components of a sensation.
    pub fn dim(&self) -> usize {
        self.smooth_s.dim()
    }

    /// Samples learned so far.
    pub fn samples(&self) -> u64 {
        self.smooth_s.samples()
    }

    /// The typical reward: the running median of the smoothed reward; 0 before any.
    pub fn typical_reward(&self) -> F {
        self.typical
    }

    /// How many rewards and punishments it anticipates now.
    pub fn len(&self) -> usize {
        self.entries.iter().filter(|e| e.used).count()
    }

    /// Whether it anticipates nothing yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every entry, in no particular order.
    pub fn entries(&self) -> impl Iterator<Item = &Anticipation<F, V>> {
        self.entries.iter().filter(|e| e.used)
    }

    /// The entries of one kind, the most extreme first: rewards from the highest level,
    /// punishments from the lowest. No allocation.
    pub fn ranked(&self, kind: Kind) -> impl Iterator<Item = &Anticipation<F, V>> {
        let mut order: [usize; N] = core::array::from_fn(|i| i);
        let mut n = 0;
        for i in 0..N {
            if self.entries[i].used && self.entries[i].kind == kind {
                order[n] = i;
                n += 1;
            }
        }
        let key = |i: usize| {
            let r = self.entries[i].reward();
            if kind == Kind::Reward {
                -r
            } else {
                r
            }
        };
        // Insertion sort: N is small, and it needs no allocation.
        for a in 1..n {
            let mut b = a;
            while b > 0 && key(order[b]) < key(order[b - 1]) {
                order.swap(b, b - 1);
                b -= 1;
            }
        }
        order.into_iter().take(n).map(move |i| &self.entries[i])
    }
}

fn abs<F: Float>(x: F) -> F {
    if x < F::ZERO {
        -x
    } else {
        x
    }
}

fn half<F: Float>(a: F, b: F) -> F {
    a / (F::ONE + F::ONE) + b / (F::ONE + F::ONE)
}

fn clamp<F: Float>(x: F, lo: F, hi: F) -> F {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// `a + b` of two finite numbers ≥ 0, or the larger where the sum overflows (a weight
/// summing heights of rewards near the largest float stays finite).
fn saturating_add<F: Float>(a: F, b: F) -> F {
    let s = a + b;
    match (s.is_finite(), a > b) {
        (true, _) => s,
        (false, true) => a,
        (false, false) => b,
    }
}

/// [`blend`] of one value.
fn blend_one<F: Float>(m: F, x: F, eta: F) -> F {
    let mut v = [m];
    blend(&mut v, &[x], eta);
    v[0]
}

/// `(x_j − o_j)²` into `out`, with the difference capped at 1e18 so that the square is
/// finite in f32 as in f64 (a spread that large is "uninformative" either way).
fn squares_about<F: Float>(x: &[F], o: &[F], out: &mut [F]) {
    let cap = F::from_f64(1e18);
    for ((q, &a), &b) in out.iter_mut().zip(x).zip(o) {
        let d = a / (F::ONE + F::ONE) - b / (F::ONE + F::ONE);
        let d = clamp(d + d, -cap, cap);
        *q = d * d;
    }
}

/// Euclidean distance over the components `keep` selects, scaled by the largest difference
/// so that it is finite for any finite vectors (the squares of 1e200 would overflow); the
/// halves keep x − y finite, and a distance beyond the type's range saturates.
fn distance_where<F: Float>(a: &[F], b: &[F], keep: impl Fn(usize) -> bool) -> F {
    let two = F::ONE + F::ONE;
    let mut m = F::ZERO;
    for (j, (&x, &y)) in a.iter().zip(b).enumerate() {
        let d = abs(x / two - y / two);
        if keep(j) && d > m {
            m = d;
        }
    }
    if m == F::ZERO {
        return F::ZERO;
    }
    let mut sum = F::ZERO;
    for (j, (&x, &y)) in a.iter().zip(b).enumerate() {
        if keep(j) {
            let d = (x / two - y / two) / m;
            sum = sum + d * d;
        }
    }
    unscaled(m, sum)
}

/// The distance from the sum of squares of the halved differences over their largest `m`:
/// `2·m·√sum`, saturating where it is beyond the type's range.
fn unscaled<F: Float>(m: F, sum: F) -> F {
    let out = m * sum.sqrt() * (F::ONE + F::ONE);
    if out.is_finite() {
        out
    } else {
        F::from_f64(f64::MAX)
    }
}

/// Whether a component is relevant (see `ManyRewards::relevant`): the entries' verdict
/// once they have one, else both spreads `a` and `b` under the bar.
fn judged<F: Float>(bar: F, verdict: Option<bool>, a: F, b: F) -> bool {
    verdict.unwrap_or(a < bar && b < bar)
}

#[cfg(feature = "serde")]
mod stored;

/// A [`ManyRewards`] whose capacity is chosen at run time (feature `alloc`): one of
/// [`ManyRewardsDyn::CAPACITIES`], each a monomorphization behind a box. For programs that
/// take the capacity from a user (`anticipate learn --many --capacity N`, the Python
/// package); embedded code names its capacity in the type instead.
#[cfg(feature = "alloc")]
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: Float + serde::Serialize, V: AsRef<[F]> + AsMut<[F]> + serde::Serialize",
        deserialize = "F: Float + serde::Deserialize<'de>, V: AsRef<[F]> + AsMut<[F]> + serde::Deserialize<'de>"
    ))
)]
#[non_exhaustive]
pub enum ManyRewardsDyn<F, V> {
    /// Capacity 4.
    C4(alloc::boxed::Box<ManyRewards<F, V, 4>>),
    /// Capacity 8.
    C8(alloc::boxed::Box<ManyRewards<F, V, 8>>),
    /// Capacity 16.
    C16(alloc::boxed::Box<ManyRewards<F, V, 16>>),
    /// Capacity 32.
    C32(alloc::boxed::Box<ManyRewards<F, V, 32>>),
    /// Capacity 64.
    C64(alloc::boxed::Box<ManyRewards<F, V, 64>>),
}

/// The same expression for every capacity.
#[cfg(feature = "alloc")]
macro_rules! each {
    ($self:expr, $m:ident => $e:expr) => {
        match $self {
            ManyRewardsDyn::C4($m) => $e,
            ManyRewardsDyn::C8($m) => $e,
            ManyRewardsDyn::C16($m) => $e,
            ManyRewardsDyn::C32($m) => $e,
            ManyRewardsDyn::C64($m) => $e,
        }
    };
}

#[cfg(feature = "alloc")]
impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone> ManyRewardsDyn<F, V> {
    /// The capacities it can be built with.
    pub const CAPACITIES: [usize; 5] = [4, 8, 16, 32, 64];

    /// Checks the parameters and the capacity, and builds the learner.
    pub fn build(params: ManyParams, capacity: usize, storage: V) -> Result<Self, Error> {
        use alloc::boxed::Box;
        Ok(match capacity {
            4 => ManyRewardsDyn::C4(Box::new(params.build(storage)?)),
            8 => ManyRewardsDyn::C8(Box::new(params.build(storage)?)),
            16 => ManyRewardsDyn::C16(Box::new(params.build(storage)?)),
            32 => ManyRewardsDyn::C32(Box::new(params.build(storage)?)),
            64 => ManyRewardsDyn::C64(Box::new(params.build(storage)?)),
            _ => {
                return Err(Error::InvalidParameter {
                    name: "capacity",
                    value: capacity as f64,
                    expected: "4, 8, 16, 32 or 64",
                })
            }
        })
    }

    /// See [`ManyRewards::update`].
    pub fn update(&mut self, sensation: &[F], reward: F) -> Result<(), Error> {
        each!(self, m => m.update(sensation, reward))
    }

    /// See [`ManyRewards::update_dt`].
    pub fn update_dt(&mut self, sensation: &[F], reward: F, dt: F) -> Result<(), Error> {
        each!(self, m => m.update_dt(sensation, reward, dt))
    }

    /// See [`ManyRewards::update_dt_keeping_background`].
    pub fn update_dt_keeping_background(
        &mut self,
        sensation: &[F],
        reward: F,
        dt: F,
    ) -> Result<(), Error> {
        each!(self, m => m.update_dt_keeping_background(sensation, reward, dt))
    }
}

#[cfg(feature = "alloc")]
impl<F: Float, V: AsRef<[F]> + AsMut<[F]>> ManyRewardsDyn<F, V> {
    /// How many entries it can hold.
    pub fn capacity(&self) -> usize {
        each!(self, m => m.entries.len())
    }

    /// See [`ManyRewards::params`].
    pub fn params(&self) -> ManyParams {
        each!(self, m => m.params())
    }

    /// See [`ManyRewards::dim`].
    pub fn dim(&self) -> usize {
        each!(self, m => m.dim())
    }

    /// See [`ManyRewards::samples`].
    pub fn samples(&self) -> u64 {
        each!(self, m => m.samples())
    }

    /// See [`ManyRewards::typical_reward`].
    pub fn typical_reward(&self) -> F {
        each!(self, m => m.typical_reward())
    }

    /// See [`ManyRewards::len`].
    pub fn len(&self) -> usize {
        each!(self, m => m.len())
    }

    /// See [`ManyRewards::is_empty`].
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// See [`ManyRewards::entries`].
    pub fn entries(&self) -> alloc::vec::Vec<&Anticipation<F, V>> {
        each!(self, m => m.entries().collect())
    }

    /// See [`ManyRewards::ranked`].
    pub fn ranked(&self, kind: Kind) -> alloc::vec::Vec<&Anticipation<F, V>> {
        each!(self, m => m.ranked(kind).collect())
    }
}
