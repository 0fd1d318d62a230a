//! One preset per panel of the paper's figures, with the parameters of
//! `shared/docs/MODEL.md` (ω1 = 1, f2 = 0, c1 = c2 = 0.005, T = 3000, dt = 0.01, steady window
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
//! fig 9's single IC A. The resolutions keep `paper all` to a few minutes on a 2-core machine
//! (one run of T = 3000 takes about 30 ms): ≈ 8000 runs in all, most of them in the basins
//! (whose unsettled cells are run on, see [`super::basin`]). [`Preset::set_resolution`] changes
//! them.

use super::basin::{run_basin, BasinResult, BasinSpec};
use super::bifurcation::{run_bifurcation, BifurcationResult, BifurcationSpec};
use super::output;
use super::sweep::{run_sweep, SweepResult, SweepSpec};
use super::timeseries::{run_timeseries, TimeSeries, TimeSeriesSpec};
use super::{Completeness, Control, ExperimentError, NamedIc, Preannounced};
use crate::model::{Params, State, IC_A};
use crate::simulation::RunSpec;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A preset's id and what it shows, for `paper list`.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetInfo {
    /// The id (`fig1a`, …).
    pub id: &'static str,
    /// One line: what the panel shows, with its parameters.
    pub description: String,
}

/// What a preset computes.
#[derive(Debug, Clone, PartialEq)]
pub enum Plan {
    /// A frequency-response curve.
    Sweep(SweepSpec),
    /// Several sweeps that differ in one more parameter (fig 9: one per f1).
    SweepFamily {
        /// The parameter that differs between the members.
        family_param: &'static str,
        /// Its value and the sweep, per member.
        members: Vec<(f64, SweepSpec)>,
    },
    /// A basin of attraction.
    Basin(BasinSpec),
    /// A stroboscopic bifurcation diagram.
    Bifurcation(BifurcationSpec),
    /// A single recorded run.
    TimeSeries(TimeSeriesSpec),
}

impl Plan {
    /// Number of runs planned.
    pub fn planned(&self) -> usize {
        match self {
            Plan::Sweep(s) => s.planned(),
            Plan::SweepFamily { members, .. } => members.iter().map(|(_, s)| s.planned()).sum(),
            Plan::Basin(b) => b.planned(),
            Plan::Bifurcation(b) => b.points,
            Plan::TimeSeries(_) => 1,
        }
    }
}

/// One panel of the paper, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// The id (`fig1a`, …).
    pub id: &'static str,
    /// One line for `paper list`.
    pub description: String,
    /// The figure title, with the parameters.
    pub title: String,
    /// What to compute.
    pub plan: Plan,
}

/// The data a preset produced.
#[derive(Debug, Clone, PartialEq)]
pub enum PresetData {
    /// A frequency-response curve.
    Sweep(SweepResult),
    /// Several curves (fig 9).
    SweepFamily {
        /// The parameter that differs between the members.
        family_param: &'static str,
        /// Its value and the sweep's result, per member.
        members: Vec<(f64, SweepResult)>,
    },
    /// A basin of attraction.
    Basin(BasinResult),
    /// A bifurcation diagram.
    Bifurcation(BifurcationResult),
    /// A recorded run.
    TimeSeries(TimeSeries),
}

/// A preset's result.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetResult {
    /// The preset's id.
    pub id: &'static str,
    /// The figure title.
    pub title: String,
    /// The data.
    pub data: PresetData,
    /// Planned and present runs over the whole preset.
    pub completeness: Completeness,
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

fn sweep(p: Params, param: &str, from: f64, to: f64) -> SweepSpec {
    SweepSpec::new(paper_run(p), param, from, to, SWEEP_POINTS).expect("preset sweeps are valid")
}

fn common(p: &Params, skip: &[&str]) -> String {
    super::describe_params(p, skip)
}

/// The list for `paper list`: every preset's id and one line of description.
pub fn list() -> Vec<PresetInfo> {
    IDS.iter()
        .map(|id| {
            let p = preset(id).expect("every listed id is a preset");
            PresetInfo {
                id: p.id,
                description: p.description,
            }
        })
        .collect()
}

/// The preset with this id (`fig1a` … `fig11c`).
pub fn preset(id: &str) -> Result<Preset, ExperimentError> {
    let id: &'static str = IDS
        .iter()
        .copied()
        .find(|i| *i == id)
        .ok_or_else(|| ExperimentError::UnknownPreset(id.to_string()))?;
    let letter = id.chars().last().filter(|c| c.is_ascii_lowercase());
    let fig: String = id[3..].chars().take_while(|c| c.is_ascii_digit()).collect();
    let idx = letter.map(|c| (c as u8 - b'a') as usize).unwrap_or(0);
    let tail = "ω₁ = 1, f₂ = 0, T = 3000, ICs A (•) and B (○)";
    let preset = match fig.as_str() {
        "1" => {
            let f1 = [0.004, 0.006, 0.008, 0.02][idx];
            let p = params(0.5, 1.04, f1, 0.005);
            Preset {
                id,
                description: format!(
                    "a1, a2 vs omega2 in [0.40, 0.60], Omega = 1.04, f1 = {f1}, ICs A and B"
                ),
                title: format!(
                    "Fig. 1{}: a₁, a₂ vs ω₂ — {}; {tail}",
                    letter.unwrap(),
                    common(&p, &["omega2"])
                ),
                plan: Plan::Sweep(sweep(p, "omega2", 0.40, 0.60)),
            }
        }
        "2" => {
            let f1 = [0.002, 0.004, 0.008][idx];
            let p = params(0.46, 1.04, f1, 0.005);
            let spec = BasinSpec::paper_plane(
                paper_run(p),
                (-0.6, 0.6),
                (-0.6, 0.6),
                BASIN_CELLS,
                BASIN_CELLS,
            )
            .expect("preset basins are valid");
            Preset {
                id,
                description: format!(
                    "basins in (x(0), phi(0)), omega2 = 0.46, Omega = 1.04, f1 = {f1}"
                ),
                title: format!(
                    "Fig. 2{}: basins of attraction in the plane (x(0), φ(0)) — {}; ω₁ = 1, f₂ = 0, T = 3000; ẋ(0) = 0.04, dφ/dt(0) = 0.02 (those of IC A)",
                    letter.unwrap(),
                    common(&p, &[])
                ),
                plan: Plan::Basin(spec),
            }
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
            let mut spec = TimeSeriesSpec::new(run, 0.1).expect("preset runs are valid");
            spec.record_from = from;
            Preset {
                id,
                description: format!(
                    "time series x(t), phi(t): {what}; omega2 = {omega2}, Omega = {omega}, f1 = {f1}"
                ),
                title: format!(
                    "Fig. {fig}: {what} — {}; ω₁ = 1, f₂ = 0, IC A, T = {t_end}",
                    common(&p, &[])
                ),
                plan: Plan::TimeSeries(spec),
            }
        }
        "6" => {
            let f1 = [0.001, 0.003, 0.006, 0.02][idx];
            let p = params(0.51, 1.0, f1, 0.005);
            Preset {
                id,
                description: format!(
                    "a1, a2 vs Omega in [0.90, 1.10], omega2 = 0.51, f1 = {f1}, ICs A and B"
                ),
                title: format!(
                    "Fig. 6{}: a₁, a₂ vs Ω — {}; {tail}",
                    letter.unwrap(),
                    common(&p, &["omega"])
                ),
                plan: Plan::Sweep(sweep(p, "omega", 0.90, 1.10)),
            }
        }
        "8" => {
            let p = params(0.51, 0.96, 0.0, 0.005);
            let spec = BifurcationSpec::new(paper_run(p), "f1", 0.0, 0.03, BIFURCATION_POINTS)
                .expect("preset bifurcation is valid");
            Preset {
                id,
                description:
                    "bifurcation diagrams x and phi vs f1 in [0, 0.03] (stroboscopic), omega2 = 0.51, Omega = 0.96, IC A"
                        .into(),
                title: format!(
                    "Fig. 8: stroboscopic x and φ vs f₁ (t = k·2π/Ω) — {}; ω₁ = 1, f₂ = 0, IC A, T = 3000",
                    common(&p, &["f1"])
                ),
                plan: Plan::Bifurcation(spec),
            }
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
                    let mut s = SweepSpec::new(paper_run(p), "c1", 0.001, 0.05, FAMILY_POINTS)
                        .expect("preset sweeps are valid");
                    s.ics = vec![NamedIc::new(format!("A f1={f1}"), IC_A)];
                    (f1, s)
                })
                .collect();
            Preset {
                id,
                description: format!(
                    "a2 vs c1 in [0.001, 0.05] for f1 = 0.002, 0.005, 0.01, 0.02; omega2 = 0.51, Omega = {omega}, c2 = {c2}, IC A"
                ),
                title: format!(
                    "Fig. 9{}: a₂ vs c₁ for several f₁ — ω₂ = 0.51, Ω = {omega}, c₂ = {c2}; ω₁ = 1, f₂ = 0, T = 3000, IC A",
                    letter.unwrap()
                ),
                plan: Plan::SweepFamily {
                    family_param: "f1",
                    members,
                },
            }
        }
        "10" => {
            let (c, f1) = [(0.005, 0.008), (0.005, 0.02), (0.002, 0.02)][idx];
            let p = params(0.5, 1.1, f1, c);
            Preset {
                id,
                description: format!(
                    "a1, a2 vs omega2 in [0.40, 0.60] off external resonance, Omega = 1.1, c1 = c2 = {c}, f1 = {f1}, ICs A and B"
                ),
                title: format!(
                    "Fig. 10{}: a₁, a₂ vs ω₂ — {}; {tail}",
                    letter.unwrap(),
                    common(&p, &["omega2"])
                ),
                plan: Plan::Sweep(sweep(p, "omega2", 0.40, 0.60)),
            }
        }
        "11" => {
            let f1 = [0.001, 0.003, 0.01][idx];
            let p = params(0.4, 1.0, f1, 0.005);
            Preset {
                id,
                description: format!(
                    "a1, a2 vs Omega in [0.90, 1.10] off internal resonance, omega2 = 0.4, f1 = {f1}, ICs A and B"
                ),
                title: format!(
                    "Fig. 11{}: a₁, a₂ vs Ω — {}; {tail}",
                    letter.unwrap(),
                    common(&p, &["omega"])
                ),
                plan: Plan::Sweep(sweep(p, "omega", 0.90, 1.10)),
            }
        }
        _ => unreachable!("every id in IDS is handled"),
    };
    Ok(preset)
}

impl Preset {
    /// Number of runs planned.
    pub fn planned(&self) -> usize {
        self.plan.planned()
    }

    /// Changes the resolution: `points` values per sweep / family member / bifurcation
    /// diagram, and `points × points` basin cells. Time series are unchanged.
    pub fn set_resolution(&mut self, points: usize) {
        match &mut self.plan {
            Plan::Sweep(s) => s.points = points,
            Plan::SweepFamily { members, .. } => {
                for (_, s) in members {
                    s.points = points;
                }
            }
            Plan::Basin(b) => {
                b.u.points = points;
                b.v.points = points;
            }
            Plan::Bifurcation(b) => b.points = points,
            Plan::TimeSeries(_) => {}
        }
    }

    /// Runs the preset on rayon's current pool. The planned runs of the whole preset are
    /// announced to `ctl.progress` up front.
    pub fn run(&self, ctl: Control) -> Result<PresetResult, ExperimentError> {
        let start = Instant::now();
        ctl.progress.add_planned(self.planned() as u64);
        let inner = Preannounced(ctl.progress);
        let sub = Control {
            stop: ctl.stop,
            progress: &inner,
        };
        let data = match &self.plan {
            Plan::Sweep(s) => PresetData::Sweep(run_sweep(s, sub)?),
            Plan::SweepFamily {
                family_param,
                members,
            } => {
                // All members' points run as one parallel batch, in order.
                let results: Result<Vec<(f64, SweepResult)>, ExperimentError> = {
                    use rayon::prelude::*;
                    members
                        .par_iter()
                        .map(|(v, s)| run_sweep(s, sub).map(|r| (*v, r)))
                        .collect()
                };
                PresetData::SweepFamily {
                    family_param,
                    members: results?,
                }
            }
            Plan::Basin(b) => PresetData::Basin(run_basin(b, sub)?),
            Plan::Bifurcation(b) => PresetData::Bifurcation(run_bifurcation(b, sub)?),
            Plan::TimeSeries(t) => PresetData::TimeSeries(run_timeseries(t, sub)?),
        };
        let present = match &data {
            PresetData::Sweep(r) => r.completeness.present,
            PresetData::SweepFamily { members, .. } => {
                members.iter().map(|(_, r)| r.completeness.present).sum()
            }
            PresetData::Basin(r) => r.completeness.present,
            PresetData::Bifurcation(r) => r.completeness.present,
            PresetData::TimeSeries(r) => r.completeness.present,
        };
        Ok(PresetResult {
            id: self.id,
            title: self.title.clone(),
            data,
            completeness: Completeness {
                planned: self.planned(),
                present,
            },
            elapsed: start.elapsed(),
        })
    }
}

/// Runs the preset with this id at its default resolution.
pub fn run_preset(id: &str, ctl: Control) -> Result<PresetResult, ExperimentError> {
    preset(id)?.run(ctl)
}

impl PresetResult {
    /// Writes the preset's CSV file(s) into `dir` and returns their paths: `<id>.csv` (for
    /// basins also `<id>.attractors.csv`). Fig 9's curves go into one file whose `ic` column
    /// names the member (`A f1=0.002`).
    pub fn write_csv(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        let main = dir.join(format!("{}.csv", self.id));
        let mut out = vec![main.clone()];
        match &self.data {
            PresetData::Sweep(r) => output::write_sweep_csv(&main, r)?,
            PresetData::SweepFamily { members, .. } => {
                let mut merged = members[0].1.clone();
                merged.rows = members.iter().flat_map(|(_, r)| r.rows.clone()).collect();
                merged.completeness = self.completeness;
                output::write_sweep_csv(&main, &merged)?;
            }
            PresetData::Basin(r) => {
                output::write_basin_csv(&main, r)?;
                let table = dir.join(format!("{}.attractors.csv", self.id));
                output::write_attractors_csv(&table, r)?;
                out.push(table);
            }
            PresetData::Bifurcation(r) => output::write_bifurcation_csv(&main, r)?,
            PresetData::TimeSeries(r) => output::write_timeseries_csv(&main, r)?,
        }
        Ok(out)
    }
}
