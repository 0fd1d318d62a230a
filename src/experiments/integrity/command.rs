//! `pitchroll integrity`: its flags, and the study they make.

use super::{Integrity, IntegritySpec, CAPSIZE_ANGLE};
use crate::cli::execute::ExperimentCommand;
use crate::cli::options::{ExperimentOptions, IntegrationArgs, ModelArgs, RangeArgs, SeaArgs};
use crate::cli::Failure;
use crate::experiments::basin::command::PlaneArgs;
use crate::model::{State, IC_A};
use clap::Args;

/// Safe-basin integrity: how the non-capsizing part of a basin erodes as a parameter grows
/// (safe fraction, GIM, LIM, IF).
///
/// A roll beyond 40° counts as capsize unless --capsize-angle says otherwise: the roll angle
/// the IMO's second-generation intact stability criteria judge parametric roll by.
#[derive(Debug, Args)]
pub(crate) struct IntegrityCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    range: RangeArgs,
    #[command(flatten)]
    plane: PlaneArgs,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ExperimentCommand for IntegrityCommand {
    const NAME: &'static str = "integrity";
    type Experiment = Integrity;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn experiment(&self) -> Result<Integrity, Failure> {
        let model = self.model.chosen()?;
        // The study's own capsize angle, or a ship's angle of vanishing stability below it.
        let base = self.integration.spec_capsizing_at(
            model.params,
            State::from(IC_A),
            CAPSIZE_ANGLE.to_degrees().min(model.capsize_degrees),
        );
        let mut basin = self.plane.basin(base)?;
        basin.ship = model.ship;
        basin.sea = self.sea.sea(model.params.omega, self.integration.t_end)?;
        basin.diagnostics.early_stop = !self.options.engine.full_length;
        let mut spec = IntegritySpec::new(basin, self.range.range(21));
        spec.basin.base.capsize_angle = base.capsize_angle;
        Ok(spec.validate()?)
    }
}
