//! Experiments watched while they run: an experiment that is [`Watchable`] shows its result so
//! far now and then as its points finish, and `stream` (with the `recording` feature) sends those results to a recording
//! stream (a viewer) as they come — the layout whenever it changes, the summary with the
//! progress, the data — and at the end the whole result, as its file has it.
//!
//! Every divisible experiment is watchable: its units are run in small blocks (so that the
//! points arrive steadily) and the result so far is assembled from the units done, at most
//! every [`LIVE_INTERVAL`] and never more than a fifth of the time (a large result is slow to
//! assemble). The result does not depend on how it was watched: the files of a watched run are
//! those of a run nobody watched, byte for byte.

use super::shard::{assemble_placed, Divisible, Shard, ShardRun};
use super::{Experiment, ExperimentResult};
use crate::ensemble::CHUNK_RUNS;
use crate::work::{Control, Estimate};
use std::time::{Duration, Instant};

/// How often at most a watched experiment shows its result so far.
pub const LIVE_INTERVAL: Duration = Duration::from_millis(100);

/// An experiment that shows its result so far while it runs.
pub trait Watchable: Experiment {
    /// Runs it as [`Experiment::run`] does, showing `watch` its result so far, with its
    /// progress in words, now and then.
    fn run_watched(&self, ctl: Control, watch: &mut dyn FnMut(&Self::Result, &str))
        -> Self::Result;

    /// What it will cost watched: its estimate, and what watching keeps besides.
    fn watched_estimate(&self) -> Estimate {
        self.estimate()
    }

    /// The title its result will have, before it runs (what a viewer names its stream by).
    fn title(&self) -> String;
}

impl<E: Divisible> Watchable for E {
    fn run_watched(&self, ctl: Control, watch: &mut dyn FnMut(&E::Result, &str)) -> E::Result {
        let all: Vec<usize> = (0..self.units()).collect();
        let units = run_units_watched(self, &all, ctl, watch);
        self.assemble(&mut units.into_iter())
    }

    fn title(&self) -> String {
        self.assemble(&mut std::iter::repeat_with(|| None).take(self.units()))
            .title()
    }

    /// Watched, every unit is kept until the end, and copied for each update.
    fn watched_estimate(&self) -> Estimate {
        let whole = self.estimate();
        Estimate {
            bytes: whole.bytes + 2.0 * (self.units() * std::mem::size_of::<E::Unit>()) as f64,
            ..whole
        }
    }
}

/// Runs the units `indices` (increasing) of `experiment` in small blocks, showing `watch`, now
/// and then, the experiment assembled from the units done so far (every other unit missing)
/// with its progress in words; each unit's outcome, in the order of `indices`.
fn run_units_watched<E: Divisible>(
    experiment: &E,
    indices: &[usize],
    ctl: Control,
    watch: &mut dyn FnMut(&E::Result, &str),
) -> Vec<Option<E::Unit>> {
    let assemble =
        |done: &[Option<E::Unit>]| assemble_placed(experiment, indices, done.iter().cloned());
    watch(&assemble(&[]), "starting");
    // Blocks as small as keep every thread busy: two chunks of runs for each.
    let ctl = ctl.with_blocks(2 * CHUNK_RUNS * rayon::current_num_threads());
    let planned: usize = indices.iter().map(|&u| experiment.unit_points(u)).sum();
    let started = Instant::now();
    let (mut last, mut pause) = (Instant::now(), LIVE_INTERVAL);
    let mut done: Vec<Option<E::Unit>> = Vec::with_capacity(indices.len());
    for unit in experiment.run_units(indices.to_vec(), &ctl) {
        done.push(unit);
        if last.elapsed() >= pause && done.len() < indices.len() {
            let showing = Instant::now();
            let partial = assemble(&done);
            let present = partial.completeness().present;
            let elapsed = started.elapsed().as_secs_f64();
            let eta = elapsed * (planned.saturating_sub(present)) as f64 / present.max(1) as f64;
            let progress = format!(
                "{present} of {planned} points ({:.0} %), {elapsed:.0} s, ETA {eta:.0} s",
                100.0 * present as f64 / planned.max(1) as f64
            );
            watch(&partial, &progress);
            last = Instant::now();
            pause = LIVE_INTERVAL
                .max(5 * showing.elapsed())
                .min(Duration::from_secs(10));
        }
    }
    done
}

/// Runs shard `shard` of `experiment` as [`run_shard`](super::shard::run_shard) does — the same
/// part, byte for byte — showing `watch`, now and then, what the shard has done: the
/// experiment assembled from its units done so far, every other unit missing.
pub fn run_shard_watched<E: Divisible>(
    experiment: &E,
    shard: Shard,
    ctl: Control,
    watch: &mut dyn FnMut(&E::Result, &str),
) -> ShardRun<E::Unit> {
    let indices = shard.units(experiment.units());
    let units = run_units_watched(experiment, &indices, ctl, watch);
    ShardRun::new(experiment, shard, indices, units)
}

/// Runs `experiment` watched, streaming what it shows to `rec`: the layout of its recording
/// (again whenever it changes), its summary with the progress, its data so far; at the end the
/// whole result with its summary, as its file has it. What the stream refuses goes to `warn`
/// (the experiment goes on); the result is returned.
#[cfg(feature = "recording")]
pub fn stream<E: Watchable>(
    experiment: &E,
    rec: &rerun::RecordingStream,
    ctl: Control,
    warn: &mut dyn FnMut(rerun::RecordingStreamError),
) -> E::Result {
    use crate::recording::results::completeness_status;
    let mut view = LiveView::new(rec);
    let result = experiment.run_watched(ctl, &mut |partial, progress| {
        if let Err(e) = view.show(partial, Summary::Running(progress)) {
            warn(e);
        }
    });
    let status = completeness_status(result.completeness());
    if let Err(e) = view.show(&result, Summary::Done(&status)) {
        warn(e);
    }
    result
}

/// Runs shard `shard` of `experiment` watched ([`run_shard_watched`]), streaming what it shows
/// to `rec` as [`stream`] does — its progress named by the shard — and at the end the shard's
/// own result with the summary its part's recording has. What the stream refuses goes to
/// `warn` (the shard goes on); the shard's run is returned, with its own result (for
/// [`PartFiles::write_assembled`](super::PartFiles::write_assembled)).
#[cfg(feature = "recording")]
pub fn stream_shard<E: Divisible>(
    experiment: &E,
    shard: Shard,
    rec: &rerun::RecordingStream,
    ctl: Control,
    warn: &mut dyn FnMut(rerun::RecordingStreamError),
) -> (ShardRun<E::Unit>, E::Result) {
    let mut view = LiveView::new(rec);
    let run = run_shard_watched(experiment, shard, ctl, &mut |partial, progress| {
        let progress = format!("shard {shard}: {progress}");
        if let Err(e) = view.show(partial, Summary::Running(&progress)) {
            warn(e);
        }
    });
    let result = run.result(experiment);
    if let Err(e) = view.show(&result, Summary::Done(&run.header.status())) {
        warn(e);
    }
    (run, result)
}

/// What a shown result's summary says.
#[cfg(feature = "recording")]
enum Summary<'a> {
    /// It is still running: its progress in words.
    Running(&'a str),
    /// It is done: its status (how complete, what it is).
    Done(&'a str),
}

/// A recording stream watching an experiment: it is sent the layout when it changes, the
/// summary and the data of every result shown.
#[cfg(feature = "recording")]
struct LiveView<'a> {
    rec: &'a rerun::RecordingStream,
    sent: Option<crate::recording::blueprint::ExperimentLayout>,
}

#[cfg(feature = "recording")]
impl<'a> LiveView<'a> {
    fn new(rec: &'a rerun::RecordingStream) -> Self {
        Self { rec, sent: None }
    }

    /// Sends `result`'s layout (if it changed), its summary and its data.
    fn show<R: ExperimentResult>(
        &mut self,
        result: &R,
        summary: Summary,
    ) -> Result<(), rerun::RecordingStreamError> {
        use crate::recording::blueprint::send_experiment_layout;
        use crate::recording::results::{log_running, log_summary};
        let layout = result.layout();
        if self.sent.as_ref() != Some(&layout) {
            send_experiment_layout(self.rec, &layout)?;
            self.sent = Some(layout);
        }
        let title = result.title();
        match summary {
            Summary::Running(progress) => log_running(self.rec, &title, progress)?,
            Summary::Done(status) => log_summary(self.rec, &title, status)?,
        }
        result.record(self.rec)
    }
}
