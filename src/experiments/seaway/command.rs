//! `pitchroll seaway`: its flags, and the study they make.

use super::{
    Seaway, SeawaySpec, DEFAULT_CONFIDENCE, DEFAULT_SELF_CHECK, DEFAULT_THRESHOLD_DEGREES,
};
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
    /// How many realisations (the first ones) also run on the no-roll plane, from pitch's
    /// stationary linear response, so that the study checks its sea against the closed forms:
    /// σ_x and σ_ẋ against √∫|H|²S and √∫Ω²|H|²S, the zero upcrossings of x against Rice's
    /// rate, each with its z-score (0: no self-check; each costs a run).
    #[arg(long, default_value_t = DEFAULT_SELF_CHECK, allow_negative_numbers = true)]
    self_check: u64,
    /// Where the tail rate's tail starts: the failures past it per unit of time at risk, with
    /// Garwood's interval and a Kolmogorov–Smirnov test of a constant rate (default:
    /// --spin-up), in [0, --t-end).
    #[arg(long, allow_negative_numbers = true)]
    tail_from: Option<f64>,
    /// The probabilities, the survival, the rates, the tail rate and the self-check as JSON,
    /// to this file or `-` for standard output.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ExperimentCommand for SeawayCommand {
    const NAME: &'static str = "seaway";
    type Experiment = Seaway;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn json(&self) -> Option<&std::path::Path> {
        self.json.as_deref()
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
        spec.self_check = self.self_check;
        spec.tail_from = self.tail_from;
        spec.allow_repetition = self.sea.allow_repetition;
        spec.ship = model.ship;
        Ok(spec.validate()?)
    }
}
