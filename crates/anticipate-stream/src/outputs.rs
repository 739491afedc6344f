//! Output files written whole: where their temporaries go, the locks beside them, and
//! the renames that give a set of files their names together ([`Staged`]).
//!
//! Every output is written under a temporary name beside it (`.<name>.partial-<pid>…` or
//! `.<name>.tmp-<pid>`, made afresh, never through a link planted there), put on the disk,
//! and renamed over its name once whole; the temporaries of killed runs are removed by the
//! next ([`remove_stale_partials`]).

use std::io::Write;
use std::path::{Path, PathBuf};

/// The folder of `path`, `.` for a bare name.
pub(crate) fn folder(path: &Path) -> &Path {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The file a path names once its symbolic links are followed (each relative to the
/// link's folder), whether or not that file exists yet: where a save must write. Renaming
/// over the link itself replaced the link with a file and left its target as it was (a
/// cold test). At most 40 links, as the kernel follows: more is a loop (`ELOOP`), which
/// renaming over would destroy.
pub fn through_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..=40 {
        let is_link = std::fs::symlink_metadata(&p).is_ok_and(|m| m.file_type().is_symlink());
        let Some(target) = is_link.then(|| std::fs::read_link(&p).ok()).flatten() else {
            return Ok(p);
        };
        p = if target.is_absolute() {
            target
        } else {
            folder(&p).join(target)
        };
    }
    Err(std::io::Error::other(
        "too many levels of symbolic links (a loop?)",
    ))
}

/// Takes the advisory lock (`flock` on Unix) of the file `lock`, made if need be and left
/// in place: the open file holds it until dropped, or until the process ends however it
/// ends. `Ok(None)` when another process holds it. The lock of a state
/// ([`StateLock::take`](crate::session::StateLock::take)), of an output folder and of a
/// simulated log.
///
/// A lock that is a link, a pipe or anything but a regular file is refused: a pipe there
/// made every run wait forever on opening it, and a link was followed to make its target
/// (a cold test).
pub fn try_lock_file(lock: &Path) -> std::io::Result<Option<std::fs::File>> {
    if let Ok(m) = std::fs::symlink_metadata(lock) {
        if !m.is_file() {
            return Err(std::io::Error::other(format!(
                "{} is not a regular file (a link, a pipe or a folder where the lock goes)",
                lock.display()
            )));
        }
    }
    let mut options = std::fs::OpenOptions::new();
    options.create(true).truncate(false).write(true);
    #[cfg(unix)]
    {
        // Neither follow a link nor wait for a pipe's other end, should one replace the
        // file after the check above.
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    let file = match options.open(lock) {
        // Another user's lock, left by an earlier run: read is enough to lock it (a cold
        // test: refused, as if the folder could not take the state).
        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied && lock.is_file() => {
            options.create(false).write(false).read(true).open(lock)?
        }
        other => other?,
    };
    match file.try_lock() {
        Ok(()) => Ok(Some(file)),
        Err(std::fs::TryLockError::WouldBlock) => Ok(None),
        Err(std::fs::TryLockError::Error(e)) => Err(e),
    }
}

/// `path` opened to read, refused if it is a link (or, on Unix, a pipe, which is not waited
/// for).
fn open_no_follow(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    options.open(path)
}

/// Where an output written through a temporary and a rename goes: the file `path`'s links
/// lead to, which must be a regular file or nothing yet. A folder is refused, and so is a
/// device, a pipe or a socket: the rename would replace it (a cold test's link to
/// `/dev/null` made /dev/null a regular file, which then fed every reader of it a log).
pub fn output_target(path: &Path) -> std::io::Result<PathBuf> {
    let target = through_links(path)?;
    if let Ok(m) = std::fs::metadata(&target) {
        if m.is_dir() {
            return Err(std::io::Error::other("it is a folder"));
        }
        if !m.is_file() {
            return Err(std::io::Error::other(format!(
                "{} is not a regular file (a device, a pipe or a socket): an output is written whole through a temporary renamed over it, which would replace it",
                target.display()
            )));
        }
    }
    Ok(target)
}

/// The name of the lock beside a file named `name`: `.<name>.lock`, the name cut and
/// hashed past 255 bytes as [`temporary_prefix`] does.
pub fn lock_name(name: &str) -> String {
    let prefix = temporary_prefix(name, "lock", "");
    prefix.trim_end_matches('-').to_string()
}

/// The longest file name most file systems take (ext4, XFS, APFS, NTFS: 255 bytes).
const NAME_MAX: usize = 255;

/// Where `path` is written until it is whole: `.<name>.<marker>-<pid><extension>` beside it
/// (`marker` is `partial` or `tmp`; `extension` is `""` or the file's own, such as `".png"`,
/// for writers that choose the format by it). A name too long for that within 255 bytes is
/// cut at a character boundary and ends in `~` and a hash of the whole name
/// ([`temporary_prefix`]): a cold test's `simulate --out` of a 240-byte name was refused
/// ("File name too long") though the name itself was allowed.
pub fn temporary_of(path: &Path, marker: &str, extension: &str) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let prefix = temporary_prefix(&name, marker, extension);
    path.with_file_name(format!("{prefix}{}{extension}", std::process::id()))
}

/// `.<name>.<marker>-`, the start of every temporary of a file named `name`, what
/// [`remove_stale_partials`] and [`remove_stale_temporaries`] look for. Room is kept for
/// the largest pid (10 digits) and `extension`; past 255 bytes the name is cut and marked
/// with a hash of all of it (FNV-1a, 64 bits: the same on every run and platform).
pub fn temporary_prefix(name: &str, marker: &str, extension: &str) -> String {
    let fixed = 1 + 1 + marker.len() + 1 + 10 + extension.len();
    if name.len() + fixed <= NAME_MAX {
        return format!(".{name}.{marker}-");
    }
    let hash = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    let mut keep = NAME_MAX.saturating_sub(fixed + 17);
    while !name.is_char_boundary(keep) {
        keep -= 1;
    }
    format!(".{}~{hash:016x}.{marker}-", &name[..keep])
}

/// Writes `bytes` to `path` through a temporary file in the same folder, `.<name>.tmp-<pid>`
/// ([`temporary_of`]; the folder of the file its links lead to, which is the file written; refused unless a
/// regular file or nothing, [`output_target`]).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let path = &output_target(path)?;
    let dir = folder(path);
    let tmp = temporary_of(path, "tmp", "");
    let result = (|| {
        let mut f = create_temporary(&tmp)?;
        f.write_all(bytes)?;
        keep_mode(path, &f)?;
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

/// Gives `new` (the temporary that will replace `path`) the permissions of the regular file
/// at `path`, if there is one: a rename carries over no mode, so a private state file had
/// become world-readable, a read-only one writable (a cold test). Its group too (and its
/// owner, for a process that may give files away), where that is allowed: a state shared
/// through a group had left it on a save (a cold test).
fn keep_mode(path: &Path, new: &std::fs::File) -> std::io::Result<()> {
    let Some(old) = std::fs::metadata(path).ok().filter(|m| m.is_file()) else {
        return Ok(());
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let ours = new.metadata()?;
        if (ours.uid(), ours.gid()) != (old.uid(), old.gid()) {
            // Not ours to give: keep what the system allows, and the mode below.
            let _ = std::os::unix::fs::fchown(new, Some(old.uid()), Some(old.gid()))
                .or_else(|_| std::os::unix::fs::fchown(new, None, Some(old.gid())));
        }
    }
    new.set_permissions(old.permissions())
}

/// Removes the temporaries `.<name>.tmp-<pid>` that processes no longer running (killed
/// while saving) left beside `path`; returns how many.
pub fn remove_stale_temporaries(path: &Path) -> usize {
    remove_stale(path, "tmp")
}

/// Removes the files `.<name>.partial-<pid>` (or `.<name>.partial-<pid>.<extension>`) that
/// processes no longer running (killed while writing an output) left beside `path`; returns
/// how many.
pub fn remove_stale_partials(path: &Path) -> usize {
    remove_stale(path, "partial")
}

/// The prefixes of the temporaries of `path` (a file, its links followed) that carry
/// `marker`, and `path`'s folder.
fn temporary_prefixes(path: &Path, marker: &str) -> Option<(Vec<String>, PathBuf)> {
    let path = through_links(path).ok()?;
    let name = path.file_name()?.to_string_lossy().into_owned();
    // A partial output may keep its extension, which changes where a long name is cut.
    let extension = path
        .extension()
        .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    let mut prefixes = vec![temporary_prefix(&name, marker, "")];
    if marker == "partial" {
        prefixes.push(temporary_prefix(&name, marker, &extension));
    }
    Some((prefixes, folder(&path).to_path_buf()))
}

/// The pid in `file`, a name of a temporary with one of `prefixes` and `marker`.
fn temporary_pid(file: &str, prefixes: &[String], marker: &str) -> Option<u32> {
    prefixes
        .iter()
        .find_map(|p| file.strip_prefix(p.as_str()))
        // A partial output keeps its extension after the pid (`.map.png.partial-7.png`).
        .map(|p| match p.split_once('.') {
            Some((pid, _)) if marker == "partial" => pid,
            _ => p,
        })
        .and_then(|p| p.parse::<u32>().ok())
}

/// Whether `candidate` is named as a temporary of `path` (`.<name>.tmp-<pid>` for the
/// `tmp` marker) in `path`'s folder: a file that cleaning after killed runs would remove
/// (a cold test: a trace, or the input, named so was removed by the run's own save).
pub fn named_as_temporary_of(candidate: &Path, path: &Path, marker: &str) -> bool {
    let Some((prefixes, dir)) = temporary_prefixes(path, marker) else {
        return false;
    };
    let in_dir = std::fs::canonicalize(folder(candidate))
        .ok()
        .zip(std::fs::canonicalize(&dir).ok())
        .is_some_and(|(a, b)| a == b);
    let name = candidate.file_name().and_then(|n| n.to_str());
    in_dir && name.is_some_and(|n| temporary_pid(n, &prefixes, marker).is_some())
}

fn remove_stale(path: &Path, marker: &str) -> usize {
    let Some((prefixes, dir)) = temporary_prefixes(path, marker) else {
        return 0;
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(pid) = file
            .to_str()
            .and_then(|f| temporary_pid(f, &prefixes, marker))
        else {
            continue;
        };
        if pid != std::process::id()
            && !process_alive(pid)
            && std::fs::remove_file(entry.path()).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

#[cfg(unix)]
fn process_alive(pid: u32) -> bool {
    let Ok(pid) = i32::try_from(pid) else {
        return false;
    };
    // kill(pid, 0) sends nothing: it only asks whether the process exists (POSIX kill(2));
    // EPERM means it exists but belongs to someone else.
    // SAFETY: no memory is involved; any pid value is valid to ask about.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

#[cfg(not(unix))]
fn process_alive(_pid: u32) -> bool {
    // Without a portable way to ask, never remove another process's file.
    true
}

/// Makes the temporary `tmp` (a name of [`temporary_of`], which carries this process's id)
/// afresh: whatever is there is removed first (a link is removed, not followed), and the
/// file is created only if nothing is there then (`O_EXCL`). A link planted under the name
/// had been written through, to a file outside the folder (a cold test).
pub fn create_temporary(tmp: &Path) -> std::io::Result<std::fs::File> {
    if std::fs::symlink_metadata(tmp).is_ok() {
        std::fs::remove_file(tmp)?;
    }
    std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .open(tmp)
}

/// The partial output of `path`: where it goes (the file its links lead to,
/// [`output_target`]), its temporary `.<name>.partial-<pid><extension>` beside that, and
/// the temporary made afresh ([`create_temporary`]), once the partials that killed runs
/// left are removed. [`Staged::create`] stages it; a writer that names its file itself
/// renames it.
pub fn create_partial(
    path: &Path,
    extension: &str,
) -> std::io::Result<(PathBuf, PathBuf, std::fs::File)> {
    let target = output_target(path)?;
    let partial = temporary_of(&target, "partial", extension);
    remove_stale_partials(&target);
    let file = create_temporary(&partial)?;
    Ok((target, partial, file))
}

/// Refuses a file name longer than most file systems take (255 bytes), before a run: the
/// run would otherwise end on "File name too long" with nothing saved.
pub fn check_name_length(path: &Path) -> std::io::Result<()> {
    let length = path.file_name().map_or(0, |n| n.as_encoded_bytes().len());
    if length > NAME_MAX {
        return Err(std::io::Error::other(format!(
            "its name is {length} bytes, over the {NAME_MAX}-byte limit of a file name"
        )));
    }
    Ok(())
}

/// Files written whole under temporary names, to be given their names together
/// ([`Staged::commit`]): a run stopped or refused while writing its outputs leaves the
/// files of before, not some of each run. Dropped before the commit, it removes the
/// temporaries.
#[derive(Debug, Default)]
pub struct Staged {
    pending: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    /// Nothing staged yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes the temporary of `path` (the file its links lead to, [`output_target`]; with
    /// `extension` kept at its end) and stages it: returns where the file goes, its
    /// temporary, and the temporary opened for writing, as made ([`create_temporary`]):
    /// write through that, never by the name.
    pub fn create(
        &mut self,
        path: &Path,
        extension: &str,
    ) -> std::io::Result<(PathBuf, PathBuf, std::fs::File)> {
        let (target, partial, file) = create_partial(path, extension)?;
        self.pending.push((partial.clone(), target.clone()));
        Ok((target, partial, file))
    }

    /// A whole text, written and on the disk under its temporary.
    pub fn text(&mut self, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
        let (_, _, mut f) = self.create(path, "")?;
        f.write_all(bytes)?;
        f.sync_all()
    }

    /// Stages a temporary made elsewhere (with [`create_temporary`]), to be named `path`.
    pub fn adopt(&mut self, partial: PathBuf, path: PathBuf) {
        self.pending.push((partial, path));
    }

    /// Puts a staged temporary on the disk, once written (by whatever wrote it).
    pub fn sync(&self, partial: &Path) -> std::io::Result<()> {
        let file = std::fs::File::open(partial)?;
        if !file.metadata()?.is_file() {
            return Err(std::io::Error::other(format!(
                "{} is not a regular file",
                partial.display()
            )));
        }
        file.sync_all()
    }

    /// The names of the files staged, as [`Staged::commit`] will name them.
    pub fn names(&self) -> Vec<String> {
        let name = |path: &PathBuf| path.file_name().map(|n| n.to_string_lossy().into_owned());
        self.pending
            .iter()
            .filter_map(|(_, path)| name(path))
            .collect()
    }

    /// Names every file, in the order staged. Each file of before is kept (a hard link, or
    /// a copy, `.<name>.old-<pid>`) until all are named: if one rename fails (a cold test:
    /// a file that cannot be replaced, `chattr +i`), those already made are undone, and
    /// the folder holds the files of before. A file of before of which no copy can be kept
    /// is not replaced: the commit stops there and undoes the rest. Copies that could not
    /// be put back stay, and the error names them.
    pub fn commit(mut self) -> Result<(), CommitError> {
        let mut kept: Vec<Before> = Vec::new();
        let mut done = 0;
        let mut failed = None;
        for (partial, path) in &self.pending {
            // Only a regular file made by this run is named: a link swapped in under the
            // temporary's name would have become the output (a cold test).
            if !std::fs::symlink_metadata(partial).is_ok_and(|m| m.is_file()) {
                let error = std::io::Error::other(format!(
                    "its temporary {} is no longer a regular file",
                    partial.display()
                ));
                failed = Some((path.clone(), error));
                break;
            }
            let before = if std::fs::symlink_metadata(path).is_ok() {
                let old = temporary_of(path, "old", "");
                match keep_copy(path, &old) {
                    Ok(()) => Before::Kept(old),
                    Err(error) => {
                        // Never replaced without a copy to go back to (a cold test: a link
                        // refused, then a later rename, had lost the file).
                        let error = std::io::Error::new(
                            error.kind(),
                            format!("no copy of it could be kept to go back to: {error}"),
                        );
                        failed = Some((path.clone(), error));
                        break;
                    }
                }
            } else {
                Before::Nothing
            };
            kept.push(before);
            // Through the temporary itself, never a link (checked above; opened without
            // following one).
            let mode = open_no_follow(partial).and_then(|f| keep_mode(path, &f));
            if let Err(error) = mode.and_then(|()| std::fs::rename(partial, path)) {
                failed = Some((path.clone(), error));
                break;
            }
            done += 1;
        }
        let mut restored = true;
        let mut left = Vec::new();
        if failed.is_some() {
            for ((_, path), before) in self.pending[..done].iter().zip(&kept).rev() {
                match before {
                    Before::Kept(old) => {
                        if std::fs::rename(old, path).is_err() {
                            restored = false;
                            left.push(old.clone());
                        }
                    }
                    Before::Nothing => restored &= std::fs::remove_file(path).is_ok(),
                }
            }
        }
        for before in &kept {
            if let Before::Kept(old) = before {
                if !left.contains(old) {
                    let _ = std::fs::remove_file(old);
                }
            }
        }
        // The renames themselves must reach the disk too.
        let mut folders: Vec<&Path> = self.pending.iter().map(|(_, p)| folder(p)).collect();
        folders.dedup();
        for f in folders {
            if let Ok(d) = std::fs::File::open(f) {
                let _ = d.sync_all();
            }
        }
        match failed {
            None => {
                self.pending.clear();
                Ok(())
            }
            Some((path, error)) => {
                // The temporaries not named are removed when `self` is dropped.
                self.pending.drain(..done);
                Err(CommitError {
                    path,
                    error,
                    restored,
                    left,
                })
            }
        }
    }
}

/// What a commit knows of the file a rename replaces.
enum Before {
    /// None was there.
    Nothing,
    /// One was, kept as this copy until every file is named.
    Kept(PathBuf),
}

/// Keeps the file `path` as `old` until a commit is done: a hard link (no copying), or,
/// where the file system or its rules refuse one (vfat; `fs.protected_hardlinks` for a
/// file of another user), a copy, made afresh.
fn keep_copy(path: &Path, old: &Path) -> std::io::Result<()> {
    create_free(old)?;
    if std::fs::hard_link(path, old).is_ok() {
        return Ok(());
    }
    let copied = (|| {
        let mut from = std::fs::File::open(path)?;
        let mut to = create_temporary(old)?;
        std::io::copy(&mut from, &mut to)?;
        to.sync_all()
    })();
    if copied.is_err() {
        let _ = std::fs::remove_file(old);
    }
    copied
}

/// Makes room for a file at `path`, a name of this process ([`temporary_of`]): removes
/// whatever is there. A folder planted there is an error.
fn create_free(path: &Path) -> std::io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(_) => std::fs::remove_file(path),
        Err(_) => Ok(()),
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (partial, _) in &self.pending {
            let _ = std::fs::remove_file(partial);
        }
    }
}

/// A file of a [`Staged`] set that could not be named.
#[derive(Debug)]
pub struct CommitError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    pub error: std::io::Error,
    /// Whether the files named before it were put back as they were.
    pub restored: bool,
    /// The copies of files of before that could not be put back, where they are.
    pub left: Vec<PathBuf>,
}

impl CommitError {
    /// What the folder holds after it.
    pub fn consequence(&self) -> String {
        if self.restored {
            return "nothing was replaced: every file of before is as it was".into();
        }
        let mut s = String::from(
            "some files of before could not be put back: the folder holds files of both runs",
        );
        if !self.left.is_empty() {
            let left: Vec<String> = self.left.iter().map(|p| p.display().to_string()).collect();
            s.push_str(&format!(
                " (the files of before are kept as {})",
                left.join(", ")
            ));
        }
        s
    }
}

impl std::fmt::Display for CommitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (path, error) = (self.path.display(), &self.error);
        write!(f, "{path}: {error}; {}", self.consequence())
    }
}

impl std::error::Error for CommitError {}

#[cfg(test)]
mod tests {
    use super::*;

    fn names_in(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    /// A file replaced keeps its mode, whether written alone or staged with others (a cold
    /// test: a private state file became world-readable, a read-only one writable); a new
    /// file has the default mode.
    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_mode() {
        use std::os::unix::fs::PermissionsExt;
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let dir = tempfile::tempdir().unwrap();
        let [state, figure, new] = ["s.json", "f.png", "n.csv"].map(|n| dir.path().join(n));
        for (path, m) in [(&state, 0o600), (&figure, 0o444)] {
            std::fs::write(path, "old").unwrap();
            std::fs::set_permissions(path, std::fs::Permissions::from_mode(m)).unwrap();
        }
        write_atomically(&state, b"new").unwrap();
        assert_eq!(
            (std::fs::read_to_string(&state).unwrap(), mode(&state)),
            ("new".into(), 0o600)
        );
        let mut staged = Staged::new();
        staged.text(&figure, b"new").unwrap();
        staged.text(&new, b"new").unwrap();
        staged.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&figure).unwrap(), "new");
        assert_eq!(mode(&figure), 0o444);
        let fresh = std::fs::File::create(dir.path().join("fresh")).unwrap();
        assert_eq!(
            mode(&new),
            fresh.metadata().unwrap().permissions().mode() & 0o777
        );
    }

    /// A rename that fails half-way through a commit puts back the files already named:
    /// the folder holds the files of before, no temporary and no kept copy.
    #[test]
    fn a_commit_that_fails_half_way_puts_the_files_of_before_back() {
        let dir = tempfile::tempdir().unwrap();
        let [a, b, c] = ["a.txt", "b.txt", "c.txt"].map(|n| dir.path().join(n));
        std::fs::write(&a, "old a").unwrap();
        std::fs::write(&b, "old b").unwrap();
        let mut staged = Staged::new();
        for (path, text) in [(&a, "new a"), (&b, "new b"), (&c, "new c")] {
            staged.text(path, text.as_bytes()).unwrap();
        }
        assert_eq!(staged.names(), ["a.txt", "b.txt", "c.txt"]);
        // b.txt becomes a folder that is not empty: a file cannot be renamed over it.
        std::fs::remove_file(&b).unwrap();
        std::fs::create_dir(&b).unwrap();
        std::fs::write(b.join("inside"), "x").unwrap();
        let e = staged.commit().unwrap_err();
        assert_eq!(e.path, b);
        assert!(e.restored, "{e}");
        assert!(e.to_string().contains("nothing was replaced"), "{e}");
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert!(
            !c.exists(),
            "c.txt did not exist before, and still does not"
        );
        assert_eq!(names_in(dir.path()), ["a.txt", "b.txt"]);
        // Without a failure, all are named, and nothing else is left.
        std::fs::remove_dir_all(&b).unwrap();
        let mut staged = Staged::new();
        for (path, text) in [(&a, "new a"), (&b, "new b")] {
            staged.text(path, text.as_bytes()).unwrap();
        }
        staged.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
        assert_eq!(names_in(dir.path()), ["a.txt", "b.txt"]);
        // Dropped uncommitted: the temporaries go, the files stay.
        let mut staged = Staged::new();
        staged.text(&a, b"newer a").unwrap();
        drop(staged);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
        assert_eq!(names_in(dir.path()), ["a.txt", "b.txt"]);
    }

    /// A file of before of which no copy can be kept (here a folder holds the copy's name)
    /// is not replaced: the commit stops before it, and says so.
    #[test]
    fn a_file_of_before_without_a_copy_is_never_removed() {
        let dir = tempfile::tempdir().unwrap();
        let [a, b] = ["a.txt", "b.txt"].map(|n| dir.path().join(n));
        std::fs::write(&a, "old a").unwrap();
        let blocked = temporary_of(&a, "old", "");
        std::fs::create_dir(&blocked).unwrap();
        std::fs::write(blocked.join("inside"), "x").unwrap();
        let mut staged = Staged::new();
        staged.text(&b, b"new b").unwrap();
        staged.text(&a, b"new a").unwrap();
        let e = staged.commit().unwrap_err();
        assert_eq!(e.path, a);
        assert!(e.restored);
        assert!(e.to_string().contains("no copy of it could be kept"), "{e}");
        assert!(e.to_string().contains("nothing was replaced"), "{e}");
        assert_eq!(
            std::fs::read_to_string(&a).unwrap(),
            "old a",
            "not replaced"
        );
        assert!(!b.exists(), "b.txt, named before a.txt failed, is undone");
    }

    /// A link swapped in for a staged temporary is not named: the commit refuses it.
    #[cfg(unix)]
    #[test]
    fn a_temporary_swapped_for_a_link_is_not_named() {
        let dir = tempfile::tempdir().unwrap();
        let (a, victim) = (dir.path().join("a.png"), dir.path().join("victim"));
        std::fs::write(&a, "old a").unwrap();
        std::fs::write(&victim, "kept").unwrap();
        let mut staged = Staged::new();
        staged.text(&a, b"new a").unwrap();
        let partial = temporary_of(&a, "partial", "");
        std::fs::remove_file(&partial).unwrap();
        std::os::unix::fs::symlink(&victim, &partial).unwrap();
        let e = staged.commit().unwrap_err();
        assert!(e.to_string().contains("no longer a regular file"), "{e}");
        assert!(std::fs::symlink_metadata(&a).unwrap().is_file());
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "kept");
    }

    /// A link planted under a temporary's name is removed, not written through.
    #[cfg(unix)]
    #[test]
    fn a_link_planted_at_a_temporary_is_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "kept").unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir(&out).unwrap();
        let path = out.join("study.csv");
        std::os::unix::fs::symlink(&victim, temporary_of(&path, "partial", "")).unwrap();
        let mut staged = Staged::new();
        staged.text(&path, b"rows").unwrap();
        staged.commit().unwrap();
        write_atomically(&out.join("s.json"), b"{}").unwrap();
        let s_json = out.join("s.json");
        std::os::unix::fs::symlink(&victim, temporary_of(&s_json, "tmp", "")).unwrap();
        write_atomically(&s_json, b"{1}").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "kept");
        assert!(std::fs::symlink_metadata(&path).unwrap().is_file());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "rows");
        assert_eq!(std::fs::read_to_string(&s_json).unwrap(), "{1}");
        assert_eq!(names_in(&out), ["s.json", "study.csv"]);
    }

    /// A lock that is a pipe or a link is refused at once (a pipe had made every run wait
    /// forever), and a name too long is named.
    #[cfg(unix)]
    #[test]
    fn locks_that_are_not_files_are_refused_and_long_names_named() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join(".a.lock");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = try_lock_file(&fifo).unwrap_err();
            assert!(e.to_string().contains("is not a regular file"), "{e}");
        }
        let link = dir.path().join(".b.lock");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &link).unwrap();
        let e = try_lock_file(&link).unwrap_err();
        assert!(e.to_string().contains("is not a regular file"), "{e}");
        assert!(!dir.path().join("nowhere").exists());
        let lock = dir.path().join(".c.lock");
        assert!(try_lock_file(&lock).unwrap().is_some());
        assert!(check_name_length(&dir.path().join("x".repeat(255))).is_ok());
        let e = check_name_length(&dir.path().join("x".repeat(256))).unwrap_err();
        assert!(
            e.to_string().contains("256 bytes, over the 255-byte limit"),
            "{e}"
        );
    }
}
