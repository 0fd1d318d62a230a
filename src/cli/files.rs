//! Where the commands' outputs go and whether the machine can hold the work: the default
//! output paths (`recordings/<command>.<ext>`), the library's refusals of unusable outputs in
//! the flags' words, and the memory policy (nothing that would need more than 80 % of the
//! memory available starts).

use super::failure::{chain, Failure};
use super::options::OutputArgs;
use crate::experiments::shard::Shard;
use crate::experiments::{OutputKind, Outputs, OutputsError, PartFiles, Plan};
use crate::work::Estimate;
use std::path::{Path, PathBuf};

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

/// Refuses, before any work, an output that would overwrite a file the command reads
/// (`inputs`: each with its flag) or the checkpoint of a whole experiment (`NAME.checkpoint`
/// beside `--csv`'s `NAME.csv`); a shard's files (`shard`) are its part's.
pub(crate) fn check_overwrites(
    outputs: &Outputs,
    experiment: &dyn Plan,
    inputs: &[(&str, &Path)],
    shard: Option<Shard>,
) -> Result<(), Failure> {
    let written: Vec<(&str, PathBuf)> = match shard {
        None => outputs
            .files(experiment)
            .into_iter()
            .map(|(kind, path)| (flag(kind), path))
            .collect(),
        Some(shard) => {
            let part = PartFiles::new(&outputs.csv, shard);
            let flag = "--csv (a shard's file)";
            vec![(flag, part.csv), (flag, part.rrd), (flag, part.part)]
        }
    };
    if shard.is_none() {
        let checkpoint = outputs.checkpoint();
        if let Some((flag, _)) = written.iter().find(|(_, p)| same_file(p, &checkpoint)) {
            return Err(Failure::refused(format!(
                "{flag} names the checkpoint {}, which keeps the finished units beside --csv \
                 (NAME.checkpoint for NAME.csv): name another file",
                checkpoint.display()
            )));
        }
    }
    for (input, path) in inputs {
        if let Some((flag, _)) = written.iter().find(|(_, p)| same_file(p, path)) {
            return Err(Failure::refused(format!(
                "{flag} and {input} name the same file {}: an output must not overwrite what \
                 the command reads",
                path.display()
            )));
        }
    }
    Ok(())
}

/// Whether `a` and `b` name one file: the same path, or the same name in the same folder
/// reached another way (the folders resolved; the names themselves not followed, as a file
/// is written in place of a link).
fn same_file(a: &Path, b: &Path) -> bool {
    let resolved = |p: &Path| {
        let folder = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        Some(std::fs::canonicalize(folder).ok()?.join(p.file_name()?))
    };
    a == b || matches!((resolved(a), resolved(b)), (Some(x), Some(y)) if x == y)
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
