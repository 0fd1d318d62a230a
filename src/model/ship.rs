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

use super::righting::RightingArm;
use super::{ForcedSystem, Model, ModelError, Params, State, PHI, PHI_DOT, X, X_DOT};
use crate::integrator::VectorField;
use nalgebra::Matrix4;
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

    /// The derivative given the forcing terms `(pitch, roll)` at its time: the paper model's
    /// sums in the same order, with `G`, `g` and the nonlinear damping in their places.
    #[inline]
    pub fn derivative_forced(&self, y: &State, (pitch, roll): (f64, f64)) -> State {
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

    /// The Jacobian `∂ẏ/∂y` given the forcing terms at its time.
    pub fn jacobian_forced(&self, y: &State, (_, roll): (f64, f64)) -> Matrix4<f64> {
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

    /// The forcing terms `(f1·cos Ωt, f2·cos Ωt)` at time `t`.
    #[inline]
    fn forcing_at(&self, t: f64) -> (f64, f64) {
        let p = &self.params;
        let forcing = (p.omega * t).cos();
        (p.f1 * forcing, p.f2 * forcing)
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
        let forcing = self.forcing_at(t);
        (
            self.derivative_forced(y, forcing),
            self.jacobian_forced(y, forcing),
        )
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
        let forcing = (0.013, -0.002);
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
        let rate = ship.derivative_forced(y, (0.0, 0.0));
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
}
