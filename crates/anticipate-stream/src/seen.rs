//! What a run saw, beside what it learned: the ranges of the columns and of the reward, the
//! reward's median, eq. (1)'s best and worst sensations, when the first reward came and when
//! the best rewards were last seen; and the warnings that say when what was learned cannot
//! mean much (`docs/parameters.md`).
//!
//! Everything here is updated row by row, kept in the state file, and resumes bit-identically
//! as the learner does. Nothing here changes what the learner learns.

use anticipate::{Anticipator, Forgetting, Output, Quantile};
use serde::{Deserialize, Serialize};

/// The streaming median of Jain & Chlamtac (1985), "The P² algorithm for dynamic
/// calculation of quantiles and histograms without storing observations", CACM 28(10): the
/// core's [`Quantile`] at p = 1/2, with the median of up to five values exact (the middle
/// value, or the mean of the two middle ones), and exact when more than half of the values
/// are the largest (or the smallest) value: P²'s parabolic interpolation puts its middle
/// marker just below a tie at the top (a cold test: a binary reward that is 1 on 86 % of
/// the rows had a median of 0.9999998, counted every row above it, and `--scale-free` took
/// k = 1.95e9 from a spread of 2e-7). Deterministic, constant memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Median {
    p2: Quantile,
    /// The largest and smallest values and how many times each came; `None` in states
    /// written before they were kept, which go on with P² alone (bit for bit as before).
    ties: Option<Ties>,
}

/// The extreme values a median has seen, and how many times each.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Ties {
    max: f64,
    at_max: u64,
    min: f64,
    at_min: u64,
}

/// [`Median`] as the state file keeps it: the marker heights (the first values seen, sorted,
/// until there are five), their positions, desired positions and the count, and the ties.
#[derive(Serialize, Deserialize)]
struct MedianFields {
    heights: Vec<f64>,
    positions: [f64; 5],
    /// States written before desired positions were kept start from the first five's.
    #[serde(default = "first_desired")]
    desired: [f64; 5],
    count: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ties: Option<Ties>,
}

/// The desired positions after five values.
fn first_desired() -> [f64; 5] {
    [1.0, 2.0, 3.0, 4.0, 5.0]
}

impl Serialize for Median {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let q = &self.p2;
        MedianFields {
            heights: q.heights().to_vec(),
            positions: q.positions(),
            desired: q.desired(),
            count: q.count(),
            ties: self.ties,
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Median {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let f = MedianFields::deserialize(d)?;
        let inconsistent = || serde::de::Error::custom("field \"seen.median\" is inconsistent");
        let p2 = Quantile::from_parts(0.5, &f.heights, f.positions, f.desired, f.count)
            .ok_or_else(inconsistent)?;
        if let Some(t) = f.ties {
            // What pushes of finite values could have made: the extremes of the markers,
            // each counted at least once (after a first value) and at most every time.
            let fits = match (p2.heights().first(), p2.heights().last()) {
                (Some(&lo), Some(&hi)) => {
                    // One value seen: every row is both; else no row is both.
                    let rows = if t.min == t.max {
                        t.at_max == f.count && t.at_min == f.count
                    } else {
                        t.at_max.checked_add(t.at_min).is_some_and(|n| n <= f.count)
                    };
                    t.min.is_finite()
                        && t.max.is_finite()
                        && t.min == lo
                        && t.max == hi
                        && (1..=f.count).contains(&t.at_max)
                        && (1..=f.count).contains(&t.at_min)
                        && rows
                }
                _ => t.at_max == 0 && t.at_min == 0,
            };
            if !fits {
                return Err(inconsistent());
            }
        }
        Ok(Median { p2, ties: f.ties })
    }
}

impl Default for Median {
    fn default() -> Self {
        Median {
            p2: Quantile::new(0.5),
            ties: Some(Ties {
                max: 0.0,
                at_max: 0,
                min: 0.0,
                at_min: 0,
            }),
        }
    }
}

impl Median {
    /// Takes one value (finite).
    pub fn push(&mut self, x: f64) {
        let first = self.p2.count() == 0;
        self.p2.push(x);
        if let Some(t) = &mut self.ties {
            // Saturating, as the count is: updates never panic.
            if first || x > t.max {
                (t.max, t.at_max) = (x, 1);
            } else if x == t.max {
                t.at_max = t.at_max.saturating_add(1);
            }
            if first || x < t.min {
                (t.min, t.at_min) = (x, 1);
            } else if x == t.min {
                t.at_min = t.at_min.saturating_add(1);
            }
        }
    }

    /// The estimate: exact (the middle value, or the mean of the two middle ones) for up to
    /// five values, and where more than half of the values are the largest or the
    /// smallest; the middle marker otherwise. `None` before any value.
    pub fn value(&self) -> Option<f64> {
        let count = self.p2.count();
        if count > 5 {
            if let Some(t) = &self.ties {
                let half = count / 2;
                if t.at_max > half {
                    return Some(t.max);
                }
                if t.at_min > half {
                    return Some(t.min);
                }
                // Half at each end: the mean of the two middle values (a cold test: a 0/1
                // reward, half of each, had a median of 0.33 or 0.67 by the rows' order).
                if count.is_multiple_of(2) && t.at_max == half && t.at_min == half {
                    return Some(0.5 * t.min + 0.5 * t.max);
                }
            }
        }
        let q = self.p2.heights();
        match q.len() {
            0 => None,
            5 if count > 5 => Some(self.p2.value()),
            len if len % 2 == 1 => Some(q[len / 2]),
            len => Some(0.5 * (q[len / 2 - 1] + q[len / 2])),
        }
    }

    /// Always consistent: reading refuses a state that pushes could not have made.
    fn check(&self) -> Result<(), String> {
        Ok(())
    }
}

/// A moment of the run: the 1-based index of a row among those learned, and its time stamp
/// (with a time column).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Moment {
    /// The row's 1-based index among the rows learned.
    pub row: u64,
    /// Its time stamp, with a time column.
    pub t: Option<f64>,
}

/// One extreme of eq. (7), one column, as it stood at the first reward: its value and the
/// log of its normaliser. Eq. (7) forgets nothing, so the run-in before the first reward
/// keeps the weight it had then, and its share of the extreme now is
/// `e^{ln S̃_then − ln S̃_now}`: what the extreme would be without it follows exactly, with
/// no second memory to update on every row.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AtFirstReward {
    /// The extreme's value.
    pub value: f64,
    /// `ln S̃` (`None` at l = ±∞).
    pub log_normalizer: Option<f64>,
}

/// The four extremes of one column at the first reward (desired max, desired min, avoided
/// max, avoided min).
pub type ColumnExtremes = [AtFirstReward; 4];

/// The four extremes, in the order of [`ColumnExtremes`].
const EXTREMES: [Output; 4] = [
    Output::DesiredMax,
    Output::DesiredMin,
    Output::AvoidedMax,
    Output::AvoidedMin,
];

/// Eq. (1) with ties: the sensation at the largest (or smallest) reward seen, the rows of
/// that reward averaged by their durations. What a `SoftmaxMean` at k = ±∞ with no
/// forgetting learns, for a compare per row (and an update only at a tie or a new extreme).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    /// The extreme reward (0 before any row).
    pub reward: f64,
    /// The mean sensation of the rows with that reward.
    pub sensation: Vec<f64>,
    /// Their total duration (0 before any row).
    pub weight: f64,
}

impl Extreme {
    fn new(dim: usize) -> Extreme {
        Extreme {
            reward: 0.0,
            sensation: vec![0.0; dim],
            weight: 0.0,
        }
    }

    /// Takes a row; `beats(new, old)` says whether `new` replaces the extreme `old`.
    #[inline]
    fn push(&mut self, s: &[f64], r: f64, dt: f64, beats: impl Fn(f64, f64) -> bool) {
        if self.weight == 0.0 || beats(r, self.reward) {
            self.reward = r;
            self.sensation.copy_from_slice(s);
            self.weight = dt;
        } else if r == self.reward {
            // Saturating, and a convex step that cannot overflow (x − m may exceed f64::MAX):
            // every value a state holds stays finite.
            self.weight = (self.weight + dt).min(f64::MAX);
            let eta = (dt / self.weight).min(1.0);
            for (m, &x) in self.sensation.iter_mut().zip(s) {
                let diff = x - *m;
                *m = if diff.is_finite() {
                    *m + eta * diff
                } else {
                    *m - *m * eta + x * eta
                };
            }
        }
    }
}

/// What the run saw; see the module docs.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Seen {
    /// Rows learned before it started (a state saved before anticipate kept it): everything
    /// here is about the rows after them.
    pub since: u64,
    /// Rows it has seen.
    pub rows: u64,
    /// Time they lasted (rows, without a time column).
    pub elapsed: f64,
    /// The smallest value of each sensation column.
    pub min: Vec<f64>,
    /// The largest value of each sensation column.
    pub max: Vec<f64>,
    /// The smallest reward.
    pub reward_min: f64,
    /// The largest reward.
    pub reward_max: f64,
    /// The first row's reward.
    pub reward_first: f64,
    /// The reward's median.
    pub median: Median,
    /// Rows whose reward was above the median as it stood when they came.
    pub above_median: u64,
    /// Eq. (1): the sensation of the largest reward (ties averaged by duration, as the limit
    /// k → +∞ of eq. (4) averages them).
    pub best: Extreme,
    /// And of the smallest (k → −∞).
    pub worst: Extreme,
    /// The rows whose reward differed from the first row's by at least twice the last such
    /// record (and by 1/k at first), each with the extremes after it: the first reward is the
    /// first of them to differ by [`FIRST_REWARD_FRACTION`] of the reward's range, which is
    /// known only at the end (at most [`RECORDS`] are kept: they double).
    pub records: Vec<Record>,
    /// The last row whose reward was in the upper half between the median and the largest
    /// reward (as they stood then): the last time the best rewards were seen again.
    pub last_confirmed: Option<Moment>,
    /// Time elapsed when it came.
    pub last_confirmed_at: f64,
}

/// A row whose reward set a record gap from the first row's, with the extremes after it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// |r − r_first|.
    pub gap: f64,
    /// The row.
    pub at: Moment,
    /// Elapsed time after it.
    pub elapsed: f64,
    /// The four extremes of each column after it.
    pub extremes: Vec<ColumnExtremes>,
}

/// The first reward differs from the first row's by this fraction of the reward's range.
pub const FIRST_REWARD_FRACTION: f64 = 0.25;
/// Records kept at most (each gap at least doubles the last, so 64 span any f64 range of
/// interest).
pub const RECORDS: usize = 64;

/// One warning of the summary: a code a script can test, and a message that says what was
/// seen and what to do.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// `reward_constant`, `reward_nearly_constant`, `l_range_small`, `l_range_large`,
    /// `run_in`, `not_confirmed`.
    pub warning: &'static str,
    /// The sensation column it is about, if one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// What was seen, and what to do.
    pub message: String,
}

/// Below this, `l·range` leaves the extremes close to the mean of the trajectory: the
/// weights `e^{l·S̄}` differ by less than e^5 ≈ 150 over the whole range.
pub const L_RANGE_SMALL: f64 = 5.0;
/// Above this, `l·range` makes the extremes the single largest and smallest values the mean
/// reached (as l = ∞): 100 times the paper's 50 (l = 0.1 over 0–500).
pub const L_RANGE_LARGE: f64 = 5000.0;
/// Below this, `k·(reward range)` leaves the desired and avoided sensations close to the
/// plain mean: the best reward outweighs the worst by less than e.
pub const K_RANGE_SMALL: f64 = 1.0;
/// An extreme holds the run-in when it differs from the extreme since the first reward by
/// more than this fraction of the column's range.
pub const RUN_IN_FRACTION: f64 = 0.05;
/// The best rewards are unconfirmed when last seen longer ago than this fraction of the run
/// (and, under `discount`, than a reward stays dominant).
pub const UNCONFIRMED_FRACTION: f64 = 0.1;

impl Seen {
    /// Nothing seen yet, for sensations of `dim` columns, after `since` rows learned.
    pub fn new(dim: usize, since: u64) -> Seen {
        Seen {
            since,
            rows: 0,
            elapsed: 0.0,
            // Set by the first row (every value a state file holds is finite).
            min: vec![0.0; dim],
            max: vec![0.0; dim],
            reward_min: 0.0,
            reward_max: 0.0,
            reward_first: 0.0,
            median: Median::default(),
            above_median: 0,
            best: Extreme::new(dim),
            worst: Extreme::new(dim),
            records: Vec::new(),
            last_confirmed: None,
            last_confirmed_at: 0.0,
        }
    }

    /// Takes a row the learner has just learned (`learner` is after it), of duration `dt`,
    /// at time stamp `t`.
    pub fn push(
        &mut self,
        sensation: &[f64],
        reward: f64,
        dt: f64,
        t: Option<f64>,
        learner: &Anticipator<f64, Vec<f64>>,
    ) {
        self.rows += 1;
        // Saturating: durations near f64::MAX must not make the state unwritable (∞ in JSON).
        self.elapsed = (self.elapsed + dt).min(f64::MAX);
        let now = Moment { row: self.rows, t };
        if self.rows == 1 {
            self.min.copy_from_slice(sensation);
            self.max.copy_from_slice(sensation);
            (self.reward_first, self.reward_min, self.reward_max) = (reward, reward, reward);
        }
        for (j, &s) in sensation.iter().enumerate() {
            self.min[j] = self.min[j].min(s);
            self.max[j] = self.max[j].max(s);
        }
        self.reward_min = self.reward_min.min(reward);
        self.reward_max = self.reward_max.max(reward);
        let median = self.median.value();
        if median.is_some_and(|m| reward > m) {
            self.above_median += 1;
        }
        self.median.push(reward);
        // The learner took the row, so these cannot refuse it.
        self.best.push(sensation, reward, dt, |new, old| new > old);
        self.worst.push(sensation, reward, dt, |new, old| new < old);
        let k = learner.params().k;
        // Saturating: rewards of ±1e308 are finite, and their gap must be too (∞ would be
        // written as null, and the state would not read back: a cold test).
        let gap = (reward - self.reward_first).abs().min(f64::MAX);
        let last = self.records.last().map_or(0.0, |r| r.gap);
        let record = if last == 0.0 {
            k * gap >= 1.0
        } else {
            gap >= 2.0 * last
        };
        if record && self.records.len() < RECORDS {
            // The extremes after this row (the run-in and this one row): no cost on other rows.
            let extremes = (0..sensation.len())
                .map(|j| {
                    EXTREMES.map(|o| AtFirstReward {
                        value: learner.get(o)[j],
                        log_normalizer: learner.extreme_log_normalizer(o, j),
                    })
                })
                .collect();
            self.records.push(Record {
                gap,
                at: now,
                elapsed: self.elapsed,
                extremes,
            });
        }
        let m = self.median.value().unwrap_or(reward);
        let upper_half = m + (0.5 * self.reward_max - 0.5 * m);
        if reward >= upper_half {
            self.last_confirmed = Some(now);
            self.last_confirmed_at = self.elapsed;
        }
    }

    /// The `seen` object of the summary, its columns named by `names`.
    pub fn json(
        &self,
        names: &[String],
        learner: &Anticipator<f64, Vec<f64>>,
    ) -> serde_json::Value {
        if self.rows == 0 {
            return serde_json::Value::Null;
        }
        let columns: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .enumerate()
            .map(|(j, name)| {
                let range = self.max[j] - self.min[j];
                let l = learner.l_of(j).unwrap_or(f64::NAN);
                (
                    name.clone(),
                    serde_json::json!({
                        "min": self.min[j],
                        "max": self.max[j],
                        // ∞ as the other numbers of the summary write it, not null.
                        "range": crate::number::json(range),
                        "l": crate::number::json(l),
                        "l_range": crate::number::json(l * range),
                    }),
                )
            })
            .collect();
        let by_name = |v: &[f64]| -> serde_json::Value {
            names
                .iter()
                .cloned()
                .zip(v.iter().map(|&x| serde_json::json!(x)))
                .collect::<serde_json::Map<_, _>>()
                .into()
        };
        let range = self.reward_max - self.reward_min;
        let moment = |m: &Option<Moment>| match m {
            None => serde_json::Value::Null,
            Some(Moment { row, t: None }) => serde_json::json!({ "row": row + self.since }),
            Some(Moment { row, t: Some(t) }) => {
                serde_json::json!({ "row": row + self.since, "t": t })
            }
        };
        serde_json::json!({
            "rows": self.rows,
            "since_row": self.since,
            "columns": columns,
            "reward": {
                "min": self.reward_min,
                "max": self.reward_max,
                "range": crate::number::json(range),
                "k_range": crate::number::json(learner.params().k * range),
                "median": self.median.value(),
                "rows_above_median": self.above_median,
            },
            "best": {"reward": self.reward_max, "sensation": by_name(&self.best.sensation)},
            "worst": {"reward": self.reward_min, "sensation": by_name(&self.worst.sensation)},
            "first_reward": moment(&self.first_reward().map(|r| r.at)),
            "last_confirmed": moment(&self.last_confirmed),
        })
    }

    /// The warnings on what was seen and learned (none before any row).
    pub fn warnings(
        &self,
        names: &[String],
        reward_name: &str,
        learner: &Anticipator<f64, Vec<f64>>,
        time_name: Option<&str>,
        scale_free: Option<(f64, f64)>,
    ) -> Vec<Warning> {
        let mut out = Vec::new();
        if self.rows == 0 {
            return out;
        }
        let warn = |warning, column: Option<&String>, message: String| Warning {
            warning,
            column: column.cloned(),
            message,
        };
        let p = learner.params();
        let range = self.reward_max - self.reward_min;
        let n = few_digits;
        if range == 0.0 {
            out.push(warn(
                "reward_constant",
                None,
                format!(
                    "the reward {reward_name} was {} on {}: nothing tells one sensation from another, so the desired and avoided sensations are the plain mean of the sensations. Learn from a reward that differs between states (a shaped reward, or a success or termination flag written as a reward column)",
                    n(self.reward_max),
                    if self.rows == 1 {
                        "the only row".to_string()
                    } else {
                        format!("every one of the {} rows", self.rows)
                    }
                ),
            ));
            return out;
        }
        if p.k * range < K_RANGE_SMALL {
            out.push(warn(
                "reward_nearly_constant",
                None,
                format!(
                    "k·(reward range) = {} · {} = {} < {K_RANGE_SMALL}: the best reward outweighs the worst by less than a factor e, so the desired and avoided sensations are nearly the plain mean. {}",
                    n(p.k),
                    n(range),
                    n(p.k * range),
                    match scale_free {
                        Some((k_range, _)) => format!(
                            "Raise --k-range to {} or more (k·range = 400, the paper's on its robot)",
                            n(k_range * 400.0 / (p.k * range))
                        ),
                        None => format!(
                            "Give k in units of the reward's spread (--scale-free), or raise --k to {} or more",
                            n(400.0 / range)
                        ),
                    }
                ),
            ));
        }
        for (j, name) in names.iter().enumerate() {
            let l = learner.l_of(j).unwrap_or(f64::NAN);
            let span = self.max[j] - self.min[j];
            let lr = l * span;
            if span > 0.0 && lr < L_RANGE_SMALL {
                out.push(warn(
                    "l_range_small",
                    Some(name),
                    format!(
                        "column {name}: l·range = {} · {} = {} < {L_RANGE_SMALL}: its extremes are close to the mean of the sensation's trajectory, not its extremes. {}",
                        n(l),
                        n(span),
                        n(lr),
                        l_advice(scale_free, lr, span)
                    ),
                ));
            } else if lr > L_RANGE_LARGE {
                out.push(warn(
                    "l_range_large",
                    Some(name),
                    format!(
                        "column {name}: l·range = {} · {} = {} > {L_RANGE_LARGE}: its extremes are the single largest and smallest values the mean reached (as l = ∞), so one noisy excursion sets them. {}",
                        n(l),
                        n(span),
                        n(lr),
                        l_advice(scale_free, lr, span)
                    ),
                ));
            }
        }
        if let Some(first) = self.first_reward() {
            let (since, first) = (&first.extremes, &first.at);
            for (j, name) in names.iter().enumerate() {
                let span = self.max[j] - self.min[j];
                let held: Vec<String> = EXTREMES
                    .iter()
                    .zip(&since[j])
                    .filter_map(|(&o, then)| {
                        let now = learner.get(o)[j];
                        let log_now = learner.extreme_log_normalizer(o, j);
                        let shown = match without_run_in(then, now, log_now)? {
                            Some(v) if (now - v).abs() > RUN_IN_FRACTION * span => {
                                format!("since then {}", n(v))
                            }
                            Some(_) => return None,
                            None => "the rows since hardly weigh".to_string(),
                        };
                        Some(format!("{} = {} ({shown})", o.name(), n(now)))
                    })
                    .collect();
                if !held.is_empty() {
                    let at = match (first.t, time_name) {
                        (Some(t), Some(tn)) => {
                            format!("row {}, {tn} = {}", first.row + self.since, n(t))
                        }
                        _ => format!("row {}", first.row + self.since),
                    };
                    // A log that begins at its best reward first changes by falling (a
                    // cold test: "before the first reward" of a log rewarded from row 1).
                    let change = if self.reward_first >= self.reward_max {
                        "the first change of reward, a fall (the log begins at its best reward)"
                    } else {
                        "the first reward"
                    };
                    out.push(warn(
                        "run_in",
                        Some(name),
                        format!(
                            "column {name}: {} still {} the run-in before {change} ({at}): eq. (7) forgets nothing, and before any reward the desired and avoided sensations follow the sensation itself. Learn from that row on (drop the rows before it), or read the sensations of --many, whose entries start at rewards",
                            held.join(", "),
                            if held.len() == 1 { "holds" } else { "hold" }
                        ),
                    ));
                }
            }
        }
        // Under `power` (or γ = 1) nothing is forgotten: the desired sensation still rests on
        // the best rewards however long ago they were seen, so there is nothing to warn of.
        let forgets = matches!(p.forgetting, Forgetting::Discount { gamma } if gamma < 1.0);
        if let Some(last) = self.last_confirmed.as_ref().filter(|_| forgets) {
            let stretch = self.elapsed - self.last_confirmed_at;
            let median = self.median.value().unwrap_or(self.reward_min);
            let dominance = match p.forgetting {
                Forgetting::Discount { gamma } if gamma < 1.0 => {
                    p.k * (self.reward_max - median) / (1.0 / gamma).ln()
                }
                _ => 0.0,
            };
            let unit = if time_name.is_some() {
                "time units"
            } else {
                "rows"
            };
            if stretch > UNCONFIRMED_FRACTION * self.elapsed && stretch > dominance {
                let at = match (last.t, time_name) {
                    (Some(t), Some(tn)) => {
                        format!("row {}, {tn} = {}", last.row + self.since, n(t))
                    }
                    _ => format!("row {}", last.row + self.since),
                };
                let why = if dominance > 0.0 {
                    format!(
                        ", longer than the k·δr/ln(1/γ) = {} {unit} a reward stays dominant",
                        n(dominance)
                    )
                } else {
                    String::new()
                };
                out.push(warn(
                    "not_confirmed",
                    None,
                    format!(
                        "the best rewards (≥ {}, halfway from the median {} to the largest {}) were last seen at {at}, {} {unit} before the end ({}% of the run){why}: the desired sensation now rests on what came after. If those rewards are gone, that is right; to remember them, use a longer --memory, --forgetting power (which forgets nothing), or --many (its entries are kept, with when each was last seen)",
                        n(median + 0.5 * (self.reward_max - median)),
                        n(median),
                        n(self.reward_max),
                        n(stretch),
                        n((100.0 * stretch / self.elapsed).round())
                    ),
                ));
            }
        }
        out
    }

    /// The first reward: the first record at least [`FIRST_REWARD_FRACTION`] of the reward's
    /// range from the first row's reward.
    pub fn first_reward(&self) -> Option<&Record> {
        let range = self.reward_max - self.reward_min;
        self.records
            .iter()
            .find(|r| r.gap >= FIRST_REWARD_FRACTION * range)
    }

    /// Every field consistent with a learner of `dim` columns.
    pub(crate) fn check(&self, dim: usize) -> Result<(), String> {
        let finite = self
            .min
            .iter()
            .chain(&self.max)
            .chain([&self.reward_min, &self.reward_max, &self.last_confirmed_at])
            .all(|v| v.is_finite());
        let fine = finite
            && self.min.len() == dim
            && self.max.len() == dim
            && self.best.sensation.len() == dim
            && self.worst.sensation.len() == dim
            && [&self.best, &self.worst].iter().all(|e| {
                e.sensation.iter().all(|v| v.is_finite())
                    && (self.rows == 0 || (e.weight > 0.0 && e.weight.is_finite()))
            })
            && self.best.reward == self.reward_max
            && self.worst.reward == self.reward_min
            && self.above_median <= self.rows
            && self.elapsed.is_finite()
            && self.elapsed >= 0.0
            && self.records.len() <= RECORDS
            && self
                .records
                .windows(2)
                .all(|w| w[1].gap >= 2.0 * w[0].gap && w[1].at.row > w[0].at.row)
            && self.records.iter().all(|r| {
                r.gap.is_finite()
                    && r.gap > 0.0
                    && r.at.row <= self.rows
                    && r.elapsed.is_finite()
                    && r.extremes.len() == dim
                    && r.extremes
                        .iter()
                        .flatten()
                        .all(|e| e.value.is_finite() && e.log_normalizer.is_none_or(f64::is_finite))
            })
            && self.min.iter().zip(&self.max).all(|(a, b)| a <= b)
            && self.reward_min <= self.reward_first
            && self.reward_first <= self.reward_max;
        if !fine {
            return Err("field \"seen\" is inconsistent (edited or corrupted)".into());
        }
        self.median.check()
    }
}

/// What to do about an l·range `lr` out of bounds on a column of range `span`.
fn l_advice(scale_free: Option<(f64, f64)>, lr: f64, span: f64) -> String {
    match scale_free {
        Some((_, l_range)) => format!(
            "Set --l-range to about {} (l·range = 50, the paper's on its robot)",
            few_digits(l_range * 50.0 / lr)
        ),
        None => format!(
            "Give l in units of each column's range (--scale-free), or set --l to about {} for this column",
            few_digits(50.0 / span)
        ),
    }
}

/// What an extreme would be without the run-in, from its value and normaliser `then` (at
/// the first reward) and now: `Some(Some(v))`; `Some(None)` when the rows since weigh too
/// little next to the run-in to say (its share 99 % or more: the run-in holds it); `None`
/// when it cannot be known (l = ±∞).
fn without_run_in(then: &AtFirstReward, now: f64, log_now: Option<f64>) -> Option<Option<f64>> {
    let share = (then.log_normalizer? - log_now?).exp();
    if share.is_nan() || share >= 0.99 {
        return Some(None);
    }
    Some(Some((now - share * then.value) / (1.0 - share)))
}

/// A number for a message or a table: 4 significant digits, no trailing zeros (the JSON
/// has them all), scientific when huge or tiny.
pub fn few_digits(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return crate::input::short(v);
    }
    if !(1e-4..1e7).contains(&v.abs()) {
        // 1.235e-9, 4.5e300: four digits, the exponent as Rust writes it.
        let text = format!("{v:.3e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let text = format!("{v:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_have_four_digits() {
        assert_eq!(few_digits(0.49910000000000004), "0.4991");
        assert_eq!(few_digits(499.1), "499.1");
        assert_eq!(few_digits(385.7652618381714), "385.8");
        assert_eq!(few_digits(1234567.0), "1234567");
        assert_eq!(few_digits(1e300), "1e300");
        assert_eq!(few_digits(4.5678e-9), "4.568e-9");
        assert_eq!(few_digits(-0.000123456), "-0.0001235");
        assert_eq!(few_digits(2.0), "2");
    }

    #[test]
    fn median_is_exact_for_five_values_and_close_after() {
        let mut m = Median::default();
        assert_eq!(m.value(), None);
        for (x, want) in [(5.0, 5.0), (1.0, 3.0), (3.0, 3.0), (9.0, 4.0), (7.0, 5.0)] {
            m.push(x);
            assert_eq!(m.value(), Some(want));
        }
        // A deterministic shuffle of 0..10001: the median is 5000.
        let mut m = Median::default();
        for i in 0..10_001u64 {
            m.push(((i * 7919) % 10_001) as f64);
        }
        let v = m.value().unwrap();
        assert!((v - 5000.0).abs() < 50.0, "{v}");
        // A reward that is 0 on most rows: the median is 0, to P²'s interpolation.
        let mut m = Median::default();
        for i in 0..5000 {
            m.push(if i % 97 == 0 { 1.0 } else { 0.0 });
        }
        let v = m.value().unwrap();
        assert!(v.abs() < 1e-6, "{v}");
        // And 1 on most rows: exactly 1 (P² alone gave 0.9999998), and a state that says
        // so reads back.
        let mut m = Median::default();
        for i in 0..2000 {
            m.push(if 90 < i % 200 && i % 200 < 110 {
                0.0
            } else {
                1.0
            });
        }
        assert_eq!(m.value(), Some(1.0));
        assert!(m.p2.value() < 1.0, "P² alone: {}", m.p2.value());
        let back: Median = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
        // Exactly half at the top is not more than half: P² decides, unless the other half
        // is all at the bottom, where the median is the mean of the two, in any order.
        let mut m = Median::default();
        for i in 0..1000 {
            m.push(if i % 2 == 0 { 0.5 } else { 1.0 });
        }
        assert_eq!(m.value(), Some(0.75));
        let mut m = Median::default();
        for i in 0..1000 {
            m.push(if i < 500 { 1.0 } else { 0.0 });
        }
        assert_eq!(m.value(), Some(0.5));
        let mut m = Median::default();
        for i in 0..1000 {
            m.push([0.25, 0.5, 1.0][i % 3]);
        }
        assert_eq!(m.value(), Some(m.p2.value()));
        // A state from before the ties were kept goes on with P² alone.
        let mut v = serde_json::to_value(Median::default()).unwrap();
        v.as_object_mut().unwrap().remove("ties");
        let mut old: Median = serde_json::from_value(v).unwrap();
        for i in 0..2000 {
            old.push(if 90 < i % 200 && i % 200 < 110 {
                0.0
            } else {
                1.0
            });
        }
        assert!(old.value().unwrap() < 1.0);
        assert!(serde_json::to_value(&old).unwrap().get("ties").is_none());
    }

    /// An edited state whose ties disagree with the markers is refused.
    #[test]
    fn a_median_state_whose_ties_disagree_is_refused() {
        let mut m = Median::default();
        for x in [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0] {
            m.push(x);
        }
        let good = serde_json::to_value(&m).unwrap();
        assert_eq!(good["ties"]["at_min"], 2);
        for (field, value) in [
            ("max", 8.0),
            ("min", 0.5),
            ("at_max", 0.0),
            ("at_min", 99.0),
            // With at_max 1, more rows than the 7 seen.
            ("at_min", 7.0),
        ] {
            let mut v = good.clone();
            v["ties"][field] = value.into();
            if field.starts_with("at_") {
                v["ties"][field] = (value as u64).into();
            }
            assert!(serde_json::from_value::<Median>(v).is_err(), "{field}");
        }
        assert!(serde_json::from_value::<Median>(good).is_ok());
    }

    /// A cold test: rewards of 1e308 and −1e308 are finite, but their gap overflowed to ∞,
    /// which the state file writes as null and cannot read back.
    #[test]
    fn rewards_at_the_ends_of_the_floats_leave_a_state_that_reads_back() {
        let learner: Anticipator<f64, Vec<f64>> =
            anticipate::Params::new().build(vec![0.0]).unwrap();
        let mut seen = Seen::new(1, 0);
        for r in [1e308, -1e308, 1e308] {
            seen.push(&[0.0], r, 1.0, None, &learner);
        }
        assert!(seen.records.iter().all(|r| r.gap.is_finite()));
        let text = serde_json::to_string(&seen).unwrap();
        let back: Seen = serde_json::from_str(&text).unwrap();
        assert_eq!(back.records, seen.records);
    }
}
