//! Tracking an attractor through a parameter: a **pass** goes through the parameter's values
//! in order, each point started from the previous point's last stroboscopic section (the state
//! at the last `t = k·2π/Ω` of its run, so the forcing phase is zero as at `t = 0`), so that it
//! follows one attractor until the attractor disappears, and traces hysteresis and the jumps.
//! Sweeps go up and down this way, atlases along their rows, bifurcation diagrams from one
//! value to the next.
//!
//! Two details:
//! - the no-roll plane φ = φ̇ = 0 is invariant, so a roll that has died out could never grow
//!   again. Like the small imperfections of a physical experiment, a tracked state whose |φ|
//!   and |φ̇| are both below the pass's roll seed (default [`ROLL_SEED`], 1e-3 rad) gets
//!   φ = ±roll_seed before the next point;
//! - after a capsized or diverged point the pass restarts from its first initial state.
//!
//! A pass is sequential; passes run side by side, in lanes of the ensemble engine.

use super::{ExperimentError, ScanSetting};
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::lanes::LaneModel;
use crate::model::{Param, State, PHI, PHI_DOT};
use crate::simulation::{Ending, ModelChoice, Run, WithModel};
use crate::work::{Control, Progress};

/// The roll angle (rad) a tracked state whose roll has died out is given, by default.
pub const ROLL_SEED: f64 = 1e-3;

/// One pass: `values` in order, the first point from `first`'s initial state, every further
/// point from the previous point's last stroboscopic section (see the module documentation).
pub(crate) struct Pass {
    /// The run at the base parameters from the pass's initial condition.
    pub first: Run,
    /// The parameter varied.
    pub param: Param,
    /// The values, in the order of the pass.
    pub values: Vec<f64>,
    /// The roll given to a tracked state whose roll has died out.
    pub roll_seed: f64,
}

/// A point of a pass: the value, the state it started from, its diagnosis.
pub(crate) struct PassPoint {
    pub value: f64,
    pub initial: State,
    pub diagnosis: Diagnosis,
}

/// A pass in progress, as the ensemble engine's job source.
struct PassProgress<'a> {
    pass: &'a Pass,
    state: State,
    in_flight: bool,
    points: Vec<PassPoint>,
}

/// The passes in progress: each offers its next point once its previous one is done, a run
/// of the model `model` makes of the paper model's.
struct Passes<'a, M, F> {
    passes: Vec<PassProgress<'a>>,
    progress: &'a dyn Progress,
    model: F,
    _model: std::marker::PhantomData<M>,
}

impl<M: LaneModel, F: Fn(&Run) -> Run<M>> crate::ensemble::Jobs for Passes<'_, M, F> {
    type Model = M;
    fn next(&mut self) -> Option<(usize, Run<M>)> {
        let model = &self.model;
        self.passes.iter_mut().enumerate().find_map(|(key, p)| {
            let value = *p.pass.values.get(p.points.len())?;
            if p.in_flight {
                return None;
            }
            p.in_flight = true;
            let run = p.pass.first.at(p.pass.param, value).starting_at(p.state);
            Some((key, model(&run)))
        })
    }

    fn finish(&mut self, key: usize, diagnosis: Diagnosis) {
        let p = &mut self.passes[key];
        p.in_flight = false;
        let initial = p.state;
        p.state = tracked_state(&diagnosis, p.pass.first.initial(), p.pass.roll_seed);
        p.points.push(PassPoint {
            value: p.pass.values[p.points.len()],
            initial,
            diagnosis,
        });
        self.progress.point_done();
    }
}

/// Runs passes side by side, runs of `model`, in lanes of the ensemble engine (each pass is
/// sequential, the passes are independent; on the plain path each pass is a rayon task of its
/// own). A pass ends at its last value, or at a stop: the points before it are kept.
pub(crate) fn run_passes(
    passes: &[Pass],
    model: ModelChoice,
    opts: &DiagnosticsOptions,
    ctl: &Control,
) -> Vec<Vec<PassPoint>> {
    model.dispatch(RunPasses { passes, opts, ctl })
}

/// [`run_passes`] with the model as a type.
struct RunPasses<'a> {
    passes: &'a [Pass],
    opts: &'a DiagnosticsOptions,
    ctl: &'a Control<'a>,
}

impl WithModel for RunPasses<'_> {
    type Output = Vec<Vec<PassPoint>>;

    fn with_model<M: LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Self::Output {
        let ctl = self.ctl;
        crate::ensemble::in_chunks(
            self.passes,
            self.opts,
            ctl,
            |chunk| Passes {
                passes: chunk
                    .iter()
                    .map(|pass| PassProgress {
                        pass,
                        state: pass.first.initial(),
                        in_flight: false,
                        points: Vec::with_capacity(pass.values.len()),
                    })
                    .collect(),
                progress: ctl.progress,
                model,
                _model: std::marker::PhantomData,
            },
            |jobs| jobs.passes.into_iter().map(|p| p.points).collect(),
        )
    }
}

/// The state a pass takes to its next point: the last stroboscopic section of a completed run
/// (roll seeded if it died out), or `restart` after a capsize or divergence.
fn tracked_state(d: &Diagnosis, restart: State, roll_seed: f64) -> State {
    let mut y = match (d.outcome.ending, d.sections.last()) {
        (Ending::Completed, Some(s)) => s.state,
        (Ending::Completed, None) => d.outcome.last_state,
        _ => return restart,
    };
    if y[PHI].abs() < roll_seed && y[PHI_DOT].abs() < roll_seed {
        y[PHI] = if y[PHI] < 0.0 { -roll_seed } else { roll_seed };
    }
    y
}

/// Checks a pass's roll seed: a finite angle, at least zero.
pub(crate) fn check_roll_seed(roll_seed: f64) -> Result<(), ExperimentError> {
    if roll_seed.is_finite() && roll_seed >= 0.0 {
        Ok(())
    } else {
        Err(ExperimentError::setting(
            ScanSetting::RollSeed,
            roll_seed,
            "must be a finite number >= 0",
        ))
    }
}
