//! What the user is told when a command fails, and with which exit code.
//!
//! The library's errors say what is wrong in the library's words ("end time t_end = -5 must
//! be a finite number > 0"); only here are they turned into the flags that set those values
//! (`invalid --t-end = -5: must be a finite number > 0`). Every other error is printed with its
//! whole chain of causes.

use crate::experiments::{ExperimentError, ScanSetting};
use crate::model::{ModelError, STATE_NAMES};
use crate::sea::SeaError;
use crate::simulation::{RunSetting, SpecError};
use std::error::Error;

/// Exit code of a command whose input was refused before any work.
pub const REFUSED: u8 = 2;
/// Exit code of a command that failed while working (an output could not be written).
pub const FAILED: u8 = 1;
/// Exit code of a command stopped by Ctrl-C (or SIGTERM), with its outputs marked incomplete.
pub const INTERRUPTED: u8 = 130;

/// A failure reported to the user: the message, and the process's exit code.
#[derive(Debug)]
pub struct Failure {
    /// What to print after `error: `.
    pub message: String,
    /// The exit code.
    pub code: u8,
}

impl Failure {
    /// Input refused before any work.
    pub fn refused(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: REFUSED,
        }
    }

    /// A failure during the work, with its chain of causes.
    pub fn failed(error: &(dyn Error + 'static)) -> Self {
        Self {
            message: chain(error),
            code: FAILED,
        }
    }
}

pub(crate) use crate::work::error_chain as chain;

fn run_flag(setting: RunSetting) -> &'static str {
    match setting {
        RunSetting::TEnd => "--t-end",
        RunSetting::Dt => "--dt",
        RunSetting::SteadyFraction => "--steady-fraction",
        RunSetting::CapsizeAngle => "--capsize-angle",
        RunSetting::Rtol => "--rtol",
        RunSetting::Atol => "--atol",
    }
}

fn scan_flag(setting: ScanSetting) -> String {
    let flag = match setting {
        ScanSetting::From => "--from",
        ScanSetting::To => "--to",
        ScanSetting::Points => "--points",
        ScanSetting::InitialConditions => "--ic",
        ScanSetting::RollSeed => "roll seed",
        ScanSetting::Plane => "--plane",
        ScanSetting::HorizontalRange => "--x-range",
        ScanSetting::VerticalRange => "--y-range",
        ScanSetting::Cells => "--res",
        ScanSetting::Tolerance => "basin tolerance",
        ScanSetting::SampleEvery => "sampling interval",
        ScanSetting::RecordFrom => "recorded window",
        ScanSetting::Members => "family members",
        ScanSetting::Resolution => "--resolution",
        ScanSetting::Period => "--period",
        ScanSetting::Axes => "--x and --y",
        ScanSetting::Option(name) => return format!("--{name}"),
    };
    flag.to_owned()
}

fn model_message(e: &ModelError) -> String {
    match e {
        ModelError::Parameter { param, value } => format!(
            "invalid --{} = {}: {}",
            param.name(),
            crate::work::number(*value),
            param.domain().describe()
        ),
        ModelError::State {
            component,
            value,
            allowed,
        } => format!(
            "invalid initial state (--ic): {} = {}: {allowed}",
            STATE_NAMES[*component],
            crate::work::number(*value)
        ),
    }
}

fn spec_message(e: &SpecError) -> String {
    match e {
        SpecError::Model(m) => model_message(m),
        SpecError::Setting {
            setting,
            value,
            allowed,
        } => format!(
            "invalid {} = {}: {allowed}",
            run_flag(*setting),
            crate::work::number(*value)
        ),
        SpecError::Ramp {
            ramp,
            value,
            source,
        } => {
            let why = match source.as_ref() {
                SpecError::Model(ModelError::Parameter { param, value }) => format!(
                    "{param} = {} {}",
                    crate::work::number(*value),
                    param.domain().describe()
                ),
                SpecError::Setting {
                    setting,
                    value: setting_value,
                    allowed,
                } => format!(
                    "at {} = {}, {} = {} {allowed}",
                    ramp.param,
                    crate::work::number(*value),
                    run_flag(*setting),
                    crate::work::number(*setting_value)
                ),
                other => spec_message(other),
            };
            format!("invalid --ramp {ramp}: {why}")
        }
    }
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Self::refused(model_message(&e))
    }
}

impl From<SpecError> for Failure {
    fn from(e: SpecError) -> Self {
        Self::refused(spec_message(&e))
    }
}

/// A sea refused, naming the flag of the bad setting.
pub(crate) fn sea_message(e: &SeaError) -> String {
    let flag = match e {
        SeaError::Setting { field, .. } => match *field {
            "significant" => "--fs",
            "peak" => "--peak",
            "gamma" => "--gamma",
            "sigma_below" => "--sigma-a",
            "sigma_above" => "--sigma-b",
            "components" => "--components",
            "band" => "--band",
            "roll_ratio" => "--f2-ratio",
            _ => "--sea",
        },
        SeaError::Component { .. } | SeaError::NoComponents => "--components-file",
        SeaError::Repeats { .. } => {
            return format!("invalid --spacing equal: {e} (--allow-repetition)")
        }
    };
    format!("invalid {flag}: {e}")
}

impl From<SeaError> for Failure {
    fn from(e: SeaError) -> Self {
        Self::refused(sea_message(&e))
    }
}

impl From<ExperimentError> for Failure {
    fn from(e: ExperimentError) -> Self {
        Self::refused(match &e {
            ExperimentError::Run(spec) => spec_message(spec),
            ExperimentError::Setting {
                setting,
                value,
                allowed,
            } => format!("invalid {} {value}: {allowed}", scan_flag(*setting)),
            ExperimentError::AperiodicForcing { .. } => format!("invalid --sea: {e}"),
            ExperimentError::Sea(sea) => sea_message(sea),
            ExperimentError::UnknownPreset(_) | ExperimentError::NoContinuation(_) => e.to_string(),
        })
    }
}

#[cfg(feature = "recording")]
impl From<crate::recording::StreamError> for Failure {
    fn from(e: crate::recording::StreamError) -> Self {
        use crate::recording::{StreamError, StreamSetting};
        match &e {
            StreamError::Run(spec) => Self::refused(spec_message(spec)),
            StreamError::Setting {
                setting,
                value,
                allowed,
            } => {
                let flag = match setting {
                    StreamSetting::LogEvery => "--log-every",
                    StreamSetting::Realtime => "--realtime",
                    StreamSetting::Trail => "--trail",
                    StreamSetting::PitchScale => "--pitch-scale",
                    StreamSetting::Ramp => "--ramp",
                };
                Self::refused(format!("invalid {flag} = {value}: {allowed}"))
            }
            StreamError::Recording(r) => Self::failed(r),
        }
    }
}

/// Errors of files and sinks, refused before the work (the commands map failures during the
/// work with [`Failure::failed`]).
macro_rules! refused_with_chain {
    ($($t:ty),*) => {$(
        impl From<$t> for Failure {
            fn from(e: $t) -> Self {
                Self::refused(chain(&e))
            }
        }
    )*};
}

refused_with_chain!(crate::output::OutputError, std::io::Error);
#[cfg(feature = "recording")]
refused_with_chain!(
    crate::recording::RecordingError,
    crate::recording::InspectError
);
#[cfg(feature = "figures")]
refused_with_chain!(crate::figures::FigureError);

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Self::refused(message)
    }
}

impl From<&str> for Failure {
    fn from(message: &str) -> Self {
        Self::refused(message)
    }
}
