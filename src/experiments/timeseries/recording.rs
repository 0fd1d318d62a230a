//! The recording of a time series: `series/x`, `series/phi` on `t`, as `pitchroll run` writes
//! them.

use super::TimeSeriesResult;
use crate::model::{PHI, X};
use crate::recording::blueprint::ExperimentLayout;
use crate::recording::logger::{time_to_nanos, TIME};
use crate::recording::paths;
use crate::recording::results::series_view;
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

impl Record for TimeSeriesResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_timeseries(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        timeseries_layout()
    }
}

/// Logs a time series as `series/x` and `series/phi` on `t`.
fn log_timeseries(rec: &RecordingStream, r: &TimeSeriesResult) -> RecordingStreamResult<()> {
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

/// The layout of a time series: pitch and roll against `t`.
fn timeseries_layout() -> ExperimentLayout {
    ExperimentLayout {
        timeline: TIME.to_owned(),
        views: vec![
            series_view("Pitch x(t)", &[paths::SERIES_X.to_owned()]),
            series_view("Roll φ(t) [rad]", &[paths::SERIES_PHI.to_owned()]),
        ],
    }
}
