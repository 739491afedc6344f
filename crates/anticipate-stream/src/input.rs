//! Streaming readers of sensor logs: CSV with a header, or JSON Lines. Rows are read one at
//! a time into reused buffers, so memory stays constant however long the input.

use std::fmt;
use std::io::{BufRead, Read};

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

    /// The format a file name suggests: `.jsonl`/`.ndjson`/`.json` are JSON Lines, all else CSV.
    pub fn guess(name: &str) -> Format {
        let lower = name.to_ascii_lowercase();
        if lower.ends_with(".jsonl") || lower.ends_with(".ndjson") || lower.ends_with(".json") {
            Format::Jsonl
        } else {
            Format::Csv
        }
    }
}

impl std::str::FromStr for Format {
    type Err = String;

    fn from_str(s: &str) -> Result<Format, String> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown format {s:?}: expected csv or jsonl"))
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

/// One row of input, checked: every value finite.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    /// Line of the input where the row starts (1-based).
    pub line: u64,
    /// The sensation, one value per sensation column.
    pub sensation: Vec<f64>,
    /// The reward.
    pub reward: f64,
    /// The time stamp, if a time column was named.
    pub time: Option<f64>,
}

/// What is wrong with the input, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct InputError {
    /// Line of the input (1-based); 0 when the input as a whole is at fault.
    pub line: u64,
    /// The column: its 1-based position (CSV) or 0 (JSON), and its name.
    pub column: Option<(usize, String)>,
    /// What is wrong.
    pub message: String,
    /// A bad row, which `--skip-invalid` may skip; otherwise the input itself is unusable
    /// (a missing column in the header, a read error).
    pub row_error: bool,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}", self.line)?;
            if let Some((pos, name)) = &self.column {
                if *pos > 0 {
                    write!(f, ", column {pos} ({name:?})")?;
                } else {
                    write!(f, ", field {name:?}")?;
                }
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
        column: None,
        message,
        row_error: false,
    }
}

/// Parses one field as a finite number.
fn number(text: &str) -> Result<f64, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("empty: expected a number".into());
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{v}: expected a finite number")),
        Err(_) => Err(format!("{:?} is not a number", shorten(t))),
    }
}

fn shorten(s: &str) -> String {
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.to_string()
    }
}

/// A source of rows.
pub trait Rows {
    /// The next row into `row`; `Ok(false)` at the end of the input.
    fn next_row(&mut self, row: &mut Row) -> Result<bool, InputError>;
}

/// Rows of a CSV file with a header.
#[derive(Debug)]
pub struct CsvRows<R: Read> {
    reader: csv::Reader<R>,
    record: csv::ByteRecord,
    /// Index of each wanted column: the sensations, then the reward, then the time if any.
    index: Vec<usize>,
    names: Vec<String>,
    sensations: usize,
    header_len: usize,
}

impl<R: Read> CsvRows<R> {
    /// Reads the header and finds the columns; errors name a missing one and list those present.
    pub fn new(input: R, columns: &Columns) -> Result<Self, InputError> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .from_reader(input);
        let header = reader
            .byte_headers()
            .map_err(|e| whole(format!("reading the header: {e}")))?
            .clone();
        let present: Vec<String> = header
            .iter()
            .map(|h| String::from_utf8_lossy(h).trim().to_string())
            .collect();
        if present.iter().all(|p| p.is_empty()) {
            return Err(whole(
                "no header row: the first line must name the columns".into(),
            ));
        }
        let mut names = columns.sensation.clone();
        names.push(columns.reward.clone());
        names.extend(columns.time.iter().cloned());
        let mut index = Vec::new();
        for name in &names {
            match present.iter().position(|p| p == name) {
                Some(i) => index.push(i),
                None => {
                    return Err(whole(format!(
                        "no column named {name:?} in the header (columns: {})",
                        present.join(", ")
                    )))
                }
            }
        }
        let sensations = columns.sensation.len();
        Ok(CsvRows {
            reader,
            record: csv::ByteRecord::new(),
            index,
            names,
            sensations,
            header_len: present.len(),
        })
    }
}

impl<R: Read> Rows for CsvRows<R> {
    fn next_row(&mut self, row: &mut Row) -> Result<bool, InputError> {
        let more = self
            .reader
            .read_byte_record(&mut self.record)
            .map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                InputError {
                    line,
                    column: None,
                    message: format!("malformed CSV: {e}"),
                    row_error: line > 0,
                }
            })?;
        if !more {
            return Ok(false);
        }
        let line = self.record.position().map_or(0, |p| p.line());
        row.line = line;
        row.sensation.clear();
        row.time = None;
        if self.record.len() != self.header_len {
            return Err(InputError {
                line,
                column: None,
                message: format!(
                    "{} fields, but the header has {}",
                    self.record.len(),
                    self.header_len
                ),
                row_error: true,
            });
        }
        for (k, (&i, name)) in self.index.iter().zip(&self.names).enumerate() {
            let at = || Some((i + 1, name.clone()));
            let text = std::str::from_utf8(&self.record[i]).map_err(|_| InputError {
                line,
                column: at(),
                message: "not valid UTF-8".into(),
                row_error: true,
            })?;
            let v = number(text).map_err(|message| InputError {
                line,
                column: at(),
                message,
                row_error: true,
            })?;
            match k.cmp(&self.sensations) {
                std::cmp::Ordering::Less => row.sensation.push(v),
                std::cmp::Ordering::Equal => row.reward = v,
                std::cmp::Ordering::Greater => row.time = Some(v),
            }
        }
        Ok(true)
    }
}

/// Rows of a JSON Lines input: one object per line; blank lines are skipped.
#[derive(Debug)]
pub struct JsonlRows<R: BufRead> {
    input: R,
    line: String,
    number: u64,
    columns: Columns,
}

impl<R: BufRead> JsonlRows<R> {
    /// A reader of these columns.
    pub fn new(input: R, columns: &Columns) -> Self {
        JsonlRows {
            input,
            line: String::new(),
            number: 0,
            columns: columns.clone(),
        }
    }
}

fn field(
    obj: &serde_json::Map<String, serde_json::Value>,
    name: &str,
    line: u64,
) -> Result<f64, InputError> {
    let at = || Some((0, name.to_string()));
    let bad = |message: String| InputError {
        line,
        column: at(),
        message,
        row_error: true,
    };
    match obj.get(name) {
        None => Err(bad("missing".into())),
        Some(serde_json::Value::Number(n)) => match n.as_f64() {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(bad(format!("{n}: expected a finite number"))),
        },
        Some(other) => Err(bad(format!(
            "{}: expected a number",
            shorten(&other.to_string())
        ))),
    }
}

impl<R: BufRead> Rows for JsonlRows<R> {
    fn next_row(&mut self, row: &mut Row) -> Result<bool, InputError> {
        loop {
            self.line.clear();
            self.number += 1;
            let line = self.number;
            let n = match self.input.read_line(&mut self.line) {
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
                    // Skip the rest of the bad line so a caller that skips rows can go on.
                    let mut rest = Vec::new();
                    let _ = self.input.read_until(b'\n', &mut rest);
                    return Err(InputError {
                        line,
                        column: None,
                        message: "not valid UTF-8".into(),
                        row_error: true,
                    });
                }
                Err(e) => {
                    return Err(InputError {
                        line,
                        column: None,
                        message: format!("reading: {e}"),
                        row_error: false,
                    })
                }
            };
            if n == 0 {
                return Ok(false);
            }
            if self.line.trim().is_empty() {
                continue;
            }
            let obj: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&self.line)
                .map_err(|e| InputError {
                    line,
                    column: None,
                    message: format!("malformed JSON at column {}: {e}", e.column()),
                    row_error: true,
                })?;
            row.line = line;
            row.sensation.clear();
            for name in &self.columns.sensation {
                row.sensation.push(field(&obj, name, line)?);
            }
            row.reward = field(&obj, &self.columns.reward, line)?;
            row.time = match &self.columns.time {
                Some(name) => Some(field(&obj, name, line)?),
                None => None,
            };
            return Ok(true);
        }
    }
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
        let text = "x,y,r\n1,2,3\n1,abc,3\n1,2,NaN\n1,2\n1,2,inf\n,2,3\n";
        let rows = all(&mut CsvRows::new(text.as_bytes(), &cols(false)).unwrap());
        let msg = |i: usize| rows[i].clone().unwrap_err().to_string();
        assert!(rows[0].is_ok());
        assert_eq!(msg(1), "line 3, column 2 (\"y\"): \"abc\" is not a number");
        assert_eq!(
            msg(2),
            "line 4, column 3 (\"r\"): NaN: expected a finite number"
        );
        assert_eq!(msg(3), "line 5: 2 fields, but the header has 3");
        assert_eq!(
            msg(4),
            "line 6, column 3 (\"r\"): inf: expected a finite number"
        );
        assert_eq!(msg(5), "line 7, column 1 (\"x\"): empty: expected a number");
    }

    #[test]
    fn csv_missing_column_lists_the_header() {
        let e = CsvRows::new("x,y,reward\n".as_bytes(), &cols(false)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "no column named \"r\" in the header (columns: x, y, reward)"
        );
        assert!(!e.row_error);
    }

    #[test]
    fn jsonl_rows_and_errors() {
        let text = "{\"x\":1,\"y\":2,\"r\":0.5}\n\n{\"x\":1,\"y\":\"a\",\"r\":0}\n{\"x\":1,\"r\":0}\n{not json\n{\"x\":1e999,\"y\":1,\"r\":0}\n";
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
        assert!(
            msg(3).starts_with("line 5: malformed JSON at column 2"),
            "{}",
            msg(3)
        );
        assert_eq!(
            rows.len(),
            5,
            "1e999 overflows: serde_json refuses it as malformed"
        );
    }

    #[test]
    fn format_from_the_file_name() {
        assert_eq!(Format::guess("a/b.JSONL"), Format::Jsonl);
        assert_eq!(Format::guess("log.ndjson"), Format::Jsonl);
        assert_eq!(Format::guess("log.csv"), Format::Csv);
        assert_eq!(Format::guess("-"), Format::Csv);
    }
}
