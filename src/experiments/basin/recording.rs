//! The recording of a basin: `basin/map`, a segmentation image (one pixel per cell, v
//! increasing upwards) with an annotation context naming and colouring the attractors (the
//! no-roll one yellow), the cells as labelled points over it (hovering shows a cell's values),
//! and `basin/attractors`, a markdown table; on the `cells` timeline, along which a live
//! basin fills in.

use super::BasinResult;
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::results::{attractor_map, log_cell_labels, short, CELLS};
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for BasinResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_basin(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        basin_layout()
    }
}

/// Logs a basin's map, its annotation context and its attractor table.
fn log_basin(rec: &RecordingStream, r: &BasinResult) -> RecordingStreamResult<()> {
    let (width, height) = (r.spec.u.points, r.spec.v.points);
    let colours = r.attractor_colours();
    let (map, annotations) = attractor_map(
        (width, height),
        r.cells
            .iter()
            .map(|cell| ((cell.i, cell.j), cell.attractor)),
        r.attractors
            .iter()
            .map(|a| (a.id, format!("#{} {}", a.id, a.description), colours[a.id])),
    );
    // On the timeline with the map: a live basin's attractors change as it fills in.
    rec.set_time_sequence(CELLS, r.completeness.present as i64);
    rec.log("basin", &annotations)?;
    rec.log("basin/map", &map)?;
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

/// The layout of a basin: the map and the attractor table.
fn basin_layout() -> ExperimentLayout {
    ExperimentLayout {
        timeline: CELLS.to_owned(),
        views: vec![
            ExperimentView::Spatial2D {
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
