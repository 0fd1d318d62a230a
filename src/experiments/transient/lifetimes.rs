//! One trajectory's transient (see the module documentation of [`super`]): its run on the
//! ensemble engine, the stable orbit its end state lies on by Newton's method, its second run
//! with the distance to that orbit at every section, and its lifetimes; and the attractors
//! the trajectories of a study end on.

use super::{Attractor, CloudPoint, CloudWatcher, Transient};
use crate::analysis::{Diagnosis, DiagnosticsOptions, Regime};
use crate::continuation::Shooting;
use crate::ensemble::{diagnose_all, in_chunks, in_lockstep, Jobs, LANES};
use crate::experiments::basin::section_period;
use crate::model::lanes::LaneModel;
use crate::model::{Model, State};
use crate::simulation::{Ending, ModelChoice, Run, Section, WithModel};
use crate::work::{Control, Progress};
use rayon::prelude::*;
use std::collections::HashMap;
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
    /// Its finite-time Lyapunov exponent over its transient: from 0 to its lifetime at the
    /// largest δ (to its last section when censored there); `None` over less than a forcing
    /// period.
    pub ftle_transient: Option<f64>,
    /// Its finite-time Lyapunov exponent once settled: from its lifetime at the smallest δ to
    /// its last section, when settled there at least [`SETTLED_PERIODS`] forcing periods
    /// before it.
    pub ftle_attractor: Option<f64>,
    /// Its largest Lyapunov exponent over the steady window (as `sweep --lyapunov`).
    pub lyapunov: Option<f64>,
    /// Its state at the saddle's time, kept when it was still in its transient (farther than
    /// the largest δ from its attractor) at twice that time: a point of the sprinkler's
    /// sample of the chaotic saddle.
    pub saddle_point: Option<State>,
}

/// The fewest forcing periods over which a settled trajectory's exponent is reported.
pub const SETTLED_PERIODS: f64 = 10.0;

/// Two orbits are one when their section points match to this (max-norm): far above Newton's
/// tolerance (1e-10), far below the distance between distinct orbits.
const SAME_ORBIT: f64 = 1e-6;

/// The end state's distance from a periodic repetition that a run which ran to `t_end`
/// without the engine's early stop must be within for its period to be read off its sections.
const PERIOD_TOLERANCE: f64 = 1e-3;

impl Transient {
    /// The trajectories `units` (increasing indices), block by block as the iterator is
    /// consumed; each of their two runs reported to `ctl.progress` once done (a run left
    /// unstarted by a stop as done too).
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
        let firsts = self.firsts(units, ctl);
        let followed = self.to_follow(&firsts, ctl);
        let far = self.follow(&followed, ctl);
        self.trajectories_of(units, &firsts, far)
    }

    /// The first runs of `units` and the orbits they end on (`None`: a run a stop cut short).
    pub(super) fn firsts(&self, units: &[usize], ctl: &Control) -> Vec<Option<First>> {
        self.model.dispatch(Firsts {
            transient: self,
            units,
            ctl,
        })
    }

    /// The second runs of the trajectories present (the others reported done).
    pub(super) fn to_follow<'a>(
        &self,
        firsts: &'a [Option<First>],
        ctl: &Control,
    ) -> Vec<Followed<'a>> {
        let followed: Vec<Followed> = firsts
            .iter()
            .enumerate()
            .filter_map(|(slot, first)| {
                let first = first.as_ref()?;
                Some(Followed {
                    slot,
                    run: first.run,
                    orbit: first.orbit.as_ref(),
                })
            })
            .collect();
        for _ in followed.len()..firsts.len() {
            ctl.progress.point_done();
        }
        followed
    }

    /// The trajectories `units` from their first runs and what their second runs left (by
    /// slot); `None` for those a stop cut short.
    pub(super) fn trajectories_of(
        &self,
        units: &[usize],
        firsts: &[Option<First>],
        followed: HashMap<usize, Far>,
    ) -> Vec<Option<Trajectory>> {
        let deltas = &self.spec.deltas;
        let period = self.run.params().forcing_period();
        let section_before = |t: f64| period * (t / period).floor();
        units
            .iter()
            .enumerate()
            .map(|(slot, &u)| {
                let first = firsts[slot].as_ref()?;
                let far = followed.get(&slot)?;
                let lifetimes = match first.settling() {
                    Settling::Orbit => far.lifetimes(deltas),
                    Settling::Capsized => vec![Some(section_before(first.t_last)); deltas.len()],
                    Settling::Unsettled => vec![None; deltas.len()],
                };
                let saddle_point = far
                    .saddle_point
                    .filter(|_| lifetimes[0].is_none_or(|tau| tau >= 2.0 * self.saddle_time()));
                Some(Trajectory {
                    initial: self.initials[u],
                    settling: first.settling(),
                    ended_at: first.t_last,
                    orbit: first.orbit.clone(),
                    ftle_transient: far.ftle_transient(deltas[0], period),
                    ftle_attractor: far.ftle_attractor(lifetimes[deltas.len() - 1], period),
                    lyapunov: far.lyapunov,
                    lifetimes,
                    saddle_point,
                })
            })
            .collect()
    }

    /// The options of the second runs: the exponent on, one section kept (they are followed
    /// as they come; the diagnosis gives only the exponent).
    fn follow_options(&self) -> DiagnosticsOptions {
        DiagnosticsOptions {
            lyapunov: true,
            section_limit: 1,
            ..self.diagnostics()
        }
    }

    /// The section index of the saddle's time.
    fn saddle_k(&self) -> u64 {
        (self.saddle_time() / self.run.params().forcing_period()).round() as u64
    }

    /// The second runs (each with its tangent vector) on the engine, following every section:
    /// its distance to the trajectory's orbit, its log stretch, its state at the saddle's
    /// time; by slot.
    fn follow(&self, followed: &[Followed], ctl: &Control) -> HashMap<usize, Far> {
        let done = self.model.dispatch(Follow {
            transient: self,
            followed,
            ctl,
        });
        followed
            .iter()
            .zip(done)
            .filter(|(_, far)| far.finished)
            .map(|(f, far)| (f.slot, far))
            .collect()
    }

    /// A chunk of second runs as the engine's job source, runs of the model `model` makes of
    /// the paper model's.
    fn following<'a, M, F>(
        &'a self,
        chunk: &'a [Followed<'a>],
        model: F,
        ctl: &'a Control,
    ) -> Following<'a, M, F> {
        let deltas = &self.spec.deltas;
        Following {
            chunk,
            model,
            progress: ctl.progress,
            next: 0,
            deltas,
            saddle_k: self.saddle_k(),
            far: vec![Far::new(deltas.len()); chunk.len()],
            _model: std::marker::PhantomData,
        }
    }

    /// The second runs in lockstep (see [`in_lockstep`]), every `every` sections showing
    /// `watcher` the cloud of the trajectories still running; by slot. The trajectories'
    /// attractors are `attractor_of` (by slot), as the result will number them.
    pub(super) fn follow_in_lockstep(
        &self,
        followed: &[Followed],
        attractor_of: &[Option<usize>],
        every: u64,
        ctl: &Control,
        watcher: &mut dyn CloudWatcher,
    ) -> HashMap<usize, Far> {
        let period = self.run.params().forcing_period();
        let last = (self.spec.base.t_end / period + 1e-9).floor() as u64;
        let every = every.max(1);
        let sections: Vec<u64> = (0..=last)
            .step_by(every as usize)
            .chain((!last.is_multiple_of(every)).then_some(last))
            .collect();
        let far = self.model.dispatch(FollowInLockstep {
            transient: self,
            followed,
            attractor_of,
            sections: &sections,
            period,
            ctl,
            watcher,
        });
        followed
            .iter()
            .zip(far)
            .filter(|(_, far)| far.finished)
            .map(|(f, far)| (f.slot, far))
            .collect()
    }
}

/// [`Transient::firsts`] with the model as a type.
struct Firsts<'a> {
    transient: &'a Transient,
    units: &'a [usize],
    ctl: &'a Control<'a>,
}

impl WithModel for Firsts<'_> {
    type Output = Vec<Option<First>>;

    fn with_model<M: LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Self::Output {
        let Firsts {
            transient,
            units,
            ctl,
        } = self;
        let runs: Vec<Run> = units
            .iter()
            .map(|&u| transient.run.starting_at(transient.initials[u]))
            .collect();
        let of_model: Vec<Run<M>> = runs.iter().map(model).collect();
        let first = diagnose_all(&of_model, &transient.diagnostics(), ctl);
        // A run still on its way at `t_end` ends on the stable orbit it is within the largest
        // δ of, or on none (see `orbit_of`).
        let reach = transient.spec.deltas[0];
        // The orbits, by Newton on the plain path, in parallel.
        first
            .into_par_iter()
            .zip(runs.into_par_iter().zip(of_model))
            .map(|(d, (run, of_model))| {
                let d = d?;
                let orbit = match d.outcome.ending {
                    Ending::Completed => orbit_of(&d, &of_model, reach),
                    _ => None,
                };
                Some(First {
                    run,
                    ending: d.outcome.ending,
                    t_last: d.outcome.t_last,
                    orbit,
                })
            })
            .collect()
    }
}

/// [`Transient::follow`] with the model as a type: what each second run left, in order.
struct Follow<'a> {
    transient: &'a Transient,
    followed: &'a [Followed<'a>],
    ctl: &'a Control<'a>,
}

impl WithModel for Follow<'_> {
    type Output = Vec<Far>;

    fn with_model<M: LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Self::Output {
        let Follow {
            transient,
            followed,
            ctl,
        } = self;
        in_chunks(
            followed,
            &transient.follow_options(),
            ctl,
            |chunk| transient.following(chunk, model, ctl),
            |jobs| jobs.far,
        )
    }
}

/// [`Transient::follow_in_lockstep`] with the model as a type: what each second run left, in
/// order.
struct FollowInLockstep<'a, 'w> {
    transient: &'a Transient,
    followed: &'a [Followed<'a>],
    attractor_of: &'a [Option<usize>],
    sections: &'a [u64],
    period: f64,
    ctl: &'a Control<'a>,
    watcher: &'w mut dyn CloudWatcher,
}

impl WithModel for FollowInLockstep<'_, '_> {
    type Output = Vec<Far>;

    fn with_model<M: LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Self::Output {
        let FollowInLockstep {
            transient,
            followed,
            attractor_of,
            sections,
            period,
            ctl,
            watcher,
        } = self;
        let mut groups: Vec<_> = followed
            .chunks(LANES)
            .map(|chunk| transient.following(chunk, model, ctl))
            .collect();
        let largest = transient.spec.deltas[0];
        in_lockstep(
            &mut groups,
            &transient.follow_options(),
            ctl,
            sections,
            |group, k| group.cloud(k, largest),
            |k, parts| {
                let points: Vec<CloudPoint> = parts
                    .into_iter()
                    .flatten()
                    .map(|(slot, state, settled)| CloudPoint {
                        trajectory: slot,
                        state,
                        settled_on: if settled { attractor_of[slot] } else { None },
                    })
                    .collect();
                watcher.section(k, k as f64 * period, &points, followed.len());
            },
        );
        groups.into_iter().flat_map(|g| g.far).collect()
    }
}

/// The memory a trajectory takes while the study runs with its cloud: what its first run
/// left, its second run's record and its lanes (of `model`'s engine).
pub(super) fn in_flight_bytes(model: ModelChoice) -> usize {
    /// A run's share of the lanes, with the model as a type.
    struct LaneBytes;
    impl WithModel for LaneBytes {
        type Output = usize;
        fn with_model<M: LaneModel>(
            self,
            _: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
        ) -> usize {
            crate::ensemble::lockstep_bytes_per_run::<M>()
        }
    }
    std::mem::size_of::<Option<First>>()
        + std::mem::size_of::<Followed>()
        + std::mem::size_of::<Far>()
        + model.dispatch(LaneBytes)
}

/// What a trajectory's first run left: its run, how it ended, the orbit it ends on.
pub(super) struct First {
    run: Run,
    ending: Ending,
    t_last: f64,
    orbit: Option<Orbit>,
}

impl First {
    /// How its transient ended: on its orbit, by capsizing, or neither by `t_end`.
    pub(super) fn settling(&self) -> Settling {
        match (&self.orbit, self.ending) {
            (Some(_), _) => Settling::Orbit,
            (_, Ending::Capsized { .. } | Ending::Diverged { .. }) => Settling::Capsized,
            _ => Settling::Unsettled,
        }
    }

    /// The orbit it ends on.
    pub(super) fn orbit(&self) -> Option<&Orbit> {
        self.orbit.as_ref()
    }
}

/// A trajectory to run again: its slot in the block, its run, the orbit it ends on.
pub(super) struct Followed<'a> {
    slot: usize,
    run: Run,
    orbit: Option<&'a Orbit>,
}

/// The periods Newton tries from the end state of a run that settled with none (still on its
/// way at `t_end`): the periods of the pitch–roll model's roll orbits and their doublings.
const PERIODS_TRIED: [u32; 4] = [1, 2, 3, 4];

/// The stable orbit a completed run ends on: Newton's method on the stroboscopic map from its
/// last section, with the period the run settled with (the engine's converged cycle, the
/// classification's, or the repetition of its last sections) or, for a run still on its way,
/// with each of [`PERIODS_TRIED`], the nearest stable orbit found kept. `None` when Newton
/// finds no stable orbit, or the last section is farther than `reach` from the one it finds.
fn orbit_of<M: Model>(d: &Diagnosis, run: &Run<M>, reach: f64) -> Option<Orbit> {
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
    let system = run.system();
    let shooting = Shooting::for_step(system, run.spec().dt);
    periods
        .into_iter()
        .filter_map(|period| {
            let found = shooting.converge(system, &end, period).ok()?;
            let period = shooting.minimal_period(system, &found.point, period);
            let orbit = shooting.converge(system, &found.point, period).ok()?;
            if !orbit.stable() {
                return None;
            }
            let points: Vec<State> = (0..period)
                .map(|j| shooting.map(system, &orbit.point, j, false).state)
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

/// What a second run left: the last section time at which it was farther than each δ, its
/// log stretch there for the largest and the smallest δ and at its last section, its distance
/// at its last section, its state at the saddle's time and its exponent.
#[derive(Debug, Clone)]
pub(super) struct Far {
    last_far: Vec<f64>,
    /// (t, log stretch) at the last section farther than the largest δ (`(0, 0)` if none).
    transient_end: (f64, f64),
    /// (t, log stretch) at the last section farther than the smallest δ (`(0, 0)` if none).
    settled_from: (f64, f64),
    /// (t, log stretch) at the last section.
    last: (f64, f64),
    last_distance: f64,
    /// The index and the state of the last section.
    last_k: u64,
    last_state: State,
    saddle_point: Option<State>,
    lyapunov: Option<f64>,
    finished: bool,
}

impl Far {
    fn new(deltas: usize) -> Self {
        Self {
            last_far: vec![f64::NEG_INFINITY; deltas],
            transient_end: (0.0, 0.0),
            settled_from: (0.0, 0.0),
            last: (0.0, 0.0),
            last_distance: f64::INFINITY,
            last_k: u64::MAX,
            last_state: State::zeros(),
            saddle_point: None,
            lyapunov: None,
            finished: false,
        }
    }

    /// The lifetime at each δ: the last time farther than δ (0 if it never was), or `None`
    /// (censored) when the last section is still farther than δ.
    fn lifetimes(&self, deltas: &[f64]) -> Vec<Option<f64>> {
        deltas
            .iter()
            .zip(&self.last_far)
            .map(|(&delta, &t)| (self.last_distance <= delta).then_some(t.max(0.0)))
            .collect()
    }

    /// The exponent over the transient, which ended at the last section farther than
    /// `largest` (the largest δ) or, censored there, lasts until the last section at least
    /// (see [`Trajectory::ftle_transient`]).
    fn ftle_transient(&self, largest: f64, period: f64) -> Option<f64> {
        let (t, stretch) = if self.last_distance <= largest {
            self.transient_end
        } else {
            self.last
        };
        Some(stretch / t).filter(|e| t >= period && e.is_finite())
    }

    /// The exponent once settled within the smallest δ at `settled` (see
    /// [`Trajectory::ftle_attractor`]).
    fn ftle_attractor(&self, settled: Option<f64>, period: f64) -> Option<f64> {
        settled?;
        let (t0, s0) = self.settled_from;
        let (t1, s1) = self.last;
        Some((s1 - s0) / (t1 - t0)).filter(|e| t1 - t0 >= SETTLED_PERIODS * period && e.is_finite())
    }
}

/// A chunk of second runs as the engine's job source, following every section; runs of the
/// model `model` makes of the paper model's.
pub(super) struct Following<'a, M, F> {
    chunk: &'a [Followed<'a>],
    model: F,
    _model: std::marker::PhantomData<M>,
    progress: &'a dyn Progress,
    next: usize,
    deltas: &'a [f64],
    saddle_k: u64,
    far: Vec<Far>,
}

impl<M, F> Following<'_, M, F> {
    /// The runs of the chunk at their section `k` (those that ended before it have none):
    /// (slot, state, within `largest` of its orbit).
    fn cloud(&self, k: u64, largest: f64) -> Vec<(usize, State, bool)> {
        self.chunk
            .iter()
            .zip(&self.far)
            .filter(|(_, far)| far.last_k == k)
            .map(|(f, far)| (f.slot, far.last_state, far.last_distance <= largest))
            .collect()
    }
}

impl<M: LaneModel, F: Fn(&Run) -> Run<M>> Jobs for Following<'_, M, F> {
    type Model = M;
    fn next(&mut self) -> Option<(usize, Run<M>)> {
        let run = (self.model)(&self.chunk.get(self.next)?.run);
        self.next += 1;
        Some((self.next - 1, run))
    }

    fn on_section(&mut self, key: usize, section: &Section) {
        let distance = self.chunk[key]
            .orbit
            .map_or(f64::INFINITY, |orbit| orbit.distance(&section.state));
        let far = &mut self.far[key];
        let here = (section.t, section.log_stretch.unwrap_or(f64::NAN));
        for (d, &delta) in self.deltas.iter().enumerate() {
            if distance > delta {
                far.last_far[d] = section.t;
            }
        }
        if distance > self.deltas[0] {
            far.transient_end = here;
        }
        if distance > self.deltas[self.deltas.len() - 1] {
            far.settled_from = here;
        }
        far.last = here;
        far.last_distance = distance;
        far.last_k = section.k;
        far.last_state = section.state;
        if section.k == self.saddle_k {
            far.saddle_point = Some(section.state);
        }
    }

    fn finish(&mut self, key: usize, diagnosis: Diagnosis) {
        let far = &mut self.far[key];
        far.lyapunov = diagnosis.lyapunov;
        far.finished = true;
        self.progress.point_done();
    }
}

/// The attractors the trajectories end on and each trajectory's: the stable orbits in the
/// order their first trajectory comes, then capsize, then the unsettled (see [`Attractor`]).
/// `ends` are the trajectories' settlings and orbits, in order.
pub(super) fn attractors(
    ends: &[(Settling, Option<&Orbit>)],
    run: &Run,
) -> (Vec<Attractor>, Vec<usize>) {
    let forcing_period = run.params().forcing_period();
    let mut orbits: Vec<(&Orbit, usize)> = Vec::new();
    let mut of: Vec<Option<usize>> = Vec::with_capacity(ends.len());
    for (_, orbit) in ends {
        of.push(orbit.map(|orbit| {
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
    let present = ends.len().max(1) as f64;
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
        let n = ends.iter().filter(|(s, _)| *s == settling).count();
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
    let attractor_of = ends
        .iter()
        .zip(of)
        .map(|((settling, _), orbit)| match (orbit, *settling) {
            (Some(k), _) => k,
            (None, Settling::Capsized) => capsized.expect("a capsize class when one capsized"),
            _ => unsettled.expect("an unsettled class when one is unsettled"),
        })
        .collect();
    (attractors, attractor_of)
}
