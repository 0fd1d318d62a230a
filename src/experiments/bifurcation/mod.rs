//! Stroboscopic bifurcation diagrams: for each value of a parameter, the Poincaré points
//! (x, φ at t = k·2π/Ω) of the steady window (the paper's figure 8).
//!
//! Like the paper, every value starts from the same initial condition by default; with
//! `tracking` each value starts from the previous value's last stroboscopic section (one
//! sequential pass, see [`super::tracking`] for the details, including the roll seed).

#[cfg(feature = "cli")]
pub(crate) mod command;
#[cfg(feature = "figures")]
mod figure;
#[cfg(feature = "recording")]
mod recording;

use super::runs::{kept_sections, run_points, RunPoints, Schedule};
use super::tracking::{check_roll_seed, Pass, PassPoint, ROLL_SEED};
use super::{settings, ExperimentError, ExperimentResult, ExperimentSpec, NamedIc, ParamRange};
use crate::analysis::regime::Regime;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::ship::ShipSpec;
use crate::model::{IC_A, PHI, X};
use crate::simulation::{ModelChoice, Run, RunSpec};
use crate::work::{columns, Completeness, Table};

/// What a bifurcation diagram computes, unchecked; [`BifurcationSpec::validate`] makes it a
/// [`Bifurcation`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BifurcationSpec {
    /// Parameters and run settings; the varied parameter is overwritten, `base.initial` unused.
    pub base: RunSpec,
    /// The parameter varied and its values.
    pub range: ParamRange,
    /// The initial condition of every value (or of the first value, when tracking).
    pub ic: NamedIc,
    /// `false`: every value from `ic`, in parallel (the paper). `true`: each value from the
    /// previous value's final state, in `from` → `to` order, sequentially.
    #[serde(rename = "continuation")]
    pub tracking: bool,
    /// Tracking only: the roll given to a tracked state whose roll has died out (see
    /// [`super::sweep::SweepSpec::roll_seed`]).
    pub roll_seed: f64,
    /// End each run once it has converged on a periodic orbit (see
    /// [`DiagnosticsOptions::early_stop`]); `false` runs every value to `t_end`.
    pub early_stop: bool,
    /// The figure title, if not the default one.
    pub title: Option<String>,
    /// The ship whose runs these are, its righting curve and roll damping in place of the
    /// pendulum's (`None`: the paper's pendulum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ship: Option<ShipSpec>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since the diagram plots the stroboscopic sections (`None`: the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

impl BifurcationSpec {
    /// A diagram over `range` from IC A, every value from it.
    pub fn new(base: RunSpec, range: ParamRange) -> Self {
        Self {
            base,
            range,
            ic: NamedIc::new("A", IC_A),
            tracking: false,
            roll_seed: ROLL_SEED,
            early_stop: true,
            title: None,
            ship: None,
            sea: None,
        }
    }

    /// Checks the range and the runs, and returns the diagram.
    pub fn validate(&self) -> Result<Bifurcation, ExperimentError> {
        ExperimentError::periodic_only(
            "bifurcation",
            "stroboscopic sections: its diagram plots them",
            self.sea.as_ref(),
        )?;
        let base = self.range.check(&self.base)?;
        check_roll_seed(self.roll_seed)?;
        let start = base.with_initial(self.ic.state)?;
        Ok(Bifurcation {
            spec: self.clone(),
            start,
            values: self.range.values(),
            model: ModelChoice::of(self.ship.as_ref()),
        })
    }
}

/// A checked bifurcation diagram, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Bifurcation {
    spec: BifurcationSpec,
    start: Run,
    /// The parameter's values, `from` → `to`.
    values: Vec<f64>,
    /// The model of the runs.
    model: ModelChoice,
}

impl Bifurcation {
    /// What it computes.
    pub fn spec(&self) -> &BifurcationSpec {
        &self.spec
    }

    /// The run at `value` (one of the range's values) from the initial condition.
    pub fn run_at(&self, value: f64) -> Run {
        self.start.at(self.spec.range.param, value)
    }
}

run_points!(Bifurcation, BifurcationColumn, BifurcationResult);

/// Every value is a run of its own, or, tracked, the one pass.
impl RunPoints for Bifurcation {
    type Point = BifurcationColumn;
    type Result = BifurcationResult;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Bifurcation(self.spec.clone())
    }

    fn schedule(&self) -> Schedule {
        let points = self.spec.range.points;
        if self.spec.tracking {
            Schedule::Passes {
                passes: 1,
                length: points,
            }
        } else {
            Schedule::Independent { runs: points }
        }
    }

    /// Amplitudes and sections, with the early stop or not.
    fn model(&self) -> ModelChoice {
        self.model
    }

    fn diagnostics(&self) -> DiagnosticsOptions {
        DiagnosticsOptions {
            early_stop: self.spec.early_stop,
            ..DiagnosticsOptions::default()
        }
    }

    fn typical_run(&self) -> &Run {
        &self.start
    }

    /// A column holds the sections the diagnosis keeps.
    fn point_bytes(&self) -> f64 {
        std::mem::size_of::<BifurcationColumn>() as f64
            + kept_sections(&self.diagnostics(), &self.start)
                * std::mem::size_of::<(f64, f64)>() as f64
    }

    fn run_of(&self, index: usize) -> Run {
        self.run_at(self.values[index])
    }

    fn point_of(&self, _index: usize, run: &Run, diagnosis: &Diagnosis) -> BifurcationColumn {
        column(run.params().get(self.spec.range.param), diagnosis)
    }

    fn pass(&self, _pass: usize) -> Pass {
        Pass {
            first: self.start,
            param: self.spec.range.param,
            values: self.values.clone(),
            roll_seed: self.spec.roll_seed,
        }
    }

    fn pass_point(&self, _pass: usize, _step: usize, point: &PassPoint) -> BifurcationColumn {
        column(point.value, &point.diagnosis)
    }

    fn assemble(
        &self,
        columns: Vec<BifurcationColumn>,
        completeness: Completeness,
    ) -> BifurcationResult {
        BifurcationResult {
            spec: self.spec.clone(),
            columns,
            completeness,
        }
    }
}

/// The stroboscopic points of one parameter value.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BifurcationColumn {
    /// The parameter value.
    pub value: f64,
    /// The (x, φ) of each steady section, in time order.
    pub points: Vec<(f64, f64)>,
    /// The regime of the run.
    pub regime: Regime,
    /// Its period, when periodic.
    pub period: Option<u32>,
    /// Pitch amplitude of the run.
    pub a1: f64,
    /// Roll amplitude of the run.
    pub a2: f64,
}

/// A bifurcation diagram.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// Each column where it lies, its run's amplitudes, its regime and period.
impl super::verification::Verifiable for BifurcationResult {
    fn fates(&self) -> Vec<super::verification::PointFate> {
        let param = self.spec.range.param;
        self.columns
            .iter()
            .map(|c| super::verification::PointFate {
                at: format!("{} = {}", param.name(), crate::work::number(c.value)),
                a1: c.a1,
                a2: c.a2,
                fate: c.regime.with_period(c.period),
            })
            .collect()
    }
}

impl ExperimentResult for BifurcationResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        s.title.clone().unwrap_or_else(|| {
            let param = s.range.param;
            format!(
                "stroboscopic x and φ{} vs {} (t = k·2π/Ω) — {}; {}; IC {}",
                super::range::of_ship(s.ship.as_ref()),
                param.symbol(),
                s.base.params.except(&[param]),
                settings(&s.base),
                s.ic.label
            )
        })
    }

    /// `value,x,phi`, one row per stroboscopic point.
    fn tables(&self) -> Vec<Table<'_>> {
        vec![Table {
            companion: None,
            header: columns(&["value", "x", "phi"]),
            rows: Box::new(self.rows().map(|(v, x, p)| {
                vec![
                    crate::work::number(v),
                    crate::work::number(x),
                    crate::work::number(p),
                ]
            })),
        }]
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
