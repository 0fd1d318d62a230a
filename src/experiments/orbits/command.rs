//! `pitchroll continue`: its flags, and the continuation they make.

use super::{beside_sweep, OrbitContinuation, OrbitContinuationSpec, Start};
use crate::cli::execute::{run, Execute};
use crate::cli::files::outputs;
use crate::cli::options::{parse_ic, ExperimentOptions, IntegrationArgs, ModelArgs, SeaArgs};
use crate::cli::Failure;
use crate::experiments::ParamRange;
use crate::model::{Param, State, IC_A};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Periodic orbits continued through a parameter, stable and unstable, with their folds,
/// flips and Neimark–Sacker points.
#[derive(Debug, Args)]
pub(crate) struct ContinueCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// The parameter to continue in.
    #[arg(long, value_enum)]
    param: Param,
    /// The value the continuation starts at.
    #[arg(long, allow_negative_numbers = true)]
    from: f64,
    /// The other end of the range.
    #[arg(long, allow_negative_numbers = true)]
    to: f64,
    /// Start from the orbit near where the run from this initial condition x,xdot,phi,phidot
    /// is at --t-end (default: the no-roll orbit, found by Newton from rest).
    #[arg(long, value_parser = parse_ic, allow_hyphen_values = true)]
    from_ic: Option<[f64; 4]>,
    /// The period of the orbit --from-ic starts from, in forcing periods.
    #[arg(long, default_value_t = 1, requires = "from_ic")]
    period: u32,
    /// The branches and bifurcations as JSON, to this file or `-` for standard output.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Also run the paper's sweep of the same range (ICs A and B, this many values, T =
    /// --t-end) and draw its points over the branches (also written as the `sweep` table).
    #[arg(long, num_args = 0..=1, default_missing_value = "81")]
    with_sweep: Option<usize>,
    /// Draw the first-order theory's branches (`pitchroll theory`) dashed over the continued
    /// ones in the figure.
    #[arg(long)]
    overlay: bool,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ContinueCommand {
    fn continuation(&self) -> Result<OrbitContinuation, Failure> {
        let model = self.model.chosen()?;
        let params = model.params;
        let base =
            self.integration
                .spec_capsizing_at(params, State::zeros(), model.capsize_degrees);
        let mut spec = OrbitContinuationSpec::new(base, self.param, self.from, self.to);
        spec.overlay = self.overlay;
        spec.ship = model.ship.clone();
        spec.sea = self.sea.sea(model.params.omega, self.integration.t_end)?;
        if let Some(ic) = self.from_ic {
            spec.start = Start::FromIc {
                state: State::from(ic),
                period: self.period,
            };
        }
        if let Some(points) = self.with_sweep {
            spec.sweep = Some(
                beside_sweep(
                    self.integration.spec_of(&model, State::from(IC_A)),
                    ParamRange::new(self.param, self.from, self.to, points),
                    !self.options.engine.full_length,
                    model.ship.clone(),
                )
                .map_err(|e| Failure::refused(format!("invalid --with-sweep {e}")))?,
            );
        }
        Ok(spec.validate()?)
    }
}

impl Execute for ContinueCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        if self.options.shard.shard.is_some() {
            return Err(Failure::refused(
                "continue has no --shard: a continuation is one sequential path with branch \
                 switching (under a second for a paper panel); run it whole",
            ));
        }
        let continuation = self.continuation()?;
        let mut files = outputs(&self.options.output, "continue");
        files.json = self.json.clone().filter(|p| p.as_os_str() != "-");
        let to_stdout = self.json.as_ref().is_some_and(|p| p.as_os_str() == "-");
        run(
            "continue",
            &continuation,
            &files,
            to_stdout,
            &self.options.viewer,
        )
    }
}
