//! `pitchroll salvage`: a recording cut short by a kill, made whole again.

use super::execute::Execute;
use super::Failure;
use crate::recording::{salvage, SalvageError};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Make a recording cut short (the `NAME.rrd.partial` a killed run leaves) into a whole `.rrd`:
/// every message written before the kill, under the final name, and what it holds.
#[derive(Debug, Args)]
pub(crate) struct SalvageCommand {
    /// The cut-short recording, `NAME.rrd.partial`.
    file: PathBuf,
    /// Where to write the whole recording (default: the file's name without `.partial`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print what was salvaged as JSON.
    #[arg(long)]
    json: bool,
}

impl Execute for SalvageCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        let out = match &self.out {
            Some(out) => out.clone(),
            None => self
                .file
                .to_str()
                .and_then(|name| name.strip_suffix(".partial"))
                .map(PathBuf::from)
                .ok_or_else(|| {
                    Failure::refused(format!(
                        "{} is not named NAME.partial: say where the whole recording goes with --out",
                        self.file.display()
                    ))
                })?,
        };
        if out == self.file {
            return Err(Failure::refused(format!(
                "--out {} is the file being salvaged",
                out.display()
            )));
        }
        if out.exists() {
            return Err(Failure::refused(format!(
                "{} already exists: salvage never replaces a file; name another with --out",
                out.display()
            )));
        }
        let salvaged = salvage(&self.file, &out).map_err(|e| match e {
            SalvageError::Open { .. } | SalvageError::NotARecording { .. } => {
                Failure::refused(super::failure::chain(&e))
            }
            e => Failure::failed(&e),
        })?;
        if self.json {
            let text = serde_json::to_string_pretty(&salvaged).map_err(|e| Failure::failed(&e))?;
            println!("{text}");
            return Ok(ExitCode::SUCCESS);
        }
        println!(
            "salvaged {} messages into {}",
            salvaged.messages,
            salvaged.file.display()
        );
        if let Some(run) = &salvaged.run {
            println!(
                "a run's recording: {} samples over t = {:.3} … {:.3}",
                run.samples, run.t_range[0], run.t_range[1]
            );
        }
        Ok(ExitCode::SUCCESS)
    }
}
