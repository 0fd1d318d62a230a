//! Checkpoints: the units of a long experiment kept on disk as they finish, so that a run that
//! is stopped — by Ctrl-C, a kill, a crash, a preempted batch job — continues where it stopped.
//!
//! [`Checkpointed`] wraps a divisible experiment (whole, or one shard of it): it is the same
//! experiment — the same units, the same result — whose finished units are also appended to a
//! checkpoint file (`NAME.checkpoint` beside the outputs), and whose units already in the
//! checkpoint are not run again. The file is a sequence of checksummed records
//! (each its length, its CRC-32 and its bytes): a header ([`CheckpointHeader`]: the experiment's specification, its
//! SHA-256, the pitchroll version, the shard) and batches of `(unit index, unit)` pairs,
//! CBOR-encoded. A thread of its own writes the units finished since the last batch every
//! [`CHECKPOINT_INTERVAL`] and syncs them to disk, so that a kill loses that interval's
//! units and the block in flight at most.
//!
//! Resuming reads the checkpoint back: a checkpoint of another specification, version or shard
//! is refused by name, as is one damaged in the middle; a last record cut short or not all
//! written (the process was killed while appending it) is dropped — its units are run again —
//! and never read as data. A unit does not depend on the other units run with it, so the
//! result of a resumed experiment is, number for number, that of one never stopped, and so are
//! its files.

use super::shard::{Divisible, Shard};
use super::{Experiment, Plan};
use crate::records::{write_record, RecordError, RecordReader};
use crate::work::{Control, Estimate};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{self, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Duration;

/// What the header of every checkpoint says it is.
pub const CHECKPOINT_FORMAT: &str = "pitchroll checkpoint 1";

/// How often the units finished are written and synced to disk.
pub const CHECKPOINT_INTERVAL: Duration = Duration::from_secs(1);

/// Runs per block for an experiment checkpointed (see [`Control::with_blocks`]): units reach
/// the checkpoint as their block finishes, so blocks are kept to about a second or two of this
/// machine's work at the paper's settings (1024 runs of T = 3000 on two cores), a quarter of
/// the default.
pub const CHECKPOINT_BLOCK: usize = 1024;

/// The header of a checkpoint: which experiment (and which shard of it) its units are of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointHeader {
    /// [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// The pitchroll version that wrote it.
    pub version: String,
    /// The experiment's specification, as JSON ([`super::ExperimentSpec::json`]).
    pub spec: String,
    /// Its SHA-256 ([`super::ExperimentSpec::hash`]).
    pub spec_hash: String,
    /// The shard, for a checkpoint of one shard.
    pub shard: Option<Shard>,
    /// The experiment's units, all shards together.
    pub units: usize,
}

impl CheckpointHeader {
    /// The header of a checkpoint of `experiment` (of its shard `shard`, if any).
    pub fn of<E: Divisible>(experiment: &E, shard: Option<Shard>) -> Self {
        let spec = experiment.specification();
        Self {
            format: CHECKPOINT_FORMAT.to_owned(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
            spec: spec.json(),
            spec_hash: spec.hash(),
            shard,
            units: experiment.units(),
        }
    }

    /// How `self`, read from a checkpoint, differs from `wanted` (`None`: it does not).
    fn differs_from(&self, wanted: &CheckpointHeader) -> Option<String> {
        let shard = |s: Option<Shard>| match s {
            Some(s) => format!("shard {s}"),
            None => "the whole experiment".to_owned(),
        };
        if self.version != wanted.version {
            Some(format!(
                "it was written by pitchroll {}, this is pitchroll {}",
                self.version, wanted.version
            ))
        } else if self.spec_hash != wanted.spec_hash {
            Some(format!(
                "its experiment's spec (sha256 {}) is not this one's (sha256 {}): {}",
                short(&self.spec_hash),
                short(&wanted.spec_hash),
                self.spec
            ))
        } else if self.shard != wanted.shard {
            Some(format!(
                "it holds {}, not {}",
                shard(self.shard),
                shard(wanted.shard)
            ))
        } else if self.units != wanted.units {
            Some(format!(
                "it counts {} units, this experiment {}",
                self.units, wanted.units
            ))
        } else {
            None
        }
    }
}

fn short(hash: &str) -> &str {
    &hash[..hash.len().min(12)]
}

/// Why a checkpoint cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The checkpoint cannot be read or written.
    #[error("cannot use the checkpoint {}: {source}", path.display())]
    Io {
        /// The checkpoint.
        path: PathBuf,
        /// Why not.
        source: io::Error,
    },
    /// The file is not a checkpoint, or is damaged before its end.
    #[error("{} is not a usable checkpoint: {why}; remove it to start afresh", path.display())]
    Damaged {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The checkpoint is of another experiment, version or shard.
    #[error("{} is not a checkpoint of this experiment: {why}; remove it, or run the experiment it is of", path.display())]
    Other {
        /// The checkpoint.
        path: PathBuf,
        /// How it differs.
        why: String,
    },
    /// A checkpoint is there and resuming was not asked for.
    #[error("{} exists: the checkpoint of an interrupted run; continue it with --resume, or remove it to start afresh", path.display())]
    Exists {
        /// The checkpoint.
        path: PathBuf,
    },
}

/// What a checkpointed experiment starts from.
#[derive(Debug, Clone, PartialEq)]
pub enum Opening {
    /// No checkpoint was there, and none was to be resumed.
    Fresh,
    /// Resuming was asked for, and no checkpoint was there: the experiment starts afresh.
    NothingToResume,
    /// The checkpoint's units are taken.
    Resumed {
        /// Units taken from the checkpoint.
        units: usize,
        /// Their points.
        points: usize,
        /// The units the experiment (or shard) has in all.
        of: usize,
        /// The torn last record dropped (its units run again), in words.
        torn: Option<String>,
    },
}

impl fmt::Display for Opening {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Opening::Fresh => write!(f, "a new checkpoint"),
            Opening::NothingToResume => {
                write!(f, "no checkpoint to resume: starting afresh")
            }
            Opening::Resumed {
                units,
                points,
                of,
                torn,
            } => {
                write!(
                    f,
                    "resuming: {units} of {of} units ({points} points) done before"
                )?;
                if let Some(torn) = torn {
                    write!(f, "; its last record was torn ({torn}) and is run again")?;
                }
                Ok(())
            }
        }
    }
}

/// An experiment (or one shard of it) whose finished units are kept in a checkpoint and whose
/// units already kept are not run again (see the module documentation). It runs once.
pub struct Checkpointed<'a, E: Divisible> {
    experiment: &'a E,
    path: PathBuf,
    /// The units this process is to have: all of them, or its shard's.
    scope: Scope,
    /// Units read from the checkpoint, until they are handed on.
    resumed: Mutex<BTreeMap<usize, E::Unit>>,
    opening: Opening,
    journal: Journal,
}

impl<'a, E: Divisible> Checkpointed<'a, E> {
    /// `experiment` (its shard `shard`, if any) checkpointed at `path`. With `resume`, the units
    /// the checkpoint there holds are taken (none there: the experiment starts afresh);
    /// without, a checkpoint there is refused. Nothing is written until the first units finish.
    pub fn open(
        experiment: &'a E,
        shard: Option<Shard>,
        path: &Path,
        resume: bool,
    ) -> Result<Self, CheckpointError> {
        let header = CheckpointHeader::of(experiment, shard);
        let scope = match shard {
            Some(shard) => Scope::Shard(shard.units(experiment.units())),
            None => Scope::Whole(experiment.units()),
        };
        let io_error = |source| CheckpointError::Io {
            path: path.to_owned(),
            source,
        };
        let exists = match std::fs::symlink_metadata(path) {
            Ok(meta) if meta.file_type().is_file() => true,
            Ok(_) => {
                return Err(CheckpointError::Damaged {
                    path: path.to_owned(),
                    why: "it is not a regular file".into(),
                })
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => false,
            Err(e) => return Err(io_error(e)),
        };
        if exists && !resume {
            return Err(CheckpointError::Exists {
                path: path.to_owned(),
            });
        }
        let mut header_bytes = Vec::new();
        ciborium::into_writer(&header, &mut header_bytes).expect("a header serializes");
        let (resumed, opening, file) = if exists {
            let read = read::<E>(path, &header, &scope)?;
            let points = read.units.values().map(|u| experiment.points_in(u)).sum();
            let opening = Opening::Resumed {
                units: read.units.len(),
                points,
                of: scope.len(),
                torn: read.torn,
            };
            // What follows the last whole record goes; appending continues from there.
            let file = OpenOptions::new()
                .append(true)
                .open(path)
                .and_then(|file| {
                    file.set_len(read.whole_bytes)?;
                    file.sync_all()?;
                    Ok(file)
                })
                .map_err(io_error)?;
            (read.units, opening, Some(file))
        } else {
            let opening = if resume {
                Opening::NothingToResume
            } else {
                Opening::Fresh
            };
            (BTreeMap::new(), opening, None)
        };
        let written = resumed.len();
        let journal = Journal::start(path.to_owned(), header_bytes, file, written);
        Ok(Self {
            experiment,
            path: path.to_owned(),
            scope,
            resumed: Mutex::new(resumed),
            opening,
            journal,
        })
    }

    /// The checkpoint's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// What the experiment starts from.
    pub fn opening(&self) -> &Opening {
        &self.opening
    }

    /// Writes the units not yet written and syncs them, and stops the writing. Whether every
    /// unit of the experiment (or shard) is in the checkpoint; an error if the checkpoint could
    /// not be written (its units since the last good batch are lost: a resume runs them again).
    pub fn finish(&self) -> Result<bool, CheckpointError> {
        let written = self.journal.close().map_err(|source| CheckpointError::Io {
            path: self.path.clone(),
            source,
        })?;
        Ok(written == self.scope.len())
    }

    /// Removes the checkpoint, once the outputs it would resume are written whole.
    pub fn remove(&self) -> Result<(), CheckpointError> {
        match std::fs::remove_file(&self.path) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => Err(CheckpointError::Io {
                path: self.path.clone(),
                source: e,
            }),
            _ => Ok(()),
        }
    }

    fn lock_resumed(&self) -> MutexGuard<'_, BTreeMap<usize, E::Unit>> {
        self.resumed.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The units a checkpoint is of.
enum Scope {
    /// All of an experiment's, this many.
    Whole(usize),
    /// A shard's, in increasing order.
    Shard(Vec<usize>),
}

impl Scope {
    fn len(&self) -> usize {
        match self {
            Scope::Whole(units) => *units,
            Scope::Shard(units) => units.len(),
        }
    }

    fn contains(&self, unit: usize) -> bool {
        match self {
            Scope::Whole(units) => unit < *units,
            Scope::Shard(units) => units.binary_search(&unit).is_ok(),
        }
    }
}

/// What a checkpoint holds, read.
struct Read<U> {
    units: BTreeMap<usize, U>,
    /// The bytes of its whole records.
    whole_bytes: u64,
    /// Its torn last record, in words.
    torn: Option<String>,
}

/// Reads the checkpoint at `path`, which must have `header` and hold units of `scope` only.
fn read<E: Divisible>(
    path: &Path,
    header: &CheckpointHeader,
    scope: &Scope,
) -> Result<Read<E::Unit>, CheckpointError> {
    let damaged = |why: String| CheckpointError::Damaged {
        path: path.to_owned(),
        why,
    };
    let io_error = |source| CheckpointError::Io {
        path: path.to_owned(),
        source,
    };
    let file = File::open(path).map_err(io_error)?;
    let size = file.metadata().map_err(io_error)?.len();
    let mut records = RecordReader::new(BufReader::new(file), size);
    let mut units = BTreeMap::new();
    let mut torn = None;
    let mut first = true;
    loop {
        let payload = match records.next_record() {
            Ok(Some(payload)) => payload,
            Ok(None) => break,
            Err(RecordError::Io(e)) => return Err(io_error(e)),
            // The header is written whole or not at all: only units can be torn.
            Err(e) if e.is_torn_end() && !first => {
                torn = Some(e.to_string());
                break;
            }
            Err(e) => return Err(damaged(e.to_string())),
        };
        if first {
            first = false;
            let found: CheckpointHeader = ciborium::from_reader(payload.as_slice())
                .map_err(|e| damaged(format!("its header does not read ({e})")))?;
            if found.format != CHECKPOINT_FORMAT {
                return Err(damaged(format!(
                    "its format is {:?}, not {CHECKPOINT_FORMAT:?}",
                    found.format
                )));
            }
            if let Some(why) = found.differs_from(header) {
                return Err(CheckpointError::Other {
                    path: path.to_owned(),
                    why,
                });
            }
            continue;
        }
        let mut rest = payload.as_slice();
        while !rest.is_empty() {
            let (index, unit): (usize, E::Unit) = ciborium::from_reader(&mut rest)
                .map_err(|e| damaged(format!("a unit does not read ({e})")))?;
            if !scope.contains(index) {
                return Err(damaged(format!(
                    "it holds unit {index}, which is not one of this experiment's {}",
                    match header.shard {
                        Some(shard) => format!("shard {shard}"),
                        None => "units".to_owned(),
                    }
                )));
            }
            if units.insert(index, unit).is_some() {
                return Err(damaged(format!("it holds unit {index} twice")));
            }
        }
    }
    Ok(Read {
        units,
        whole_bytes: records.offset(),
        torn,
    })
}

impl<E: Divisible> Plan for Checkpointed<'_, E> {
    fn planned(&self) -> usize {
        self.experiment.planned()
    }

    fn estimate(&self) -> Estimate {
        self.experiment.estimate()
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        self.experiment.companion_tables()
    }
}

impl<E: Divisible> Experiment for Checkpointed<'_, E> {
    type Result = E::Result;

    /// Runs it whole, in blocks of at most [`CHECKPOINT_BLOCK`] runs.
    fn run(&self, ctl: Control) -> E::Result {
        super::shard::run_whole(self, ctl.with_blocks(ctl.block.min(CHECKPOINT_BLOCK)))
    }
}

/// The experiment's own units, those in the checkpoint taken from it, the others run and
/// written to it as they finish (a unit a stop cut short is not written: it is run again).
impl<E: Divisible> Divisible for Checkpointed<'_, E> {
    type Unit = E::Unit;

    fn specification(&self) -> super::ExperimentSpec {
        self.experiment.specification()
    }

    fn units(&self) -> usize {
        self.experiment.units()
    }

    fn unit_points(&self, unit: usize) -> usize {
        self.experiment.unit_points(unit)
    }

    fn points_in(&self, unit: &E::Unit) -> usize {
        self.experiment.points_in(unit)
    }

    fn run_units<'b>(
        &'b self,
        units: Vec<usize>,
        ctl: &'b Control<'b>,
    ) -> Box<dyn Iterator<Item = Option<E::Unit>> + 'b> {
        let todo: Vec<usize> = {
            let resumed = self.lock_resumed();
            units
                .iter()
                .copied()
                .filter(|u| !resumed.contains_key(u))
                .collect()
        };
        let mut computed = self.experiment.run_units(todo, ctl);
        Box::new(units.into_iter().map(move |index| {
            if let Some(unit) = self.lock_resumed().remove(&index) {
                return Some(unit);
            }
            let outcome = computed.next().flatten();
            if let Some(unit) = &outcome {
                if self.experiment.points_in(unit) == self.experiment.unit_points(index) {
                    self.journal.push(index, unit);
                }
            }
            outcome
        }))
    }

    fn assemble(&self, units: &mut dyn Iterator<Item = Option<E::Unit>>) -> E::Result {
        self.experiment.assemble(units)
    }
}

/// The thread that appends finished units to a checkpoint: units are handed over as CBOR
/// bytes, written as one record every [`CHECKPOINT_INTERVAL`] and synced.
struct Journal {
    shared: Arc<(Mutex<Pending>, Condvar)>,
    writer: Mutex<Option<JoinHandle<io::Result<usize>>>>,
}

/// Units handed over and not yet written.
#[derive(Default)]
struct Pending {
    bytes: Vec<u8>,
    units: usize,
    closing: bool,
}

impl Journal {
    /// Starts the writer of the checkpoint at `path` (created with `header` before its first
    /// units, unless `file` is the checkpoint already, opened at its end, with `written` units).
    fn start(path: PathBuf, header: Vec<u8>, file: Option<File>, written: usize) -> Self {
        let shared = Arc::new((Mutex::new(Pending::default()), Condvar::new()));
        let theirs = Arc::clone(&shared);
        let writer = std::thread::Builder::new()
            .name("checkpoint".into())
            .spawn(move || write_batches(&theirs, &path, &header, file, written))
            .expect("a thread starts");
        Self {
            shared,
            writer: Mutex::new(Some(writer)),
        }
    }

    fn push<U: Serialize>(&self, index: usize, unit: &U) {
        let mut pending = self.shared.0.lock().unwrap_or_else(|p| p.into_inner());
        ciborium::into_writer(&(index, unit), &mut pending.bytes).expect("a unit serializes");
        pending.units += 1;
    }

    /// Writes what is pending and stops the writer; the units in the checkpoint.
    fn close(&self) -> io::Result<usize> {
        let Some(writer) = self.writer.lock().unwrap_or_else(|p| p.into_inner()).take() else {
            return Err(io::Error::other("the checkpoint is closed already"));
        };
        self.shared
            .0
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .closing = true;
        self.shared.1.notify_all();
        writer
            .join()
            .unwrap_or_else(|_| Err(io::Error::other("the checkpoint's writer failed")))
    }
}

impl Drop for Journal {
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// The writer's loop: every interval, and once more when closing, the pending units as one
/// record, synced. The units written, units of the checkpoint read before included; the first
/// error ends the writing.
fn write_batches(
    shared: &(Mutex<Pending>, Condvar),
    path: &Path,
    header: &[u8],
    mut file: Option<File>,
    mut written: usize,
) -> io::Result<usize> {
    loop {
        let (bytes, units, closing) = {
            let pending = shared.0.lock().unwrap_or_else(|p| p.into_inner());
            let (mut pending, _) = shared
                .1
                .wait_timeout_while(pending, CHECKPOINT_INTERVAL, |p| !p.closing)
                .unwrap_or_else(|p| p.into_inner());
            let units = std::mem::take(&mut pending.units);
            (std::mem::take(&mut pending.bytes), units, pending.closing)
        };
        if units > 0 {
            if file.is_none() {
                file = Some(create(path, header)?);
            }
            let file = file.as_mut().expect("created");
            let mut record = Vec::with_capacity(bytes.len() + crate::records::RECORD_HEADER);
            write_record(&mut record, &bytes)?;
            file.write_all(&record)?;
            file.sync_data()?;
            written += units;
        }
        if closing {
            return Ok(written);
        }
    }
}

/// Creates the checkpoint `path` with its header, whole or not at all (written under a
/// temporary name, synced, and renamed), and opens it for appending.
fn create(path: &Path, header: &[u8]) -> io::Result<File> {
    let mut staged = crate::output::AtomicFile::create(path).map_err(io::Error::other)?;
    write_record(&mut staged, header)?;
    staged.commit().map_err(io::Error::other)?;
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        File::open(folder)?.sync_all()?;
    }
    OpenOptions::new().append(true).open(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::basin::{Basin, BasinSpec};
    use crate::experiments::Keep;
    use crate::model::{Params, State, IC_A};
    use crate::simulation::RunSpec;
    use proptest::prelude::*;
    use std::sync::OnceLock;

    /// A 6 × 6 basin of short runs (fig 2b's plane, T = 60): 36 units.
    fn basin(f1: f64) -> Basin {
        let params = Params {
            omega2: 0.46,
            omega: 1.04,
            f1,
            ..Params::default()
        };
        let base = RunSpec {
            t_end: 60.0,
            ..RunSpec::paper(params, State::from(IC_A))
        };
        BasinSpec::paper_plane(base, (-0.6, 0.6), (-0.6, 0.6), 6, 6)
            .validate()
            .unwrap()
    }

    /// The basin's result kept as bytes, run once with no checkpoint; and the bytes of a
    /// checkpoint holding all of its units.
    fn reference() -> &'static (Vec<u8>, Vec<u8>) {
        static REFERENCE: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
        REFERENCE.get_or_init(|| {
            let experiment = basin(0.004);
            let whole = experiment.run(Control::default()).keep();
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("basin.checkpoint");
            let checkpointed = Checkpointed::open(&experiment, None, &path, false).unwrap();
            assert_eq!(checkpointed.opening(), &Opening::Fresh);
            assert_eq!(checkpointed.run(Control::default()).keep(), whole);
            assert!(checkpointed.finish().unwrap());
            (whole, std::fs::read(&path).unwrap())
        })
    }

    /// Resumes the basin from a checkpoint holding `bytes`: what it starts from and its result
    /// kept as bytes, or why the checkpoint is refused.
    fn resume_from(bytes: &[u8]) -> Result<(Opening, Vec<u8>), CheckpointError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("basin.checkpoint");
        std::fs::write(&path, bytes).unwrap();
        let experiment = basin(0.004);
        let checkpointed = Checkpointed::open(&experiment, None, &path, true)?;
        let result = checkpointed.run(Control::default()).keep();
        assert!(checkpointed.finish().unwrap(), "every unit is written");
        // What the checkpoint now holds resumes to the same result without running anything.
        let again = Checkpointed::open(&experiment, None, &path, true).unwrap();
        match again.opening() {
            Opening::Resumed {
                units: 36,
                torn: None,
                ..
            } => {}
            other => panic!("the resumed checkpoint holds {other:?}"),
        }
        drop(again);
        Ok((checkpointed.opening().clone(), result))
    }

    #[test]
    fn a_whole_checkpoint_resumes_to_the_result_without_running_a_unit() {
        let (whole, bytes) = reference();
        let (opening, result) = resume_from(bytes).unwrap();
        assert!(matches!(
            opening,
            Opening::Resumed {
                units: 36,
                of: 36,
                torn: None,
                ..
            }
        ));
        assert_eq!(&result, whole);
    }

    #[test]
    fn a_checkpoint_of_another_experiment_or_shard_is_refused_and_none_is_overwritten() {
        let (_, bytes) = reference();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("basin.checkpoint");
        std::fs::write(&path, bytes).unwrap();
        let other = basin(0.005);
        let e = Checkpointed::open(&other, None, &path, true).err().unwrap();
        assert!(matches!(e, CheckpointError::Other { .. }), "{e}");
        assert!(
            e.to_string().contains("spec") && e.to_string().contains("basin.checkpoint"),
            "{e}"
        );
        let experiment = basin(0.004);
        let shard = Some(Shard { index: 1, count: 3 });
        let e = Checkpointed::open(&experiment, shard, &path, true)
            .err()
            .unwrap();
        assert!(
            e.to_string()
                .contains("the whole experiment, not shard 1/3"),
            "{e}"
        );
        let e = Checkpointed::open(&experiment, None, &path, false)
            .err()
            .unwrap();
        assert!(matches!(e, CheckpointError::Exists { .. }), "{e}");
        assert_eq!(&std::fs::read(&path).unwrap(), bytes, "nothing was written");
        // Not a checkpoint at all.
        std::fs::write(
            &path,
            b"a plain text file, long enough to hold a record header",
        )
        .unwrap();
        let e = Checkpointed::open(&experiment, None, &path, true)
            .err()
            .unwrap();
        assert!(e.to_string().contains("not a usable checkpoint"), "{e}");
        // Nothing to resume.
        std::fs::remove_file(&path).unwrap();
        let fresh = Checkpointed::open(&experiment, None, &path, true).unwrap();
        assert_eq!(fresh.opening(), &Opening::NothingToResume);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// A checkpoint cut anywhere after its header — a process killed while appending —
        /// resumes to the result of a run never stopped: its whole records are taken, the torn
        /// rest run again. One cut inside its header (written whole or not at all, so damaged)
        /// is refused.
        #[test]
        fn every_truncation_resumes_to_the_uninterrupted_result(cut in any::<prop::sample::Index>()) {
            let (whole, bytes) = reference();
            let header = crate::records::RECORD_HEADER
                + u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
            let cut = cut.index(bytes.len());
            match resume_from(&bytes[..cut]) {
                Ok((opening, result)) => {
                    prop_assert!(cut >= header, "a cut header at {} was taken", cut);
                    prop_assert!(matches!(opening, Opening::Resumed { .. }), "{:?}", opening);
                    prop_assert_eq!(&result, whole);
                }
                Err(e) => {
                    prop_assert!(cut < header, "a cut at {} was refused: {}", cut, e);
                    prop_assert!(matches!(e, CheckpointError::Damaged { .. }), "{}", e);
                }
            }
        }

        /// A checkpoint with a byte flipped anywhere is refused, or its damaged last record is
        /// dropped and run again: never read as data, never a different result, never a panic.
        #[test]
        fn a_flipped_byte_is_refused_or_run_again(at in any::<prop::sample::Index>(), flip in 1u8..=255) {
            let (whole, bytes) = reference();
            let mut damaged = bytes.clone();
            let at = at.index(damaged.len());
            damaged[at] ^= flip;
            match resume_from(&damaged) {
                Ok((opening, result)) => {
                    prop_assert!(matches!(opening, Opening::Resumed { torn: Some(_), .. }), "{:?}", opening);
                    prop_assert_eq!(&result, whole);
                }
                Err(e) => prop_assert!(
                    matches!(e, CheckpointError::Damaged { .. } | CheckpointError::Other { .. }),
                    "{}", e
                ),
            }
        }
    }
}
