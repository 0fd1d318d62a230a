//! Writing output files so that nothing half-written ever stands under a final name.
//!
//! Every file pitchroll writes — CSV, PNG, JSON and `.rrd` — goes through one [`AtomicFile`]:
//! the data is written to `NAME.partial` beside the target, created new (never through an
//! existing file or symlink) and locked while it is written (a second process asked for the
//! same output at the same time is refused, never left writing into a file the first removed),
//! synced, and renamed onto `NAME` only when complete. A writer
//! dropped before [`AtomicFile::commit`] removes its temporary file; every temporary file of
//! the process is also known to [`remove_temporaries`], which a second Ctrl-C calls before the
//! process exits.
//!
//! ```
//! use std::io::Write;
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("hello.txt");
//! let mut file = pitchroll::AtomicFile::create(&path)?;
//! writeln!(file, "hello")?;
//! assert!(!path.exists()); // not yet: it is still `hello.txt.partial`
//! file.commit()?;
//! assert_eq!(std::fs::read_to_string(&path)?, "hello\n");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::work::{Completeness, Table};
use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// An output file that cannot be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}", path.display())]
pub struct OutputError {
    /// The file asked for.
    pub path: PathBuf,
    /// Why not.
    #[source]
    pub source: io::Error,
}

impl OutputError {
    pub(crate) fn new(path: &Path, source: io::Error) -> Self {
        Self {
            path: path.to_owned(),
            source,
        }
    }
}

/// The temporary files of this process that are not yet committed.
static TEMPORARIES: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

fn temporaries() -> std::sync::MutexGuard<'static, BTreeSet<PathBuf>> {
    TEMPORARIES
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Removes every temporary file this process has open (for a second Ctrl-C, just before the
/// process exits without finishing its outputs). Returns how many were removed.
pub fn remove_temporaries() -> usize {
    let mut open = temporaries();
    let removed = open
        .iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count();
    open.clear();
    removed
}

/// The temporary name of an output while it is written: `NAME.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// Checks that `path` names a file that can be replaced: not empty, with a file name, and not
/// an existing directory, pipe, device or other non-regular file (renaming a file into place
/// would replace it with a plain file: `/dev/null`, say). A symlink to a regular file is fine:
/// the rename replaces the link, never what it points to.
pub fn ensure_regular_file(path: &Path) -> io::Result<()> {
    if path.as_os_str().is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path is empty",
        ));
    }
    if path.file_name().is_none() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path does not name a file",
        ));
    }
    match std::fs::metadata(path) {
        Ok(meta) if !meta.is_file() => Err(io::Error::other(
            "it exists and is not a regular file (outputs are written to a temporary file and \
             renamed into place)",
        )),
        _ => Ok(()),
    }
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// Checks, before any work, that `path` can be written: it names a replaceable file, its
/// folder exists or can be made, and a file can be created there. Makes the folder; leaves
/// no file behind.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    let err = |e| OutputError::new(path, e);
    ensure_regular_file(path).map_err(err)?;
    std::fs::create_dir_all(parent_of(path)).map_err(err)?;
    let probe = AtomicFile::create(path)?;
    drop(probe);
    Ok(())
}

/// A file written under `NAME.partial` and renamed onto `NAME` by [`AtomicFile::commit`].
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    temp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates `PATH.partial` (and the folder if needed) for writing `path`.
    ///
    /// The temporary file is created new (`O_EXCL`) and holds an exclusive lock (`flock`)
    /// until it is committed or dropped. An existing regular file of that name that nobody
    /// holds locked, left by a run that was killed, is removed first; one another process
    /// holds locked is that process's output being written, and is refused; a symlink or
    /// anything else there is refused, so nothing is ever written through a link this
    /// process did not make.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        let err = |e| OutputError::new(path, e);
        ensure_regular_file(path).map_err(err)?;
        std::fs::create_dir_all(parent_of(path)).map_err(err)?;
        let temp = partial_path(path);
        if temporaries().contains(&temp) {
            return Err(err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                "this file is already being written by this process (two outputs name it)",
            )));
        }
        let file = match create_new(&temp) {
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                let meta = std::fs::symlink_metadata(&temp).map_err(err)?;
                if !meta.file_type().is_file() {
                    return Err(err(io::Error::new(
                        io::ErrorKind::AlreadyExists,
                        format!(
                            "{} exists and is not a regular file; remove it first",
                            temp.display()
                        ),
                    )));
                }
                let stale = OpenOptions::new().read(true).open(&temp).map_err(err)?;
                if let Err(std::fs::TryLockError::WouldBlock) = stale.try_lock() {
                    return Err(err(being_written_elsewhere(&temp)));
                }
                std::fs::remove_file(&temp).map_err(err)?;
                drop(stale);
                create_new(&temp).map_err(err)?
            }
            other => other.map_err(err)?,
        };
        lock_as_created(&file, &temp).map_err(err)?;
        temporaries().insert(temp.clone());
        Ok(Self {
            path: path.to_owned(),
            temp,
            file: Some(BufWriter::new(file)),
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary path written until the commit.
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// Flushes and syncs the data and renames the file onto its final path.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let writer = self.file.take().expect("an uncommitted file is open");
        let file = writer
            .into_inner()
            .map_err(|e| OutputError::new(&self.path, e.into_error()))?;
        file.sync_all()
            .map_err(|e| OutputError::new(&self.path, e))?;
        // Renamed while still open, so still locked: the name is never free of its lock.
        std::fs::rename(&self.temp, &self.path).map_err(|e| OutputError::new(&self.path, e))?;
        drop(file);
        temporaries().remove(&self.temp);
        self.temp = PathBuf::new();
        Ok(())
    }

    /// Gives up on the final name but keeps what was written under the temporary name (for a
    /// file whose writing failed part-way, so that its contents can be salvaged); returns that
    /// name.
    pub fn keep_partial(mut self) -> PathBuf {
        if let Some(mut writer) = self.file.take() {
            let _ = writer.flush();
        }
        temporaries().remove(&self.temp);
        std::mem::take(&mut self.temp)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file
            .as_mut()
            .expect("an uncommitted file is open")
            .write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.file
            .as_mut()
            .expect("an uncommitted file is open")
            .flush()
    }
}

impl Drop for AtomicFile {
    /// An uncommitted file is removed.
    fn drop(&mut self) {
        if self.temp.as_os_str().is_empty() {
            return;
        }
        self.file = None;
        let _ = std::fs::remove_file(&self.temp);
        temporaries().remove(&self.temp);
    }
}

fn create_new(path: &Path) -> io::Result<File> {
    OpenOptions::new().write(true).create_new(true).open(path)
}

fn being_written_elsewhere(temp: &Path) -> io::Error {
    io::Error::new(
        io::ErrorKind::ResourceBusy,
        format!(
            "another process is writing it now ({} is locked); wait for it to end, or write \
             elsewhere",
            temp.display()
        ),
    )
}

/// Locks the just created `file` at `temp` and checks that `temp` still names it: another
/// process that took it for a killed run's leftover between its creation and the lock has
/// either locked it first or removed it, and this process then refuses rather than write into
/// a file that is not, or will not stay, at `temp`.
fn lock_as_created(file: &File, temp: &Path) -> io::Result<()> {
    use std::os::unix::fs::MetadataExt;
    if let Err(std::fs::TryLockError::WouldBlock) = file.try_lock() {
        return Err(being_written_elsewhere(temp));
    }
    let opened = file.metadata()?;
    match std::fs::symlink_metadata(temp) {
        Ok(named) if named.dev() == opened.dev() && named.ino() == opened.ino() => Ok(()),
        _ => Err(being_written_elsewhere(temp)),
    }
}

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(text.as_bytes())
        .map_err(|e| OutputError::new(path, e))?;
    file.commit()
}

/// Writes a table as CSV to `path` atomically.
///
/// An incomplete experiment's file starts with a comment line `# incomplete: 37 of 120
/// points` (read the files with `#` as the comment character, pandas: `comment="#"`).
pub fn write_csv(path: &Path, completeness: Completeness, table: Table) -> Result<(), OutputError> {
    write_annotated_csv(path, &[], completeness, table)
}

/// [`write_csv`] with `notes` first, each as a `# ` comment line (a shard's part says which
/// part of which experiment it is).
pub fn write_annotated_csv(
    path: &Path,
    notes: &[String],
    completeness: Completeness,
    table: Table,
) -> Result<(), OutputError> {
    let mut file = AtomicFile::create(path)?;
    let err = |e| OutputError::new(path, e);
    for note in notes {
        writeln!(file, "# {note}").map_err(err)?;
    }
    if !completeness.is_complete() {
        writeln!(
            file,
            "# incomplete: {} of {} points",
            completeness.present, completeness.planned
        )
        .map_err(err)?;
    }
    {
        let mut writer = csv::Writer::from_writer(&mut file);
        let csv_err = |e: csv::Error| OutputError::new(path, io::Error::other(e));
        writer
            .write_record(table.header.iter().map(|h| h.as_bytes()))
            .map_err(csv_err)?;
        for row in table.rows {
            writer.write_record(&row).map_err(csv_err)?;
        }
        writer.flush().map_err(err)?;
    }
    file.commit()
}

/// The path of a result's table: the main CSV `main` itself (`companion` `None`), or its
/// companion (see [`companion_path`]).
pub fn table_path(main: &Path, companion: Option<&str>) -> PathBuf {
    match companion {
        None => main.to_owned(),
        Some(name) => companion_path(main, name),
    }
}

/// The path of a companion table beside a main CSV: `basin.csv` → `basin.attractors.csv`.
pub fn companion_path(main: &Path, companion: &str) -> PathBuf {
    main.with_extension(format!("{companion}.csv"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_uncommitted_file_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/out.csv");
        let mut file = AtomicFile::create(&path).unwrap();
        file.write_all(b"half").unwrap();
        assert!(partial_path(&path).exists());
        drop(file);
        assert!(!partial_path(&path).exists() && !path.exists());
        check_writable(&path).unwrap();
        assert_eq!(
            std::fs::read_dir(dir.path().join("sub")).unwrap().count(),
            0
        );
    }

    #[test]
    fn a_partial_another_writer_holds_is_refused_and_left_to_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.rrd");
        std::fs::write(partial_path(&path), "another process's output").unwrap();
        let other = File::open(partial_path(&path)).unwrap();
        other.lock().unwrap();
        let err = AtomicFile::create(&path).unwrap_err();
        assert_eq!(err.source.kind(), io::ErrorKind::ResourceBusy, "{err:?}");
        assert!(err
            .source
            .to_string()
            .contains("another process is writing it"));
        assert!(check_writable(&path).is_err());
        assert_eq!(
            std::fs::read_to_string(partial_path(&path)).unwrap(),
            "another process's output"
        );
        drop(other);
        write_text(&path, "mine").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "mine");
    }

    #[test]
    fn a_writer_holds_its_partial_locked_until_it_ends() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.rrd");
        let first = AtomicFile::create(&path).unwrap();
        let probe = File::open(partial_path(&path)).unwrap();
        assert!(matches!(
            probe.try_lock(),
            Err(std::fs::TryLockError::WouldBlock)
        ));
        first.commit().unwrap();
        assert!(path.exists() && !partial_path(&path).exists());
        probe.try_lock().unwrap();
    }

    #[test]
    fn a_stale_partial_is_replaced_but_a_symlink_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.json");
        std::fs::write(partial_path(&path), "left by a killed run").unwrap();
        write_text(&path, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");

        let victim = dir.path().join("victim");
        std::fs::write(&victim, "precious").unwrap();
        std::os::unix::fs::symlink(&victim, partial_path(&path)).unwrap();
        let err = write_text(&path, "evil").unwrap_err();
        assert!(
            format!("{:?}", err.source).contains("not a regular file"),
            "{err:?}"
        );
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    }

    #[test]
    fn two_writers_of_one_path_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("twice.png");
        let first = AtomicFile::create(&path).unwrap();
        assert!(AtomicFile::create(&path).is_err());
        first.commit().unwrap();
        assert!(path.exists());
    }

    #[test]
    fn empty_and_directory_paths_are_refused() {
        assert!(check_writable(Path::new("")).is_err());
        let dir = tempfile::tempdir().unwrap();
        assert!(check_writable(dir.path()).is_err());
    }
}
