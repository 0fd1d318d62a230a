//! The one path every experiment command takes. A command ([`ExperimentCommand`]) only says
//! which experiment its flags make; this module checks its outputs and its cost before any
//! work, and runs it whole ([`run`]) or one shard of it ([`run_shard`]), streamed live to the
//! viewers it names, if any, writing every output through the library's writers. Ctrl-C
//! stops starting new points and keeps what finished, marked as incomplete in every output.
//! Every such experiment keeps its finished units in a checkpoint ([`Checkpointed`]) until its
//! outputs are whole, and continues from it with `--resume`.

use super::failure::{Failure, INTERRUPTED};
use super::files::{check, check_cost, check_overwrites, outputs, SMALLER};
use super::options::{ExperimentOptions, ViewerArgs};
use super::progress::Reporter;
use super::{open_recording, serve_until_stopped, STOP};
use crate::experiments::checkpoint::{Checkpointed, CHECKPOINT_BLOCK};
use crate::experiments::live::{stream, stream_shard, Watchable};
use crate::experiments::shard::{run_shard as compute_shard, Divisible, Shard};
use crate::experiments::{ExperimentResult, Outputs, PartFiles};
use crate::work::{Completeness, Control, Estimate};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What a command does with its flags.
pub(crate) trait Execute {
    /// Runs the command; the process's exit code.
    fn execute(&self) -> Result<ExitCode, Failure>;
}

/// A command that runs a divisible experiment: its name (and that of its default outputs,
/// `recordings/<name>.*`), its shared options, and the experiment its flags make.
pub(crate) trait ExperimentCommand {
    /// The command's name.
    const NAME: &'static str;
    /// The experiment it runs.
    type Experiment: Divisible + Watchable;
    /// The options every experiment command takes.
    fn options(&self) -> &ExperimentOptions;
    /// The experiment, checked.
    fn experiment(&self) -> Result<Self::Experiment, Failure>;
    /// Where its result's JSON document goes (`-`: standard output), for the experiments that
    /// write one.
    fn json(&self) -> Option<&Path> {
        None
    }
    /// The files it reads, each with its flag: no output may overwrite them.
    fn inputs(&self) -> Vec<(&'static str, &Path)> {
        Vec::new()
    }
    /// Runs the experiment whole a way of its own, when its flags ask for one (a transient
    /// study's cloud, streamed as it runs: [`run_recorded`]); `None`: the one path.
    fn run_own_way(
        &self,
        _experiment: &Self::Experiment,
        _outputs: &Outputs,
        _json_to_stdout: bool,
    ) -> Option<Result<ExitCode, Failure>> {
        None
    }
}

impl<C: ExperimentCommand> Execute for C {
    fn execute(&self) -> Result<ExitCode, Failure> {
        let experiment = self.experiment()?;
        let options = self.options();
        let mut files = outputs(&options.output, C::NAME);
        let to_stdout = self.json().is_some_and(|p| p.as_os_str() == "-");
        files.json = self
            .json()
            .filter(|p| p.as_os_str() != "-")
            .map(Path::to_path_buf);
        check_overwrites(&files, &experiment, &self.inputs(), options.shard.shard)?;
        let resume = options.resume.resume;
        match options.shard.shard {
            None => {
                if let Some(done) = self.run_own_way(&experiment, &files, to_stdout) {
                    return done;
                }
                check_whole(C::NAME, &experiment, &files, &options.viewer)?;
                let checkpointed =
                    open_checkpoint(C::NAME, &experiment, None, &files.checkpoint(), resume)?;
                let outcome =
                    run_checked(C::NAME, &checkpointed, &files, to_stdout, &options.viewer);
                close_checkpoint(C::NAME, &checkpointed, outcome)
            }
            Some(shard) => {
                let parts = check_shard(C::NAME, &experiment, shard, &files, &options.viewer)?;
                let label = format!("{}, shard {shard}", C::NAME);
                let path = parts.checkpoint();
                let checkpointed =
                    open_checkpoint(&label, &experiment, Some(shard), &path, resume)?;
                let outcome =
                    run_shard_checked(C::NAME, &checkpointed, shard, &parts, &options.viewer);
                close_checkpoint(&label, &checkpointed, outcome)
            }
        }
    }
}

/// `experiment` (its shard `shard`, if any) checkpointed at `path`, continued from it with
/// `resume`; says which checkpoint, and what it starts from.
fn open_checkpoint<'a, E: Divisible>(
    label: &str,
    experiment: &'a E,
    shard: Option<Shard>,
    path: &Path,
    resume: bool,
) -> Result<Checkpointed<'a, E>, Failure> {
    let checkpointed =
        Checkpointed::open(experiment, shard, path, resume).map_err(|e| match e {
            crate::experiments::checkpoint::CheckpointError::Io { .. } => Failure::failed(&e),
            _ => Failure::refused(e.to_string()),
        })?;
    eprintln!(
        "{label}: checkpoint {} ({})",
        path.display(),
        checkpointed.opening()
    );
    Ok(checkpointed)
}

/// Ends the checkpoint of a run whose outcome is `outcome`: removed once the outputs are
/// whole; otherwise kept, with the command that continues from it.
fn close_checkpoint<E: Divisible>(
    label: &str,
    checkpointed: &Checkpointed<'_, E>,
    outcome: Result<ExitCode, Failure>,
) -> Result<ExitCode, Failure> {
    let path = checkpointed.path();
    match checkpointed.finish() {
        Ok(true) if outcome.is_ok() => {
            if let Err(e) = checkpointed.remove() {
                eprintln!("warning: {e}");
            }
        }
        Ok(_) => {
            if path.exists() {
                eprintln!(
                    "{label}: {} keeps the units done; continue with:\n  {}",
                    path.display(),
                    resume_command()
                );
            }
        }
        Err(e) => eprintln!(
            "warning: {e}; the units done since its last write will be run again by --resume"
        ),
    }
    outcome
}

/// The command this process runs, quoted for the shell, with `--resume`.
fn resume_command() -> String {
    let mut args: Vec<String> = std::env::args().collect();
    if !args.iter().any(|a| a == "--resume") {
        args.push("--resume".into());
    }
    shlex::try_join(args.iter().map(String::as_str)).unwrap_or_else(|_| args.join(" "))
}

/// Runs an experiment and writes its outputs (and its JSON document on standard output if
/// `json_to_stdout`); streamed live to `viewer` as its points finish when it names any viewer.
pub(crate) fn run<E: Watchable>(
    label: &str,
    experiment: &E,
    outputs: &Outputs,
    json_to_stdout: bool,
    viewer: &ViewerArgs,
) -> Result<ExitCode, Failure> {
    check_whole(label, experiment, outputs, viewer)?;
    run_checked(label, experiment, outputs, json_to_stdout, viewer)
}

/// Checks, before any work, that an experiment's outputs can be written and that it fits in
/// memory (watched, when `viewer` names any viewer); prints what it will cost.
fn check_whole<E: Watchable>(
    label: &str,
    experiment: &E,
    outputs: &Outputs,
    viewer: &ViewerArgs,
) -> Result<(), Failure> {
    check(outputs, experiment)?;
    if viewer.any() {
        check_cost(
            label,
            experiment.watched_estimate(),
            "use fewer points, cells or a shorter run, or run it without streaming it live",
        )
    } else {
        check_cost(label, experiment.estimate(), SMALLER)
    }
}

/// [`run`], its checks passed ([`check_whole`]).
fn run_checked<E: Watchable>(
    label: &str,
    experiment: &E,
    outputs: &Outputs,
    json_to_stdout: bool,
    viewer: &ViewerArgs,
) -> Result<ExitCode, Failure> {
    if viewer.any() {
        return run_live(label, experiment, outputs, json_to_stdout, viewer);
    }
    let reporter = Reporter::new(label);
    let result = experiment.run(Control::new(&STOP).with_progress(&reporter));
    reporter.finish();
    let written = write(&result, outputs, json_to_stdout)?;
    Ok(conclude(&result, &written, json_to_stdout))
}

/// Runs an experiment as [`run`] does — the same files, byte for byte — streamed to `viewer`
/// as it goes: the viewers are connected to before any work (nothing listening is refused at
/// once), and given its results so far and at the end the whole result; a served stream is
/// kept until Ctrl-C.
fn run_live<E: Watchable>(
    label: &str,
    experiment: &E,
    outputs: &Outputs,
    json_to_stdout: bool,
    viewer: &ViewerArgs,
) -> Result<ExitCode, Failure> {
    let recording = open_recording(&viewer.sinks(None), &experiment.title())?;
    let reporter = Reporter::new(label);
    let control = Control::new(&STOP).with_progress(&reporter);
    let result = stream(experiment, &recording.stream, control, &mut |e| {
        eprintln!("warning: the live stream failed: {e}")
    });
    reporter.finish();
    let written = write(&result, outputs, json_to_stdout)?;
    serve_until_stopped(&recording, label);
    for warning in recording.finish().warnings {
        eprintln!("warning: {warning}");
    }
    Ok(conclude(&result, &written, json_to_stdout))
}

/// Runs an experiment whose recording is made while it runs, by `stream`, because it holds
/// what the result does not keep (a transient study's cloud): the stream goes to the
/// recording's file (committed whole at the end, marked incomplete if interrupted) and to the
/// viewers named, connected to before any work; the other outputs are the result's, as
/// [`run`] writes them. Its cost is `estimate`, checked first.
pub(crate) fn run_recorded<E: Watchable>(
    label: &str,
    experiment: &E,
    outputs: &Outputs,
    json_to_stdout: bool,
    viewer: &ViewerArgs,
    estimate: Estimate,
    stream: impl FnOnce(&rerun::RecordingStream, Control) -> E::Result,
) -> Result<ExitCode, Failure> {
    check(outputs, experiment)?;
    check_cost(label, estimate, SMALLER)?;
    let recording = open_recording(
        &viewer.sinks(Some(outputs.rrd.clone())),
        &experiment.title(),
    )?;
    let reporter = Reporter::new(label);
    let result = stream(
        &recording.stream,
        Control::new(&STOP).with_progress(&reporter),
    );
    reporter.finish();
    let mut written = outputs
        .write_but_recording(&result)
        .map_err(|e| Failure::failed(&e))?;
    print_json(&result, json_to_stdout)?;
    serve_until_stopped(&recording, label);
    let finished = recording.finish();
    for warning in &finished.warnings {
        eprintln!("warning: {warning}");
    }
    finished.file.map_err(|e| Failure::failed(&e))?;
    written.push(outputs.rrd.clone());
    Ok(conclude(&result, &written, json_to_stdout))
}

/// Checks, before any work, that the files of shard `shard` of `experiment` (its part beside
/// the experiment's CSV) can be written and that the shard fits in memory (watched, when
/// `viewer` names any viewer); prints what it will cost. The shard's files.
fn check_shard<E: Divisible>(
    label: &str,
    experiment: &E,
    shard: Shard,
    outputs: &Outputs,
    viewer: &ViewerArgs,
) -> Result<PartFiles, Failure> {
    let files = PartFiles::new(&outputs.csv, shard);
    files.check(experiment).map_err(|e| {
        Failure::refused(format!(
            "invalid --csv for a shard: {}",
            super::failure::chain(&e)
        ))
    })?;
    let whole = if viewer.any() {
        experiment.watched_estimate()
    } else {
        experiment.estimate()
    };
    let units = shard.units(experiment.units());
    let points: usize = units.iter().map(|&u| experiment.unit_points(u)).sum();
    // The shard's share of the work and of the result.
    let share = points as f64 / experiment.planned().max(1) as f64;
    let estimate = Estimate {
        runs: points as u64,
        steps: whole.steps * share,
        bytes: whole.bytes * share,
    };
    let of_units = format!("{} of {} units", units.len(), experiment.units());
    check_cost(
        &format!("{label}, shard {shard}: {of_units}"),
        estimate,
        "use more shards, fewer points or cells, or a shorter run",
    )?;
    Ok(files)
}

/// Runs shard `shard` of `experiment`, its checks passed ([`check_shard`]), and writes its
/// part `files`; streamed live to `viewer` as its units finish when it names any viewer (the
/// part is the same), whose servers then stop with the shard, so that the job that merges the
/// parts can start.
fn run_shard_checked<E: Divisible>(
    label: &str,
    experiment: &E,
    shard: Shard,
    files: &PartFiles,
    viewer: &ViewerArgs,
) -> Result<ExitCode, Failure> {
    let name = format!("{}, shard {shard}", experiment.title());
    let recording = if viewer.any() {
        Some(open_recording(&viewer.sinks(None), &name)?)
    } else {
        None
    };
    let reporter = Reporter::new(label);
    let control = Control::new(&STOP)
        .with_progress(&reporter)
        .with_blocks(CHECKPOINT_BLOCK);
    let (completeness, written) = match &recording {
        Some(recording) => {
            let (run, result) =
                stream_shard(experiment, shard, &recording.stream, control, &mut |e| {
                    eprintln!("warning: the live stream failed: {e}")
                });
            reporter.finish();
            (
                run.header.completeness,
                files.write_assembled(&run, &result),
            )
        }
        None => {
            let run = compute_shard(experiment, shard, &control);
            reporter.finish();
            (run.header.completeness, files.write(experiment, run))
        }
    };
    let written = written.map_err(|e| Failure::failed(&e))?;
    if let Some(recording) = recording {
        if recording.served_url.is_some() {
            eprintln!(
                "{label}, shard {shard} finished: its servers stop with it (a browser keeps \
                 what it was shown; the merged recording has the whole experiment)"
            );
        }
        for warning in recording.finish().warnings {
            eprintln!("warning: {warning}");
        }
    }
    Ok(finish(completeness, &written, false))
}

/// Writes a result's outputs (its JSON document to standard output if `json_to_stdout`); the
/// paths written.
pub(crate) fn write(
    result: &dyn ExperimentResult,
    outputs: &Outputs,
    json_to_stdout: bool,
) -> Result<Vec<PathBuf>, Failure> {
    let written = outputs.write(result).map_err(|e| Failure::failed(&e))?;
    print_json(result, json_to_stdout)?;
    Ok(written)
}

/// Prints a result's JSON document on standard output, if `json_to_stdout` and it has one.
fn print_json(result: &dyn ExperimentResult, json_to_stdout: bool) -> Result<(), Failure> {
    if let (true, Some(document)) = (json_to_stdout, result.json()) {
        let text = serde_json::to_string_pretty(&document).map_err(|e| Failure::failed(&e))?;
        println!("{text}");
    }
    Ok(())
}

/// Prints a result's report (a basin's attractors; on standard error when standard output holds
/// the JSON document), then [`finish`]es.
pub(crate) fn conclude(
    result: &dyn ExperimentResult,
    written: &[PathBuf],
    json_to_stdout: bool,
) -> ExitCode {
    if let Some(report) = result.report() {
        if json_to_stdout {
            eprint!("{report}");
        } else {
            print!("{report}");
        }
    }
    finish(result.completeness(), written, json_to_stdout)
}

/// Reports the outputs written and how complete they are (on standard error when standard
/// output holds a JSON document); the exit code.
pub(crate) fn finish(
    completeness: Completeness,
    written: &[PathBuf],
    json_to_stdout: bool,
) -> ExitCode {
    for path in written {
        if json_to_stdout {
            eprintln!("wrote {}", path.display());
        } else {
            println!("wrote {}", path.display());
        }
    }
    if completeness.is_complete() {
        ExitCode::SUCCESS
    } else {
        eprintln!("interrupted: the outputs hold {completeness} and are marked incomplete");
        ExitCode::from(INTERRUPTED)
    }
}
