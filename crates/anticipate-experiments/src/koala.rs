//! The paper's robot experiment (section 3): run it, measure it, write its files.

use crate::plot::{Chart, Mark, Series, Stroke, BLUE, GREEN, GREY, ORANGE, RED};
use anticipate::Params;
use anticipate_sim::{Koala, KoalaParams, Sample};
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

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
    /// Of those, the passes in which the desired sensation came within 25 of every box.
    pub sweeps_near_every_box: usize,
    /// The worst pass: max over passes of max over boxes of the closest approach.
    pub worst_sweep_distance: f64,
    /// Every extreme stayed within the range its mean had covered so far, at every step.
    pub extremes_within_mean_range: bool,
    /// The first pass from which both desired extremes stay within 15 of their boxes to
    /// the end (0 = from the very first pass); `None` if they never settle there.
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

/// How close, in S units, a desired extreme must be to its box to count as learned.
pub const LEARNED: f64 = 15.0;

/// One learner's run: its trajectory and its checks.
#[derive(Clone, Debug)]
pub struct RuleRun {
    /// The learner's parameters.
    pub params: Params,
    /// The learned sensations after each step.
    pub trace: Vec<Learned>,
    /// What was measured.
    pub checks: Checks,
}

impl RuleRun {
    /// Its name in the outputs: the forgetting rule's.
    pub fn name(&self) -> &'static str {
        self.params.forgetting.name()
    }

    /// The learned sensations at the end.
    pub fn last(&self) -> Learned {
        *self
            .trace
            .last()
            .expect("an experiment has at least one step")
    }
}

/// A whole experiment's results.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// What was run.
    pub experiment: Experiment,
    /// The robot's samples.
    pub samples: Vec<Sample>,
    /// One per rule, in the order asked.
    pub runs: Vec<RuleRun>,
}

/// How close, in S units, the desired sensation must come to a box within a pass to count
/// as visiting it (issue 3's criterion).
pub const VISIT: f64 = 25.0;

impl Experiment {
    /// Runs it; `progress` is told, now and then, the steps done over all rules (out of
    /// `steps × rules`).
    pub fn run(&self, mut progress: impl FnMut(usize)) -> Result<Outcome> {
        anyhow::ensure!(
            self.steps > 0,
            "an experiment of 0 steps: expected at least 1"
        );
        let robot =
            Koala::new(self.sim.clone(), self.seed).context("invalid simulator parameter")?;
        let samples: Vec<Sample> = robot.take(self.steps).collect();
        let mut runs = Vec::new();
        for (r, &params) in self.learners.iter().enumerate() {
            let mut learner = params
                .build::<f64, _>([0.0])
                .context("invalid learner parameter")?;
            let mut trace = Vec::with_capacity(samples.len());
            for (i, s) in samples.iter().enumerate() {
                learner
                    .update(&[s.sensation], s.reward)
                    .with_context(|| format!("step {}", s.t))?;
                trace.push(Learned {
                    desired: learner.desired()[0],
                    avoided: learner.avoided()[0],
                    desired_max: learner.desired_max()[0],
                    desired_min: learner.desired_min()[0],
                    avoided_max: learner.avoided_max()[0],
                    avoided_min: learner.avoided_min()[0],
                });
                if i % 4096 == 0 {
                    progress(r * self.steps + i);
                }
            }
            let checks = measure(&self.sim, &samples, &trace);
            runs.push(RuleRun {
                params,
                trace,
                checks,
            });
        }
        progress(self.learners.len() * self.steps);
        Ok(Outcome {
            experiment: self.clone(),
            samples,
            runs,
        })
    }
}

fn measure(sim: &KoalaParams, samples: &[Sample], trace: &[Learned]) -> Checks {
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
    // Passes 1.. that are complete: the last pass may be cut by the end of the run. One scan:
    // the closest approach to each box, per pass.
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
        if far <= VISIT {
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
        (l.desired_min - lo).abs() <= LEARNED && (l.desired_max - hi).abs() <= LEARNED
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

/// One learned sensation of a run over time, as a chart series.
fn trace_series(
    run: &RuleRun,
    name: String,
    f: fn(&Learned) -> f64,
    stroke: Stroke,
    color: plotters::style::RGBColor,
) -> Series {
    Series {
        name,
        points: run
            .trace
            .iter()
            .enumerate()
            .map(|(i, l)| (i as f64, f(l)))
            .collect(),
        stroke,
        color,
    }
}

impl Outcome {
    /// k, γ, l of the first learner: the experiment's parameters in its headers.
    fn kgl(&self) -> (f64, f64, f64) {
        let p = self.runs.first().map_or_else(Params::new, |r| r.params);
        (p.k, p.forgetting.gamma(), p.l)
    }

    /// Writes trace.csv, summary.json and the figures into `dir` (created if need be).
    pub fn write(&self, dir: &Path, plots: bool) -> Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        self.write_trace(&dir.join("trace.csv"))?;
        let summary = serde_json::to_string_pretty(&self.summary())?;
        std::fs::write(dir.join("summary.json"), summary + "\n")
            .with_context(|| format!("writing {}", dir.join("summary.json").display()))?;
        if plots {
            self.fig9().save(dir, "fig9")?;
            for run in &self.runs {
                self.fig10(run)
                    .save(dir, &format!("fig10-{}", run.name()))?;
                self.fig11(run)
                    .save(dir, &format!("fig11-{}", run.name()))?;
            }
        }
        Ok(())
    }

    fn write_trace(&self, path: &Path) -> Result<()> {
        let file =
            std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut out = std::io::BufWriter::new(file);
        let mut header = String::from("t,sweep,position,S,r");
        for run in &self.runs {
            for col in anticipate::OUTPUTS {
                header.push_str(&format!(",{}_{col}", run.name()));
            }
        }
        let (k, gamma, l) = self.kgl();
        writeln!(
            out,
            "# seed={} steps={} k={k} gamma={gamma} l={l}",
            self.experiment.seed, self.experiment.steps,
        )?;
        writeln!(out, "{header}")?;
        for (i, s) in self.samples.iter().enumerate() {
            write!(
                out,
                "{},{},{},{},{}",
                s.t, s.sweep, s.position, s.sensation, s.reward
            )?;
            for run in &self.runs {
                let l = run.trace[i];
                write!(
                    out,
                    ",{},{},{},{},{},{}",
                    l.desired,
                    l.avoided,
                    l.desired_max,
                    l.desired_min,
                    l.avoided_max,
                    l.avoided_min
                )?;
            }
            writeln!(out)?;
        }
        out.flush()
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(())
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
        serde_json::json!({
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
        })
    }

    /// The terminal table: learned extremes against the true box positions.
    pub fn table(&self) -> String {
        let (lo, hi) = self.experiment.sim.outer_boxes();
        let (k, gamma, l) = self.kgl();
        let mut s = format!(
            "seed {}, {} steps, k = ±{k}, γ = {gamma}, l = ±{l}; boxes at {:?}\n",
            self.experiment.seed, self.experiment.steps, self.experiment.sim.boxes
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
                match target {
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
            s.push_str(&format!(
                "{:<9} desired came within {VISIT} of every box in {}/{} passes after the first\n",
                run.name(),
                c.sweeps_near_every_box,
                c.sweeps_checked
            ));
        }
        s
    }

    fn box_marks(&self, horizontal: bool) -> Vec<Mark> {
        self.experiment
            .sim
            .boxes
            .iter()
            .map(|&b| Mark {
                at: b,
                label: format!("box {b}"),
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
        let rs = self.samples.iter().map(|s| s.reward);
        let (rmin, rmax) = rs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r), b.max(r))
        });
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
                    points: self
                        .samples
                        .iter()
                        .map(|s| (s.sensation, s.reward))
                        .collect(),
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
        let t = |i: usize| i as f64;
        let (k, gamma) = (run.params.k, run.params.forgetting.gamma());
        Chart {
            title: format!(
                "Fig. 10 ({} rule): k = ±{}, γ = {} (seed {})",
                run.name(),
                k,
                gamma,
                self.experiment.seed
            ),
            x_label: "time step t".into(),
            y_label: "sensation".into(),
            x_range: (0.0, self.samples.len() as f64),
            y_range: self.s_range(),
            series: vec![
                Series {
                    name: "S_t".into(),
                    points: self
                        .samples
                        .iter()
                        .enumerate()
                        .map(|(i, s)| (t(i), s.sensation))
                        .collect(),
                    stroke: Stroke::Dotted,
                    color: GREY,
                },
                trace_series(
                    run,
                    format!("desired (k = {k})"),
                    |l| l.desired,
                    Stroke::Solid,
                    BLUE,
                ),
                trace_series(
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
        let series = |name, f, stroke, color| trace_series(run, name, f, stroke, color);
        let l = run.params.l;
        Chart {
            title: format!(
                "Fig. 11 ({} rule): extremes, l = ±{} (seed {})",
                run.name(),
                l,
                self.experiment.seed
            ),
            x_label: "time step t".into(),
            y_label: "sensation".into(),
            x_range: (0.0, self.samples.len() as f64),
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
