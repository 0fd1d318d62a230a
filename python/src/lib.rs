//! The native part of the `pitchroll` Python package (`pitchroll._pitchroll`): the library's
//! experiments run from Python keyword arguments, with the GIL released, Ctrl-C and progress
//! handled ([`work`]), their results held for Python ([`result`]). The public face — the
//! functions' signatures, defaults and docs, the result classes — is the pure-Python package
//! around it (`python/pitchroll/`).

mod arguments;
mod result;
mod work;

use arguments::{BasinArgs, Integration, Model, SweepArgs};
use pitchroll::experiments::{Experiment, ExperimentResult};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use result::NativeResult;
use work::Steering;

pyo3::create_exception!(
    _pitchroll,
    InvalidInput,
    pyo3::exceptions::PyValueError,
    "An argument pitchroll cannot take: which one, its value, and what is allowed. Raised \
     before any work."
);

/// Runs `experiment` as the command line runs it (on the engine, every core unless
/// `steering.threads`), steered by `steering`; its result for Python.
fn run_experiment<E>(
    py: Python<'_>,
    kind: &'static str,
    spec: String,
    experiment: E,
    steering: &Steering,
) -> PyResult<NativeResult>
where
    E: Experiment + Send + Sync,
{
    let result = work::run(py, steering, |ctl| experiment.run(ctl))?;
    let boxed: Box<dyn ExperimentResult> = Box::new(result);
    Ok(NativeResult::new(kind, spec, boxed))
}

/// How a call is steered, from the native functions' last three arguments.
fn steering(progress: Option<Py<PyAny>>, threads: Option<usize>, partial: bool) -> Steering {
    Steering {
        progress,
        threads,
        partial,
    }
}

/// Frequency-response curves (`pitchroll sweep`); see `pitchroll.sweep`.
#[pyfunction]
#[pyo3(signature = (args, progress, threads, partial))]
fn sweep(
    py: Python<'_>,
    args: SweepArgs,
    progress: Option<Py<PyAny>>,
    threads: Option<usize>,
    partial: bool,
) -> PyResult<NativeResult> {
    let spec = args.spec()?;
    let experiment = spec.validate().map_err(arguments::invalid)?;
    let json = arguments::spec_json(&experiment);
    run_experiment(
        py,
        "sweep",
        json,
        experiment,
        &steering(progress, threads, partial),
    )
}

/// Basins of attraction (`pitchroll basin`); see `pitchroll.basin`.
#[pyfunction]
#[pyo3(signature = (args, progress, threads, partial))]
fn basin(
    py: Python<'_>,
    args: BasinArgs,
    progress: Option<Py<PyAny>>,
    threads: Option<usize>,
    partial: bool,
) -> PyResult<NativeResult> {
    let spec = args.spec()?;
    let experiment = spec.validate().map_err(arguments::invalid)?;
    let json = arguments::spec_json(&experiment);
    run_experiment(
        py,
        "basin",
        json,
        experiment,
        &steering(progress, threads, partial),
    )
}

/// The library's defaults of the model's parameters and of a run's settings (the paper's),
/// which the Python functions' defaults must equal.
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    Model::defaults_into(&d)?;
    Integration::defaults_into(&d)?;
    d.set_item("ic_a", pitchroll::IC_A)?;
    d.set_item("ic_b", pitchroll::IC_B)?;
    Ok(d)
}

/// The native module.
#[pymodule]
fn _pitchroll(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InvalidInput", m.py().get_type::<InvalidInput>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<NativeResult>()?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(basin, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    Ok(())
}
