//! The toolkit of experiments' recordings: how a result's recording is written ([`write_recording`])
//! or streamed while it runs ([`log_running`], [`log_summary`]), on which timelines, with
//! which summary; and the pieces results are recorded with — scalars against a parameter's
//! timeline ([`scalar_series`]), maps of cells with labels to hover ([`log_cell_labels`]),
//! the class of cells not computed yet ([`not_computed`]). It knows no experiment: each
//! experiment's result records itself by implementing [`Record`], in its own folder, where
//! its entities are described.
//!
//! What every experiment's recording holds: `summary`, a markdown document with the title
//! and how complete the result is; the layout of its views ([`ExperimentLayout`]) as the
//! recording's blueprint; its data, on the timeline the layout shows.

use super::blueprint::{send_experiment_layout, ExperimentLayout, ExperimentView};
use super::logger::{time_to_nanos, TIME};
use super::{paths, Recording, RecordingError, Sinks};
use crate::model::Param;
use crate::work::Completeness;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};
use std::path::Path;

/// A result that records itself (the hook every experiment's result implements in its own
/// folder; the command line and the library's writers require it).
pub trait Record {
    /// Logs the data into a recording (the layout and the summary are logged by the writer).
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()>;
    /// The viewer layout of the recording.
    fn layout(&self) -> ExperimentLayout;
}

/// A parameter value as the integer of its timeline: millionths.
pub fn parameter_tick(value: f64) -> i64 {
    (value * 1e6).round() as i64
}

/// A parameter's sequence timeline, on which experiments plot against it and a ramped run
/// follows it: its value in millionths ([`parameter_tick`]), which the name says where the
/// viewer shows it — `f1 in millionths` reads `#10 000` at f1 = 0.01.
pub fn parameter_timeline(param: Param) -> rerun::TimelineName {
    rerun::TimelineName::try_new(format!("{} in millionths", param.name()))
        .expect("a parameter's timeline has a name")
}

/// Logs `points` (value, y) as scalars at `path` on `param`'s timeline.
pub(crate) fn scalar_series(
    rec: &RecordingStream,
    path: &str,
    param: Param,
    points: &[(f64, f64)],
) -> RecordingStreamResult<()> {
    let ticks = points.iter().map(|(v, _)| parameter_tick(*v));
    let timeline = TimeColumn::new_sequence(parameter_timeline(param), ticks);
    send_scalars(rec, path, timeline, points)
}

/// Logs one stretch of a branch (of periodic orbits, or of a theory's fixed points) as
/// `ENTITY/a1` and `ENTITY/a2` against `param`: `points` are `(value, a1, a2)`; the series
/// named `name`, in the colour of `period` (the palette's), thinner and lighter where not
/// `stable`.
pub(crate) fn branch_stretch(
    rec: &RecordingStream,
    entity: &str,
    (name, period, stable): (&str, u32, bool),
    param: Param,
    points: &[(f64, f64, f64)],
) -> RecordingStreamResult<()> {
    let colour = crate::palette::period(period);
    let [red, green, blue] = if stable {
        colour
    } else {
        colour.map(|c| ((u16::from(c) + 2 * 235) / 3) as u8)
    };
    let style = rerun::SeriesLines::new()
        .with_names([name])
        .with_colors([rerun::Color::from_rgb(red, green, blue)])
        .with_widths([if stable { 2.5 } else { 1.0 }]);
    pitch_and_roll(rec, entity, &style, param, points)
}

/// Logs bifurcation points as `ENTITY/a1` and `ENTITY/a2` against `param`, black diamonds
/// named `bifurcations`: `points` are `(value, a1, a2)`.
pub(crate) fn bifurcation_points(
    rec: &RecordingStream,
    entity: &str,
    param: Param,
    points: &[(f64, f64, f64)],
) -> RecordingStreamResult<()> {
    let style = rerun::SeriesPoints::new()
        .with_names(["bifurcations"])
        .with_colors([rerun::Color::from_rgb(0, 0, 0)])
        .with_markers([rerun::components::MarkerShape::Diamond])
        .with_marker_sizes([5.0]);
    pitch_and_roll(rec, entity, &style, param, points)
}

/// Logs `(value, a1, a2)` points as the scalars `ENTITY/a1` and `ENTITY/a2` on `param`'s
/// timeline, each entity with `style` (static) first.
fn pitch_and_roll(
    rec: &RecordingStream,
    entity: &str,
    style: &impl rerun::AsComponents,
    param: Param,
    points: &[(f64, f64, f64)],
) -> RecordingStreamResult<()> {
    for what in ["a1", "a2"] {
        let path = format!("{entity}/{what}");
        rec.log_static(path.as_str(), style)?;
        let series: Vec<(f64, f64)> = points
            .iter()
            .map(|&(v, a1, a2)| (v, if what == "a1" { a1 } else { a2 }))
            .collect();
        scalar_series(rec, &path, param, &series)?;
    }
    Ok(())
}

/// Logs `points` (t, y) as scalars at `path` on the `t` timeline (model time, as a run's).
pub(crate) fn time_series(
    rec: &RecordingStream,
    path: &str,
    points: &[(f64, f64)],
) -> RecordingStreamResult<()> {
    let nanos = points.iter().map(|&(t, _)| time_to_nanos(t));
    send_scalars(
        rec,
        path,
        TimeColumn::new_duration_nanos(TIME, nanos),
        points,
    )
}

/// Logs the `y` of `points` as scalars at `path`, at the times of `timeline` (one a point).
fn send_scalars(
    rec: &RecordingStream,
    path: &str,
    timeline: TimeColumn,
    points: &[(f64, f64)],
) -> RecordingStreamResult<()> {
    if points.is_empty() {
        return Ok(());
    }
    let values = rerun::Scalars::new(points.iter().map(|&(_, y)| y));
    rec.send_columns(path, [timeline], values.columns_of_unit_batches()?)
}

/// Class 0 of a map: a cell not (yet) computed, dark grey.
pub(crate) fn not_computed() -> rerun::datatypes::AnnotationInfo {
    rerun::datatypes::AnnotationInfo {
        id: 0,
        label: Some("not computed (yet)".into()),
        color: Some(rerun::datatypes::Rgba32::from_rgb(45, 45, 45)),
    }
}

/// A map of attractors on a `width × height` grid: its segmentation image (cell `(i, j)` at
/// column `i`, row `j` from the bottom; class 0 a cell not computed, attractor `k` class
/// `k + 1`) from each cell's attractor, and the annotation context naming and colouring the
/// classes from each attractor's `(id, label, colour)`.
pub(crate) fn attractor_map(
    (width, height): (usize, usize),
    cells: impl Iterator<Item = ((usize, usize), usize)>,
    attractors: impl Iterator<Item = (usize, String, [u8; 3])>,
) -> (rerun::SegmentationImage, rerun::AnnotationContext) {
    let class_of = |id: usize| u8::try_from(id + 1).unwrap_or(u8::MAX);
    let mut classes = vec![0u8; width * height];
    for ((i, j), attractor) in cells {
        // Row 0 of the image is the top: the largest v.
        classes[(height - 1 - j) * width + i] = class_of(attractor);
    }
    let descriptions: Vec<rerun::datatypes::AnnotationInfo> = std::iter::once(not_computed())
        .chain(attractors.map(
            |(id, label, [red, green, blue])| rerun::datatypes::AnnotationInfo {
                id: u16::from(class_of(id)),
                label: Some(label.into()),
                color: Some(rerun::datatypes::Rgba32::from_rgb(red, green, blue)),
            },
        ))
        .collect();
    let image = rerun::SegmentationImage::new(
        classes,
        rerun::components::ImageFormat::segmentation(
            [width as u32, height as u32],
            rerun::datatypes::ChannelDatatype::U8,
        ),
    );
    (image, rerun::AnnotationContext::new(descriptions))
}

/// The timeline of the experiments whose data is not against a parameter (basins, atlases):
/// the number of cells present when the data was logged. A file holds one row, at the
/// experiment's end; a live experiment's images fill in along it.
pub const CELLS: &str = "cells";

/// The most cells whose values a map labels for hovering: 200 × 200. The labels cost about
/// 500 bytes a cell while the recording is written; beyond, the map alone, so that a large
/// basin's memory stays that of its result.
pub const MAX_LABELLED_CELLS: usize = 40_000;

/// A grid value for people: six decimals at most, trailing zeros dropped (`0.020690`, `-0.6`).
pub(crate) fn short(v: f64) -> String {
    let text = format!("{v:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

/// Logs the cells of a `width × height` map (cell `(i, j)` drawn at column `i`, row `j` from
/// the bottom) as points over the map's pixels, each in its pixel's colour and with a label
/// saying the cell's values: hovering a cell then shows them, not the pixel's indices. Maps of
/// more than [`MAX_LABELLED_CELLS`] cells get no points.
pub(crate) fn log_cell_labels(
    rec: &RecordingStream,
    path: &str,
    (width, height): (usize, usize),
    cells: impl ExactSizeIterator<Item = ((usize, usize), [u8; 3], String)>,
) -> RecordingStreamResult<()> {
    if width * height > MAX_LABELLED_CELLS {
        return Ok(());
    }
    let mut positions = Vec::with_capacity(cells.len());
    let mut colours = Vec::with_capacity(cells.len());
    let mut labels = Vec::with_capacity(cells.len());
    for ((i, j), [red, green, blue], label) in cells {
        // Pixel (i, height − 1 − j) spans [i, i + 1) × [row, row + 1): its centre.
        positions.push([i as f32 + 0.5, (height - 1 - j) as f32 + 0.5]);
        colours.push(rerun::components::Color::from_rgb(red, green, blue));
        labels.push(label);
    }
    rec.log(
        path,
        &rerun::Points2D::new(positions)
            .with_radii([0.5])
            .with_colors(colours)
            .with_labels(labels)
            .with_show_labels(false),
    )
}

/// How complete a result is, as its summary says it: `complete: 1600 points`, or in bold and
/// `(interrupted)` when it is not.
pub fn completeness_status(completeness: Completeness) -> String {
    if completeness.is_complete() {
        completeness.to_string()
    } else {
        format!("**{completeness}** (interrupted)")
    }
}

/// Logs the summary: `# title`, then `status` (markdown).
pub fn log_summary(rec: &RecordingStream, title: &str, status: &str) -> RecordingStreamResult<()> {
    rec.log_static(
        paths::SUMMARY,
        &rerun::TextDocument::new(format!("# {title}\n\n{status}\n"))
            .with_media_type(rerun::MediaType::markdown()),
    )
}

/// Writes a result's recording to an `.rrd` file (under a temporary name until complete): its
/// layout, its summary (`title`, then `status`) and its data.
pub fn write_recording(
    data: &dyn Record,
    title: &str,
    status: &str,
    path: &Path,
) -> Result<(), RecordingError> {
    let sinks = Sinks {
        rrd: Some(path.to_owned()),
        ..Sinks::default()
    };
    let recording = Recording::open(&sinks, title)?;
    let rec = &recording.stream;
    send_experiment_layout(rec, &data.layout())?;
    log_summary(rec, title, status)?;
    data.record(rec)?;
    recording.finish().into_result()
}

/// Logs a running experiment's summary: its title and its progress so far.
pub fn log_running(
    rec: &RecordingStream,
    title: &str,
    progress: &str,
) -> RecordingStreamResult<()> {
    log_summary(rec, title, &format!("**running**: {progress}"))
}

/// A view of scalars of `entities` against the layout's timeline.
pub(crate) fn series_view(name: &str, entities: &[String]) -> ExperimentView {
    ExperimentView::Series {
        name: name.to_owned(),
        entities: entities.to_vec(),
    }
}
