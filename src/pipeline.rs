//! The `run` pipeline: a simulation thread integrates the model and sends blocks of samples
//! over a bounded channel to a logger thread that writes them to Rerun.
//!
//! The channel never drops a sample: when the sink is slow, the producer waits. On a stop
//! request (Ctrl-C) the simulation ends at the next poll, everything simulated so far is
//! logged and flushed, the file is closed validly, and the summary says it was interrupted.

use crate::analysis::live::LiveMonitor;
use crate::analysis::regime::Classification;
use crate::analysis::{diagnose, Diagnosis, DiagnosticsOptions};
use crate::model::{Params, State};
use crate::recording::logger::{Logger, SampleBlock};
use crate::recording::scene::SceneScale;
use crate::recording::{blueprint, Recording, RecordingError};
use crate::simulation::{Ending, Observer, RunSpec, Section, SpecError};
use crossbeam_channel::{bounded, Sender};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Samples per block sent from the simulation thread to the logger.
pub const BLOCK_SAMPLES: usize = 8192;
/// Blocks that may wait in the channel before the simulation thread waits for the logger.
pub const CHANNEL_BLOCKS: usize = 4;

/// Everything a `pitchroll run` does, apart from where the data goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// The run itself.
    pub spec: RunSpec,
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

/// Something that stops a run from being recorded.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The run's specification is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// A setting of the pipeline is invalid.
    #[error("invalid --{name} = {value}: {allowed}")]
    Setting {
        /// The flag name.
        name: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The recording could not be opened, written or finished.
    #[error(transparent)]
    Recording(#[from] RecordingError),
}

impl RunOptions {
    /// Checks the specification and the pipeline's own settings.
    pub fn validate(&self) -> Result<(), RunError> {
        self.spec.validate()?;
        if self.log_every == 0 {
            return Err(RunError::Setting {
                name: "log-every",
                value: "0".into(),
                allowed: "must be an integer >= 1",
            });
        }
        if let Some(rate) = self.realtime {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(RunError::Setting {
                    name: "realtime",
                    value: rate.to_string(),
                    allowed: "must be a finite number of time units per second > 0",
                });
            }
        }
        if !(self.trail.is_finite() && self.trail > 0.0) {
            return Err(RunError::Setting {
                name: "trail",
                value: self.trail.to_string(),
                allowed: "must be a finite number of time units > 0",
            });
        }
        if !self.scene.pitch_deg_per_unit_x.is_finite() {
            return Err(RunError::Setting {
                name: "pitch-scale",
                value: self.scene.pitch_deg_per_unit_x.to_string(),
                allowed: "must be a finite number of degrees per unit of x",
            });
        }
        Ok(())
    }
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
    /// All four Lyapunov exponents, with `--lyapunov-spectrum`.
    pub lyapunov_spectrum: Option<[f64; 4]>,
    /// Dominant angular frequencies of x and φ in the steady window.
    pub frequencies: Option<crate::analysis::spectrum::Frequencies>,
    /// How the run ended: `completed`, `capsized`, `diverged` or `interrupted`, with the time.
    pub ending: Ending,
    /// Requested end time.
    pub t_end: f64,
    /// Time of the last valid state.
    pub t_reached: f64,
    /// Step length.
    pub dt: f64,
    /// Steps integrated.
    pub steps: u64,
    /// Samples (states) written to the recording.
    pub samples_logged: u64,
    /// Stroboscopic sections written to the recording.
    pub sections_logged: u64,
    /// Every how many steps a sample was logged.
    pub log_every: u64,
    /// Fraction of the run that is the steady-state window.
    pub steady_fraction: f64,
    /// The model parameters.
    pub params: Params,
    /// The initial condition (x, ẋ, φ, φ̇).
    pub ic: [f64; 4],
    /// The `.rrd` file written, if any.
    pub recording: Option<PathBuf>,
    /// The URL of the gRPC server this process hosted, if any.
    pub served_url: Option<String>,
}

impl RunSummary {
    fn new(opts: &RunOptions, diagnosis: &Diagnosis, counts: (u64, u64)) -> Self {
        let spec = &opts.spec;
        Self {
            a1: diagnosis.a1,
            a2: diagnosis.a2,
            regime: diagnosis.classification.regime.to_string(),
            period: diagnosis.classification.period,
            roll_excited: diagnosis.classification.roll_excited,
            lyapunov: diagnosis.lyapunov,
            lyapunov_spectrum: diagnosis.lyapunov_spectrum,
            frequencies: diagnosis.frequencies,
            ending: diagnosis.outcome.ending,
            t_end: spec.t_end,
            t_reached: diagnosis.outcome.t_last,
            dt: spec.dt,
            steps: diagnosis.outcome.steps,
            samples_logged: counts.0,
            sections_logged: counts.1,
            log_every: opts.log_every,
            steady_fraction: spec.steady_fraction,
            params: spec.params,
            ic: spec.initial.into(),
            recording: None,
            served_url: None,
        }
    }

    /// The summary as a markdown document, for the recording.
    pub fn to_markdown(&self) -> String {
        let p = &self.params;
        let opt = |v: Option<f64>| v.map_or("–".to_owned(), |v| format!("{v:.6}"));
        let ending = match self.ending {
            Ending::Completed => self.ending.to_string(),
            _ => format!("**{}**", self.ending),
        };
        format!(
            "# pitchroll run\n\n\
             | parameter | value |\n|---|---|\n\
             | ω1 (`--omega1`) | {} |\n| ω2 (`--omega2`) | {} |\n| c1 | {} |\n| c2 | {} |\n\
             | f1 | {} |\n| f2 | {} |\n| Ω (`--omega`) | {} |\n\
             | initial (x, ẋ, φ, φ̇) | ({}, {}, {}, {}) |\n\
             | t_end, dt | {}, {} |\n| steady window | last {} of the run |\n\n\
             | result | value |\n|---|---|\n\
             | a1 = max abs(x) | {:.6} |\n| a2 = max abs(φ) [rad] | {:.6} |\n\
             | regime | {}{} |\n| roll excited | {} |\n\
             | largest Lyapunov exponent | {} |\n\
             | ending | {} |\n| steps | {} |\n| samples logged | {} (every {} steps) |\n",
            p.omega1,
            p.omega2,
            p.c1,
            p.c2,
            p.f1,
            p.f2,
            p.omega,
            self.ic[0],
            self.ic[1],
            self.ic[2],
            self.ic[3],
            self.t_end,
            self.dt,
            self.steady_fraction,
            self.a1,
            self.a2,
            self.regime,
            self.period
                .map_or(String::new(), |k| format!(", period {k}")),
            self.roll_excited,
            opt(self.lyapunov),
            ending,
            self.steps,
            self.samples_logged,
            self.log_every,
        )
    }
}

/// The simulation side of the channel: batches samples into blocks, adds the live monitor's
/// verdicts and events, and paces the run.
struct BlockSender {
    tx: Sender<SampleBlock>,
    monitor: LiveMonitor,
    last_guess: Option<Classification>,
    block: SampleBlock,
    log_every: u64,
    pacer: Option<Pacer>,
    disconnected: bool,
    samples: u64,
    sections: u64,
}

/// Holds the simulation to a rate of model time per wall-clock second.
struct Pacer {
    started: Instant,
    rate: f64,
    next_check: f64,
}

/// How often, in wall-clock seconds, a paced run hands its samples to the logger.
const PACE_INTERVAL: f64 = 0.05;

impl BlockSender {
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

impl Observer for BlockSender {
    #[inline]
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        self.monitor.on_step(step, t, y);
        if step.is_multiple_of(self.log_every) {
            self.block.push(step, t, y);
            if self.block.steps.len() >= BLOCK_SAMPLES {
                self.send();
            }
        }
        if let Some(pacer) = &mut self.pacer {
            if t >= pacer.next_check {
                pacer.next_check = t + PACE_INTERVAL * pacer.rate;
                let due = Duration::from_secs_f64(t / pacer.rate);
                let elapsed = pacer.started.elapsed();
                if due > elapsed {
                    let wait = due - elapsed;
                    self.send();
                    std::thread::sleep(wait);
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
        self.block.events.extend(self.monitor.drain_events());
    }

    fn keep_going(&mut self) -> bool {
        !self.disconnected
    }
}

/// Integrates, diagnoses and records one run into `recording`; returns its summary.
///
/// `stop` ends the run early (Ctrl-C); what was simulated until then is still recorded in
/// full. The caller finishes the recording ([`Recording::finish`]) when it is done with it
/// (a `--serve` server, for one, serves until then).
pub fn record_run(
    opts: &RunOptions,
    recording: &Recording,
    stop: &AtomicBool,
) -> Result<RunSummary, RunError> {
    opts.validate()?;
    let logger = Logger::new(recording.stream.clone(), opts.scene);
    blueprint::send_run_layout(logger.stream(), opts.trail, opts.diagnostics.lyapunov)
        .map_err(RecordingError::from)?;
    logger.log_static_scene().map_err(RecordingError::from)?;

    let (tx, rx) = bounded::<SampleBlock>(CHANNEL_BLOCKS);
    let (diagnosis, counts, logged) = std::thread::scope(|scope| {
        let logger_thread = scope.spawn(move || -> Result<Logger, RecordingError> {
            for block in rx {
                logger.log_block(&block)?;
            }
            Ok(logger)
        });
        let simulation = std::thread::Builder::new()
            .name("simulation".into())
            .spawn_scoped(scope, move || {
                let mut sender = BlockSender {
                    tx,
                    monitor: LiveMonitor::new(&opts.spec),
                    last_guess: None,
                    block: SampleBlock::with_capacity(BLOCK_SAMPLES),
                    log_every: opts.log_every,
                    pacer: opts.realtime.map(|rate| Pacer {
                        started: Instant::now(),
                        rate,
                        next_check: 0.0,
                    }),
                    disconnected: false,
                    samples: 0,
                    sections: 0,
                };
                let diagnosis = diagnose(&opts.spec, &opts.diagnostics, &mut sender, stop);
                // A capsize on the last step is seen by on_step after the last section.
                sender.block.events.extend(sender.monitor.drain_events());
                sender.send();
                (diagnosis, (sender.samples, sender.sections))
            })
            .expect("the simulation thread can be spawned");
        let (diagnosis, counts) = simulation
            .join()
            .expect("the simulation thread does not panic");
        let logged = logger_thread
            .join()
            .expect("the logger thread does not panic");
        (diagnosis, counts, logged)
    });
    let logger = logged?;
    let mut summary = RunSummary::new(opts, &diagnosis, counts);
    summary.recording = recording.file_path().map(PathBuf::from);
    summary.served_url = recording.served_url.clone();
    logger
        .log_summary(&summary.to_markdown())
        .map_err(RecordingError::from)?;
    if let Some(spectra) = &diagnosis.spectra {
        logger.log_spectra(spectra).map_err(RecordingError::from)?;
    }
    drop(logger);
    Ok(summary)
}

/// The name a run's recording carries in the viewer: its main parameters.
pub fn recording_name(spec: &RunSpec) -> String {
    let p = &spec.params;
    format!(
        "pitchroll ω2={} Ω={} f1={} c1={} c2={}",
        p.omega2, p.omega, p.f1, p.c1, p.c2
    )
}
