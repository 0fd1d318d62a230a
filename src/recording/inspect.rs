//! Reading a recording back without a viewer: the headless replay behind
//! `pitchroll inspect`.
//!
//! The file is decoded with the Rerun crate's own decoder and chunk store. [`inspect`] lists
//! every entity with its row count and time range and recomputes the paper's amplitudes from
//! the recorded series; [`read_series`] gives the recorded samples themselves, sorted by step.

use super::logger::{STEP, TIME};
use super::paths;
use super::results::CELLS;
use rerun::dataframe::external::re_chunk_store::external::re_chunk::Chunk;
use rerun::dataframe::external::re_chunk_store::{ChunkStore, ChunkStoreConfig};
use rerun::external::re_log_types::StoreKind;
use rerun::TimelineName;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A recording that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum InspectError {
    /// The file cannot be opened.
    #[error("cannot open {path}: {source}")]
    Open {
        /// The file asked for.
        path: PathBuf,
        /// Why not.
        source: std::io::Error,
    },
    /// The file is not a readable Rerun recording.
    #[error("{path} is not a readable Rerun recording: {why}")]
    Decode {
        /// The file asked for.
        path: PathBuf,
        /// The decoder's complaint.
        why: String,
    },
    /// The recording lacks what pitchroll writes.
    #[error("{path} holds no pitchroll series ({what} missing)")]
    NotARun {
        /// The file asked for.
        path: PathBuf,
        /// What was looked for.
        what: String,
    },
}

/// One entity of a recording: how many rows it has and over which model times.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EntityStats {
    /// The entity path.
    pub path: String,
    /// Rows logged on the timelines.
    pub rows: u64,
    /// Static rows (geometry, styles, documents: the same at every time).
    pub static_rows: u64,
    /// First and last time on the `t` timeline, in model time units.
    pub t_range: Option<[f64; 2]>,
}

/// What `pitchroll inspect` reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Inspection {
    /// The file inspected.
    pub file: PathBuf,
    /// Every entity of the recording, sorted by path.
    pub entities: Vec<EntityStats>,
    /// Samples of the series (rows of `series/x`).
    pub samples: u64,
    /// Largest |x| over the last `steady_fraction` of the recorded time span.
    pub a1: f64,
    /// Largest |φ| over the last `steady_fraction` of the recorded time span.
    pub a2: f64,
    /// The fraction of the recorded span the amplitudes are taken over.
    pub steady_fraction: f64,
    /// The recorded time span.
    pub t_range: [f64; 2],
}

/// The recorded samples of a run, sorted by step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordedSeries {
    /// Step numbers.
    pub steps: Vec<i64>,
    /// Model times.
    pub times: Vec<f64>,
    /// The values of `series/x`, `series/x_dot`, `series/phi`, `series/phi_dot`, aligned with
    /// `steps`.
    pub values: [Vec<f64>; 4],
}

struct Row {
    step: i64,
    t: f64,
    value: f64,
}

/// The file `path`, opened for reading.
fn open(path: &Path) -> Result<std::io::BufReader<std::fs::File>, InspectError> {
    std::fs::File::open(path)
        .map(std::io::BufReader::new)
        .map_err(|source| InspectError::Open {
            path: path.to_owned(),
            source,
        })
}

fn load(path: &Path) -> Result<ChunkStore, InspectError> {
    let stores =
        ChunkStore::from_rrd_reader(&ChunkStoreConfig::COMPACTION_DISABLED, &mut open(path)?)
            .map_err(|e| InspectError::Decode {
                path: path.to_owned(),
                why: format!("{e:#}"),
            })?;
    stores
        .into_iter()
        .find(|(id, _)| id.kind() == StoreKind::Recording)
        .map(|(_, store)| store)
        .ok_or_else(|| InspectError::NotARun {
            path: path.to_owned(),
            what: "a recording store".into(),
        })
}

fn nanos_to_time(nanos: i64) -> f64 {
    nanos as f64 * 1e-9
}

/// Reads the four series of a pitchroll recording, sorted by step.
pub fn read_series(path: &Path) -> Result<RecordedSeries, InspectError> {
    series_of(&load(path)?, path)
}

fn series_of(store: &ChunkStore, path: &Path) -> Result<RecordedSeries, InspectError> {
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let (t_name, step_name) = (
        TimelineName::from_static_str(TIME),
        TimelineName::from_static_str(STEP),
    );
    let mut columns: Vec<Vec<Row>> = Vec::with_capacity(4);
    for entity in paths::SERIES {
        let mut rows = Vec::new();
        for chunk in store.iter_physical_chunks() {
            if chunk.entity_path().to_string() != format!("/{entity}") || chunk.is_static() {
                continue;
            }
            let (Some(t), Some(step)) = (
                chunk.timelines().get(&t_name),
                chunk.timelines().get(&step_name),
            ) else {
                continue;
            };
            let values = chunk.iter_slices::<f64>(scalars);
            for ((&nanos, &step), value) in t.times_raw().iter().zip(step.times_raw()).zip(values) {
                if let Some(&value) = value.first() {
                    rows.push(Row {
                        step,
                        t: nanos_to_time(nanos),
                        value,
                    });
                }
            }
        }
        if rows.is_empty() {
            return Err(InspectError::NotARun {
                path: path.to_owned(),
                what: entity.into(),
            });
        }
        rows.sort_by_key(|r| r.step);
        columns.push(rows);
    }
    let mut series = RecordedSeries {
        steps: columns[0].iter().map(|r| r.step).collect(),
        times: columns[0].iter().map(|r| r.t).collect(),
        ..RecordedSeries::default()
    };
    for (i, rows) in columns.into_iter().enumerate() {
        series.values[i] = rows.into_iter().map(|r| r.value).collect();
    }
    Ok(series)
}

/// A value logged at an entity of an experiment recording, with the [`CELLS`] index it was
/// logged at (`None`: static, or logged on no such timeline).
#[derive(Debug, Clone, PartialEq)]
pub struct Logged<T> {
    /// The number of cells present when it was logged.
    pub cells: Option<i64>,
    /// The value.
    pub value: T,
}

/// The rows of `component` logged at `entity` (e.g. `basin/map`), sorted by their [`CELLS`]
/// index (static rows first, in the order they were logged), each row's pieces in one value.
/// Every row written is read, static rows that later ones replace too (a chunk store keeps
/// only the last of those): a live experiment's summaries as its progress went.
fn logged<S, T>(
    path: &Path,
    entity: &str,
    component: rerun::ComponentIdentifier,
    join: impl Fn(S::Item<'_>) -> T,
) -> Result<Vec<Logged<T>>, InspectError>
where
    S: rerun::dataframe::external::re_chunk_store::external::re_chunk::ChunkComponentSlicer,
{
    let cells = TimelineName::from_static_str(CELLS);
    let mut rows = Vec::new();
    for chunk in written_chunks(path, entity)? {
        let index: Vec<Option<i64>> = match chunk.timelines().get(&cells) {
            Some(t) => t.times_raw().iter().map(|&v| Some(v)).collect(),
            None => vec![None; chunk.num_rows()],
        };
        for (cells, value) in index.into_iter().zip(chunk.iter_slices::<S>(component)) {
            rows.push(Logged {
                cells,
                value: join(value),
            });
        }
    }
    rows.sort_by_key(|r| r.cells);
    Ok(rows)
}

/// Every chunk of the recording store of `path` at `entity`, in the order they were written.
fn written_chunks(path: &Path, entity: &str) -> Result<Vec<Chunk>, InspectError> {
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::external::re_log_types::LogMsg;
    let decode = |why: String| InspectError::Decode {
        path: path.to_owned(),
        why,
    };
    let entity = format!("/{entity}");
    let mut chunks = Vec::new();
    for msg in DecoderApp::decode_lazy(open(path)?) {
        if let LogMsg::ArrowMsg(store, arrow) = msg.map_err(|e| decode(format!("{e:#}")))? {
            if store.kind() != StoreKind::Recording {
                continue;
            }
            let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| decode(format!("{e:#}")))?;
            if chunk.entity_path().to_string() == entity {
                chunks.push(chunk);
            }
        }
    }
    Ok(chunks)
}

/// The pixel buffers of the segmentation images logged at `entity` (e.g. `basin/map`), in the
/// order of their [`CELLS`] index: a live experiment's map as it filled in.
pub fn segmentation_images(
    path: &Path,
    entity: &str,
) -> Result<Vec<Logged<Vec<u8>>>, InspectError> {
    logged::<&[u8], _>(
        path,
        entity,
        rerun::SegmentationImage::descriptor_buffer().component,
        |pieces| pieces.iter().flat_map(|b| b.iter().copied()).collect(),
    )
}

/// The texts of the text documents logged at `entity` (e.g. `basin/attractors`), in the
/// order of their [`CELLS`] index.
pub fn text_documents(path: &Path, entity: &str) -> Result<Vec<Logged<String>>, InspectError> {
    logged::<String, _>(
        path,
        entity,
        rerun::TextDocument::descriptor_text().component,
        |pieces| pieces.iter().map(|s| s.as_str()).collect(),
    )
}

/// How many rows were logged at `entity` on a timeline (static rows not counted): a live
/// experiment re-logs its points as they grow, a file holds each once.
pub fn rows_logged(path: &Path, entity: &str) -> Result<usize, InspectError> {
    let store = load(path)?;
    Ok(store
        .iter_physical_chunks()
        .filter(|c| !c.is_static() && c.entity_path().to_string() == format!("/{entity}"))
        .map(|c| c.num_rows())
        .sum())
}

/// Lists the entities of a recording and recomputes a1 and a2 from its series over the last
/// `steady_fraction` of the recorded time span.
pub fn inspect(path: &Path, steady_fraction: f64) -> Result<Inspection, InspectError> {
    let store = load(path)?;
    let t_name = TimelineName::from_static_str(TIME);
    let mut entities: BTreeMap<String, EntityStats> = BTreeMap::new();
    for chunk in store.iter_physical_chunks() {
        let name = chunk.entity_path().to_string();
        let stats = entities.entry(name.clone()).or_insert(EntityStats {
            path: name,
            rows: 0,
            static_rows: 0,
            t_range: None,
        });
        if chunk.is_static() {
            stats.static_rows += chunk.num_rows() as u64;
        } else {
            stats.rows += chunk.num_rows() as u64;
        }
        if let Some(t) = chunk.timelines().get(&t_name) {
            let range = t.time_range();
            let (lo, hi) = (
                nanos_to_time(range.min().as_i64()),
                nanos_to_time(range.max().as_i64()),
            );
            stats.t_range = Some(match stats.t_range {
                Some([a, b]) => [a.min(lo), b.max(hi)],
                None => [lo, hi],
            });
        }
    }
    let series = series_of(&store, path)?;
    let t_last = series.times.last().copied().unwrap_or(0.0);
    let t_first = series.times.first().copied().unwrap_or(0.0);
    let window_start = t_first + (t_last - t_first) * (1.0 - steady_fraction);
    let amplitude = |values: &[f64]| {
        series
            .times
            .iter()
            .zip(values)
            .filter(|(&t, _)| t >= window_start)
            .fold(0.0f64, |m, (_, v)| m.max(v.abs()))
    };
    Ok(Inspection {
        file: path.to_owned(),
        entities: entities.into_values().collect(),
        samples: series.steps.len() as u64,
        a1: amplitude(&series.values[0]),
        a2: amplitude(&series.values[2]),
        steady_fraction,
        t_range: [t_first, t_last],
    })
}
