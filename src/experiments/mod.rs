//! The paper's experiments as library functions: frequency-response sweeps ([`sweep`]), basins
//! of attraction ([`basin`]), stroboscopic bifurcation diagrams ([`bifurcation`]), single
//! time-series runs ([`timeseries`]), one preset per panel of the paper ([`paper`]) and CSV
//! writers ([`output`]).
//!
//! Every experiment is a set of independent runs of [`crate::analysis::diagnose`]. They run in
//! parallel on rayon's current pool and are collected in their planned order, so a result does
//! not depend on the number of threads. Only parameter continuation (each point starting from
//! the previous point's final state) is sequential, one pass at a time.
//!
//! Each experiment takes a [`Control`]: a stop flag (set by Ctrl-C) and a [`Progress`] sink.
//! Once the flag is set no new point is started; points whose run was cut short are dropped,
//! and the result's [`Completeness`] says how many of the planned points are present.
//!
//! ```no_run
//! use pitchroll::experiments::sweep::{run_sweep, Continuation, SweepSpec};
//! use pitchroll::experiments::{output, paper, Control};
//! use pitchroll::model::{Params, State, IC_A};
//! use pitchroll::simulation::RunSpec;
//! use std::sync::atomic::AtomicBool;
//!
//! let stop = AtomicBool::new(false); // set by the Ctrl-C handler
//! let bar = indicatif::ProgressBar::new(0); // length grows as points are planned
//! let ctl = Control::new(&stop).with_progress(&bar);
//!
//! // A custom sweep: ω2 from 0.40 to 0.60 in 81 values, ICs A and B, up and down passes too.
//! let base = RunSpec::paper(Params { omega: 1.04, f1: 0.004, ..Params::default() }, State::from(IC_A));
//! let mut spec = SweepSpec::new(base, "omega2", 0.40, 0.60, 81)?;
//! spec.continuation = Continuation::Both;
//! let result = run_sweep(&spec, ctl)?;
//! output::write_sweep_csv("sweep.csv".as_ref(), &result)?;
//! pitchroll::figures::draw_sweep(&result, &pitchroll::figures::sweep_title(&result), "sweep.png".as_ref())?;
//!
//! // A paper preset.
//! let fig = paper::run_preset("fig1a", ctl)?;
//! fig.write_csv("out".as_ref())?;
//! pitchroll::figures::draw_preset(&fig, "out/fig1a.png".as_ref())?;
//! # Ok::<(), pitchroll::experiments::ExperimentError>(())
//! ```

pub mod basin;
pub mod bifurcation;
pub mod output;
pub mod paper;
pub mod sweep;
pub mod timeseries;

use crate::model::{ModelError, State, IC_A, IC_B, PARAM_NAMES};
use crate::simulation::{Ending, RunSpec, SpecError};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// What can go wrong when setting up or writing an experiment.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A run of the experiment would be invalid (bad parameter, initial state, or setting).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The parameter to vary is not one of [`PARAM_NAMES`].
    #[error("unknown parameter '{0}': expected one of omega2, omega, f1, f2, c1, c2, omega1")]
    UnknownParameter(String),
    /// A range or a count is unusable.
    #[error("invalid {what}: {why}")]
    Range {
        /// What was given (`--points`, `--u-range`, …).
        what: &'static str,
        /// Why it is refused.
        why: String,
    },
    /// No preset has this id.
    #[error("unknown preset '{0}' (see `paper list`)")]
    UnknownPreset(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// Writing CSV failed.
    #[error("{path}: {source}")]
    Csv {
        /// The file.
        path: String,
        /// The error.
        source: csv::Error,
    },
    /// Drawing a figure failed.
    #[error("drawing {path}: {why}")]
    Plot {
        /// The file.
        path: String,
        /// What went wrong.
        why: String,
    },
}

impl From<ModelError> for ExperimentError {
    fn from(e: ModelError) -> Self {
        ExperimentError::Spec(SpecError::Model(e))
    }
}

/// Receives progress: how many points an experiment plans, and each point that finishes.
///
/// Implemented for [`indicatif::ProgressBar`] (length grows by the planned points, position by
/// the finished ones, so the bar shows done/total and an ETA), for [`NoProgress`], and for
/// [`FnProgress`] (a callback with `(done, planned)`). Calls come from rayon's worker threads.
pub trait Progress: Sync {
    /// `n` more points are planned.
    fn add_planned(&self, _n: u64) {}
    /// One planned point has finished (or was skipped because of a stop).
    fn point_done(&self) {}
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

impl Progress for indicatif::ProgressBar {
    fn add_planned(&self, n: u64) {
        self.inc_length(n);
    }
    fn point_done(&self) {
        self.inc(1);
    }
}

/// Progress as a callback `f(done, planned)`, called after every finished point.
pub struct FnProgress<F: Fn(u64, u64) + Sync> {
    f: F,
    planned: AtomicU64,
    done: AtomicU64,
}

impl<F: Fn(u64, u64) + Sync> FnProgress<F> {
    /// Wraps the callback.
    pub fn new(f: F) -> Self {
        Self {
            f,
            planned: AtomicU64::new(0),
            done: AtomicU64::new(0),
        }
    }
}

impl<F: Fn(u64, u64) + Sync> Progress for FnProgress<F> {
    fn add_planned(&self, n: u64) {
        self.planned.fetch_add(n, Ordering::Relaxed);
    }
    fn point_done(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        (self.f)(done, self.planned.load(Ordering::Relaxed));
    }
}

/// Forwards finished points but not planned counts: for a preset that announced the total of
/// all its sub-experiments up front.
pub struct Preannounced<'a>(pub &'a dyn Progress);

impl Progress for Preannounced<'_> {
    fn point_done(&self) {
        self.0.point_done();
    }
}

/// How an experiment is steered from outside: a stop flag and a progress sink.
#[derive(Clone, Copy)]
pub struct Control<'a> {
    /// Once set (Ctrl-C), no new point starts and running points are cut short.
    pub stop: &'a AtomicBool,
    /// Where progress goes.
    pub progress: &'a dyn Progress,
}

impl<'a> Control<'a> {
    /// A control with this stop flag and no progress output.
    pub fn new(stop: &'a AtomicBool) -> Self {
        Self {
            stop,
            progress: &NoProgress,
        }
    }

    /// The same control reporting to `progress`.
    pub fn with_progress(self, progress: &'a dyn Progress) -> Self {
        Self { progress, ..self }
    }

    /// `true` once a stop was asked for.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// How much of an experiment's plan is in its result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Completeness {
    /// Points (runs) the experiment planned.
    pub planned: usize,
    /// Points whose run finished and are in the result.
    pub present: usize,
}

impl Completeness {
    /// `true` when every planned point is present.
    pub fn is_complete(&self) -> bool {
        self.present == self.planned
    }
}

impl std::fmt::Display for Completeness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_complete() {
            write!(f, "complete: {} points", self.planned)
        } else {
            write!(f, "incomplete: {} of {} points", self.present, self.planned)
        }
    }
}

/// A labelled initial condition.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedIc {
    /// The label used in output (`A`, `B`, …).
    pub label: String,
    /// The state `(x, ẋ, φ, φ̇)` at `t = 0`.
    pub state: State,
}

impl NamedIc {
    /// A labelled initial condition.
    pub fn new(label: impl Into<String>, state: [f64; 4]) -> Self {
        Self {
            label: label.into(),
            state: State::from(state),
        }
    }

    /// The paper's two initial conditions, A and B.
    pub fn paper() -> Vec<NamedIc> {
        vec![NamedIc::new("A", IC_A), NamedIc::new("B", IC_B)]
    }
}

/// `n` evenly spaced values from `from` to `to`, both included (`n = 1` gives `from`).
///
/// Each value is rounded to 12 significant digits, so that grids like 0.40, 0.405, … are
/// written (and run) as such rather than as 0.40500000000000003.
pub fn linspace(from: f64, to: f64, n: usize) -> Vec<f64> {
    let round = |v: f64| -> f64 { format!("{v:.11e}").parse().unwrap_or(v) };
    match n {
        0 => Vec::new(),
        1 => vec![from],
        _ => (0..n)
            .map(|i| {
                if i == n - 1 {
                    to
                } else {
                    round(from + (to - from) * i as f64 / (n - 1) as f64)
                }
            })
            .collect(),
    }
}

/// The parameters for a figure title, with symbols: `ω₂ = 0.46, Ω = 1.04, f₁ = 0.004,
/// c₁ = c₂ = 0.005` (ω1 and f2 only when they differ from the paper's 1 and 0). Names in
/// `skip` (`omega2`, …; `c` for the damping pair) are left out, e.g. the varied parameter.
pub fn describe_params(p: &crate::model::Params, skip: &[&str]) -> String {
    let mut parts = Vec::new();
    let mut push = |name: &str, s: String| {
        if !skip.contains(&name) {
            parts.push(s);
        }
    };
    push("omega2", format!("ω₂ = {}", p.omega2));
    push("omega", format!("Ω = {}", p.omega));
    push("f1", format!("f₁ = {}", p.f1));
    if p.c1 == p.c2 && !skip.contains(&"c1") && !skip.contains(&"c2") {
        push("c", format!("c₁ = c₂ = {}", p.c1));
    } else {
        push("c1", format!("c₁ = {}", p.c1));
        push("c2", format!("c₂ = {}", p.c2));
    }
    if p.omega1 != 1.0 {
        push("omega1", format!("ω₁ = {}", p.omega1));
    }
    if p.f2 != 0.0 {
        push("f2", format!("f₂ = {}", p.f2));
    }
    parts.join(", ")
}

/// Checks a parameter name against [`PARAM_NAMES`] and returns its static spelling.
pub fn param_name(name: &str) -> Result<&'static str, ExperimentError> {
    PARAM_NAMES
        .iter()
        .copied()
        .find(|p| *p == name)
        .ok_or_else(|| ExperimentError::UnknownParameter(name.to_string()))
}

/// The run `base` with the parameter `param` (a name checked by [`param_name`]) set to `value`,
/// from `initial`: one point of a sweep or a bifurcation diagram.
pub(crate) fn run_at(base: &RunSpec, param: &'static str, value: f64, initial: State) -> RunSpec {
    RunSpec {
        params: base
            .params
            .with(param, value)
            .expect("param is a checked name"),
        initial,
        ..*base
    }
}

/// Checks a range and a point count.
pub(crate) fn check_range(
    what: &'static str,
    from: f64,
    to: f64,
    points: usize,
) -> Result<(), ExperimentError> {
    if !from.is_finite() || !to.is_finite() {
        return Err(ExperimentError::Range {
            what,
            why: format!("the ends {from} and {to} must be finite numbers"),
        });
    }
    if points == 0 {
        return Err(ExperimentError::Range {
            what,
            why: "--points (or --res) = 0: needs at least one point".into(),
        });
    }
    if points > 1 && from == to {
        return Err(ExperimentError::Range {
            what,
            why: format!("{points} points on an empty range {from}:{to}"),
        });
    }
    Ok(())
}

/// `true` when a run was cut short by a stop request (its point is then dropped).
pub(crate) fn interrupted(ending: &Ending) -> bool {
    matches!(ending, Ending::Interrupted { .. })
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod unit_tests {
    use super::*;

    #[test]
    fn linspace_is_clean_and_includes_both_ends() {
        let v = linspace(0.40, 0.60, 41);
        assert_eq!(v.len(), 41);
        assert_eq!(v[0], 0.40);
        assert_eq!(v[4], 0.42);
        assert_eq!(v[15], 0.475);
        assert_eq!(v[40], 0.60);
        assert_eq!(linspace(1.0, 0.0, 3), vec![1.0, 0.5, 0.0]);
        assert_eq!(linspace(0.3, 0.9, 1), vec![0.3]);
    }

    #[test]
    fn parameter_names_are_checked() {
        assert_eq!(param_name("omega2").unwrap(), "omega2");
        let e = param_name("omega3").unwrap_err().to_string();
        assert!(e.contains("omega3") && e.contains("omega2"), "{e}");
    }
}
