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

use super::basin::{Basin, BasinResult, BasinSpec, CellRun};
use super::shard::{Divisible, ExperimentSpec};
use super::{
    settings, Completeness, Control, Estimate, Experiment, ExperimentError, ExperimentResult,
    ParamRange, Table,
};
use crate::analysis::regime::Regime;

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
#[derive(Debug, Clone, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
pub struct IntegrityResult {
    /// What was computed.
    pub spec: IntegritySpec,
    /// A point per value, in the range's order.
    pub points: Vec<IntegrityPoint>,
    /// Planned and present cells, over every basin.
    pub completeness: Completeness,
}

/// The unnormalised measures of one basin, in the plane's scaled coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measures {
    /// Safe cells over cells present.
    pub safe_fraction: f64,
    /// The safe area (cells × cell area).
    pub safe_area: f64,
    /// The attractor's distance to the nearest capsizing cell (or to the window's edge).
    pub lim: f64,
    /// The largest safe disc's radius.
    pub integrity_factor: f64,
}

/// The measures of a grid of `nu × nv` cells (row-major, `safe[j * nu + i]`), `attractor`
/// the attractor's points in scaled coordinates (none: LIM is NaN).
pub fn measures(nu: usize, nv: usize, safe: &[bool], attractor: &[(f64, f64)]) -> Measures {
    let centre = |k: usize| {
        let (i, j) = (k % nu, k / nu);
        let scaled = |i: usize, n: usize| {
            if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.5
            }
        };
        (scaled(i, nu), scaled(j, nv))
    };
    let unsafe_cells: Vec<(f64, f64)> = (0..safe.len()).filter(|&k| !safe[k]).map(centre).collect();
    // The distance from a point to the nearest capsizing cell, or to the window's edge.
    let clearance = |(x, y): (f64, f64)| {
        let edge = x.min(1.0 - x).min(y).min(1.0 - y).max(0.0);
        unsafe_cells
            .iter()
            .map(|&(a, b)| ((x - a).powi(2) + (y - b).powi(2)).sqrt())
            .fold(edge, f64::min)
    };
    let n_safe = safe.iter().filter(|&&s| s).count();
    let cell_area = 1.0 / (nu.max(2) - 1) as f64 / (nv.max(2) - 1) as f64;
    let integrity_factor = (0..safe.len())
        .filter(|&k| safe[k])
        .map(|k| clearance(centre(k)))
        .fold(0.0, f64::max);
    let lim = attractor
        .iter()
        .map(|&p| clearance(p))
        .reduce(f64::min)
        .unwrap_or(f64::NAN);
    Measures {
        safe_fraction: n_safe as f64 / safe.len().max(1) as f64,
        safe_area: n_safe as f64 * cell_area,
        lim,
        integrity_factor,
    }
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

/// The safe cells of a basin and its attractor's points, in scaled coordinates.
fn safe_cells(r: &BasinResult) -> (Vec<bool>, Vec<(f64, f64)>) {
    let (nu, nv) = (r.spec.u.points, r.spec.v.points);
    let mut safe = vec![true; nu * nv];
    for c in &r.cells {
        safe[c.j * nu + c.i] = !matches!(c.regime, Regime::Capsized | Regime::Diverged);
    }
    let unsafe_attractor = |a: &&super::basin::Attractor| {
        matches!(a.regime, Regime::Capsized | Regime::Diverged) || !a.settled
    };
    let safe_attractors: Vec<_> = r
        .attractors
        .iter()
        .filter(|a| !unsafe_attractor(a))
        .collect();
    let chosen = safe_attractors
        .iter()
        .find(|a| a.no_roll)
        .or_else(|| safe_attractors.iter().max_by_key(|a| a.cells));
    let scale = |v: f64, from: f64, to: f64| (v - from) / (to - from);
    let points = chosen.map_or_else(Vec::new, |a| {
        a.section_points
            .iter()
            .map(|p| {
                (
                    scale(p[r.spec.u.coord], r.spec.u.from, r.spec.u.to),
                    scale(p[r.spec.v.coord], r.spec.v.from, r.spec.v.to),
                )
            })
            .collect()
    });
    (safe, points)
}

impl Integrity {
    /// What it computes.
    pub fn spec(&self) -> &IntegritySpec {
        &self.spec
    }

    /// Runs the basins one value after another (each on every core) and measures them.
    pub fn run(&self, ctl: Control) -> IntegrityResult {
        let units = (0..Divisible::units(self)).collect();
        self.result(&mut self.run_units(units, &ctl))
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

    fn assemble(
        &self,
        units: &mut dyn Iterator<Item = Option<CellRun>>,
    ) -> Box<dyn ExperimentResult> {
        Box::new(self.result(units))
    }
}

impl Experiment for Integrity {
    fn planned(&self) -> usize {
        self.basins.iter().map(Basin::planned).sum()
    }

    fn estimate(&self) -> Estimate {
        self.basins.iter().map(|b| b.estimate()).sum()
    }

    fn run_boxed(&self, ctl: Control) -> Box<dyn ExperimentResult> {
        Box::new(self.run(ctl))
    }
}

impl ExperimentResult for IntegrityResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        format!(
            "safe-basin integrity against {} in ({}, {}), capsize at {:.0}° — {}; {}",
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
        use crate::output::number;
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
                .collect(),
            rows: Box::new(self.points.iter().map(move |p| {
                std::iter::once(number(p.value))
                    .chain(MEASURE_NAMES.iter().map(|(_, _, read)| n(read(p))))
                    .collect()
            })),
        }]
    }

    #[cfg(feature = "figures")]
    fn figure(&self) -> Result<crate::figures::Figure, crate::figures::FigureError> {
        crate::figures::draw_integrity(self, &self.title())
    }

    #[cfg(feature = "recording")]
    fn record(&self, rec: &rerun::RecordingStream) -> rerun::RecordingStreamResult<()> {
        crate::recording::results::log_integrity(rec, self)
    }

    #[cfg(feature = "recording")]
    fn layout(&self) -> crate::recording::blueprint::ExperimentLayout {
        crate::recording::results::integrity_layout(self.spec.range.param)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disc of safe cells of radius `r` (scaled) around the centre of an `n × n` grid.
    fn disc(n: usize, r: f64) -> Vec<bool> {
        (0..n * n)
            .map(|k| {
                let (x, y) = (
                    (k % n) as f64 / (n - 1) as f64,
                    (k / n) as f64 / (n - 1) as f64,
                );
                ((x - 0.5).powi(2) + (y - 0.5).powi(2)).sqrt() <= r
            })
            .collect()
    }

    #[test]
    fn a_safe_disc_has_its_area_and_radius_as_gim_and_if() {
        for n in [41, 81, 161] {
            let m = measures(n, n, &disc(n, 0.3), &[(0.5, 0.5)]);
            let cell = 1.0 / (n - 1) as f64;
            // Area π r² to the cells along the rim; the radius to a cell.
            assert!(
                (m.safe_area - std::f64::consts::PI * 0.09).abs()
                    < 4.0 * 0.3 * cell * std::f64::consts::PI,
                "{n}: {}",
                m.safe_area
            );
            assert!(
                (m.integrity_factor - 0.3).abs() <= 1.5 * cell,
                "{n}: {}",
                m.integrity_factor
            );
            // The attractor at the centre: its distance to the nearest capsizing cell.
            assert!((m.lim - 0.3).abs() <= 1.5 * cell, "{n}: {}", m.lim);
            assert!(
                (m.safe_fraction - m.safe_area * ((n - 1) as f64).powi(2) / (n * n) as f64).abs()
                    < 1e-12
            );
        }
    }

    #[test]
    fn lim_is_local_and_if_is_the_largest_disc_anywhere() {
        // A safe half-plane x < 0.6 with a capsizing notch near the attractor at (0.2, 0.5).
        let n = 101;
        let mut safe: Vec<bool> = (0..n * n).map(|k| ((k % n) as f64 / 100.0) < 0.6).collect();
        safe[50 * n + 30] = false; // (0.30, 0.50)
        let m = measures(n, n, &safe, &[(0.2, 0.5)]);
        assert!((m.lim - 0.1).abs() < 1e-9, "{}", m.lim);
        // The largest disc: up to the window's edge or the notch or x = 0.6, about 0.24.
        assert!(
            m.integrity_factor > 0.2 && m.integrity_factor < 0.3,
            "{}",
            m.integrity_factor
        );
        // Everything safe: bounded by the window.
        let all = measures(n, n, &vec![true; n * n], &[(0.5, 0.5)]);
        assert!((all.integrity_factor - 0.5).abs() < 1e-12 && (all.lim - 0.5).abs() < 1e-12);
        // Nothing safe.
        let none = measures(n, n, &vec![false; n * n], &[]);
        assert_eq!((none.safe_area, none.integrity_factor), (0.0, 0.0));
        assert!(none.lim.is_nan());
    }
}
