//! The paper's robot experiment (section 3): run it, measure it, write its files.
//!
//! An [`Experiment`] runs the robot with one learner per forgetting rule, all on the same
//! samples, in one pass: each step updates every learner, feeds its measures (kept as
//! running values, so memory does not grow with the run's length) and, when writing into a
//! [`Folder`], appends one row to `trace.csv`. The figures keep every
//! [`plot::stride`]-th step, which is what they would draw anyway.
//!
//! [`Experiment::run_many`] and [`Experiment::run_many_into`] also run the many-rewards
//! learner ([`anticipate::ManyRewards`], the paper's Fig. 12) on the same samples: the
//! outcome's [`Outcome::anticipated`] holds its entries at the end and the life of each
//! (when it appeared, each confirmation), which `fig12` draws. Without it every output is
//! the same as before, byte for byte.
//!
//! ```
//! use anticipate::Params;
//! use anticipate_experiments::koala::{Experiment, Folder};
//! use anticipate_sim::KoalaParams;
//!
//! let experiment = Experiment {
//!     sim: KoalaParams::default(),
//!     seed: 1,
//!     steps: 1000,
//!     learners: vec![Params::new()],
//! };
//! let dir = tempfile::tempdir().unwrap();
//! let folder = Folder::prepare(dir.path(), &experiment, false)?;
//! assert!(folder.removed.is_empty() && folder.overwritten.is_empty());
//! let outcome = experiment.run_into(&folder, |_| {})?;
//! let trace = std::fs::read_to_string(dir.path().join("trace.csv")).unwrap();
//! assert_eq!(trace.lines().count(), 1 + 1000, "a header, then one row per step");
//! assert!(trace.starts_with("t,sweep,position,S,r,discount_desired,"));
//! print!("{}", outcome.table());
//! # Ok::<(), anticipate_experiments::Error>(())
//! ```

use crate::anticipated::{self, Anticipated, Many, Runner, Truth};
use crate::error::{Error, Result};
use crate::plot::{self, Chart, Mark, Series, Stroke, BLUE, GREEN, GREY, ORANGE, RED};
use crate::table::{CsvFile, Staged};
use crate::values::{rule_name, Values};
use anticipate::{Anticipator, Forgetting, Kind, Params};
use anticipate_sim::{Koala, KoalaParams, Sample};
use anticipate_stream::input::short;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One experiment: the simulated robot, its seed and length, the learner's parameters.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// The robot.
    pub sim: KoalaParams,
    /// The seed of the robot's noise.
    pub seed: u64,
    /// Steps to run.
    pub steps: usize,
    /// The learners to run, each on the same samples; they differ by their forgetting
    /// rule, which names them in the outputs (`fig10-discount.png`, `power_desired`).
    pub learners: Vec<Params>,
}

/// The six learned sensations at one step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Learned {
    /// S̄^{k,γ}.
    pub desired: f64,
    /// S̄^{−k,γ}.
    pub avoided: f64,
    /// Ŝ^{k,γ,l}.
    pub desired_max: f64,
    /// Ŝ^{k,γ,−l}.
    pub desired_min: f64,
    /// Ŝ^{−k,γ,l}.
    pub avoided_max: f64,
    /// Ŝ^{−k,γ,−l}.
    pub avoided_min: f64,
}

impl Learned {
    fn of(a: &Anticipator<f64, [f64; 1]>) -> Learned {
        let [desired, avoided, desired_max, desired_min, avoided_max, avoided_min] =
            a.outputs().map(|v| v[0]);
        Learned {
            desired,
            avoided,
            desired_max,
            desired_min,
            avoided_max,
            avoided_min,
        }
    }

    /// The six values in the order of [`anticipate::OUTPUTS`].
    pub fn values(&self) -> [f64; 6] {
        [
            self.desired,
            self.avoided,
            self.desired_max,
            self.desired_min,
            self.avoided_max,
            self.avoided_min,
        ]
    }
}

/// What is measured of one rule's run (all distances in S units).
#[derive(Clone, Debug, Serialize)]
pub struct Checks {
    /// max(|desired_min − lowest box|, |desired_max − highest box|) at the end.
    pub desired_extremes_error: f64,
    /// The box the robot reached first.
    pub first_box: f64,
    /// |extreme on the first box's side − first box| at the end (desired_min if the first
    /// box is the lowest, desired_max if the highest).
    pub first_box_extreme_error: f64,
    /// Complete passes after the first, checked below.
    pub sweeps_checked: usize,
    /// Of those, the passes in which the desired sensation came within 25 of every box (at
    /// the paper's sweep of 500: [`within`]).
    pub sweeps_near_every_box: usize,
    /// The worst pass: max over passes of max over boxes of the closest approach.
    pub worst_sweep_distance: f64,
    /// Every extreme stayed within the range its mean had covered so far, at every step.
    pub extremes_within_mean_range: bool,
    /// The first pass from which both desired extremes stay within 15 of their boxes (at
    /// the paper's sweep of 500: [`within`]) to the end (0 = from the very first pass); `None` if they never settle there.
    pub desired_extremes_settled_pass: Option<u64>,
    /// Share of the first quarter of the run the avoided sensation spent between the
    /// outer boxes (more than one width inside them).
    pub avoided_between_share_first_quarter: f64,
    /// The same share over the last quarter.
    pub avoided_between_share_last_quarter: f64,
    /// Share of the first quarter it spent behind the outer boxes (more than one width out).
    pub avoided_behind_share_first_quarter: f64,
    /// The same share over the last quarter.
    pub avoided_behind_share_last_quarter: f64,
    /// The avoided extremes (min, max) at the end of the first complete pass.
    pub avoided_extremes_after_first_pass: Option<(f64, f64)>,
}

/// How close, in S units at the paper's sweep of 500, a desired extreme must be to its box
/// to count as learned ([`within`] scales it to another `--range`).
pub const LEARNED: f64 = 15.0;

/// The sweep (far − near, S units) at which [`LEARNED`] and [`VISIT`] hold as they are:
/// the paper's "about 0–500" (Figs. 9–10).
pub const PAPER_SWEEP: f64 = 500.0;

/// `tolerance` (S units at [`PAPER_SWEEP`]) for a sweep of `range`, in proportion to it. A
/// cold test found fixed tolerances passing every check of a sweep of 0–5, where 25 units
/// is five times the whole range.
pub fn within(tolerance: f64, range: (f64, f64)) -> f64 {
    tolerance * (range.1 - range.0) / PAPER_SWEEP
}

/// One learner's run: its checks, where it ended, and the steps its figures draw.
#[derive(Clone, Debug)]
pub struct RuleRun {
    /// The learner's parameters.
    pub params: Params,
    /// What was measured.
    pub checks: Checks,
    /// The learned sensations at the end ([`RuleRun::last`]).
    end: Learned,
    /// The learned sensations at every [`Outcome::stride`]-th step, from step 0.
    pub drawn: Vec<Learned>,
}

impl RuleRun {
    /// Its name in the outputs: the forgetting rule's.
    pub fn name(&self) -> &'static str {
        rule_name(&self.params)
    }

    /// The learned sensations at the end.
    pub fn last(&self) -> Learned {
        self.end
    }
}

/// A whole experiment's results.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// What was run.
    pub experiment: Experiment,
    /// One per rule, in the order asked.
    pub runs: Vec<RuleRun>,
    /// The figures draw every `stride`-th step ([`plot::stride`] of the steps).
    pub stride: usize,
    /// The robot's samples at those steps.
    pub drawn: Vec<Sample>,
    /// The lowest and highest reward of the whole run.
    pub rewards: (f64, f64),
    /// What the many-rewards learner anticipated, if it ran ([`Experiment::run_many`]).
    pub anticipated: Option<Anticipated>,
}

/// How close, in S units at [`PAPER_SWEEP`], the desired sensation must come to a box
/// within a pass to count as visiting it (issue 3's criterion; [`within`] scales it).
pub const VISIT: f64 = 25.0;

/// The files `koala` writes, the figures with each of these extensions.
const FIGURE_EXTENSIONS: [&str; 2] = ["png", "svg"];
const TRACE: &str = "trace.csv";
const SUMMARY: &str = "summary.json";

/// A folder made ready for one experiment's files: created if need be; the files of a
/// koala run there that this one will not write are removed once this one's are named
/// (another run's figures would sit beside this one's otherwise).
#[derive(Clone, Debug)]
pub struct Folder {
    dir: PathBuf,
    plots: bool,
    /// Files of an earlier run that this one does not write: removed once this run's files
    /// are named (before, they were removed before the run, and a run that failed had
    /// lost them: a cold test).
    pub removed: Vec<PathBuf>,
    /// Files of an earlier run that this one will overwrite.
    pub overwritten: Vec<PathBuf>,
}

/// The names of the files an experiment with learners of these rules writes (`fig12` with
/// the many-rewards learner).
fn file_names(
    rules: impl IntoIterator<Item = &'static str>,
    plots: bool,
    many: bool,
) -> Vec<String> {
    let mut names = vec![TRACE.to_string(), SUMMARY.to_string()];
    if plots {
        let mut stems = vec!["fig9".to_string()];
        for rule in rules {
            stems.push(format!("fig10-{rule}"));
            stems.push(format!("fig11-{rule}"));
        }
        if many {
            stems.push("fig12".to_string());
        }
        for stem in stems {
            names.extend(FIGURE_EXTENSIONS.iter().map(|e| format!("{stem}.{e}")));
        }
    }
    names
}

impl Folder {
    /// Makes `dir` ready for `experiment`'s files (figures only with `plots`): creates it,
    /// removes the files of koala's own kind that this run would not write, and lists the
    /// ones it will overwrite. No other file is touched.
    pub fn prepare(dir: &Path, experiment: &Experiment, plots: bool) -> Result<Folder> {
        Folder::prepare_with(dir, experiment, plots, false)
    }

    /// As [`Folder::prepare`], for a run with the many-rewards learner
    /// ([`Experiment::run_many_into`]), which also writes `fig12`.
    pub fn prepare_many(dir: &Path, experiment: &Experiment, plots: bool) -> Result<Folder> {
        Folder::prepare_with(dir, experiment, plots, true)
    }

    fn prepare_with(
        dir: &Path,
        experiment: &Experiment,
        plots: bool,
        many: bool,
    ) -> Result<Folder> {
        std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
        // Every rule's name (γ does not matter to it).
        let every_rule = [
            Forgetting::Power { gamma: 1.0 },
            Forgetting::Discount { gamma: 1.0 },
        ]
        .map(Forgetting::name);
        let ours = file_names(experiment.learners.iter().map(rule_name), plots, many);
        // Before anything is removed or run.
        crate::table::check_outputs(dir, &ours)?;
        let (mut removed, mut overwritten) = (Vec::new(), Vec::new());
        for name in file_names(every_rule, true, true) {
            let path = dir.join(&name);
            if !path.is_file() {
                continue;
            }
            if ours.contains(&name) {
                overwritten.push(path);
            } else {
                removed.push(path);
            }
        }
        Ok(Folder {
            dir: dir.to_path_buf(),
            plots,
            removed,
            overwritten,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

/// The measures of one rule's run, kept as running values over the steps.
struct Measures<'a> {
    sim: &'a KoalaParams,
    outer: (f64, f64),
    steps: usize,
    quarter: usize,
    first_box: Option<f64>,
    /// The pass under way and the closest approach to each box in it.
    pass: u64,
    closest: Vec<f64>,
    checked: usize,
    near: usize,
    worst: f64,
    /// Lowest and highest desired and avoided means so far.
    desired_range: (f64, f64),
    avoided_range: (f64, f64),
    within: bool,
    between_head: usize,
    between_tail: usize,
    behind_head: usize,
    behind_tail: usize,
    /// The pass of the step after the last one at which the desired extremes were not
    /// learned; `pending` while that step has not come yet.
    settled: Option<u64>,
    pending: bool,
    previous: Option<Learned>,
    first_pass_end: Option<(f64, f64)>,
    /// The reward boxes: the paper's checks are about rewards (a punishment box is not
    /// one the desired sensation should reach).
    rewards: Vec<f64>,
}

impl<'a> Measures<'a> {
    fn new(sim: &'a KoalaParams, steps: usize) -> Measures<'a> {
        Measures {
            sim,
            outer: sim.outer_rewards(),
            rewards: sim.reward_boxes(),
            steps,
            quarter: steps.div_ceil(4),
            first_box: None,
            pass: 0,
            closest: vec![f64::INFINITY; sim.reward_boxes().len()],
            checked: 0,
            near: 0,
            worst: 0.0,
            desired_range: (f64::INFINITY, f64::NEG_INFINITY),
            avoided_range: (f64::INFINITY, f64::NEG_INFINITY),
            within: true,
            between_head: 0,
            between_tail: 0,
            behind_head: 0,
            behind_tail: 0,
            settled: Some(0),
            pending: false,
            previous: None,
            first_pass_end: None,
        }
    }

    /// Step `i`: the robot's sample and what the learner knows after it.
    fn push(&mut self, i: usize, s: &Sample, l: &Learned) {
        let sim = self.sim;
        let (lo, hi) = self.outer;
        if self.first_box.is_none() {
            self.first_box = self
                .rewards
                .iter()
                .cloned()
                .find(|b| (s.position - b).abs() <= sim.width);
        }
        // Passes 1.. that are complete: the pass under way at the end is not counted.
        while s.sweep > self.pass {
            if self.pass >= 1 {
                let far = self.closest.iter().cloned().fold(0.0, f64::max);
                self.checked += 1;
                if far <= within(VISIT, sim.range) {
                    self.near += 1;
                }
                self.worst = self.worst.max(far);
            }
            self.pass += 1;
            self.closest.fill(f64::INFINITY);
        }
        for (c, b) in self.closest.iter_mut().zip(&self.rewards) {
            *c = c.min((l.desired - b).abs());
        }
        let (dlo, dhi) = &mut self.desired_range;
        *dlo = dlo.min(l.desired);
        *dhi = dhi.max(l.desired);
        let (alo, ahi) = &mut self.avoided_range;
        *alo = alo.min(l.avoided);
        *ahi = ahi.max(l.avoided);
        let inside = |v: f64, (a, b): (f64, f64)| v >= a && v <= b;
        self.within &=
            inside(l.desired_max, self.desired_range) && inside(l.desired_min, self.desired_range);
        self.within &=
            inside(l.avoided_max, self.avoided_range) && inside(l.avoided_min, self.avoided_range);
        let w = sim.width;
        let between = l.avoided > lo + w && l.avoided < hi - w;
        let behind = l.avoided < lo - w || l.avoided > hi + w;
        let (head, tail) = (i < self.quarter, i >= self.steps - self.quarter);
        self.between_head += usize::from(head && between);
        self.between_tail += usize::from(tail && between);
        self.behind_head += usize::from(head && behind);
        self.behind_tail += usize::from(tail && behind);
        if self.pending {
            self.settled = Some(s.sweep);
            self.pending = false;
        }
        let tolerance = within(LEARNED, sim.range);
        let learned =
            (l.desired_min - lo).abs() <= tolerance && (l.desired_max - hi).abs() <= tolerance;
        if !learned {
            self.settled = None;
            self.pending = true;
        }
        if s.sweep == 2 && self.first_pass_end.is_none() {
            self.first_pass_end = self.previous.map(|p| (p.avoided_min, p.avoided_max));
        }
        self.previous = Some(*l);
    }

    fn finish(self) -> Checks {
        let (lo, hi) = self.outer;
        let end = self.previous.expect("an experiment has at least one step");
        let first_box = self.first_box.unwrap_or(f64::NAN);
        let first_box_extreme_error = if first_box == lo {
            (end.desired_min - lo).abs()
        } else if first_box == hi {
            (end.desired_max - hi).abs()
        } else {
            f64::NAN
        };
        let share = |count: usize| count as f64 / self.quarter.max(1) as f64;
        Checks {
            desired_extremes_error: (end.desired_min - lo)
                .abs()
                .max((end.desired_max - hi).abs()),
            first_box,
            first_box_extreme_error,
            sweeps_checked: self.checked,
            sweeps_near_every_box: self.near,
            worst_sweep_distance: if self.checked == 0 {
                f64::NAN
            } else {
                self.worst
            },
            extremes_within_mean_range: self.within,
            desired_extremes_settled_pass: self.settled,
            avoided_between_share_first_quarter: share(self.between_head),
            avoided_between_share_last_quarter: share(self.between_tail),
            avoided_behind_share_first_quarter: share(self.behind_head),
            avoided_behind_share_last_quarter: share(self.behind_tail),
            avoided_extremes_after_first_pass: self.first_pass_end,
        }
    }
}

impl Experiment {
    /// Checks what the learners and the robot do not check themselves.
    fn validate(&self) -> Result<()> {
        if self.steps == 0 {
            return Err(Error::InvalidOption {
                name: "steps",
                value: "0".into(),
                expected: "at least 1 step".into(),
            });
        }
        Ok(())
    }

    /// Runs it, writing no file; `progress` is told, now and then, the steps done over all
    /// rules (out of `steps × rules`).
    pub fn run(&self, progress: impl FnMut(usize)) -> Result<Outcome> {
        self.run_with(None, None, progress)
    }

    /// Runs it with the many-rewards learner `many` beside the paper's learners, on the
    /// same samples, writing no file ([`Outcome::anticipated`] holds what it found).
    pub fn run_many(&self, many: &Many, progress: impl FnMut(usize)) -> Result<Outcome> {
        self.run_with(None, Some(many), progress)
    }

    /// Runs it into `folder`: `trace.csv` is written as the run goes (one row per step:
    /// the robot's sample, then each learner's six sensations, named `<rule>_<output>`),
    /// then `summary.json` (seed, steps, parameters, the measures) and, if the folder was
    /// prepared with plots, the figures.
    pub fn run_into(&self, folder: &Folder, progress: impl FnMut(usize)) -> Result<Outcome> {
        self.write_into(folder, None, progress)
    }

    /// As [`Experiment::run_into`], with the many-rewards learner `many` beside the paper's:
    /// `trace.csv` gains a last column `anticipated` (its number of entries after each
    /// step), `summary.json` an object `anticipated`, and the figures `fig12`. The folder
    /// should be prepared by [`Folder::prepare_many`].
    pub fn run_many_into(
        &self,
        folder: &Folder,
        many: &Many,
        progress: impl FnMut(usize),
    ) -> Result<Outcome> {
        self.write_into(folder, Some(many), progress)
    }

    fn write_into(
        &self,
        folder: &Folder,
        many: Option<&Many>,
        progress: impl FnMut(usize),
    ) -> Result<Outcome> {
        let mut header: Vec<String> = ["t", "sweep", "position", "S", "r"]
            .map(String::from)
            .to_vec();
        for p in &self.learners {
            for col in anticipate::OUTPUTS {
                header.push(format!("{}_{col}", rule_name(p)));
            }
        }
        if many.is_some() {
            header.push("anticipated".into());
        }
        let mut trace = CsvFile::create(&folder.dir.join(TRACE), &header)?;
        let outcome = self.run_with(Some(&mut trace), many, progress)?;
        // Every file is named once all are written: a run stopped while writing them leaves
        // the folder's earlier run, not a mix of two.
        let mut staged = Staged::default();
        trace.stage(&mut staged)?;
        let summary = serde_json::to_string_pretty(&outcome.summary())
            .expect("a JSON value always serializes");
        staged.text(&folder.dir.join(SUMMARY), &(summary + "\n"))?;
        if folder.plots {
            outcome.fig9().stage(&folder.dir, "fig9", &mut staged)?;
            for run in &outcome.runs {
                outcome.fig10(run).stage(
                    &folder.dir,
                    &format!("fig10-{}", run.name()),
                    &mut staged,
                )?;
                outcome.fig11(run).stage(
                    &folder.dir,
                    &format!("fig11-{}", run.name()),
                    &mut staged,
                )?;
            }
            if let Some(a) = &outcome.anticipated {
                outcome.fig12(a).stage(&folder.dir, "fig12", &mut staged)?;
            }
        }
        staged.commit()?;
        for path in &folder.removed {
            std::fs::remove_file(path).map_err(Error::io(path))?;
        }
        Ok(outcome)
    }

    fn run_with(
        &self,
        mut trace: Option<&mut CsvFile>,
        many: Option<&Many>,
        mut progress: impl FnMut(usize),
    ) -> Result<Outcome> {
        self.validate()?;
        let mut runner = many.map(|m| Runner::new(*m, 1)).transpose()?;
        let robot = Koala::new(self.sim.clone(), self.seed)?;
        let mut learners = self
            .learners
            .iter()
            .map(|p| p.build::<f64, _>([0.0]))
            .collect::<Result<Vec<_>, _>>()?;
        let n = learners.len();
        let stride = plot::stride(self.steps);
        let mut measures: Vec<Measures> = (0..n)
            .map(|_| Measures::new(&self.sim, self.steps))
            .collect();
        let mut drawn_learned = vec![Vec::new(); n];
        let mut drawn = Vec::new();
        let mut rewards = (f64::INFINITY, f64::NEG_INFINITY);
        for (i, s) in robot.take(self.steps).enumerate() {
            rewards = (rewards.0.min(s.reward), rewards.1.max(s.reward));
            let draw = i % stride == 0;
            if draw {
                drawn.push(s);
            }
            if let Some(t) = trace.as_deref_mut() {
                t.field(s.t)?;
                t.field(s.sweep)?;
                t.field(s.position)?;
                t.field(s.sensation)?;
                t.field(s.reward)?;
            }
            for r in 0..n {
                learners[r].update(&[s.sensation], s.reward)?;
                let l = Learned::of(&learners[r]);
                measures[r].push(i, &s, &l);
                if draw {
                    drawn_learned[r].push(l);
                }
                if let Some(t) = trace.as_deref_mut() {
                    for v in l.values() {
                        t.field(v)?;
                    }
                }
            }
            if let Some(m) = runner.as_mut() {
                m.update(i, &[s.sensation], s.reward)?;
                if let Some(t) = trace.as_deref_mut() {
                    t.field(m.len())?;
                }
            }
            if let Some(t) = trace.as_deref_mut() {
                t.end_record()?;
            }
            if i % 4096 == 0 {
                progress(i * n);
            }
        }
        progress(n * self.steps);
        let runs = self
            .learners
            .iter()
            .zip(measures)
            .zip(drawn_learned)
            .map(|((&params, m), drawn)| RuleRun {
                params,
                end: m.previous.expect("an experiment has at least one step"),
                checks: m.finish(),
                drawn,
            })
            .collect();
        Ok(Outcome {
            experiment: self.clone(),
            runs,
            stride,
            drawn,
            rewards,
            anticipated: runner.map(Runner::finish),
        })
    }
}

/// One learned sensation of a run over time, as a chart series.
fn trace_series(
    outcome: &Outcome,
    run: &RuleRun,
    name: String,
    f: fn(&Learned) -> f64,
    stroke: Stroke,
    color: plotters::style::RGBColor,
) -> Series {
    Series {
        name,
        points: run
            .drawn
            .iter()
            .enumerate()
            .map(|(j, l)| ((j * outcome.stride) as f64, f(l)))
            .collect(),
        stroke,
        color,
    }
}

impl Outcome {
    /// k, γ, l of the first learner: the experiment's parameters in its headers.
    fn kgl(&self) -> (f64, f64, f64) {
        let v = Values::of(&self.runs.first().map_or_else(Params::new, |r| r.params));
        (v.k, v.gamma, v.l)
    }

    /// The summary written to summary.json.
    pub fn summary(&self) -> serde_json::Value {
        let e = &self.experiment;
        let (k, gamma, l) = self.kgl();
        let mut rules = serde_json::Map::new();
        for run in &self.runs {
            let end = run.last();
            rules.insert(
                run.name().into(),
                serde_json::json!({
                    "desired_max": end.desired_max,
                    "desired_min": end.desired_min,
                    "avoided_max": end.avoided_max,
                    "avoided_min": end.avoided_min,
                    "desired": end.desired,
                    "avoided": end.avoided,
                    "checks": run.checks,
                }),
            );
        }
        let mut summary = serde_json::json!({
            "seed": e.seed,
            "steps": e.steps,
            "parameters": { "k": k, "gamma": gamma, "l": l },
            "boxes": e.sim.boxes,
            "simulator": {
                "peak": e.sim.peak,
                "width": e.sim.width,
                "behind": e.sim.behind,
                "range": [e.sim.range.0, e.sim.range.1],
                "steps_per_sweep": e.sim.steps_per_sweep,
                "start": e.sim.start,
                "heading": format!("{:?}", e.sim.heading).to_lowercase(),
                "sensor_noise": e.sim.sensor_noise,
                "reward_noise": e.sim.reward_noise,
            },
            "rules": rules,
        });
        // Only when given, so that a run at the paper's layout writes what it always did.
        if !e.sim.heights.is_empty() {
            summary["simulator"]["heights"] = serde_json::json!(e.sim.heights);
        }
        if let Some(a) = &self.anticipated {
            let mut value = a.summary(&["S".to_string()]);
            let tolerance = within(LEARNED, e.sim.range);
            value["read_out"] = serde_json::json!(a.read_out(&self.truth(), tolerance));
            summary["anticipated"] = value;
        }
        summary
    }

    /// The true boxes, each with its signed height (`peak` × its entry of `heights`).
    pub fn truth(&self) -> Vec<Truth> {
        let sim = &self.experiment.sim;
        sim.boxes
            .iter()
            .enumerate()
            .map(|(i, &b)| Truth {
                center: vec![b],
                height: sim.height(i),
            })
            .collect()
    }

    /// The many-rewards learner's entries against the true boxes, for the terminal.
    fn anticipated_table(&self, a: &Anticipated) -> String {
        let truth = self.truth();
        let mut s = format!(
            "many rewards (capacity {}): {} entries, typical reward {:.3}; read out if |reward| ≥ {}\n",
            a.many.capacity,
            a.entries.len(),
            a.typical_reward,
            anticipated::READ_OUT
        );
        s.push_str(&format!(
            "{:<10} {:>9} {:>8} {:>7} {:>9} {:>9} {:>8}\n",
            "kind", "S", "reward", "visits", "last_seen", "box", "error"
        ));
        for kind in [Kind::Reward, Kind::Punishment] {
            for e in a.ranked(kind) {
                let near = truth
                    .iter()
                    .filter(|b| anticipated::kind_of(b.height) == kind)
                    .min_by(|x, y| {
                        (x.center[0] - e.sensation[0])
                            .abs()
                            .total_cmp(&(y.center[0] - e.sensation[0]).abs())
                    });
                let (b, err) = match near {
                    Some(b) => (
                        format!("{:.1}", b.center[0]),
                        format!("{:.1}", (b.center[0] - e.sensation[0]).abs()),
                    ),
                    None => ("-".into(), "-".into()),
                };
                s.push_str(&format!(
                    "{:<10} {:>9.1} {:>8.3} {:>7} {:>9} {:>9} {:>8}\n",
                    kind.name(),
                    e.sensation[0],
                    e.reward,
                    e.visits,
                    e.last_seen,
                    b,
                    err
                ));
            }
        }
        let tolerance = within(LEARNED, self.experiment.sim.range);
        let ro = a.read_out(&truth, tolerance);
        s.push_str(&format!(
            "many rewards: {}/{} boxes found within {tolerance} (the nearest of their sign), {} spurious entries\n",
            ro.found.iter().filter(|f| f.is_some()).count(),
            truth.len(),
            ro.spurious
        ));
        s
    }

    /// The terminal table: learned extremes against the true box positions.
    pub fn table(&self) -> String {
        let (lo, hi) = self.experiment.sim.outer_rewards();
        let (k, gamma, l) = self.kgl();
        let mut s = format!(
            "seed {}, {} steps, k = ±{}, γ = {}, l = ±{}; boxes at {}\n",
            self.experiment.seed,
            self.experiment.steps,
            // Short: 1e308, not its 309 digits (a cold test).
            short(k),
            short(gamma),
            short(l),
            self.experiment
                .sim
                .boxes
                .iter()
                .map(|b| b.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        s.push_str(&format!(
            "{:<9} {:<12} {:>9} {:>9} {:>8}\n",
            "rule", "extreme", "learned", "box", "error"
        ));
        for run in &self.runs {
            let end = run.last();
            for (name, v, target) in [
                ("desired_min", end.desired_min, Some(lo)),
                ("desired_max", end.desired_max, Some(hi)),
                ("avoided_min", end.avoided_min, None),
                ("avoided_max", end.avoided_max, None),
            ] {
                // No box rewards (`--heights 0,0`): nothing to compare with, not NaN.
                match target.filter(|b| !b.is_nan()) {
                    Some(b) => s.push_str(&format!(
                        "{:<9} {:<12} {:>9.1} {:>9.1} {:>8.1}\n",
                        run.name(),
                        name,
                        v,
                        b,
                        (v - b).abs()
                    )),
                    None => s.push_str(&format!(
                        "{:<9} {:<12} {:>9.1} {:>9} {:>8}\n",
                        run.name(),
                        name,
                        v,
                        "-",
                        "-"
                    )),
                }
            }
            let c = &run.checks;
            if lo.is_nan() {
                s.push_str(&format!(
                    "{:<9} no box is a reward (every height ≤ 0): no pass check\n",
                    run.name()
                ));
            } else if c.sweeps_checked == 0 {
                s.push_str(&format!(
                    "{:<9} no complete pass after the first: no pass check (more --steps)\n",
                    run.name()
                ));
            } else {
                s.push_str(&format!(
                    "{:<9} desired came within {} of every box in {}/{} passes after the first\n",
                    run.name(),
                    within(VISIT, self.experiment.sim.range),
                    c.sweeps_near_every_box,
                    c.sweeps_checked
                ));
            }
        }
        if let Some(a) = &self.anticipated {
            s.push_str(&self.anticipated_table(a));
        }
        s
    }

    fn box_marks(&self, horizontal: bool) -> Vec<Mark> {
        self.experiment
            .sim
            .boxes
            .iter()
            .enumerate()
            .map(|(i, &b)| Mark {
                at: b,
                label: if self.experiment.sim.height(i) < 0.0 {
                    format!("punishment {b}")
                } else {
                    format!("box {b}")
                },
                horizontal,
            })
            .collect()
    }

    /// The sensation axis, with room above the data for the legend.
    fn s_range(&self) -> (f64, f64) {
        let (near, far) = self.experiment.sim.range;
        let pad = 0.05 * (far - near);
        (near - pad, far + 5.0 * pad)
    }

    fn fig9(&self) -> Chart {
        let sim = &self.experiment.sim;
        let (x0, x1) = self.s_range();
        let curve: Vec<(f64, f64)> = (0..=1000)
            .map(|i| x0 + (x1 - x0) * i as f64 / 1000.0)
            .map(|s| (s, sim.reward_at(s)))
            .collect();
        let (rmin, rmax) = self.rewards;
        let pad = 0.08 * (rmax - rmin).max(1e-9);
        Chart {
            title: format!(
                "Fig. 9: reward r against sensation S (seed {})",
                self.experiment.seed
            ),
            x_label: "sensation S (distance to the landmark)".into(),
            y_label: "reward r".into(),
            x_range: (x0, x1),
            y_range: (rmin - pad, rmax + pad),
            series: vec![
                Series {
                    name: "samples (S, r)".into(),
                    points: self.drawn.iter().map(|s| (s.sensation, s.reward)).collect(),
                    stroke: Stroke::Points,
                    color: GREY,
                },
                Series {
                    name: "noiseless reward".into(),
                    points: curve,
                    stroke: Stroke::Solid,
                    color: BLUE,
                },
            ],
            marks: self.box_marks(false),
        }
    }

    fn fig10(&self, run: &RuleRun) -> Chart {
        let t = |j: usize| (j * self.stride) as f64;
        let Values { k, gamma, .. } = Values::of(&run.params);
        Chart {
            title: format!(
                "Fig. 10 ({} rule): k = ±{}, γ = {} (seed {})",
                run.name(),
                short(k),
                short(gamma),
                self.experiment.seed
            ),
            x_label: "time step t".into(),
            y_label: "sensation".into(),
            x_range: (0.0, self.experiment.steps as f64),
            y_range: self.s_range(),
            series: vec![
                Series {
                    name: "S_t".into(),
                    points: self
                        .drawn
                        .iter()
                        .enumerate()
                        .map(|(j, s)| (t(j), s.sensation))
                        .collect(),
                    stroke: Stroke::Dotted,
                    color: GREY,
                },
                trace_series(
                    self,
                    run,
                    format!("desired (k = {k})"),
                    |l| l.desired,
                    Stroke::Solid,
                    BLUE,
                ),
                trace_series(
                    self,
                    run,
                    format!("avoided (k = −{k})"),
                    |l| l.avoided,
                    Stroke::Dashed,
                    RED,
                ),
            ],
            marks: self.box_marks(true),
        }
    }

    fn fig11(&self, run: &RuleRun) -> Chart {
        let series = |name, f, stroke, color| trace_series(self, run, name, f, stroke, color);
        let l = Values::of(&run.params).l;
        Chart {
            title: format!(
                "Fig. 11 ({} rule): extremes, l = ±{} (seed {})",
                run.name(),
                short(l),
                self.experiment.seed
            ),
            x_label: "time step t".into(),
            y_label: "sensation".into(),
            x_range: (0.0, self.experiment.steps as f64),
            y_range: self.s_range(),
            series: vec![
                series(
                    format!("desired max (l = {l})"),
                    |l| l.desired_max,
                    Stroke::Solid,
                    BLUE,
                ),
                series(
                    format!("desired min (l = −{l})"),
                    |l| l.desired_min,
                    Stroke::Solid,
                    GREEN,
                ),
                series(
                    format!("avoided max (l = {l})"),
                    |l| l.avoided_max,
                    Stroke::Dashed,
                    RED,
                ),
                series(
                    format!("avoided min (l = −{l})"),
                    |l| l.avoided_min,
                    Stroke::Dashed,
                    ORANGE,
                ),
            ],
            marks: self.box_marks(true),
        }
    }
}

/// Each entry of the many-rewards learner over time, as chart series: a step line at its
/// place from the step it appeared to the step it went (or the end), and a marker at each
/// confirmation. Only the first series of each style is named, for the legend.
fn track_series(a: &Anticipated, end: usize) -> Vec<Series> {
    let mut out = Vec::new();
    let mut named = Vec::new();
    for strong in [true, false] {
        for kind in [Kind::Reward, Kind::Punishment] {
            for t in a.tracks.iter().filter(|t| t.kind == kind) {
                if (t.reward.abs() >= anticipated::READ_OUT) != strong {
                    continue;
                }
                let (color, stroke) = match kind {
                    Kind::Reward => (BLUE, Stroke::Solid),
                    Kind::Punishment => (RED, Stroke::Dashed),
                };
                let color = if strong { color } else { plot::faded(color) };
                let last = t.ended.unwrap_or(end);
                let mut line: Vec<(f64, f64)> = Vec::new();
                for (j, (step, x)) in t.changes.iter().enumerate() {
                    if j > 0 {
                        line.push((*step as f64, line[line.len() - 1].1));
                    }
                    line.push((*step as f64, x[0]));
                }
                line.push((last as f64, line[line.len() - 1].1));
                let style = (kind, strong);
                let name = if named.contains(&style) {
                    String::new()
                } else {
                    named.push(style);
                    match (kind, strong) {
                        (Kind::Reward, true) => "anticipated reward, from its first detection",
                        (Kind::Punishment, true) => {
                            "anticipated punishment, from its first detection"
                        }
                        (Kind::Reward, false) => "reward weaker than 0.2 (not read out)",
                        (Kind::Punishment, false) => "punishment weaker than 0.2 (not read out)",
                    }
                    .to_string()
                };
                out.push(Series {
                    name,
                    points: line,
                    stroke,
                    color,
                });
                out.push(Series {
                    name: String::new(),
                    points: t
                        .changes
                        .iter()
                        .map(|(step, x)| (*step as f64, x[0]))
                        .collect(),
                    stroke: Stroke::Markers,
                    color,
                });
            }
        }
    }
    out
}

impl Outcome {
    /// Fig. 12: the sensation over time, and each anticipated reward and punishment from
    /// when it appeared, marked at each confirmation; the true boxes as reference lines.
    fn fig12(&self, a: &Anticipated) -> Chart {
        let steps = self.experiment.steps;
        let mut series = vec![Series {
            name: "S_t".into(),
            points: self
                .drawn
                .iter()
                .enumerate()
                .map(|(j, s)| ((j * self.stride) as f64, s.sensation))
                .collect(),
            stroke: Stroke::Dotted,
            color: GREY,
        }];
        series.extend(track_series(a, steps.saturating_sub(1)));
        series.push(Series {
            name: "a detection (the first: when it appeared)".into(),
            points: Vec::new(),
            stroke: Stroke::Markers,
            color: GREY,
        });
        let marks = self
            .truth()
            .iter()
            .map(|b| Mark {
                at: b.center[0],
                label: format!(
                    "{} {} (height {})",
                    if b.height < 0.0 { "punishment" } else { "box" },
                    b.center[0],
                    b.height
                ),
                horizontal: true,
            })
            .collect();
        Chart {
            title: format!(
                "Fig. 12: which rewards and punishments are anticipated, and since when? (seed {})",
                self.experiment.seed
            ),
            x_label: "time step t".into(),
            y_label: "sensation S".into(),
            x_range: (0.0, steps as f64),
            // Room above the data for a legend of up to six entries.
            y_range: {
                let (near, far) = self.experiment.sim.range;
                let pad = 0.05 * (far - near);
                (near - pad, far + 8.0 * pad)
            },
            series,
            marks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of an earlier run that this one will not write stays until this run's files
    /// are named: a run that fails keeps it (a cold test: a failed run had lost them).
    #[test]
    fn files_of_an_earlier_run_go_only_once_this_runs_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let experiment = Experiment {
            sim: KoalaParams::default(),
            seed: 1,
            steps: 200,
            learners: vec![Params::new()],
        };
        let old = dir.path().join("fig12.png");
        std::fs::write(&old, "an earlier run's").unwrap();
        let folder = Folder::prepare(dir.path(), &experiment, false).unwrap();
        assert_eq!(folder.removed, std::slice::from_ref(&old));
        assert!(old.is_file(), "not removed before the run");
        // This run fails: its summary's name is taken by a folder that is not empty.
        std::fs::create_dir(dir.path().join(SUMMARY)).unwrap();
        std::fs::write(dir.path().join(SUMMARY).join("x"), "").unwrap();
        assert!(experiment.run_into(&folder, |_| {}).is_err());
        assert!(old.is_file(), "kept by a run that failed");
        std::fs::remove_dir_all(dir.path().join(SUMMARY)).unwrap();
        experiment.run_into(&folder, |_| {}).unwrap();
        assert!(!old.exists(), "removed once the run's files are named");
    }

    /// The measures as they were computed before they became running values: from the
    /// whole run held in memory (kept here as the reference).
    fn measure_batch(sim: &KoalaParams, samples: &[Sample], trace: &[Learned]) -> Checks {
        let (lo, hi) = sim.outer_boxes();
        let end = trace[trace.len() - 1];
        let first_box = samples
            .iter()
            .find_map(|s| {
                sim.boxes
                    .iter()
                    .cloned()
                    .find(|b| (s.position - b).abs() <= sim.width)
            })
            .unwrap_or(f64::NAN);
        let first_box_extreme_error = if first_box == lo {
            (end.desired_min - lo).abs()
        } else if first_box == hi {
            (end.desired_max - hi).abs()
        } else {
            f64::NAN
        };
        let last_sweep = samples[samples.len() - 1].sweep;
        let mut closest = vec![vec![f64::INFINITY; sim.boxes.len()]; last_sweep as usize + 1];
        for (s, l) in samples.iter().zip(trace) {
            for (c, b) in closest[s.sweep as usize].iter_mut().zip(&sim.boxes) {
                *c = c.min((l.desired - b).abs());
            }
        }
        let (mut checked, mut near, mut worst) = (0, 0, 0.0f64);
        for pass in closest.iter().take(last_sweep as usize).skip(1) {
            let far = pass.iter().cloned().fold(0.0, f64::max);
            checked += 1;
            if far <= within(VISIT, sim.range) {
                near += 1;
            }
            worst = worst.max(far);
        }
        let mut within = true;
        let (mut dlo, mut dhi, mut alo, mut ahi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for l in trace {
            dlo = dlo.min(l.desired);
            dhi = dhi.max(l.desired);
            alo = alo.min(l.avoided);
            ahi = ahi.max(l.avoided);
            let inside = |v: f64, a: f64, b: f64| v >= a && v <= b;
            within &= inside(l.desired_max, dlo, dhi) && inside(l.desired_min, dlo, dhi);
            within &= inside(l.avoided_max, alo, ahi) && inside(l.avoided_min, alo, ahi);
        }
        let w = sim.width;
        let quarter = trace.len().div_ceil(4);
        let share = |part: &[Learned], f: &dyn Fn(f64) -> bool| {
            part.iter().filter(|l| f(l.avoided)).count() as f64 / part.len().max(1) as f64
        };
        let between = |a: f64| a > lo + w && a < hi - w;
        let behind = |a: f64| a < lo - w || a > hi + w;
        let (head, tail) = (&trace[..quarter], &trace[trace.len() - quarter..]);
        let learned = |l: &Learned| {
            let tolerance = super::within(LEARNED, sim.range);
            (l.desired_min - lo).abs() <= tolerance && (l.desired_max - hi).abs() <= tolerance
        };
        let settled_from = trace
            .iter()
            .rposition(|l| !learned(l))
            .map_or(Some(0), |i| samples.get(i + 1).map(|s| s.sweep));
        let first_pass_end = samples
            .iter()
            .position(|s| s.sweep == 2)
            .map(|i| (trace[i - 1].avoided_min, trace[i - 1].avoided_max));
        Checks {
            desired_extremes_error: (end.desired_min - lo)
                .abs()
                .max((end.desired_max - hi).abs()),
            first_box,
            first_box_extreme_error,
            sweeps_checked: checked,
            sweeps_near_every_box: near,
            worst_sweep_distance: if checked == 0 { f64::NAN } else { worst },
            extremes_within_mean_range: within,
            desired_extremes_settled_pass: settled_from,
            avoided_between_share_first_quarter: share(head, &between),
            avoided_between_share_last_quarter: share(tail, &between),
            avoided_behind_share_first_quarter: share(head, &behind),
            avoided_behind_share_last_quarter: share(tail, &behind),
            avoided_extremes_after_first_pass: first_pass_end,
        }
    }

    fn both_rules() -> Vec<Params> {
        let gamma = 0.9;
        [Forgetting::Power { gamma }, Forgetting::Discount { gamma }]
            .map(|f| Params::new().forgetting(f))
            .to_vec()
    }

    #[test]
    fn running_measures_equal_the_measures_of_the_whole_run() {
        let sims = [
            KoalaParams::default(),
            KoalaParams {
                steps_per_sweep: 20,
                reward_noise: 0.2,
                ..Default::default()
            },
            KoalaParams {
                start: 0.0,
                heading: anticipate_sim::Heading::Backwards,
                behind: -0.5,
                ..Default::default()
            },
        ];
        let mut compared = 0;
        for sim in &sims {
            for steps in [1, 2, 3, 5, 150, 401, 999, 4000] {
                for seed in [1, 19] {
                    let e = Experiment {
                        sim: sim.clone(),
                        seed,
                        steps,
                        learners: both_rules(),
                    };
                    let outcome = e.run(|_| {}).unwrap();
                    let samples: Vec<Sample> =
                        Koala::new(sim.clone(), seed).unwrap().take(steps).collect();
                    for (p, run) in e.learners.iter().zip(&outcome.runs) {
                        let mut a = p.build::<f64, _>([0.0]).unwrap();
                        let trace: Vec<Learned> = samples
                            .iter()
                            .map(|s| {
                                a.update(&[s.sensation], s.reward).unwrap();
                                Learned::of(&a)
                            })
                            .collect();
                        // Debug prints every f64 exactly, NaN included.
                        assert_eq!(
                            format!("{:?}", run.checks),
                            format!("{:?}", measure_batch(sim, &samples, &trace)),
                            "steps {steps} seed {seed} {sim:?}"
                        );
                        assert_eq!(run.last(), trace[steps - 1]);
                        compared += 1;
                    }
                }
            }
        }
        assert_eq!(compared, 3 * 8 * 2 * 2);
    }

    /// The figures keep every stride-th step from step 0, at most the points a chart draws,
    /// so a long run's memory does not grow with its length.
    #[test]
    fn a_long_run_keeps_only_the_steps_its_figures_draw() {
        let steps = 20_001;
        let e = Experiment {
            sim: KoalaParams::default(),
            seed: 3,
            steps,
            learners: both_rules(),
        };
        let outcome = e.run(|_| {}).unwrap();
        assert_eq!(outcome.stride, 4);
        assert_eq!(outcome.drawn.len(), 5001);
        let samples: Vec<Sample> = Koala::new(KoalaParams::default(), 3)
            .unwrap()
            .take(steps)
            .collect();
        let kept: Vec<Sample> = samples.iter().step_by(4).cloned().collect();
        assert_eq!(outcome.drawn, kept);
        for run in &outcome.runs {
            assert_eq!(run.drawn.len(), 5001);
        }
        let (lo, hi) = samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                (a.min(s.reward), b.max(s.reward))
            });
        assert_eq!(outcome.rewards, (lo, hi));
        // At the default length every step is kept, as before.
        assert_eq!(plot::stride(4000), 1);
    }

    /// The paper's robot with `run_many`, at the defaults (20 passes), over seeds 1..=n:
    /// the read-out of each seed.
    fn many_over_seeds(sim: &KoalaParams, n: u64) -> Vec<anticipated::ReadOut> {
        (1..=n)
            .map(|seed| {
                let e = Experiment {
                    sim: sim.clone(),
                    seed,
                    steps: 4000,
                    learners: vec![Params::new()],
                };
                let outcome = e.run_many(&Many::default(), |_| {}).unwrap();
                let a = outcome.anticipated.as_ref().unwrap();
                let ro = a.read_out(&outcome.truth(), LEARNED);
                eprintln!("seed {seed}: {ro:?}");
                ro
            })
            .collect()
    }

    /// Issue 10's target: the paper's robot with `--many` finds both boxes (within 15) and
    /// nothing else (no other entry with |reward| ≥ 0.2), in 20/20 seeds.
    #[test]
    fn many_finds_both_boxes_and_nothing_else_in_20_seeds() {
        let runs = many_over_seeds(&KoalaParams::default(), 20);
        let good = runs
            .iter()
            .filter(|r| r.all_found_and_nothing_else())
            .count();
        assert_eq!(good, 20, "{runs:?}");
    }

    /// The corridor of four bumps of different heights: all four, nothing else, 10 seeds.
    #[test]
    fn many_finds_four_boxes_of_different_heights_in_10_seeds() {
        let sim = KoalaParams {
            boxes: vec![60.0, 190.0, 320.0, 450.0],
            heights: vec![1.0, 0.5, 0.8, 0.35],
            ..KoalaParams::default()
        };
        let runs = many_over_seeds(&sim, 10);
        let good = runs
            .iter()
            .filter(|r| r.all_found_and_nothing_else())
            .count();
        assert_eq!(good, 10, "{runs:?}");
    }

    /// The paper's layout shrunk a hundredfold (range, boxes, width, noise; l a hundred
    /// times larger, so that every weight e^{l·S̄} is the same) passes the same checks in
    /// the same passes: the tolerances shrink with it. With fixed tolerances of 15 and 25 S
    /// units, any learner passed every check of a sweep 5 units long.
    #[test]
    fn the_checks_scale_with_the_sweep() {
        let paper = KoalaParams::default();
        let small = KoalaParams {
            boxes: paper.boxes.iter().map(|b| b / 100.0).collect(),
            width: paper.width / 100.0,
            range: (paper.range.0 / 100.0, paper.range.1 / 100.0),
            start: paper.start / 100.0,
            sensor_noise: paper.sensor_noise / 100.0,
            ..paper.clone()
        };
        let checks = |sim: &KoalaParams, l: f64| {
            let e = Experiment {
                sim: sim.clone(),
                seed: 4,
                steps: 4000,
                learners: vec![Params::new().l(l)],
            };
            e.run(|_| {}).unwrap().runs[0].checks.clone()
        };
        let (big, little) = (checks(&paper, 0.1), checks(&small, 10.0));
        assert!(big.sweeps_near_every_box > 0, "{big:?}");
        assert_eq!(big.sweeps_checked, little.sweeps_checked);
        assert_eq!(big.sweeps_near_every_box, little.sweeps_near_every_box);
        assert_eq!(
            big.desired_extremes_settled_pass,
            little.desired_extremes_settled_pass
        );
        // A learner whose extremes stay near the trajectory's mean (l·range = 0.05): on the
        // small sweep each is within 15 units of its box, as any value is, and not learned.
        let flat = checks(&small, 0.01);
        assert!(flat.desired_extremes_error < LEARNED, "{flat:?}");
        assert!(
            flat.desired_extremes_error > within(LEARNED, small.range),
            "{flat:?}"
        );
        assert_eq!(flat.desired_extremes_settled_pass, None, "{flat:?}");
    }

    /// A negative height is a punishment: reported under `punishments`, at its box.
    #[test]
    fn a_punishment_box_is_reported_under_punishments() {
        let e = Experiment {
            sim: KoalaParams {
                boxes: vec![75.0, 250.0, 425.0],
                heights: vec![1.0, -1.0, 1.0],
                ..KoalaParams::default()
            },
            seed: 3,
            steps: 4000,
            learners: vec![Params::new()],
        };
        let outcome = e.run_many(&Many::default(), |_| {}).unwrap();
        let summary = outcome.summary();
        let punishments = summary["anticipated"]["punishments"].as_array().unwrap();
        let first = &punishments[0];
        assert!(first["reward"].as_f64().unwrap() < -0.5, "{first}");
        assert!((first["sensation"]["S"].as_f64().unwrap() - 250.0).abs() < LEARNED);
        let rewards = summary["anticipated"]["rewards"].as_array().unwrap();
        assert!(rewards
            .iter()
            .all(|r| (r["sensation"]["S"].as_f64().unwrap() - 250.0).abs() > 100.0));
        // Ranked: rewards from the highest, punishments from the lowest.
        let levels = |list: &[serde_json::Value]| -> Vec<f64> {
            list.iter().map(|e| e["reward"].as_f64().unwrap()).collect()
        };
        assert!(levels(rewards).windows(2).all(|w| w[0] >= w[1]));
        assert!(levels(punishments).windows(2).all(|w| w[0] <= w[1]));
        let a = outcome.anticipated.as_ref().unwrap();
        assert!(a
            .read_out(&outcome.truth(), LEARNED)
            .all_found_and_nothing_else());
    }

    /// Without the many-rewards learner nothing of it appears: the summary has no
    /// `anticipated`, and the learners' results are those of `run_many`'s.
    #[test]
    fn the_many_rewards_learner_changes_nothing_of_the_paper_learners() {
        let e = Experiment {
            sim: KoalaParams::default(),
            seed: 5,
            steps: 1500,
            learners: both_rules(),
        };
        let plain = e.run(|_| {}).unwrap();
        let many = e.run_many(&Many::default(), |_| {}).unwrap();
        assert!(plain.summary().get("anticipated").is_none());
        let mut with = many.summary();
        with.as_object_mut().unwrap().remove("anticipated");
        assert_eq!(plain.summary(), with);
        assert!(!plain.table().contains("many rewards"));
        assert!(many.table().contains("many rewards"));
    }

    #[test]
    fn progress_counts_the_steps_of_every_rule_up_to_the_total() {
        let e = Experiment {
            sim: KoalaParams::default(),
            seed: 1,
            steps: 10_000,
            learners: both_rules(),
        };
        let mut seen = Vec::new();
        e.run(|done| seen.push(done)).unwrap();
        assert!(seen.len() >= 3, "{seen:?}");
        assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
        assert_eq!(seen.last(), Some(&20_000));
    }
}
