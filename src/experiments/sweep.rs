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

use super::shard::{Divisible, ExperimentSpec};
use super::{
    continue_passes, diagnosis_bytes, settings, Completeness, Control, Estimate, Experiment,
    ExperimentError, ExperimentResult, NamedIc, ParamRange, Pass, ScanSetting, Table,
};
use crate::analysis::regime::Regime;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::{State, PHI, PHI_DOT};
use crate::simulation::{Ending, Run, RunSpec};
use std::fmt;
use std::str::FromStr;

/// How the points of a sweep get their initial state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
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

/// What a sweep computes, unchecked; [`SweepSpec::validate`] makes it a [`Sweep`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepSpec {
    /// The run settings and parameters of every point; the varied parameter is overwritten
    /// and `base.initial` is not used (the initial states come from `ics`).
    pub base: RunSpec,
    /// The parameter varied and its values.
    pub range: ParamRange,
    /// Initial conditions; with continuation only the first one is used, to start each pass.
    pub ics: Vec<NamedIc>,
    /// What to diagnose besides amplitudes and regime (the Lyapunov exponent, …).
    pub diagnostics: DiagnosticsOptions,
    /// How points get their initial state.
    pub continuation: Continuation,
    /// Continuation only: the roll angle (rad) given to a continued state whose roll has died
    /// out, so that an unstable no-roll state can leave the invariant plane φ = φ̇ = 0.
    pub roll_seed: f64,
    /// The figure title, if not the default one naming the parameter and the fixed values.
    pub title: Option<String>,
}

impl SweepSpec {
    /// A sweep over `range` from the paper's ICs A and B, without continuation or extra
    /// diagnostics.
    pub fn new(base: RunSpec, range: ParamRange) -> Self {
        Self {
            base,
            range,
            ics: NamedIc::paper(),
            diagnostics: DiagnosticsOptions::default(),
            continuation: Continuation::None,
            roll_seed: super::ROLL_SEED,
            title: None,
        }
    }

    /// Checks the range, the initial conditions and the runs, and returns the sweep.
    pub fn validate(&self) -> Result<Sweep, ExperimentError> {
        let base = self.range.check(&self.base)?;
        if self.ics.is_empty() {
            return Err(ExperimentError::setting(
                ScanSetting::InitialConditions,
                "(none)",
                "a sweep needs at least one",
            ));
        }
        if !(self.roll_seed.is_finite() && self.roll_seed >= 0.0) {
            return Err(ExperimentError::setting(
                ScanSetting::RollSeed,
                self.roll_seed,
                "must be a finite number >= 0",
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
        })
    }
}

/// A checked sweep, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    spec: SweepSpec,
    /// The run from each of `spec.ics`, at the base parameters.
    starts: Vec<Run>,
}

impl Sweep {
    /// What it computes.
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// The parameter values, in the order `from` → `to`.
    pub fn values(&self) -> Vec<f64> {
        self.spec.range.values()
    }

    /// The number of runs the sweep plans.
    pub fn planned(&self) -> usize {
        let points = self.spec.range.points;
        match self.spec.continuation {
            Continuation::None => points * self.spec.ics.len(),
            Continuation::Up | Continuation::Down => points,
            Continuation::Both => 2 * points,
        }
    }

    /// The run at parameter value `value` (one of [`Sweep::values`]) from initial condition
    /// number `ic`.
    pub fn run_at(&self, value: f64, ic: usize) -> Run {
        self.starts[ic].at(self.spec.range.param, value)
    }

    /// Runs the sweep on rayon's current thread pool.
    ///
    /// Announces its planned points to `ctl.progress` and reports each finished one. Once
    /// `ctl.stop` is set no point starts; the result holds the points that finished.
    pub fn run(&self, ctl: Control) -> SweepResult {
        let units = (0..Divisible::units(self)).collect();
        self.result(&mut self.run_units(units, &ctl))
    }

    /// The passes of a continued sweep, by unit: up (`true`) or down.
    fn directions(&self) -> &'static [bool] {
        match self.spec.continuation {
            Continuation::None => &[],
            Continuation::Up => &[true],
            Continuation::Down => &[false],
            Continuation::Both => &[true, false],
        }
    }

    /// The sweep's result from its units' rows, in unit order.
    fn result(&self, units: &mut dyn Iterator<Item = Option<Vec<SweepRow>>>) -> SweepResult {
        let rows: Vec<SweepRow> = units.flatten().flatten().collect();
        SweepResult {
            spec: self.spec.clone(),
            completeness: Completeness {
                planned: self.planned(),
                present: rows.len(),
            },
            rows,
        }
    }
}

/// The runs of an independent sweep are its units (value-major: every IC at the first value,
/// then at the next); a continued sweep's units are its passes (up before down).
impl Divisible for Sweep {
    type Unit = Vec<SweepRow>;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Sweep(self.spec.clone())
    }

    fn units(&self) -> usize {
        match self.spec.continuation {
            Continuation::None => self.spec.range.points * self.spec.ics.len(),
            _ => self.directions().len(),
        }
    }

    fn unit_points(&self, _unit: usize) -> usize {
        match self.spec.continuation {
            Continuation::None => 1,
            _ => self.spec.range.points,
        }
    }

    fn points_in(&self, unit: &Vec<SweepRow>) -> usize {
        unit.len()
    }

    fn run_units<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> Box<dyn Iterator<Item = Option<Vec<SweepRow>>> + 'a> {
        let planned: usize = units.iter().map(|&u| self.unit_points(u)).sum();
        ctl.progress.add_planned(planned as u64);
        let values = self.values();
        let spec = &self.spec;
        if spec.continuation != Continuation::None {
            let mut increasing = values;
            increasing.sort_by(f64::total_cmp);
            let directions: Vec<bool> = units.iter().map(|&u| self.directions()[u]).collect();
            let passes: Vec<Pass> = directions
                .iter()
                .map(|&up| {
                    let mut values = increasing.clone();
                    if !up {
                        values.reverse();
                    }
                    Pass {
                        first: self.starts[0],
                        param: spec.range.param,
                        values,
                        roll_seed: spec.roll_seed,
                    }
                })
                .collect();
            let done = continue_passes(&passes, &spec.diagnostics, ctl);
            return Box::new(directions.into_iter().zip(done).map(|(up, points)| {
                let label = if up { "up" } else { "down" };
                (!points.is_empty()).then(|| {
                    points
                        .into_iter()
                        .map(|p| SweepRow::new(p.value, label, p.initial, &p.diagnosis))
                        .collect()
                })
            }));
        }
        let n_ic = spec.ics.len();
        super::diagnosed_in_blocks(
            units,
            spec.diagnostics,
            ctl,
            move |u| self.run_at(values[u / n_ic], u % n_ic),
            move |u, run, d| {
                let value = run.params().get(spec.range.param);
                vec![SweepRow::new(
                    value,
                    &spec.ics[u % n_ic].label,
                    run.initial(),
                    d,
                )]
            },
        )
    }

    fn assemble(
        &self,
        units: &mut dyn Iterator<Item = Option<Vec<SweepRow>>>,
    ) -> Box<dyn ExperimentResult> {
        Box::new(self.result(units))
    }
}

impl Experiment for Sweep {
    fn planned(&self) -> usize {
        Sweep::planned(self)
    }

    fn estimate(&self) -> Estimate {
        let run = &self.starts[0];
        let runs = self.planned() as u64;
        let threads = rayon::current_num_threads() as f64;
        Estimate {
            runs,
            steps: runs as f64 * run.steps() as f64,
            bytes: runs as f64 * std::mem::size_of::<SweepRow>() as f64
                + threads * diagnosis_bytes(&self.spec.diagnostics, run),
        }
    }

    fn run_boxed(&self, ctl: Control) -> Box<dyn ExperimentResult> {
        Box::new(self.run(ctl))
    }
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// The time at which the run ended: `t_end`, or earlier on a capsize, a divergence or an
    /// early stop on a converged periodic orbit.
    pub ended_at: f64,
    /// The state the point started from.
    pub initial: State,
}

impl SweepRow {
    fn new(value: f64, ic: &str, initial: State, d: &Diagnosis) -> Self {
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
            ended_at: d.outcome.t_last,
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

    /// Whether the rows carry the Lyapunov exponent.
    pub fn has_exponent(&self) -> bool {
        self.spec.diagnostics.lyapunov || self.spec.diagnostics.lyapunov_spectrum
    }

    /// The default title: `a₁, a₂ vs ω₂ — <the other parameters>; T = …, dt = …`.
    pub fn default_title(spec: &SweepSpec) -> String {
        let param = spec.range.param;
        format!(
            "a₁, a₂ vs {} — {}; {}",
            param.symbol(),
            spec.base.params.except(&[param]),
            settings(&spec.base)
        )
    }

    /// The sweep's table: `value,ic,a1,a2,regime,period[,lyapunov],ended_at`.
    pub fn table(&self) -> Table<'_> {
        let lyapunov = self.has_exponent();
        let mut header = vec!["value", "ic", "a1", "a2", "regime", "period"];
        if lyapunov {
            header.push("lyapunov");
        }
        header.push("ended_at");
        Table {
            companion: None,
            header,
            rows: Box::new(self.rows.iter().map(move |row| {
                let mut fields = vec![
                    crate::output::number(row.value),
                    row.ic.clone(),
                    crate::output::number(row.a1),
                    crate::output::number(row.a2),
                    row.regime.to_string(),
                    crate::output::optional(row.period),
                ];
                if lyapunov {
                    fields.push(crate::output::optional(
                        row.lyapunov.map(crate::output::number),
                    ));
                }
                fields.push(crate::output::number(row.ended_at));
                fields
            })),
        }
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

    #[cfg(feature = "figures")]
    fn figure(&self) -> Result<crate::figures::Figure, crate::figures::FigureError> {
        crate::figures::draw_sweep(self, &self.title())
    }

    #[cfg(feature = "recording")]
    fn record(&self, rec: &rerun::RecordingStream) -> rerun::RecordingStreamResult<()> {
        crate::recording::results::log_sweep(rec, self, "")
    }

    #[cfg(feature = "recording")]
    fn layout(&self) -> crate::recording::blueprint::ExperimentLayout {
        crate::recording::results::sweep_layout(self.spec.range.param, &[(String::new(), self)])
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
