//! The guide to the parameters (`docs/parameters.md`, issue 11): the paper's absolute k and
//! l against the scale-free ones on logs of four scales, and what each parameter does.
//!
//! Each log is a simulator's (`crates/anticipate-sim`, as `anticipate simulate` writes it),
//! learned row by row without a time column (γ per row). The scale-free learner measures
//! the ranges of the reward and of each column over the whole log first, as
//! `anticipate learn --scale-free` does.

use crate::error::Result;
use crate::plot::{faded, Chart, Mark, Series, Stroke, BLUE, GREEN, RED};
use anticipate::{Anticipator, Params, ScaleFree};
use anticipate_sim::{
    Furnace, FurnaceParams, Koala, KoalaParams, MountainCar, MountainCarParams, Pendulum,
    PendulumParams, RewardedState, Row,
};
use anticipate_stream::scales::measured;
use anticipate_stream::seen::few_digits as short;
use std::fmt::Write as _;
use std::path::Path;

/// A log in memory: its rows (sensation, reward), its column names and its ground truth
/// (each rewarded state's interval per column).
#[derive(Debug)]
pub struct Log {
    /// The simulator's name, as `anticipate simulate` spells it.
    pub name: &'static str,
    /// Sensation column names.
    pub columns: Vec<&'static str>,
    /// Sensations.
    pub xs: Vec<Vec<f64>>,
    /// Rewards.
    pub rewards: Vec<f64>,
    /// Rewarded states: (low, high) per column.
    pub truth: Vec<Vec<(f64, f64)>>,
}

fn collect<const N: usize>(
    name: &'static str,
    columns: &[&'static str],
    rows: impl Iterator<Item = Row<N>>,
    n: usize,
    truth: Vec<RewardedState<N>>,
) -> Log {
    let (mut xs, mut rewards) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for row in rows.take(n) {
        xs.push(row.sensation.to_vec());
        rewards.push(row.reward);
    }
    Log {
        name,
        columns: columns.to_vec(),
        xs,
        rewards,
        truth: truth
            .iter()
            .map(|t| (0..N).map(|j| (t.low[j], t.high[j])).collect())
            .collect(),
    }
}

/// The four logs of `seed`: the robot (4000 rows, as `anticipate koala`), the pendulum, the
/// mountain car and the furnace (20 000 rows each).
pub fn logs(seed: u64) -> Result<Vec<Log>> {
    let sim = |e: anticipate_sim::ParamError| crate::error::Error::Simulator(e);
    let koala = KoalaParams::default();
    let pendulum = PendulumParams::default();
    let car = MountainCarParams::default();
    let furnace = FurnaceParams::default();
    Ok(vec![
        collect(
            "koala",
            &["distance"],
            Koala::new(koala.clone(), seed).map_err(sim)?.map(Row::from),
            4000,
            koala.rewarded_states(),
        ),
        collect(
            "pendulum",
            &["cos_theta", "sin_theta", "theta_dot"],
            Pendulum::new(pendulum.clone(), seed).map_err(sim)?,
            20_000,
            vec![pendulum.rewarded_state()],
        ),
        collect(
            "mountain-car",
            &["position", "velocity"],
            MountainCar::new(car.clone(), seed).map_err(sim)?,
            20_000,
            vec![car.rewarded_state()],
        ),
        collect(
            "furnace",
            &["temperature"],
            Furnace::new(furnace.clone(), seed).map_err(sim)?,
            20_000,
            vec![furnace.rewarded_state()],
        ),
    ])
}

impl Log {
    /// The spread of the reward (max − median) and the range of each column, as `learn
    /// --scale-free` measures them (a spread of 0 taken as 1).
    pub fn spreads(&self) -> (f64, Vec<f64>) {
        measured(&self.xs, &self.rewards)
    }

    /// The distance of `s` to the nearest rewarded state, each column in units of its range
    /// (so 0.05 is 5 % of the range), Euclidean over the columns.
    pub fn error(&self, s: &[f64]) -> f64 {
        let (_, spreads) = self.spreads();
        self.truth
            .iter()
            .map(|t| {
                t.iter()
                    .zip(s)
                    .zip(&spreads)
                    .map(|((&(lo, hi), &v), &d)| {
                        let e = if v < lo {
                            lo - v
                        } else if v > hi {
                            v - hi
                        } else {
                            0.0
                        };
                        (e / d).powi(2)
                    })
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Learns the whole log; returns the learner and the trace of column 0's desired,
    /// desired_max and desired_min.
    pub fn learn(
        &self,
        mut a: Anticipator<f64, Vec<f64>>,
    ) -> (Anticipator<f64, Vec<f64>>, Vec<[f64; 3]>) {
        let mut trace = Vec::with_capacity(self.xs.len());
        for (x, &r) in self.xs.iter().zip(&self.rewards) {
            a.update(x, r).expect("finite simulator rows");
            trace.push([a.desired()[0], a.desired_max()[0], a.desired_min()[0]]);
        }
        (a, trace)
    }

    /// The paper's learner (absolute parameters) for this log.
    pub fn absolute(&self, p: Params) -> Result<Anticipator<f64, Vec<f64>>> {
        Ok(p.build(vec![0.0; self.columns.len()])?)
    }

    /// The scale-free learner for this log, its ranges measured over the whole log.
    pub fn scale_free(&self, p: ScaleFree) -> Result<Anticipator<f64, Vec<f64>>> {
        let (r, cols) = self.spreads();
        Ok(p.build(r, &cols, vec![0.0; self.columns.len()])?)
    }
}

/// What a learner found on a log: the error of the desired sensation and, for the robot's
/// two boxes, of the extremes (each box's own nearest extreme).
#[derive(Clone, Copy, Debug)]
pub struct Found {
    /// Error of the desired sensation (units of the ranges).
    pub desired: f64,
    /// The larger of the two extremes' errors to their nearest rewarded state.
    pub extremes: f64,
}

/// Column 0's desired sensation, desired_max and desired_min after each row.
type Trace = Vec<[f64; 3]>;

/// A learner after a whole log, its trace, and the codes of the warnings it gives.
type Learned = (Anticipator<f64, Vec<f64>>, Trace, Vec<String>);

/// A rewarded state counts as found within this error (5 % of each column's range).
pub const FOUND_WITHIN: f64 = 0.05;

fn found(log: &Log, a: &Anticipator<f64, Vec<f64>>) -> Found {
    Found {
        desired: log.error(a.desired()),
        extremes: log.error(a.desired_max()).max(log.error(a.desired_min())),
    }
}

/// Runs the guide's measurements over `seeds` and writes its table (`parameters.md`) and
/// figures into `out`; returns the table.
pub fn run(out: &Path, seeds: u64) -> Result<String> {
    run_with_progress(out, seeds, |_| {})
}

/// The runs [`run_with_progress`] reports: each seed's four logs under the two learners
/// (8), then under the four k of the sensitivity table (1, the four logs together).
pub fn runs(seeds: u64) -> u64 {
    seeds.saturating_mul(9)
}

/// [`run`], calling `progress` with the runs done so far, of [`runs`]`(seeds)`.
pub fn run_with_progress(out: &Path, seeds: u64, mut progress: impl FnMut(u64)) -> Result<String> {
    std::fs::create_dir_all(out).map_err(crate::error::Error::io(out))?;
    // Every file is named once all are written: a run stopped half-way leaves the folder
    // of before (a cold test of `compare`, `study` and this had found mixes of two runs).
    let mut staged = crate::table::Staged::default();
    let mut table = String::new();
    let _ = writeln!(
        table,
        "Seeds 1–{seeds}; error = distance to the rewarded state, each column in units of its range; found = error ≤ {FOUND_WITHIN}.\n\n| log | learner | k (seed 1) | l (column 0, seed 1) | desired found | desired error (median) | both extremes found | extremes error (median) |\n|---|---|---|---|---|---|---|---|"
    );
    // Seed 1 of each log with the traces of column 0: the paper's, then the scale-free.
    let mut first: Vec<(Log, Trace, Trace)> = Vec::new();
    let names = ["koala", "pendulum", "mountain-car", "furnace"];
    let mut done = 0;
    for (i, name) in names.iter().enumerate() {
        for (label, scale_free) in [("paper (absolute)", false), ("scale-free", true)] {
            let mut finds = Vec::new();
            let mut params = None;
            for seed in 1..=seeds {
                let log = logs(seed)?.swap_remove(i);
                let a = if scale_free {
                    log.scale_free(ScaleFree::new())?
                } else {
                    log.absolute(Params::new())?
                };
                let (a, trace) = log.learn(a);
                if seed == 1 {
                    params = Some((a.params().k, a.l_of(0).unwrap_or(f64::NAN)));
                }
                finds.push(found(&log, &a));
                done += 1;
                progress(done);
                if seed == 1 {
                    match first.iter_mut().find(|(l, _, _)| l.name == *name) {
                        Some(entry) => entry.2 = trace,
                        None => first.push((log, trace, Vec::new())),
                    }
                }
            }
            let median = |mut v: Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            let d: Vec<f64> = finds.iter().map(|f| f.desired).collect();
            let e: Vec<f64> = finds.iter().map(|f| f.extremes).collect();
            let (k, l) = params.unwrap_or((f64::NAN, f64::NAN));
            let _ = writeln!(
                table,
                "| {name} | {label} | {} | {} | {}/{seeds} | {:.3} | {}/{seeds} | {:.3} |",
                short(k),
                short(l),
                d.iter().filter(|&&x| x <= FOUND_WITHIN).count(),
                median(d.clone()),
                e.iter().filter(|&&x| x <= FOUND_WITHIN).count(),
                median(e.clone()),
            );
        }
    }
    let _ = writeln!(
        table,
        "\n### Sensitivity: desired found (of {seeds}) against k·Δr, scale-free, l·ΔS = 50, γ = 0.9 per row\n\n| log | k·Δr = 40 | 400 | 4000 | 40000 |\n|---|---|---|---|---|"
    );
    let ks = [40.0, 400.0, 4000.0, 40000.0];
    // One seed's logs at a time (~4 MB): memory does not grow with the seeds.
    let mut hits = [[0usize; 4]; 4];
    for seed in 1..=seeds {
        for (i, log) in logs(seed)?.iter().enumerate() {
            for (j, &k) in ks.iter().enumerate() {
                let (a, _) = log.learn(log.scale_free(ScaleFree::new().k_range(k))?);
                hits[i][j] += usize::from(found(log, &a).desired <= FOUND_WITHIN);
            }
        }
        done += 1;
        progress(done);
    }
    for (i, name) in names.iter().enumerate() {
        let mut row = format!("| {name} |");
        for h in hits[i] {
            let _ = write!(row, " {h}/{seeds} |");
        }
        let _ = writeln!(table, "{row}");
    }
    table.push_str(&choices(out, &logs(1)?, &mut staged)?);
    table.push_str(&dominance());
    for (log, paper, free) in &first {
        figure(log, paper, free).stage(out, &format!("trace-{}", log.name), &mut staged)?;
    }
    staged.text(&out.join("parameters.md"), &table)?;
    let written = staged.names();
    staged.commit()?;
    // Figures of an earlier run that this one did not remake would pass for its own.
    if let Ok(entries) = std::fs::read_dir(out) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            let ours = name.starts_with("choice-") || name.starts_with("trace-");
            let figure = name.ends_with(".png") || name.ends_with(".svg");
            // Only files: a link, a pipe or a folder under such a name is not a figure
            // this command drew (a cold test saw links and pipes removed).
            let file = std::fs::symlink_metadata(e.path()).is_ok_and(|m| m.is_file());
            if ours && figure && file && !written.contains(&name) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(table)
}

/// Column 0's desired sensation and extremes over the log, the paper's parameters faded,
/// the scale-free ones bold, the rewarded states marked.
fn figure(log: &Log, paper: &[[f64; 3]], free: &[[f64; 3]]) -> Chart {
    let (_, spreads) = log.spreads();
    let lo = log.xs.iter().map(|x| x[0]).fold(f64::INFINITY, f64::min);
    let pad = 0.05 * spreads[0];
    let n = paper.len();
    let stride = crate::plot::stride(n);
    let series = |trace: &[[f64; 3]], which: usize, name: &str, color, stroke| Series {
        name: name.to_string(),
        points: trace
            .iter()
            .enumerate()
            .step_by(stride)
            .map(|(t, v)| (t as f64, v[which]))
            .collect(),
        stroke,
        color,
    };
    let mut all = Vec::new();
    for (trace, tag, fade) in [(paper, "paper", true), (free, "scale-free", false)] {
        let c = |c| if fade { faded(c) } else { c };
        let stroke = if fade { Stroke::Dashed } else { Stroke::Solid };
        all.push(series(
            trace,
            0,
            &format!("desired ({tag})"),
            c(BLUE),
            stroke,
        ));
        all.push(series(
            trace,
            1,
            &format!("desired_max ({tag})"),
            c(RED),
            stroke,
        ));
        all.push(series(
            trace,
            2,
            &format!("desired_min ({tag})"),
            c(GREEN),
            stroke,
        ));
    }
    let marks = log
        .truth
        .iter()
        .map(|t| Mark {
            at: 0.5 * (t[0].0 + t[0].1),
            label: "rewarded".into(),
            horizontal: true,
        })
        .collect();
    Chart {
        title: format!(
            "{}: {} learned, paper's k, l (dashed) and scale-free (solid), seed 1",
            log.name, log.columns[0]
        ),
        x_label: "row".into(),
        y_label: log.columns[0].into(),
        x_range: (0.0, n as f64),
        y_range: (lo - pad, lo + spreads[0] + pad),
        series: all,
        marks,
    }
}

/// One parameter varied from a good value to bad ones, on one log.
struct Choice {
    /// The parameter (`k`, `memory`, `l`, `rule`): names the figure.
    parameter: &'static str,
    /// The log (its name).
    log: &'static str,
    /// The values, each with its learner's parameters; the first is the good one.
    values: Vec<(String, Learner)>,
}

/// A learner's parameters: absolute, or scale-free (one l per column, from the log's ranges).
#[derive(Clone, Copy)]
enum Learner {
    Absolute(Params),
    Free(ScaleFree),
}

/// The learner of `p` on `log`, and the warnings the summary of `anticipate learn` gives
/// on it (the stream crate's `Seen`, replayed row by row).
fn learn_with_warnings(log: &Log, p: Learner) -> Result<Learned> {
    let dim = log.columns.len();
    let mut a = match p {
        Learner::Absolute(p) => log.absolute(p)?,
        Learner::Free(p) => log.scale_free(p)?,
    };
    let mut seen = anticipate_stream::seen::Seen::new(dim, 0);
    let mut trace = Vec::with_capacity(log.xs.len());
    for (x, &r) in log.xs.iter().zip(&log.rewards) {
        a.update(x, r).expect("finite simulator rows");
        seen.push(x, r, 1.0, None, &a);
        trace.push([a.desired()[0], a.desired_max()[0], a.desired_min()[0]]);
    }
    let names: Vec<String> = log.columns.iter().map(|c| c.to_string()).collect();
    let warnings = seen
        .warnings(&names, "reward", &a, None, None)
        .into_iter()
        .map(|w| w.warning.to_string())
        .collect();
    Ok((a, trace, warnings))
}

/// Good and bad choices of each parameter on the robot and on a log of another scale: a
/// table of what is found and which warnings the summary gives, and a figure per choice.
fn choices(out: &Path, logs: &[Log], staged: &mut crate::table::Staged) -> Result<String> {
    let by = |name: &str| logs.iter().find(|l| l.name == name).expect("the four logs");
    let absolute = Learner::Absolute;
    let paper = Params::new();
    let gamma = |g: f64| absolute(paper.forgetting(anticipate::Forgetting::Discount { gamma: g }));
    let free = |k_range: f64, l_range: f64, g: f64| {
        Learner::Free(
            ScaleFree::new()
                .k_range(k_range)
                .l_range(l_range)
                .forgetting(anticipate::Forgetting::Discount { gamma: g }),
        )
    };
    let list = vec![
        Choice {
            parameter: "k",
            log: "furnace",
            values: vec![
                ("k·Δr = 400 (scale-free)".into(), free(400.0, 50.0, 0.9)),
                (
                    "k·Δr = 8 (≈ the paper's k = 400)".into(),
                    free(8.0, 50.0, 0.9),
                ),
                ("k·Δr = 0.5".into(), free(0.5, 50.0, 0.9)),
            ],
        },
        Choice {
            parameter: "k",
            log: "koala",
            values: vec![
                ("k = 400 (paper)".into(), absolute(paper)),
                ("k = 8".into(), absolute(paper.k(8.0))),
                ("k = 0.5".into(), absolute(paper.k(0.5))),
            ],
        },
        Choice {
            parameter: "memory",
            log: "koala",
            values: vec![
                ("γ = 0.9 (9.5 rows)".into(), absolute(paper)),
                ("γ = 0.5 (1.4 rows)".into(), gamma(0.5)),
                ("γ = 0.9999 (10 000 rows)".into(), gamma(0.9999)),
            ],
        },
        Choice {
            parameter: "memory",
            log: "pendulum",
            values: vec![
                ("γ = 0.9 (9.5 rows)".into(), absolute(paper)),
                ("γ = 0.5 (1.4 rows)".into(), gamma(0.5)),
                ("γ = 0.9999 (10 000 rows)".into(), gamma(0.9999)),
            ],
        },
        Choice {
            parameter: "l",
            log: "koala",
            values: vec![
                ("l·range = 50 (paper)".into(), absolute(paper)),
                ("l·range = 0.5".into(), absolute(paper.l(0.001))),
                ("l·range = 50 000".into(), absolute(paper.l(100.0))),
            ],
        },
        Choice {
            parameter: "l",
            log: "furnace",
            values: vec![
                ("l·range = 50, scale-free".into(), free(400.0, 50.0, 0.9)),
                ("l·range = 0.5, scale-free".into(), free(400.0, 0.5, 0.9)),
            ],
        },
        Choice {
            parameter: "rule",
            log: "koala",
            values: vec![
                ("discount".into(), absolute(paper)),
                (
                    "power (eq. (6) as printed)".into(),
                    absolute(paper.forgetting(anticipate::Forgetting::Power { gamma: 0.9 })),
                ),
            ],
        },
    ];
    let mut md = String::from(
        "\n### One parameter at a time (seed 1)\n\n| parameter | log | choice | k | γ | l | desired error | extremes error | warnings |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let colours = [BLUE, RED, GREEN];
    for c in &list {
        let log = by(c.log);
        let mut series = Vec::new();
        for (i, (label, p)) in c.values.iter().enumerate() {
            let (a, trace, warnings) = learn_with_warnings(log, *p)?;
            let p = a.params();
            let l = a.l_of(0).unwrap_or(p.l);
            let f = found(log, &a);
            let _ = writeln!(
                md,
                "| {} | {} | {label} | {} | {} | {} | {:.3} | {:.3} | {} |",
                c.parameter,
                c.log,
                short(p.k),
                short(p.forgetting.gamma()),
                short(l),
                f.desired,
                f.extremes,
                if warnings.is_empty() {
                    "none".to_string()
                } else {
                    warnings.join(", ")
                }
            );
            let stride = crate::plot::stride(trace.len());
            let colour = colours[i % colours.len()];
            let stroke = if i == 0 {
                Stroke::Solid
            } else {
                Stroke::Dashed
            };
            for (which, what) in [(1, "max"), (2, "min")] {
                series.push(Series {
                    name: if which == 1 {
                        label.clone()
                    } else {
                        String::new()
                    },
                    points: trace
                        .iter()
                        .enumerate()
                        .step_by(stride)
                        .map(|(t, v)| (t as f64, v[which]))
                        .collect(),
                    stroke,
                    color: if what == "max" { colour } else { faded(colour) },
                });
            }
        }
        let (_, spreads) = log.spreads();
        let lo = log.xs.iter().map(|x| x[0]).fold(f64::INFINITY, f64::min);
        let pad = 0.05 * spreads[0];
        Chart {
            title: format!(
                "{}: {} (desired_max, and desired_min faded) for {} choices of {}",
                c.log,
                log.columns[0],
                ["no", "one", "two", "three"]
                    .get(c.values.len())
                    .unwrap_or(&"several"),
                c.parameter
            ),
            x_label: "row".into(),
            y_label: log.columns[0].into(),
            x_range: (0.0, log.xs.len() as f64),
            y_range: (lo - pad, lo + spreads[0] + pad),
            series,
            marks: log
                .truth
                .iter()
                .map(|t| Mark {
                    at: 0.5 * (t[0].0 + t[0].1),
                    label: "rewarded".into(),
                    horizontal: true,
                })
                .collect(),
        }
        .stage(out, &format!("choice-{}-{}", c.parameter, c.log), staged)?;
    }
    Ok(md)
}

/// The dominance rule, measured: one row of sensation 1 leads the others (sensation 0) by
/// δr; after how many rows does the desired sensation fall below 1/2, against the rule
/// k·δr / ln(1/γ) and its exact form (k·δr + ln(1 − γ)) / ln(1/γ) (the old row's weight
/// e^{k·δr}·γ^n against the new rows' Σ γ^i → 1/(1 − γ))?
fn dominance() -> String {
    let mut md = String::from(
        "\n### How long a reward stays dominant (discount, γ = 0.9)\n\n| k·δr | rows measured | k·δr / ln(1/γ) | (k·δr + ln(1 − γ)) / ln(1/γ) |\n|---|---|---|---|\n",
    );
    let gamma: f64 = 0.9;
    for kdr in [5.0, 20.0, 200.0, 2000.0] {
        let mut a = Params::new()
            .k(kdr)
            .build::<f64, _>(vec![0.0])
            .expect("valid");
        for _ in 0..100 {
            a.update(&[0.0], 0.0).expect("finite");
        }
        a.update(&[1.0], 1.0).expect("finite");
        let mut n = 0u64;
        while a.desired()[0] >= 0.5 && n < 1_000_000 {
            a.update(&[0.0], 0.0).expect("finite");
            n += 1;
        }
        let ln = (1.0 / gamma).ln();
        let _ = writeln!(
            md,
            "| {kdr} | {n} | {:.0} | {:.0} |",
            kdr / ln,
            (kdr + (1.0 - gamma).ln()) / ln
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dominance_rule_matches_its_exact_form() {
        // The measured rows equal (k·δr + ln(1 − γ)) / ln(1/γ) to within a row.
        let md = dominance();
        for line in md
            .lines()
            .filter(|l| l.starts_with("| ") && !l.contains("k·δr"))
        {
            let cells: Vec<f64> = line
                .split('|')
                .filter_map(|c| c.trim().parse().ok())
                .collect();
            assert_eq!(cells.len(), 4, "{line}");
            assert!((cells[1] - cells[3]).abs() <= 1.0, "{line}");
        }
    }

    #[test]
    fn errors_are_zero_inside_the_rewarded_state_and_in_units_of_the_range() {
        let log = &logs(1).unwrap()[3];
        assert_eq!(log.name, "furnace");
        assert_eq!(log.error(&[1100.0]), 0.0);
        let (_, spreads) = log.spreads();
        let e = log.error(&[1100.0 + 0.1 * spreads[0]]);
        assert!((e - 0.1).abs() < 1e-12, "{e}");
    }
}
