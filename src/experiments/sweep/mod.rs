//! Frequency-response curves: the amplitudes a1, a2 (and regime, period, optionally the largest
//! Lyapunov exponent) against one parameter, as in the paper's figures 1, 6, 9, 10 and 11.
//!
//! Two ways to go through the parameter values ([`Tracking`]):
//!
//! - [`Tracking::None`] (the paper's way): every point starts from each of the given initial
//!   conditions; all `points × ics` runs are independent and run in parallel.
//! - [`Tracking::Up`] / [`Tracking::Down`] / [`Tracking::Both`]: the attractor is tracked
//!   through the parameter. A pass goes through the values in increasing (up) or decreasing
//!   (down) order; its first point starts from the first initial condition in `ics`, every
//!   further point from the previous point's last stroboscopic section (the details, the roll
//!   seed among them, in [`super::tracking`]). This follows one attractor until it disappears
//!   and so traces hysteresis and the jumps. A pass is sequential; the two passes of `Both`
//!   run side by side.

#[cfg(feature = "cli")]
pub(crate) mod command;
#[cfg(feature = "figures")]
mod figure;
#[cfg(feature = "recording")]
pub(crate) mod recording;
#[cfg(test)]
mod tests;

use super::runs::{run_points, settled_exponent, RunPoints, Schedule};
use super::tracking::{check_roll_seed, Pass, PassPoint, ROLL_SEED};
use super::ScanSetting;
use super::{settings, ExperimentError, ExperimentResult, ExperimentSpec, NamedIc, ParamRange};
use crate::analysis::regime::Regime;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::ship::ShipSpec;
use crate::model::State;
use crate::simulation::{Ending, ModelChoice, Run, RunSpec};
use crate::work::{columns, number, optional, Completeness, Table};
use std::fmt;
use std::str::FromStr;

/// How the points of a sweep get their initial state: from their initial conditions, or by
/// tracking the attractor from the previous point (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Tracking {
    /// Every point from each initial condition (the paper's way); runs in parallel.
    #[default]
    None,
    /// One pass in increasing parameter order, each point from the previous one's final state.
    Up,
    /// One pass in decreasing parameter order.
    Down,
    /// An up pass and a down pass (labelled `up` and `down`), run side by side.
    Both,
}

impl Tracking {
    /// The passes, in unit order: up (`true`) before down.
    fn directions(self) -> &'static [bool] {
        match self {
            Tracking::None => &[],
            Tracking::Up => &[true],
            Tracking::Down => &[false],
            Tracking::Both => &[true, false],
        }
    }
}

impl fmt::Display for Tracking {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Tracking::None => "none",
            Tracking::Up => "up",
            Tracking::Down => "down",
            Tracking::Both => "both",
        })
    }
}

impl FromStr for Tracking {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Tracking::None),
            "up" => Ok(Tracking::Up),
            "down" => Ok(Tracking::Down),
            "both" => Ok(Tracking::Both),
            _ => Err(format!(
                "unknown tracking '{s}': expected none, up, down or both"
            )),
        }
    }
}

/// What a sweep computes, unchecked; [`SweepSpec::validate`] makes it a [`Sweep`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepSpec {
    /// The run settings and parameters of every point; the varied parameter is overwritten
    /// and `base.initial` is not used (the initial states come from `ics`).
    pub base: RunSpec,
    /// The parameter varied and its values.
    pub range: ParamRange,
    /// Initial conditions; when tracking, only the first one is used, to start each pass.
    pub ics: Vec<NamedIc>,
    /// What to diagnose besides amplitudes and regime (the Lyapunov exponent, …).
    pub diagnostics: DiagnosticsOptions,
    /// How points get their initial state.
    #[serde(rename = "continuation")]
    pub tracking: Tracking,
    /// Tracking only: the roll angle (rad) given to a tracked state whose roll has died out,
    /// so that an unstable no-roll state can leave the invariant plane φ = φ̇ = 0.
    pub roll_seed: f64,
    /// The figure title, if not the default one naming the parameter and the fixed values.
    pub title: Option<String>,
    /// Draw the first-order theory's branches over the points (`--overlay`).
    #[serde(default)]
    pub overlay: bool,
    /// The ship whose runs these are, its righting curve and roll damping in place of the
    /// pendulum's (`None`: the paper's pendulum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ship: Option<ShipSpec>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since the sweep diagnoses its runs at whole forcing periods (`None`: the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

impl SweepSpec {
    /// A sweep over `range` from the paper's ICs A and B, without tracking or extra
    /// diagnostics.
    pub fn new(base: RunSpec, range: ParamRange) -> Self {
        Self {
            base,
            range,
            ics: NamedIc::paper(),
            diagnostics: DiagnosticsOptions::default(),
            tracking: Tracking::None,
            roll_seed: ROLL_SEED,
            title: None,
            overlay: false,
            ship: None,
            sea: None,
        }
    }

    /// Checks the range, the initial conditions and the runs, and returns the sweep.
    pub fn validate(&self) -> Result<Sweep, ExperimentError> {
        ExperimentError::periodic_only(
            "sweep",
            "stroboscopic sections for its early stop, its regime by period and its Lyapunov renormalisation",
            self.sea.as_ref(),
        )?;
        let base = self.range.check(&self.base)?;
        if self.ics.is_empty() {
            return Err(ExperimentError::setting(
                ScanSetting::InitialConditions,
                "(none)",
                "a sweep needs at least one",
            ));
        }
        check_roll_seed(self.roll_seed)?;
        if let (Some(ship), true) = (&self.ship, self.overlay) {
            return Err(ExperimentError::setting(
                ScanSetting::Option("ship"),
                format!("{:?}", ship.name),
                "the first-order theory (--overlay) is the paper pendulum's: its slow flow is \
                 not derived for a ship's curve",
            ));
        }
        let starts = self
            .ics
            .iter()
            .map(|ic| base.with_initial(ic.state))
            .collect::<Result<Vec<Run>, _>>()?;
        Ok(Sweep {
            spec: self.clone(),
            starts,
            values: self.range.values(),
            model: ModelChoice::of(self.ship.as_ref()),
        })
    }
}

/// A checked sweep, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    spec: SweepSpec,
    /// The run from each of `spec.ics`, at the base parameters.
    starts: Vec<Run>,
    /// The parameter's values, `from` → `to`.
    values: Vec<f64>,
    /// The model of the runs.
    model: ModelChoice,
}

impl Sweep {
    /// What it computes.
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// The parameter values, in the order `from` → `to`.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The run at parameter value `value` (one of [`Sweep::values`]) from initial condition
    /// number `ic`.
    pub fn run_at(&self, value: f64, ic: usize) -> Run {
        self.starts[ic].at(self.spec.range.param, value)
    }
}

run_points!(Sweep, SweepRow, SweepResult);

/// An independent sweep's runs are value-major (every IC at the first value, then at the
/// next); a tracked sweep's passes go up before down.
impl RunPoints for Sweep {
    type Point = SweepRow;
    type Result = SweepResult;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Sweep(self.spec.clone())
    }

    fn schedule(&self) -> Schedule {
        let points = self.spec.range.points;
        match self.spec.tracking {
            Tracking::None => Schedule::Independent {
                runs: points * self.spec.ics.len(),
            },
            tracking => Schedule::Passes {
                passes: tracking.directions().len(),
                length: points,
            },
        }
    }

    fn diagnostics(&self) -> DiagnosticsOptions {
        self.spec.diagnostics
    }

    fn model(&self) -> ModelChoice {
        self.model
    }

    fn typical_run(&self) -> &Run {
        &self.starts[0]
    }

    fn run_of(&self, index: usize) -> Run {
        let n_ic = self.spec.ics.len();
        self.run_at(self.values[index / n_ic], index % n_ic)
    }

    fn point_of(&self, index: usize, run: &Run, diagnosis: &Diagnosis) -> SweepRow {
        let label = &self.spec.ics[index % self.spec.ics.len()].label;
        let value = run.params().get(self.spec.range.param);
        SweepRow::new(value, label, run.initial(), diagnosis, (self.model, run))
    }

    fn pass(&self, pass: usize) -> Pass {
        let mut values = self.values.clone();
        values.sort_by(f64::total_cmp);
        if !self.spec.tracking.directions()[pass] {
            values.reverse();
        }
        Pass {
            first: self.starts[0],
            param: self.spec.range.param,
            values,
            roll_seed: self.spec.roll_seed,
        }
    }

    fn pass_point(&self, pass: usize, _step: usize, point: &PassPoint) -> SweepRow {
        let label = if self.spec.tracking.directions()[pass] {
            "up"
        } else {
            "down"
        };
        SweepRow::new(
            point.value,
            label,
            point.initial,
            &point.diagnosis,
            (self.model, &self.run_at(point.value, 0)),
        )
    }

    fn assemble(&self, rows: Vec<SweepRow>, completeness: Completeness) -> SweepResult {
        SweepResult {
            spec: self.spec.clone(),
            rows,
            completeness,
        }
    }
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepRow {
    /// The parameter value.
    pub value: f64,
    /// The initial condition's label (`A`, `B`, …), or `up` / `down` for a tracking pass.
    pub ic: String,
    /// Pitch amplitude: max |x| over the steady window.
    pub a1: f64,
    /// Roll amplitude: max |φ| over the steady window.
    pub a2: f64,
    /// The regime of the steady motion.
    pub regime: Regime,
    /// The period in forcing periods, for periodic motion.
    pub period: Option<u32>,
    /// Whether the roll mode is excited (from the classification).
    pub roll_excited: bool,
    /// Largest Lyapunov exponent, when asked for.
    pub lyapunov: Option<f64>,
    /// How far it is from converged: half the difference of its estimates over the steady
    /// window's two halves ([`crate::analysis::ExponentConvergence`]).
    #[serde(default)]
    pub lyapunov_uncertainty: Option<f64>,
    /// With the exponent, for a run that settled on a periodic orbit: the orbit's Floquet
    /// exponent, `ln|μ_max|` over its period (Newton from the run's last section), what the
    /// exponent converges to.
    #[serde(default)]
    pub floquet_exponent: Option<f64>,
    /// The harmonic amplitudes (x at Ω, φ at Ω/2, x's mean) over the steady window, where
    /// the run has them ([`Diagnosis::harmonics`]).
    #[serde(default)]
    pub harmonics: Option<crate::analysis::Harmonics>,
    /// How the run ended.
    pub ending: Ending,
    /// The time at which the run ended: `t_end`, or earlier on a capsize, a divergence or an
    /// early stop on a converged periodic orbit.
    pub ended_at: f64,
    /// The state the point started from.
    pub initial: State,
}

impl SweepRow {
    /// The row of `run` (of `model`, at the point's parameters) from `initial`; with the
    /// exponent, the settled orbit's Floquet exponent beside it.
    fn new(
        value: f64,
        ic: &str,
        initial: State,
        d: &Diagnosis,
        (model, run): (ModelChoice, &Run),
    ) -> Self {
        let floquet_exponent = settled_exponent(model, run, d);
        Self {
            value,
            ic: ic.to_string(),
            a1: d.a1,
            a2: d.a2,
            regime: d.classification.regime,
            period: d.classification.period,
            roll_excited: d.classification.roll_excited,
            lyapunov: d.lyapunov,
            lyapunov_uncertainty: d.lyapunov_convergence.map(|c| c.uncertainty()),
            floquet_exponent,
            harmonics: d.harmonics,
            ending: d.outcome.ending,
            ended_at: d.outcome.t_last,
            initial,
        }
    }
}

/// The rows of a sweep and how complete they are.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepResult {
    /// What was computed.
    pub spec: SweepSpec,
    /// Independent sweeps: ordered by value (in `from` → `to` order), then by IC in the order
    /// of `spec.ics`. Tracking: the up pass in increasing order, then the down pass in
    /// decreasing order (the order they were run).
    pub rows: Vec<SweepRow>,
    /// Planned and present points.
    pub completeness: Completeness,
}

impl SweepResult {
    /// The rows of one IC label (or tracking pass), in stored order.
    pub fn curve<'a>(&'a self, ic: &'a str) -> impl Iterator<Item = &'a SweepRow> + 'a {
        self.rows.iter().filter(move |r| r.ic == ic)
    }

    /// The labels present, in first-appearance order.
    pub fn labels(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in &self.rows {
            if !out.contains(&r.ic) {
                out.push(r.ic.clone());
            }
        }
        out
    }

    /// Whether the rows carry the Lyapunov exponent.
    pub fn has_exponent(&self) -> bool {
        self.spec.diagnostics.lyapunov || self.spec.diagnostics.lyapunov_spectrum
    }

    /// The default title: `a₁, a₂ vs ω₂ — <the other parameters>; T = …, dt = …`.
    pub fn default_title(spec: &SweepSpec) -> String {
        let param = spec.range.param;
        format!(
            "a₁, a₂{} vs {} — {}; {}",
            super::range::of_ship(spec.ship.as_ref()),
            param.symbol(),
            spec.base.params.except(&[param]),
            settings(&spec.base)
        )
    }

    /// The sweep's table:
    /// `value,ic,a1,a2,pitch_harmonic,roll_harmonic,pitch_mean,regime,period
    /// [,lyapunov,lyapunov_uncertainty,floquet_exponent],ended_at` (the harmonics empty where
    /// the run has none, the Floquet exponent where it settled on no periodic orbit).
    pub fn table(&self) -> Table<'_> {
        let lyapunov = self.has_exponent();
        let mut header = columns(&[
            "value",
            "ic",
            "a1",
            "a2",
            "pitch_harmonic",
            "roll_harmonic",
            "pitch_mean",
            "regime",
            "period",
        ]);
        if lyapunov {
            header.extend(columns(&[
                "lyapunov",
                "lyapunov_uncertainty",
                "floquet_exponent",
            ]));
        }
        header.push("ended_at".into());
        Table {
            companion: None,
            header,
            rows: Box::new(self.rows.iter().map(move |row| {
                let mut fields = vec![
                    number(row.value),
                    row.ic.clone(),
                    number(row.a1),
                    number(row.a2),
                    optional(row.harmonics.map(|h| number(h.pitch))),
                    optional(row.harmonics.map(|h| number(h.roll))),
                    optional(row.harmonics.map(|h| number(h.pitch_mean))),
                    row.regime.to_string(),
                    optional(row.period),
                ];
                if lyapunov {
                    fields.push(optional(row.lyapunov.map(number)));
                    fields.push(optional(row.lyapunov_uncertainty.map(number)));
                    fields.push(optional(row.floquet_exponent.map(number)));
                }
                fields.push(number(row.ended_at));
                fields
            })),
        }
    }
}

/// Each row where it lies (the parameter's value and the IC or pass), its amplitudes, its
/// regime and period and whether roll is excited.
impl super::verification::Verifiable for SweepResult {
    fn fates(&self) -> Vec<super::verification::PointFate> {
        let param = self.spec.range.param;
        self.rows
            .iter()
            .map(|r| super::verification::PointFate {
                at: format!("{} = {}, {}", param.name(), number(r.value), r.ic),
                a1: r.a1,
                a2: r.a2,
                fate: format!(
                    "{}{}",
                    r.regime.with_period(r.period),
                    if r.roll_excited { "" } else { ", no roll" }
                ),
            })
            .collect()
    }
}

impl ExperimentResult for SweepResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        self.spec
            .title
            .clone()
            .unwrap_or_else(|| Self::default_title(&self.spec))
    }

    fn tables(&self) -> Vec<Table<'_>> {
        vec![self.table()]
    }
}
