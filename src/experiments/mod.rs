//! The paper's experiments as library types: frequency-response sweeps ([`sweep`]) and
//! families of them ([`family`]), basins of attraction ([`basin`]), stroboscopic bifurcation
//! diagrams ([`bifurcation`]), single recorded runs ([`timeseries`]), and one preset per panel
//! of the paper ([`paper`]).
//!
//! Every experiment follows one pattern: a `…Spec` (plain data) is checked once by its
//! `validate` into the experiment itself, which implements [`Experiment`] (its plan: how many
//! runs, what it will cost) and runs into a result that implements [`ExperimentResult`] (its
//! completeness, title, CSV tables, figure and recording). Adding an experiment means adding
//! those types; the command line writes any result through one code path.
//!
//! Every experiment is a set of runs diagnosed on the ensemble engine ([`crate::ensemble`]):
//! eight at a time in SIMD lanes on each of rayon's threads, each ended once its fate is known,
//! and collected in their planned order. A run's numbers do not depend on the lane, batch or
//! thread that ran it, so a result does not depend on the number of threads. Parameter
//! continuation (each point starting from the previous point's final state) is sequential
//! within a pass; the passes run side by side in lanes. Diagnostics the lanes do not compute
//! (the four-exponent spectrum, frequency spectra) go through
//! [`crate::simulation::Run::diagnose`] on rayon instead.
//!
//! Each experiment takes a [`Control`]: a stop flag (set by Ctrl-C) and a [`Progress`] sink.
//! Once the flag is set no new point is started; points whose run was cut short are dropped,
//! and the result's [`Completeness`] says how many of the planned points are present.
//!
//! ```no_run
//! use pitchroll::experiments::sweep::{Continuation, SweepSpec};
//! use pitchroll::experiments::{Control, ExperimentResult, ParamRange};
//! use pitchroll::model::{Param, Params, State, IC_A};
//! use pitchroll::simulation::RunSpec;
//!
//! // ω2 from 0.40 to 0.60 in 81 values, ICs A and B, with the up and down passes too.
//! let base = RunSpec::paper(Params { omega: 1.04, f1: 0.004, ..Params::default() }, State::from(IC_A));
//! let mut spec = SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.40, 0.60, 81));
//! spec.continuation = Continuation::Both;
//! let result = spec.validate()?.run(Control::default());
//! println!("{}: {}", result.title(), result.completeness());
//! # Ok::<(), pitchroll::experiments::ExperimentError>(())
//! ```

pub mod atlas;
pub mod basin;
pub mod bifurcation;
pub mod family;
pub mod integrity;
pub mod orbit_continuation;
pub mod paper;
pub mod shard;
pub mod sweep;
pub mod timeseries;

use crate::model::{ModelError, Param, State, IC_A, IC_B};
use crate::simulation::{Run, RunSpec, SpecError};
use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A setting of an experiment (as opposed to a run's), for error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScanSetting {
    /// The first value of a parameter range.
    From,
    /// The last value of a parameter range.
    To,
    /// The number of values of a parameter range.
    Points,
    /// The initial conditions of a sweep.
    InitialConditions,
    /// The roll seed of a continuation.
    RollSeed,
    /// The plane of initial conditions of a basin.
    Plane,
    /// The range of the basin's horizontal coordinate.
    HorizontalRange,
    /// The range of the basin's vertical coordinate.
    VerticalRange,
    /// The number of basin cells along an axis.
    Cells,
    /// A tolerance of the basin's attractor matching.
    Tolerance,
    /// The sampling interval of a time series.
    SampleEvery,
    /// The time from which a time series is kept.
    RecordFrom,
    /// The members of a sweep family.
    Members,
    /// The resolution of a paper preset.
    Resolution,
    /// The period of a periodic orbit, in forcing periods.
    Period,
    /// The two axes of an atlas.
    Axes,
}

impl fmt::Display for ScanSetting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ScanSetting::From => "first value of the range",
            ScanSetting::To => "last value of the range",
            ScanSetting::Points => "number of points",
            ScanSetting::InitialConditions => "initial conditions",
            ScanSetting::RollSeed => "roll seed",
            ScanSetting::Plane => "plane of initial conditions",
            ScanSetting::HorizontalRange => "range of the horizontal coordinate",
            ScanSetting::VerticalRange => "range of the vertical coordinate",
            ScanSetting::Cells => "number of cells",
            ScanSetting::Tolerance => "basin tolerance",
            ScanSetting::SampleEvery => "sampling interval",
            ScanSetting::RecordFrom => "start of the recorded window",
            ScanSetting::Members => "members of the family",
            ScanSetting::Resolution => "resolution",
            ScanSetting::Period => "period of the orbit",
            ScanSetting::Axes => "axes of the atlas",
        })
    }
}

/// What can make an experiment's specification unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    /// A run of the experiment would be invalid (bad parameter, initial state, or setting).
    #[error(transparent)]
    Run(#[from] SpecError),
    /// A setting of the experiment is out of range.
    #[error("{setting} {value}: {allowed}")]
    Setting {
        /// The setting.
        setting: ScanSetting,
        /// The value given, as written.
        value: String,
        /// What is allowed, in words.
        allowed: String,
    },
    /// No preset has this id.
    #[error("unknown preset {0:?} (see `paper --list`)")]
    UnknownPreset(String),
    /// The preset has no continuation variant.
    #[error("{0} has no continuation: only fig1a–d and fig6a–d, the response curves, do")]
    NoContinuation(String),
}

impl From<ModelError> for ExperimentError {
    fn from(e: ModelError) -> Self {
        ExperimentError::Run(SpecError::Model(e))
    }
}

impl ExperimentError {
    fn setting(setting: ScanSetting, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        ExperimentError::Setting {
            setting,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// The most values a parameter range may have.
pub const MAX_POINTS: usize = 10_000_000;

/// The largest magnitude of a scanned parameter value: recordings plot experiments on a
/// timeline of the value in millionths, held in an `i64`.
pub const MAX_PARAMETER_VALUE: f64 = 1e12;

/// One parameter scanned over evenly spaced values: what sweeps, bifurcation diagrams and
/// every later scan share. Written `param:from:to:points` (`omega2:0.40:0.60:81`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamRange {
    /// The parameter varied.
    pub param: Param,
    /// The first value.
    pub from: f64,
    /// The last value.
    pub to: f64,
    /// The number of values, both ends included.
    pub points: usize,
}

impl ParamRange {
    /// `points` values of `param` from `from` to `to`.
    pub fn new(param: Param, from: f64, to: f64, points: usize) -> Self {
        Self {
            param,
            from,
            to,
            points,
        }
    }

    /// The values, in the order `from` → `to` (see [`linspace`]).
    pub fn values(&self) -> Vec<f64> {
        linspace(self.from, self.to, self.points)
    }

    /// The step between consecutive values, or `single` for a range of one value.
    pub fn spacing_or(&self, single: f64) -> f64 {
        if self.points > 1 {
            (self.to - self.from) / (self.points - 1) as f64
        } else {
            single
        }
    }

    /// Checks the range on its own and the runs of `base` at both ends (every value between
    /// two valid ends is valid: each parameter's domain is an interval), and returns the run
    /// at the first value, from which every point of the range is derived.
    pub fn check(&self, base: &RunSpec) -> Result<Run, ExperimentError> {
        for (setting, value) in [(ScanSetting::From, self.from), (ScanSetting::To, self.to)] {
            if !(value.is_finite() && value.abs() <= MAX_PARAMETER_VALUE) {
                return Err(ExperimentError::setting(
                    setting,
                    crate::output::number(value),
                    format!("must be a finite number of magnitude at most {MAX_PARAMETER_VALUE:e}"),
                ));
            }
        }
        if !(1..=MAX_POINTS).contains(&self.points) {
            return Err(ExperimentError::setting(
                ScanSetting::Points,
                self.points,
                format!("must be from 1 to {MAX_POINTS}"),
            ));
        }
        if self.points > 1 && self.from == self.to {
            return Err(ExperimentError::setting(
                ScanSetting::Points,
                self.points,
                format!(
                    "needs a range of two different ends, not {} to {}",
                    self.from, self.to
                ),
            ));
        }
        let at = |value| RunSpec {
            params: base.params.with(self.param, value),
            ..*base
        };
        at(self.to).validate()?;
        Ok(at(self.from).validate()?)
    }
}

impl fmt::Display for ParamRange {
    /// `omega2:0.4:0.6:81`, the form [`ParamRange::from_str`] reads.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}:{}",
            self.param, self.from, self.to, self.points
        )
    }
}

impl FromStr for ParamRange {
    type Err = String;

    /// Reads `param:from:to:points`, e.g. `omega2:0.40:0.60:81`.
    fn from_str(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let [param, from, to, points] = parts[..] else {
            return Err(format!(
                "expected param:from:to:points (e.g. omega2:0.40:0.60:81), got {text:?}"
            ));
        };
        let number = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| format!("{s:?} is not a number (in {text:?})"))
        };
        Ok(Self {
            param: param
                .parse()
                .map_err(|e: crate::model::UnknownParam| e.to_string())?,
            from: number(from)?,
            to: number(to)?,
            points: points
                .parse()
                .map_err(|_| format!("{points:?} is not a count of points (in {text:?})"))?,
        })
    }
}

/// Receives progress: how many points an experiment plans, and each point that finishes.
///
/// Implemented for [`NoProgress`] and [`FnProgress`] (a callback with `(done, planned)`); the
/// command line implements it with a progress bar. Calls come from rayon's worker threads.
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

/// Forwards finished points but not planned counts: for experiments whose total was announced
/// up front (a preset of several sweeps, `paper all`).
pub struct Preannounced<'a>(pub &'a dyn Progress);

impl Progress for Preannounced<'_> {
    fn point_done(&self) {
        self.0.point_done();
    }
}

/// Runs diagnosed between two reductions of their diagnoses to an experiment's points (cells,
/// rows), unless [`Control::with_blocks`] says otherwise: the memory in flight is a block's.
pub const BLOCK_RUNS: usize = 4096;

/// How an experiment is steered from outside: an optional stop flag, a progress sink, and the
/// size of the blocks in which its runs are diagnosed.
#[derive(Clone, Copy)]
pub struct Control<'a> {
    /// Once set (Ctrl-C), no new point starts and running points are cut short.
    pub stop: Option<&'a AtomicBool>,
    /// Where progress goes.
    pub progress: &'a dyn Progress,
    /// Runs per block (default [`BLOCK_RUNS`]). A divisible experiment's units come out of
    /// [`shard::Divisible::run_units`] block by block: smaller blocks show a live experiment
    /// filling in more often, at some cost in throughput (a block waits for its slowest run).
    /// The results do not depend on it.
    pub block: usize,
}

impl Default for Control<'_> {
    /// No stop flag, no progress, blocks of [`BLOCK_RUNS`].
    fn default() -> Self {
        Self {
            stop: None,
            progress: &NoProgress,
            block: BLOCK_RUNS,
        }
    }
}

impl<'a> Control<'a> {
    /// A control with this stop flag and no progress output.
    pub fn new(stop: &'a AtomicBool) -> Self {
        Self {
            stop: Some(stop),
            ..Self::default()
        }
    }

    /// The same control reporting to `progress`.
    pub fn with_progress(self, progress: &'a dyn Progress) -> Self {
        Self { progress, ..self }
    }

    /// The same control with blocks of `block` runs (at least one).
    pub fn with_blocks(self, block: usize) -> Self {
        Self {
            block: block.max(1),
            ..self
        }
    }

    /// `true` once a stop was asked for.
    pub fn stopped(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }
}

/// How much of an experiment's plan is in its result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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

impl std::ops::Add for Completeness {
    type Output = Completeness;
    fn add(self, other: Completeness) -> Completeness {
        Completeness {
            planned: self.planned + other.planned,
            present: self.present + other.present,
        }
    }
}

impl std::iter::Sum for Completeness {
    fn sum<I: Iterator<Item = Completeness>>(iter: I) -> Completeness {
        iter.fold(
            Completeness {
                planned: 0,
                present: 0,
            },
            |a, b| a + b,
        )
    }
}

impl fmt::Display for Completeness {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_complete() {
            write!(f, "complete: {} points", self.planned)
        } else {
            write!(f, "incomplete: {} of {} points", self.present, self.planned)
        }
    }
}

/// What an experiment will cost, estimated before any work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Runs planned.
    pub runs: u64,
    /// RK4 steps, at most (runs cut short by a capsize take fewer; basin cells that have not
    /// settled take up to their extensions).
    pub steps: f64,
    /// Peak memory of the result and the work in flight, in bytes.
    pub bytes: f64,
}

impl std::ops::Add for Estimate {
    type Output = Estimate;
    fn add(self, other: Estimate) -> Estimate {
        Estimate {
            runs: self.runs + other.runs,
            steps: self.steps + other.steps,
            bytes: self.bytes + other.bytes,
        }
    }
}

impl std::iter::Sum for Estimate {
    fn sum<I: Iterator<Item = Estimate>>(iter: I) -> Estimate {
        iter.fold(
            Estimate {
                runs: 0,
                steps: 0.0,
                bytes: 0.0,
            },
            |a, b| a + b,
        )
    }
}

impl fmt::Display for Estimate {
    /// `162 runs, 4.9e7 RK4 steps, about 2.1 MB of memory`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} runs, {:.2e} RK4 steps, about {} of memory",
            self.runs,
            self.steps,
            human_bytes(self.bytes)
        )
    }
}

/// `2.1 MB`, `3.4 GB`.
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 5] = ["B", "kB", "MB", "GB", "TB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1000.0 && unit < UNITS.len() - 1 {
        value /= 1000.0;
        unit += 1;
    }
    format!("{value:.1} {}", UNITS[unit])
}

/// A table of an experiment's result, written as CSV.
pub struct Table<'a> {
    /// `None` for the experiment's main table; `Some(name)` for a companion written beside it
    /// as `<main stem>.<name>.csv` (the basin's `attractors`).
    pub companion: Option<&'static str>,
    /// The column names.
    pub header: Vec<&'static str>,
    /// The rows, each as many fields as the header, produced as they are written.
    pub rows: Box<dyn Iterator<Item = Vec<String>> + 'a>,
}

/// An experiment, checked and ready to run.
pub trait Experiment: Sync {
    /// Runs planned.
    fn planned(&self) -> usize;
    /// What it will cost.
    fn estimate(&self) -> Estimate;
    /// The names of the companion tables its result writes beside the main CSV (see
    /// [`Table::companion`]).
    fn companion_tables(&self) -> &'static [&'static str] {
        &[]
    }
    /// Runs it on rayon's current pool; the result, boxed (each experiment type also has a
    /// `run` giving its own result type).
    fn run_boxed(&self, ctl: Control) -> Box<dyn ExperimentResult>;
}

/// The result of an experiment: what every output needs.
pub trait ExperimentResult: Send + Sync {
    /// How many of the planned points are present.
    fn completeness(&self) -> Completeness;
    /// The figure title: what is plotted, then ` — ` and the fixed parameters.
    fn title(&self) -> String;
    /// The CSV tables: the main one first, then companions.
    fn tables(&self) -> Vec<Table<'_>>;
    /// Lines worth printing after the run (the basin's attractors), if any.
    fn report(&self) -> Option<String> {
        None
    }
    /// The figure.
    #[cfg(feature = "figures")]
    fn figure(&self) -> Result<crate::figures::Figure, crate::figures::FigureError>;
    /// Logs the data into a recording (the layout and the summary are logged by
    /// [`crate::recording::results::write_result`]).
    #[cfg(feature = "recording")]
    fn record(&self, rec: &rerun::RecordingStream) -> rerun::RecordingStreamResult<()>;
    /// The viewer layout of the recording.
    #[cfg(feature = "recording")]
    fn layout(&self) -> crate::recording::blueprint::ExperimentLayout;
    /// The result as a JSON document, for the experiments that write one (`--json`).
    #[cfg(feature = "cli")]
    fn json(&self) -> Option<serde_json::Value> {
        None
    }
}

/// A labelled initial condition.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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

    /// Labels `A`, `B`, … for initial conditions given without names; the paper's A and B
    /// when none are given.
    pub fn labelled(ics: &[[f64; 4]]) -> Vec<NamedIc> {
        if ics.is_empty() {
            return NamedIc::paper();
        }
        ics.iter()
            .enumerate()
            .map(|(i, ic)| NamedIc::new(char::from(b'A' + (i % 26) as u8).to_string(), *ic))
            .collect()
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

/// `T = 3000, dt = 0.01`: the run settings a figure title names.
pub(crate) fn settings(spec: &RunSpec) -> String {
    format!("T = {}, dt = {}", spec.t_end, spec.dt)
}

/// The roll angle (rad) a continued state whose roll has died out is given, by default (see
/// [`sweep::SweepSpec::roll_seed`]).
pub const ROLL_SEED: f64 = 1e-3;

/// One pass of parameter continuation: `values` in order, the first point from `first`'s
/// initial state, every further point from the previous point's last stroboscopic section
/// (see [`sweep`] for the details and the roll seed).
pub(crate) struct Pass {
    /// The run at the base parameters from the pass's initial condition.
    pub first: Run,
    /// The parameter varied.
    pub param: Param,
    /// The values, in the order of the pass.
    pub values: Vec<f64>,
    /// See [`sweep::SweepSpec::roll_seed`].
    pub roll_seed: f64,
}

/// A point of a continuation pass: the value, the state it started from, its diagnosis.
pub(crate) struct PassPoint {
    pub value: f64,
    pub initial: State,
    pub diagnosis: crate::analysis::Diagnosis,
}

/// A pass in progress, as the ensemble engine's job source.
struct PassProgress<'a> {
    pass: &'a Pass,
    state: State,
    in_flight: bool,
    points: Vec<PassPoint>,
}

/// The passes in progress: each offers its next point once its previous one is done.
struct Passes<'a>(Vec<PassProgress<'a>>, &'a dyn Progress);

impl crate::ensemble::Jobs for Passes<'_> {
    fn next(&mut self) -> Option<(usize, Run)> {
        self.0.iter_mut().enumerate().find_map(|(key, p)| {
            let value = *p.pass.values.get(p.points.len())?;
            if p.in_flight {
                return None;
            }
            p.in_flight = true;
            Some((
                key,
                p.pass.first.at(p.pass.param, value).starting_at(p.state),
            ))
        })
    }

    fn finish(&mut self, key: usize, diagnosis: crate::analysis::Diagnosis) {
        let p = &mut self.0[key];
        p.in_flight = false;
        let initial = p.state;
        p.state = sweep::continued_state(&diagnosis, p.pass.first.initial(), p.pass.roll_seed);
        p.points.push(PassPoint {
            value: p.pass.values[p.points.len()],
            initial,
            diagnosis,
        });
        self.1.point_done();
    }
}

/// Runs continuation passes side by side, in lanes of the ensemble engine (each pass is
/// sequential, the passes are independent; on the plain path each pass is a rayon task of its
/// own, see [`crate::ensemble::drive`]). A pass ends at its last value, or at a stop: the
/// points before it are kept.
pub(crate) fn continue_passes(
    passes: &[Pass],
    opts: &crate::analysis::DiagnosticsOptions,
    ctl: &Control,
) -> Vec<Vec<PassPoint>> {
    crate::ensemble::in_chunks(
        passes,
        opts,
        ctl,
        |chunk| {
            Passes(
                chunk
                    .iter()
                    .map(|pass| PassProgress {
                        pass,
                        state: pass.first.initial(),
                        in_flight: false,
                        points: Vec::with_capacity(pass.values.len()),
                    })
                    .collect(),
                ctl.progress,
            )
        },
        |jobs| jobs.0.into_iter().map(|p| p.points).collect(),
    )
}

/// The runs of `units` (`run_of` gives each unit's run), diagnosed with `opts` on the ensemble
/// engine block by block (blocks of [`Control::block`]) as the iterator is consumed, each
/// reduced by `unit_of` to what its unit keeps as soon as its block is done: the memory in
/// flight is a block's diagnoses, not every run's. `None` for a run a stop left undone.
pub(crate) fn diagnosed_in_blocks<'a, U: 'a>(
    units: Vec<usize>,
    opts: crate::analysis::DiagnosticsOptions,
    ctl: &'a Control<'a>,
    run_of: impl Fn(usize) -> Run + 'a,
    unit_of: impl Fn(usize, &Run, &crate::analysis::Diagnosis) -> U + 'a,
) -> Box<dyn Iterator<Item = Option<U>> + 'a> {
    let block = ctl.block;
    let blocks = (0..units.len()).step_by(block);
    Box::new(blocks.flat_map(move |start| {
        let block = &units[start..(start + block).min(units.len())];
        let runs: Vec<Run> = block.iter().map(|&u| run_of(u)).collect();
        crate::ensemble::diagnose_all(&runs, &opts, ctl)
            .into_iter()
            .zip(block.iter().zip(&runs))
            .map(|(d, (&u, run))| d.map(|d| unit_of(u, run, &d)))
            .collect::<Vec<_>>()
    }))
}

/// The most stroboscopic sections a diagnosis of `run` keeps.
pub(crate) fn kept_sections(opts: &crate::analysis::DiagnosticsOptions, run: &Run) -> f64 {
    (run.spec().t_end * run.spec().steady_fraction / run.params().forcing_period())
        .ceil()
        .min(opts.section_limit as f64)
}

/// Bytes of one diagnosis in flight with its sections: what a worker holds while a point
/// runs.
pub(crate) fn diagnosis_bytes(opts: &crate::analysis::DiagnosticsOptions, run: &Run) -> f64 {
    let spectrum = if opts.spectrum {
        crate::analysis::spectrum::MAX_BYTES as f64
    } else {
        0.0
    };
    let sections =
        kept_sections(opts, run) * std::mem::size_of::<crate::simulation::Section>() as f64;
    std::mem::size_of::<crate::analysis::Diagnosis>() as f64 + sections + spectrum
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
    fn parameter_ranges_read_and_check() {
        let r: ParamRange = "omega2:0.40:0.60:81".parse().unwrap();
        assert_eq!(r, ParamRange::new(Param::Omega2, 0.40, 0.60, 81));
        assert_eq!(r.to_string().parse::<ParamRange>().unwrap(), r);
        let e = "omega3:0:1:2".parse::<ParamRange>().unwrap_err();
        assert!(e.contains("omega3") && e.contains("omega2"), "{e}");
        assert!("omega2:0:1".parse::<ParamRange>().is_err());
        let base = RunSpec::paper(crate::model::Params::default(), State::from(IC_A));
        let first = r.check(&base).unwrap();
        assert_eq!(first.params().omega2, 0.40);
        let bad = |r: ParamRange, needle: &str| {
            let e = r.check(&base).unwrap_err().to_string();
            assert!(e.contains(needle), "{e} should mention {needle}");
        };
        bad(ParamRange::new(Param::Omega2, -0.1, 0.6, 3), "omega2");
        bad(
            ParamRange::new(Param::Omega2, 0.4, 0.6, 0),
            "number of points",
        );
        bad(
            ParamRange::new(Param::F1, 0.0, 1.0, MAX_POINTS + 1),
            "number of points",
        );
        bad(
            ParamRange::new(Param::F1, 0.1, 0.1, 3),
            "two different ends",
        );
        bad(ParamRange::new(Param::F1, 0.0, f64::NAN, 3), "last value");
        bad(ParamRange::new(Param::F1, 0.0, 1e300, 3), "last value");
    }
}
