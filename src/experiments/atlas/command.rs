//! `pitchroll atlas`: its flags, and the atlas they make.

use super::{Atlas, AtlasSpec};
use crate::cli::execute::ExperimentCommand;
use crate::cli::options::{parse_ic, ExperimentOptions, IntegrationArgs, ModelArgs, SeaArgs};
use crate::cli::Failure;
use crate::experiments::{NamedIc, ParamRange};
use crate::model::{State, IC_A};
use clap::Args;

/// Regimes and amplitudes over a grid of two parameters, from each initial condition.
#[derive(Debug, Args)]
pub(crate) struct AtlasCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// The horizontal axis, param:from:to:points (e.g. omega2:0.40:0.60:81).
    #[arg(long, allow_hyphen_values = true)]
    x: ParamRange,
    /// The vertical axis, param:from:to:points (e.g. f1:0.0:0.03:61).
    #[arg(long, allow_hyphen_values = true)]
    y: ParamRange,
    /// An initial condition x,xdot,phi,phidot; repeat for several (default: the paper's A and
    /// B). They are labelled A, B, C, … in the outputs.
    #[arg(long, value_parser = parse_ic, allow_hyphen_values = true)]
    ic: Vec<[f64; 4]>,
    /// `rows`: each cell from its left neighbour's final state (a sweep tracked up each row,
    /// from each IC); default: every cell from the IC.
    #[arg(long = "continuation", value_enum, default_value = "none")]
    tracking: RowTracking,
    /// Also compute the largest Lyapunov exponent of every cell.
    #[arg(long)]
    lyapunov: bool,
    #[command(flatten)]
    options: ExperimentOptions,
}

/// How an atlas's cells start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum RowTracking {
    /// Every cell from the initial condition.
    None,
    /// Along each row, every cell from its left neighbour's final state.
    Rows,
}

impl ExperimentCommand for AtlasCommand {
    const NAME: &'static str = "atlas";
    type Experiment = Atlas;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn experiment(&self) -> Result<Atlas, Failure> {
        let model = self.model.chosen()?;
        let base = self.integration.spec_of(&model, State::from(IC_A));
        let mut spec = AtlasSpec::new(base, self.x, self.y);
        spec.ship = model.ship;
        spec.sea = self.sea.sea(model.params.omega, self.integration.t_end)?;
        if !self.ic.is_empty() {
            spec.ics = NamedIc::labelled(&self.ic);
        }
        spec.tracked_rows = self.tracking == RowTracking::Rows;
        spec.diagnostics.lyapunov = self.lyapunov;
        spec.diagnostics.early_stop = !self.options.engine.full_length;
        Ok(spec.validate()?)
    }
}
