//! The report: compare.csv (one row per run), compare.md (the best setting of each method
//! per task, then every setting) and the figures.

use super::curves::{Curve, CurveChart};
use super::map::ArenaMap;
use super::memory::{bytes, Line, MemoryChart};
use super::readout::Found;
use super::style::{color, stroke};
use super::{Comparison, Method, Setting, Summary, Task, MAX_ENTRIES};
use crate::error::{Error, Result};
use crate::plot::Stroke;
use crate::table::{CsvFile, Staged};
use anticipate::{Kind, ManyParams};
use anticipate_sim::Arena;
use std::fmt::Write as _;
use std::path::Path;

/// The columns of compare.csv.
const HEADER: [&str; 14] = [
    "task",
    "dims",
    "method",
    "setting",
    "seed",
    "samples_to_anticipate",
    "error",
    "spurious",
    "readout",
    "bytes",
    "ns_per_update",
    "needs_bytes",
    "closest_pass",
    "targets",
];

/// A read-out as written in compare.csv: its coordinates joined by `:`, a punishment
/// prefixed by `p`, the level after `@` for the learners that have one (and the height of
/// a true bump) (`60.0`,
/// `110.0:390.0@0.98`, `p380.0:400.0@-0.95`).
pub fn format_found(f: &Found) -> String {
    let at: Vec<String> = f.at.iter().map(|v| format!("{v:.1}")).collect();
    let mut s = String::new();
    if f.kind == Kind::Punishment {
        s.push('p');
    }
    s.push_str(&at.join(":"));
    if let Some(l) = f.level {
        let _ = write!(s, "@{l:.2}");
    }
    s
}

impl Comparison {
    /// Writes compare.csv, compare.md and the figures (PNG and SVG) into `dir`, created if
    /// need be, every file named once all are written (`Staged`): a run stopped while
    /// writing them leaves the folder's files of before, not some of each run.
    pub fn write(&self, dir: &Path) -> Result<()> {
        use crate::plot::stage_figure;
        std::fs::create_dir_all(dir).map_err(Error::io(dir))?;
        let mut staged = Staged::default();
        self.csv(&dir.join("compare.csv"))?.stage(&mut staged)?;
        staged.text(&dir.join("compare.md"), &self.markdown())?;
        for (stem, chart) in self.curve_charts() {
            stage_figure(&chart, dir, &stem, &mut staged)?;
        }
        stage_figure(&self.memory_chart(), dir, "memory-vs-dims", &mut staged)?;
        if let Some(map) = self.arena_map()? {
            stage_figure(&map, dir, "arena-map", &mut staged)?;
        }
        staged.commit()
    }

    /// Memory against D: one setting of each method that the grid has, on the robot.
    fn memory_chart(&self) -> MemoryChart {
        let all = self.summaries();
        let mut lines = Vec::new();
        for setting in [
            Setting::anticipate(400.0, 0.9),
            Setting::Many(ManyParams::new()),
            Setting::TdReward {
                bins: 25,
                alpha: 0.5,
            },
            Setting::QLearning {
                bins: 25,
                alpha: 0.5,
            },
            Setting::Tiles {
                tilings: 8,
                tiles: 10,
            },
            Setting::Doya {
                centers: 20,
                tau: 2.0,
            },
        ] {
            let points: Vec<(usize, f64, bool)> = all
                .iter()
                .filter(|s| s.setting == setting && matches!(s.task, Task::Robot { .. }))
                .map(|s| match &s.too_big {
                    Some(t) => (s.task.dims(), t.bytes, false),
                    None => (s.task.dims(), s.bytes, true),
                })
                .collect();
            if !points.is_empty() {
                lines.push(Line {
                    name: format!("{} ({setting})", setting.method()),
                    color: color(setting.method()),
                    points,
                });
            }
        }
        MemoryChart {
            title: "Learned state against sensation dimensions (robot + D−1 noise dimensions)"
                .into(),
            lines,
            cap: MAX_ENTRIES as f64 * 8.0,
        }
    }

    /// The arena's map for seed 1: the walk, the bumps, and the read-outs at the end of
    /// `many` (its defaults) and of the paper's system (its best setting on the arena).
    fn arena_map(&self) -> Result<Option<ArenaMap>> {
        let (task, seed) = (Task::Arena { noise: 0 }, 1);
        let best = self.best();
        let ours = best
            .iter()
            .find(|b| b.task == task && b.setting.method() == Method::Anticipate)
            .map(|b| b.setting.clone());
        let (mut readouts, mut names) = (Vec::new(), Vec::new());
        for (label, setting) in [
            ("many", Some(Setting::Many(ManyParams::new()))),
            ("paper's system", ours),
        ] {
            let Some(setting) = setting else { continue };
            let run = self
                .runs
                .iter()
                .find(|r| r.task == task && r.seed == seed && r.setting == setting);
            if let Some(Ok(m)) = run.map(|r| &r.result) {
                names.push(format!("{label} ({setting})"));
                readouts.push((label.to_string(), setting.method(), m.readout.clone()));
            }
        }
        if readouts.is_empty() {
            return Ok(None);
        }
        let budget = task.budget(self.budget);
        let size = task.arena(seed).size;
        let walk = Arena::new(task.arena(seed), seed)?;
        Ok(Some(ArenaMap {
            title: format!(
                "arena, seed {seed}, after {budget} samples: {}",
                names.join(", ")
            ),
            path: walk.take(budget).map(|x| x.position).collect(),
            targets: task.targets(seed),
            tolerance: task.tolerance(),
            size,
            readouts,
        }))
    }

    /// Writes one CSV row per run into `path`.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        self.csv(path)?.finish()
    }

    /// [`Comparison::write_csv`]'s file, written and not yet named.
    fn csv(&self, path: &Path) -> Result<CsvFile> {
        let mut csv = CsvFile::create(path, &HEADER.map(String::from))?;
        for r in &self.runs {
            // The true bumps of the run's seed, written as its read-outs are.
            let targets: Vec<String> = r
                .task
                .targets(r.seed)
                .into_iter()
                .map(|t| {
                    let kind = if t.height > 0.0 {
                        Kind::Reward
                    } else {
                        Kind::Punishment
                    };
                    format_found(&Found {
                        at: t.at,
                        kind,
                        level: Some(t.height),
                    })
                })
                .collect();
            csv.field(r.task)?;
            csv.field(r.task.dims())?;
            csv.field(r.setting.method())?;
            csv.field(&r.setting)?;
            csv.field(r.seed)?;
            match &r.result {
                Ok(m) => {
                    let readout: Vec<String> = m.readout.iter().map(format_found).collect();
                    csv.field(
                        m.samples_to_anticipate
                            .map_or(String::new(), |v| v.to_string()),
                    )?;
                    csv.field(format_args!("{:.2}", m.error))?;
                    csv.field(m.spurious)?;
                    csv.field(readout.join(" "))?;
                    csv.field(m.bytes)?;
                    csv.field(format_args!("{:.1}", m.ns_per_update))?;
                    csv.field("")?;
                    csv.field(format_args!("{:.1}", m.closest_pass))?;
                }
                Err(t) => {
                    for _ in 0..6 {
                        csv.field("")?;
                    }
                    csv.field(format_args!("{:.0}", t.bytes))?;
                    csv.field("")?;
                }
            }
            csv.field(targets.join(" "))?;
            csv.end_record()?;
        }
        Ok(csv)
    }

    /// The median ns per update of the paper's system at k = 400, γ = 0.9 on each task: the
    /// reference of the tables' ratios (timed in the same process, on the same samples).
    fn reference_ns(&self) -> Vec<(Task, f64)> {
        let reference = Setting::anticipate(400.0, 0.9);
        self.summaries()
            .into_iter()
            .filter(|s| s.setting == reference)
            .map(|s| (s.task, s.ns))
            .collect()
    }

    /// One table row of a summary.
    fn row(&self, b: &Summary, reference: &[(Task, f64)]) -> String {
        let ratio = reference
            .iter()
            .find(|(t, _)| *t == b.task)
            .map_or(String::from("-"), |(_, ns)| format!("{:.2}", b.ns / ns));
        let head = format!(
            "| {} | {} | {} | {} |",
            b.task,
            b.task.dims(),
            b.setting.method(),
            b.setting
        );
        match &b.too_big {
            Some(t) => format!(
                "{head} not run ({}): {:.3e} entries, {} | | | | | | | |",
                t.why,
                t.entries,
                bytes(t.bytes)
            ),
            None => format!(
                "{head} {}/{} | {}/{} | {} | {:.1} / {:.1} | {:.1} | {} | {:.0} | {ratio} |",
                b.anticipated,
                self.seeds,
                b.at_end,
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
            "Seeds 1–{}, {} samples per run on the corridors ({} in the arena); read-outs every {} samples ({} in the arena); anticipated = every bump with a read-out of its kind within {} ({} in the arena) and no spurious read-out.\n",
            self.seeds,
            self.budget,
            Task::Arena { noise: 0 }.budget(self.budget),
            Task::Robot { noise: 0 }.every(),
            Task::Arena { noise: 0 }.every(),
            Task::Robot { noise: 0 }.tolerance(),
            Task::Arena { noise: 0 }.tolerance(),
        );
        let reference = self.reference_ns();
        let _ = writeln!(s, "ns/update: median over the seeds of wall-clock blocks of updates; *ratio*: to the paper's system at k=400 γ=0.9 on the same task and samples, in the same run.\n");
        let _ = writeln!(s, "### Best setting of each method, per task\n");
        let _ = writeln!(s, "| task | D | method | setting | seeds anticipated | at the end | median samples to anticipate | error at end, mean / max | spurious at end | bytes | ns/update | ratio |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
        for b in self.best() {
            let _ = writeln!(s, "{}", self.row(&b, &reference));
        }
        let _ = writeln!(s, "\n### Every setting (sensitivity)\n");
        let _ = writeln!(s, "| task | D | method | setting | seeds anticipated | at the end | median samples | error mean / max | spurious | bytes | ns/update | ratio |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
        for b in self.summaries() {
            let _ = writeln!(s, "{}", self.row(&b, &reference));
        }
        s
    }

    /// Error against samples on each task without noise dimensions and on arena+2, each
    /// with its file stem: the best setting of each method, its mean over the seeds and
    /// their range.
    fn curve_charts(&self) -> Vec<(String, CurveChart)> {
        let best = self.best();
        let mut present: Vec<Task> = Vec::new();
        for r in &self.runs {
            if !present.contains(&r.task) {
                present.push(r.task);
            }
        }
        present
            .into_iter()
            .filter(|t| t.noise() == 0 || *t == Task::Arena { noise: 2 })
            .map(|task| {
                let (every, budget) = (task.every(), task.budget(self.budget));
                let curves = best
                    .iter()
                    .filter(|b| b.task == task)
                    .map(|b| {
                        let seeds: Vec<&[f64]> = self
                            .runs
                            .iter()
                            .filter(|r| r.task == task && r.setting == b.setting)
                            .filter_map(|r| r.result.as_ref().ok())
                            .map(|m| m.curve.as_slice())
                            .collect();
                        let points = b
                            .curve
                            .iter()
                            .enumerate()
                            .map(|(i, mean)| {
                                let at = seeds.iter().filter_map(|c| c.get(i).copied());
                                let lo = at.clone().fold(f64::INFINITY, f64::min);
                                let hi = at.fold(f64::NEG_INFINITY, f64::max);
                                (((i + 1) * every).min(budget) as f64, *mean, lo, hi)
                            })
                            .collect();
                        Curve {
                            name: format!("{} ({})", b.setting.method(), b.setting),
                            color: color(b.setting.method()),
                            dashed: stroke(b.setting.method()) == Stroke::Dashed,
                            points,
                        }
                    })
                    .collect();
                let span = 500.0 * (task.informative() as f64).sqrt();
                (
                    format!("error-vs-samples-{task}"),
                    CurveChart {
                        title: format!(
                            "{task}: location error of each method's read-out (best setting; mean and range over {} seed{})",
                            self.seeds,
                            if self.seeds == 1 { "" } else { "s" }
                        ),
                        x_max: budget as f64,
                        y_max: span * 1.05,
                        tolerance: task.tolerance(),
                        curves,
                    },
                )
            })
            .collect()
    }
}
