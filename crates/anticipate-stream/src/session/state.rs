//! What a state file holds ([`State`]), how it is read, checked and saved, and the lock a
//! run holds on it.

use super::options::ManyTuning;
use crate::error::{Error, StateProblem};
use crate::input::{short, Columns, Fingerprint, Format};
use crate::outputs::{folder, lock_name, through_links, try_lock_file, write_atomically};
use crate::scales::{ScaleFreeOptions, Spreads};
use crate::seen::Seen;
use anticipate::{Anticipator, Forgetting, ManyRewardsDyn, Params, ScaleFree};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The state file's format name and version: bumped whenever its layout changes.
pub const STATE_FORMAT: &str = "anticipate-learn-state";
/// See [`STATE_FORMAT`]. Version 2 added `input` (how far into which input) and `trace`.
pub const STATE_VERSION: u32 = 2;
/// The largest row count a state file may hold: 2^53, so every count is exact in any JSON
/// reader (and the counters can never overflow).
pub const MAX_COUNT: u64 = 1 << 53;

/// k, the forgetting rule and l of `p`: the one place that reads the core's accessors.
pub(super) fn values(p: &Params) -> (f64, Forgetting, f64) {
    (p.k, p.forgetting, p.l)
}

/// The parameters as a state file records them: `{"k", "gamma", "forgetting", "l"}`, the
/// rule by name (see [`anticipate::Forgetting::name`]).
mod params_in_file {
    use anticipate::{Forgetting, Params};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct InFile {
        #[serde(with = "crate::number")]
        k: f64,
        gamma: f64,
        forgetting: String,
        #[serde(with = "crate::number")]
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
    pub(super) fn new(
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
    /// many-rewards learner at that capacity (see [`Options::many`](super::Options::many)).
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
    /// The lock of the state file whose links lead to `target`: `.<name>.lock` beside it.
    fn beside(target: &Path) -> PathBuf {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "state".into());
        folder(target).join(lock_name(&name))
    }

    /// The lock [`StateLock::take`] takes for the state file `path`, if its links can be
    /// followed.
    pub(super) fn path_of(path: &Path) -> Option<PathBuf> {
        through_links(path).ok().map(|target| Self::beside(&target))
    }

    /// Takes the lock of the state file `path`, or says why not.
    pub fn take(path: &Path) -> Result<StateLock, Error> {
        let unusable = |error| Error::StateUnusable {
            path: path.to_path_buf(),
            error,
        };
        // `s.json/` was taken as `s.json` until the save, after the whole input, failed on
        // it (a cold test).
        let text = path.as_os_str().to_string_lossy();
        let last = text
            .rsplit(['/', std::path::MAIN_SEPARATOR])
            .next()
            .unwrap_or("");
        if matches!(last, "" | "." | "..") {
            return Err(unusable(std::io::Error::other(format!(
                "its name ends in {}, as a folder's does",
                if last.is_empty() { "a slash" } else { last }
            ))));
        }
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
        let lock = Self::beside(&target);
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
