//! The experiment commands: `sweep`, `basin`, `bifurcation` and `paper`.
//!
//! Each builds its experiment, checks its outputs and its cost before any work, and hands it
//! to [`execute`]: one code path that runs any experiment and writes any result's CSV tables,
//! PNG figure and recording. Ctrl-C stops starting new points and keeps what finished, marked
//! as incomplete in every output.

use super::failure::{Failure, INTERRUPTED};
use super::progress::Reporter;
use super::{parse_ic, IntegrationArgs, ModelArgs, ViewerArgs, STOP};
use crate::experiments::atlas::AtlasSpec;
use crate::experiments::basin::{Axis, BasinSpec};
use crate::experiments::bifurcation::BifurcationSpec;
use crate::experiments::integrity::IntegritySpec;
use crate::experiments::orbit_continuation::{OrbitContinuation, OrbitContinuationSpec, Start};
use crate::experiments::paper;
use crate::experiments::shard::{self, Divisible, Shard};
use crate::experiments::sweep::{Continuation, SweepSpec};
use crate::experiments::{
    human_bytes, Completeness, Control, Estimate, Experiment, ExperimentResult, NamedIc,
    ParamRange, Preannounced,
};
use crate::model::{Param, State, IC_A};
use crate::output;
use crate::recording::results;
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Where an experiment's CSV, PNG and recording go.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// The data as CSV (default: recordings/<command>.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// The figure as PNG (default: recordings/<command>.png).
    #[arg(long)]
    png: Option<PathBuf>,
    /// The Rerun recording (default: recordings/<command>.rrd).
    #[arg(long)]
    rrd: Option<PathBuf>,
}

/// The files an experiment writes.
struct Outputs {
    csv: PathBuf,
    png: PathBuf,
    rrd: PathBuf,
    /// The JSON document of the experiments that write one (`-`: standard output).
    json: Option<PathBuf>,
}

impl Outputs {
    fn from_args(args: &OutputArgs, command: &str) -> Self {
        let default = |ext: &str| PathBuf::from(format!("recordings/{command}.{ext}"));
        Self {
            csv: args.csv.clone().unwrap_or_else(|| default("csv")),
            png: args.png.clone().unwrap_or_else(|| default("png")),
            rrd: args.rrd.clone().unwrap_or_else(|| default("rrd")),
            json: None,
        }
    }

    /// `PREFIX.csv`, `PREFIX.png`, `PREFIX.rrd`.
    fn prefixed(prefix: &Path) -> Self {
        let with = |ext: &str| {
            let mut name = prefix.as_os_str().to_owned();
            name.push(format!(".{ext}"));
            PathBuf::from(name)
        };
        Self {
            csv: with("csv"),
            png: with("png"),
            rrd: with("rrd"),
            json: None,
        }
    }

    /// `DIR/ID.csv`, `DIR/ID.png`, `DIR/ID.rrd`.
    fn in_dir(dir: &Path, id: &str) -> Self {
        Self::prefixed(&dir.join(id))
    }

    fn csv_for(&self, companion: Option<&str>) -> PathBuf {
        output::table_path(&self.csv, companion)
    }

    /// Every file the experiment will write, with the flag that names it.
    fn all(&self, experiment: &dyn Experiment) -> Vec<(&'static str, PathBuf)> {
        let mut files = vec![("--csv", self.csv.clone())];
        for companion in experiment.companion_tables() {
            files.push(("--csv (companion table)", self.csv_for(Some(companion))));
        }
        files.push(("--png", self.png.clone()));
        files.push(("--rrd", self.rrd.clone()));
        if let Some(json) = self.json.as_ref().filter(|p| p.as_os_str() != "-") {
            files.push(("--json", json.clone()));
        }
        files
    }

    /// Checks, before any work, that every file can be written, that none is named twice, and
    /// that the figure's name is a PNG's.
    fn check(&self, experiment: &dyn Experiment) -> Result<(), Failure> {
        crate::figures::check_png_path(&self.png).map_err(|e| {
            Failure::refused(format!("invalid --png: {}", super::failure::chain(&e)))
        })?;
        let files = self.all(experiment);
        for (i, (flag, path)) in files.iter().enumerate() {
            if let Some((other, _)) = files[..i].iter().find(|(_, p)| p == path) {
                return Err(Failure::refused(format!(
                    "{flag} and {other} name the same file {}",
                    path.display()
                )));
            }
            output::check_writable(path).map_err(|e| {
                Failure::refused(format!("invalid {flag}: {}", super::failure::chain(&e)))
            })?;
        }
        Ok(())
    }
}

/// The memory this machine has available, in bytes.
fn available_memory() -> f64 {
    use sysinfo::{MemoryRefreshKind, RefreshKind, System};
    let system = System::new_with_specifics(
        RefreshKind::nothing().with_memory(MemoryRefreshKind::everything()),
    );
    system.available_memory() as f64
}

/// Refuses, before any work, what would need more than 80 % of the `available` memory,
/// with the estimate and `advice` in the message.
fn check_memory(
    label: &str,
    estimate: Estimate,
    available: f64,
    advice: &str,
) -> Result<(), Failure> {
    if estimate.bytes > 0.8 * available {
        return Err(Failure::refused(format!(
            "{label} would need {estimate}, but this machine has {} of memory available: \
             {advice}",
            human_bytes(available)
        )));
    }
    Ok(())
}

/// Refuses, before any work, what would need more of this machine's memory than it has (by
/// `estimate`, with `advice` in the message); prints what it will cost otherwise.
fn check_cost(label: &str, estimate: Estimate, advice: &str) -> Result<(), Failure> {
    check_memory(label, estimate, available_memory(), advice)?;
    eprintln!("{label}: {estimate}");
    Ok(())
}

/// The advice of a refusal for memory.
const SMALLER: &str = "use fewer points, cells or a shorter run";

/// Runs an experiment and writes its outputs: the one code path behind every experiment
/// command.
fn execute(
    label: &str,
    experiment: &dyn Experiment,
    outputs: &Outputs,
) -> Result<ExitCode, Failure> {
    outputs.check(experiment)?;
    check_cost(label, experiment.estimate(), SMALLER)?;
    let reporter = Reporter::new(label);
    let result = experiment.run_boxed(Control::new(&STOP).with_progress(&reporter));
    reporter.finish();
    let written = write_outputs(result.as_ref(), outputs)?;
    Ok(conclude(result.as_ref(), &written))
}

/// Runs a divisible experiment whole ([`execute`]), streamed live to `viewer` too
/// ([`execute_live`]), or only `shard` of it, written as a part.
fn execute_divisible<E: Divisible>(
    label: &str,
    experiment: &E,
    outputs: &Outputs,
    shard: Option<Shard>,
    viewer: &ViewerArgs,
) -> Result<ExitCode, Failure> {
    let Some(shard) = shard else {
        if viewer.any() {
            return execute_live(label, experiment, outputs, viewer);
        }
        return execute(label, experiment, outputs);
    };
    if viewer.any() {
        return Err(Failure::refused(
            "--shard writes a part for `pitchroll merge` and streams nothing: watch the merged \
             recording, or run without --shard to watch the experiment live",
        ));
    }
    let files = PartFiles::new(&outputs.csv, shard);
    files.check(experiment)?;
    let whole = experiment.estimate();
    let units = shard.units(Divisible::units(experiment));
    let points: usize = units.iter().map(|&u| experiment.unit_points(u)).sum();
    // The shard's share of the work and of the result.
    let share = points as f64 / Experiment::planned(experiment).max(1) as f64;
    let estimate = Estimate {
        runs: points as u64,
        steps: whole.steps * share,
        bytes: whole.bytes * share,
    };
    let of_units = format!("{} of {} units", units.len(), Divisible::units(experiment));
    check_cost(
        &format!("{label}, shard {shard}: {of_units}"),
        estimate,
        "use more shards, fewer points or cells, or a shorter run",
    )?;
    let reporter = Reporter::new(label);
    let control = Control::new(&STOP).with_progress(&reporter);
    let run = shard::run_shard(experiment, shard, &control);
    reporter.finish();
    let header = run.header.clone();
    run.write(&files.part).map_err(|e| Failure::failed(&e))?;
    let result = run.into_result(experiment);
    let mut written = Vec::new();
    for table in result.tables() {
        let path = output::table_path(&files.csv, table.companion);
        output::write_annotated_csv(&path, &header.csv_comments(), header.completeness, table)
            .map_err(|e| Failure::failed(&e))?;
        written.push(path);
    }
    crate::recording::results::write_result(result.as_ref(), &files.rrd, Some(&header))
        .map_err(|e| Failure::failed(&e))?;
    written.push(files.rrd.clone());
    written.push(files.part.clone());
    Ok(finish(header.completeness, &written))
}

/// How often at most a live experiment re-logs its points.
const LIVE_INTERVAL: std::time::Duration = std::time::Duration::from_millis(100);

/// Runs an experiment as [`execute`] does — the same files, byte for byte — and streams it
/// live to `viewer` as its points finish: the layout first, then, at most every
/// [`LIVE_INTERVAL`] (and never more than a fifth of the time, for a large result that is slow
/// to assemble), its result so far with the progress in its summary, and at the end the
/// whole result. The runs go in small blocks, so that the points arrive steadily.
fn execute_live<E: Divisible>(
    label: &str,
    experiment: &E,
    outputs: &Outputs,
    viewer: &ViewerArgs,
) -> Result<ExitCode, Failure> {
    use std::time::{Duration, Instant};
    outputs.check(experiment)?;
    let total = Divisible::units(experiment);
    // Live, every unit is kept until the end, and copied for each update.
    let whole = experiment.estimate();
    let estimate = Estimate {
        bytes: whole.bytes + 2.0 * (total * std::mem::size_of::<E::Unit>()) as f64,
        ..whole
    };
    check_cost(
        label,
        estimate,
        "use fewer points, cells or a shorter run, or run it without streaming it live",
    )?;
    let assemble = |units: &mut dyn Iterator<Item = Option<E::Unit>>| {
        let mut padded = units.chain(std::iter::repeat_with(|| None)).take(total);
        experiment.assemble(&mut padded)
    };
    let empty = assemble(&mut std::iter::empty());
    let recording = super::open_recording(&viewer.sinks(None), &empty.title())?;
    let live = &recording.stream;
    let warn = |e: rerun::RecordingStreamError| eprintln!("warning: the live stream failed: {e}");
    results::start_live(live, empty.as_ref()).unwrap_or_else(warn);
    let reporter = Reporter::new(label);
    let block = 16 * rayon::current_num_threads();
    let control = Control::new(&STOP)
        .with_progress(&reporter)
        .with_blocks(block);
    let planned = Experiment::planned(experiment);
    let started = Instant::now();
    let (mut last, mut pause) = (Instant::now(), LIVE_INTERVAL);
    let mut done: Vec<Option<E::Unit>> = Vec::with_capacity(total);
    for unit in experiment.run_units((0..total).collect(), &control) {
        done.push(unit);
        if last.elapsed() >= pause && done.len() < total {
            let logging = Instant::now();
            let partial = assemble(&mut done.iter().cloned());
            let present = partial.completeness().present;
            let elapsed = started.elapsed().as_secs_f64();
            let eta = elapsed * (planned.saturating_sub(present)) as f64 / present.max(1) as f64;
            let progress = format!(
                "{present} of {planned} points ({:.0} %), {elapsed:.0} s, ETA {eta:.0} s",
                100.0 * present as f64 / planned.max(1) as f64
            );
            results::log_live(live, partial.as_ref(), &progress).unwrap_or_else(warn);
            last = Instant::now();
            pause = LIVE_INTERVAL
                .max(5 * logging.elapsed())
                .min(Duration::from_secs(10));
        }
    }
    reporter.finish();
    let result = assemble(&mut done.into_iter());
    let written = write_outputs(result.as_ref(), outputs)?;
    results::finish_live(live, result.as_ref()).unwrap_or_else(warn);
    close_live(recording, label);
    Ok(conclude(result.as_ref(), &written))
}

/// Runs a continuation as [`execute`] does — the same files — and streams it live to
/// `viewer`: the viewer is connected to before any work (nothing listening is refused at
/// once), the diagram is re-logged, with its layout, each time a branch has been followed to
/// its end (at most every [`LIVE_INTERVAL`]), and the whole result is streamed at the end.
fn execute_continuation_live(
    continuation: &OrbitContinuation,
    outputs: &Outputs,
    viewer: &ViewerArgs,
) -> Result<ExitCode, Failure> {
    let label = "continue";
    outputs.check(continuation)?;
    check_cost(label, continuation.estimate(), SMALLER)?;
    let recording = super::open_recording(&viewer.sinks(None), label)?;
    let live = &recording.stream;
    let warn = |e: rerun::RecordingStreamError| eprintln!("warning: the live stream failed: {e}");
    let reporter = Reporter::new(label);
    let mut last: Option<std::time::Instant> = None;
    let mut branches = 0;
    let result = continuation.run_observed(
        Control::new(&STOP).with_progress(&reporter),
        &mut |partial| {
            branches += 1;
            if last.is_some_and(|t| t.elapsed() < LIVE_INTERVAL) {
                return;
            }
            let progress = format!("{branches} branch(es) followed");
            results::start_live(live, partial)
                .and_then(|()| results::log_live(live, partial, &progress))
                .unwrap_or_else(warn);
            last = Some(std::time::Instant::now());
        },
    );
    reporter.finish();
    let written = write_outputs(&result, outputs)?;
    results::start_live(live, &result)
        .and_then(|()| results::finish_live(live, &result))
        .unwrap_or_else(warn);
    close_live(recording, label);
    Ok(conclude(&result, &written))
}

/// The files of a shard's part, beside the experiment's CSV: `NAME.shard-K-of-N.{csv,rrd,part}`.
struct PartFiles {
    csv: PathBuf,
    rrd: PathBuf,
    part: PathBuf,
}

impl PartFiles {
    fn new(csv: &Path, shard: Shard) -> Self {
        let stem = csv.with_extension("");
        let named = |ext: &str| {
            let mut name = stem.as_os_str().to_owned();
            name.push(format!(".shard-{}-of-{}.{ext}", shard.index, shard.count));
            PathBuf::from(name)
        };
        Self {
            csv: named("csv"),
            rrd: named("rrd"),
            part: named("part"),
        }
    }

    /// Checks, before any work, that every file of the part can be written.
    fn check(&self, experiment: &dyn Experiment) -> Result<(), Failure> {
        let mut files = vec![self.csv.clone(), self.rrd.clone(), self.part.clone()];
        for companion in experiment.companion_tables() {
            files.push(output::companion_path(&self.csv, companion));
        }
        for path in &files {
            output::check_writable(path).map_err(|e| {
                Failure::refused(format!(
                    "invalid --csv for a shard: {}",
                    super::failure::chain(&e)
                ))
            })?;
        }
        Ok(())
    }
}

/// Runs `pitchroll merge`.
pub fn merge(args: &MergeArgs) -> Result<ExitCode, Failure> {
    let parts = shard::check_parts(&args.parts, args.allow_missing)
        .map_err(|e| Failure::refused(super::failure::chain(&e)))?;
    let experiment = parts
        .spec
        .validate()
        .map_err(|e| Failure::refused(format!("the parts' spec is not valid: {e}")))?;
    let outputs = Outputs::prefixed(&args.out);
    outputs.check(experiment.as_ref())?;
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
    let result = shard::merge(&parts).map_err(|e| Failure::refused(super::failure::chain(&e)))?;
    let written = write_outputs(result.as_ref(), &outputs)?;
    Ok(conclude(result.as_ref(), &written))
}

/// Writes a result's CSV tables, figure and recording; the paths written.
fn write_outputs(
    result: &dyn ExperimentResult,
    outputs: &Outputs,
) -> Result<Vec<PathBuf>, Failure> {
    let mut written = Vec::new();
    let completeness = result.completeness();
    for table in result.tables() {
        let path = outputs.csv_for(table.companion);
        output::write_csv(&path, completeness, table).map_err(|e| Failure::failed(&e))?;
        written.push(path);
    }
    let figure = result.figure().map_err(|e| Failure::failed(&e))?;
    crate::figures::write_png(&figure, &outputs.png).map_err(|e| Failure::failed(&e))?;
    written.push(outputs.png.clone());
    crate::recording::results::write_result(result, &outputs.rrd, None)
        .map_err(|e| Failure::failed(&e))?;
    written.push(outputs.rrd.clone());
    if let (Some(path), Some(document)) = (&outputs.json, result.json()) {
        let text = serde_json::to_string_pretty(&document).map_err(|e| Failure::failed(&e))? + "\n";
        if path.as_os_str() == "-" {
            print!("{text}");
        } else {
            output::write_text(path, &text).map_err(|e| Failure::failed(&e))?;
            written.push(path.clone());
        }
    }
    Ok(written)
}

/// Prints a result's report (the basin's attractors), then [`finish`]es.
fn conclude(result: &dyn ExperimentResult, written: &[PathBuf]) -> ExitCode {
    if let Some(report) = result.report() {
        print!("{report}");
    }
    finish(result.completeness(), written)
}

/// Ends a live experiment's stream: serves on until Ctrl-C if it is served, then closes the
/// viewers, with a warning for each that went away.
fn close_live(recording: crate::recording::Recording, label: &str) {
    super::serve_until_stopped(&recording, label);
    for warning in recording.finish().warnings {
        eprintln!("warning: {warning}");
    }
}

/// Reports the outputs written and how complete they are; the exit code.
fn finish(completeness: Completeness, written: &[PathBuf]) -> ExitCode {
    for path in written {
        println!("wrote {}", path.display());
    }
    if completeness.is_complete() {
        ExitCode::SUCCESS
    } else {
        eprintln!("interrupted: the outputs hold {completeness} and are marked incomplete");
        ExitCode::from(INTERRUPTED)
    }
}

/// The parameter a scan varies, and its values.
#[derive(Debug, Args)]
pub struct RangeArgs {
    /// The parameter to vary.
    #[arg(long, value_enum)]
    param: Param,
    /// First value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    from: f64,
    /// Last value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    to: f64,
    /// Number of values, both ends included (default: 81 for a sweep, 121 for a bifurcation
    /// diagram).
    #[arg(long)]
    points: Option<usize>,
}

impl RangeArgs {
    /// The range, with `points` values unless `--points` says otherwise.
    fn range(&self, points: usize) -> ParamRange {
        ParamRange::new(
            self.param,
            self.from,
            self.to,
            self.points.unwrap_or(points),
        )
    }
}

/// How the runs of an experiment end.
#[derive(Debug, Args)]
pub struct EngineArgs {
    /// Run every point to --t-end, as the paper does. By default a run ends once it has
    /// converged on a periodic orbit (its sections repeat, contracting, with less than 1e-5
    /// left to go), after one more cycle over which its amplitudes are measured.
    #[arg(long)]
    full_length: bool,
}

/// Which part of an experiment this process computes.
#[derive(Debug, Args)]
pub struct ShardArgs {
    /// Compute only shard K of N (K from 0 to N-1: a Slurm array's
    /// $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT), every N-th point, and write it as a
    /// part: NAME.shard-K-of-N.{csv,rrd,part} beside --csv's NAME.csv (no figure). `pitchroll
    /// merge` makes the parts the experiment's outputs.
    #[arg(long)]
    shard: Option<Shard>,
}

/// `pitchroll merge`: parts of sharded experiments merged into the experiment's outputs.
#[derive(Debug, Args)]
pub struct MergeArgs {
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

/// `pitchroll sweep`: frequency-response curves.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    range: RangeArgs,
    /// An initial condition x,xdot,phi,phidot; repeat for several (default: the paper's A and
    /// B). They are labelled A, B, C, … in the outputs.
    #[arg(long, value_parser = parse_ic, allow_hyphen_values = true)]
    ic: Vec<[f64; 4]>,
    /// Start each point from the previous point's final state instead of from its IC, going
    /// up, down, or both ways (traces the hysteresis loop and its jumps).
    #[arg(long, value_enum, default_value = "none")]
    continuation: Continuation,
    /// Also compute the largest Lyapunov exponent of every point.
    #[arg(long)]
    lyapunov: bool,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    shard: ShardArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll atlas`: regimes and amplitudes over a grid of two parameters.
#[derive(Debug, Args)]
pub struct AtlasArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// The horizontal axis, param:from:to:points (e.g. omega2:0.40:0.60:81).
    #[arg(long, allow_hyphen_values = true)]
    x: ParamRange,
    /// The vertical axis, param:from:to:points (e.g. f1:0.0:0.03:61).
    #[arg(long, allow_hyphen_values = true)]
    y: ParamRange,
    /// An initial condition x,xdot,phi,phidot; repeat for several (default: the paper's A and
    /// B). They are labelled A, B, C, … in the outputs.
    #[arg(long, value_parser = parse_ic, allow_hyphen_values = true)]
    ic: Vec<[f64; 4]>,
    /// `rows`: each cell from its left neighbour's final state (a continued sweep per row and
    /// IC); default: every cell from the IC.
    #[arg(long, value_enum, default_value = "none")]
    continuation: AtlasContinuation,
    /// Also compute the largest Lyapunov exponent of every cell.
    #[arg(long)]
    lyapunov: bool,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    shard: ShardArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll integrity`: the erosion of the safe basin against a parameter.
#[derive(Debug, Args)]
pub struct IntegrityArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    range: RangeArgs,
    #[command(flatten)]
    plane: PlaneArgs,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    shard: ShardArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// A basin's plane of initial conditions and its grid (`basin`, `integrity`).
#[derive(Debug, Args)]
pub struct PlaneArgs {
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
    fn basin(&self, base: crate::simulation::RunSpec) -> Result<BasinSpec, Failure> {
        let plane = &self.plane;
        let (u, v) = plane.split_once(',').ok_or_else(|| {
            format!(
                "invalid --plane {plane:?}: expected two of x, xdot, phi, phidot separated by a comma, e.g. x,phi"
            )
        })?;
        let base = crate::simulation::RunSpec {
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

/// How an atlas's cells start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AtlasContinuation {
    /// Every cell from the initial condition.
    None,
    /// Along each row, every cell from its left neighbour's final state.
    Rows,
}

/// `pitchroll basin`: basins of attraction on a plane of initial conditions.
#[derive(Debug, Args)]
pub struct BasinArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    plane: PlaneArgs,
    /// Label a cell as soon as its sections follow, contracting, a periodic attractor that
    /// pilot cells (about 256, spread over the grid, run first) found, and end it there: much
    /// faster at low damping. Labelled cells get the attractor's a1, a2 rather than their own.
    #[arg(long, conflicts_with = "full_length")]
    recurrence: bool,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    shard: ShardArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll continue`: periodic orbits continued through a parameter.
#[derive(Debug, Args)]
pub struct ContinueArgs {
    #[command(flatten)]
    model: ModelArgs,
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
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll bifurcation`: stroboscopic bifurcation diagrams.
#[derive(Debug, Args)]
pub struct BifurcationArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    range: RangeArgs,
    /// The initial condition of every value (default: IC A).
    #[arg(long, value_parser = parse_ic, default_value = "0.2,0.04,0.1,0.02", allow_hyphen_values = true)]
    ic: [f64; 4],
    /// Start each value from the previous value's final state.
    #[arg(long)]
    continuation: bool,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    shard: ShardArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll paper`: the paper's panels, one preset each.
#[derive(Debug, Args)]
pub struct PaperArgs {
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

fn parse_range(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| format!("expected a range a:b, got {text:?}"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{s:?} is not a finite number (in {text:?})"))
    };
    let (a, b) = (number(a)?, number(b)?);
    if a >= b {
        return Err(format!(
            "the range {text:?} must go from a lower to a higher value"
        ));
    }
    Ok((a, b))
}

fn parse_resolution(text: &str) -> Result<(usize, usize), String> {
    let (n, m) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected NxM, e.g. 40x40, got {text:?}"))?;
    let count = |s: &str| {
        s.trim()
            .parse::<usize>()
            .map_err(|_| format!("{s:?} is not a whole number of cells (in {text:?})"))
    };
    Ok((count(n)?, count(m)?))
}

/// Runs `pitchroll sweep`.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode, Failure> {
    let base = args
        .integration
        .spec(args.model.params(), State::from(IC_A));
    let mut spec = SweepSpec::new(base, args.range.range(81));
    spec.ics = NamedIc::labelled(&args.ic);
    spec.continuation = args.continuation;
    spec.diagnostics.lyapunov = args.lyapunov;
    spec.diagnostics.early_stop = !args.engine.full_length;
    let sweep = spec.validate()?;
    execute_divisible(
        "sweep",
        &sweep,
        &Outputs::from_args(&args.output, "sweep"),
        args.shard.shard,
        &args.viewer,
    )
}

/// Runs `pitchroll atlas`.
pub fn atlas(args: &AtlasArgs) -> Result<ExitCode, Failure> {
    let base = args
        .integration
        .spec(args.model.params(), State::from(IC_A));
    let mut spec = AtlasSpec::new(base, args.x, args.y);
    if !args.ic.is_empty() {
        spec.ics = NamedIc::labelled(&args.ic);
    }
    spec.continued_rows = args.continuation == AtlasContinuation::Rows;
    spec.diagnostics.lyapunov = args.lyapunov;
    spec.diagnostics.early_stop = !args.engine.full_length;
    let atlas = spec.validate()?;
    execute_divisible(
        "atlas",
        &atlas,
        &Outputs::from_args(&args.output, "atlas"),
        args.shard.shard,
        &args.viewer,
    )
}

/// Runs `pitchroll integrity`.
pub fn integrity(args: &IntegrityArgs) -> Result<ExitCode, Failure> {
    let base = args.integration.spec_capsizing_at(
        args.model.params(),
        State::from(IC_A),
        crate::experiments::integrity::CAPSIZE_ANGLE.to_degrees(),
    );
    let mut basin = args.plane.basin(base)?;
    basin.diagnostics.early_stop = !args.engine.full_length;
    let mut spec = IntegritySpec::new(basin, args.range.range(21));
    spec.basin.base.capsize_angle = base.capsize_angle;
    let integrity = spec.validate()?;
    execute_divisible(
        "integrity",
        &integrity,
        &Outputs::from_args(&args.output, "integrity"),
        args.shard.shard,
        &args.viewer,
    )
}

/// Runs `pitchroll basin`.
pub fn basin(args: &BasinArgs) -> Result<ExitCode, Failure> {
    let base = args
        .integration
        .spec(args.model.params(), State::from(IC_A));
    let mut spec = args.plane.basin(base)?;
    spec.diagnostics.early_stop = !args.engine.full_length;
    spec.recurrence = args.recurrence;
    let basin = spec.validate()?;
    execute_divisible(
        "basin",
        &basin,
        &Outputs::from_args(&args.output, "basin"),
        args.shard.shard,
        &args.viewer,
    )
}

/// Runs `pitchroll continue`.
pub fn continue_orbits(args: &ContinueArgs) -> Result<ExitCode, Failure> {
    let params = args.model.params();
    let base = args.integration.spec(params, State::zeros());
    let mut spec = OrbitContinuationSpec::new(base, args.param, args.from, args.to);
    if let Some(ic) = args.from_ic {
        spec.start = Start::FromIc {
            state: State::from(ic),
            period: args.period,
        };
    }
    if let Some(points) = args.with_sweep {
        if !(1..=crate::experiments::MAX_POINTS).contains(&points) {
            return Err(Failure::refused(format!(
                "invalid --with-sweep {points}: must be from 1 to {} values",
                crate::experiments::MAX_POINTS
            )));
        }
        let mut sweep = SweepSpec::new(
            args.integration.spec(params, State::from(IC_A)),
            ParamRange::new(args.param, args.from, args.to, points),
        );
        sweep.diagnostics.early_stop = true;
        spec.sweep = Some(sweep);
    }
    let continuation = spec.validate()?;
    let outputs = Outputs {
        json: args.json.clone(),
        ..Outputs::from_args(&args.output, "continue")
    };
    if args.viewer.any() {
        return execute_continuation_live(&continuation, &outputs, &args.viewer);
    }
    execute("continue", &continuation, &outputs)
}

/// Runs `pitchroll bifurcation`.
pub fn bifurcation(args: &BifurcationArgs) -> Result<ExitCode, Failure> {
    let base = args
        .integration
        .spec(args.model.params(), State::from(args.ic));
    let mut spec = BifurcationSpec::new(base, args.range.range(121));
    spec.ic = NamedIc::new("IC", args.ic);
    spec.continuation = args.continuation;
    spec.early_stop = !args.engine.full_length;
    let diagram = spec.validate()?;
    execute_divisible(
        "bifurcation",
        &diagram,
        &Outputs::from_args(&args.output, "bifurcation"),
        args.shard.shard,
        &args.viewer,
    )
}

/// Runs `pitchroll paper`.
pub fn paper(args: &PaperArgs) -> Result<ExitCode, Failure> {
    if args.list {
        for info in paper::list() {
            println!("{:<7} {}", info.id, info.description);
        }
        return Ok(ExitCode::SUCCESS);
    }
    if args.ids.is_empty() {
        return Err(
            "name the presets to run (e.g. `paper fig1a fig3`), `paper all`, or `paper --list`"
                .into(),
        );
    }
    let ids: Vec<&str> = if args.ids.iter().any(|id| id == "all") {
        if args.continuation {
            paper::WITH_CONTINUATION.to_vec()
        } else {
            paper::IDS.to_vec()
        }
    } else {
        args.ids.iter().map(String::as_str).collect()
    };
    let presets = ids
        .iter()
        .map(|id| {
            let options = paper::PresetOptions {
                resolution: args.resolution,
                full_length: args.engine.full_length,
                continuation: args.continuation,
            };
            paper::preset(id, &options)
        })
        .collect::<Result<Vec<_>, _>>()?;
    for preset in &presets {
        Outputs::in_dir(&args.out, &preset.output_name()).check(preset.experiment.as_ref())?;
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
    crate::experiments::Progress::add_planned(&reporter, total.runs);
    // The total is known up front: the presets only report finished runs.
    let progress = Preannounced(&reporter);
    let started = std::time::Instant::now();
    let mut overall = Completeness {
        planned: 0,
        present: 0,
    };
    for preset in &presets {
        reporter.set_label(preset.id);
        let done = preset.run(Control::new(&STOP).with_progress(&progress));
        let outputs = Outputs::in_dir(&args.out, &preset.output_name());
        write_outputs(done.result.as_ref(), &outputs)?;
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
        args.out.display()
    );
    Ok(finish(
        Completeness {
            planned: total.runs as usize,
            present: overall.present,
        },
        &[],
    ))
}
