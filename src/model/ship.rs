//! The spring pendulum with a ship's righting curve and nonlinear roll damping.
//!
//! From the same Lagrangian as the paper's model (docs/MODEL.md, "A ship's righting curve"),
//! with the pendulum's restoring moment `sin φ` replaced by a normalised righting-arm curve
//! `g(φ)` ([`RightingArm`]: `g(0) = 0`, `g'(0) = 1`) and its potential `1 − cos φ` by
//! `G(φ) = ∫₀^φ g`, and the linear roll damping `c2·φ̇` by `c2·φ̇ + c2q·φ̇·|φ̇| + c2c·φ̇³`:
//!
//! ```text
//! ẍ + c1·ẋ + ω1²·x − (1 + x)·φ̇² + ω2²·G(φ)                          = f1·cos(Ω t)
//! (1 + x)²·φ̈ + c2·φ̇ + c2q·φ̇·|φ̇| + c2c·φ̇³ + 2(1 + x)·ẋ·φ̇ + ω2²·(1 + x)·g(φ) = f2·cos(Ω t)
//! ```
//!
//! With `g = sin` and no nonlinear damping it is the paper's model, operation for operation
//! (the nonlinear terms add zeros: the same numbers but, at most, the sign of a zero).

use super::forcing::{Forces, Forcing, Harmonic};
use super::lanes::{self, splat, LaneModel, StateVector, V};
use super::righting::RightingArm;
use super::{ForcedSystem, Model, ModelError, Params, State, PHI, PHI_DOT, X, X_DOT};
use crate::integrator::VectorField;
use nalgebra::Matrix4;
use pulp::Simd;
use std::sync::{Mutex, OnceLock};

/// What a ship adds to the spring pendulum's parameters: its name and where its data come
/// from, its righting curve, and its nonlinear roll damping. (Its linear roll damping is the
/// model's `c2`.)
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShipSpec {
    /// Free text, shown in titles.
    pub name: String,
    /// Where the data come from.
    pub source: String,
    /// The normalised righting-arm curve `g(φ) = GZ(φ)/GM`.
    pub righting: RightingArm,
    /// `c2q`, the coefficient of `φ̇·|φ̇|` in the roll damping.
    pub quadratic_damping: f64,
    /// `c2c`, the coefficient of `φ̇³` in the roll damping.
    pub cubic_damping: f64,
}

impl ShipSpec {
    /// The roll angle a run of this ship capsizes at unless told otherwise, in radians: its
    /// curve's first angle of vanishing stability, or π when the curve has none.
    pub fn capsize_angle(&self) -> f64 {
        self.righting
            .vanishing_angle()
            .unwrap_or(std::f64::consts::PI)
    }

    /// The paper's pendulum as a ship: `g = sin`, no nonlinear damping.
    pub fn pendulum() -> Self {
        Self {
            name: "the paper's pendulum".into(),
            source: "g(φ) = sin φ".into(),
            righting: RightingArm::Sine,
            quadratic_damping: 0.0,
            cubic_damping: 0.0,
        }
    }

    /// The ship kept for the rest of the process, one copy of each distinct ship however many
    /// runs, specs or calls name it: what a run (which is `Copy`, as the engine's lanes need)
    /// refers to.
    pub fn interned(self) -> &'static ShipSpec {
        static SHIPS: OnceLock<Mutex<Vec<&'static ShipSpec>>> = OnceLock::new();
        let mut ships = SHIPS
            .get_or_init(Default::default)
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(known) = ships.iter().find(|s| ***s == self) {
            return known;
        }
        let kept: &'static ShipSpec = Box::leak(Box::new(self));
        ships.push(kept);
        kept
    }
}

/// The ship system at a validated set of the spring pendulum's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ship {
    params: Params,
    ship: &'static ShipSpec,
}

impl Ship {
    /// The ship `ship` at `params` (already checked).
    pub fn new(params: Params, ship: &'static ShipSpec) -> Self {
        Self { params, ship }
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The ship.
    pub fn ship(&self) -> &'static ShipSpec {
        self.ship
    }

    /// The nonlinear part of the roll damping, `(c2q·|φ̇| + c2c·φ̇²)·φ̇`.
    #[inline]
    fn nonlinear_damping(&self, phid: f64) -> f64 {
        (self.ship.quadratic_damping * phid.abs() + self.ship.cubic_damping * phid * phid) * phid
    }

    /// The derivative under the forces `forces` (whatever drives it, its f1, f2 and Ω unused):
    /// the paper model's sums in the same order, with `G`, `g` and the nonlinear damping in
    /// their places.
    #[inline]
    pub fn derivative_forced(&self, y: &State, Forces { pitch, roll }: Forces) -> State {
        let p = &self.params;
        let (x, xd, phi, phid) = (y[X], y[X_DOT], y[PHI], y[PHI_DOT]);
        let r = 1.0 + x;
        let w2sq = p.omega2 * p.omega2;
        let g = &self.ship.righting;
        let xdd =
            pitch - p.c1 * xd - p.omega1 * p.omega1 * x + r * phid * phid - w2sq * g.potential(phi);
        let phidd = (roll
            - p.c2 * phid
            - self.nonlinear_damping(phid)
            - 2.0 * r * xd * phid
            - w2sq * r * g.value(phi))
            / (r * r);
        State::new(xd, xdd, phid, phidd)
    }

    /// The Jacobian `∂ẏ/∂y` under the forces `forces`.
    pub fn jacobian_forced(&self, y: &State, Forces { roll, .. }: Forces) -> Matrix4<f64> {
        let p = &self.params;
        let (x, xd, phi, phid) = (y[X], y[X_DOT], y[PHI], y[PHI_DOT]);
        let r = 1.0 + x;
        let w2sq = p.omega2 * p.omega2;
        let g = &self.ship.righting;
        let (value, slope) = (g.value(phi), g.slope(phi));
        let s = self.ship;
        // d/dφ̇ of (c2q·|φ̇| + c2c·φ̇²)·φ̇.
        let nonlinear_slope =
            2.0 * s.quadratic_damping * phid.abs() + 3.0 * s.cubic_damping * phid * phid;
        let dphidd_dx = -2.0 * roll / (r * r * r)
            + 2.0 * p.c2 * phid / (r * r * r)
            + 2.0 * self.nonlinear_damping(phid) / (r * r * r)
            + 2.0 * xd * phid / (r * r)
            + w2sq * value / (r * r);
        #[rustfmt::skip]
        let jacobian = Matrix4::new(
            0.0,                                1.0,             0.0,                0.0,
            -p.omega1 * p.omega1 + phid * phid, -p.c1,           -w2sq * value,      2.0 * r * phid,
            0.0,                                0.0,             0.0,                1.0,
            dphidd_dx,                          -2.0 * phid / r, -w2sq * slope / r,
                -(p.c2 + nonlinear_slope) / (r * r) - 2.0 * xd / r,
        );
        jacobian
    }

    /// The forces of the harmonic forcing of its parameters at time `t`.
    #[inline]
    fn forcing_at(&self, t: f64) -> Forces {
        Harmonic::of(&self.params).forces(t)
    }

    /// The time derivative of the state at time `t`, under the harmonic forcing of its
    /// parameters.
    #[inline]
    pub fn derivative(&self, t: f64, y: &State) -> State {
        self.derivative_forced(y, self.forcing_at(t))
    }

    /// The derivative and the Jacobian at time `t`, under the harmonic forcing of its
    /// parameters.
    #[inline]
    pub fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        Model::derivative_and_jacobian_forced(self, y, self.forcing_at(t))
    }

    /// The mechanical energy `½(ẋ² + (1+x)²φ̇²) + ½ω1²x² + ω2²(1+x)·G(φ)`: conserved without
    /// damping and forcing.
    pub fn energy(&self, y: &State) -> f64 {
        let p = &self.params;
        let (x, xd, phi, phid) = (y[X], y[X_DOT], y[PHI], y[PHI_DOT]);
        let r = 1.0 + x;
        0.5 * (xd * xd + r * r * phid * phid)
            + 0.5 * p.omega1 * p.omega1 * x * x
            + p.omega2 * p.omega2 * r * self.ship.righting.potential(phi)
    }
}

impl VectorField<4> for Ship {
    #[inline]
    fn eval(&self, t: f64, y: &State) -> State {
        self.derivative(t, y)
    }
}

impl ForcedSystem for Ship {
    fn params_at(&self, _t: f64) -> Params {
        self.params
    }

    #[inline]
    fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        Ship::derivative_and_jacobian(self, t, y)
    }

    /// `k · 2π/Ω`.
    fn section_time(&self, k: u64) -> f64 {
        k as f64 * self.params.forcing_period()
    }
}

impl Model for Ship {
    fn params(&self) -> &Params {
        &self.params
    }

    /// The same ship at `params`, after [`Params::validate`].
    fn at(&self, params: Params) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Ship::new(params, self.ship))
    }

    fn derivative_forced(&self, y: &State, forces: Forces) -> State {
        Ship::derivative_forced(self, y, forces)
    }

    fn derivative_and_jacobian_forced(&self, y: &State, forces: Forces) -> (State, Matrix4<f64>) {
        (
            Ship::derivative_forced(self, y, forces),
            self.jacobian_forced(y, forces),
        )
    }
}

/// The widest register of `f64` lanes an instruction set has (AVX-512's eight).
const WIDEST_REGISTER: usize = 8;

/// The curve of an idle lane.
static IDLE_CURVE: RightingArm = RightingArm::Sine;

/// The parameters of `L` lanes' ships, as their lane form uses them.
#[derive(Debug, Clone, Copy)]
pub struct ShipLanes<const L: usize> {
    omega1_sq: [f64; L],
    omega2_sq: [f64; L],
    c1: [f64; L],
    c2: [f64; L],
    quadratic_damping: [f64; L],
    cubic_damping: [f64; L],
    f1: [f64; L],
    f2: [f64; L],
    righting: [&'static RightingArm; L],
}

impl<const L: usize> Default for ShipLanes<L> {
    /// Every lane the paper's pendulum at the default parameters (idle lanes keep it).
    fn default() -> Self {
        let p = Params::default();
        Self {
            omega1_sq: [p.omega1 * p.omega1; L],
            omega2_sq: [p.omega2 * p.omega2; L],
            c1: [p.c1; L],
            c2: [p.c2; L],
            quadratic_damping: [0.0; L],
            cubic_damping: [0.0; L],
            f1: [p.f1; L],
            f2: [p.f2; L],
            righting: [&IDLE_CURVE; L],
        }
    }
}

/// One register of [`ShipLanes`]: the curves of its lanes (the first `S::F64_LANES`) beside
/// the registers of the numbers.
#[derive(Clone, Copy)]
pub struct ShipRegisters<S: Simd> {
    omega1_sq: V<S>,
    omega2_sq: V<S>,
    c1: V<S>,
    c2: V<S>,
    quadratic_damping: V<S>,
    cubic_damping: V<S>,
    f1: V<S>,
    f2: V<S>,
    righting: [&'static RightingArm; WIDEST_REGISTER],
}

impl<S: Simd> ShipRegisters<S> {
    /// `f(curve, φ)` on each lane, with the lane's own curve.
    #[inline(always)]
    fn lane_by_lane(&self, s: S, phi: V<S>, f: impl Fn(&RightingArm, f64) -> f64) -> V<S> {
        let w = S::F64_LANES;
        let mut angle = [0.0; WIDEST_REGISTER];
        s.partial_store_f64s(&mut angle[..w], phi);
        let mut out = [0.0; WIDEST_REGISTER];
        for i in 0..w {
            out[i] = f(self.righting[i], angle[i]);
        }
        s.partial_load_f64s(&out[..w])
    }
}

/// A ship's restoring terms on a register: `g(φ)` and `G(φ)` (the slope `g'(φ)`, which only
/// the tangent equations need, is evaluated there).
#[derive(Clone, Copy)]
pub struct ShipRestoring<S: Simd> {
    value: V<S>,
    potential: V<S>,
}

/// The ship's arithmetic on lanes: the sums of [`Ship::derivative_forced`] and the Jacobian
/// of [`Ship::jacobian_forced`] with fused multiply-adds. Each lane's curve is evaluated lane
/// by lane by [`RightingArm::value`], [`RightingArm::potential`] and [`RightingArm::slope`],
/// the scalar path's own functions (lanes may hold different ships; the curve is a table or a
/// polynomial of any degree), the rest on whole registers.
impl LaneModel for Ship {
    type Lanes<const L: usize> = ShipLanes<L>;
    type Registers<S: Simd> = ShipRegisters<S>;
    type Restoring<S: Simd> = ShipRestoring<S>;

    fn set_lane<const L: usize>(&self, lanes: &mut ShipLanes<L>, lane: usize) {
        let p = &self.params;
        // The scalar derivative computes `ω1 · ω1` and `ω2 · ω2` the same way.
        lanes.omega1_sq[lane] = p.omega1 * p.omega1;
        lanes.omega2_sq[lane] = p.omega2 * p.omega2;
        lanes.c1[lane] = p.c1;
        lanes.c2[lane] = p.c2;
        lanes.quadratic_damping[lane] = self.ship.quadratic_damping;
        lanes.cubic_damping[lane] = self.ship.cubic_damping;
        lanes.f1[lane] = p.f1;
        lanes.f2[lane] = p.f2;
        lanes.righting[lane] = &self.ship.righting;
    }

    #[inline(always)]
    fn load<S: Simd, const L: usize>(p: &ShipLanes<L>, j: usize) -> ShipRegisters<S> {
        const { assert!(S::F64_LANES <= WIDEST_REGISTER) };
        let first = j * S::F64_LANES;
        let mut righting = [&IDLE_CURVE; WIDEST_REGISTER];
        righting[..S::F64_LANES].copy_from_slice(&p.righting[first..first + S::F64_LANES]);
        ShipRegisters {
            omega1_sq: lanes::load::<S, L>(&p.omega1_sq, j),
            omega2_sq: lanes::load::<S, L>(&p.omega2_sq, j),
            c1: lanes::load::<S, L>(&p.c1, j),
            c2: lanes::load::<S, L>(&p.c2, j),
            quadratic_damping: lanes::load::<S, L>(&p.quadratic_damping, j),
            cubic_damping: lanes::load::<S, L>(&p.cubic_damping, j),
            f1: lanes::load::<S, L>(&p.f1, j),
            f2: lanes::load::<S, L>(&p.f2, j),
            righting,
        }
    }

    #[inline(always)]
    fn restoring<S: Simd>(s: S, p: &ShipRegisters<S>, phi: V<S>) -> ShipRestoring<S> {
        ShipRestoring {
            value: p.lane_by_lane(s, phi, RightingArm::value),
            potential: p.lane_by_lane(s, phi, RightingArm::potential),
        }
    }

    /// Afresh at the stage's angle (a curve has no cheaper shift).
    #[inline(always)]
    fn restoring_near<S: Simd>(
        s: S,
        p: &ShipRegisters<S>,
        _: &ShipRestoring<S>,
        _: (V<S>, V<S>),
        phi: V<S>,
    ) -> ShipRestoring<S> {
        Self::restoring(s, p, phi)
    }

    #[inline(always)]
    fn derivative<S: Simd>(
        s: S,
        p: &ShipRegisters<S>,
        forcing: V<S>,
        y: &StateVector<S>,
        restoring: &ShipRestoring<S>,
    ) -> StateVector<S> {
        let [x, xd, _, phid] = *y;
        let one = splat(s, 1.0);
        let r = s.add_f64s(one, x);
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
                        s.neg_f64s(s.mul_f64s(p.omega2_sq, restoring.potential)),
                    ),
                ),
            ),
        );
        let inv_r2 = s.div_f64s(one, s.mul_f64s(r, r));
        // (c2q·|φ̇| + c2c·φ̇²): the nonlinear damping is this times φ̇.
        let nonlinear = s.mul_add_f64s(
            p.quadratic_damping,
            s.abs_f64s(phid),
            s.mul_f64s(p.cubic_damping, s.mul_f64s(phid, phid)),
        );
        let phidd = s.mul_f64s(
            s.mul_add_f64s(
                p.f2,
                forcing,
                s.negate_mul_add_f64s(
                    s.add_f64s(p.c2, nonlinear),
                    phid,
                    s.mul_add_f64s(
                        s.mul_f64s(s.mul_f64s(splat(s, -2.0), r), xd),
                        phid,
                        s.neg_f64s(s.mul_f64s(s.mul_f64s(p.omega2_sq, r), restoring.value)),
                    ),
                ),
            ),
            inv_r2,
        );
        [xd, xdd, phid, phidd]
    }

    #[inline(always)]
    fn tangent<S: Simd>(
        s: S,
        p: &ShipRegisters<S>,
        forcing: V<S>,
        y: &StateVector<S>,
        restoring: &ShipRestoring<S>,
        v: &StateVector<S>,
    ) -> StateVector<S> {
        let two = splat(s, 2.0);
        let [x, xd, phi, phid] = *y;
        let slope = p.lane_by_lane(s, phi, RightingArm::slope);
        let r = s.add_f64s(splat(s, 1.0), x);
        let inv_r = s.div_f64s(splat(s, 1.0), r);
        let inv_r2 = s.mul_f64s(inv_r, inv_r);
        let w2 = p.omega2_sq;
        let abs_phid = s.abs_f64s(phid);
        let phid_sq = s.mul_f64s(phid, phid);
        // The whole roll damping c2·φ̇ + (c2q·|φ̇| + c2c·φ̇²)·φ̇, and its slope in φ̇.
        let damping = s.mul_f64s(
            s.mul_add_f64s(
                p.quadratic_damping,
                abs_phid,
                s.mul_add_f64s(p.cubic_damping, phid_sq, p.c2),
            ),
            phid,
        );
        let damping_slope = s.mul_add_f64s(
            s.mul_f64s(two, p.quadratic_damping),
            abs_phid,
            s.mul_add_f64s(s.mul_f64s(splat(s, 3.0), p.cubic_damping), phid_sq, p.c2),
        );
        // ∂φ̈/∂x of φ̈ = (f2·F − D(φ̇))/r² − 2·ẋ·φ̇/r − ω2²·g(φ)/r.
        let dphidd_dx = s.add_f64s(
            s.mul_f64s(
                s.mul_f64s(
                    s.mul_f64s(two, s.sub_f64s(damping, s.mul_f64s(p.f2, forcing))),
                    inv_r2,
                ),
                inv_r,
            ),
            s.mul_f64s(
                s.add_f64s(
                    s.mul_f64s(s.mul_f64s(two, xd), phid),
                    s.mul_f64s(w2, restoring.value),
                ),
                inv_r2,
            ),
        );
        let [v0, v1, v2, v3] = *v;
        let xdd = s.add_f64s(
            s.sub_f64s(
                s.sub_f64s(
                    s.mul_f64s(s.sub_f64s(phid_sq, p.omega1_sq), v0),
                    s.mul_f64s(p.c1, v1),
                ),
                s.mul_f64s(s.mul_f64s(w2, restoring.value), v2),
            ),
            s.mul_f64s(s.mul_f64s(s.mul_f64s(two, r), phid), v3),
        );
        let phidd = s.add_f64s(
            s.sub_f64s(
                s.sub_f64s(
                    s.mul_f64s(dphidd_dx, v0),
                    s.mul_f64s(s.mul_f64s(s.mul_f64s(two, phid), inv_r), v1),
                ),
                s.mul_f64s(s.mul_f64s(s.mul_f64s(w2, slope), inv_r), v2),
            ),
            s.mul_f64s(
                s.sub_f64s(
                    s.mul_f64s(s.neg_f64s(damping_slope), inv_r2),
                    s.mul_f64s(s.mul_f64s(two, xd), inv_r),
                ),
                v3,
            ),
        );
        [v1, xdd, v3, phidd]
    }
}

/// Four ships for the tests: a softening cubic with quadratic and cubic roll damping, a GZ
/// table (a softening curve sampled every 5° to 80°, GM = 1.5 m), the quintic of
/// `tests/ships.rs` with cubic damping only, and the pendulum's sine with quadratic damping.
#[cfg(test)]
pub(crate) fn test_ships() -> [&'static ShipSpec; 4] {
    use super::righting::{GzTable, GzTableData};
    let ship = |name: &str, righting, quadratic_damping, cubic_damping| {
        ShipSpec {
            name: name.into(),
            source: "test".into(),
            righting,
            quadratic_damping,
            cubic_damping,
        }
        .interned()
    };
    let gm = 1.5;
    let heel_deg: Vec<f64> = (0..=16).map(|i| 5.0 * i as f64).collect();
    let gz_m = heel_deg
        .iter()
        .map(|h: &f64| {
            let phi = h.to_radians();
            gm * (phi - 0.3 * phi.powi(3))
        })
        .collect();
    let table = GzTable::new(GzTableData { gm, heel_deg, gz_m }).unwrap();
    [
        ship(
            "cubic",
            RightingArm::polynomial(vec![1.0, -0.35, 0.01]).unwrap(),
            0.02,
            0.005,
        ),
        ship("table", RightingArm::Table(table), 0.01, 0.0),
        ship(
            "quintic",
            RightingArm::polynomial(vec![1.0, -0.2, -0.05]).unwrap(),
            0.0,
            0.01,
        ),
        ship("sine", RightingArm::Sine, 0.03, 0.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic_ship() -> &'static ShipSpec {
        ShipSpec {
            name: "cubic".into(),
            source: "test".into(),
            righting: RightingArm::polynomial(vec![1.0, -0.35, 0.01]).unwrap(),
            quadratic_damping: 0.02,
            cubic_damping: 0.005,
        }
        .interned()
    }

    fn states() -> impl Iterator<Item = State> {
        (0..50).map(|i| {
            let u = |k: u32| ((i * 7 + k * 13) % 31) as f64 / 31.0 - 0.5;
            State::new(0.6 * u(1), u(2), 2.0 * u(3), 1.5 * u(4))
        })
    }

    #[test]
    fn the_jacobian_is_the_derivatives_derivative_at_every_parameter_away_from_one() {
        let ship = Ship::new(crate::model::OFF_PAPER, cubic_ship());
        let forcing = Forces {
            pitch: 0.013,
            roll: -0.002,
        };
        for y in states() {
            let jacobian = ship.jacobian_forced(&y, forcing);
            for j in 0..4 {
                let h = 1e-6;
                let (mut up, mut down) = (y, y);
                up[j] += h;
                down[j] -= h;
                let column = (ship.derivative_forced(&up, forcing)
                    - ship.derivative_forced(&down, forcing))
                    / (2.0 * h);
                assert!(
                    (jacobian.column(j) - column).amax() < 1e-7,
                    "column {j} at {y:?}: {} against {}",
                    jacobian.column(j),
                    column
                );
            }
        }
    }

    /// `dE/dt = ∇E·ẏ` of the unforced ship at `y`, by central differences of E along each
    /// component.
    fn energy_rate(ship: &Ship, y: &State) -> f64 {
        let rate = ship.derivative_forced(
            y,
            Forces {
                pitch: 0.0,
                roll: 0.0,
            },
        );
        let h = 1e-6;
        (0..4)
            .map(|j| {
                let (mut up, mut down) = (*y, *y);
                up[j] += h;
                down[j] -= h;
                (ship.energy(&up) - ship.energy(&down)) / (2.0 * h) * rate[j]
            })
            .sum()
    }

    #[test]
    fn without_forcing_and_damping_the_energy_is_constant_along_the_flow() {
        let params = Params {
            c1: 0.0,
            c2: 0.0,
            f1: 0.0,
            f2: 0.0,
            ..crate::model::OFF_PAPER
        };
        let undamped = ShipSpec {
            quadratic_damping: 0.0,
            cubic_damping: 0.0,
            ..cubic_ship().clone()
        }
        .interned();
        let ship = Ship::new(params, undamped);
        for y in states() {
            let de = energy_rate(&ship, &y);
            assert!(de.abs() < 1e-8, "dE/dt = {de} at {y:?}");
        }
        // With damping only, the energy decays at the rate the damping works: φ̇·D(φ̇) + c1·ẋ².
        let damped = Ship::new(
            Params {
                c1: 0.007,
                c2: 0.003,
                ..params
            },
            cubic_ship(),
        );
        for y in states() {
            let de = energy_rate(&damped, &y);
            let phid = y[PHI_DOT];
            let work = 0.007 * y[X_DOT] * y[X_DOT]
                + phid * (0.003 * phid + 0.02 * phid * phid.abs() + 0.005 * phid.powi(3));
            assert!((de + work).abs() < 1e-8, "{de} against −{work} at {y:?}");
        }
    }

    #[test]
    fn interning_keeps_one_copy_of_each_ship() {
        let a = cubic_ship();
        let b = cubic_ship();
        assert!(std::ptr::eq(a, b));
        let other = ShipSpec {
            name: "another".into(),
            ..a.clone()
        }
        .interned();
        assert!(!std::ptr::eq(a, other));
    }

    #[test]
    fn the_lane_form_is_the_scalar_form_to_rounding_off_the_papers_values() {
        // Four ships side by side (polynomial and table curves, with and without nonlinear
        // damping), none at the paper's special values, at states far from rest.
        use crate::model::lanes::lane_form_against_scalar;
        let (params, ships) = (crate::model::OFF_PAPER_LANES, test_ships());
        let models = std::array::from_fn(|i| Ship::new(params[i], ships[i]));
        for y in states().take(12) {
            let four = [y, -y, y * 0.5, State::new(y[0], -y[1], 1.3 * y[2], y[3])];
            for t in [0.0, 1.7, 250.3] {
                let (derivative, jacobian) = lane_form_against_scalar(models, four, t);
                // The same curve values (the scalar functions, lane by lane); the sums with
                // fused multiply-adds, in another order for the damping.
                assert!(derivative <= 4e-16, "at {y:?}, t = {t}: {derivative:e}");
                assert!(jacobian <= 4e-16, "at {y:?}, t = {t}: {jacobian:e}");
            }
        }
    }
}
