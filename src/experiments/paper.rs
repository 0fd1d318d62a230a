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

use super::basin::BasinSpec;
use super::bifurcation::BifurcationSpec;
use super::family::SweepFamilySpec;
use super::orbit_continuation::OrbitContinuationSpec;
use super::sweep::SweepSpec;
use super::timeseries::TimeSeriesSpec;
use super::{
    Control, Estimate, Experiment, ExperimentError, ExperimentResult, NamedIc, ParamRange,
    ScanSetting,
};
use crate::model::{Param, Params, State, IC_A};
use crate::simulation::RunSpec;
use std::time::{Duration, Instant};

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
    pub experiment: Box<dyn Experiment + Send>,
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
pub const IDS: [&str; 25] = [
    "fig1a", "fig1b", "fig1c", "fig1d", "fig2a", "fig2b", "fig2c", "fig3", "fig4", "fig5", "fig6a",
    "fig6b", "fig6c", "fig6d", "fig7", "fig8", "fig9a", "fig9b", "fig9c", "fig10a", "fig10b",
    "fig10c", "fig11a", "fig11b", "fig11c",
];

/// Default resolutions of the presets.
pub const SWEEP_POINTS: usize = 81;
/// Values per curve of fig 9.
pub const FAMILY_POINTS: usize = 61;
/// Cells per side of the fig 2 basins.
pub const BASIN_CELLS: usize = 40;
/// Values of the fig 8 bifurcation diagram.
pub const BIFURCATION_POINTS: usize = 121;

fn params(omega2: f64, omega: f64, f1: f64, c: f64) -> Params {
    Params {
        omega1: 1.0,
        omega2,
        c1: c,
        c2: c,
        f1,
        f2: 0.0,
        omega,
    }
}

fn paper_run(p: Params) -> RunSpec {
    RunSpec::paper(p, State::from(IC_A))
}

/// The list for `paper --list`: every preset's id and one line of description.
pub fn list() -> Vec<PresetInfo> {
    IDS.iter()
        .map(|id| {
            let (description, _) =
                table(id, &PresetOptions::default()).expect("every listed id is a preset");
            PresetInfo { id, description }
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
    /// The response curves' variant (figs 1 and 6, [`WITH_CONTINUATION`]): the periodic
    /// orbits continued over the panel's range from the no-roll orbit, stable and unstable,
    /// with the panel's runs drawn over them.
    pub continuation: bool,
}

/// The presets with a continuation variant: the response curves in ω2 and Ω of the paper's
/// resonance (figs 1 and 6).
pub const WITH_CONTINUATION: [&str; 8] = [
    "fig1a", "fig1b", "fig1c", "fig1d", "fig6a", "fig6b", "fig6c", "fig6d",
];

/// The preset with this id (`fig1a` … `fig11c`), checked, run as `options` say.
pub fn preset(id: &str, options: &PresetOptions) -> Result<Preset, ExperimentError> {
    let id: &'static str = IDS
        .iter()
        .copied()
        .find(|i| *i == id)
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
    if options.continuation && !WITH_CONTINUATION.contains(&id) {
        return Err(ExperimentError::NoContinuation(id.to_string()));
    }
    let (description, experiment) = table(id, options)?;
    Ok(Preset {
        id,
        continuation: options.continuation,
        description,
        experiment,
    })
}

fn boxed<E: Experiment + Send + 'static>(experiment: E) -> Box<dyn Experiment + Send> {
    Box::new(experiment)
}

/// The preset table: each panel's description and experiment.
fn table(
    id: &str,
    options: &PresetOptions,
) -> Result<(String, Box<dyn Experiment + Send>), ExperimentError> {
    let early_stop = !options.full_length;
    let letter = id.chars().last().filter(|c| c.is_ascii_lowercase());
    let fig: String = id[3..].chars().take_while(|c| c.is_ascii_digit()).collect();
    let idx = letter.map(|c| (c as u8 - b'a') as usize).unwrap_or(0);
    let letter = letter.map(String::from).unwrap_or_default();
    let points = |default: usize| options.resolution.unwrap_or(default);
    let tail = "T = 3000, ICs A (•) and B (○)";
    let sweep_spec = |p: Params, param: Param, from: f64, to: f64, title: String| {
        let mut spec = SweepSpec::new(
            paper_run(p),
            ParamRange::new(param, from, to, points(SWEEP_POINTS)),
        );
        spec.title = Some(title);
        spec.diagnostics.early_stop = early_stop;
        spec
    };
    let sweep = |p: Params, param: Param, from: f64, to: f64, title: String| {
        sweep_spec(p, param, from, to, title).validate()
    };
    // Figs 1 and 6: the sweep, or (with `continuation`) the continuation with the sweep.
    let response = |p: Params, param: Param, from: f64, to: f64, title: String| {
        if !options.continuation {
            return Ok(boxed(sweep(p, param, from, to, title)?));
        }
        let (panel, rest) = title.split_once(": ").unwrap_or(("", &title));
        let (_, fixed) = rest.split_once(" — ").unwrap_or(("", rest));
        let mut spec = OrbitContinuationSpec::new(paper_run(p.with(param, from)), param, from, to);
        spec.title = Some(format!(
            "{panel}: periodic orbits continued in {}, the paper's runs in grey — {fixed}",
            param.symbol()
        ));
        spec.sweep = Some(sweep_spec(p, param, from, to, title));
        Ok::<_, ExperimentError>(boxed(spec.validate()?))
    };
    let (w2, om, f1n, c1n, c2n) = (Param::Omega2, Param::Omega, Param::F1, Param::C1, Param::C2);
    Ok(match fig.as_str() {
        "1" => {
            let f1 = [0.004, 0.006, 0.008, 0.02][idx];
            let p = params(0.5, 1.04, f1, 0.005);
            (
                format!("a1, a2 vs {w2} in [0.40, 0.60], {om} = 1.04, {f1n} = {f1}, ICs A and B"),
                response(
                    p,
                    Param::Omega2,
                    0.40,
                    0.60,
                    format!(
                        "Fig. 1{letter}: a₁, a₂ vs ω₂ — {}; {tail}",
                        p.except(&[Param::Omega2])
                    ),
                )?,
            )
        }
        "2" => {
            let f1 = [0.002, 0.004, 0.008][idx];
            let p = params(0.46, 1.04, f1, 0.005);
            let cells = points(BASIN_CELLS);
            let mut spec =
                BasinSpec::paper_plane(paper_run(p), (-0.6, 0.6), (-0.6, 0.6), cells, cells);
            spec.diagnostics.early_stop = early_stop;
            spec.title = Some(format!(
                "Fig. 2{letter}: basins of attraction in the plane (x(0), φ(0)) — {p}; T = 3000; \
                 ẋ(0) = 0.04, dφ/dt(0) = 0.02 (those of IC A)"
            ));
            (
                format!("basins in (x(0), phi(0)), {w2} = 0.46, {om} = 1.04, {f1n} = {f1}"),
                boxed(spec.validate()?),
            )
        }
        "3" | "4" | "5" | "7" => {
            let (omega2, omega, f1, t_end, from, what) = match fig.as_str() {
                "3" => (0.51, 1.04, 0.004, 3000.0, 2800.0, "periodic response"),
                "4" => (0.54, 1.04, 0.008, 3000.0, 0.0, "slowly decaying beating"),
                "5" => (0.47, 1.04, 0.02, 3000.0, 2000.0, "chaotic response"),
                _ => (
                    0.51,
                    1.007,
                    0.02,
                    20000.0,
                    18000.0,
                    "chaotic response, T = 20000",
                ),
            };
            let p = params(omega2, omega, f1, 0.005);
            let run = RunSpec {
                t_end,
                ..paper_run(p)
            };
            let mut spec = TimeSeriesSpec::new(run, 0.1);
            spec.record_from = from;
            spec.title = Some(format!("Fig. {fig}: {what} — {p}; IC A, T = {t_end}"));
            (
                format!(
                    "time series x(t), phi(t): {what}; {w2} = {omega2}, {om} = {omega}, {f1n} = {f1}"
                ),
                boxed(spec.validate()?),
            )
        }
        "6" => {
            let f1 = [0.001, 0.003, 0.006, 0.02][idx];
            let p = params(0.51, 1.0, f1, 0.005);
            (
                format!("a1, a2 vs {om} in [0.90, 1.10], {w2} = 0.51, {f1n} = {f1}, ICs A and B"),
                response(
                    p,
                    Param::Omega,
                    0.90,
                    1.10,
                    format!(
                        "Fig. 6{letter}: a₁, a₂ vs Ω — {}; {tail}",
                        p.except(&[Param::Omega])
                    ),
                )?,
            )
        }
        "8" => {
            let p = params(0.51, 0.96, 0.0, 0.005);
            let mut spec = BifurcationSpec::new(
                paper_run(p),
                ParamRange::new(Param::F1, 0.0, 0.03, points(BIFURCATION_POINTS)),
            );
            spec.early_stop = early_stop;
            spec.title = Some(format!(
                "Fig. 8: stroboscopic x and φ vs f₁ (t = k·2π/Ω) — {}; IC A, T = 3000",
                p.except(&[Param::F1])
            ));
            (
                format!("bifurcation diagrams x and phi vs {f1n} in [0, 0.03] (stroboscopic), {w2} = 0.51, {om} = 0.96, IC A"),
                boxed(spec.validate()?),
            )
        }
        "9" => {
            let (omega, c2) = [(1.02, 0.003), (0.96, 0.003), (0.96, 0.03)][idx];
            let members = [0.002, 0.005, 0.01, 0.02]
                .iter()
                .map(|&f1| {
                    let p = Params {
                        c2,
                        ..params(0.51, omega, f1, 0.005)
                    };
                    let mut s = SweepSpec::new(
                        paper_run(p),
                        ParamRange::new(Param::C1, 0.001, 0.05, points(FAMILY_POINTS)),
                    );
                    s.ics = vec![NamedIc::new(format!("A {}={f1}", Param::F1), IC_A)];
                    s.diagnostics.early_stop = early_stop;
                    (f1, s)
                })
                .collect();
            let family = SweepFamilySpec {
                family: Param::F1,
                members,
                title: format!(
                    "Fig. 9{letter}: a₂ vs c₁ for several f₁ — ω₂ = 0.51, Ω = {omega}, c₂ = {c2}; ω₁ = 1, f₂ = 0, T = 3000, IC A"
                ),
            };
            (
                format!(
                    "a2 vs {c1n} in [0.001, 0.05] for {f1n} = 0.002, 0.005, 0.01, 0.02; {w2} = 0.51, {om} = {omega}, {c2n} = {c2}, IC A"
                ),
                boxed(family.validate()?),
            )
        }
        "10" => {
            let (c, f1) = [(0.005, 0.008), (0.005, 0.02), (0.002, 0.02)][idx];
            let p = params(0.5, 1.1, f1, c);
            (
                format!(
                    "a1, a2 vs {w2} in [0.40, 0.60] off external resonance, {om} = 1.1, {c1n} = {c2n} = {c}, {f1n} = {f1}, ICs A and B"
                ),
                boxed(sweep(
                    p,
                    Param::Omega2,
                    0.40,
                    0.60,
                    format!(
                        "Fig. 10{letter}: a₁, a₂ vs ω₂ — {}; {tail}",
                        p.except(&[Param::Omega2])
                    ),
                )?),
            )
        }
        "11" => {
            let f1 = [0.001, 0.003, 0.01][idx];
            let p = params(0.4, 1.0, f1, 0.005);
            (
                format!(
                    "a1, a2 vs {om} in [0.90, 1.10] off internal resonance, {w2} = 0.4, {f1n} = {f1}, ICs A and B"
                ),
                boxed(sweep(
                    p,
                    Param::Omega,
                    0.90,
                    1.10,
                    format!(
                        "Fig. 11{letter}: a₁, a₂ vs Ω — {}; {tail}",
                        p.except(&[Param::Omega])
                    ),
                )?),
            )
        }
        _ => unreachable!("every id in IDS is handled"),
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
        let result = self.experiment.run_boxed(ctl);
        PresetResult {
            id: self.id,
            result,
            elapsed: start.elapsed(),
        }
    }
}
