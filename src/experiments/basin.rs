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
//! the engine's lanes: [`crate::ensemble::recurrence`]). A labelled cell takes the first such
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
//! **Memory.** Cells run on the ensemble engine in blocks of [`super::BLOCK_RUNS`] in row-major order
//! (a cell that ends unsettled is continued in the next free lane); each block is clustered as
//! soon as it is done and only each cell's label, amplitudes and integrated time are kept, so a
//! basin's memory is about 72 bytes a cell however long its runs.

use super::shard::{Divisible, ExperimentSpec};
use super::{
    settings, Completeness, Control, Estimate, Experiment, ExperimentError, ExperimentResult,
    ScanSetting, Table,
};
use crate::analysis::regime::Regime;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::{State, IC_A, PHI, PHI_DOT, STATE_NAMES, X};
use crate::simulation::{Ending, Run, RunSpec};

/// The longest period (in forcing periods) the basin signature looks for.
pub const MAX_PERIOD: usize = 16;

/// About how many pilot cells a basin with recurrence runs to find its periodic attractors.
pub const PILOT_CELLS: usize = 256;

/// How many whole cycles of an attractor's points a cell's sections follow before recurrence
/// labels it (see [`crate::ensemble::recurrence`]).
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
                    crate::output::number(self.from),
                    crate::output::number(self.to)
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
        })
    }
}

/// A checked basin, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Basin {
    spec: BasinSpec,
    run: Run,
}

/// One cell of the grid.
#[derive(Debug, Clone, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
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

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
enum Signature {
    Periodic {
        period: usize,
        points: Vec<State>,
    },
    NonPeriodic {
        regime: Regime,
        stats: [f64; 4],
    },
    /// Still on its way after every extension: not an attractor, one class for all such
    /// cells (their summary numbers say where the transient happens to be, not where it goes).
    Unsettled,
    Capsized,
    Diverged,
}

/// What a basin keeps of one cell's run until it is clustered: its signature (see the module
/// documentation), amplitudes, regime and integrated time. The unit of a sharded basin.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CellRun {
    signature: Signature,
    ended_at: f64,
    a1: f64,
    a2: f64,
    regime: Regime,
    period: Option<u32>,
    roll_excited: bool,
    extensions: u32,
    recognised: bool,
}

/// The smallest period `p ≤ MAX_PERIOD` with which the sections repeat within `tol`.
pub fn section_period(sections: &[State], tol: f64) -> Option<usize> {
    let n = sections.len();
    (1..=MAX_PERIOD.min(n / 2))
        .find(|&p| (p..n).all(|k| (sections[k] - sections[k - p]).amax() <= tol))
}

/// The cells a basin with recurrence runs first (see the module documentation): every
/// `stride`-th cell along both axes, about [`PILOT_CELLS`] of them, row-major indices in
/// increasing order.
fn pilot_cells(nu: usize, nv: usize) -> Vec<usize> {
    let stride = (((nu * nv) as f64 / PILOT_CELLS as f64).sqrt().ceil() as usize).max(1);
    let offset = stride / 2;
    let mut cells = Vec::new();
    for j in (offset.min(nv - 1)..nv).step_by(stride) {
        for i in (offset.min(nu - 1)..nu).step_by(stride) {
            cells.push(j * nu + i);
        }
    }
    cells
}

/// Whether a run is to be continued for another `t_end`: it completed, and its steady sections
/// do not repeat within `settle_tol`.
fn unsettled(d: &Diagnosis, settle_tol: f64) -> Option<State> {
    let secs: Vec<State> = d.sections.iter().map(|s| s.state).collect();
    match (d.outcome.ending, d.sections.last()) {
        (Ending::Completed, Some(last)) if section_period(&secs, settle_tol).is_none() => {
            Some(last.state)
        }
        _ => None,
    }
}

fn mirror(y: &State) -> State {
    let mut m = *y;
    m[PHI] = -m[PHI];
    m[PHI_DOT] = -m[PHI_DOT];
    m
}

impl Signature {
    fn of(d: &Diagnosis, tol: f64) -> Self {
        match d.outcome.ending {
            Ending::Capsized { .. } => return Signature::Capsized,
            Ending::Diverged { .. } => return Signature::Diverged,
            _ => {}
        }
        let secs: Vec<State> = d.sections.iter().map(|s| s.state).collect();
        let n = secs.len();
        if let Some(p) = section_period(&secs, tol) {
            return Signature::Periodic {
                period: p,
                points: secs[n - p..].to_vec(),
            };
        }
        if d.classification.regime == Regime::Transient {
            return Signature::Unsettled;
        }
        let mean = |i: usize| secs.iter().map(|y| y[i]).sum::<f64>() / n.max(1) as f64;
        Signature::NonPeriodic {
            regime: d.classification.regime,
            stats: [d.a1, d.a2, mean(X), mean(PHI)],
        }
    }

    fn mirrored(&self) -> Self {
        match self {
            Signature::Periodic { period, points } => Signature::Periodic {
                period: *period,
                points: points.iter().map(mirror).collect(),
            },
            Signature::NonPeriodic { regime, stats } => Signature::NonPeriodic {
                regime: *regime,
                stats: [stats[0], stats[1], stats[2], -stats[3]],
            },
            other => other.clone(),
        }
    }

    fn matches(&self, other: &Signature, tol: f64, rel: f64) -> bool {
        match (self, other) {
            (
                Signature::Periodic {
                    period: p,
                    points: a,
                },
                Signature::Periodic {
                    period: q,
                    points: b,
                },
            ) => {
                let covered = |a: &[State], b: &[State]| {
                    a.iter().all(|y| b.iter().any(|z| (y - z).amax() <= tol))
                };
                p == q && covered(a, b) && covered(b, a)
            }
            (
                Signature::NonPeriodic {
                    regime: r,
                    stats: s,
                },
                Signature::NonPeriodic {
                    regime: q,
                    stats: t,
                },
            ) => {
                let scale = s[0].max(s[1]).max(t[0]).max(t[1]).max(tol);
                r == q && s.iter().zip(t).all(|(a, b)| (a - b).abs() <= rel * scale)
            }
            (Signature::Unsettled, Signature::Unsettled) => true,
            (Signature::Capsized, Signature::Capsized) => true,
            (Signature::Diverged, Signature::Diverged) => true,
            _ => false,
        }
    }
}

struct Cluster {
    signature: Signature,
    mirror_of: Option<usize>,
    regime: Regime,
    period: Option<u32>,
    cells: usize,
    no_roll_cells: usize,
    sum_a1: f64,
    sum_a2: f64,
}

impl Cluster {
    fn mean_a1(&self) -> f64 {
        self.sum_a1 / self.cells.max(1) as f64
    }
    fn mean_a2(&self) -> f64 {
        self.sum_a2 / self.cells.max(1) as f64
    }
    fn no_roll(&self) -> bool {
        self.settled() && 2 * self.no_roll_cells > self.cells
    }
    fn settled(&self) -> bool {
        self.signature != Signature::Unsettled
    }
}

/// The attractors found so far, in the order they were found.
struct Clustering {
    clusters: Vec<Cluster>,
    tolerance: f64,
    relative_tolerance: f64,
}

impl Clustering {
    /// The cluster of a cell's run: the first whose signature matches, or a new one.
    fn label(&mut self, cell: &CellRun) -> usize {
        let (tol, rel) = (self.tolerance, self.relative_tolerance);
        let sig = &cell.signature;
        let found = self
            .clusters
            .iter()
            .position(|c| c.signature.matches(sig, tol, rel));
        let c = match found {
            Some(c) => c,
            None => {
                let mirrored = sig.mirrored();
                let mirror_of = self.clusters.iter().position(|c| {
                    c.mirror_of.is_none() && c.signature.matches(&mirrored, tol, rel)
                });
                self.clusters.push(Cluster {
                    signature: sig.clone(),
                    mirror_of,
                    regime: cell.regime,
                    period: cell.period,
                    cells: 0,
                    no_roll_cells: 0,
                    sum_a1: 0.0,
                    sum_a2: 0.0,
                });
                self.clusters.len() - 1
            }
        };
        let cluster = &mut self.clusters[c];
        cluster.cells += 1;
        cluster.no_roll_cells += usize::from(!cell.roll_excited);
        cluster.sum_a1 += cell.a1;
        cluster.sum_a2 += cell.a2;
        c
    }
}

/// A chunk of cells as the ensemble engine's job source: each cell's run, then the
/// continuations of those that end unsettled (before any new cell, so that cells finish soon).
struct Cells<'a> {
    basin: &'a Basin,
    /// Row-major indices of the cells.
    cells: &'a [usize],
    grid: (&'a [f64], &'a [f64]),
    /// Cells started so far.
    next: usize,
    /// Continuations waiting for a lane: the cell's position in the chunk, and its run.
    continued: Vec<(usize, Run)>,
    extensions: Vec<u32>,
    results: Vec<Option<CellRun>>,
    progress: &'a dyn super::Progress,
    /// With [`BasinSpec::recurrence`], outside the pilot cells: the pilot cells' attractors.
    known: Option<&'a PilotAttractors>,
}

impl crate::ensemble::Jobs for Cells<'_> {
    fn next(&mut self) -> Option<(usize, Run)> {
        if let Some(continued) = self.continued.pop() {
            return Some(continued);
        }
        let k = *self.cells.get(self.next)?;
        self.next += 1;
        let (us, vs) = self.grid;
        Some((
            self.next - 1,
            self.basin.run_at(us[k % us.len()], vs[k / us.len()]),
        ))
    }

    fn finish(&mut self, key: usize, d: Diagnosis) {
        let spec = &self.basin.spec;
        if let (Some(a), Some(known)) = (d.reached, self.known) {
            let extensions = self.extensions[key];
            let reference = &known.references[a];
            self.results[key] = Some(CellRun {
                signature: reference.signature.clone(),
                ended_at: f64::from(extensions) * spec.base.t_end + d.outcome.t_last,
                extensions,
                recognised: true,
                ..*reference
            });
            self.progress.point_done();
            return;
        }
        if self.extensions[key] < spec.max_extensions {
            if let Some(last) = unsettled(&d, spec.tolerance / 10.0) {
                self.extensions[key] += 1;
                self.continued.push((key, self.basin.run.starting_at(last)));
                return;
            }
        }
        let extensions = self.extensions[key];
        self.results[key] = Some(CellRun {
            signature: Signature::of(&d, spec.tolerance),
            ended_at: f64::from(extensions) * spec.base.t_end + d.outcome.t_last,
            a1: d.a1,
            a2: d.a2,
            regime: d.classification.regime,
            period: d.classification.period,
            roll_excited: d.classification.roll_excited,
            extensions,
            recognised: false,
        });
        self.progress.point_done();
    }

    fn known_attractors(&self) -> Option<&crate::ensemble::recurrence::KnownAttractors> {
        self.known.map(|k| &k.engine)
    }
}

/// The periodic attractors of a basin's pilot cells (see the module documentation), as the
/// engine labels cells with them and as such a cell's result is then given.
struct PilotAttractors {
    engine: crate::ensemble::recurrence::KnownAttractors,
    /// Per attractor, what a cell labelled with it gets: the signature, regime and period of
    /// the first pilot cell that reached it, the mean a1, a2 of the pilot cells that did, and
    /// roll excitation if most of them had it (the rules of the clustering).
    references: Vec<CellRun>,
}

impl PilotAttractors {
    /// The distinct periodic attractors of `runs`, in their order.
    fn of<'r>(runs: impl Iterator<Item = &'r CellRun>, spec: &BasinSpec) -> Self {
        let (tol, rel) = (spec.tolerance, spec.relative_tolerance);
        let mut references: Vec<CellRun> = Vec::new();
        // Per attractor: pilot cells, of them with roll excited, and the sums of a1, a2.
        let mut tallies: Vec<(usize, usize, f64, f64)> = Vec::new();
        for run in runs {
            if !matches!(run.signature, Signature::Periodic { .. }) {
                continue;
            }
            let found = references
                .iter()
                .position(|r| r.signature.matches(&run.signature, tol, rel));
            let a = found.unwrap_or_else(|| {
                references.push(CellRun {
                    signature: run.signature.clone(),
                    ..*run
                });
                tallies.push((0, 0, 0.0, 0.0));
                references.len() - 1
            });
            let t = &mut tallies[a];
            *t = (
                t.0 + 1,
                t.1 + usize::from(run.roll_excited),
                t.2 + run.a1,
                t.3 + run.a2,
            );
        }
        let mut cycles_of_points = Vec::new();
        for (r, &(n, excited, a1, a2)) in references.iter_mut().zip(&tallies) {
            r.a1 = a1 / n as f64;
            r.a2 = a2 / n as f64;
            r.roll_excited = 2 * excited > n;
            if let Signature::Periodic { points, .. } = &r.signature {
                cycles_of_points.push(points.clone());
            }
        }
        Self {
            engine: crate::ensemble::recurrence::KnownAttractors {
                cycles_of_points,
                radius: spec.tolerance,
                cycles: RECURRENCE_CYCLES,
            },
            references,
        }
    }
}

impl Basin {
    /// What it computes.
    pub fn spec(&self) -> &BasinSpec {
        &self.spec
    }

    /// Number of cells.
    pub fn planned(&self) -> usize {
        self.spec.u.points * self.spec.v.points
    }

    /// The run from cell `(u, v)` of the grid.
    pub fn run_at(&self, u: f64, v: f64) -> Run {
        self.run.starting_at(self.spec.initial(u, v))
    }

    /// Runs the cells `block` (row-major indices) on the ensemble engine, a cell whose run
    /// ends unsettled continued from its last section (see the module documentation) in the
    /// next free lane, up to `max_extensions` times.
    fn run_block(
        &self,
        indices: &[usize],
        grid: (&[f64], &[f64]),
        known: Option<&PilotAttractors>,
        ctl: &Control,
    ) -> Vec<Option<CellRun>> {
        crate::ensemble::in_chunks(
            indices,
            &self.spec.diagnostics,
            ctl,
            |cells| Cells {
                basin: self,
                cells,
                grid,
                next: 0,
                continued: Vec::new(),
                extensions: vec![0; cells.len()],
                results: (0..cells.len()).map(|_| None).collect(),
                progress: ctl.progress,
                known,
            },
            |cells| {
                // Cells a stop cut short or left unstarted are reported as done too.
                for _ in cells.results.iter().filter(|r| r.is_none()) {
                    ctl.progress.point_done();
                }
                cells.results
            },
        )
    }

    /// Runs the basin on rayon's current thread pool: cells in parallel, block by block,
    /// clustered in row-major order, so the result does not depend on the number of threads.
    pub fn run(&self, ctl: Control) -> BasinResult {
        let cells = (0..self.planned()).collect();
        self.result(&mut self.cell_runs(cells, &ctl, true))
    }

    /// Runs the cells `cells` (increasing row-major indices), block by block as the iterator
    /// is consumed; with recurrence, every pilot cell first (those not among `cells` too:
    /// their attractors label the others). Announces the runs to `ctl.progress` if
    /// `announce`.
    pub(crate) fn cell_runs<'a>(
        &'a self,
        cells: Vec<usize>,
        ctl: &'a Control<'a>,
        announce: bool,
    ) -> impl Iterator<Item = Option<CellRun>> + 'a {
        let spec = &self.spec;
        let (us, vs) = (spec.u.values(), spec.v.values());
        // With recurrence, the pilot cells first, at full length: their periodic attractors
        // label the other cells.
        let pilot = if spec.recurrence {
            pilot_cells(us.len(), vs.len())
        } else {
            Vec::new()
        };
        if announce {
            let others = pilot
                .iter()
                .filter(|k| cells.binary_search(k).is_err())
                .count();
            ctl.progress.add_planned((cells.len() + others) as u64);
        }
        let mut pilot_runs = self.run_block(&pilot, (&us, &vs), None, ctl);
        let known = spec
            .recurrence
            .then(|| PilotAttractors::of(pilot_runs.iter().flatten(), spec));
        let block = ctl.block;
        let blocks = (0..cells.len()).step_by(block);
        blocks.flat_map(move |start| {
            let block = &cells[start..(start + block).min(cells.len())];
            let others: Vec<usize> = block
                .iter()
                .copied()
                .filter(|k| pilot.binary_search(k).is_err())
                .collect();
            let mut runs = self
                .run_block(&others, (&us, &vs), known.as_ref(), ctl)
                .into_iter();
            block
                .iter()
                .map(|k| match pilot.binary_search(k) {
                    Ok(p) => pilot_runs[p].take(),
                    Err(_) => runs.next().flatten(),
                })
                .collect::<Vec<_>>()
        })
    }

    /// The basin from every cell's run, in row-major order (`None`: missing): the cells
    /// clustered in that order, the attractors renumbered.
    pub(crate) fn result(&self, runs: &mut dyn Iterator<Item = Option<CellRun>>) -> BasinResult {
        let spec = &self.spec;
        let planned = self.planned();
        let (us, vs) = (spec.u.values(), spec.v.values());
        let nu = us.len();
        let mut clustering = Clustering {
            clusters: Vec::new(),
            tolerance: spec.tolerance,
            relative_tolerance: spec.relative_tolerance,
        };
        let mut cells: Vec<BasinCell> = Vec::new();
        for (k, run) in runs.enumerate() {
            let Some(run) = run else { continue };
            let (i, j) = (k % nu, k / nu);
            cells.push(BasinCell {
                u: us[i],
                v: vs[j],
                i,
                j,
                attractor: clustering.label(&run),
                a2: run.a2,
                a1: run.a1,
                regime: run.regime,
                extensions: run.extensions,
                ended_at: run.ended_at,
                recognised: run.recognised,
            });
        }
        let clusters = clustering.clusters;

        // Renumber: no-roll first, then regime, period, a2.
        let rank = |r: Regime| match r {
            Regime::Periodic => 0,
            Regime::QuasiPeriodic => 1,
            Regime::Chaotic => 2,
            Regime::Transient => 3,
            Regime::Capsized => 4,
            Regime::Diverged => 5,
        };
        let mut order: Vec<usize> = (0..clusters.len()).collect();
        order.sort_by(|&a, &b| {
            let (ca, cb) = (&clusters[a], &clusters[b]);
            (!ca.settled())
                .cmp(&!cb.settled())
                .then((!ca.no_roll()).cmp(&!cb.no_roll()))
                .then(rank(ca.regime).cmp(&rank(cb.regime)))
                .then(ca.period.cmp(&cb.period))
                .then(ca.mean_a2().total_cmp(&cb.mean_a2()))
                .then(a.cmp(&b))
        });
        let mut new_id = vec![0; clusters.len()];
        for (id, &c) in order.iter().enumerate() {
            new_id[c] = id;
        }
        for cell in &mut cells {
            cell.attractor = new_id[cell.attractor];
        }
        let present = cells.len();
        let attractors = order
            .iter()
            .enumerate()
            .map(|(id, &c)| {
                attractor(
                    id,
                    &clusters[c],
                    clusters[c].mirror_of.map(|m| new_id[m]),
                    present,
                    spec.base.t_end * f64::from(1 + spec.max_extensions),
                )
            })
            .collect();
        BasinResult {
            spec: spec.clone(),
            cells,
            attractors,
            completeness: Completeness { planned, present },
        }
    }
}

fn attractor(
    id: usize,
    cl: &Cluster,
    mirror_of: Option<usize>,
    present: usize,
    longest: f64,
) -> Attractor {
    let (a1, a2) = (cl.mean_a1(), cl.mean_a2());
    let section_points = match &cl.signature {
        Signature::Periodic { points, .. } => points.clone(),
        _ => Vec::new(),
    };
    let kind = match (&cl.signature, cl.regime) {
        (Signature::Capsized, _) => "capsized".to_string(),
        (Signature::Diverged, _) => "diverged".to_string(),
        (Signature::Periodic { period, .. }, _) => format!("period-{period}"),
        (_, r) => r.to_string(),
    };
    let mut description = if !cl.settled() {
        format!("not settled by t = {longest} (transient), mean a2 = {a2:.4}, a1 = {a1:.4}")
    } else if cl.no_roll() {
        format!("no roll (a2 = 0), {kind}, a1 = {a1:.4}")
    } else {
        format!("{kind}, a2 = {a2:.4}, a1 = {a1:.4}")
    };
    if let Some(m) = mirror_of {
        description.push_str(&format!(", mirror (φ → −φ) of #{m}"));
    }
    Attractor {
        id,
        description,
        regime: cl.regime,
        period: match &cl.signature {
            Signature::Periodic { period, .. } => Some(*period as u32),
            _ => cl.period,
        },
        a1,
        a2,
        no_roll: cl.no_roll(),
        settled: cl.settled(),
        mirror_of,
        cells: cl.cells,
        fraction: cl.cells as f64 / present.max(1) as f64,
        section_points,
    }
}

impl Experiment for Basin {
    fn planned(&self) -> usize {
        Basin::planned(self)
    }

    fn estimate(&self) -> Estimate {
        let cells = self.planned() as f64;
        let steps_per_run = self.run.steps() as f64;
        let threads = rayon::current_num_threads() as f64;
        let in_flight = super::BLOCK_RUNS as f64
            * (std::mem::size_of::<Option<CellRun>>() + MAX_PERIOD * std::mem::size_of::<State>())
                as f64
            + threads * super::diagnosis_bytes(&self.spec.diagnostics, &self.run);
        Estimate {
            runs: cells as u64,
            steps: cells * steps_per_run * f64::from(1 + self.spec.max_extensions),
            bytes: cells * std::mem::size_of::<BasinCell>() as f64 + in_flight,
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        &["attractors"]
    }

    fn run_boxed(&self, ctl: Control) -> Box<dyn ExperimentResult> {
        Box::new(self.run(ctl))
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

    fn assemble(
        &self,
        units: &mut dyn Iterator<Item = Option<CellRun>>,
    ) -> Box<dyn ExperimentResult> {
        Box::new(self.result(units))
    }
}

impl BasinResult {
    /// The display colour of each attractor, by id, shared by the PNG and the recording: the
    /// no-roll attractor yellow (as in the paper), capsize black, divergence grey, and the roll
    /// attractors from a fixed palette in the order of their ids.
    pub fn attractor_colours(&self) -> Vec<[u8; 3]> {
        const ROLL: [[u8; 3]; 8] = [
            [25, 55, 140],
            [200, 30, 30],
            [30, 140, 60],
            [120, 50, 160],
            [0, 150, 170],
            [230, 120, 0],
            [140, 90, 50],
            [220, 90, 170],
        ];
        let mut roll_rank = 0;
        self.attractors
            .iter()
            .map(|a| {
                if !a.settled {
                    [200, 200, 200]
                } else if a.no_roll {
                    [255, 221, 0]
                } else if a.regime == Regime::Capsized {
                    [0, 0, 0]
                } else if a.regime == Regime::Diverged {
                    [128, 128, 128]
                } else {
                    roll_rank += 1;
                    ROLL[(roll_rank - 1) % ROLL.len()]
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
                "basins of attraction in ({}, {}) — {}; {}; {}",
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
        use crate::output::{number, optional};
        let grid = Table {
            companion: None,
            header: vec!["u", "v", "attractor", "a2", "regime", "ended_at"],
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
            header: vec![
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
            ],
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

    #[cfg(feature = "figures")]
    fn figure(&self) -> Result<crate::figures::Figure, crate::figures::FigureError> {
        crate::figures::draw_basin(self, &self.title())
    }

    #[cfg(feature = "recording")]
    fn record(&self, rec: &rerun::RecordingStream) -> rerun::RecordingStreamResult<()> {
        crate::recording::results::log_basin(rec, self)
    }

    #[cfg(feature = "recording")]
    fn layout(&self) -> crate::recording::blueprint::ExperimentLayout {
        crate::recording::results::basin_layout()
    }
}

/// The symbol of a state coordinate as an initial value, for axis labels and titles
/// (`x(0)`, `φ(0)`).
pub fn coordinate_symbol(coord: usize) -> &'static str {
    ["x(0)", "ẋ(0)", "φ(0)", "dφ/dt(0)"][coord]
}

#[cfg(test)]
mod signature_tests {
    use super::*;

    fn periodic(points: &[[f64; 4]]) -> Signature {
        Signature::Periodic {
            period: points.len(),
            points: points.iter().map(|p| State::from(*p)).collect(),
        }
    }

    #[test]
    fn period_two_orbit_matches_in_either_phase() {
        let a = periodic(&[[0.15, 0.06, 0.27, 0.016], [0.15, 0.06, -0.27, -0.016]]);
        let b = periodic(&[
            [0.1502, 0.06, -0.2705, -0.016],
            [0.1501, 0.06, 0.2702, 0.016],
        ]);
        assert!(a.matches(&b, 0.01, 0.1));
        // A period-2 roll orbit is its own mirror image.
        assert!(a.matches(&a.mirrored(), 0.01, 0.1));
        // A different orbit does not match.
        let c = periodic(&[[-0.05, 0.003, 0.0, 0.0]]);
        assert!(!a.matches(&c, 0.01, 0.1));
    }

    #[test]
    fn asymmetric_orbits_have_distinct_mirror_twins() {
        let a = periodic(&[[0.1, 0.0, 0.3, 0.05]]);
        let m = periodic(&[[0.1, 0.0, -0.3, -0.05]]);
        assert!(!a.matches(&m, 0.01, 0.1));
        assert!(a.mirrored().matches(&m, 0.01, 0.1));
        let chaos = Signature::NonPeriodic {
            regime: Regime::Chaotic,
            stats: [0.3, 0.8, 0.01, 0.2],
        };
        let twin = Signature::NonPeriodic {
            regime: Regime::Chaotic,
            stats: [0.31, 0.79, 0.012, -0.21],
        };
        assert!(!chaos.matches(&twin, 0.01, 0.1));
        assert!(chaos.mirrored().matches(&twin, 0.01, 0.1));
    }

    #[test]
    fn section_period_finds_the_smallest() {
        let s: Vec<State> = (0..20)
            .map(|k| State::new(0.1, 0.0, if k % 2 == 0 { 0.2 } else { -0.2 }, 0.0))
            .collect();
        assert_eq!(section_period(&s, 1e-3), Some(2));
        let q: Vec<State> = (0..40)
            .map(|k| State::new((k as f64 * 0.7).sin(), 0.0, 0.0, 0.0))
            .collect();
        assert_eq!(section_period(&q, 1e-3), None);
    }
}
