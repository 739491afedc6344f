//! `anticipate compare`: the paper's learner against the discretized and function-
//! approximation methods it argues against, on the same seeded streams (issue 5).
//!
//! Every method sees the same transitions (x_t, a_t, r_t, x_{t+1}) and is read out from its
//! own representation: ours by its desired extremes along the informative dimension; value
//! and reward maps by their local maxima along that dimension, averaged over the others.
//! A read-out *anticipates* the rewards when every bump has a read-out within [`TOLERANCE`]
//! and no read-out is farther than that from every bump.

use anticipate::{Forgetting, Params};
use anticipate_baselines::{
    DoyaParams, DoyaTd, Error as BaselineError, Grid, LinearTd, QLearning, TabularTd, TileCoder,
};
use anticipate_sim::{Koala, KoalaParams};
use anyhow::Result;
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::time::Instant;

/// How close a read-out must be to a bump, in S units.
pub const TOLERANCE: f64 = 15.0;
/// Read-outs are taken every this many samples.
pub const EVERY: usize = 100;
/// A map's local maximum counts as a read-out when its prominence is at least this share of
/// the map's maximum.
pub const PEAK_SHARE: f64 = 0.2;
/// Tables, weights or bases beyond this many entries are not run (their size is reported).
pub const MAX_ENTRIES: usize = 1 << 22;
/// Doya's networks beyond this many bases are not run: the cost of an update grows like
/// M^D (61 µs per update measured at 8000 bases).
pub const DOYA_MAX_BASES: usize = 5000;
/// Seeds of the generators beside the robot's own: the noise dimensions, the shift of each
/// representation, and the probe points (the same for every run).
const NOISE_STREAM: u64 = 0x0D15_C0DE;
const SHIFT_STREAM: u64 = 0x5E1F_0FF5;
const PROBE_SEED: u64 = 0x0090_BE55;
/// Read-outs of maps average over this many fixed points of the extra dimensions.
const PROBES: usize = 8;

/// A task: the robot's sweep with boxes, plus extra dimensions of pure noise.
#[derive(Clone, Debug)]
pub struct Task {
    /// Its name in the tables.
    pub name: String,
    /// The robot.
    pub sim: KoalaParams,
    /// Sensation dimensions: 1 informative, the rest uniform noise over the range.
    pub dims: usize,
}

/// The study's tasks.
pub fn tasks(max_dims: usize) -> Vec<Task> {
    let robot = KoalaParams::default();
    let mut out = vec![Task {
        name: "robot".into(),
        sim: robot.clone(),
        dims: 1,
    }];
    out.push(Task {
        name: "corridor-4".into(),
        sim: KoalaParams {
            boxes: vec![60.0, 190.0, 320.0, 450.0],
            heights: vec![1.0, 0.5, 0.8, 0.35],
            ..robot.clone()
        },
        dims: 1,
    });
    for dims in 2..=max_dims {
        out.push(Task {
            name: format!("robot+{}", dims - 1),
            sim: robot.clone(),
            dims,
        });
    }
    out
}

/// A method with one setting of its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Setting {
    /// The paper's learner, `discount` rule.
    Anticipate {
        /// k.
        k: f64,
        /// γ.
        gamma: f64,
    },
    /// Tabular TD(0) with γ = 0: the mean reward of each cell.
    TdReward {
        /// Bins per dimension.
        bins: usize,
        /// Step size.
        alpha: f64,
    },
    /// Tabular TD(0) value, γ = 0.9.
    TdValue {
        /// Bins per dimension.
        bins: usize,
        /// Step size.
        alpha: f64,
    },
    /// Tabular Q-learning over the robot's two actions, γ = 0.9.
    QLearning {
        /// Bins per dimension.
        bins: usize,
        /// Step size.
        alpha: f64,
    },
    /// Linear TD(0) with γ = 0 on tile coding: the reward map.
    Tiles {
        /// Tilings.
        tilings: usize,
        /// Tiles per dimension.
        tiles: usize,
    },
    /// Doya's continuous TD on a normalized Gaussian network.
    Doya {
        /// Centres per dimension.
        centers: usize,
        /// τ.
        tau: f64,
    },
}

impl Setting {
    /// The method's name.
    pub fn method(&self) -> &'static str {
        match self {
            Setting::Anticipate { .. } => "anticipate",
            Setting::TdReward { .. } => "td0-reward",
            Setting::TdValue { .. } => "td0-value",
            Setting::QLearning { .. } => "q-learning",
            Setting::Tiles { .. } => "tile-coding",
            Setting::Doya { .. } => "doya",
        }
    }

    /// The setting, as written in the tables.
    pub fn describe(&self) -> String {
        match self {
            Setting::Anticipate { k, gamma } => format!("k={k} γ={gamma}"),
            Setting::TdReward { bins, alpha }
            | Setting::TdValue { bins, alpha }
            | Setting::QLearning { bins, alpha } => format!("B={bins} α={alpha}"),
            Setting::Tiles { tilings, tiles } => format!("{tilings}×{tiles} tiles"),
            Setting::Doya { centers, tau } => format!("M={centers} τ={tau}"),
        }
    }
}

/// Every setting of every method (the sensitivity grid).
pub fn settings(quick: bool) -> Vec<Setting> {
    let mut out = Vec::new();
    let (ks, gammas): (&[f64], &[f64]) = if quick {
        (&[400.0], &[0.9])
    } else {
        (&[40.0, 400.0, 4000.0], &[0.9, 0.97])
    };
    for &k in ks {
        for &gamma in gammas {
            out.push(Setting::Anticipate { k, gamma });
        }
    }
    let bins: &[usize] = if quick { &[25] } else { &[10, 25, 50, 100] };
    let alphas: &[f64] = if quick { &[0.5] } else { &[0.1, 0.5] };
    for &b in bins {
        for &a in alphas {
            out.push(Setting::TdReward { bins: b, alpha: a });
            out.push(Setting::TdValue { bins: b, alpha: a });
            out.push(Setting::QLearning { bins: b, alpha: a });
        }
    }
    let tilings: &[(usize, usize)] = if quick {
        &[(8, 10)]
    } else {
        &[(4, 10), (8, 10), (16, 10), (8, 5), (8, 20)]
    };
    for &(tilings, tiles) in tilings {
        out.push(Setting::Tiles { tilings, tiles });
    }
    let doya: &[(usize, f64)] = if quick {
        &[(20, 2.0)]
    } else {
        &[(10, 2.0), (20, 2.0), (40, 2.0), (20, 0.5), (20, 8.0)]
    };
    for &(centers, tau) in doya {
        out.push(Setting::Doya { centers, tau });
    }
    out
}

/// A learner under comparison, behind one interface.
enum Learner {
    Ours(Box<anticipate::Anticipator<f64, Vec<f64>>>),
    Td(Grid, TabularTd),
    Q(Grid, QLearning),
    Tiles(LinearTd),
    Doya(DoyaTd),
}

/// A setting that cannot run: the entries it would need.
#[derive(Clone, Debug)]
pub struct TooBig {
    /// Why it is not run, with the cap it exceeds.
    pub why: String,
    /// Entries (cells, weights, bases) it would need.
    pub entries: f64,
    /// Bytes that would take.
    pub bytes: f64,
}

/// Builds a learner. `shift` ∈ [0, 1) moves the origin of its representation (grid, tilings,
/// centres) by that fraction of its spacing: a discretization is chosen without knowing where
/// the rewards are, so no setting may profit from one that happens to sit on them.
fn build(
    setting: &Setting,
    dims: usize,
    range: (f64, f64),
    shift: f64,
) -> std::result::Result<Learner, TooBig> {
    let window = |spacing: f64| {
        (
            vec![range.0 - shift * spacing; dims],
            vec![range.1 - shift * spacing; dims],
        )
    };
    let span = range.1 - range.0;
    let too_big = |per_dim: usize, per_entry: f64, why: String| {
        let entries = (per_dim as f64).powi(dims as i32);
        TooBig {
            why,
            entries,
            bytes: entries * per_entry,
        }
    };
    let memory_cap = || format!("memory: over the cap of {MAX_ENTRIES} entries");
    Ok(match *setting {
        Setting::Anticipate { k, gamma } => Learner::Ours(Box::new(
            Params::new()
                .k(k)
                .l(0.1)
                .forgetting(Forgetting::Discount { gamma })
                .build(vec![0.0; dims])
                .expect("valid settings"),
        )),
        Setting::TdReward { bins, alpha } | Setting::TdValue { bins, alpha } => {
            let (lo, hi) = window(span / bins as f64);
            let grid = match Grid::new(lo, hi, bins) {
                Ok(g) if g.cells() <= MAX_ENTRIES => g,
                Ok(_) | Err(BaselineError::TooLarge { .. }) => {
                    return Err(too_big(bins, 8.0, memory_cap()))
                }
                Err(e) => panic!("invalid settings: {e}"),
            };
            let gamma = if matches!(setting, Setting::TdReward { .. }) {
                0.0
            } else {
                0.9
            };
            let td = TabularTd::new(grid.cells(), alpha, gamma).expect("valid settings");
            Learner::Td(grid, td)
        }
        Setting::QLearning { bins, alpha } => {
            let (lo, hi) = window(span / bins as f64);
            // Two actions: 2 entries a cell.
            let grid = match Grid::new(lo, hi, bins) {
                Ok(g) if g.cells() <= MAX_ENTRIES / 2 => g,
                Ok(_) | Err(BaselineError::TooLarge { .. }) => {
                    return Err(too_big(bins, 16.0, memory_cap()))
                }
                Err(e) => panic!("invalid settings: {e}"),
            };
            let q = QLearning::new(grid.cells(), 2, alpha, 0.9).expect("valid settings");
            Learner::Q(grid, q)
        }
        Setting::Tiles { tilings, tiles } => {
            let (lo, hi) = window(span / tiles as f64);
            // Hashed into at most MAX_ENTRIES weights, as tiles3 does: it always runs.
            let coder =
                TileCoder::new(lo, hi, tilings, tiles, MAX_ENTRIES).expect("valid settings");
            Learner::Tiles(LinearTd::new(coder, 0.1, 0.0).expect("valid settings"))
        }
        Setting::Doya { centers, tau } => {
            let (lo, hi) = window(span / (centers - 1) as f64);
            let p = DoyaParams {
                centers,
                width: 1.0,
                tau,
                kappa: 1.0,
                eta: 0.1,
            };
            // Its cost per update grows like M^D too; capped lower than the tables.
            let net = DoyaTd::new(lo, hi, p, DOYA_MAX_BASES).map_err(|e| match e {
                BaselineError::TooLarge { .. } => too_big(
                    centers,
                    24.0,
                    format!("compute: over the cap of {DOYA_MAX_BASES} bases"),
                ),
                e => panic!("invalid settings: {e}"),
            })?;
            Learner::Doya(net)
        }
    })
}

impl Learner {
    fn transition(&mut self, x: &[f64], action: usize, r: f64, next: &[f64]) {
        match self {
            Learner::Ours(a) => a.update(x, r).expect("finite samples"),
            Learner::Td(g, td) => td.update(g.index(x), r, Some(g.index(next))),
            Learner::Q(g, q) => q.update(g.index(x), action, r, Some(g.index(next))),
            Learner::Tiles(td) => td.update(x, r, None),
            Learner::Doya(net) => net.update(next, r, 1.0),
        }
    }

    fn bytes(&self) -> usize {
        match self {
            // Six means, each a struct plus its Vecs: 2 of D (the two means) + 12 of D (leads,
            // masses and values of the four extremes).
            Learner::Ours(a) => std::mem::size_of_val(a.as_ref()) + 14 * a.dim() * 8,
            Learner::Td(_, td) => td.bytes(),
            Learner::Q(_, q) => q.bytes(),
            Learner::Tiles(td) => td.bytes(),
            Learner::Doya(net) => net.bytes(),
        }
    }

    /// Where this learner anticipates rewards along dimension 0.
    fn readout(&self, probes: &[Vec<f64>], range: (f64, f64)) -> Vec<f64> {
        // A 2.5-unit grid: finer than any representation's own resolution here.
        let xs: Vec<f64> = (0..=200)
            .map(|i| range.0 + (range.1 - range.0) * i as f64 / 200.0)
            .collect();
        let map_of = |value: &dyn Fn(&[f64]) -> f64| -> Vec<f64> {
            xs.iter()
                .map(|&x0| {
                    probes
                        .iter()
                        .map(|p| {
                            let mut x = p.clone();
                            x[0] = x0;
                            value(&x)
                        })
                        .sum::<f64>()
                        / probes.len() as f64
                })
                .collect()
        };
        match self {
            Learner::Ours(a) => vec![a.desired_min()[0], a.desired_max()[0]],
            Learner::Td(g, td) => table_peaks(g, td.values()),
            Learner::Q(g, q) => {
                let v: Vec<f64> = (0..g.cells()).map(|s| q.value(s)).collect();
                table_peaks(g, &v)
            }
            Learner::Tiles(td) => peaks(&xs, &map_of(&|x| td.value(x))),
            Learner::Doya(net) => peaks(&xs, &map_of(&|x| net.value(x))),
        }
    }
}

/// The map along dimension 0 of a table, averaged over the other dimensions, and its peaks.
fn table_peaks(g: &Grid, values: &[f64]) -> Vec<f64> {
    let b = g.bins();
    let mut sums = vec![0.0; b];
    for (i, v) in values.iter().enumerate() {
        sums[g.bin0(i)] += v;
    }
    let xs: Vec<f64> = (0..b).map(|i| g.center(0, i)).collect();
    peaks(&xs, &sums)
}

/// Local maxima of a map whose topographic prominence is at least [`PEAK_SHARE`] of the
/// map's maximum: how far a peak rises above the higher of the lowest points between it and
/// a higher point on either side (the map's edge, if none). This is the definition of
/// `scipy.signal.peak_prominences`; it keeps the ripples on a bump's shoulders from counting
/// as rewards of their own.
pub fn peaks(xs: &[f64], m: &[f64]) -> Vec<f64> {
    let top = m.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if top.is_nan() || top <= 0.0 {
        return Vec::new();
    }
    // The lowest point between peak i and the first higher point in direction `step`, or the
    // map's edge; `None` when the peak is at that edge (that side then does not count).
    let base = |i: usize, step: isize| {
        let mut lowest = None::<f64>;
        let mut j = i as isize + step;
        while j >= 0 && (j as usize) < m.len() {
            let v = m[j as usize];
            if v > m[i] {
                break;
            }
            lowest = Some(lowest.map_or(v, |l| l.min(v)));
            j += step;
        }
        lowest
    };
    (0..m.len())
        .filter(|&i| (i == 0 || m[i] > m[i - 1]) && (i + 1 == m.len() || m[i] >= m[i + 1]))
        .filter(|&i| {
            let floor = match (base(i, -1), base(i, 1)) {
                (Some(l), Some(r)) => l.max(r),
                (Some(b), None) | (None, Some(b)) => b,
                (None, None) => 0.0,
            };
            m[i] - floor >= PEAK_SHARE * top
        })
        .map(|i| xs[i])
        .collect()
}

/// (worst distance from a bump to its nearest read-out, read-outs far from every bump).
pub fn score(readout: &[f64], bumps: &[f64], span: f64) -> (f64, usize) {
    let error = bumps
        .iter()
        .map(|b| readout.iter().map(|r| (r - b).abs()).fold(span, f64::min))
        .fold(0.0, f64::max);
    let spurious = readout
        .iter()
        .filter(|r| bumps.iter().all(|b| (*r - b).abs() > TOLERANCE))
        .count();
    (error, spurious)
}

/// One run: a setting on a task with a seed.
#[derive(Clone, Debug)]
pub struct Run {
    /// The task's name.
    pub task: String,
    /// Sensation dimensions.
    pub dims: usize,
    /// The setting.
    pub setting: Setting,
    /// The seed.
    pub seed: u64,
    /// `Err` when the setting needs more memory than the cap.
    pub result: std::result::Result<Measured, TooBig>,
}

/// What one run measured.
#[derive(Clone, Debug)]
pub struct Measured {
    /// Samples until the read-out first anticipated every bump, if it did within the budget.
    pub samples_to_anticipate: Option<usize>,
    /// Location error (S units) of the read-out at the end of the budget.
    pub error: f64,
    /// Spurious read-outs at the end.
    pub spurious: usize,
    /// The read-out at the end.
    pub readout: Vec<f64>,
    /// Error at each read-out, every [`EVERY`] samples.
    pub curve: Vec<f64>,
    /// Bytes of learned state.
    pub bytes: usize,
    /// Nanoseconds per update (wall clock, read-outs excluded).
    pub ns_per_update: f64,
}

/// Runs one setting on one task for `budget` samples.
pub fn run_one(task: &Task, setting: &Setting, seed: u64, budget: usize) -> Result<Run> {
    let range = task.sim.range;
    let shift = rand_pcg::Pcg64::seed_from_u64(seed ^ SHIFT_STREAM).random::<f64>();
    let mut learner = match build(setting, task.dims, range, shift) {
        Ok(l) => l,
        Err(too_big) => {
            return Ok(Run {
                task: task.name.clone(),
                dims: task.dims,
                setting: setting.clone(),
                seed,
                result: Err(too_big),
            })
        }
    };
    let samples: Vec<_> = Koala::new(task.sim.clone(), seed)?
        .take(budget + 1)
        .collect();
    // The extra dimensions: uniform noise, from a generator of their own.
    let mut noise = rand_pcg::Pcg64::seed_from_u64(seed ^ NOISE_STREAM);
    let xs: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| {
            let mut x = vec![s.sensation];
            x.extend((1..task.dims).map(|_| noise.random_range(range.0..range.1)));
            x
        })
        .collect();
    let mut probe_rng = rand_pcg::Pcg64::seed_from_u64(PROBE_SEED);
    let probes: Vec<Vec<f64>> = (0..if task.dims > 1 { PROBES } else { 1 })
        .map(|_| {
            (0..task.dims)
                .map(|d| {
                    if d == 0 {
                        0.0
                    } else {
                        probe_rng.random_range(range.0..range.1)
                    }
                })
                .collect()
        })
        .collect();
    let span = range.1 - range.0;
    let actions: Vec<usize> = samples
        .windows(2)
        .map(|w| usize::from(w[1].position > w[0].position))
        .collect();
    let (mut curve, mut first, mut update_ns) = (Vec::new(), None, 0u128);
    let mut t = 0;
    while t < budget {
        // Updates are timed by blocks between read-outs, so the clock's cost is negligible.
        let end = ((t / EVERY + 1) * EVERY).min(budget);
        let start = Instant::now();
        for i in t..end {
            learner.transition(&xs[i], actions[i], samples[i].reward, &xs[i + 1]);
        }
        update_ns += start.elapsed().as_nanos();
        t = end;
        {
            let r = learner.readout(&probes, range);
            let (error, spurious) = score(&r, &task.sim.boxes, span);
            curve.push(error);
            if first.is_none() && error <= TOLERANCE && spurious == 0 {
                first = Some(t);
            }
        }
    }
    let readout = learner.readout(&probes, range);
    let (error, spurious) = score(&readout, &task.sim.boxes, span);
    Ok(Run {
        task: task.name.clone(),
        dims: task.dims,
        setting: setting.clone(),
        seed,
        result: Ok(Measured {
            samples_to_anticipate: first,
            error,
            spurious,
            readout,
            curve,
            bytes: learner.bytes(),
            ns_per_update: update_ns as f64 / budget as f64,
        }),
    })
}

/// The whole comparison's results.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Every run.
    pub runs: Vec<Run>,
    /// Seeds 1..=seeds.
    pub seeds: u64,
    /// Samples per run.
    pub budget: usize,
}

/// Runs every setting on every task for seeds 1..=seeds.
pub fn run(
    seeds: u64,
    budget: usize,
    max_dims: usize,
    quick: bool,
    mut progress: impl FnMut(u64, u64),
) -> Result<Comparison> {
    let (tasks, settings) = (tasks(max_dims), settings(quick));
    let total = (tasks.len() * settings.len()) as u64 * seeds;
    let mut runs = Vec::new();
    for task in &tasks {
        for setting in &settings {
            for seed in 1..=seeds {
                runs.push(run_one(task, setting, seed, budget)?);
                progress(runs.len() as u64, total);
            }
        }
    }
    Ok(Comparison {
        runs,
        seeds,
        budget,
    })
}

/// Aggregates of one (task, setting) over the seeds.
#[derive(Clone, Debug)]
pub struct Summary {
    /// Task name.
    pub task: String,
    /// Dimensions.
    pub dims: usize,
    /// The setting.
    pub setting: Setting,
    /// Seeds whose read-out anticipated every bump within the budget.
    pub anticipated: usize,
    /// Median samples to anticipate, over the seeds that did.
    pub median_samples: Option<usize>,
    /// Mean and max location error at the end.
    pub error: (f64, f64),
    /// Mean spurious read-outs at the end.
    pub spurious: f64,
    /// Bytes of learned state.
    pub bytes: f64,
    /// Median ns per update.
    pub ns: f64,
    /// Not run: the memory it would need.
    pub too_big: Option<TooBig>,
    /// Mean error curve over the seeds.
    pub curve: Vec<f64>,
}

impl Comparison {
    /// Aggregates per (task, setting), in run order.
    pub fn summaries(&self) -> Vec<Summary> {
        let mut out: Vec<Summary> = Vec::new();
        for chunk in self.runs.chunks(self.seeds as usize) {
            let first = &chunk[0];
            let measured: Vec<&Measured> = chunk
                .iter()
                .filter_map(|r| r.result.as_ref().ok())
                .collect();
            let too_big = chunk.iter().find_map(|r| r.result.as_ref().err().cloned());
            let mut samples: Vec<usize> = measured
                .iter()
                .filter_map(|m| m.samples_to_anticipate)
                .collect();
            samples.sort_unstable();
            let errors: Vec<f64> = measured.iter().map(|m| m.error).collect();
            let mut ns: Vec<f64> = measured.iter().map(|m| m.ns_per_update).collect();
            ns.sort_by(f64::total_cmp);
            let n = measured.len().max(1) as f64;
            let len = measured.iter().map(|m| m.curve.len()).max().unwrap_or(0);
            let curve = (0..len)
                .map(|i| {
                    measured
                        .iter()
                        .map(|m| m.curve.get(i).copied().unwrap_or(f64::NAN))
                        .sum::<f64>()
                        / n
                })
                .collect();
            out.push(Summary {
                task: first.task.clone(),
                dims: first.dims,
                setting: first.setting.clone(),
                anticipated: samples.len(),
                median_samples: samples
                    .get(samples.len() / 2)
                    .copied()
                    .filter(|_| !samples.is_empty()),
                error: (
                    errors.iter().sum::<f64>() / n,
                    errors.iter().cloned().fold(0.0, f64::max),
                ),
                spurious: measured.iter().map(|m| m.spurious as f64).sum::<f64>() / n,
                bytes: measured.first().map_or(0.0, |m| m.bytes as f64),
                ns: ns.get(ns.len() / 2).copied().unwrap_or(f64::NAN),
                too_big,
                curve,
            });
        }
        out
    }

    /// One CSV row per run.
    pub fn csv(&self) -> String {
        let mut s = String::from("task,dims,method,setting,seed,samples_to_anticipate,error,spurious,readout,bytes,ns_per_update,needs_bytes\n");
        for r in &self.runs {
            let head = format!(
                "{},{},{},{},{}",
                r.task,
                r.dims,
                r.setting.method(),
                r.setting.describe(),
                r.seed
            );
            match &r.result {
                Ok(m) => {
                    let readout: Vec<String> =
                        m.readout.iter().map(|v| format!("{v:.1}")).collect();
                    let _ = writeln!(
                        s,
                        "{head},{},{:.2},{},{},{},{:.1},",
                        m.samples_to_anticipate
                            .map_or(String::new(), |v| v.to_string()),
                        m.error,
                        m.spurious,
                        readout.join(" "),
                        m.bytes,
                        m.ns_per_update
                    );
                }
                Err(t) => {
                    let _ = writeln!(s, "{head},,,,,,,{:.0}", t.bytes);
                }
            }
        }
        s
    }

    /// The best setting of each method per task: lowest mean error, then most seeds anticipated.
    pub fn best(&self) -> Vec<Summary> {
        let all = self.summaries();
        let mut best: Vec<Summary> = Vec::new();
        for s in all.into_iter().filter(|s| s.too_big.is_none()) {
            match best
                .iter_mut()
                .find(|b| b.task == s.task && b.setting.method() == s.setting.method())
            {
                Some(b) => {
                    if (s.anticipated, -s.error.0) > (b.anticipated, -b.error.0) {
                        *b = s;
                    }
                }
                None => best.push(s),
            }
        }
        best
    }

    /// One table row of a summary.
    fn row(&self, b: &Summary) -> String {
        let head = format!(
            "| {} | {} | {} | {} |",
            b.task,
            b.dims,
            b.setting.method(),
            b.setting.describe()
        );
        match &b.too_big {
            Some(t) => format!(
                "{head} not run ({}): {:.3e} entries, {} | | | | | |",
                t.why,
                t.entries,
                bytes(t.bytes)
            ),
            None => format!(
                "{head} {}/{} | {} | {:.1} / {:.1} | {:.1} | {} | {:.0} |",
                b.anticipated,
                self.seeds,
                b.median_samples.map_or("-".into(), |v| v.to_string()),
                b.error.0,
                b.error.1,
                b.spurious,
                bytes(b.bytes),
                b.ns
            ),
        }
    }

    /// The markdown report: best settings per task, then the full sensitivity table.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Seeds 1–{}, {} samples per run; read-outs every {EVERY} samples; anticipated = every bump within {TOLERANCE} and no spurious read-out.\n",
            self.seeds, self.budget
        );
        let _ = writeln!(s, "### Best setting of each method, per task\n");
        let _ = writeln!(s, "| task | D | method | setting | seeds anticipated | median samples to anticipate | error at end, mean / max | spurious | bytes | ns/update |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for b in self.best() {
            let _ = writeln!(s, "{}", self.row(&b));
        }
        let _ = writeln!(s, "\n### Every setting (sensitivity)\n");
        let _ = writeln!(s, "| task | D | method | setting | seeds anticipated | median samples | error mean / max | spurious | bytes | ns/update |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for b in self.summaries() {
            let _ = writeln!(s, "{}", self.row(&b));
        }
        s
    }
}

/// Bytes in a readable unit.
pub fn bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{b:.0} B")
    }
}

/// The figures: error against samples on each D = 1 task and memory against D.
pub fn charts(c: &Comparison) -> Vec<(String, crate::plot::Chart)> {
    use crate::plot::{Chart, Mark, Series, Stroke, BLUE, GREEN, GREY, ORANGE, RED};
    let colors = [
        BLUE,
        RED,
        GREEN,
        ORANGE,
        GREY,
        plotters::style::RGBColor(148, 103, 189),
    ];
    let methods = [
        "anticipate",
        "td0-reward",
        "td0-value",
        "q-learning",
        "tile-coding",
        "doya",
    ];
    let color = |m: &str| colors[methods.iter().position(|x| *x == m).unwrap_or(0)];
    let best = c.best();
    let mut out = Vec::new();
    for task in ["robot", "corridor-4"] {
        let series: Vec<Series> = best
            .iter()
            .filter(|b| b.task == task)
            .map(|b| Series {
                name: format!("{} ({})", b.setting.method(), b.setting.describe()),
                points: b
                    .curve
                    .iter()
                    .enumerate()
                    .map(|(i, e)| (((i + 1) * EVERY).min(c.budget) as f64, *e))
                    .collect(),
                stroke: if b.setting.method() == "anticipate" {
                    Stroke::Solid
                } else {
                    Stroke::Dashed
                },
                color: color(b.setting.method()),
            })
            .collect();
        out.push((
            format!("error-vs-samples-{task}"),
            Chart {
                title: format!("{task}: location error of each method's read-out (best setting, mean of {} seeds)", c.seeds),
                x_label: "samples".into(),
                y_label: "worst distance from a reward to its read-out".into(),
                x_range: (0.0, c.budget as f64),
                y_range: (0.0, 400.0),
                series,
                marks: vec![Mark { at: TOLERANCE, label: format!("tolerance {TOLERANCE}"), horizontal: true }],
            },
        ));
    }
    // Memory against D: the largest-resolution setting of each method that the grid has.
    let all = c.summaries();
    let mut series = Vec::new();
    for (method, setting) in [
        (
            "anticipate",
            Setting::Anticipate {
                k: 400.0,
                gamma: 0.9,
            },
        ),
        (
            "td0-reward",
            Setting::TdReward {
                bins: 25,
                alpha: 0.5,
            },
        ),
        (
            "q-learning",
            Setting::QLearning {
                bins: 25,
                alpha: 0.5,
            },
        ),
        (
            "tile-coding",
            Setting::Tiles {
                tilings: 8,
                tiles: 10,
            },
        ),
        (
            "doya",
            Setting::Doya {
                centers: 20,
                tau: 2.0,
            },
        ),
    ] {
        let points: Vec<(f64, f64)> = all
            .iter()
            .filter(|s| s.setting == setting && (s.task == "robot" || s.task.starts_with("robot+")))
            .map(|s| {
                (
                    s.dims as f64,
                    s.too_big
                        .as_ref()
                        .map_or(s.bytes, |t| t.bytes)
                        .max(1.0)
                        .log10(),
                )
            })
            .collect();
        if !points.is_empty() {
            series.push(Series {
                name: format!("{method} ({})", setting.describe()),
                points,
                stroke: Stroke::Solid,
                color: color(method),
            });
        }
    }
    let top = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(1.0, f64::max);
    let max_d = all.iter().map(|s| s.dims).max().unwrap_or(1) as f64;
    out.push((
        "memory-vs-dims".into(),
        Chart {
            title: "Learned state against sensation dimensions (robot + D−1 noise dimensions)"
                .into(),
            x_label: "sensation dimensions D".into(),
            y_label: "log10(bytes of learned state)".into(),
            x_range: (0.8, max_d + 0.2),
            y_range: (0.0, top * 1.25),
            series,
            marks: vec![Mark {
                at: (MAX_ENTRIES as f64 * 8.0).log10(),
                label: "cap: not run above".into(),
                horizontal: true,
            }],
        },
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_and_scores() {
        let xs: Vec<f64> = (0..11).map(|i| i as f64 * 50.0).collect();
        let m = [0.0, 0.9, 0.1, 0.0, 0.05, 0.0, 0.0, 0.3, 1.0, 0.2, 0.0];
        assert_eq!(
            peaks(&xs, &m),
            vec![50.0, 400.0],
            "0.05 rises only 0.05 above its bases"
        );
        // A ripple on the shoulder of a bump is not a peak of its own.
        let shoulder = [0.0, 0.5, 0.45, 0.9, 1.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(peaks(&xs, &shoulder), vec![200.0]);
        // Regression: a reward in the last cell of a shifted grid is a peak (its right side,
        // which has no points, does not count).
        assert_eq!(
            peaks(
                &xs,
                &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.8]
            ),
            vec![50.0, 500.0]
        );
        assert_eq!(peaks(&xs, &[0.0; 11]), Vec::<f64>::new());
        assert_eq!(score(&[50.0, 400.0], &[60.0, 410.0], 500.0), (10.0, 0));
        assert_eq!(score(&[50.0, 250.0], &[60.0, 410.0], 500.0), (160.0, 1));
        assert_eq!(score(&[], &[60.0], 500.0), (500.0, 0));
    }
}
