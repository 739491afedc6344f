//! The learning session behind `anticipate learn`: the paper's system learned from a log or
//! a pipe, with checkpoints that never lose what was learned, and resuming by rerunning.
//!
//! # Resuming
//!
//! A state file records how far into which input it got ([`InputMark`]): the rows consumed,
//! the line where the last one ends, and a [`Fingerprint`] of the header and those rows.
//! A run given an existing state file reads the input's header, skips as many rows as the
//! state has consumed while hashing them, and goes on only if the fingerprint matches: so
//! rerunning the same command after a crash or an interruption continues where the state
//! left off, and appending rows to a log and rerunning learns only the new rows. Another
//! input, or one whose learned rows changed, is refused ([`Error::OtherInput`]) unless
//! [`Options::from_start`] asks to learn it from its first row on top of the state.
//!
//! A trace being written when the state was saved is resumed too: truncated to the rows the
//! state holds, then appended to.
//!
//! # Reading and learning on two threads
//!
//! [`run_on`] reads and parses the input on a thread of its own and learns on the caller's,
//! the rows passing between them in a few batches reused over the run (at most 4 × 1024 rows
//! read ahead, so memory stays constant). The rows are learned in their order by the same
//! code as when each is read then learned, so the state, checkpoints, trace, online lines,
//! warnings and errors are the same bits. The reading thread hands on the rows it holds
//! before any read that may wait for the input, so rows from a slow pipe are learned (and
//! answered, traced, checkpointed) as they arrive; a signal stops the learner at the next
//! row and saves what it learned. Rows read ahead of the learner and not learned when a run
//! stops (on a signal, or on an error the learner finds, such as a time that does not
//! increase) are not in the state: a rerun reads them again, as it reads the rest.

pub use crate::error::{Error, Role, Saved, StateProblem};
use crate::input::{
    short, Columns, CsvRows, Fingerprint, Format, InputError, JsonlRows, Place, Position, Row, Rows,
};
use crate::scales::{ScaleFreeOptions, Spreads};
use crate::seen::{Seen, Warning};
use anticipate::{Anticipator, Forgetting, Kind, ManyParams, ManyRewardsDyn, Params, ScaleFree};
use serde::{Deserialize, Serialize};
use std::io::{BufReader, Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::outputs::folder;
pub use crate::outputs::{
    lock_name, output_target, remove_stale_partials, remove_stale_temporaries, temporary_of,
    temporary_prefix, through_links, try_lock_file, write_atomically,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError, TryLockError};

/// The state file's format name and version: bumped whenever its layout changes.
pub const STATE_FORMAT: &str = "anticipate-learn-state";
/// See [`STATE_FORMAT`]. Version 2 added `input` (how far into which input) and `trace`.
pub const STATE_VERSION: u32 = 2;
/// The largest row count a state file may hold: 2^53, so every count is exact in any JSON
/// reader (and the counters can never overflow).
pub const MAX_COUNT: u64 = 1 << 53;
/// Skipped rows reported one by one on standard error; later ones are only counted.
pub const SKIPPED_SHOWN: u64 = 5;

/// What `learn` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// The input file; standard input if `None` or `-`.
    pub input: Option<PathBuf>,
    /// The format; if `None`, from the file name (`.csv`, `.jsonl`, …), else from the first
    /// character ([`Format::sniff_reader`]: JSON Lines if it is `{`).
    pub format: Option<Format>,
    /// The columns to read.
    pub columns: Columns,
    /// The learner's parameters.
    pub parameters: Params,
    /// Where to write the trace CSV.
    pub trace: Option<PathBuf>,
    /// Where to load and save the learner.
    pub state: Option<PathBuf>,
    /// Save every N rows as well as at the end.
    pub checkpoint_every: Option<u64>,
    /// One JSON line on standard output after each row.
    pub online: bool,
    /// Skip bad rows instead of stopping.
    pub skip_invalid: bool,
    /// Learn the input from its first row even if the state records a position in another
    /// input (or in this one): the learner goes on from the state.
    pub from_start: bool,
    /// Also learn many rewards and punishments ([`anticipate::ManyRewardsDyn`]) at this
    /// capacity, with the core's default [`ManyParams`] but the learner's k (and what
    /// `many_tuning` sets).
    pub many: Option<usize>,
    /// With `many`: its prominence and smoothing, where given.
    pub many_tuning: ManyTuning,
    /// Learn scale-free: k and l in units of the spreads of the reward and of each column
    /// ([`crate::scales`]); `parameters` then gives only the forgetting rule.
    pub scale_free: Option<ScaleFreeOptions>,
    /// The memory the forgetting rule's γ was set from (γ = e^{−1/memory}), for the summary.
    pub memory: Option<f64>,
}

/// What a run sets of the many-rewards learner's parameters (`learn --prominence`,
/// `--smoothing`); the rest are the core's defaults, k the learner's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ManyTuning {
    /// [`ManyParams::prominence`], in the reward's units (also when scale-free, where the
    /// default is 0.1 of the reward's spread).
    pub prominence: Option<f64>,
    /// [`ManyParams::smoothing`]: γ_s per unit of time (a row, or a unit of the time column).
    pub smoothing: Option<f64>,
}

impl ManyTuning {
    /// The many-rewards learner's parameters for a learner of scale `k`, scale-free with
    /// the reward's spread `reward_spread` if any.
    fn params(self, k: f64, reward_spread: Option<f64>) -> ManyParams {
        let mut p = ManyParams::new().k(k);
        if let Some(spread) = reward_spread {
            // The prominence is a reward difference (0.1 for the paper's rewards of
            // height 1): scale-free, it is in units of the reward's spread too.
            p = p.prominence(p.prominence * spread);
        }
        if let Some(prominence) = self.prominence {
            p = p.prominence(prominence);
        }
        if let Some(smoothing) = self.smoothing {
            p = p.smoothing(smoothing);
        }
        p
    }
}

impl Options {
    /// Learning `columns` from standard input with the paper's parameters (k = 400, γ = 0.9,
    /// `discount`, l = 0.1) and nothing else: no trace, no state, no online output, stop on
    /// the first bad row. The command line's defaults.
    pub fn new(columns: Columns) -> Options {
        Options {
            input: None,
            format: None,
            columns,
            parameters: Params::new(),
            trace: None,
            state: None,
            checkpoint_every: None,
            online: false,
            skip_invalid: false,
            from_start: false,
            many: None,
            many_tuning: ManyTuning::default(),
            scale_free: None,
            memory: None,
        }
    }
}

/// k, the forgetting rule and l of `p`: the one place that reads the core's accessors.
fn values(p: &Params) -> (f64, Forgetting, f64) {
    (p.k, p.forgetting, p.l)
}

/// The parameters as a state file records them: `{"k", "gamma", "forgetting", "l"}`, the
/// rule by name (see [`anticipate::Forgetting::name`]).
mod params_in_file {
    use anticipate::{Forgetting, Params};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct InFile {
        #[serde(with = "super::number")]
        k: f64,
        gamma: f64,
        forgetting: String,
        #[serde(with = "super::number")]
        l: f64,
    }

    pub fn serialize<S: Serializer>(p: &Params, s: S) -> Result<S::Ok, S::Error> {
        let (k, rule, l) = super::values(p);
        InFile {
            k,
            gamma: rule.gamma(),
            forgetting: rule.name().into(),
            l,
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Params, D::Error> {
        let f = InFile::deserialize(d)?;
        let rule = Forgetting::from_name(&f.forgetting, f.gamma).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown forgetting rule {}: expected power or discount",
                crate::input::quote(&f.forgetting)
            ))
        })?;
        Ok(Params::new().k(f.k).l(f.l).forgetting(rule))
    }
}

/// The numbers of state files and summaries, ±∞ as `"inf"` and `"-inf"` (also at
/// `anticipate_stream::number`).
pub use crate::number;

/// A [`Fingerprint`] as text in the state file (`fnv1a64:` and 16 hex digits).
mod fingerprint_text {
    use crate::input::Fingerprint;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(f: &Fingerprint, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&f.to_text())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Fingerprint, D::Error> {
        let s = String::deserialize(d)?;
        Fingerprint::from_text(&s).ok_or_else(|| {
            serde::de::Error::custom("a fingerprint is \"fnv1a64:\" and 16 hexadecimal digits")
        })
    }
}

/// The first row of a timed input, held until the second gives its duration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pending {
    /// Its time stamp.
    pub time: f64,
    /// Its sensation.
    pub sensation: Vec<f64>,
    /// Its reward.
    pub reward: f64,
}

/// How far into which input a state got.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputMark {
    /// The input's name when last read (for messages; inputs are recognised by fingerprint).
    pub name: String,
    /// Its format.
    pub format: Format,
    /// The fingerprint of its header alone (of nothing, for JSON Lines).
    #[serde(with = "fingerprint_text")]
    pub header: Fingerprint,
    /// Rows of it consumed (learned or skipped).
    pub rows: u64,
    /// The physical line where the last of them ends.
    pub line: u64,
    /// The fingerprint of the header and those rows ([`Fingerprint`]).
    #[serde(with = "fingerprint_text")]
    pub fingerprint: Fingerprint,
}

/// The trace a state was writing, and how much of it the state covers.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TraceMark {
    /// Its canonical path.
    pub path: PathBuf,
    /// Its length in bytes (header included) when the state was saved.
    pub bytes: u64,
}

/// Everything a run learns and a later run resumes from: the state file's content.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State {
    /// [`STATE_FORMAT`].
    pub format: String,
    /// [`STATE_VERSION`].
    pub version: u32,
    /// The learner's parameters.
    #[serde(with = "params_in_file")]
    pub parameters: Params,
    /// The columns learned from.
    pub columns: Columns,
    /// Data rows consumed over all runs, skipped ones included.
    pub rows_total: u64,
    /// Rows skipped over all runs.
    pub skipped_total: u64,
    /// The last time stamp learned, to give the next row its duration.
    pub last_time: Option<f64>,
    /// The first row of a timed input, waiting for the second.
    pub pending: Option<Pending>,
    /// How far into which input it got.
    pub input: Option<InputMark>,
    /// The trace it was writing.
    pub trace: Option<TraceMark>,
    /// The learner.
    pub learner: Anticipator<f64, Vec<f64>>,
    /// The many-rewards learner, with `--many`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub many: Option<ManyRewardsDyn<f64, Vec<f64>>>,
    /// The time stamp of the first row learned, with a time column: the origin of the
    /// many-rewards learner's clock.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_time: Option<f64>,
    /// The spreads of a scale-free learner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scales: Option<Spreads>,
    /// What the run saw ([`Seen`]); absent in a state saved before anticipate kept it, and
    /// then started at the rows it had learned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seen: Option<Seen>,
}

fn state_error(path: &Path, problem: StateProblem, message: String) -> Error {
    Error::State {
        path: path.to_path_buf(),
        problem,
        message,
    }
}

impl State {
    fn new(
        parameters: Params,
        columns: Columns,
        many: Option<usize>,
        tuning: ManyTuning,
        scales: Option<Spreads>,
    ) -> Result<State, Error> {
        let dim = columns.sensation.len();
        let learner: Anticipator<f64, Vec<f64>> = match &scales {
            None => parameters.build(vec![0.0; dim])?,
            Some(s) => ScaleFree::new()
                .k_range(s.k_range)
                .l_range(s.l_range)
                .forgetting(parameters.forgetting)
                .build(s.reward, &s.columns, vec![0.0; dim])?,
        };
        let parameters = learner.params();
        let many = many
            .map(|capacity| {
                let p = tuning.params(parameters.k, scales.as_ref().map(|s| s.reward));
                ManyRewardsDyn::build(p, capacity, vec![0.0; dim])
            })
            .transpose()?;
        Ok(State {
            format: STATE_FORMAT.into(),
            version: STATE_VERSION,
            parameters,
            columns,
            rows_total: 0,
            skipped_total: 0,
            last_time: None,
            pending: None,
            input: None,
            trace: None,
            learner,
            many,
            first_time: None,
            scales,
            seen: Some(Seen::new(dim, 0)),
        })
    }

    /// Reads a state file, refusing one of another format or version, of other parameters
    /// or columns, or with a field out of range or contradicting another.
    pub fn load(
        path: &Path,
        parameters: &Params,
        columns: &Columns,
        many: Option<usize>,
        scale_free: Option<&ScaleFreeOptions>,
    ) -> Result<State, Error> {
        State::load_with(path, parameters, columns, many, None, scale_free)
    }

    /// [`State::load`], also refusing a many-rewards learner whose parameters are not those
    /// `tuning` asks for (`learn --prominence`, `--smoothing`).
    pub fn load_tuned(
        path: &Path,
        parameters: &Params,
        columns: &Columns,
        many: Option<usize>,
        tuning: ManyTuning,
        scale_free: Option<&ScaleFreeOptions>,
    ) -> Result<State, Error> {
        State::load_with(path, parameters, columns, many, Some(tuning), scale_free)
    }

    fn load_with(
        path: &Path,
        parameters: &Params,
        columns: &Columns,
        many: Option<usize>,
        tuning: Option<ManyTuning>,
        scale_free: Option<&ScaleFreeOptions>,
    ) -> Result<State, Error> {
        use StateProblem::*;
        let text = std::fs::read_to_string(path)
            .map_err(|e| state_error(path, Unreadable, format!("cannot be read: {e}")))?;
        let mut state = State::parse(&text)
            .map_err(|(problem, message)| state_error(path, problem, message))?;
        match (scale_free, &state.scales) {
            (None, None) => {}
            (Some(_), None) => {
                return Err(state_error(
                    path,
                    Parameters,
                    format!(
                        "saved with absolute parameters ({}), given scale-free ones; refusing to resume",
                        describe(&state.parameters)
                    ),
                ))
            }
            (None, Some(s)) => {
                return Err(state_error(
                    path,
                    Parameters,
                    format!(
                        "saved scale-free (k·range = {}, l·range = {}), given absolute parameters; refusing to resume",
                        short(s.k_range),
                        short(s.l_range)
                    ),
                ))
            }
            (Some(o), Some(s)) => {
                s.agree(o, columns).map_err(|m| {
                    state_error(path, Parameters, format!("{m}; refusing to resume"))
                })?;
            }
        }
        // Scale-free, the state's k and l are those its spreads gave: only the rule is asked.
        let asked = match scale_free {
            None => *parameters,
            Some(_) => state.parameters.forgetting(parameters.forgetting),
        };
        if state.parameters != asked {
            return Err(state_error(
                path,
                Parameters,
                format!(
                    "saved with different parameters; refusing to resume.\n  saved: {}\n  given: {}",
                    describe(&state.parameters),
                    describe(&asked)
                ),
            ));
        }
        let saved_many = state.many.as_ref().map(|m| m.capacity());
        if saved_many != many {
            let say = |m: Option<usize>| match m {
                Some(c) => format!("many rewards at capacity {c}"),
                None => "the paper's system alone".to_string(),
            };
            return Err(state_error(
                path,
                Parameters,
                format!(
                    "saved with {}, given {}; refusing to resume",
                    say(saved_many),
                    say(many)
                ),
            ));
        }
        if let (Some(tuning), Some(m)) = (tuning, &state.many) {
            let asked = tuning.params(state.parameters.k, state.scales.as_ref().map(|s| s.reward));
            let saved = m.params();
            if (saved.prominence, saved.smoothing) != (asked.prominence, asked.smoothing) {
                return Err(state_error(
                    path,
                    Parameters,
                    format!(
                        "saved with many rewards at prominence {} and smoothing {}, given {} and {} (--prominence, --smoothing); refusing to resume",
                        short(saved.prominence),
                        short(saved.smoothing),
                        short(asked.prominence),
                        short(asked.smoothing)
                    ),
                ));
            }
        }
        if state.columns != *columns {
            return Err(state_error(
                path,
                Columns,
                format!(
                    "saved for columns ({}), given ({}); refusing to resume",
                    state.columns.describe(),
                    columns.describe()
                ),
            ));
        }
        state
            .check_fields()
            .map_err(|m| state_error(path, Field, format!("{m}; refusing to resume")))?;
        if state.seen.is_none() {
            let learned = state.learner.samples();
            state.seen = Some(Seen::new(columns.sensation.len(), learned));
        }
        Ok(state)
    }

    /// A state from the text of a state file, refusing one of another format or version,
    /// or with a field out of range or contradicting another: the checks of
    /// [`State::load`] but for the comparison with a run's parameters and columns. For
    /// programs that keep a state elsewhere than in a file (the Python package's
    /// `Anticipator.from_json`). The message names the field.
    pub fn from_json_str(text: &str) -> Result<State, String> {
        let mut state = State::parse(text).map_err(|(_, message)| message)?;
        state.check_fields()?;
        if state.seen.is_none() {
            let learned = state.learner.samples();
            state.seen = Some(Seen::new(state.columns.sensation.len(), learned));
        }
        Ok(state)
    }

    /// Learns one sample of duration `dt` (at time stamp `t`, for what the state saw): the
    /// paper's learner, the many-rewards learner if any (which checks the same, so it cannot
    /// refuse what the first took), and [`Seen`]. Counts no row (`rows_total` is the
    /// caller's). On error nothing has changed.
    pub fn learn_sample(
        &mut self,
        sensation: &[f64],
        reward: f64,
        dt: f64,
        t: Option<f64>,
    ) -> Result<(), anticipate::Error> {
        self.learner.update_dt(sensation, reward, dt)?;
        if let Some(m) = self.many.as_mut() {
            m.update_dt(sensation, reward, dt)?;
        }
        if let Some(seen) = self.seen.as_mut() {
            seen.push(sensation, reward, dt, t, &self.learner);
        }
        Ok(())
    }

    /// The state's text, as [`State::save`] writes it.
    pub fn to_json_string(&self) -> serde_json::Result<String> {
        serde_json::to_string(self)
    }

    /// A new state of `columns`, as a run that has read no row holds it; with `many`, the
    /// many-rewards learner at that capacity (see [`Options::many`]).
    pub fn fresh(
        parameters: Params,
        columns: Columns,
        many: Option<usize>,
    ) -> Result<State, Error> {
        columns.check()?;
        State::new(
            parameters.validate()?,
            columns,
            many,
            ManyTuning::default(),
            None,
        )
    }

    /// A new scale-free state of `columns` ([`crate::scales`]): k and each column's l from
    /// `spreads`, the rule `forgetting`; with `many`, the many-rewards learner at that capacity.
    pub fn fresh_scale_free(
        forgetting: Forgetting,
        columns: Columns,
        many: Option<usize>,
        spreads: Spreads,
    ) -> Result<State, Error> {
        columns.check()?;
        let parameters = Params::new().forgetting(forgetting).validate()?;
        State::new(
            parameters,
            columns,
            many,
            ManyTuning::default(),
            Some(spreads),
        )
    }

    /// The format, version and fields of a state file's text, unchecked against each other.
    fn parse(text: &str) -> Result<State, (StateProblem, String)> {
        use StateProblem::*;
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| (Unreadable, format!("not a state file (not JSON: {e})")))?;
        if value.get("format").and_then(|f| f.as_str()) != Some(STATE_FORMAT) {
            return Err((
                Unreadable,
                format!("not a state file of anticipate learn (no \"format\": \"{STATE_FORMAT}\")"),
            ));
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == u64::from(STATE_VERSION) => {}
            Some(1) => {
                return Err((
                    Version,
                    format!(
                        "state format version 1, written by an older anticipate learn that did not record how far into its input it got; this program reads version {STATE_VERSION} and cannot resume it safely: move it away to learn from the start"
                    ),
                ))
            }
            Some(v) => {
                return Err((
                    Version,
                    format!("state format version {v}, this program reads version {STATE_VERSION}"),
                ))
            }
            None => {
                return Err((
                    Version,
                    format!("no state format version (this program reads version {STATE_VERSION})"),
                ))
            }
        }
        serde_path_to_error::deserialize(value).map_err(|e| {
            let at = e.path().to_string();
            (
                Unreadable,
                format!("malformed state file: {} (at {at})", e.into_inner()),
            )
        })
    }

    /// Every field in range and consistent with the others; the message names the field.
    fn check_fields(&self) -> Result<(), String> {
        let count = |name: &str, v: u64| {
            if v > MAX_COUNT {
                Err(format!(
                    "field \"{name}\" = {v} is out of range (at most 2^53 = {MAX_COUNT})"
                ))
            } else {
                Ok(())
            }
        };
        count("rows_total", self.rows_total)?;
        count("skipped_total", self.skipped_total)?;
        if self.skipped_total > self.rows_total {
            return Err(format!(
                "field \"skipped_total\" = {} exceeds \"rows_total\" = {}",
                self.skipped_total, self.rows_total
            ));
        }
        // Columns as `Columns::check` takes them from a user: an edited state with a name
        // twice made the summary drop a component (a cold test).
        self.columns
            .check()
            .map_err(|e| format!("field \"columns\": {e}"))?;
        let dim = self.columns.sensation.len();
        // The learner's own fields were checked when it was read (the core's snapshot).
        // Which field disagrees with which, for a user who edited one (a cold test).
        if self.learner.dim() != dim {
            return Err(format!(
                "field \"learner\" has {} sensation components where \"columns\" names {dim} \
                 (edited or corrupted)",
                self.learner.dim()
            ));
        }
        if self.learner.params() != self.parameters {
            return Err(format!(
                "field \"learner\" holds the parameters {:?}, where \"parameters\" says {:?} \
                 (edited or corrupted)",
                self.learner.params(),
                self.parameters
            ));
        }
        if let Some(t0) = self.first_time {
            if !(self.last_time.is_some_and(|t| t0.is_finite() && t0 <= t)) {
                return Err(format!(
                    "field \"first_time\" = {} is not a time stamp at or before \"last_time\"",
                    short(t0)
                ));
            }
        }
        if let Some(seen) = &self.seen {
            seen.check(dim)?;
            if seen.since.checked_add(seen.rows) != Some(self.learner.samples()) {
                return Err(format!(
                    "field \"seen\" covers {} rows after {}, but \"learner\" holds {} samples",
                    seen.rows,
                    seen.since,
                    self.learner.samples()
                ));
            }
        }
        if let Some(s) = &self.scales {
            let fine = s.columns.len() == dim
                && (0..dim).all(|j| {
                    let l = s.l_range / s.columns[j];
                    self.learner.l_of(j) == Some(l)
                })
                && self.learner.params().k == s.k_range / s.reward;
            if !fine {
                return Err("field \"scales\" is inconsistent with \"learner\"".into());
            }
            let named =
                |n: &String| self.columns.sensation.contains(n) || *n == self.columns.reward;
            if !s.given.iter().chain(&s.constant).all(named) {
                return Err(
                    "field \"scales\" names a column that is not one of the state's".into(),
                );
            }
        } else if self.learner.is_per_column() {
            return Err("field \"learner\" has one l per column but no \"scales\"".into());
        }
        if let Some(m) = &self.many {
            if m.dim() != dim || m.samples() != self.learner.samples() {
                return Err(format!(
                    "field \"many\" is inconsistent with \"learner\" ({} components, {} samples, against {dim} and {})",
                    m.dim(),
                    m.samples(),
                    self.learner.samples()
                ));
            }
        }
        let learned = self.rows_total - self.skipped_total;
        let held = u64::from(self.pending.is_some());
        if self.learner.samples().checked_add(held) != Some(learned) {
            return Err(format!(
                "field \"learner\" holds {} samples, but \"rows_total\" − \"skipped_total\" = {learned} rows were learned",
                self.learner.samples() + held.min(u64::MAX - self.learner.samples())
            ));
        }
        if let Some(p) = &self.pending {
            let fine = p.sensation.len() == dim
                && p.time.is_finite()
                && p.reward.is_finite()
                && p.sensation.iter().all(|v| v.is_finite());
            if !fine || self.learner.samples() != 0 {
                return Err("field \"pending\" is inconsistent".into());
            }
        }
        if self.last_time.is_some_and(|t| !t.is_finite()) {
            return Err("field \"last_time\" is not a finite number".into());
        }
        if self.last_time.is_some() != self.columns.time.is_some() && learned > 0 {
            return Err("field \"last_time\" does not match the time column".into());
        }
        if let Some(m) = &self.input {
            count("input.rows", m.rows)?;
            if m.rows > self.rows_total {
                return Err(format!(
                    "field \"input.rows\" = {} exceeds \"rows_total\" = {}",
                    m.rows, self.rows_total
                ));
            }
            if m.line < m.rows {
                return Err(format!(
                    "field \"input.line\" = {} is before row {} of the input",
                    m.line, m.rows
                ));
            }
        }
        if let Some(t) = &self.trace {
            if t.bytes > i64::MAX as u64 {
                return Err(format!(
                    "field \"trace.bytes\" = {} is out of range",
                    t.bytes
                ));
            }
        }
        Ok(())
    }

    /// Writes the state to `path` atomically: a temporary file beside it, flushed to disk,
    /// then renamed over it, so a crash leaves either the old or the new state.
    ///
    /// A state that would not read back (a number grown past the largest float is written
    /// as JSON's `null`) is refused before anything is written: the file keeps the last
    /// state that did.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let json = serde_json::to_vec(self).map_err(std::io::Error::other)?;
        let text = std::str::from_utf8(&json).map_err(std::io::Error::other)?;
        if let Err((_, message)) = State::parse(text) {
            return Err(std::io::Error::other(format!(
                "the learned state would not read back ({message}); the state file keeps the last one that did"
            )));
        }
        write_atomically(path, &json)
    }

    /// The six learned sensations now (the pending first row, if alone, is all of them);
    /// `None` before any row.
    pub fn learned(&self) -> Option<Learned> {
        if self.learner.samples() == 0 {
            let p = self.pending.as_ref()?;
            let mut probe = self.learner.clone();
            // After one sample every sensation equals it, whatever its duration.
            return probe
                .update(&p.sensation, p.reward)
                .ok()
                .map(|()| Learned::of(&probe));
        }
        Some(Learned::of(&self.learner))
    }
}

fn describe(p: &Params) -> String {
    let (k, rule, l) = values(p);
    format!(
        "k = {}, gamma = {}, forgetting = {}, l = {}",
        short(k),
        short(rule.gamma()),
        rule.name(),
        short(l)
    )
}

/// The lock of a state file, held for a run: `.<name>.lock` beside the file its links
/// lead to, locked with the operating system's advisory lock (`flock` on Unix), which ends
/// with the process however it ends, so that a run killed with `kill -9` leaves nothing to
/// clear by hand. The file itself stays (removing it would let two later runs lock two
/// different files of one name).
#[derive(Debug)]
pub struct StateLock {
    _file: std::fs::File,
}

impl StateLock {
    /// Takes the lock of the state file `path`, or says why not.
    pub fn take(path: &Path) -> Result<StateLock, Error> {
        let unusable = |error| Error::StateUnusable {
            path: path.to_path_buf(),
            error,
        };
        let target = through_links(path).map_err(unusable)?;
        // A name too long to save under was refused only when the state was saved, after
        // the run (a cold test: the rows of a pipe were lost).
        crate::outputs::check_name_length(&target).map_err(unusable)?;
        // A state is a file: a device or a pipe read as one (`/dev/zero`) had no end, and
        // its lock would have been made in /dev.
        if let Ok(m) = std::fs::metadata(&target) {
            if !m.is_file() {
                return Err(unusable(std::io::Error::other(format!(
                    "{} is not a regular file",
                    target.display()
                ))));
            }
        }
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "state".into());
        let lock = folder(&target).join(lock_name(&name));
        let failed = |error| Error::StateLock {
            path: path.to_path_buf(),
            lock: lock.clone(),
            error,
        };
        match try_lock_file(&lock) {
            Ok(Some(file)) => Ok(StateLock { _file: file }),
            Ok(None) => Err(failed(None)),
            Err(e) => Err(failed(Some(e))),
        }
    }
}

/// The six learned sensations, each one value per sensation column.
#[derive(Clone, Debug, PartialEq)]
pub struct Learned {
    /// desired, avoided, desired_max, desired_min, avoided_max, avoided_min.
    pub values: [Vec<f64>; 6],
}

/// The names of [`Learned::values`], in order.
pub const LEARNED_NAMES: [&str; 6] = anticipate::OUTPUTS;

impl Learned {
    fn of(a: &Anticipator<f64, Vec<f64>>) -> Learned {
        Learned {
            values: a.outputs().map(|v| v.to_vec()),
        }
    }
}

/// The learned sensations by name and column, or `null` each when nothing is learned.
fn learned_json(
    learned: Option<&Learned>,
    names: &[String],
) -> serde_json::Map<String, serde_json::Value> {
    let mut out = serde_json::Map::new();
    for (i, what) in LEARNED_NAMES.iter().enumerate() {
        let value = match learned {
            Some(l) => serde_json::Value::Object(
                names
                    .iter()
                    .cloned()
                    .zip(l.values[i].iter().map(|&v| serde_json::json!(v)))
                    .collect(),
            ),
            None => serde_json::Value::Null,
        };
        out.insert((*what).into(), value);
    }
    out
}

/// The trace's header line: `t`, the sensations, `reward`, then each learned sensation.
fn trace_header(columns: &Columns, many: bool) -> String {
    let mut header = vec!["t".to_string()];
    header.extend(columns.sensation.iter().cloned());
    header.push("reward".into());
    for what in LEARNED_NAMES {
        header.extend(columns.sensation.iter().map(|s| format!("{what}_{s}")));
    }
    if many {
        header.push("anticipated".into());
    }
    header.join(",") + "\n"
}

/// The trace file, written in whole rows: rows gather in `buf`, which is written out only
/// at row boundaries, so whatever ends the run the file ends with a whole row.
struct Trace {
    file: std::fs::File,
    path: PathBuf,
    buf: Vec<u8>,
    /// Bytes in the file.
    written: u64,
    /// A write failed (and was reported): write nothing more.
    failed: bool,
}

impl Trace {
    fn flush(&mut self) -> std::io::Result<()> {
        if self.failed || self.buf.is_empty() {
            return Ok(());
        }
        if let Err(e) = self.file.write_all(&self.buf) {
            self.failed = true;
            return Err(e);
        }
        self.written += self.buf.len() as u64;
        self.buf.clear();
        Ok(())
    }
}

/// What a signal handler needs to leave things consistent: everything but the input and
/// standard output. It is locked while a row is learned (never while the input is read or
/// standard output written, which may block for ever).
struct Core {
    state: State,
    state_path: Option<PathBuf>,
    trace: Option<Trace>,
    /// The online line of the row just handled, for the caller to write.
    online: Option<Vec<u8>>,
    name: String,
    rows_read: u64,
    rows_skipped: u64,
    resumed_after: u64,
    cleaned: bool,
    line_buf: String,
    /// The state file existed when the run started: a run that then reads no row leaves it
    /// as it was (a `--from-start` run stopped at its first row must not forget the input
    /// the state had learned).
    existed: bool,
}

/// Which write failed first in [`Core::save`], and why the state was not saved, if it was not.
struct SaveFailure {
    what: String,
    error: std::io::Error,
    state_unsaved: Option<String>,
}

impl Core {
    /// Flushes the trace's whole rows, then saves the state (even if the trace failed).
    fn save(&mut self) -> Result<(), SaveFailure> {
        let mut failure = None;
        if let Some(t) = self.trace.as_mut() {
            if let Err(error) = t.flush() {
                failure = Some(SaveFailure {
                    what: format!("the trace {}", t.path.display()),
                    error,
                    state_unsaved: None,
                });
            }
            if let Some(mark) = self.state.trace.as_mut() {
                mark.bytes = t.written;
            }
        }
        if let Some(p) = self.state_path.as_ref().filter(|_| !self.unchanged()) {
            if !self.cleaned {
                self.cleaned = true;
                remove_stale_temporaries(p);
            }
            if let Err(error) = self.state.save(p) {
                let reason = Some(error.to_string());
                match failure.as_mut() {
                    Some(f) => f.state_unsaved = reason,
                    None => {
                        failure = Some(SaveFailure {
                            what: format!("the state file {}", p.display()),
                            error,
                            state_unsaved: reason,
                        })
                    }
                }
            }
        }
        failure.map_or(Ok(()), Err)
    }

    /// Whether this run has read no row of a state file that existed: nothing to save.
    fn unchanged(&self) -> bool {
        self.existed && self.rows_read == 0
    }

    /// Saves after an error, and says what the state file now holds.
    fn save_for_report(&mut self) -> Saved {
        let Some(path) = self.state_path.clone() else {
            let _ = self.save();
            return Saved::NoStateFile;
        };
        if self.unchanged() {
            let _ = self.save();
            return Saved::Unchanged;
        }
        match self.save() {
            Err(SaveFailure {
                state_unsaved: Some(reason),
                ..
            }) => Saved::Failed { path, reason },
            _ => Saved::Saved {
                path,
                rows: self.rows_read,
                rows_total: self.state.rows_total,
                after_line: self.state.input.as_ref().map_or(0, |m| m.line),
            },
        }
    }

    fn output_error(&mut self, what: String, error: std::io::Error) -> Error {
        let saved = Box::new(self.save_for_report());
        Error::Output { what, error, saved }
    }

    /// Learns one checked row; a time that does not increase is a row error.
    fn learn(&mut self, row: RowView<'_>, time_place: &Option<Place>) -> Result<(), InputError> {
        let s = &mut self.state;
        let bad = |message: String| InputError {
            line: row.line,
            place: time_place.clone(),
            message,
            row_error: true,
        };
        let dt = match (row.time, s.last_time) {
            (None, _) => 1.0,
            (Some(t), None) if s.learner.samples() == 0 && s.pending.is_none() => {
                s.pending = Some(Pending {
                    time: t,
                    sensation: row.sensation.to_vec(),
                    reward: row.reward,
                });
                s.last_time = Some(t);
                return Ok(());
            }
            (Some(t), last) => {
                let last = last.unwrap_or(t);
                let dt = t - last;
                if !dt.is_finite() {
                    return Err(bad(format!(
                        "the gap from time {} to time {} is not a finite number: time stamps must be closer",
                        short(last),
                        short(t)
                    )));
                }
                if dt <= 0.0 {
                    return Err(bad(format!(
                        "time {} does not increase after {}: time stamps must increase",
                        short(t),
                        short(last)
                    )));
                }
                dt
            }
        };
        let core = |e: anticipate::Error| InputError {
            line: row.line,
            place: None,
            message: e.to_string(),
            row_error: true,
        };
        if let Some(p) = &s.pending {
            // The first row lasts as long as the gap to the second (its own is unknown).
            let mut probe = s.learner.clone();
            probe.update_dt(&p.sensation, p.reward, dt).map_err(core)?;
            probe
                .update_dt(row.sensation, row.reward, dt)
                .map_err(core)?;
            if let Some(m) = s.many.as_mut() {
                // The learner took both samples: the same checks cannot refuse them here.
                m.update_dt(&p.sensation, p.reward, dt).map_err(core)?;
                m.update_dt(row.sensation, row.reward, dt).map_err(core)?;
            }
            s.first_time = Some(p.time);
            if let Some(seen) = s.seen.as_mut() {
                // What the run saw after each of the two samples, as if learned one by one.
                let mut first = s.learner.clone();
                let _ = first.update_dt(&p.sensation, p.reward, dt);
                seen.push(&p.sensation, p.reward, dt, Some(p.time), &first);
                seen.push(row.sensation, row.reward, dt, row.time, &probe);
            }
            s.learner = probe;
            s.pending = None;
        } else {
            s.learn_sample(row.sensation, row.reward, dt, row.time)
                .map_err(core)?;
        }
        s.last_time = row.time.or(s.last_time);
        Ok(())
    }

    /// The trace row and the online line of a row just consumed.
    fn emit(&mut self, row: RowView<'_>, skipped: Option<&InputError>) -> Result<(), Error> {
        if self.trace.is_none() && self.online.is_none() {
            return Ok(());
        }
        let learned = self.state.learned();
        let index = self.state.rows_total;
        if let (Some(t), None, Some(learned)) = (self.trace.as_mut(), skipped, &learned) {
            let b = &mut self.line_buf;
            b.clear();
            match row.time {
                Some(t) => push_number(b, t),
                None => b.push_str(itoa::Buffer::new().format(index)),
            }
            for &v in row.sensation.iter().chain(std::iter::once(&row.reward)) {
                b.push(',');
                push_number(b, v);
            }
            for values in &learned.values {
                for &v in values {
                    b.push(',');
                    push_number(b, v);
                }
            }
            if let Some(m) = &self.state.many {
                b.push(',');
                b.push_str(itoa::Buffer::new().format(m.len()));
            }
            b.push('\n');
            t.buf.extend_from_slice(b.as_bytes());
            if t.buf.len() >= 1 << 16 {
                if let Err(e) = t.flush() {
                    let what = format!("the trace {}", t.path.display());
                    return Err(self.output_error(what, e));
                }
            }
        }
        if let Some(out) = self.online.as_mut() {
            let mut line = serde_json::Map::new();
            line.insert("row".into(), index.into());
            line.insert("line".into(), row.line.into());
            match skipped {
                Some(e) => {
                    line.insert("skipped".into(), true.into());
                    line.insert("reason".into(), e.to_string().into());
                }
                None => {
                    if let Some(t) = row.time {
                        line.insert("t".into(), serde_json::json!(t));
                    }
                }
            }
            line.extend(learned_json(
                learned.as_ref(),
                &self.state.columns.sensation,
            ));
            if let Some(m) = &self.state.many {
                line.insert("anticipated".into(), m.len().into());
            }
            out.clear();
            // Serialising a map of strings and numbers cannot fail.
            let _ = serde_json::to_writer(&mut *out, &line);
            out.push(b'\n');
        }
        Ok(())
    }

    /// Handles the reader's answer for one row; `Ok(false)` at the end of the input.
    fn step(
        &mut self,
        next: Result<bool, InputError>,
        row: RowView<'_>,
        position: Position,
        options: &Options,
        time_place: &Option<Place>,
    ) -> Result<bool, Error> {
        if let Some(o) = self.online.as_mut() {
            o.clear();
        }
        let learned = match next {
            Ok(false) => return Ok(false),
            Ok(true) => self.learn(row, time_place),
            Err(e) => Err(e),
        };
        let skipped = match learned {
            Ok(()) => None,
            Err(e) if e.row_error && options.skip_invalid => Some(e),
            Err(error) => {
                let saved = Box::new(self.save_for_report());
                return Err(Error::Input {
                    input: self.name.clone(),
                    error,
                    saved,
                });
            }
        };
        self.rows_read += 1;
        self.state.rows_total += 1;
        if let Some(m) = self.state.input.as_mut() {
            m.rows = position.records;
            m.line = position.line;
            m.fingerprint = position.fingerprint;
        }
        if let Some(e) = &skipped {
            self.rows_skipped += 1;
            self.state.skipped_total += 1;
            if self.rows_skipped <= SKIPPED_SHOWN {
                note!("skipped {}: {e}", self.name);
            }
            if self.rows_skipped == SKIPPED_SHOWN {
                note!("(further bad rows are skipped and counted, not shown)");
            }
        }
        self.emit(row, skipped.as_ref())?;
        if let (Some(n), Some(_)) = (options.checkpoint_every, &self.state_path) {
            if self.state.rows_total.is_multiple_of(n) {
                if let Err(f) = self.save() {
                    return Err(self.output_error(f.what, f.error));
                }
            }
        }
        Ok(true)
    }

    /// Saves at the end of the input and returns the summary.
    fn finish(&mut self) -> Result<serde_json::Value, Error> {
        if let Err(f) = self.save() {
            return Err(self.output_error(f.what, f.error));
        }
        let mut s = summary(&self.state, self.rows_read, self.rows_skipped);
        s["resumed_after"] = self.resumed_after.into();
        Ok(s)
    }
}

/// A line on standard error; a standard error that cannot be written loses it (and never
/// stops the run, as `eprintln!` would by panicking).
macro_rules! note {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
use note;

/// A number that reads back to the same f64, short: ryu's shortest round-trip form.
fn push_number(buf: &mut String, v: f64) {
    buf.push_str(ryu::Buffer::new().format(v));
}

/// The summary printed at the end: parameters, columns, row counts, and the learned
/// sensations (each `null` when no row was learned).
pub fn summary(state: &State, rows_read: u64, rows_skipped: u64) -> serde_json::Value {
    let (k, rule, l) = values(&state.parameters);
    let mut out = serde_json::json!({
        "parameters": {
            "k": number::json(k),
            "gamma": rule.gamma(),
            "forgetting": rule.name(),
            "l": number::json(l),
        },
        "columns": state.columns,
        "rows_read": rows_read,
        "rows_skipped": rows_skipped,
        "rows_total": state.rows_total,
        "skipped_total": state.skipped_total,
        "learned": learned_json(state.learned().as_ref(), &state.columns.sensation),
    });
    if state.learner.is_per_column() {
        // One l per column (scale-free): `l` above is column 0's.
        let l: serde_json::Map<String, serde_json::Value> = state
            .columns
            .sensation
            .iter()
            .enumerate()
            .map(|(j, n)| {
                (
                    n.clone(),
                    number::json(state.learner.l_of(j).unwrap_or(f64::NAN)),
                )
            })
            .collect();
        out["parameters"]["l_columns"] = l.into();
    }
    if let serde_json::Value::Object(o) = &mut out {
        if let Some(s) = &state.scales {
            o.insert("scales".into(), s.json(&state.columns));
        }
        o.insert("effective_samples".into(), effective_samples_json(state));
        if let Some((seen, learner)) = seen_now(state) {
            o.insert("seen".into(), seen.json(&state.columns.sensation, &learner));
        }
        o.insert(
            "warnings".into(),
            serde_json::to_value(warnings(state)).unwrap_or_default(),
        );
        if let Some(m) = &state.many {
            o.insert("anticipated".into(), anticipated_json(m, state));
        }
    }
    out
}

/// What a state saw, with the learner it saw it with. A timed input's first row waits for
/// the second to get its duration; alone, it counts as seen (lasting 1), as
/// [`State::learned`] reports it.
fn seen_now(state: &State) -> Option<(Seen, Anticipator<f64, Vec<f64>>)> {
    let mut seen = state.seen.clone()?;
    let mut learner = state.learner.clone();
    if let (Some(p), 0) = (&state.pending, learner.samples()) {
        if learner.update(&p.sensation, p.reward).is_ok() {
            seen.push(&p.sensation, p.reward, 1.0, Some(p.time), &learner);
        }
    }
    Some((seen, learner))
}

/// The warnings on what a state saw and learned ([`Seen::warnings`]).
pub fn warnings(state: &State) -> Vec<Warning> {
    seen_now(state).map_or_else(Vec::new, |(seen, learner)| {
        seen.warnings(
            &state.columns.sensation,
            &state.columns.reward,
            &learner,
            state.columns.time.as_deref(),
            state.scales.as_ref().map(|s| (s.k_range, s.l_range)),
        )
    })
}

/// Kish's effective sample size behind each learned sensation: one number for the desired
/// and avoided sensations (they weigh whole rows), one per column for each extreme; `null`
/// before any row, or for a state saved before anticipate recorded it.
fn effective_samples_json(state: &State) -> serde_json::Value {
    let a = &state.learner;
    let names = &state.columns.sensation;
    let mut out = serde_json::Map::new();
    for o in anticipate::Output::ALL {
        let value = match o {
            anticipate::Output::Desired | anticipate::Output::Avoided => {
                serde_json::json!(a.effective_samples(o, 0))
            }
            _ => names
                .iter()
                .enumerate()
                .map(|(j, n)| (n.clone(), serde_json::json!(a.effective_samples(o, j))))
                .collect::<serde_json::Map<_, _>>()
                .into(),
        };
        out.insert(o.name().into(), value);
    }
    out.into()
}

/// The `anticipated` object of the summary: `rewards` (highest first) and `punishments`
/// (lowest first), each entry with its sensation by column, its reward level, weight,
/// visits, width and `last_seen` (the time stamp with a time column, else the 1-based index
/// among the rows learned).
fn anticipated_json(m: &ManyRewardsDyn<f64, Vec<f64>>, state: &State) -> serde_json::Value {
    let names = &state.columns.sensation;
    let entry = |a: &&anticipate::Anticipation<f64, Vec<f64>>| {
        let sensation: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .cloned()
            .zip(a.sensation().iter().map(|&v| serde_json::json!(v)))
            .collect();
        let last_seen = match state.first_time {
            Some(t0) => serde_json::json!(t0 + a.last_seen()),
            None => serde_json::json!(a.last_seen().round() as u64 + 1),
        };
        serde_json::json!({
            "sensation": sensation,
            "reward": a.reward(),
            "weight": a.weight(),
            "visits": a.visits(),
            "width": a.width(),
            "last_seen": last_seen,
        })
    };
    let p = m.params();
    serde_json::json!({
        "capacity": m.capacity(),
        "parameters": {
            "k": p.k,
            "prominence": p.prominence,
            "smoothing": p.smoothing,
            "merge_widths": p.merge_widths,
            "forget_after": number::json(p.forget_after),
            "background": p.background,
        },
        "typical_reward": m.typical_reward(),
        "rewards": m.ranked(Kind::Reward).iter().map(entry).collect::<Vec<_>>(),
        "punishments": m.ranked(Kind::Punishment).iter().map(entry).collect::<Vec<_>>(),
    })
}

/// An input, opened.
pub struct Opened {
    /// Its name for messages: the path, or `<stdin>`.
    pub name: String,
    /// The bytes.
    pub reader: Box<dyn Read + Send>,
    /// Its length in bytes when it is a regular file (for a progress display).
    pub len: Option<u64>,
}

impl std::fmt::Debug for Opened {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Opened")
            .field("name", &self.name)
            .field("len", &self.len)
            .finish_non_exhaustive()
    }
}

/// The input the options name, opened: standard input if `input` is `None` or `-`.
pub fn open_input(options: &Options) -> Result<Opened, Error> {
    match &options.input {
        Some(p) if p.as_os_str() != "-" => {
            let file = std::fs::File::open(p).map_err(|error| Error::Open {
                path: p.clone(),
                error,
            })?;
            let len = file
                .metadata()
                .ok()
                .filter(|m| m.is_file())
                .map(|m| m.len());
            Ok(Opened {
                name: p.display().to_string(),
                reader: Box::new(file),
                len,
            })
        }
        _ => Ok(Opened {
            name: "<stdin>".to_string(),
            reader: Box::new(std::io::stdin()),
            len: None,
        }),
    }
}

/// Runs `learn` on the input the options name (a file, or standard input); `stdout` takes
/// the online lines. Returns the summary.
pub fn run(options: &Options, stdout: Box<dyn Write + Send>) -> Result<serde_json::Value, Error> {
    let input = open_input(options)?;
    run_on(options, &input.name, input.reader, stdout)
}

/// A path as it would be once created: its folder's canonical path and its name.
fn canonical(path: &Path) -> Option<PathBuf> {
    std::fs::canonicalize(path).ok().or_else(|| {
        let dir = std::fs::canonicalize(folder(path)).ok()?;
        Some(dir.join(path.file_name()?))
    })
}

/// Whether writing `b` would write `a`: the same regular file (device and inode, so links
/// are caught), or, for files not there yet, the same canonical path.
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        #[cfg(unix)]
        (Ok(ma), Ok(mb)) => {
            use std::os::unix::fs::MetadataExt;
            ma.is_file() && ma.dev() == mb.dev() && ma.ino() == mb.ino()
        }
        #[cfg(not(unix))]
        (Ok(ma), Ok(_)) if !ma.is_file() => false,
        _ => canonical(a).is_some_and(|ca| canonical(b) == Some(ca)),
    }
}

/// Before anything is written: each output's folder exists, and no two roles name the same
/// file (an output over the input would destroy it).
fn check_files(options: &Options) -> Result<(), Error> {
    if options.trace.is_some() {
        let header = trace_header(&options.columns, options.many.is_some());
        let mut seen = std::collections::HashSet::new();
        for name in header.trim_end().split(',') {
            if !seen.insert(name) {
                return Err(Error::TraceColumns { name: name.into() });
            }
        }
    }
    for (role, path) in [(Role::Trace, &options.trace), (Role::State, &options.state)] {
        if let Some(p) = path {
            if !folder(p).is_dir() {
                return Err(Error::NoFolder {
                    role,
                    path: p.clone(),
                });
            }
        }
    }
    let input = match &options.input {
        Some(p) if p.as_os_str() != "-" => Some(p.clone()),
        // Standard input redirected from a file (`< log.csv`) is that file.
        _ if cfg!(unix) => Some(PathBuf::from("/dev/stdin")),
        _ => None,
    };
    let files = [
        (Role::Input, input),
        (Role::Trace, options.trace.clone()),
        (Role::State, options.state.clone()),
    ];
    for (i, (first, a)) in files.iter().enumerate() {
        for (second, b) in &files[i + 1..] {
            if let (Some(a), Some(b)) = (a, b) {
                let input_pipe =
                    *first == Role::Input && !std::fs::metadata(a).is_ok_and(|m| m.is_file());
                if !input_pipe && same_file(a, b) {
                    return Err(Error::SameFile {
                        first: *first,
                        second: *second,
                        path: b.clone(),
                    });
                }
            }
        }
    }
    Ok(())
}

/// Skips the rows the state has consumed from this input, checking their fingerprint; or,
/// for a new input (or when asked), starts a new mark. Returns the rows skipped.
fn resume(
    state: &mut State,
    rows: &mut dyn Rows,
    options: &Options,
    name: &str,
    format: Format,
) -> Result<u64, Error> {
    let header = rows.header_fingerprint();
    let other = |message: String| Error::OtherInput {
        input: name.to_string(),
        state: options.state.clone().unwrap_or_default(),
        message,
    };
    match state.input.as_mut() {
        Some(m) if m.rows > 0 && !options.from_start => {
            if m.format != format {
                return Err(other(format!(
                    "it is read as {}, but the state learned {} rows of {} as {}",
                    format.name(),
                    m.rows,
                    m.name,
                    m.format.name()
                )));
            }
            if m.header != header {
                return Err(other(format!(
                    "its header differs from that of {}, of which the state has learned {} rows",
                    m.name, m.rows
                )));
            }
            let n = rows.skip_records(m.rows).map_err(|error| Error::Input {
                input: name.to_string(),
                error,
                saved: Box::new(Saved::Unchanged),
            })?;
            if n < m.rows {
                return Err(other(format!(
                    "it has {n} rows, but the state has learned {} rows of {}",
                    m.rows, m.name
                )));
            }
            let at = rows.position();
            if at.fingerprint != m.fingerprint {
                return Err(other(format!(
                    "its first {} rows (to line {}) differ from the {} rows learned from {} (fingerprint {}, learned {})",
                    m.rows,
                    at.line,
                    m.rows,
                    m.name,
                    at.fingerprint.to_text(),
                    m.fingerprint.to_text()
                )));
            }
            m.name = name.to_string();
            m.line = at.line;
            Ok(m.rows)
        }
        _ => {
            // A state with samples but no rows of an input (the Python package's, say) can
            // only learn this one from its start: said, since it may hold these rows
            // already (a cold test).
            let held = state.learner.samples();
            if held > 0 && !options.from_start {
                note!(
                    "note: the state {} holds {held} samples but records no rows of an input \
                     (it was written by the Python package, or learned from no file): \
                     learning {name} from its first row, on top of them, as --from-start does",
                    options
                        .state
                        .as_deref()
                        .map_or_else(String::new, |p| p.display().to_string())
                );
            }
            let at = rows.position();
            state.input = Some(InputMark {
                name: name.to_string(),
                format,
                header,
                rows: 0,
                line: at.line,
                fingerprint: at.fingerprint,
            });
            Ok(0)
        }
    }
}

/// Opens the trace: a resumed state's own trace is cut back to the rows the state holds and
/// appended to; a new run's trace is created (replacing any file of that name).
fn open_trace(
    options: &Options,
    state: &mut State,
    resuming: bool,
) -> Result<Option<Trace>, Error> {
    let Some(path) = &options.trace else {
        // A later run's trace would miss this run's rows: it cannot resume a trace.
        state.trace = None;
        return Ok(None);
    };
    let header = trace_header(&options.columns, options.many.is_some());
    let meta = std::fs::metadata(path).ok();
    let fail = |error: std::io::Error| Error::Output {
        what: format!("the trace {}", path.display()),
        error,
        saved: Box::new(Saved::Unchanged),
    };
    let other = |message: String| Error::OtherTrace {
        path: path.clone(),
        message,
    };
    if let (true, Some(meta)) = (resuming, meta.as_ref().filter(|m| m.is_file())) {
        let here = canonical(path);
        let Some(mark) = state
            .trace
            .as_ref()
            .filter(|m| Some(&m.path) == here.as_ref())
        else {
            return Err(other(format!(
                "it exists, and it is not the trace this state was writing ({}): resuming would mix two runs; name a new trace file, or remove this one",
                state
                    .trace
                    .as_ref()
                    .map_or("it wrote none".to_string(), |m| m.path.display().to_string())
            )));
        };
        if meta.len() < mark.bytes {
            return Err(other(format!(
                "it holds {} bytes, fewer than the {} the state covers: it changed since",
                meta.len(),
                mark.bytes
            )));
        }
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(fail)?;
        let mut first = Vec::new();
        BufReader::new(&mut file)
            .take(header.len() as u64)
            .read_to_end(&mut first)
            .map_err(fail)?;
        if first != header.as_bytes() {
            return Err(other("its header is not this run's".into()));
        }
        // The cut must keep the header and end a row: the state's mark says where the
        // rows it holds end, and a mark edited to fall elsewhere would cut the trace there.
        let at_row_end = mark.bytes >= header.len() as u64 && {
            let mut last = [0u8; 1];
            file.seek(std::io::SeekFrom::Start(mark.bytes - 1))
                .and_then(|_| file.read_exact(&mut last))
                .map_err(fail)?;
            last[0] == b'\n'
        };
        if !at_row_end {
            return Err(other(format!(
                "the state says its rows end at byte {}, which is not the end of a row after the header: the trace or the state changed since",
                mark.bytes
            )));
        }
        file.set_len(mark.bytes).map_err(fail)?;
        file.seek(std::io::SeekFrom::End(0)).map_err(fail)?;
        return Ok(Some(Trace {
            file,
            path: path.clone(),
            buf: Vec::with_capacity(1 << 17),
            written: mark.bytes,
            failed: false,
        }));
    }
    let file = std::fs::File::create(path).map_err(fail)?;
    let regular = file.metadata().is_ok_and(|m| m.is_file());
    state.trace = regular
        .then(|| canonical(path))
        .flatten()
        .map(|path| TraceMark { path, bytes: 0 });
    let mut buf = Vec::with_capacity(1 << 17);
    buf.extend_from_slice(header.as_bytes());
    Ok(Some(Trace {
        file,
        path: path.clone(),
        buf,
        written: 0,
        failed: false,
    }))
}

/// Runs `learn` on `reader`, called `name` in messages: the input is read and parsed on a
/// thread of its own while this one learns (see the module's "Reading and learning on two
/// threads").
pub fn run_on(
    options: &Options,
    name: &str,
    reader: Box<dyn Read + Send>,
    stdout: Box<dyn Write + Send>,
) -> Result<serde_json::Value, Error> {
    run_on_with(options, name, reader, stdout, true)
}

/// [`run_on`], reading on another thread if `pipelined`, else on this one between the rows.
fn run_on_with(
    options: &Options,
    name: &str,
    reader: Box<dyn Read + Send>,
    stdout: Box<dyn Write + Send>,
    pipelined: bool,
) -> Result<serde_json::Value, Error> {
    options.columns.check()?;
    if options.checkpoint_every == Some(0) {
        return Err(Error::CheckpointEveryZero);
    }
    let parameters = match &options.scale_free {
        // Scale-free, k and l come from the spreads: only the rule is checked here.
        Some(sf) => {
            sf.check(&options.columns).map_err(Error::Spreads)?;
            Params::new()
                .forgetting(options.parameters.forgetting)
                .validate()?
        }
        None => {
            // The many-rewards learner's checks first: its k must be finite, where the
            // paper's learner takes +∞ (else k = 0 read "(+∞ allowed)", then k = ∞ failed).
            if options.many.is_some() {
                options
                    .many_tuning
                    .params(options.parameters.k, None)
                    .validate()?;
            }
            options.parameters.validate()?
        }
    };
    check_files(options)?;
    // One run at a time on a state file, and a folder that takes it, known before anything
    // is learnt (a cold test learnt a whole input, then could not save it in /proc).
    let _lock = options.state.as_deref().map(StateLock::take).transpose()?;
    // Signals are caught from here, before the scale-free pass and a resume's reading up to
    // where the state stands (both may take seconds): until the session exists there is
    // nothing to save, and a signal exits saying so.
    let session = Arc::new(std::sync::OnceLock::new());
    let interrupted = Arc::new(AtomicBool::new(false));
    let _signals = SignalsCaught(if options.state.is_some() || options.trace.is_some() {
        Some(save_on_signal(
            Arc::clone(&session),
            Arc::clone(&interrupted),
        )?)
    } else {
        None
    });
    let loaded = match &options.state {
        Some(p) if p.exists() => Some(State::load_tuned(
            p,
            &parameters,
            &options.columns,
            options.many,
            options.many_tuning,
            options.scale_free.as_ref(),
        )?),
        _ => None,
    };
    let resuming = loaded.as_ref().is_some_and(|s| s.rows_total > 0);
    let existed = loaded.is_some();
    let mut state = match loaded {
        Some(s) => s,
        None => {
            let spreads = match &options.scale_free {
                Some(sf) => Some(
                    sf.spreads(&options.columns, options.input.as_deref(), options.format)
                        .map_err(Error::Spreads)?,
                ),
                None => None,
            };
            State::new(
                parameters,
                options.columns.clone(),
                options.many,
                options.many_tuning,
                spreads,
            )?
        }
    };
    let (format, reader): (Format, Box<dyn Read + Send>) =
        match options.format.or_else(|| Format::from_name(name)) {
            Some(f) => (f, reader),
            None => {
                let (f, replayed) = Format::sniff_reader(reader);
                (f, Box::new(replayed))
            }
        };
    let buffered = BufReader::with_capacity(1 << 16, reader);
    let input_error = |error| Error::Input {
        input: name.to_string(),
        error,
        saved: Box::new(Saved::Unchanged),
    };
    let mut rows: Box<dyn Rows + Send> = match format {
        Format::Csv => Box::new(CsvRows::new(buffered, &options.columns).map_err(input_error)?),
        Format::Jsonl => Box::new(JsonlRows::new(buffered, &options.columns)),
    };
    let resumed_after = resume(&mut state, rows.as_mut(), options, name, format)?;
    if options.state.is_none() {
        // Only a state file keeps the fingerprint of the rows read (for resuming).
        rows.stop_fingerprinting();
    }
    let trace = open_trace(options, &mut state, resuming)?;
    let core = Arc::new(Mutex::new(Core {
        state,
        state_path: options.state.clone(),
        trace,
        online: options.online.then(Vec::new),
        name: name.to_string(),
        rows_read: 0,
        rows_skipped: 0,
        resumed_after,
        cleaned: false,
        line_buf: String::new(),
        existed,
    }));
    let _ = session.set(Arc::clone(&core));
    if pipelined {
        learn_all(&core, rows, options, stdout, &interrupted)
    } else {
        learn_serially(&core, rows.as_mut(), options, stdout)
    }
}

/// The signal handler of a run ([`save_on_signal`]), closed when the run returns, whatever
/// it returns.
struct SignalsCaught(Option<signal_hook::iterator::Handle>);

impl Drop for SignalsCaught {
    fn drop(&mut self) {
        if let Some(handle) = self.0.take() {
            handle.close();
        }
    }
}

/// Rows in a batch: the reading thread hands rows to the learning one in batches of at most
/// this many (fewer when the input makes it wait). Large enough that a hand-over, which may
/// wake a sleeping thread, is rare: on two idle virtual CPUs (benches/learn, 2026-12-14,
/// wall clock in alternating runs) batches of 128 rows made learning slower than on one
/// thread, and 512 to 4096 rows about twice as fast as 128.
const BATCH: usize = 1024;
/// Batches at once: one being read into, one being learned, one waiting between. With
/// [`BATCH`], this bounds the rows read ahead of the learner, so memory is constant. Three
/// were as fast as four (the binary on 10 M rows, 8 alternating rounds, 2026-12-15: median
/// 1.31 s against 1.39 s; 128 rows × 4 took 1.57 s) and hold ~90 KB less.
const BATCHES: usize = 3;

/// A row as [`Core::step`] reads it: a [`Row`]'s fields, borrowed from it or from a
/// [`Batch`], so that the learning thread reads a batch where it lies, with no copy.
#[derive(Clone, Copy)]
struct RowView<'a> {
    line: u64,
    sensation: &'a [f64],
    reward: f64,
    time: Option<f64>,
}

impl<'a> From<&'a Row> for RowView<'a> {
    fn from(row: &'a Row) -> Self {
        RowView {
            line: row.line,
            sensation: &row.sensation,
            reward: row.reward,
            time: row.time,
        }
    }
}

/// Rows read and not yet learned, in order: what [`Rows::next_row`] answered for each, the
/// row it filled and how far into the input it then was, a field to an array (one
/// allocation per field, reused from batch to batch: ~84 bytes a row with one sensation
/// column, where a `Row` each took ~128 with its own sensation's allocation).
#[derive(Default)]
struct Batch {
    next: Vec<Result<bool, Box<InputError>>>,
    line: Vec<u64>,
    reward: Vec<f64>,
    time: Vec<Option<f64>>,
    position: Vec<Position>,
    /// Where each row's sensation ends in `sensation` (a row whose reading failed may hold
    /// fewer values than the columns).
    sensation_end: Vec<u32>,
    sensation: Vec<f64>,
}

impl Batch {
    fn new() -> Batch {
        Batch {
            next: Vec::with_capacity(BATCH),
            line: Vec::with_capacity(BATCH),
            reward: Vec::with_capacity(BATCH),
            time: Vec::with_capacity(BATCH),
            position: Vec::with_capacity(BATCH),
            sensation_end: Vec::with_capacity(BATCH),
            sensation: Vec::new(),
        }
    }

    fn len(&self) -> usize {
        self.next.len()
    }

    fn push(&mut self, next: Result<bool, InputError>, row: &Row, position: Position) {
        self.next.push(next.map_err(Box::new));
        self.line.push(row.line);
        self.reward.push(row.reward);
        self.time.push(row.time);
        self.position.push(position);
        self.sensation.extend_from_slice(&row.sensation);
        // At most BATCH rows of the input's columns: far below u32::MAX values.
        self.sensation_end.push(self.sensation.len() as u32);
    }

    /// The answer for row `i` (taken: each is learned once).
    fn take_next(&mut self, i: usize) -> Result<bool, InputError> {
        std::mem::replace(&mut self.next[i], Ok(false)).map_err(|e| *e)
    }

    /// Row `i`, where it lies.
    fn view(&self, i: usize) -> RowView<'_> {
        let start = if i == 0 {
            0
        } else {
            self.sensation_end[i - 1] as usize
        };
        RowView {
            line: self.line[i],
            sensation: &self.sensation[start..self.sensation_end[i] as usize],
            reward: self.reward[i],
            time: self.time[i],
        }
    }

    fn clear(&mut self) {
        self.next.clear();
        self.line.clear();
        self.reward.clear();
        self.time.clear();
        self.position.clear();
        self.sensation_end.clear();
        self.sensation.clear();
    }
}

/// Learns every row of `rows`: read and parsed on a thread of their own, learned on this one
/// in batches, in the same order and with the same effects as [`learn_serially`] (which it
/// falls back to if no thread can be started). The reading thread hands on the rows it has
/// before any read that may wait for the input, so rows from a pipe are learned (traced,
/// answered, checkpointed) as they arrive, as serially; it stops after the row that ends the
/// run (the end, or an error that is not skipped), as serially.
fn learn_all(
    core: &Mutex<Core>,
    rows: Box<dyn Rows + Send>,
    options: &Options,
    stdout: Box<dyn Write + Send>,
    interrupted: &AtomicBool,
) -> Result<serde_json::Value, Error> {
    let (give_rows, take_rows) = std::sync::mpsc::channel::<Box<dyn Rows + Send>>();
    let (full_tx, full) = std::sync::mpsc::sync_channel::<Batch>(BATCHES);
    let (empty, empty_rx) = std::sync::mpsc::channel::<Batch>();
    let skip_invalid = options.skip_invalid;
    let reader = std::thread::Builder::new()
        .name("anticipate-read".into())
        .spawn(move || {
            if let Ok(rows) = take_rows.recv() {
                read_ahead(rows, skip_invalid, &full_tx, &empty_rx);
            }
        });
    if reader.is_err() {
        let mut rows = rows;
        return learn_serially(core, rows.as_mut(), options, stdout);
    }
    let time_place = rows.time_place();
    for _ in 0..BATCHES {
        let _ = empty.send(Batch::new());
    }
    let _ = give_rows.send(rows);
    let mut stdout = stdout;
    let lock = || core.lock().unwrap_or_else(PoisonError::into_inner);
    // A signal is being handled: learn no further row, so that the handler's save holds
    // every row learned (it exits the process).
    let stop = || {
        if interrupted.load(Ordering::Relaxed) {
            loop {
                std::thread::park();
            }
        }
    };
    let mut line = Vec::new();
    loop {
        let Ok(mut batch) = recv_spinning(&full) else {
            // The reading thread ended without the row that ends the run: it panicked.
            if let Ok(Err(panic)) = reader.map(|r| r.join()) {
                std::panic::resume_unwind(panic);
            }
            unreachable!("the reading thread sends the last row before it ends");
        };
        let used = batch.len();
        if options.online {
            // Standard output is written without the lock, as serially: a reader that stops
            // does not keep a signal from saving.
            for i in 0..used {
                stop();
                let next = batch.take_next(i);
                let more = {
                    let mut c = lock();
                    let more =
                        c.step(next, batch.view(i), batch.position[i], options, &time_place)?;
                    if let Some(o) = c.online.as_mut() {
                        std::mem::swap(o, &mut line);
                    }
                    more
                };
                if !line.is_empty() {
                    if let Err(e) = stdout.write_all(&line).and_then(|()| stdout.flush()) {
                        return Err(lock().output_error("standard output".into(), e));
                    }
                    line.clear();
                }
                if !more {
                    return lock().finish();
                }
            }
        } else {
            // No line to write between rows: the lock is taken once a batch.
            let mut c = lock();
            for i in 0..used {
                if interrupted.load(Ordering::Relaxed) {
                    drop(c);
                    stop();
                    unreachable!("stop() returns only while no signal is handled");
                }
                let next = batch.take_next(i);
                if !c.step(next, batch.view(i), batch.position[i], options, &time_place)? {
                    return c.finish();
                }
            }
        }
        batch.clear();
        let _ = empty.send(batch);
    }
}

/// How long a thread that waits for a batch checks for it before it sleeps: longer than the
/// other thread takes for a batch (~0.1 ms), so that in a steady run neither sleeps and no
/// hand-over pays for waking a thread (on a virtual machine, tens of microseconds). A thread
/// waiting for a slow input spins this long once per hand-over, then sleeps.
const SPIN: std::time::Duration = std::time::Duration::from_micros(250);

/// `rx.recv()`, checking for a batch for up to [`SPIN`] before sleeping on it; at once with
/// one core, where the thread that spins keeps the other from running (`taskset -c 0`, 2 M
/// rows: 0.71–0.85 s spinning, 0.43–0.47 s not).
fn recv_spinning<T>(rx: &std::sync::mpsc::Receiver<T>) -> Result<T, std::sync::mpsc::RecvError> {
    use std::sync::mpsc::TryRecvError;
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    if *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get())) < 2 {
        return rx.recv();
    }
    let start = std::time::Instant::now();
    loop {
        // The clock is read once every 64 checks.
        for _ in 0..64 {
            match rx.try_recv() {
                Ok(v) => return Ok(v),
                Err(TryRecvError::Disconnected) => return Err(std::sync::mpsc::RecvError),
                Err(TryRecvError::Empty) => std::hint::spin_loop(),
            }
        }
        if start.elapsed() > SPIN {
            return rx.recv();
        }
    }
}

/// The reading thread: reads `rows` into the batches `empty` gives and sends them on to
/// `full`, until the row that ends the run (the end, or an error not skipped) or until the
/// learner stops taking batches.
fn read_ahead(
    mut rows: Box<dyn Rows + Send>,
    skip_invalid: bool,
    full: &std::sync::mpsc::SyncSender<Batch>,
    empty: &std::sync::mpsc::Receiver<Batch>,
) {
    let Ok(mut batch) = recv_spinning(empty) else {
        return;
    };
    // One row is read into, as serially (a row whose reading fails keeps what the one
    // before left in it), and copied into the batch.
    let mut row = Row::default();
    let mut gone = false;
    loop {
        let next = rows.next_row_with(&mut row, &mut || {
            if batch.len() > 0 && !gone {
                // An empty batch, which holds no memory, stands in for the one handed on.
                let ready = std::mem::take(&mut batch);
                match full
                    .send(ready)
                    .ok()
                    .and_then(|()| recv_spinning(empty).ok())
                {
                    Some(b) => batch = b,
                    None => gone = true,
                }
            }
        });
        if gone {
            return;
        }
        let last = match &next {
            Ok(more) => !more,
            Err(e) => !(e.row_error && skip_invalid),
        };
        batch.push(next, &row, rows.position());
        if batch.len() == BATCH || last {
            if full.send(batch).is_err() || last {
                return;
            }
            match recv_spinning(empty) {
                Ok(b) => batch = b,
                Err(_) => return,
            }
        }
    }
}

/// Learns every row of `rows` on this thread, each read then learned: [`learn_all`] without
/// a reading thread.
fn learn_serially(
    core: &Mutex<Core>,
    rows: &mut dyn Rows,
    options: &Options,
    mut stdout: Box<dyn Write + Send>,
) -> Result<serde_json::Value, Error> {
    let lock = || core.lock().unwrap_or_else(PoisonError::into_inner);
    let time_place = rows.time_place();
    let mut row = Row::default();
    let mut line = Vec::new();
    loop {
        // The input is read without the lock: a signal may save while it blocks.
        let next = rows.next_row(&mut row);
        let position = rows.position();
        let more = {
            let mut c = lock();
            let more = c.step(next, (&row).into(), position, options, &time_place)?;
            if let Some(o) = c.online.as_mut() {
                std::mem::swap(o, &mut line);
            }
            more
        };
        // And standard output is written without it: a reader that stops does not keep a
        // signal from saving.
        if !line.is_empty() {
            if let Err(e) = stdout.write_all(&line).and_then(|()| stdout.flush()) {
                return Err(lock().output_error("standard output".into(), e));
            }
            line.clear();
        }
        if !more {
            break;
        }
    }
    let mut c = lock();
    c.finish()
}

/// On SIGINT or SIGTERM: waits (at most 0.9 s) for the row being learned, saves the state
/// and the trace's whole rows, and exits (128 + signal); before `session` is set (the
/// scale-free pass, a resume's reading up to the state), exits without writing anything.
fn save_on_signal(
    session: Arc<std::sync::OnceLock<Arc<Mutex<Core>>>>,
    interrupted: Arc<AtomicBool>,
) -> Result<signal_hook::iterator::Handle, Error> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals =
        signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(Error::Signals)?;
    let handle = signals.handle();
    std::thread::spawn(move || {
        let Some(sig) = signals.forever().next() else {
            return;
        };
        interrupted.store(true, Ordering::Relaxed);
        let code = 128 + sig;
        let Some(core) = session.get() else {
            note!("interrupted before learning a row: nothing written (a state file is as it was)");
            std::process::exit(code);
        };
        let mut guard = None;
        for _ in 0..90 {
            match core.try_lock() {
                Ok(g) => guard = Some(g),
                Err(TryLockError::Poisoned(p)) => guard = Some(p.into_inner()),
                Err(TryLockError::WouldBlock) => {
                    std::thread::sleep(std::time::Duration::from_millis(10));
                    continue;
                }
            }
            break;
        }
        let Some(mut c) = guard else {
            note!("interrupted while a write was blocked: exiting without saving (the last checkpoint stands)");
            std::process::exit(code);
        };
        match c.save() {
            Ok(()) if c.state_path.is_some() => {
                note!("interrupted: state saved after {} rows", c.state.rows_total)
            }
            Ok(()) => note!("interrupted: the trace holds the rows learned, each whole"),
            Err(f) => note!("interrupted, and writing {} failed: {}", f.what, f.error),
        }
        std::process::exit(code);
    });
    Ok(handle)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;
    use std::sync::mpsc::{Receiver, Sender};
    use std::time::{Duration, Instant};

    /// Standard output, kept.
    #[derive(Clone, Default)]
    struct Captured(Arc<Mutex<Vec<u8>>>);

    impl Write for Captured {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Captured {
        fn text(&self) -> String {
            String::from_utf8(self.0.lock().unwrap().clone()).unwrap()
        }
    }

    /// An input that arrives like a slow pipe's: a few hundred bytes a read, and at each cut
    /// (a byte offset) it says so and waits until told to go on.
    struct Gated {
        bytes: Vec<u8>,
        at: usize,
        cuts: VecDeque<usize>,
        arrived: Sender<usize>,
        go: Receiver<()>,
    }

    impl Read for Gated {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            if self.cuts.front() == Some(&self.at) {
                self.cuts.pop_front();
                let _ = self.arrived.send(self.at);
                let _ = self.go.recv();
            }
            let end = self.cuts.front().copied().unwrap_or(self.bytes.len());
            let n = (end - self.at).min(buf.len()).min(300);
            buf[..n].copy_from_slice(&self.bytes[self.at..self.at + n]);
            self.at += n;
            Ok(n)
        }
    }

    /// A log of `rows` rows `t,x,r` (CSV) or JSON Lines: rewards every 50 rows, `bad` rows
    /// given as text in place of x, `stuck` rows whose time does not increase, and `long`
    /// rows lines too long to be a row (an error found before the row is parsed).
    fn log(rows: usize, jsonl: bool, bad: &[usize], stuck: &[usize], long: &[usize]) -> Vec<u8> {
        let mut out = String::new();
        if !jsonl {
            out.push_str("t,x,r\n");
        }
        for i in 1..=rows {
            let t = if stuck.contains(&i) {
                0.0
            } else {
                i as f64 * 0.5
            };
            let x = if bad.contains(&i) {
                "\"abc\"".to_string()
            } else {
                format!("{}", (i * 37 % 500) as f64 + 0.25)
            };
            let r = if i % 50 == 0 {
                1.0
            } else {
                0.1 * (i % 3) as f64
            };
            if long.contains(&i) {
                out.push_str(&"1".repeat(crate::input::MAX_RECORD + 10));
                out.push('\n');
            } else if jsonl {
                out.push_str(&format!("{{\"t\":{t},\"x\":{x},\"r\":{r}}}\n"));
            } else {
                out.push_str(&format!("{t},{},{r}\n", x.trim_matches('"')));
            }
        }
        out.into_bytes()
    }

    #[test]
    fn a_state_that_would_not_read_back_is_not_saved() {
        // A number past the largest float is written as null: refused before any write,
        // and the file keeps the state saved before.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("state.json");
        let columns = Columns {
            sensation: vec!["x".into()],
            reward: "r".into(),
            time: Some("t".into()),
        };
        let mut state = State::fresh(Params::new(), columns, Some(8)).unwrap();
        state.save(&path).unwrap();
        let before = std::fs::read(&path).unwrap();
        state.pending = Some(Pending {
            time: 0.0,
            sensation: vec![1.0],
            reward: f64::INFINITY,
        });
        let e = state.save(&path).unwrap_err().to_string();
        assert!(e.contains("would not read back"), "{e}");
        assert_eq!(std::fs::read(&path).unwrap(), before);
    }

    fn options(dir: &Path, online: bool, skip_invalid: bool, every: Option<u64>) -> Options {
        let columns = Columns {
            sensation: vec!["x".into()],
            reward: "r".into(),
            time: Some("t".into()),
        };
        Options {
            trace: Some(dir.join("trace.csv")),
            state: Some(dir.join("state.json")),
            checkpoint_every: every,
            online,
            skip_invalid,
            ..Options::new(columns)
        }
    }

    /// What a run left: its answer (the summary, or the error's message), standard output,
    /// the state file and the trace.
    type Outcome = (Result<String, String>, String, Vec<u8>, Vec<u8>);

    /// What a run left, its folder's name replaced by `DIR` (runs in two folders compare).
    fn outcome(result: Result<serde_json::Value, Error>, out: &Captured, dir: &Path) -> Outcome {
        let here = |s: String| {
            s.replace(
                &*std::fs::canonicalize(dir).unwrap().to_string_lossy(),
                "DIR",
            )
            .replace(&*dir.to_string_lossy(), "DIR")
        };
        (
            result
                .map(|v| here(v.to_string()))
                .map_err(|e| here(e.to_string())),
            out.text(),
            here(
                String::from_utf8(std::fs::read(dir.join("state.json")).unwrap_or_default())
                    .unwrap(),
            )
            .into_bytes(),
            std::fs::read(dir.join("trace.csv")).unwrap_or_default(),
        )
    }

    /// Reading on a thread of its own changes nothing a run leaves: errors mid-batch (in
    /// the reader's rows and in the learner's), skipped or not, online or not, CSV or JSON
    /// Lines, over several batches with checkpoints inside them.
    #[test]
    fn the_pipeline_leaves_what_reading_between_rows_leaves() {
        let rows = 3 * BATCH + 100;
        let (bad, stuck) = ([BATCH + 7], [2 * BATCH - 1]);
        for jsonl in [false, true] {
            let input = log(rows, jsonl, &bad, &stuck, &[rows - 5]);
            for (online, skip_invalid) in
                [(false, false), (false, true), (true, false), (true, true)]
            {
                let mut got = Vec::new();
                for pipelined in [false, true] {
                    let dir = tempfile::tempdir().unwrap();
                    let o = Options {
                        format: Some(if jsonl { Format::Jsonl } else { Format::Csv }),
                        ..options(dir.path(), online, skip_invalid, Some(300))
                    };
                    let out = Captured::default();
                    let r = run_on_with(
                        &o,
                        "log",
                        Box::new(std::io::Cursor::new(input.clone())),
                        Box::new(out.clone()),
                        pipelined,
                    );
                    got.push(outcome(r, &out, dir.path()));
                }
                let what = format!("jsonl {jsonl}, online {online}, skip_invalid {skip_invalid}");
                assert!(!got[0].2.is_empty() && !got[0].3.is_empty(), "{what}");
                if skip_invalid {
                    assert!(got[0].0.is_ok(), "{what}: {:?}", got[0].0);
                } else {
                    let e = got[0].0.as_ref().unwrap_err();
                    assert!(
                        e.contains(&format!("line {}", BATCH + 7 + 1 - usize::from(jsonl))),
                        "{what}: {e}"
                    );
                }
                for (i, part) in ["answer", "output", "state", "trace"].iter().enumerate() {
                    let pick = |o: &Outcome| match i {
                        0 => format!("{:?}", o.0),
                        1 => o.1.clone(),
                        2 => String::from_utf8_lossy(&o.2).into_owned(),
                        _ => String::from_utf8_lossy(&o.3).into_owned(),
                    };
                    assert!(
                        pick(&got[0]) == pick(&got[1]),
                        "{what}: the pipeline's {part} differs"
                    );
                }
            }
        }
    }

    /// Rows from a slow pipe are learned as they arrive, as when reading between rows: while
    /// the input waits (mid-row, mid-batch, or just after a checkpoint) every whole row
    /// before is answered online, and the state file holds the checkpoint before it, the
    /// same bytes in both ways of reading.
    #[test]
    fn a_slow_pipe_is_learned_as_it_arrives() {
        let input = log(2000, false, &[], &[], &[]);
        let line_start = |k: usize| {
            // Byte offset where data row k (1-based) starts.
            let mut at = 0;
            for _ in 0..k {
                at += input[at..].iter().position(|&b| b == b'\n').unwrap() + 1;
            }
            at
        };
        // Mid-row and mid-batch after a checkpoint; right after row 600 (a checkpoint); mid-row
        // later. In increasing order.
        let cuts = vec![
            line_start(BATCH / 2 + 40) + 3,
            line_start(601),
            line_start(1090) + 1,
        ];
        let whole_rows = |cut: usize| input[..cut].iter().filter(|&&b| b == b'\n').count() - 1;
        let mut got = Vec::new();
        for pipelined in [false, true] {
            let dir = tempfile::tempdir().unwrap();
            let o = options(dir.path(), true, false, Some(300));
            let out = Captured::default();
            let (arrived, arrivals) = std::sync::mpsc::channel();
            let (go, gone) = std::sync::mpsc::channel();
            let gated = Gated {
                bytes: input.clone(),
                at: 0,
                cuts: cuts.clone().into(),
                arrived,
                go: gone,
            };
            let run = {
                let out = out.clone();
                std::thread::spawn(move || {
                    run_on_with(&o, "pipe", Box::new(gated), Box::new(out), pipelined)
                        .map(|v| v.to_string())
                        .map_err(|e| e.to_string())
                })
            };
            let mut seen = Vec::new();
            for &cut in &cuts {
                assert_eq!(arrivals.recv_timeout(Duration::from_secs(20)), Ok(cut));
                let rows = whole_rows(cut);
                let start = Instant::now();
                while out.text().lines().count() < rows {
                    assert!(
                        start.elapsed() < Duration::from_secs(20),
                        "rows before the wait not learned (pipelined {pipelined}): {} of {rows}",
                        out.text().lines().count()
                    );
                    std::thread::sleep(Duration::from_millis(1));
                }
                let state = outcome(Ok(serde_json::Value::Null), &out, dir.path()).2;
                let v: serde_json::Value = serde_json::from_slice(&state).unwrap();
                assert_eq!(
                    v["rows_total"],
                    (rows / 300 * 300) as u64,
                    "the checkpoint before row {rows}"
                );
                seen.push((rows, out.text().lines().count(), state));
                go.send(()).unwrap();
            }
            let result = run.join().unwrap();
            assert!(result.is_ok(), "{result:?}");
            seen.push((
                0,
                0,
                outcome(Ok(serde_json::Value::Null), &out, dir.path()).2,
            ));
            got.push((
                seen,
                out.text(),
                std::fs::read(dir.path().join("trace.csv")).unwrap(),
            ));
        }
        assert!(got[0] == got[1], "the pipeline differs");
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let state = dir.path().join("s.json");
        // A pid that cannot be running: above the kernel's maximum (2^22 on Linux).
        let dead = dir.path().join(".s.json.tmp-999999999");
        let mine = dir
            .path()
            .join(format!(".s.json.tmp-{}", std::process::id()));
        let other = dir.path().join(".t.json.tmp-999999999");
        for p in [&dead, &mine, &other] {
            std::fs::write(p, "x").unwrap();
        }
        assert_eq!(remove_stale_temporaries(&state), 1);
        assert!(!dead.exists() && mine.exists() && other.exists());
        // Partial outputs, with their extension or without, and only those of dead processes.
        let map = dir.path().join("map.png");
        let dead_png = dir.path().join(".map.png.partial-999999999.png");
        let dead_bare = dir.path().join(".map.png.partial-999999999");
        let mine_png = dir
            .path()
            .join(format!(".map.png.partial-{}.png", std::process::id()));
        let not_ours = dir.path().join(".map.png.partial-x.png");
        for p in [&dead_png, &dead_bare, &mine_png, &not_ours] {
            std::fs::write(p, "x").unwrap();
        }
        assert_eq!(remove_stale_partials(&map), 2);
        assert!(!dead_png.exists() && !dead_bare.exists());
        assert!(mine_png.exists() && not_ours.exists());
        assert_eq!(
            remove_stale_temporaries(&map),
            0,
            "a partial is not a temporary"
        );
    }

    /// A temporary's name fits in 255 bytes whatever the file's: short names as they were,
    /// long ones cut at a character boundary and told apart by a hash of the whole name;
    /// the stale ones of long names are found and removed too.
    #[test]
    fn temporaries_of_long_names_fit_and_are_told_apart() {
        assert_eq!(
            temporary_prefix("trace.csv", "partial", ""),
            ".trace.csv.partial-"
        );
        assert_eq!(lock_name("log.csv"), ".log.csv.lock");
        let dir = tempfile::tempdir().unwrap();
        let long = format!("{}.png", "é".repeat(120)); // 244 bytes: allowed, as a name
        let other = format!("{}x.png", "é".repeat(120));
        let (a, b) = (
            temporary_of(&dir.path().join(&long), "partial", ".png"),
            temporary_of(&dir.path().join(&other), "partial", ".png"),
        );
        for (t, marker) in [(&a, "partial"), (&b, "partial")] {
            let name = t.file_name().unwrap().to_str().unwrap();
            assert!(name.len() <= 255, "{} bytes", name.len());
            assert!(
                name.contains(&format!(".{marker}-{}.png", std::process::id())),
                "{name}"
            );
            std::fs::write(t, "x").unwrap();
        }
        assert_ne!(a, b, "two long names sharing a start share no temporary");
        assert!(lock_name(&long).len() <= 255);
        let tmp = temporary_of(&dir.path().join(&long), "tmp", "");
        assert!(tmp.file_name().unwrap().len() <= 255);
        write_atomically(&dir.path().join(&long), b"whole").unwrap();
        assert_eq!(std::fs::read(dir.path().join(&long)).unwrap(), b"whole");
        // A dead process's partial of the long name, and one without the extension.
        let prefix = temporary_prefix(&long, "partial", ".png");
        let dead = dir.path().join(format!("{prefix}999999999.png"));
        let bare = dir.path().join(format!(
            "{}999999999",
            temporary_prefix(&long, "partial", "")
        ));
        std::fs::write(&dead, "x").unwrap();
        std::fs::write(&bare, "x").unwrap();
        assert_eq!(remove_stale_partials(&dir.path().join(&long)), 2);
        assert!(!dead.exists() && !bare.exists() && a.exists() && b.exists());
    }
}
