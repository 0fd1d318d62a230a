//! The paper's model: the spring pendulum of equations (1a)–(1b), its scalar right-hand side,
//! Jacobian and energy, and the same equations on SIMD lanes for the ensemble engine
//! ([`LaneModel`]), tested here against each other.

use super::forcing::{Forces, Harmonic};
use super::lanes::{self, splat, LaneModel, StateVector, V};
use super::{ForcedSystem, Model, ModelError, Param, Params, State, PHI, PHI_DOT, X, X_DOT};
use crate::integrator::VectorField;
use nalgebra::Matrix4;
use pulp::Simd;

/// The pitch–roll system with a validated set of parameters: the right-hand side of
/// (1a)–(1b), its Jacobian, and its mechanical energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchRoll {
    params: Params,
}

impl PitchRoll {
    /// The system with these parameters, after [`Params::validate`].
    pub fn new(params: Params) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The system with these parameters, known to be valid (an end of a checked range, say).
    pub(super) fn checked(params: Params) -> Self {
        debug_assert!(params.validate().is_ok());
        Self { params }
    }

    /// The system with `param` set to `value`, a value known to lie in its domain (between
    /// two checked ends of a range, say).
    pub(crate) fn with_checked(&self, param: Param, value: f64) -> Self {
        debug_assert!(param.domain().contains(value));
        Self {
            params: self.params.with(param, value),
        }
    }

    /// The system's parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The time derivative `ẏ = (ẋ, ẍ, φ̇, φ̈)` of the state at time `t`.
    #[inline]
    pub fn derivative(&self, t: f64, y: &State) -> State {
        self.derivative_at_phase(self.params.omega * t, y)
    }

    /// The derivative when the harmonic forcing's phase is `phase` (`Ω t` at fixed Ω): the
    /// forcing terms are `f·cos(phase)`.
    #[inline]
    pub(super) fn derivative_at_phase(&self, phase: f64, y: &State) -> State {
        self.derivative_forced(y, self.harmonic().forces_at_phase(phase))
    }

    /// The harmonic forcing of its parameters, `f·cos Ωt`.
    #[inline]
    fn harmonic(&self) -> Harmonic {
        Harmonic::of(&self.params)
    }

    /// The derivative under the forces `forces` (whatever drives it), its f1, f2 and Ω
    /// unused.
    #[inline]
    pub fn derivative_forced(&self, y: &State, forces: Forces) -> State {
        self.derivative_from(y, forces, y[PHI].sin_cos())
    }

    /// The derivative given the forces and `(sin φ, cos φ)`, shared by
    /// [`PitchRoll::derivative`] and [`PitchRoll::derivative_and_jacobian`] so that both give
    /// the same bits.
    #[inline(always)]
    fn derivative_from(&self, y: &State, forces: Forces, (sin_phi, cos_phi): (f64, f64)) -> State {
        let p = &self.params;
        let (x, xd, phid) = (y[X], y[X_DOT], y[PHI_DOT]);
        let r = 1.0 + x;
        let w2sq = p.omega2 * p.omega2;
        let xdd = forces.pitch - p.c1 * xd - p.omega1 * p.omega1 * x + r * phid * phid
            - w2sq * (1.0 - cos_phi);
        let phidd =
            (forces.roll - p.c2 * phid - 2.0 * r * xd * phid - w2sq * r * sin_phi) / (r * r);
        State::new(xd, xdd, phid, phidd)
    }

    /// The Jacobian `∂ẏ/∂y` of [`PitchRoll::derivative`] at time `t`: the matrix of the
    /// variational (tangent) equations.
    pub fn jacobian(&self, t: f64, y: &State) -> Matrix4<f64> {
        self.derivative_and_jacobian(t, y).1
    }

    /// The derivative and the Jacobian together, sharing the trigonometry (the costly part):
    /// what the tangent equations need at every stage. The derivative is bit for bit that of
    /// [`PitchRoll::derivative`].
    #[inline]
    pub fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        self.derivative_and_jacobian_at_phase(self.params.omega * t, y)
    }

    /// [`PitchRoll::derivative_and_jacobian`] when the harmonic forcing's phase is `phase`.
    #[inline]
    pub(super) fn derivative_and_jacobian_at_phase(
        &self,
        phase: f64,
        y: &State,
    ) -> (State, Matrix4<f64>) {
        self.derivative_and_jacobian_forced(y, self.harmonic().forces_at_phase(phase))
    }

    /// The derivative and the Jacobian under the forces `forces`, its f1, f2 and Ω unused.
    #[inline]
    pub fn derivative_and_jacobian_forced(
        &self,
        y: &State,
        forces: Forces,
    ) -> (State, Matrix4<f64>) {
        let p = &self.params;
        let (sin_phi, cos_phi) = y[PHI].sin_cos();
        let derivative = self.derivative_from(y, forces, (sin_phi, cos_phi));
        let (x, xd, phid) = (y[X], y[X_DOT], y[PHI_DOT]);
        let r = 1.0 + x;
        let roll_forcing = forces.roll;
        let w2sq = p.omega2 * p.omega2;
        // φ̈ = G/r² − c2·φ̇/r² − 2·ẋ·φ̇/r − ω2²·sin φ/r
        let dphidd_dx = -2.0 * roll_forcing / (r * r * r)
            + 2.0 * p.c2 * phid / (r * r * r)
            + 2.0 * xd * phid / (r * r)
            + w2sq * sin_phi / (r * r);
        #[rustfmt::skip]
        let jacobian = Matrix4::new(
            0.0,                              1.0,   0.0,                 0.0,
            -p.omega1 * p.omega1 + phid * phid, -p.c1, -w2sq * sin_phi,     2.0 * r * phid,
            0.0,                              0.0,   0.0,                 1.0,
            dphidd_dx,                        -2.0 * phid / r, -w2sq * cos_phi / r, -p.c2 / (r * r) - 2.0 * xd / r,
        );
        (derivative, jacobian)
    }

    /// The mechanical energy `½(ẋ² + (1+x)²φ̇²) + ½ω1²x² + ω2²(1+x)(1 − cos φ)`.
    ///
    /// It is conserved when damping and forcing are zero, and decays when only damping acts.
    pub fn energy(&self, y: &State) -> f64 {
        let p = &self.params;
        let (x, xd, phi, phid) = (y[X], y[X_DOT], y[PHI], y[PHI_DOT]);
        let r = 1.0 + x;
        0.5 * (xd * xd + r * r * phid * phid)
            + 0.5 * p.omega1 * p.omega1 * x * x
            + p.omega2 * p.omega2 * r * (1.0 - phi.cos())
    }

    /// The first-order (multiple-scales) amplitude of the semi-trivial, roll-free response:
    /// `a1 = f1 / sqrt((ω1² − Ω²)² + (c1·Ω)²)`.
    pub fn linear_pitch_amplitude(&self) -> f64 {
        let p = &self.params;
        let detuning = p.omega1 * p.omega1 - p.omega * p.omega;
        p.f1 / (detuning * detuning + (p.c1 * p.omega).powi(2)).sqrt()
    }
}

impl VectorField<4> for PitchRoll {
    #[inline]
    fn eval(&self, t: f64, y: &State) -> State {
        self.derivative(t, y)
    }
}

impl ForcedSystem for PitchRoll {
    fn params_at(&self, _t: f64) -> Params {
        self.params
    }

    #[inline]
    fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        PitchRoll::derivative_and_jacobian(self, t, y)
    }

    /// `k · 2π/Ω`.
    fn section_time(&self, k: u64) -> f64 {
        k as f64 * self.params.forcing_period()
    }
}

impl Model for PitchRoll {
    fn params(&self) -> &Params {
        &self.params
    }

    fn at(&self, params: Params) -> Result<Self, ModelError> {
        PitchRoll::new(params)
    }

    fn derivative_forced(&self, y: &State, forces: Forces) -> State {
        PitchRoll::derivative_forced(self, y, forces)
    }

    fn derivative_and_jacobian_forced(&self, y: &State, forces: Forces) -> (State, Matrix4<f64>) {
        PitchRoll::derivative_and_jacobian_forced(self, y, forces)
    }
}

/// The parameters of `L` lanes' pendulums, as their lane form uses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchRollLanes<const L: usize> {
    omega1_sq: [f64; L],
    omega2_sq: [f64; L],
    c1: [f64; L],
    c2: [f64; L],
    f1: [f64; L],
    f2: [f64; L],
}

impl<const L: usize> Default for PitchRollLanes<L> {
    /// Every lane with the default parameters (idle lanes keep them: finite, harmless).
    fn default() -> Self {
        let mut lanes = Self {
            omega1_sq: [0.0; L],
            omega2_sq: [0.0; L],
            c1: [0.0; L],
            c2: [0.0; L],
            f1: [0.0; L],
            f2: [0.0; L],
        };
        let paper = PitchRoll {
            params: Params::default(),
        };
        for lane in 0..L {
            paper.set_lane(&mut lanes, lane);
        }
        lanes
    }
}

/// One register of [`PitchRollLanes`].
#[derive(Clone, Copy)]
pub struct PitchRollRegisters<S: Simd> {
    omega1_sq: V<S>,
    omega2_sq: V<S>,
    c1: V<S>,
    c2: V<S>,
    f1: V<S>,
    f2: V<S>,
}

/// The model's arithmetic on lanes: the sums of [`PitchRoll::derivative`] and the Jacobian of
/// [`PitchRoll::derivative_and_jacobian`] with fused multiply-adds, `sin φ` and `cos φ` from
/// [`lanes::sin_cos_vector`] at a step's start and by the angle-addition formulas
/// ([`lanes::sin_cos_near`]) at its stages.
impl LaneModel for PitchRoll {
    type Lanes<const L: usize> = PitchRollLanes<L>;
    type Registers<S: Simd> = PitchRollRegisters<S>;
    /// `(sin φ, cos φ)`.
    type Restoring<S: Simd> = (V<S>, V<S>);

    fn set_lane<const L: usize>(&self, lanes: &mut PitchRollLanes<L>, lane: usize) {
        let p = &self.params;
        // The scalar derivative computes `ω1 · ω1` and `ω2 · ω2` the same way.
        lanes.omega1_sq[lane] = p.omega1 * p.omega1;
        lanes.omega2_sq[lane] = p.omega2 * p.omega2;
        lanes.c1[lane] = p.c1;
        lanes.c2[lane] = p.c2;
        lanes.f1[lane] = p.f1;
        lanes.f2[lane] = p.f2;
    }

    #[inline(always)]
    fn load<S: Simd, const L: usize>(p: &PitchRollLanes<L>, j: usize) -> PitchRollRegisters<S> {
        PitchRollRegisters {
            omega1_sq: lanes::load::<S, L>(&p.omega1_sq, j),
            omega2_sq: lanes::load::<S, L>(&p.omega2_sq, j),
            c1: lanes::load::<S, L>(&p.c1, j),
            c2: lanes::load::<S, L>(&p.c2, j),
            f1: lanes::load::<S, L>(&p.f1, j),
            f2: lanes::load::<S, L>(&p.f2, j),
        }
    }

    #[inline(always)]
    fn restoring<S: Simd>(s: S, _: &PitchRollRegisters<S>, phi: V<S>) -> (V<S>, V<S>) {
        lanes::sin_cos_vector(s, phi)
    }

    #[inline(always)]
    fn restoring_near<S: Simd>(
        s: S,
        _: &PitchRollRegisters<S>,
        start: &(V<S>, V<S>),
        (phi0, delta): (V<S>, V<S>),
        _phi: V<S>,
    ) -> (V<S>, V<S>) {
        lanes::sin_cos_near(s, phi0, *start, delta)
    }

    /// `ẏ` on a register of lanes, given the forcing `cos(Ω t)` and `sin φ`, `cos φ` of each: the
    /// model's right-hand side, operation for operation as
    /// [`crate::model::PitchRoll::derivative`].
    #[inline(always)]
    fn derivative<S: Simd>(
        s: S,
        p: &Self::Registers<S>,
        forcing: V<S>,
        y: &StateVector<S>,
        &(sin_phi, cos_phi): &Self::Restoring<S>,
    ) -> StateVector<S> {
        let [x, xd, _, phid] = *y;
        let one = s.splat_f64s(1.0);
        let r = s.add_f64s(one, x);
        // The same sums as the scalar derivative, with fused multiply-adds.
        let xdd = s.mul_add_f64s(
            p.f1,
            forcing,
            s.negate_mul_add_f64s(
                p.c1,
                xd,
                s.negate_mul_add_f64s(
                    p.omega1_sq,
                    x,
                    s.mul_add_f64s(
                        s.mul_f64s(r, phid),
                        phid,
                        s.mul_f64s(p.omega2_sq, s.sub_f64s(cos_phi, one)),
                    ),
                ),
            ),
        );
        // 1/r² does not wait for sin φ: the division overlaps the rest.
        let inv_r2 = s.div_f64s(one, s.mul_f64s(r, r));
        let phidd = s.mul_f64s(
            s.mul_add_f64s(
                p.f2,
                forcing,
                s.negate_mul_add_f64s(
                    p.c2,
                    phid,
                    s.mul_add_f64s(
                        s.mul_f64s(s.mul_f64s(splat(s, -2.0), r), xd),
                        phid,
                        s.neg_f64s(s.mul_f64s(s.mul_f64s(p.omega2_sq, r), sin_phi)),
                    ),
                ),
            ),
            inv_r2,
        );
        [xd, xdd, phid, phidd]
    }

    /// `J·v` on a register of lanes: the variational (tangent) equations at the state `y` with
    /// the forcing `cos(Ω t)` and `sin φ`, `cos φ` of the state, the Jacobian as
    /// [`crate::model::PitchRoll::derivative_and_jacobian`] has it.
    #[inline(always)]
    fn tangent<S: Simd>(
        s: S,
        p: &Self::Registers<S>,
        forcing: V<S>,
        y: &StateVector<S>,
        &(sin_phi, cos_phi): &Self::Restoring<S>,
        v: &StateVector<S>,
    ) -> StateVector<S> {
        let two = splat(s, 2.0);
        let [x, xd, _, phid] = *y;
        let r = s.add_f64s(splat(s, 1.0), x);
        let inv_r = s.div_f64s(splat(s, 1.0), r);
        let inv_r2 = s.mul_f64s(inv_r, inv_r);
        let w2 = p.omega2_sq;
        // ∂φ̈/∂x of φ̈ = f2·F/r² − c2·φ̇/r² − 2·ẋ·φ̇/r − ω2²·sin φ/r.
        let dphidd_dx = s.add_f64s(
            s.mul_f64s(
                s.mul_f64s(
                    s.add_f64s(
                        s.mul_f64s(s.mul_f64s(splat(s, -2.0), p.f2), forcing),
                        s.mul_f64s(s.mul_f64s(two, p.c2), phid),
                    ),
                    inv_r2,
                ),
                inv_r,
            ),
            s.mul_f64s(
                s.add_f64s(
                    s.mul_f64s(s.mul_f64s(two, xd), phid),
                    s.mul_f64s(w2, sin_phi),
                ),
                inv_r2,
            ),
        );
        let [v0, v1, v2, v3] = *v;
        let xdd = s.add_f64s(
            s.sub_f64s(
                s.sub_f64s(
                    s.mul_f64s(s.sub_f64s(s.mul_f64s(phid, phid), p.omega1_sq), v0),
                    s.mul_f64s(p.c1, v1),
                ),
                s.mul_f64s(s.mul_f64s(w2, sin_phi), v2),
            ),
            s.mul_f64s(s.mul_f64s(s.mul_f64s(two, r), phid), v3),
        );
        let phidd = s.add_f64s(
            s.sub_f64s(
                s.sub_f64s(
                    s.mul_f64s(dphidd_dx, v0),
                    s.mul_f64s(s.mul_f64s(s.mul_f64s(two, phid), inv_r), v1),
                ),
                s.mul_f64s(s.mul_f64s(s.mul_f64s(w2, cos_phi), inv_r), v2),
            ),
            s.mul_f64s(
                s.sub_f64s(
                    s.mul_f64s(s.neg_f64s(p.c2), inv_r2),
                    s.mul_f64s(s.mul_f64s(two, xd), inv_r),
                ),
                v3,
            ),
        );
        [v1, xdd, v3, phidd]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::OFF_PAPER_LANES;

    #[test]
    fn the_lane_form_is_the_scalar_form_to_rounding_off_the_papers_values() {
        // Four systems off the paper's special values (ω1 ≠ 1 and c1 ≠ c2 in each, f2 ≠ 0 in
        // three), at states far from rest and several forcing phases.
        let models = OFF_PAPER_LANES.map(|p| PitchRoll::new(p).unwrap());
        let states = [
            State::new(0.2, 0.04, 0.1, 0.02),
            State::new(-0.3, 0.2, 1.1, -0.3),
            State::new(0.1, -0.05, -2.6, 0.9),
            State::new(0.6, -0.4, 3.0, -1.4),
        ];
        for t in [0.0, 1.7, 4.1, 250.3] {
            let (derivative, jacobian) = lanes::lane_form_against_scalar(models, states, t);
            // Fused multiply-adds and the lanes' sine and cosine (within two ulps of the C
            // library's): a few ulps of the entries' size.
            assert!(
                derivative <= 4e-16,
                "t = {t}: derivatives {derivative:e} apart"
            );
            assert!(jacobian <= 4e-16, "t = {t}: Jacobians {jacobian:e} apart");
        }
    }
}
