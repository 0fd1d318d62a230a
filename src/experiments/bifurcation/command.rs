//! `pitchroll bifurcation`: its flags, and the diagram they make.

use super::{Bifurcation, BifurcationSpec};
use crate::cli::execute::ExperimentCommand;
use crate::cli::options::{
    parse_ic, ExperimentOptions, IntegrationArgs, MethodArgs, ModelArgs, RangeArgs, SeaArgs,
};
use crate::cli::verify::VerifiedCommand;
use crate::cli::Failure;
use crate::experiments::NamedIc;
use crate::integrator::Method;
use crate::model::State;
use crate::simulation::RunSpec;
use clap::Args;

/// Stroboscopic bifurcation diagrams: x and φ at t = k·2π/Ω against a parameter.
#[derive(Debug, Args)]
pub(crate) struct BifurcationCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    range: RangeArgs,
    /// The initial condition of every value (default: IC A).
    #[arg(long, value_parser = parse_ic, default_value = "0.2,0.04,0.1,0.02", allow_hyphen_values = true)]
    ic: [f64; 4],
    /// Start each value from the previous value's final state.
    #[arg(long = "continuation")]
    tracking: bool,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ExperimentCommand for BifurcationCommand {
    const NAME: &'static str = "bifurcation";
    type Experiment = Bifurcation;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn experiment(&self) -> Result<Bifurcation, Failure> {
        self.experiment_by(self.method.method()?)
    }
}

impl VerifiedCommand for BifurcationCommand {
    fn method(&self) -> Result<Method, Failure> {
        Ok(self.method.method()?)
    }

    fn experiment_by(&self, method: Method) -> Result<Bifurcation, Failure> {
        let model = self.model.chosen()?;
        let base = RunSpec {
            method,
            ..self.integration.spec_of(&model, State::from(self.ic))
        };
        let mut spec = BifurcationSpec::new(base, self.range.range(121));
        spec.ship = model.ship;
        spec.sea = self.sea.sea(model.params.omega, self.integration.t_end)?;
        spec.ic = NamedIc::new("IC", self.ic);
        spec.tracking = self.tracking;
        spec.early_stop = !self.options.engine.full_length;
        Ok(spec.validate()?)
    }
}
