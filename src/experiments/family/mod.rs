//! A family of sweeps over the same parameter range that differ in one more parameter (the
//! paper's fig 9: roll amplitude against c1, one curve per f1).

#[cfg(feature = "figures")]
mod figure;
#[cfg(feature = "recording")]
mod recording;

use super::sweep::{Sweep, SweepResult, SweepSpec};
use super::{Experiment, ExperimentError, ExperimentResult, Plan, ScanSetting};
use crate::model::Param;
use crate::work::{Completeness, Control, Estimate, Table};
use rayon::prelude::*;

/// What a family computes, unchecked; [`SweepFamilySpec::validate`] makes it a
/// [`SweepFamily`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFamilySpec {
    /// The parameter that differs between the members.
    pub family: Param,
    /// Each member's value of that parameter, and its sweep (whose base parameters carry that
    /// value). Their initial conditions' labels name the member in the CSV (`A f1=0.002`).
    pub members: Vec<(f64, SweepSpec)>,
    /// The figure title.
    pub title: String,
}

impl SweepFamilySpec {
    /// Checks every member, and returns the family.
    pub fn validate(&self) -> Result<SweepFamily, ExperimentError> {
        let Some((_, first)) = self.members.first() else {
            return Err(ExperimentError::setting(
                ScanSetting::Members,
                "(none)",
                "a family needs at least one sweep",
            ));
        };
        let param = first.range.param;
        let mut members = Vec::with_capacity(self.members.len());
        for (value, spec) in &self.members {
            if spec.range.param != param {
                return Err(ExperimentError::setting(
                    ScanSetting::Members,
                    spec.range.param,
                    format!("every member must sweep the same parameter, {param}"),
                ));
            }
            members.push((*value, spec.validate()?));
        }
        Ok(SweepFamily {
            family: self.family,
            param,
            members,
            title: self.title.clone(),
        })
    }
}

/// A checked family, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFamily {
    family: Param,
    param: Param,
    members: Vec<(f64, Sweep)>,
    title: String,
}

impl Plan for SweepFamily {
    fn planned(&self) -> usize {
        self.members.iter().map(|(_, s)| s.planned()).sum()
    }

    fn estimate(&self) -> Estimate {
        self.members.iter().map(|(_, s)| s.estimate()).sum()
    }
}

impl Experiment for SweepFamily {
    type Result = SweepFamilyResult;

    /// Runs every member's points as one parallel batch; the results in member order.
    fn run(&self, ctl: Control) -> SweepFamilyResult {
        let members: Vec<(f64, SweepResult)> = self
            .members
            .par_iter()
            .map(|(v, s)| (*v, s.run(ctl)))
            .collect();
        let completeness = members.iter().map(|(_, r)| r.completeness).sum();
        SweepFamilyResult {
            family: self.family,
            param: self.param,
            members,
            title: self.title.clone(),
            completeness,
        }
    }
}

/// The curves of a family.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepFamilyResult {
    /// The parameter that differs between the members.
    pub family: Param,
    /// The parameter every member sweeps.
    pub param: Param,
    /// Each member's value and its sweep's result.
    pub members: Vec<(f64, SweepResult)>,
    /// The figure title.
    pub title: String,
    /// Planned and present points over all members.
    pub completeness: Completeness,
}

impl SweepFamilyResult {
    /// The entity prefix of one member in recordings: `f1=0.002 `.
    pub fn member_prefix(&self, value: f64) -> String {
        format!("{}={value} ", self.family)
    }
}

impl ExperimentResult for SweepFamilyResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        self.title.clone()
    }

    /// One sweep table (the columns of [`SweepResult::table`]) holding every member, whose
    /// `ic` column names the member.
    fn tables(&self) -> Vec<Table<'_>> {
        let Some((_, first)) = self.members.first() else {
            return Vec::new();
        };
        let mut table = first.table();
        table.rows = Box::new(self.members.iter().flat_map(|(_, r)| r.table().rows));
        vec![table]
    }
}
