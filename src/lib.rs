//! pitchroll: the pitch–roll spring-pendulum ship model, integrated, diagnosed, streamed to
//! Rerun and recorded.
//!
//! The modules follow the data's path: [`model`] (the equations) → [`integrator`] (time
//! steppers) → [`simulation`] (one run and its observers) → [`analysis`] (amplitudes, regime,
//! Lyapunov exponents, spectra) → [`ensemble`] (many runs side by side in SIMD lanes, each
//! ended once its fate is known) → [`continuation`] (periodic orbits, their stability and
//! bifurcations, followed through a parameter) → [`experiments`] (sweeps, basins, bifurcation
//! diagrams, continuations, the paper's presets) → [`output`] (files written atomically) and, behind cargo features,
//! `figures` (PNGs), `recording` (Rerun: streaming a run, experiment recordings, reading back)
//! and `cli` (the command line). Without default features the crate is the core alone, with
//! none of the viewer stack.
//!
//! ```
//! use pitchroll::{DiagnosticsOptions, Params, RunSpec, State, IC_A};
//!
//! // The paper's fig 3 run: T = 3000, dt = 0.01, IC A.
//! let run = RunSpec::paper(Params::default(), State::from(IC_A)).validate()?;
//! let diagnosis = run.diagnose(&DiagnosticsOptions::default(), &mut (), None);
//! println!("a1 = {:.4}, a2 = {:.4}: {}", diagnosis.a1, diagnosis.a2, diagnosis.classification.regime);
//! # Ok::<(), pitchroll::simulation::SpecError>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
#[cfg(feature = "cli")]
pub mod cli;
pub mod continuation;
pub mod ensemble;
pub mod experiments;
#[cfg(feature = "figures")]
pub mod figures;
pub mod integrator;
pub mod model;
pub mod output;
pub mod palette;
#[cfg(feature = "recording")]
pub mod recording;
pub mod simulation;

pub use analysis::{Diagnosis, DiagnosticsOptions};
pub use experiments::{Control, Experiment, ExperimentResult, ParamRange};
pub use model::{Param, Params, PitchRoll, State, IC_A, IC_B};
pub use simulation::{Observer, Run, RunSpec};
