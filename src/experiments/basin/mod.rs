//! Basins of attraction: a grid of initial conditions in a plane of two state coordinates, each
//! run to its steady state and labelled with the attractor it reaches (the paper's figure 2).
//!
//! ## How attractors are told apart
//!
//! Each cell's run gives the stroboscopic points `y(k·2π/Ω)` of its steady window. From them a
//! **signature**:
//!
//! - **periodic** (period `p` in forcing periods): the smallest `p ≤ 16` such that every steady
//!   section repeats `p` sections later within the tolerance; the signature is the *set* of the
//!   last `p` section points. Comparing sets, not sequences, makes the phase of the orbit
//!   irrelevant (a period-2 orbit's two points may be visited in either order);
//! - **non-periodic** (no such `p`): the regime of the classification plus summary numbers of
//!   the steady motion: a1, a2 and the mean x and mean φ of the sections;
//! - **capsized** / **diverged** runs form one class each.
//!
//! Two periodic signatures match when they have the same period and every point of each lies
//! within `tolerance` (max-norm over x, ẋ, φ, φ̇) of a point of the other. Two non-periodic
//! ones match when their regimes agree and a1, a2, mean x and mean φ agree within
//! `relative_tolerance` of the attractor's size. Cells are clustered in row-major order
//! (deterministic): a cell joins the first attractor whose first cell matches, or founds a new
//! one. The defaults, `tolerance = 0.01` and `relative_tolerance = 0.1`, are two orders of
//! magnitude above the drift of a periodic orbit's sections at the end of a T = 3000 run of
//! the paper (≈ 1e-4) and well below the distance between the paper's coexisting attractors
//! (≈ 0.2 in x and φ).
//!
//! **Mirror attractors.** With f2 = 0 the model is symmetric under φ → −φ (with φ̇ → −φ̇), so an
//! asymmetric attractor has a mirror twin. A signature that matches the mirror image of an
//! existing attractor but not the attractor itself founds a new attractor whose description
//! says `mirror (φ → −φ) of #k`. (A period-2 roll orbit at Ω/2 is its own mirror image: its two
//! section points are each other's mirror images, so it is one attractor.)
//!
//! **Slow transients.** At the paper's T = 3000 many cells are still creeping towards their
//! attractor (the damping is only 0.005): their steady sections drift by ~1e-3 per window and
//! would look quasi-periodic or like a long period. So a cell whose steady sections do not
//! repeat within `tolerance / 10` with some period `p ≤ 16` is **continued**: run again for
//! another `t_end` from its last stroboscopic section (forcing phase 0, so this is the same
//! trajectory), up to `max_extensions` times (default 3, so at most 4·T). Cells of genuinely
//! non-periodic attractors use all extensions; the others stop as soon as they settle.
//!
//! **Unsettled cells.** A cell whose motion is still transient after every extension (its
//! regime `transient`, its sections not repeating) has reached no attractor yet: all such cells
//! form one class, `not settled by t = …`, listed last and drawn light grey, rather than one
//! "attractor" each (their summary numbers only say where each transient happens to be).
//!
//! **Recurrence (`--recurrence`, off by default).** At the paper's damping most of a basin's
//! time goes into cells creeping onto an attractor already known. With recurrence the basin
//! first runs about [`PILOT_CELLS`] pilot cells (every `s`-th cell along both axes) as above
//! and takes their distinct periodic attractors; then every other cell whose stroboscopic
//! sections follow one of those cycles — each within `tolerance` of the cycle's next point,
//! for [`RECURRENCE_CYCLES`] whole cycles in a row, ending closer than it began — is labelled
//! with that attractor and ended there (Attractors.jl's recurrence idea on the sections, in
//! the engine's lanes). A labelled cell takes the first such
//! pilot cell's signature, regime and period, and the mean a1, a2 (and majority roll
//! excitation) of the pilot cells on that attractor: its label is the one clustering gives a
//! cell that stays there, but its a1, a2 are the attractor's, not those its own run would
//! have measured over the last tenth of T still on its way in (10⁻³–10⁻² off at T = 3000 with
//! the paper's damping). Cells that reach no pilot attractor run as above. The pilots are
//! fixed by the grid and a cell's label by its own run, so the result does not depend on the
//! number of threads either.
//!
//! After clustering the attractors are renumbered: no-roll attractors first, then by regime,
//! period and a2, the unsettled class last; ids start at 0.
//!
//! **Memory.** Cells run on the ensemble engine in blocks of [`BLOCK_RUNS`] in row-major order
//! (a cell that ends unsettled is continued in the next free lane); each block is clustered as
//! soon as it is done and only each cell's label, amplitudes and integrated time are kept, so a
//! basin's memory is about 72 bytes a cell however long its runs.

mod attractors;
mod cells;
#[cfg(feature = "cli")]
pub(crate) mod command;
#[cfg(feature = "figures")]
mod figure;
#[cfg(feature = "recording")]
mod recording;
#[cfg(test)]
mod tests;

pub use crate::ensemble::convergence::MAX_PERIOD;
pub use attractors::section_period;
pub use cells::CellRun;

use super::runs::diagnosis_bytes;
use super::shard::{run_whole, Divisible};
use super::ScanSetting;
use super::{settings, Experiment, ExperimentError, ExperimentResult, ExperimentSpec, Plan};
use crate::analysis::regime::Regime;
use crate::analysis::DiagnosticsOptions;
use crate::model::{State, IC_A, PHI, STATE_NAMES, X};
use crate::simulation::{Run, RunSpec};
use crate::work::{columns, Completeness, Control, Estimate, Table, BLOCK_RUNS};

/// About how many pilot cells a basin with recurrence runs to find its periodic attractors.
pub const PILOT_CELLS: usize = 256;

/// How many whole cycles of an attractor's points a cell's sections follow before recurrence
/// labels it (see the module documentation).
pub const RECURRENCE_CYCLES: usize = 10;

/// The most cells along one axis of a basin.
pub const MAX_CELLS_PER_AXIS: usize = 100_000;

/// One axis of the plane of initial conditions.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Axis {
    /// Index of the state coordinate (see [`crate::model::STATE_NAMES`]: 0 = x, 1 = ẋ, 2 = φ,
    /// 3 = φ̇).
    pub coord: usize,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of grid values, `from` and `to` included.
    pub points: usize,
}

impl Axis {
    /// An axis over the coordinate named `name` (`x`, `xdot`, `phi`, `phidot`).
    pub fn new(name: &str, from: f64, to: f64, points: usize) -> Result<Self, ExperimentError> {
        let coord = STATE_NAMES.iter().position(|n| *n == name).ok_or_else(|| {
            ExperimentError::setting(
                ScanSetting::Plane,
                format!("{name:?}"),
                "a coordinate must be one of x, xdot, phi, phidot",
            )
        })?;
        Ok(Self {
            coord,
            from,
            to,
            points,
        })
    }

    /// The coordinate's name.
    pub fn name(&self) -> &'static str {
        STATE_NAMES[self.coord]
    }

    /// The grid values.
    pub fn values(&self) -> Vec<f64> {
        super::linspace(self.from, self.to, self.points)
    }

    /// The distance between neighbouring grid values (1 for a single value).
    pub fn spacing(&self) -> f64 {
        if self.points > 1 {
            (self.to - self.from) / (self.points - 1) as f64
        } else {
            1.0
        }
    }

    fn check(&self, setting: ScanSetting) -> Result<(), ExperimentError> {
        if !((self.to - self.from).is_finite() && self.from < self.to) {
            return Err(ExperimentError::setting(
                setting,
                format!(
                    "{}:{}",
                    crate::work::number(self.from),
                    crate::work::number(self.to)
                ),
                "must go from a lower to a higher finite value, a finite distance apart",
            ));
        }
        if !(2..=MAX_CELLS_PER_AXIS).contains(&self.points) {
            return Err(ExperimentError::setting(
                ScanSetting::Cells,
                self.points,
                format!("must be from 2 to {MAX_CELLS_PER_AXIS} along each axis"),
            ));
        }
        Ok(())
    }
}

/// What a basin computes, unchecked; [`BasinSpec::validate`] makes it a [`Basin`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BasinSpec {
    /// Parameters and run settings; `base.initial` gives the two coordinates not in the plane.
    pub base: RunSpec,
    /// Horizontal axis of the plane.
    pub u: Axis,
    /// Vertical axis of the plane.
    pub v: Axis,
    /// Extra diagnostics for every cell (Lyapunov exponent, …).
    pub diagnostics: DiagnosticsOptions,
    /// Absolute tolerance (max-norm of the state) for periodic section points to match.
    pub tolerance: f64,
    /// Relative tolerance for the summary numbers of non-periodic attractors to match.
    pub relative_tolerance: f64,
    /// How many times a cell that has not settled on a periodic orbit is run on for another
    /// `t_end` (see the module documentation).
    pub max_extensions: u32,
    /// Label a cell with a periodic attractor of the pilot cells as soon as its sections
    /// reach it, and end it there (see the module documentation); its a1, a2 are then the
    /// attractor's. Off by default.
    pub recurrence: bool,
    /// The figure title, if not the default one.
    pub title: Option<String>,
    /// The ship whose runs these are, its righting curve and roll damping in place of the
    /// pendulum's (`None`: the paper's pendulum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ship: Option<crate::model::ship::ShipSpec>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since the basin tells attractors apart by their stroboscopic sections (`None`: the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

impl BasinSpec {
    /// A basin in the plane `u × v` with the other coordinates from `base.initial`.
    pub fn new(base: RunSpec, u: Axis, v: Axis) -> Self {
        Self {
            base,
            u,
            v,
            diagnostics: DiagnosticsOptions::default(),
            tolerance: 0.01,
            relative_tolerance: 0.1,
            max_extensions: 3,
            recurrence: false,
            title: None,
            ship: None,
            sea: None,
        }
    }

    /// The plane of the paper presets: (x(0), φ(0)) with the velocities of IC A, `n × m`
    /// cells.
    pub fn paper_plane(base: RunSpec, x: (f64, f64), phi: (f64, f64), n: usize, m: usize) -> Self {
        let base = RunSpec {
            initial: State::from(IC_A),
            ..base
        };
        let axis = |coord, (from, to), points| Axis {
            coord,
            from,
            to,
            points,
        };
        Self::new(base, axis(X, x, n), axis(PHI, phi, m))
    }

    /// The initial state of cell `(u, v)`.
    pub fn initial(&self, u: f64, v: f64) -> State {
        let mut y = self.base.initial;
        y[self.u.coord] = u;
        y[self.v.coord] = v;
        y
    }

    /// Checks the plane, the ranges, tolerances and the runs at the grid's corners (the
    /// valid initial states, finite with `1 + x > 0`, form a convex set, so the whole grid is
    /// valid when its corners are), and returns the basin.
    pub fn validate(&self) -> Result<Basin, ExperimentError> {
        ExperimentError::periodic_only(
            "basin",
            "stroboscopic sections for each cell's attractor signature",
            self.sea.as_ref(),
        )?;
        if self.u.coord >= 4 || self.v.coord >= 4 || self.u.coord == self.v.coord {
            return Err(ExperimentError::setting(
                ScanSetting::Plane,
                format!(
                    "{},{}",
                    STATE_NAMES.get(self.u.coord).unwrap_or(&"?"),
                    STATE_NAMES.get(self.v.coord).unwrap_or(&"?")
                ),
                "needs two different coordinates of x, xdot, phi, phidot",
            ));
        }
        self.u.check(ScanSetting::HorizontalRange)?;
        self.v.check(ScanSetting::VerticalRange)?;
        for t in [self.tolerance, self.relative_tolerance] {
            if !(t.is_finite() && t > 0.0) {
                return Err(ExperimentError::setting(
                    ScanSetting::Tolerance,
                    t,
                    "must be a finite number > 0",
                ));
            }
        }
        let run = self.base.validate()?;
        for u in [self.u.from, self.u.to] {
            for v in [self.v.from, self.v.to] {
                run.with_initial(self.initial(u, v))?;
            }
        }
        Ok(Basin {
            spec: self.clone(),
            run,
            model: crate::simulation::ModelChoice::of(self.ship.as_ref()),
        })
    }
}

/// A checked basin, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Basin {
    spec: BasinSpec,
    run: Run,
    /// The model of the cells' runs.
    model: crate::simulation::ModelChoice,
}

/// One cell of the grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BasinCell {
    /// Value of the horizontal coordinate.
    pub u: f64,
    /// Value of the vertical coordinate.
    pub v: f64,
    /// Column index (along u).
    pub i: usize,
    /// Row index (along v).
    pub j: usize,
    /// Id of the attractor reached, an index into [`BasinResult::attractors`].
    pub attractor: usize,
    /// Roll amplitude of the cell's steady motion.
    pub a2: f64,
    /// Pitch amplitude of the cell's steady motion.
    pub a1: f64,
    /// Regime of the cell's steady motion.
    pub regime: Regime,
    /// How many extensions of the run it took to settle (see the module documentation).
    pub extensions: u32,
    /// The model time integrated for the cell, extensions included: `t_end` per run, less
    /// for a run ended by a capsize or an early stop on a converged periodic orbit.
    pub ended_at: f64,
    /// `true` when the cell was labelled on reaching a pilot cell's attractor (with
    /// [`BasinSpec::recurrence`]): its a1, a2 are the attractor's.
    pub recognised: bool,
}

/// An attractor found in the basin.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Attractor {
    /// Its id (cells refer to it).
    pub id: usize,
    /// For people: e.g. `period-2, a2 = 0.2785, a1 = 0.1678` or `no roll, period-1, …`.
    pub description: String,
    /// Regime of its motion.
    pub regime: Regime,
    /// Period in forcing periods, when periodic.
    pub period: Option<u32>,
    /// Mean roll amplitude over its cells.
    pub a2: f64,
    /// Mean pitch amplitude over its cells.
    pub a1: f64,
    /// `true` for the no-roll (a2 = 0) attractor: roll not excited in its cells.
    pub no_roll: bool,
    /// `false` for the one class of cells whose motion had not settled on any attractor
    /// after every extension of their run (not an attractor; listed last).
    pub settled: bool,
    /// `Some(k)` when it is the mirror image (φ → −φ) of attractor `k`.
    pub mirror_of: Option<usize>,
    /// Number of cells that reach it.
    pub cells: usize,
    /// Its share of the cells present.
    pub fraction: f64,
    /// Its stroboscopic points (for periodic attractors: one per point of the orbit), as
    /// reached by its first cell.
    pub section_points: Vec<State>,
}

/// The labelled grid and its attractors.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BasinResult {
    /// What was computed.
    pub spec: BasinSpec,
    /// The cells present, row-major: v outer (j), u inner (i).
    pub cells: Vec<BasinCell>,
    /// The attractors, by id.
    pub attractors: Vec<Attractor>,
    /// Planned and present cells.
    pub completeness: Completeness,
}

impl Basin {
    /// What it computes.
    pub fn spec(&self) -> &BasinSpec {
        &self.spec
    }

    /// The run from cell `(u, v)` of the grid.
    pub fn run_at(&self, u: f64, v: f64) -> Run {
        self.run.starting_at(self.spec.initial(u, v))
    }
}

impl Plan for Basin {
    fn planned(&self) -> usize {
        self.spec.u.points * self.spec.v.points
    }

    fn estimate(&self) -> Estimate {
        let cells = self.planned() as f64;
        let steps_per_run = self.run.steps() as f64;
        let threads = rayon::current_num_threads() as f64;
        let in_flight = BLOCK_RUNS as f64
            * (std::mem::size_of::<Option<CellRun>>() + MAX_PERIOD * std::mem::size_of::<State>())
                as f64
            + threads * diagnosis_bytes(&self.spec.diagnostics, &self.run);
        Estimate {
            runs: cells as u64,
            steps: cells * steps_per_run * f64::from(1 + self.spec.max_extensions),
            bytes: cells * std::mem::size_of::<BasinCell>() as f64 + in_flight,
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        &["attractors"]
    }
}

impl Experiment for Basin {
    type Result = BasinResult;

    /// Runs the basin on rayon's current thread pool: cells in parallel, block by block,
    /// clustered in row-major order, so the result does not depend on the number of threads.
    fn run(&self, ctl: Control) -> BasinResult {
        run_whole(self, ctl)
    }
}

/// A basin's units are its cells, row-major.
impl Divisible for Basin {
    type Unit = CellRun;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Basin(self.spec.clone())
    }

    fn units(&self) -> usize {
        self.planned()
    }

    fn run_units<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> Box<dyn Iterator<Item = Option<CellRun>> + 'a> {
        Box::new(self.cell_runs(units, ctl, true))
    }

    fn assemble(&self, units: &mut dyn Iterator<Item = Option<CellRun>>) -> BasinResult {
        self.result(units)
    }
}

impl BasinResult {
    /// The display colour of each attractor, by id, shared by the PNG and the recording: the
    /// no-roll attractor yellow (as in the paper), capsize black, divergence grey, and the roll
    /// attractors from a fixed palette in the order of their ids.
    #[cfg(any(feature = "figures", feature = "recording"))]
    pub fn attractor_colours(&self) -> Vec<[u8; 3]> {
        use crate::palette;
        let mut roll_rank = 0;
        self.attractors
            .iter()
            .map(|a| {
                if !a.settled {
                    palette::UNSETTLED
                } else if a.no_roll {
                    palette::NO_ROLL
                } else if a.regime == Regime::Capsized {
                    palette::CAPSIZED
                } else if a.regime == Regime::Diverged {
                    [128, 128, 128]
                } else {
                    roll_rank += 1;
                    palette::ROLL_ATTRACTORS[(roll_rank - 1) % palette::ROLL_ATTRACTORS.len()]
                }
            })
            .collect()
    }

    /// The attractor with id `id`.
    pub fn attractor(&self, id: usize) -> &Attractor {
        &self.attractors[id]
    }

    /// A one-line-per-attractor summary: id, share of the cells, description.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        for a in &self.attractors {
            s.push_str(&format!(
                "#{} {:5.1}% ({} cells): {}\n",
                a.id,
                100.0 * a.fraction,
                a.cells,
                a.description
            ));
        }
        s
    }
}

/// Each cell where it lies, its amplitudes and the attractor it reaches; another result's
/// attractors are matched to this one's (see [`BasinResult::matching_attractor`]).
impl super::verification::Verifiable for BasinResult {
    fn fates(&self) -> Vec<super::verification::PointFate> {
        self.cell_fates(|id| self.attractor_fate(id))
    }

    fn fates_of(&self, other: &Self) -> Vec<super::verification::PointFate> {
        other.cell_fates(|id| match self.matching_attractor(&other.attractors[id]) {
            Some(mine) => self.attractor_fate(mine),
            None => format!(
                "not found by the first: {}",
                other.attractors[id].description
            ),
        })
    }
}

/// Two attractors of one kind whose section points lie this far apart at most (the largest
/// distance from a point of one to the nearest of the other) are the same attractor.
const SAME_ATTRACTOR: f64 = 1e-2;

impl BasinResult {
    /// The cells where they lie, with their amplitudes and `fate(attractor id)`.
    fn cell_fates(&self, fate: impl Fn(usize) -> String) -> Vec<super::verification::PointFate> {
        self.cells
            .iter()
            .map(|c| super::verification::PointFate {
                at: format!(
                    "cell ({}, {}) at {} = {}, {} = {}",
                    c.i,
                    c.j,
                    STATE_NAMES[self.spec.u.coord],
                    crate::work::number(c.u),
                    STATE_NAMES[self.spec.v.coord],
                    crate::work::number(c.v)
                ),
                a1: c.a1,
                a2: c.a2,
                fate: fate(c.attractor),
            })
            .collect()
    }

    /// Attractor `id` in words.
    fn attractor_fate(&self, id: usize) -> String {
        format!("attractor {id}: {}", self.attractors[id].description)
    }

    /// The attractor of this result that `other` (found by another run of the basin) is: one
    /// of the same regime, period, roll and settling whose section points lie within
    /// 10⁻² of `other`'s (the largest distance from one of its points to the nearest of the
    /// other's), the nearest such.
    pub fn matching_attractor(&self, other: &Attractor) -> Option<usize> {
        let distance = |a: &Attractor| {
            other
                .section_points
                .iter()
                .map(|p| {
                    a.section_points
                        .iter()
                        .map(|q| (p - q).norm())
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max)
        };
        self.attractors
            .iter()
            .filter(|a| {
                a.regime == other.regime
                    && a.period == other.period
                    && a.no_roll == other.no_roll
                    && a.settled == other.settled
            })
            .map(|a| {
                (
                    a.id,
                    if a.settled && a.regime == Regime::Periodic {
                        distance(a)
                    } else {
                        0.0
                    },
                )
            })
            .filter(|&(_, d)| d <= SAME_ATTRACTOR)
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(id, _)| id)
    }
}

impl ExperimentResult for BasinResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        s.title.clone().unwrap_or_else(|| {
            let y = s.base.initial;
            let others: Vec<String> = (0..4)
                .filter(|&i| i != s.u.coord && i != s.v.coord)
                .map(|i| format!("{} = {}", coordinate_symbol(i), y[i]))
                .collect();
            format!(
                "basins of attraction{} in ({}, {}) — {}; {}; {}",
                super::range::of_ship(s.ship.as_ref()),
                coordinate_symbol(s.u.coord),
                coordinate_symbol(s.v.coord),
                s.base.params,
                settings(&s.base),
                others.join(", ")
            )
        })
    }

    /// The grid, `u,v,attractor,a2,regime,ended_at`, and the attractor table (companion
    /// `attractors`): `id,description,regime,period,a1,a2,no_roll,mirror_of,cells,fraction`.
    fn tables(&self) -> Vec<Table<'_>> {
        use crate::work::{number, optional};
        let grid = Table {
            companion: None,
            header: columns(&["u", "v", "attractor", "a2", "regime", "ended_at"]),
            rows: Box::new(self.cells.iter().map(|c| {
                vec![
                    number(c.u),
                    number(c.v),
                    c.attractor.to_string(),
                    number(c.a2),
                    c.regime.to_string(),
                    number(c.ended_at),
                ]
            })),
        };
        let attractors = Table {
            companion: Some("attractors"),
            header: columns(&[
                "id",
                "description",
                "regime",
                "period",
                "a1",
                "a2",
                "no_roll",
                "mirror_of",
                "cells",
                "fraction",
            ]),
            rows: Box::new(self.attractors.iter().map(|a| {
                vec![
                    a.id.to_string(),
                    a.description.clone(),
                    a.regime.to_string(),
                    optional(a.period),
                    number(a.a1),
                    number(a.a2),
                    a.no_roll.to_string(),
                    optional(a.mirror_of),
                    a.cells.to_string(),
                    number(a.fraction),
                ]
            })),
        };
        vec![grid, attractors]
    }

    fn report(&self) -> Option<String> {
        Some(self.summary())
    }
}

/// The symbol of a state coordinate as an initial value, for axis labels and titles
/// (`x(0)`, `φ(0)`).
pub fn coordinate_symbol(coord: usize) -> &'static str {
    ["x(0)", "ẋ(0)", "φ(0)", "dφ/dt(0)"][coord]
}
