//! The native part of the `pitchroll` Python package (`pitchroll._pitchroll`): the library's
//! experiments run from Python keyword arguments, with the GIL released, Ctrl-C and progress
//! handled ([`work`]), their results held for Python ([`result`]). The public face — the
//! functions' signatures, defaults and docs, the result classes — is the pure-Python package
//! around it (`python/pitchroll/`).

mod arguments;
mod result;
mod work;

use arguments::{
    AtlasArgs, BasinArgs, BifurcationArgs, Integration, IntegrityArgs, Model, SweepArgs,
};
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
/// `steering.threads`), steered by `steering`; its result for Python. What would not fit in
/// this machine's memory is refused first, as the command line refuses it.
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
    experiment
        .estimate()
        .check_memory(
            kind,
            pitchroll::available_memory(),
            pitchroll::SMALLER_EXPERIMENT,
        )
        .map_err(InvalidInput::new_err)?;
    let result = work::run(py, steering, |ctl| experiment.run(ctl))?;
    let boxed: Box<dyn ExperimentResult> = Box::new(result);
    Ok(NativeResult::new(kind, spec, boxed))
}

/// Defines the native function `$name`, running the experiment its `$args` make as
/// `pitchroll $name` does; see the Python function of the same name.
macro_rules! experiment_function {
    ($name:ident, $args:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyfunction]
        #[pyo3(signature = (args, progress, threads, partial))]
        fn $name(
            py: Python<'_>,
            args: $args,
            progress: Option<Py<PyAny>>,
            threads: Option<usize>,
            partial: bool,
        ) -> PyResult<NativeResult> {
            let experiment = args.spec()?.validate().map_err(arguments::invalid)?;
            let spec = arguments::spec_json(&experiment);
            let steering = Steering {
                progress,
                threads,
                partial,
            };
            run_experiment(py, stringify!($name), spec, experiment, &steering)
        }
    };
}

experiment_function!(
    sweep,
    SweepArgs,
    "Frequency-response curves (`pitchroll sweep`)."
);
experiment_function!(
    basin,
    BasinArgs,
    "Basins of attraction (`pitchroll basin`)."
);
experiment_function!(
    atlas,
    AtlasArgs,
    "A parameter plane's regimes (`pitchroll atlas`)."
);
experiment_function!(
    bifurcation,
    BifurcationArgs,
    "A stroboscopic bifurcation diagram (`pitchroll bifurcation`)."
);
experiment_function!(
    integrity,
    IntegrityArgs,
    "Safe-basin integrity as the forcing grows (`pitchroll integrity`)."
);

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
    m.add_function(wrap_pyfunction!(atlas, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation, m)?)?;
    m.add_function(wrap_pyfunction!(integrity, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    Ok(())
}
