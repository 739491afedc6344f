//! Scale-free learning (issue 11): k and l in units of the spreads of the reward and of each
//! sensation column ([`anticipate::ScaleFree`]), the spreads given or measured.
//!
//! What the weights `e^{k·r}` and `e^{l·S̄}` compare is a difference of rewards or of
//! sensations, and the paper's own parameters are set to its ranges (k = 400 for rewards of
//! height 1, l = 0.1 for a sensor of 0–500). A column's spread is its range, max − min. The
//! reward's is how far the best rewards stand above the typical one, max − median ([`Spread`]):
//! the desired sensation is made of the rows above the typical reward, and a reward given on
//! every row (a pendulum's −16…0, whose typical row is −3) would otherwise make k far too soft
//! for the few rows near its best (`docs/parameters.md` measures both). Only when nothing is
//! above the median (a log of punishments alone) is it median − min. A spread not
//! given is measured over the whole input before the first row is learned: the file is read
//! twice (once for the ranges, at the speed of parsing), so every row is learned with the
//! same k and l and a rerun resumes bit-identically (the spreads are kept in the state and
//! never measured again). Standard input cannot be read twice: there every spread must be
//! given.

use crate::input::{Columns, CsvRows, Format, JsonlRows, Row, Rows};
use anticipate::ScaleFree;
use serde::{Deserialize, Serialize};
use std::io::BufReader;
use std::path::Path;

/// What scale-free learning was asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct ScaleFreeOptions {
    /// k·Δr, l·ΔS and the forgetting rule.
    pub spec: ScaleFree,
    /// Spreads given by name (sensation columns, or the reward column), in the order given.
    pub given: Vec<(String, f64)>,
}

/// The spreads a scale-free learner was built with, kept in the state file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spreads {
    /// k·Δr.
    #[serde(with = "crate::number")]
    pub k_range: f64,
    /// l·ΔS.
    #[serde(with = "crate::number")]
    pub l_range: f64,
    /// The reward's spread ([`Spread`]: max − median).
    pub reward: f64,
    /// Each sensation column's spread, in the order of the columns.
    pub columns: Vec<f64>,
    /// The names whose spreads were given (the others were measured).
    pub given: Vec<String>,
    /// The names whose measured range was 0 (a constant column): their spread is taken as 1,
    /// which changes nothing for a column that never varies.
    pub constant: Vec<String>,
    /// The input they were measured on, when some were.
    pub measured_on: Option<String>,
}

/// Why the spreads cannot be known.
#[derive(Debug)]
pub enum SpreadError {
    /// A name given a spread is neither a sensation column nor the reward.
    UnknownName(String),
    /// A name given twice.
    Twice(String),
    /// A spread that is not a number > 0 and finite.
    Bad(String, f64),
    /// Spreads to measure, but the input is standard input.
    Stdin(Vec<String>),
    /// The input could not be read to measure them.
    Read(String),
    /// A measured range too large for a double (±1e308 both ways).
    Overflow(String),
    /// The input has no row to measure these spreads on (a header alone, or bad rows only).
    NoRows(Vec<String>),
}

impl std::fmt::Display for SpreadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpreadError::UnknownName(n) => write!(
                f,
                "a spread is given for {}, which is neither a sensation column nor the reward column",
                crate::input::quote(n)
            ),
            SpreadError::Twice(n) => {
                write!(f, "the spread of {} is given twice", crate::input::quote(n))
            }
            SpreadError::Bad(n, v) => write!(
                f,
                "the spread of {} is {}: expected a number > 0 and finite (the range the column or reward varies over)",
                crate::input::quote(n),
                crate::input::short(*v)
            ),
            SpreadError::Stdin(missing) => write!(
                f,
                "scale-free learning on standard input needs the spread of every column and of the reward, since a pipe cannot be read twice to measure them; missing: {}",
                missing.join(", ")
            ),
            SpreadError::Read(m) => write!(f, "measuring the spreads: {m}"),
            SpreadError::NoRows(missing) => write!(
                f,
                "the input has no row that can be learned, so the spreads of {} cannot be measured on it: give them",
                missing.join(", ")
            ),
            SpreadError::Overflow(n) => write!(
                f,
                "the spread of {} is too large for a double (its values span more than 1.8e308): rescale it, or give its spread",
                crate::input::quote(n)
            ),
        }
    }
}

impl ScaleFreeOptions {
    /// Checks the given spreads against the columns.
    pub fn check(&self, columns: &Columns) -> Result<(), SpreadError> {
        let mut seen: Vec<&str> = Vec::new();
        for (name, v) in &self.given {
            if !(columns.sensation.contains(name) || *name == columns.reward) {
                return Err(SpreadError::UnknownName(name.clone()));
            }
            if seen.contains(&name.as_str()) {
                return Err(SpreadError::Twice(name.clone()));
            }
            seen.push(name);
            if !(*v > 0.0 && v.is_finite()) {
                return Err(SpreadError::Bad(name.clone(), *v));
            }
        }
        Ok(())
    }

    fn given(&self, name: &str) -> Option<f64> {
        self.given.iter().find(|(n, _)| n == name).map(|&(_, v)| v)
    }

    /// The names whose spreads are not given, reward last.
    pub fn missing(&self, columns: &Columns) -> Vec<String> {
        columns
            .sensation
            .iter()
            .chain(std::iter::once(&columns.reward))
            .filter(|n| self.given(n).is_none())
            .cloned()
            .collect()
    }

    /// The spreads: given ones as given, the others measured on the file `input` (read in
    /// `format`), which must then be a file.
    pub fn spreads(
        &self,
        columns: &Columns,
        input: Option<&Path>,
        format: Option<Format>,
    ) -> Result<Spreads, SpreadError> {
        self.spreads_and_extent(columns, input, format)
            .map(|(s, _)| s)
    }

    /// [`ScaleFreeOptions::spreads`], and how many bytes of `input` they were measured on, if
    /// any were: a run that learns the file should stop there, since rows added after were
    /// not measured (a cold test learned a file that grew between the two passes, its rows
    /// in the second half ten times the spread measured on the first).
    pub fn spreads_and_extent(
        &self,
        columns: &Columns,
        input: Option<&Path>,
        format: Option<Format>,
    ) -> Result<(Spreads, Option<u64>), SpreadError> {
        self.check(columns)?;
        let missing = self.missing(columns);
        let measured = if missing.is_empty() {
            None
        } else {
            // A pipe given as a path (/dev/stdin, <(…)) cannot be read twice either.
            let file = input.filter(|p| p.as_os_str() != "-" && !is_pipe(p));
            match file {
                None => return Err(SpreadError::Stdin(missing)),
                Some(path) => match measure(path, format, columns)? {
                    (Some(ranges), bytes) => Some((path.display().to_string(), ranges, bytes)),
                    (None, _) => return Err(SpreadError::NoRows(missing)),
                },
            }
        };
        let mut constant = Vec::new();
        let mut overflow: Option<String> = None;
        let mut spread = |name: &String, j: Option<usize>| {
            if let Some(v) = self.given(name) {
                return v;
            }
            let ranges = &measured.as_ref().expect("measured when missing").1;
            let range = match j {
                Some(j) => ranges.columns[j],
                None => ranges.reward,
            };
            if range.is_infinite() {
                overflow.get_or_insert_with(|| name.clone());
                1.0
            } else if range > 0.0 {
                range
            } else {
                constant.push(name.clone());
                1.0
            }
        };
        let cols: Vec<f64> = columns
            .sensation
            .iter()
            .enumerate()
            .map(|(j, n)| spread(n, Some(j)))
            .collect();
        let reward = spread(&columns.reward, None);
        if let Some(name) = overflow {
            return Err(SpreadError::Overflow(name));
        }
        let extent = measured.as_ref().map(|m| m.2);
        Ok((
            Spreads {
                k_range: self.spec.k_range,
                l_range: self.spec.l_range,
                reward,
                columns: cols,
                given: self.given.iter().map(|(n, _)| n.clone()).collect(),
                constant,
                measured_on: measured.map(|(name, _, _)| name),
            },
            extent,
        ))
    }
}

/// The ranges of an input's columns and the spread of its reward.
struct Ranges {
    columns: Vec<f64>,
    reward: f64,
}

/// The spread of a reward, row by row: its min, max and streaming median (P², see
/// [`crate::seen::Median`]), so that measuring needs constant memory.
#[derive(Clone, Debug, Default)]
pub struct Spread {
    min: Option<f64>,
    max: Option<f64>,
    median: crate::seen::Median,
}

impl Spread {
    /// Takes one (finite) reward.
    pub fn push(&mut self, r: f64) {
        self.min = Some(self.min.map_or(r, |m| m.min(r)));
        self.max = Some(self.max.map_or(r, |m| m.max(r)));
        self.median.push(r);
    }

    /// max − median, or median − min when nothing is above the median; 0 for a constant
    /// reward or none.
    pub fn value(&self) -> f64 {
        let (Some(lo), Some(hi), Some(m)) = (self.min, self.max, self.median.value()) else {
            return 0.0;
        };
        if hi > m {
            hi - m
        } else {
            m - lo
        }
    }
}

/// The spreads of rows held in memory, as [`ScaleFreeOptions::spreads`] measures a file's:
/// the reward's ([`Spread`]), then each column's range; a spread of 0 (constant, or no rows)
/// is taken as 1. For the experiments, which hold their streams.
pub fn measured(rows: &[Vec<f64>], rewards: &[f64]) -> (f64, Vec<f64>) {
    let or_one = |v: f64| if v > 0.0 { v } else { 1.0 };
    let mut reward = Spread::default();
    for &r in rewards {
        reward.push(r);
    }
    let dims = rows.first().map_or(0, |x| x.len());
    let columns = (0..dims)
        .map(|j| or_one(range(rows.iter().map(|x| x[j]))))
        .collect();
    (or_one(reward.value()), columns)
}

/// The range of some values (0 for none).
pub fn range(values: impl Iterator<Item = f64>) -> f64 {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if hi >= lo {
        hi - lo
    } else {
        0.0
    }
}

/// Whether `path` is a pipe or another input that cannot be read twice (not a regular file).
fn is_pipe(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Reads the whole file once and returns the range of each column and of the reward over
/// the rows the learning pass would learn: finite values and, with a time column, a time
/// that increases (bad rows are left to the learning pass to report or skip).
/// Counts the bytes read through it.
struct Counted<R> {
    inner: R,
    bytes: std::rc::Rc<std::cell::Cell<u64>>,
}

impl<R: std::io::Read> std::io::Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.bytes.set(self.bytes.get() + n as u64);
        Ok(n)
    }
}

/// The ranges of `columns` over the rows of `path` that can be learned (`None` if there are
/// none), and how many bytes of it were read.
fn measure(
    path: &Path,
    format: Option<Format>,
    columns: &Columns,
) -> Result<(Option<Ranges>, u64), SpreadError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| SpreadError::Read(format!("{name}: {e}")))?;
    let read = std::rc::Rc::new(std::cell::Cell::new(0));
    let file = Counted {
        inner: file,
        bytes: std::rc::Rc::clone(&read),
    };
    let (format, file): (Format, Box<dyn std::io::Read>) =
        match format.or_else(|| Format::from_name(&name)) {
            Some(f) => (f, Box::new(file)),
            None => {
                let (f, replayed) = Format::sniff_reader(file);
                (f, Box::new(replayed))
            }
        };
    let reader = BufReader::with_capacity(1 << 16, file);
    let mut rows: Box<dyn Rows> = match format {
        Format::Csv => Box::new(
            CsvRows::new(reader, columns).map_err(|e| SpreadError::Read(format!("{name}: {e}")))?,
        ),
        Format::Jsonl => Box::new(JsonlRows::new(reader, columns)),
    };
    let dim = columns.sensation.len();
    let (mut lo, mut hi) = (vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]);
    let mut reward = Spread::default();
    let mut row = Row::default();
    let mut last_time: Option<f64> = None;
    let mut usable = 0_u64;
    loop {
        match rows.next_row(&mut row) {
            Ok(false) => break,
            Ok(true) => {
                if !(row.reward.is_finite() && row.sensation.iter().all(|v| v.is_finite())) {
                    continue;
                }
                if let Some(t) = row.time {
                    // As the learning pass: a time that does not increase, or whose gap to
                    // the last is not finite, is a bad row.
                    let fine = last_time.is_none_or(|last| t > last && (t - last).is_finite());
                    if !fine {
                        continue;
                    }
                    last_time = Some(t);
                }
                for (j, &v) in row.sensation.iter().enumerate() {
                    lo[j] = lo[j].min(v);
                    hi[j] = hi[j].max(v);
                }
                reward.push(row.reward);
                usable += 1;
            }
            // A row error: the learning pass reports it (or skips it, if asked).
            Err(e) if e.row_error => continue,
            Err(e) => return Err(SpreadError::Read(format!("{name}: {e}"))),
        }
    }
    drop(rows);
    if usable == 0 {
        // Its ranges would be −∞, taken for a span too large (a cold test).
        return Ok((None, read.get()));
    }
    Ok((
        Some(Ranges {
            columns: lo.iter().zip(&hi).map(|(a, b)| b - a).collect(),
            reward: reward.value(),
        }),
        read.get(),
    ))
}

impl Spreads {
    /// Whether a state's spreads were made by the same request (`options`): the same k·Δr,
    /// l·ΔS and given spreads. Measured ones are the state's and are not measured again.
    pub fn agree(&self, options: &ScaleFreeOptions, columns: &Columns) -> Result<(), String> {
        if self.k_range != options.spec.k_range || self.l_range != options.spec.l_range {
            return Err(format!(
                "saved with k·range = {}, l·range = {}; given {}, {}",
                crate::input::short(self.k_range),
                crate::input::short(self.l_range),
                crate::input::short(options.spec.k_range),
                crate::input::short(options.spec.l_range)
            ));
        }
        let spread_of = |name: &str| -> f64 {
            match columns.sensation.iter().position(|n| n == name) {
                Some(j) => self.columns[j],
                None => self.reward,
            }
        };
        for (name, v) in &options.given {
            if !self.given.contains(name) {
                return Err(format!(
                    "the spread of {} is given ({}), but the state measured it ({}): give the flags it was learned with (without {}=… in --scale)",
                    crate::input::quote(name),
                    crate::input::short(*v),
                    crate::input::short(spread_of(name)),
                    name
                ));
            }
            if spread_of(name) != *v {
                return Err(format!(
                    "the spread of {} is given as {}, the state was learned with {}",
                    crate::input::quote(name),
                    crate::input::short(*v),
                    crate::input::short(spread_of(name)),
                ));
            }
        }
        for name in &self.given {
            if !options.given.iter().any(|(n, _)| n == name) {
                return Err(format!(
                    "the state was learned with the spread of {} given ({}), and none is given now",
                    crate::input::quote(name),
                    crate::input::short(spread_of(name)),
                ));
            }
        }
        Ok(())
    }

    /// The `scales` object of the summary.
    pub fn json(&self, columns: &Columns) -> serde_json::Value {
        let source = |name: &String| {
            if self.given.contains(name) {
                "given"
            } else if self.constant.contains(name) {
                "constant (taken as 1)"
            } else {
                "measured"
            }
        };
        let cols: serde_json::Map<String, serde_json::Value> = columns
            .sensation
            .iter()
            .zip(&self.columns)
            .map(|(n, &v)| {
                (
                    n.clone(),
                    serde_json::json!({"spread": v, "source": source(n), "l": self.l_range / v}),
                )
            })
            .collect();
        serde_json::json!({
            "k_range": crate::number::json(self.k_range),
            "l_range": crate::number::json(self.l_range),
            "reward": {"spread": self.reward, "source": source(&columns.reward), "k": crate::number::json(self.k_range / self.reward)},
            "columns": cols,
            "measured_on": self.measured_on,
        })
    }
}
