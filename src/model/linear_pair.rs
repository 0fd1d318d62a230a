//! A third model, for the tests only: two forced, damped linear oscillators, pitch and roll
//! uncoupled,
//!
//! ```text
//! ẍ + c1·ẋ + ω1²·x = f1·cos(Ω t)
//! φ̈ + c2·φ̇ + ω2²·φ = f2·cos(Ω t)
//! ```
//!
//! whose periodic orbit, amplitudes and Floquet multipliers are known in closed form. It
//! shows what a model takes: this file (its scalar form — [`ForcedSystem`], [`Model`] — and
//! its lane form, [`LaneModel`]) and the one line that declares it in `src/model/mod.rs`; the
//! ensemble engine and the continuation then take it as they are. (To be chosen on the
//! command line and by the experiments, a model would add its variant to
//! `simulation::ModelChoice` and that variant's arm in `ModelChoice::dispatch`.)

use super::forcing::{Forces, Forcing, Harmonic};
use super::lanes::{self, LaneModel, StateVector, V};
use super::{ForcedSystem, Model, ModelError, Params, State, PHI, PHI_DOT, X, X_DOT};
use crate::integrator::VectorField;
use nalgebra::Matrix4;
use pulp::Simd;

/// The two oscillators at a set of the spring pendulum's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LinearPair {
    params: Params,
}

impl LinearPair {
    /// The oscillators at `params`, after [`Params::validate`].
    pub(crate) fn new(params: Params) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The steady amplitude of an oscillator of natural frequency `omega0` and damping `c`
    /// driven by `f·cos(Ω t)`: `f / √((ω0² − Ω²)² + (c·Ω)²)`.
    pub(crate) fn amplitude(&self, omega0: f64, c: f64, f: f64) -> f64 {
        let w = self.params.omega;
        f / ((omega0 * omega0 - w * w).powi(2) + (c * w).powi(2)).sqrt()
    }
}

impl VectorField<4> for LinearPair {
    fn eval(&self, t: f64, y: &State) -> State {
        self.derivative_forced(y, Harmonic::of(&self.params).forces(t))
    }
}

impl ForcedSystem for LinearPair {
    fn params_at(&self, _t: f64) -> Params {
        self.params
    }

    fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        self.derivative_and_jacobian_forced(y, Harmonic::of(&self.params).forces(t))
    }

    fn section_time(&self, k: u64) -> f64 {
        k as f64 * self.params.forcing_period()
    }
}

impl Model for LinearPair {
    fn params(&self) -> &Params {
        &self.params
    }

    fn at(&self, params: Params) -> Result<Self, ModelError> {
        Self::new(params)
    }

    fn derivative_forced(&self, y: &State, forces: Forces) -> State {
        let p = &self.params;
        State::new(
            y[X_DOT],
            forces.pitch - p.c1 * y[X_DOT] - p.omega1 * p.omega1 * y[X],
            y[PHI_DOT],
            forces.roll - p.c2 * y[PHI_DOT] - p.omega2 * p.omega2 * y[PHI],
        )
    }

    fn derivative_and_jacobian_forced(&self, y: &State, forces: Forces) -> (State, Matrix4<f64>) {
        let p = &self.params;
        #[rustfmt::skip]
        let jacobian = Matrix4::new(
            0.0,                  1.0,   0.0,                  0.0,
            -p.omega1 * p.omega1, -p.c1, 0.0,                  0.0,
            0.0,                  0.0,   0.0,                  1.0,
            0.0,                  0.0,   -p.omega2 * p.omega2, -p.c2,
        );
        (self.derivative_forced(y, forces), jacobian)
    }
}

/// The parameters of `L` lanes' oscillators.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairLanes<const L: usize> {
    omega1_sq: [f64; L],
    omega2_sq: [f64; L],
    c1: [f64; L],
    c2: [f64; L],
    f1: [f64; L],
    f2: [f64; L],
}

impl<const L: usize> Default for PairLanes<L> {
    fn default() -> Self {
        let p = Params::default();
        Self {
            omega1_sq: [p.omega1 * p.omega1; L],
            omega2_sq: [p.omega2 * p.omega2; L],
            c1: [p.c1; L],
            c2: [p.c2; L],
            f1: [p.f1; L],
            f2: [p.f2; L],
        }
    }
}

/// One register of [`PairLanes`].
#[derive(Clone, Copy)]
pub(crate) struct PairRegisters<S: Simd> {
    omega1_sq: V<S>,
    omega2_sq: V<S>,
    c1: V<S>,
    c2: V<S>,
    f1: V<S>,
    f2: V<S>,
}

/// The oscillators on lanes: no restoring curve (linear), the sums with fused multiply-adds.
impl LaneModel for LinearPair {
    type Lanes<const L: usize> = PairLanes<L>;
    type Registers<S: Simd> = PairRegisters<S>;
    type Restoring<S: Simd> = ();

    fn set_lane<const L: usize>(&self, lanes: &mut PairLanes<L>, lane: usize) {
        let p = &self.params;
        lanes.omega1_sq[lane] = p.omega1 * p.omega1;
        lanes.omega2_sq[lane] = p.omega2 * p.omega2;
        lanes.c1[lane] = p.c1;
        lanes.c2[lane] = p.c2;
        lanes.f1[lane] = p.f1;
        lanes.f2[lane] = p.f2;
    }

    fn load<S: Simd, const L: usize>(p: &PairLanes<L>, j: usize) -> PairRegisters<S> {
        PairRegisters {
            omega1_sq: lanes::load::<S, L>(&p.omega1_sq, j),
            omega2_sq: lanes::load::<S, L>(&p.omega2_sq, j),
            c1: lanes::load::<S, L>(&p.c1, j),
            c2: lanes::load::<S, L>(&p.c2, j),
            f1: lanes::load::<S, L>(&p.f1, j),
            f2: lanes::load::<S, L>(&p.f2, j),
        }
    }

    fn restoring<S: Simd>(_: S, _: &PairRegisters<S>, _: V<S>) {}

    fn restoring_near<S: Simd>(_: S, _: &PairRegisters<S>, _: &(), _: (V<S>, V<S>), _: V<S>) {}

    fn derivative<S: Simd>(
        s: S,
        p: &PairRegisters<S>,
        forcing: V<S>,
        y: &StateVector<S>,
        _: &(),
    ) -> StateVector<S> {
        let [x, xd, phi, phid] = *y;
        let oscillator = |f, c, w_sq, q, qd| {
            s.mul_add_f64s(
                f,
                forcing,
                s.negate_mul_add_f64s(c, qd, s.neg_f64s(s.mul_f64s(w_sq, q))),
            )
        };
        [
            xd,
            oscillator(p.f1, p.c1, p.omega1_sq, x, xd),
            phid,
            oscillator(p.f2, p.c2, p.omega2_sq, phi, phid),
        ]
    }

    fn tangent<S: Simd>(
        s: S,
        p: &PairRegisters<S>,
        _: V<S>,
        _: &StateVector<S>,
        _: &(),
        v: &StateVector<S>,
    ) -> StateVector<S> {
        let [v0, v1, v2, v3] = *v;
        let damped = |c, w_sq, q, qd| s.neg_f64s(s.mul_add_f64s(w_sq, q, s.mul_f64s(c, qd)));
        [
            v1,
            damped(p.c1, p.omega1_sq, v0, v1),
            v3,
            damped(p.c2, p.omega2_sq, v2, v3),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::DiagnosticsOptions;
    use crate::continuation::branch::{continue_orbit, Settings};
    use crate::model::{Param, OFF_PAPER_LANES};
    use crate::simulation::RunSpec;
    use crate::work::Control;

    /// Strongly damped oscillators (transients gone within the run), each forced.
    fn damped(omega: f64) -> Params {
        Params {
            c1: 0.2,
            c2: 0.15,
            f1: 0.01,
            f2: 0.02,
            omega,
            ..Params::default()
        }
    }

    #[test]
    fn the_lane_form_is_the_scalar_form_to_rounding() {
        let models = OFF_PAPER_LANES.map(|p| LinearPair::new(p).unwrap());
        let states = [
            State::new(0.2, 0.04, 0.1, 0.02),
            State::new(-0.3, 0.2, 1.1, -0.3),
            State::new(0.1, -0.05, -2.6, 0.9),
            State::new(0.6, -0.4, 3.0, -1.4),
        ];
        for t in [0.0, 1.7, 250.3] {
            let (derivative, jacobian) = lanes::lane_form_against_scalar(models, states, t);
            assert!(
                derivative <= 4e-16,
                "t = {t}: derivatives {derivative:e} apart"
            );
            assert_eq!(jacobian, 0.0, "t = {t}: a constant matrix");
        }
    }

    #[test]
    fn the_engine_runs_it_to_its_closed_form_amplitudes() {
        // On the ensemble engine, side by side, and on the plain path: a1 and a2 over the
        // steady window are the oscillators' steady amplitudes (to the sampling of a cosine's
        // maximum every dt, (Ω·dt)²/8 relative).
        let runs: Vec<_> = [0.8, 0.95, 1.04, 1.2]
            .into_iter()
            .map(|omega| {
                let params = damped(omega);
                RunSpec {
                    t_end: 600.0,
                    ..RunSpec::paper(params, State::from(crate::model::IC_A))
                }
                .validate()
                .unwrap()
                .of_model(LinearPair::new(params).unwrap())
            })
            .collect();
        let opts = DiagnosticsOptions {
            early_stop: false,
            ..DiagnosticsOptions::default()
        };
        let lanes = crate::ensemble::diagnose_all(&runs, &opts, &Control::default());
        for (run, lane) in runs.iter().zip(lanes) {
            let lane = lane.unwrap();
            let model = run.system();
            let p = run.params();
            let (a1, a2) = (
                model.amplitude(p.omega1, p.c1, p.f1),
                model.amplitude(p.omega2, p.c2, p.f2),
            );
            let sampling = (p.omega * run.spec().dt).powi(2) / 8.0 + 1e-9;
            assert!(
                (lane.a1 - a1).abs() <= sampling * a1,
                "Ω = {}: a1 {} against {a1}",
                p.omega,
                lane.a1
            );
            assert!(
                (lane.a2 - a2).abs() <= sampling * a2,
                "Ω = {}: a2 {} against {a2}",
                p.omega,
                lane.a2
            );
            let plain = run.diagnose(&opts, &mut (), None);
            assert!((lane.a1 - plain.a1).abs() <= 1e-13 && (lane.a2 - plain.a2).abs() <= 1e-13);
        }
    }

    #[test]
    fn its_orbits_are_continued_with_their_closed_form_floquet_multipliers() {
        // The monodromy matrix of a linear oscillator over T = 2π/Ω has eigenvalues
        // exp((−c/2 ± i·√(ω0² − c²/4))·T): the largest modulus is exp(−min(c1, c2)·T/2)
        // whatever Ω, and the branch has no fold, flip or Neimark–Sacker point.
        let base = LinearPair::new(damped(0.8)).unwrap();
        let diagram = continue_orbit(
            &base,
            &State::zeros(),
            0.8,
            1,
            Settings::new(Param::Omega, 0.8, 1.2),
            None,
        )
        .unwrap();
        assert!(
            diagram.bifurcations.is_empty(),
            "{:?}",
            diagram.bifurcations
        );
        let points = &diagram.branches[0].points;
        assert!(points.len() > 10);
        for point in points {
            let period = std::f64::consts::TAU / point.value;
            let want = (-0.15 * period / 2.0).exp();
            let got = point.orbit.max_abs_multiplier();
            assert!(
                (got - want).abs() <= 1e-7 * want,
                "Ω = {}: |μ| {got} against {want}",
                point.value
            );
            let pair = base
                .at(base.params().with(Param::Omega, point.value))
                .unwrap();
            let a1 = pair.amplitude(1.0, 0.2, 0.01);
            assert!(
                (point.orbit.a1 - a1).abs() <= 2e-5 * a1,
                "Ω = {}: a1 {} against {a1}",
                point.value,
                point.orbit.a1
            );
        }
    }
}
