//! The Python functions' keyword arguments, as the pure-Python layer hands them over (one dict
//! a call, the model's parameters and the run's settings in dicts of their own), made into the library's specifications exactly as the command line makes them from
//! its flags. A value of the wrong type is a `TypeError` naming the argument; a value of the
//! right type that the library refuses is an [`InvalidInput`] with the library's message.

use crate::InvalidInput;
use pitchroll::experiments::atlas::AtlasSpec;
use pitchroll::experiments::basin::{Axis, BasinSpec};
use pitchroll::experiments::bifurcation::BifurcationSpec;
use pitchroll::experiments::integrity::{IntegritySpec, CAPSIZE_ANGLE};
use pitchroll::experiments::orbits::{OrbitContinuationSpec, Start};
use pitchroll::experiments::seaway::SeawaySpec;
use pitchroll::experiments::shard::Divisible;
use pitchroll::experiments::sweep::{SweepSpec, Tracking};
use pitchroll::experiments::transient::{Ensemble, TransientSpec};
use pitchroll::experiments::{NamedIc, ParamRange};
use pitchroll::{Method, Param, Params, RunSpec, ShipDescription, ShipSpec, State, IC_A};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The library's refusal of a value, as Python's.
pub fn invalid(e: impl std::fmt::Display) -> PyErr {
    InvalidInput::new_err(e.to_string())
}

/// An experiment's specification as JSON, as its parts name it.
pub fn spec_json<E: Divisible>(experiment: &E) -> String {
    experiment.specification().json()
}

/// The model's parameters, one item a parameter of the library's table ([`Param::ALL`]),
/// by its name.
pub struct Model(Params);

impl<'a, 'py> FromPyObject<'a, 'py> for Model {
    type Error = PyErr;

    fn extract(model: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let mut params = Params::default();
        for param in Param::ALL {
            let value = model
                .get_item(param.name())?
                .extract::<f64>()
                .map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(format!(
                        "{} must be a real number",
                        param.name()
                    ))
                })?;
            params.set(param, value);
        }
        Ok(Self(params))
    }
}

impl Model {
    /// The model with `ship=` ([`ShipArg`]): the parameters (`c2` the ship's `[damping]
    /// linear` when it gives one), the ship, and the capsize angle's default in degrees (the
    /// curve's angle of vanishing stability). Refused: a `c2` other than the default beside a
    /// ship that sets it.
    pub(crate) fn with_ship(
        &self,
        ship: Option<&ShipArg>,
    ) -> PyResult<(Params, Option<ShipSpec>, f64)> {
        let Some(ship) = ship else {
            return Ok((self.0, None, 90.0));
        };
        let description = ship.description()?;
        let c2_given = self.0.c2 != Param::C2.default_value();
        let params = description.params(self.0, c2_given).map_err(invalid)?;
        let degrees = description.ship.capsize_angle().to_degrees();
        Ok((params, Some(description.ship), degrees))
    }
}

/// `ship=`, as the Python layer hands it over: a ship file's path, or a dict of its keys as
/// JSON.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct ShipArg {
    path: Option<PathBuf>,
    json: Option<String>,
}

impl ShipArg {
    /// The ship described, checked as `--ship` checks its file.
    fn description(&self) -> PyResult<ShipDescription> {
        match (&self.path, &self.json) {
            (Some(path), _) => ShipDescription::read(path).map_err(|e| {
                invalid(format!(
                    "ship = {:?}: {}",
                    path.display(),
                    pitchroll::error_chain(&e)
                ))
            }),
            (None, Some(json)) => {
                ShipDescription::from_json(json).map_err(|e| invalid(format!("ship: {e}")))
            }
            (None, None) => Err(invalid("ship: neither a path nor keys")),
        }
    }
}

/// How long, how finely and over which window each run is integrated and measured.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct Integration {
    t_end: f64,
    dt: f64,
    steady_fraction: f64,
    /// Degrees; `None`: 90°.
    capsize_angle: Option<f64>,
    /// `rk4` or `dop853`, and DOP853's tolerances (`None`: its defaults).
    method: String,
    rtol: Option<f64>,
    atol: Option<f64>,
}

impl Integration {
    /// [`Integration::spec_capsizing_at`] integrated by the method named, as `--method`,
    /// `--rtol` and `--atol` name it (for `run`, `sweep`, `basin` and `bifurcation`, which
    /// take them).
    pub(crate) fn spec_by_method_capsizing_at(
        &self,
        params: Params,
        initial: State,
        degrees: f64,
    ) -> PyResult<RunSpec> {
        Ok(RunSpec {
            method: Method::from_name(&self.method, self.rtol, self.atol).map_err(invalid)?,
            ..self.spec_capsizing_at(params, initial, degrees)
        })
    }

    /// The run specification for `params` from `initial`, as `--t-end`, `--dt`,
    /// `--steady-fraction` and `--capsize-angle` make it, `degrees` the capsize angle's
    /// default (90°, or the model's own).
    pub(crate) fn spec_capsizing_at(
        &self,
        params: Params,
        initial: State,
        degrees: f64,
    ) -> RunSpec {
        RunSpec {
            params,
            initial,
            t_end: self.t_end,
            dt: self.dt,
            method: Method::Rk4,
            steady_fraction: self.steady_fraction,
            capsize_angle: self.capsize_angle.unwrap_or(degrees).to_radians(),
        }
    }

    /// The library's defaults (the paper's run), into `d` by argument name.
    pub fn defaults_into(d: &Bound<'_, PyDict>) -> PyResult<()> {
        let run = RunSpec::paper(Params::default(), State::from(IC_A));
        d.set_item("t_end", run.t_end)?;
        d.set_item("dt", run.dt)?;
        d.set_item("steady_fraction", run.steady_fraction)?;
        d.set_item("capsize_angle", run.capsize_angle.to_degrees())?;
        Ok(())
    }
}

/// A parameter by its name (`omega2`, `f1`, …).
fn param(name: &str) -> PyResult<Param> {
    name.parse().map_err(invalid)
}

/// `pitchroll.sweep`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct SweepArgs {
    param: String,
    start: f64,
    stop: f64,
    points: usize,
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    ics: Vec<[f64; 4]>,
    continuation: String,
    lyapunov: bool,
    full_length: bool,
}

impl SweepArgs {
    /// The sweep, as `pitchroll sweep` makes it from the same flags.
    pub fn spec(&self) -> PyResult<SweepSpec> {
        let (params, ship, degrees) = self.model.with_ship(self.ship.as_ref())?;
        let base =
            self.integration
                .spec_by_method_capsizing_at(params, State::from(IC_A), degrees)?;
        let range = ParamRange::new(param(&self.param)?, self.start, self.stop, self.points);
        let mut spec = SweepSpec::new(base, range);
        spec.ship = ship;
        spec.ics = NamedIc::labelled(&self.ics);
        spec.tracking = tracking(&self.continuation)?;
        spec.diagnostics.lyapunov = self.lyapunov;
        spec.diagnostics.early_stop = !self.full_length;
        Ok(spec)
    }
}

/// How a sweep's points get their initial states: `none`, `up`, `down` or `both`.
fn tracking(name: &str) -> PyResult<Tracking> {
    serde_json::from_value(serde_json::Value::String(name.to_owned())).map_err(|_| {
        invalid(format!(
            "continuation {name:?}: one of none, up, down, both"
        ))
    })
}

/// A plane of initial conditions and its grid, as `--plane`, `--x-range`, `--y-range`, `--res`
/// and `--ic` give it (for every experiment made of basins).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct Plane {
    coordinates: (String, String),
    x_range: (f64, f64),
    y_range: (f64, f64),
    res: (usize, usize),
    ic: [f64; 4],
}

impl Plane {
    /// The basin of this plane from `base`, whose initial state is replaced by the plane's
    /// `ic`.
    fn basin(&self, base: RunSpec) -> PyResult<BasinSpec> {
        let base = RunSpec {
            initial: State::from(self.ic),
            ..base
        };
        let (u, v) = &self.coordinates;
        Ok(BasinSpec::new(
            base,
            Axis::new(u, self.x_range.0, self.x_range.1, self.res.0).map_err(invalid)?,
            Axis::new(v, self.y_range.0, self.y_range.1, self.res.1).map_err(invalid)?,
        ))
    }
}

/// `pitchroll.basin`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct BasinArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    plane: Plane,
    recurrence: bool,
    full_length: bool,
}

impl BasinArgs {
    /// The basin, as `pitchroll basin` makes it from the same flags.
    pub fn spec(&self) -> PyResult<BasinSpec> {
        if self.recurrence && self.full_length {
            return Err(invalid(
                "recurrence and full_length exclude each other: recurrence ends cells early",
            ));
        }
        let (params, ship, degrees) = self.model.with_ship(self.ship.as_ref())?;
        let base =
            self.integration
                .spec_by_method_capsizing_at(params, State::from(IC_A), degrees)?;
        let mut spec = self.plane.basin(base)?;
        spec.diagnostics.early_stop = !self.full_length;
        spec.recurrence = self.recurrence;
        spec.ship = ship;
        Ok(spec)
    }
}

/// A parameter's range: `(param, start, stop, points)`.
#[derive(FromPyObject)]
pub struct Range(String, f64, f64, usize);

impl Range {
    fn range(&self) -> PyResult<ParamRange> {
        Ok(ParamRange::new(param(&self.0)?, self.1, self.2, self.3))
    }
}

/// `pitchroll.atlas`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct AtlasArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    x: Range,
    y: Range,
    ics: Vec<[f64; 4]>,
    continuation: String,
    lyapunov: bool,
    full_length: bool,
}

impl AtlasArgs {
    /// The atlas, as `pitchroll atlas` makes it from the same flags.
    pub fn spec(&self) -> PyResult<AtlasSpec> {
        let (params, ship, degrees) = self.model.with_ship(self.ship.as_ref())?;
        let base = self
            .integration
            .spec_capsizing_at(params, State::from(IC_A), degrees);
        let mut spec = AtlasSpec::new(base, self.x.range()?, self.y.range()?);
        spec.ship = ship;
        if !self.ics.is_empty() {
            spec.ics = NamedIc::labelled(&self.ics);
        }
        spec.tracked_rows = match self.continuation.as_str() {
            "none" => false,
            "rows" => true,
            other => {
                return Err(invalid(format!(
                    "continuation {other:?}: one of none, rows"
                )))
            }
        };
        spec.diagnostics.lyapunov = self.lyapunov;
        spec.diagnostics.early_stop = !self.full_length;
        Ok(spec)
    }
}

/// `pitchroll.bifurcation`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct BifurcationArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    range: Range,
    ic: [f64; 4],
    continuation: bool,
    full_length: bool,
}

impl BifurcationArgs {
    /// The diagram, as `pitchroll bifurcation` makes it from the same flags.
    pub fn spec(&self) -> PyResult<BifurcationSpec> {
        let (params, ship, degrees) = self.model.with_ship(self.ship.as_ref())?;
        let base =
            self.integration
                .spec_by_method_capsizing_at(params, State::from(self.ic), degrees)?;
        let mut spec = BifurcationSpec::new(base, self.range.range()?);
        spec.ship = ship;
        spec.ic = NamedIc::new("IC", self.ic);
        spec.tracking = self.continuation;
        spec.early_stop = !self.full_length;
        Ok(spec)
    }
}

/// `pitchroll.integrity`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct IntegrityArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    range: Range,
    plane: Plane,
    full_length: bool,
}

impl IntegrityArgs {
    /// The study, as `pitchroll integrity` makes it from the same flags (capsize at 40°
    /// unless told).
    pub fn spec(&self) -> PyResult<IntegritySpec> {
        let (params, ship, degrees) = self.model.with_ship(self.ship.as_ref())?;
        // The study's own capsize angle, or a ship's angle of vanishing stability below it.
        let base = self.integration.spec_capsizing_at(
            params,
            State::from(IC_A),
            CAPSIZE_ANGLE.to_degrees().min(degrees),
        );
        let mut basin = self.plane.basin(base)?;
        basin.diagnostics.early_stop = !self.full_length;
        basin.ship = ship;
        let mut spec = IntegritySpec::new(basin, self.range.range()?);
        spec.basin.base.capsize_angle = base.capsize_angle;
        Ok(spec)
    }
}

/// `pitchroll.continue_orbit`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct ContinueArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    param: String,
    start: f64,
    stop: f64,
    from_ic: Option<[f64; 4]>,
    period: u32,
    with_sweep: Option<usize>,
    full_length: bool,
}

impl ContinueArgs {
    /// The continuation, as `pitchroll continue` makes it from the same flags.
    pub fn spec(&self) -> PyResult<OrbitContinuationSpec> {
        let (params, ship, capsize_degrees) = self.model.with_ship(self.ship.as_ref())?;
        let param = param(&self.param)?;
        let base = self
            .integration
            .spec_capsizing_at(params, State::zeros(), capsize_degrees);
        let mut spec = OrbitContinuationSpec::new(base, param, self.start, self.stop);
        spec.ship = ship.clone();
        if let Some(ic) = self.from_ic {
            spec.start = Start::FromIc {
                state: State::from(ic),
                period: self.period,
            };
        } else if self.period != 1 {
            return Err(invalid(format!(
                "period = {}: a period is the period of the orbit from_ic starts from; \
                 give from_ic",
                self.period
            )));
        }
        if let Some(points) = self.with_sweep {
            spec.sweep = Some(
                pitchroll::experiments::orbits::beside_sweep(
                    self.integration
                        .spec_capsizing_at(params, State::from(IC_A), capsize_degrees),
                    ParamRange::new(param, self.start, self.stop, points),
                    !self.full_length,
                    ship,
                )
                .map_err(invalid)?,
            );
        }
        Ok(spec)
    }
}

/// `pitchroll.seaway`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct SeawayArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    /// The sea state as the JSON of the library's `SeaSpec`, every default filled in by the
    /// Python layer.
    sea: String,
    realisations: u64,
    ic: [f64; 4],
    /// Degrees.
    threshold: f64,
    /// `None`: `t_end` alone.
    exposure: Option<Vec<f64>>,
    confidence: f64,
    /// Degrees.
    levels: Vec<f64>,
    spin_up: f64,
    tail_from: Option<f64>,
    self_check: u64,
    allow_repetition: bool,
}

impl SeawayArgs {
    /// The study, as `pitchroll seaway` makes it from the same flags.
    pub fn spec(&self) -> PyResult<SeawaySpec> {
        let (params, ship, _) = self.model.with_ship(self.ship.as_ref())?;
        let base = self.integration.spec_by_method_capsizing_at(
            params,
            State::from(self.ic),
            self.threshold,
        )?;
        let sea = serde_json::from_str(&self.sea).map_err(|e| invalid(format!("sea: {e}")))?;
        let mut spec = SeawaySpec::new(base, sea, self.realisations);
        if let Some(exposure) = &self.exposure {
            spec.exposures = exposure.clone();
        }
        spec.confidence = self.confidence;
        spec.levels_degrees = self.levels.clone();
        spec.spin_up = self.spin_up;
        spec.tail_from = self.tail_from;
        spec.self_check = self.self_check;
        spec.allow_repetition = self.allow_repetition;
        spec.ship = ship;
        Ok(spec)
    }
}

/// `pitchroll.transient`'s arguments.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct TransientArgs {
    model: Model,
    ship: Option<ShipArg>,
    integration: Integration,
    plane: Plane,
    n: usize,
    spread: [f64; 4],
    seed: u64,
    grid: bool,
    /// The initial conditions given (`--ics-from`), if any.
    ics: Option<Vec<[f64; 4]>>,
    delta: Vec<f64>,
    resamples: usize,
    tail_from: Option<f64>,
    saddle_at: Option<f64>,
}

impl TransientArgs {
    /// The study, as `pitchroll transient` makes it from the same flags.
    pub fn spec(&self) -> PyResult<TransientSpec> {
        if self.grid && self.ics.is_some() {
            return Err(invalid(
                "grid and ics exclude each other: the trajectories start on the plane's grid \
                 or from the initial conditions given",
            ));
        }
        let (params, ship, degrees) = self.model.with_ship(self.ship.as_ref())?;
        let base = self
            .integration
            .spec_capsizing_at(params, State::from(IC_A), degrees);
        let plane = self.plane.basin(base)?;
        let ensemble = match (&self.ics, self.grid) {
            (Some(ics), _) => Ensemble::Given(ics.clone()),
            (None, true) => Ensemble::Plane {
                u: plane.u,
                v: plane.v,
            },
            (None, false) => Ensemble::Box {
                n: self.n,
                spread: self.spread,
            },
        };
        let mut spec = TransientSpec::new(plane.base, ensemble);
        spec.ship = ship;
        spec.deltas = self.delta.clone();
        spec.resamples = self.resamples;
        spec.seed = self.seed;
        spec.tail_from = self.tail_from;
        spec.saddle_at = self.saddle_at;
        Ok(spec)
    }
}
