//! One trajectory's transient (see the module documentation of [`super`]): its run on the
//! ensemble engine, the stable orbit its end state lies on by Newton's method, its second run
//! with the distance to that orbit at every section, and its lifetimes; and the attractors
//! the trajectories of a study end on.

use super::{Attractor, Transient};
use crate::analysis::{Diagnosis, Regime};
use crate::continuation::Shooting;
use crate::ensemble::{diagnose_all, in_chunks, Jobs};
use crate::experiments::basin::section_period;
use crate::model::{PitchRoll, State};
use crate::simulation::{Ending, Run, Section};
use crate::work::{Control, Progress};
use rayon::prelude::*;
use std::fmt;

/// How a trajectory's transient ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Settling {
    /// On a stable periodic orbit.
    Orbit,
    /// By capsizing (or diverging): its lifetime is the last section time before the capsize.
    Capsized,
    /// On no stable periodic orbit by `t_end` (a chaotic or quasi-periodic attractor, or a
    /// transient still under way): censored at every distance.
    Unsettled,
}

impl fmt::Display for Settling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Settling::Orbit => "orbit",
            Settling::Capsized => "capsized",
            Settling::Unsettled => "unsettled",
        })
    }
}

/// The stable periodic orbit a trajectory ends on, as Newton found it from its end state.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Orbit {
    /// Its period, in forcing periods (the smallest).
    pub period: u32,
    /// Its section points `P^j(u)`, `j = 0 … period − 1`.
    pub points: Vec<State>,
    /// The largest modulus of its Floquet multipliers (below 1: it is stable).
    pub max_abs_multiplier: f64,
    /// Its roll amplitude.
    pub a2: f64,
}

/// What a transient study keeps of one trajectory: the unit of a sharded study.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    /// Its initial state.
    pub initial: State,
    /// How its transient ended.
    pub settling: Settling,
    /// The model time its (first) run was integrated for: `t_end`, or less when it capsized
    /// or converged on its orbit early.
    pub ended_at: f64,
    /// The orbit it ends on, for [`Settling::Orbit`].
    pub orbit: Option<Orbit>,
    /// Its lifetime at each distance of the spec (`None`: censored).
    pub lifetimes: Vec<Option<f64>>,
}

/// Two orbits are one when their section points match to this (max-norm): far above Newton's
/// tolerance (1e-10), far below the distance between distinct orbits.
const SAME_ORBIT: f64 = 1e-6;

/// The end state's distance from a periodic repetition that a run which ran to `t_end`
/// without the engine's early stop must be within for its period to be read off its sections.
const PERIOD_TOLERANCE: f64 = 1e-3;

impl Transient {
    /// The trajectories `units` (increasing indices), block by block as the iterator is
    /// consumed; each of their two runs reported to `ctl.progress` once done (a run left
    /// unstarted by a stop, or a second run not needed, as done too). `None` for one a stop left
    /// undone.
    pub(super) fn trajectories<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> impl Iterator<Item = Option<Trajectory>> + 'a {
        let block = ctl.block;
        let blocks = (0..units.len()).step_by(block);
        blocks.flat_map(move |start| {
            let block = &units[start..(start + block).min(units.len())];
            self.block(block, ctl)
        })
    }

    /// One block of trajectories: their first runs, their orbits, their second runs.
    fn block(&self, units: &[usize], ctl: &Control) -> Vec<Option<Trajectory>> {
        let runs: Vec<Run> = units
            .iter()
            .map(|&u| self.run.starting_at(self.initials[u]))
            .collect();
        let opts = self.diagnostics();
        let first = diagnose_all(&runs, &opts, ctl);
        // A run still on its way at `t_end` ends on the stable orbit it is within the largest
        // δ of, or on none (see `orbit_of`).
        let reach = self.spec.deltas[0];
        // The orbits, by Newton on the plain path, in parallel.
        let found: Vec<Option<Result<Orbit, ()>>> = first
            .par_iter()
            .zip(&runs)
            .map(|(d, run)| {
                let d = d.as_ref()?;
                Some(match d.outcome.ending {
                    Ending::Completed => orbit_of(d, run, reach).ok_or(()),
                    _ => Err(()),
                })
            })
            .collect();
        let settled: Vec<(usize, Run, &Orbit)> = found
            .iter()
            .zip(&runs)
            .enumerate()
            .filter_map(|(slot, (f, run))| match f {
                Some(Ok(orbit)) => Some((slot, *run, orbit)),
                _ => None,
            })
            .collect();
        let distances = self.distances(&settled, ctl);
        // The second runs of those that settled on no orbit are none: done.
        for _ in settled.len()..units.len() {
            ctl.progress.point_done();
        }
        let deltas = &self.spec.deltas;
        let period = self.run.params().forcing_period();
        let section_before = |t: f64| period * (t / period).floor();
        let out: Vec<Option<Trajectory>> = units
            .iter()
            .enumerate()
            .map(|(slot, &u)| {
                let d = first[slot].as_ref()?;
                let initial = self.initials[u];
                let ended_at = d.outcome.t_last;
                let trajectory = match (&found[slot], d.outcome.ending) {
                    (Some(Ok(orbit)), _) => {
                        let far = distances.get(&slot)?;
                        Trajectory {
                            initial,
                            settling: Settling::Orbit,
                            ended_at,
                            orbit: Some(orbit.clone()),
                            lifetimes: far.lifetimes(deltas),
                        }
                    }
                    (_, Ending::Capsized { t } | Ending::Diverged { t, .. }) => Trajectory {
                        initial,
                        settling: Settling::Capsized,
                        ended_at,
                        orbit: None,
                        lifetimes: vec![Some(section_before(t)); deltas.len()],
                    },
                    _ => Trajectory {
                        initial,
                        settling: Settling::Unsettled,
                        ended_at,
                        orbit: None,
                        lifetimes: vec![None; deltas.len()],
                    },
                };
                Some(trajectory)
            })
            .collect();
        out
    }

    /// The second runs of the settled trajectories (slot, run, orbit points) on the engine,
    /// with every section's distance to the orbit; by slot.
    fn distances(
        &self,
        settled: &[(usize, Run, &Orbit)],
        ctl: &Control,
    ) -> std::collections::HashMap<usize, Far> {
        let deltas = &self.spec.deltas;
        let done = in_chunks(
            settled,
            &self.diagnostics(),
            ctl,
            |chunk| Distances {
                chunk,
                progress: ctl.progress,
                next: 0,
                deltas,
                far: vec![None; chunk.len()],
                last_distance: vec![f64::INFINITY; chunk.len()],
                last_far: vec![vec![f64::NEG_INFINITY; deltas.len()]; chunk.len()],
            },
            |jobs| jobs.far.into_iter().collect(),
        );
        // Second runs a stop left undone count as done.
        for _ in done.iter().filter(|far| far.is_none()) {
            ctl.progress.point_done();
        }
        settled
            .iter()
            .zip(done)
            .filter_map(|(&(slot, ..), far)| far.map(|far| (slot, far)))
            .collect()
    }
}

/// The periods Newton tries from the end state of a run that settled with none (still on its
/// way at `t_end`): the periods of the pitch–roll model's roll orbits and their doublings.
const PERIODS_TRIED: [u32; 4] = [1, 2, 3, 4];

/// The stable orbit a completed run ends on: Newton's method on the stroboscopic map from its
/// last section, with the period the run settled with (the engine's converged cycle, the
/// classification's, or the repetition of its last sections) or, for a run still on its way,
/// with each of [`PERIODS_TRIED`], the nearest stable orbit found kept. `None` when Newton
/// finds no stable orbit, or the last section is farther than `reach` from the one it finds.
fn orbit_of(d: &Diagnosis, run: &Run, reach: f64) -> Option<Orbit> {
    let end = d.sections.last()?.state;
    let settled_with = match (d.early_stop, d.classification.regime) {
        (Some(stop), _) => Some(stop.period),
        (None, Regime::Periodic) => d.classification.period,
        _ => {
            let states: Vec<State> = d.sections.iter().map(|s| s.state).collect();
            section_period(&states, PERIOD_TOLERANCE).map(|p| p as u32)
        }
    };
    let periods = match settled_with {
        Some(p) => vec![p],
        None => PERIODS_TRIED.to_vec(),
    };
    let system = PitchRoll::new(*run.params()).ok()?;
    let shooting = Shooting::for_step(&system, run.spec().dt);
    periods
        .into_iter()
        .filter_map(|period| {
            let found = shooting.converge(&system, &end, period).ok()?;
            let period = shooting.minimal_period(&system, &found.point, period);
            let orbit = shooting.converge(&system, &found.point, period).ok()?;
            if !orbit.stable() {
                return None;
            }
            let points: Vec<State> = (0..period)
                .map(|j| shooting.map(&system, &orbit.point, j, false).state)
                .collect();
            let orbit = Orbit {
                period,
                points,
                max_abs_multiplier: orbit.max_abs_multiplier(),
                a2: orbit.a2,
            };
            let distance = orbit.distance(&end);
            (distance <= reach).then_some((distance, orbit))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, orbit)| orbit)
}

impl Orbit {
    /// The max-norm distance from `y` to the nearest of the orbit's section points.
    fn distance(&self, y: &State) -> f64 {
        self.points
            .iter()
            .map(|p| (y - p).amax())
            .fold(f64::INFINITY, f64::min)
    }
}

/// What a second run left: the last section time at which it was farther than each δ, and its
/// distance at its last section.
#[derive(Debug, Clone)]
struct Far {
    last_far: Vec<f64>,
    last_distance: f64,
}

impl Far {
    /// The lifetime at each δ: the last time farther than δ (0 if it never was), or `None`
    /// (censored) when the last section is still farther than δ.
    fn lifetimes(&self, deltas: &[f64]) -> Vec<Option<f64>> {
        deltas
            .iter()
            .zip(&self.last_far)
            .map(|(&delta, &t)| (self.last_distance <= delta).then_some(t.max(0.0)))
            .collect()
    }
}

/// A chunk of second runs as the engine's job source, following every section.
struct Distances<'a> {
    chunk: &'a [(usize, Run, &'a Orbit)],
    progress: &'a dyn Progress,
    next: usize,
    deltas: &'a [f64],
    far: Vec<Option<Far>>,
    last_distance: Vec<f64>,
    last_far: Vec<Vec<f64>>,
}

impl Jobs for Distances<'_> {
    fn next(&mut self) -> Option<(usize, Run)> {
        let (_, run, _) = self.chunk.get(self.next)?;
        self.next += 1;
        Some((self.next - 1, *run))
    }

    fn on_section(&mut self, key: usize, section: &Section) {
        let distance = self.chunk[key].2.distance(&section.state);
        for (d, &delta) in self.deltas.iter().enumerate() {
            if distance > delta {
                self.last_far[key][d] = section.t;
            }
        }
        self.last_distance[key] = distance;
    }

    fn finish(&mut self, key: usize, _diagnosis: Diagnosis) {
        self.far[key] = Some(Far {
            last_far: std::mem::take(&mut self.last_far[key]),
            last_distance: self.last_distance[key],
        });
        self.progress.point_done();
    }
}

/// The attractors the trajectories end on and each trajectory's: the stable orbits in the
/// order their first trajectory comes, then capsize, then the unsettled (see [`Attractor`]).
pub(super) fn attractors(
    trajectories: &[(usize, Trajectory)],
    run: &Run,
) -> (Vec<Attractor>, Vec<usize>) {
    let forcing_period = run.params().forcing_period();
    let mut orbits: Vec<(&Orbit, usize)> = Vec::new();
    let mut of: Vec<Option<usize>> = Vec::with_capacity(trajectories.len());
    for (_, t) in trajectories {
        of.push(t.orbit.as_ref().map(|orbit| {
            let same = |(o, _): &(&Orbit, usize)| {
                o.period == orbit.period
                    && orbit
                        .points
                        .iter()
                        .all(|p| o.points.iter().any(|q| (p - q).amax() <= SAME_ORBIT))
            };
            match orbits.iter().position(same) {
                Some(k) => {
                    orbits[k].1 += 1;
                    k
                }
                None => {
                    orbits.push((orbit, 1));
                    orbits.len() - 1
                }
            }
        }));
    }
    let present = trajectories.len().max(1) as f64;
    let mut attractors: Vec<Attractor> = orbits
        .iter()
        .enumerate()
        .map(|(id, (o, n))| {
            let rate = o.max_abs_multiplier.ln() / (f64::from(o.period) * forcing_period);
            Attractor {
                id,
                description: format!(
                    "period-{} orbit, a2 = {:.4}, Floquet rate μ = {:.3e}",
                    o.period, o.a2, rate
                ),
                settling: Settling::Orbit,
                period: Some(o.period),
                point: Some(o.points[0].into()),
                a2: Some(o.a2),
                max_abs_multiplier: Some(o.max_abs_multiplier),
                floquet_rate: Some(rate),
                trajectories: *n,
                share: *n as f64 / present,
            }
        })
        .collect();
    let mut class = |settling: Settling, description: &str| {
        let n = trajectories
            .iter()
            .filter(|(_, t)| t.settling == settling)
            .count();
        (n > 0).then(|| {
            attractors.push(Attractor {
                id: attractors.len(),
                description: description.to_owned(),
                settling,
                period: None,
                point: None,
                a2: None,
                max_abs_multiplier: None,
                floquet_rate: None,
                trajectories: n,
                share: n as f64 / present,
            });
            attractors.len() - 1
        })
    };
    let capsized = class(Settling::Capsized, "capsized (or diverged)");
    let unsettled = class(
        Settling::Unsettled,
        &format!(
            "on no stable periodic orbit by t = {} (censored)",
            run.spec().t_end
        ),
    );
    let attractor_of = trajectories
        .iter()
        .zip(of)
        .map(|((_, t), orbit)| match (orbit, t.settling) {
            (Some(k), _) => k,
            (None, Settling::Capsized) => capsized.expect("a capsize class when one capsized"),
            _ => unsettled.expect("an unsettled class when one is unsettled"),
        })
        .collect();
    (attractors, attractor_of)
}
