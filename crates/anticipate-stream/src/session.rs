//! The learning session behind `anticipate learn`: the paper's system learned from a log or
//! a pipe, with checkpoints that never lose what was learned.

use crate::input::{Columns, CsvRows, Format, InputError, JsonlRows, Row, Rows};
use anticipate::{Anticipator, Params};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The state file's format name and version: bumped whenever its layout changes.
pub const STATE_FORMAT: &str = "anticipate-learn-state";
/// See [`STATE_FORMAT`].
pub const STATE_VERSION: u32 = 2;

/// What `learn` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// The input file; standard input if `None` or `-`.
    pub input: Option<PathBuf>,
    /// The format; guessed from the file name if `None` (standard input: CSV).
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
        }
    }
}

/// The parameters as a state file records them: `{"k", "gamma", "forgetting", "l"}`, the
/// rule by name (see [`anticipate::Forgetting::name`]).
mod params_in_file {
    use anticipate::{Forgetting, Params};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct InFile {
        k: f64,
        gamma: f64,
        forgetting: String,
        l: f64,
    }

    pub fn serialize<S: Serializer>(p: &Params, s: S) -> Result<S::Ok, S::Error> {
        InFile {
            k: p.k,
            gamma: p.forgetting.gamma(),
            forgetting: p.forgetting.name().into(),
            l: p.l,
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Params, D::Error> {
        let f = InFile::deserialize(d)?;
        let rule = Forgetting::from_name(&f.forgetting, f.gamma).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown forgetting rule {:?}: expected power or discount",
                f.forgetting
            ))
        })?;
        Ok(Params::new().k(f.k).l(f.l).forgetting(rule))
    }
}

fn build(parameters: &Params, dim: usize) -> Result<Anticipator<f64, Vec<f64>>> {
    Ok(parameters.build(vec![0.0; dim])?)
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
    /// The learner.
    pub learner: Anticipator<f64, Vec<f64>>,
}

impl State {
    fn new(parameters: Params, columns: Columns) -> Result<State> {
        let learner = build(&parameters, columns.sensation.len())?;
        Ok(State {
            format: STATE_FORMAT.into(),
            version: STATE_VERSION,
            parameters,
            columns,
            rows_total: 0,
            skipped_total: 0,
            last_time: None,
            pending: None,
            learner,
        })
    }

    /// Reads a state file, refusing one of another format, version, parameters or columns.
    pub fn load(path: &Path, parameters: &Params, columns: &Columns) -> Result<State> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the state file {}", path.display()))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a state file (not JSON)", path.display()))?;
        if value.get("format").and_then(|f| f.as_str()) != Some(STATE_FORMAT) {
            bail!(
                "{}: not a state file of anticipate learn (no \"format\": {STATE_FORMAT:?})",
                path.display()
            );
        }
        let version = value.get("version").and_then(|v| v.as_u64());
        if version != Some(u64::from(STATE_VERSION)) {
            bail!(
                "{}: state format version {version:?}, this program reads version {STATE_VERSION}",
                path.display()
            );
        }
        let state: State = serde_json::from_value(value)
            .with_context(|| format!("{}: malformed state file", path.display()))?;
        if state.parameters != *parameters {
            bail!(
                "{}: saved with different parameters; refusing to resume.\n  saved: {}\n  given: {}",
                path.display(),
                describe(&state.parameters),
                describe(parameters)
            );
        }
        if state.columns != *columns {
            bail!(
                "{}: saved for columns {:?}, given {:?}; refusing to resume",
                path.display(),
                state.columns,
                columns
            );
        }
        // The learner itself was checked field by field when it was read.
        let consistent = state.learner.dim() == columns.sensation.len()
            && state.learner.params() == *parameters
            && state.pending.as_ref().is_none_or(|p| {
                p.sensation.len() == columns.sensation.len()
                    && p.time.is_finite()
                    && p.reward.is_finite()
                    && p.sensation.iter().all(|v| v.is_finite())
            })
            && state.last_time.is_none_or(f64::is_finite);
        if !consistent {
            bail!("{}: the learner in this state file is inconsistent (edited or corrupted); refusing to resume", path.display());
        }
        Ok(state)
    }

    /// Writes the state to `path` atomically: a temporary file beside it, flushed to disk,
    /// then renamed over it, so a crash leaves either the old or the new state.
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_vec(self)?;
        write_atomically(path, &json)
            .with_context(|| format!("saving the state to {}", path.display()))
    }

    /// The six learned sensations now (the pending first row, if alone, is all of them).
    pub fn learned(&self) -> Learned {
        if self.learner.samples() == 0 {
            if let Some(p) = &self.pending {
                let mut probe = self.learner.clone();
                // After one sample every sensation equals it, whatever its duration.
                if probe.update(&p.sensation, p.reward).is_ok() {
                    return Learned::of(&probe);
                }
            }
        }
        Learned::of(&self.learner)
    }
}

fn describe(p: &Params) -> String {
    format!(
        "k = {}, gamma = {}, forgetting = {}, l = {}",
        p.k,
        p.forgetting.gamma(),
        p.forgetting.name(),
        p.l
    )
}

/// Writes `bytes` to `path` through a temporary file in the same folder.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "state".into());
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        // The rename itself must reach the disk too.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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

    fn json(&self, names: &[String]) -> serde_json::Value {
        let mut out = serde_json::Map::new();
        for (name, values) in LEARNED_NAMES.iter().zip(&self.values) {
            let by_name: serde_json::Map<String, serde_json::Value> = names
                .iter()
                .cloned()
                .zip(values.iter().map(|&v| serde_json::json!(v)))
                .collect();
            out.insert((*name).into(), serde_json::Value::Object(by_name));
        }
        serde_json::Value::Object(out)
    }
}

/// What a signal handler needs to leave things consistent: everything but the input.
struct Session {
    state: State,
    state_path: Option<PathBuf>,
    trace: Option<BufWriter<std::fs::File>>,
    online: Option<Box<dyn Write + Send>>,
    rows_read: u64,
    rows_skipped: u64,
    line_buf: String,
}

impl Session {
    fn save(&mut self) -> Result<()> {
        if let Some(t) = self.trace.as_mut() {
            t.flush().context("writing the trace")?;
        }
        if let Some(p) = &self.state_path {
            self.state.save(p)?;
        }
        Ok(())
    }

    /// Learns one checked row; a time that does not increase is a row error.
    fn learn(&mut self, row: &Row) -> Result<(), InputError> {
        let s = &mut self.state;
        let dt = match (row.time, s.last_time) {
            (None, _) => 1.0,
            (Some(t), None) if s.learner.samples() == 0 && s.pending.is_none() => {
                s.pending = Some(Pending {
                    time: t,
                    sensation: row.sensation.clone(),
                    reward: row.reward,
                });
                s.last_time = Some(t);
                return Ok(());
            }
            (Some(t), last) => {
                let last = last.unwrap_or(t);
                let dt = t - last;
                if !(dt > 0.0 && dt.is_finite()) {
                    return Err(InputError {
                        line: row.line,
                        column: s.columns.time.clone().map(|n| (0, n)),
                        message: format!(
                            "time {t} does not increase after {last}: time stamps must increase"
                        ),
                        row_error: true,
                    });
                }
                dt
            }
        };
        if let Some(p) = s.pending.take() {
            // The first row lasts as long as the gap to the second (its own is unknown).
            s.learner
                .update_dt(&p.sensation, p.reward, dt)
                .expect("checked when read");
        }
        s.learner
            .update_dt(&row.sensation, row.reward, dt)
            .expect("rows are checked finite, dt > 0, of the learner's dimension");
        s.last_time = row.time.or(s.last_time);
        Ok(())
    }

    fn emit(&mut self, row: &Row) -> Result<()> {
        if self.trace.is_none() && self.online.is_none() {
            return Ok(());
        }
        let learned = self.state.learned();
        let index = self.state.rows_total;
        if let Some(out) = self.trace.as_mut() {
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
            b.push('\n');
            out.write_all(b.as_bytes()).context("writing the trace")?;
        }
        if let Some(out) = self.online.as_mut() {
            let mut line = serde_json::json!({ "row": index, "line": row.line });
            if let Some(t) = row.time {
                line["t"] = serde_json::json!(t);
            }
            if let (serde_json::Value::Object(l), serde_json::Value::Object(m)) =
                (&mut line, learned.json(&self.state.columns.sensation))
            {
                l.extend(m);
            }
            writeln!(out, "{line}")
                .and_then(|_| out.flush())
                .context("writing to standard output")?;
        }
        Ok(())
    }
}

/// A number that reads back to the same f64, short: ryu's shortest round-trip form.
fn push_number(buf: &mut String, v: f64) {
    buf.push_str(ryu::Buffer::new().format(v));
}

/// The summary printed at the end.
pub fn summary(state: &State, rows_read: u64, rows_skipped: u64) -> serde_json::Value {
    serde_json::json!({
        "parameters": {
            "k": state.parameters.k,
            "gamma": state.parameters.forgetting.gamma(),
            "forgetting": state.parameters.forgetting.name(),
            "l": state.parameters.l,
        },
        "columns": state.columns,
        "rows_read": rows_read,
        "rows_skipped": rows_skipped,
        "rows_total": state.rows_total,
        "skipped_total": state.skipped_total,
        "learned": state.learned().json(&state.columns.sensation),
    })
}

fn open_rows(
    options: &Options,
    name: &str,
    reader: Box<dyn Read + Send>,
) -> Result<Box<dyn Rows + Send>> {
    let buffered = BufReader::with_capacity(1 << 16, reader);
    let format = options.format.unwrap_or_else(|| Format::guess(name));
    Ok(match format {
        Format::Csv => Box::new(
            CsvRows::new(buffered, &options.columns).map_err(|e| anyhow::anyhow!("{name}: {e}"))?,
        ),
        Format::Jsonl => Box::new(JsonlRows::new(
            Box::new(buffered) as Box<dyn BufRead + Send>,
            &options.columns,
        )),
    })
}

/// The input the options name, opened: its name for messages, the reader, and its length in
/// bytes when it is a file (for a progress display). Standard input if `input` is `None` or
/// `-`.
pub fn open_input(options: &Options) -> Result<(String, Box<dyn Read + Send>, Option<u64>)> {
    match &options.input {
        Some(p) if p.as_os_str() != "-" => {
            let file = std::fs::File::open(p)
                .with_context(|| format!("opening the input {}", p.display()))?;
            let len = file.metadata().map(|m| m.len()).ok();
            Ok((p.display().to_string(), Box::new(file), len))
        }
        _ => Ok(("<stdin>".to_string(), Box::new(std::io::stdin()), None)),
    }
}

/// Runs `learn` on the input the options name (a file, or standard input); `stdout` takes
/// the online lines. Returns the summary.
pub fn run(options: &Options, stdout: Box<dyn Write + Send>) -> Result<serde_json::Value> {
    let (name, reader, _) = open_input(options)?;
    run_on(options, &name, reader, stdout)
}

/// Runs `learn` on `reader`, called `name` in messages.
pub fn run_on(
    options: &Options,
    name: &str,
    reader: Box<dyn Read + Send>,
    stdout: Box<dyn Write + Send>,
) -> Result<serde_json::Value> {
    if options.columns.sensation.is_empty() {
        bail!("no sensation column: name at least one");
    }
    if let Some(0) = options.checkpoint_every {
        bail!("checkpoints every 0 rows: expected a number of rows ≥ 1");
    }
    let state = match &options.state {
        Some(p) if p.exists() => State::load(p, &options.parameters, &options.columns)?,
        _ => State::new(options.parameters, options.columns.clone())?,
    };
    let mut rows = open_rows(options, name, reader)?;
    let trace = match &options.trace {
        Some(p) => {
            let mut w = BufWriter::with_capacity(
                1 << 16,
                std::fs::File::create(p)
                    .with_context(|| format!("creating the trace {}", p.display()))?,
            );
            let mut header = vec!["t".to_string()];
            header.extend(options.columns.sensation.iter().cloned());
            header.push("reward".into());
            for what in LEARNED_NAMES {
                header.extend(
                    options
                        .columns
                        .sensation
                        .iter()
                        .map(|s| format!("{what}_{s}")),
                );
            }
            writeln!(w, "{}", header.join(",")).context("writing the trace")?;
            Some(w)
        }
        None => None,
    };
    let mut session = Session {
        state,
        state_path: options.state.clone(),
        trace,
        online: options.online.then_some(stdout),
        rows_read: 0,
        rows_skipped: 0,
        line_buf: String::new(),
    };
    let mut row = Row::default();
    if options.state.is_some() {
        // A signal handler may save at any time: the session is shared, and locked only
        // while a row is learned, never while the input is read (which may block).
        let shared = Arc::new(Mutex::new(session));
        save_on_signal(Arc::clone(&shared))?;
        let lock = || shared.lock().unwrap_or_else(|p| p.into_inner());
        loop {
            let next = rows.next_row(&mut row);
            if !lock().step(next, &row, options, name)? {
                break;
            }
        }
        let mut s = lock();
        s.finish()
    } else {
        while session.step(rows.next_row(&mut row), &row, options, name)? {}
        session.finish()
    }
}

impl Session {
    /// Handles the reader's answer for one row; `Ok(false)` at the end of the input.
    fn step(
        &mut self,
        next: Result<bool, InputError>,
        row: &Row,
        options: &Options,
        name: &str,
    ) -> Result<bool> {
        let learned = match next {
            Ok(false) => return Ok(false),
            Ok(true) => self.learn(row),
            Err(e) => Err(e),
        };
        match learned {
            Ok(()) => {
                self.rows_read += 1;
                self.state.rows_total += 1;
                self.emit(row)?;
            }
            Err(e) if e.row_error && options.skip_invalid => {
                self.rows_read += 1;
                self.rows_skipped += 1;
                self.state.rows_total += 1;
                self.state.skipped_total += 1;
                eprintln!("skipped {name}: {e}");
                return Ok(true);
            }
            Err(e) => {
                let saved = self.save();
                let mut msg = format!("{name}: {e}");
                if let Some(p) = &options.state {
                    match saved {
                        Ok(()) => msg.push_str(&format!(
                            "\nthe {} rows learned before it are saved in {} ({} in all); resume with the input that follows line {}",
                            self.rows_read,
                            p.display(),
                            self.state.rows_total,
                            e.line.saturating_sub(1)
                        )),
                        Err(save) => msg.push_str(&format!("\nand saving the state failed too: {save:#}")),
                    }
                }
                if !e.row_error {
                    msg.push_str(
                        "\n(the input cannot be read on; --skip-invalid skips only bad rows)",
                    );
                } else if !options.skip_invalid {
                    msg.push_str("\n(--skip-invalid skips such rows)");
                }
                bail!(msg);
            }
        }
        if let (Some(n), Some(_)) = (options.checkpoint_every, &options.state) {
            if self.state.rows_total % n == 0 {
                self.save()?;
            }
        }
        Ok(true)
    }

    /// Saves at the end of the input and returns the summary.
    fn finish(&mut self) -> Result<serde_json::Value> {
        self.save()?;
        Ok(summary(&self.state, self.rows_read, self.rows_skipped))
    }
}

/// On SIGINT or SIGTERM, waits for the row being learned, saves, and exits (128 + signal).
fn save_on_signal(session: Arc<Mutex<Session>>) -> Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])
        .context("installing the signal handlers")?;
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            let mut s = session.lock().unwrap_or_else(|p| p.into_inner());
            let code = match s.save() {
                Ok(()) => {
                    eprintln!("interrupted: state saved after {} rows", s.state.rows_total);
                    128 + sig
                }
                Err(e) => {
                    eprintln!("interrupted, and saving the state failed: {e:#}");
                    1
                }
            };
            std::process::exit(code);
        }
    });
    Ok(())
}
