//! The learning session behind `anticipate learn`: the paper's system learned from a log or
//! a pipe, with checkpoints that never lose what was learned, and resuming by rerunning.
//!
//! # Resuming
//!
//! A state file records how far into which input it got ([`InputMark`]): the rows consumed,
//! the line where the last one ends, and a [`Fingerprint`](crate::input::Fingerprint) of the header and those rows.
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
//!
//! # The parts
//!
//! From the top down: this module opens the input and the outputs, resumes and runs;
//! `pipeline` moves the rows from the reading thread to the learning one; `learning` learns,
//! traces, answers and checkpoints one row (`Core`, what a signal handler locks); `summary`
//! writes what a run prints at its end; `state` is the state file ([`State`]) and its lock;
//! `options` is what the run was asked to do ([`Options`]).

pub use crate::error::{Error, Role, Saved, StateProblem};
use crate::input::{CsvRows, Format, JsonlRows, Rows};
use anticipate::Params;
use std::io::{BufReader, Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::outputs::folder;
pub use crate::outputs::{
    lock_name, output_target, remove_stale_partials, remove_stale_temporaries, temporary_of,
    temporary_prefix, through_links, try_lock_file, write_atomically,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, TryLockError};

/// A line on standard error; a standard error that cannot be written loses it (and never
/// stops the run, as `eprintln!` would by panicking).
macro_rules! note {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod learning;
mod options;
mod pipeline;
mod state;
mod summary;

pub use learning::SKIPPED_SHOWN;
use learning::{trace_header, Core, Trace};
pub use options::{ManyTuning, Options};
use pipeline::{learn_all, learn_serially};
pub use state::{
    InputMark, Learned, Pending, State, StateLock, TraceMark, LEARNED_NAMES, MAX_COUNT,
    STATE_FORMAT, STATE_VERSION,
};
pub use summary::{summary, warnings};

/// The numbers of state files and summaries, ±∞ as `"inf"` and `"-inf"` (also at
/// `anticipate_stream::number`).
pub use crate::number;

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
    // A save removes the temporaries that killed runs left beside the state: never the
    // run's own input or trace (a cold test lost both so).
    if let Some(state) = &options.state {
        const WHY: &str = "its name is that of the state file's temporaries (.NAME.tmp-PID), which a save removes when their run is gone";
        if let Some(p) = options.input.as_ref().filter(|p| p.as_os_str() != "-") {
            if crate::outputs::named_as_temporary_of(p, state, "tmp") {
                return Err(Error::Open {
                    path: p.clone(),
                    error: std::io::Error::other(WHY),
                });
            }
        }
        if let Some(p) = &options.trace {
            if crate::outputs::named_as_temporary_of(p, state, "tmp") {
                return Err(Error::OtherTrace {
                    path: p.clone(),
                    message: WHY.into(),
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

/// The state's lock taken as the trace would be written over while it is held (a cold
/// test); checked once the lock is there, so that a link to it is known too.
fn check_trace_is_not_the_state_lock(options: &Options) -> Result<(), Error> {
    if let (Some(trace), Some(state)) = (&options.trace, &options.state) {
        if StateLock::path_of(state).is_some_and(|lock| same_file(&lock, trace)) {
            return Err(Error::OtherTrace {
                path: trace.clone(),
                message: format!(
                    "it is the lock of the state file {}, held while the run lasts",
                    state.display()
                ),
            });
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

/// Whether the input is a regular file (named, or standard input redirected from one),
/// which its writer may still be adding to; a pipe that ends has ended.
fn input_is_file(options: &Options) -> bool {
    let path = match options.input.as_deref() {
        Some(p) if p.as_os_str() != "-" => p,
        _ if cfg!(unix) => Path::new("/dev/stdin"),
        _ => return false,
    };
    std::fs::metadata(path).is_ok_and(|m| m.is_file())
}

/// Whether a trace can be locked: a file, or a pipe (two runs writing one pipe tore each
/// other's rows: a cold test).
fn lockable(m: std::fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if m.file_type().is_fifo() {
            return true;
        }
    }
    m.is_file()
}

/// Whether the file at `path` begins as a state file does.
fn is_state_file(path: &Path) -> bool {
    let start = format!("{{\"format\":\"{STATE_FORMAT}\"");
    let mut first = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(start.len() as u64).read_to_end(&mut first))
        .is_ok_and(|_| first == start.as_bytes())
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
        if let (true, Some(mark)) = (resuming, state.trace.take()) {
            // Said: a run that forgot the trace ended it without a word (a cold test).
            note!(
                "note: this run has no trace, so the state no longer continues its trace {}",
                mark.path.display()
            );
        }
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
    // One writer to a trace: the file itself is locked (`flock`, held while the run lasts,
    // released however it ends), so a hard link or another name of it is the same lock
    // (a cold test: two runs had mixed their rows, even into one line). A pipe or a device
    // is not locked, nor a file where the system has no such lock.
    let lock = |file: &std::fs::File| match file.try_lock() {
        Err(std::fs::TryLockError::WouldBlock) if file.metadata().is_ok_and(lockable) => Err(
            other("another run is writing it: two runs would mix their rows".into()),
        ),
        _ => Ok(()),
    };
    // A state file named as the trace would be written over, another run's included (a cold
    // test lost a running run's state so): refused, whatever the state of this run.
    if meta.as_ref().is_some_and(|m| m.is_file()) && is_state_file(path) {
        return Err(other(
            "it is a state file: a trace would write over what it learned".into(),
        ));
    }
    if let (true, Some(meta)) = (resuming, meta.as_ref().filter(|m| m.is_file())) {
        let here = canonical(path);
        let Some(mark) = state
            .trace
            .as_ref()
            // By its name, or as the same file under another (a hard link: a cold test).
            .filter(|m| Some(&m.path) == here.as_ref() || same_file(&m.path, path))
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
        lock(&file)?;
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
    if resuming && meta.is_none() {
        // Gone: started afresh, it silently lost the rows of before, where a trace emptied
        // was refused (a cold test).
        if let Some(mark) = state
            .trace
            .as_ref()
            .filter(|m| m.bytes > 0 && Some(&m.path) == canonical(path).as_ref())
        {
            return Err(other(format!(
                "it is gone, and the state covers its first {} bytes: a new one would miss the rows of before",
                mark.bytes
            )));
        }
    }
    // Not truncated before it is locked: another run may be writing it.
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(fail)?;
    lock(&file)?;
    let regular = file.metadata().is_ok_and(|m| m.is_file());
    if regular {
        file.set_len(0).map_err(fail)?;
    }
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
    check_trace_is_not_the_state_lock(options)?;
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
    // The bytes the spreads were measured on: learned, and no more.
    let mut measured = None;
    let mut state = match loaded {
        Some(s) => s,
        None => {
            let spreads = match &options.scale_free {
                Some(sf) => {
                    let (spreads, extent) = sf
                        .spreads_and_extent(
                            &options.columns,
                            options.input.as_deref(),
                            options.format,
                        )
                        .map_err(Error::Spreads)?;
                    measured = extent;
                    Some(spreads)
                }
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
    // Rows written after the measuring pass were not measured: left for a rerun, which
    // learns them with the spreads kept in the state (a cold test learned them with spreads
    // a tenth of theirs).
    let reader: Box<dyn Read + Send> = match measured {
        Some(bytes) => Box::new(reader.take(bytes)),
        None => reader,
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
        from_start: options.from_start,
        input_is_file: input_is_file(options),
    }));
    let _ = session.set(Arc::clone(&core));
    let summary = if pipelined {
        learn_all(&core, rows, options, stdout, &interrupted)
    } else {
        learn_serially(&core, rows.as_mut(), options, stdout)
    };
    let grown = options
        .input
        .as_deref()
        .filter(|p| p.as_os_str() != "-")
        .and_then(|p| std::fs::metadata(p).ok())
        .zip(measured)
        .is_some_and(|(m, bytes)| m.is_file() && m.len() > bytes);
    if summary.is_ok() && grown {
        note!(
            "note: {name} grew after its spreads were measured, on its first {} bytes: the rows after them are left for a rerun{}",
            measured.unwrap_or(0),
            if options.state.is_some() {
                ", which learns them with the spreads kept in the state"
            } else {
                " (with a state file, a rerun goes on after them)"
            }
        );
    }
    summary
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
                note!("interrupted: state saved after {} rows", c.state.rows_total);
                if c.from_start && c.rows_read > 0 {
                    // Rerun as it was, it would learn this run's rows again (a cold test).
                    note!("(they include {} rows of this input: rerunning without asking to start at the first row goes on after them)", c.rows_read);
                }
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
    use crate::input::Columns;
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
        let rows = 3 * pipeline::BATCH + 100;
        let (bad, stuck) = ([pipeline::BATCH + 7], [2 * pipeline::BATCH - 1]);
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
                        e.contains(&format!(
                            "line {}",
                            pipeline::BATCH + 7 + 1 - usize::from(jsonl)
                        )),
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
            line_start(pipeline::BATCH / 2 + 40) + 3,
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
