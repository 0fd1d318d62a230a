//! One preset per panel of the paper's figures, with the parameters of
//! `docs/MODEL.md` (ω1 = 1, f2 = 0, c1 = c2 = 0.005, T = 3000, dt = 0.01, steady window
//! the last tenth, unless a panel says otherwise).
//!
//! | preset | experiment | resolution |
//! | --- | --- | --- |
//! | fig1a–d | a1, a2 vs ω2 ∈ [0.40, 0.60], Ω = 1.04, f1 = 0.004 / 0.006 / 0.008 / 0.02, ICs A, B | 81 values × 2 ICs |
//! | fig2a–c | basin in (x(0), φ(0)) ∈ [−0.6, 0.6]², ẋ(0), φ̇(0) of IC A; ω2 = 0.46, Ω = 1.04, f1 = 0.002 / 0.004 / 0.008 | 40 × 40 cells |
//! | fig3, fig4, fig5 | time series at (ω2, f1) = (0.51, 0.004), (0.54, 0.008), (0.47, 0.02), Ω = 1.04, IC A | dt = 0.01, sampled every 0.1 |
//! | fig6a–d | a1, a2 vs Ω ∈ [0.90, 1.10], ω2 = 0.51, f1 = 0.001 / 0.003 / 0.006 / 0.02, ICs A, B | 81 values × 2 ICs |
//! | fig7 | time series, ω2 = 0.51, Ω = 1.007, f1 = 0.02, T = 20000, IC A | last 2000 time units kept |
//! | fig8 | bifurcation x, φ vs f1 ∈ [0, 0.03], ω2 = 0.51, Ω = 0.96, IC A, no continuation | 121 values |
//! | fig9a–c | a2 vs c1 ∈ [0.001, 0.05] for f1 = 0.002, 0.005, 0.01, 0.02; ω2 = 0.51; (Ω, c2) = (1.02, 0.003), (0.96, 0.003), (0.96, 0.03); IC A | 61 values × 4 f1 |
//! | fig10a–c | a1, a2 vs ω2 ∈ [0.40, 0.60], Ω = 1.1; (c, f1) = (0.005, 0.008), (0.005, 0.02), (0.002, 0.02) with c = c1 = c2; ICs A, B | 81 values × 2 ICs |
//! | fig11a–c | a1, a2 vs Ω ∈ [0.90, 1.10], ω2 = 0.4, f1 = 0.001 / 0.003 / 0.01; ICs A, B | 81 values × 2 ICs |
//!
//! Choices where the paper is silent: fig 2's plane and window (the paper names neither; the
//! window [−0.6, 0.6]² holds IC A and IC B and shows both the central no-roll basin and the
//! interleaved region around it), fig 9's f1 values and c1 range (the OCR lost them: four
//! forcings from small to large, and c1 from well below to ten times the paper's 0.005) and
//! fig 9's single IC A. The resolutions keep `paper all` to about 20 s on a 2-core machine
//! (on the ensemble engine a run of T = 3000 takes about 4 ms of a core): ≈ 8000 runs in all,
//! most of them in the basins (whose unsettled cells are run on, see [`super::basin`]).
//! `resolution` in [`PresetOptions`] changes them; `full_length` turns the early stop off.

#[cfg(feature = "cli")]
pub(crate) mod command;
mod presets;
#[cfg(test)]
mod tests;

use super::{AnyExperiment, ExperimentError, ExperimentResult, ScanSetting};
use crate::work::{Control, Estimate};
use presets::PANELS;
use std::time::{Duration, Instant};

/// Default resolutions of the presets.
pub const SWEEP_POINTS: usize = 81;
/// Values per curve of fig 9.
pub const FAMILY_POINTS: usize = 61;
/// Cells per side of the fig 2 basins.
pub const BASIN_CELLS: usize = 40;
/// Values of the fig 8 bifurcation diagram.
pub const BIFURCATION_POINTS: usize = 121;

/// A preset's id and what it shows, for `paper --list`.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetInfo {
    /// The id (`fig1a`, …).
    pub id: &'static str,
    /// One line: what the panel shows, with its parameters.
    pub description: String,
}

/// One panel of the paper, checked and ready to run.
pub struct Preset {
    /// The id (`fig1a`, …).
    pub id: &'static str,
    /// Whether it is the panel's continuation variant ([`PresetOptions::continuation`]).
    pub continuation: bool,
    /// One line for `paper --list`.
    pub description: String,
    /// What to compute.
    pub experiment: Box<dyn AnyExperiment + Send>,
}

/// A preset's result.
pub struct PresetResult {
    /// The preset's id.
    pub id: &'static str,
    /// The experiment's result.
    pub result: Box<dyn ExperimentResult>,
    /// Wall time of the run.
    pub elapsed: Duration,
}

/// Every preset id, in the paper's order.
pub fn ids() -> impl Iterator<Item = &'static str> {
    PANELS.iter().map(|panel| panel.id)
}

/// The presets with a continuation variant: the response curves in ω2 and Ω of the paper's
/// resonance (figs 1 and 6).
pub fn with_continuation() -> impl Iterator<Item = &'static str> {
    PANELS
        .iter()
        .filter(|panel| panel.has_continuation())
        .map(|panel| panel.id)
}

/// The list for `paper --list`: every preset's id and one line of description.
pub fn list() -> Vec<PresetInfo> {
    PANELS
        .iter()
        .map(|panel| PresetInfo {
            id: panel.id,
            description: panel.description(),
        })
        .collect()
}

/// How the presets are run, beyond their own settings. The default: each preset's own
/// resolution, with the early stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PresetOptions {
    /// If given, replaces each preset's own resolution: values per sweep, family member and
    /// bifurcation diagram, and cells per basin side (time series have none).
    pub resolution: Option<usize>,
    /// Run every point to `T`, as the paper does, instead of ending runs that have converged
    /// on a periodic orbit (see [`crate::analysis::DiagnosticsOptions::early_stop`]).
    pub full_length: bool,
    /// The response curves' variant (figs 1 and 6, [`with_continuation`]): the periodic
    /// orbits continued over the panel's range from the no-roll orbit, stable and unstable,
    /// with the panel's runs drawn over them.
    pub continuation: bool,
}

/// The preset with this id (`fig1a` … `fig11c`), checked, run as `options` say.
pub fn preset(id: &str, options: &PresetOptions) -> Result<Preset, ExperimentError> {
    let panel = PANELS
        .iter()
        .find(|panel| panel.id == id)
        .ok_or_else(|| ExperimentError::UnknownPreset(id.to_string()))?;
    if let Some(n) = options.resolution {
        if n < 2 {
            return Err(ExperimentError::setting(
                ScanSetting::Resolution,
                n,
                "must be at least 2",
            ));
        }
    }
    if options.continuation && !panel.has_continuation() {
        return Err(ExperimentError::NoContinuation(id.to_string()));
    }
    Ok(Preset {
        id: panel.id,
        continuation: options.continuation,
        description: panel.description(),
        experiment: panel.experiment(options)?,
    })
}

impl Preset {
    /// The stem of its output files: the id, with `-continuation` for the continuation
    /// variant.
    pub fn output_name(&self) -> String {
        if self.continuation {
            format!("{}-continuation", self.id)
        } else {
            self.id.to_owned()
        }
    }

    /// Number of runs planned.
    pub fn planned(&self) -> usize {
        self.experiment.planned()
    }

    /// What it will cost.
    pub fn estimate(&self) -> Estimate {
        self.experiment.estimate()
    }

    /// Runs the preset on rayon's current pool.
    pub fn run(&self, ctl: Control) -> PresetResult {
        let start = Instant::now();
        let result = self.experiment.run_any(ctl);
        PresetResult {
            id: self.id,
            result,
            elapsed: start.elapsed(),
        }
    }
}
