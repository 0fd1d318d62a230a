//! The pitch–roll spring-pendulum model: equations (1a)–(1b) of the paper.
//!
//! A mass on a massless linear spring swings in a plane like a pendulum. The spring's extension
//! `x` stands for the ship's **pitch** mode, the pendulum angle `φ` for its **roll** mode. In
//! non-dimensional time:
//!
//! ```text
//! ẍ + c1·ẋ + ω1²·x − (1 + x)·φ̇² + ω2²·(1 − cos φ)      = f1·cos(Ω t)
//! (1 + x)²·φ̈ + c2·φ̇ + 2(1 + x)·ẋ·φ̇ + ω2²·(1 + x)·sin φ = f2·cos(Ω t)
//! ```
//!
//! The state is `y = (x, ẋ, φ, φ̇)`. The physical domain is `1 + x > 0` (the spring keeps a
//! positive length); the right-hand side is singular at `x = −1`.

use nalgebra::{Matrix4, Vector4};
use std::f64::consts::TAU;

/// The state `(x, ẋ, φ, φ̇)`: pitch (spring extension) and its rate, roll angle and its rate.
pub type State = Vector4<f64>;

/// Index of the pitch displacement `x` in a [`State`].
pub const X: usize = 0;
/// Index of the pitch velocity `ẋ` in a [`State`].
pub const X_DOT: usize = 1;
/// Index of the roll angle `φ` (radians) in a [`State`].
pub const PHI: usize = 2;
/// Index of the roll rate `φ̇` in a [`State`].
pub const PHI_DOT: usize = 3;

/// Names of the four state components, in order, as used in files and on the command line.
pub const STATE_NAMES: [&str; 4] = ["x", "xdot", "phi", "phidot"];

/// Initial condition A of the paper, `(0.2, 0.04, 0.1, 0.02)` (black/red dots in its figures).
pub const IC_A: [f64; 4] = [0.2, 0.04, 0.1, 0.02];
/// Initial condition B of the paper, `(0.02, −0.04, 0.03, 0.02)` (circles in its figures).
pub const IC_B: [f64; 4] = [0.02, -0.04, 0.03, 0.02];

/// A parameter or state value that the model cannot accept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A parameter is NaN, infinite, or outside its allowed range.
    #[error("invalid parameter --{name} = {value}: {allowed}")]
    Parameter {
        /// Flag name of the parameter (`omega2`, `c1`, …).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed, in words.
        allowed: &'static str,
    },
    /// A state component is NaN or infinite, or the spring length `1 + x` is not positive.
    #[error("invalid state {name} = {value}: {allowed}")]
    State {
        /// Name of the state component (`x`, `xdot`, `phi`, `phidot`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed, in words.
        allowed: &'static str,
    },
}

/// The seven parameters of the model, named as on the command line.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Params {
    /// Natural frequency of pitch, ω1 (the paper scales time so that ω1 = 1).
    pub omega1: f64,
    /// Natural frequency of roll, ω2 (internal resonance at ω1 = 2·ω2).
    pub omega2: f64,
    /// Linear damping of pitch, c1.
    pub c1: f64,
    /// Linear damping of roll, c2.
    pub c2: f64,
    /// Forcing amplitude on pitch, f1.
    pub f1: f64,
    /// Forcing amplitude on roll, f2 (zero throughout the paper).
    pub f2: f64,
    /// Excitation (encounter) frequency, Ω.
    pub omega: f64,
}

impl Default for Params {
    /// The defaults of `pitchroll run`: the paper's fig 3 neighbourhood
    /// (ω1 = 1, ω2 = 0.51, c1 = c2 = 0.005, f1 = 0.004, f2 = 0, Ω = 1.04).
    fn default() -> Self {
        Self {
            omega1: 1.0,
            omega2: 0.51,
            c1: 0.005,
            c2: 0.005,
            f1: 0.004,
            f2: 0.0,
            omega: 1.04,
        }
    }
}

impl Params {
    /// Checks every parameter: finite, frequencies strictly positive, damping and forcing
    /// amplitudes non-negative.
    pub fn validate(&self) -> Result<(), ModelError> {
        let positive = "must be a finite number > 0";
        let non_negative = "must be a finite number >= 0";
        let checks: [(&'static str, f64, bool, &'static str); 7] = [
            ("omega1", self.omega1, self.omega1 > 0.0, positive),
            ("omega2", self.omega2, self.omega2 > 0.0, positive),
            ("c1", self.c1, self.c1 >= 0.0, non_negative),
            ("c2", self.c2, self.c2 >= 0.0, non_negative),
            ("f1", self.f1, self.f1 >= 0.0, non_negative),
            ("f2", self.f2, self.f2 >= 0.0, non_negative),
            ("omega", self.omega, self.omega > 0.0, positive),
        ];
        for (name, value, in_range, allowed) in checks {
            if !value.is_finite() || !in_range {
                return Err(ModelError::Parameter {
                    name,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }

    /// The forcing period `2π/Ω`: the stroboscopic (Poincaré) sampling interval.
    pub fn forcing_period(&self) -> f64 {
        TAU / self.omega
    }

    /// The value of the parameter with the given flag name (`omega2`, `f1`, …).
    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "omega1" => self.omega1,
            "omega2" => self.omega2,
            "c1" => self.c1,
            "c2" => self.c2,
            "f1" => self.f1,
            "f2" => self.f2,
            "omega" => self.omega,
            _ => return None,
        })
    }

    /// A copy with the parameter of the given flag name set to `value`.
    pub fn with(mut self, name: &str, value: f64) -> Option<Self> {
        *match name {
            "omega1" => &mut self.omega1,
            "omega2" => &mut self.omega2,
            "c1" => &mut self.c1,
            "c2" => &mut self.c2,
            "f1" => &mut self.f1,
            "f2" => &mut self.f2,
            "omega" => &mut self.omega,
            _ => return None,
        } = value;
        Some(self)
    }
}

/// Flag names of the seven parameters, in the order of [`Params`]' fields.
pub const PARAM_NAMES: [&str; 7] = ["omega1", "omega2", "c1", "c2", "f1", "f2", "omega"];

/// Checks a state: every component finite and the spring length `1 + x` positive.
pub fn validate_state(y: &State) -> Result<(), ModelError> {
    for (i, name) in STATE_NAMES.iter().enumerate() {
        if !y[i].is_finite() {
            return Err(ModelError::State {
                name,
                value: y[i],
                allowed: "must be a finite number",
            });
        }
    }
    if 1.0 + y[X] <= 0.0 {
        return Err(ModelError::State {
            name: "x",
            value: y[X],
            allowed: "the spring length 1 + x must be > 0, so x > -1",
        });
    }
    Ok(())
}

/// The pitch–roll system with a fixed set of parameters: the right-hand side of (1a)–(1b),
/// its Jacobian, and its mechanical energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchRoll {
    /// The model's parameters.
    pub params: Params,
}

impl PitchRoll {
    /// The system with these parameters, after [`Params::validate`].
    pub fn new(params: Params) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The time derivative `ẏ = (ẋ, ẍ, φ̇, φ̈)` of the state at time `t`.
    #[inline]
    pub fn derivative(&self, t: f64, y: &State) -> State {
        let forcing = (self.params.omega * t).cos();
        self.derivative_from(y, forcing, y[PHI].sin_cos())
    }

    /// The derivative given `cos(Ω t)` and `(sin φ, cos φ)`, shared by
    /// [`PitchRoll::derivative`] and [`PitchRoll::derivative_and_jacobian`] so that both give
    /// the same bits.
    #[inline(always)]
    fn derivative_from(&self, y: &State, forcing: f64, (sin_phi, cos_phi): (f64, f64)) -> State {
        let p = &self.params;
        let (x, xd, phid) = (y[X], y[X_DOT], y[PHI_DOT]);
        let r = 1.0 + x;
        let w2sq = p.omega2 * p.omega2;
        let xdd = p.f1 * forcing - p.c1 * xd - p.omega1 * p.omega1 * x + r * phid * phid
            - w2sq * (1.0 - cos_phi);
        let phidd =
            (p.f2 * forcing - p.c2 * phid - 2.0 * r * xd * phid - w2sq * r * sin_phi) / (r * r);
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
        let p = &self.params;
        let forcing = (p.omega * t).cos();
        let (sin_phi, cos_phi) = y[PHI].sin_cos();
        let derivative = self.derivative_from(y, forcing, (sin_phi, cos_phi));
        let (x, xd, phid) = (y[X], y[X_DOT], y[PHI_DOT]);
        let r = 1.0 + x;
        let roll_forcing = p.f2 * forcing;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        let sys = PitchRoll::new(Params {
            f2: 0.01,
            ..Params::default()
        })
        .unwrap();
        let y = State::new(0.13, -0.07, 0.4, 0.21);
        let t = 1.7;
        let jac = sys.jacobian(t, &y);
        let h = 1e-6;
        for j in 0..4 {
            let mut up = y;
            let mut down = y;
            up[j] += h;
            down[j] -= h;
            let column = (sys.derivative(t, &up) - sys.derivative(t, &down)) / (2.0 * h);
            for i in 0..4 {
                assert!(
                    (jac[(i, j)] - column[i]).abs() < 1e-8,
                    "J[{i},{j}] = {} but finite difference gives {}",
                    jac[(i, j)],
                    column[i]
                );
            }
        }
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let bad = Params {
            omega2: -0.5,
            ..Params::default()
        };
        let err = bad.validate().unwrap_err().to_string();
        assert!(err.contains("--omega2") && err.contains("-0.5"), "{err}");
        let nan = Params {
            c1: f64::NAN,
            ..Params::default()
        };
        assert!(nan.validate().unwrap_err().to_string().contains("--c1"));
    }

    #[test]
    fn rejects_collapsed_spring() {
        let err = validate_state(&State::new(-1.0, 0.0, 0.0, 0.0)).unwrap_err();
        assert!(err.to_string().contains("1 + x"));
    }

    #[test]
    fn params_by_name_round_trip() {
        let p = Params::default();
        for name in PARAM_NAMES {
            let q = p.with(name, 0.123).unwrap();
            assert_eq!(q.get(name), Some(0.123));
        }
        assert_eq!(p.get("bogus"), None);
    }
}
