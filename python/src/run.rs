//! `pitchroll.run`: one run streamed as `pitchroll run` streams it — to an `.rrd` file, to a
//! viewer (`live=`), or to neither — with every logged sample kept for Python, handed over as
//! arrays that view the memory the run filled.

use crate::arguments::{invalid, Integration, Model, ShipArg};
use crate::work::{self, Steering};
use crate::InvalidInput;
use numpy::ndarray::ArrayView1;
use numpy::{IntoPyArray, PyArray1};
use pitchroll::analysis::Spectra;
use pitchroll::recording::{
    BlockObserver, KeptRun, Recording, RecordingError, RunSummary, SampleBlock, SceneScale, Sinks,
    StreamSpec, StreamedRun,
};
use pitchroll::{DiagnosticsOptions, Progress, Ramp, ShipSpec, State, STATE_NAMES};
use pyo3::exceptions::{PyOSError, PyRuntimeWarning};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;
use std::sync::Mutex;

/// `pitchroll.run`'s arguments, as `pitchroll run`'s flags.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct RunArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    ic: [f64; 4],
    /// `(param, from, to)`.
    ramp: Option<(String, f64, f64)>,
    log_every: u64,
    realtime: Option<f64>,
    lyapunov: bool,
    lyapunov_spectrum: bool,
    pitch_scale: f64,
    trail: f64,
}

impl RunArgs {
    /// The streamed run, as `pitchroll run` makes it from the same flags.
    fn streamed(&self) -> PyResult<StreamedRun> {
        let ramp = match &self.ramp {
            None => None,
            Some((param, from, to)) => Some(Ramp {
                param: param.parse().map_err(invalid)?,
                from: *from,
                to: *to,
            }),
        };
        let (params, ship, capsize_degrees) = self.model.with_ship(self.ship.as_ref())?;
        StreamSpec {
            run: self.integration.spec_by_method_capsizing_at(
                params,
                State::from(self.ic),
                capsize_degrees,
            )?,
            ramp,
            ship: ship.map(ShipSpec::interned),
            sea: None,
            diagnostics: DiagnosticsOptions {
                lyapunov: self.lyapunov || self.lyapunov_spectrum,
                lyapunov_spectrum: self.lyapunov_spectrum,
                spectrum: true,
                ..DiagnosticsOptions::default()
            },
            log_every: self.log_every,
            realtime: self.realtime,
            scene: SceneScale {
                pitch_deg_per_unit_x: self.pitch_scale,
            },
            trail: self.trail,
        }
        .validate()
        .map_err(invalid)
    }
}

/// Keeps every block for Python and counts the run's progress in whole units of model time,
/// `planned` in all: a run that ends early (a capsize) is done, an interrupted one is not.
struct Keeper<'a> {
    kept: KeptRun,
    progress: &'a dyn Progress,
    planned: u64,
    reported: u64,
}

impl Keeper<'_> {
    /// Reports the progress up to `now` time units.
    fn advance(&mut self, now: u64) {
        let now = now.min(self.planned);
        for _ in self.reported..now {
            self.progress.point_done();
        }
        self.reported = self.reported.max(now);
    }
}

impl BlockObserver for Keeper<'_> {
    fn on_block(&mut self, block: &SampleBlock) {
        self.kept.on_block(block);
        if let Some(&t) = block.times.last() {
            self.advance(t.max(0.0).floor() as u64);
        }
    }

    fn on_end(&mut self, summary: &RunSummary, spectra: Option<&Spectra>) {
        self.kept.on_end(summary, spectra);
        if !summary.ending.is_interrupted() {
            self.advance(self.planned);
        }
    }
}

/// A recording's failure as Python's: an unusable file is an `OSError` naming it, a viewer
/// that cannot be reached an [`InvalidInput`].
fn recording_error(e: RecordingError) -> PyErr {
    match e {
        RecordingError::Unwritable { .. }
        | RecordingError::Header { .. }
        | RecordingError::Incomplete { .. } => PyOSError::new_err(pitchroll::error_chain(&e)),
        e => InvalidInput::new_err(pitchroll::error_chain(&e)),
    }
}

/// Integrates one run as `pitchroll run` does, keeping every logged sample; with `rrd` it
/// records it there, with `live` it streams it to the viewer at that URL.
#[pyfunction]
#[pyo3(signature = (args, rrd, live, progress, partial))]
pub fn run(
    py: Python<'_>,
    args: RunArgs,
    rrd: Option<PathBuf>,
    live: Option<String>,
    progress: Option<Py<PyAny>>,
    partial: bool,
) -> PyResult<NativeRun> {
    let streamed = args.streamed()?;
    KeptRun::estimate(&streamed)
        .check_memory(
            "keeping this run's samples",
            pitchroll::available_memory(),
            "log fewer samples (log_every) or run shorter",
        )
        .map_err(InvalidInput::new_err)?;
    let sinks = Sinks {
        rrd,
        connect: live,
        ..Sinks::default()
    };
    let recording = (!sinks.is_empty())
        .then(|| py.detach(|| Recording::open(&sinks, &streamed.recording_name())))
        .transpose()
        .map_err(recording_error)?;
    let warnings = Mutex::new(Vec::new());
    let steering = Steering {
        progress,
        threads: None,
        partial,
    };
    let planned = (streamed.spec().run.t_end.ceil() as u64).max(1);
    let recorded = work::run(py, &steering, |ctl| {
        ctl.progress.add_planned(planned);
        let mut keeper = Keeper {
            kept: KeptRun::default(),
            progress: ctl.progress,
            planned,
            reported: 0,
        };
        let summary = streamed.record(recording.as_ref(), &mut keeper, ctl.stop, &|w| {
            warnings.lock().unwrap_or_else(|p| p.into_inner()).push(w)
        });
        summary.map(|summary| (summary, keeper.kept))
    });
    let (mut summary, kept) = match recorded {
        Ok(Ok(recorded)) => recorded,
        Ok(Err(e)) => {
            if let Some(recording) = recording {
                py.detach(|| recording.discard());
            }
            return Err(PyOSError::new_err(pitchroll::error_chain(&e)));
        }
        Err(raised) => {
            if let Some(recording) = recording {
                py.detach(|| recording.discard());
            }
            return Err(raised);
        }
    };
    if let Some(recording) = recording {
        let finished = py.detach(|| recording.finish());
        summary.viewers = finished.viewers;
        warnings
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .extend(finished.warnings);
        finished.file.map_err(recording_error)?;
    }
    for warning in warnings.into_inner().unwrap_or_else(|p| p.into_inner()) {
        let message =
            std::ffi::CString::new(warning.replace('\0', " ")).expect("no NUL byte is left in it");
        PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), &message, 1)?;
    }
    let summary = serde_json::to_string(&summary).map_err(|e| invalid(e.to_string()))?;
    Ok(NativeRun {
        streamed,
        kept,
        summary,
    })
}

/// A run's kept samples, summary and spectra, held for Python (the pure-Python `RunResult`
/// wraps it).
#[pyclass(module = "pitchroll._pitchroll", name = "NativeRun", frozen)]
pub struct NativeRun {
    streamed: StreamedRun,
    kept: KeptRun,
    /// The summary `--json` writes, as JSON.
    summary: String,
}

/// An array viewing `values`, which `owner` keeps alive and never changes (it is frozen).
fn view<'py, T: numpy::Element>(
    values: &[T],
    owner: &Bound<'py, NativeRun>,
) -> Bound<'py, PyArray1<T>> {
    let array = ArrayView1::from(values);
    // SAFETY: the array's base is `owner`, a frozen object whose vectors are never changed
    // or moved while it lives; the pure-Python wrapper marks the array read-only.
    unsafe { PyArray1::borrow_from_array(&array, owner.clone().into_any()) }
}

#[pymethods]
impl NativeRun {
    /// The summary `--json` writes, as JSON text.
    #[getter]
    fn summary(&self) -> &str {
        &self.summary
    }

    /// `{column: array}` of the logged samples: `step`, `t`, `x`, `xdot`, `phi`, `phidot`,
    /// each viewing the memory the run filled (no copy).
    fn samples<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let kept = &slf.get().kept;
        let d = PyDict::new(slf.py());
        d.set_item("step", view(&kept.step, slf))?;
        d.set_item("t", view(&kept.t, slf))?;
        for (name, column) in STATE_NAMES
            .iter()
            .zip([&kept.x, &kept.xdot, &kept.phi, &kept.phidot])
        {
            d.set_item(name, view(column, slf))?;
        }
        Ok(d)
    }

    /// `{column: array}` of the stroboscopic sections: `k`, `t`, `x`, `xdot`, `phi`,
    /// `phidot`.
    fn sections<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sections = &self.kept.sections;
        let d = PyDict::new(py);
        let k: Vec<u64> = sections.iter().map(|s| s.k).collect();
        d.set_item("k", k.into_pyarray(py))?;
        let t: Vec<f64> = sections.iter().map(|s| s.t).collect();
        d.set_item("t", t.into_pyarray(py))?;
        for (i, name) in STATE_NAMES.iter().enumerate() {
            let column: Vec<f64> = sections.iter().map(|s| s.state[i]).collect();
            d.set_item(name, column.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// `(omega, x, phi)`: the amplitude spectra of x and φ over the steady window.
    fn spectra<'py>(&self, py: Python<'py>) -> Option<[Bound<'py, PyArray1<f64>>; 3]> {
        self.kept.spectra.as_ref().map(|s| {
            [
                s.omega.clone().into_pyarray(py),
                s.x.clone().into_pyarray(py),
                s.phi.clone().into_pyarray(py),
            ]
        })
    }

    /// Writes the files named — the CSV and its sections beside it, the recording, the
    /// summary — as `pitchroll run --csv … --rrd … --json …` writes them; every file is checked
    /// before any is written, each written whole under its name or not at all. The paths
    /// written.
    #[pyo3(signature = (*, csv=None, rrd=None, json=None))]
    fn write(
        &self,
        py: Python<'_>,
        csv: Option<PathBuf>,
        rrd: Option<PathBuf>,
        json: Option<PathBuf>,
    ) -> PyResult<Vec<PathBuf>> {
        let mut files: Vec<PathBuf> = Vec::new();
        if let Some(csv) = &csv {
            files.push(csv.clone());
            files.push(pitchroll::companion_path(
                csv,
                pitchroll::recording::SECTIONS_TABLE,
            ));
        }
        files.extend(rrd.clone());
        files.extend(json.clone());
        for (i, path) in files.iter().enumerate() {
            if files[..i].contains(path) {
                return Err(InvalidInput::new_err(format!(
                    "two outputs name the same file {}",
                    path.display()
                )));
            }
            pitchroll::check_writable(path)
                .map_err(|e| PyOSError::new_err(pitchroll::error_chain(&e)))?;
        }
        py.detach(|| {
            let mut written = Vec::new();
            if let Some(csv) = &csv {
                let tables = self
                    .kept
                    .write_csv(csv)
                    .map_err(|e| PyOSError::new_err(pitchroll::error_chain(&e)))?;
                written.extend(tables);
            }
            if let Some(rrd) = rrd {
                let sinks = Sinks {
                    rrd: Some(rrd.clone()),
                    ..Sinks::default()
                };
                let recording = Recording::open(&sinks, &self.streamed.recording_name())
                    .map_err(recording_error)?;
                if let Err(e) = self.streamed.replay(&self.kept, &recording) {
                    recording.discard();
                    return Err(PyOSError::new_err(pitchroll::error_chain(&e)));
                }
                recording.finish().file.map_err(recording_error)?;
                written.push(rrd);
            }
            if let Some(json) = json {
                let value: serde_json::Value =
                    serde_json::from_str(&self.summary).map_err(|e| invalid(e.to_string()))?;
                let text =
                    serde_json::to_string_pretty(&value).map_err(|e| invalid(e.to_string()))?;
                pitchroll::write_text(&json, &format!("{text}\n"))
                    .map_err(|e| PyOSError::new_err(pitchroll::error_chain(&e)))?;
                written.push(json);
            }
            Ok(written)
        })
    }

    /// What pickling keeps of the run besides its arguments: everything kept, as bytes.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut bytes = Vec::new();
        ciborium::into_writer(&(&self.kept, &self.summary), &mut bytes)
            .map_err(|e| invalid(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The run of `args` as [`NativeRun::state`] kept it.
    #[staticmethod]
    fn restore(args: RunArgs, state: &[u8]) -> PyResult<Self> {
        let (kept, summary): (KeptRun, String) = ciborium::from_reader(state)
            .map_err(|e| invalid(format!("not a pickled pitchroll run ({e})")))?;
        Ok(Self {
            streamed: args.streamed()?,
            kept,
            summary,
        })
    }

    fn __len__(&self) -> usize {
        self.kept.len()
    }
}
