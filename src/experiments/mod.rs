//! The paper's experiments and those beyond it, one module (and one folder) per kind:
//! frequency-response sweeps ([`sweep`]) and families of them ([`family`]), basins of
//! attraction ([`basin`]), atlases over two parameters ([`atlas`]), safe-basin integrity
//! ([`integrity`]), stroboscopic bifurcation diagrams ([`bifurcation`]), periodic orbits
//! continued through a parameter ([`orbits`]), first-order theory over a parameter and beside a
//! run ([`theory`]), single recorded runs ([`timeseries`]), and one preset per panel of the paper
//! ([`paper`]).
//!
//! Every kind follows one pattern: a `…Spec` (plain data) is checked once by its `validate`
//! into the experiment itself, which implements [`Plan`] (how many runs, what it will cost)
//! and [`Experiment`] (its run), and runs into a result that implements [`ExperimentResult`]
//! (its completeness, title, CSV tables, and — through the toolkits' traits `figures::Draw` and
//! `recording::Record` — its figure and recording). A kind's folder holds all of it: its spec
//! and run, its result, its figure, its recording, its command-line flags and its tests.
//!
//! Every experiment is a set of runs diagnosed on the ensemble engine ([`crate::diagnose_all`]):
//! eight at a time in SIMD lanes on each of rayon's threads, each ended once its fate is known,
//! and collected in their planned order. A run's numbers do not depend on the lane, batch or
//! thread that ran it, so a result does not depend on the number of threads. Tracking an
//! attractor through a parameter (each point starting from the previous point's final state:
//! a sweep's up and down passes, an atlas's rows) is sequential within a pass; the passes run
//! side by side in lanes. Diagnostics the lanes do not compute (the four-exponent spectrum,
//! frequency spectra) go through [`crate::Run::diagnose`] on rayon instead.
//!
//! The experiments made of independent runs or passes (sweeps, atlases, bifurcation diagrams)
//! share one driver that gives them their plan, run, shards and live updates; every divisible
//! experiment splits into shards and merges back ([`shard`]), and shows its result so far
//! while it runs ([`live`]).
//!
//! Each experiment takes a [`crate::Control`]: a stop flag (set by Ctrl-C) and a progress sink.
//! Once the flag is set no new point is started; points whose run was cut short are dropped,
//! and the result's [`crate::Completeness`] says how many of the planned points are present.
//!
//! ```no_run
//! use pitchroll::experiments::sweep::{SweepSpec, Tracking};
//! use pitchroll::experiments::{Experiment, ExperimentResult, ParamRange};
//! use pitchroll::{Control, Param, Params, RunSpec, State, IC_A};
//!
//! // ω2 from 0.40 to 0.60 in 81 values, ICs A and B, tracked up and down too.
//! let base = RunSpec::paper(Params { omega: 1.04, f1: 0.004, ..Params::default() }, State::from(IC_A));
//! let mut spec = SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.40, 0.60, 81));
//! spec.tracking = Tracking::Both;
//! let result = spec.validate()?.run(Control::default());
//! println!("{}: {}", result.title(), result.completeness());
//! # Ok::<(), pitchroll::experiments::ExperimentError>(())
//! ```

pub mod checkpoint;
mod error;
mod keep;
pub mod live;
#[cfg(all(feature = "figures", feature = "recording"))]
mod outputs;
mod range;
mod runs;
pub mod shard;
pub mod tracking;
pub mod verification;

pub mod atlas;
pub mod basin;
pub mod bifurcation;
pub mod family;
pub mod integrity;
pub mod orbits;
pub mod paper;
pub mod seaway;
pub mod sweep;
pub mod theory;
pub mod timeseries;
pub mod transient;

pub use error::{ExperimentError, ScanSetting};
pub use keep::{restore, Keep, RestoreError, KEPT_FORMAT};
#[cfg(all(feature = "figures", feature = "recording"))]
pub use outputs::{
    check_files, write_document, write_figure, write_json, write_result_recording, write_tables,
    OutputKind, Outputs, OutputsError, PartFiles,
};
pub use range::{linspace, NamedIc, ParamRange, MAX_POINTS};

pub(crate) use range::settings;

use crate::work::{Completeness, Control, Estimate, Table};

/// What an experiment plans, before any of it runs.
pub trait Plan: Sync {
    /// Runs planned.
    fn planned(&self) -> usize;
    /// What it will cost.
    fn estimate(&self) -> Estimate;
    /// The names of the companion tables its result writes beside the main CSV (see
    /// [`Table::companion`]).
    fn companion_tables(&self) -> &'static [&'static str] {
        &[]
    }
}

/// An experiment, checked and ready to run.
pub trait Experiment: Plan {
    /// What it produces (kept as bytes and restored whole: [`Keep`], [`restore`]).
    type Result: ExperimentResult + serde::de::DeserializeOwned + 'static;
    /// Runs it on rayon's current pool.
    fn run(&self, ctl: Control) -> Self::Result;
}

/// An experiment whose result's type is known only when it runs: presets of different kinds
/// side by side, an experiment rebuilt from a shard's specification.
pub trait AnyExperiment: Plan {
    /// Runs it on rayon's current pool; its result, boxed.
    fn run_any(&self, ctl: Control) -> Box<dyn ExperimentResult>;
    /// A result of its kind that `bytes` ([`Keep::keep`]) hold, boxed.
    fn restore_any(&self, bytes: &[u8]) -> Result<Box<dyn ExperimentResult>, RestoreError>;
}

impl<E: Experiment> AnyExperiment for E {
    fn run_any(&self, ctl: Control) -> Box<dyn ExperimentResult> {
        Box::new(self.run(ctl))
    }

    fn restore_any(&self, bytes: &[u8]) -> Result<Box<dyn ExperimentResult>, RestoreError> {
        Ok(Box::new(restore::<E::Result>(bytes)?))
    }
}

/// The result of an experiment: what every output needs. With the `figures` and `recording`
/// features it also draws itself ([`Drawable`]) and records itself ([`Recordable`]).
pub trait ExperimentResult: Send + Sync + Drawable + Recordable + Keep {
    /// How many of the planned points are present.
    fn completeness(&self) -> Completeness;
    /// The figure title: what is plotted, then ` — ` and the fixed parameters.
    fn title(&self) -> String;
    /// The CSV tables: the main one first, then companions.
    fn tables(&self) -> Vec<Table<'_>>;
    /// Lines worth printing after the run (a basin's attractors), if any.
    fn report(&self) -> Option<String> {
        None
    }
    /// The result as a JSON document, for the experiments that write one (`--json`).
    fn json(&self) -> Option<serde_json::Value> {
        None
    }
}

/// What [`ExperimentResult`] asks for a figure: `figures::Draw` in a build with the
/// `figures` feature, nothing without.
#[cfg(feature = "figures")]
pub trait Drawable: crate::figures::Draw {}
#[cfg(feature = "figures")]
impl<T: crate::figures::Draw + ?Sized> Drawable for T {}
/// What [`ExperimentResult`] asks for a figure: `figures::Draw` in a build with the
/// `figures` feature, nothing without.
#[cfg(not(feature = "figures"))]
pub trait Drawable {}
#[cfg(not(feature = "figures"))]
impl<T: ?Sized> Drawable for T {}

/// What [`ExperimentResult`] asks for a recording: `recording::Record` in a build with the
/// `recording` feature, nothing without.
#[cfg(feature = "recording")]
pub trait Recordable: crate::recording::Record {}
#[cfg(feature = "recording")]
impl<T: crate::recording::Record + ?Sized> Recordable for T {}
/// What [`ExperimentResult`] asks for a recording: `recording::Record` in a build with the
/// `recording` feature, nothing without.
#[cfg(not(feature = "recording"))]
pub trait Recordable {}
#[cfg(not(feature = "recording"))]
impl<T: ?Sized> Recordable for T {}

/// The kinds that split into shards: each a variant of [`ExperimentSpec`], the specification
/// its parts carry, by the name parts and the command line know it by.
macro_rules! divisible_kinds {
    ($($(#[$doc:meta])* $kind:ident($spec:ty) = $name:literal,)*) => {
        /// The specification of any experiment that can be sharded, as its parts carry it.
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(tag = "experiment", content = "spec", rename_all = "lowercase")]
        pub enum ExperimentSpec {
            $($(#[$doc])* $kind($spec),)*
        }

        impl ExperimentSpec {
            /// The experiment's command-line name (`sweep`, `basin`, …).
            pub fn kind(&self) -> &'static str {
                match self {
                    $(ExperimentSpec::$kind(_) => $name,)*
                }
            }

            /// Checks the specification into its experiment.
            pub fn validate(&self) -> Result<Box<dyn AnyExperiment>, ExperimentError> {
                Ok(match self {
                    $(ExperimentSpec::$kind(s) => Box::new(s.validate()?),)*
                })
            }

            /// The experiment rebuilt from this specification, assembled from `parts`.
            fn merge(
                &self,
                parts: &shard::Parts,
            ) -> Result<Box<dyn ExperimentResult>, shard::MergeError> {
                match self {
                    $(ExperimentSpec::$kind(s) => shard::assemble_parts(&s.validate()?, parts),)*
                }
            }
        }
    };
}

divisible_kinds! {
    /// `pitchroll sweep`.
    Sweep(sweep::SweepSpec) = "sweep",
    /// `pitchroll basin`.
    Basin(basin::BasinSpec) = "basin",
    /// `pitchroll bifurcation`.
    Bifurcation(bifurcation::BifurcationSpec) = "bifurcation",
    /// `pitchroll atlas`.
    Atlas(atlas::AtlasSpec) = "atlas",
    /// `pitchroll integrity`.
    Integrity(integrity::IntegritySpec) = "integrity",
    /// `pitchroll transient`.
    Transient(transient::TransientSpec) = "transient",
    /// `pitchroll seaway`.
    Seaway(seaway::SeawaySpec) = "seaway",
}
