//! The recording of a sweep: `sweep/<ic>/a1`, `sweep/<ic>/a2` (and `sweep/<ic>/lyapunov`) as
//! scalars on the swept parameter's sequence timeline (the value in millionths: ω2 = 0.46 is
//! 460000), so the viewer plots the curves against the parameter; a view of each amplitude.

use super::SweepResult;
use crate::model::Param;
use crate::recording::blueprint::ExperimentLayout;
use crate::recording::results::{parameter_timeline, scalar_series, series_view};
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for SweepResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_sweep(rec, self, "")
    }

    fn layout(&self) -> ExperimentLayout {
        sweep_layout(self.spec.range.param, &[(String::new(), self)])
    }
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
        timeline: parameter_timeline(param).to_string(),
        views: vec![
            series_view(
                &format!("a1 = max |x| against {}", parameter_timeline(param)),
                &each("a1"),
            ),
            series_view(
                &format!("a2 = max |φ| against {}", parameter_timeline(param)),
                &each("a2"),
            ),
        ],
    }
}
