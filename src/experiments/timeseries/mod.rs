//! A single run recorded as a time series x(t), φ(t) (the paper's figures 3, 4, 5 and 7),
//! with its diagnosis.

#[cfg(feature = "figures")]
mod figure;
#[cfg(feature = "recording")]
mod recording;

use super::runs::diagnosis_bytes;
use super::{settings, Experiment, ExperimentError, ExperimentResult, Plan, ScanSetting};
use crate::analysis::regime::Regime;
use crate::analysis::DiagnosticsOptions;
use crate::model::{State, PHI, X};
use crate::simulation::{Ending, Observer, Run, RunSpec};
use crate::work::{columns, number, Completeness, Control, Estimate, Table};

/// What a time-series run records, unchecked; [`TimeSeriesSpec::validate`] makes it a
/// [`TimeSeries`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeSeriesSpec {
    /// The run.
    pub run: RunSpec,
    /// Samples are kept from this time on (e.g. the steady window).
    pub record_from: f64,
    /// Time between kept samples (at least one step; rounded to whole steps).
    pub sample_every: f64,
    /// Extra diagnostics.
    pub diagnostics: DiagnosticsOptions,
    /// The figure title, if not the default one.
    pub title: Option<String>,
}

impl TimeSeriesSpec {
    /// Records all of `run`, one sample every `sample_every` time units.
    pub fn new(run: RunSpec, sample_every: f64) -> Self {
        Self {
            run,
            record_from: 0.0,
            sample_every,
            diagnostics: DiagnosticsOptions::default(),
            title: None,
        }
    }

    /// Checks the run and the sampling, and returns the experiment.
    pub fn validate(&self) -> Result<TimeSeries, ExperimentError> {
        let run = self.run.validate()?;
        if !(self.sample_every.is_finite() && self.sample_every > 0.0) {
            return Err(ExperimentError::setting(
                ScanSetting::SampleEvery,
                self.sample_every,
                "must be a finite number > 0",
            ));
        }
        if !(self.record_from.is_finite() && self.record_from < self.run.t_end) {
            return Err(ExperimentError::setting(
                ScanSetting::RecordFrom,
                self.record_from,
                format!("must be a finite time before t_end = {}", self.run.t_end),
            ));
        }
        Ok(TimeSeries {
            spec: self.clone(),
            run,
        })
    }
}

/// A checked time-series run, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    spec: TimeSeriesSpec,
    run: Run,
}

/// A recorded run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeSeriesResult {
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

impl TimeSeriesResult {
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

impl TimeSeries {
    /// What it records.
    pub fn spec(&self) -> &TimeSeriesSpec {
        &self.spec
    }

    fn every_steps(&self) -> u64 {
        ((self.spec.sample_every / self.spec.run.dt).round() as u64).max(1)
    }

    fn samples(&self) -> f64 {
        let kept = self.spec.run.t_end - self.spec.record_from.max(0.0);
        (kept / self.spec.run.dt / self.every_steps() as f64).ceil() + 1.0
    }
}

impl Experiment for TimeSeries {
    type Result = TimeSeriesResult;

    /// Runs and records the time series. An interrupted run keeps what it recorded and is
    /// marked incomplete.
    fn run(&self, ctl: Control) -> TimeSeriesResult {
        ctl.progress.add_planned(1);
        let mut rec = Recorder {
            from: self.spec.record_from,
            every_steps: self.every_steps(),
            t: Vec::new(),
            states: Vec::new(),
        };
        let d = (!ctl.stopped()).then(|| {
            self.run
                .diagnose(&self.spec.diagnostics, &mut rec, ctl.stop)
        });
        ctl.progress.point_done();
        let present = match &d {
            Some(d) if !d.outcome.ending.is_interrupted() => 1,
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
        TimeSeriesResult {
            spec: self.spec.clone(),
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
        }
    }
}

impl Plan for TimeSeries {
    fn planned(&self) -> usize {
        1
    }

    fn estimate(&self) -> Estimate {
        Estimate {
            runs: 1,
            steps: self.run.steps() as f64,
            bytes: self.samples() * (8.0 + std::mem::size_of::<State>() as f64)
                + diagnosis_bytes(&self.spec.diagnostics, &self.run),
        }
    }
}

impl ExperimentResult for TimeSeriesResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let run = &self.spec.run;
        self.spec.title.clone().unwrap_or_else(|| {
            format!("time series x(t), φ(t) — {}; {}", run.params, settings(run))
        })
    }

    /// `t,x,xdot,phi,phidot`.
    fn tables(&self) -> Vec<Table<'_>> {
        vec![Table {
            companion: None,
            header: columns(&["t", "x", "xdot", "phi", "phidot"]),
            rows: Box::new(self.t.iter().zip(&self.states).map(|(t, y)| {
                vec![
                    number(*t),
                    number(y[0]),
                    number(y[1]),
                    number(y[2]),
                    number(y[3]),
                ]
            })),
        }]
    }
}
