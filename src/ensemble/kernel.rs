//! The batched RK4 step: `L` trajectories of a model advanced in lockstep, in
//! structure-of-arrays lanes, on the model's lane form ([`LaneModel`]).
//!
//! The arithmetic is written once, on the vectors of a [`pulp::Simd`] instruction set: AVX2
//! with FMA (four lanes per register) when the processor has it, chosen at run time by
//! [`pulp::Arch`], one lane at a time ([`pulp::Scalar`]) otherwise. The lanes' arrays are
//! `[f64; L]`; each step loads them two registers at a time and runs the whole RK4 step on
//! those, stage by stage, so that a step's intermediate values stay in registers and the two
//! registers' chains of dependent operations interleave. Every instruction
//! set executes the same IEEE operations in the same order, with fused multiply-adds (a
//! correctly rounded `f64::mul_add` where the processor has no FMA), so a trajectory's
//! numbers do not depend on the instruction set, on the lane it runs in, or on its
//! neighbours.
//!
//! The step's arithmetic is that of [`crate::integrator::Rk4`], with fused multiply-adds; the
//! forcing `cos(Ω t)` at the stage times comes from that at the step's start by the
//! angle-addition formulas ([`Turns`]) instead of the C library, an ulp or two from it (the
//! tests measure what that does to a trajectory).

use crate::model::lanes::{
    load, load_state, registers, rotated, sin_cos, splat, store_state, LaneModel, LaneStates,
    StateVector, V,
};
use pulp::Simd;

/// `y + k·h` on a register of lanes.
#[inline(always)]
fn displaced<S: Simd>(s: S, y: &StateVector<S>, k: &StateVector<S>, h: V<S>) -> StateVector<S> {
    [
        s.mul_add_f64s(k[0], h, y[0]),
        s.mul_add_f64s(k[1], h, y[1]),
        s.mul_add_f64s(k[2], h, y[2]),
        s.mul_add_f64s(k[3], h, y[3]),
    ]
}

/// `sin` and `cos` of the forcing phase `Ω t` on every lane, `omega` being each lane's `Ω`.
#[inline(always)]
pub(crate) fn forcing_phase<S: Simd, const L: usize>(
    s: S,
    omega: &[f64; L],
    t: &[f64; L],
) -> ([f64; L], [f64; L]) {
    let mut phase = [0.0; L];
    for i in 0..L {
        phase[i] = omega[i] * t[i];
    }
    sin_cos(s, &phase)
}

/// `sin` and `cos` of the forcing's advance over half a step and over a whole step, `Ω·h/2`
/// and `Ω·h`, on every lane: constant while the step is (the engine keeps them per run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Turns<const L: usize> {
    pub half: ([f64; L], [f64; L]),
    pub full: ([f64; L], [f64; L]),
}

impl<const L: usize> Turns<L> {
    /// The turns of steps `h` of forcings of frequencies `omega`.
    #[inline(always)]
    pub fn of<S: Simd>(s: S, omega: &[f64; L], h: &[f64; L]) -> Self {
        let mut half = [0.0; L];
        let mut full = [0.0; L];
        for i in 0..L {
            half[i] = omega[i] * (0.5 * h[i]);
            full[i] = omega[i] * h[i];
        }
        Self {
            half: sin_cos(s, &half),
            full: sin_cos(s, &full),
        }
    }

    /// Lane `i`'s turns, taken from `other`'s lane `j`.
    pub fn set_lane<const M: usize>(&mut self, i: usize, other: &Turns<M>, j: usize) {
        self.half.0[i] = other.half.0[j];
        self.half.1[i] = other.half.1[j];
        self.full.0[i] = other.full.0[j];
        self.full.1[i] = other.full.1[j];
    }
}

/// One classical RK4 step on every lane by steps `h` whose [`Turns`] are `turns`, from states
/// whose forcing phase `Ω t` has the sines and cosines `(sin_f, cos_f)`, in the order of
/// operations of [`crate::integrator::Rk4`].
///
/// The forcing at the stage times `t + h/2` and `t + h` comes from that at `t` by the
/// angle-addition formulas with the turns, and the model's restoring terms at the stage states
/// from those at the step's start by [`LaneModel::restoring_near`] (the pendulum's `sin φ`,
/// `cos φ` by the angle-addition formulas: its step's only full `sin`/`cos` evaluation is of
/// `φ` at its start).
///
/// With `tangent`, the tangent vector `v` is advanced by the same step of the variational
/// equations `v̇ = J(t, y)·v`, along the stage states of `y`.
#[inline(always)]
pub(crate) fn rk4<S: Simd, const L: usize, M: LaneModel>(
    s: S,
    p: &M::Lanes<L>,
    y: &mut LaneStates<L>,
    (sin_f, cos_f): (&[f64; L], &[f64; L]),
    h: &[f64; L],
    turns: &Turns<L>,
    mut tangent: Option<&mut LaneStates<L>>,
) {
    // The registers in groups of `G`, stage by stage over a group, so that the processor has
    // the registers' independent chains of operations to interleave. (A group past the last
    // register repeats it, without storing.)
    const G: usize = INTERLEAVED;
    let registers = registers::<S, L>();
    for first in (0..registers).step_by(G) {
        let mut starts = [Start::<S, M>::load(s, p, y, (sin_f, cos_f), h, turns, first); G];
        let mut v = [starts[0].y; G];
        for g in 0..G {
            let j = (first + g).min(registers - 1);
            if g > 0 {
                starts[g] = Start::load(s, p, y, (sin_f, cos_f), h, turns, j);
            }
            if let Some(v_lanes) = tangent.as_deref() {
                v[g] = load_state::<S, L>(v_lanes, j);
            }
        }
        let mut k = [[starts[0].y; 4]; G];
        let mut kv = k;
        for g in 0..G {
            let start = &starts[g];
            k[g][0] = M::derivative(s, &start.params, start.forcing[0], &start.y, &start.trig);
            if tangent.is_some() {
                kv[g][0] = M::tangent(
                    s,
                    &start.params,
                    start.forcing[0],
                    &start.y,
                    &start.trig,
                    &v[g],
                );
            }
        }
        // Written out stage by stage: the measured loop is faster so.
        next_stage(s, &starts, &mut k, &mut kv, &v, 1, tangent.is_some());
        next_stage(s, &starts, &mut k, &mut kv, &v, 2, tangent.is_some());
        next_stage(s, &starts, &mut k, &mut kv, &v, 3, tangent.is_some());
        for g in 0..G {
            if first + g >= registers {
                break;
            }
            let (j, sixth) = (first + g, starts[g].sixth);
            let [k1, k2, k3, k4] = &k[g];
            store_state::<S, L>(y, j, &combine(s, &starts[g].y, [k1, k2, k3, k4], sixth));
            if let Some(v_lanes) = tangent.as_deref_mut() {
                let [k1, k2, k3, k4] = &kv[g];
                store_state::<S, L>(v_lanes, j, &combine(s, &v[g], [k1, k2, k3, k4], sixth));
            }
        }
    }
}

/// The derivatives of RK4 stage `stage` (1, 2 or 3) of a group of registers, from those of
/// the stage before; with `tangent`, those of the tangent vectors too.
#[inline(always)]
fn next_stage<S: Simd, const G: usize, M: LaneModel>(
    s: S,
    starts: &[Start<S, M>; G],
    k: &mut [[StateVector<S>; 4]; G],
    kv: &mut [[StateVector<S>; 4]; G],
    v: &[StateVector<S>; G],
    stage: usize,
    tangent: bool,
) {
    for g in 0..G {
        let start = &starts[g];
        let (step, forcing) = (start.steps[stage], start.forcing[stage]);
        if tangent {
            (k[g][stage], kv[g][stage]) = start.stage_with_tangent(
                s,
                &k[g][stage - 1],
                step,
                forcing,
                &v[g],
                &kv[g][stage - 1],
            );
        } else {
            k[g][stage] = start.stage(s, &k[g][stage - 1], step, forcing);
        }
    }
}

/// Registers stepped together (see [`rk4`]): two, measured faster than one (whose stages
/// wait on each other) and than four (whose values no longer fit the registers).
const INTERLEAVED: usize = 2;

/// A register of lanes at the start of an RK4 step: parameters, state, the restoring terms
/// of its roll angle, and the stages' steps and forcings.
#[derive(Clone, Copy)]
struct Start<S: Simd, M: LaneModel> {
    params: M::Registers<S>,
    y: StateVector<S>,
    trig: M::Restoring<S>,
    /// The step from the start to each stage's state (the first unused), and the forcing
    /// `cos(Ω t)` at each stage's time.
    steps: [V<S>; 4],
    forcing: [V<S>; 4],
    /// `h/6`.
    sixth: V<S>,
}

impl<S: Simd, M: LaneModel> Start<S, M> {
    /// Register `j` of the lanes, at the start of a step `h` whose forcing phase has the
    /// sines and cosines `(sin_f, cos_f)`.
    #[inline(always)]
    fn load<const L: usize>(
        s: S,
        p: &M::Lanes<L>,
        y: &LaneStates<L>,
        (sin_f, cos_f): (&[f64; L], &[f64; L]),
        h: &[f64; L],
        turns: &Turns<L>,
        j: usize,
    ) -> Self {
        let params = M::load::<S, L>(p, j);
        let forcing = (load::<S, L>(sin_f, j), load::<S, L>(cos_f, j));
        let h = load::<S, L>(h, j);
        let half_turn = (
            load::<S, L>(&turns.half.0, j),
            load::<S, L>(&turns.half.1, j),
        );
        let full_turn = (
            load::<S, L>(&turns.full.0, j),
            load::<S, L>(&turns.full.1, j),
        );
        let half = s.mul_f64s(splat(s, 0.5), h);
        // Only the cosines are used (the sines' operations are dropped by the compiler).
        let (_, forcing_half) = rotated(s, forcing, half_turn);
        let (_, forcing_full) = rotated(s, forcing, full_turn);
        let y = load_state::<S, L>(y, j);
        Self {
            params,
            y,
            trig: M::restoring(s, &params, y[2]),
            steps: [splat(s, 0.0), half, half, h],
            forcing: [forcing.1, forcing_half, forcing_half, forcing_full],
            sixth: s.div_f64s(h, splat(s, 6.0)),
        }
    }

    /// The stage state `y + k·step`, with the restoring terms of its roll angle.
    #[inline(always)]
    fn stage_state(
        &self,
        s: S,
        k: &StateVector<S>,
        step: V<S>,
    ) -> (StateVector<S>, M::Restoring<S>) {
        let at = displaced(s, &self.y, k, step);
        let delta = s.mul_f64s(k[2], step);
        let trig = M::restoring_near(s, &self.params, &self.trig, (self.y[2], delta), at[2]);
        (at, trig)
    }

    /// The derivative at the stage state `y + k·step`, with the forcing `forcing` there.
    #[inline(always)]
    fn stage(&self, s: S, k: &StateVector<S>, step: V<S>, forcing: V<S>) -> StateVector<S> {
        let (at, trig) = self.stage_state(s, k, step);
        M::derivative(s, &self.params, forcing, &at, &trig)
    }

    /// [`Start::stage`], and `J·(v + kv·step)` at the stage state.
    #[inline(always)]
    fn stage_with_tangent(
        &self,
        s: S,
        k: &StateVector<S>,
        step: V<S>,
        forcing: V<S>,
        v: &StateVector<S>,
        kv: &StateVector<S>,
    ) -> (StateVector<S>, StateVector<S>) {
        let (at, trig) = self.stage_state(s, k, step);
        let stage_v = displaced(s, v, kv, step);
        (
            M::derivative(s, &self.params, forcing, &at, &trig),
            M::tangent(s, &self.params, forcing, &at, &trig, &stage_v),
        )
    }
}

/// `y + (k1 + 2·k2 + 2·k3 + k4)·h/6` on a register of lanes, `sixth` being `h/6`.
#[inline(always)]
fn combine<S: Simd>(
    s: S,
    y: &StateVector<S>,
    [k1, k2, k3, k4]: [&StateVector<S>; 4],
    sixth: V<S>,
) -> StateVector<S> {
    let mut out = *y;
    for c in 0..4 {
        let slope = s.mul_add_f64s(
            s.add_f64s(k2[c], k3[c]),
            splat(s, 2.0),
            s.add_f64s(k1[c], k4[c]),
        );
        out[c] = s.mul_add_f64s(slope, sixth, y[c]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Params, PitchRoll, State};
    use pulp::Scalar;

    /// The lanes' parameters of `models`, one a lane.
    fn lanes_of<M: LaneModel, const L: usize>(models: &[M; L]) -> M::Lanes<L> {
        let mut lanes = M::Lanes::<L>::default();
        for (lane, model) in models.iter().enumerate() {
            model.set_lane(&mut lanes, lane);
        }
        lanes
    }

    #[test]
    fn one_lane_step_matches_the_scalar_rk4_to_rounding() {
        let params = Params {
            omega2: 0.46,
            f1: 0.02,
            f2: 0.003,
            ..Params::default()
        };
        let system = PitchRoll::new(params).unwrap();
        let lanes = lanes_of(&[system; 4]);
        let omega = [params.omega; 4];
        let y0 = State::new(0.2, 0.04, 1.1, -0.3);
        let mut y: LaneStates<4> = [[y0[0]; 4], [y0[1]; 4], [y0[2]; 4], [y0[3]; 4]];
        let mut scalar = y0;
        let mut stepper = crate::integrator::Rk4::new(0.01);
        for n in 0..1000 {
            let t = n as f64 * 0.01;
            crate::integrator::Stepper::step_by(&mut stepper, &system, t, &mut scalar, 0.01);
            let (sin_f, cos_f) = forcing_phase(Scalar, &omega, &[t; 4]);
            rk4::<_, 4, PitchRoll>(
                Scalar,
                &lanes,
                &mut y,
                (&sin_f, &cos_f),
                &[0.01; 4],
                &Turns::of(Scalar, &omega, &[0.01; 4]),
                None,
            );
        }
        for c in 0..4 {
            for lane in 0..4 {
                assert_eq!(y[c][lane], y[c][0]);
            }
            assert!(
                (y[c][0] - scalar[c]).abs() <= 1e-13,
                "{c}: {} vs {}",
                y[c][0],
                scalar[c]
            );
        }
    }

    /// Four lanes, each its own system, state, step and tangent vector, stepped 600 times
    /// against the plain path: RK4 on the model and on its tangent equations (the extended
    /// system the plain Lyapunov flow integrates); the largest differences in the states and
    /// (relative to the tangent's size) in the tangent vectors.
    fn lanes_against_the_plain_path<M: LaneModel>(models: [M; 4]) -> (f64, f64) {
        use crate::analysis::lyapunov::TangentField;
        use nalgebra::SVector;
        let states = [
            [0.2, 0.04, 0.1, 0.02],
            [-0.3, 0.2, 1.1, -0.3],
            [0.1, -0.05, -0.6, 0.9],
            [0.05, 0.0, 0.02, 0.0],
        ];
        let tangents = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.5, -0.5, 0.5, 0.5],
        ];
        let h = [0.01, 0.013, 0.007, 0.011];
        let lanes = lanes_of(&models);
        let omega = models.each_ref().map(|m| m.params().omega);
        let mut y: LaneStates<4> = [[0.0; 4]; 4];
        let mut v: LaneStates<4> = [[0.0; 4]; 4];
        let mut plain = [SVector::<f64, 8>::zeros(); 4];
        for lane in 0..4 {
            for c in 0..4 {
                y[c][lane] = states[lane][c];
                v[c][lane] = tangents[lane][c];
                plain[lane][c] = states[lane][c];
                plain[lane][4 + c] = tangents[lane][c];
            }
        }
        let turns = Turns::of(Scalar, &omega, &h);
        for n in 0..600 {
            let t: [f64; 4] = std::array::from_fn(|lane| n as f64 * h[lane]);
            for lane in 0..4 {
                let field = TangentField::new(&models[lane]);
                let mut stepper = crate::integrator::Rk4::new(h[lane]);
                crate::integrator::Stepper::step_by(
                    &mut stepper,
                    &field,
                    t[lane],
                    &mut plain[lane],
                    h[lane],
                );
            }
            let (sin_f, cos_f) = forcing_phase(Scalar, &omega, &t);
            rk4::<_, 4, M>(
                Scalar,
                &lanes,
                &mut y,
                (&sin_f, &cos_f),
                &h,
                &turns,
                Some(&mut v),
            );
        }
        let (mut state, mut tangent) = (0.0f64, 0.0f64);
        for lane in 0..4 {
            let scale = plain[lane].fixed_rows::<4>(4).amax();
            for c in 0..4 {
                state = state.max((y[c][lane] - plain[lane][c]).abs());
                tangent = tangent.max((v[c][lane] - plain[lane][4 + c]).abs() / scale);
            }
        }
        (state, tangent)
    }

    #[test]
    fn lanes_of_different_systems_follow_the_scalar_rk4_and_its_tangent_equations() {
        // Each system off the paper's values (ω1 ≠ 1 and c1 ≠ c2 in each, f2 ≠ 0 in three).
        let systems = crate::model::OFF_PAPER_LANES.map(|p| PitchRoll::new(p).unwrap());
        let (state, tangent) = lanes_against_the_plain_path(systems);
        assert!(state <= 1e-12, "states {state:e} apart");
        assert!(tangent <= 1e-11, "tangent vectors {tangent:e} apart");
    }

    #[test]
    fn lanes_of_different_ships_follow_the_scalar_rk4_and_its_tangent_equations() {
        // Four ships side by side — polynomial and table curves, with and without nonlinear
        // damping — each at parameters off the paper's values.
        use crate::model::ship::{test_ships, Ship};
        let (params, ships) = (crate::model::OFF_PAPER_LANES, test_ships());
        let models = std::array::from_fn(|i| Ship::new(params[i], ships[i]));
        let (state, tangent) = lanes_against_the_plain_path(models);
        assert!(state <= 1e-12, "states {state:e} apart");
        assert!(tangent <= 1e-11, "tangent vectors {tangent:e} apart");
    }
}
