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
//!    extreme.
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
use crate::normalizer::Decay;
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
        if !(self.background > 0.0 && self.background < 1.0) {
            return Err(bad("background", self.background, "a number in (0, 1)"));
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
            smooth_r: SoftmaxMean::new(0.0, smooth, [F::ZERO])?,
            typical: F::ZERO,
            typical_estimate: Some(Background::new(p.background, p.smoothing, p.prominence)),
            climbing: true,
            place: SoftmaxMean::new(p.k, Forgetting::NONE, storage.clone())?,
            level: SoftmaxMean::new(p.k, Forgetting::NONE, [F::ZERO])?,
            start_level: F::ZERO,
            extreme: F::ZERO,
            extreme_time: F::ZERO,
            clock: F::ZERO,
            pending: None,
            entries: core::array::from_fn(|_| Anticipation::empty(p.k, storage.clone())),
            scratch: storage.clone(),
            pending_spread: storage.clone(),
            global: SoftmaxMean::new(0.0, Forgetting::NONE, storage.clone())?,
            global_sq: SoftmaxMean::new(0.0, Forgetting::NONE, storage.clone())?,
            origin: storage.clone(),
            bump: SoftmaxMean::new(2.0, Forgetting::NONE, storage.clone())?,
            bump_sq: SoftmaxMean::new(2.0, Forgetting::NONE, storage.clone())?,
            bump_origin: storage.clone(),
            squares: storage,
        })
    }
}

/// One anticipated reward or punishment.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "F: Float + serde::Serialize, V: AsRef<[F]> + AsMut<[F]> + serde::Serialize",
        deserialize = "F: Float + serde::Deserialize<'de>, V: AsRef<[F]> + AsMut<[F]> + serde::Deserialize<'de>"
    ))
)]
pub struct Anticipation<F, V> {
    /// Whether the slot holds an entry (slots are allocated once, when the learner is built).
    used: bool,
    kind: Kind,
    /// The detections' sensations, weighted by e^{±k·level} (eq. (4)).
    place: SoftmaxMean<F, V>,
    /// The detections' [level, width], weighted the same way.
    level: SoftmaxMean<F, [F; 2]>,
    /// The detections' spread of each component over their bump, weighted the same way.
    spread: SoftmaxMean<F, V>,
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
            spread: SoftmaxMean::new(k, Forgetting::NONE, storage.clone()).expect("k was checked"),
            place: SoftmaxMean::new(k, Forgetting::NONE, storage).expect("k was checked"),
            level: SoftmaxMean::new(k, Forgetting::NONE, [F::ZERO; 2]).expect("k was checked"),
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
        self.level.reset(k);
        self.spread.reset(k);
        self.weight = F::ZERO;
        self.visits = 0;
        self.last_seen = m.time;
        self.confirm(x, spread, m);
    }

    /// One more detection: eq. (4) with the detection's level as the key.
    fn confirm(&mut self, x: &[F], spread: &[F], m: &Measured<F>) {
        self.place.update_unchecked(x, m.level, F::ONE, Decay::NONE);
        self.spread
            .update_unchecked(spread, m.level, F::ONE, Decay::NONE);
        self.level
            .update_unchecked(&[m.level, m.width], m.level, F::ONE, Decay::NONE);
        self.weight = self.weight + m.height;
        self.visits += 1;
        if m.time > self.last_seen {
            self.last_seen = m.time;
        }
    }

    /// Takes in the evidence of a weaker entry of the same bump, which then goes: the
    /// stronger one's place and level stand (eq. (4) at k = 400 would give the weaker
    /// detections no weight next to them).
    fn absorb(&mut self, other: &mut Self) {
        self.weight = self.weight + other.weight;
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
        self.level.mean()[0]
    }

    /// The width σ of its bump, in sensation units, as estimated from the detections.
    pub fn width(&self) -> F {
        self.level.mean()[1]
    }

    /// How far each component spreads over its bump (the detections' reward-weighted
    /// standard deviation, weighted as the place is): small on the components that tell
    /// where it is, about the whole run's spread on uninformative ones.
    pub fn spread(&self) -> &[F] {
        self.spread.mean()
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
#[derive(Clone, Debug, PartialEq)]
// `remote = "Self"`: the derives make associated functions, which the trait impls below
// wrap, so that a snapshot is checked when it is read.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        remote = "Self",
        bound(
            serialize = "F: Float + serde::Serialize, V: AsRef<[F]> + AsMut<[F]> + serde::Serialize",
            deserialize = "F: Float + serde::Deserialize<'de>, V: AsRef<[F]> + AsMut<[F]> + serde::Deserialize<'de>"
        )
    )
)]
pub struct ManyRewards<F, V, const N: usize> {
    /// The snapshot format's version (see `checked` below).
    version: u32,
    params: ManyParams,
    smooth_s: SoftmaxMean<F, V>,
    smooth_r: SoftmaxMean<F, [F; 1]>,
    /// The typical reward: the running `background` quantile of the smoothed reward.
    typical: F,
    /// Its estimate (P²); `None` in states of snapshot version 1, whose typical reward is
    /// the stochastic-approximation median of `follow_median`.
    #[cfg_attr(feature = "serde", serde(default))]
    typical_estimate: Option<Background>,
    /// Looking for a peak (desired candidate) or a trough (avoided candidate).
    climbing: bool,
    place: SoftmaxMean<F, V>,
    level: SoftmaxMean<F, [F; 1]>,
    /// The level of the extreme before this one (the trough a climb started from).
    start_level: F,
    /// The exact best (worst) smoothed reward of the current candidate, and when it was.
    extreme: F,
    extreme_time: F,
    clock: F,
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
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
    global_sq: SoftmaxMean<F, V>,
    origin: V,
    /// The current candidate's sensations weighted by how far the reward has risen (or
    /// fallen) from the start of its climb: the spread of each component over one bump.
    bump: SoftmaxMean<F, V>,
    bump_sq: SoftmaxMean<F, V>,
    bump_origin: V,
    /// Room for the squares fed to the two mean squares.
    squares: V,
}

/// The version of [`ManyRewards`]' snapshot format.
const SNAPSHOT_VERSION: u32 = 2;

/// Why a snapshot of a [`ManyRewards`] was refused: the field, and what it should be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Refused {
    field: &'static str,
    expected: &'static str,
}

impl core::fmt::Display for Refused {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let within = match self.field {
            "k" | "prominence" | "smoothing" | "merge_widths" | "forget_after" | "background" => {
                "params."
            }
            _ => "",
        };
        write!(
            f,
            "snapshot field {within}{}: expected {}",
            self.field, self.expected
        )
    }
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> ManyRewards<F, V, N> {
    /// Whether this state is one that `build` and updates could have made: every part of
    /// one dimension, fed the same samples, with the scales and rules the parameters give,
    /// every value finite. Its parts' own states are checked when they are read.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn check(&self) -> Result<(), Refused> {
        let refuse = |field, expected| Err(Refused { field, expected });
        if self.version != 1 && self.version != SNAPSHOT_VERSION {
            return refuse("version", "1 or 2");
        }
        let p = self.params;
        if let Err(Error::InvalidParameter { name, expected, .. }) = p.validate() {
            return refuse(name, expected);
        }
        let d = self.smooth_s.dim();
        let means = [
            ("place", &self.place),
            ("global", &self.global),
            ("global_sq", &self.global_sq),
            ("bump", &self.bump),
            ("bump_sq", &self.bump_sq),
        ];
        for (field, m) in means {
            if m.dim() != d {
                return refuse(field, "the dimension of smooth_s");
            }
        }
        let buffers = [
            ("scratch", self.scratch.as_ref()),
            ("pending_spread", self.pending_spread.as_ref()),
            ("origin", self.origin.as_ref()),
            ("bump_origin", self.bump_origin.as_ref()),
            ("squares", self.squares.as_ref()),
        ];
        for (field, b) in buffers {
            if b.len() != d {
                return refuse(field, "the dimension of smooth_s");
            }
            if !b.iter().all(|v| v.is_finite()) {
                return refuse(field, "finite numbers");
            }
        }
        let n = self.smooth_s.samples();
        if self.smooth_r.samples() != n
            || self.global.samples() != n
            || self.global_sq.samples() != n
        {
            return refuse(
                "samples",
                "smooth_s, smooth_r, global and global_sq fed alike",
            );
        }
        // Version 1 (before the background quantile) is read and continued as it was.
        match (self.version, &self.typical_estimate) {
            (1, None) => {}
            (SNAPSHOT_VERSION, Some(b))
                if b.share() == self.params.background
                    && b.count() == self.smooth_r.samples()
                    && b.is_consistent(
                        self.params.background,
                        self.params.smoothing,
                        self.params.prominence,
                    ) => {}
            _ => {
                return refuse(
                    "typical_estimate",
                    "absent in version 1; in version 2, the estimate for params.background fed every sample",
                )
            }
        }
        let f = |x: f64| F::from_f64(x);
        let smoothing = |m: Forgetting| {
            matches!(m, Forgetting::Discount { .. }) && f(m.gamma()) == f(p.smoothing)
        };
        if self.smooth_s.scale() != F::ZERO
            || self.smooth_r.scale() != F::ZERO
            || !smoothing(self.smooth_s.forgetting())
            || !smoothing(self.smooth_r.forgetting())
        {
            return refuse("smooth_s", "scale 0 and the smoothing of params");
        }
        let k = f(p.k) * if self.climbing { F::ONE } else { -F::ONE };
        if self.place.scale() != k || self.level.scale() != k {
            return refuse("place", "scale ±k, by the direction of the candidate");
        }
        if self.bump.scale() != f(2.0) || self.bump_sq.scale() != f(2.0) {
            return refuse("bump", "scale 2");
        }
        if self.global.scale() != F::ZERO || self.global_sq.scale() != F::ZERO {
            return refuse("global", "scale 0");
        }
        for v in [
            self.typical,
            self.start_level,
            self.extreme,
            self.extreme_time,
            self.clock,
        ] {
            if !v.is_finite() {
                return refuse(
                    "clock",
                    "finite typical, start_level, extreme, extreme_time and clock",
                );
            }
        }
        // Times are sums of durations: from 0 to the clock, which is the latest.
        let within = |t: F| t >= F::ZERO && t <= self.clock;
        if !(self.clock >= F::ZERO) {
            return refuse("clock", "a time ≥ 0");
        }
        if !within(self.extreme_time) {
            return refuse("extreme_time", "a time from 0 to the clock");
        }
        if let Some(det) = &self.pending {
            if !(det.level.is_finite() && det.base.is_finite() && within(det.time)) {
                return refuse(
                    "pending",
                    "finite level and base, a time from 0 to the clock",
                );
            }
        }
        for e in &self.entries {
            if e.place.dim() != d || e.spread.dim() != d {
                return refuse("entries", "the dimension of smooth_s");
            }
            if !e.used {
                continue;
            }
            let k = f(p.k) * F::from_f64(e.kind.sign());
            if e.place.scale() != k || e.level.scale() != k || e.spread.scale() != k {
                return refuse("entries", "scale ±k, by the kind of the entry");
            }
            // Each confirmation is a sample of its place; absorbed entries add visits only.
            if e.place.samples() == 0 || e.place.samples() > e.visits {
                return refuse("entries", "from 1 sample of its place to its visits");
            }
            if !within(e.last_seen) {
                return refuse("entries", "a last_seen from 0 to the clock");
            }
            if !(e.weight.is_finite() && e.weight >= F::ZERO && e.last_seen.is_finite()) {
                return refuse("entries", "a finite weight ≥ 0 and a finite last_seen");
            }
        }
        Ok(())
    }
}

/// A detection with its width measured, as it joins an entry.
struct Measured<F> {
    kind: Kind,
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
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]> + Clone, const N: usize> ManyRewards<F, V, N> {
    /// Learns one sample of duration 1. On error nothing has changed.
    pub fn update(&mut self, sensation: &[F], reward: F) -> Result<(), Error> {
        self.update_dt(sensation, reward, F::ONE)
    }

    /// Learns one sample that lasted `dt > 0`. On error nothing has changed.
    pub fn update_dt(&mut self, sensation: &[F], reward: F, dt: F) -> Result<(), Error> {
        check::sample(sensation, self.dim(), reward, dt)?;
        let decay = self.smooth_r.rule().decay(dt);
        self.smooth_s
            .update_unchecked(sensation, F::ZERO, dt, decay);
        self.smooth_r
            .update_unchecked(&[reward], F::ZERO, dt, decay);
        let r = self.smooth_r.mean()[0];
        if self.global.samples() == 0 {
            self.origin.as_mut().copy_from_slice(self.smooth_s.mean());
        }
        squares_about(
            self.smooth_s.mean(),
            self.origin.as_ref(),
            self.squares.as_mut(),
        );
        self.global
            .update_unchecked(self.smooth_s.mean(), F::ZERO, dt, Decay::NONE);
        self.global_sq
            .update_unchecked(self.squares.as_ref(), F::ZERO, dt, Decay::NONE);
        if self.place.samples() == 0 {
            self.typical = r;
            self.follow_background(reward, r, dt);
            self.start_level = r;
            self.restart(r, dt);
        } else {
            self.follow(r, dt);
            self.follow_background(reward, r, dt);
        }
        // The clock is the time at which the next sample starts (the sum of the durations
        // so far): a detection is dated by the start of its best sample.
        self.clock = self.clock + dt;
        self.forget();
        Ok(())
    }

    /// Feeds the current candidate, or detects its extreme and starts the next one; then
    /// measures the width of a detected extreme whose fall has reached half its height.
    fn follow(&mut self, r: F, dt: F) {
        let level = self.level.mean()[0];
        let p = F::from_f64(self.params.prominence);
        let passed = if self.climbing {
            r <= level - p
        } else {
            r >= level + p
        };
        if passed {
            if self.pending.is_some() {
                // The next extreme came before the fall reached half height (two bumps close
                // together): the width is measured down to this extreme instead.
                let d = self.relevant_distance(
                    self.scratch.as_ref(),
                    self.place.mean(),
                    self.pending_spread.as_ref(),
                    self.pending_spread.as_ref(),
                );
                self.settle(d, level);
            }
            self.detect(level);
            self.climbing = !self.climbing;
            self.start_level = level;
            self.restart(r, dt);
        } else {
            let x = self.smooth_s.mean();
            self.place.update_unchecked(x, r, dt, Decay::NONE);
            self.level.update_unchecked(&[r], r, dt, Decay::NONE);
            self.feed_bump(r, dt);
            let better = if self.climbing {
                r > self.extreme
            } else {
                r < self.extreme
            };
            if better {
                self.extreme = r;
                self.extreme_time = self.clock;
            }
        }
        if let Some(d) = &self.pending {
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
                self.settle(dist, r);
            }
        }
    }

    /// The typical reward after the sample of reward `raw`, smoothed `r`: the background
    /// (a low quantile, corrected for noise: `background.rs`), or, in a version-1 state,
    /// the stochastic-approximation median (whose first value is the first reward).
    fn follow_background(&mut self, raw: F, r: F, dt: F) {
        match &mut self.typical_estimate {
            Some(b) => {
                b.push(raw.to_f64(), r.to_f64());
                self.typical = F::from_f64(b.value());
            }
            None if self.smooth_r.samples() > 1 => self.follow_median(r, dt),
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
        self.level.reset(k);
        self.place
            .update_unchecked(self.smooth_s.mean(), r, dt, Decay::NONE);
        self.level.update_unchecked(&[r], r, dt, Decay::NONE);
        self.bump.reset(2.0);
        self.bump_sq.reset(2.0);
        self.bump_origin
            .as_mut()
            .copy_from_slice(self.smooth_s.mean());
        self.feed_bump(r, dt);
        self.extreme = r;
        self.extreme_time = self.clock;
    }

    /// The candidate's sensation weighted by w², w the reward's height above the bottom of
    /// its bump (the paper's reference [7] weighs sensations by the reward itself; squared,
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
        self.bump
            .update_unchecked(self.smooth_s.mean(), key, dt, Decay::NONE);
        self.bump_sq
            .update_unchecked(self.squares.as_ref(), key, dt, Decay::NONE);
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
    fn spread_of(mean: &SoftmaxMean<F, V>, sq: &SoftmaxMean<F, V>, origin: &[F], j: usize) -> F {
        let m = mean.mean()[j] - origin[j];
        let var = sq.mean()[j] - m * m;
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
        let run = Self::spread_of(&self.global, &self.global_sq, self.origin.as_ref(), j);
        let bar = run / F::from_f64(4.0);
        let (mut under, mut all) = (0u64, 0u64);
        for e in self.entries.iter().filter(|e| e.used) {
            all = all.saturating_add(e.visits);
            if e.spread.mean()[j] < bar {
                under = under.saturating_add(e.visits);
            }
        }
        if all >= 3 {
            under > all / 2
        } else {
            a < bar && b < bar
        }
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
    fn detect(&mut self, level: F) {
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
        if stands_out {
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
            });
        }
    }

    /// The pending detection's width, from the distance `d` over which the reward went from
    /// its level to `now` (for a Gaussian profile above the base, `now − base = (level −
    /// base)·e^{−d²/2σ²}`); then it joins its entry, or makes one.
    fn settle(&mut self, d: F, now: F) {
        let Some(det) = self.pending.take() else {
            return;
        };
        let span = det.level - det.base;
        let q = if span == F::ZERO {
            F::ZERO
        } else {
            (now - det.base) / span
        };
        let q = clamp(q, F::from_f64(0.01), F::from_f64(0.99));
        let width = d / (-(F::ONE + F::ONE) * q.ln()).sqrt();
        let typical = self.typical;
        let m = Measured {
            kind: det.kind,
            level: det.level,
            width,
            height: abs(det.level - typical),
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
            .copy_from_slice(e.spread.mean());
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
        let mut best: Option<(usize, F)> = None;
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
            let radius = w * (slack + graze);
            let d = self.relevant_distance(
                e.sensation(),
                self.scratch.as_ref(),
                e.spread.mean(),
                self.pending_spread.as_ref(),
            );
            if d <= radius && best.map_or(true, |(_, b)| d < b) {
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
    let out = m * sum.sqrt() * two;
    if out.is_finite() {
        out
    } else {
        F::from_f64(f64::MAX)
    }
}

/// Reading a snapshot: the fields as written, then [`ManyRewards::check`], so that a state
/// edited or corrupted on disk is refused with the field named instead of misbehaving.
#[cfg(feature = "serde")]
mod checked {
    use super::ManyRewards;
    use crate::Float;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    impl<F, V, const N: usize> Serialize for ManyRewards<F, V, N>
    where
        F: Float + Serialize,
        V: AsRef<[F]> + AsMut<[F]> + Serialize,
    {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            ManyRewards::serialize(self, s)
        }
    }

    impl<'de, F, V, const N: usize> Deserialize<'de> for ManyRewards<F, V, N>
    where
        F: Float + Deserialize<'de>,
        V: AsRef<[F]> + AsMut<[F]> + Deserialize<'de>,
    {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            let m = ManyRewards::deserialize(d)?;
            m.check().map_err(D::Error::custom)?;
            Ok(m)
        }
    }
}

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
