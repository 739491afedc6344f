//! The ways the experiments write their files, each under its name only once whole: CSV
//! through [`csv::Writer`] (numbers formatted by the caller, Rust's `{}` of `f64`, which
//! reads back exactly; quoting where a field needs it), and whole texts ([`Staged::text`]).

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
    /// Whether a [`Staged`] has the temporary now (and removes it, if not named).
    handed_over: bool,
}

impl Drop for CsvFile {
    /// A file dropped before it is staged (an error while writing it: a cold test's full
    /// disk at the first 64 KiB) takes its temporary with it.
    fn drop(&mut self) {
        if !self.handed_over {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

impl CsvFile {
    /// Begins `path` with its header: written as `.<name>.partial-<pid>` beside it (one per
    /// process: two runs into one folder had written one file), and renamed to `path` by
    /// [`CsvFile::finish`], so that a run stopped half-way (a cold test killed `arena
    /// --steps 100000000` after 3.3 GB) leaves no file under the name of a whole one. A
    /// `path` that is a link is written where it leads; one that is a folder is refused
    /// here, before the run.
    pub(crate) fn create(path: &Path, header: &[String]) -> Result<CsvFile> {
        // Also removes what runs killed before left (a cold test's `kill -9` left 240 MB).
        let (target, partial, file) =
            anticipate_stream::outputs::create_partial(path, "").map_err(Error::io(path))?;
        let mut out = CsvFile {
            partial,
            path: target,
            out: csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(std::io::BufWriter::with_capacity(1 << 16, file)),
            field: String::new(),
            handed_over: false,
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

    /// Flushes everything to the disk (so that after a crash a file under its name is
    /// whole), and leaves the naming to `staged`.
    pub(crate) fn stage(mut self, staged: &mut Staged) -> Result<()> {
        // Staged first, so that a failure below removes the temporary with the rest.
        staged.adopt(self.partial.clone(), self.path.clone());
        self.handed_over = true;
        self.out.flush().map_err(Error::io(&self.path))?;
        self.out
            .get_ref()
            .get_ref()
            .sync_all()
            .map_err(Error::io(&self.path))
    }

    /// Flushes everything and gives the file its name.
    pub(crate) fn finish(self) -> Result<()> {
        let mut staged = Staged::default();
        self.stage(&mut staged)?;
        staged.commit()
    }
}

/// Files written whole under temporary names, to be given their names together
/// ([`Staged::commit`], [`anticipate_stream::outputs::Staged`]): a run stopped or refused
/// while writing its outputs leaves the folder as it was, not some files of the new run
/// beside others of the old (a cold test: `kill` at the third write left a new summary
/// beside old curves). Dropped before the commit, it removes the temporaries.
#[derive(Default)]
pub(crate) struct Staged {
    inner: anticipate_stream::outputs::Staged,
}

impl Staged {
    /// A whole text, written and on the disk under its temporary.
    pub(crate) fn text(&mut self, path: &Path, text: &str) -> Result<()> {
        self.inner
            .text(path, text.as_bytes())
            .map_err(Error::io(path))
    }

    /// The temporary of `path`, made empty and staged: where it goes, the temporary, and
    /// the temporary opened as made (write through it, never by the name). `extension`
    /// (`".png"`, or `""`) ends the temporary's name.
    pub(crate) fn create(
        &mut self,
        path: &Path,
        extension: &str,
    ) -> Result<(PathBuf, PathBuf, std::fs::File)> {
        self.inner.create(path, extension).map_err(Error::io(path))
    }

    /// A temporary made elsewhere, to be named `path`.
    pub(crate) fn adopt(&mut self, partial: PathBuf, path: PathBuf) {
        self.inner.adopt(partial, path);
    }

    /// The names of the files staged.
    pub(crate) fn names(&self) -> Vec<String> {
        self.inner.names()
    }

    /// Names every file, in the order staged; if one cannot be named, those named before
    /// it are put back.
    pub(crate) fn commit(self) -> Result<()> {
        self.inner.commit().map_err(|e| {
            let message = format!("{}; {}", e.error, e.consequence());
            Error::Io {
                source: std::io::Error::new(e.error.kind(), message),
                path: e.path,
            }
        })
    }
}

/// Checks, before a run, that each of `names` can be written in `dir` as the writers here
/// write it: its links lead somewhere (not round a loop), it is no folder, and its
/// temporaries (`.<name>.partial-<pid>…`, `.<name>.tmp-<pid>`) can be made beside where it
/// leads (made and removed here). A cold test found a link loop, a folder named
/// `per_seed.csv`, a link into a read-only file system and a path too long for the
/// figures' temporaries each refused only after the run, with some outputs replaced.
pub fn check_outputs(dir: &Path, names: &[String]) -> Result<()> {
    for name in names {
        let path = dir.join(name);
        let target = anticipate_stream::session::output_target(&path).map_err(Error::io(&path))?;
        let extension = target
            .extension()
            .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
        let partial = anticipate_stream::session::temporary_of(&target, "partial", &extension);
        let tmp = anticipate_stream::session::temporary_of(&target, "tmp", "");
        for probe in [&partial, &tmp] {
            anticipate_stream::outputs::create_temporary(probe).map_err(Error::io(&path))?;
            let _ = std::fs::remove_file(probe);
        }
    }
    Ok(())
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

    /// A whole text replaces the file before it only once written, through a link to where
    /// it leads; a folder under its name is refused, and so is a device or a pipe, which
    /// the rename would replace.
    #[test]
    fn a_whole_text_replaces_the_file_only_when_written() {
        fn write_whole(path: &Path, text: &str) -> Result<()> {
            let mut staged = Staged::default();
            staged.text(path, text)?;
            staged.commit()
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        std::fs::write(&path, "before\n").unwrap();
        write_whole(&path, "after\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "after\n");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["summary.json"], "no temporary is left");
        #[cfg(unix)]
        {
            let link = dir.path().join("link.json");
            std::os::unix::fs::symlink(&path, &link).unwrap();
            write_whole(&link, "through\n").unwrap();
            assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
            assert_eq!(std::fs::read_to_string(&path).unwrap(), "through\n");
        }
        std::fs::create_dir(dir.path().join("folder.json")).unwrap();
        let e = write_whole(&dir.path().join("folder.json"), "x").unwrap_err();
        assert!(e.to_string().contains("it is a folder"), "{e}");
        #[cfg(unix)]
        {
            // A pipe stands for any file that is not a regular one (a link to /dev/null had
            // made /dev/null a regular file).
            let fifo = dir.path().join("fifo.json");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                for e in [
                    write_whole(&fifo, "x").unwrap_err(),
                    Staged::default().create(&fifo, "").unwrap_err(),
                    CsvFile::create(&fifo, &[]).err().unwrap(),
                ] {
                    assert!(e.to_string().contains("is not a regular file"), "{e}");
                }
                let link = dir.path().join("to-fifo.csv");
                std::os::unix::fs::symlink(&fifo, &link).unwrap();
                let e = Staged::default().create(&link, "").unwrap_err();
                assert!(e.to_string().contains("is not a regular file"), "{e}");
            }
        }
        let mut staged = Staged::default();
        let (whole, partial, _) = staged.create(&dir.path().join("map.png"), ".png").unwrap();
        assert_eq!(whole, dir.path().join("map.png"));
        let partial = partial.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            partial.starts_with(".map.png.partial-") && partial.ends_with(".png"),
            "{partial}"
        );
    }

    /// Staged files are named together: until the commit the folder is as it was, and a
    /// stage dropped uncommitted (an error on the way) leaves no temporary.
    #[test]
    fn staged_files_are_named_together() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (
            dir.path().join("summary.json"),
            dir.path().join("per_seed.csv"),
        );
        std::fs::write(&a, "old a").unwrap();
        std::fs::write(&b, "old b").unwrap();
        let mut staged = Staged::default();
        staged.text(&a, "new a").unwrap();
        let mut csv = CsvFile::create(&b, &["x".to_string()]).unwrap();
        csv.field(1).unwrap();
        csv.end_record().unwrap();
        csv.stage(&mut staged).unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "old b");
        drop(staged);
        let names = |d: &Path| {
            let mut n: Vec<String> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            n.sort();
            n
        };
        assert_eq!(names(dir.path()), ["per_seed.csv", "summary.json"]);
        let mut staged = Staged::default();
        staged.text(&a, "new a").unwrap();
        staged.text(&b, "new b").unwrap();
        staged.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
        assert_eq!(names(dir.path()), ["per_seed.csv", "summary.json"]);
    }

    /// What cannot be written is found before the run, and the check leaves nothing.
    #[test]
    fn outputs_that_cannot_be_written_are_found_first() {
        let dir = tempfile::tempdir().unwrap();
        let names = ["summary.json".to_string(), "map.png".to_string()];
        check_outputs(dir.path(), &names).unwrap();
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "nothing left"
        );
        std::fs::create_dir(dir.path().join("map.png")).unwrap();
        let e = check_outputs(dir.path(), &names).unwrap_err();
        assert!(e.to_string().contains("it is a folder"), "{e}");
        std::fs::remove_dir(dir.path().join("map.png")).unwrap();
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink("summary.json", dir.path().join("summary.json")).unwrap();
            let e = check_outputs(dir.path(), &names).unwrap_err();
            assert!(e.to_string().contains("summary.json"), "{e}");
        }
    }
}
