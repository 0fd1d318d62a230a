//! `pitchroll theory`: its flags, and the theory (or the slow flow beside a run) they make.

use super::{EnvelopeSpec, TheorySpec, THEORY_POINTS};
use crate::cli::execute::{run, Execute};
use crate::cli::files::outputs;
use crate::cli::options::{parse_ic, ExperimentOptions, IntegrationArgs, ModelArgs, SeaArgs};
use crate::cli::Failure;
use crate::experiments::ParamRange;
use crate::model::{Param, State, IC_A};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// First-order theory (multiple scales, the 2:1 internal resonance): the slow flow's roll-free
/// and coupled branches over a parameter range, with their stability, flips, folds and Hopf
/// points; or, with --simulate, the slow flow integrated in time beside the model's envelope.
#[derive(Debug, Args)]
pub(crate) struct TheoryCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// The parameter the branches are computed over.
    #[arg(long, value_enum, required_unless_present = "simulate")]
    param: Option<Param>,
    /// The first value of the parameter.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "simulate"
    )]
    from: Option<f64>,
    /// The last value of the parameter.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "simulate"
    )]
    to: Option<f64>,
    /// Number of values, both ends included.
    #[arg(long, default_value_t = THEORY_POINTS)]
    points: usize,
    /// Integrate the slow flow in time from --ic to --t-end, beside the model's run from the
    /// same initial condition: the amplitudes |X| (pitch at Ω) and |Y| (roll at Ω/2) of both,
    /// once per forcing period.
    #[arg(long, conflicts_with_all = ["param", "from", "to"])]
    simulate: bool,
    /// The initial condition x,xdot,phi,phidot of --simulate (default: the paper's IC A).
    #[arg(long, value_parser = parse_ic, allow_hyphen_values = true, requires = "simulate")]
    ic: Option<[f64; 4]>,
    /// The result as JSON, to this file or `-` for standard output.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl Execute for TheoryCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        if self.options.shard.shard.is_some() {
            return Err(Failure::refused(
                "theory has no --shard: it is computed in a moment; run it whole",
            ));
        }
        let params = self.model.pendulum(
                "the first-order theory is the paper's pendulum's alone: its slow flow is derived for the restoring sin φ and linear roll damping",
            )?;
        let mut files = outputs(&self.options.output, "theory");
        files.json = self.json.clone().filter(|p| p.as_os_str() != "-");
        let to_stdout = self.json.as_ref().is_some_and(|p| p.as_os_str() == "-");
        let viewer = &self.options.viewer;
        let sea = self.sea.sea(params.omega, self.integration.t_end)?;
        if self.simulate {
            let initial = State::from(self.ic.unwrap_or(IC_A));
            let spec = EnvelopeSpec {
                sea,
                ..EnvelopeSpec::new(self.integration.spec(params, initial))
            };
            return run("theory", &spec.validate()?, &files, to_stdout, viewer);
        }
        let (Some(param), Some(from), Some(to)) = (self.param, self.from, self.to) else {
            return Err(Failure::refused(
                "theory needs --param, --from and --to, or --simulate",
            ));
        };
        let spec = TheorySpec {
            sea,
            ..TheorySpec::new(params, ParamRange::new(param, from, to, self.points))
        };
        run("theory", &spec.validate()?, &files, to_stdout, viewer)
    }
}
