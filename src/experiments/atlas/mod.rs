//! Parameter atlases: the regime, period and amplitudes over a grid of two parameters (for
//! example ω2 × f1: where roll is excited, where the motion is chaotic), from each initial
//! condition.
//!
//! Every cell is a run of the paper's protocol at its two parameter values, diagnosed on the
//! ensemble engine as a sweep's points are: a column of the atlas is the sweep of its
//! parameter at that value of the other, point for point. With tracked rows
//! ([`AtlasSpec::tracked_rows`]) each row is a tracking pass along the horizontal parameter,
//! each cell started from its left neighbour's final state, as `sweep --continuation up` does
//! (the rows run side by side).

#[cfg(feature = "cli")]
pub(crate) mod command;
#[cfg(feature = "figures")]
mod figure;
#[cfg(feature = "recording")]
mod recording;

use super::runs::{run_points, settled_exponent, RunPoints, Schedule};
use super::tracking::{Pass, PassPoint, ROLL_SEED};
use super::ScanSetting;
use super::{settings, ExperimentError, ExperimentResult, ExperimentSpec, NamedIc, ParamRange};
use crate::analysis::regime::Regime;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::ship::ShipSpec;
use crate::simulation::{ModelChoice, Run, RunSpec};
use crate::work::{columns, number, optional, Completeness, Table};

/// What an atlas computes, unchecked; [`AtlasSpec::validate`] checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AtlasSpec {
    /// Parameters and run settings; the two axes' parameters are set per cell.
    pub base: RunSpec,
    /// The horizontal axis: a parameter and its values.
    pub x: ParamRange,
    /// The vertical axis.
    pub y: ParamRange,
    /// The initial conditions (every cell of an independent atlas runs from each; a
    /// tracked row starts from each).
    pub ics: Vec<NamedIc>,
    /// Track the attractor along each row: every cell from its left neighbour's final state.
    #[serde(rename = "continued_rows")]
    pub tracked_rows: bool,
    /// Extra diagnostics (the largest Lyapunov exponent).
    pub diagnostics: DiagnosticsOptions,
    /// The figure title, if not the default one.
    pub title: Option<String>,
    /// The ship whose runs these are, its righting curve and roll damping in place of the
    /// pendulum's (`None`: the paper's pendulum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ship: Option<ShipSpec>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since the atlas classifies its cells by their stroboscopic sections (`None`: the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

/// A checked atlas, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Atlas {
    spec: AtlasSpec,
    /// The run from each IC at the base parameters.
    starts: Vec<Run>,
    /// The two axes' values.
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// The model of the runs.
    model: ModelChoice,
}

/// One cell of an atlas, from one initial condition.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AtlasCell {
    /// The horizontal parameter's value.
    pub x: f64,
    /// The vertical parameter's value.
    pub y: f64,
    /// Column index.
    pub i: usize,
    /// Row index.
    pub j: usize,
    /// The initial condition's label.
    pub ic: String,
    /// Pitch amplitude over the steady window.
    pub a1: f64,
    /// Roll amplitude over the steady window.
    pub a2: f64,
    /// The regime of the steady motion.
    pub regime: Regime,
    /// The period, in forcing periods, of periodic motion.
    pub period: Option<u32>,
    /// Whether roll is excited.
    pub roll_excited: bool,
    /// The largest Lyapunov exponent, when asked for.
    pub lyapunov: Option<f64>,
    /// How far it is from converged: half the difference of its estimates over the steady
    /// window's two halves.
    #[serde(default)]
    pub lyapunov_uncertainty: Option<f64>,
    /// With the exponent, for a cell that settled on a periodic orbit: the orbit's Floquet
    /// exponent (Newton from the run's last section), what the exponent converges to.
    #[serde(default)]
    pub floquet_exponent: Option<f64>,
}

/// The cells of an atlas.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AtlasResult {
    /// What was computed.
    pub spec: AtlasSpec,
    /// The cells present: by IC, then row (j), then column (i).
    pub cells: Vec<AtlasCell>,
    /// Planned and present cells.
    pub completeness: Completeness,
}

impl AtlasSpec {
    /// An atlas over `x × y` from ICs A and B, independent cells.
    pub fn new(base: RunSpec, x: ParamRange, y: ParamRange) -> Self {
        Self {
            base,
            x,
            y,
            ics: NamedIc::paper(),
            tracked_rows: false,
            diagnostics: DiagnosticsOptions::default(),
            title: None,
            ship: None,
            sea: None,
        }
    }

    /// Checks the axes (two different parameters, valid runs at the four corners) and the
    /// initial conditions.
    pub fn validate(&self) -> Result<Atlas, ExperimentError> {
        ExperimentError::periodic_only(
            "atlas",
            "stroboscopic sections for each cell's early stop and regime by period",
            self.sea.as_ref(),
        )?;
        if self.x.param == self.y.param {
            return Err(ExperimentError::setting(
                ScanSetting::Axes,
                format!("{} and {}", self.x.param, self.y.param),
                "the two axes need two different parameters",
            ));
        }
        self.x.check(&self.base)?;
        self.y.check(&self.base)?;
        for x in [self.x.from, self.x.to] {
            for y in [self.y.from, self.y.to] {
                RunSpec {
                    params: self.base.params.with(self.x.param, x).with(self.y.param, y),
                    ..self.base
                }
                .validate()?;
            }
        }
        if self.ics.is_empty() {
            return Err(ExperimentError::setting(
                ScanSetting::InitialConditions,
                "(none)",
                "an atlas needs at least one initial condition",
            ));
        }
        let starts = self
            .ics
            .iter()
            .map(|ic| {
                RunSpec {
                    initial: ic.state,
                    ..self.base
                }
                .validate()
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Atlas {
            spec: self.clone(),
            starts,
            xs: self.x.values(),
            ys: self.y.values(),
            model: ModelChoice::of(self.ship.as_ref()),
        })
    }
}

/// The kinds of motion an atlas tells apart, in legend order, with their colours: periodic
/// motion by period (period 1, below the roll tongue, light blue; period 2, roll at Ω/2,
/// dark blue; period 4, yellow; others, pink), then the other regimes in their usual colours.
pub const MOTION_CLASSES: [([u8; 3], &str); 9] = [
    ([160, 200, 240], "periodic, period 1"),
    ([40, 80, 190], "periodic, period 2"),
    ([245, 215, 60], "periodic, period 4"),
    ([220, 130, 200], "periodic, other period"),
    ([30, 150, 60], "quasi-periodic"),
    ([215, 40, 40], "chaotic"),
    ([240, 140, 0], "transient"),
    ([0, 0, 0], "capsized"),
    ([140, 140, 140], "diverged"),
];

impl AtlasCell {
    /// The kind of its motion: an index into [`MOTION_CLASSES`].
    pub fn class(&self) -> usize {
        match (self.regime, self.period) {
            (Regime::Periodic, Some(1)) => 0,
            (Regime::Periodic, Some(2)) => 1,
            (Regime::Periodic, Some(4)) => 2,
            (Regime::Periodic, _) => 3,
            (Regime::QuasiPeriodic, _) => 4,
            (Regime::Chaotic, _) => 5,
            (Regime::Transient, _) => 6,
            (Regime::Capsized, _) => 7,
            (Regime::Diverged, _) => 8,
        }
    }

    fn new(atlas: &Atlas, (i, j): (usize, usize), ic: usize, d: &Diagnosis) -> Self {
        let s = &atlas.spec;
        let run = atlas.starts[ic]
            .at(s.x.param, atlas.xs[i])
            .at(s.y.param, atlas.ys[j]);
        let floquet_exponent = settled_exponent(atlas.model, &run, d);
        Self {
            x: atlas.xs[i],
            y: atlas.ys[j],
            i,
            j,
            ic: atlas.spec.ics[ic].label.clone(),
            a1: d.a1,
            a2: d.a2,
            regime: d.classification.regime,
            period: d.classification.period,
            roll_excited: d.classification.roll_excited,
            lyapunov: d.lyapunov,
            lyapunov_uncertainty: d.lyapunov_convergence.map(|c| c.uncertainty()),
            floquet_exponent,
        }
    }
}

impl Atlas {
    /// What it computes.
    pub fn spec(&self) -> &AtlasSpec {
        &self.spec
    }

    /// The run of cell `(i, j)` from IC `ic`.
    pub fn run_at(&self, i: usize, j: usize, ic: usize) -> Run {
        let s = &self.spec;
        self.starts[ic]
            .at(s.x.param, self.xs[i])
            .at(s.y.param, self.ys[j])
    }

    /// Column, row and IC of independent run `index` (by IC, then row, then column).
    fn cell_of(&self, index: usize) -> (usize, usize, usize) {
        let (nx, ny) = (self.spec.x.points, self.spec.y.points);
        (index % nx, (index / nx) % ny, index / (nx * ny))
    }
}

run_points!(Atlas, AtlasCell, AtlasResult);

/// The runs of an independent atlas are its cells (by IC, then row, then column); the passes
/// of one with tracked rows its rows (by IC, then row).
impl RunPoints for Atlas {
    type Point = AtlasCell;
    type Result = AtlasResult;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Atlas(self.spec.clone())
    }

    fn schedule(&self) -> Schedule {
        let s = &self.spec;
        let rows = s.y.points * s.ics.len();
        if s.tracked_rows {
            Schedule::Passes {
                passes: rows,
                length: s.x.points,
            }
        } else {
            Schedule::Independent {
                runs: rows * s.x.points,
            }
        }
    }

    fn diagnostics(&self) -> DiagnosticsOptions {
        self.spec.diagnostics
    }

    fn model(&self) -> ModelChoice {
        self.model
    }

    fn typical_run(&self) -> &Run {
        &self.starts[0]
    }

    fn run_of(&self, index: usize) -> Run {
        let (i, j, ic) = self.cell_of(index);
        self.run_at(i, j, ic)
    }

    fn point_of(&self, index: usize, _run: &Run, diagnosis: &Diagnosis) -> AtlasCell {
        let (i, j, ic) = self.cell_of(index);
        AtlasCell::new(self, (i, j), ic, diagnosis)
    }

    fn pass(&self, row: usize) -> Pass {
        let s = &self.spec;
        Pass {
            first: self.starts[row / s.y.points].at(s.y.param, self.ys[row % s.y.points]),
            param: s.x.param,
            values: self.xs.clone(),
            roll_seed: ROLL_SEED,
        }
    }

    fn pass_point(&self, row: usize, i: usize, point: &PassPoint) -> AtlasCell {
        let ny = self.spec.y.points;
        AtlasCell::new(self, (i, row % ny), row / ny, &point.diagnosis)
    }

    fn assemble(&self, cells: Vec<AtlasCell>, completeness: Completeness) -> AtlasResult {
        AtlasResult {
            spec: self.spec.clone(),
            cells,
            completeness,
        }
    }
}

impl AtlasResult {
    /// The labels of the ICs, in the spec's order.
    pub fn labels(&self) -> Vec<&str> {
        self.spec.ics.iter().map(|ic| ic.label.as_str()).collect()
    }

    /// The cells of one IC.
    pub fn of<'a>(&'a self, ic: &'a str) -> impl Iterator<Item = &'a AtlasCell> + 'a {
        self.cells.iter().filter(move |c| c.ic == ic)
    }
}

impl ExperimentResult for AtlasResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        s.title.clone().unwrap_or_else(|| {
            format!(
                "atlas of the regimes{} over ({}, {}){} — {}; {}",
                super::range::of_ship(s.ship.as_ref()),
                s.x.param.symbol(),
                s.y.param.symbol(),
                if s.tracked_rows {
                    ", rows continued"
                } else {
                    ""
                },
                s.base.params.except(&[s.x.param, s.y.param]),
                settings(&s.base)
            )
        })
    }

    /// `x,y,ic,a1,a2,regime,period[,lyapunov,lyapunov_uncertainty,floquet_exponent]`, a row
    /// per cell and IC.
    fn tables(&self) -> Vec<Table<'_>> {
        let lyapunov = self.spec.diagnostics.lyapunov;
        let mut header = columns(&["x", "y", "ic", "a1", "a2", "regime", "period"]);
        if lyapunov {
            header.extend(columns(&[
                "lyapunov",
                "lyapunov_uncertainty",
                "floquet_exponent",
            ]));
        }
        vec![Table {
            companion: None,
            header,
            rows: Box::new(self.cells.iter().map(move |c| {
                let mut row = vec![
                    number(c.x),
                    number(c.y),
                    c.ic.clone(),
                    number(c.a1),
                    number(c.a2),
                    c.regime.to_string(),
                    optional(c.period),
                ];
                if lyapunov {
                    row.push(c.lyapunov.map_or_else(String::new, number));
                    row.push(optional(c.lyapunov_uncertainty.map(number)));
                    row.push(optional(c.floquet_exponent.map(number)));
                }
                row
            })),
        }]
    }
}
