//! Experiments split into shards that run apart (the tasks of a Slurm job array, say) and are
//! merged back into exactly the result of one process.
//!
//! An experiment's work is a sequence of independent **units** ([`Divisible`]): the runs of an
//! experiment made of independent runs, the cells of a basin, or the passes of one that tracks
//! its attractors through a parameter (a pass is sequential, so it is one unit). Shard `K` of `N` ([`Shard`]) takes the units at positions
//! `K`, `K + N`, `K + 2N`, … of a fixed scrambled order of the units ([`Shard::units`]): interleaved,
//! so that cheap and costly regions of a grid spread evenly over the shards, and fixed by `K`
//! and `N` alone, so that shards need no coordination.
//!
//! A shard writes a **part** ([`ShardRun::write`]): a header — the experiment's full
//! specification as JSON, its SHA-256 ([`ExperimentSpec::hash`]), the pitchroll version, `K`,
//! `N`, how many points the shard planned and has — followed by its units, CBOR-encoded (exact
//! numbers, NaN included), each a checksummed record (its length, its CRC-32, its bytes), so that a part cut
//! short or with a byte changed is refused, never merged. Each unit's numbers are those a single process computes for it: a
//! run does not depend on the lane, batch or thread that ran it.
//!
//! [`merge`] reads the parts one by one into one slot per unit (its memory is the units', not
//! the parts'), checks that they come from one specification and one version and together
//! cover every unit exactly once — naming the shards missing or given twice, and the parts
//! that were cut short — and assembles the result as the experiment itself does after
//! running every unit: the same code, so the same CSV rows, figure and recording. With
//! `allow_missing`, what is there is merged and the result says how many points it lacks.

use super::{Experiment, ExperimentError, ExperimentResult, ExperimentSpec};
use crate::output::{AtomicFile, OutputError};
use crate::records::{write_record, RecordError, RecordReader};
use crate::work::{Completeness, Control};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The most shards an experiment may be split into.
pub const MAX_SHARDS: usize = 1_000_000;

/// What the first field of every part says it is.
pub const PART_FORMAT: &str = "pitchroll part 2";

/// Shard `index` of `count` (`index` from 0 to `count − 1`), written `K/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// `K`, from 0.
    pub index: usize,
    /// `N`.
    pub count: usize,
}

impl Shard {
    /// The units of an experiment of `total` units that this shard computes, in increasing
    /// order: those at positions `K`, `K + N`, `K + 2N`, … of the spread order, a fixed
    /// pseudo-random permutation of the units (a four-round Feistel network with the
    /// SplitMix64 finaliser as round function, on the smallest power of four at least
    /// `total`, cycle-walked into `0..total`). So the shards' sizes differ by one at most, and
    /// every shard samples the whole grid evenly whatever `N` is: plain interleaving would
    /// give each shard a few columns of a grid whose width `N` divides, and the columns of a
    /// parameter grid differ in cost.
    pub fn units(&self, total: usize) -> Vec<usize> {
        let mut units: Vec<usize> = (self.index..total)
            .step_by(self.count)
            .map(|p| spread(p as u64, total as u64) as usize)
            .collect();
        units.sort_unstable();
        units
    }
}

/// The unit at position `p < total` of the spread order (see [`Shard::units`]).
fn spread(p: u64, total: u64) -> u64 {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    let bits = 64 - (total.max(2) - 1).leading_zeros();
    let half = bits.div_ceil(2);
    let mask = (1u64 << half) - 1;
    let mut x = p;
    loop {
        let (mut left, mut right) = (x >> half, x & mask);
        for round in 0..4u64 {
            (left, right) = (right, left ^ (mix(right ^ (round << 60)) & mask));
        }
        x = (left << half) | right;
        if x < total {
            return x;
        }
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Reads `K/N` with `0 ≤ K < N ≤` [`MAX_SHARDS`] (Slurm's `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`
    /// for an array `0-(N-1)`).
    fn from_str(text: &str) -> Result<Self, String> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("expected K/N (shard K of N, K from 0), got {text:?}"))?;
        let count = |s: &str| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| format!("{s:?} is not a whole number (in {text:?})"))
        };
        let (index, count) = (count(k)?, count(n)?);
        if !(1..=MAX_SHARDS).contains(&count) {
            return Err(format!(
                "the number of shards {count} must be from 1 to {MAX_SHARDS} (in {text:?})"
            ));
        }
        if index >= count {
            return Err(format!(
                "shard {index} of {count} does not exist: shards are numbered 0 to {} (in {text:?})",
                count - 1
            ));
        }
        Ok(Self { index, count })
    }
}

impl ExperimentSpec {
    /// The specification as JSON: what parts carry and what [`ExperimentSpec::hash`] hashes.
    pub fn json(&self) -> String {
        serde_json::to_string(self).expect("a specification is plain data")
    }

    /// The SHA-256 of [`ExperimentSpec::json`] and the pitchroll version, in hex: equal for two
    /// shards exactly when they belong to one experiment of one version.
    pub fn hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let mut hasher = Sha256::new();
        hasher.update(env!("CARGO_PKG_VERSION").as_bytes());
        hasher.update([0]);
        hasher.update(self.json().as_bytes());
        hasher
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }
}

/// An experiment whose work is a sequence of independent units, each computed alone exactly as
/// when the whole experiment runs (see the module documentation).
pub trait Divisible: Experiment {
    /// What one unit's work leaves for the result.
    type Unit: Serialize + DeserializeOwned + Send + Clone;

    /// The specification, for the parts.
    fn specification(&self) -> ExperimentSpec;

    /// How many units the experiment has.
    fn units(&self) -> usize;

    /// How many of the experiment's planned points (runs) unit `unit` holds (one, unless
    /// the units are continuation passes).
    fn unit_points(&self, _unit: usize) -> usize {
        1
    }

    /// How many points a unit's outcome holds (fewer than planned for a continuation pass a
    /// stop cut short).
    fn points_in(&self, _unit: &Self::Unit) -> usize {
        1
    }

    /// Runs the units `units` (increasing indices), announcing their points to `ctl.progress`;
    /// an iterator yielding each unit's outcome in order (`None` for a unit a stop left
    /// undone), computed as it is consumed (block by block, so that memory stays bounded).
    fn run_units<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> Box<dyn Iterator<Item = Option<Self::Unit>> + 'a>;

    /// The result from every unit's outcome, in unit order (`None`: missing).
    fn assemble(&self, units: &mut dyn Iterator<Item = Option<Self::Unit>>) -> Self::Result;
}

/// Runs every unit of `experiment` and assembles its result: what a divisible experiment's
/// [`Experiment::run`] is, so that one process and a merge of parts go through the same code.
pub(crate) fn run_whole<E: Divisible>(experiment: &E, ctl: Control) -> E::Result {
    let units = (0..experiment.units()).collect();
    experiment.assemble(&mut experiment.run_units(units, &ctl))
}

/// The header of a part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartHeader {
    /// [`PART_FORMAT`].
    pub format: String,
    /// The pitchroll version that wrote it.
    pub version: String,
    /// [`ExperimentSpec::json`].
    pub spec: String,
    /// [`ExperimentSpec::hash`].
    pub spec_hash: String,
    /// Which shard.
    pub shard: Shard,
    /// The experiment's units, all shards together.
    pub units: usize,
    /// The shard's points: planned, and present (fewer when the shard was interrupted).
    pub completeness: Completeness,
    /// The units the part holds.
    pub units_present: usize,
}

impl PartHeader {
    /// `part 3/8 of the atlas sha256:ab12… (pitchroll 0.1.0): 125 of 125 points`.
    pub fn describe(&self) -> String {
        format!(
            "part {} of the experiment with spec sha256:{} (pitchroll {}): {} of {} points",
            self.shard,
            self.spec_hash,
            self.version,
            self.completeness.present,
            self.completeness.planned
        )
    }

    /// What the part's recording says of it in its summary: which part of which experiment,
    /// with the experiment's full specification.
    pub fn status(&self) -> String {
        if self.completeness.is_complete() {
            format!("{}\n\n```json\n{}\n```", self.describe(), self.spec)
        } else {
            format!(
                "**{}** (interrupted)\n\n```json\n{}\n```",
                self.describe(),
                self.spec
            )
        }
    }

    /// The header's lines as comments for the part's CSV table (`# …`).
    pub fn csv_comments(&self) -> Vec<String> {
        vec![self.describe(), format!("spec: {}", self.spec)]
    }
}

/// A shard's units, computed.
pub struct ShardRun<U> {
    /// What its part says of it.
    pub header: PartHeader,
    indices: Vec<usize>,
    units: Vec<Option<U>>,
}

/// Runs shard `shard` of `experiment`.
pub fn run_shard<E: Divisible>(experiment: &E, shard: Shard, ctl: &Control) -> ShardRun<E::Unit> {
    let indices = shard.units(experiment.units());
    let units = experiment.run_units(indices.clone(), ctl).collect();
    ShardRun::new(experiment, shard, indices, units)
}

/// The experiment assembled from the outcomes of its units `indices` (increasing), every other
/// unit missing; fewer outcomes than indices leave the last ones missing too.
pub(crate) fn assemble_placed<E: Divisible>(
    experiment: &E,
    indices: &[usize],
    outcomes: impl IntoIterator<Item = Option<E::Unit>>,
) -> E::Result {
    let mut slots = indices.iter().copied().zip(outcomes).peekable();
    let mut all = (0..experiment.units()).map(|u| match slots.peek() {
        Some((i, _)) if *i == u => slots.next().and_then(|(_, unit)| unit),
        _ => None,
    });
    experiment.assemble(&mut all)
}

impl<U: Serialize> ShardRun<U> {
    /// Shard `shard` of `experiment` from the outcomes `units` of its units `indices`
    /// ([`Shard::units`]), and the header its part will have.
    pub(crate) fn new<E: Divisible<Unit = U>>(
        experiment: &E,
        shard: Shard,
        indices: Vec<usize>,
        units: Vec<Option<U>>,
    ) -> Self {
        let spec = experiment.specification();
        let planned = indices.iter().map(|&u| experiment.unit_points(u)).sum();
        let present = units
            .iter()
            .flatten()
            .map(|u| experiment.points_in(u))
            .sum();
        let header = PartHeader {
            format: PART_FORMAT.to_owned(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
            spec: spec.json(),
            spec_hash: spec.hash(),
            shard,
            units: experiment.units(),
            completeness: Completeness { planned, present },
            units_present: units.iter().flatten().count(),
        };
        ShardRun {
            header,
            indices,
            units,
        }
    }

    /// The shard's own result: the experiment assembled from this shard's units alone (the
    /// others missing), for the part's CSV table and recording.
    pub fn into_result<E: Divisible<Unit = U>>(self, experiment: &E) -> E::Result {
        assemble_placed(experiment, &self.indices, self.units)
    }

    /// The shard's own result, as [`ShardRun::into_result`] gives it, keeping the run.
    pub fn result<E: Divisible<Unit = U>>(&self, experiment: &E) -> E::Result
    where
        U: Clone,
    {
        assemble_placed(experiment, &self.indices, self.units.iter().cloned())
    }

    /// Writes the part to `path` (under a temporary name until complete).
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let mut file = AtomicFile::create(path)?;
        let err = |e: std::io::Error| OutputError::new(path, e);
        let mut payload = Vec::new();
        ciborium::into_writer(&self.header, &mut payload).expect("a header serializes");
        write_record(&mut file, &payload).map_err(err)?;
        for (index, unit) in self.indices.iter().zip(&self.units) {
            if let Some(unit) = unit {
                payload.clear();
                ciborium::into_writer(&(index, unit), &mut payload).expect("a unit serializes");
                write_record(&mut file, &payload).map_err(err)?;
            }
        }
        file.flush().map_err(err)?;
        file.commit()
    }
}

/// Why parts cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// No part was given (or the folder holds none).
    #[error("no parts to merge{0}")]
    NoParts(String),
    /// A part cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The part.
        path: PathBuf,
        /// Why not.
        source: std::io::Error,
    },
    /// A file is not a part, or is damaged.
    #[error("{} is not a whole pitchroll part: {why}", path.display())]
    NotAPart {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// Parts of two experiments (or versions, or splits).
    #[error("{} and {} are not parts of one experiment: {why}", first.display(), other.display())]
    Mismatch {
        /// A part of the first experiment.
        first: PathBuf,
        /// A part that differs.
        other: PathBuf,
        /// How.
        why: String,
    },
    /// One shard given twice.
    #[error("shard {shard} is given twice: {} and {}", first.display(), second.display())]
    Duplicate {
        /// The shard.
        shard: Shard,
        /// Its first part.
        first: PathBuf,
        /// Its second part.
        second: PathBuf,
    },
    /// Shards are missing, or parts are incomplete (without `allow_missing`).
    #[error(
        "{0}; merge what is there with --allow-missing (the outputs are then marked incomplete)"
    )]
    Missing(String),
    /// The parts' specification is not a valid experiment (a part of another version?).
    #[error("the parts' specification is not valid: {0}")]
    Spec(#[from] ExperimentError),
}

/// Parts, checked to belong together, with the experiment they are parts of.
pub struct Parts {
    /// The experiment.
    pub spec: ExperimentSpec,
    /// The parts, with their headers, by shard.
    pub parts: Vec<(PathBuf, PartHeader)>,
    /// How many shards the experiment was split into.
    pub count: usize,
    /// What is missing, in words (`None`: nothing).
    pub missing: Option<String>,
}

/// The records of the part at `path`.
type PartRecords = RecordReader<BufReader<std::fs::File>>;

fn open(path: &Path) -> Result<PartRecords, MergeError> {
    let io = |source| MergeError::Io {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    Ok(RecordReader::new(BufReader::new(file), size))
}

/// The next record of the part at `path`; `None` at its end. A record cut short or damaged is
/// refused.
fn next_record(records: &mut PartRecords, path: &Path) -> Result<Option<Vec<u8>>, MergeError> {
    records.next_record().map_err(|e| match e {
        RecordError::Io(source) => MergeError::Io {
            path: path.to_owned(),
            source,
        },
        e => MergeError::NotAPart {
            path: path.to_owned(),
            why: e.to_string(),
        },
    })
}

fn read_header(path: &Path) -> Result<(PartHeader, PartRecords), MergeError> {
    let mut records = open(path)?;
    let not_a_part = |why: String| MergeError::NotAPart {
        path: path.to_owned(),
        why,
    };
    let payload =
        next_record(&mut records, path)?.ok_or_else(|| not_a_part("it is empty".into()))?;
    let header: PartHeader = ciborium::from_reader(payload.as_slice())
        .map_err(|e| not_a_part(format!("no part header ({e})")))?;
    if header.format != PART_FORMAT {
        return Err(not_a_part(format!(
            "its format is {:?}, not {PART_FORMAT:?}",
            header.format
        )));
    }
    // A part's name says which shard it is (`NAME.shard-K-of-N.part`): one renamed as another
    // shard's is refused rather than taken for what its name says.
    if let Some(named) = named_shard(path) {
        if named != header.shard {
            return Err(not_a_part(format!(
                "its name says shard {named}, its header shard {}: renamed?",
                header.shard
            )));
        }
    }
    Ok((header, records))
}

/// The shard a part's file name gives (`….shard-K-of-N.part`), if it gives one.
fn named_shard(path: &Path) -> Option<Shard> {
    let name = path.file_name()?.to_str()?.strip_suffix(".part")?;
    let (_, tail) = name.rsplit_once(".shard-")?;
    let (k, n) = tail.split_once("-of-")?;
    Some(Shard {
        index: k.parse().ok()?,
        count: n.parse().ok()?,
    })
}

/// The parts in `paths`: files, or folders whose `*.part` files are taken.
pub fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>, MergeError> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let entries = std::fs::read_dir(path).map_err(|source| MergeError::Io {
                path: path.clone(),
                source,
            })?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "part") && p.is_file())
                .collect();
            if found.is_empty() {
                return Err(MergeError::NoParts(format!(
                    ": {} holds no *.part file",
                    path.display()
                )));
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(path.clone());
        }
    }
    if files.is_empty() {
        return Err(MergeError::NoParts(String::new()));
    }
    Ok(files)
}

/// Reads the parts' headers and checks that they belong together, cover every shard once and
/// are whole (or, with `allow_missing`, says what is missing).
pub fn check_parts(paths: &[PathBuf], allow_missing: bool) -> Result<Parts, MergeError> {
    let mut parts: Vec<(PathBuf, PartHeader)> = Vec::new();
    // The part of each shard index seen, by its position in `parts`.
    let mut seen: std::collections::HashMap<usize, usize> = std::collections::HashMap::new();
    for path in expand(paths)? {
        let (header, _) = read_header(&path)?;
        if let Some((first, h)) = parts.first() {
            let mismatch = |why: String| MergeError::Mismatch {
                first: first.clone(),
                other: path.clone(),
                why,
            };
            if h.version != header.version {
                return Err(mismatch(format!(
                    "written by pitchroll {} and {}",
                    h.version, header.version
                )));
            }
            if h.spec_hash != header.spec_hash {
                return Err(mismatch(format!(
                    "their specs differ (sha256 {} and {})",
                    h.spec_hash, header.spec_hash
                )));
            }
            if h.shard.count != header.shard.count {
                return Err(mismatch(format!(
                    "split into {} and {} shards",
                    h.shard.count, header.shard.count
                )));
            }
        }
        if let Some(&at) = seen.get(&header.shard.index) {
            return Err(MergeError::Duplicate {
                shard: header.shard,
                first: parts[at].0.clone(),
                second: path,
            });
        }
        seen.insert(header.shard.index, parts.len());
        parts.push((path, header));
    }
    parts.sort_by_key(|(_, h)| h.shard.index);
    let first = &parts[0].1;
    let spec: ExperimentSpec =
        serde_json::from_str(&first.spec).map_err(|e| MergeError::NotAPart {
            path: parts[0].0.clone(),
            why: format!("its spec does not read ({e})"),
        })?;
    if spec.hash() != first.spec_hash {
        return Err(MergeError::NotAPart {
            path: parts[0].0.clone(),
            why: "its spec does not have its hash (written by another version?)".into(),
        });
    }
    let count = first.shard.count;
    let mut problems = Vec::new();
    let absent: Vec<String> = (0..count)
        .filter(|k| !seen.contains_key(k))
        .map(|k| k.to_string())
        .collect();
    if !absent.is_empty() {
        problems.push(format!(
            "{} of the {count} shards are missing: {}",
            absent.len(),
            abbreviate(&absent)
        ));
    }
    for (path, h) in &parts {
        if !h.completeness.is_complete() {
            problems.push(format!(
                "{} is incomplete (its shard was interrupted): {} of {} points",
                path.display(),
                h.completeness.present,
                h.completeness.planned
            ));
        }
    }
    let missing = (!problems.is_empty()).then(|| problems.join("; "));
    if let (Some(missing), false) = (&missing, allow_missing) {
        return Err(MergeError::Missing(missing.clone()));
    }
    Ok(Parts {
        spec,
        parts,
        count,
        missing,
    })
}

/// `0, 1, 2, … (and 97 more)`.
fn abbreviate(items: &[String]) -> String {
    const SHOWN: usize = 20;
    let mut text = items[..items.len().min(SHOWN)].join(", ");
    if items.len() > SHOWN {
        text.push_str(&format!(" (and {} more)", items.len() - SHOWN));
    }
    text
}

/// The result the checked `parts` together make: the experiment is rebuilt from their spec
/// and assembled from their units (see the module documentation).
pub fn merge(parts: &Parts) -> Result<Box<dyn ExperimentResult>, MergeError> {
    parts.spec.merge(parts)
}

/// The result of `experiment` assembled from the units of `parts`, read one part at a time.
pub(crate) fn assemble_parts<E: Divisible>(
    experiment: &E,
    parts: &Parts,
) -> Result<Box<dyn ExperimentResult>, MergeError> {
    let total = experiment.units();
    let mut slots: Vec<Option<E::Unit>> = (0..total).map(|_| None).collect();
    for (path, expected) in &parts.parts {
        let (header, mut records) = read_header(path)?;
        let damaged = |why: String| MergeError::NotAPart {
            path: path.clone(),
            why,
        };
        if header != *expected {
            return Err(damaged("it changed while being merged".into()));
        }
        if header.units != total {
            return Err(damaged(format!(
                "it counts {} units, its spec {total}",
                header.units
            )));
        }
        let expected_units = header.shard.units(total);
        for _ in 0..header.units_present {
            let payload = next_record(&mut records, path)?.ok_or_else(|| {
                damaged(format!(
                    "it ends before its {} units (cut short?)",
                    header.units_present
                ))
            })?;
            let (index, unit): (usize, E::Unit) = ciborium::from_reader(payload.as_slice())
                .map_err(|e| damaged(format!("a unit does not read ({e})")))?;
            if expected_units.binary_search(&index).is_err() {
                return Err(damaged(format!(
                    "it holds unit {index}, which is not shard {}'s",
                    header.shard
                )));
            }
            if slots[index].replace(unit).is_some() {
                return Err(damaged(format!("it holds unit {index} twice")));
            }
        }
        if next_record(&mut records, path)?.is_some() {
            return Err(damaged("data follows its last unit".into()));
        }
    }
    Ok(Box::new(experiment.assemble(&mut slots.into_iter())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_units_and_sample_the_whole_grid() {
        let s: Shard = "2/5".parse().unwrap();
        assert_eq!(s, Shard { index: 2, count: 5 });
        assert_eq!(s.to_string(), "2/5");
        for total in [0, 1, 2, 3, 13, 100, 1000, 4096, 10_000] {
            for count in [1, 2, 3, 7, 10, 100, 2500] {
                let mut all: Vec<usize> = (0..count)
                    .flat_map(|index| Shard { index, count }.units(total))
                    .collect();
                let sizes: Vec<usize> = (0..count)
                    .map(|index| Shard { index, count }.units(total).len())
                    .collect();
                // Balanced: sizes differ by one at most.
                assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
                all.sort_unstable();
                assert_eq!(all, (0..total).collect::<Vec<_>>(), "{total} in {count}");
            }
        }
        // A 100 × 100 grid in 100 shards: plain interleaving would give each shard one column;
        // every shard here holds cells of at least 30 columns and 30 rows, spread over the grid.
        for index in [0, 1, 37, 99] {
            let cells = Shard { index, count: 100 }.units(10_000);
            let columns: std::collections::BTreeSet<usize> =
                cells.iter().map(|k| k % 100).collect();
            let rows: std::collections::BTreeSet<usize> = cells.iter().map(|k| k / 100).collect();
            assert!(
                columns.len() >= 30 && rows.len() >= 30,
                "{index}: {columns:?} {rows:?}"
            );
            let mean_column = cells.iter().map(|k| (k % 100) as f64).sum::<f64>() / 100.0;
            assert!((mean_column - 49.5).abs() < 10.0, "{index}: {mean_column}");
        }
        for (bad, needle) in [
            ("5/5", "numbered 0 to 4"),
            ("0/0", "from 1"),
            ("1", "K/N"),
            ("a/3", "whole number"),
            ("-1/3", "whole number"),
        ] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains(needle), "{bad}: {e}");
        }
    }
}
