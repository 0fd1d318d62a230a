//! Where the commands' outputs go and whether the machine can hold the work: the default
//! output paths (`recordings/<command>.<ext>`), the library's refusals of unusable outputs in
//! the flags' words, and the memory policy (nothing that would need more than 80 % of the
//! memory available starts).

use super::failure::{chain, Failure};
use super::options::OutputArgs;
use crate::experiments::{OutputKind, Outputs, OutputsError, Plan};
use crate::work::Estimate;
use std::path::PathBuf;

/// The outputs of command `command`: the flags' paths, by default `recordings/<command>.*`.
pub(crate) fn outputs(args: &OutputArgs, command: &str) -> Outputs {
    let default = |ext: &str| PathBuf::from(format!("recordings/{command}.{ext}"));
    Outputs {
        csv: args.csv.clone().unwrap_or_else(|| default("csv")),
        png: args.png.clone().unwrap_or_else(|| default("png")),
        rrd: args.rrd.clone().unwrap_or_else(|| default("rrd")),
        json: None,
    }
}

/// The flag that names an output.
fn flag(kind: OutputKind) -> &'static str {
    match kind {
        OutputKind::Csv => "--csv",
        OutputKind::Companion(_) => "--csv (companion table)",
        OutputKind::Png => "--png",
        OutputKind::Rrd => "--rrd",
        OutputKind::Json => "--json",
    }
}

/// Checks, before any work, that every output of `experiment` can be written; a refusal names
/// the flag.
pub(crate) fn check(outputs: &Outputs, experiment: &dyn Plan) -> Result<(), Failure> {
    outputs.check(experiment).map_err(|e| match &e {
        OutputsError::Same {
            first,
            second,
            path,
        } => Failure::refused(format!(
            "{} and {} name the same file {}",
            flag(*second),
            flag(*first),
            path.display()
        )),
        OutputsError::NotPng(_) => Failure::refused(format!("invalid --png: {}", chain(&e))),
        OutputsError::Unusable { kind, .. } => {
            Failure::refused(format!("invalid {}: {}", flag(*kind), chain(&e)))
        }
        _ => Failure::failed(&e),
    })
}

pub(crate) use crate::work::available_memory;

/// Refuses, before any work, what does not fit in the `available` memory
/// ([`Estimate::check_memory`]), with the estimate and `advice` in the message.
pub(crate) fn check_memory(
    label: &str,
    estimate: Estimate,
    available: f64,
    advice: &str,
) -> Result<(), Failure> {
    estimate
        .check_memory(label, available, advice)
        .map_err(Failure::refused)
}

/// Refuses, before any work, what would need more of this machine's memory than it has (by
/// `estimate`, with `advice` in the message); prints what it will cost otherwise.
pub(crate) fn check_cost(label: &str, estimate: Estimate, advice: &str) -> Result<(), Failure> {
    check_memory(label, estimate, available_memory(), advice)?;
    eprintln!("{label}: {estimate}");
    Ok(())
}

/// The advice of a refusal for memory.
pub(crate) use crate::work::SMALLER_EXPERIMENT as SMALLER;
