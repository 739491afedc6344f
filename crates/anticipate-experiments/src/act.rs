//! `anticipate act` (issue 12): an agent that acts on what it anticipates
//! ([`anticipate_agent::Agent`]) against an oracle that knows the bumps and a random
//! policy, on the control tasks of [`anticipate_sim::control`], over many seeds.
//!
//! Each method runs `steps` steps per seed on the same seeded task. Measured per method
//! and seed: the mean reward per step over the last quarter of the steps; the first step
//! at which the running mean reward over `window` steps reaches 80 % of the oracle's
//! last-quarter rate on the same seed; the bytes of the policy's state; the nanoseconds
//! of one policy call (timed call by call with `Instant`, so the clock's own cost, tens of
//! ns, is included). In the stationary regime, the steps the robot spends in a punishment
//! bump's core (within one width of its centre) after the agent has anticipated it.

use crate::anticipated::distance;
use crate::error::{Error, Result};
use crate::plot::{self, Chart, Disc, Discs, Map, Mark, Markers, Series, Shape, Stroke};
use crate::table::{CsvFile, Staged};
use anticipate::Kind;
use anticipate_agent::{Agent, AgentParams};
use anticipate_baselines::{Grid, QControl, SarsaLambda, TileCoder};
use anticipate_sim::control::{ControlTask, Layout, Oracle, Regime};
use anticipate_sim::Sensing;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// The agent's capacity of anticipations.
pub const CAPACITY: usize = 16;

/// The methods, in the order of the report.
pub const METHODS: [&str; 5] = [
    "anticipate",
    "oracle",
    "random",
    "q-learning",
    "sarsa-tiles",
];

/// One setting of SARSA(λ) with tile coding (Sutton & Barto 2018, §12.7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SarsaSetting {
    /// Tilings.
    pub tilings: usize,
    /// Tiles per dimension of each tiling.
    pub tiles: usize,
    /// Step size α for a whole feature vector (α / tilings per tile).
    pub alpha: f64,
    /// Trace decay λ (replacing traces).
    pub lambda: f64,
    /// Exploration ε.
    pub epsilon: f64,
    /// Discount γ.
    pub gamma: f64,
}

/// The grid of SARSA(λ) settings tried (16 or 24); the best by the last quarter's mean
/// reward is reported as `sarsa-tiles`. 8 tilings (§9.5.4's usual number); tiles of 0.5 to
/// 2.5 bump widths on the corridor, 2.5 to 6 in the arena.
pub fn sarsa_settings(layout: &Layout) -> Vec<SarsaSetting> {
    let tiles: &[usize] = match layout {
        Layout::Corridor { .. } => &[10, 25, 50],
        Layout::Arena(_) => &[4, 10],
    };
    let mut out = Vec::new();
    for &t in tiles {
        for alpha in [0.1, 0.5] {
            for lambda in [0.5, 0.9] {
                for epsilon in [0.05, 0.2] {
                    out.push(SarsaSetting {
                        tilings: 8,
                        tiles: t,
                        alpha,
                        lambda,
                        epsilon,
                        gamma: 0.95,
                    });
                }
            }
        }
    }
    out
}

/// One setting of tabular Q-learning's parameters (Sutton & Barto 2018, §6.5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct QSetting {
    /// Bins per sensation dimension.
    pub bins: usize,
    /// Step size α.
    pub alpha: f64,
    /// Exploration ε.
    pub epsilon: f64,
    /// Discount γ.
    pub gamma: f64,
}

/// The grid of Q-learning settings tried; the best (by the last quarter's mean reward over
/// the seeds) is reported as `q-learning`. Bins: cells of 0.5 to 2.5 bump widths (of 20) on
/// the corridor and 1 to 5 in the arena; fewer per dimension with three landmark distances
/// (B³ cells).
pub fn q_settings(layout: &Layout) -> Vec<QSetting> {
    let bins: &[usize] = match layout {
        Layout::Corridor { .. } => &[10, 25, 50],
        Layout::Arena(a) => match a.sensing {
            Sensing::Position => &[5, 10, 25],
            Sensing::Landmarks(_) => &[5, 8, 16],
        },
    };
    let mut out = Vec::new();
    for &b in bins {
        for alpha in [0.1, 0.5, 0.9] {
            for epsilon in [0.05, 0.2, 0.4] {
                out.push(QSetting {
                    bins: b,
                    alpha,
                    epsilon,
                    gamma: 0.95,
                });
            }
        }
    }
    out
}

/// The window of the running mean reward, in steps, unless one is given (`act --window`).
pub const DEFAULT_WINDOW: usize = 200;

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// The layout (corridor or arena, its bumps and sensing).
    pub layout: Layout,
    /// Stationary or foraging.
    pub regime: Regime,
    /// Steps per run.
    pub steps: usize,
    /// Seeds `first_seed ..= first_seed + seeds − 1`.
    pub seeds: u64,
    /// The first seed.
    pub first_seed: u64,
    /// Window of the running mean reward (steps).
    pub window: usize,
    /// The agent's parameters (its seed is replaced by each run's).
    pub agent: AgentParams,
}

impl Options {
    /// The last seed run (after [`validate`](Self::validate), it does not overflow).
    pub fn last_seed(&self) -> u64 {
        self.first_seed + (self.seeds - 1)
    }

    /// Checks the options; errors name the option.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value: String, expected: &str| Error::InvalidOption {
            name,
            value,
            expected: expected.into(),
        };
        if self.steps < 8 {
            return Err(bad("steps", self.steps.to_string(), "at least 8"));
        }
        if self.seeds == 0 {
            return Err(bad("seeds", "0".into(), "at least 1"));
        }
        if self.first_seed.checked_add(self.seeds - 1).is_none() {
            return Err(bad(
                "first_seed",
                self.first_seed.to_string(),
                "a first seed whose last seed (first_seed + seeds − 1) is at most 2^64 − 1",
            ));
        }
        if self.window == 0 || self.window > self.steps {
            return Err(bad(
                "window",
                self.window.to_string(),
                &format!(
                    "between 1 and the steps ({}); the window's default is {DEFAULT_WINDOW}, or the steps if fewer",
                    self.steps
                ),
            ));
        }
        if let Layout::Arena(a) = &self.layout {
            if let Sensing::Landmarks(m) = &a.sensing {
                if m.len() != 3 {
                    return Err(bad("landmarks", m.len().to_string(), "3 landmarks"));
                }
            }
            if a.extra_dims != 0 {
                return Err(bad("extra_dims", a.extra_dims.to_string(), "0"));
            }
        }
        self.agent.validate().map_err(Error::Learner)?;
        ControlTask::new(self.layout.clone(), self.regime, 0).map_err(Error::Simulator)?;
        Ok(())
    }

    /// The highest reward bump's height; None without one.
    pub fn best_height(&self) -> Option<f64> {
        let task = ControlTask::new(self.layout.clone(), self.regime, 1).ok()?;
        let best = task.bumps().iter().map(|b| b.height).fold(0.0, f64::max);
        (best > 0.0).then_some(best)
    }

    /// The files [`Report::write`] writes.
    pub fn output_names(&self) -> Vec<String> {
        let mut names: Vec<String> = [
            "summary.json",
            "per_seed.csv",
            "curves.csv",
            "learning_curves.png",
            "learning_curves.svg",
        ]
        .map(String::from)
        .into();
        if matches!(self.layout, Layout::Arena(_)) {
            names.extend(["map.png".to_string(), "map.svg".to_string()]);
        }
        names
    }

    /// The deepest punishment's depth (its height's size); None without one.
    pub fn deepest_punishment(&self) -> Option<f64> {
        let task = ControlTask::new(self.layout.clone(), self.regime, 1).ok()?;
        let deepest = task.bumps().iter().map(|b| -b.height).fold(0.0, f64::max);
        (deepest > 0.0).then_some(deepest)
    }

    /// The number of runs.
    pub fn total(&self) -> u64 {
        self.seeds
            * (3 + q_settings(&self.layout).len() as u64
                + sarsa_settings(&self.layout).len() as u64)
    }
}

/// One run of one method on one seed.
#[derive(Clone, Debug)]
pub struct Run {
    /// Method name.
    pub method: &'static str,
    /// Seed.
    pub seed: u64,
    /// Reward received at each step.
    pub rewards: Vec<f64>,
    /// The robot's positions (kept for the first seed only).
    pub path: Vec<[f64; 2]>,
    /// Bytes of the policy's state.
    pub bytes: usize,
    /// Nanoseconds per policy call.
    pub ns_per_step: f64,
    /// Steps in a punishment's core (within one width of its centre) on visits it entered
    /// after the agent had anticipated it (the agent only; 0 for the others): a visit
    /// under way when the anticipation forms does not count, as the agent is inside
    /// before it knows.
    pub core_steps_after: u64,
    /// Entries into a punishment's core after the agent had anticipated it (agent only).
    pub core_entries_after: u64,
    /// Steps in a punishment's core in all (a step in several overlapping cores counts once).
    pub core_steps: u64,
    /// The agent's anticipations at the end, as positions (rewards, punishments).
    pub anticipated: (Vec<[f64; 2]>, Vec<[f64; 2]>),
    /// How many times the agent judged its goal exhausted and left it (agent only).
    pub exhaustions: u64,
    /// How many of the punishments the agent came to anticipate (agent only).
    pub punishments_anticipated: usize,
}

impl Run {
    /// Mean reward per step over the last quarter.
    pub fn last_quarter(&self) -> f64 {
        let q = self.rewards.len() - self.rewards.len() * 3 / 4;
        self.rewards[self.rewards.len() - q..].iter().sum::<f64>() / q as f64
    }

    /// The first step (counted from 1) at which the reward received reached `level`: for
    /// half the best bump's height, the end of the search for the best reward.
    pub fn first_at(&self, level: f64) -> Option<usize> {
        self.rewards.iter().position(|r| *r >= level).map(|t| t + 1)
    }

    /// Running mean over `window` at each step from `window` on.
    pub fn running(&self, window: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.rewards.len());
        let mut sum = 0.0;
        for (t, r) in self.rewards.iter().enumerate() {
            sum += r;
            if t >= window {
                sum -= self.rewards[t - window];
            }
            out.push(sum / (t + 1).min(window) as f64);
        }
        out
    }

    /// The first step (1-based count of steps done) at which the running mean over
    /// `window` (a full window) reaches `target`.
    pub fn first_reaching(&self, window: usize, target: f64) -> Option<usize> {
        self.running(window)
            .iter()
            .enumerate()
            .skip(window - 1)
            .find(|(_, m)| **m >= target)
            .map(|(t, _)| t + 1)
    }
}

/// A position from a sensation: itself, or the least-squares trilateration of distances
/// to the landmarks (subtracting the first circle's equation from the others').
fn position_of(layout: &Layout, s: &[f64]) -> [f64; 2] {
    match layout {
        Layout::Corridor { .. } => [s[0], 0.0],
        Layout::Arena(a) => match &a.sensing {
            Sensing::Position => [s[0], s[1]],
            Sensing::Landmarks(m) => {
                let (x0, y0, d0) = (m[0][0], m[0][1], s[0]);
                let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
                for i in 1..m.len() {
                    let (xi, yi, di) = (m[i][0], m[i][1], s[i]);
                    let (u, v) = (2.0 * (xi - x0), 2.0 * (yi - y0));
                    let w = d0 * d0 - di * di + xi * xi - x0 * x0 + yi * yi - y0 * y0;
                    a11 += u * u;
                    a12 += u * v;
                    a22 += v * v;
                    b1 += u * w;
                    b2 += v * w;
                }
                let det = a11 * a22 - a12 * a12;
                [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det]
            }
        },
    }
}

/// How far, in widths, the robot must be from a punishment's centre for its visit of the
/// core to end (see [`Cores::observe`]).
const LEAVE_CORE: f64 = 1.25;

/// The count of the agent's steps in punishments' cores (within one width of the centre),
/// and of those it entered knowing them.
struct Cores {
    /// Each punishment: its centre, width and noiseless sensation at its centre.
    punishments: Vec<([f64; 2], f64, Vec<f64>)>,
    /// Whether the agent anticipates it: an anticipated punishment within two widths of its
    /// centre's sensation and nearer it than any other punishment's (with two punishments
    /// two widths apart, an anticipation of one is not a knowledge of the other).
    known: Vec<bool>,
    /// While the robot is in its core: whether it entered knowing it.
    visit: Vec<Option<bool>>,
}

impl Cores {
    fn of(task: &ControlTask) -> Cores {
        let punishments: Vec<_> = task
            .bumps()
            .iter()
            .filter(|b| b.height < 0.0)
            .map(|b| {
                let mut s = Vec::new();
                task.sense_at(b.center, &mut s);
                (b.center, b.width, s)
            })
            .collect();
        let n = punishments.len();
        Cores {
            punishments,
            known: vec![false; n],
            visit: vec![None; n],
        }
    }

    /// After a step: the agent's anticipated punishments (their sensations, as they stood
    /// when it chose the step's action) and where the step took the robot.
    fn observe<'a>(
        &mut self,
        anticipated: impl Iterator<Item = &'a [f64]>,
        at: [f64; 2],
        run: &mut Run,
    ) {
        for e in anticipated {
            let nearest = self
                .punishments
                .iter()
                .enumerate()
                .map(|(k, (_, _, centre))| (k, distance(e, centre)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((k, d)) = nearest {
                if d <= 2.0 * self.punishments[k].1 {
                    self.known[k] = true;
                }
            }
        }
        let (mut inside_any, mut after_any) = (false, false);
        for (k, (centre, width, _)) in self.punishments.iter().enumerate() {
            let d = distance(&at, centre);
            // A visit ends a quarter width beyond the core's edge (a step's travel and the
            // sensor noise in the arena): jitter across the edge is one visit, not many (a
            // cold test counted 508 entries in 637 steps of a robot sitting on the edge).
            if d > LEAVE_CORE * *width {
                self.visit[k] = None;
            }
            if d > *width {
                continue;
            }
            if self.visit[k].is_none() {
                // An entry: after the anticipation if the action that made it was chosen
                // knowing it (a robot that learns of it inside has not entered it knowing).
                self.visit[k] = Some(self.known[k]);
                if self.known[k] {
                    run.core_entries_after += 1;
                }
            }
            inside_any = true;
            after_any |= self.visit[k] == Some(true);
        }
        // Steps, not steps × punishments: where cores overlap, a step counts once.
        run.core_steps += u64::from(inside_any);
        run.core_steps_after += u64::from(after_any);
    }
}

fn run_agent<const D: usize, const A: usize>(
    o: &Options,
    seed: u64,
    keep_path: bool,
) -> Result<Run> {
    let mut task = ControlTask::new(o.layout.clone(), o.regime, seed).map_err(Error::Simulator)?;
    let v = task.v_max();
    let mut params = o.agent;
    params.seed = seed;
    let mut agent: Agent<D, A, CAPACITY> = params.build([-v; A], [v; A]).map_err(Error::Learner)?;
    let mut cores = Cores::of(&task);
    let mut run = empty_run("anticipate", seed, o.steps);
    run.bytes = std::mem::size_of::<Agent<D, A, CAPACITY>>();
    // The first sample's reward is the one where it starts (noiseless: the task draws
    // noise only as it steps). A made-up 0 there would be a reward to a learner that
    // starts in a pit: it then anticipates one at the pit's centre.
    let mut reward = task.reward_at(task.position());
    let mut s = [0.0; D];
    let mut elapsed = 0u128;
    for _ in 0..o.steps {
        s.copy_from_slice(task.sensation());
        let start = Instant::now();
        let a = agent.act(&s, reward, task.dt()).map_err(Error::Learner)?;
        elapsed += start.elapsed().as_nanos();
        reward = task.step(&a);
        run.rewards.push(reward);
        if keep_path {
            run.path.push(task.position());
        }
        let anticipated = agent.anticipations().ranked(Kind::Punishment);
        cores.observe(
            anticipated.map(|e| e.sensation()),
            task.position(),
            &mut run,
        );
    }
    run.ns_per_step = elapsed as f64 / o.steps as f64;
    let many = agent.anticipations();
    let at = |kind| {
        many.ranked(kind)
            .map(|e| position_of(&o.layout, e.sensation()))
            .collect()
    };
    run.anticipated = (at(Kind::Reward), at(Kind::Punishment));
    run.exhaustions = agent.exhaustions();
    run.punishments_anticipated = cores.known.iter().filter(|k| **k).count();
    Ok(run)
}

fn empty_run(method: &'static str, seed: u64, steps: usize) -> Run {
    Run {
        method,
        seed,
        rewards: Vec::with_capacity(steps),
        path: Vec::new(),
        bytes: 0,
        ns_per_step: 0.0,
        core_steps_after: 0,
        core_entries_after: 0,
        core_steps: 0,
        anticipated: (Vec::new(), Vec::new()),
        exhaustions: 0,
        punishments_anticipated: 0,
    }
}

/// The oracle or the random policy (uniform in the box of speeds, each step; seeded by
/// the run's seed, apart from the task's noise).
fn run_simple(o: &Options, method: &'static str, seed: u64, keep_path: bool) -> Result<Run> {
    let mut task = ControlTask::new(o.layout.clone(), o.regime, seed).map_err(Error::Simulator)?;
    let mut oracle = Oracle::default();
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x05EE_D0F7_A2D0);
    let v = task.v_max();
    let mut run = empty_run(method, seed, o.steps);
    run.bytes = match method {
        "oracle" => std::mem::size_of::<Oracle>(),
        _ => std::mem::size_of::<Pcg64>(),
    };
    let mut elapsed = 0u128;
    let mut a = vec![0.0; task.action_dims()];
    for _ in 0..o.steps {
        let start = Instant::now();
        if method == "oracle" {
            a = oracle.action(&task);
        } else {
            for x in a.iter_mut() {
                *x = rng.random_range(-v..=v);
            }
        }
        elapsed += start.elapsed().as_nanos();
        let r = task.step(&a);
        run.rewards.push(r);
        if method == "oracle" {
            run.bytes = run.bytes.max(oracle.bytes());
        }
        if keep_path {
            run.path.push(task.position());
        }
        for b in task.bumps().iter().filter(|b| b.height < 0.0) {
            let p = task.position();
            let d = ((p[0] - b.center[0]).powi(2) + (p[1] - b.center[1]).powi(2)).sqrt();
            if d <= b.width {
                run.core_steps += 1;
            }
        }
    }
    run.ns_per_step = elapsed as f64 / o.steps as f64;
    Ok(run)
}

/// Tabular Q-learning on the sensations, its grid over the box the sensations span,
/// shifted per seed by a uniform fraction of a cell (as in the comparison); actions: stay,
/// or full speed in one of 8 directions (arena) or 2 (corridor).
/// A baseline over its grid of settings, every seed each: the setting of the highest mean
/// reward over the last quarter (the baseline judged at its best), every setting's mean,
/// and the best setting's runs. `step` is called after each run.
#[allow(clippy::type_complexity)]
fn best_setting<S: Copy>(
    o: &Options,
    settings: Vec<S>,
    run: fn(&Options, S, u64, bool) -> Result<Run>,
    step: &mut dyn FnMut(),
) -> Result<(S, Vec<(S, f64)>, Vec<Run>)> {
    let mut grid = Vec::new();
    let mut best: Option<(f64, S, Vec<Run>)> = None;
    for q in settings {
        let mut runs = Vec::new();
        for seed in o.first_seed..=o.last_seed() {
            runs.push(run(o, q, seed, seed == o.first_seed)?);
            step();
        }
        let mean = runs.iter().map(Run::last_quarter).sum::<f64>() / runs.len() as f64;
        grid.push((q, mean));
        if best.as_ref().is_none_or(|b| mean > b.0) {
            best = Some((mean, q, runs));
        }
    }
    let (_, q, runs) = best.expect("at least one setting");
    Ok((q, grid, runs))
}

fn run_q(o: &Options, q: QSetting, seed: u64, keep_path: bool) -> Result<Run> {
    let mut task = ControlTask::new(o.layout.clone(), o.regime, seed).map_err(Error::Simulator)?;
    let (lo, hi) = sensation_box(&o.layout);
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x0A11_CE5E_ED00);
    let shift: Vec<f64> = lo
        .iter()
        .zip(&hi)
        .map(|(l, h)| rng.random::<f64>() * (h - l) / q.bins as f64)
        .collect();
    let grid = Grid::new(lo, hi, q.bins).map_err(|e| Error::InvalidOption {
        name: "bins",
        value: q.bins.to_string(),
        expected: e.to_string(),
    })?;
    let actions = discrete_actions(&task);
    let mut c =
        QControl::new(grid, shift, actions.len(), q.alpha, q.gamma, q.epsilon).map_err(|e| {
            Error::InvalidOption {
                name: "q-learning",
                value: format!("{q:?}"),
                expected: e.to_string(),
            }
        })?;
    let mut run = empty_run("q-learning", seed, o.steps);
    run.bytes = c.bytes();
    let mut uniform = move || rng.random::<f64>();
    let policy = |s: &[f64], r: f64| c.act(s, r, &mut uniform);
    drive(o, &mut task, &actions, policy, &mut run, keep_path);
    Ok(run)
}

/// SARSA(λ) on tile features of the sensations over the box they span, the coder's
/// box shifted per seed by a uniform fraction of a tile; the same actions as Q-learning.
fn run_sarsa(o: &Options, q: SarsaSetting, seed: u64, keep_path: bool) -> Result<Run> {
    let mut task = ControlTask::new(o.layout.clone(), o.regime, seed).map_err(Error::Simulator)?;
    let (mut lo, mut hi) = sensation_box(&o.layout);
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x05A2_5A00_7115);
    for (l, h) in lo.iter_mut().zip(hi.iter_mut()) {
        let shift = rng.random::<f64>() * (*h - *l) / q.tiles as f64;
        *l -= shift;
        *h -= shift;
    }
    let bad = |e: anticipate_baselines::Error| Error::InvalidOption {
        name: "sarsa-tiles",
        value: format!("{q:?}"),
        expected: e.to_string(),
    };
    let coder = TileCoder::new(lo, hi, q.tilings, q.tiles, 1 << 16).map_err(bad)?;
    let actions = discrete_actions(&task);
    let mut c = SarsaLambda::new(coder, actions.len(), q.alpha, q.gamma, q.lambda, q.epsilon)
        .map_err(bad)?;
    let mut run = empty_run("sarsa-tiles", seed, o.steps);
    run.bytes = c.bytes();
    let mut uniform = move || rng.random::<f64>();
    let policy = |s: &[f64], r: f64| c.act(s, r, &mut uniform);
    drive(o, &mut task, &actions, policy, &mut run, keep_path);
    Ok(run)
}

/// The box the sensations span: the corridor's range, the arena, or distances to
/// landmarks from 0 to the arena's diagonal.
fn sensation_box(layout: &Layout) -> (Vec<f64>, Vec<f64>) {
    match layout {
        Layout::Corridor { koala, .. } => (vec![koala.range.0], vec![koala.range.1]),
        Layout::Arena(a) => match &a.sensing {
            Sensing::Position => (vec![0.0; 2], vec![a.size; 2]),
            Sensing::Landmarks(m) => (vec![0.0; m.len()], vec![a.size * 2f64.sqrt(); m.len()]),
        },
    }
}

/// Stay, or full speed in one of 2 (corridor) or 8 (arena) directions.
fn discrete_actions(task: &ControlTask) -> Vec<Vec<f64>> {
    let v = task.v_max();
    if task.action_dims() == 1 {
        vec![vec![0.0], vec![v], vec![-v]]
    } else {
        let mut a = vec![vec![0.0, 0.0]];
        for k in 0..8 {
            let th = k as f64 * std::f64::consts::FRAC_PI_4;
            a.push(vec![v * th.cos(), v * th.sin()]);
        }
        a
    }
}

/// Runs a discrete-action policy on `task` for the steps, into `run`.
fn drive(
    o: &Options,
    task: &mut ControlTask,
    actions: &[Vec<f64>],
    mut policy: impl FnMut(&[f64], f64) -> usize,
    run: &mut Run,
    keep_path: bool,
) {
    // As the agent's (`run_agent`): the reward where it starts.
    let mut reward = task.reward_at(task.position());
    let mut elapsed = 0u128;
    for _ in 0..o.steps {
        let start = Instant::now();
        let a = policy(task.sensation(), reward);
        elapsed += start.elapsed().as_nanos();
        reward = task.step(&actions[a]);
        run.rewards.push(reward);
        if keep_path {
            run.path.push(task.position());
        }
        for b in task.bumps().iter().filter(|b| b.height < 0.0) {
            let p = task.position();
            let d = ((p[0] - b.center[0]).powi(2) + (p[1] - b.center[1]).powi(2)).sqrt();
            if d <= b.width {
                run.core_steps += 1;
            }
        }
    }
    run.ns_per_step = elapsed as f64 / o.steps as f64;
}

/// One method's summary.
#[derive(Clone, Debug, Serialize)]
pub struct MethodSummary {
    /// Mean reward per step over the last quarter, averaged over seeds.
    pub mean_reward_last_quarter: f64,
    /// Its spread over seeds: min and max.
    pub last_quarter_range: (f64, f64),
    /// Median over seeds of the first step at which the running mean over the window
    /// reaches 80 % of the oracle's last-quarter rate (+∞ for a seed that never does);
    /// `None` (null) where that median is +∞: unless more than half of the seeds reach it.
    pub steps_to_80pct_oracle: Option<f64>,
    /// Seeds in which it reached 80 % of the oracle's rate.
    pub seeds_reaching_80pct: u64,
    /// Bytes of the policy's state.
    pub bytes: usize,
    /// Mean nanoseconds per policy call.
    pub ns_per_step: f64,
    /// Steps in a punishment's core on visits entered after it was anticipated, summed over
    /// seeds (agent).
    pub core_steps_after_anticipated: u64,
    /// Entries into a punishment's core after it was anticipated, summed over seeds (agent).
    pub core_entries_after_anticipated: u64,
    /// Steps in a punishment's core, summed over seeds.
    pub core_steps: u64,
    /// Seeds in which the agent came to anticipate at least one punishment (agent).
    pub seeds_anticipating_a_punishment: u64,
    /// Median over seeds of the first step at which the reward received reached half the
    /// best bump's height (the search for it, before any learning can pay; +∞ for a seed
    /// that never does); `None` (null) unless more than half of the seeds reach it.
    pub first_step_at_half_best_reward: Option<f64>,
}

/// The report.
#[derive(Clone, Debug)]
pub struct Report {
    /// The options.
    pub options: Options,
    /// Every run, by method then seed (Q-learning's at its best setting).
    pub runs: Vec<Run>,
    /// Each Q-learning setting tried, with its mean reward over the last quarter (mean
    /// over seeds).
    pub q_grid: Vec<(QSetting, f64)>,
    /// The best of them.
    pub q_best: QSetting,
    /// Each SARSA(λ) setting tried, with its mean reward over the last quarter.
    pub sarsa_grid: Vec<(SarsaSetting, f64)>,
    /// The best of them.
    pub sarsa_best: SarsaSetting,
}

/// Runs every method on every seed; `progress(done, total)` after each run.
pub fn run(o: &Options, mut progress: impl FnMut(u64, u64)) -> Result<Report> {
    o.validate()?;
    let mut runs = Vec::new();
    let total = o.total();
    let mut done = 0;
    for &method in &METHODS[..3] {
        for seed in o.first_seed..=o.last_seed() {
            let keep = seed == o.first_seed;
            let run = match method {
                "anticipate" => match &o.layout {
                    Layout::Corridor { .. } => run_agent::<1, 1>(o, seed, keep)?,
                    Layout::Arena(a) => match a.sensing {
                        Sensing::Position => run_agent::<2, 2>(o, seed, keep)?,
                        Sensing::Landmarks(_) => run_agent::<3, 2>(o, seed, keep)?,
                    },
                },
                m => run_simple(o, m, seed, keep)?,
            };
            runs.push(run);
            done += 1;
            progress(done, total);
        }
    }
    let mut step = || {
        done += 1;
        progress(done, total);
    };
    let (q_best, q_grid, q_runs) = best_setting(o, q_settings(&o.layout), run_q, &mut step)?;
    runs.extend(q_runs);
    let (sarsa_best, sarsa_grid, s_runs) =
        best_setting(o, sarsa_settings(&o.layout), run_sarsa, &mut step)?;
    runs.extend(s_runs);
    Ok(Report {
        options: o.clone(),
        runs,
        q_grid,
        q_best,
        sarsa_grid,
        sarsa_best,
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

impl Report {
    fn of(&self, method: &str) -> impl Iterator<Item = &Run> {
        let m = method.to_string();
        self.runs.iter().filter(move |r| r.method == m)
    }

    fn oracle_rate(&self, seed: u64) -> f64 {
        self.of("oracle")
            .find(|r| r.seed == seed)
            .map(Run::last_quarter)
            .unwrap_or(f64::NAN)
    }

    /// The first step at which `run` reaches 80 % of the oracle's rate on its seed; `None`
    /// where the oracle's rate is not positive (80 % of it is no bar to reach).
    pub fn steps_to_80pct(&self, run: &Run) -> Option<usize> {
        let oracle = self.oracle_rate(run.seed);
        if !self.earns(oracle) {
            return None;
        }
        run.first_reaching(self.options.window, 0.8 * oracle)
    }

    /// The summary of `method`.
    pub fn summary(&self, method: &str) -> MethodSummary {
        let runs: Vec<&Run> = self.of(method).collect();
        let n = runs.len() as f64;
        let quarters: Vec<f64> = runs.iter().map(|r| r.last_quarter()).collect();
        let reached: Vec<f64> = runs
            .iter()
            .map(|r| self.steps_to_80pct(r).map_or(f64::INFINITY, |t| t as f64))
            .collect();
        let hits = reached.iter().filter(|t| t.is_finite()).count() as u64;
        let med = median(reached);
        let half_best = self.half_best();
        let found = median(
            runs.iter()
                .map(|r| {
                    half_best
                        .and_then(|h| r.first_at(h))
                        .map_or(f64::INFINITY, |t| t as f64)
                })
                .collect(),
        );
        MethodSummary {
            mean_reward_last_quarter: quarters.iter().sum::<f64>() / n,
            last_quarter_range: (
                quarters.iter().cloned().fold(f64::INFINITY, f64::min),
                quarters.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            ),
            steps_to_80pct_oracle: med.is_finite().then_some(med),
            seeds_reaching_80pct: hits,
            bytes: runs.first().map_or(0, |r| r.bytes),
            ns_per_step: runs.iter().map(|r| r.ns_per_step).sum::<f64>() / n,
            core_steps_after_anticipated: runs.iter().map(|r| r.core_steps_after).sum(),
            core_entries_after_anticipated: runs.iter().map(|r| r.core_entries_after).sum(),
            core_steps: runs.iter().map(|r| r.core_steps).sum(),
            seeds_anticipating_a_punishment: runs
                .iter()
                .filter(|r| r.punishments_anticipated > 0)
                .count() as u64,
            first_step_at_half_best_reward: found.is_finite().then_some(found),
        }
    }

    /// Half the height of the best reward bump of the layout; `None` without a reward.
    fn half_best(&self) -> Option<f64> {
        self.best_height().map(|best| 0.5 * best)
    }

    fn best_height(&self) -> Option<f64> {
        self.options.best_height()
    }

    /// Whether the oracle's `rate` is a rate to compare with: at least 1 % of the highest
    /// reward's height, and above the reward noise's floor. Below it, it is the noise of the sensors on the flanks of bumps:
    /// with punishments alone it was 0.0002, and the agent's −0.08 read as −419 times it;
    /// with no reward at all, an agent that earned nothing read as 1.0 of it (a cold test).
    fn earns(&self, rate: f64) -> bool {
        // And clear of the reward's noise: four standard errors of a mean over the last
        // quarter (rewards of 1e-9 gave an oracle's 0.00067 of noise, and a ratio of 1.0).
        let o = &self.options;
        let noise = match &o.layout {
            Layout::Corridor { koala, .. } => koala.reward_noise,
            Layout::Arena(a) => a.reward_noise,
        };
        let floor = 4.0 * noise / ((o.steps / 4).max(1) as f64).sqrt();
        self.best_height()
            .is_some_and(|best| rate >= 0.01 * best && rate > floor)
    }

    /// A short table for the terminal.
    pub fn table(&self) -> String {
        let mut out = format!(
            "{:<12} {:>22} {:>22} {:>8} {:>12}\n",
            "method", "reward/step last 1/4", "steps to 80% oracle", "bytes", "ns/step"
        );
        for m in METHODS {
            let s = self.summary(m);
            out += &format!(
                "{:<12} {:>22.4} {:>22} {:>8} {:>12.1}\n",
                m,
                s.mean_reward_last_quarter,
                s.steps_to_80pct_oracle
                    .map_or("not reached".to_string(), |t| format!("{t:.0}")),
                s.bytes,
                s.ns_per_step
            );
        }
        match (self.ceiling(), self.options.regime) {
            (Some(c), _) => {
                out += &format!(
                    "{:<12} {:>22.4}   (no policy's mean, without the reward noise, is higher)\n",
                    "ceiling", c
                );
            }
            (None, Regime::Foraging { .. }) => {
                out += &format!(
                    "{:<12} {:>22}   (no bound computed: a step outlasts --drain)\n",
                    "ceiling", "–"
                );
            }
            (None, Regime::Stationary) => {}
        }
        out
    }

    fn describe(&self) -> (String, String, String) {
        let o = &self.options;
        let (task, sensors) = match &o.layout {
            Layout::Corridor { .. } => ("corridor", "position"),
            Layout::Arena(a) => (
                "arena",
                match a.sensing {
                    Sensing::Position => "position",
                    Sensing::Landmarks(_) => "landmarks",
                },
            ),
        };
        let regime = match o.regime {
            Regime::Stationary => "stationary".to_string(),
            Regime::Foraging { drain, regrow } => {
                format!("foraging (drain {drain}, regrow {regrow})")
            }
        };
        (task.into(), sensors.into(), regime)
    }

    /// Foraging, the bound on any policy's mean reward per step over the last quarter
    /// ([`ControlTask::ceiling`]); `None` when stationary.
    pub fn ceiling(&self) -> Option<f64> {
        let o = &self.options;
        let quarter = o.steps - o.steps * 3 / 4;
        ControlTask::new(o.layout.clone(), o.regime, 0)
            .ok()
            .and_then(|t| t.ceiling(quarter))
    }

    /// Writes `summary.json`, `per_seed.csv`, `curves.csv`, `learning_curves.png/svg`
    /// and, for the arena, `map.png/svg` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
        let o = &self.options;
        let (task, sensors, regime) = self.describe();
        let seeds: Vec<u64> = (o.first_seed..=o.last_seed()).collect();
        let mut methods = serde_json::Map::new();
        for m in METHODS {
            methods.insert(
                m.into(),
                serde_json::to_value(self.summary(m)).expect("plain numbers"),
            );
        }
        let agent = self.summary("anticipate");
        let oracle = self.summary("oracle");
        let ceiling = self.ceiling();
        // What reproduces the run: the layout and the regime's numbers, beside their names.
        let layout = match &o.layout {
            Layout::Corridor { koala, v_max } => serde_json::json!({
                "boxes": koala.boxes,
                "heights": (0..koala.boxes.len()).map(|i| koala.height(i)).collect::<Vec<_>>(),
                "width": koala.width,
                "v_max": v_max,
                "start": koala.start,
            }),
            Layout::Arena(a) => serde_json::json!({
                "bumps": a.bumps.iter().map(|b| serde_json::json!({
                    "x": b.center[0], "y": b.center[1], "height": b.height, "width": b.width,
                })).collect::<Vec<_>>(),
                "speed": a.speed,
                "start": a.start,
            }),
        };
        let regime_params = match o.regime {
            Regime::Foraging { drain, regrow } => {
                serde_json::json!({ "drain": drain, "regrow": regrow })
            }
            _ => serde_json::Value::Null,
        };
        // Each run's agent takes the run's seed (`seeds`, `per_seed.csv`): the shared
        // parameters' own seed was never used, and read 0 here (a cold test).
        let mut agent_params = serde_json::to_value(o.agent).expect("plain numbers");
        agent_params["seed"] = serde_json::Value::Null;
        let summary = serde_json::json!({
            "task": task,
            "sensors": sensors,
            "regime": regime,
            "layout": layout,
            "regime_params": regime_params,
            "first_seed": o.first_seed,
            "steps": o.steps,
            "seeds": seeds,
            "window": o.window,
            "capacity": CAPACITY,
            "agent_params": agent_params,
            "methods": methods,
            "q_learning_best": self.q_best,
            "q_learning_grid": self.q_grid.iter().map(|(q, m)| serde_json::json!({
                "setting": q, "mean_reward_last_quarter": m
            })).collect::<Vec<_>>(),
            "sarsa_tiles_best": self.sarsa_best,
            "sarsa_tiles_grid": self.sarsa_grid.iter().map(|(q, m)| serde_json::json!({
                "setting": q, "mean_reward_last_quarter": m
            })).collect::<Vec<_>>(),
            // A share of the oracle's rate only where the oracle earns something: with
            // punishments alone its rate is ≤ 0, and a ratio of −81 (a cold test) or 2.07
            // for an agent that did worse says nothing.
            "ratio_to_oracle": self
                .earns(oracle.mean_reward_last_quarter)
                .then(|| agent.mean_reward_last_quarter / oracle.mean_reward_last_quarter),
            // Foraging: what no policy can beat over the last quarter (ControlTask::ceiling);
            // the greedy oracle is no upper bound there.
            "ceiling_last_quarter": ceiling,
            "ratio_to_ceiling": ceiling.map(|c| agent.mean_reward_last_quarter / c),
        });
        // Every file is named once all are written (`Staged`).
        let mut staged = Staged::default();
        staged.text(
            &dir.join("summary.json"),
            &(serde_json::to_string_pretty(&summary).expect("plain values") + "\n"),
        )?;

        let header = [
            "method",
            "seed",
            "mean_reward_last_quarter",
            "steps_to_80pct_oracle",
            "bytes",
            "ns_per_step",
            "core_steps_after_anticipated",
            "core_steps",
            "exhaustions",
            "punishments_anticipated",
            "first_step_at_half_best_reward",
            "core_entries_after_anticipated",
        ]
        .map(String::from);
        let mut w = CsvFile::create(&dir.join("per_seed.csv"), &header)?;
        let half_best = self.half_best();
        for r in &self.runs {
            for field in [
                r.method.to_string(),
                r.seed.to_string(),
                r.last_quarter().to_string(),
                self.steps_to_80pct(r)
                    .map_or(String::new(), |t| t.to_string()),
                r.bytes.to_string(),
                format!("{:.1}", r.ns_per_step),
                r.core_steps_after.to_string(),
                r.core_steps.to_string(),
                r.exhaustions.to_string(),
                r.punishments_anticipated.to_string(),
                half_best
                    .and_then(|h| r.first_at(h))
                    .map_or(String::new(), |t| t.to_string()),
                r.core_entries_after.to_string(),
            ] {
                w.field(field)?;
            }
            w.end_record()?;
        }
        w.stage(&mut staged)?;

        self.curves(dir, &mut staged)?;
        if let Layout::Arena(_) = o.layout {
            self.map().stage(dir, "map", &mut staged)?;
        }
        staged.commit()?;
        if !matches!(o.layout, Layout::Arena(_)) {
            // A map of an earlier arena run in this folder would be taken for this one's.
            for stale in ["map.png", "map.svg"] {
                let path = dir.join(stale);
                if path.exists() {
                    std::fs::remove_file(&path).map_err(Error::io(&path))?;
                }
            }
        }
        Ok(())
    }

    /// Mean, 10th and 90th percentiles over seeds of each method's running mean, every
    /// `stride` steps.
    fn curves(&self, dir: &Path, staged: &mut Staged) -> Result<()> {
        let o = &self.options;
        let stride = (o.steps / 400).max(1);
        let colors = [plot::BLUE, plot::GREY, plot::ORANGE, plot::GREEN, plot::RED];
        let header = ["step", "method", "mean", "p10", "p90"].map(String::from);
        let mut w = CsvFile::create(&dir.join("curves.csv"), &header)?;
        let mut series = Vec::new();
        let mut top: f64 = 0.0;
        let mut bottom: f64 = 0.0;
        for (m, color) in METHODS.iter().zip(colors) {
            let curves: Vec<Vec<f64>> = self.of(m).map(|r| r.running(o.window)).collect();
            let (mut mean, mut lo, mut hi) = (Vec::new(), Vec::new(), Vec::new());
            for t in (o.window - 1..o.steps).step_by(stride) {
                let mut v: Vec<f64> = curves.iter().map(|c| c[t]).collect();
                v.sort_by(f64::total_cmp);
                let pick = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
                let avg = v.iter().sum::<f64>() / v.len() as f64;
                let x = (t + 1) as f64;
                mean.push((x, avg));
                lo.push((x, pick(0.1)));
                hi.push((x, pick(0.9)));
                top = top.max(pick(0.9));
                bottom = bottom.min(pick(0.1));
                w.field(t + 1)?;
                w.field(m)?;
                w.field(avg)?;
                w.field(pick(0.1))?;
                w.field(pick(0.9))?;
                w.end_record()?;
            }
            series.push(Series {
                name: m.to_string(),
                points: mean,
                stroke: Stroke::Solid,
                color,
            });
            // The percentiles are named once, below: ten legend entries needed the
            // y axis to run to 1.9× the data to stay clear of it.
            series.push(Series {
                name: String::new(),
                points: lo,
                stroke: Stroke::Dashed,
                color: plot::faded(color),
            });
            series.push(Series {
                name: String::new(),
                points: hi,
                stroke: Stroke::Dashed,
                color: plot::faded(color),
            });
        }
        w.stage(staged)?;
        series.push(Series {
            name: "dashed: 10th and 90th percentiles over the seeds".into(),
            points: Vec::new(),
            stroke: Stroke::Dashed,
            color: plot::faded(plot::GREY),
        });
        let ceiling = self.ceiling();
        if let Some(c) = ceiling {
            top = top.max(c);
        }
        let (task, sensors, _) = self.describe();
        let regime = match o.regime {
            Regime::Stationary => "stationary",
            Regime::Foraging { .. } => "foraging",
        };
        let seeds = if o.seeds == 1 {
            format!("seed {}", o.first_seed)
        } else {
            format!("seeds {}–{}", o.first_seed, o.last_seed())
        };
        Chart {
            title: format!(
                "How fast does each method collect reward? {task}, {sensors} sensors, {regime}, {seeds}"
            ),
            x_label: "steps".into(),
            y_label: format!(
                "reward per step (running mean over {} step{})",
                o.window,
                if o.window == 1 { "" } else { "s" }
            ),
            x_range: (0.0, o.steps as f64),
            // Room above the data for the legend (six entries, top right).
            y_range: (bottom.min(0.0), top * 1.5 + 1e-9),
            series,
            // A ceiling of 0 (no reward) would sit on the data's top edge, its label over it.
            marks: ceiling
                .filter(|c| *c > 0.0)
                .map(|c| Mark {
                    at: c,
                    label: "ceiling: no policy's mean over the last quarter is higher".into(),
                    horizontal: true,
                })
                .into_iter()
                .collect(),
        }
        .stage(dir, "learning_curves", staged)
    }

    /// The first seed's trajectory of the agent, the true bumps and what it anticipated.
    pub fn map(&self) -> Map {
        let o = &self.options;
        let Layout::Arena(arena) = &o.layout else {
            unreachable!("a map only for the arena")
        };
        let run = self
            .of("anticipate")
            .find(|r| r.seed == o.first_seed)
            .expect("the first seed ran");
        let discs = |positive: bool, color| Discs {
            name: format!(
                "true {} (radius = its width)",
                if positive { "reward" } else { "punishment" }
            ),
            discs: arena
                .bumps
                .iter()
                .filter(|b| (b.height > 0.0) == positive)
                .map(|b| Disc {
                    center: (b.center[0], b.center[1]),
                    radius: b.width,
                    color,
                })
                .collect(),
        };
        let xy = |v: &[[f64; 2]]| v.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>();
        let (_, sensors, _) = self.describe();
        let regime = match o.regime {
            Regime::Stationary => "stationary",
            Regime::Foraging { .. } => "foraging",
        };
        Map {
            title: format!(
                "Where did the agent go, and what did it anticipate? {sensors} sensors, {regime} (seed {})",
                o.first_seed
            ),
            x_label: "x (position units)".into(),
            y_label: "y (position units)".into(),
            size: arena.size,
            path: (
                format!("agent's path ({} steps)", o.steps),
                xy(&run.path),
            ),
            discs: vec![discs(true, plot::GREEN), discs(false, plot::RED)],
            markers: vec![
                Markers {
                    name: "anticipated reward (at the end)".into(),
                    points: xy(&run.anticipated.0),
                    shape: Shape::Dot,
                    color: plot::GREEN,
                },
                Markers {
                    name: "anticipated punishment".into(),
                    points: xy(&run.anticipated.1),
                    shape: Shape::Cross,
                    color: plot::RED,
                },
                Markers {
                    name: "start".into(),
                    points: vec![(arena.start[0], arena.start[1])],
                    shape: Shape::Square,
                    color: plot::BLUE,
                },
            ],
        }
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    fn run_of(rewards: Vec<f64>) -> Run {
        let mut r = empty_run("anticipate", 1, rewards.len());
        r.rewards = rewards;
        r
    }

    #[test]
    fn the_first_step_reaching_a_rate_counts_full_windows_only() {
        // 0 for 10 steps, then 1: a window of 4 first averages ≥ 0.75 at step 13.
        let r = run_of((0..20).map(|t| if t < 10 { 0.0 } else { 1.0 }).collect());
        assert_eq!(r.first_reaching(4, 0.75), Some(13));
        assert_eq!(r.first_reaching(4, 1.5), None);
        assert_eq!(r.last_quarter(), 1.0);
        let constant = run_of(vec![0.5; 8]);
        assert_eq!(constant.first_reaching(4, 0.5), Some(4));
    }

    #[test]
    fn trilateration_finds_the_position_back() {
        let sim = anticipate_sim::ArenaParams {
            sensing: Layout::landmarks(500.0),
            ..anticipate_sim::ArenaParams::default()
        };
        let layout = Layout::Arena(sim.clone());
        let mut s = Vec::new();
        sim.sense([123.0, 456.0], &mut s);
        let p = position_of(&layout, &s);
        assert!(
            (p[0] - 123.0).abs() < 1e-9 && (p[1] - 456.0).abs() < 1e-9,
            "{p:?}"
        );
    }

    #[test]
    fn a_short_run_writes_every_output_with_its_seeds() {
        let options = Options {
            layout: Layout::Arena(anticipate_sim::ArenaParams::default()),
            regime: Regime::Stationary,
            steps: 400,
            seeds: 2,
            first_seed: 7,
            window: 50,
            agent: AgentParams::default(),
        };
        let mut calls = Vec::new();
        let report = run(&options, |done, total| calls.push((done, total))).unwrap();
        let total = options.total();
        assert_eq!(total, 2 * (3 + 27 + 16));
        assert_eq!(calls.last(), Some(&(total, total)));
        let dir = tempfile::tempdir().unwrap();
        report.write(dir.path()).unwrap();
        for f in [
            "summary.json",
            "per_seed.csv",
            "curves.csv",
            "learning_curves.png",
            "map.png",
        ] {
            assert!(dir.path().join(f).exists(), "{f}");
        }
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(summary["seeds"], serde_json::json!([7, 8]));
        for m in METHODS {
            let s = &summary["methods"][m];
            for key in [
                "mean_reward_last_quarter",
                "steps_to_80pct_oracle",
                "bytes",
                "ns_per_step",
            ] {
                assert!(s.get(key).is_some(), "{m}.{key}");
            }
        }
        // The oracle reaches 80 % of its own rate: its steps are a number.
        assert!(summary["methods"]["oracle"]["steps_to_80pct_oracle"].is_number());
        // Its search ends where its rewards first reach half the best height, by the CSV.
        let found = summary["methods"]["oracle"]["first_step_at_half_best_reward"]
            .as_f64()
            .unwrap();
        let half = report.half_best().unwrap();
        let firsts: Vec<f64> = report
            .of("oracle")
            .map(|r| (r.rewards.iter().position(|x| *x >= half).unwrap() + 1) as f64)
            .collect();
        assert_eq!(found, median(firsts));
        assert!(found < 200.0, "{found}");
    }

    #[test]
    fn without_a_reward_the_search_has_no_end() {
        // Found by a cold test: half of no reward's height is 0, which every step reaches.
        let layout = Layout::Corridor {
            koala: anticipate_sim::KoalaParams {
                boxes: vec![250.0],
                heights: vec![-1.0],
                ..Default::default()
            },
            v_max: 2.5,
        };
        let mut options = stationary(layout, 1);
        options.steps = 400;
        let report = run(&options, |_, _| {}).unwrap();
        for m in METHODS {
            assert_eq!(
                report.summary(m).first_step_at_half_best_reward,
                None,
                "{m}"
            );
        }
    }

    /// A cold test: with punishments alone the oracle's rate was the sensors' noise
    /// (0.0002), and the agent's −0.08 read as −419 times it; with no reward anywhere, an
    /// agent that earned nothing read as 1.0 of the oracle. Neither is a rate to compare with.
    #[test]
    fn an_oracle_that_earns_nothing_is_no_measure() {
        for heights in [vec![-1.0, -1.0], vec![0.0, 0.0], vec![1e-9, 1e-9]] {
            let layout = Layout::Corridor {
                koala: anticipate_sim::KoalaParams {
                    heights,
                    ..Default::default()
                },
                v_max: 2.5,
            };
            let mut options = stationary(layout, 2);
            options.steps = 2000;
            let report = run(&options, |_, _| {}).unwrap();
            let dir = tempfile::tempdir().unwrap();
            report.write(dir.path()).unwrap();
            let summary: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
            )
            .unwrap();
            assert!(
                summary["ratio_to_oracle"].is_null(),
                "{}",
                summary["ratio_to_oracle"]
            );
            for m in METHODS {
                assert!(
                    summary["methods"][m]["steps_to_80pct_oracle"].is_null(),
                    "{m}"
                );
            }
        }
        // Where it earns, it is one.
        let mut options = stationary(
            Layout::Corridor {
                koala: anticipate_sim::KoalaParams::default(),
                v_max: 2.5,
            },
            1,
        );
        options.steps = 2000;
        let report = run(&options, |_, _| {}).unwrap();
        assert!(report.earns(report.summary("oracle").mean_reward_last_quarter));
    }

    /// Regression (docs/control/punishment-scan.sh): a punishment is often measured far
    /// narrower than it is (seed 5: 6.3 wide against 20), and its repulsion, 3 of those
    /// widths, lay inside its core: seeds 5, 9 and 10 entered it after anticipating it,
    /// 54, 10 and 17 steps (seed 5 earned 0.08 a step where the oracle earns 0.5). The
    /// repulsion now takes a width of at least one horizon of travel.
    #[test]
    fn a_punishment_measured_too_narrow_is_kept_out_of() {
        let narrow = arena(&[(450.0, 250.0, 0.5), (330.0, 250.0, -1.0)], [250.0, 250.0]);
        for seed in [5, 9, 10] {
            let run = run_agent::<2, 2>(&stationary(narrow.clone(), seed), seed, false).unwrap();
            assert!(run.punishments_anticipated > 0, "seed {seed}");
            assert_eq!(run.core_steps_after, 0, "seed {seed}");
            assert!(
                run.last_quarter() > 0.45,
                "seed {seed}: {}",
                run.last_quarter()
            );
        }
    }

    /// The count behind `core_steps_after_anticipated`: an anticipation of one of two
    /// punishments two widths apart is no knowledge of the other (it was, within two
    /// widths of both, and a robot exploring into the second counted as entering it
    /// knowing it), and a visit under way when the anticipation forms is not an entry
    /// after it; the next entry is.
    #[test]
    fn a_core_is_entered_knowing_it_only_from_outside_and_by_its_own_anticipation() {
        // A count over a layout of punishments (x, y), 20 wide.
        let fresh = |at: &[(f64, f64)]| {
            let bumps: Vec<_> = at.iter().map(|&(x, y)| (x, y, -1.0)).collect();
            let task = ControlTask::new(arena(&bumps, [100.0, 100.0]), Regime::Stationary, 1);
            (Cores::of(&task.unwrap()), empty_run("anticipate", 1, 8))
        };
        let (mut cores, mut run) = fresh(&[(330.0, 230.0), (330.0, 270.0)]);
        let counts = |r: &Run| (r.core_steps, r.core_steps_after, r.core_entries_after);
        let (first, second): (&[f64], &[f64]) = (&[329.0, 231.0], &[336.0, 269.0]);
        // In the second's core, the first anticipated (39 from the second's centre).
        cores.observe([first].into_iter(), [336.0, 268.0], &mut run);
        assert_eq!(counts(&run), (1, 0, 0));
        assert_eq!(cores.known, [true, false]);
        // The second anticipated while the robot is in it.
        cores.observe([first, second].into_iter(), [336.0, 270.0], &mut run);
        assert_eq!(counts(&run), (2, 0, 0));
        // Out to the edge and back: the same visit.
        cores.observe([first, second].into_iter(), [336.0, 291.0], &mut run);
        assert_eq!(counts(&run), (2, 0, 0));
        cores.observe([first, second].into_iter(), [336.0, 289.0], &mut run);
        assert_eq!(counts(&run), (3, 0, 0));
        // Out, and in again: an entry knowing it, and its steps.
        cores.observe([first, second].into_iter(), [336.0, 300.0], &mut run);
        cores.observe([first, second].into_iter(), [335.0, 275.0], &mut run);
        cores.observe([first, second].into_iter(), [334.0, 276.0], &mut run);
        assert_eq!(counts(&run), (5, 2, 1));
        // Two punishments at about one place (a cold test: a run's core steps exceeded its
        // steps; one place given twice is now refused): a step in both cores is one step.
        let (mut cores, mut run) = fresh(&[(250.0, 250.0), (251.0, 250.0)]);
        let known: &[f64] = &[252.0, 251.0];
        cores.observe([known].into_iter(), [200.0, 200.0], &mut run);
        cores.observe([known].into_iter(), [250.0, 255.0], &mut run);
        cores.observe([known].into_iter(), [251.0, 256.0], &mut run);
        assert_eq!(counts(&run), (2, 2, 1));
    }

    fn stationary(layout: Layout, seed: u64) -> Options {
        Options {
            layout,
            regime: Regime::Stationary,
            steps: 20_000,
            seeds: 1,
            first_seed: seed,
            window: 200,
            agent: AgentParams::default(),
        }
    }

    /// An arena of bumps 20 wide, `(x, y, height)` each, the robot starting at `start`.
    fn arena(bumps: &[(f64, f64, f64)], start: [f64; 2]) -> Layout {
        Layout::Arena(anticipate_sim::ArenaParams {
            bumps: bumps
                .iter()
                .map(|&(x, y, height)| anticipate_sim::Bump {
                    center: [x, y],
                    height,
                    width: 20.0,
                })
                .collect(),
            start,
            ..anticipate_sim::ArenaParams::default()
        })
    }

    /// Regression: on the corridor's seed 14 the first detection, made while the agent
    /// moved slowly, measured the bump 0.5 wide; the climb, scaled by that width, never
    /// left the bump's flank (0.40 of the oracle's rate). Its scale is now at least the
    /// distance travelled in one horizon.
    #[test]
    fn corridor_seed_14_climbs_to_the_top_of_its_bump() {
        let o = stationary(Layout::corridor(), 14);
        let run = run_agent::<1, 1>(&o, 14, false).unwrap();
        assert!(run.last_quarter() > 0.95, "{}", run.last_quarter());
    }

    /// Issue 12's target: once anticipated, a punishment's core is never entered in the
    /// stationary regime: the arena's default layout (a punishment at (380, 400)), seeds
    /// 1–5; and a layout with the punishment halfway from the start to the reward, seeds 2
    /// and 5, where the agent anticipates it and, without its repulsion, enters its core
    /// for 8 steps (seed 2); seed 5 entered it for 12 steps while the pull of the far goal
    /// was left whole. (On that layout seed 19 of 1–20 still enters it, 32 steps:
    /// docs/control.md, "Punishments".)
    #[test]
    fn a_known_punishment_is_kept_out_of() {
        let mut anticipated = 0;
        for seed in 1..=5 {
            let o = stationary(Layout::Arena(anticipate_sim::ArenaParams::default()), seed);
            let run = run_agent::<2, 2>(&o, seed, false).unwrap();
            assert_eq!(run.core_steps_after, 0, "seed {seed}");
            anticipated += run.punishments_anticipated;
        }
        let across = arena(&[(430.0, 430.0, 1.0), (250.0, 250.0, -1.0)], [100.0, 100.0]);
        for seed in [2, 5] {
            let o = stationary(across.clone(), seed);
            let run = run_agent::<2, 2>(&o, seed, false).unwrap();
            assert_eq!(run.core_steps_after, 0, "seed {seed}");
            assert!(run.last_quarter() > 0.9, "{}", run.last_quarter());
            anticipated += run.punishments_anticipated;
        }
        // Not vacuous: the punishment was anticipated.
        assert!(anticipated > 0);
    }

    /// Regression (a cold test): started at the centre of a pit, the agent took the
    /// made-up reward 0 of its first sample for a reward there, and shuttled about the pit
    /// for 20 000 steps (−0.13 per step over seeds 1–10; 0.997 of the oracle's now).
    #[test]
    fn a_run_that_starts_in_a_pit_leaves_it_for_the_rewards() {
        let pit = arena(
            &[
                (110.0, 390.0, 1.0),
                (400.0, 120.0, 1.0),
                (250.0, 250.0, -1.0),
            ],
            anticipate_sim::ArenaParams::default().start,
        );
        let run = run_agent::<2, 2>(&stationary(pit, 1), 1, false).unwrap();
        assert!(run.last_quarter() > 0.9, "{}", run.last_quarter());
        assert_eq!(run.core_steps_after, 0);
    }

    /// Regression (docs/control/punishment-scan.sh): started 1.5 widths from a pit, seed 8
    /// went into it first, and its learner took the start, where the reward is −0.32, for
    /// a peak; the climb did nothing at a reward ≤ 0, and the agent sat on the pit's flank
    /// for 20 000 steps (−0.415 a step). Then it followed the slope off the flank, but not
    /// to the reward at (450, 250): what exploring pays, measured over 40 steps mostly in
    /// the pit (−0.48), made that "peak" of −0.32 worth going for, and seeds 3, 4, 8, 11,
    /// 13 and 16 went for it, at about 0 a step, for the rest of the run. The samples on the
    /// way, far from every anticipated reward, now teach what exploring pays, and the goal
    /// is given up (0.997 a step for each of them, the oracle 1.000).
    #[test]
    fn a_run_that_starts_on_a_pits_flank_leaves_it_for_the_reward() {
        let flank = arena(&[(450.0, 250.0, 1.0), (280.0, 250.0, -1.0)], [250.0, 250.0]);
        collects_without_entering_a_known_core(&flank, &[3, 8]);
    }

    /// Each seed's agent ends above 0.9 a step, and never in a core it knew of.
    fn collects_without_entering_a_known_core(layout: &Layout, seeds: &[u64]) {
        for &seed in seeds {
            let run = run_agent::<2, 2>(&stationary(layout.clone(), seed), seed, false).unwrap();
            assert!(
                run.last_quarter() > 0.9,
                "seed {seed}: {}",
                run.last_quarter()
            );
            assert_eq!(run.core_steps_after, 0, "seed {seed}");
        }
    }

    /// Regression (docs/control/punishment-scan.sh): a pit 3.5 widths from the start, met
    /// first, made the start look like a peak of 0 to the learner, whose typical reward
    /// was then the pit's. Against what exploring had paid, about 40 steps mostly in the
    /// pit (−0.11), that flat 0 was worth going for, and seeds 4 and 16 stayed there, at 0
    /// a step. Taken one standard error higher, what exploring pays leaves it not worth
    /// it, and they find the reward (0.967 a step over seeds 1–20, from 0.867).
    #[test]
    fn a_flat_start_is_not_a_goal_against_a_background_measured_in_a_pit() {
        let layout = arena(
            &[
                (450.0, 450.0, 1.0),
                (300.0, 300.0, -1.0),
                (400.0, 400.0, -1.0),
            ],
            [250.0, 250.0],
        );
        collects_without_entering_a_known_core(&layout, &[4, 16]);
    }

    /// Regression (docs/control/punishment-scan.sh): met first, the pits made the start a
    /// peak of 0 to the learner, and 36 steps of exploring that paid −0.16 (a deviation
    /// of 0.12) left that 0 worth going for by 0.024 above one standard error: seed 4 of
    /// the triangle, and seeds 8 and 16 of the pair in the way, sat on it for the whole
    /// run. With UCB1's 2·ln t in the error, the bar rises as the run goes on without
    /// exploring, and they leave the start for the reward.
    #[test]
    fn a_flat_start_is_given_up_as_the_run_goes_on_without_exploring() {
        collects_without_entering_a_known_core(&triangle(), &[4]);
        let pair = arena(
            &[
                (450.0, 250.0, 1.0),
                (300.0, 250.0, -1.0),
                (380.0, 250.0, -1.0),
            ],
            [250.0, 250.0],
        );
        collects_without_entering_a_known_core(&pair, &[8, 16]);
    }

    /// Regression (docs/control/punishment-scan.sh): seeds 6 and 14 of the triangle learnt
    /// its three pits as one punishment 64–66 wide, whose repulsion of 3 widths kept the
    /// search off the reward 138 from its centre for the whole run (0 a step). Exploring,
    /// the margin beyond a punishment's core is now at most two horizons of travel per
    /// width, and they find the reward.
    #[test]
    fn a_punishment_learnt_wide_does_not_keep_the_search_off_the_reward() {
        collects_without_entering_a_known_core(&triangle(), &[6, 14]);
    }

    /// The scan's reward at (400, 400) behind three pits in a triangle, the start at the
    /// centre.
    fn triangle() -> Layout {
        arena(
            &[
                (400.0, 400.0, 1.0),
                (300.0, 300.0, -1.0),
                (320.0, 280.0, -1.0),
                (280.0, 320.0, -1.0),
            ],
            [250.0, 250.0],
        )
    }

    /// Regression (docs/control/punishment-scan.sh): a punishment anticipated from a graze
    /// 45 from the reward's top repelled the agent out to 3 of its widths, over the top, and
    /// held seed 9 at 0.63 a step; the repulsion now reaches no nearer the punishment than
    /// the goal (0.95 a step; the oracle 1.00).
    #[test]
    fn a_punishment_beside_the_goal_does_not_hold_the_agent_off_it() {
        let beside = arena(
            &[
                (450.0, 450.0, 1.0),
                (300.0, 300.0, -1.0),
                (400.0, 400.0, -1.0),
            ],
            [250.0, 250.0],
        );
        let run = run_agent::<2, 2>(&stationary(beside, 9), 9, false).unwrap();
        assert!(run.punishments_anticipated > 0);
        assert_eq!(run.core_steps_after, 0);
        assert!(run.last_quarter() > 0.9, "{}", run.last_quarter());
    }

    #[test]
    fn the_last_seed_may_be_the_largest() {
        let mut o = stationary(Layout::corridor(), u64::MAX);
        o.steps = 100;
        o.window = 10;
        assert!(o.validate().is_ok());
        assert_eq!(o.last_seed(), u64::MAX);
        let report = run(&o, |_, _| {}).unwrap();
        assert_eq!(report.runs.len(), 5);
        assert!(report.runs.iter().all(|r| r.seed == u64::MAX));
        o.first_seed = u64::MAX - 1;
        o.seeds = 3;
        assert!(matches!(
            o.validate(),
            Err(Error::InvalidOption {
                name: "first_seed",
                ..
            })
        ));
    }

    #[test]
    fn bad_options_are_refused_by_name() {
        let mut options = Options {
            layout: Layout::corridor(),
            regime: Regime::Stationary,
            steps: 100,
            seeds: 1,
            first_seed: 1,
            window: 200,
            agent: AgentParams::default(),
        };
        assert!(matches!(
            options.validate(),
            Err(Error::InvalidOption { name: "window", .. })
        ));
        options.window = 10;
        options.seeds = 0;
        assert!(matches!(
            options.validate(),
            Err(Error::InvalidOption { name: "seeds", .. })
        ));
    }
}
