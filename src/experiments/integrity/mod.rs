//! Safe-basin integrity: how much of the plane of initial conditions survives, as one
//! parameter grows, when a roll beyond a capsize angle is the absorbing outcome (the "Dover
//! cliff" erosion curves of ship-capsize dynamics).
//!
//! At each value of the parameter the basin of the plane is computed as `basin` computes it,
//! with the runs' capsize angle (40° by default here: the roll angle the IMO's second
//! generation intact stability criteria judge parametric roll by). A cell is **safe** when its
//! run does not capsize (nor diverge). In the plane's **scaled coordinates** (each axis mapped
//! to [0, 1] over its range) and with `S(λ)` the safe cells at the value λ, the measures, each
//! normalised by its value at the range's first value λ0, are:
//!
//! - the **safe fraction**: `|S(λ)|` over the cells present (not normalised);
//! - **GIM**, the global integrity measure (Soliman & Thompson, 1989): the safe basin's area,
//!   `|S(λ)| / |S(λ0)|`;
//! - **LIM**, the local integrity measure (Soliman & Thompson): the distance from the
//!   attractor's section point, projected onto the plane, to the nearest capsizing cell,
//!   normalised likewise. The attractor is the no-roll one when there is one, else the safe
//!   attractor of the most cells; of a periodic attractor's section points the one nearest a
//!   capsizing cell counts;
//! - **IF**, the integrity factor (Lenci & Rega, 2003): the radius of the largest disc of the
//!   plane (inside the window) holding only safe cells, normalised likewise.
//!
//! Distances are between cell centres, so LIM and IF are known to about a cell's diagonal;
//! with no capsizing cell in the window, LIM and IF are bounded by the window (the distance to
//! its edge).

#[cfg(feature = "cli")]
pub(crate) mod command;
#[cfg(feature = "figures")]
mod figure;
mod measures;
#[cfg(feature = "recording")]
mod recording;

pub use measures::{measures, Measures};

use measures::safe_cells;

use super::basin::{Basin, BasinResult, BasinSpec, CellRun};
use super::shard::{run_whole, Divisible};
use super::ParamRange;
use super::{settings, Experiment, ExperimentError, ExperimentResult, ExperimentSpec, Plan};
use crate::work::{number, Completeness, Control, Estimate, Table};
use std::borrow::Cow;

/// The capsize angle of an integrity study unless told otherwise: 40°, in radians.
pub const CAPSIZE_ANGLE: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// What an integrity study computes, unchecked; [`IntegritySpec::validate`] checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegritySpec {
    /// The basin at every value (its plane, ranges, resolution; its runs' capsize angle is the
    /// absorbing one).
    pub basin: BasinSpec,
    /// The parameter varied, and its values.
    pub range: ParamRange,
}

/// A checked integrity study.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrity {
    spec: IntegritySpec,
    basins: Vec<Basin>,
}

/// The measures at one value.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegrityPoint {
    /// The parameter's value.
    pub value: f64,
    /// The basin there.
    pub basin: BasinResult,
    /// Safe cells over cells present.
    pub safe_fraction: f64,
    /// The safe area over that at the first value.
    pub gim: f64,
    /// The attractor's distance to the nearest capsizing cell over that at the first value.
    pub lim: f64,
    /// The largest safe disc's radius over that at the first value.
    pub integrity_factor: f64,
    /// The raw (not normalised) measures: safe area, LIM and IF in scaled coordinates.
    pub raw: Measures,
}

/// How a measure is read off a point.
pub type Reading = fn(&IntegrityPoint) -> f64;

/// The four measures, as the outputs name them: a short name (the recording's entity and the
/// CSV's column), a description, and how to read it.
pub const MEASURE_NAMES: [(&str, &str, Reading); 4] = [
    ("safe_fraction", "safe fraction", |p| p.safe_fraction),
    ("gim", "GIM (safe area)", |p| p.gim),
    ("lim", "LIM (attractor to capsize)", |p| p.lim),
    ("if", "IF (largest safe disc)", |p| p.integrity_factor),
];

/// The erosion curves.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegrityResult {
    /// What was computed.
    pub spec: IntegritySpec,
    /// A point per value, in the range's order.
    pub points: Vec<IntegrityPoint>,
    /// Planned and present cells, over every basin.
    pub completeness: Completeness,
}

impl IntegritySpec {
    /// The erosion of `basin`'s safe basin over `range`; its runs' capsize angle is set to
    /// [`CAPSIZE_ANGLE`] unless set otherwise afterwards.
    pub fn new(mut basin: BasinSpec, range: ParamRange) -> Self {
        basin.base.capsize_angle = CAPSIZE_ANGLE;
        Self { basin, range }
    }

    /// Checks the range and the basin at both ends of it.
    pub fn validate(&self) -> Result<Integrity, ExperimentError> {
        ExperimentError::periodic_only(
            "integrity",
            "stroboscopic sections for its basins' attractor signatures",
            self.basin.sea.as_ref(),
        )?;
        self.range.check(&self.basin.base)?;
        let basins = self
            .range
            .values()
            .into_iter()
            .map(|value| self.basin_at(value).validate())
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Integrity {
            spec: self.clone(),
            basins,
        })
    }

    fn basin_at(&self, value: f64) -> BasinSpec {
        let mut spec = self.basin.clone();
        spec.base.params = spec.base.params.with(self.range.param, value);
        spec
    }
}

impl Integrity {
    /// What it computes.
    pub fn spec(&self) -> &IntegritySpec {
        &self.spec
    }

    /// Cells per basin (every value's basin has the same grid).
    fn cells(&self) -> usize {
        self.basins[0].planned()
    }

    /// The study from every cell's run, value after value, in row-major order within each.
    fn result(&self, units: &mut dyn Iterator<Item = Option<CellRun>>) -> IntegrityResult {
        let cells = self.cells();
        let mut points: Vec<IntegrityPoint> = Vec::new();
        let mut first: Option<Measures> = None;
        let mut completeness = Completeness {
            planned: 0,
            present: 0,
        };
        for (&value, basin) in self.spec.range.values().iter().zip(&self.basins) {
            let result = basin.result(&mut (&mut *units).take(cells));
            completeness = completeness + result.completeness;
            if result.completeness.present == 0 {
                continue;
            }
            let (safe, attractor) = safe_cells(&result);
            let raw = measures(
                result.spec.u.points,
                result.spec.v.points,
                &safe,
                &attractor,
            );
            let reference = *first.get_or_insert(raw);
            let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
            points.push(IntegrityPoint {
                value,
                safe_fraction: raw.safe_fraction,
                gim: ratio(raw.safe_area, reference.safe_area),
                lim: ratio(raw.lim, reference.lim),
                integrity_factor: ratio(raw.integrity_factor, reference.integrity_factor),
                raw,
                basin: result,
            });
        }
        IntegrityResult {
            spec: self.spec.clone(),
            points,
            completeness,
        }
    }
}

/// An integrity study's units are its basins' cells: value after value, row-major within
/// each basin.
impl Divisible for Integrity {
    type Unit = CellRun;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Integrity(self.spec.clone())
    }

    fn units(&self) -> usize {
        self.basins.len() * self.cells()
    }

    fn run_units<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> Box<dyn Iterator<Item = Option<CellRun>> + 'a> {
        // Every basin's cells announced at once, so that the progress counts the whole study.
        ctl.progress.add_planned(units.len() as u64);
        let cells = self.cells();
        let mut by_value: Vec<(usize, Vec<usize>)> = Vec::new();
        for u in units {
            let (value, cell) = (u / cells, u % cells);
            match by_value.last_mut() {
                Some((v, list)) if *v == value => list.push(cell),
                _ => by_value.push((value, vec![cell])),
            }
        }
        Box::new(
            by_value
                .into_iter()
                .flat_map(move |(value, list)| self.basins[value].cell_runs(list, ctl, false)),
        )
    }

    fn assemble(&self, units: &mut dyn Iterator<Item = Option<CellRun>>) -> IntegrityResult {
        self.result(units)
    }
}

impl Plan for Integrity {
    fn planned(&self) -> usize {
        self.basins.iter().map(Basin::planned).sum()
    }

    fn estimate(&self) -> Estimate {
        self.basins.iter().map(|b| b.estimate()).sum()
    }
}

impl Experiment for Integrity {
    type Result = IntegrityResult;

    /// Runs the basins one value after another (each on every core) and measures them.
    fn run(&self, ctl: Control) -> IntegrityResult {
        run_whole(self, ctl)
    }
}

impl ExperimentResult for IntegrityResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        format!(
            "safe-basin integrity{} against {} in ({}, {}), capsize at {:.0}° — {}; {}",
            super::range::of_ship(s.basin.ship.as_ref()),
            s.range.param.symbol(),
            super::basin::coordinate_symbol(s.basin.u.coord),
            super::basin::coordinate_symbol(s.basin.v.coord),
            s.basin.base.capsize_angle.to_degrees(),
            s.basin.base.params.except(&[s.range.param]),
            settings(&s.basin.base)
        )
    }

    /// `value,safe_fraction,gim,lim,if`.
    fn tables(&self) -> Vec<Table<'_>> {
        let n = |v: f64| {
            if v.is_finite() {
                number(v)
            } else {
                String::new()
            }
        };
        vec![Table {
            companion: None,
            header: std::iter::once("value")
                .chain(MEASURE_NAMES.iter().map(|(name, ..)| *name))
                .map(Cow::Borrowed)
                .collect(),
            rows: Box::new(self.points.iter().map(move |p| {
                std::iter::once(number(p.value))
                    .chain(MEASURE_NAMES.iter().map(|(_, _, read)| n(read(p))))
                    .collect()
            })),
        }]
    }
}
