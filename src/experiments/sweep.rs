//! Frequency-response curves: the amplitudes a1, a2 (and regime, period, optionally the largest
//! Lyapunov exponent) against one parameter, as in the paper's figures 1, 6, 9, 10 and 11.
//!
//! Two ways to go through the parameter values:
//!
//! - [`Continuation::None`] (the paper's way): every point starts from each of the given
//!   initial conditions; all `points × ics` runs are independent and run in parallel.
//! - [`Continuation::Up`] / [`Continuation::Down`] / [`Continuation::Both`]: parameter
//!   continuation. A pass goes through the values in increasing (up) or decreasing (down)
//!   order; its first point starts from the first initial condition in `ics`, every further
//!   point from the previous point's **last stroboscopic section** (the state at the last
//!   `t = k·2π/Ω` of its run, so the forcing phase is zero as at `t = 0`). This follows one
//!   attractor until it disappears and so traces hysteresis and the jumps. A pass is
//!   sequential; the two passes of `Both` run in parallel. Two details:
//!   * the no-roll plane φ = φ̇ = 0 is invariant, so a roll that has died out could never grow
//!     again. Like the small imperfections of a physical experiment, a continued state whose
//!     |φ| and |φ̇| are both below [`SweepSpec::roll_seed`] (default 1e-3 rad) gets
//!     φ = ±roll_seed before the next point;
//!   * after a capsized or diverged point the pass restarts from the first initial condition.

use super::{
    check_range, interrupted, linspace, param_name, run_at, Completeness, Control, ExperimentError,
    NamedIc,
};
use crate::analysis::regime::Regime;
use crate::analysis::{diagnose, Diagnosis, DiagnosticsOptions};
use crate::model::{State, PHI, PHI_DOT};
use crate::simulation::{Ending, RunSpec};
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;

/// How the points of a sweep get their initial state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Continuation {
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

impl fmt::Display for Continuation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Continuation::None => "none",
            Continuation::Up => "up",
            Continuation::Down => "down",
            Continuation::Both => "both",
        })
    }
}

impl FromStr for Continuation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Continuation::None),
            "up" => Ok(Continuation::Up),
            "down" => Ok(Continuation::Down),
            "both" => Ok(Continuation::Both),
            _ => Err(format!(
                "unknown continuation '{s}': expected none, up, down or both"
            )),
        }
    }
}

/// What a sweep computes.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The run settings and parameters of every point; the varied parameter is overwritten
    /// and `base.initial` is not used (the initial states come from `ics`).
    pub base: RunSpec,
    /// The parameter varied, one of [`crate::model::PARAM_NAMES`].
    pub param: &'static str,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values, `from` and `to` included.
    pub points: usize,
    /// Initial conditions; with continuation only the first one is used, to start each pass.
    pub ics: Vec<NamedIc>,
    /// What to diagnose besides amplitudes and regime (the Lyapunov exponent, …).
    pub diagnostics: DiagnosticsOptions,
    /// How points get their initial state.
    pub continuation: Continuation,
    /// Continuation only: the roll angle (rad) given to a continued state whose roll has died
    /// out, so that an unstable no-roll state can leave the invariant plane φ = φ̇ = 0.
    pub roll_seed: f64,
}

impl SweepSpec {
    /// A sweep of `param` from `from` to `to` in `points` values, from the paper's ICs A and B,
    /// without continuation or extra diagnostics.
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
            ics: NamedIc::paper(),
            diagnostics: DiagnosticsOptions::default(),
            continuation: Continuation::None,
            roll_seed: 1e-3,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// The parameter values, in the order `from` → `to`.
    pub fn values(&self) -> Vec<f64> {
        linspace(self.from, self.to, self.points)
    }

    /// The number of runs the sweep plans.
    pub fn planned(&self) -> usize {
        match self.continuation {
            Continuation::None => self.points * self.ics.len(),
            Continuation::Up | Continuation::Down => self.points,
            Continuation::Both => 2 * self.points,
        }
    }

    /// The run at parameter value `value` from state `initial`.
    pub fn run_spec(&self, value: f64, initial: State) -> RunSpec {
        run_at(&self.base, self.param, value, initial)
    }

    /// Checks the parameter name, the range, the initial conditions and every run.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        param_name(self.param)?;
        check_range("sweep range", self.from, self.to, self.points)?;
        if self.ics.is_empty() {
            return Err(ExperimentError::Range {
                what: "initial conditions",
                why: "a sweep needs at least one".into(),
            });
        }
        if !(self.roll_seed.is_finite() && self.roll_seed >= 0.0) {
            return Err(ExperimentError::Range {
                what: "roll seed",
                why: format!("{} must be a finite number >= 0", self.roll_seed),
            });
        }
        for v in [self.from, self.to] {
            for ic in &self.ics {
                self.run_spec(v, ic.state).validate()?;
            }
        }
        Ok(())
    }
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The parameter value.
    pub value: f64,
    /// The initial condition's label (`A`, `B`, …), or `up` / `down` for continuation.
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
    /// How the run ended.
    pub ending: Ending,
    /// The state the point started from.
    pub initial: State,
}

impl SweepRow {
    fn from_diagnosis(value: f64, ic: &str, initial: State, d: &Diagnosis) -> Self {
        Self {
            value,
            ic: ic.to_string(),
            a1: d.a1,
            a2: d.a2,
            regime: d.classification.regime,
            period: d.classification.period,
            roll_excited: d.classification.roll_excited,
            lyapunov: d.lyapunov,
            ending: d.outcome.ending,
            initial,
        }
    }
}

/// The rows of a sweep and how complete they are.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// What was computed.
    pub spec: SweepSpec,
    /// Independent sweeps: ordered by value (in `from` → `to` order), then by IC in the order
    /// of `spec.ics`. Continuation: the up pass in increasing order, then the down pass in
    /// decreasing order (the order they were run).
    pub rows: Vec<SweepRow>,
    /// Planned and present points.
    pub completeness: Completeness,
}

impl SweepResult {
    /// The rows of one IC label (or continuation pass), in stored order.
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
}

/// Runs one point, unless a stop was asked for; `None` if skipped or cut short.
pub(crate) fn run_point(
    spec: &RunSpec,
    opts: &DiagnosticsOptions,
    ctl: &Control,
) -> Option<Diagnosis> {
    if ctl.stopped() {
        ctl.progress.point_done();
        return None;
    }
    let d = diagnose(spec, opts, &mut (), ctl.stop);
    ctl.progress.point_done();
    if interrupted(&d.outcome.ending) {
        None
    } else {
        Some(d)
    }
}

/// The state a continuation pass takes to its next point: the last stroboscopic section of a
/// completed run (roll seeded if it died out), or `restart` after a capsize or divergence.
pub(crate) fn continued_state(d: &Diagnosis, restart: State, roll_seed: f64) -> State {
    let mut y = match (d.outcome.ending, d.sections.last()) {
        (Ending::Completed, Some(s)) => s.state,
        (Ending::Completed, None) => d.outcome.last_state,
        _ => return restart,
    };
    if y[PHI].abs() < roll_seed && y[PHI_DOT].abs() < roll_seed {
        y[PHI] = if y[PHI] < 0.0 { -roll_seed } else { roll_seed };
    }
    y
}

/// Runs a sweep on rayon's current thread pool.
///
/// Announces its planned points to `ctl.progress` and reports each finished one. Once
/// `ctl.stop` is set no point starts; the result holds the points that finished.
pub fn run_sweep(spec: &SweepSpec, ctl: Control) -> Result<SweepResult, ExperimentError> {
    spec.validate()?;
    let planned = spec.planned();
    ctl.progress.add_planned(planned as u64);
    let values = spec.values();
    let rows: Vec<SweepRow> = match spec.continuation {
        Continuation::None => {
            let n_ic = spec.ics.len();
            (0..values.len() * n_ic)
                .into_par_iter()
                .map(|i| {
                    let (v, ic) = (values[i / n_ic], &spec.ics[i % n_ic]);
                    run_point(&spec.run_spec(v, ic.state), &spec.diagnostics, &ctl)
                        .map(|d| SweepRow::from_diagnosis(v, &ic.label, ic.state, &d))
                })
                .collect::<Vec<_>>()
                .into_iter()
                .flatten()
                .collect()
        }
        Continuation::Up => continuation_pass(spec, &values, true, &ctl),
        Continuation::Down => continuation_pass(spec, &values, false, &ctl),
        Continuation::Both => {
            let (mut up, down) = rayon::join(
                || continuation_pass(spec, &values, true, &ctl),
                || continuation_pass(spec, &values, false, &ctl),
            );
            up.extend(down);
            up
        }
    };
    let completeness = Completeness {
        planned,
        present: rows.len(),
    };
    Ok(SweepResult {
        spec: spec.clone(),
        rows,
        completeness,
    })
}

fn continuation_pass(spec: &SweepSpec, values: &[f64], up: bool, ctl: &Control) -> Vec<SweepRow> {
    let mut order = values.to_vec();
    order.sort_by(f64::total_cmp);
    if !up {
        order.reverse();
    }
    let label = if up { "up" } else { "down" };
    let start = spec.ics[0].state;
    let mut state = start;
    let mut rows = Vec::with_capacity(order.len());
    for v in order {
        let Some(d) = run_point(&spec.run_spec(v, state), &spec.diagnostics, ctl) else {
            break;
        };
        rows.push(SweepRow::from_diagnosis(v, label, state, &d));
        state = continued_state(&d, start, spec.roll_seed);
    }
    rows
}
