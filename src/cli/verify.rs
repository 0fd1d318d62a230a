//! `pitchroll verify`: an experiment run by its method and again by the other one (RK4 and
//! DOP853), its points compared ([`crate::experiments::verification`]).

use super::execute::{Execute, ExperimentCommand};
use super::failure::{Failure, INTERRUPTED};
use super::files::{check_cost, SMALLER};
use super::progress::Reporter;
use super::STOP;
use crate::experiments::verification::{Verifiable, Verification};
use crate::experiments::{Experiment, ExperimentResult, Plan};
use crate::integrator::Method;
use crate::work::Control;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Run an experiment by its --method and again by the other one (RK4 ↔ DOP853), and compare
/// every point: the largest difference in a1 and a2, and the points whose regime, period or
/// attractor changes. Writes the comparison table (recordings/verify-<experiment>.csv, or the
/// experiment's --csv) and prints the summary.
#[derive(Debug, Args)]
pub(crate) struct VerifyCommand {
    #[command(subcommand)]
    experiment: Verified,
}

/// The experiments a verification reruns, with their own flags (`--method`, `--rtol` and
/// `--atol` choose the first method; the second is the other one, DOP853 at its default
/// tolerances when the first is RK4).
#[derive(Debug, Subcommand)]
enum Verified {
    /// A frequency-response sweep (`pitchroll sweep`'s flags).
    Sweep(Box<crate::experiments::sweep::command::SweepCommand>),
    /// Basins of attraction (`pitchroll basin`'s flags).
    Basin(Box<crate::experiments::basin::command::BasinCommand>),
    /// A bifurcation diagram (`pitchroll bifurcation`'s flags).
    Bifurcation(Box<crate::experiments::bifurcation::command::BifurcationCommand>),
}

/// An experiment command whose experiment can be made with either method, for `verify`.
pub(crate) trait VerifiedCommand: ExperimentCommand {
    /// The method its flags name.
    fn method(&self) -> Result<Method, Failure>;
    /// Its experiment with `method` instead.
    fn experiment_by(&self, method: Method) -> Result<Self::Experiment, Failure>;
}

impl Execute for VerifyCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        match &self.experiment {
            Verified::Sweep(command) => verify(command.as_ref()),
            Verified::Basin(command) => verify(command.as_ref()),
            Verified::Bifurcation(command) => verify(command.as_ref()),
        }
    }
}

/// Runs `command`'s experiment by both methods, the flags' first, and writes and prints the
/// comparison. Refused before any work when either experiment is invalid or the two do not
/// fit in memory; when interrupted, nothing is written.
fn verify<C: VerifiedCommand>(command: &C) -> Result<ExitCode, Failure>
where
    <C::Experiment as Experiment>::Result: Verifiable,
{
    let options = command.options();
    let refused = if options.shard.shard.is_some() {
        Some("--shard")
    } else if options.resume.resume {
        Some("--resume")
    } else if options.viewer.any() {
        Some("a viewer (--connect, --spawn, --serve, --web)")
    } else if options.output.png.is_some() || options.output.rrd.is_some() {
        Some("--png or --rrd")
    } else {
        None
    };
    if let Some(flag) = refused {
        return Err(Failure::refused(format!(
            "verify runs the whole experiment twice and writes only its comparison table \
             (--csv): {flag} is not taken"
        )));
    }
    let first = command.method()?;
    let methods = [first, first.other()];
    let experiments = [
        command.experiment_by(methods[0])?,
        command.experiment_by(methods[1])?,
    ];
    let path = options
        .output
        .csv
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("recordings/verify-{}.csv", C::NAME)));
    crate::output::check_writable(&path).map_err(|e| Failure::failed(&e))?;
    for (experiment, method) in experiments.iter().zip(&methods) {
        check_cost(
            &format!("{} by {method}", C::NAME),
            experiment.estimate(),
            SMALLER,
        )?;
    }
    let mut results = Vec::new();
    for (experiment, method) in experiments.iter().zip(&methods) {
        let reporter = Reporter::new(&format!("{} by {method}", C::NAME));
        let result = experiment.run(Control::new(&STOP).with_progress(&reporter));
        reporter.finish();
        if !result.completeness().is_complete() {
            eprintln!(
                "interrupted: the {} by {method} holds {}; no verification written",
                C::NAME,
                result.completeness()
            );
            return Ok(ExitCode::from(INTERRUPTED));
        }
        results.push(result);
    }
    let verification = Verification::between(&results[0], &results[1], methods)
        .map_err(|e| Failure::failed(&e))?;
    let completeness = results[0].completeness();
    crate::output::write_csv(&path, completeness, verification.table())
        .map_err(|e| Failure::failed(&e))?;
    print!("{}", verification.summary());
    println!("wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}
