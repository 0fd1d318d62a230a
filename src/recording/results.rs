//! Recordings of the experiments' results: response curves, basins, bifurcation diagrams and
//! the paper's single runs, each as an `.rrd` file the Rerun viewer opens.
//!
//! Layout (a contract, like the run's):
//! - sweeps: `sweep/<ic>/a1`, `sweep/<ic>/a2` (and `sweep/<ic>/lyapunov`) as scalars on a
//!   sequence timeline named after the swept parameter, holding its value in millionths
//!   (ω2 = 0.46 is 460000), so the viewer plots the curves against the parameter;
//!   for fig 9's families the entity is `sweep/<ic> <family>=<value>/…`;
//! - basins: `basin/map`, a segmentation image (one pixel per cell, v increasing upwards)
//!   with an annotation context naming and colouring the attractors (the no-roll one
//!   yellow), and `basin/attractors`, a markdown table;
//! - atlases: per initial condition `atlas/<ic>/regime`, a segmentation image (one pixel per
//!   cell, the vertical parameter increasing upwards) with an annotation context naming the
//!   regimes (periodic motion by period), and `atlas/<ic>/a2`, the roll amplitude as an RGB
//!   heat map (viridis, its range in the legend); `atlas/legend`, a markdown note with the
//!   table of how many cells each kind of motion has;
//! - integrity studies: `integrity/safe_fraction`, `integrity/gim`, `integrity/lim` and
//!   `integrity/if` on the parameter's timeline, and `integrity/map`, each value's basin as an
//!   RGB image (capsizing cells black) at that value of the timeline, so that the erosion
//!   plays as the timeline does;
//! - bifurcation diagrams: `bifurcation/x` and `bifurcation/phi`, one scalar per stroboscopic
//!   point on the parameter's timeline, drawn as points;
//! - continuations of periodic orbits: `continuation/branch<b>/<n>/a1` and `…/a2`, the `n`-th
//!   stretch of branch `b` along which the parameter moves one way and the stability stays
//!   the same (named e.g. `branch 1, period 2, stable`; unstable stretches drawn thinner and
//!   lighter), on the parameter's timeline; `continuation/bifurcations/a1` and `…/a2`, one
//!   point per bifurcation; `continuation/table`, a markdown table of the bifurcations; with a
//!   sweep beside it, the sweep's curves as a sweep recording has them;
//! - single runs: `series/x`, `series/phi` on `t`, as `pitchroll run` writes them;
//! - every recording: `summary`, a markdown document with the title and how complete it is.

use super::blueprint::{send_experiment_layout, ExperimentLayout, ExperimentView};
use super::logger::{time_to_nanos, TIME};
use super::{paths, Recording, RecordingError, Sinks};
use crate::experiments::atlas::AtlasResult;
use crate::experiments::basin::BasinResult;
use crate::experiments::bifurcation::BifurcationResult;
use crate::experiments::integrity::IntegrityResult;
use crate::experiments::orbit_continuation::OrbitContinuationResult;
use crate::experiments::shard::PartHeader;
use crate::experiments::sweep::SweepResult;
use crate::experiments::timeseries::TimeSeriesResult;
use crate::experiments::{Completeness, ExperimentResult};
use crate::model::{Param, PHI, X};
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};
use std::path::Path;

/// A parameter value as the integer of its timeline: millionths.
pub fn parameter_tick(value: f64) -> i64 {
    (value * 1e6).round() as i64
}

fn scalar_series(
    rec: &RecordingStream,
    path: &str,
    timeline: Param,
    points: &[(f64, f64)],
) -> RecordingStreamResult<()> {
    if points.is_empty() {
        return Ok(());
    }
    rec.send_columns(
        path,
        [TimeColumn::new_sequence(
            timeline.name(),
            points.iter().map(|(v, _)| parameter_tick(*v)),
        )],
        rerun::Scalars::new(points.iter().map(|(_, y)| *y)).columns_of_unit_batches()?,
    )
}

/// Logs a sweep's curves under `sweep/<prefix><label>/…`.
pub(crate) fn log_sweep(
    rec: &RecordingStream,
    r: &SweepResult,
    prefix: &str,
) -> RecordingStreamResult<()> {
    let timeline = r.spec.range.param;
    for (n, label) in r.labels().iter().enumerate() {
        let rows: Vec<_> = r.curve(label).collect();
        let base = format!("sweep/{prefix}{label}");
        // IC A (the first curve) as dots, the others as crosses.
        let marker = if n == 0 {
            rerun::components::MarkerShape::Circle
        } else {
            rerun::components::MarkerShape::Cross
        };
        for (name, values) in [
            (
                "a1",
                rows.iter().map(|r| (r.value, r.a1)).collect::<Vec<_>>(),
            ),
            ("a2", rows.iter().map(|r| (r.value, r.a2)).collect()),
            (
                "lyapunov",
                rows.iter()
                    .filter_map(|r| r.lyapunov.map(|l| (r.value, l)))
                    .collect(),
            ),
        ] {
            let path = format!("{base}/{name}");
            if values.is_empty() {
                continue;
            }
            rec.log_static(
                path.as_str(),
                &rerun::SeriesPoints::new()
                    .with_markers([marker])
                    .with_names([format!("{name} ({prefix}{label})")])
                    .with_marker_sizes([3.0]),
            )?;
            scalar_series(rec, &path, timeline, &values)?;
        }
    }
    Ok(())
}

/// Logs a basin's map, its annotation context and its attractor table.
pub(crate) fn log_basin(rec: &RecordingStream, r: &BasinResult) -> RecordingStreamResult<()> {
    let (width, height) = (r.spec.u.points, r.spec.v.points);
    // Class 0 is a cell not computed (an interrupted basin); attractor k is class k + 1.
    let class_of = |id: usize| u8::try_from(id + 1).unwrap_or(u8::MAX);
    let mut classes = vec![0u8; width * height];
    for cell in &r.cells {
        // Row 0 of the image is the top: the largest v.
        classes[(height - 1 - cell.j) * width + cell.i] = class_of(cell.attractor);
    }
    let colours = r.attractor_colours();
    let descriptions: Vec<rerun::datatypes::AnnotationInfo> = std::iter::once(not_computed())
        .chain(r.attractors.iter().map(|a| {
            let [red, green, blue] = colours[a.id];
            rerun::datatypes::AnnotationInfo {
                id: u16::from(class_of(a.id)),
                label: Some(format!("#{} {}", a.id, a.description).into()),
                color: Some(rerun::datatypes::Rgba32::from_rgb(red, green, blue)),
            }
        }))
        .collect();
    // On the timeline with the map: a live basin's attractors change as it fills in.
    rec.set_time_sequence(CELLS, r.completeness.present as i64);
    rec.log("basin", &rerun::AnnotationContext::new(descriptions))?;
    rec.log(
        "basin/map",
        &rerun::SegmentationImage::new(
            classes,
            rerun::components::ImageFormat::segmentation(
                [width as u32, height as u32],
                rerun::datatypes::ChannelDatatype::U8,
            ),
        ),
    )?;
    let mut table = format!(
        "# Attractors\n\nPlane ({u}, {v}): {u} from {} to {} ({} cells), {v} from {} to {} ({} \
         cells; up in the image).\n\n| id | attractor | cells | share |\n|---|---|---|---|\n",
        r.spec.u.from,
        r.spec.u.to,
        width,
        r.spec.v.from,
        r.spec.v.to,
        height,
        u = r.spec.u.name(),
        v = r.spec.v.name(),
    );
    for a in &r.attractors {
        table.push_str(&format!(
            "| {} | {} | {} | {:.1} % |\n",
            a.id,
            a.description,
            a.cells,
            100.0 * a.fraction
        ));
    }
    let (u, v) = (r.spec.u.name(), r.spec.v.name());
    log_cell_labels(
        rec,
        "basin/cells",
        (width, height),
        r.cells.iter().map(|c| {
            let a = &r.attractors[c.attractor];
            (
                (c.i, c.j),
                colours[a.id],
                format!(
                    "{u} = {}, {v} = {}: #{} {}",
                    short(c.u),
                    short(c.v),
                    a.id,
                    a.description
                ),
            )
        }),
    )?;
    rec.log(
        "basin/attractors",
        &rerun::TextDocument::new(table).with_media_type(rerun::MediaType::markdown()),
    )
}

/// Class 0 of a map: a cell not (yet) computed, dark grey.
fn not_computed() -> rerun::datatypes::AnnotationInfo {
    rerun::datatypes::AnnotationInfo {
        id: 0,
        label: Some("not computed (yet)".into()),
        color: Some(rerun::datatypes::Rgba32::from_rgb(45, 45, 45)),
    }
}

/// The timeline of the experiments whose data is not against a parameter (basins, atlases):
/// the number of cells present when the data was logged. A file holds one row, at the
/// experiment's end; a live experiment's images fill in along it.
pub const CELLS: &str = "cells";

/// The most cells whose values [`log_cell_labels`] labels: 200 × 200. The labels cost about
/// 500 bytes a cell while the recording is written; beyond, the map alone, so that a large
/// basin's memory stays that of its result.
pub const MAX_LABELLED_CELLS: usize = 40_000;

/// A grid value for people: six decimals at most, trailing zeros dropped (`0.020690`, `-0.6`).
fn short(v: f64) -> String {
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
fn log_cell_labels(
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

/// Logs a bifurcation diagram's points on the parameter's timeline.
pub(crate) fn log_bifurcation(
    rec: &RecordingStream,
    r: &BifurcationResult,
) -> RecordingStreamResult<()> {
    let timeline = r.spec.range.param;
    for (path, pick) in [("bifurcation/x", 0usize), ("bifurcation/phi", 1)] {
        let points: Vec<(f64, f64)> = r
            .rows()
            .map(|(value, x, phi)| (value, if pick == 0 { x } else { phi }))
            .collect();
        rec.log_static(
            path,
            &rerun::SeriesPoints::new()
                .with_markers([rerun::components::MarkerShape::Circle])
                .with_marker_sizes([1.5]),
        )?;
        // Several points share a parameter value: one row per point keeps them all.
        scalar_series(rec, path, timeline, &points)?;
    }
    Ok(())
}

/// Logs a time series as `series/x` and `series/phi` on `t`.
pub(crate) fn log_timeseries(
    rec: &RecordingStream,
    r: &TimeSeriesResult,
) -> RecordingStreamResult<()> {
    for (path, index) in [(paths::SERIES_X, X), (paths::SERIES_PHI, PHI)] {
        rec.send_columns(
            path,
            [TimeColumn::new_duration_nanos(
                TIME,
                r.t.iter().map(|&t| time_to_nanos(t)),
            )],
            rerun::Scalars::new(r.states.iter().map(|y| y[index])).columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

fn log_summary(
    rec: &RecordingStream,
    title: &str,
    completeness: Completeness,
    part: Option<&PartHeader>,
) -> RecordingStreamResult<()> {
    let status = match part {
        Some(h) if h.completeness.is_complete() => {
            format!("{}\n\n```json\n{}\n```", h.describe(), h.spec)
        }
        Some(h) => format!(
            "**{}** (interrupted)\n\n```json\n{}\n```",
            h.describe(),
            h.spec
        ),
        None if completeness.is_complete() => completeness.to_string(),
        None => format!("**{completeness}** (interrupted)"),
    };
    rec.log_static(
        paths::SUMMARY,
        &rerun::TextDocument::new(format!("# {title}\n\n{status}\n"))
            .with_media_type(rerun::MediaType::markdown()),
    )
}

/// Writes an experiment's result to an `.rrd` file (under a temporary name until complete):
/// its layout, its summary, and its data. The result of one shard's units (`part`) says so in
/// its summary, with the experiment's full spec and its hash.
pub fn write_result(
    result: &dyn ExperimentResult,
    path: &Path,
    part: Option<&PartHeader>,
) -> Result<(), RecordingError> {
    let sinks = Sinks {
        rrd: Some(path.to_owned()),
        ..Sinks::default()
    };
    let title = result.title();
    let recording = Recording::open(&sinks, &title)?;
    let rec = &recording.stream;
    send_experiment_layout(rec, &result.layout())?;
    log_summary(rec, &title, result.completeness(), part)?;
    result.record(rec)?;
    recording.finish().into_result()
}

/// Starts a live experiment's stream with its layout (that of `empty`, its result before any
/// point) and a summary saying it has started.
pub fn start_live(
    rec: &RecordingStream,
    empty: &dyn ExperimentResult,
) -> RecordingStreamResult<()> {
    send_experiment_layout(rec, &empty.layout())?;
    log_running(rec, &empty.title(), "starting")
}

/// Logs a live experiment's points so far (`partial`, its result with the points not yet run
/// missing), and its progress in its summary.
pub fn log_live(
    rec: &RecordingStream,
    partial: &dyn ExperimentResult,
    progress: &str,
) -> RecordingStreamResult<()> {
    log_running(rec, &partial.title(), progress)?;
    partial.record(rec)
}

/// Ends a live experiment's stream with its result, as its file has it.
pub fn finish_live(
    rec: &RecordingStream,
    result: &dyn ExperimentResult,
) -> RecordingStreamResult<()> {
    log_summary(rec, &result.title(), result.completeness(), None)?;
    result.record(rec)
}

fn log_running(rec: &RecordingStream, title: &str, progress: &str) -> RecordingStreamResult<()> {
    rec.log_static(
        paths::SUMMARY,
        &rerun::TextDocument::new(format!("# {title}\n\n**running**: {progress}\n"))
            .with_media_type(rerun::MediaType::markdown()),
    )
}

fn series_view(name: &str, entities: &[String]) -> ExperimentView {
    ExperimentView::Series {
        name: name.to_owned(),
        entities: entities.to_vec(),
    }
}

/// The layout of sweeps' curves, each under its entity prefix (`""`, or `"f1=0.002 "` for a
/// family), against `param`.
pub(crate) fn sweep_layout(param: Param, sweeps: &[(String, &SweepResult)]) -> ExperimentLayout {
    let each = |what: &str| -> Vec<String> {
        sweeps
            .iter()
            .flat_map(|(prefix, r)| {
                r.labels()
                    .into_iter()
                    .map(move |label| format!("sweep/{prefix}{label}/{what}"))
            })
            .collect()
    };
    ExperimentLayout {
        timeline: param.name().to_owned(),
        views: vec![
            series_view(&format!("a1 = max |x| against {param}"), &each("a1")),
            series_view(&format!("a2 = max |φ| against {param}"), &each("a2")),
        ],
    }
}

/// The layout of a bifurcation diagram over `param`.
pub(crate) fn bifurcation_layout(param: Param) -> ExperimentLayout {
    ExperimentLayout {
        timeline: param.name().to_owned(),
        views: vec![
            series_view(
                &format!("x at t = k·2π/Ω against {param}"),
                &["bifurcation/x".to_owned()],
            ),
            series_view(
                &format!("φ at t = k·2π/Ω against {param}"),
                &["bifurcation/phi".to_owned()],
            ),
        ],
    }
}

/// The layout of a basin: the map and the attractor table.
pub(crate) fn basin_layout() -> ExperimentLayout {
    ExperimentLayout {
        timeline: CELLS.to_owned(),
        views: vec![
            ExperimentView::Image {
                name: "Basins of attraction".to_owned(),
                origin: "basin".to_owned(),
            },
            ExperimentView::Document {
                name: "Attractors".to_owned(),
                origin: "basin/attractors".to_owned(),
            },
        ],
    }
}

/// The layout of a time series: pitch and roll against `t`.
pub(crate) fn timeseries_layout() -> ExperimentLayout {
    ExperimentLayout {
        timeline: TIME.to_owned(),
        views: vec![
            series_view("Pitch x(t)", &[paths::SERIES_X.to_owned()]),
            series_view("Roll φ(t) [rad]", &[paths::SERIES_PHI.to_owned()]),
        ],
    }
}

/// The stretches of a branch logged as one series each: `(entity, name, stable, points)`,
/// the parameter moving one way and the stability the same along each (a series is drawn in
/// the order of its timeline).
fn continuation_stretches(r: &OrbitContinuationResult) -> Vec<(String, String, bool, Vec<usize>)> {
    let mut out = Vec::new();
    for b in r.branches() {
        let stable = |i: usize| b.points[i].orbit.stable();
        let mut stretches: Vec<Vec<usize>> = Vec::new();
        let mut current = vec![0];
        for i in 1..b.points.len() {
            let last = current[current.len() - 1];
            let changed = stable(last) != stable(i);
            let turned = current.len() >= 2 && {
                let before = b.points[current[current.len() - 2]].value;
                let (at, next) = (b.points[last].value, b.points[i].value);
                (next - at) * (at - before) < 0.0
            };
            if changed || turned {
                stretches.push(std::mem::replace(&mut current, vec![last]));
            }
            current.push(i);
        }
        stretches.push(current);
        for (n, stretch) in stretches.into_iter().enumerate() {
            if stretch.is_empty() || b.points.is_empty() {
                continue;
            }
            let here = stable(stretch[stretch.len() - 1]);
            out.push((
                format!("continuation/branch{}/{n}", b.id),
                format!(
                    "branch {}, period {}, {}",
                    b.id,
                    b.period,
                    if here { "stable" } else { "unstable" }
                ),
                here,
                stretch,
            ));
        }
    }
    out
}

/// Logs a continuation's branches and bifurcations on the parameter's timeline.
pub(crate) fn log_orbit_continuation(
    rec: &RecordingStream,
    r: &OrbitContinuationResult,
) -> RecordingStreamResult<()> {
    let timeline = r.spec.param;
    for (entity, name, stable, indices) in continuation_stretches(r) {
        let branch: usize = entity["continuation/branch".len()..]
            .split('/')
            .next()
            .and_then(|id| id.parse().ok())
            .unwrap_or(0);
        let b = &r.branches()[branch];
        let colour = crate::palette::period(b.period);
        let [red, green, blue] = if stable {
            colour
        } else {
            colour.map(|c| ((u16::from(c) + 2 * 235) / 3) as u8)
        };
        for what in ["a1", "a2"] {
            let path = format!("{entity}/{what}");
            rec.log_static(
                path.as_str(),
                &rerun::SeriesLines::new()
                    .with_names([name.as_str()])
                    .with_colors([rerun::Color::from_rgb(red, green, blue)])
                    .with_widths([if stable { 2.5 } else { 1.0 }]),
            )?;
            let points: Vec<(f64, f64)> = indices
                .iter()
                .map(|&i| {
                    let p = &b.points[i];
                    (p.value, if what == "a1" { p.orbit.a1 } else { p.orbit.a2 })
                })
                .collect();
            scalar_series(rec, &path, timeline, &points)?;
        }
    }
    for what in ["a1", "a2"] {
        let path = format!("continuation/bifurcations/{what}");
        rec.log_static(
            path.as_str(),
            &rerun::SeriesPoints::new()
                .with_names(["bifurcations"])
                .with_colors([rerun::Color::from_rgb(0, 0, 0)])
                .with_markers([rerun::components::MarkerShape::Diamond])
                .with_marker_sizes([5.0]),
        )?;
        let points: Vec<(f64, f64)> = r
            .bifurcations()
            .iter()
            .map(|f| (f.value, if what == "a1" { f.orbit.a1 } else { f.orbit.a2 }))
            .collect();
        scalar_series(rec, &path, timeline, &points)?;
    }
    if let Some(sweep) = &r.sweep {
        log_sweep(rec, sweep, "")?;
    }
    let sym = r.spec.param.symbol();
    let mut table = format!(
        "# Bifurcations\n\n| # | kind | {sym} | branch | period | a2 | multipliers |\n|---|---|---|---|---|---|---|\n"
    );
    for (i, f) in r.bifurcations().iter().enumerate() {
        let ms: Vec<String> = f
            .orbit
            .multipliers
            .iter()
            .map(|m| format!("{:.4}{:+.4}i", m.re, m.im))
            .collect();
        table.push_str(&format!(
            "| {i} | {} | {:.7} | {} | {} | {:.4} | {} |\n",
            f.kind,
            f.value,
            f.branch,
            f.period,
            f.orbit.a2,
            ms.join(", ")
        ));
    }
    table.push_str(&format!("\n```\n{}```\n", r.summary()));
    rec.log_static(
        "continuation/table",
        &rerun::TextDocument::new(table).with_media_type(rerun::MediaType::markdown()),
    )
}

/// The layout of a continuation: a1 and a2 of every branch against the parameter, and the
/// table of bifurcations.
pub(crate) fn orbit_continuation_layout(r: &OrbitContinuationResult) -> ExperimentLayout {
    let param = r.spec.param;
    let stretches = continuation_stretches(r);
    let labels = r
        .sweep
        .as_ref()
        .map(SweepResult::labels)
        .unwrap_or_default();
    let each = |what: &str| -> Vec<String> {
        stretches
            .iter()
            .map(|(entity, ..)| format!("{entity}/{what}"))
            .chain([format!("continuation/bifurcations/{what}")])
            .chain(labels.iter().map(|label| format!("sweep/{label}/{what}")))
            .collect()
    };
    ExperimentLayout {
        timeline: param.name().to_owned(),
        views: vec![
            series_view(
                &format!("a1 of the periodic orbits against {param}"),
                &each("a1"),
            ),
            series_view(
                &format!("a2 of the periodic orbits against {param}"),
                &each("a2"),
            ),
            ExperimentView::Document {
                name: "Bifurcations".to_owned(),
                origin: "continuation/table".to_owned(),
            },
        ],
    }
}

/// Logs an atlas's maps, one pair per initial condition.
pub(crate) fn log_atlas(rec: &RecordingStream, r: &AtlasResult) -> RecordingStreamResult<()> {
    let (width, height) = (r.spec.x.points, r.spec.y.points);
    // The segmentation classes: the figure's atlas classes, numbered from 1.
    let class_of = crate::experiments::atlas::AtlasCell::class;
    let mut note = String::from("# Atlas\n\n");
    for label in r.labels() {
        let mut ids = vec![0u8; width * height];
        let mut heat = vec![0u8; 3 * width * height];
        let cells: Vec<_> = r.of(label).collect();
        let (lo, hi) = cells
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(c.a2), hi.max(c.a2))
            });
        let span = if hi > lo { hi - lo } else { 1.0 };
        for c in &cells {
            // Row 0 of the image is the top: the largest y.
            let pixel = (height - 1 - c.j) * width + c.i;
            ids[pixel] = (class_of(c) + 1) as u8;
            let colour = crate::palette::heat((c.a2 - lo) / span);
            heat[3 * pixel..3 * pixel + 3].copy_from_slice(&colour);
        }
        let format = rerun::components::ImageFormat::segmentation(
            [width as u32, height as u32],
            rerun::datatypes::ChannelDatatype::U8,
        );
        rec.set_time_sequence(CELLS, r.completeness.present as i64);
        rec.log(
            format!("atlas/{label}/regime"),
            &rerun::SegmentationImage::new(ids, format),
        )?;
        rec.log(
            format!("atlas/{label}/a2"),
            &rerun::Image::from_rgb24(heat, [width as u32, height as u32]),
        )?;
        let (x, y) = (r.spec.x.param.name(), r.spec.y.param.name());
        for what in ["regime", "a2"] {
            log_cell_labels(
                rec,
                &format!("atlas/{label}/{what}/cells"),
                (width, height),
                cells.iter().map(|c| {
                    let period = c
                        .period
                        .map_or_else(String::new, |p| format!(", period {p}"));
                    let colour = if what == "regime" {
                        crate::experiments::atlas::MOTION_CLASSES[class_of(c)].0
                    } else {
                        crate::palette::heat((c.a2 - lo) / span)
                    };
                    (
                        (c.i, c.j),
                        colour,
                        format!(
                            "{x} = {}, {y} = {}: {}{period}, a1 = {:.4}, a2 = {:.4}",
                            short(c.x),
                            short(c.y),
                            c.regime,
                            c.a1,
                            c.a2
                        ),
                    )
                }),
            )?;
        }
        note.push_str(&format!(
            "IC {label}: a2 from {lo:.4} (dark) to {hi:.4} (yellow).\n\n"
        ));
    }
    let descriptions: Vec<rerun::datatypes::AnnotationInfo> = std::iter::once(not_computed())
        .chain(
            crate::experiments::atlas::MOTION_CLASSES
                .iter()
                .enumerate()
                .map(|(k, (colour, name))| rerun::datatypes::AnnotationInfo {
                    id: (k + 1) as u16,
                    label: Some((*name).into()),
                    color: Some(rerun::datatypes::Rgba32::from_rgb(
                        colour[0], colour[1], colour[2],
                    )),
                }),
        )
        .collect();
    rec.log("atlas", &rerun::AnnotationContext::new(descriptions))?;
    // The table: the cells of each class, per IC.
    let labels = r.labels();
    note.push_str(&format!(
        "| motion | {} |\n|---|{}\n",
        labels
            .iter()
            .map(|l| format!("cells from IC {l}"))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(labels.len())
    ));
    for (k, (_, name)) in crate::experiments::atlas::MOTION_CLASSES.iter().enumerate() {
        let counts: Vec<usize> = labels
            .iter()
            .map(|l| r.of(l).filter(|c| class_of(c) == k).count())
            .collect();
        if counts.iter().any(|&n| n > 0) {
            let cells: Vec<String> = counts.iter().map(usize::to_string).collect();
            note.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
        }
    }
    let s = &r.spec;
    note.push_str(&format!(
        "\n{} from {} to {} ({} cells, left to right); {} from {} to {} ({} cells, upwards).\n",
        s.x.param.symbol(),
        s.x.from,
        s.x.to,
        width,
        s.y.param.symbol(),
        s.y.from,
        s.y.to,
        height
    ));
    rec.log(
        "atlas/legend",
        &rerun::TextDocument::new(note).with_media_type(rerun::MediaType::markdown()),
    )
}

/// The layout of an atlas: each IC's regime map and a2 map, and the legend.
pub(crate) fn atlas_layout(r: &AtlasResult) -> ExperimentLayout {
    let mut views: Vec<ExperimentView> = Vec::new();
    for label in r.labels() {
        views.push(ExperimentView::Image {
            name: format!("IC {label}: regime"),
            origin: format!("atlas/{label}/regime"),
        });
        views.push(ExperimentView::Image {
            name: format!("IC {label}: a2"),
            origin: format!("atlas/{label}/a2"),
        });
    }
    views.push(ExperimentView::Document {
        name: "Legend".to_owned(),
        origin: "atlas/legend".to_owned(),
    });
    ExperimentLayout {
        timeline: CELLS.to_owned(),
        views,
    }
}

/// Logs an integrity study: its curves and every value's basin map on the parameter's
/// timeline.
pub(crate) fn log_integrity(
    rec: &RecordingStream,
    r: &IntegrityResult,
) -> RecordingStreamResult<()> {
    let timeline = r.spec.range.param;

    for (name, _, read) in crate::experiments::integrity::MEASURE_NAMES {
        let points: Vec<(f64, f64)> = r
            .points
            .iter()
            .map(|p| (p.value, read(p)))
            .filter(|(_, y)| y.is_finite())
            .collect();
        scalar_series(rec, &format!("integrity/{name}"), timeline, &points)?;
    }
    for p in &r.points {
        let b = &p.basin;
        let (nu, nv) = (b.spec.u.points, b.spec.v.points);
        let colours = b.attractor_colours();
        let mut rgb = vec![0u8; 3 * nu * nv];
        for c in &b.cells {
            let capsized = matches!(
                b.attractors[c.attractor].regime,
                crate::analysis::regime::Regime::Capsized
                    | crate::analysis::regime::Regime::Diverged
            );
            let colour = if capsized {
                [0, 0, 0]
            } else {
                colours[c.attractor]
            };
            let pixel = (nv - 1 - c.j) * nu + c.i;
            rgb[3 * pixel..3 * pixel + 3].copy_from_slice(&colour);
        }
        rec.set_time_sequence(timeline.name(), parameter_tick(p.value));
        rec.log(
            "integrity/map",
            &rerun::Image::from_rgb24(rgb, [nu as u32, nv as u32]),
        )?;
    }
    rec.reset_time();
    Ok(())
}

/// The layout of an integrity study: the erosion curves and the basin map, on the
/// parameter's timeline.
pub(crate) fn integrity_layout(param: Param) -> ExperimentLayout {
    ExperimentLayout {
        timeline: param.name().to_owned(),
        views: vec![
            series_view(
                &format!("safe fraction, GIM, LIM, IF against {param}"),
                &crate::experiments::integrity::MEASURE_NAMES
                    .map(|(name, ..)| format!("integrity/{name}")),
            ),
            ExperimentView::Image {
                name: "The basin at the cursor's value (capsize black)".to_owned(),
                origin: "integrity/map".to_owned(),
            },
        ],
    }
}
