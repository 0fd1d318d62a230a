//! `pitchroll theory`: the first-order theory of the 2:1 internal resonance
//! ([`crate::theory`]) over a parameter range — the slow flow's roll-free and coupled
//! branches with their stability, and its flips, folds and Hopf points — and, with
//! `--simulate`, the slow flow integrated in time beside the model's own envelope
//! ([`EnvelopeSpec`]).
//!
//! ```
//! use pitchroll::experiments::theory::TheorySpec;
//! use pitchroll::experiments::{Experiment, ParamRange};
//! use pitchroll::{Control, Param, Params};
//!
//! // Fig 1a's range: where the roll-free response loses stability, in closed form.
//! let spec = TheorySpec::new(Params::default(), ParamRange::new(Param::Omega2, 0.40, 0.60, 401));
//! let result = spec.validate()?.run(Control::default());
//! assert_eq!(result.bifurcations.len(), 2);
//! # Ok::<(), pitchroll::experiments::ExperimentError>(())
//! ```

#[cfg(feature = "cli")]
pub(crate) mod command;
mod envelope;
#[cfg(feature = "figures")]
pub(crate) mod figure;
#[cfg(feature = "recording")]
mod recording;
#[cfg(test)]
mod tests;

pub use envelope::{Envelope, EnvelopeResult, EnvelopeSample, EnvelopeSpec};

use super::live::Watchable;
use super::{Experiment, ExperimentError, ExperimentResult, ParamRange, Plan};
use crate::model::{Params, State};
use crate::simulation::RunSpec;
use crate::theory::{self, FixedPoint, TheoryBifurcation};
use crate::work::{columns, number, Completeness, Control, Estimate, Table};

/// The number of values `pitchroll theory` computes the branches at by default.
pub const THEORY_POINTS: usize = 401;

/// What the theory is computed over, unchecked; [`TheorySpec::validate`] checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TheorySpec {
    /// The parameters (the varied one is set from the range).
    pub params: Params,
    /// The parameter varied and its values.
    pub range: ParamRange,
    /// The figure title, if not the default one.
    pub title: Option<String>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since the slow flow averages over the forcing's period (`None`:
    /// the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

impl TheorySpec {
    /// The theory over `range`, the other parameters those of `params`.
    pub fn new(params: Params, range: ParamRange) -> Self {
        Self {
            params,
            range,
            title: None,
            sea: None,
        }
    }

    /// Checks the range and the parameters at both ends.
    pub fn validate(&self) -> Result<Theory, ExperimentError> {
        ExperimentError::periodic_only(
            "theory",
            "a harmonic forcing: the slow flow averages over its period",
            self.sea.as_ref(),
        )?;
        self.range
            .check(&RunSpec::paper(self.params, State::zeros()))?;
        Ok(Theory { spec: self.clone() })
    }

    /// The title of its result.
    pub fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| {
            let p = self.range.param;
            format!(
                "first-order theory: a₁, a₂ of the slow flow's fixed points vs {} — {}",
                p.symbol(),
                self.params.except(&[p]),
            )
        })
    }
}

/// A checked theory, ready to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct Theory {
    spec: TheorySpec,
}

/// The slow flow's fixed points at one value of the parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TheoryPoint {
    /// The parameter's value.
    pub value: f64,
    /// The roll-free fixed point, then the coupled ones that exist.
    pub fixed_points: Vec<FixedPoint>,
}

/// The theory's branches and bifurcations over the range.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TheoryResult {
    /// What was computed.
    pub spec: TheorySpec,
    /// The fixed points at each value, in the range's order.
    pub points: Vec<TheoryPoint>,
    /// The flips, folds and Hopf points within the range, in the parameter's order.
    pub bifurcations: Vec<TheoryBifurcation>,
    /// Every value present unless a stop came before the computation.
    pub completeness: Completeness,
}

impl Plan for Theory {
    fn planned(&self) -> usize {
        self.spec.range.points
    }

    /// No run: a closed form and a 4 × 4 eigenproblem per fixed point.
    fn estimate(&self) -> Estimate {
        Estimate {
            runs: 0,
            steps: 0.0,
            bytes: (self.spec.range.points * 3 * std::mem::size_of::<FixedPoint>()) as f64,
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        &["bifurcations"]
    }
}

impl Experiment for Theory {
    type Result = TheoryResult;

    fn run(&self, ctl: Control) -> TheoryResult {
        let spec = &self.spec;
        let planned = spec.range.points;
        ctl.progress.add_planned(planned as u64);
        if ctl.stopped() {
            return TheoryResult {
                spec: spec.clone(),
                points: Vec::new(),
                bifurcations: Vec::new(),
                completeness: Completeness {
                    planned,
                    present: 0,
                },
            };
        }
        let values = spec.range.values();
        let param = spec.range.param;
        let points = theory::fixed_points_over(&spec.params, param, &values)
            .into_iter()
            .zip(&values)
            .map(|(fixed_points, &value)| {
                ctl.progress.point_done();
                TheoryPoint {
                    value,
                    fixed_points,
                }
            })
            .collect();
        TheoryResult {
            spec: spec.clone(),
            points,
            bifurcations: theory::bifurcations_over(&spec.params, param, &values),
            completeness: Completeness {
                planned,
                present: planned,
            },
        }
    }
}

/// Computed in a moment: shown once, whole.
impl Watchable for Theory {
    fn run_watched(
        &self,
        ctl: Control,
        watch: &mut dyn FnMut(&TheoryResult, &str),
    ) -> TheoryResult {
        let result = self.run(ctl);
        watch(&result, "computed");
        result
    }

    fn title(&self) -> String {
        self.spec.title()
    }
}

/// One stretch of a branch of the theory: values along which the branch exists and keeps
/// its stability; consecutive stretches of a branch share the point where its stability
/// changes.
#[cfg(any(feature = "figures", feature = "recording"))]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Stretch {
    /// The branch.
    pub branch: crate::theory::Branch,
    /// Whether its fixed points are stable along it.
    pub stable: bool,
    /// `(value, a1, a2)` along it.
    pub points: Vec<(f64, f64, f64)>,
}

impl TheoryResult {
    /// Every branch's stretches, branch by branch in [`crate::theory::Branch::ALL`]'s order:
    /// what its figure draws and its recording logs.
    #[cfg(any(feature = "figures", feature = "recording"))]
    pub(crate) fn stretches(&self) -> Vec<Stretch> {
        let mut out = Vec::new();
        for branch in crate::theory::Branch::ALL {
            let mut current: Option<Stretch> = None;
            for p in &self.points {
                let Some(f) = p.fixed_points.iter().find(|f| f.branch == branch) else {
                    out.extend(current.take());
                    continue;
                };
                let point = (p.value, f.a1, f.a2);
                match &mut current {
                    Some(c) if c.stable == f.stable() => c.points.push(point),
                    _ => {
                        let last = current.as_ref().and_then(|c| c.points.last().copied());
                        out.extend(current.take());
                        current = Some(Stretch {
                            branch,
                            stable: f.stable(),
                            points: last.into_iter().chain([point]).collect(),
                        });
                    }
                }
            }
            out.extend(current);
        }
        out
    }

    /// A line per bifurcation, for people.
    pub fn summary(&self) -> String {
        let sym = self.spec.range.param.symbol();
        let mut out = String::new();
        for b in &self.bifurcations {
            out.push_str(&format!(
                "{} at {sym} = {:.7} on the {} branch: a1 = {:.5}, a2 = {:.5}\n",
                b.kind, b.value, b.branch, b.a1, b.a2
            ));
        }
        if self.bifurcations.is_empty() {
            out.push_str("no bifurcation of the slow flow in the range\n");
        }
        out
    }
}

impl ExperimentResult for TheoryResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        self.spec.title()
    }

    /// `value,branch,a1,a2,gamma1,gamma2,growth_rate,stable`, a row per fixed point, and the
    /// companion `bifurcations`: `kind,value,branch,a1,a2`.
    fn tables(&self) -> Vec<Table<'_>> {
        let points = Table {
            companion: None,
            header: columns(&[
                "value",
                "branch",
                "a1",
                "a2",
                "gamma1",
                "gamma2",
                "growth_rate",
                "stable",
            ]),
            rows: Box::new(self.points.iter().flat_map(|p| {
                p.fixed_points.iter().map(move |f| {
                    vec![
                        number(p.value),
                        f.branch.to_string(),
                        number(f.a1),
                        number(f.a2),
                        number(f.gamma1()),
                        number(f.gamma2()),
                        number(f.growth_rate()),
                        f.stable().to_string(),
                    ]
                })
            })),
        };
        let bifurcations = Table {
            companion: Some("bifurcations"),
            header: columns(&["kind", "value", "branch", "a1", "a2"]),
            rows: Box::new(self.bifurcations.iter().map(|b| {
                vec![
                    b.kind.to_string(),
                    number(b.value),
                    b.branch.to_string(),
                    number(b.a1),
                    number(b.a2),
                ]
            })),
        };
        vec![points, bifurcations]
    }

    fn report(&self) -> Option<String> {
        Some(self.summary())
    }

    fn json(&self) -> Option<serde_json::Value> {
        serde_json::to_value(self).ok()
    }
}
