//! The agent: the many-rewards learner's anticipations, an online model of its actions,
//! and the choice of where to go.

use crate::array::Array;
use crate::model::{solve, Inverter, Model};
use crate::rng::SplitMix64;
// `toward`: the running means' convex step, which cannot overflow (rewards of opposite signs near
// f64::MAX), so that every value a state holds stays finite and serialises.
use anticipate::{toward, Error, Kind, ManyParams, ManyRewards};
use serde::{Deserialize, Serialize};

/// Parameters of [`Agent`], checked by [`AgentParams::build`]. Times are in the units of
/// the `dt` given to [`Agent::act`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct AgentParams {
    /// The anticipations' learner. Default [`ManyParams::default`].
    pub many: ManyParams,
    /// Forgetting factor of the action model per unit of time, in (0, 1]: default 0.98 (a
    /// memory of ~50 time units, long enough to average the sensor noise, short enough to
    /// follow the Jacobian of distances as the robot moves).
    pub model_forgetting: f64,
    /// Time over which the model is fed before the agent trusts it: > 0, default 20.
    pub warmup: f64,
    /// Time constant of the approach: the agent asks for the sensation to close the gap to
    /// its goal in this time (then clipped to the bounds). > 0, default 4.
    pub horizon: f64,
    /// The time it expects to spend collecting a reward once there, added to the travel
    /// time: a goal's score is its value over (travel + `stay`). > 0, default 50.
    pub stay: f64,
    /// The agent's first estimate of how long a reward it found exhausted takes to regrow
    /// (its expected value recovers as 1 − e^{−t/regrow}); each return to an exhausted
    /// reward corrects it. > 0, default 300.
    pub regrow: f64,
    /// Time constant of the agent's running mean of the reward at its goal, by which it
    /// judges a goal exhausted (below half its anticipated height): > 0, default 10.
    pub settle: f64,
    /// Anticipated punishments repel within this many of their widths: > 0, default 3.
    /// While exploring, each width beyond the first counts at most two horizons of travel.
    pub repel_widths: f64,
    /// Mean time between changes of the exploring direction: > 0, default 100.
    pub turn: f64,
    /// With two action components, each exploring spell begins as an Archimedean spiral
    /// out from where it starts, its turns this far apart as a time of travel at full
    /// speed; being hindered by a wall (moving at less than half the speed its model
    /// expects) ends it, and the persistent random walk (`turn`) goes on from there.
    /// 0: the random walk alone. ≥ 0, default 32 (see docs/control.md, "The search"). A
    /// state saved before this field existed reads it as 0, and resumes as it would have.
    #[serde(default)]
    pub spiral: f64,
    /// Uniform noise added to each action component, as a share of its half-range, so
    /// that the model keeps learning every direction: in [0, 1), default 0.1.
    pub dither: f64,
    /// Seed of the exploring directions and the dither. Default 0.
    pub seed: u64,
}

impl Default for AgentParams {
    fn default() -> Self {
        AgentParams {
            many: ManyParams::default(),
            model_forgetting: 0.98,
            warmup: 20.0,
            horizon: 4.0,
            stay: 50.0,
            regrow: 300.0,
            settle: 10.0,
            repel_widths: 3.0,
            turn: 100.0,
            spiral: 32.0,
            dither: 0.1,
            seed: 0,
        }
    }
}

impl AgentParams {
    /// The defaults (see each field).
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the many-rewards learner's parameters.
    pub fn many(mut self, many: ManyParams) -> Self {
        self.many = many;
        self
    }

    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Sets the time an exhausted reward is expected to take to regrow.
    pub fn regrow(mut self, regrow: f64) -> Self {
        self.regrow = regrow;
        self
    }

    /// Sets the spacing of the exploring spiral's turns, as a time of travel (0: none).
    pub fn spiral(mut self, spiral: f64) -> Self {
        self.spiral = spiral;
        self
    }

    /// Sets the expected stay at a reward.
    pub fn stay(mut self, stay: f64) -> Self {
        self.stay = stay;
        self
    }

    /// Checks every parameter; errors name it and its value.
    pub fn validate(self) -> Result<AgentParams, Error> {
        let bad = |name, value, expected| Error::InvalidParameter {
            name,
            value,
            expected,
        };
        self.many.validate()?;
        if !(self.model_forgetting > 0.0 && self.model_forgetting <= 1.0) {
            return Err(bad(
                "model_forgetting",
                self.model_forgetting,
                "a number in (0, 1]",
            ));
        }
        for (name, v) in [
            ("warmup", self.warmup),
            ("horizon", self.horizon),
            ("stay", self.stay),
            ("regrow", self.regrow),
            ("settle", self.settle),
            ("repel_widths", self.repel_widths),
            ("turn", self.turn),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(bad(name, v, "a finite number > 0"));
            }
        }
        if !(self.spiral >= 0.0 && self.spiral.is_finite()) {
            return Err(bad("spiral", self.spiral, "a finite number ≥ 0"));
        }
        if !(self.dither >= 0.0 && self.dither < 1.0) {
            return Err(bad("dither", self.dither, "a number in [0, 1)"));
        }
        Ok(self)
    }

    /// Checks the parameters and builds an agent of `D` sensations, `A` action components
    /// bounded by `low` and `high`, and up to `N` anticipations.
    pub fn build<const D: usize, const A: usize, const N: usize>(
        self,
        low: [f64; A],
        high: [f64; A],
    ) -> Result<Agent<D, A, N>, Error> {
        let p = self.validate()?;
        check_bounds(&low, &high)?;
        let half = core::array::from_fn(|j| 0.5 * (high[j] - low[j]));
        let mut rng = SplitMix64::new(p.seed);
        let mut direction = Array([0.0; A]);
        random_direction(&mut rng, &mut direction.0);
        let spiral = Spiral::begin(&p, A, &mut rng);
        Ok(Agent {
            params: p,
            many: p.many.build(Array([0.0; D]))?,
            low: Array(low),
            high: Array(high),
            model: Model::new(&half),
            last: None,
            clock: 0.0,
            rng,
            direction,
            background: 0.0,
            background_square: 0.0,
            background_time: 0.0,
            at_goal: 0.0,
            at_goal_time: 0.0,
            exhausted: Array([Exhausted::default(); N]),
            mode: Mode::Explore,
            arrival_peak: 0.0,
            regrow: p.regrow,
            exhaustions: 0,
            moved: Array([0.0; D]),
            expected: Array([0.0; D]),
            near_s: Array([0.0; D]),
            near_r: 0.0,
            near_ss: Array([Array([0.0; D]); D]),
            near_sr: Array([0.0; D]),
            near_time: 0.0,
            spiral,
            spell: None,
            crossing: None,
            explored: None,
        })
    }
}

/// A reward the agent found exhausted: where, and when.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Exhausted<const D: usize> {
    sensation: Array<f64, D>,
    time: f64,
    used: bool,
}

impl<const D: usize> Default for Exhausted<D> {
    fn default() -> Self {
        Exhausted {
            sensation: Array([0.0; D]),
            time: 0.0,
            used: false,
        }
    }
}

/// What the agent is doing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Mode {
    /// Nothing is worth going for (or its model is not learnt yet): a spiral out from where
    /// the spell began, then a persistent random direction.
    Explore,
    /// Going for the anticipated reward at this sensation.
    Approach {
        /// The index, in [`Agent::anticipations`]' `ranked(Kind::Reward)` order, of the goal.
        rank: usize,
    },
}

/// The exploring spiral of the current spell: how long it has run, and its first angle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Spiral {
    time: f64,
    angle: f64,
}

impl Spiral {
    /// A spiral at a random angle, if the parameters and the actions' dimension ask for one
    /// (else no draw from `rng`: without a spiral the runs are those of the random walk).
    fn begin(p: &AgentParams, actions: usize, rng: &mut SplitMix64) -> Option<Spiral> {
        (actions == 2 && p.spiral > 0.0).then(|| Spiral {
            time: 0.0,
            angle: 2.0 * core::f64::consts::PI * rng.uniform(),
        })
    }

    /// Advances it by `dt` and writes its direction. On the Archimedean spiral ρ = bφ the
    /// arc travelled at speed v in time t is bφ²/2 (for φ past the first turn), so
    /// φ = √(4π·t/T) with T = 2πb/v the time between turns: at full speed the path is a
    /// spiral whose turns are `spacing`·v apart, which covers the plane around its start
    /// without gaps wider than that (the search of Wehner & Srinivasan, *J. Comp. Physiol.*
    /// 142, 1981, for desert ants looking for their nest).
    /// Returns false, writing nothing, once the angle is no longer finite (a spacing so
    /// small that 4π·t/T overflows): the spiral is then over.
    fn advance(&mut self, dt: f64, spacing: f64, out: &mut [f64]) -> bool {
        self.time += dt;
        let phi = self.angle + libm::sqrt(4.0 * core::f64::consts::PI * self.time / spacing);
        if !phi.is_finite() {
            return false;
        }
        out[0] = libm::cos(phi);
        out[1] = libm::sin(phi);
        true
    }
}

/// The previous step: its sensation and the action taken from it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Last<const D: usize, const A: usize> {
    sensation: Array<f64, D>,
    action: Array<f64, A>,
}

/// An agent that acts on what it anticipates (issue 12). Each step, [`act`](Self::act)
/// takes the sensation, the reward and the time step, and returns the action to take
/// until the next step:
///
/// 1. its anticipations ([`ManyRewards`]) learn the sample;
/// 2. its model of the effect of its actions (recursive least squares of Δs/dt on the
///    action, with forgetting) learns what the last action did;
/// 3. among the anticipated rewards, it scores each by its value — its level times how far
///    it has recovered since the agent last found it exhausted, less the reward the agent
///    gets in the world at large (exploring, or in transit far from every anticipated
///    reward), taken √(2·ln t) standard errors above its mean (UCB1's bonus, at least one
///    standard error) — over the time to get there (the
///    model's estimate) plus the expected stay, and approaches the best of those whose
///    value exceeds the learner's prominence, leaving aside a reward it found exhausted until returning to it pays best
///    (the marginal value theorem: see `ripe`);
/// 4. anticipated punishments worse than exploring, within `repel_widths` of their
///    widths, push it away;
/// 5. otherwise it explores: with two action components, a spiral out from where it is
///    ([`AgentParams::spiral`]) until a wall hinders it, then a persistent random direction.
///
/// Memory: `N` anticipations and `N` exhaustion records of `D` numbers, a D × A model: O(N·D)
/// for fixed A; no step allocates. The state serialises (serde) and resumes bit-identically.
///
/// ```
/// use anticipate_agent::AgentParams;
///
/// // A corridor 0..500, a reward at 400; the agent moves at |v| ≤ 2.5 and senses x.
/// let mut agent = AgentParams::new().seed(3).build::<1, 1, 8>([-2.5], [2.5])?;
/// let mut x = 100.0_f64;
/// let mut late = 0.0;
/// for t in 0..3000 {
///     let r = (-0.5 * ((x - 400.0) / 20.0_f64).powi(2)).exp();
///     if t >= 2000 { late += r; }
///     let a = agent.act(&[x], r, 1.0)?;
///     x = (x + a[0]).clamp(0.0, 500.0);
/// }
/// assert!(late / 1000.0 > 0.8, "{}", late / 1000.0); // it found the reward and stays
/// # Ok::<(), anticipate::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
// `remote = "Self"`: the derives make associated functions, which the trait impls at the
// end of this file wrap, so that a state is checked when it is read.
#[serde(remote = "Self")]
pub struct Agent<const D: usize, const A: usize, const N: usize> {
    params: AgentParams,
    many: ManyRewards<f64, Array<f64, D>, N>,
    low: Array<f64, A>,
    high: Array<f64, A>,
    model: Model<D, A>,
    last: Option<Last<D, A>>,
    clock: f64,
    rng: SplitMix64,
    direction: Array<f64, A>,
    /// Mean reward per unit of time of the world at large (while exploring, and in transit
    /// between rewards): what going for nothing pays.
    background: f64,
    /// The mean of the squares of those rewards, for the background's uncertainty. A state
    /// saved before it existed reads 0, an uncertainty of 0, and resumes as it would have.
    #[serde(default)]
    background_square: f64,
    background_time: f64,
    /// Running mean of the reward near the current goal, and how long it has been there.
    at_goal: f64,
    at_goal_time: f64,
    exhausted: Array<Exhausted<D>, N>,
    mode: Mode,
    /// The best reward of the first `settle` of the current stay at the goal.
    arrival_peak: f64,
    /// The estimated time a reward takes to regrow, from its returns to exhausted ones.
    regrow: f64,
    /// How many times it has judged its goal exhausted.
    exhaustions: u64,
    /// Running means, over `BLOCKED_TIME`, of the observed and the expected rates of
    /// change of the sensations.
    moved: Array<f64, D>,
    expected: Array<f64, D>,
    /// The reward's local slope at the goal: running means (over `CLIMB_TIME`) of the
    /// sensation, the reward, and their covariances, while within a width of the goal.
    near_s: Array<f64, D>,
    near_r: f64,
    near_ss: Array<Array<f64, D>, D>,
    near_sr: Array<f64, D>,
    near_time: f64,
    /// The exploring spiral, while it lasts (see [`AgentParams::spiral`]). A state saved
    /// before it existed has none.
    #[serde(default)]
    spiral: Option<Spiral>,
    /// On a line (one sensation, one action component), the span the current spell of
    /// exploring has reached (see [`Agent::trapped`]). A state saved before it existed has
    /// none.
    #[serde(default)]
    spell: Option<Spell>,
    /// The known punishment it is crossing, on a line, to leave a pocket it has explored.
    #[serde(default)]
    crossing: Option<Crossing>,
    /// On a line, the union of the spans its spells of exploring (and the points of its
    /// crossings) have reached since the punishments it knows last changed: where crossing
    /// a punishment can still lead somewhere new ([`Agent::cross`]). Its `walls` are not
    /// read. A state saved before it existed has none.
    #[serde(default)]
    explored: Option<Spell>,
}

/// The span a spell of exploring on a line has reached, when it last grew, whether a wall
/// stopped it at its low and high ends, and how many punishments it knew when it began.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Spell {
    low: f64,
    high: f64,
    grew: f64,
    walls: [bool; 2],
    known: usize,
}

/// A crossing on a line: the punishment's centre as anticipated when it began, the point
/// beyond it to reach, and where and when it began.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Crossing {
    pit: f64,
    far: f64,
    start: f64,
    since: f64,
}

impl Crossing {
    /// The longest it may take: twice its way at `speed`.
    fn limit(&self, speed: f64) -> f64 {
        2.0 * (self.far - self.start).abs() / speed
    }
}

/// A spell of exploring on a line is trapped once its span has not grown for this many
/// traversals of it at full speed (see [`Agent::trapped`]).
const TRAPPED_TRAVERSALS: f64 = 5.0;

/// The memory of the local slope's estimate: a few tens of steps of jitter about the goal.
const CLIMB_TIME: f64 = 30.0;

/// Farther than this many widths (each at least one horizon of travel) from every
/// anticipated reward, an approaching agent is in transit: a bump adds e^{−4.5} ≈ 1 % of
/// its height there, so what it samples is the world at large, as while exploring.
const TRANSIT_WIDTHS: f64 = 3.0;

/// The time over which the agent compares how far it moved with how far it expected to:
/// long enough that sensor noise (which does not add up over steps: the sum of the
/// changes is the last sensation less the first) is small next to a few steps' travel.
const BLOCKED_TIME: f64 = 8.0;

/// The largest half-range of an action component: the model's update multiplies up to six
/// actions (`info·a` twice, in the forgetting of `info` along `a`), so 1e50⁶ = 1e300 keeps it
/// finite; ±1.7e51 made the model's information ∞ (a cold test), and the agent never learnt.
const MAX_HALF_RANGE: f64 = 1e50;

/// The smallest: 1e-50⁶ = 1e-300 keeps those products above the smallest normal float (at
/// 1e-200 they were 0, and the model never learnt).
const MIN_HALF_RANGE: f64 = 1e-50;

/// The names of the action components' widths, for errors (a `&'static str` each).
const WIDTH_NAMES: [&str; 8] = [
    "high[0] − low[0]",
    "high[1] − low[1]",
    "high[2] − low[2]",
    "high[3] − low[3]",
    "high[4] − low[4]",
    "high[5] − low[5]",
    "high[6] − low[6]",
    "high[7] − low[7]",
];

/// Checks the action bounds: finite, low < high, each half-range in [1e-50, 1e50]. The
/// error names the component (`high[j] − low[j]`, from 0) and gives its width.
fn check_bounds<const A: usize>(low: &[f64; A], high: &[f64; A]) -> Result<(), Error> {
    for j in 0..A {
        let name = WIDTH_NAMES.get(j).copied().unwrap_or("high[j] − low[j]");
        // The width too must be finite: the actions are scaled by it (±1e308 would make
        // them ∞ − ∞ = NaN).
        let width = high[j] - low[j];
        if !(low[j].is_finite() && high[j].is_finite() && low[j] < high[j] && width.is_finite()) {
            return Err(Error::InvalidParameter {
                name,
                value: width,
                expected: "finite bounds with low < high (and high − low finite)",
            });
        }
        if !(MIN_HALF_RANGE..=MAX_HALF_RANGE).contains(&(0.5 * width)) {
            return Err(Error::InvalidParameter {
                name,
                value: width,
                expected: "a width from 2e-50 to 2e50 (the half-range within [1e-50, 1e50])",
            });
        }
    }
    Ok(())
}

/// A uniformly random unit vector (a normalised vector of uniforms on the cube, redrawn
/// outside the unit ball: uniform in direction).
fn random_direction(rng: &mut SplitMix64, out: &mut [f64]) {
    loop {
        let mut norm = 0.0;
        for v in out.iter_mut() {
            *v = rng.symmetric();
            norm += *v * *v;
        }
        if norm > 1e-6 && norm <= 1.0 {
            let norm = libm::sqrt(norm);
            out.iter_mut().for_each(|v| *v /= norm);
            return;
        }
    }
}

/// `x` within the finite range (±∞ to ±`f64::MAX`).
fn saturate(x: f64) -> f64 {
    x.clamp(-f64::MAX, f64::MAX)
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    libm::sqrt(a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum())
}

impl<const D: usize, const A: usize, const N: usize> Agent<D, A, N> {
    /// Learns from one step (sensation `s`, reward `r`, duration `dt` since the previous
    /// call) and returns the action, within the bounds. On error nothing has changed.
    pub fn act(&mut self, s: &[f64; D], r: f64, dt: f64) -> Result<[f64; A], Error> {
        // Bad data, not a bad parameter: the learner's own errors (a cold test read
        // "invalid parameter sensation[0] = NaN").
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::InvalidDuration { value: dt });
        }
        if !r.is_finite() {
            return Err(Error::NonFiniteReward { value: r });
        }
        if let Some(component) = s.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteSensation {
                component,
                value: s[component],
            });
        }
        // What exploring pays is learnt from the samples of the world at large: exploring,
        // and on the way to a goal once far from every reward anticipated before this
        // sample. A goal chosen against a background measured in a pit (a run that began
        // on its flank) is then given up when the way shows that the pit was not typical.
        let at_large = self.at_large(s);
        // Where it went for a goal, it chose where to sample: those samples do not move the
        // learner's background (else staying at the best reward makes it the typical one).
        if matches!(self.mode, Mode::Approach { .. }) {
            self.many.update_dt_keeping_background(s, r, dt)?;
        } else {
            self.many.update_dt(s, r, dt)?;
        }
        let p = self.params;
        if let Some(last) = self.last {
            // Conditional updating (Åström & Wittenmark, *Adaptive Control*, 2nd ed.,
            // §11.2): only actions of at least half the range teach the model. Below, the
            // change in sensation is mostly sensor noise, and with forgetting the
            // estimate would wander while the agent holds still at a reward.
            let strong = (0..A)
                .map(|j| {
                    let (mid, half) = (
                        0.5 * (self.high[j] + self.low[j]),
                        0.5 * (self.high[j] - self.low[j]),
                    );
                    (last.action[j] - mid).abs() / half
                })
                .fold(0.0, f64::max);
            let rate: [f64; D] =
                core::array::from_fn(|i| saturate((s[i] - last.sensation[i]) / dt));
            // Blocked (at a wall): over the last few steps the sensations moved far less
            // than the model expected. A blocked step teaches nothing about the actions,
            // and an exploring agent turns.
            let expected = self.model.predict(&last.action.0).map(saturate);
            let w = (dt / BLOCKED_TIME).min(1.0);
            for i in 0..D {
                self.moved[i] = toward(self.moved[i], rate[i], w);
                self.expected[i] = toward(self.expected[i], expected[i], w);
            }
            let norm = |v: &Array<f64, D>| libm::sqrt(v.0.iter().map(|x| x * x).sum::<f64>());
            let blocked =
                self.model.time >= p.warmup && norm(&self.moved) < 0.25 * norm(&self.expected);
            // A spiral that meets a wall would trace it on every later turn: hindered
            // (moving at less than half the expected speed, as when heading within 30° of a
            // wall's normal) ends it, and a random direction follows.
            let hindered = self.model.time >= p.warmup
                && norm(&self.moved) < 0.5 * norm(&self.expected)
                && self.spiral.is_some();
            if (blocked || hindered) && self.mode == Mode::Explore {
                // On a line, the end of the spell's span it is at is a wall.
                if let (Some(spell), true) = (&mut self.spell, D == 1) {
                    let end = usize::from(s[0] - spell.low > spell.high - s[0]);
                    spell.walls[end] = true;
                }
                self.spiral = None;
                random_direction(&mut self.rng, &mut self.direction.0);
                self.moved = self.expected;
            }
            if strong >= 0.5 && !blocked {
                self.model
                    .update(&last.action.0, &rate, p.model_forgetting, dt);
            }
        }
        self.clock = (self.clock + dt).min(f64::MAX);
        if at_large {
            self.background_time = (self.background_time + dt).min(f64::MAX);
            let w = dt / self.background_time;
            self.background = toward(self.background, r, w);
            self.background_square = toward(self.background_square, (r * r).min(f64::MAX), w);
        }

        let trusted = self.model.time >= p.warmup && self.model.conditioning() > 1e-3;
        // The model does not change for the rest of the step: its JᵀJ is eliminated once,
        // when first needed, for every inverse the step takes (the same bits).
        let mut inverter = None;
        let goal = if trusted {
            self.choose(s, &mut inverter)
        } else {
            None
        };
        let mut delta = [0.0; D];
        match goal {
            Some((rank, sensation, level, width)) => {
                if self.mode != (Mode::Approach { rank }) {
                    self.at_goal = level;
                    self.at_goal_time = 0.0;
                    self.near_time = 0.0;
                }
                self.mode = Mode::Approach { rank };
                let scale = self.resolvable(width);
                if distance(s, &sensation.0) <= scale {
                    if self.at_goal_time == 0.0 {
                        self.arrival_peak = r;
                    }
                    self.arrival_peak = self.arrival_peak.max(r);
                    let w = (dt / p.settle).min(1.0);
                    self.at_goal = toward(self.at_goal, r, w);
                    let settled = self.at_goal_time >= p.settle;
                    self.at_goal_time = (self.at_goal_time + dt).min(f64::MAX);
                    if !settled && self.at_goal_time >= p.settle {
                        self.learn_regrowth(&sensation, level, width);
                    }
                    let half = self.background + 0.5 * (level - self.background);
                    if self.at_goal_time >= p.settle && self.at_goal < half {
                        self.mark_exhausted(&sensation);
                    }
                }
                let aim = self.climb(s, r, dt, &sensation, (level, scale));
                for i in 0..D {
                    delta[i] = (aim[i] - s[i]) / p.horizon;
                }
            }
            None => {
                if self.mode != Mode::Explore {
                    // A new spell of exploring: a new spiral out from here.
                    self.spiral = Spiral::begin(&p, A, &mut self.rng);
                    self.spell = None;
                }
                self.mode = Mode::Explore;
                if let Some(spiral) = &mut self.spiral {
                    if !spiral.advance(dt, p.spiral, &mut self.direction.0) {
                        self.spiral = None;
                    }
                }
                if A == 1 && D == 1 && trusted {
                    if let Some(far) = self.cross(s[0]) {
                        delta[0] = (far - s[0]) / p.horizon;
                    }
                }
            }
        }
        if goal.is_some() {
            self.crossing = None;
        }
        if trusted {
            let goal = goal.map(|(_, sensation, _, _)| sensation);
            self.repel(s, &mut delta, goal.as_ref());
        }

        let half: [f64; A] = core::array::from_fn(|j| 0.5 * (self.high[j] - self.low[j]));
        let mid: [f64; A] = core::array::from_fn(|j| 0.5 * (self.high[j] + self.low[j]));
        let mut action = [0.0; A];
        let steer = if trusted && delta.iter().any(|v| *v != 0.0) {
            inverter
                .get_or_insert_with(|| self.model.inverter())
                .as_ref()
                .map(|f| f.apply(&delta))
                // A gap or a push near the largest float (an edited state, a horizon near
                // 1e-308) steers to ∞ or NaN: such a steer is not taken.
                .filter(|a| a.iter().all(|v| v.is_finite()))
        } else {
            None
        };
        match (self.mode, steer) {
            (Mode::Approach { .. }, Some(a)) | (Mode::Explore, Some(a)) => {
                // While exploring, only a repulsion (or a crossing) steers; the direction
                // adds to it.
                action = a;
                if self.mode == Mode::Explore && self.crossing.is_none() {
                    for j in 0..A {
                        action[j] += self.direction[j] * half[j];
                    }
                }
            }
            _ => {
                for j in 0..A {
                    action[j] = mid[j] + self.direction[j] * half[j];
                }
            }
        }
        // Keep the direction, scaling the whole action into the bounds.
        let over = (0..A)
            .map(|j| (action[j] - mid[j]).abs() / half[j])
            .fold(1.0, f64::max);
        for j in 0..A {
            action[j] = mid[j] + (action[j] - mid[j]) / over;
            action[j] += p.dither * half[j] * self.rng.symmetric();
            action[j] = action[j].clamp(self.low[j], self.high[j]);
        }
        if !action.iter().all(|v| v.is_finite()) {
            // Never returned: the exploring direction instead.
            for j in 0..A {
                action[j] = (mid[j] + self.direction[j] * half[j]).clamp(self.low[j], self.high[j]);
            }
        }
        // A new exploring direction after an exponential time of mean `turn` (not while a
        // spiral sets it).
        if self.rng.uniform() < 1.0 - libm::exp(-dt / p.turn) && self.spiral.is_none() {
            random_direction(&mut self.rng, &mut self.direction.0);
        }
        self.last = Some(Last {
            sensation: Array(*s),
            action: Array(action),
        });
        Ok(action)
    }

    /// Where to aim, near the goal: an anticipation is the best sensation of the passes
    /// that detected it, which may be a graze of the bump's flank, not its top. Within a
    /// width of it, the agent estimates the reward's local slope g from its own jitter (a
    /// running least-squares fit of the reward on the sensation) and aims at the centre of
    /// a Gaussian bump of width σ with that slope: s̄ + σ²·g / r̄ (for
    /// r = h·e^{−|s−c|²/2σ²}, ∇r / r = (c − s)/σ²), at most 2σ from the anticipation. σ is
    /// the anticipation's width, or the distance the agent travels in one horizon if that
    /// is larger. Once the reward it gets there exceeds the anticipation's `level` by the
    /// learner's prominence, it is on a higher part of the bump than any detection made:
    /// sitting still, it makes no pass for the learner to detect anew, so its own fit
    /// guides it, at most 2σ from where it is, however far that takes it from the
    /// anticipation (a graze 2σ from the top otherwise holds it on the flank).
    fn climb(
        &mut self,
        s: &[f64; D],
        r: f64,
        dt: f64,
        goal: &Array<f64, D>,
        (level, width): (f64, f64),
    ) -> Array<f64, D> {
        let above =
            self.near_time >= CLIMB_TIME && self.near_r > level + self.params.many.prominence;
        if !above && distance(s, &goal.0) > 2.0 * width {
            return *goal;
        }
        if self.near_time == 0.0 {
            self.near_s = Array(*s);
            self.near_r = r;
            self.near_ss = Array([Array([0.0; D]); D]);
            self.near_sr = Array([0.0; D]);
        }
        self.near_time = (self.near_time + dt).min(f64::MAX);
        // Welford-style running (co)variances with exponential weights.
        let w = (dt / self.near_time.min(CLIMB_TIME)).min(1.0);
        let mut ds = [0.0; D];
        for i in 0..D {
            ds[i] = s[i] - self.near_s[i];
            self.near_s[i] += w * ds[i];
        }
        // Saturated: rewards of opposite signs near f64::MAX must not leave ∞ in the state.
        let dr = saturate(r - self.near_r);
        self.near_r = toward(self.near_r, r, w);
        for i in 0..D {
            for j in 0..D {
                self.near_ss[i][j] = (1.0 - w) * (self.near_ss[i][j] + w * ds[i] * ds[j]);
            }
            self.near_sr[i] = saturate((1.0 - w) * (self.near_sr[i] + w * ds[i] * dr));
        }
        if self.near_time < CLIMB_TIME {
            return *goal;
        }
        let mut m = self.near_ss.0.map(|row| row.0);
        let trace: f64 = (0..D).map(|i| m[i][i]).sum();
        for (i, row) in m.iter_mut().enumerate() {
            row[i] += 1e-3 * trace;
        }
        let mut g = self.near_sr.0;
        if solve(&mut m, &mut g, 1e-12 * trace.max(1e-300)).is_none() {
            return *goal;
        }
        let centre = if above { self.near_s } else { *goal };
        let mut aim = Array([0.0; D]);
        if self.near_r > 0.0 {
            let scale = width * width / self.near_r;
            for i in 0..D {
                aim[i] = self.near_s[i] + scale * g[i];
            }
        } else {
            // At or below 0 the reward here is no bump's top (a pit's flank, say, where a
            // run that began on it made its start a peak): the Gaussian's centre does not
            // apply. A slope that changes the reward by more than the prominence over a
            // width is followed uphill, 2σ at a time; a flatter one is noise.
            let slope = libm::sqrt(g.iter().map(|v| v * v).sum::<f64>());
            if !(width * slope > self.params.many.prominence) {
                return centre;
            }
            for i in 0..D {
                aim[i] = self.near_s[i] + 2.0 * width * g[i] / slope;
            }
        }
        let off = distance(&aim.0, &centre.0);
        if off > 2.0 * width {
            for i in 0..D {
                aim[i] = centre[i] + (aim[i] - centre[i]) * 2.0 * width / off;
            }
        }
        aim
    }

    /// The best goal: its rank, sensation, level and width.
    /// `inverter` caches the model's [`Inverter`] (`None`: not made yet).
    fn choose(
        &self,
        s: &[f64; D],
        inverter: &mut Option<Option<Inverter<D, A>>>,
    ) -> Option<(usize, Array<f64, D>, f64, f64)> {
        let p = self.params;
        let half: [f64; A] = core::array::from_fn(|j| 0.5 * (self.high[j] - self.low[j]));
        let floor = self.resolvable_floor();
        let mut best: Option<(f64, usize, Array<f64, D>, f64, f64)> = None;
        for (rank, e) in self.many.ranked(Kind::Reward).enumerate() {
            let latest = self.exhausted_within(e.sensation(), e.width().max(floor));
            // Worth going for: what it expects to find there above what exploring pays (at
            // its upper confidence bound), by more than the learner's own
            // significance (its prominence).
            let value = e.reward() * self.availability_since(latest)
                - self.background
                - self.background_error(e.width(), floor);
            if !(value > p.many.prominence) {
                continue;
            }
            let mut gap = [0.0; D];
            for i in 0..D {
                gap[i] = e.sensation()[i] - s[i];
            }
            // The time to close the gap at full speed: the action·time it needs, over the
            // largest action.
            let travel = match inverter.get_or_insert_with(|| self.model.inverter()) {
                Some(f) => {
                    let a = f.apply(&gap);
                    (0..A).map(|j| a[j].abs() / half[j]).fold(0.0, f64::max)
                }
                None => continue,
            };
            if !self.ripe_since(latest, travel + p.stay) {
                continue;
            }
            let score = value / (travel + p.stay);
            if best.as_ref().map_or(true, |b| score > b.0) {
                let mut place = Array([0.0; D]);
                place.0.copy_from_slice(e.sensation());
                best = Some((score, rank, place, e.reward(), e.width()));
            }
        }
        best.map(|(_, rank, place, level, width)| (rank, place, level, width))
    }

    /// The bonus on the background: its standard error, for a goal of `width` (`floor`: the
    /// resolvable floor). Its samples are correlated over the time the agent takes to
    /// cross a bump of that width at full speed, so the background holds about
    /// `background_time` / that time independent ones: forty steps that went through a pit
    /// tell little of what exploring pays, hundreds at the reward noise's level a lot.
    /// Optimism in the face of uncertainty, as in UCB1 (Auer, Cesa-Bianchi & Fischer,
    /// *Machine Learning* 47, 2002): the bonus is the standard error times √(2·ln t), t the
    /// independent samples the whole run could have given (the agent's clock over the same
    /// crossing time), and at least one standard error. A goal held against a few samples
    /// of exploring is so given up as the run goes on without more of them. 0 where it
    /// cannot be computed.
    fn background_error(&self, width: f64, floor: f64) -> f64 {
        let var = (self.background_square - self.background * self.background).max(0.0);
        let crossing = self.params.horizon * width.max(floor) / floor;
        // UCB1's 2·ln t (at least 1): what exploring pays is looked at again as the run
        // grows without it.
        let spread = (2.0 * libm::log(self.clock / crossing)).max(1.0);
        let error = libm::sqrt(var * spread * crossing / self.background_time);
        if error.is_finite() {
            error
        } else {
            0.0
        }
    }

    /// Whether sample `s` is of the world at large: taken while exploring, or while
    /// approaching a goal more than [`TRANSIT_WIDTHS`] widths from every anticipated
    /// reward (the goal, and the one it may be leaving).
    fn at_large(&self, s: &[f64; D]) -> bool {
        match self.mode {
            Mode::Explore => true,
            Mode::Approach { .. } => {
                // In any order (no ranking), and one horizon's travel for every entry.
                let floor = self.resolvable_floor();
                self.many
                    .entries()
                    .filter(|e| e.kind() == Kind::Reward)
                    .all(|e| distance(s, e.sensation()) > TRANSIT_WIDTHS * e.width().max(floor))
            }
        }
    }

    /// A width below what the agent travels in one horizon cannot be resolved by its
    /// control: a detection made while it moved slowly (or while a reward drained under it,
    /// foraging) can measure a bump as narrow as its own jitter, or 0. The climb, and the
    /// matching of a place with its exhaustion records, use at least that distance.
    fn resolvable(&self, width: f64) -> f64 {
        width.max(self.resolvable_floor())
    }

    /// What the agent travels in one horizon at full speed: [`resolvable`](Self::resolvable)
    /// without the width.
    fn resolvable_floor(&self) -> f64 {
        let p = self.params;
        let reach = (0..D)
            .map(|i| {
                (0..A)
                    .map(|j| self.model.jacobian[i][j] * 0.5 * (self.high[j] - self.low[j]))
                    .map(|v| v * v)
                    .sum::<f64>()
            })
            .sum::<f64>();
        p.horizon * libm::sqrt(reach)
    }

    /// The time of the latest exhaustion record within [`resolvable`](Self::resolvable)
    /// `width` of `sensation`, if any.
    fn exhausted_at(&self, sensation: &[f64], width: f64) -> Option<f64> {
        self.exhausted_within(sensation, self.resolvable(width))
    }

    /// The time of the latest exhaustion record within `radius` of `sensation`, if any.
    fn exhausted_within(&self, sensation: &[f64], radius: f64) -> Option<f64> {
        self.exhausted
            .0
            .iter()
            .filter(|x| x.used && distance(&x.sensation.0, sensation) <= radius)
            .map(|x| x.time)
            .reduce(f64::max)
    }

    /// How far a reward has recovered since the agent last found it exhausted (`latest`,
    /// from [`exhausted_at`](Self::exhausted_at) at its place and width): 1 − e^{−t/regrow},
    /// else 1.
    fn availability_since(&self, latest: Option<f64>) -> f64 {
        match latest {
            None => 1.0,
            Some(latest) => 1.0 - libm::exp(-(self.clock - latest) / self.regrow),
        }
    }

    /// [`ripe_since`](Self::ripe_since) of the reward at `sensation`, of width `width`.
    #[cfg(test)]
    fn ripe(&self, sensation: &[f64], width: f64, overhead: f64) -> bool {
        self.ripe_since(self.exhausted_at(sensation, width), overhead)
    }

    /// Whether a reward has regrown enough to go for, a cycle (the trip and the stay)
    /// costing `overhead`: not found exhausted (`latest`, the latest exhaustion record near
    /// it, as for [`availability_since`](Self::availability_since), is `None`), or found so
    /// t ago with its recovery a(t) = 1 − e^{−t/τ} past the best time to return, where the
    /// rate of the cycle a(t)/(t + overhead) stops growing: a′(t)·(t + overhead) ≤ a(t) (the
    /// marginal value theorem, Charnov 1976, "Optimal foraging, the marginal value theorem",
    /// Theoretical Population Biology 9(2)). Going earlier harvests a little often; until
    /// then the agent explores, and may find other rewards.
    fn ripe_since(&self, latest: Option<f64>, overhead: f64) -> bool {
        let Some(latest) = latest else {
            return true;
        };
        let t = self.clock - latest;
        let left = libm::exp(-t / self.regrow);
        left * (t + overhead) / self.regrow <= 1.0 - left
    }

    /// On a return to a reward it had found exhausted t ago, the share f of its level found
    /// again says how fast it regrows, if it regrows as 1 − e^{−t/τ}: τ = −t / ln(1 − f).
    /// The estimate is the mean of the log of those τ (a geometric mean: one slow return
    /// weighs as much as one fast one), over the last few returns.
    fn learn_regrowth(&mut self, sensation: &Array<f64, D>, level: f64, width: f64) {
        let Some(latest) = self.exhausted_at(&sensation.0, width) else {
            return;
        };
        if !(level > 0.0) {
            return;
        }
        let elapsed = self.clock - latest;
        let found = (self.arrival_peak / level).clamp(0.01, 0.99);
        let tau = -elapsed / libm::log(1.0 - found);
        if tau.is_finite() && tau > 0.0 {
            let log = libm::log(self.regrow) + 0.25 * (libm::log(tau) - libm::log(self.regrow));
            self.regrow = libm::exp(log);
        }
    }

    /// How many times it has judged its goal exhausted and left it.
    pub fn exhaustions(&self) -> u64 {
        self.exhaustions
    }

    /// The current estimate of the time an exhausted reward takes to regrow (starts at
    /// [`AgentParams::regrow`]).
    pub fn regrow_estimate(&self) -> f64 {
        self.regrow
    }

    fn mark_exhausted(&mut self, sensation: &Array<f64, D>) {
        // The record of this place, else a free one, else the oldest.
        let slot = (0..N)
            .find(|&i| {
                let x = &self.exhausted[i];
                x.used && distance(&x.sensation.0, &sensation.0) <= 1e-9
            })
            .or_else(|| (0..N).find(|&i| !self.exhausted[i].used))
            .or_else(|| {
                (0..N).min_by(|&i, &j| self.exhausted[i].time.total_cmp(&self.exhausted[j].time))
            });
        self.exhaustions += 1;
        if let Some(i) = slot {
            self.exhausted[i] = Exhausted {
                sensation: *sensation,
                time: self.clock,
                used: true,
            };
        }
        self.mode = Mode::Explore;
    }

    /// The anticipated punishments that repel, in rank order. A dip is a punishment to the
    /// learner when it is below the typical reward, which rises while the agent sits at
    /// rewards; to the agent, only when it is worse than exploring pays, by the learner's
    /// significance.
    fn repelling(&self) -> impl Iterator<Item = &anticipate::Anticipation<f64, Array<f64, D>>> {
        let bar = self.background - self.params.many.prominence;
        self.many
            .ranked(Kind::Punishment)
            .filter(move |e| e.reward() < bar)
    }

    /// How far the repulsion of a punishment of `width` (at least `floor`) reaches while
    /// exploring (see [`repel`](Self::repel)).
    fn exploring_reach(&self, width: f64, floor: f64) -> f64 {
        let width = width.max(floor);
        width + (self.params.repel_widths - 1.0) * width.min(2.0 * floor)
    }

    /// Whether the spell of exploring at `x`, on a line, is trapped: its span (grown only
    /// by more than half a horizon's travel, so that sensor noise does not grow it) has not
    /// grown for [`TRAPPED_TRAVERSALS`] traversals of it at full speed, and each of its ends
    /// is a wall it was stopped at or lies within the repulsion of an anticipated
    /// punishment beyond it. On a line there is no way round a punishment: an agent that
    /// crossed one before it knew it (a cold test: 6 of 10 seeds of the corridor with its
    /// first box a pit) was kept between it and the wall for the rest of the run, and never
    /// explored the rest of the line.
    fn trapped(&mut self, x: f64) -> bool {
        let floor = self.resolvable_floor();
        let clock = self.clock;
        let known = self.repelling().count();
        // A punishment learnt (or given up) since the span began changes where the agent
        // can go: the span begins again (the span from the start across a pit crossed
        // unknowing is not the pocket behind it).
        if self.spell.is_some_and(|spell| spell.known != known) {
            self.spell = None;
        }
        let spell = self.spell.get_or_insert(Spell {
            low: x,
            high: x,
            grew: clock,
            walls: [false; 2],
            known,
        });
        let margin = 0.5 * floor;
        if x > spell.high + margin {
            (spell.high, spell.grew, spell.walls[1]) = (x, clock, false);
        }
        if x < spell.low - margin {
            (spell.low, spell.grew, spell.walls[0]) = (x, clock, false);
        }
        let spell = *spell;
        // Travel per unit of time at full speed: one horizon's travel over the horizon.
        let speed = floor / self.params.horizon;
        if clock - spell.grew <= TRAPPED_TRAVERSALS * (spell.high - spell.low + floor) / speed {
            return false;
        }
        let repelled = |end: f64, side: f64| {
            self.repelling().any(|e| {
                let beyond = (e.sensation()[0] - end) * side;
                beyond >= 0.0 && beyond <= self.exploring_reach(e.width(), floor) + margin
            })
        };
        let repelled_at = [repelled(spell.low, -1.0), repelled(spell.high, 1.0)];
        if self.explored.is_some_and(|e| e.known != known) {
            self.explored = None;
        }
        let explored = self.explored.get_or_insert(spell);
        (explored.low, explored.high) =
            (explored.low.min(spell.low), explored.high.max(spell.high));
        (spell.walls[0] || repelled_at[0]) && (spell.walls[1] || repelled_at[1])
    }

    /// Exploring on a line: the point to steer to while crossing a known punishment, if it
    /// is crossing one. A trapped spell ([`trapped`](Self::trapped)) that knows no reward
    /// crosses the nearest anticipated punishment worse than exploring (the one that turns
    /// it back) to a point as far beyond its centre as the repulsion reaches, with that
    /// punishment's repulsion off, and then explores anew from there. This enters a known
    /// core, which issue 12's target forbids: it is the price of the rest of the line
    /// (measured and reported in docs/control.md, "Pits on the corridor"). Knowing a reward
    /// (exhausted, or not worth its trip now), it does not cross: in the foraging corridor,
    /// pockets it had explored were crossed into again and again. The crossing ends at that
    /// point, when a goal is worth going for, or after twice the time it takes at full
    /// speed from where it began.
    fn cross(&mut self, x: f64) -> Option<f64> {
        let floor = self.resolvable_floor();
        let speed = floor / self.params.horizon;
        if let Some(c) = self.crossing {
            if (x - c.far).abs() > floor && self.clock - c.since <= c.limit(speed) {
                return Some(c.far);
            }
            // Its point counts as explored even if it was not reached (a wall before it):
            // crossing towards it again would find nothing more.
            if let Some(e) = &mut self.explored {
                (e.low, e.high) = (e.low.min(c.far), e.high.max(c.far));
            }
            self.crossing = None;
            self.spell = None;
            return None;
        }
        let p = self.params;
        let trapped = self.trapped(x);
        let knows_reward = self
            .many
            .ranked(Kind::Reward)
            .any(|e| e.reward() > self.background + p.many.prominence);
        if !trapped || knows_reward {
            return None;
        }
        // Only towards new ground: a side where some punishment's crossing leads beyond the
        // explored line. With none left, a crossing can find nothing new (a cold test: with
        // two pits and no reward, the agent crossed them 34–40 times in 20 000 steps): it
        // goes to the widest pocket, where the known punishments are farthest, and explores
        // on there.
        let beyond = |pit: f64, reach: f64| pit + (pit - x).signum() * (reach + floor);
        let open = self.explored.map_or([true; 2], |e| {
            let mut open = [false; 2];
            for p in self.repelling() {
                let pit = p.sensation()[0];
                let far = beyond(pit, self.exploring_reach(p.width(), floor));
                if pit < x && far < e.low - floor {
                    open[0] = true;
                }
                if pit > x && far > e.high + floor {
                    open[1] = true;
                }
            }
            open
        });
        let toward = match (open, self.explored) {
            ([false, false], Some(e)) => self.widest_pocket(x, e.low, e.high)?,
            _ => open,
        };
        let nearest = self
            .repelling()
            .map(|e| (e.sensation()[0], self.exploring_reach(e.width(), floor)))
            .filter(|(pit, _)| *pit != x && toward[usize::from(*pit > x)])
            .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()));
        let Some((pit, reach)) = nearest else {
            // No known punishment on the way to new ground: explore on.
            self.spell = None;
            return None;
        };
        let far = beyond(pit, reach);
        self.crossing = Some(Crossing {
            pit,
            far,
            start: x,
            since: self.clock,
        });
        Some(far)
    }

    /// On a line explored from `low` to `high`: the side (low, high) towards
    /// the pocket between known punishments (and the walls) that is widest, the farthest
    /// from them all, or `None` when `x` is in it.
    fn widest_pocket(&self, x: f64, low: f64, high: f64) -> Option<[bool; 2]> {
        // The punishments' centres, in order: at most N, on the stack.
        let mut pits = [0.0; N];
        let mut n = 0;
        for e in self.repelling() {
            pits[n] = e.sensation()[0];
            n += 1;
        }
        let pits = &mut pits[..n];
        pits.sort_unstable_by(f64::total_cmp);
        let edge = |i: usize| match i {
            0 => low.min(pits.first().copied().unwrap_or(low)),
            i if i > n => high.max(pits.last().copied().unwrap_or(high)),
            i => pits[i - 1],
        };
        // Pocket i lies between edge(i) and edge(i + 1).
        let widest = (0..=n)
            .max_by(|&a, &b| (edge(a + 1) - edge(a)).total_cmp(&(edge(b + 1) - edge(b))))
            .unwrap_or(0);
        let here = pits.iter().filter(|&&p| p < x).count();
        match here.cmp(&widest) {
            core::cmp::Ordering::Equal => None,
            core::cmp::Ordering::Less => Some([false, true]),
            core::cmp::Ordering::Greater => Some([true, false]),
        }
    }

    /// Adds to `delta` a push away from each anticipated punishment (below what exploring
    /// pays) within `repel_widths` of its width: out to that radius within the horizon.
    /// Within that radius it first takes out the part of `delta` that heads into the
    /// punishment, all of it from half the radius in: a far goal asks for a rate of change
    /// many times the push, and would draw the agent straight through a punishment on the
    /// line to it (the local minimum of potential fields, Koren & Borenstein, ICRA 1991).
    /// What is left goes round it. The radius reaches no nearer the punishment than the
    /// `goal` it goes for, nor less than one width: the reward sensed there is already the
    /// punishment's and the reward's together, so the push keeps it off the way, not off
    /// the goal (a punishment anticipated from a graze 2 widths from a reward, at 3 widths,
    /// held the agent off the reward's top: 0.63 of the oracle's rate). The width is at
    /// least what the agent travels in one horizon ([`resolvable`](Self::resolvable)): a
    /// punishment is often detected on a pass that turns or grazes it, and measured far
    /// narrower than it is (0.2–6.3 against a true 20 in 5 of 8 seeds of a scan layout,
    /// docs/control.md), which left a repulsion smaller than its core. Exploring (no
    /// goal), the margin beyond the first width is at most two horizons of travel per
    /// width: a punishment learnt very wide keeps the search off no more than a narrow one.
    fn repel(&self, s: &[f64; D], delta: &mut [f64; D], goal: Option<&Array<f64, D>>) {
        let p = self.params;
        let floor = self.resolvable_floor();
        for e in self.repelling() {
            let width = e.width().max(floor);
            if self
                .crossing
                .is_some_and(|c| (c.pit - e.sensation()[0]).abs() <= width)
            {
                continue;
            }
            // On a line, a goal beyond a punishment is reached only through it: going for
            // it, the agent crosses (a cold test: foraging, 9 of 20 seeds sat 1.7 widths
            // from a pit for 18 000 steps, going for the reward beyond it).
            if let (Some(g), true) = (goal, A == 1 && D == 1) {
                let (x, pit, to) = (s[0], e.sensation()[0], g[0]);
                if (pit - x) * (to - x) > 0.0 && (pit - x).abs() < (to - x).abs() {
                    continue;
                }
            }
            let radius = match goal {
                Some(g) => (p.repel_widths * width).min(distance(&g.0, e.sensation()).max(width)),
                // Exploring, the margin beyond the core is `repel_widths` − 1 widths, each at
                // most two horizons of travel: a punishment learnt very wide (three pits
                // merged into one 66 wide) needs no wider margin than a narrow one, and its
                // 3 widths had kept the search off the reward 138 away (seeds 6 and 14 of the
                // scan's triangle).
                None => self.exploring_reach(width, floor),
            };
            let d = distance(s, e.sensation());
            if d >= radius || d <= 0.0 {
                continue;
            }
            // The unit vector away from it, and how much of delta heads against it.
            let away: [f64; D] = core::array::from_fn(|i| (s[i] - e.sensation()[i]) / d);
            let heading: f64 = (0..D).map(|i| delta[i] * away[i]).sum();
            if heading < 0.0 {
                let share = ((radius - d) / (0.5 * radius)).min(1.0);
                for i in 0..D {
                    delta[i] -= share * heading * away[i];
                }
            }
            let push = (radius - d) / p.horizon;
            for i in 0..D {
                delta[i] += away[i] * push;
            }
        }
    }

    /// The anticipations.
    pub fn anticipations(&self) -> &ManyRewards<f64, Array<f64, D>, N> {
        &self.many
    }

    /// The model's current Jacobian: row i, how fast sensation i changes per unit of each
    /// action component.
    pub fn jacobian(&self) -> [[f64; A]; D] {
        self.model.jacobian.0.map(|row| row.0)
    }

    /// What it is doing.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The parameters.
    pub fn params(&self) -> AgentParams {
        self.params
    }

    /// Time since it was built (the sum of the `dt`s).
    pub fn clock(&self) -> f64 {
        self.clock
    }
}

impl<const D: usize, const A: usize, const N: usize> Serialize for Agent<D, A, N> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Agent::serialize(self, s)
    }
}

impl<'de, const D: usize, const A: usize, const N: usize> Deserialize<'de> for Agent<D, A, N> {
    fn deserialize<De: serde::Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        let agent = Agent::deserialize(d)?;
        // Its learner was built from its parameters: a state that says otherwise was edited.
        if agent.many.params() != agent.params.many {
            return Err(serde::de::Error::custom(
                "field \"params.many\": expected the parameters of its learner (\"many.params\")",
            ));
        }
        // The checks `build` makes (an edited state with low > high made `clamp` panic).
        agent
            .params
            .validate()
            .map_err(|e| serde::de::Error::custom(format_args!("field \"params\": {e}")))?;
        check_bounds(&agent.low.0, &agent.high.0)
            .map_err(|e| serde::de::Error::custom(format_args!("fields \"low\", \"high\": {e}")))?;
        // What no run can reach (a cold test: an edited information of −1e300 left the
        // model's Jacobian at 1 where it is 2.5; a regrow of −1 was read as one).
        let field = |name: &str| {
            serde::de::Error::custom(format_args!(
                "field \"{name}\": expected a finite number ≥ 0"
            ))
        };
        for (name, v) in [
            ("clock", agent.clock),
            ("background_time", agent.background_time),
            ("at_goal_time", agent.at_goal_time),
            ("near_time", agent.near_time),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(field(name));
            }
        }
        if !(agent.regrow > 0.0 && agent.regrow.is_finite()) {
            return Err(serde::de::Error::custom(
                "field \"regrow\": expected a finite time > 0",
            ));
        }
        // `random_direction` draws unit vectors; a longer one was clamped into the bounds
        // and acted, a shorter one explored at less than full speed.
        let norm2: f64 = agent.direction.0.iter().map(|v| v * v).sum();
        if !(agent.direction.0.iter().all(|v| v.is_finite()) && (norm2 - 1.0).abs() <= 1e-9) {
            return Err(serde::de::Error::custom(
                "field \"direction\": expected a unit vector of finite numbers",
            ));
        }
        if let Some(spell) = agent.spell {
            if !([spell.low, spell.high, spell.grew]
                .iter()
                .all(|v| v.is_finite())
                && spell.low <= spell.high)
            {
                return Err(serde::de::Error::custom(
                    "field \"spell\": expected finite numbers with low ≤ high",
                ));
            }
        }
        if let Some(e) = agent.explored {
            if !([e.low, e.high, e.grew].iter().all(|v| v.is_finite()) && e.low <= e.high) {
                return Err(serde::de::Error::custom(
                    "field \"explored\": expected finite numbers with low ≤ high",
                ));
            }
        }
        if let Some(c) = agent.crossing {
            if ![c.pit, c.far, c.start, c.since]
                .iter()
                .all(|v| v.is_finite())
            {
                return Err(serde::de::Error::custom(
                    "field \"crossing\": expected finite numbers",
                ));
            }
        }
        // A goal's rank indexes the anticipated rewards, of which there are at most N.
        if let Mode::Approach { rank } = agent.mode {
            if rank >= N {
                return Err(serde::de::Error::custom(format_args!(
                    "field \"mode\": expected a goal's rank below the capacity {N}, got {rank}"
                )));
            }
        }
        agent
            .model
            .check()
            .map_err(|m| serde::de::Error::custom(format_args!("field \"{m}\"")))?;
        Ok(agent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    fn bump(x: f64, c: f64) -> f64 {
        libm::exp(-0.5 * ((x - c) / 20.0) * ((x - c) / 20.0))
    }

    /// A 2-D point at velocity control in [0, 500]², sensing distances to three landmarks,
    /// a reward at (400, 120): the agent's sensations, rewards and actions over `steps`.
    fn landmarks(
        agent: &mut Agent<3, 2, 8>,
        p: &mut [f64; 2],
        steps: usize,
    ) -> Vec<(f64, [f64; 2])> {
        let marks = [[0.0, 0.0], [500.0, 0.0], [0.0, 500.0]];
        let mut out = Vec::new();
        for _ in 0..steps {
            let s = marks.map(|m| libm::sqrt((p[0] - m[0]).powi(2) + (p[1] - m[1]).powi(2)));
            let d2 = (p[0] - 400.0).powi(2) + (p[1] - 120.0).powi(2);
            let r = libm::exp(-0.5 * d2 / 400.0);
            let a = agent.act(&s, r, 1.0).unwrap();
            p[0] = (p[0] + a[0]).clamp(0.0, 500.0);
            p[1] = (p[1] + a[1]).clamp(0.0, 500.0);
            out.push((r, a));
        }
        out
    }

    /// A cold test: on a line with a pit at 75 and a reward at 425, starting at 250, the
    /// agents that went left crossed the pit before they knew it and were kept between it
    /// and the wall at 0 for the rest of the run (6 of 10 seeds of `act --task corridor
    /// --heights=-1,1`). A pocket explored without a reward in it is left across the pit.
    #[test]
    fn an_agent_trapped_behind_a_known_pit_on_a_line_crosses_it() {
        let mut trapped = 0;
        for seed in 1..=10 {
            let mut agent = AgentParams::new()
                .seed(seed)
                .build::<1, 1, 8>([-2.5], [2.5])
                .unwrap();
            let (mut x, mut late, mut pocket) = (250.0f64, 0.0, false);
            let steps = 8000;
            for t in 0..steps {
                let r = bump(x, 425.0) - bump(x, 75.0);
                if t >= 3 * steps / 4 {
                    late += r;
                }
                let knows_pit = agent
                    .anticipations()
                    .ranked(Kind::Punishment)
                    .any(|e| (e.sensation()[0] - 75.0).abs() < 20.0);
                pocket |= knows_pit && x < 40.0;
                let a = agent.act(&[x], r, 1.0).unwrap();
                x = (x + a[0]).clamp(0.0, 500.0);
            }
            let rate = late / (steps / 4) as f64;
            assert!(rate > 0.9, "seed {seed}: {rate}");
            trapped += usize::from(pocket);
        }
        // Some seeds were behind the pit when they knew it, and still got to the reward.
        assert!(trapped >= 2, "{trapped}");
    }

    /// A third cold test: on a line with two pits and no reward, the agent crossed them
    /// again and again (34–40 entries into a known core in 20 000 steps of `act
    /// --heights=-1,-1`), and ended each spell in a pocket on a pit's flank. It crosses only
    /// towards ground it has not explored, then to the widest pocket, and explores there.
    #[test]
    fn with_nothing_to_find_beyond_them_known_pits_are_not_crossed_again() {
        let mut rates = 0.0;
        for seed in 1..=6 {
            let mut agent = AgentParams::new()
                .seed(seed)
                .build::<1, 1, 8>([-2.5], [2.5])
                .unwrap();
            let (mut x, mut late) = (250.0f64, 0.0);
            let (mut entries, mut inside) = (0, false);
            let steps = 20_000;
            for t in 0..steps {
                let r = -bump(x, 75.0) - bump(x, 425.0);
                if t >= 3 * steps / 4 {
                    late += r;
                }
                let known = agent.anticipations().ranked(Kind::Punishment).any(|e| {
                    [75.0, 425.0]
                        .iter()
                        .any(|p| (e.sensation()[0] - p).abs() < 20.0)
                });
                let core = [75.0, 425.0].iter().any(|p| (x - p).abs() < 20.0);
                entries += usize::from(core && !inside && known);
                inside = core;
                let a = agent.act(&[x], r, 1.0).unwrap();
                x = (x + a[0]).clamp(0.0, 500.0);
            }
            rates += late / (steps / 4) as f64;
            // 5 in each of these seeds (34 in seed 1 with the nearest pit always crossed).
            assert!(entries <= 6, "seed {seed}: {entries} entries");
        }
        // The middle pocket's edges are on the pits' flanks: −0.021 to −0.050 a step by seed,
        // −0.030 on average (seed 1 at −0.092 before).
        assert!(rates / 6.0 > -0.045, "{}", rates / 6.0);
    }

    /// A second cold test: foraging on a line with a reward on each side of a pit, the
    /// agent went for the regrown reward beyond the pit and was held at the repulsion's edge
    /// for the rest of the run. Going for a goal beyond a known pit, it crosses it.
    #[test]
    fn foraging_on_a_line_crosses_a_known_pit_to_the_reward_beyond() {
        // Seeds that learn of both rewards (having crossed the pit before they knew it):
        // 5 of these 12 forage both sides; none did before.
        let mut both = 0;
        for seed in 1..=12 {
            let mut agent = AgentParams::new()
                .seed(seed)
                .build::<1, 1, 8>([-2.5], [2.5])
                .unwrap();
            let (mut x, mut resource) = (150.0f64, [1.0f64, 1.0]);
            let mut visits = [0usize; 2];
            let steps = 20_000;
            for t in 0..steps {
                let presence = [bump(x, 75.0), bump(x, 425.0)];
                let r = presence[0] * resource[0] + presence[1] * resource[1] - bump(x, 250.0);
                for i in 0..2 {
                    resource[i] = (resource[i] - presence[i] / 50.0 + 1.0 / 500.0).clamp(0.0, 1.0);
                    if t >= steps / 2 && presence[i] > 0.5 {
                        visits[i] += 1;
                    }
                }
                let a = agent.act(&[x], r, 1.0).unwrap();
                x = (x + a[0]).clamp(0.0, 500.0);
            }
            // Both sides foraged in the second half of the run.
            both += usize::from(visits.iter().all(|&v| v > 200));
        }
        assert!(both >= 4, "{both}");
    }

    /// The span and the crossing are in the snapshot: an agent saved in the middle of a
    /// crossing resumes it bit for bit.
    #[test]
    fn a_crossing_resumes_bit_identically() {
        let step = |agent: &mut Agent<1, 1, 8>, x: &mut f64| {
            let r = bump(*x, 425.0) - bump(*x, 75.0);
            let a = agent.act(&[*x], r, 1.0).unwrap();
            *x = (*x + a[0]).clamp(0.0, 500.0);
            a[0].to_bits()
        };
        // Seed 1 goes left first, and is behind the pit when it learns it.
        let mut agent = AgentParams::new()
            .seed(1)
            .build::<1, 1, 8>([-2.5], [2.5])
            .unwrap();
        let mut x = 250.0;
        let mut t = 0;
        while agent.crossing.is_none() {
            step(&mut agent, &mut x);
            t += 1;
            assert!(t < 8000, "no crossing");
        }
        step(&mut agent, &mut x);
        assert!(agent.crossing.is_some());
        let json = serde_json::to_string(&agent).unwrap();
        let mut resumed: Agent<1, 1, 8> = serde_json::from_str(&json).unwrap();
        assert_eq!(resumed, agent);
        let mut y = x;
        for _ in 0..500 {
            assert_eq!(step(&mut agent, &mut x), step(&mut resumed, &mut y));
        }
        assert_eq!(resumed, agent);
    }

    #[test]
    fn a_snapshot_resumes_bit_identically() {
        // At 100 steps it is still on its first spiral; by 1500 it has found the reward.
        for before in [100, 1500] {
            resumes_bit_identically_after(before);
        }
    }

    fn resumes_bit_identically_after(before: usize) {
        let mut agent = AgentParams::new()
            .seed(5)
            .build::<3, 2, 8>([-2.5; 2], [2.5; 2])
            .unwrap();
        let mut p = [250.0, 250.0];
        landmarks(&mut agent, &mut p, before);
        let exploring = agent.mode() == Mode::Explore;
        assert_eq!(exploring && agent.spiral.is_some(), before == 100);
        let json = serde_json::to_string(&agent).unwrap();
        let mut resumed: Agent<3, 2, 8> = serde_json::from_str(&json).unwrap();
        assert_eq!(resumed, agent);
        let mut q = p;
        let a = landmarks(&mut agent, &mut p, 1500);
        let b = landmarks(&mut resumed, &mut q, 1500);
        let bits = |v: &[(f64, [f64; 2])]| -> Vec<u64> {
            v.iter()
                .flat_map(|(r, a)| [r.to_bits(), a[0].to_bits(), a[1].to_bits()])
                .collect()
        };
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(resumed, agent);
    }

    /// The path of an agent exploring a plane without walls or rewards, sensing its
    /// position: `steps` positions from (0, 0).
    fn wander(spiral: f64, steps: usize) -> Vec<[f64; 2]> {
        let mut agent = AgentParams::new()
            .seed(9)
            .spiral(spiral)
            .build::<2, 2, 8>([-2.5; 2], [2.5; 2])
            .unwrap();
        let mut p = [0.0, 0.0];
        let mut path = Vec::new();
        for _ in 0..steps {
            let a = agent.act(&p, 0.0, 1.0).unwrap();
            p = [p[0] + a[0], p[1] + a[1]];
            path.push(p);
        }
        path
    }

    /// The widest gap a path leaves in the disc of radius `radius` about (0, 0): the
    /// largest distance from a point of a 5-unit grid in it to the nearest position.
    fn widest_gap(path: &[[f64; 2]], radius: f64) -> f64 {
        let mut widest = 0.0f64;
        let n = (radius / 5.0) as i32;
        for i in -n..=n {
            for j in -n..=n {
                let q = [5.0 * i as f64, 5.0 * j as f64];
                if q[0].hypot(q[1]) > radius {
                    continue;
                }
                let nearest = path
                    .iter()
                    .map(|p| (p[0] - q[0]).hypot(p[1] - q[1]))
                    .fold(f64::INFINITY, f64::min);
                widest = widest.max(nearest);
            }
        }
        widest
    }

    #[test]
    fn an_exploring_spiral_leaves_no_gap_wider_than_half_its_turns() {
        // Turns 32 time units apart at speed 2.5 are 80 apart: no point of the disc it has
        // covered is farther than 40 from the path (with the dither's wobble, 46).
        let path = wander(32.0, 600);
        // ρ = (v·T/2π)·√(4π·t/T) after t = 600: 195.
        let reach = path.last().unwrap()[0].hypot(path.last().unwrap()[1]);
        assert!((reach - 195.0).abs() < 20.0, "{reach}");
        let gap = widest_gap(&path, 150.0);
        assert!(gap <= 46.0, "{gap}");
        // The random walk of the same length leaves far wider gaps.
        let walk = widest_gap(&wander(0.0, 600), 150.0);
        assert!(walk > 2.0 * gap, "{walk} against {gap}");
    }

    #[test]
    fn a_spiral_too_tight_to_compute_gives_way_to_the_random_walk() {
        // With turns 1e-306 apart, 4π·t/T overflows at the first step: the agent must not
        // take NaN directions (the simulators make them a standstill), but walk.
        let path = wander(1e-306, 200);
        let end = path.last().unwrap();
        assert!(end.iter().all(|v| v.is_finite()));
        assert!(end[0].hypot(end[1]) > 100.0, "{end:?}");
    }

    #[test]
    fn a_wall_ends_the_spiral_and_the_random_walk_goes_on() {
        // Starting 30 from a wall, its spiral meets the wall within its second turn.
        let mut agent = AgentParams::new()
            .seed(2)
            .build::<2, 2, 8>([-2.5; 2], [2.5; 2])
            .unwrap();
        let mut p = [250.0, 30.0];
        let mut ended = None;
        for t in 0..400 {
            let a = agent.act(&p, 0.0, 1.0).unwrap();
            p = [
                (p[0] + a[0]).clamp(0.0, 500.0),
                (p[1] + a[1]).clamp(0.0, 500.0),
            ];
            if agent.spiral.is_none() && ended.is_none() {
                ended = Some((t, p));
            }
        }
        let (t, at) = ended.expect("the spiral never ended");
        assert!(at[1] < 5.0, "ended at {at:?}, step {t}: not at the wall");
        assert_eq!(agent.mode(), Mode::Explore);
        // Off the wall again: the random walk moves on.
        assert!(p[1] > 10.0 || p[0] < 5.0 || p[0] > 495.0, "{p:?}");
    }

    #[test]
    fn a_state_saved_before_the_spiral_resumes_as_it_would_have() {
        // Such a state has neither the parameter nor the spiral: it reads them as "no
        // spiral", as the agent it was saved from had.
        let mut agent = AgentParams::new()
            .seed(4)
            .spiral(0.0)
            .build::<3, 2, 8>([-2.5; 2], [2.5; 2])
            .unwrap();
        let mut p = [250.0, 250.0];
        landmarks(&mut agent, &mut p, 300);
        let mut old = serde_json::to_value(&agent).unwrap();
        let fields = old.as_object_mut().unwrap();
        assert!(fields.remove("spiral").is_some());
        let params = fields["params"].as_object_mut().unwrap();
        assert!(params.remove("spiral").is_some());
        let resumed: Agent<3, 2, 8> = serde_json::from_value(old).unwrap();
        assert_eq!(resumed, agent);
    }

    #[test]
    fn a_state_saved_before_the_backgrounds_error_reads_an_error_of_0() {
        let mut agent = AgentParams::new()
            .seed(4)
            .build::<3, 2, 8>([-2.5; 2], [2.5; 2])
            .unwrap();
        let mut p = [250.0, 250.0];
        landmarks(&mut agent, &mut p, 300);
        assert!(agent.background_error(20.0, agent.resolvable_floor()) > 0.0);
        let mut old = serde_json::to_value(&agent).unwrap();
        let fields = old.as_object_mut().unwrap();
        assert!(fields.remove("background_square").is_some());
        let resumed: Agent<3, 2, 8> = serde_json::from_value(old).unwrap();
        assert_eq!(
            resumed.background_error(20.0, resumed.resolvable_floor()),
            0.0
        );
        agent.background_square = 0.0;
        assert_eq!(resumed, agent);
    }

    /// Acts for `steps` on the samples `sample(t, position)` gives (sensation, reward,
    /// duration), moving a point in the 500 × 500 square by each action: every action is
    /// finite, and every 500 steps the state reads back from its JSON as it was.
    fn acts_finitely_and_reads_back(
        agent: &mut Agent<2, 2, 8>,
        steps: usize,
        mut sample: impl FnMut(usize, [f64; 2]) -> ([f64; 2], f64, f64),
    ) {
        let mut p = [250.0, 250.0];
        for t in 0..steps {
            let (s, r, dt) = sample(t, p);
            let a = agent.act(&s, r, dt).unwrap();
            assert!(a.iter().all(|v| v.is_finite()), "step {t}: {a:?}");
            p = [
                (p[0] + a[0]).clamp(0.0, 500.0),
                (p[1] + a[1]).clamp(0.0, 500.0),
            ];
            if t % 500 == 499 {
                let json = serde_json::to_string(agent).unwrap();
                let resumed: Agent<2, 2, 8> =
                    serde_json::from_str(&json).unwrap_or_else(|e| panic!("step {t}: {e}"));
                assert_eq!(&resumed, agent);
            }
        }
    }

    fn agent_for_the_ends(seed: u64) -> Agent<2, 2, 8> {
        AgentParams::new()
            .seed(seed)
            .build::<2, 2, 8>([-2.5; 2], [2.5; 2])
            .unwrap()
    }

    #[test]
    fn rewards_near_the_largest_float_keep_the_state_finite_and_resumable() {
        let mut agent = agent_for_the_ends(2);
        let big = [
            1e200,
            -1e200,
            f64::MAX,
            -f64::MAX,
            1e300,
            0.0,
            -1e-300,
            1e154,
        ];
        acts_finitely_and_reads_back(&mut agent, 2000, |t, p| (p, big[t % big.len()], 1.0));
        assert!(
            agent.background.is_finite() && agent.background_square.is_finite(),
            "{} {}",
            agent.background,
            agent.background_square
        );
    }

    #[test]
    fn sensations_and_rewards_at_the_ends_of_the_floats_keep_the_state_resumable() {
        let mut agent = agent_for_the_ends(3);
        let values = [0.0, 1e300, -1e300, f64::MAX, -f64::MAX, 1e-300, 250.0, -3.0];
        let durations = [1.0, 0.5, 2.0];
        let mut rng = SplitMix64::new(11);
        let mut pick = move |v: &[f64]| v[(rng.next_u64() % v.len() as u64) as usize];
        acts_finitely_and_reads_back(&mut agent, 3000, |_, _| {
            let s = [pick(&values), pick(&values)];
            (s, pick(&values), pick(&durations))
        });
    }

    #[test]
    fn durations_at_the_ends_of_the_floats_keep_the_state_resumable() {
        let mut agent = agent_for_the_ends(4);
        let durations = [1.0, 1e-300, 1e300, f64::MAX, 0.5, 5e-324];
        let mut rng = SplitMix64::new(12);
        acts_finitely_and_reads_back(&mut agent, 3000, |_, p| {
            let d2 = (p[0] - 300.0) * (p[0] - 300.0) + (p[1] - 260.0) * (p[1] - 260.0);
            let dt = durations[(rng.next_u64() % durations.len() as u64) as usize];
            (p, libm::exp(-0.5 * d2 / 400.0), dt)
        });
    }

    #[test]
    fn reaches_a_reward_seen_through_nonlinear_sensors() {
        let mut agent = AgentParams::new()
            .seed(1)
            .build::<3, 2, 8>([-2.5; 2], [2.5; 2])
            .unwrap();
        let mut p = [250.0, 250.0];
        let trace = landmarks(&mut agent, &mut p, 20_000);
        let late: f64 = trace[15_000..].iter().map(|(r, _)| r).sum::<f64>() / 5000.0;
        assert!(late > 0.8, "mean reward over the last 5000 steps {late}");
    }

    #[test]
    fn leaves_a_reward_it_has_exhausted_for_another() {
        // Two bumps at 100 and 400; each pays its resource, which the agent's presence
        // within a width drains in ~20 steps and which regrows over 500.
        let mut agent = AgentParams::new()
            .seed(2)
            .build::<1, 1, 8>([-2.5], [2.5])
            .unwrap();
        let (mut x, mut res) = (250.0_f64, [1.0_f64, 1.0]);
        let centres = [100.0, 400.0];
        let mut visits = [0u32; 2];
        let mut inside = [false; 2];
        for _ in 0..20_000 {
            let r = (0..2)
                .map(|i| res[i] * bump(x, centres[i]))
                .fold(0.0, f64::max);
            for i in 0..2 {
                let near = (x - centres[i]).abs() < 20.0;
                if near {
                    res[i] = (res[i] - 0.05).max(0.0);
                }
                res[i] = (res[i] + 1.0 / 500.0).min(1.0);
                if near && !inside[i] {
                    visits[i] += 1;
                }
                inside[i] = near;
            }
            let a = agent.act(&[x], r, 1.0).unwrap();
            x = (x + a[0]).clamp(0.0, 500.0);
        }
        assert!(visits.iter().all(|&v| v >= 5), "visits {visits:?}");
    }

    #[test]
    fn an_exhausted_reward_is_ripe_when_the_rate_of_its_cycle_stops_growing() {
        let mut agent = AgentParams::new()
            .regrow(300.0)
            .build::<1, 1, 8>([-2.5], [2.5])
            .unwrap();
        assert!(agent.ripe(&[100.0], 20.0, 100.0), "never exhausted");
        agent.mark_exhausted(&Array([100.0]));
        let ripe_at = |agent: &mut Agent<1, 1, 8>, t: f64| {
            agent.clock = t;
            agent.ripe(&[105.0], 20.0, 100.0)
        };
        // (1 − e^{−t/300})/(t + 100) is largest near t = 216: not before, from then on.
        assert!(!ripe_at(&mut agent, 30.0));
        assert!(!ripe_at(&mut agent, 205.0));
        assert!(ripe_at(&mut agent, 230.0));
        assert!(ripe_at(&mut agent, 5000.0));
        // Elsewhere, nothing was exhausted.
        assert!(agent.ripe(&[300.0], 20.0, 100.0));
    }

    #[test]
    fn a_bump_measured_narrower_than_a_horizon_of_travel_is_matched_at_that_distance() {
        // Foraging, a reward drains under a still agent: the learner can measure its width
        // as 0. Arrival and exhaustion records then match within what the agent travels in
        // one horizon (4 steps at full speed: 4·|J·a_max|), or it would never arrive.
        let mut agent = AgentParams::new()
            .build::<2, 2, 8>([-2.5, -2.5], [2.5, 2.5])
            .unwrap();
        agent.model.jacobian = Array([Array([1.0, 0.0]), Array([0.0, 1.0])]);
        let reach = 4.0 * (2.0_f64 * 2.5 * 2.5).sqrt();
        assert!((agent.resolvable(0.0) - reach).abs() < 1e-12);
        assert_eq!(agent.resolvable(50.0), 50.0);
        agent.clock = 7.0;
        agent.mark_exhausted(&Array([100.0, 100.0]));
        assert_eq!(agent.exhausted_at(&[108.0, 100.0], 0.0), Some(7.0));
        assert_eq!(agent.exhausted_at(&[130.0, 100.0], 0.0), None);
    }

    #[test]
    fn a_state_whose_parameters_disagree_with_its_learner_is_refused() {
        let agent = AgentParams::new().build::<1, 1, 8>([-2.5], [2.5]).unwrap();
        let mut v = serde_json::to_value(&agent).unwrap();
        let back: Agent<1, 1, 8> = serde_json::from_value(v.clone()).unwrap();
        assert_eq!(back, agent);
        v["params"]["many"]["background"] = 0.5.into();
        let err = serde_json::from_value::<Agent<1, 1, 8>>(v).unwrap_err();
        assert!(std::format!("{err}").contains("params.many"), "{err}");
    }

    #[test]
    fn refuses_bad_parameters_and_samples() {
        assert!(AgentParams {
            horizon: 0.0,
            ..AgentParams::new()
        }
        .build::<1, 1, 4>([-1.0], [1.0])
        .is_err());
        assert!(AgentParams::new().build::<1, 1, 4>([1.0], [1.0]).is_err());
        let mut agent = AgentParams::new().build::<1, 1, 4>([-1.0], [1.0]).unwrap();
        let before = agent.clone();
        assert!(matches!(
            agent.act(&[f64::NAN], 0.5, 1.0),
            Err(Error::NonFiniteSensation { component: 0, value }) if value.is_nan()
        ));
        assert!(matches!(
            agent.act(&[0.0], f64::INFINITY, 1.0),
            Err(Error::NonFiniteReward { .. })
        ));
        assert!(matches!(
            agent.act(&[0.0], 0.0, 0.0),
            Err(Error::InvalidDuration { value: 0.0 })
        ));
        assert_eq!(agent, before);
        // Half-ranges whose products of six would leave the model ∞ or 0 (a cold test).
        for (low, high) in [(-1e60, 1e60), (0.0, 1e-200), (0.0, f64::MAX)] {
            assert!(
                matches!(
                    AgentParams::new().build::<1, 1, 4>([low], [high]),
                    Err(Error::InvalidParameter {
                        name: "high[0] − low[0]",
                        ..
                    })
                ),
                "{low} {high}"
            );
        }
        assert!(AgentParams::new().build::<1, 1, 4>([-1e50], [1e50]).is_ok());
    }

    /// A cold test edited saved states: low > high made `act` panic in `clamp`, a horizon
    /// of 0 gave NaN actions. A state is now checked as `build` checks its parameters.
    #[test]
    fn an_edited_state_is_refused_as_the_builder_refuses_its_parameters() {
        let mut agent = AgentParams::new()
            .seed(5)
            .build::<2, 2, 8>([-1.0; 2], [1.0; 2])
            .unwrap();
        let mut p = [0.0, 0.0];
        for _ in 0..50 {
            let a = agent.act(&p, 0.0, 1.0).unwrap();
            p = [p[0] + 0.02 * a[0], p[1] + 0.02 * a[1]];
        }
        let state = serde_json::to_value(&agent).unwrap();
        type Edit = fn(&mut serde_json::Value);
        let edits: [(&str, Edit); 14] = [
            ("low > high", |v| v["low"][0] = 1.5.into()),
            ("high below low", |v| v["high"][0] = (-5.0).into()),
            ("half-range 1e60", |v| v["high"][0] = 1e60.into()),
            ("horizon 0", |v| v["params"]["horizon"] = 0.0.into()),
            ("dither 5", |v| v["params"]["dither"] = 5.0.into()),
            // A second cold test: these loaded, and acted.
            ("model.info", |v| v["model"]["info"][1][1] = (-1e300).into()),
            ("model.info", |v| v["model"]["info"][0][0] = 0.0.into()),
            ("regrow", |v| v["regrow"] = (-1.0).into()),
            ("clock", |v| v["clock"] = (-1e308).into()),
            ("background_time", |v| v["background_time"] = (-1.0).into()),
            // A third: these loaded, and acted.
            ("direction", |v| v["direction"][0] = 3.0.into()),
            ("mode", |v| {
                v["mode"] = serde_json::json!({"Approach": {"rank": 99}})
            }),
            ("spell", |v| {
                v["spell"] = serde_json::json!({"low": 5.0, "high": 1.0, "grew": 0.0,
                    "walls": [false, false], "known": 0})
            }),
            ("explored", |v| {
                v["explored"] = serde_json::json!({"low": 9.0, "high": 1.0, "grew": 0.0,
                    "walls": [false, false], "known": 0})
            }),
        ];
        for (what, edit) in edits {
            let mut v = state.clone();
            edit(&mut v);
            let e = std::format!(
                "{}",
                serde_json::from_value::<Agent<2, 2, 8>>(v).unwrap_err()
            );
            assert!(e.contains("field"), "{what}: {e}");
            if !what.contains(' ') {
                assert!(e.contains(what), "{what}: {e}");
            }
        }
        let mut goal = state.clone();
        goal["mode"] = serde_json::json!({"Approach": {"rank": 7}});
        assert!(serde_json::from_value::<Agent<2, 2, 8>>(goal).is_ok());
        assert!(serde_json::from_value::<Agent<2, 2, 8>>(state).is_ok());
    }

    /// A cold test: with a horizon of 1e-308 (accepted: finite and > 0), the gap to the goal
    /// over it steered to NaN at step 66. Such a steer is not taken.
    #[test]
    fn a_tiny_horizon_never_gives_a_nan_action() {
        let mut agent = AgentParams {
            horizon: 1e-308,
            ..AgentParams::new()
        }
        .seed(3)
        .build::<2, 2, 8>([-1.0; 2], [1.0; 2])
        .unwrap();
        let mut p = [0.0f64, 0.0];
        for t in 0..400 {
            let near = |c: f64| -20.0 * ((p[0] - c) * (p[0] - c) + (p[1] - c) * (p[1] - c));
            let r = libm::exp(near(0.5)) - libm::exp(near(-0.5));
            let a = agent.act(&p, r, 1.0).unwrap();
            assert!(
                a.iter().all(|v| v.is_finite() && v.abs() <= 1.0),
                "step {t}: {a:?}"
            );
            p = [
                (p[0] + 0.02 * a[0]).clamp(-1.0, 1.0),
                (p[1] + 0.02 * a[1]).clamp(-1.0, 1.0),
            ];
        }
    }
}
