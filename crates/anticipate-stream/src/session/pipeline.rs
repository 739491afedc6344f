//! Reading on a thread of its own and learning on the caller's, the rows passing between
//! them in batches (see the module docs of `session`, "Reading and learning on two
//! threads"); or both on one thread, each row read then learned.

use super::learning::{Core, RowView};
use super::options::Options;
use crate::error::Error;
use crate::input::{InputError, Position, Row, Rows};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError};

/// Rows in a batch: the reading thread hands rows to the learning one in batches of at most
/// this many (fewer when the input makes it wait). Large enough that a hand-over, which may
/// wake a sleeping thread, is rare: on two idle virtual CPUs (benches/learn, 2026-12-14,
/// wall clock in alternating runs) batches of 128 rows made learning slower than on one
/// thread, and 512 to 4096 rows about twice as fast as 128.
pub(super) const BATCH: usize = 1024;
/// Batches at once: one being read into, one being learned, one waiting between. With
/// [`BATCH`], this bounds the rows read ahead of the learner, so memory is constant. Three
/// were as fast as four (the binary on 10 M rows, 8 alternating rounds, 2026-12-15: median
/// 1.31 s against 1.39 s; 128 rows × 4 took 1.57 s) and hold ~90 KB less.
const BATCHES: usize = 3;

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
    /// The row that ends the input without a line ending, if this batch has it.
    unfinished_at: Option<usize>,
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
            unfinished_at: None,
        }
    }

    fn len(&self) -> usize {
        self.next.len()
    }

    fn push(
        &mut self,
        next: Result<bool, InputError>,
        row: &Row,
        position: Position,
        unfinished: bool,
    ) {
        // The record's, not the end's that follows it (which the reader also says is
        // after an unfinished record).
        if unfinished && !matches!(next, Ok(false)) {
            self.unfinished_at = Some(self.next.len());
        }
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
            unfinished: self.unfinished_at == Some(i),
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
        self.unfinished_at = None;
    }
}

/// Learns every row of `rows`: read and parsed on a thread of their own, learned on this one
/// in batches, in the same order and with the same effects as [`learn_serially`] (which it
/// falls back to if no thread can be started). The reading thread hands on the rows it has
/// before any read that may wait for the input, so rows from a pipe are learned (traced,
/// answered, checkpointed) as they arrive, as serially; it stops after the row that ends the
/// run (the end, or an error that is not skipped), as serially.
pub(super) fn learn_all(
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
        batch.push(next, &row, rows.position(), rows.last_unfinished());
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
pub(super) fn learn_serially(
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
            let view = RowView {
                unfinished: rows.last_unfinished(),
                ..(&row).into()
            };
            let more = c.step(next, view, position, options, &time_place)?;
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
