//! `pitchroll sweep`: its flags, and the sweep they make.

use super::{Sweep, SweepSpec, Tracking};
use crate::cli::execute::ExperimentCommand;
use crate::cli::options::{
    parse_ic, ExperimentOptions, IntegrationArgs, MethodArgs, ModelArgs, RangeArgs, SeaArgs,
};
use crate::cli::verify::VerifiedCommand;
use crate::cli::Failure;
use crate::experiments::NamedIc;
use crate::integrator::Method;
use crate::model::{State, IC_A};
use crate::simulation::RunSpec;
use clap::Args;

/// Frequency-response curves: a1, a2 (regime, period, exponent) against a parameter.
#[derive(Debug, Args)]
pub(crate) struct SweepCommand {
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
    /// An initial condition x,xdot,phi,phidot; repeat for several (default: the paper's A and
    /// B). They are labelled A, B, C, … in the outputs.
    #[arg(long, value_parser = parse_ic, allow_hyphen_values = true)]
    ic: Vec<[f64; 4]>,
    /// Start each point from the previous point's final state instead of from its IC, going
    /// up, down, or both ways (traces the hysteresis loop and its jumps).
    #[arg(long = "continuation", value_enum, default_value = "none")]
    tracking: Tracking,
    /// Also compute the largest Lyapunov exponent of every point.
    #[arg(long)]
    lyapunov: bool,
    /// Draw the first-order theory's branches (`pitchroll theory`) dashed over the points in
    /// the figure: its harmonic amplitudes beside the runs' max-based ones.
    #[arg(long)]
    overlay: bool,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ExperimentCommand for SweepCommand {
    const NAME: &'static str = "sweep";
    type Experiment = Sweep;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn experiment(&self) -> Result<Sweep, Failure> {
        self.experiment_by(self.method.method()?)
    }
}

impl VerifiedCommand for SweepCommand {
    fn method(&self) -> Result<Method, Failure> {
        Ok(self.method.method()?)
    }

    fn experiment_by(&self, method: Method) -> Result<Sweep, Failure> {
        let model = self.model.chosen()?;
        let base = RunSpec {
            method,
            ..self.integration.spec_of(&model, State::from(IC_A))
        };
        let mut spec = SweepSpec::new(base, self.range.range(81));
        spec.ship = model.ship;
        spec.sea = self.sea.sea(model.params.omega, self.integration.t_end)?;
        spec.ics = NamedIc::labelled(&self.ic);
        spec.tracking = self.tracking;
        spec.diagnostics.lyapunov = self.lyapunov;
        spec.overlay = self.overlay;
        spec.diagnostics.early_stop = !self.options.engine.full_length;
        Ok(spec.validate()?)
    }
}
