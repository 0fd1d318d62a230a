//! The native part of the `pitchroll` Python package (`pitchroll._pitchroll`): the library's
//! experiments run from Python keyword arguments, with the GIL released, Ctrl-C and progress
//! handled ([`work`]), their results held for Python ([`result`]). The public face — the
//! functions' signatures, defaults and docs, the result classes — is the pure-Python package
//! around it (`python/pitchroll/`).

mod arguments;
mod result;
mod run;
mod work;

use arguments::{
    AtlasArgs, BasinArgs, BifurcationArgs, ContinueArgs, Integration, IntegrityArgs, SeawayArgs,
    SweepArgs, TransientArgs,
};
use pitchroll::experiments::paper::PresetOptions;
use pitchroll::experiments::{AnyExperiment, Experiment, ExperimentResult};
use pitchroll::Preannounced;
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
    spec: Option<String>,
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
            let spec = Some(arguments::spec_json(&experiment));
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
experiment_function!(
    transient,
    TransientArgs,
    "Transients toward the attractors over an ensemble (`pitchroll transient`)."
);
experiment_function!(
    seaway,
    SeawayArgs,
    "The probability of dangerous roll in an irregular sea (`pitchroll seaway`)."
);

/// Periodic orbits continued through a parameter (`pitchroll continue`).
#[pyfunction]
#[pyo3(signature = (args, progress, threads, partial))]
fn continue_orbit(
    py: Python<'_>,
    args: ContinueArgs,
    progress: Option<Py<PyAny>>,
    threads: Option<usize>,
    partial: bool,
) -> PyResult<NativeResult> {
    let experiment = args.spec()?.validate().map_err(arguments::invalid)?;
    let steering = Steering {
        progress,
        threads,
        partial,
    };
    run_experiment(py, "continue", None, experiment, &steering)
}

/// One of the paper's panels (`pitchroll paper ID`), as the command line runs it.
#[pyfunction]
#[pyo3(signature = (id, resolution, full_length, continuation, progress, threads, partial))]
#[allow(clippy::too_many_arguments)]
fn paper(
    py: Python<'_>,
    id: &str,
    resolution: Option<usize>,
    full_length: bool,
    continuation: bool,
    progress: Option<Py<PyAny>>,
    threads: Option<usize>,
    partial: bool,
) -> PyResult<NativeResult> {
    let options = PresetOptions {
        resolution,
        full_length,
        continuation,
    };
    let preset = pitchroll::experiments::paper::preset(id, &options).map_err(arguments::invalid)?;
    let estimate = preset.estimate();
    estimate
        .check_memory(
            preset.id,
            pitchroll::available_memory(),
            "use a smaller resolution",
        )
        .map_err(InvalidInput::new_err)?;
    let steering = Steering {
        progress,
        threads,
        partial,
    };
    let result = work::run(py, &steering, |ctl| {
        // A preset reports its finished runs only: its total is announced here.
        ctl.progress.add_planned(estimate.runs);
        let progress = Preannounced(ctl.progress);
        preset.experiment.run_any(ctl.with_progress(&progress))
    })?;
    Ok(NativeResult::new("paper", None, result))
}

/// `[(id, description)]`: the paper's panels, in the paper's order (`pitchroll paper
/// --list`).
#[pyfunction]
fn presets() -> Vec<(&'static str, String)> {
    pitchroll::experiments::paper::list()
        .into_iter()
        .map(|p| (p.id, p.description))
        .collect()
}

/// `paper`'s arguments, as pickling keeps them.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct PaperArgs {
    id: String,
    resolution: Option<usize>,
    full_length: bool,
    continuation: bool,
}

/// The result of kind `kind` (a function's name, `paper` included) made with `args` that
/// `state` ([`NativeResult::state`]) holds: what unpickling a result calls.
#[pyfunction]
fn restore(kind: &str, args: &Bound<'_, PyAny>, state: &[u8]) -> PyResult<NativeResult> {
    use arguments::invalid;
    // A kind that splits into parts, rebuilt from its arguments: its spec and result.
    macro_rules! divisible {
        ($kind:literal, $args:ty) => {{
            let e = args
                .extract::<$args>()?
                .spec()?
                .validate()
                .map_err(invalid)?;
            ($kind, Some(arguments::spec_json(&e)), e.restore_any(state))
        }};
    }
    let (kind, spec, result): (&'static str, Option<String>, _) = match kind {
        "sweep" => divisible!("sweep", SweepArgs),
        "basin" => divisible!("basin", BasinArgs),
        "atlas" => divisible!("atlas", AtlasArgs),
        "bifurcation" => divisible!("bifurcation", BifurcationArgs),
        "integrity" => divisible!("integrity", IntegrityArgs),
        "transient" => divisible!("transient", TransientArgs),
        "seaway" => divisible!("seaway", SeawayArgs),
        "continue" => {
            let e = args
                .extract::<ContinueArgs>()?
                .spec()?
                .validate()
                .map_err(invalid)?;
            ("continue", None, e.restore_any(state))
        }
        "paper" => {
            let a = args.extract::<PaperArgs>()?;
            let options = PresetOptions {
                resolution: a.resolution,
                full_length: a.full_length,
                continuation: a.continuation,
            };
            let preset = pitchroll::experiments::paper::preset(&a.id, &options).map_err(invalid)?;
            ("paper", None, preset.experiment.restore_any(state))
        }
        other => return Err(invalid(format!("no result of kind {other:?} to restore"))),
    };
    Ok(NativeResult::new(kind, spec, result.map_err(invalid)?))
}

/// The library's defaults of a run's settings (the paper's), its initial conditions and the
/// transient's distances, which the Python functions' defaults must equal (the model's
/// parameters': [`parameters`]).
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    Integration::defaults_into(&d)?;
    d.set_item("ic_a", pitchroll::IC_A)?;
    d.set_item("deltas", pitchroll::experiments::transient::DELTAS)?;
    d.set_item("ic_b", pitchroll::IC_B)?;
    // A sea state's and a seaway study's.
    d.set_item("sea_gamma", pitchroll::sea::spectrum::DEFAULT_GAMMA)?;
    d.set_item("sea_sigma_a", pitchroll::sea::spectrum::DEFAULT_SIGMA_BELOW)?;
    d.set_item("sea_sigma_b", pitchroll::sea::spectrum::DEFAULT_SIGMA_ABOVE)?;
    d.set_item("sea_components", pitchroll::sea::DEFAULT_COMPONENTS)?;
    d.set_item("sea_band", pitchroll::sea::DEFAULT_BAND)?;
    let seaway = pitchroll::experiments::seaway::DEFAULT_THRESHOLD_DEGREES;
    d.set_item("seaway_threshold", seaway)?;
    d.set_item(
        "seaway_self_check",
        pitchroll::experiments::seaway::DEFAULT_SELF_CHECK,
    )?;
    d.set_item(
        "seaway_levels",
        pitchroll::experiments::seaway::DEFAULT_LEVELS_DEGREES,
    )?;
    d.set_item(
        "seaway_confidence",
        pitchroll::experiments::seaway::DEFAULT_CONFIDENCE,
    )?;
    Ok(d)
}

/// The model's parameters as its table in the library gives them (`pitchroll::Param`), in
/// order: name, symbol, meaning, description, domain and default of each. The Python
/// functions' model keywords and their defaults are made from it.
#[pyfunction]
fn parameters(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    pitchroll::Param::ALL
        .into_iter()
        .map(|param| {
            let d = PyDict::new(py);
            d.set_item("name", param.name())?;
            d.set_item("symbol", param.symbol())?;
            d.set_item("meaning", param.meaning())?;
            d.set_item("description", param.description())?;
            d.set_item("domain", param.domain().describe())?;
            d.set_item("default", param.default_value())?;
            Ok(d)
        })
        .collect()
}

/// The native module.
#[pymodule]
fn _pitchroll(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InvalidInput", m.py().get_type::<InvalidInput>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<NativeResult>()?;
    m.add_class::<run::NativeRun>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(basin, m)?)?;
    m.add_function(wrap_pyfunction!(atlas, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation, m)?)?;
    m.add_function(wrap_pyfunction!(integrity, m)?)?;
    m.add_function(wrap_pyfunction!(transient, m)?)?;
    m.add_function(wrap_pyfunction!(seaway, m)?)?;
    m.add_function(wrap_pyfunction!(continue_orbit, m)?)?;
    m.add_function(wrap_pyfunction!(paper, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(restore, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    Ok(())
}
