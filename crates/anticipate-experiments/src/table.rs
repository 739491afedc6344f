//! The one way the experiments write CSV: [`csv::Writer`], numbers formatted by the
//! caller (Rust's `{}` of `f64`, which reads back exactly), quoting where a field needs it.

use crate::error::{Error, Result};
use std::fmt::Display;
use std::path::{Path, PathBuf};

/// A CSV file being written, one record at a time.
pub(crate) struct CsvFile {
    path: PathBuf,
    out: csv::Writer<std::io::BufWriter<std::fs::File>>,
    field: String,
}

impl CsvFile {
    /// Creates (or truncates) `path` and writes its header.
    pub(crate) fn create(path: &Path, header: &[String]) -> Result<CsvFile> {
        let file = std::fs::File::create(path).map_err(Error::io(path))?;
        let mut out = CsvFile {
            path: path.to_path_buf(),
            out: csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(std::io::BufWriter::with_capacity(1 << 16, file)),
            field: String::new(),
        };
        out.out
            .write_record(header)
            .map_err(Error::csv(&out.path))?;
        Ok(out)
    }

    /// One field of the current record, as `{}` formats it.
    pub(crate) fn field(&mut self, v: impl Display) -> Result<()> {
        use std::fmt::Write as _;
        self.field.clear();
        let _ = write!(self.field, "{v}");
        self.out
            .write_field(&self.field)
            .map_err(Error::csv(&self.path))
    }

    /// Ends the current record.
    pub(crate) fn end_record(&mut self) -> Result<()> {
        self.out
            .write_record(None::<&[u8]>)
            .map_err(Error::csv(&self.path))
    }

    /// Flushes everything to the file.
    pub(crate) fn finish(mut self) -> Result<()> {
        self.out.flush().map_err(Error::io(&self.path))
    }
}
