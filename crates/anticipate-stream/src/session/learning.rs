//! What a run learns with ([`Core`]: the state, the trace, the online line) and how one row
//! is learned, traced, answered and checkpointed; the part a signal handler locks.

use super::options::Options;
use super::state::{Pending, State, LEARNED_NAMES};
use super::summary::{learned_json, summary};
use crate::error::{Error, Saved};
use crate::input::{short, Columns, InputError, Place, Position, Row, LEFT_UNREAD};
use crate::outputs::remove_stale_temporaries;
use std::io::Write;
use std::path::PathBuf;

/// Skipped rows reported one by one on standard error; later ones are only counted.
pub const SKIPPED_SHOWN: u64 = 5;

/// A row as [`Core::step`] reads it: a [`Row`]'s fields, borrowed from it or from a
/// batch of the reading thread's (`pipeline::Batch`), so that the learning thread reads a batch where it lies, with no copy.
#[derive(Clone, Copy)]
pub(super) struct RowView<'a> {
    pub(super) line: u64,
    pub(super) sensation: &'a [f64],
    pub(super) reward: f64,
    pub(super) time: Option<f64>,
    /// It ends the input without a line ending ([`Rows::last_unfinished`](crate::input::Rows::last_unfinished)).
    pub(super) unfinished: bool,
}

impl<'a> From<&'a Row> for RowView<'a> {
    fn from(row: &'a Row) -> Self {
        RowView {
            line: row.line,
            sensation: &row.sensation,
            reward: row.reward,
            time: row.time,
            unfinished: false,
        }
    }
}

/// The trace's header line: `t`, the sensations, `reward`, then each learned sensation.
pub(super) fn trace_header(columns: &Columns, many: bool) -> String {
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
pub(super) struct Trace {
    pub(super) file: std::fs::File,
    pub(super) path: PathBuf,
    pub(super) buf: Vec<u8>,
    /// Bytes in the file.
    pub(super) written: u64,
    /// A write failed (and was reported): write nothing more.
    pub(super) failed: bool,
}

impl Trace {
    pub(super) fn flush(&mut self) -> std::io::Result<()> {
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
pub(super) struct Core {
    pub(super) state: State,
    pub(super) state_path: Option<PathBuf>,
    pub(super) trace: Option<Trace>,
    /// The online line of the row just handled, for the caller to write.
    pub(super) online: Option<Vec<u8>>,
    pub(super) name: String,
    pub(super) rows_read: u64,
    pub(super) rows_skipped: u64,
    pub(super) resumed_after: u64,
    pub(super) cleaned: bool,
    pub(super) line_buf: String,
    /// The state file existed when the run started: a run that then reads no row leaves it
    /// as it was (a `--from-start` run stopped at its first row must not forget the input
    /// the state had learned).
    pub(super) existed: bool,
    /// The run learns its input from the first row on top of the state
    /// ([`Options::from_start`]).
    pub(super) from_start: bool,
    /// The input is a regular file: its writer may not have finished its last line.
    pub(super) input_is_file: bool,
}

/// Which write failed first in [`Core::save`], and why the state was not saved, if it was not.
pub(super) struct SaveFailure {
    pub(super) what: String,
    pub(super) error: std::io::Error,
    pub(super) state_unsaved: Option<String>,
}

impl Core {
    /// Flushes the trace's whole rows, then saves the state (even if the trace failed).
    pub(super) fn save(&mut self) -> Result<(), SaveFailure> {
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
    pub(super) fn unchanged(&self) -> bool {
        self.existed && self.rows_read == 0
    }

    /// Saves after an error, and says what the state file now holds.
    pub(super) fn save_for_report(&mut self) -> Saved {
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
                from_start: self.from_start,
            },
        }
    }

    pub(super) fn output_error(&mut self, what: String, error: std::io::Error) -> Error {
        let saved = Box::new(self.save_for_report());
        Error::Output { what, error, saved }
    }

    /// Learns one checked row; a time that does not increase is a row error.
    pub(super) fn learn(
        &mut self,
        row: RowView<'_>,
        time_place: &Option<Place>,
    ) -> Result<(), InputError> {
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
    pub(super) fn emit(
        &mut self,
        row: RowView<'_>,
        skipped: Option<&InputError>,
    ) -> Result<(), Error> {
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

    /// Says that the last line is left unread, and why; `false`: the line ends the run, since
    /// nothing after it is read (and the reading thread, which stops at a row error not
    /// skipped, sends nothing more).
    fn leave_unread(&self, why: std::fmt::Arguments<'_>) -> bool {
        note!("not read {}: {why}", self.name);
        if self.from_start {
            // As it was, the rerun would learn this run's rows again (a cold test).
            note!(
                "(rerunning without asking to start at the first row reads it, after the {} rows of this run)",
                self.rows_read
            );
        }
        false
    }

    /// Handles the reader's answer for one row; `Ok(false)` where the run ends: at the end of
    /// the input, or at a last line left unread.
    pub(super) fn step(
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
            // The last line of a file, without its line ending: its writer may be half-way
            // through it (a cold test: cut in a number, `0.` of `0.5`, it was learned, and
            // the grown log refused for good). Left for the rerun; a pipe's end is its end.
            Ok(true) if row.unfinished && self.input_is_file => {
                return Ok(self.leave_unread(format_args!(
                    "line {} has no line ending, and the file may still be being written: it is left unread, and a rerun reads it once it is whole (if the file is complete, end it with a newline, or pipe it in)",
                    row.line
                )));
            }
            Ok(true) => self.learn(row, time_place),
            // Not a row yet, at the end of a file: left unread, as a last line that is one
            // (a cold test: it stopped the run with an error, where a line that parsed did
            // not).
            Err(e) if e.row_error && row.unfinished && self.input_is_file => {
                return Ok(self.leave_unread(format_args!("{e}")));
            }
            Err(e) => Err(e),
        };
        // A row the learner refuses at the end of the input, without its line ending, is
        // left for the rerun as the reader leaves a record that is not a row (a cold test).
        let learned = learned.map_err(|mut e| {
            if e.row_error && row.unfinished && !e.message.contains(LEFT_UNREAD) {
                e.message.push_str("; ");
                e.message.push_str(LEFT_UNREAD);
            }
            e
        });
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
        // An unfinished last line the reader gave back (not counted by `Rows::position`), or
        // one the learner refused (a time cut short, say, that does not increase: a cold
        // test): not a row of this run, and not counted as read.
        if let (Some(e), true) = (&skipped, row.unfinished) {
            return Ok(self.leave_unread(format_args!("{e}")));
        }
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
    pub(super) fn finish(&mut self) -> Result<serde_json::Value, Error> {
        if let Err(f) = self.save() {
            return Err(self.output_error(f.what, f.error));
        }
        let mut s = summary(&self.state, self.rows_read, self.rows_skipped);
        s["resumed_after"] = self.resumed_after.into();
        Ok(s)
    }
}

/// A number that reads back to the same f64, short: ryu's shortest round-trip form.
pub(super) fn push_number(buf: &mut String, v: f64) {
    buf.push_str(ryu::Buffer::new().format(v));
}
