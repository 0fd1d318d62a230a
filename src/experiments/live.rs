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

use super::shard::Divisible;
use super::{Experiment, ExperimentResult};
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
        let total = self.units();
        let assemble = |units: &mut dyn Iterator<Item = Option<E::Unit>>| {
            let mut padded = units.chain(std::iter::repeat_with(|| None)).take(total);
            self.assemble(&mut padded)
        };
        watch(&assemble(&mut std::iter::empty()), "starting");
        let ctl = ctl.with_blocks(16 * rayon::current_num_threads());
        let planned = self.planned();
        let started = Instant::now();
        let (mut last, mut pause) = (Instant::now(), LIVE_INTERVAL);
        let mut done: Vec<Option<E::Unit>> = Vec::with_capacity(total);
        for unit in self.run_units((0..total).collect(), &ctl) {
            done.push(unit);
            if last.elapsed() >= pause && done.len() < total {
                let showing = Instant::now();
                let partial = assemble(&mut done.iter().cloned());
                let present = partial.completeness().present;
                let elapsed = started.elapsed().as_secs_f64();
                let eta =
                    elapsed * (planned.saturating_sub(present)) as f64 / present.max(1) as f64;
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
        assemble(&mut done.into_iter())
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
    use crate::recording::blueprint::{send_experiment_layout, ExperimentLayout};
    use crate::recording::results::{completeness_status, log_running, log_summary};
    use crate::recording::Record;
    let mut sent: Option<ExperimentLayout> = None;
    let mut show = |result: &E::Result, progress: Option<&str>| {
        let layout = result.layout();
        if sent.as_ref() != Some(&layout) {
            send_experiment_layout(rec, &layout)?;
            sent = Some(layout);
        }
        let title = result.title();
        match progress {
            Some(progress) => log_running(rec, &title, progress)?,
            None => log_summary(rec, &title, &completeness_status(result.completeness()))?,
        }
        result.record(rec)
    };
    let result = experiment.run_watched(ctl, &mut |partial, progress| {
        if let Err(e) = show(partial, Some(progress)) {
            warn(e);
        }
    });
    if let Err(e) = show(&result, None) {
        warn(e);
    }
    result
}
