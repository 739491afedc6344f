//! The reproduction study: the robot experiment over many seeds, varying one detail the
//! paper leaves open at a time, for both forgetting rules (`docs/reproduction.md`).
//!
//! [`Options`] (checked) → [`run`] → a [`Study`] → [`Study::write`] (study.csv, study.md).
//!
//! ```
//! use anticipate_experiments::study::{self, Options};
//!
//! let options = Options::new(1, 2)?; // seed 1, 2 passes
//! let study = study::run(&options, |_| {})?;
//! // Both rules of every condition.
//! assert_eq!(study.rows.len(), 2 * study::conditions().len());
//! # Ok::<(), anticipate_experiments::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::koala::{Checks, Experiment, Learned, LEARNED, VISIT};
use crate::table::CsvFile;
use crate::values::{rule_name, Values};
use anticipate::{Forgetting, Params};
use anticipate_sim::{Heading, KoalaParams};
use std::fmt::Write as _;
use std::path::Path;

/// One setting of the study: the defaults with one detail changed.
#[derive(Clone, Debug)]
pub struct Condition {
    /// Which detail (e.g. "reward scale k·A").
    pub factor: &'static str,
    /// Its value here, as written in the tables.
    pub value: String,
    /// The robot.
    pub sim: KoalaParams,
    /// k, γ and l of the learners; each condition runs both forgetting rules with them.
    pub params: Params,
}

impl Condition {
    /// The learners of this condition: `power` then `discount`, with its k, γ and l.
    pub fn learners(&self) -> Vec<Params> {
        let gamma = Values::of(&self.params).gamma;
        [Forgetting::Power { gamma }, Forgetting::Discount { gamma }]
            .map(|f| self.params.forgetting(f))
            .to_vec()
    }
}

/// The study's conditions: the defaults first, then one change at a time.
pub fn conditions() -> Vec<Condition> {
    let base = KoalaParams::default();
    let c = |factor, value: String, sim: KoalaParams| Condition {
        factor,
        value,
        sim,
        params: Params::new(),
    };
    let mut out = vec![c("defaults", "-".into(), base.clone())];
    for peak in [0.01, 0.1, 10.0] {
        out.push(c(
            "reward scale k·A",
            format!("{}", 400.0 * peak),
            KoalaParams {
                peak,
                ..base.clone()
            },
        ));
    }
    for steps_per_sweep in [20, 50, 800] {
        out.push(c(
            "steps per pass",
            steps_per_sweep.to_string(),
            KoalaParams {
                steps_per_sweep,
                ..base.clone()
            },
        ));
    }
    for reward_noise in [0.0, 0.05, 0.2] {
        out.push(c(
            "reward noise σ",
            reward_noise.to_string(),
            KoalaParams {
                reward_noise,
                ..base.clone()
            },
        ));
    }
    for sensor_noise in [0.0, 10.0] {
        out.push(c(
            "sensor noise σ",
            sensor_noise.to_string(),
            KoalaParams {
                sensor_noise,
                ..base.clone()
            },
        ));
    }
    for width in [5.0, 60.0] {
        out.push(c(
            "bump width",
            width.to_string(),
            KoalaParams {
                width,
                ..base.clone()
            },
        ));
    }
    for (start, heading, name) in [
        (0.0, Heading::Backwards, "0, backwards"),
        (500.0, Heading::Forwards, "500, forwards"),
        (250.0, Heading::Backwards, "250, backwards"),
        (75.0, Heading::Forwards, "75 (on a box)"),
    ] {
        out.push(c(
            "start",
            name.into(),
            KoalaParams {
                start,
                heading,
                ..base.clone()
            },
        ));
    }
    out.push(c(
        "behind the boxes",
        "-0.5".into(),
        KoalaParams {
            behind: -0.5,
            ..base.clone()
        },
    ));
    for k in [40.0, 4000.0] {
        out.push(Condition {
            params: Params::new().k(k),
            ..c(
                "k (paper: \"qualitatively similar\")",
                k.to_string(),
                base.clone(),
            )
        });
    }
    for gamma in [0.5, 0.99] {
        out.push(Condition {
            params: Params::new().forgetting(Forgetting::Discount { gamma }),
            ..c(
                "γ (paper: \"qualitatively similar\")",
                gamma.to_string(),
                base.clone(),
            )
        });
    }
    for l in [0.01, 1.0] {
        out.push(Condition {
            params: Params::new().l(l),
            ..c(
                "l (paper: \"not a strong effect\")",
                l.to_string(),
                base.clone(),
            )
        });
    }
    out
}

/// Aggregates of one condition and rule over the seeds.
#[derive(Clone, Debug, Default)]
pub struct Aggregate {
    errors: Vec<f64>,
    first_box_errors: Vec<f64>,
    near: usize,
    checked: usize,
    worst: f64,
    settled: Vec<u64>,
    never_settled: usize,
    behind_last: Vec<f64>,
    between_first: Vec<f64>,
    avoided_extremes_behind_at_end: usize,
    avoided_extremes_between_after_first_pass: usize,
}

impl Aggregate {
    fn add(&mut self, c: &Checks, end: &Learned, sim: &KoalaParams) {
        let (lo, hi) = sim.outer_boxes();
        let w = sim.width;
        if end.avoided_min < lo - w && end.avoided_max > hi + w {
            self.avoided_extremes_behind_at_end += 1;
        }
        if let Some((a, b)) = c.avoided_extremes_after_first_pass {
            if a > lo + w && b < hi - w {
                self.avoided_extremes_between_after_first_pass += 1;
            }
        }
        self.errors.push(c.desired_extremes_error);
        self.first_box_errors.push(c.first_box_extreme_error);
        self.near += c.sweeps_near_every_box;
        self.checked += c.sweeps_checked;
        self.worst = self.worst.max(c.worst_sweep_distance);
        match c.desired_extremes_settled_pass {
            Some(p) => self.settled.push(p),
            None => self.never_settled += 1,
        }
        self.behind_last.push(c.avoided_behind_share_last_quarter);
        self.between_first
            .push(c.avoided_between_share_first_quarter);
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn max(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
}

/// What to run: seeds `1..=seeds` of every condition, `sweeps` passes each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    seeds: u64,
    sweeps: usize,
}

impl Options {
    /// Checked options: at least 1 seed and 2 passes (the measures skip the first pass).
    pub fn new(seeds: u64, sweeps: usize) -> Result<Options> {
        if seeds == 0 {
            return Err(Error::InvalidOption {
                name: "seeds",
                value: "0".into(),
                expected: "at least 1".into(),
            });
        }
        if sweeps < 2 {
            return Err(Error::InvalidOption {
                name: "sweeps",
                value: sweeps.to_string(),
                expected: "at least 2 passes".into(),
            });
        }
        Ok(Options { seeds, sweeps })
    }

    /// Number of experiments [`run`] performs.
    pub fn total(&self) -> u64 {
        conditions().len() as u64 * self.seeds
    }
}

/// One rule's run of one condition and seed: a row of `study.csv`.
#[derive(Clone, Debug)]
pub struct Row {
    /// The condition's factor.
    pub factor: &'static str,
    /// The condition's value.
    pub value: String,
    /// The rule.
    pub rule: &'static str,
    /// The seed.
    pub seed: u64,
    /// The learned sensations at the end.
    pub end: Learned,
    /// The measures.
    pub checks: Checks,
}

/// The study's results: one row per run, and the table of aggregates.
#[derive(Clone, Debug)]
pub struct Study {
    /// Every run, in order.
    pub rows: Vec<Row>,
    /// The markdown table (`study.md`), one line per condition and rule.
    pub markdown: String,
}

/// Runs every condition for the seeds; `progress` is told the experiments done (out of
/// [`Options::total`]).
pub fn run(options: &Options, mut progress: impl FnMut(u64)) -> Result<Study> {
    let Options { seeds, sweeps } = *options;
    let mut rows = Vec::new();
    let mut table = String::new();
    let _ = writeln!(table, "Seeds 1–{seeds}, {sweeps} passes each; errors in S units; \"learned\": both desired extremes within {LEARNED} of the boxes at the end; \"near\": within {VISIT}; \"between\"/\"behind\": more than one bump width inside/outside the outer boxes.\n");
    let _ = writeln!(table, "| factor | value | rule | extremes error, mean / max | seeds learned | first-box extreme error, max | passes near both boxes | worst pass distance | settled by pass (max) | avoided behind, last ¼ | avoided between, first ¼ | avoided extremes between after pass 1 | avoided extremes behind at end |");
    let _ = writeln!(
        table,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut done = 0;
    for cond in conditions() {
        let mut agg = [Aggregate::default(), Aggregate::default()];
        for seed in 1..=seeds {
            let e = Experiment {
                steps: sweeps * cond.sim.steps_per_sweep,
                sim: cond.sim.clone(),
                seed,
                learners: cond.learners(),
            };
            let outcome = e.run(|_| {})?;
            for (i, run) in outcome.runs.iter().enumerate() {
                let end = run.last();
                agg[i].add(&run.checks, &end, &cond.sim);
                rows.push(Row {
                    factor: cond.factor,
                    value: cond.value.clone(),
                    rule: run.name(),
                    seed,
                    end,
                    checks: run.checks.clone(),
                });
            }
            done += 1;
            progress(done);
        }
        for (rule, a) in cond.learners().iter().zip(&agg) {
            let learned = a.errors.iter().filter(|&&e| e <= LEARNED).count();
            let settled = match (a.settled.iter().max(), a.never_settled) {
                (_, n) if n > 0 => format!("never in {n}/{seeds}"),
                (Some(p), _) => p.to_string(),
                (None, _) => "-".into(),
            };
            let _ = writeln!(
                table,
                "| {} | {} | {} | {:.1} / {:.1} | {learned}/{seeds} | {:.1} | {}/{} | {:.1} | {settled} | {:.2} | {:.2} | {}/{seeds} | {}/{seeds} |",
                cond.factor,
                cond.value,
                rule_name(rule),
                mean(&a.errors),
                max(&a.errors),
                max(&a.first_box_errors),
                a.near,
                a.checked,
                a.worst,
                mean(&a.behind_last),
                mean(&a.between_first),
                a.avoided_extremes_between_after_first_pass,
                a.avoided_extremes_behind_at_end,
            );
        }
    }
    Ok(Study {
        rows,
        markdown: table,
    })
}

impl Study {
    /// Writes `study.csv` (one row per run) and `study.md` (the table) into `dir`, created
    /// if need be, both named once both are written (`Staged`): a run stopped while writing
    /// them leaves the folder's files of before.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
        let header = "factor,value,rule,seed,desired_min,desired_max,avoided_min,avoided_max,desired_extremes_error,first_box_extreme_error,sweeps_near_every_box,sweeps_checked,worst_sweep_distance,settled_pass,avoided_between_first_quarter,avoided_behind_last_quarter";
        let header: Vec<String> = header.split(',').map(String::from).collect();
        let mut csv = CsvFile::create(&dir.join("study.csv"), &header)?;
        for r in &self.rows {
            let c = &r.checks;
            csv.field(r.factor)?;
            csv.field(&r.value)?;
            csv.field(r.rule)?;
            csv.field(r.seed)?;
            for v in [
                r.end.desired_min,
                r.end.desired_max,
                r.end.avoided_min,
                r.end.avoided_max,
                c.desired_extremes_error,
                c.first_box_extreme_error,
            ] {
                csv.field(v)?;
            }
            csv.field(c.sweeps_near_every_box)?;
            csv.field(c.sweeps_checked)?;
            csv.field(c.worst_sweep_distance)?;
            csv.field(
                c.desired_extremes_settled_pass
                    .map_or(String::from("never"), |p| p.to_string()),
            )?;
            csv.field(c.avoided_between_share_first_quarter)?;
            csv.field(c.avoided_behind_share_last_quarter)?;
            csv.end_record()?;
        }
        let mut staged = crate::table::Staged::default();
        csv.stage(&mut staged)?;
        staged.text(&dir.join("study.md"), &self.markdown)?;
        staged.commit()
    }
}
