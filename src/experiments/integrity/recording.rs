//! The recording of an integrity study: `integrity/safe_fraction`, `integrity/gim`,
//! `integrity/lim` and `integrity/if` on the parameter's timeline, and `integrity/map`, each
//! value's basin as an RGB image (capsizing cells black) at that value of the timeline, so
//! that the erosion plays as the timeline does.

use super::{IntegrityResult, MEASURE_NAMES};
use crate::analysis::regime::Regime;
use crate::model::Param;
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::results::{parameter_tick, parameter_timeline, scalar_series, series_view};
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for IntegrityResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_integrity(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        integrity_layout(self.spec.range.param)
    }
}

/// Logs an integrity study: its curves and every value's basin map on the parameter's
/// timeline.
fn log_integrity(rec: &RecordingStream, r: &IntegrityResult) -> RecordingStreamResult<()> {
    let timeline = r.spec.range.param;

    for (name, _, read) in MEASURE_NAMES {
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
                Regime::Capsized | Regime::Diverged
            );
            let colour = if capsized {
                [0, 0, 0]
            } else {
                colours[c.attractor]
            };
            let pixel = (nv - 1 - c.j) * nu + c.i;
            rgb[3 * pixel..3 * pixel + 3].copy_from_slice(&colour);
        }
        rec.set_time_sequence(parameter_timeline(timeline), parameter_tick(p.value));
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
fn integrity_layout(param: Param) -> ExperimentLayout {
    ExperimentLayout {
        timeline: parameter_timeline(param).to_string(),
        views: vec![
            series_view(
                &format!(
                    "safe fraction, GIM, LIM, IF against {}",
                    parameter_timeline(param)
                ),
                &MEASURE_NAMES.map(|(name, ..)| format!("integrity/{name}")),
            ),
            ExperimentView::Spatial2D {
                name: "The basin at the cursor's value (capsize black)".to_owned(),
                origin: "integrity/map".to_owned(),
            },
        ],
    }
}
