//! pitchroll: the pitch–roll spring-pendulum ship model, integrated, diagnosed, streamed to
//! Rerun and recorded.
//!
//! The crate follows the data's path: the model's equations ([`PitchRoll`], [`Params`],
//! [`State`]) and what drives them, the paper's harmonic forcing or an irregular sea ([`sea`]:
//! a JONSWAP spectrum of the forcing and its seeded realisations), and beside them their first-order theory ([`theory`]: the slow flow of the 2:1
//! internal resonance) → time steppers (the paper's [`Rk4`], and [`Dop853`] to check it) → one run and its observers ([`RunSpec`], [`Run`],
//! [`Observer`]) → its diagnosis ([`analysis`]: amplitudes and harmonics, regime, Lyapunov
//! exponents, spectra, the live monitor) → many runs side by side in SIMD lanes ([`diagnose_all`], each
//! ended once its fate is known) → periodic orbits and their bifurcations followed through a
//! parameter ([`continuation`]) → the experiments, one module and folder per kind
//! ([`experiments`], the paper's presets among them) → files written atomically ([`AtomicFile`], [`write_csv`]) and, behind cargo
//! features, the toolkits the experiments draw and record themselves with: `figures` (PNGs)
//! and `recording` (Rerun: streaming a run, experiment recordings, reading back). How work is
//! steered and what it costs ([`Control`], [`Progress`], [`Completeness`], [`Estimate`]) is
//! shared by every layer. Without default features the crate is the core alone, with none of
//! the viewer stack.
//!
//! ```
//! use pitchroll::{DiagnosticsOptions, Params, RunSpec, State, IC_A};
//!
//! // The paper's fig 3 run: T = 3000, dt = 0.01, IC A.
//! let run = RunSpec::paper(Params::default(), State::from(IC_A)).validate()?;
//! let diagnosis = run.diagnose(&DiagnosticsOptions::default(), &mut (), None);
//! println!("a1 = {:.4}, a2 = {:.4}: {}", diagnosis.a1, diagnosis.a2, diagnosis.classification.regime);
//! # Ok::<(), pitchroll::SpecError>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
#[cfg(feature = "cli")]
mod cli;
pub mod continuation;
mod ensemble;
pub mod experiments;
#[cfg(feature = "figures")]
pub mod figures;
#[cfg(test)]
mod heap;
mod integrator;
mod model;
mod output;
#[cfg(any(feature = "figures", feature = "recording"))]
mod palette;
#[cfg(feature = "recording")]
pub mod recording;
mod records;
pub mod sea;
mod simulation;
pub mod theory;
mod work;

pub use analysis::{Diagnosis, DiagnosticsOptions, EarlyStop, Regime, SECTION_LIMIT};
#[cfg(feature = "cli")]
pub use cli::main as command_line;
pub use ensemble::{diagnose_all, LANES};
pub use integrator::{
    Dop853, Method, MethodError, Rk4, StepCounts, StepSizeUnderflow, Stepper, Tolerances,
    VectorField, DEFAULT_TOLERANCES, TIGHTEST_RTOL,
};
pub use model::forcing::{Driven, Forces, Forcing, Harmonic};
pub use model::righting::{
    GzTable, GzTableData, RightingArm, RightingError, MIN_ROWS, SLOPE_TOLERANCE_PERCENT,
};
pub use model::ship::{Ship, ShipSpec};
pub use model::ship_file::{C2SetTwice, ShipDescription, ShipError, ShipFileError, ShipKeysError};
pub use model::{
    validate_state, Domain, ForcedSystem, Model, ModelError, Param, Params, PitchRoll, Ramp,
    RampedPitchRoll, State, UnknownParam, IC_A, IC_B, MAX_PARAMETER_VALUE, PHI, PHI_DOT,
    STATE_NAMES, X, X_DOT,
};
pub use output::{
    check_writable, companion_path, ensure_regular_file, partial_path, remove_temporaries,
    table_path, write_annotated_csv, write_csv, write_text, AtomicFile, OutputError,
};
pub use sea::{
    Amplitudes, Component, ComponentsFileError, Jonswap, PitchResponse, ResponseMoments, Sea,
    SeaError, SeaSpec, SeaState, Spacing, Spectrum,
};
pub use simulation::{
    Divergence, Ending, Flow, ModelFlow, Observer, Run, RunOutcome, RunSetting, RunSpec, Section,
    SectionCollector, SpecError, SteadyAmplitudes, MAX_STEPS, MAX_T_END,
};
#[cfg(feature = "memory")]
pub use work::available_memory;
pub use work::{
    columns, error_chain, human_bytes, number, optional, Completeness, Control, Estimate,
    FnProgress, NoProgress, Preannounced, Progress, Table, BLOCK_RUNS, SMALLER_EXPERIMENT,
};
