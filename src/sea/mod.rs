//! An irregular sea as the model's forcing.
//!
//! The paper drives pitch with one harmonic, `f1·cos Ωt`. A real seaway is irregular: here it
//! is a sum of many harmonics of random phase, the random-phase model of a Gaussian sea,
//!
//! ```text
//! f(t) = Σᵢ aᵢ·cos(Ωᵢ t + εᵢ)    on pitch, in place of f1·cos Ωt in (1a),
//! κ·f(t)                        on roll, in place of f2·cos Ωt in (1b),
//! ```
//!
//! with the rest of the model unchanged. The roll ratio κ (default 0) is a crude stand-in for
//! oblique seas, not a model of them.
//!
//! The model's frequencies are non-dimensional **encounter** frequencies (the paper's Ω is the
//! frequency the ship meets the waves at, in units of the pitch frequency ω1), so the spectrum
//! here is the spectrum **of the forcing** `f(t)`, in the model's units, not a spectrum of
//! wave elevation: its significant value `fs = 4√m0` is the analogue of the significant wave
//! height Hs, for the force on pitch. Nothing here turns a wave-elevation spectrum into a
//! forcing spectrum: that needs the ship's force transfer function (its force RAO), which the
//! model does not have.
//!
//! - [`spectrum`]: the JONSWAP shape of the forcing ([`Jonswap`], its parameters; [`Spectrum`],
//!   normalised so that its integral over all frequencies is m0 = (fs/4)²), with
//!   Pierson–Moskowitz as γ = 1.
//! - [`realisation`]: the sea state's discretisation into components over a band
//!   ([`SeaSpec`] → [`SeaState`]), and each seeded realisation of it, a [`Sea`], which is a
//!   `Forcing` (of `crate::model::forcing`).
//! - [`components_file`]: the components as CSV, so that a realisation can be replayed exactly.
//! - [`response`]: pitch's linear response on the no-roll plane, `H(Ω)`, its variances in a
//!   sea state and Rice's rate: what a study checks its realisations against.
//!
//! A run in one realisation of a JONSWAP sea (fs = 0.02, peak at Ω = 1.04, γ = 3.3, 200
//! components), from a small heel (the no-roll plane is invariant):
//!
//! ```
//! use pitchroll::{Forcing, Jonswap, Params, RunSpec, SeaSpec, State};
//!
//! let sea_state = SeaSpec { seed: 7, ..SeaSpec::new(Jonswap::standard(0.02, 1.04)?) }.validate()?;
//! assert!((sea_state.band_share() - 0.99680585).abs() < 1e-8); // of m0, over [0.5, 4]·Ωp
//! let sea = sea_state.realisation(3); // seed 7's stream 3, made alone
//! assert_eq!(sea.period(), None);
//! let run = RunSpec { t_end: 500.0, ..RunSpec::paper(Params::default(), State::new(0.0, 0.0, 0.01, 0.0)) }
//!     .validate()?
//!     .driven_by(sea)?;
//! let mut largest_roll: f64 = 0.0;
//! run.simulate(&mut |_step, _t, y: &State| largest_roll = largest_roll.max(y[2].abs()), None);
//! println!("max |φ| = {largest_roll:.4} rad");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod components_file;
pub mod realisation;
pub mod response;
pub mod spectrum;

pub use components_file::{
    load_components, load_realisation, read_components, save_components, ComponentsFileError,
    ComponentsProblem, COMPONENTS_HEADER,
};
pub use realisation::{
    Amplitudes, Component, Sea, SeaSpec, SeaState, Spacing, DEFAULT_BAND, DEFAULT_COMPONENTS,
    MAX_COMPONENTS,
};
pub use response::{PitchResponse, ResponseMoments};
pub use spectrum::{Jonswap, Spectrum, MAX_GAMMA};

use crate::work::number;

/// A sea that cannot be made: a setting outside what is allowed, or a component that is not a
/// harmonic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeaError {
    /// A setting of the spectrum or of its discretisation is outside what is allowed.
    #[error("sea {field} = {value}: {allowed}")]
    Setting {
        /// The setting, as files and the command line name it (`gamma`, `band`).
        field: &'static str,
        /// The value given, as written.
        value: String,
        /// What is allowed, in words.
        allowed: &'static str,
    },
    /// A given component is not a harmonic the forcing can be made of.
    #[error("sea component {index}: {field} = {}: {allowed}", number(*value))]
    Component {
        /// Its index, from 0.
        index: usize,
        /// The bad field (`omega`, `amplitude`, `phase`).
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed, in words.
        allowed: &'static str,
    },
    /// No components were given.
    #[error("a sea needs at least one component")]
    NoComponents,
    /// A record of bins at their centres would repeat itself within the run.
    #[error(
        "a sea of {components} components at the centres of equal bins repeats itself after \
         2π/ΔΩ = {}, and the run lasts {}: its record would be the same stretch of sea again \
         (statistics over it count that stretch twice); use a jittered spacing or more \
         components, or allow the repetition",
        number(*period),
        number(*t_end)
    )]
    Repeats {
        /// The number of components.
        components: usize,
        /// The repetition period `2π/ΔΩ`.
        period: f64,
        /// The run's length.
        t_end: f64,
    },
}

impl SeaError {
    fn setting(field: &'static str, value: f64, allowed: &'static str) -> Self {
        SeaError::Setting {
            field,
            value: number(value),
            allowed,
        }
    }
}
