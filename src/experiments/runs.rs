//! The driver of the experiments whose points are runs: sweeps, atlases, bifurcation diagrams
//! and what comes. Such an experiment ([`RunPoints`]) says only how its runs are laid out
//! ([`Schedule`]: independent runs, or tracking passes), what each run is, what each run's
//! diagnosis leaves of it (a point), and how its points make its result; the driver gives it
//! the rest — its plan and cost ([`super::Plan`]), its run ([`super::Experiment`]) and its
//! units for shards and live updates ([`super::shard::Divisible`]) — written once for all of
//! them, and implemented for each by [`run_points!`].
//!
//! Independent runs go to the ensemble engine block by block ([`Control::block`] runs at a
//! time), each block reduced to its points as soon as it is done, so that the memory in
//! flight is a block's diagnoses, not every run's. Passes go in blocks of about as many
//! points, at least enough of them to fill the engine's lanes.

use super::tracking::{run_passes, Pass, PassPoint};
use super::{ExperimentResult, ExperimentSpec};
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::simulation::{ModelChoice, Run, Section, WithModel};
use crate::work::{Completeness, Control, Estimate};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// How an experiment's runs are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Schedule {
    /// Independent runs, each a unit of its own.
    Independent {
        /// How many.
        runs: usize,
    },
    /// Tracking passes (see [`super::tracking`]), each a unit.
    Passes {
        /// How many.
        passes: usize,
        /// The points of each.
        length: usize,
    },
}

/// An experiment whose points are runs (see the module documentation).
pub(crate) trait RunPoints: Sync {
    /// What one run leaves for the result.
    type Point: Serialize + DeserializeOwned + Clone + Send + Sync + 'static;
    /// The result.
    type Result: ExperimentResult + 'static;

    /// The specification, for shards' parts.
    fn specification(&self) -> ExperimentSpec;
    /// How the runs are laid out.
    fn schedule(&self) -> Schedule;
    /// What every run's diagnosis computes.
    fn diagnostics(&self) -> DiagnosticsOptions;
    /// The model the runs integrate (described by the paper model's runs).
    fn model(&self) -> ModelChoice;
    /// A run at the experiment's base settings, for its cost.
    fn typical_run(&self) -> &Run;
    /// The bytes of one point in the result.
    fn point_bytes(&self) -> f64 {
        std::mem::size_of::<Self::Point>() as f64
    }
    /// Independent run number `index`.
    fn run_of(&self, index: usize) -> Run;
    /// What independent run `index` leaves of its diagnosis.
    fn point_of(&self, index: usize, run: &Run, diagnosis: &Diagnosis) -> Self::Point;
    /// Pass number `pass`.
    fn pass(&self, pass: usize) -> Pass;
    /// What point `step` of pass `pass` leaves.
    fn pass_point(&self, pass: usize, step: usize, point: &PassPoint) -> Self::Point;
    /// The result from every present point, in unit order.
    fn assemble(&self, points: Vec<Self::Point>, completeness: Completeness) -> Self::Result;
}

/// Gives an experiment made of runs its `Plan`, `Experiment` and `Divisible` from the
/// driver: `run_points!(Sweep, SweepRow, SweepResult)` for a [`RunPoints`] whose points are
/// `SweepRow` and whose result is `SweepResult`.
macro_rules! run_points {
    ($kind:ty, $point:ty, $result:ty) => {
        impl $crate::experiments::Plan for $kind {
            fn planned(&self) -> usize {
                $crate::experiments::runs::planned(self)
            }

            fn estimate(&self) -> $crate::work::Estimate {
                $crate::experiments::runs::estimate(self)
            }
        }

        impl $crate::experiments::Experiment for $kind {
            type Result = $result;

            fn run(&self, ctl: $crate::work::Control) -> $result {
                $crate::experiments::shard::run_whole(self, ctl)
            }
        }

        /// The units are the independent runs in their order, or the passes.
        impl $crate::experiments::shard::Divisible for $kind {
            type Unit = Vec<$point>;

            fn specification(&self) -> $crate::experiments::ExperimentSpec {
                $crate::experiments::runs::RunPoints::specification(self)
            }

            fn units(&self) -> usize {
                $crate::experiments::runs::units(self)
            }

            fn unit_points(&self, _unit: usize) -> usize {
                $crate::experiments::runs::unit_points(self)
            }

            fn points_in(&self, unit: &Vec<$point>) -> usize {
                unit.len()
            }

            fn run_units<'a>(
                &'a self,
                units: Vec<usize>,
                ctl: &'a $crate::work::Control<'a>,
            ) -> Box<dyn Iterator<Item = Option<Vec<$point>>> + 'a> {
                $crate::experiments::runs::run_units(self, units, ctl)
            }

            fn assemble(&self, units: &mut dyn Iterator<Item = Option<Vec<$point>>>) -> $result {
                $crate::experiments::runs::assemble(self, units)
            }
        }
    };
}

pub(crate) use run_points;

/// The runs planned.
pub(crate) fn planned<T: RunPoints>(experiment: &T) -> usize {
    match experiment.schedule() {
        Schedule::Independent { runs } => runs,
        Schedule::Passes { passes, length } => passes * length,
    }
}

/// The runs, their steps, and the memory of the result and of the work in flight.
pub(crate) fn estimate<T: RunPoints>(experiment: &T) -> Estimate {
    let run = experiment.typical_run();
    let runs = planned(experiment) as u64;
    let threads = rayon::current_num_threads() as f64;
    Estimate {
        runs,
        steps: runs as f64 * run.steps() as f64,
        bytes: runs as f64 * experiment.point_bytes()
            + threads * diagnosis_bytes(&experiment.diagnostics(), run),
    }
}

/// The units: the independent runs, or the passes.
pub(crate) fn units<T: RunPoints>(experiment: &T) -> usize {
    match experiment.schedule() {
        Schedule::Independent { runs } => runs,
        Schedule::Passes { passes, .. } => passes,
    }
}

/// The points of a unit: one run, or a pass's.
pub(crate) fn unit_points<T: RunPoints>(experiment: &T) -> usize {
    match experiment.schedule() {
        Schedule::Independent { .. } => 1,
        Schedule::Passes { length, .. } => length,
    }
}

/// Runs the units `units`, announcing their points: independent runs in blocks of
/// [`Control::block`], passes in blocks of about as many points and at least enough of them
/// to fill the engine's lanes.
pub(crate) fn run_units<'a, T: RunPoints>(
    experiment: &'a T,
    units: Vec<usize>,
    ctl: &'a Control<'a>,
) -> Box<dyn Iterator<Item = Option<Vec<T::Point>>> + 'a> {
    let per_unit = unit_points(experiment);
    ctl.progress.add_planned((units.len() * per_unit) as u64);
    let opts = experiment.diagnostics();
    match experiment.schedule() {
        Schedule::Independent { .. } => diagnosed_in_blocks(
            units,
            (experiment.model(), opts),
            ctl,
            move |u| experiment.run_of(u),
            move |u, run, d| vec![experiment.point_of(u, run, d)],
        ),
        Schedule::Passes { length, .. } => {
            let lanes = crate::ensemble::LANES * rayon::current_num_threads();
            let per_block = (ctl.block / length.max(1)).max(lanes);
            let blocks = (0..units.len()).step_by(per_block);
            Box::new(blocks.flat_map(move |start| {
                let block = &units[start..(start + per_block).min(units.len())];
                let passes: Vec<Pass> = block.iter().map(|&u| experiment.pass(u)).collect();
                let done = run_passes(&passes, experiment.model(), &opts, ctl);
                block
                    .iter()
                    .zip(done)
                    .map(|(&u, points)| {
                        (!points.is_empty()).then(|| {
                            points
                                .iter()
                                .enumerate()
                                .map(|(step, p)| experiment.pass_point(u, step, p))
                                .collect()
                        })
                    })
                    .collect::<Vec<_>>()
            }))
        }
    }
}

/// The result from every unit's points, in unit order (`None`: missing).
pub(crate) fn assemble<T: RunPoints>(
    experiment: &T,
    units: &mut dyn Iterator<Item = Option<Vec<T::Point>>>,
) -> T::Result {
    let points: Vec<T::Point> = units.flatten().flatten().collect();
    let completeness = Completeness {
        planned: planned(experiment),
        present: points.len(),
    };
    experiment.assemble(points, completeness)
}

/// The runs of `units` (`run_of` gives each unit's run), runs of `model` diagnosed with `opts`
/// on the ensemble engine block by block (blocks of [`Control::block`]) as the iterator is
/// consumed, each reduced by `unit_of` to what its unit keeps as soon as its block is done:
/// the memory in flight is a block's diagnoses, not every run's. `None` for a run a stop left undone.
fn diagnosed_in_blocks<'a, U: 'a>(
    units: Vec<usize>,
    (model, opts): (ModelChoice, DiagnosticsOptions),
    ctl: &'a Control<'a>,
    run_of: impl Fn(usize) -> Run + 'a,
    unit_of: impl Fn(usize, &Run, &Diagnosis) -> U + 'a,
) -> Box<dyn Iterator<Item = Option<U>> + 'a> {
    let block = ctl.block;
    let blocks = (0..units.len()).step_by(block);
    Box::new(blocks.flat_map(move |start| {
        let block = &units[start..(start + block).min(units.len())];
        let runs: Vec<Run> = block.iter().map(|&u| run_of(u)).collect();
        model
            .dispatch(DiagnoseAll {
                runs: &runs,
                opts: &opts,
                ctl,
            })
            .into_iter()
            .zip(block.iter().zip(&runs))
            .map(|(d, (&u, run))| d.map(|d| unit_of(u, run, &d)))
            .collect::<Vec<_>>()
    }))
}

/// Runs diagnosed on the ensemble engine, as runs of the chosen model.
struct DiagnoseAll<'a> {
    runs: &'a [Run],
    opts: &'a DiagnosticsOptions,
    ctl: &'a Control<'a>,
}

impl WithModel for DiagnoseAll<'_> {
    type Output = Vec<Option<Diagnosis>>;

    fn with_model<M: crate::model::lanes::LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Self::Output {
        let runs: Vec<Run<M>> = self.runs.iter().map(model).collect();
        crate::ensemble::diagnose_all(&runs, self.opts, self.ctl)
    }
}

/// The Floquet exponent of the periodic orbit `d`'s run settled on, `run` a run of `model`
/// (see [`crate::continuation::settled_exponent`]).
pub(crate) fn settled_exponent(model: ModelChoice, run: &Run, d: &Diagnosis) -> Option<f64> {
    /// The exponent with the model as a type.
    struct Settled<'a>(&'a Run, &'a Diagnosis);
    impl WithModel for Settled<'_> {
        type Output = Option<f64>;
        fn with_model<M: crate::model::lanes::LaneModel>(
            self,
            model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
        ) -> Option<f64> {
            let run = model(self.0);
            crate::continuation::settled_exponent(run.system(), run.spec().dt, self.1)
        }
    }
    model.dispatch(Settled(run, d))
}

/// The most stroboscopic sections a diagnosis of `run` keeps.
pub(crate) fn kept_sections(opts: &DiagnosticsOptions, run: &Run) -> f64 {
    (run.spec().t_end * run.spec().steady_fraction / run.params().forcing_period())
        .ceil()
        .min(opts.section_limit as f64)
}

/// Bytes of one diagnosis in flight with its sections: what a worker holds while a point
/// runs.
pub(crate) fn diagnosis_bytes(opts: &DiagnosticsOptions, run: &Run) -> f64 {
    let spectrum = if opts.spectrum {
        crate::analysis::spectrum::MAX_BYTES as f64
    } else {
        0.0
    };
    let sections = kept_sections(opts, run) * std::mem::size_of::<Section>() as f64;
    std::mem::size_of::<Diagnosis>() as f64 + sections + spectrum
}
