//! `pitchroll paper`: the paper's panels, one preset each, run one after another into a folder.

use super::{ids, list, preset, with_continuation, PresetOptions};
use crate::cli::execute::{finish, write, Execute};
use crate::cli::files::{available_memory, check, check_memory};
use crate::cli::options::EngineArgs;
use crate::cli::progress::Reporter;
use crate::cli::{Failure, STOP};
use crate::experiments::Outputs;
use crate::work::{Completeness, Control, Estimate, Preannounced, Progress};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// The paper's panels: `paper --list`, `paper fig1a fig3 …`, `paper all`.
#[derive(Debug, Args)]
pub(crate) struct PaperCommand {
    /// Name every preset with a line each, and stop.
    #[arg(long)]
    list: bool,
    /// Preset ids (fig1a … fig11c), or `all`.
    ids: Vec<String>,
    /// Folder for ID.rrd, ID.png and ID.csv.
    #[arg(long, default_value = "recordings/paper")]
    out: PathBuf,
    /// Values per sweep / bifurcation diagram and cells per basin side, instead of each
    /// preset's own (coarser is faster).
    #[arg(long)]
    resolution: Option<usize>,
    /// The response curves (fig1a–d, fig6a–d; `all` means those eight) with their periodic
    /// orbits continued, stable and unstable, and the runs drawn over them: written as
    /// ID-continuation.{csv,png,rrd}.
    #[arg(long)]
    continuation: bool,
    #[command(flatten)]
    engine: EngineArgs,
}

impl Execute for PaperCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        if self.list {
            for info in list() {
                println!("{:<7} {}", info.id, info.description);
            }
            return Ok(ExitCode::SUCCESS);
        }
        if self.ids.is_empty() {
            return Err(
                "name the presets to run (e.g. `paper fig1a fig3`), `paper all`, or `paper --list`"
                    .into(),
            );
        }
        let chosen: Vec<&str> = if self.ids.iter().any(|id| id == "all") {
            if self.continuation {
                with_continuation().collect()
            } else {
                ids().collect()
            }
        } else {
            self.ids.iter().map(String::as_str).collect()
        };
        let options = PresetOptions {
            resolution: self.resolution,
            full_length: self.engine.full_length,
            continuation: self.continuation,
        };
        let presets = chosen
            .iter()
            .map(|id| preset(id, &options))
            .collect::<Result<Vec<_>, _>>()?;
        for preset in &presets {
            let outputs = Outputs::in_dir(&self.out, &preset.output_name());
            check(&outputs, preset.experiment.as_ref())?;
        }
        let estimates: Vec<Estimate> = presets.iter().map(|p| p.estimate()).collect();
        let available = available_memory();
        for (preset, estimate) in presets.iter().zip(&estimates) {
            check_memory(
                preset.id,
                *estimate,
                available,
                "use a smaller --resolution",
            )?;
        }
        let total: Estimate = estimates.into_iter().sum();
        eprintln!("paper: {} preset(s), {total}", presets.len());
        let reporter = Reporter::new("paper");
        reporter.add_planned(total.runs);
        // The total is known up front: the presets only report finished runs.
        let progress = Preannounced(&reporter);
        let started = std::time::Instant::now();
        let mut overall = Completeness::NONE;
        for preset in &presets {
            reporter.set_label(preset.id);
            let done = preset.run(Control::new(&STOP).with_progress(&progress));
            let outputs = Outputs::in_dir(&self.out, &preset.output_name());
            write(done.result.as_ref(), &outputs, false)?;
            let completeness = done.result.completeness();
            overall = overall + completeness;
            reporter.println(&format!(
                "{:<7} {:>6.1} s  {completeness}",
                done.id,
                done.elapsed.as_secs_f64(),
            ));
            if STOP.load(std::sync::atomic::Ordering::SeqCst) {
                break;
            }
        }
        reporter.finish();
        println!(
            "{} preset(s) in {:.1} s, written to {}",
            presets.len(),
            started.elapsed().as_secs_f64(),
            self.out.display()
        );
        Ok(finish(
            Completeness {
                planned: total.runs as usize,
                present: overall.present,
            },
            &[],
            false,
        ))
    }
}
