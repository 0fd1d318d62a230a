//! Stroboscopic bifurcation diagrams: for each value of a parameter, the Poincaré points
//! (x, φ at t = k·2π/Ω) of the steady window (the paper's figure 8).
//!
//! Like the paper, every value starts from the same initial condition by default; with
//! `continuation` each value starts from the previous value's last stroboscopic section
//! (sequential, see [`super::sweep`] for the details, including the roll seed).

use super::sweep::{continued_state, run_point};
use super::{
    check_range, linspace, param_name, run_at, Completeness, Control, ExperimentError, NamedIc,
};
use crate::analysis::regime::Regime;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::{State, IC_A, PHI, X};
use crate::simulation::RunSpec;
use rayon::prelude::*;

/// What a bifurcation diagram computes.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationSpec {
    /// Parameters and run settings; the varied parameter is overwritten, `base.initial` unused.
    pub base: RunSpec,
    /// The parameter varied, one of [`crate::model::PARAM_NAMES`].
    pub param: &'static str,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values, `from` and `to` included.
    pub points: usize,
    /// The initial condition of every value (or of the first value, with continuation).
    pub ic: NamedIc,
    /// `false`: every value from `ic`, in parallel (the paper). `true`: each value from the
    /// previous value's final state, in `from` → `to` order, sequentially.
    pub continuation: bool,
    /// Continuation only: see [`super::sweep::SweepSpec::roll_seed`].
    pub roll_seed: f64,
}

impl BifurcationSpec {
    /// A diagram over `param` from IC A without continuation.
    pub fn new(
        base: RunSpec,
        param: &str,
        from: f64,
        to: f64,
        points: usize,
    ) -> Result<Self, ExperimentError> {
        let spec = Self {
            base,
            param: param_name(param)?,
            from,
            to,
            points,
            ic: NamedIc::new("A", IC_A),
            continuation: false,
            roll_seed: 1e-3,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// The parameter values in `from` → `to` order.
    pub fn values(&self) -> Vec<f64> {
        linspace(self.from, self.to, self.points)
    }

    /// The run at `value` from `initial`.
    pub fn run_spec(&self, value: f64, initial: State) -> RunSpec {
        run_at(&self.base, self.param, value, initial)
    }

    /// Checks the parameter, the range and the runs at both ends.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        param_name(self.param)?;
        check_range("bifurcation range", self.from, self.to, self.points)?;
        for v in [self.from, self.to] {
            self.run_spec(v, self.ic.state).validate()?;
        }
        Ok(())
    }
}

/// The stroboscopic points of one parameter value.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationColumn {
    /// The parameter value.
    pub value: f64,
    /// The (x, φ) of each steady section, in time order.
    pub points: Vec<(f64, f64)>,
    /// The regime of the run.
    pub regime: Regime,
    /// Its period, when periodic.
    pub period: Option<u32>,
    /// Pitch and roll amplitudes of the run.
    pub a1: f64,
    /// Roll amplitude.
    pub a2: f64,
}

/// A bifurcation diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationResult {
    /// What was computed.
    pub spec: BifurcationSpec,
    /// One column per value present, in `from` → `to` order.
    pub columns: Vec<BifurcationColumn>,
    /// Planned and present values.
    pub completeness: Completeness,
}

impl BifurcationResult {
    /// Every point as a row `(value, x, φ)`.
    pub fn rows(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.columns
            .iter()
            .flat_map(|c| c.points.iter().map(move |&(x, p)| (c.value, x, p)))
    }
}

fn column(value: f64, d: &Diagnosis) -> BifurcationColumn {
    BifurcationColumn {
        value,
        points: d
            .sections
            .iter()
            .map(|s| (s.state[X], s.state[PHI]))
            .collect(),
        regime: d.classification.regime,
        period: d.classification.period,
        a1: d.a1,
        a2: d.a2,
    }
}

/// Runs a bifurcation diagram on rayon's current pool.
pub fn run_bifurcation(
    spec: &BifurcationSpec,
    ctl: Control,
) -> Result<BifurcationResult, ExperimentError> {
    spec.validate()?;
    let planned = spec.points;
    ctl.progress.add_planned(planned as u64);
    let values = spec.values();
    let opts = DiagnosticsOptions::default();
    let columns: Vec<BifurcationColumn> = if spec.continuation {
        let mut state = spec.ic.state;
        let mut out = Vec::new();
        for &v in &values {
            let Some(d) = run_point(&spec.run_spec(v, state), &opts, &ctl) else {
                break;
            };
            out.push(column(v, &d));
            state = continued_state(&d, spec.ic.state, spec.roll_seed);
        }
        out
    } else {
        values
            .par_iter()
            .map(|&v| {
                run_point(&spec.run_spec(v, spec.ic.state), &opts, &ctl).map(|d| column(v, &d))
            })
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect()
    };
    Ok(BifurcationResult {
        spec: spec.clone(),
        completeness: Completeness {
            planned,
            present: columns.len(),
        },
        columns,
    })
}
