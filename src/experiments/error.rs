//! What can make an experiment's specification unusable, in the library's words (the command
//! line turns each [`ScanSetting`] into the flag that sets it).

use crate::model::forcing::Forcing;
use crate::model::ModelError;
use crate::simulation::SpecError;
use std::fmt;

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
    /// A setting of one kind of experiment, by the name of its option (`delta`: `--delta`
    /// on the command line): a kind's own settings need no variant here.
    Option(&'static str),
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
            ScanSetting::Option(name) => name,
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
    /// The sea state is not one a sea can be made of.
    #[error(transparent)]
    Sea(#[from] crate::sea::SeaError),
    /// The experiment is built on the forcing's period, and its forcing has none.
    #[error(
        "{experiment} needs {needs}; {forcing} has no period: `pitchroll run --sea` runs one \
         realisation of it"
    )]
    AperiodicForcing {
        /// The experiment, as its command names it (`sweep`).
        experiment: &'static str,
        /// What it needs the period for, in words.
        needs: &'static str,
        /// The forcing, in its own words ([`Forcing::describe`]).
        forcing: String,
    },
}

impl From<ModelError> for ExperimentError {
    fn from(e: ModelError) -> Self {
        ExperimentError::Run(SpecError::Model(e))
    }
}

impl ExperimentError {
    /// Refuses a run specification integrated by another method than RK4, for the
    /// experiments that integrate by RK4 alone (`what`: how, in words).
    pub(crate) fn rk4_only(spec: &crate::RunSpec, what: &str) -> Result<(), Self> {
        match spec.method {
            crate::Method::Rk4 => Ok(()),
            method => Err(Self::setting(
                ScanSetting::Option("method"),
                method.name(),
                format!("must be rk4: {what}"),
            )),
        }
    }

    /// Refuses a forcing with no period for `experiment`, which needs one for `needs`: what
    /// every experiment built on stroboscopic sections checks first.
    pub(crate) fn periodic_only(
        experiment: &'static str,
        needs: &'static str,
        forcing: Option<&impl Forcing>,
    ) -> Result<(), Self> {
        match forcing {
            Some(forcing) if forcing.period().is_none() => Err(Self::AperiodicForcing {
                experiment,
                needs,
                forcing: forcing.describe(),
            }),
            _ => Ok(()),
        }
    }

    pub(crate) fn setting(
        setting: ScanSetting,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        ExperimentError::Setting {
            setting,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}
