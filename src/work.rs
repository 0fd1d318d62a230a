//! The vocabulary of work that every layer shares, from the ensemble engine up to the command
//! line: how work is steered from outside ([`Control`]: a stop flag, a [`Progress`] sink, the
//! size of its blocks), what it will cost ([`Estimate`]), how much of it was done
//! ([`Completeness`]), and what it produces for files ([`Table`], numbers as written).
//!
//! It depends on nothing else of the crate, so that the engine, the output writer and the model
//! can speak of work without knowing who gives it.

use std::borrow::Cow;
use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Receives progress: how many points a piece of work plans, and each point that finishes.
///
/// Implemented for [`NoProgress`] and [`FnProgress`] (a callback with `(done, planned)`); the
/// command line implements it with a progress bar. Calls come from rayon's worker threads.
pub trait Progress: Sync {
    /// `n` more points are planned.
    fn add_planned(&self, _n: u64) {}
    /// One planned point has finished (or was skipped because of a stop).
    fn point_done(&self) {}
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// Progress as a callback `f(done, planned)`, called after every finished point.
pub struct FnProgress<F: Fn(u64, u64) + Sync> {
    f: F,
    planned: AtomicU64,
    done: AtomicU64,
}

impl<F: Fn(u64, u64) + Sync> FnProgress<F> {
    /// Wraps the callback.
    pub fn new(f: F) -> Self {
        Self {
            f,
            planned: AtomicU64::new(0),
            done: AtomicU64::new(0),
        }
    }
}

impl<F: Fn(u64, u64) + Sync> Progress for FnProgress<F> {
    fn add_planned(&self, n: u64) {
        self.planned.fetch_add(n, Ordering::Relaxed);
    }
    fn point_done(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        (self.f)(done, self.planned.load(Ordering::Relaxed));
    }
}

/// Forwards finished points but not planned counts: for work whose total was announced up
/// front (a preset of several sweeps, `paper all`).
pub struct Preannounced<'a>(pub &'a dyn Progress);

impl Progress for Preannounced<'_> {
    fn point_done(&self) {
        self.0.point_done();
    }
}

/// Runs diagnosed between two reductions of their diagnoses to an experiment's points (cells,
/// rows), unless [`Control::with_blocks`] says otherwise: the memory in flight is a block's.
pub const BLOCK_RUNS: usize = 4096;

/// How work is steered from outside: an optional stop flag, a progress sink, and the size of
/// the blocks in which its runs are diagnosed.
#[derive(Clone, Copy)]
pub struct Control<'a> {
    /// Once set (Ctrl-C), no new point starts and running points are cut short.
    pub stop: Option<&'a AtomicBool>,
    /// Where progress goes.
    pub progress: &'a dyn Progress,
    /// Runs per block (default [`BLOCK_RUNS`]). An experiment's units are computed block by
    /// block: smaller blocks show a live experiment filling in more often, at some cost in
    /// throughput (a block waits for its slowest run). The results do not depend on it.
    pub block: usize,
}

impl Default for Control<'_> {
    /// No stop flag, no progress, blocks of [`BLOCK_RUNS`].
    fn default() -> Self {
        Self {
            stop: None,
            progress: &NoProgress,
            block: BLOCK_RUNS,
        }
    }
}

impl<'a> Control<'a> {
    /// A control with this stop flag and no progress output.
    pub fn new(stop: &'a AtomicBool) -> Self {
        Self {
            stop: Some(stop),
            ..Self::default()
        }
    }

    /// The same control reporting to `progress`.
    pub fn with_progress(self, progress: &'a dyn Progress) -> Self {
        Self { progress, ..self }
    }

    /// The same control with blocks of `block` runs (at least one).
    pub fn with_blocks(self, block: usize) -> Self {
        Self {
            block: block.max(1),
            ..self
        }
    }

    /// `true` once a stop was asked for.
    pub fn stopped(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }
}

/// How much of a plan is in a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Completeness {
    /// Points (runs) planned.
    pub planned: usize,
    /// Points whose run finished and are in the result.
    pub present: usize,
}

impl Completeness {
    /// Nothing planned, nothing present: the sum's start.
    pub const NONE: Completeness = Completeness {
        planned: 0,
        present: 0,
    };

    /// `true` when every planned point is present.
    pub fn is_complete(&self) -> bool {
        self.present == self.planned
    }
}

impl std::ops::Add for Completeness {
    type Output = Completeness;
    fn add(self, other: Completeness) -> Completeness {
        Completeness {
            planned: self.planned + other.planned,
            present: self.present + other.present,
        }
    }
}

impl std::iter::Sum for Completeness {
    fn sum<I: Iterator<Item = Completeness>>(iter: I) -> Completeness {
        iter.fold(Completeness::NONE, |a, b| a + b)
    }
}

impl fmt::Display for Completeness {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_complete() {
            write!(f, "complete: {} points", self.planned)
        } else {
            write!(f, "incomplete: {} of {} points", self.present, self.planned)
        }
    }
}

/// What a piece of work will cost, estimated before any of it is done.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Runs planned.
    pub runs: u64,
    /// Steps (RK4 steps, or a DOP853 run's output steps), at most (runs cut short by a capsize take fewer; basin cells that have not
    /// settled take up to their extensions).
    pub steps: f64,
    /// Peak memory of the result and the work in flight, in bytes.
    pub bytes: f64,
}

impl Estimate {
    /// No work.
    pub const NONE: Estimate = Estimate {
        runs: 0,
        steps: 0.0,
        bytes: 0.0,
    };

    /// Refuses work that would not fit in `available` bytes of memory — more than 80 % of
    /// them, the rest left to the system and to writing the outputs — before any of it is
    /// done, wherever it is started from: the refusal in words, naming `label`, the estimate
    /// and `advice` (what to ask for instead).
    pub fn check_memory(&self, label: &str, available: f64, advice: &str) -> Result<(), String> {
        if self.bytes <= 0.8 * available {
            return Ok(());
        }
        Err(format!(
            "{label} would need {self}, but this machine has {} of memory available: {advice}",
            human_bytes(available)
        ))
    }
}

/// The advice of a refusal for memory ([`Estimate::check_memory`]) when the experiment itself
/// is what is too large.
pub const SMALLER_EXPERIMENT: &str = "use fewer points, cells or a shorter run";

/// The memory this machine has available, in bytes (what [`Estimate::check_memory`] is given).
#[cfg(feature = "memory")]
pub fn available_memory() -> f64 {
    use sysinfo::{MemoryRefreshKind, RefreshKind, System};
    let system = System::new_with_specifics(
        RefreshKind::nothing().with_memory(MemoryRefreshKind::everything()),
    );
    system.available_memory() as f64
}

impl std::ops::Add for Estimate {
    type Output = Estimate;
    fn add(self, other: Estimate) -> Estimate {
        Estimate {
            runs: self.runs + other.runs,
            steps: self.steps + other.steps,
            bytes: self.bytes + other.bytes,
        }
    }
}

impl std::iter::Sum for Estimate {
    fn sum<I: Iterator<Item = Estimate>>(iter: I) -> Estimate {
        iter.fold(Estimate::NONE, |a, b| a + b)
    }
}

impl fmt::Display for Estimate {
    /// `162 runs, 4.9e7 steps, about 2.1 MB of memory`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} runs, {:.2e} steps, about {} of memory",
            self.runs,
            self.steps,
            human_bytes(self.bytes)
        )
    }
}

/// An error and its causes on one line, `error: cause: its cause: …` (a cause its wrapper
/// already quotes is not repeated): what a refusal or a failure says to the user.
pub fn error_chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let line = cause.to_string();
        if !text.ends_with(&line) {
            text.push_str(": ");
            text.push_str(&line);
        }
        source = cause.source();
    }
    text
}

/// `2.1 MB`, `3.4 GB`.
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 5] = ["B", "kB", "MB", "GB", "TB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1000.0 && unit < UNITS.len() - 1 {
        value /= 1000.0;
        unit += 1;
    }
    format!("{value:.1} {}", UNITS[unit])
}

/// A table of a result, written as CSV.
pub struct Table<'a> {
    /// `None` for the result's main table; `Some(name)` for a companion written beside it as
    /// `<main stem>.<name>.csv` (a basin's `attractors`).
    pub companion: Option<&'static str>,
    /// The column names.
    pub header: Vec<Cow<'static, str>>,
    /// The rows, each as many fields as the header, produced as they are written.
    pub rows: Box<dyn Iterator<Item = Vec<String>> + 'a>,
}

/// Column names for a [`Table`]'s header.
pub fn columns(names: &[&'static str]) -> Vec<Cow<'static, str>> {
    names.iter().map(|&n| Cow::Borrowed(n)).collect()
}

/// A number as the outputs write it: Rust's shortest round-trip form, in exponent notation
/// for very small or large magnitudes (so that 1.2e-6 is not written as 0.0000012).
pub fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// An optional value as the outputs write it: empty when absent.
pub fn optional<T: ToString>(v: Option<T>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_compactly() {
        for v in [
            0.0,
            0.45,
            -0.2785,
            1.2082203589828588e-6,
            3000.0,
            1e-300,
            -7.5e20,
        ] {
            let s = number(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(number(0.45), "0.45");
        assert_eq!(number(1.5e-6), "1.5e-6");
    }
}
