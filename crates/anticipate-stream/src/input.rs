//! Streaming readers of sensor logs: CSV with a header, or JSON Lines. Rows are read one at
//! a time into reused buffers, so memory stays constant however long the input.
//!
//! Both readers count physical lines exactly (LF or CRLF endings, blank lines, a UTF-8 byte
//! order mark at the start), so every message names the line a text editor shows, and both
//! keep a [`Fingerprint`] of the records read, by which a later run recognises the rows it
//! has already learned.

use std::fmt;
use std::io::{BufRead, Read};

/// The longest record read, in bytes: a longer line is a bad row (its bytes are not kept), so
/// memory stays bounded whatever the input.
pub const MAX_RECORD: usize = 1 << 20;

/// The input formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Comma-separated values with a header row naming the columns.
    Csv,
    /// One JSON object per line, fields named as the columns.
    Jsonl,
}

impl Format {
    /// Both formats, by name: `csv` and `jsonl`.
    pub const ALL: [Format; 2] = [Format::Csv, Format::Jsonl];

    /// Its name: `csv` or `jsonl`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Jsonl => "jsonl",
        }
    }

    /// The format a file name suggests: `.jsonl`/`.ndjson`/`.json` are JSON Lines, `.csv`
    /// is CSV; `None` for any other name (standard input, say).
    pub fn from_name(name: &str) -> Option<Format> {
        let lower = name.to_ascii_lowercase();
        if lower.ends_with(".jsonl") || lower.ends_with(".ndjson") || lower.ends_with(".json") {
            Some(Format::Jsonl)
        } else if lower.ends_with(".csv") {
            Some(Format::Csv)
        } else {
            None
        }
    }

    /// The format the first bytes of an input suggest: JSON Lines if its first character
    /// (after a byte order mark and white space) is `{`, else CSV.
    pub fn sniff(first: &[u8]) -> Format {
        let rest = first.strip_prefix(BOM).unwrap_or(first);
        match rest.iter().find(|b| !b.is_ascii_whitespace()) {
            Some(b'{') => Format::Jsonl,
            _ => Format::Csv,
        }
    }

    /// [`Format::sniff`] of `reader`'s first character, read as far as it takes (a pipe may
    /// deliver a byte order mark or white space alone, and the rest later), at most
    /// [`SNIFF_LIMIT`] bytes; and a reader that gives every byte of `reader` again, from the
    /// first. A read error met while sniffing is given back where it happened.
    pub fn sniff_reader<R: Read>(mut reader: R) -> (Format, Sniffed<R>) {
        let mut first = Vec::new();
        let mut error = None;
        let mut chunk = [0u8; 4096];
        while !first_character_known(&first) && first.len() < SNIFF_LIMIT {
            match reader.read(&mut chunk) {
                Ok(0) => break,
                Ok(n) => first.extend_from_slice(&chunk[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    error = Some(e);
                    break;
                }
            }
        }
        let format = Format::sniff(&first);
        (
            format,
            Sniffed {
                first: std::io::Cursor::new(first),
                error,
                rest: reader,
            },
        )
    }
}

/// How many bytes [`Format::sniff_reader`] reads at most for an input's first character: an
/// input that is only white space that long is read as CSV.
pub const SNIFF_LIMIT: usize = 1 << 16;

/// Whether `first` holds an input's first character past a byte order mark and white space.
fn first_character_known(first: &[u8]) -> bool {
    if first.len() < BOM.len() && BOM.starts_with(first) {
        // Maybe the start of a byte order mark.
        return false;
    }
    let rest = first.strip_prefix(BOM).unwrap_or(first);
    rest.iter().any(|b| !b.is_ascii_whitespace())
}

/// An input whose first bytes [`Format::sniff_reader`] read: those bytes, then the error
/// that stopped it if any, then the rest.
#[derive(Debug)]
pub struct Sniffed<R> {
    first: std::io::Cursor<Vec<u8>>,
    error: Option<std::io::Error>,
    rest: R,
}

impl<R: Read> Read for Sniffed<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.first.read(buf)?;
        if n > 0 || buf.is_empty() {
            return Ok(n);
        }
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.rest.read(buf)
    }
}

impl std::str::FromStr for Format {
    type Err = String;

    fn from_str(s: &str) -> Result<Format, String> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown format {}: expected csv or jsonl", quote(s)))
    }
}

/// Which columns to read.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Columns {
    /// The sensation columns, in order.
    pub sensation: Vec<String>,
    /// The reward column.
    pub reward: String,
    /// The time-stamp column, if any.
    pub time: Option<String>,
}

impl Columns {
    /// Checks that the columns say one thing: at least one sensation, no empty name, and no
    /// column named twice (two sensations, or a sensation that is also the reward or time).
    pub fn check(&self) -> Result<(), ColumnsError> {
        if self.sensation.is_empty() {
            return Err(ColumnsError::NoSensation);
        }
        // A set, not a scan of the names before each: linear in the columns (the Python
        // package builds learners of many thousands).
        let mut seen = std::collections::HashSet::with_capacity(self.sensation.len());
        for s in &self.sensation {
            if s.is_empty() {
                return Err(ColumnsError::EmptyName { role: "sensation" });
            }
            if !seen.insert(s.as_str()) {
                return Err(ColumnsError::SensationTwice { name: s.clone() });
            }
        }
        if self.reward.is_empty() {
            return Err(ColumnsError::EmptyName { role: "reward" });
        }
        if self.sensation.contains(&self.reward) {
            return Err(ColumnsError::Both {
                name: self.reward.clone(),
                other: "reward",
            });
        }
        if let Some(t) = &self.time {
            if t.is_empty() {
                return Err(ColumnsError::EmptyName { role: "time" });
            }
            if self.sensation.contains(t) {
                return Err(ColumnsError::Both {
                    name: t.clone(),
                    other: "time",
                });
            }
            if *t == self.reward {
                return Err(ColumnsError::RewardIsTime { name: t.clone() });
            }
        }
        Ok(())
    }

    /// In words, for messages: `sensation x, y; reward r; time t`.
    pub fn describe(&self) -> String {
        let names: Vec<String> = self.sensation.iter().map(|s| quote(s)).collect();
        let mut s = format!(
            "sensation {}; reward {}",
            names.join(", "),
            quote(&self.reward)
        );
        match &self.time {
            Some(t) => s.push_str(&format!("; time {}", quote(t))),
            None => s.push_str("; no time column"),
        }
        s
    }

    /// The names read: the sensations, then the reward, then the time if any.
    fn all(&self) -> Vec<String> {
        let mut names = self.sensation.clone();
        names.push(self.reward.clone());
        names.extend(self.time.iter().cloned());
        names
    }
}

/// Columns that do not say one thing ([`Columns::check`]).
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ColumnsError {
    /// No sensation column.
    NoSensation,
    /// An empty column name.
    EmptyName {
        /// `sensation`, `reward` or `time`.
        role: &'static str,
    },
    /// A sensation column named twice.
    SensationTwice {
        /// Its name.
        name: String,
    },
    /// A sensation column that is also the reward or the time column.
    Both {
        /// Its name.
        name: String,
        /// `reward` or `time`.
        other: &'static str,
    },
    /// The reward column is also the time column.
    RewardIsTime {
        /// Its name.
        name: String,
    },
}

impl fmt::Display for ColumnsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ColumnsError::NoSensation => write!(f, "no sensation column: name at least one"),
            ColumnsError::EmptyName { role } => write!(f, "an empty {role} column name"),
            ColumnsError::SensationTwice { name } => {
                write!(f, "sensation column {} is named twice", quote(name))
            }
            ColumnsError::Both { name, other } => write!(
                f,
                "column {} is both a sensation and the {other} column",
                quote(name)
            ),
            ColumnsError::RewardIsTime { name } => write!(
                f,
                "column {} is both the reward and the time column",
                quote(name)
            ),
        }
    }
}

impl std::error::Error for ColumnsError {}

/// One row of input, checked: every value finite.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    /// Physical line of the input where the row starts (1-based).
    pub line: u64,
    /// The sensation, one value per sensation column.
    pub sensation: Vec<f64>,
    /// The reward.
    pub reward: f64,
    /// The time stamp, if a time column was named.
    pub time: Option<f64>,
}

/// Where a value is: a CSV column (1-based position and name) or a JSON field (name).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Place {
    /// A column of a CSV row: its 1-based position and its name.
    Column(usize, String),
    /// A field of a JSON object, by name.
    Field(String),
    /// A character of the line (1-based), where it stops being valid JSON.
    Char(u64),
}

/// What is wrong with the input, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct InputError {
    /// Physical line of the input (1-based); 0 when the input as a whole is at fault.
    pub line: u64,
    /// Where on the line, if known.
    pub place: Option<Place>,
    /// What is wrong.
    pub message: String,
    /// A bad row, which may be skipped; otherwise the input itself is unusable (a missing
    /// column in the header, a read error).
    pub row_error: bool,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}", self.line)?;
            match &self.place {
                Some(Place::Column(pos, name)) => write!(f, ", column {pos} ({})", quote(name))?,
                Some(Place::Field(name)) => write!(f, ", field {}", quote(name))?,
                Some(Place::Char(c)) => write!(f, ", column {c}")?,
                None => {}
            }
            write!(f, ": ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for InputError {}

fn whole(message: String) -> InputError {
    InputError {
        line: 0,
        place: None,
        message,
        row_error: false,
    }
}

fn row_error(line: u64, place: Option<Place>, message: String) -> InputError {
    InputError {
        line,
        place,
        message,
        row_error: true,
    }
}

/// A number for a message, in short form: the shortest decimal that reads back to the same
/// f64 (ryu), without a trailing `.0` (`400`, `0.1`, `1e308`, `-inf`, `NaN`).
pub fn short(v: f64) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "NaN".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let mut s = ryu::Buffer::new().format_finite(v).to_string();
    if s.ends_with(".0") {
        s.truncate(s.len() - 2);
    }
    s
}

/// Text from the input or the user, for a message: in double quotes, control and other
/// unprintable characters escaped, at most 40 characters (then `…`).
pub fn quote(s: &str) -> String {
    let mut out = String::from("\"");
    for (i, c) in s.chars().enumerate() {
        if i == 40 {
            out.push('…');
            break;
        }
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() || c == '\u{feff}' => {
                out.extend(c.escape_default());
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Parses one field as a finite number.
fn number(text: &str) -> Result<f64, String> {
    // A field that starts and ends with an ASCII byte other than white space has nothing to
    // trim: skip `trim`'s scan for Unicode white space, which would find none.
    let edge = |b: Option<&u8>| b.is_some_and(|b| b.is_ascii() && !b.is_ascii_whitespace());
    let bytes = text.as_bytes();
    let t = if edge(bytes.first()) && edge(bytes.last()) {
        text
    } else {
        text.trim()
    };
    if t.is_empty() {
        return Err("empty: expected a number".into());
    }
    if let Some(v) = plain_decimal(t.as_bytes()) {
        return Ok(v);
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        // As written (1e400 reads as infinity, but the user wrote 1e400), shortened.
        Ok(_) if t.len() <= 24 => Err(format!("{t}: expected a finite number")),
        Ok(v) => Err(format!(
            "{} ({}): expected a finite number",
            quote(t),
            short(v)
        )),
        Err(_) => Err(format!("{} is not a number", quote(t))),
    }
}

/// Exact powers of ten: every one up to 10^22 is an f64 (5^22 < 2^53).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A plain decimal (`-?[0-9]+(\.[0-9]+)?`) whose digits make an integer m ≤ 2^53 with at
/// most 22 after the point, as f64: m / 10^e, one division of two exact f64s, so correctly
/// rounded, the value `str::parse` gives (Clinger's fast path: W. D. Clinger, "How to Read
/// Floating Point Numbers Accurately", PLDI 1990; std's `dec2flt` takes it too, after a
/// general grammar). `None` for anything else, which `str::parse` then reads.
fn plain_decimal(text: &[u8]) -> Option<f64> {
    let (negative, digits) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let (mut mantissa, mut count, mut point) = (0u64, 0usize, None);
    for &b in digits {
        match b {
            b'0'..=b'9' => {
                // 19 digits never overflow a u64; more are left to `str::parse`.
                if count == 19 {
                    return None;
                }
                mantissa = mantissa * 10 + u64::from(b - b'0');
                count += 1;
            }
            b'.' if point.is_none() && count > 0 => point = Some(count),
            _ => return None,
        }
    }
    let after = count - point.unwrap_or(count);
    if count == 0 || point == Some(count) || mantissa > 1 << 53 || after > 22 {
        return None;
    }
    let v = mantissa as f64 / POW10[after];
    Some(if negative { -v } else { v })
}

/// FNV-1a, 64 bits (Fowler, Noll, Vo; <http://www.isthe.com/chongo/tech/comp/fnv/>): a
/// running hash of the records read. Each record is hashed as its bytes without the line
/// ending, then one `\n`; blank lines are not hashed. So LF and CRLF endings, and a last
/// line without its newline, give the same fingerprint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fingerprint(pub u64);

impl Default for Fingerprint {
    fn default() -> Self {
        Fingerprint(0xcbf2_9ce4_8422_2325)
    }
}

impl Fingerprint {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn record(&mut self, bytes: &[u8]) {
        self.write(bytes);
        self.write(b"\n");
    }

    /// As a state file writes it: `fnv1a64:` and 16 hexadecimal digits.
    pub fn to_text(self) -> String {
        format!("fnv1a64:{:016x}", self.0)
    }

    /// Reads [`Fingerprint::to_text`]'s form.
    pub fn from_text(s: &str) -> Option<Fingerprint> {
        let hex = s.strip_prefix("fnv1a64:")?;
        // `from_str_radix` takes a sign too (a cold test: `+56f7…` was read as `056f7…`).
        if hex.len() != 16 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        u64::from_str_radix(hex, 16).ok().map(Fingerprint)
    }
}

/// How far into an input a reader got.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Position {
    /// Data records read (rows, good or bad; not the header, not blank lines).
    pub records: u64,
    /// The physical line where the last record read ends (0 before any).
    pub line: u64,
    /// The fingerprint of the header (CSV) and every record read.
    pub fingerprint: Fingerprint,
}

const BOM: &[u8] = b"\xef\xbb\xbf";

/// What [`Lines::next`] found.
enum Got {
    End,
    /// A record, starting on this physical line.
    Record(u64),
    /// A line longer than [`MAX_RECORD`], starting on this physical line; its bytes are gone.
    TooLong(u64),
}

/// Physical lines grouped into records: blank lines skipped, endings stripped, a BOM at the
/// start dropped; for CSV, a quoted field may span lines.
#[derive(Debug)]
struct Lines<R: BufRead> {
    input: R,
    line: u64,
    started: bool,
    fingerprint: Fingerprint,
    /// Records are hashed into `fingerprint` (until [`Rows::stop_fingerprinting`]).
    hashing: bool,
    /// `fingerprint` before the last record was hashed into it.
    before_last: Fingerprint,
    /// The last record ends the input without a line ending: a log's writer may not have
    /// finished it.
    unfinished: bool,
    /// The BOM's length if the first line had one (for JSON character positions).
    bom_on_line_1: bool,
    /// The bytes the input had buffered are used up: the next one read may wait for it.
    drained: bool,
    /// The last record read (CSV) has a quote somewhere.
    quoted: bool,
}

impl<R: BufRead> Lines<R> {
    fn new(input: R) -> Self {
        Lines {
            input,
            line: 0,
            started: false,
            fingerprint: Fingerprint::default(),
            hashing: true,
            before_last: Fingerprint::default(),
            unfinished: false,
            bom_on_line_1: false,
            drained: true,
            quoted: false,
        }
    }

    /// The next record into `buf` (cleared first), hashed into the fingerprint (while
    /// `hashing`).
    /// `before_read` is called before every read of the input that may block: whenever the
    /// bytes buffered so far are used up.
    fn next(
        &mut self,
        buf: &mut Vec<u8>,
        csv: bool,
        before_read: &mut dyn FnMut(),
    ) -> std::io::Result<Got> {
        buf.clear();
        self.quoted = false;
        if self.unfinished {
            // A record without its line ending ends the input for this run: read on, after
            // its writer has added to the file, the rest of its line was taken for another
            // record (a cold test).
            return Ok(Got::End);
        }
        self.before_last = self.fingerprint;
        let mut start = 0;
        loop {
            let before = buf.len();
            let limit = (MAX_RECORD + 1).saturating_sub(before);
            let n = self.read_line(buf, limit, before_read)?;
            if n == 0 {
                if buf.is_empty() {
                    return Ok(Got::End);
                }
                // End of input inside a quoted field: the record as it is.
                self.unfinished = true;
                break;
            }
            // Only the end of the input stops a line short of its newline (a line too long
            // is handled below).
            self.unfinished = buf.last() != Some(&b'\n');
            self.line += 1;
            if start == 0 {
                start = self.line;
            }
            if !self.started {
                self.started = true;
                if buf.starts_with(BOM) {
                    buf.drain(..BOM.len());
                    self.bom_on_line_1 = true;
                }
            }
            if buf.last() != Some(&b'\n') && buf.len() > MAX_RECORD {
                // Too long to be a row; unfinished if the input ends before its newline (a
                // cold test: skipped and counted, the grown log was refused).
                self.unfinished = !self.discard_line(buf, before_read)?;
                buf.clear();
                return Ok(Got::TooLong(start));
            }
            if buf.last() == Some(&b'\n') {
                buf.pop();
            }
            // A CR before the newline, or before the end of the input: a CRLF log read
            // between its writer's two bytes ends in a CR that the rerun, once the LF has
            // come, does not have in the record (a cold test: it was hashed, and the rerun
            // refused).
            if buf.last() == Some(&b'\r') {
                buf.pop();
            }
            // Counted only on a line with a quote: most have none, and one search finds that.
            self.quoted |= csv && memchr::memchr(b'"', &buf[before..]).is_some();
            // An open quoted field: the record goes on on the next line, if this one ended
            // (at the end of the input, read on, it took bytes written since for its rest,
            // with a newline the file does not have: a cold test).
            if self.quoted && !self.unfinished && memchr::memchr_iter(b'"', buf).count() % 2 == 1 {
                buf.push(b'\n');
                continue;
            }
            if buf.iter().all(u8::is_ascii_whitespace) {
                buf.clear();
                start = 0;
                continue;
            }
            break;
        }
        self.hash(buf);
        Ok(Got::Record(start))
    }

    fn hash(&mut self, record: &[u8]) {
        if self.hashing {
            self.fingerprint.record(record);
        }
    }

    /// `BufRead::read_until(b'\n')` of at most `limit` bytes (as through `Read::take`), but
    /// calling `before_read` before it asks the input for bytes it has not buffered.
    fn read_line(
        &mut self,
        buf: &mut Vec<u8>,
        limit: usize,
        before_read: &mut dyn FnMut(),
    ) -> std::io::Result<usize> {
        self.scan_line(|bytes| buf.extend_from_slice(bytes), limit, before_read)
    }

    /// Reads on to the end of the current physical line, of which `head` was read: the
    /// record too long to keep, hashed whole all the same (a cold test: only its first MiB
    /// was, so a change past it went unseen on resuming), without its line ending.
    /// Whether it ended with a newline (not with the input).
    fn discard_line(
        &mut self,
        head: &[u8],
        before_read: &mut dyn FnMut(),
    ) -> std::io::Result<bool> {
        let hashing = self.hashing;
        let mut f = self.fingerprint;
        // A CR held back: dropped if the line (or the input) ends after it, as `next` drops
        // a line's CR.
        let mut cr = false;
        let mut hash = |bytes: &[u8]| {
            let (body, ends) = match bytes.split_last() {
                Some((b'\n', body)) => (body, true),
                _ => (bytes, false),
            };
            if std::mem::take(&mut cr) && !(ends && body.is_empty()) {
                f.write(b"\r");
            }
            match body.split_last() {
                Some((b'\r', before)) => {
                    f.write(before);
                    cr = !ends;
                }
                _ => f.write(body),
            }
        };
        hash(head);
        let mut ended = false;
        self.scan_line(
            |bytes| {
                ended = bytes.last() == Some(&b'\n');
                if hashing {
                    hash(bytes)
                }
            },
            usize::MAX,
            before_read,
        )?;
        if hashing {
            f.write(b"\n");
            self.fingerprint = f;
        }
        Ok(ended)
    }

    /// Consumes the input up to and including the next newline, at most `limit` bytes,
    /// handing them to `keep`; how many were consumed. `before_read` is called before the
    /// input is asked for bytes it has not buffered.
    fn scan_line(
        &mut self,
        mut keep: impl FnMut(&[u8]),
        limit: usize,
        before_read: &mut dyn FnMut(),
    ) -> std::io::Result<usize> {
        let mut n = 0;
        while n < limit {
            if self.drained {
                before_read();
            }
            let chunk = match self.input.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if chunk.is_empty() {
                self.drained = true;
                break;
            }
            let avail = &chunk[..chunk.len().min(limit - n)];
            let (used, found) = match memchr::memchr(b'\n', avail) {
                Some(i) => (i + 1, true),
                None => (avail.len(), false),
            };
            keep(&avail[..used]);
            self.drained = used == chunk.len();
            self.input.consume(used);
            n += used;
            if found {
                break;
            }
        }
        Ok(n)
    }
}

fn read_error(line: u64, e: &std::io::Error) -> InputError {
    InputError {
        line,
        place: None,
        message: format!("reading: {e}"),
        row_error: false,
    }
}

fn too_long(line: u64) -> InputError {
    row_error(
        line,
        None,
        format!("longer than {} MiB: not a row", MAX_RECORD >> 20),
    )
}

fn fields_word(n: usize) -> &'static str {
    if n == 1 {
        "field"
    } else {
        "fields"
    }
}

/// A source of rows.
pub trait Rows {
    /// The next row into `row`; `Ok(false)` at the end of the input.
    fn next_row(&mut self, row: &mut Row) -> Result<bool, InputError>;
    /// [`Rows::next_row`], calling `before_read` before any read of the input that may wait
    /// (its buffered bytes are used up): a caller that holds rows back hands them on there,
    /// so that rows from a slow pipe are learned as they arrive. The provided method never
    /// calls it (readers written before it existed keep compiling): their rows are then
    /// handed on when a batch is full or the input ends.
    fn next_row_with(
        &mut self,
        row: &mut Row,
        before_read: &mut dyn FnMut(),
    ) -> Result<bool, InputError> {
        let _ = before_read;
        self.next_row(row)
    }
    /// Reads up to `n` records without parsing them (rows already learned); returns how many
    /// there were.
    fn skip_records(&mut self, n: u64) -> Result<u64, InputError>;
    /// How far the reader got: records read so far and their fingerprint.
    fn position(&self) -> Position;
    /// Stops hashing the records read from here on: [`Position::fingerprint`] then stays
    /// as it is. For a caller that will not use it (`learn` without a state file to write):
    /// FNV-1a takes a multiplication per byte, one after the other, ~14 of the ~80 ns our
    /// CSV reader spends on a row of 21 bytes (BENCHMARKS.md). The provided method does
    /// nothing.
    fn stop_fingerprinting(&mut self) {}
    /// Whether the last record read ends the input without a line ending: whatever writes
    /// the log may not have finished it. A caller that refuses such a row (for what it
    /// holds, not for how it is written) may leave it for a rerun, as the readers leave a
    /// record that is not a row. The provided method says no.
    fn last_unfinished(&self) -> bool {
        false
    }
    /// The fingerprint of the header alone (of nothing, for JSON Lines).
    fn header_fingerprint(&self) -> Fingerprint;
    /// Where the time stamp is, for messages about it.
    fn time_place(&self) -> Option<Place>;
}

/// Splits a CSV record (RFC 4180 quoting; a quote inside an unquoted field is kept as it is)
/// into unquoted field bytes in `out`, one range per field in `fields`.
fn split_csv(record: &[u8], out: &mut Vec<u8>, fields: &mut Vec<(usize, usize)>) -> bool {
    #[derive(PartialEq)]
    enum S {
        Start,
        Plain,
        Quoted,
        QuoteInQuoted,
    }
    out.clear();
    fields.clear();
    let mut s = S::Start;
    let mut begin = 0;
    for &b in record {
        match (&s, b) {
            (S::Start | S::Plain | S::QuoteInQuoted, b',') => {
                fields.push((begin, out.len()));
                begin = out.len();
                s = S::Start;
            }
            (S::Start, b'"') => s = S::Quoted,
            (S::Quoted, b'"') => s = S::QuoteInQuoted,
            (S::QuoteInQuoted, b'"') => {
                out.push(b'"');
                s = S::Quoted;
            }
            (S::Quoted, b) => out.push(b),
            (_, b) => {
                out.push(b);
                s = S::Plain;
            }
        }
    }
    fields.push((begin, out.len()));
    s != S::Quoted
}

/// [`split_csv`] of a record without a quote: its fields are the bytes between commas, so
/// `fields` are ranges into `record` itself.
fn split_plain(record: &[u8], fields: &mut Vec<(usize, usize)>) {
    fields.clear();
    let mut begin = 0;
    // A plain loop: a log's record is a few dozen bytes, where each of memchr's searches
    // costs more to set up than this costs to run (measured: BENCHMARKS.md).
    for (i, &b) in record.iter().enumerate() {
        if b == b',' {
            fields.push((begin, i));
            begin = i + 1;
        }
    }
    fields.push((begin, record.len()));
}

/// Rows of a CSV file with a header.
#[derive(Debug)]
pub struct CsvRows<R: BufRead> {
    lines: Lines<R>,
    record: Vec<u8>,
    unquoted: Vec<u8>,
    fields: Vec<(usize, usize)>,
    /// Index of each wanted column: the sensations, then the reward, then the time if any.
    index: Vec<usize>,
    names: Vec<String>,
    sensations: usize,
    header_len: usize,
    header: Fingerprint,
    records: u64,
    last_line: u64,
}

/// The header's names for a message: each quoted and shortened, at most 12 of them.
fn list_names(names: &[String]) -> String {
    let mut shown: Vec<String> = names.iter().take(12).map(|n| quote(n)).collect();
    if names.len() > 12 {
        shown.push(format!("… {} in all", names.len()));
    }
    shown.join(", ")
}

impl<R: BufRead> CsvRows<R> {
    /// Reads the header and finds the columns; errors name a missing or twice-named one and
    /// list those present.
    pub fn new(input: R, columns: &Columns) -> Result<Self, InputError> {
        let mut lines = Lines::new(input);
        let mut record = Vec::new();
        let header_line = match lines.next(&mut record, true, &mut || {}) {
            Err(e) => return Err(read_error(0, &e)),
            Ok(Got::End) => {
                return Err(whole(
                    "no header row: the input is empty; its first line must name the columns"
                        .into(),
                ))
            }
            Ok(Got::TooLong(line)) => {
                return Err(whole(format!(
                    "no header row: line {line} is longer than {} MiB",
                    MAX_RECORD >> 20
                )))
            }
            Ok(Got::Record(line)) => line,
        };
        let header = lines.fingerprint;
        let (mut unquoted, mut fields) = (Vec::new(), Vec::new());
        split_csv(&record, &mut unquoted, &mut fields);
        let present: Vec<String> = fields
            .iter()
            .map(|&(a, b)| String::from_utf8_lossy(&unquoted[a..b]).trim().to_string())
            .collect();
        let looks_json = if Format::sniff(&record) == Format::Jsonl {
            "; the first line looks like JSON: is the input JSON Lines?"
        } else {
            ""
        };
        if present.iter().all(|p| p.is_empty()) {
            return Err(whole(format!(
                "no header row: the first line (line {header_line}) must name the columns"
            )));
        }
        let names = columns.all();
        let mut index = Vec::new();
        for name in &names {
            let mut at = present.iter().enumerate().filter(|(_, p)| *p == name);
            match (at.next(), at.next()) {
                (Some((i, _)), None) => index.push(i),
                (Some((i, _)), Some((j, _))) => {
                    return Err(whole(format!(
                        "the header names column {} twice (columns {} and {}): ambiguous",
                        quote(name),
                        i + 1,
                        j + 1
                    )))
                }
                (None, _) => {
                    return Err(whole(format!(
                        "no column named {} in the header (columns: {}){looks_json}",
                        quote(name),
                        list_names(&present)
                    )))
                }
            }
        }
        Ok(CsvRows {
            lines,
            record,
            unquoted,
            fields,
            index,
            names,
            sensations: columns.sensation.len(),
            header_len: present.len(),
            header,
            records: 0,
            last_line: header_line,
        })
    }
}

impl<R: BufRead> Rows for CsvRows<R> {
    fn next_row(&mut self, row: &mut Row) -> Result<bool, InputError> {
        self.next_row_with(row, &mut || {})
    }

    fn next_row_with(
        &mut self,
        row: &mut Row,
        before_read: &mut dyn FnMut(),
    ) -> Result<bool, InputError> {
        let before = (self.records, self.last_line);
        let read = (|| -> Result<bool, InputError> {
            let Some(line) = next_record(
                &mut self.lines,
                &mut self.record,
                true,
                &mut self.records,
                &mut self.last_line,
                before_read,
            )?
            else {
                return Ok(false);
            };
            row.line = line;
            row.sensation.clear();
            row.time = None;
            // The fields' bytes: the record's own when it has no quote (most logs), else unquoted.
            let text: &[u8] = if !self.lines.quoted {
                split_plain(&self.record, &mut self.fields);
                &self.record
            } else {
                if !split_csv(&self.record, &mut self.unquoted, &mut self.fields) {
                    return Err(row_error(line, None, "unterminated quoted field".into()));
                }
                &self.unquoted
            };
            // Checked as UTF-8 once: a field of a valid text, cut at character boundaries, is
            // valid; a field that is not (or a text that is not) is checked alone, as it was.
            let whole = std::str::from_utf8(text).ok();
            let n = self.fields.len();
            if n != self.header_len {
                // The first column read that the row lacks, if any: the place to look.
                let lacking = self
                    .index
                    .iter()
                    .zip(&self.names)
                    .filter(|(&i, _)| i >= n)
                    .min_by_key(|(&i, _)| i)
                    .map_or(String::new(), |(&i, name)| {
                        format!(": no value for column {} ({})", i + 1, quote(name))
                    });
                return Err(row_error(
                    line,
                    None,
                    format!(
                        "{n} {}, but the header has {}{lacking}",
                        fields_word(n),
                        self.header_len
                    ),
                ));
            }
            for (k, (&i, name)) in self.index.iter().zip(&self.names).enumerate() {
                let at = || Some(Place::Column(i + 1, name.clone()));
                let (a, b) = self.fields[i];
                let text = match whole.and_then(|w| w.get(a..b)) {
                    Some(t) => t,
                    None => std::str::from_utf8(&text[a..b])
                        .map_err(|_| row_error(line, at(), "not valid UTF-8".into()))?,
                };
                let v = number(text).map_err(|message| row_error(line, at(), message))?;
                store(row, k, self.sensations, v);
            }
            Ok(true)
        })();
        read.map_err(|e| {
            give_back_unfinished(
                &mut self.lines,
                &mut self.records,
                &mut self.last_line,
                before,
                e,
            )
        })
    }

    fn skip_records(&mut self, n: u64) -> Result<u64, InputError> {
        skip(
            &mut self.lines,
            &mut self.record,
            true,
            n,
            &mut self.records,
            &mut self.last_line,
        )
    }

    fn position(&self) -> Position {
        Position {
            records: self.records,
            line: self.last_line,
            fingerprint: self.lines.fingerprint,
        }
    }

    fn stop_fingerprinting(&mut self) {
        self.lines.hashing = false;
    }

    fn last_unfinished(&self) -> bool {
        self.lines.unfinished
    }

    fn header_fingerprint(&self) -> Fingerprint {
        self.header
    }

    fn time_place(&self) -> Option<Place> {
        match (self.index.last(), self.names.last()) {
            (Some(&i), Some(name)) if self.names.len() > self.sensations + 1 => {
                Some(Place::Column(i + 1, name.clone()))
            }
            _ => None,
        }
    }
}

/// Rows of a JSON Lines input: one object per line; blank lines are skipped.
#[derive(Debug)]
pub struct JsonlRows<R: BufRead> {
    lines: Lines<R>,
    record: Vec<u8>,
    names: Vec<String>,
    values: Vec<Option<serde_json::Value>>,
    sensations: usize,
    records: u64,
    last_line: u64,
}

impl<R: BufRead> JsonlRows<R> {
    /// A reader of these columns.
    pub fn new(input: R, columns: &Columns) -> Self {
        let names = columns.all();
        JsonlRows {
            lines: Lines::new(input),
            record: Vec::new(),
            values: vec![None; names.len()],
            names,
            sensations: columns.sensation.len(),
            records: 0,
            last_line: 0,
        }
    }
}

/// The wanted fields of one JSON object, refusing a wanted key given twice.
struct Wanted<'a> {
    names: &'a [String],
    values: &'a mut [Option<serde_json::Value>],
}

impl<'de> serde::de::DeserializeSeed<'de> for Wanted<'_> {
    type Value = ();

    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Wanted<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a JSON object")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
            match self.names.iter().position(|n| *n == *key) {
                Some(i) if self.values[i].is_some() => {
                    return Err(serde::de::Error::custom(format!(
                        "key {} given twice: ambiguous",
                        quote(&key)
                    )))
                }
                Some(i) => self.values[i] = Some(map.next_value()?),
                None => {
                    map.next_value::<serde::de::IgnoredAny>()?;
                }
            }
        }
        Ok(())
    }
}

/// serde_json's message without its own " at line L column C" (we name the line ourselves).
fn json_message(e: &serde_json::Error) -> String {
    let mut m = e.to_string();
    if let Some(i) = m.rfind(" at line ") {
        m.truncate(i);
    }
    m
}

impl<R: BufRead> Rows for JsonlRows<R> {
    fn next_row(&mut self, row: &mut Row) -> Result<bool, InputError> {
        self.next_row_with(row, &mut || {})
    }

    fn next_row_with(
        &mut self,
        row: &mut Row,
        before_read: &mut dyn FnMut(),
    ) -> Result<bool, InputError> {
        let before = (self.records, self.last_line);
        let read = (|| -> Result<bool, InputError> {
            let Some(line) = next_record(
                &mut self.lines,
                &mut self.record,
                false,
                &mut self.records,
                &mut self.last_line,
                before_read,
            )?
            else {
                return Ok(false);
            };
            row.line = line;
            row.sensation.clear();
            row.time = None;
            if std::str::from_utf8(&self.record).is_err() {
                return Err(row_error(line, None, "not valid UTF-8".into()));
            }
            self.values.iter_mut().for_each(|v| *v = None);
            let mut de = serde_json::Deserializer::from_slice(&self.record);
            let parsed = serde::de::DeserializeSeed::deserialize(
                Wanted {
                    names: &self.names,
                    values: &mut self.values,
                },
                &mut de,
            )
            .and_then(|()| de.end());
            if let Err(e) = parsed {
                let shift = u64::from(line == 1 && self.lines.bom_on_line_1);
                // serde_json gives column 0 where it has none (a line that is not an object):
                // the line alone, then.
                let place = (e.column() > 0).then(|| Place::Char(e.column() as u64 + shift));
                return Err(row_error(
                    line,
                    place,
                    format!("malformed JSON: {}", json_message(&e)),
                ));
            }
            for (k, (name, value)) in self.names.iter().zip(&self.values).enumerate() {
                let bad =
                    |message: String| row_error(line, Some(Place::Field(name.clone())), message);
                let v = match value {
                    None => return Err(bad("missing".into())),
                    Some(serde_json::Value::Number(n)) => match n.as_f64() {
                        Some(v) if v.is_finite() => v,
                        _ => return Err(bad(format!("{n}: expected a finite number"))),
                    },
                    Some(other) => {
                        let text = other.to_string();
                        let mut shown: String = text.chars().take(40).collect();
                        if shown.len() < text.len() {
                            shown.push('…');
                        }
                        return Err(bad(format!("{shown}: expected a number")));
                    }
                };
                store(row, k, self.sensations, v);
            }
            Ok(true)
        })();
        read.map_err(|e| {
            give_back_unfinished(
                &mut self.lines,
                &mut self.records,
                &mut self.last_line,
                before,
                e,
            )
        })
    }

    fn skip_records(&mut self, n: u64) -> Result<u64, InputError> {
        skip(
            &mut self.lines,
            &mut self.record,
            false,
            n,
            &mut self.records,
            &mut self.last_line,
        )
    }

    fn position(&self) -> Position {
        Position {
            records: self.records,
            line: self.last_line,
            fingerprint: self.lines.fingerprint,
        }
    }

    fn stop_fingerprinting(&mut self) {
        self.lines.hashing = false;
    }

    fn last_unfinished(&self) -> bool {
        self.lines.unfinished
    }

    fn header_fingerprint(&self) -> Fingerprint {
        Fingerprint::default()
    }

    fn time_place(&self) -> Option<Place> {
        match self.names.last() {
            Some(name) if self.names.len() > self.sensations + 1 => {
                Some(Place::Field(name.clone()))
            }
            _ => None,
        }
    }
}

/// The `k`-th column read of a row: a sensation, then the reward, then the time stamp.
fn store(row: &mut Row, k: usize, sensations: usize, v: f64) {
    match k.cmp(&sensations) {
        std::cmp::Ordering::Less => row.sensation.push(v),
        std::cmp::Ordering::Equal => row.reward = v,
        std::cmp::Ordering::Greater => row.time = Some(v),
    }
}

/// The next record into `record` (CSV when `quoted`, else JSON Lines), counted with the
/// line where it ends; `Ok(None)` at the end of the input, its line otherwise.
fn next_record<R: BufRead>(
    lines: &mut Lines<R>,
    record: &mut Vec<u8>,
    quoted: bool,
    records: &mut u64,
    last_line: &mut u64,
    before_read: &mut dyn FnMut(),
) -> Result<Option<u64>, InputError> {
    let got = lines
        .next(record, quoted, before_read)
        .map_err(|e| read_error(lines.line + 1, &e))?;
    let line = match got {
        Got::End => return Ok(None),
        Got::TooLong(line) | Got::Record(line) => line,
    };
    *records += 1;
    *last_line = lines.line;
    match got {
        Got::TooLong(_) => Err(too_long(line)),
        _ => Ok(Some(line)),
    }
}

/// What a message adds about a last line without its line ending that is not taken as a row
/// (here, for a record that is not one; in the session, for a row the learner refuses).
pub(crate) const LEFT_UNREAD: &str =
    "it ends the input without a line ending, so it is left unread: a rerun reads it once it is whole";

/// `error`, about the record just read; if that record ends the input without a line ending
/// (a writer may finish it later), it is given back: not counted, not in the fingerprint, so
/// that [`Rows::position`] is as before it and a rerun reads it again once it is whole (a
/// cold test: skipped, it was counted as read, and the grown log could not be resumed).
fn give_back_unfinished<R: BufRead>(
    lines: &mut Lines<R>,
    records: &mut u64,
    last_line: &mut u64,
    before: (u64, u64),
    mut error: InputError,
) -> InputError {
    if error.row_error && lines.unfinished && *records > before.0 {
        (*records, *last_line) = before;
        lines.fingerprint = lines.before_last;
        error.message.push_str("; ");
        error.message.push_str(LEFT_UNREAD);
    }
    error
}

/// Skips up to `n` records (CSV when `quoted`, else JSON Lines), counting them and the line
/// where the last one ends; returns how many there were.
fn skip<R: BufRead>(
    lines: &mut Lines<R>,
    record: &mut Vec<u8>,
    quoted: bool,
    n: u64,
    records: &mut u64,
    last_line: &mut u64,
) -> Result<u64, InputError> {
    let mut done = 0;
    while done < n {
        match lines.next(record, quoted, &mut || {}) {
            Err(e) => return Err(read_error(lines.line + 1, &e)),
            Ok(Got::End) => break,
            Ok(_) => {
                done += 1;
                *records += 1;
                *last_line = lines.line;
            }
        }
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(time: bool) -> Columns {
        Columns {
            sensation: vec!["x".into(), "y".into()],
            reward: "r".into(),
            time: time.then(|| "t".into()),
        }
    }

    fn all(rows: &mut dyn Rows) -> Vec<Result<Row, InputError>> {
        let mut out = Vec::new();
        loop {
            let mut row = Row::default();
            match rows.next_row(&mut row) {
                Ok(true) => out.push(Ok(row)),
                Ok(false) => return out,
                Err(e) => {
                    let fatal = !e.row_error;
                    out.push(Err(e));
                    if fatal {
                        return out;
                    }
                }
            }
        }
    }

    fn lines_of(rows: &[Result<Row, InputError>]) -> Vec<u64> {
        rows.iter()
            .map(|r| match r {
                Ok(row) => row.line,
                Err(e) => e.line,
            })
            .collect()
    }

    #[test]
    fn csv_columns_by_name_in_any_order() {
        let text = "t,r,y,x,extra\n0,1,2,3,z\n0.5, 4 ,5,6,z\n";
        let rows = all(&mut CsvRows::new(text.as_bytes(), &cols(true)).unwrap());
        assert_eq!(
            rows[0],
            Ok(Row {
                line: 2,
                sensation: vec![3.0, 2.0],
                reward: 1.0,
                time: Some(0.0)
            })
        );
        assert_eq!(
            rows[1],
            Ok(Row {
                line: 3,
                sensation: vec![6.0, 5.0],
                reward: 4.0,
                time: Some(0.5)
            })
        );
    }

    #[test]
    fn csv_errors_name_line_and_column() {
        let text = "x,y,r\n1,2,3\n1,abc,3\n1,2,NaN\n1,2\n1,2,inf\n,2,3\n1\n";
        let rows = all(&mut CsvRows::new(text.as_bytes(), &cols(false)).unwrap());
        let msg = |i: usize| rows[i].clone().unwrap_err().to_string();
        assert!(rows[0].is_ok());
        assert_eq!(msg(1), "line 3, column 2 (\"y\"): \"abc\" is not a number");
        assert_eq!(
            msg(2),
            "line 4, column 3 (\"r\"): NaN: expected a finite number"
        );
        assert_eq!(
            msg(3),
            "line 5: 2 fields, but the header has 3: no value for column 3 (\"r\")"
        );
        assert_eq!(
            msg(4),
            "line 6, column 3 (\"r\"): inf: expected a finite number"
        );
        assert_eq!(msg(5), "line 7, column 1 (\"x\"): empty: expected a number");
        assert_eq!(
            msg(6),
            "line 8: 1 field, but the header has 3: no value for column 2 (\"y\")"
        );
    }

    #[test]
    fn csv_quoted_fields() {
        let text = "\"x\",y,r,note\n\"1\",2,3,\"a, \"\"b\"\"\nc\"\n4,5,6,\"open\n";
        let rows = all(&mut CsvRows::new(text.as_bytes(), &cols(false)).unwrap());
        assert_eq!(rows[0].as_ref().unwrap().sensation, [1.0, 2.0]);
        assert_eq!(rows[0].as_ref().unwrap().line, 2);
        // Open at the end of the input: its writer may close it yet.
        assert_eq!(
            rows[1].clone().unwrap_err().to_string(),
            "line 4: unterminated quoted field; it ends the input without a line ending, so it is left unread: a rerun reads it once it is whole"
        );
    }

    #[test]
    fn csv_missing_column_lists_the_header() {
        let e = CsvRows::new("x,y,reward\n".as_bytes(), &cols(false)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "no column named \"r\" in the header (columns: \"x\", \"y\", \"reward\")"
        );
        assert!(!e.row_error);
    }

    /// Defect 5: with CRLF endings and after blank lines, every message named the wrong line.
    #[test]
    fn line_numbers_are_physical_with_crlf_and_blank_lines() {
        let text = "x,y,r\r\n1,2,3\r\n\r\n\r\n1,a,3\r\n1,2,3\r\n\n1,2,b\n";
        let rows = all(&mut CsvRows::new(text.as_bytes(), &cols(false)).unwrap());
        assert_eq!(lines_of(&rows), [2, 5, 6, 8]);
        assert!(rows[1]
            .clone()
            .unwrap_err()
            .to_string()
            .starts_with("line 5, column 2"));
        let jsonl = "{\"x\":1,\"y\":2,\"r\":3}\r\n\r\n\n{\"x\":1}\r\n{\"x\":1,\"y\":2,\"r\":3}\n";
        let rows = all(&mut JsonlRows::new(jsonl.as_bytes(), &cols(false)));
        assert_eq!(lines_of(&rows), [1, 4, 5]);
    }

    /// Defect 4: after an invalid-UTF-8 JSONL line, the next line was dropped.
    #[test]
    fn jsonl_invalid_utf8_line_skips_only_itself() {
        let mut bytes = b"{\"x\":1,\"y\":2,\"r\":0}\n{\"x\":\xff}\n".to_vec();
        bytes.extend_from_slice(b"{\"x\":3,\"y\":4,\"r\":1}\n{\"x\":5,\"y\":6,\"r\":0}\n");
        let rows = all(&mut JsonlRows::new(&bytes[..], &cols(false)));
        assert_eq!(lines_of(&rows), [1, 2, 3, 4]);
        assert_eq!(
            rows[1].clone().unwrap_err().to_string(),
            "line 2: not valid UTF-8"
        );
        assert_eq!(
            rows[2].as_ref().unwrap().reward,
            1.0,
            "the reward row is kept"
        );
    }

    #[test]
    fn jsonl_rows_and_errors() {
        let text = "{\"x\":1,\"y\":2,\"r\":0.5}\n\n{\"x\":1,\"y\":\"a\",\"r\":0}\n{\"x\":1,\"r\":0}\n{not json\n{\"x\":1e999,\"y\":1,\"r\":0}\n{\"x\":1,\"y\":2,\"r\":0} x\n";
        let rows = all(&mut JsonlRows::new(text.as_bytes(), &cols(false)));
        assert_eq!(
            rows[0],
            Ok(Row {
                line: 1,
                sensation: vec![1.0, 2.0],
                reward: 0.5,
                time: None
            })
        );
        let msg = |i: usize| rows[i].clone().unwrap_err().to_string();
        assert_eq!(msg(1), "line 3, field \"y\": \"a\": expected a number");
        assert_eq!(msg(2), "line 4, field \"y\": missing");
        assert_eq!(
            msg(3),
            "line 5, column 2: malformed JSON: key must be a string"
        );
        assert!(msg(4).starts_with("line 6, column"), "{}", msg(4));
        assert_eq!(
            msg(5),
            "line 7, column 21: malformed JSON: trailing characters"
        );
        assert!(!msg(5).contains("at line"), "{}", msg(5));
    }

    /// A line that is JSON but not an object has no column to name (serde_json says 0): the
    /// error names the line alone (a cold test saw "column 0").
    #[test]
    fn jsonl_line_not_an_object_names_the_line_alone() {
        let rows = all(&mut JsonlRows::new("[1,2]\n".as_bytes(), &cols(false)));
        let m = rows[0].clone().unwrap_err().to_string();
        assert!(
            m.starts_with("line 1: malformed JSON: invalid type: sequence, expected a JSON object"),
            "{m}"
        );
    }

    #[test]
    fn jsonl_duplicate_key_is_refused() {
        let text = "{\"x\":1,\"y\":2,\"r\":0,\"x\":5}\n";
        let rows = all(&mut JsonlRows::new(text.as_bytes(), &cols(false)));
        let m = rows[0].clone().unwrap_err().to_string();
        assert!(
            m.starts_with("line 1, column") && m.contains("key \"x\" given twice: ambiguous"),
            "{m}"
        );
    }

    /// A reader that hands out `pieces` one per read, as a pipe may, then an error if
    /// `fail`, then the end.
    struct Pieces {
        pieces: std::collections::VecDeque<Vec<u8>>,
        fail: bool,
    }

    impl Read for Pieces {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            match self.pieces.front_mut() {
                Some(p) => {
                    let n = p.len().min(buf.len());
                    buf[..n].copy_from_slice(&p[..n]);
                    p.drain(..n);
                    if p.is_empty() {
                        self.pieces.pop_front();
                    }
                    Ok(n)
                }
                None if std::mem::take(&mut self.fail) => Err(std::io::Error::other("cable cut")),
                None => Ok(0),
            }
        }
    }

    fn pieces(pieces: &[&[u8]], fail: bool) -> Pieces {
        Pieces {
            pieces: pieces.iter().map(|p| p.to_vec()).collect(),
            fail,
        }
    }

    /// The format is that of the first character however the input's first bytes arrive
    /// (a cold test found a byte order mark, a blank line or a space alone in a pipe's first
    /// read made JSON Lines be read as CSV), and every byte is read again after.
    #[test]
    fn sniffing_reads_on_to_the_first_character_and_gives_every_byte_back() {
        let row: &[u8] = b"{\"x\":1,\"r\":0}\n";
        let firsts: [&[&[u8]]; 7] = [
            &[b"\xef", b"\xbb\xbf"],
            &[b"\xef\xbb", b"\xbf"],
            &[b"\xef", b"\xbb", b"\xbf", b"\n"],
            &[b"\xef\xbb\xbf"],
            &[b"\n"],
            &[b" "],
            &[b"\r\n", b"\t"],
        ];
        for first in firsts {
            let given: Vec<&[u8]> = first.iter().copied().chain([row]).collect();
            let (format, mut replayed) = Format::sniff_reader(pieces(&given, false));
            assert_eq!(format, Format::Jsonl, "{first:?}");
            let mut back = Vec::new();
            replayed.read_to_end(&mut back).unwrap();
            assert_eq!(back, given.concat(), "{first:?}");
        }
        // CSV, an empty input, and an input of white space past the limit (CSV, every byte
        // given back).
        assert_eq!(
            Format::sniff_reader(pieces(&[b"\n", b"x,r\n"], false)).0,
            Format::Csv
        );
        assert_eq!(Format::sniff_reader(pieces(&[], false)).0, Format::Csv);
        let blank = vec![b'\n'; SNIFF_LIMIT + 10];
        let (format, mut replayed) = Format::sniff_reader(pieces(&[&blank, row], false));
        assert_eq!(format, Format::Csv);
        let mut back = Vec::new();
        replayed.read_to_end(&mut back).unwrap();
        assert_eq!(back.len(), blank.len() + row.len());
        // A read error while sniffing comes back after the bytes read before it.
        let (format, mut replayed) = Format::sniff_reader(pieces(&[b" "], true));
        assert_eq!(format, Format::Csv);
        let mut buf = [0u8; 8];
        assert_eq!(replayed.read(&mut buf).unwrap(), 1);
        assert_eq!(
            replayed.read(&mut buf).unwrap_err().to_string(),
            "cable cut"
        );
        assert_eq!(replayed.read(&mut buf).unwrap(), 0);
    }

    #[test]
    fn jsonl_bom_is_accepted() {
        let text = "\u{feff}{\"x\":1,\"y\":2,\"r\":0.5}\n";
        let rows = all(&mut JsonlRows::new(text.as_bytes(), &cols(false)));
        assert_eq!(rows[0].as_ref().unwrap().reward, 0.5);
        assert_eq!(Format::sniff(text.as_bytes()), Format::Jsonl);
        assert_eq!(Format::sniff(b"x,y\n"), Format::Csv);
    }

    #[test]
    fn ambiguous_headers_are_refused() {
        let e = CsvRows::new("x,y,r,x\n".as_bytes(), &cols(false)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the header names column \"x\" twice (columns 1 and 4): ambiguous"
        );
        // A name not read may appear twice.
        assert!(CsvRows::new("x,y,r,z,z\n".as_bytes(), &cols(false)).is_ok());
    }

    #[test]
    fn garbage_header_is_escaped_and_shortened() {
        let mut text = b"\x1b[31mred\x07,".to_vec();
        text.extend(std::iter::repeat_n(b'a', 500));
        text.extend_from_slice(b",\xff\xfe\n");
        let e = CsvRows::new(&text[..], &cols(false))
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\x1b') && !e.contains('\x07'), "{e}");
        assert!(e.contains("\\u{1b}[31mred\\u{7}"), "{e}");
        assert!(e.len() < 200, "{e}");
    }

    #[test]
    fn columns_that_say_two_things_are_refused() {
        let mut c = cols(true);
        assert_eq!(c.check(), Ok(()));
        c.sensation = vec!["x".into(), "x".into()];
        assert_eq!(
            c.check().unwrap_err().to_string(),
            "sensation column \"x\" is named twice"
        );
        c.sensation = vec!["x".into(), "r".into()];
        assert_eq!(
            c.check().unwrap_err().to_string(),
            "column \"r\" is both a sensation and the reward column"
        );
        c.sensation = vec!["t".into()];
        assert_eq!(
            c.check().unwrap_err().to_string(),
            "column \"t\" is both a sensation and the time column"
        );
        c.sensation = vec!["x".into()];
        c.time = Some("r".into());
        assert!(c.check().is_err());
    }

    #[test]
    fn rows_read_without_fingerprinting_are_the_same_rows() {
        fn read_all(rows: &mut dyn Rows, stop_after: u64) -> (Vec<Row>, Position) {
            let (mut all, mut row) = (Vec::new(), Row::default());
            while rows.next_row(&mut row).unwrap() {
                all.push(row.clone());
                if all.len() as u64 == stop_after {
                    rows.stop_fingerprinting();
                }
            }
            (all, rows.position())
        }
        let csv = b"x,y,r\n1,2,3\n4,5,6\n7,8,9\n".as_slice();
        let jsonl = b"{\"x\":1,\"y\":2,\"r\":3}\n{\"x\":4,\"y\":5,\"r\":6}\n".as_slice();
        let whole = |stop| {
            let mut c = CsvRows::new(csv, &cols(false)).unwrap();
            let mut j = JsonlRows::new(jsonl, &cols(false));
            (read_all(&mut c, stop), read_all(&mut j, stop))
        };
        let ((csv_all, csv_at), (jsonl_all, jsonl_at)) = whole(u64::MAX);
        let ((csv_one, csv_one_at), (jsonl_one, jsonl_one_at)) = whole(1);
        assert_eq!((csv_one, jsonl_one), (csv_all, jsonl_all));
        assert_eq!(
            (csv_one_at.records, csv_one_at.line),
            (csv_at.records, csv_at.line)
        );
        assert_eq!(jsonl_one_at.records, jsonl_at.records);
        // The fingerprint stops where it was told to: that of the header and one record.
        let ((_, csv_first), (_, jsonl_first)) = {
            // Up to the end of the n-th line.
            let lines = |text: &'static [u8], n: usize| {
                let end = text
                    .iter()
                    .enumerate()
                    .filter(|(_, &b)| b == b'\n')
                    .nth(n - 1);
                &text[..end.unwrap().0 + 1]
            };
            let mut c = CsvRows::new(lines(csv, 2), &cols(false)).unwrap();
            let mut j = JsonlRows::new(lines(jsonl, 1), &cols(false));
            (read_all(&mut c, u64::MAX), read_all(&mut j, u64::MAX))
        };
        assert_eq!(csv_one_at.fingerprint, csv_first.fingerprint);
        assert_eq!(jsonl_one_at.fingerprint, jsonl_first.fingerprint);
        assert_ne!(csv_one_at.fingerprint, csv_at.fingerprint);
    }

    /// A CRLF log read between its writer's CR and LF ends in a CR: the same record, with
    /// the same fingerprint, as once the LF has come (a cold test: the rerun was refused).
    #[test]
    fn a_last_line_cut_between_cr_and_lf_is_the_same_record() {
        let whole = b"x,y,r\r\n1,2,3\r\n4,5,6\r\n".as_slice();
        let cut = &whole[..whole.len() - 1];
        let read = |text: &[u8]| {
            let mut c = CsvRows::new(text, &cols(false)).unwrap();
            let mut rows = Vec::new();
            let mut row = Row::default();
            while c.next_row(&mut row).unwrap() {
                rows.push(row.clone());
            }
            (rows, c.position())
        };
        assert_eq!(read(cut), read(whole));
        let jsonl = b"{\"x\":1,\"y\":2,\"r\":3}\r\n".as_slice();
        let position = |text: &[u8]| {
            let mut j = JsonlRows::new(text, &cols(false));
            while j.next_row(&mut Row::default()).unwrap() {}
            j.position()
        };
        assert_eq!(position(&jsonl[..jsonl.len() - 1]), position(jsonl));
    }

    /// A line too long to be a row is skipped, and hashed whole: a change past its first
    /// MiB is a change (a cold test), and its line ending is not part of it.
    #[test]
    fn a_line_too_long_is_hashed_whole() {
        let text = |last: u8, ending: &str| {
            let mut t = b"x,y,r\n1,2,3\n".to_vec();
            t.extend(std::iter::repeat_n(b'1', MAX_RECORD + 100_000));
            t.push(last);
            t.extend_from_slice(ending.as_bytes());
            t.extend_from_slice(b"4,5,6\n");
            t
        };
        let read = |t: &[u8]| {
            // Through a small buffer, so that the long line comes in many chunks.
            let mut c =
                CsvRows::new(std::io::BufReader::with_capacity(4096, t), &cols(false)).unwrap();
            let mut answers = Vec::new();
            loop {
                match c.next_row(&mut Row::default()) {
                    Ok(true) => answers.push(true),
                    Ok(false) => break,
                    Err(e) => {
                        assert!(e.message.contains("longer than"), "{}", e.message);
                        answers.push(false);
                    }
                }
            }
            (answers, c.position())
        };
        let (answers, lf) = read(&text(b'1', "\n"));
        assert_eq!(answers, [true, false, true]);
        assert_eq!(read(&text(b'1', "\r\n")).1, lf);
        assert_ne!(read(&text(b'2', "\n")).1.fingerprint, lf.fingerprint);
        // FNV-1a of the header, each record and its newline, computed here.
        let mut f = Fingerprint::default();
        let whole = text(b'1', "\n");
        f.write(&whole[..6]);
        f.write(&whole[6..]);
        assert_eq!(lf.fingerprint, f);
        // A CR inside the line is the line's.
        let mut inner = text(b'1', "\n");
        inner[20] = b'\r';
        assert_ne!(read(&inner).1.fingerprint, lf.fingerprint);
    }

    /// A record without its line ending ends the input for the run, even if the file grows
    /// after it: read on, the rest of its line was taken for another record (a cold test).
    #[test]
    fn nothing_is_read_after_an_unfinished_record() {
        /// Gives its chunks one read at a time, an empty one as the end of the input then.
        struct Growing(std::collections::VecDeque<&'static [u8]>);
        impl std::io::Read for Growing {
            fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
                let Some(chunk) = self.0.pop_front() else {
                    return Ok(0);
                };
                buf[..chunk.len()].copy_from_slice(chunk);
                Ok(chunk.len())
            }
        }
        for (chunks, rows) in [
            // Not a row: left unread, and what comes after is not read.
            (vec![&b"x,y,r\n1,2,3\n4,5"[..], b"", b",6\n7,8,9\n"], 1),
            // A row: learned as it is, and then the input has ended for this run too.
            (vec![&b"x,y,r\n1,2,3\n4,5,6"[..], b"", b"6\n7,8,9\n"], 2),
            // A quote open at the end: not taken on to the bytes written since (a cold test
            // read on, and gave the record a newline the file does not have).
            (vec![&b"x,y,r\n1,2,3\n4,5,\"6"[..], b"", b"6\"\n7,8,9\n"], 1),
        ] {
            let mut c = CsvRows::new(
                std::io::BufReader::new(Growing(chunks.into())),
                &cols(false),
            )
            .unwrap();
            let mut answers = Vec::new();
            loop {
                match c.next_row(&mut Row::default()) {
                    Ok(false) => break,
                    Ok(true) => answers.push(true),
                    Err(e) => {
                        assert!(e.message.contains(LEFT_UNREAD), "{}", e.message);
                        answers.push(false);
                    }
                }
            }
            assert_eq!(answers.iter().filter(|&&a| a).count(), rows, "{answers:?}");
            assert_eq!(c.position().records, rows as u64);
            assert!(c.last_unfinished());
        }
    }

    #[test]
    fn a_fingerprint_is_its_prefix_and_16_hexadecimal_digits() {
        let f = Fingerprint(0x056f_713f_c1f7_b4cb);
        assert_eq!(Fingerprint::from_text(&f.to_text()), Some(f));
        // A sign, which `from_str_radix` takes, is not a digit (a cold test).
        for bad in [
            "fnv1a64:+56f713fc1f7b4cb",
            "fnv1a64:-56f713fc1f7b4cb",
            "fnv1a64: 56f713fc1f7b4cb",
            "fnv1a64:056f713fc1f7b4c",
            "fnv1a64:056f713fc1f7b4cbb",
            "fnv1a64:056f713fc1f7b4cg",
            "fnv:056f713fc1f7b4cb",
        ] {
            assert_eq!(Fingerprint::from_text(bad), None, "{bad}");
        }
    }

    #[test]
    fn fingerprint_ignores_line_endings_and_blank_lines() {
        let fp = |text: &[u8]| {
            let mut r = CsvRows::new(text, &cols(false)).unwrap();
            while r.next_row(&mut Row::default()).unwrap() {}
            r.position()
        };
        let a = fp(b"x,y,r\n1,2,3\n4,5,6\n");
        let b = fp(b"x,y,r\r\n1,2,3\r\n\n4,5,6");
        assert_eq!((a.records, a.fingerprint), (b.records, b.fingerprint));
        assert_eq!((a.line, b.line), (3, 4), "lines stay physical");
        assert_eq!(a.records, 2);
        assert_ne!(a.fingerprint, fp(b"x,y,r\n1,2,3\n4,5,7\n").fingerprint);
        let t = a.fingerprint.to_text();
        assert_eq!(Fingerprint::from_text(&t), Some(a.fingerprint));
        // The FNV-1a 64 test vector: "a" hashes to af63dc4c8601ec8c.
        let mut f = Fingerprint::default();
        f.write(b"a");
        assert_eq!(f.0, 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn a_too_long_line_is_one_bad_row() {
        let mut text = b"x,y,r\n".to_vec();
        text.extend(std::iter::repeat_n(b'1', MAX_RECORD + 10));
        text.extend_from_slice(b"\n1,2,3\n");
        let rows = all(&mut CsvRows::new(&text[..], &cols(false)).unwrap());
        assert_eq!(lines_of(&rows), [2, 3]);
        assert!(rows[1].is_ok());
    }

    /// The fast path for plain decimals gives the bits `str::parse` gives, and leaves to it
    /// every text it does not take.
    #[test]
    fn plain_decimals_read_as_str_parse_reads_them() {
        let check = |t: &str| {
            if let Some(v) = plain_decimal(t.as_bytes()) {
                assert_eq!(v.to_bits(), t.parse::<f64>().unwrap().to_bits(), "{t}");
            }
        };
        for t in [
            "0",
            "-0",
            "0.0",
            "-0.000000",
            "250.00",
            "9007199254740992",
            "9007199254740993",
            "0.1",
            "0.3",
            "1.7976931348623157",
            "123456789.123456",
            "4.35",
            "0.000001",
            "1e5",
            "1.",
            ".5",
            "-.5",
            "-",
            "+1",
            "1..2",
            "1.2.3",
            "inf",
            "NaN",
            "",
            "00012.50",
            "0.0000000000000000000001",
            "12345678901234567890",
            "1234567890123456789",
        ] {
            check(t);
        }
        assert_eq!(plain_decimal(b"1e5"), None);
        assert_eq!(plain_decimal(b"1."), None);
        assert_eq!(plain_decimal(b"-.5"), None);
        assert_eq!(plain_decimal(b"9007199254740993"), None);
        assert_eq!(
            plain_decimal(b"-0").map(f64::to_bits),
            Some((-0.0f64).to_bits())
        );
        // Pseudo-random texts of digits, points and signs, and every f64 format of random
        // values (xorshift64*: Vigna, "An experimental exploration of Marsaglia's xorshift
        // generators, scrambled", 2016).
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            x.wrapping_mul(0x2545_f491_4f6c_dd1d)
        };
        let mut taken = 0;
        for _ in 0..200_000 {
            let r = next();
            let len = 1 + (r % 24) as usize;
            let t: String = (0..len)
                .map(|i| match (next() >> (i % 8)) % 14 {
                    0 if i == 0 => '-',
                    1 => '.',
                    d => char::from(b'0' + (d % 10) as u8),
                })
                .collect();
            check(&t);
            let v = f64::from_bits(next());
            if v.is_finite() {
                let digits = (r >> 8) % 12;
                for t in [
                    format!("{v}"),
                    format!("{v:.*}", digits as usize),
                    format!("{:.*}", digits as usize, v / 1e300 * 1e3),
                ] {
                    check(&t);
                    taken += usize::from(plain_decimal(t.as_bytes()).is_some());
                }
            }
        }
        assert!(taken > 10_000, "the fast path was taken {taken} times");
    }

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(short(400.0), "400");
        assert_eq!(short(0.1), "0.1");
        assert_eq!(short(-1e308), "-1e308");
        assert_eq!(short(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn format_from_the_file_name() {
        assert_eq!(Format::from_name("a/b.JSONL"), Some(Format::Jsonl));
        assert_eq!(Format::from_name("log.ndjson"), Some(Format::Jsonl));
        assert_eq!(Format::from_name("log.csv"), Some(Format::Csv));
        assert_eq!(Format::from_name("-"), None);
    }
}
