//! Long calls as Python users expect them: the library's work runs on its own thread with the
//! GIL released, while the calling thread wakes every [`POLL`] to run Python's signal handlers
//! (Ctrl-C: the work is asked to stop, and keeps what it finished) and to hand the progress to
//! the Python callback. Python is called from the calling thread only, never from the library's
//! worker threads.

use pitchroll::{Control, Progress};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// How often the calling thread looks for a signal and reports progress.
const POLL: Duration = Duration::from_millis(50);

/// How a call runs: its progress callback `(done, planned)`, the threads it may use (`None`:
/// rayon's global pool, one per core), and whether an interrupted call returns what it did.
pub struct Steering {
    /// Called with `(done, planned)` from the calling thread whenever they changed.
    pub progress: Option<Py<PyAny>>,
    /// The worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// With a Ctrl-C, return the work done (marked incomplete) instead of raising
    /// `KeyboardInterrupt`.
    pub partial: bool,
}

/// Progress counted for the calling thread to read.
#[derive(Default)]
struct Counter {
    planned: AtomicU64,
    done: AtomicU64,
}

impl Progress for Counter {
    fn add_planned(&self, n: u64) {
        self.planned.fetch_add(n, Ordering::Relaxed);
    }
    fn point_done(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
}

impl Counter {
    fn read(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::Relaxed),
            self.planned.load(Ordering::Relaxed),
        )
    }
}

/// Runs `work` with the GIL released, steered by `steering` (see the module documentation);
/// its value. A Ctrl-C raises `KeyboardInterrupt` once the work has stopped (within a poll
/// and the work's own reaction time), unless `steering.partial`; an exception from the
/// progress callback stops the work and is raised.
pub fn run<T: Send>(
    py: Python<'_>,
    steering: &Steering,
    work: impl FnOnce(Control) -> T + Send,
) -> PyResult<T> {
    let pool = match steering.threads {
        None => None,
        Some(0) => return Err(PyValueError::new_err("threads must be at least 1, not 0")),
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| PyRuntimeError::new_err(format!("no thread pool of {n}: {e}")))?,
        ),
    };
    let stop = AtomicBool::new(false);
    let counter = Counter::default();
    let mut raised: Option<PyErr> = None;
    let value = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let ctl = Control::new(&stop).with_progress(&counter);
            match &pool {
                Some(pool) => pool.install(|| work(ctl)),
                None => work(ctl),
            }
        });
        let mut reported = None;
        loop {
            py.detach(|| {
                let deadline = std::time::Instant::now() + POLL;
                while !worker.is_finished() && std::time::Instant::now() < deadline {
                    std::thread::sleep(Duration::from_millis(2));
                }
            });
            let finished = worker.is_finished();
            if raised.is_none() {
                if let Err(e) = report(py, steering, &counter, &mut reported, finished) {
                    raised = Some(e);
                } else if let Err(e) = py.check_signals() {
                    raised = Some(e);
                }
                if raised.is_some() {
                    stop.store(true, Ordering::SeqCst);
                }
            }
            if finished {
                break;
            }
        }
        worker.join()
    });
    let value = value.map_err(|panic| {
        let why = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".to_owned());
        PyRuntimeError::new_err(format!("pitchroll failed inside (a bug): {why}"))
    })?;
    match raised {
        Some(e)
            if !(steering.partial
                && e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py)) =>
        {
            Err(e)
        }
        _ => Ok(value),
    }
}

/// Hands `(done, planned)` to the progress callback if they changed since `reported` (and,
/// once `finished`, in any case a last time).
fn report(
    py: Python<'_>,
    steering: &Steering,
    counter: &Counter,
    reported: &mut Option<(u64, u64)>,
    finished: bool,
) -> PyResult<()> {
    let Some(callback) = &steering.progress else {
        return Ok(());
    };
    let now = counter.read();
    if *reported != Some(now) || (finished && reported.is_none()) {
        callback.call1(py, now)?;
        *reported = Some(now);
    }
    Ok(())
}
