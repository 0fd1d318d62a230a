//! Transients toward the attractors, measured over an ensemble: how long trajectories take to
//! settle, whether the tail of those lifetimes is exponential (the signature of a chaotic
//! saddle holding them, Lai & Tél, *Transient Chaos*, 2011), its escape rate, and which
//! attractor each trajectory ends on (`pitchroll transient`).
//!
//! ## Lifetimes that mean something
//!
//! Each trajectory is run to `t_end` on the ensemble engine (and ended early once it has
//! converged on a periodic orbit). The orbit it ends on is found as the orbit itself: Newton's
//! method on the stroboscopic map from the trajectory's last section (the shooting of
//! [`crate::continuation`]), with its monodromy matrix and Floquet multipliers; the orbit must
//! be stable. Its period is the run's when the run settled with one; a run still on its way at
//! `t_end` tries periods 1 to 4 and keeps the nearest stable orbit, if its last section is
//! within the largest δ of it. The trajectory is then run again — the same bits —
//! and at every stroboscopic section `t_k = k·2π/Ω` its distance to the orbit (the max-norm
//! over x, ẋ, φ, φ̇ to the nearest of the orbit's section points) is taken: its **lifetime**
//! τ(δ) is the last section time at which that distance exceeds δ, for each δ of the spec
//! (from 0.2 down to 0.005 by default). A trajectory that is still farther than δ at its last
//! section, or whose end state is on no stable periodic orbit (a chaotic or quasi-periodic
//! attractor, or a transient still under way), is **censored** for that δ: its lifetime is
//! known only to exceed `t_end`, and it is never given `t_end` as its lifetime. A capsize (or
//! a divergence) ends a trajectory's transient too: its lifetime is, for every δ, the last
//! section time before the capsize (so that every lifetime is a section time, on the lattice
//! the escape rate's fit expects; the capsize's own time is in `ended_at`).
//!
//! **Why a tight δ mostly measures the linear approach.** Near a stable orbit a perturbation
//! decays like e^{μ t}, with μ = ln|m_max| / (p·2π/Ω) the orbit's slowest Floquet rate (m_max
//! its multiplier of largest modulus, p its period). A trajectory that arrives within δ₁ of
//! the orbit reaches δ₂ < δ₁ a time ln(δ₂/δ₁)/μ later, whatever came before: at the paper's
//! damping (c = 0.005, μ ≈ −0.0023 for the roll orbit of fig 3) going from 0.1 to 0.005 takes
//! 1300 time units of plain exponential decay. So lifetimes at a tight δ are long because the
//! damping is weak, not because the motion is chaotic; the attractors' Floquet rates are
//! given beside the lifetimes (and the escape rates) so that a user can tell the two apart:
//! a chaotic transient's escape rate κ does not depend on δ, and its tail is exponential
//! before the linear approach begins.
//!
//! **Exponents and the saddle.** The second run carries a tangent vector: each trajectory's
//! finite-time Lyapunov exponent over its transient (from 0 to its lifetime at the largest
//! δ) and once settled (from its lifetime at the smallest δ to its end: on a stable orbit, the
//! orbit's Floquet rate μ). The sprinkler method samples the chaotic saddle: the states at
//! the saddle's time `t_s` of the trajectories still in their transient at `2 t_s` ([`Saddle`]);
//! their mean exponent over the transient is the saddle's λ, from which, with each δ's escape
//! rate, the Kantz–Grassberger entropy λ − κ and partial dimension 1 − κ/λ follow.
//!
//! The statistics (survival, escape rate with its bootstrap interval, whether the tail is
//! exponential, the median) are in [`statistics`].

#[cfg(feature = "cli")]
pub(crate) mod command;
mod ensemble;
#[cfg(feature = "figures")]
mod figure;
mod lifetimes;
#[cfg(feature = "recording")]
mod recording;
pub mod statistics;
#[cfg(test)]
mod tests;

pub use ensemble::Ensemble;
pub use lifetimes::{Orbit, Settling, Trajectory, SETTLED_PERIODS};
#[cfg(feature = "recording")]
pub use recording::stream_with_cloud;

use super::basin::Axis;
use super::runs::diagnosis_bytes;
use super::shard::{run_whole, Divisible};
use super::ScanSetting;
use super::{settings, Experiment, ExperimentError, ExperimentResult, ExperimentSpec, Plan};
use crate::analysis::DiagnosticsOptions;
use crate::model::State;
use crate::simulation::{Run, RunSpec};
use crate::work::{columns, number, optional, Completeness, Control, Estimate, Table};
use statistics::{kaplan_meier, Escape, EscapeFit, KantzGrassberger, Lifetime, Mean, SurvivalStep};

/// The distances δ to the attractor of `pitchroll transient` unless told otherwise.
pub const DELTAS: [f64; 6] = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005];

/// The smallest δ: ten times the distance to its orbit within which the engine ends a
/// converged run (see [`crate::DiagnosticsOptions::early_stop`]).
pub const MIN_DELTA: f64 = 1e-4;

/// The most bootstrap resamples a study may ask for.
pub const MAX_RESAMPLES: usize = 100_000;

/// The most trajectories an ensemble may have.
pub const MAX_TRAJECTORIES: usize = 10_000_000;

/// What a transient study computes, unchecked; [`TransientSpec::validate`] checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TransientSpec {
    /// Parameters and run settings of every trajectory (`base.initial`: the centre of a box
    /// ensemble, or the coordinates a plane keeps).
    pub base: RunSpec,
    /// The initial conditions.
    pub ensemble: Ensemble,
    /// The distances to the attractor the lifetimes are measured at, largest first.
    pub deltas: Vec<f64>,
    /// Bootstrap resamples for the confidence intervals.
    pub resamples: usize,
    /// The seed of the box's draw and of the bootstrap.
    pub seed: u64,
    /// Where the survival's tail starts for the escape rate (default: the median lifetime).
    pub tail_from: Option<f64>,
    /// The saddle's time: the sprinkler keeps the state there of every trajectory still in its
    /// transient at twice that time (default: a quarter of `t_end`).
    pub saddle_at: Option<f64>,
    /// The figure title, if not the default one.
    pub title: Option<String>,
    /// The ship whose runs these are, its righting curve and roll damping in place of the
    /// pendulum's (`None`: the paper's pendulum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ship: Option<crate::model::ship::ShipSpec>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since each lifetime ends on an attractor told by its stroboscopic sections (`None`: the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

impl TransientSpec {
    /// A study of `ensemble` from `base` at the default distances, 1000 resamples, seed 1.
    pub fn new(base: RunSpec, ensemble: Ensemble) -> Self {
        Self {
            base,
            ensemble,
            deltas: DELTAS.to_vec(),
            resamples: 1000,
            seed: 1,
            tail_from: None,
            saddle_at: None,
            title: None,
            ship: None,
            sea: None,
        }
    }

    /// Checks the run, the ensemble (every initial state valid), the distances and the tail's
    /// start, and returns the study with its initial conditions drawn.
    pub fn validate(&self) -> Result<Transient, ExperimentError> {
        ExperimentError::periodic_only(
            "transient",
            "stroboscopic sections for the attractor signatures that end each lifetime",
            self.sea.as_ref(),
        )?;
        let run = self.base.validate()?;
        ExperimentError::rk4_only(&self.base, "the trajectories go in lockstep in RK4's lanes")?;
        let initials = self.ensemble.initials(&self.base, self.seed)?;
        if initials.is_empty() || initials.len() > MAX_TRAJECTORIES {
            return Err(ExperimentError::setting(
                ScanSetting::Option("n"),
                initials.len(),
                format!("must be from 1 to {MAX_TRAJECTORIES} trajectories"),
            ));
        }
        for y in &initials {
            run.with_initial(*y)?;
        }
        let decreasing = self.deltas.windows(2).all(|w| w[0] > w[1]);
        let valid = |d: &f64| d.is_finite() && *d >= MIN_DELTA;
        if self.deltas.is_empty() || !decreasing || !self.deltas.iter().all(valid) {
            return Err(ExperimentError::setting(
                ScanSetting::Option("delta"),
                self.deltas
                    .iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join(","),
                format!("must be one or more distances of at least {MIN_DELTA:e}, largest first"),
            ));
        }
        if self.resamples > MAX_RESAMPLES {
            return Err(ExperimentError::setting(
                ScanSetting::Option("resamples"),
                self.resamples,
                format!("must be at most {MAX_RESAMPLES}"),
            ));
        }
        if let Some(t0) = self.tail_from {
            if !(t0.is_finite() && (0.0..self.base.t_end).contains(&t0)) {
                return Err(ExperimentError::setting(
                    ScanSetting::Option("tail-from"),
                    t0,
                    format!(
                        "must be a time from 0 to before t_end = {}",
                        self.base.t_end
                    ),
                ));
            }
        }
        if let Some(t) = self.saddle_at {
            if !(t.is_finite() && t > 0.0 && 2.0 * t <= self.base.t_end) {
                return Err(ExperimentError::setting(
                    ScanSetting::Option("saddle-at"),
                    t,
                    format!("must be a time in (0, t_end/2 = {}]", self.base.t_end / 2.0),
                ));
            }
        }
        Ok(Transient {
            spec: self.clone(),
            run,
            initials,
            model: crate::simulation::ModelChoice::of(self.ship.as_ref()),
        })
    }
}

/// A checked transient study, its initial conditions drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Transient {
    spec: TransientSpec,
    run: Run,
    initials: Vec<State>,
    /// The model of the trajectories' runs.
    model: crate::simulation::ModelChoice,
}

impl Transient {
    /// What it computes.
    pub fn spec(&self) -> &TransientSpec {
        &self.spec
    }

    /// The initial conditions, in the order of the trajectories.
    pub fn initials(&self) -> &[State] {
        &self.initials
    }

    /// What the trajectories are diagnosed with: the early stop on, nothing else.
    fn diagnostics(&self) -> DiagnosticsOptions {
        DiagnosticsOptions::default()
    }

    /// The saddle's time, on a section: the spec's, or a quarter of `t_end`.
    pub fn saddle_time(&self) -> f64 {
        let period = self.run.params().forcing_period();
        let t = self.spec.saddle_at.unwrap_or(self.spec.base.t_end / 4.0);
        period * (t / period).round()
    }
}

/// A trajectory's point in the ensemble cloud at a section (see [`CloudWatcher`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloudPoint {
    /// Its trajectory's index in the ensemble.
    pub trajectory: usize,
    /// Its state at the section.
    pub state: State,
    /// The attractor it has settled on — it is within the largest δ of that attractor's
    /// orbit — if it has.
    pub settled_on: Option<usize>,
}

/// What watches the ensemble cloud of a transient study as its second runs advance together,
/// section by section ([`Transient::run_with_cloud`]). The hook is defined here and
/// implemented where the cloud is shown (the study's recording streams it to a viewer).
pub trait CloudWatcher {
    /// The attractors the trajectories end on, numbered as the result will number them, before
    /// the cloud moves.
    fn attractors(&mut self, attractors: &[Attractor]);
    /// The cloud at section `k` (model time `t`): the point of every trajectory still running
    /// (a capsized one has left it), out of `present` trajectories.
    fn section(&mut self, k: u64, t: f64, points: &[CloudPoint], present: usize);
}

impl Transient {
    /// Runs the study as [`Experiment::run`] does — the same result, bit for bit — with every
    /// trajectory's second run advanced in lockstep, so that `watcher` is shown the whole
    /// ensemble's cloud at every `every`-th section as it goes. It keeps every trajectory in
    /// flight at once: [`Transient::cloud_estimate`] says what that costs.
    pub fn run_with_cloud(
        &self,
        ctl: Control,
        every: u64,
        watcher: &mut dyn CloudWatcher,
    ) -> TransientResult {
        let n = self.initials.len();
        ctl.progress.add_planned(2 * n as u64);
        let units: Vec<usize> = (0..n).collect();
        let firsts: Vec<_> = units
            .chunks(ctl.block.max(1))
            .flat_map(|block| self.firsts(block, &ctl))
            .collect();
        let present: Vec<usize> = (0..n).filter(|&u| firsts[u].is_some()).collect();
        let ends: Vec<(Settling, Option<&Orbit>)> = present
            .iter()
            .filter_map(|&u| firsts[u].as_ref())
            .map(|f| (f.settling(), f.orbit()))
            .collect();
        let (attractors, ids) = lifetimes::attractors(&ends, &self.run);
        watcher.attractors(&attractors);
        let mut attractor_of = vec![None; n];
        for (&u, &id) in present.iter().zip(&ids) {
            attractor_of[u] = Some(id);
        }
        let followed = self.to_follow(&firsts, &ctl);
        let far = self.follow_in_lockstep(&followed, &attractor_of, every, &ctl, watcher);
        let trajectories = self.trajectories_of(&units, &firsts, far);
        self.assemble(&mut trajectories.into_iter())
    }

    /// What [`Transient::run_with_cloud`] costs: every trajectory's first-run result and its
    /// second run's lanes in memory at once, beside the study's own estimate.
    pub fn cloud_estimate(&self) -> Estimate {
        let whole = self.estimate();
        let n = self.initials.len() as f64;
        Estimate {
            bytes: whole.bytes + n * lifetimes::in_flight_bytes(self.model) as f64,
            ..whole
        }
    }
}

impl Plan for Transient {
    fn planned(&self) -> usize {
        self.initials.len()
    }

    /// Each trajectory is run twice (to find its orbit, then, with its tangent vector, to
    /// measure its distances to it).
    fn estimate(&self) -> Estimate {
        let runs = self.initials.len() as f64;
        let threads = rayon::current_num_threads() as f64;
        Estimate {
            runs: 2 * self.initials.len() as u64,
            steps: 2.0 * runs * self.run.steps() as f64,
            bytes: runs
                * (std::mem::size_of::<Trajectory>()
                    + self.spec.deltas.len() * std::mem::size_of::<Option<f64>>())
                    as f64
                + threads * diagnosis_bytes(&self.diagnostics(), &self.run),
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        &["attractors", "survival", "escape", "saddle"]
    }
}

impl Experiment for Transient {
    type Result = TransientResult;

    fn run(&self, ctl: Control) -> TransientResult {
        run_whole(self, ctl)
    }
}

/// The units are the trajectories, in the order of the ensemble.
impl Divisible for Transient {
    type Unit = Trajectory;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Transient(self.spec.clone())
    }

    fn units(&self) -> usize {
        self.initials.len()
    }

    fn run_units<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> Box<dyn Iterator<Item = Option<Trajectory>> + 'a> {
        ctl.progress.add_planned(2 * units.len() as u64);
        Box::new(self.trajectories(units, ctl))
    }

    fn assemble(&self, units: &mut dyn Iterator<Item = Option<Trajectory>>) -> TransientResult {
        let trajectories: Vec<(usize, Trajectory)> = units
            .enumerate()
            .filter_map(|(i, t)| t.map(|t| (i, t)))
            .collect();
        TransientResult::of(self, trajectories)
    }
}

/// An attractor the trajectories end on: a stable periodic orbit, a capsize, or none yet.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Attractor {
    /// Its id, as the trajectories' table gives it.
    pub id: usize,
    /// For people: `period-2 orbit, a2 = 0.2785, μ = -0.00234` or `capsized`.
    pub description: String,
    /// How the trajectories on it ended.
    pub settling: Settling,
    /// The period of its orbit, in forcing periods.
    pub period: Option<u32>,
    /// Its orbit's point at `t ≡ 0 (mod 2π/Ω)`.
    pub point: Option<[f64; 4]>,
    /// The orbit's roll amplitude.
    pub a2: Option<f64>,
    /// The largest modulus of its Floquet multipliers.
    pub max_abs_multiplier: Option<f64>,
    /// Its slowest Floquet rate μ = ln|m_max| / (p·2π/Ω), per unit of model time: the rate at
    /// which a trajectory close to it approaches it.
    pub floquet_rate: Option<f64>,
    /// The trajectories that end on it.
    pub trajectories: usize,
    /// Their share of the trajectories present.
    pub share: f64,
}

/// The lifetimes at one distance δ: their survival, and its tail's escape rate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AtDistance {
    /// δ.
    pub delta: f64,
    /// The lifetimes that are events (settled or capsized within δ by `t_end`).
    pub events: usize,
    /// The lifetimes censored at `t_end`.
    pub censored: usize,
    /// The Kaplan–Meier survival, P(τ > t).
    pub survival: Vec<SurvivalStep>,
    /// The tail's escape rate, when it has enough events.
    pub escape: Option<Escape>,
    /// The saddle's entropy and dimension from this escape rate and the saddle's exponent,
    /// when both exist and the exponent is positive.
    pub kantz_grassberger: Option<KantzGrassberger>,
}

/// The chaotic saddle as the sprinkler method samples it (Kantz & Grassberger 1985; Hsu, Ott &
/// Grebogi 1988): of the trajectories still in their transient (farther than the largest δ
/// from their attractor) at twice the saddle's time `t_s`, the states at `t_s` — away from
/// both the initial box (the saddle's stable manifold) and the escape (its unstable one).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Saddle {
    /// `t_s`, a section time.
    pub time: f64,
    /// The points: each trajectory's index in the ensemble and its state at `t_s`.
    pub points: Vec<(usize, State)>,
    /// The saddle's Lyapunov exponent: the mean over those trajectories of their exponent
    /// over the transient.
    pub lyapunov: Option<Mean>,
}

/// A cell of a plane study's maps (see [`TransientResult::cells`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    /// Its column: the index of its `u` value.
    pub i: usize,
    /// Its row: the index of its `v` value.
    pub j: usize,
    /// Its trajectory's index in the ensemble.
    pub trajectory: usize,
    /// The attractor its trajectory ends on.
    pub attractor: usize,
    /// Its lifetime at the largest δ (`None`: censored).
    pub lifetime: Option<f64>,
}

/// The result of a transient study.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TransientResult {
    /// What was computed.
    pub spec: TransientSpec,
    /// The trajectories present, with their index in the ensemble.
    pub trajectories: Vec<(usize, Trajectory)>,
    /// Which attractor each present trajectory ends on (an id of `attractors`).
    pub attractor_of: Vec<usize>,
    /// The attractors: the periodic orbits (in the order found), then capsize, then the
    /// trajectories that settled on no periodic orbit.
    pub attractors: Vec<Attractor>,
    /// The statistics at each δ, in the spec's order.
    pub distances: Vec<AtDistance>,
    /// The chaotic saddle's sample.
    pub saddle: Saddle,
    /// Planned and present trajectories.
    pub completeness: Completeness,
}

impl TransientResult {
    /// The lifetimes at δ number `d` of every trajectory present.
    pub fn lifetimes(&self, d: usize) -> Vec<Lifetime> {
        let t_end = self.spec.base.t_end;
        self.trajectories
            .iter()
            .map(|(_, t)| match t.lifetimes[d] {
                Some(time) => Lifetime {
                    time,
                    censored: false,
                },
                None => Lifetime {
                    time: t_end,
                    censored: true,
                },
            })
            .collect()
    }

    fn of(study: &Transient, trajectories: Vec<(usize, Trajectory)>) -> Self {
        let spec = study.spec.clone();
        let ends: Vec<(Settling, Option<&Orbit>)> = trajectories
            .iter()
            .map(|(_, t)| (t.settling, t.orbit.as_ref()))
            .collect();
        let (attractors, attractor_of) = lifetimes::attractors(&ends, &study.run);
        let points: Vec<(usize, State)> = trajectories
            .iter()
            .filter_map(|(i, t)| Some((*i, t.saddle_point?)))
            .collect();
        let lyapunov = Mean::of(
            trajectories
                .iter()
                .filter(|(_, t)| t.saddle_point.is_some())
                .filter_map(|(_, t)| t.ftle_transient),
        );
        let saddle = Saddle {
            time: study.saddle_time(),
            points,
            lyapunov,
        };
        let mut result = Self {
            completeness: Completeness {
                planned: study.initials.len(),
                present: trajectories.len(),
            },
            spec,
            trajectories,
            attractor_of,
            attractors,
            distances: Vec::new(),
            saddle,
        };
        let forcing_period = study.run.params().forcing_period();
        result.distances = (0..result.spec.deltas.len())
            .map(|d| {
                let lifetimes = result.lifetimes(d);
                let censored = lifetimes.iter().filter(|l| l.censored).count();
                let escape = statistics::escape(
                    &lifetimes,
                    &EscapeFit {
                        tail_from: result.spec.tail_from,
                        lattice: Some(forcing_period),
                        resamples: result.spec.resamples,
                        seed: result.spec.seed.wrapping_add(d as u64),
                    },
                );
                let kantz_grassberger = match (&escape, &result.saddle.lyapunov) {
                    (Some(e), Some(l)) => KantzGrassberger::of(l.mean, e.kappa),
                    _ => None,
                };
                AtDistance {
                    delta: result.spec.deltas[d],
                    events: lifetimes.len() - censored,
                    censored,
                    survival: kaplan_meier(&lifetimes),
                    escape,
                    kantz_grassberger,
                }
            })
            .collect();
        result
    }

    /// The axes of a study on a plane's grid, for its maps.
    pub fn plane(&self) -> Option<(&Axis, &Axis)> {
        match &self.spec.ensemble {
            Ensemble::Plane { u, v } => Some((u, v)),
            _ => None,
        }
    }

    /// The cells of a study on a plane: each present trajectory's column and row (`v` up),
    /// its attractor and its lifetime at the largest δ (`None`: censored); empty otherwise.
    pub fn cells(&self) -> Vec<MapCell> {
        let Some((u, _)) = self.plane() else {
            return Vec::new();
        };
        self.trajectories
            .iter()
            .zip(&self.attractor_of)
            .map(|((index, t), &attractor)| MapCell {
                i: index % u.points,
                j: index / u.points,
                trajectory: *index,
                attractor,
                lifetime: t.lifetimes[0],
            })
            .collect()
    }

    /// The trajectories: their start, attractor, lifetimes and exponents.
    fn trajectory_table(&self) -> Table<'_> {
        let mut header = columns(&[
            "trajectory",
            "x",
            "xdot",
            "phi",
            "phidot",
            "attractor",
            "ended_at",
        ]);
        header.extend(
            self.spec
                .deltas
                .iter()
                .map(|&d| format!("tau_{}", number(d)).into()),
        );
        header.extend(columns(&["ftle_transient", "ftle_attractor", "lyapunov"]));
        Table {
            companion: None,
            header,
            rows: Box::new(
                self.trajectories
                    .iter()
                    .zip(&self.attractor_of)
                    .map(|((i, t), &a)| {
                        let mut row = vec![i.to_string()];
                        row.extend(t.initial.iter().map(|&v| number(v)));
                        row.push(a.to_string());
                        row.push(number(t.ended_at));
                        row.extend(t.lifetimes.iter().map(|l| optional(l.map(number))));
                        row.extend(
                            [t.ftle_transient, t.ftle_attractor, t.lyapunov]
                                .map(|e| optional(e.map(number))),
                        );
                        row
                    }),
            ),
        }
    }

    /// The attractors, with their orbits' Floquet rates.
    fn attractor_table(&self) -> Table<'_> {
        Table {
            companion: Some("attractors"),
            header: columns(&[
                "id",
                "description",
                "settling",
                "period",
                "floquet_rate",
                "max_abs_multiplier",
                "a2",
                "x",
                "xdot",
                "phi",
                "phidot",
                "trajectories",
                "share",
            ]),
            rows: Box::new(self.attractors.iter().map(|a| {
                let mut row = vec![
                    a.id.to_string(),
                    a.description.clone(),
                    a.settling.to_string(),
                    optional(a.period),
                    optional(a.floquet_rate.map(number)),
                    optional(a.max_abs_multiplier.map(number)),
                    optional(a.a2.map(number)),
                ];
                match a.point {
                    Some(p) => row.extend(p.iter().map(|&v| number(v))),
                    None => row.extend((0..4).map(|_| String::new())),
                }
                row.push(a.trajectories.to_string());
                row.push(number(a.share));
                row
            })),
        }
    }

    /// The survival at each δ.
    fn survival_table(&self) -> Table<'_> {
        Table {
            companion: Some("survival"),
            header: columns(&["delta", "t", "at_risk", "events", "censored", "survival"]),
            rows: Box::new(self.distances.iter().flat_map(|d| {
                d.survival.iter().map(move |s| {
                    vec![
                        number(d.delta),
                        number(s.time),
                        s.at_risk.to_string(),
                        s.events.to_string(),
                        s.censored.to_string(),
                        number(s.survival),
                    ]
                })
            })),
        }
    }

    /// The escape rate at each δ, with the checks of its tail.
    fn escape_table(&self) -> Table<'_> {
        Table {
            companion: Some("escape"),
            header: columns(&[
                "delta",
                "events",
                "censored",
                "tail_from",
                "tail_events",
                "kappa",
                "kappa_error",
                "kappa_low",
                "kappa_high",
                "kappa_first_half",
                "kappa_second_half",
                "ks_distance",
                "ks_p_value",
                "median",
                "median_low",
                "median_high",
                "ks_entropy",
                "partial_dimension",
            ]),
            rows: Box::new(self.distances.iter().map(|d| {
                let mut row = vec![
                    number(d.delta),
                    d.events.to_string(),
                    d.censored.to_string(),
                ];
                match &d.escape {
                    Some(e) => row.extend(
                        [
                            e.tail_from,
                            e.tail_events as f64,
                            e.kappa,
                            e.kappa_error,
                            e.kappa_interval[0],
                            e.kappa_interval[1],
                            e.kappa_halves[0],
                            e.kappa_halves[1],
                            e.ks_distance,
                            e.ks_p_value,
                            e.median,
                            e.median_interval[0],
                            e.median_interval[1],
                        ]
                        .map(|v| {
                            if v.is_finite() {
                                number(v)
                            } else {
                                String::new()
                            }
                        }),
                    ),
                    None => row.extend((0..13).map(|_| String::new())),
                }
                let kg = d.kantz_grassberger;
                row.push(optional(kg.map(|k| number(k.ks_entropy))));
                row.push(optional(kg.map(|k| number(k.partial_dimension))));
                row
            })),
        }
    }

    /// The saddle's points.
    fn saddle_table(&self) -> Table<'_> {
        Table {
            companion: Some("saddle"),
            header: columns(&["trajectory", "t", "x", "xdot", "phi", "phidot"]),
            rows: Box::new(self.saddle.points.iter().map(|(i, y)| {
                let mut row = vec![i.to_string(), number(self.saddle.time)];
                row.extend(y.iter().map(|&v| number(v)));
                row
            })),
        }
    }

    /// A line per distance and per attractor, for people.
    pub fn summary(&self) -> String {
        let mut out = String::new();
        for a in &self.attractors {
            out.push_str(&format!(
                "#{} {:5.1}% ({} trajectories): {}\n",
                a.id,
                100.0 * a.share,
                a.trajectories,
                a.description
            ));
        }
        for d in &self.distances {
            let escape = match &d.escape {
                Some(e) => format!(
                    "escape rate κ = {:.3e} (95 % {:.3e} … {:.3e}) past t = {:.0}, halves {:.3e} / {:.3e}, KS p = {:.2}; median {:.0}",
                    e.kappa,
                    e.kappa_interval[0],
                    e.kappa_interval[1],
                    e.tail_from,
                    e.kappa_halves[0],
                    e.kappa_halves[1],
                    e.ks_p_value,
                    e.median
                ),
                None => "too few lifetimes in the tail for an escape rate".to_owned(),
            };
            let short = match &d.escape {
                Some(e) if (self.spec.base.t_end - e.tail_from) * e.kappa < 1.0 => format!(
                    " — the tail spans {:.0} time units, less than 1/κ: too short to trust \
                     (a longer --t-end, or an earlier --tail-from)",
                    self.spec.base.t_end - e.tail_from
                ),
                _ => String::new(),
            };
            let kg = match &d.kantz_grassberger {
                Some(kg) => format!(
                    "; saddle entropy h = {:.3e}, partial dimension {:.3}",
                    kg.ks_entropy, kg.partial_dimension
                ),
                None => String::new(),
            };
            out.push_str(&format!(
                "δ = {}: {} settled, {} censored; {escape}{kg}{short}\n",
                d.delta, d.events, d.censored
            ));
        }
        let saddle = &self.saddle;
        let lyapunov = match &saddle.lyapunov {
            Some(l) => format!(
                ", their exponent over the transient λ = {:.3e} ± {:.1e}",
                l.mean, l.error
            ),
            None => String::new(),
        };
        out.push_str(&format!(
            "saddle: {} trajectories still in their transient at t = {:.0}, sampled at t = {:.0}{lyapunov}\n",
            saddle.points.len(),
            2.0 * saddle.time,
            saddle.time
        ));
        out
    }
}

/// The colour of attractor `id` of `attractors` in the figure and the recording, as a
/// basin's: the no-roll orbit yellow, the roll orbits from the basins' palette in the order
/// of their ids, capsize black, the unsettled light grey.
#[cfg(any(feature = "figures", feature = "recording"))]
fn attractor_colour(attractors: &[Attractor], id: usize) -> [u8; 3] {
    use crate::palette;
    let rolls = |a: &Attractor| {
        a.settling == Settling::Orbit
            && a.a2
                .is_some_and(|a2| a2 >= crate::analysis::QUIET_AMPLITUDE)
    };
    let a = &attractors[id];
    match a.settling {
        Settling::Orbit if !rolls(a) => palette::NO_ROLL,
        Settling::Orbit => {
            let rank = attractors[..id].iter().filter(|b| rolls(b)).count();
            palette::ROLL_ATTRACTORS[rank % palette::ROLL_ATTRACTORS.len()]
        }
        Settling::Capsized => palette::CAPSIZED,
        Settling::Unsettled => palette::UNSETTLED,
    }
}

impl ExperimentResult for TransientResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        s.title.clone().unwrap_or_else(|| {
            format!(
                "transients of {} trajectories{} ({}) — {}; {}",
                self.completeness.planned,
                super::range::of_ship(s.ship.as_ref()),
                s.ensemble,
                s.base.params,
                settings(&s.base)
            )
        })
    }

    /// The trajectories (`trajectory,x,xdot,phi,phidot,attractor,ended_at,tau_<δ>…,
    /// ftle_transient,ftle_attractor,lyapunov`, a lifetime empty when censored), and the
    /// companions `attractors`, `survival` (`delta,t,at_risk,events,censored,survival`),
    /// `escape` (a row per δ) and `saddle` (`trajectory,t,x,xdot,phi,phidot`).
    fn tables(&self) -> Vec<Table<'_>> {
        vec![
            self.trajectory_table(),
            self.attractor_table(),
            self.survival_table(),
            self.escape_table(),
            self.saddle_table(),
        ]
    }

    fn report(&self) -> Option<String> {
        Some(self.summary())
    }

    fn json(&self) -> Option<serde_json::Value> {
        let distances: Vec<serde_json::Value> = self
            .distances
            .iter()
            .map(|d| {
                serde_json::json!({
                    "delta": d.delta,
                    "events": d.events,
                    "censored": d.censored,
                    "escape": d.escape,
                    "kantz_grassberger": d.kantz_grassberger,
                })
            })
            .collect();
        Some(serde_json::json!({
            "trajectories": self.completeness.planned,
            "present": self.completeness.present,
            "complete": self.completeness.is_complete(),
            "t_end": self.spec.base.t_end,
            "attractors": self.attractors,
            "distances": distances,
            "saddle": {
                "time": self.saddle.time,
                "points": self.saddle.points.len(),
                "lyapunov": self.saddle.lyapunov,
            },
        }))
    }
}
