//! `pitchroll seaway`: its flags, and the study they make.

use super::{Seaway, SeawaySpec, DEFAULT_CONFIDENCE, DEFAULT_THRESHOLD_DEGREES};
use crate::cli::execute::ExperimentCommand;
use crate::cli::options::{
    parse_ic, ExperimentOptions, IntegrationArgs, MethodArgs, ModelArgs, SeaStateArgs,
};
use crate::cli::Failure;
use crate::model::State;
use crate::simulation::RunSpec;
use clap::Args;

/// The probability of dangerous roll in an irregular sea: R realisations of a sea state
/// (--fs, --peak, --gamma, …), each run from --ic to --t-end or to its first |φ| beyond
/// --threshold; the probability of a failure by each --exposure time with Wilson's and
/// Clopper–Pearson's intervals, and the survival function (Kaplan–Meier, Greenwood's error).
#[derive(Debug, Args)]
pub(crate) struct SeawayCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    sea: SeaStateArgs,
    /// The number of realisations R (realisation r draws on stream r of --sea-seed).
    #[arg(long, default_value_t = 1000)]
    realisations: u64,
    /// The initial condition x,xdot,phi,phidot of every realisation (default: a small heel;
    /// the no-roll plane φ = φ̇ = 0 is invariant, so a realisation from it never rolls).
    #[arg(long, value_parser = parse_ic, default_value = "0,0,0.01,0", allow_hyphen_values = true)]
    ic: [f64; 4],
    /// The roll angle, in degrees, whose first crossing by |φ| is a failure (the IMO's
    /// criterion: 40°).
    #[arg(long, default_value_t = DEFAULT_THRESHOLD_DEGREES, allow_negative_numbers = true)]
    threshold: f64,
    /// The exposure times at which the probability of a failure is estimated, comma-separated
    /// and increasing, each in (0, --t-end] (default: --t-end).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    exposure: Vec<f64>,
    /// The confidence of the intervals, in [0.5, 0.9999].
    #[arg(long, default_value_t = DEFAULT_CONFIDENCE)]
    confidence: f64,
    /// The levels of |φ|, in degrees, whose upcrossing rates are estimated: comma-separated,
    /// increasing, each in (0, 180] (default 10,15,20,25,30).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    levels: Vec<f64>,
    /// The time from which upcrossings are counted (the transient from the initial heel left
    /// out), in [0, --t-end).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    spin_up: f64,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ExperimentCommand for SeawayCommand {
    const NAME: &'static str = "seaway";
    type Experiment = Seaway;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn experiment(&self) -> Result<Seaway, Failure> {
        if self.options.engine.full_length {
            return Err(Failure::refused(
                "seaway has no early stop to turn off: every realisation runs to --t-end or \
                 its failure",
            ));
        }
        let model = self.model.chosen()?;
        let base = RunSpec {
            method: self.method.method()?,
            ..self
                .integration
                .spec_capsizing_at(model.params, State::from(self.ic), self.threshold)
        };
        if self.integration.capsize_angle.is_some() {
            return Err(Failure::refused(
                "seaway's failure is its --threshold: give the roll angle there, not as \
                 --capsize-angle",
            ));
        }
        let mut spec = SeawaySpec::new(base, self.sea.spec(model.params.omega)?, self.realisations);
        if !self.exposure.is_empty() {
            spec.exposures = self.exposure.clone();
        }
        spec.confidence = self.confidence;
        if !self.levels.is_empty() {
            spec.levels_degrees = self.levels.clone();
        }
        spec.spin_up = self.spin_up;
        spec.allow_repetition = self.sea.allow_repetition;
        spec.ship = model.ship;
        Ok(spec.validate()?)
    }
}
