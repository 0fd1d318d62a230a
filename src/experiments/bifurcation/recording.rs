//! The recording of a bifurcation diagram: `bifurcation/x` and `bifurcation/phi`, one scalar
//! per stroboscopic point on the parameter's timeline, drawn as points.

use super::BifurcationResult;
use crate::model::Param;
use crate::recording::blueprint::ExperimentLayout;
use crate::recording::results::{parameter_timeline, scalar_series, series_view};
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for BifurcationResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_bifurcation(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        bifurcation_layout(self.spec.range.param)
    }
}

/// Logs a bifurcation diagram's points on the parameter's timeline.
fn log_bifurcation(rec: &RecordingStream, r: &BifurcationResult) -> RecordingStreamResult<()> {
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

/// The layout of a bifurcation diagram over `param`.
fn bifurcation_layout(param: Param) -> ExperimentLayout {
    ExperimentLayout {
        timeline: parameter_timeline(param).to_string(),
        views: vec![
            series_view(
                &format!("x at t = k·2π/Ω against {}", parameter_timeline(param)),
                &["bifurcation/x".to_owned()],
            ),
            series_view(
                &format!("φ at t = k·2π/Ω against {}", parameter_timeline(param)),
                &["bifurcation/phi".to_owned()],
            ),
        ],
    }
}
