//! The recording of an atlas: per initial condition `atlas/<ic>/regime`, a segmentation image
//! (one pixel per cell, the vertical parameter increasing upwards) with an annotation context
//! naming the kinds of motion (periodic motion by period), and `atlas/<ic>/a2`, the roll
//! amplitude as an RGB heat map (viridis, its range in the legend), each with its cells as
//! labelled points to hover; `atlas/legend`, a markdown note with the table of how many cells
//! each kind of motion has. On the `cells` timeline, along which a live atlas fills in.

use super::{AtlasCell, AtlasResult, MOTION_CLASSES};
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::results::{log_cell_labels, not_computed, short, CELLS};
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for AtlasResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_atlas(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        atlas_layout(self)
    }
}

/// Logs an atlas's maps, one pair per initial condition, their annotation context and the
/// legend.
fn log_atlas(rec: &RecordingStream, r: &AtlasResult) -> RecordingStreamResult<()> {
    let mut note = String::from("# Atlas\n\n");
    for label in r.labels() {
        let (lo, hi) = log_maps(rec, r, label)?;
        note.push_str(&format!(
            "IC {label}: a2 from {lo:.4} (dark) to {hi:.4} (yellow).\n\n"
        ));
    }
    let descriptions: Vec<rerun::datatypes::AnnotationInfo> = std::iter::once(not_computed())
        .chain(
            MOTION_CLASSES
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
    note.push_str(&class_table(r));
    rec.log(
        "atlas/legend",
        &rerun::TextDocument::new(note).with_media_type(rerun::MediaType::markdown()),
    )
}

/// Logs the regime map and the a2 heat map from IC `label` (the segmentation classes are the
/// figure's kinds of motion, numbered from 1), with their labelled cells; the heat map's range.
fn log_maps(
    rec: &RecordingStream,
    r: &AtlasResult,
    label: &str,
) -> RecordingStreamResult<(f64, f64)> {
    let (width, height) = (r.spec.x.points, r.spec.y.points);
    let mut ids = vec![0u8; width * height];
    let mut heat = vec![0u8; 3 * width * height];
    let cells: Vec<&AtlasCell> = r.of(label).collect();
    let (lo, hi) = cells
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
            (lo.min(c.a2), hi.max(c.a2))
        });
    let span = if hi > lo { hi - lo } else { 1.0 };
    for c in &cells {
        // Row 0 of the image is the top: the largest y.
        let pixel = (height - 1 - c.j) * width + c.i;
        ids[pixel] = (c.class() + 1) as u8;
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
                let colour = if what == "regime" {
                    MOTION_CLASSES[c.class()].0
                } else {
                    crate::palette::heat((c.a2 - lo) / span)
                };
                (
                    (c.i, c.j),
                    colour,
                    format!(
                        "{x} = {}, {y} = {}: {}, a1 = {:.4}, a2 = {:.4}",
                        short(c.x),
                        short(c.y),
                        c.regime.with_period(c.period),
                        c.a1,
                        c.a2
                    ),
                )
            }),
        )?;
    }
    Ok((lo, hi))
}

/// The legend's table of the cells of each kind of motion per IC, and the axes.
fn class_table(r: &AtlasResult) -> String {
    let labels = r.labels();
    let mut note = format!(
        "| motion | {} |\n|---|{}\n",
        labels
            .iter()
            .map(|l| format!("cells from IC {l}"))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(labels.len())
    );
    for (k, (_, name)) in MOTION_CLASSES.iter().enumerate() {
        let counts: Vec<usize> = labels
            .iter()
            .map(|l| r.of(l).filter(|c| c.class() == k).count())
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
        s.x.points,
        s.y.param.symbol(),
        s.y.from,
        s.y.to,
        s.y.points
    ));
    note
}

/// The layout of an atlas: each IC's regime map and a2 map, and the legend.
fn atlas_layout(r: &AtlasResult) -> ExperimentLayout {
    let mut views: Vec<ExperimentView> = Vec::new();
    for label in r.labels() {
        views.push(ExperimentView::Spatial2D {
            name: format!("IC {label}: regime"),
            origin: format!("atlas/{label}/regime"),
        });
        views.push(ExperimentView::Spatial2D {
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
