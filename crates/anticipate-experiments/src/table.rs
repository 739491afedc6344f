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
    /// Begins `path` with its header: written as `.<name>.partial-<pid>` beside it (one per
    /// process: two runs into one folder had written one file), and renamed to `path` by
    /// [`CsvFile::finish`], so that a run stopped half-way (a cold test killed `arena
    /// --steps 100000000` after 3.3 GB) leaves no file under the name of a whole one. A
    /// `path` that is a link is written where it leads; one that is a folder is refused
    /// here, before the run.
    pub(crate) fn create(path: &Path, header: &[String]) -> Result<CsvFile> {
        let path = &anticipate_stream::session::through_links(path).map_err(Error::io(path))?;
        if path.is_dir() {
            return Err(Error::io(path)(std::io::Error::other("it is a folder")));
        }
        let name = path
            .file_name()
            .map_or_else(|| "out".into(), |n| n.to_string_lossy());
        let partial = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        let file = std::fs::File::create(&partial).map_err(Error::io(&partial))?;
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

    /// A file is under its name only once whole: until `finish`, it is `.<name>.partial-<pid>`.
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
        let partial = dir
            .path()
            .join(format!(".trace.csv.partial-{}", std::process::id()));
        assert!(partial.exists());
        csv.finish().unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "a,b\n1.5,\"x,y\"\n"
        );
        assert!(!partial.exists());
        // A folder under the name is refused before anything is written.
        std::fs::create_dir(dir.path().join("folder.csv")).unwrap();
        let e = CsvFile::create(&dir.path().join("folder.csv"), &[])
            .err()
            .unwrap();
        assert!(e.to_string().contains("it is a folder"), "{e}");
    }
}
