//! A run streamed while it runs: a simulation thread integrates the model and sends blocks of
//! samples over a bounded crossbeam channel to a logger thread that writes them to Rerun (what
//! `pitchroll run` does).
//!
//! The channel never drops a sample: when the sink is slow, the producer waits. On a stop
//! request (Ctrl-C) the simulation ends at the next poll, everything simulated so far is
//! logged, and the summary says it was interrupted. Memory does not grow with the run: blocks
//! are sent when they hold [`BLOCK_SAMPLES`] samples or [`BLOCK_SECTIONS`] sections, and the
//! diagnosis keeps bounded windows.
//!
//! The logger thread also hands every block to a [`BlockObserver`]: [`super::KeptRun`] keeps
//! the samples for the caller (the Python package's arrays; [`StreamedRun::replay`] records
//! them again), [`super::RunCsv`] writes them to CSV as they come (`--csv`). Without a
//! recording the blocks go to the observer alone.
//!
//! With a ramp ([`StreamSpec::ramp`]) one parameter drifts over the run
//! ([`crate::model::RampedPitchRoll`]); the recording has it on a timeline of its own with
//! the dynamic bifurcation diagram (see [`super::logger`]), and the summary gives the live
//! monitor's events with the parameter's value at each.
//!
//! In an irregular sea ([`StreamSpec::sea`]) the run is driven by the sea's forcing in place
//! of the harmonic one ([`crate::Driven`]); the recording has the forcing as a series of its
//! own (`series/forcing`), and, the forcing having no period, no sections after `t = 0`: no
//! regime by period, no Floquet exponent, no live regime guesses.

use super::logger::{Logger, SampleBlock};
use super::samples::{BlockObserver, KeptRun};
use super::scene::SceneScale;
use super::viewer::ViewerReport;
use super::{blueprint, Recording, RecordingError};
use crate::analysis::live::{Event, LiveMonitor};
use crate::analysis::regime::Classification;
use crate::analysis::spectrum::Spectra;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::forcing::{Driven, Forcing, Harmonic};
use crate::model::ship::{Ship, ShipSpec};
use crate::model::MAX_PARAMETER_VALUE;
use crate::model::{ForcedSystem, Params, PitchRoll, Ramp, RampedPitchRoll, State};
use crate::sea::Sea;
use crate::simulation::{Ending, Observer, Run, RunSpec, Section, SpecError, MAX_T_END};
use crossbeam_channel::{bounded, Sender};
use std::fmt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Samples per block sent from the simulation thread to the logger.
pub const BLOCK_SAMPLES: usize = 8192;
/// Sections per block at most: with a large `log_every` a block fills with sections first.
pub const BLOCK_SECTIONS: usize = 1024;
/// Blocks that may wait in the channel before the simulation thread waits for the logger.
pub const CHANNEL_BLOCKS: usize = 4;
/// The slowest pace accepted, in model time units per wall-clock second.
pub const MIN_REALTIME: f64 = 1e-6;

/// Everything a streamed run does, apart from where the data goes; unchecked.
/// [`StreamSpec::validate`] makes it a [`StreamedRun`].
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSpec {
    /// The run itself.
    pub run: RunSpec,
    /// A parameter drifting linearly over the run, from its `from` at `t = 0` to its `to` at
    /// `t_end`, instead of held at its value in `run.params` (see [`RunSpec::ramped`]).
    pub ramp: Option<Ramp>,
    /// The ship whose righting curve and roll damping the run integrates (`None`: the
    /// paper's pendulum).
    pub ship: Option<&'static ShipSpec>,
    /// The irregular sea that drives the run in place of the harmonic forcing of
    /// `run.params` (whose f1, f2 and Ω it then leaves unused); `None`: the paper's forcing.
    pub sea: Option<Sea>,
    /// Which diagnostics to compute.
    pub diagnostics: DiagnosticsOptions,
    /// Log every Nth step (the initial state is always logged).
    pub log_every: u64,
    /// Pace the simulation at this many model time units per wall-clock second.
    pub realtime: Option<f64>,
    /// How the state is shown in 3D.
    pub scene: SceneScale,
    /// Length, in model time units, of the trail the phase portraits show.
    pub trail: f64,
}

/// A setting of a streamed run, for error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamSetting {
    /// Log every Nth step.
    LogEvery,
    /// The pace, in time units per second.
    Realtime,
    /// The phase portraits' trail.
    Trail,
    /// The 3D view's pitch scale.
    PitchScale,
    /// The drifting parameter's ramp.
    Ramp,
}

impl fmt::Display for StreamSetting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            StreamSetting::LogEvery => "logging interval in steps",
            StreamSetting::Realtime => "pace in time units per second",
            StreamSetting::Trail => "phase-portrait trail in time units",
            StreamSetting::PitchScale => "pitch scale in degrees per unit of x",
            StreamSetting::Ramp => "ramp",
        })
    }
}

/// Something that stops a run from being streamed.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The run's specification is invalid.
    #[error(transparent)]
    Run(#[from] SpecError),
    /// A setting of the stream is invalid.
    #[error("{setting} = {value} {allowed}")]
    Setting {
        /// The setting.
        setting: StreamSetting,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The recording could not be opened, written or finished.
    #[error(transparent)]
    Recording(#[from] RecordingError),
}

impl StreamSpec {
    /// Checks the run (with its ramp, at both ends: [`RunSpec::ramped`]) and the stream's
    /// own settings, and returns the streamed run. A ramp's two values must also fit the
    /// recording's parameter timeline, which counts millionths in an `i64`.
    pub fn validate(&self) -> Result<StreamedRun, StreamError> {
        let setting = |setting, value: String, allowed: String| {
            Err(StreamError::Setting {
                setting,
                value,
                allowed,
            })
        };
        if let (Some(sea), Some(ramp)) = (&self.sea, self.ramp) {
            return setting(
                StreamSetting::Ramp,
                ramp.to_string(),
                format!(
                    "drifts a parameter of a run in the harmonic forcing: a run in {} holds \
                     its parameters fixed",
                    sea.describe()
                ),
            );
        }
        if let (Some(ship), Some(ramp)) = (self.ship, self.ramp) {
            return setting(
                StreamSetting::Ramp,
                ramp.to_string(),
                format!(
                    "is for the paper's pendulum: a run of the ship {:?} holds its parameters \
                     fixed",
                    ship.name
                ),
            );
        }
        let (run, ramped) = match self.ramp {
            None => (self.run.validate()?, None),
            Some(ramp) => {
                if ![ramp.from, ramp.to]
                    .iter()
                    .all(|v| v.is_finite() && v.abs() <= MAX_PARAMETER_VALUE)
                {
                    return setting(
                        StreamSetting::Ramp,
                        ramp.to_string(),
                        format!(
                            "both values must be finite numbers of magnitude at most \
                             {MAX_PARAMETER_VALUE:e} (the recording's parameter timeline \
                             counts millionths)"
                        ),
                    );
                }
                let ramped = self.run.ramped(ramp)?;
                // The same run at the ramp's start, held there (checked by `ramped`).
                (ramped.spec().validate()?, Some(ramped))
            }
        };
        if self.log_every == 0 {
            return setting(
                StreamSetting::LogEvery,
                "0".into(),
                "must be an integer >= 1".into(),
            );
        }
        if let Some(rate) = self.realtime {
            if !(rate.is_finite() && (MIN_REALTIME..=MAX_T_END).contains(&rate)) {
                return setting(
                    StreamSetting::Realtime,
                    crate::work::number(rate),
                    format!(
                        "must be a finite number of time units per second from {MIN_REALTIME:e} to {:e}",
                        MAX_T_END
                    ),
                );
            }
        }
        if !(self.trail.is_finite() && self.trail > 0.0 && self.trail <= MAX_T_END) {
            return setting(
                StreamSetting::Trail,
                crate::work::number(self.trail),
                format!("must be a finite number of time units > 0 and at most {MAX_T_END:e}"),
            );
        }
        let pitch = self.scene.pitch_deg_per_unit_x;
        if !(pitch.is_finite() && pitch.abs() <= 3600.0) {
            return setting(
                StreamSetting::PitchScale,
                crate::work::number(pitch),
                "must be a finite number of degrees per unit of x, at most 3600 in magnitude"
                    .into(),
            );
        }
        let integrated = match (ramped, self.ship, &self.sea) {
            (Some(ramped), _, _) => Integrated::Ramped(ramped),
            (None, None, None) => Integrated::Pendulum,
            (None, Some(ship), None) => Integrated::Ship(run.with_ship(ship)),
            (None, None, Some(sea)) => Integrated::PendulumInSea(run.driven_by(sea.clone())?),
            (None, Some(ship), Some(sea)) => {
                Integrated::ShipInSea(run.with_ship(ship).driven_by(sea.clone())?)
            }
        };
        Ok(StreamedRun {
            spec: self.clone(),
            run,
            integrated,
        })
    }
}

/// A checked streamed run.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamedRun {
    spec: StreamSpec,
    /// The run at fixed parameters (with a ramp: held at the ramp's start).
    run: Run,
    /// What it integrates.
    integrated: Integrated,
}

/// The system a streamed run integrates: the model, and what drives it.
#[derive(Debug, Clone, PartialEq)]
enum Integrated {
    /// The paper's pendulum in its harmonic forcing: [`StreamedRun::run`].
    Pendulum,
    /// The pendulum with one parameter drifting.
    Ramped(Run<RampedPitchRoll>),
    /// A ship in the harmonic forcing.
    Ship(Run<Ship>),
    /// The pendulum in an irregular sea.
    PendulumInSea(Run<Driven<PitchRoll, Sea>>),
    /// A ship in an irregular sea.
    ShipInSea(Run<Driven<Ship, Sea>>),
}

/// The summary of a run: what `--json` prints and what the recording's `summary` holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunSummary {
    /// Pitch amplitude: max |x| over the steady-state window.
    pub a1: f64,
    /// Roll amplitude: max |φ| over the steady-state window (radians).
    pub a2: f64,
    /// The motion's regime in the steady window.
    pub regime: String,
    /// For periodic motion, the period in forcing periods (roll at Ω/2 gives 2).
    pub period: Option<u32>,
    /// Whether the roll mode is excited.
    pub roll_excited: bool,
    /// Largest Lyapunov exponent per unit of model time, with `--lyapunov`.
    pub lyapunov: Option<f64>,
    /// How far `lyapunov` can be trusted: the steady window it was averaged over and its two
    /// halves' estimates.
    pub lyapunov_convergence: Option<crate::analysis::ExponentConvergence>,
    /// With `--lyapunov`, for a run that settled on a periodic orbit at fixed parameters: the
    /// orbit's Floquet exponent, `ln|μ_max|` over its period (Newton from the last section),
    /// what the exponent converges to.
    pub floquet_exponent: Option<f64>,
    /// All four Lyapunov exponents, with `--lyapunov-spectrum`.
    pub lyapunov_spectrum: Option<[f64; 4]>,
    /// Dominant angular frequencies of x and φ in the steady window.
    pub frequencies: Option<crate::analysis::spectrum::Frequencies>,
    /// The harmonic amplitudes of x at Ω and φ at Ω/2, and x's mean, over the steady
    /// window's whole roll cycles (first-order theory's amplitudes).
    pub harmonics: Option<crate::analysis::Harmonics>,
    /// How the run ended: `completed`, `capsized`, `diverged` or `interrupted`, with the time.
    pub ending: Ending,
    /// Requested end time.
    pub t_end: f64,
    /// Time of the last valid state.
    pub t_reached: f64,
    /// Step length (with an adaptive method: the output step).
    pub dt: f64,
    /// The integrator.
    pub method: crate::Method,
    /// Steps integrated (with an adaptive method: output steps).
    pub steps: u64,
    /// Samples (states) written to the recording.
    pub samples_logged: u64,
    /// Stroboscopic sections written to the recording.
    pub sections_logged: u64,
    /// Every how many steps a sample was logged.
    pub log_every: u64,
    /// Fraction of the run that is the steady-state window.
    pub steady_fraction: f64,
    /// The model parameters (with a ramp: at `t = 0`).
    pub params: Params,
    /// With a ramp: the drifting parameter, its two ends, and the live monitor's events with
    /// the parameter's value at each (absent without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp: Option<RampReport>,
    /// In an irregular sea: what the sea is (absent in the harmonic forcing, whose f1, f2
    /// and Ω are in `params`; in a sea they are unused).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sea: Option<SeaReport>,
    /// The initial condition (x, ẋ, φ, φ̇).
    pub ic: [f64; 4],
    /// The `.rrd` file written, if any.
    pub recording: Option<PathBuf>,
    /// The URL of the gRPC server this process hosted, if any.
    pub served_url: Option<String>,
    /// Why the `.rrd` file could not be written completely, if it could not (it then has no
    /// final name: `recording` is `null`).
    pub recording_error: Option<String>,
    /// What each viewer streamed to got: whether it went away, when, and what it missed.
    pub viewers: Vec<ViewerReport>,
    /// The CSV tables written (`--csv`: the samples, then the sections), if any.
    pub tables: Vec<PathBuf>,
    /// Why the CSV tables could not be written whole, if they could not (`tables` is then
    /// empty).
    pub tables_error: Option<String>,
}

/// What a run in an irregular sea reports about the sea: `{"forcing": "an irregular sea of
/// 200 components (realisation 0 of seed 7)", "components": 200, …}`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeaReport {
    /// The forcing in words ([`Forcing::describe`]).
    pub forcing: String,
    /// The number of components.
    pub components: usize,
    /// The realisation's significant forcing amplitude, `4·√(Σᵢ aᵢ²/2)` (near the sea
    /// state's fs times the square root of the share of m0 its band keeps).
    pub significant: f64,
    /// The moment on roll as a multiple of the force on pitch, κ.
    pub roll_ratio: f64,
    /// The fastest component's frequency.
    pub fastest_frequency: f64,
}

impl SeaReport {
    fn new(sea: &Sea) -> Self {
        Self {
            forcing: sea.describe(),
            components: sea.components().len(),
            significant: sea.significant(),
            roll_ratio: sea.roll_ratio(),
            fastest_frequency: sea.fastest_frequency(),
        }
    }
}

/// What a run with a ramp reports about it: `{"param": "f1", "from": 0, "to": 0.03,
/// "events": […]}`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RampReport {
    /// The drifting parameter and its two ends.
    #[serde(flatten)]
    pub ramp: Ramp,
    /// The live monitor's events, oldest first.
    pub events: Vec<RampEvent>,
}

/// A live-monitor event of a run with a ramp, and the drifting parameter's value when it
/// happened: `{"event": "roll-switched-on", "t": …, "amplitude": …, "param_value": …}`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RampEvent {
    /// The event, with its own fields.
    #[serde(flatten)]
    pub event: Event,
    /// The drifting parameter's value at the event's time.
    pub param_value: f64,
}

impl RampReport {
    fn new(system: &RampedPitchRoll, events: &[Event]) -> Self {
        Self {
            ramp: *system.ramp(),
            events: events
                .iter()
                .map(|&event| RampEvent {
                    event,
                    param_value: system.value_at(event.t()),
                })
                .collect(),
        }
    }
}

impl RunSummary {
    /// The summary of a run of `spec` (at fixed parameters unless `ramped`).
    fn new(
        spec: &RunSpec,
        floquet_exponent: Option<f64>,
        log_every: u64,
        diagnosis: &Diagnosis,
        counts: (u64, u64),
    ) -> Self {
        Self {
            a1: diagnosis.a1,
            a2: diagnosis.a2,
            regime: diagnosis.classification.regime.to_string(),
            period: diagnosis.classification.period,
            roll_excited: diagnosis.classification.roll_excited,
            lyapunov: diagnosis.lyapunov,
            lyapunov_convergence: diagnosis.lyapunov_convergence,
            floquet_exponent,
            lyapunov_spectrum: diagnosis.lyapunov_spectrum,
            frequencies: diagnosis.frequencies,
            harmonics: diagnosis.harmonics,
            ending: diagnosis.outcome.ending,
            t_end: spec.t_end,
            t_reached: diagnosis.outcome.t_last,
            dt: spec.dt,
            method: spec.method,
            steps: diagnosis.outcome.steps,
            samples_logged: counts.0,
            sections_logged: counts.1,
            log_every,
            steady_fraction: spec.steady_fraction,
            params: spec.params,
            ramp: None,
            sea: None,
            ic: spec.initial.into(),
            recording: None,
            served_url: None,
            recording_error: None,
            viewers: Vec::new(),
            tables: Vec::new(),
            tables_error: None,
        }
    }

    /// The summary as a markdown document, for the recording.
    pub fn to_markdown(&self) -> String {
        let opt = |v: Option<f64>| v.map_or("–".to_owned(), |v| format!("{v:.6}"));
        let ending = match self.ending {
            Ending::Completed => self.ending.to_string(),
            _ => format!("**{}**", self.ending),
        };
        let [x, xd, phi, phid] = self.ic;
        let mut text = format!(
            "# pitchroll run\n\n\
             **Parameters:** {}\n\n\
             | setting | value |\n|---|---|\n\
             | initial (x, ẋ, φ, φ̇) | ({x}, {xd}, {phi}, {phid}) |\n\
             | t_end, dt | {}, {} |\n| integrator | {} |\n\
             | steady window | last {} of the run |\n\n\
             | result | value |\n|---|---|\n\
             | a1 = max abs(x) | {:.6} |\n| a2 = max abs(φ) [rad] | {:.6} |\n\
             | regime | {}{} |\n| roll excited | {} |\n\
             | largest Lyapunov exponent | {} |\n\
             | Floquet exponent of the settled orbit | {} |\n\
             | ending | {} |\n| steps | {} |\n| samples logged | {} (every {} steps) |\n",
            self.params,
            self.t_end,
            self.dt,
            self.method,
            self.steady_fraction,
            self.a1,
            self.a2,
            self.regime,
            self.period
                .map_or(String::new(), |k| format!(", period {k}")),
            self.roll_excited,
            match (self.lyapunov, self.lyapunov_convergence) {
                (Some(l), Some(c)) => format!("{l:.6} {c}"),
                (l, _) => opt(l),
            },
            opt(self.floquet_exponent),
            ending,
            self.steps,
            self.samples_logged,
            self.log_every,
        );
        if let Some(sea) = &self.sea {
            text.push_str(&format!(
                "\n**Forcing:** {}, significant amplitude 4√(Σa²/2) = {:.6}, fastest \
                 component at Ω = {:.6}, moment on roll κ = {} times the force on pitch; f₁, \
                 f₂ and Ω above are unused. With no period there are no sections after t = 0: \
                 no regime by period, no Floquet exponent.\n",
                sea.forcing, sea.significant, sea.fastest_frequency, sea.roll_ratio
            ));
        }
        if let Some(report) = &self.ramp {
            let Ramp { param, from, to } = report.ramp;
            text.push_str(&format!(
                "\n**Ramp:** {} drifts from {from} at t = 0 to {to} at t = {}; the parameters \
                 above are those at t = 0.\n\n| t | {param} | event |\n|---|---|---|\n",
                param.symbol(),
                self.t_end,
            ));
            for e in &report.events {
                text.push_str(&format!(
                    "| {:.1} | {:.6} | {} |\n",
                    e.event.t(),
                    e.param_value,
                    e.event
                ));
            }
        }
        text
    }
}

/// The simulation side of the channel: batches samples into blocks, adds the live monitor's
/// verdicts and events, and paces the run.
struct BlockSender<'a> {
    tx: Sender<SampleBlock>,
    monitor: LiveMonitor,
    /// Every event so far, for the summary of a run with a ramp.
    history: Option<Vec<Event>>,
    last_guess: Option<Classification>,
    block: SampleBlock,
    log_every: u64,
    pacer: Option<Pacer<'a>>,
    disconnected: bool,
    samples: u64,
    sections: u64,
}

/// Holds the simulation to a rate of model time per wall-clock second. Its waits are cut into
/// slices of at most [`PACE_SLICE`] and end as soon as a stop is asked for.
struct Pacer<'a> {
    started: Instant,
    rate: f64,
    next_check: f64,
    stop: Option<&'a AtomicBool>,
}

/// How often, in wall-clock seconds, a paced run hands its samples to the logger.
const PACE_INTERVAL: f64 = 0.05;
/// The longest uninterrupted sleep of a paced run.
const PACE_SLICE: Duration = Duration::from_millis(20);

impl Pacer<'_> {
    fn stopped(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }

    /// The wall time, since the start, at which model time `t` is due.
    fn due(&self, t: f64) -> Duration {
        // The rate is at least MIN_REALTIME and t at most MAX_T_END: the due time fits.
        Duration::try_from_secs_f64(t / self.rate).unwrap_or(Duration::MAX)
    }

    /// Waits until model time `t` is due, or a stop is asked for.
    fn wait_until(&self, t: f64) {
        let due = self.due(t);
        while !self.stopped() {
            let elapsed = self.started.elapsed();
            if elapsed >= due {
                break;
            }
            std::thread::sleep((due - elapsed).min(PACE_SLICE));
        }
    }
}

impl BlockSender<'_> {
    /// Moves the monitor's new events into the block (and the history, if kept).
    fn take_events(&mut self) {
        let events = self.monitor.drain_events();
        if let Some(history) = &mut self.history {
            history.extend_from_slice(&events);
        }
        self.block.events.extend(events);
    }

    fn send(&mut self) {
        if self.block.is_empty() || self.disconnected {
            return;
        }
        let full = std::mem::replace(&mut self.block, SampleBlock::with_capacity(BLOCK_SAMPLES));
        let (samples, sections) = (full.steps.len() as u64, full.sections.len() as u64);
        if self.tx.send(full).is_ok() {
            self.samples += samples;
            self.sections += sections;
        } else {
            self.disconnected = true;
        }
    }
}

impl Observer for BlockSender<'_> {
    #[inline]
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        self.monitor.on_step(step, t, y);
        if step.is_multiple_of(self.log_every) {
            self.block.push(step, t, y);
            if self.block.steps.len() >= BLOCK_SAMPLES {
                self.send();
            }
        }
        let Some(pacer) = &mut self.pacer else {
            return;
        };
        if t >= pacer.next_check && !pacer.stopped() {
            pacer.next_check = t + PACE_INTERVAL * pacer.rate;
            if pacer.due(t) > pacer.started.elapsed() {
                // Hand what is ready to the viewer before waiting.
                self.send();
                if let Some(pacer) = &self.pacer {
                    pacer.wait_until(t);
                }
            }
        }
    }

    fn on_section(&mut self, section: &Section) {
        self.block.sections.push(*section);
        self.monitor.on_section(section);
        if let Some(snapshot) = self.monitor.latest().filter(|s| s.k == section.k) {
            self.block.snapshots.push(*snapshot);
            if self.last_guess != Some(snapshot.classification) {
                self.last_guess = Some(snapshot.classification);
                self.block
                    .regime_changes
                    .push((snapshot.t, snapshot.classification));
            }
        }
        self.take_events();
        if self.block.sections.len() >= BLOCK_SECTIONS {
            self.send();
        }
    }

    fn keep_going(&mut self) -> bool {
        !self.disconnected
    }
}

impl StreamedRun {
    /// The run at fixed parameters; with a ramp, the run held at the ramp's start (what
    /// [`StreamedRun::record`] integrates is then [`StreamedRun::ramped`]).
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// The run with its parameter drifting, with a ramp.
    pub fn ramped(&self) -> Option<&Run<RampedPitchRoll>> {
        match &self.integrated {
            Integrated::Ramped(ramped) => Some(ramped),
            _ => None,
        }
    }

    /// The specification.
    pub fn spec(&self) -> &StreamSpec {
        &self.spec
    }

    /// The name the recording carries in the viewer: its main parameters (and its ramp,
    /// `pitchroll f1:0:0.03, ω₁ = 1, …`; its ship; its sea, without the harmonic forcing's
    /// parameters, which a sea leaves unused).
    pub fn recording_name(&self) -> String {
        let params = self.run.params();
        match &self.integrated {
            Integrated::Pendulum => format!("pitchroll {params}"),
            Integrated::Ramped(ramped) => {
                let ramp = ramped.system().ramp();
                format!(
                    "pitchroll {ramp}, {}",
                    ramped.params().except(&[ramp.param])
                )
            }
            Integrated::Ship(ship) => {
                format!("pitchroll {}: {params}", ship.system().ship().name)
            }
            Integrated::PendulumInSea(driven) => format!(
                "pitchroll in {}: {}",
                driven.system().forcing().describe(),
                params.except(&Harmonic::PARAMS)
            ),
            Integrated::ShipInSea(driven) => format!(
                "pitchroll {} in {}: {}",
                driven.system().model().ship().name,
                driven.system().forcing().describe(),
                params.except(&Harmonic::PARAMS)
            ),
        }
    }

    /// The sea that drives the run, if any.
    pub fn sea(&self) -> Option<&Sea> {
        self.spec.sea.as_ref()
    }

    /// Integrates, diagnoses and records the run into `recording` (if any), handing every
    /// block to `observer` as it is logged; returns its summary.
    ///
    /// `stop` ends the run early (Ctrl-C); what was simulated until then is still recorded in
    /// full. `warn` hears, once each, of viewers that went away (with the model time). The
    /// caller finishes the recording ([`Recording::finish`]) when it is done with it (a
    /// `--serve` server, for one, serves until then).
    pub fn record(
        &self,
        recording: Option<&Recording>,
        observer: &mut dyn BlockObserver,
        stop: Option<&AtomicBool>,
        warn: &(dyn Fn(String) + Sync),
    ) -> Result<RunSummary, StreamError> {
        match &self.integrated {
            Integrated::Pendulum => {
                self.record_run(&self.run, None, recording, observer, stop, warn)
            }
            Integrated::Ramped(ramped) => self.record_run(
                ramped,
                Some(ramped.system()),
                recording,
                observer,
                stop,
                warn,
            ),
            Integrated::Ship(ship) => self.record_run(ship, None, recording, observer, stop, warn),
            Integrated::PendulumInSea(driven) => {
                self.record_run(driven, None, recording, observer, stop, warn)
            }
            Integrated::ShipInSea(driven) => {
                self.record_run(driven, None, recording, observer, stop, warn)
            }
        }
    }

    /// Records into `recording` what [`StreamedRun::record`] recorded of this run, from what
    /// was `kept` of it: the same entities, values and timelines.
    pub fn replay(&self, kept: &KeptRun, recording: &Recording) -> Result<(), StreamError> {
        let logger = self.logger(recording)?;
        for block in kept.blocks(BLOCK_SAMPLES) {
            logger.log_block(&block).map_err(RecordingError::from)?;
        }
        Self::close(&logger, &kept.summary_markdown, kept.spectra.as_ref())
    }

    /// A logger on `recording`, with the viewer's layout and the static scene sent.
    fn logger(&self, recording: &Recording) -> Result<Logger, StreamError> {
        let ramp = self.ramped().map(|r| r.system());
        let mut logger = Logger::new(recording.stream.clone(), self.spec.scene);
        if let Some(ramp) = ramp {
            logger = logger.with_ramp(*ramp);
        }
        if let Some(sea) = self.sea() {
            logger = logger.with_sea(sea.clone());
        }
        blueprint::send_run_layout(
            logger.stream(),
            self.spec.trail,
            self.spec.diagnostics.lyapunov,
            ramp,
            self.sea().is_some(),
        )
        .map_err(RecordingError::from)?;
        logger.log_static_scene().map_err(RecordingError::from)?;
        Ok(logger)
    }

    /// Logs what a run's recording ends with: its summary and spectra.
    fn close(logger: &Logger, summary: &str, spectra: Option<&Spectra>) -> Result<(), StreamError> {
        logger.log_summary(summary).map_err(RecordingError::from)?;
        if let Some(spectra) = spectra {
            logger.log_spectra(spectra).map_err(RecordingError::from)?;
        }
        Ok(())
    }

    /// [`StreamedRun::record`] of `run`, whose system is `ramp` when a parameter drifts.
    fn record_run<S: ForcedSystem + Clone + Sync>(
        &self,
        run: &Run<S>,
        ramp: Option<&RampedPitchRoll>,
        recording: Option<&Recording>,
        observer: &mut dyn BlockObserver,
        stop: Option<&AtomicBool>,
        warn: &(dyn Fn(String) + Sync),
    ) -> Result<RunSummary, StreamError> {
        let viewers = recording.map_or(&[][..], |r| r.viewers());
        let logger = recording.map(|r| self.logger(r)).transpose()?;

        let (tx, rx) = bounded::<SampleBlock>(CHANNEL_BLOCKS);
        let observed = &mut *observer;
        let (diagnosis, counts, history, logged) = std::thread::scope(|scope| {
            let logger_thread = scope.spawn(move || -> Result<Option<Logger>, RecordingError> {
                for block in rx {
                    if let Some(logger) = &logger {
                        logger.log_block(&block)?;
                    }
                    observed.on_block(&block);
                    let t = block.times.last().or(block.sections.last().map(|s| &s.t));
                    for viewer in viewers {
                        if let Some(warning) = t.and_then(|&t| viewer.check(t)) {
                            warn(warning);
                        }
                    }
                }
                Ok(logger)
            });
            let simulation = std::thread::Builder::new()
                .name("simulation".into())
                .spawn_scoped(scope, move || {
                    let mut sender = BlockSender {
                        tx,
                        monitor: LiveMonitor::new(run),
                        history: ramp.map(|_| Vec::new()),
                        last_guess: None,
                        block: SampleBlock::with_capacity(BLOCK_SAMPLES),
                        log_every: self.spec.log_every,
                        pacer: self.spec.realtime.map(|rate| Pacer {
                            started: Instant::now(),
                            rate,
                            next_check: 0.0,
                            stop,
                        }),
                        disconnected: false,
                        samples: 0,
                        sections: 0,
                    };
                    let diagnosis = run.diagnose(&self.spec.diagnostics, &mut sender, stop);
                    // A capsize on the last step is seen by on_step after the last section.
                    sender.take_events();
                    sender.send();
                    let counts = (sender.samples, sender.sections);
                    (diagnosis, counts, sender.history)
                })
                .expect("the simulation thread can be spawned");
            let (diagnosis, counts, history) = simulation
                .join()
                .expect("the simulation thread does not panic");
            let logged = logger_thread
                .join()
                .expect("the logger thread does not panic");
            (diagnosis, counts, history, logged)
        });
        let logger = logged?;
        // The orbit a run at fixed parameters settled on, and its Floquet exponent.
        let floquet_exponent = (ramp.is_none() && run.system().has_sections())
            .then(|| crate::continuation::settled_exponent(run.system(), run.spec().dt, &diagnosis))
            .flatten();
        let mut summary = RunSummary::new(
            run.spec(),
            floquet_exponent,
            self.spec.log_every,
            &diagnosis,
            counts,
        );
        if let (Some(ramp), Some(history)) = (ramp, history) {
            summary.ramp = Some(RampReport::new(ramp, &history));
        }
        summary.sea = self.sea().map(SeaReport::new);
        summary.recording = recording.and_then(|r| r.file_path()).map(PathBuf::from);
        summary.served_url = recording.and_then(|r| r.served_url.clone());
        observer.on_end(&summary, diagnosis.spectra.as_ref());
        if let Some(logger) = logger {
            Self::close(&logger, &summary.to_markdown(), diagnosis.spectra.as_ref())?;
        }
        Ok(summary)
    }
}
