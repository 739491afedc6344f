//! The reproduction study: the robot experiment over many seeds, varying one detail the
//! paper leaves open at a time, for both forgetting rules (`docs/reproduction.md`).

use crate::koala::{Checks, Experiment, Learned, LEARNED, VISIT};
use anticipate::{Forgetting, Params};
use anticipate_sim::{Heading, KoalaParams};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::io::Write as _;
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
        let gamma = self.params.forgetting.gamma();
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

/// Runs every condition for seeds `1..=seeds` and writes `study.csv` and `study.md` into
/// `dir`; returns the markdown table.
pub fn run(seeds: u64, sweeps: usize, dir: &Path, mut progress: impl FnMut(u64)) -> Result<String> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let csv_path = dir.join("study.csv");
    let mut csv = std::io::BufWriter::new(
        std::fs::File::create(&csv_path)
            .with_context(|| format!("creating {}", csv_path.display()))?,
    );
    writeln!(csv, "factor,value,rule,seed,desired_min,desired_max,avoided_min,avoided_max,desired_extremes_error,first_box_extreme_error,sweeps_near_every_box,sweeps_checked,worst_sweep_distance,settled_pass,avoided_between_first_quarter,avoided_behind_last_quarter")?;
    let mut table = String::new();
    writeln!(table, "Seeds 1–{seeds}, {sweeps} passes each; errors in S units; \"learned\": both desired extremes within {LEARNED} of the boxes at the end; \"near\": within {VISIT}; \"between\"/\"behind\": more than one bump width inside/outside the outer boxes.\n")?;
    writeln!(table, "| factor | value | rule | extremes error, mean / max | seeds learned | first-box extreme error, max | passes near both boxes | worst pass distance | settled by pass (max) | avoided behind, last ¼ | avoided between, first ¼ | avoided extremes between after pass 1 | avoided extremes behind at end |")?;
    writeln!(
        table,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )?;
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
                let c = &run.checks;
                let end = run.last();
                agg[i].add(c, &end, &cond.sim);
                writeln!(
                    csv,
                    "{},{},{},{seed},{},{},{},{},{},{},{},{},{},{},{},{}",
                    csv_field(cond.factor),
                    csv_field(&cond.value),
                    run.name(),
                    end.desired_min,
                    end.desired_max,
                    end.avoided_min,
                    end.avoided_max,
                    c.desired_extremes_error,
                    c.first_box_extreme_error,
                    c.sweeps_near_every_box,
                    c.sweeps_checked,
                    c.worst_sweep_distance,
                    c.desired_extremes_settled_pass
                        .map_or(String::from("never"), |p| p.to_string()),
                    c.avoided_between_share_first_quarter,
                    c.avoided_behind_share_last_quarter,
                )?;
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
            writeln!(
                table,
                "| {} | {} | {} | {:.1} / {:.1} | {learned}/{seeds} | {:.1} | {}/{} | {:.1} | {settled} | {:.2} | {:.2} | {}/{seeds} | {}/{seeds} |",
                cond.factor,
                cond.value,
                rule.forgetting.name(),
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
            )?;
        }
    }
    csv.flush()?;
    std::fs::write(dir.join("study.md"), &table)
        .with_context(|| format!("writing {}", dir.join("study.md").display()))?;
    Ok(table)
}

/// Number of experiments `run` performs.
pub fn total(seeds: u64) -> u64 {
    conditions().len() as u64 * seeds
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
