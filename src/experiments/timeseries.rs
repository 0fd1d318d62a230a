//! A single run recorded as a time series x(t), φ(t) (the paper's figures 3, 4, 5 and 7),
//! with its diagnosis.

use super::{Completeness, Control, ExperimentError};
use crate::analysis::regime::Regime;
use crate::analysis::{diagnose, DiagnosticsOptions};
use crate::model::{State, PHI, X};
use crate::simulation::{Ending, Observer, RunSpec};

/// What a time-series run records.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeriesSpec {
    /// The run.
    pub run: RunSpec,
    /// Samples are kept from this time on (e.g. the steady window).
    pub record_from: f64,
    /// Time between kept samples (at least one step; rounded to whole steps).
    pub sample_every: f64,
    /// Extra diagnostics.
    pub diagnostics: DiagnosticsOptions,
}

impl TimeSeriesSpec {
    /// Records all of `run`, one sample every `sample_every` time units.
    pub fn new(run: RunSpec, sample_every: f64) -> Result<Self, ExperimentError> {
        let spec = Self {
            run,
            record_from: 0.0,
            sample_every,
            diagnostics: DiagnosticsOptions::default(),
        };
        spec.validate()?;
        Ok(spec)
    }

    /// Checks the run and the sampling.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.run.validate()?;
        if !(self.sample_every.is_finite() && self.sample_every > 0.0) {
            return Err(ExperimentError::Range {
                what: "sample interval",
                why: format!("{} must be a finite number > 0", self.sample_every),
            });
        }
        if !self.record_from.is_finite() || self.record_from >= self.run.t_end {
            return Err(ExperimentError::Range {
                what: "record start",
                why: format!(
                    "{} must be a finite time before t_end = {}",
                    self.record_from, self.run.t_end
                ),
            });
        }
        Ok(())
    }
}

/// A recorded run.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// What was run.
    pub spec: TimeSeriesSpec,
    /// Sample times.
    pub t: Vec<f64>,
    /// The state at each sample time.
    pub states: Vec<State>,
    /// Pitch amplitude over the steady window.
    pub a1: f64,
    /// Roll amplitude over the steady window.
    pub a2: f64,
    /// Regime of the steady motion.
    pub regime: Regime,
    /// Period in forcing periods, when periodic.
    pub period: Option<u32>,
    /// Largest Lyapunov exponent, when asked for.
    pub lyapunov: Option<f64>,
    /// How the run ended.
    pub ending: Ending,
    /// One planned point; present unless the run was interrupted.
    pub completeness: Completeness,
}

impl TimeSeries {
    /// The pitch samples x(t).
    pub fn x(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.t.iter().zip(&self.states).map(|(&t, y)| (t, y[X]))
    }
    /// The roll samples φ(t).
    pub fn phi(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.t.iter().zip(&self.states).map(|(&t, y)| (t, y[PHI]))
    }
}

struct Recorder {
    from: f64,
    every_steps: u64,
    t: Vec<f64>,
    states: Vec<State>,
}

impl Observer for Recorder {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        if t >= self.from && step.is_multiple_of(self.every_steps) {
            self.t.push(t);
            self.states.push(*y);
        }
    }
}

/// Runs and records one time series. An interrupted run keeps what it recorded and is marked
/// incomplete.
pub fn run_timeseries(spec: &TimeSeriesSpec, ctl: Control) -> Result<TimeSeries, ExperimentError> {
    spec.validate()?;
    ctl.progress.add_planned(1);
    let mut rec = Recorder {
        from: spec.record_from,
        every_steps: ((spec.sample_every / spec.run.dt).round() as u64).max(1),
        t: Vec::new(),
        states: Vec::new(),
    };
    let d = if ctl.stopped() {
        None
    } else {
        Some(diagnose(&spec.run, &spec.diagnostics, &mut rec, ctl.stop))
    };
    ctl.progress.point_done();
    let present = match &d {
        Some(d) if !super::interrupted(&d.outcome.ending) => 1,
        _ => 0,
    };
    let (a1, a2, regime, period, lyapunov, ending) = match &d {
        Some(d) => (
            d.a1,
            d.a2,
            d.classification.regime,
            d.classification.period,
            d.lyapunov,
            d.outcome.ending,
        ),
        None => (
            0.0,
            0.0,
            Regime::Transient,
            None,
            None,
            Ending::Interrupted { t: 0.0 },
        ),
    };
    Ok(TimeSeries {
        spec: spec.clone(),
        t: rec.t,
        states: rec.states,
        a1,
        a2,
        regime,
        period,
        lyapunov,
        ending,
        completeness: Completeness {
            planned: 1,
            present,
        },
    })
}
