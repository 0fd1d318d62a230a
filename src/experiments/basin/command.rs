//! `pitchroll basin`: its flags, the plane of initial conditions they describe (shared by the
//! experiments made of basins), and the basin they make.

use super::{Axis, Basin, BasinSpec};
use crate::cli::execute::ExperimentCommand;
use crate::cli::options::{
    parse_ic, parse_range, parse_resolution, ExperimentOptions, IntegrationArgs, MethodArgs,
    ModelArgs, SeaArgs,
};
use crate::cli::verify::VerifiedCommand;
use crate::cli::Failure;
use crate::integrator::Method;
use crate::model::{State, IC_A};
use crate::simulation::RunSpec;
use clap::Args;

/// Basins of attraction on a plane of initial conditions.
#[derive(Debug, Args)]
pub(crate) struct BasinCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    plane: PlaneArgs,
    /// Label a cell as soon as its sections follow, contracting, a periodic attractor that
    /// pilot cells (about 256, spread over the grid, run first) found, and end it there: much
    /// faster at low damping. Labelled cells get the attractor's a1, a2 rather than their own.
    #[arg(long, conflicts_with = "full_length")]
    recurrence: bool,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ExperimentCommand for BasinCommand {
    const NAME: &'static str = "basin";
    type Experiment = Basin;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn experiment(&self) -> Result<Basin, Failure> {
        self.experiment_by(self.method.method()?)
    }
}

impl VerifiedCommand for BasinCommand {
    fn method(&self) -> Result<Method, Failure> {
        Ok(self.method.method()?)
    }

    fn experiment_by(&self, method: Method) -> Result<Basin, Failure> {
        let model = self.model.chosen()?;
        let base = RunSpec {
            method,
            ..self.integration.spec_of(&model, State::from(IC_A))
        };
        let mut spec = self.plane.basin(base)?;
        spec.ship = model.ship;
        spec.sea = self.sea.sea(model.params.omega, self.integration.t_end)?;
        spec.diagnostics.early_stop = !self.options.engine.full_length;
        spec.recurrence = self.recurrence;
        Ok(spec.validate()?)
    }
}

/// A basin's plane of initial conditions and its grid (for every experiment made of basins).
#[derive(Debug, Args)]
pub(crate) struct PlaneArgs {
    /// The plane of initial conditions: two of x, xdot, phi, phidot (horizontal, vertical).
    #[arg(long, default_value = "x,phi")]
    plane: String,
    /// Range of the horizontal coordinate, a:b.
    #[arg(long, default_value = "-0.6:0.6", allow_hyphen_values = true, value_parser = parse_range)]
    x_range: (f64, f64),
    /// Range of the vertical coordinate, c:d.
    #[arg(long, default_value = "-0.6:0.6", allow_hyphen_values = true, value_parser = parse_range)]
    y_range: (f64, f64),
    /// Grid resolution NxM (N cells across, M up).
    #[arg(long, default_value = "40x40", value_parser = parse_resolution)]
    res: (usize, usize),
    /// The initial state whose other two coordinates the plane keeps (default: IC A).
    #[arg(long, value_parser = parse_ic, default_value = "0.2,0.04,0.1,0.02", allow_hyphen_values = true)]
    ic: [f64; 4],
}

impl PlaneArgs {
    /// The basin of this plane and grid, from `base` (whose initial state is replaced by
    /// `--ic`).
    pub(crate) fn basin(&self, base: RunSpec) -> Result<BasinSpec, Failure> {
        let plane = &self.plane;
        let (u, v) = plane.split_once(',').ok_or_else(|| {
            format!(
                "invalid --plane {plane:?}: expected two of x, xdot, phi, phidot separated by a comma, e.g. x,phi"
            )
        })?;
        let base = RunSpec {
            initial: State::from(self.ic),
            ..base
        };
        Ok(BasinSpec::new(
            base,
            Axis::new(u.trim(), self.x_range.0, self.x_range.1, self.res.0)?,
            Axis::new(v.trim(), self.y_range.0, self.y_range.1, self.res.1)?,
        ))
    }
}
