//! The recording of a family of sweeps: each member's curves as a sweep's, under the entity
//! `sweep/<ic> <family>=<value>/…`, against the swept parameter.

use super::SweepFamilyResult;
use crate::experiments::sweep::recording::{log_sweep, sweep_layout};
use crate::experiments::sweep::SweepResult;
use crate::recording::blueprint::ExperimentLayout;
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for SweepFamilyResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        for (value, r) in &self.members {
            log_sweep(rec, r, &self.member_prefix(*value))?;
        }
        Ok(())
    }

    fn layout(&self) -> ExperimentLayout {
        let sweeps: Vec<(String, &SweepResult)> = self
            .members
            .iter()
            .map(|(value, r)| (self.member_prefix(*value), r))
            .collect();
        sweep_layout(self.param, &sweeps)
    }
}
