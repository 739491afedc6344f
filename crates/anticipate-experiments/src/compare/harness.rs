//! The harness: every setting on every task and seed, on the same seeded streams, and the
//! aggregates over the seeds.

use super::learner::{build, TooBig, View};
use super::readout::{score, Found};
use super::task::Target;
use super::{settings, tasks, Setting, Task, EVERY, MAX_BUDGET};
use crate::error::{Error, Result};
use anticipate_sim::{Arena, Koala};
use anticipate_stream::scales::measured;
use rand::{Rng, SeedableRng};
use std::time::Instant;

/// Seeds of the generators beside the robot's own: the noise dimensions, the shift of each
/// representation, and the probe points (the same for every run).
const NOISE_STREAM: u64 = 0x0D15_C0DE;
const SHIFT_STREAM: u64 = 0x5E1F_0FF5;
const PROBE_SEED: u64 = 0x0090_BE55;
/// Read-outs of maps average over this many fixed points of the extra dimensions.
const PROBES: usize = 8;

/// What to compare: checked by [`Options::new`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    seeds: u64,
    budget: usize,
    max_dims: usize,
    quick: bool,
}

impl Options {
    /// Seeds `1..=seeds` (at least 1) of every task and setting, `budget` samples per run
    /// (at least [`EVERY`]; the arena's runs take [`super::task::ARENA_BUDGET_FACTOR`] times
    /// more), tasks up to `max_dims` sensation dimensions (1 to 8); one
    /// setting per method if `quick`.
    /// Seeds 1..=`seeds`, `budget` samples per corridor run (from [`EVERY`] to
    /// [`MAX_BUDGET`]), sensations of 1..=`max_dims` (at most 8) components.
    pub fn new(seeds: u64, budget: usize, max_dims: usize, quick: bool) -> Result<Options> {
        let bad = |name, value: String, expected: String| {
            Err(Error::InvalidOption {
                name,
                value,
                expected,
            })
        };
        if seeds == 0 {
            return bad("seeds", "0".into(), "at least 1".into());
        }
        // Each run draws its samples before learning them (the arena's 5 × budget, of up to
        // 8 components): bounded so that memory is. 2^64 − 1 had panicked, 10^18 had filled
        // memory (a cold test).
        if !(EVERY..=MAX_BUDGET).contains(&budget) {
            return bad(
                "budget",
                budget.to_string(),
                format!("from {EVERY} to {MAX_BUDGET}"),
            );
        }
        if !(1..=8).contains(&max_dims) {
            return bad("max_dims", max_dims.to_string(), "1 to 8".into());
        }
        Ok(Options {
            seeds,
            budget,
            max_dims,
            quick,
        })
    }
}

/// One run: a setting on a task with a seed.
#[derive(Clone, Debug)]
pub struct Run {
    /// The task.
    pub task: Task,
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
    pub readout: Vec<Found>,
    /// Error at each read-out, every [`Task::every`] samples.
    pub curve: Vec<f64>,
    /// Bytes of learned state.
    pub bytes: usize,
    /// Nanoseconds per update (wall clock, read-outs excluded).
    pub ns_per_update: f64,
    /// How close the robot came to the bump it came least close to (true positions): the
    /// walk's chance to present every bump.
    pub closest_pass: f64,
}

/// The samples a run learns from, the same for every setting: sensations (informative,
/// then noise), the actions between them, the rewards, the true bumps.
#[derive(Clone, Debug)]
pub struct Stream {
    /// Sensations, `budget + 1` of them.
    pub xs: Vec<Vec<f64>>,
    /// The action from each sensation to the next.
    pub actions: Vec<usize>,
    /// The reward received at each sensation.
    pub rewards: Vec<f64>,
    /// The true rewards and punishments.
    pub targets: Vec<Target>,
    /// The sensations' range (every dimension).
    pub range: (f64, f64),
    /// See [`Measured::closest_pass`].
    pub closest_pass: f64,
}

/// The stream of a task and seed, `samples + 1` long.
pub fn stream(task: &Task, seed: u64, samples: usize) -> Result<Stream> {
    let targets = task.targets(seed);
    let (informative, range, rewards, positions): (Vec<Vec<f64>>, _, Vec<f64>, Vec<Vec<f64>>) =
        if task.is_arena() {
            let params = task.arena(seed);
            let range = (0.0, params.size);
            let samples: Vec<_> = Arena::new(params, seed)?.take(samples + 1).collect();
            (
                samples.iter().map(|s| s.sensation.clone()).collect(),
                range,
                samples.iter().map(|s| s.reward).collect(),
                samples.iter().map(|s| s.position.to_vec()).collect(),
            )
        } else {
            let sim = task.sim(seed);
            let range = sim.range;
            let samples: Vec<_> = Koala::new(sim, seed)?.take(samples + 1).collect();
            (
                samples.iter().map(|s| vec![s.sensation]).collect(),
                range,
                samples.iter().map(|s| s.reward).collect(),
                samples.iter().map(|s| vec![s.position]).collect(),
            )
        };
    // The extra dimensions: uniform noise, from a generator of their own.
    let mut noise = rand_pcg::Pcg64::seed_from_u64(seed ^ NOISE_STREAM);
    let xs = informative
        .into_iter()
        .map(|mut x| {
            x.extend((0..task.noise()).map(|_| noise.random_range(range.0..range.1)));
            x
        })
        .collect();
    let actions = positions
        .windows(2)
        .map(|w| match (w[0].as_slice(), w[1].as_slice()) {
            ([a], [b]) => usize::from(b > a),
            // East, north, west, south: the step's larger component.
            ([ax, ay], [bx, by]) => {
                let (dx, dy) = (bx - ax, by - ay);
                if dx.abs() >= dy.abs() {
                    if dx >= 0.0 {
                        0
                    } else {
                        2
                    }
                } else if dy >= 0.0 {
                    1
                } else {
                    3
                }
            }
            _ => unreachable!("positions are 1-D or 2-D"),
        })
        .collect();
    let closest_pass = targets
        .iter()
        .map(|t| {
            positions
                .iter()
                .map(|p| {
                    p.iter()
                        .zip(&t.at)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    Ok(Stream {
        xs,
        actions,
        rewards,
        targets,
        range,
        closest_pass,
    })
}

/// The spreads a scale-free learner is built with, over the whole stream, as `anticipate
/// learn --scale-free` measures them: the reward's ([`Spread`]: max − median), then each
/// dimension's range (a spread of 0 taken as 1, as `learn` does).
fn spreads(s: &Stream) -> (f64, Vec<f64>) {
    measured(&s.xs, &s.rewards)
}

/// Runs one setting on one task for `budget` samples ([`Task::budget`] of it: more in the
/// arena).
pub fn run_one(task: &Task, setting: &Setting, seed: u64, budget: usize) -> Result<Run> {
    let budget = task.budget(budget);
    let s = stream(task, seed, budget)?;
    let (dims, range) = (task.dims(), s.range);
    let shift = rand_pcg::Pcg64::seed_from_u64(seed ^ SHIFT_STREAM).random::<f64>();
    let spreads = spreads(&s);
    let mut learner = match build(setting, dims, range, shift, task.actions(), &spreads)? {
        Ok(l) => l,
        Err(too_big) => {
            return Ok(Run {
                task: *task,
                setting: setting.clone(),
                seed,
                result: Err(too_big),
            })
        }
    };
    let mut probe_rng = rand_pcg::Pcg64::seed_from_u64(PROBE_SEED);
    let informative = task.informative();
    let probes: Vec<Vec<f64>> = (0..if task.noise() > 0 { PROBES } else { 1 })
        .map(|_| {
            (0..dims)
                .map(|d| {
                    if d < informative {
                        0.0
                    } else {
                        probe_rng.random_range(range.0..range.1)
                    }
                })
                .collect()
        })
        .collect();
    let view = View {
        probes: &probes,
        range,
        informative,
    };
    let (span, tolerance, every) = (range.1 - range.0, task.tolerance(), task.every());
    let span = span * (informative as f64).sqrt();
    let (mut curve, mut first, mut update_ns) = (Vec::new(), None, 0u128);
    let mut t = 0;
    while t < budget {
        // Updates are timed by blocks between read-outs, so the clock's cost is negligible.
        let end = ((t / every + 1) * every).min(budget);
        let start = Instant::now();
        for i in t..end {
            learner.transition(&s.xs[i], s.actions[i], s.rewards[i], &s.xs[i + 1]);
        }
        update_ns += start.elapsed().as_nanos();
        t = end;
        let r = learner.readout(&view);
        let (error, spurious) = score(&r, &s.targets, tolerance, span);
        curve.push(error);
        if first.is_none() && error <= tolerance && spurious == 0 {
            first = Some(t);
        }
    }
    let readout = learner.readout(&view);
    let (error, spurious) = score(&readout, &s.targets, tolerance, span);
    Ok(Run {
        task: *task,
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
            closest_pass: s.closest_pass,
        }),
    })
}

/// The whole comparison's results: the report, which [`Comparison::write`] writes.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Every run.
    pub runs: Vec<Run>,
    /// Seeds 1..=seeds.
    pub seeds: u64,
    /// Samples per run.
    pub budget: usize,
}

/// Runs every setting on every task for the seeds; `progress` is told the runs done and
/// their total.
pub fn run(options: &Options, mut progress: impl FnMut(u64, u64)) -> Result<Comparison> {
    let (tasks, settings) = (tasks(options.max_dims), settings(options.quick));
    let total = (tasks.len() * settings.len()) as u64 * options.seeds;
    let mut runs = Vec::new();
    for task in &tasks {
        for setting in &settings {
            for seed in 1..=options.seeds {
                runs.push(run_one(task, setting, seed, options.budget)?);
                progress(runs.len() as u64, total);
            }
        }
    }
    Ok(Comparison {
        runs,
        seeds: options.seeds,
        budget: options.budget,
    })
}

/// Aggregates of one (task, setting) over the seeds.
#[derive(Clone, Debug)]
pub struct Summary {
    /// The task.
    pub task: Task,
    /// The setting.
    pub setting: Setting,
    /// Seeds whose read-out anticipated every bump within the budget.
    pub anticipated: usize,
    /// Seeds whose read-out at the end of the budget had every bump within the tolerance
    /// and no spurious read-out (a seed can anticipate once and lose it later).
    pub at_end: usize,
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

impl Summary {
    /// Aggregates the runs of one (task, setting).
    fn of(task: Task, setting: Setting, runs: &[&Run]) -> Summary {
        let measured: Vec<&Measured> = runs.iter().filter_map(|r| r.result.as_ref().ok()).collect();
        let too_big = runs.iter().find_map(|r| r.result.as_ref().err().cloned());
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
        Summary {
            task,
            setting,
            anticipated: samples.len(),
            at_end: measured
                .iter()
                .filter(|m| m.error <= task.tolerance() && m.spurious == 0)
                .count(),
            median_samples: samples.get(samples.len() / 2).copied(),
            error: (
                errors.iter().sum::<f64>() / n,
                errors.iter().cloned().fold(0.0, f64::max),
            ),
            spurious: measured.iter().map(|m| m.spurious as f64).sum::<f64>() / n,
            bytes: measured.first().map_or(0.0, |m| m.bytes as f64),
            ns: ns.get(ns.len() / 2).copied().unwrap_or(f64::NAN),
            too_big,
            curve,
        }
    }
}

impl Comparison {
    /// Aggregates per (task, setting), in the order each pair first appears in the runs.
    pub fn summaries(&self) -> Vec<Summary> {
        let mut groups: Vec<(Task, &Setting, Vec<&Run>)> = Vec::new();
        for r in &self.runs {
            match groups
                .iter_mut()
                .find(|(task, setting, _)| *task == r.task && **setting == r.setting)
            {
                Some((_, _, runs)) => runs.push(r),
                None => groups.push((r.task, &r.setting, vec![r])),
            }
        }
        groups
            .into_iter()
            .map(|(task, setting, runs)| Summary::of(task, setting.clone(), &runs))
            .collect()
    }

    /// The best setting of each method per task: most seeds anticipated, then lowest mean
    /// error.
    pub fn best(&self) -> Vec<Summary> {
        let mut best: Vec<Summary> = Vec::new();
        for s in self.summaries().into_iter().filter(|s| s.too_big.is_none()) {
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
}
