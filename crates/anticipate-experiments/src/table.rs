//! The one way the experiments write CSV: [`csv::Writer`], numbers formatted by the
//! caller (Rust's `{}` of `f64`, which reads back exactly), quoting where a field needs it.

use crate::error::{Error, Result};
use std::fmt::Display;
use std::path::{Path, PathBuf};

/// A CSV file being written, one record at a time.
pub(crate) struct CsvFile {
    path: PathBuf,
    /// Where it is written until [`CsvFile::finish`] renames it to `path`.
    partial: PathBuf,
    out: csv::Writer<std::io::BufWriter<std::fs::File>>,
    field: String,
}

impl CsvFile {
    /// Begins `path` with its header: written as `.<name>.partial` beside it, and renamed
    /// to `path` by [`CsvFile::finish`], so that a run stopped half-way (a cold test killed
    /// `arena --steps 100000000` after 3.3 GB) leaves no file under the name of a whole one.
    pub(crate) fn create(path: &Path, header: &[String]) -> Result<CsvFile> {
        let name = path
            .file_name()
            .map_or_else(|| "out".into(), |n| n.to_string_lossy());
        let partial = path.with_file_name(format!(".{name}.partial"));
        let file = std::fs::File::create(&partial).map_err(Error::io(path))?;
        let mut out = CsvFile {
            partial,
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

    /// Flushes everything and gives the file its name.
    pub(crate) fn finish(mut self) -> Result<()> {
        self.out.flush().map_err(Error::io(&self.path))?;
        std::fs::rename(&self.partial, &self.path).map_err(Error::io(&self.path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file is under its name only once whole: until `finish`, it is `.<name>.partial`.
    #[test]
    fn a_csv_file_takes_its_name_when_finished() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trace.csv");
        std::fs::write(&path, "an earlier run's\n").unwrap();
        let mut csv = CsvFile::create(&path, &["a".to_string(), "b".to_string()]).unwrap();
        csv.field(1.5).unwrap();
        csv.field("x,y").unwrap();
        csv.end_record().unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "an earlier run's\n"
        );
        assert!(dir.path().join(".trace.csv.partial").exists());
        csv.finish().unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "a,b\n1.5,\"x,y\"\n"
        );
        assert!(!dir.path().join(".trace.csv.partial").exists());
    }
}
