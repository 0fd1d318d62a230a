//! `pitchroll merge`: the parts of an experiment run in shards merged into its outputs, exactly
//! as one process writes them.

use super::execute::{conclude, write, Execute};
use super::failure::{chain, Failure};
use super::files::{available_memory, check, check_memory};
use crate::experiments::shard::{check_parts, merge};
use crate::experiments::Outputs;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// The parts of an experiment run in shards (`--shard K/N`) merged into its CSV, PNG and
/// recording, exactly as one process writes them.
#[derive(Debug, Args)]
pub(crate) struct MergeCommand {
    /// The parts (`*.part` files written with --shard), or folders of them.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The outputs: PREFIX.csv, PREFIX.png, PREFIX.rrd (and the basin's
    /// PREFIX.attractors.csv).
    #[arg(long)]
    out: PathBuf,
    /// Merge the parts there are when shards are missing or were interrupted; the outputs are
    /// then marked incomplete.
    #[arg(long)]
    allow_missing: bool,
}

impl Execute for MergeCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        let parts = check_parts(&self.parts, self.allow_missing)
            .map_err(|e| Failure::refused(chain(&e)))?;
        let experiment = parts
            .spec
            .validate()
            .map_err(|e| Failure::refused(format!("the parts' spec is not valid: {e}")))?;
        let outputs = Outputs::prefixed(&self.out);
        check(&outputs, experiment.as_ref())?;
        check_memory(
            "merge",
            experiment.estimate(),
            available_memory(),
            "the merged result does not fit this machine; merge on a larger one",
        )?;
        eprintln!(
            "merge: {} part(s) of {} shard(s) of the {}",
            parts.parts.len(),
            parts.count,
            parts.spec.kind()
        );
        if let Some(missing) = &parts.missing {
            eprintln!("warning: {missing}");
        }
        let result = merge(&parts).map_err(|e| Failure::refused(chain(&e)))?;
        let written = write(result.as_ref(), &outputs, false)?;
        Ok(conclude(result.as_ref(), &written, false))
    }
}
