//! The 2-D arena (issue 10): a point robot on a random-waypoint walk among rewards and
//! punishments, learned by the many-rewards learner ([`anticipate::ManyRewards`]) and by the
//! paper's [`Anticipator`] on the same samples.
//!
//! The paper's extremes are per component (eq. (7) on each coordinate), so in two
//! dimensions they can pair an x and a y that never occurred together: with issue 10's
//! layout its `desired_max` lands near the punishment. The many-rewards learner keeps whole
//! sensation vectors. [`Outcome`] holds both, read against the true bumps.
//!
//! ```
//! use anticipate_experiments::arena::Experiment;
//!
//! let experiment = Experiment { steps: 2000, ..Experiment::default() };
//! let outcome = experiment.run(|_| {})?;
//! assert_eq!(outcome.paper.len(), 6);
//! print!("{}", outcome.table());
//! # Ok::<(), anticipate_experiments::Error>(())
//! ```

use crate::anticipated::{distance, Anticipated, Many, ReadOut, Runner, Truth};
use crate::error::{Error, Result};
use crate::plot::{self, Disc, Discs, Map, Markers, Shape, BLUE, GREEN, RED};
use crate::table::CsvFile;
use crate::values::{rule_name, Values};
use anticipate::{Anticipator, Kind, Params, OUTPUTS};
use anticipate_sim::{Arena, ArenaParams, Sensing};
use std::path::Path;

/// How close, in sensation units, an entry must be to a bump's centre to find it
/// (issue 10's target for the arena).
pub const WITHIN: f64 = 20.0;

/// The files `arena` writes.
const TRACE: &str = "trace.csv";
const SUMMARY: &str = "summary.json";
const MAP: &str = "map";

/// One run in the arena.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// The arena, its bumps, the walk and the sensors.
    pub sim: ArenaParams,
    /// The seed of the walk and the noise.
    pub seed: u64,
    /// Steps to run.
    pub steps: usize,
    /// The paper's learner.
    pub paper: Params,
    /// The many-rewards learner.
    pub many: Many,
}

impl Default for Experiment {
    /// Issue 10's layout, seed 1, 20 000 steps, the paper's parameters, capacity 16.
    fn default() -> Self {
        Experiment {
            sim: ArenaParams::default(),
            seed: 1,
            steps: 20_000,
            paper: Params::new(),
            many: Many::default(),
        }
    }
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// What was run.
    pub experiment: Experiment,
    /// What the many-rewards learner anticipates at the end.
    pub anticipated: Anticipated,
    /// The paper's six sensations at the end, in the order of [`OUTPUTS`].
    pub paper: Vec<Vec<f64>>,
    /// The true position at every `stride`-th step, from step 0.
    pub drawn: Vec<[f64; 2]>,
    /// The map draws every `stride`-th step ([`plot::stride`] of the steps).
    pub stride: usize,
}

impl Experiment {
    fn validate(&self) -> Result<()> {
        if self.steps == 0 {
            return Err(Error::InvalidOption {
                name: "steps",
                value: "0".into(),
                expected: "at least 1 step".into(),
            });
        }
        self.sim.validate()?;
        self.many.validate()?;
        self.paper.validate()?;
        Ok(())
    }

    /// The names of the sensation's components: `x`, `y` (or `landmark_1`, …), then
    /// `extra_1`, ….
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = match &self.sim.sensing {
            Sensing::Position => vec!["x".into(), "y".into()],
            Sensing::Landmarks(m) => (1..=m.len()).map(|i| format!("landmark_{i}")).collect(),
        };
        names.extend((1..=self.sim.extra_dims).map(|i| format!("extra_{i}")));
        names
    }

    /// Runs it, writing no file; `progress` is told, now and then, the steps done.
    pub fn run(&self, progress: impl FnMut(usize)) -> Result<Outcome> {
        self.run_with(None, progress)
    }

    /// Runs it into `dir` (created if need be): `trace.csv` as the run goes (`t`, the
    /// sensation's components, `reward`: what `anticipate learn` reads), then
    /// `summary.json` and, with `plots` and position sensing, `map.png`/`map.svg`.
    pub fn run_into(
        &self,
        dir: &Path,
        plots: bool,
        progress: impl FnMut(usize),
    ) -> Result<Outcome> {
        self.validate()?;
        std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
        let mut names = vec![TRACE.to_string(), SUMMARY.to_string()];
        if plots && self.sim.sensing == Sensing::Position {
            names.extend([format!("{MAP}.png"), format!("{MAP}.svg")]);
        }
        crate::table::check_outputs(dir, &names)?;
        let mut header = vec!["t".to_string()];
        header.extend(self.names());
        header.push("reward".into());
        let mut trace = CsvFile::create(&dir.join(TRACE), &header)?;
        let outcome = self.run_with(Some(&mut trace), progress)?;
        // Every file is named once all are written (as `act`'s and `koala`'s).
        let mut staged = crate::table::Staged::default();
        trace.stage(&mut staged)?;
        let summary = serde_json::to_string_pretty(&outcome.summary())
            .expect("a JSON value always serializes");
        staged.text(&dir.join(SUMMARY), &(summary + "\n"))?;
        let map = [
            dir.join(format!("{MAP}.png")),
            dir.join(format!("{MAP}.svg")),
        ];
        let mapped = plots && self.sim.sensing == Sensing::Position;
        if mapped {
            outcome.map().stage(dir, MAP, &mut staged)?;
        }
        staged.commit()?;
        if !mapped {
            // An earlier run's map would sit beside this run's files otherwise.
            for p in map.iter().filter(|p| p.is_file()) {
                std::fs::remove_file(p).map_err(Error::io(p))?;
            }
        }
        Ok(outcome)
    }

    fn run_with(
        &self,
        mut trace: Option<&mut CsvFile>,
        mut progress: impl FnMut(usize),
    ) -> Result<Outcome> {
        self.validate()?;
        let dim = self.sim.dims();
        let walk = Arena::new(self.sim.clone(), self.seed)?;
        let mut paper: Anticipator<f64, Vec<f64>> = self.paper.build(vec![0.0; dim])?;
        let mut many = Runner::new(self.many, dim)?;
        let stride = plot::stride(self.steps);
        let mut drawn = Vec::new();
        for (i, s) in walk.take(self.steps).enumerate() {
            if i % stride == 0 {
                drawn.push(s.position);
            }
            if let Some(t) = trace.as_deref_mut() {
                t.field(s.t)?;
                for v in &s.sensation {
                    t.field(v)?;
                }
                t.field(s.reward)?;
                t.end_record()?;
            }
            paper.update(&s.sensation, s.reward)?;
            many.update(i, &s.sensation, s.reward)?;
            if i % 4096 == 0 {
                progress(i);
            }
        }
        progress(self.steps);
        Ok(Outcome {
            experiment: self.clone(),
            anticipated: many.finish(),
            paper: paper.outputs().iter().map(|v| v.to_vec()).collect(),
            drawn,
            stride,
        })
    }
}

impl Outcome {
    /// The true bumps in sensation space: each centre as the robot would sense it without
    /// noise (its informative components only: the read-out ignores the extra ones).
    pub fn truth(&self) -> Vec<Truth> {
        let sim = &self.experiment.sim;
        let mut center = Vec::new();
        sim.bumps
            .iter()
            .map(|b| {
                sim.sense(b.center, &mut center);
                Truth {
                    center: center.clone(),
                    height: b.height,
                }
            })
            .collect()
    }

    /// The many-rewards learner's read-out: each bump found within [`WITHIN`], spurious
    /// entries.
    pub fn read_out(&self) -> ReadOut {
        self.anticipated.read_out(&self.truth(), WITHIN)
    }

    /// The true bump nearest to `v` (on the informative components): its index and the
    /// distance.
    fn nearest(&self, truth: &[Truth], v: &[f64]) -> Option<(usize, f64)> {
        truth
            .iter()
            .enumerate()
            .map(|(i, b)| (i, distance(&b.center, v)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The summary written to summary.json.
    pub fn summary(&self) -> serde_json::Value {
        let e = &self.experiment;
        let names = e.names();
        let truth = self.truth();
        let obj = |v: &[f64]| -> serde_json::Value {
            names
                .iter()
                .zip(v)
                .map(|(n, x)| (n.clone(), serde_json::json!(x)))
                .collect::<serde_json::Map<_, _>>()
                .into()
        };
        let mut paper = serde_json::Map::new();
        for (name, v) in OUTPUTS.iter().zip(&self.paper) {
            let (i, d) = self
                .nearest(&truth, v)
                .map_or((None, None), |(i, d)| (Some(i), Some(d)));
            paper.insert(
                name.to_string(),
                serde_json::json!({
                    "sensation": obj(v),
                    "nearest_bump": i,
                    "nearest_height": i.map(|i| truth[i].height),
                    "distance": d,
                }),
            );
        }
        let Values { k, gamma, l, .. } = Values::of(&e.paper);
        let mut anticipated = self.anticipated.summary(&names);
        anticipated["read_out"] = serde_json::json!(self.read_out());
        serde_json::json!({
            "seed": e.seed,
            "steps": e.steps,
            "parameters": {
                "paper": { "k": k, "gamma": gamma, "l": l, "forgetting": rule_name(&e.paper) },
                "many": e.many.summary(),
            },
            "bumps": e.sim.bumps.iter().map(|b| serde_json::json!({
                "center": { "x": b.center[0], "y": b.center[1] },
                "height": b.height,
                "width": b.width,
            })).collect::<Vec<_>>(),
            "simulator": {
                "size": e.sim.size,
                "speed": e.sim.speed,
                "start": e.sim.start,
                "sensor_noise": e.sim.sensor_noise,
                "reward_noise": e.sim.reward_noise,
                "extra_dims": e.sim.extra_dims,
                "sensing": match &e.sim.sensing {
                    Sensing::Position => serde_json::json!("position"),
                    Sensing::Landmarks(m) => serde_json::json!({ "landmarks": m }),
                },
            },
            "anticipated": anticipated,
            "paper": paper,
        })
    }

    /// The terminal table: what each learner found against the true bumps.
    pub fn table(&self) -> String {
        let e = &self.experiment;
        let truth = self.truth();
        let names = e.names();
        let fmt = |v: &[f64]| {
            let parts: Vec<String> = v.iter().take(2).map(|x| format!("{x:.1}")).collect();
            format!("({})", parts.join(", "))
        };
        let bump = |i: usize| {
            let b = &e.sim.bumps[i];
            format!(
                "{} {}",
                if b.height < 0.0 {
                    "punishment"
                } else {
                    "reward"
                },
                fmt(&b.center)
            )
        };
        let mut s = format!(
            "seed {}, {} steps, sensation ({}); bumps: {}\n",
            e.seed,
            e.steps,
            names.join(", "),
            (0..e.sim.bumps.len())
                .map(|i| format!("{} h={}", bump(i), e.sim.bumps[i].height))
                .collect::<Vec<_>>()
                .join("; ")
        );
        s.push_str(&format!(
            "{:<28} {:>18} {:>8} {:>7}   {:<26} {:>8}\n",
            "learner / output", "where (x, y)", "reward", "visits", "nearest bump", "distance"
        ));
        let a = &self.anticipated;
        for kind in [Kind::Reward, Kind::Punishment] {
            for en in a.ranked(kind) {
                let (near, d) = self
                    .nearest(&truth, &en.sensation)
                    .map_or(("-".into(), "-".into()), |(i, d)| {
                        (bump(i), format!("{d:.1}"))
                    });
                s.push_str(&format!(
                    "{:<28} {:>18} {:>8.3} {:>7}   {:<26} {:>8}\n",
                    format!("many: {}", kind.name()),
                    fmt(&en.sensation),
                    en.reward,
                    en.visits,
                    near,
                    d
                ));
            }
        }
        for (name, v) in OUTPUTS.iter().zip(&self.paper) {
            let (near, d) = self
                .nearest(&truth, v)
                .map_or(("-".into(), "-".into()), |(i, d)| {
                    (bump(i), format!("{d:.1}"))
                });
            s.push_str(&format!(
                "{:<28} {:>18} {:>8} {:>7}   {:<26} {:>8}\n",
                format!("paper: {name}"),
                fmt(v),
                "-",
                "-",
                near,
                d
            ));
        }
        let ro = self.read_out();
        s.push_str(&format!(
            "many rewards: {}/{} bumps found within {WITHIN}, {} spurious entries (|reward| ≥ {})\n",
            ro.found.iter().filter(|f| f.is_some()).count(),
            truth.len(),
            ro.spurious,
            crate::anticipated::READ_OUT
        ));
        s
    }

    /// The map: the path, the true bumps, the anticipated rewards and punishments, and the
    /// paper's per-component desired extremes.
    pub fn map(&self) -> Map {
        let e = &self.experiment;
        let discs = |positive: bool, color| Discs {
            name: format!(
                "true {} (radius = its width)",
                if positive { "reward" } else { "punishment" }
            ),
            discs: e
                .sim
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
        let xy = |v: &[f64]| (v[0], v[1]);
        let a = &self.anticipated;
        let entries = |kind: Kind, strong: bool| -> Vec<(f64, f64)> {
            a.ranked(kind)
                .into_iter()
                .filter(|en| (en.reward.abs() >= crate::anticipated::READ_OUT) == strong)
                .map(|en| xy(&en.sensation))
                .collect()
        };
        let mut markers = vec![
            Markers {
                name: "anticipated reward (many)".into(),
                points: entries(Kind::Reward, true),
                shape: Shape::Dot,
                color: BLUE,
            },
            Markers {
                name: "anticipated punishment (many)".into(),
                points: entries(Kind::Punishment, true),
                shape: Shape::Square,
                color: RED,
            },
        ];
        let weak: Vec<(f64, f64)> = entries(Kind::Reward, false)
            .into_iter()
            .chain(entries(Kind::Punishment, false))
            .collect();
        if !weak.is_empty() {
            markers.push(Markers {
                name: "entry weaker than 0.2 (not read out)".into(),
                points: weak,
                shape: Shape::Dot,
                color: plot::faded(plot::GREY),
            });
        }
        let l = Values::of(&e.paper).l;
        markers.push(Markers {
            name: format!("paper's desired max (l = {l}), per component"),
            points: vec![xy(&self.paper[2])],
            shape: Shape::Cross,
            color: BLUE,
        });
        markers.push(Markers {
            name: format!("paper's desired min (l = −{l}), per component"),
            points: vec![xy(&self.paper[3])],
            shape: Shape::Cross,
            color: GREEN,
        });
        let mut disc_sets = vec![discs(true, BLUE)];
        if e.sim.bumps.iter().any(|b| b.height < 0.0) {
            disc_sets.push(discs(false, RED));
        }
        Map {
            title: format!(
                "Where are the rewards? Whole vectors (many) against per-component extremes (paper) (seed {})",
                e.seed
            ),
            x_label: "x (position units)".into(),
            y_label: "y (position units)".into(),
            size: e.sim.size,
            path: (
                format!("path ({} steps)", e.steps),
                self.drawn.iter().map(|p| (p[0], p[1])).collect(),
            ),
            discs: disc_sets,
            markers,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 10's target for the arena's default layout: every reward and punishment within
    /// 20 of its place and no spurious entry, in at least 9 of 10 seeds (20 000 steps).
    #[test]
    fn the_default_layout_is_found_in_at_least_9_of_10_seeds() {
        let mut good = 0;
        for seed in 1..=10 {
            let outcome = Experiment {
                seed,
                ..Experiment::default()
            }
            .run(|_| {})
            .unwrap();
            let ro = outcome.read_out();
            eprintln!("seed {seed}: {ro:?}");
            good += usize::from(ro.all_found_and_nothing_else());
        }
        eprintln!("{good}/10");
        assert!(good >= 9, "{good}/10");
    }

    /// Where the per-component extremes pair coordinates wrongly: with issue 10's layout the
    /// paper's desired_max is nearest to the punishment (seed 1).
    #[test]
    fn the_papers_desired_max_lands_on_the_punishment() {
        let outcome = Experiment::default().run(|_| {}).unwrap();
        let summary = outcome.summary();
        let max = &summary["paper"]["desired_max"];
        assert_eq!(max["nearest_height"].as_f64(), Some(-1.0), "{max}");
        assert!(max["distance"].as_f64().unwrap() < 40.0, "{max}");
        assert!(max["sensation"]["x"].is_number() && max["sensation"]["y"].is_number());
    }

    /// Extra dimensions are named, and the read-out measures the informative ones.
    #[test]
    fn extra_dimensions_are_named_extra_1_and_so_on() {
        let e = Experiment {
            sim: ArenaParams {
                extra_dims: 2,
                ..ArenaParams::default()
            },
            steps: 3000,
            ..Experiment::default()
        };
        assert_eq!(e.names(), ["x", "y", "extra_1", "extra_2"]);
        let summary = e.run(|_| {}).unwrap().summary();
        for list in ["rewards", "punishments"] {
            for entry in summary["anticipated"][list].as_array().unwrap() {
                let keys: Vec<&String> = entry["sensation"].as_object().unwrap().keys().collect();
                assert_eq!(keys.len(), 4, "{entry}");
            }
        }
    }

    #[test]
    fn zero_steps_and_bad_capacities_are_refused_by_name() {
        let name = |e: Experiment| match e.run(|_| {}) {
            Err(Error::InvalidOption { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            name(Experiment {
                steps: 0,
                ..Experiment::default()
            }),
            "steps"
        );
        let many = Many {
            capacity: 100,
            ..Many::default()
        };
        assert_eq!(
            name(Experiment {
                many,
                ..Experiment::default()
            }),
            "capacity"
        );
    }
}
