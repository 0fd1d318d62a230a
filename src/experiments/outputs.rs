//! The files an experiment's result is written to — its CSV tables, figure, recording and
//! JSON document ([`Outputs`]), or, for one shard, its part ([`PartFiles`]) — each checked
//! before any work and written through the one atomic writer of [`crate::output`]: whoever
//! writes a result (the command line, a merge, a library user) writes the same files.

use super::shard::{Divisible, PartHeader, Shard, ShardRun};
use super::{ExperimentResult, Plan};
use crate::figures::FigureError;
use crate::output::{self, OutputError};
use crate::recording::RecordingError;
use crate::recording::{completeness_status, write_recording};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One of the files of a result, for saying which.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// The main CSV table.
    Csv,
    /// A companion table beside it (a basin's `attractors`).
    Companion(&'static str),
    /// The figure.
    Png,
    /// The recording.
    Rrd,
    /// The JSON document.
    Json,
}

/// Why a result's files cannot be (or were not) written.
#[derive(Debug, thiserror::Error)]
pub enum OutputsError {
    /// A file cannot be written there (checked before any work).
    #[error("{source}")]
    Unusable {
        /// Which file.
        kind: OutputKind,
        /// Why not.
        source: OutputError,
    },
    /// The figure's name is not a PNG's (checked before any work).
    #[error(transparent)]
    NotPng(FigureError),
    /// Two outputs name one file (checked before any work).
    #[error("two outputs name the same file {}", path.display())]
    Same {
        /// The first of the two.
        first: OutputKind,
        /// The second.
        second: OutputKind,
        /// The file.
        path: PathBuf,
    },
    /// A table or the JSON document could not be written.
    #[error(transparent)]
    Write(#[from] OutputError),
    /// The figure could not be drawn or written.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The recording could not be written.
    #[error(transparent)]
    Recording(#[from] RecordingError),
    /// The JSON document could not be made.
    #[error("the JSON document could not be made")]
    Json(#[from] serde_json::Error),
}

/// The files an experiment writes: its CSV (and companion tables beside it, see
/// [`output::companion_path`]), its figure, its recording, and the JSON document of the
/// experiments that write one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outputs {
    /// The main CSV table.
    pub csv: PathBuf,
    /// The figure (a `.png`).
    pub png: PathBuf,
    /// The recording (an `.rrd`).
    pub rrd: PathBuf,
    /// The JSON document, for the results that have one.
    pub json: Option<PathBuf>,
}

impl Outputs {
    /// `PREFIX.csv`, `PREFIX.png`, `PREFIX.rrd`.
    pub fn prefixed(prefix: &Path) -> Self {
        let with = |ext: &str| {
            let mut name = prefix.as_os_str().to_owned();
            name.push(format!(".{ext}"));
            PathBuf::from(name)
        };
        Self {
            csv: with("csv"),
            png: with("png"),
            rrd: with("rrd"),
            json: None,
        }
    }

    /// `DIR/NAME.csv`, `DIR/NAME.png`, `DIR/NAME.rrd`.
    pub fn in_dir(dir: &Path, name: &str) -> Self {
        Self::prefixed(&dir.join(name))
    }

    /// The checkpoint of the experiment whose outputs these are, beside its CSV:
    /// `NAME.checkpoint` for `NAME.csv` (see [`super::checkpoint`]).
    pub fn checkpoint(&self) -> PathBuf {
        self.csv.with_extension("checkpoint")
    }

    /// The path of a table: the main CSV, or a companion beside it.
    pub fn table(&self, companion: Option<&str>) -> PathBuf {
        output::table_path(&self.csv, companion)
    }

    /// Every file `experiment`'s result will be written to, with what it is.
    pub fn files(&self, experiment: &dyn Plan) -> Vec<(OutputKind, PathBuf)> {
        let mut files = vec![(OutputKind::Csv, self.csv.clone())];
        for &companion in experiment.companion_tables() {
            files.push((
                OutputKind::Companion(companion),
                self.table(Some(companion)),
            ));
        }
        files.push((OutputKind::Png, self.png.clone()));
        files.push((OutputKind::Rrd, self.rrd.clone()));
        if let Some(json) = &self.json {
            files.push((OutputKind::Json, json.clone()));
        }
        files
    }

    /// Checks, before any work, that the figure's name is a PNG's, that no file is named
    /// twice, and that every file can be written (making their folders, leaving no file).
    pub fn check(&self, experiment: &dyn Plan) -> Result<(), OutputsError> {
        check_files(&self.files(experiment))
    }

    /// Writes `result`'s tables, figure, recording and (when asked for, and it has one) JSON
    /// document; the paths written, in that order.
    pub fn write(&self, result: &dyn ExperimentResult) -> Result<Vec<PathBuf>, OutputsError> {
        self.write_parts(result, true)
    }

    /// Writes what [`Outputs::write`] does but the recording, for a result whose recording
    /// was made while it ran (a transient study's cloud).
    pub fn write_but_recording(
        &self,
        result: &dyn ExperimentResult,
    ) -> Result<Vec<PathBuf>, OutputsError> {
        self.write_parts(result, false)
    }

    fn write_parts(
        &self,
        result: &dyn ExperimentResult,
        with_recording: bool,
    ) -> Result<Vec<PathBuf>, OutputsError> {
        let mut written = write_tables(result, &self.csv)?;
        write_figure(result, &self.png)?;
        written.push(self.png.clone());
        if with_recording {
            write_result_recording(result, &self.rrd)?;
            written.push(self.rrd.clone());
        }
        if let Some(path) = &self.json {
            if write_json(result, path)? {
                written.push(path.clone());
            }
        }
        Ok(written)
    }
}

/// Checks, before any work, that a figure's name is a PNG's, that no file is named twice, and
/// that every file can be written (making their folders, leaving no file): what
/// [`Outputs::check`] checks, for any choice of a result's files.
pub fn check_files(files: &[(OutputKind, PathBuf)]) -> Result<(), OutputsError> {
    for (i, (kind, path)) in files.iter().enumerate() {
        if *kind == OutputKind::Png {
            crate::figures::check_png_path(path).map_err(OutputsError::NotPng)?;
        }
        if let Some((first, _)) = files[..i].iter().find(|(_, p)| p == path) {
            return Err(OutputsError::Same {
                first: *first,
                second: *kind,
                path: path.clone(),
            });
        }
        output::check_writable(path).map_err(|source| OutputsError::Unusable {
            kind: *kind,
            source,
        })?;
    }
    Ok(())
}

/// Writes `result`'s tables: the main one to `csv`, its companions beside it; the paths.
pub fn write_tables(
    result: &dyn ExperimentResult,
    csv: &Path,
) -> Result<Vec<PathBuf>, OutputsError> {
    let completeness = result.completeness();
    let mut written = Vec::new();
    for table in result.tables() {
        let path = output::table_path(csv, table.companion);
        output::write_csv(&path, completeness, table)?;
        written.push(path);
    }
    Ok(written)
}

/// Draws `result`'s figure and writes it to `png`.
pub fn write_figure(result: &dyn ExperimentResult, png: &Path) -> Result<(), OutputsError> {
    Ok(crate::figures::write_png(&result.figure()?, png)?)
}

/// Writes `result`'s recording to `rrd`, its summary saying how complete it is.
pub fn write_result_recording(
    result: &dyn ExperimentResult,
    rrd: &Path,
) -> Result<(), OutputsError> {
    let status = completeness_status(result.completeness());
    Ok(write_recording(result, &result.title(), &status, rrd)?)
}

/// Writes `result`'s JSON document to `path`, if it has one; whether it had.
pub fn write_json(result: &dyn ExperimentResult, path: &Path) -> Result<bool, OutputsError> {
    match result.json() {
        Some(document) => write_document(&document, path).map(|()| true),
        None => Ok(false),
    }
}

/// Writes a result's JSON document (its [`ExperimentResult::json`]) to `path`, as
/// [`write_json`] does.
pub fn write_document(document: &serde_json::Value, path: &Path) -> Result<(), OutputsError> {
    output::write_text(path, &(serde_json::to_string_pretty(document)? + "\n"))?;
    Ok(())
}

/// The files of a shard's part, beside the experiment's CSV `NAME.csv`:
/// `NAME.shard-K-of-N.{csv,rrd,part}` (and the companion tables beside its CSV).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PartFiles {
    /// The part's rows.
    pub csv: PathBuf,
    /// The part's recording.
    pub rrd: PathBuf,
    /// The part itself, for `merge`.
    pub part: PathBuf,
}

impl PartFiles {
    /// The files of shard `shard` of the experiment whose CSV is `csv`.
    pub fn new(csv: &Path, shard: Shard) -> Self {
        let stem = csv.with_extension("");
        let named = |ext: &str| {
            let mut name = stem.as_os_str().to_owned();
            name.push(format!(".shard-{}-of-{}.{ext}", shard.index, shard.count));
            PathBuf::from(name)
        };
        Self {
            csv: named("csv"),
            rrd: named("rrd"),
            part: named("part"),
        }
    }

    /// The shard's checkpoint, beside its part: `NAME.shard-K-of-N.checkpoint`.
    pub fn checkpoint(&self) -> PathBuf {
        self.part.with_extension("checkpoint")
    }

    /// Checks, before any work, that every file of the part can be written.
    pub fn check(&self, experiment: &dyn Plan) -> Result<(), OutputError> {
        let mut files = vec![self.csv.clone(), self.rrd.clone(), self.part.clone()];
        for companion in experiment.companion_tables() {
            files.push(output::companion_path(&self.csv, companion));
        }
        files
            .iter()
            .try_for_each(|path| output::check_writable(path))
    }

    /// Writes a shard's part, then its rows and its recording (the experiment assembled from
    /// the shard's units alone, the others missing, its summary saying which part of which
    /// experiment it is); the paths written.
    pub fn write<E: Divisible>(
        &self,
        experiment: &E,
        run: ShardRun<E::Unit>,
    ) -> Result<Vec<PathBuf>, OutputsError> {
        run.write(&self.part)?;
        let header = run.header.clone();
        self.write_rows(&header, &run.into_result(experiment))
    }

    /// [`PartFiles::write`] of a shard whose own result is at hand already (`result`, from
    /// [`ShardRun::result`]: a watched shard has shown it).
    pub fn write_assembled<U: Serialize>(
        &self,
        run: &ShardRun<U>,
        result: &dyn ExperimentResult,
    ) -> Result<Vec<PathBuf>, OutputsError> {
        run.write(&self.part)?;
        self.write_rows(&run.header, result)
    }

    /// The shard's rows and recording from its own `result`, then the part's path: the paths.
    fn write_rows(
        &self,
        header: &PartHeader,
        result: &dyn ExperimentResult,
    ) -> Result<Vec<PathBuf>, OutputsError> {
        let mut written = Vec::new();
        for table in result.tables() {
            let path = output::table_path(&self.csv, table.companion);
            output::write_annotated_csv(&path, &header.csv_comments(), header.completeness, table)?;
            written.push(path);
        }
        write_recording(result, &result.title(), &header.status(), &self.rrd)?;
        written.push(self.rrd.clone());
        written.push(self.part.clone());
        Ok(written)
    }
}
