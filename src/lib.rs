//! pitchroll: the pitch–roll spring-pendulum ship model, integrated, diagnosed, streamed to
//! Rerun and recorded.
//!
//! The modules follow the data's path: [`model`] (the equations) → [`integrator`] (time
//! steppers) → [`simulation`] (one run and its observers) → [`analysis`] (amplitudes, regime,
//! Lyapunov exponents, spectra) → [`experiments`] (sweeps, basins, bifurcation diagrams, the
//! paper's presets) and [`figures`] (their PNGs) → [`pipeline`] (the simulation thread
//! streaming to the logger) → [`recording`] (Rerun layout, sinks, blueprint, reading back) →
//! [`cli`].

pub mod analysis;
pub mod cli;
pub mod experiments;
pub mod figures;
pub mod integrator;
pub mod model;
pub mod pipeline;
pub mod recording;
pub mod simulation;
