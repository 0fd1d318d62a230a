//! The pitch–roll spring-pendulum model: equations (1a)–(1b) of the paper (see
//! `docs/MODEL.md`).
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
//!
//! The seven parameters are named by [`Param`] and held by [`Params`]; [`PitchRoll`] is the
//! system with a validated set of them, and [`RampedPitchRoll`] the system with one of them
//! drifting linearly in time (a [`Ramp`]). Both are [`ForcedSystem`]s: what a run integrates.
//!
//! ```
//! use pitchroll::{Param, Params, PitchRoll, State};
//!
//! let params = Params::default().with(Param::Omega2, 0.46);
//! assert_eq!(params.get(Param::Omega2), 0.46);
//! let system = PitchRoll::new(params)?;
//! let rate = system.derivative(0.0, &State::new(0.2, 0.04, 0.1, 0.02));
//! assert_eq!(rate[0], 0.04); // ẋ
//! # Ok::<(), pitchroll::ModelError>(())
//! ```

pub mod forcing;
pub mod lanes;
#[cfg(test)]
mod linear_pair;
mod pitch_roll;
pub mod righting;
pub mod ship;
pub mod ship_file;

pub use pitch_roll::PitchRoll;

use crate::integrator::VectorField;
use forcing::Forces;
use nalgebra::{Matrix4, Vector4};
use std::f64::consts::TAU;
use std::fmt;
use std::str::FromStr;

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

/// The largest magnitude of a parameter value that is scanned or drifted (by an experiment's
/// range or a run's ramp): recordings plot such values on a timeline of the value in
/// millionths, held in an `i64`.
pub const MAX_PARAMETER_VALUE: f64 = 1e12;

/// Which values a parameter may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    /// Finite and strictly positive (frequencies).
    Positive,
    /// Finite and non-negative (damping, forcing amplitudes).
    NonNegative,
}

impl Domain {
    /// Whether `value` lies in the domain.
    pub fn contains(self, value: f64) -> bool {
        value.is_finite()
            && match self {
                Domain::Positive => value > 0.0,
                Domain::NonNegative => value >= 0.0,
            }
    }

    /// The domain in words.
    pub fn describe(self) -> &'static str {
        match self {
            Domain::Positive => "must be a finite number > 0",
            Domain::NonNegative => "must be a finite number >= 0",
        }
    }
}

/// The model's parameters, written once: each one's variant of [`Param`], its field of
/// [`Params`] (also its name in files, recordings, on the command line and in Python), its
/// symbol in figures, its meaning, its [`Domain`], its default (the paper's fig 3
/// neighbourhood, `pitchroll run`'s defaults) and its description (the doc comment, also the
/// help of its flag). Everything else about a parameter — [`Param`]'s methods, [`Params`] and
/// its `Default`, the command line's flags, the Python keywords' defaults — is made from this
/// table.
macro_rules! parameters {
    ($($(#[doc = $doc:literal])+ $variant:ident $field:ident $symbol:literal $meaning:literal
       $domain:ident $default:literal;)+) => {
        /// One of the model's seven parameters.
        ///
        /// The only way a parameter is named: its [`Param::name`] is what files, recordings and
        /// the command line call it (`omega2`), its [`Param::symbol`] what figures show (`ω₂`).
        #[derive(
            Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize,
            serde::Deserialize,
        )]
        #[serde(rename_all = "lowercase")]
        #[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
        pub enum Param {
            $($(#[doc = $doc])+
            #[cfg_attr(feature = "cli", value(name = stringify!($field)))]
            $variant,)+
        }

        impl Param {
            /// The seven parameters, in the order of [`Params`]' fields.
            pub const ALL: [Param; 7] = [$(Param::$variant),+];

            /// The parameter's name in files, recordings and on the command line (`omega2`).
            pub const fn name(self) -> &'static str {
                match self { $(Param::$variant => stringify!($field)),+ }
            }

            /// The parameter's symbol, for figures and summaries (`ω₂`).
            pub const fn symbol(self) -> &'static str {
                match self { $(Param::$variant => $symbol),+ }
            }

            /// What the parameter is, in words.
            pub const fn meaning(self) -> &'static str {
                match self { $(Param::$variant => $meaning),+ }
            }

            /// The parameter's description, as its documentation and its flag's help give it.
            pub const fn description(self) -> &'static str {
                match self { $(Param::$variant => concat!($($doc),+).trim_ascii()),+ }
            }

            /// The values the parameter may take.
            pub const fn domain(self) -> Domain {
                match self { $(Param::$variant => Domain::$domain),+ }
            }

            /// The parameter's default (`pitchroll run`'s: the paper's fig 3 neighbourhood).
            pub const fn default_value(self) -> f64 {
                match self { $(Param::$variant => $default),+ }
            }
        }

        /// The seven parameters of the model.
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        pub struct Params {
            $($(#[doc = $doc])+ pub $field: f64,)+
        }

        impl Default for Params {
            /// The defaults of `pitchroll run`: the paper's fig 3 neighbourhood
            /// (ω1 = 1, ω2 = 0.51, c1 = c2 = 0.005, f1 = 0.004, f2 = 0, Ω = 1.04).
            fn default() -> Self {
                Self { $($field: $default),+ }
            }
        }

        impl Params {
            /// The value of a parameter.
            pub fn get(&self, param: Param) -> f64 {
                match param { $(Param::$variant => self.$field),+ }
            }

            /// Sets a parameter.
            pub fn set(&mut self, param: Param, value: f64) {
                *match param { $(Param::$variant => &mut self.$field),+ } = value;
            }
        }
    };
}

parameters! {
    /// Natural frequency of pitch, ω1 (the paper scales time so that ω1 = 1).
    Omega1 omega1 "ω₁" "natural frequency of pitch" Positive 1.0;
    /// Natural frequency of roll, ω2 (internal resonance at ω1 = 2·ω2).
    Omega2 omega2 "ω₂" "natural frequency of roll" Positive 0.51;
    /// Linear damping of pitch, c1.
    C1 c1 "c₁" "linear damping of pitch" NonNegative 0.005;
    /// Linear damping of roll, c2.
    C2 c2 "c₂" "linear damping of roll" NonNegative 0.005;
    /// Forcing amplitude on pitch, f1.
    F1 f1 "f₁" "forcing amplitude on pitch" NonNegative 0.004;
    /// Forcing amplitude on roll, f2 (zero throughout the paper).
    F2 f2 "f₂" "forcing amplitude on roll" NonNegative 0.0;
    /// Excitation (encounter) frequency, Ω.
    Omega omega "Ω" "excitation (encounter) frequency" Positive 1.04;
}

impl Param {
    /// Checks a value of this parameter against its [`Domain`].
    pub fn check(self, value: f64) -> Result<(), ModelError> {
        if self.domain().contains(value) {
            Ok(())
        } else {
            Err(ModelError::Parameter { param: self, value })
        }
    }
}

impl fmt::Display for Param {
    /// The parameter's [`Param::name`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A parameter name that is not one of [`Param::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown parameter {0:?}: expected one of omega1, omega2, c1, c2, f1, f2, omega")]
pub struct UnknownParam(pub String);

impl FromStr for Param {
    type Err = UnknownParam;

    /// Parses a [`Param::name`].
    fn from_str(s: &str) -> Result<Self, UnknownParam> {
        Param::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| UnknownParam(s.to_owned()))
    }
}

/// A parameter or state value that the model cannot accept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A parameter is NaN, infinite, or outside its [`Domain`].
    #[error("parameter {param} = {} {}", crate::work::number(*value), param.domain().describe())]
    Parameter {
        /// The parameter.
        param: Param,
        /// The value given.
        value: f64,
    },
    /// A state component is NaN or infinite, or the spring length `1 + x` is not positive.
    #[error("initial state {} = {}: {allowed}", STATE_NAMES[*component], crate::work::number(*value))]
    State {
        /// Index of the state component (see [`STATE_NAMES`]).
        component: usize,
        /// The value given.
        value: f64,
        /// What is allowed, in words.
        allowed: &'static str,
    },
}

impl Params {
    /// Checks every parameter against its [`Domain`], naming the first bad one.
    pub fn validate(&self) -> Result<(), ModelError> {
        Param::ALL
            .into_iter()
            .try_for_each(|p| p.check(self.get(p)))
    }

    /// The forcing period `2π/Ω`: the stroboscopic (Poincaré) sampling interval.
    pub fn forcing_period(&self) -> f64 {
        TAU / self.omega
    }

    /// A copy with one parameter set to `value`.
    pub fn with(mut self, param: Param, value: f64) -> Self {
        self.set(param, value);
        self
    }

    /// The parameters with their symbols, leaving out those in `skip` (the varied one of a
    /// sweep, say): `ω₁ = 1, c₁ = 0.005, …`. [`Params`]' own `Display` is this with nothing
    /// left out.
    pub fn except<'a>(&'a self, skip: &'a [Param]) -> impl fmt::Display + 'a {
        ParamsExcept { params: self, skip }
    }
}

struct ParamsExcept<'a> {
    params: &'a Params,
    skip: &'a [Param],
}

impl fmt::Display for ParamsExcept<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let shown = Param::ALL.into_iter().filter(|p| !self.skip.contains(p));
        for (i, p) in shown.enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{} = {}", p.symbol(), self.params.get(p))?;
        }
        Ok(())
    }
}

impl fmt::Display for Params {
    /// All seven parameters with their symbols: `ω₁ = 1, ω₂ = 0.51, c₁ = 0.005, c₂ = 0.005,
    /// f₁ = 0.004, f₂ = 0, Ω = 1.04`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.except(&[]).fmt(f)
    }
}

/// Checks a state: every component finite and the spring length `1 + x` positive.
pub fn validate_state(y: &State) -> Result<(), ModelError> {
    if let Some(component) = (0..4).find(|&i| !y[i].is_finite()) {
        return Err(ModelError::State {
            component,
            value: y[component],
            allowed: "must be a finite number",
        });
    }
    if 1.0 + y[X] <= 0.0 {
        return Err(ModelError::State {
            component: X,
            value: y[X],
            allowed: "the spring length 1 + x must be > 0, so x > -1",
        });
    }
    Ok(())
}

/// The model as a run integrates it: the right-hand side and its Jacobian at each time, the
/// parameters in force then, and the times of the stroboscopic sections, where the forcing's
/// phase θ passes a whole number of cycles (θ = 2πk).
///
/// [`PitchRoll`] holds its parameters fixed (θ = Ω t, sections at t = k·2π/Ω);
/// [`RampedPitchRoll`] lets one of them drift.
pub trait ForcedSystem: VectorField<4> {
    /// The parameters in force at time `t`.
    fn params_at(&self, t: f64) -> Params;

    /// The derivative and the Jacobian `∂ẏ/∂y` at time `t`, as
    /// [`PitchRoll::derivative_and_jacobian`] gives them.
    fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>);

    /// The time of the `k`-th stroboscopic section, where θ = 2πk (`+∞` if θ never gets
    /// there).
    fn section_time(&self, k: u64) -> f64;

    /// The forcing's angular frequency at time `t`, as the spectra of the motion are scaled
    /// by it: Ω then (drifting with a ramp of Ω), the fastest component's for a forcing of
    /// many.
    fn forcing_frequency(&self, t: f64) -> f64 {
        self.params_at(t).omega
    }

    /// Whether the forcing has stroboscopic sections after `t = 0` (an irregular sea has
    /// none): what the section-based diagnostics need.
    fn has_sections(&self) -> bool {
        self.section_time(1).is_finite()
    }
}

/// A model at fixed parameters that can be set up at others: what a continuation varies, one
/// parameter at a time, and shoots orbits of. [`PitchRoll`] (the paper's pendulum) and
/// [`Ship`](ship::Ship) (a ship's righting curve and roll damping) are two; a system whose parameters
/// drift ([`RampedPitchRoll`]) is not one.
pub trait Model: ForcedSystem + Clone + Send + Sync {
    /// Its parameters.
    fn params(&self) -> &Params;

    /// The same model at `params`, or why they lie outside its domain.
    fn at(&self, params: Params) -> Result<Self, ModelError>;

    /// The time derivative of the state under the forces `forces` — of another forcing than
    /// its parameters' harmonic one (its f1, f2 and Ω are then unused); under
    /// [`Harmonic::of`](forcing::Harmonic::of) its parameters' forces, bit for bit its
    /// [`VectorField::eval`].
    fn derivative_forced(&self, y: &State, forces: Forces) -> State;

    /// The derivative and the Jacobian under the forces `forces`, as
    /// [`Model::derivative_forced`] and [`ForcedSystem::derivative_and_jacobian`] give them.
    fn derivative_and_jacobian_forced(&self, y: &State, forces: Forces) -> (State, Matrix4<f64>);
}

/// One parameter drifting linearly over a run: `from` at `t = 0`, `to` at the run's end.
/// Written `param:from:to` (`f1:0:0.03`), as `pitchroll run --ramp` takes it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ramp {
    /// The parameter that drifts.
    pub param: Param,
    /// Its value at `t = 0`.
    pub from: f64,
    /// Its value at the end of the run.
    pub to: f64,
}

impl fmt::Display for Ramp {
    /// `f1:0:0.03`, the form [`Ramp::from_str`] reads.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let number = crate::work::number;
        write!(
            f,
            "{}:{}:{}",
            self.param,
            number(self.from),
            number(self.to)
        )
    }
}

impl FromStr for Ramp {
    type Err = String;

    /// Reads `param:from:to`, e.g. `f1:0:0.03`, the parameter by its [`Param::name`].
    fn from_str(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let [param, from, to] = parts[..] else {
            return Err(format!(
                "expected param:from:to (e.g. f1:0:0.03), got {text:?}"
            ));
        };
        let number = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| format!("{s:?} is not a number (in {text:?})"))
        };
        Ok(Self {
            param: param.parse().map_err(|e: UnknownParam| e.to_string())?,
            from: number(from)?,
            to: number(to)?,
        })
    }
}

/// The pitch–roll system with one parameter drifting linearly in time (quasi-statically, when
/// the drift is slow against the motion): `p(t) = from + (to − from)·t/T` over a run of
/// length `T`, the other six fixed.
///
/// A drifting forcing frequency drifts the forcing's phase: the forcing is `f·cos θ(t)` with
/// `θ(t) = ∫₀ᵗ Ω dt = Ω₀·t + ½·(Ω₁ − Ω₀)/T·t²`, integrated exactly — not `cos(Ω(t)·t)`,
/// whose instantaneous frequency `Ω(t) + Ω̇·t` would drift twice as far as Ω. Its
/// stroboscopic sections are where θ = 2πk. Every other parameter leaves the phase at `Ω t`
/// and the sections at `t = k·2π/Ω`.
///
/// A ramp whose two ends are equal is the fixed system bit for bit: the same operations on
/// the same numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampedPitchRoll {
    /// The system at `t = 0`, the drifting parameter at `ramp.from`.
    start: PitchRoll,
    ramp: Ramp,
    /// The drift per unit of time, `(to − from)/T`.
    rate: f64,
}

impl RampedPitchRoll {
    /// `params` with `ramp.param` drifting from `ramp.from` at `t = 0` to `ramp.to` at
    /// `duration` (> 0). Both ends must have been checked: every value between them is then
    /// valid (each parameter's domain is an interval).
    pub(crate) fn new(params: Params, ramp: Ramp, duration: f64) -> Self {
        debug_assert!(duration > 0.0 && ramp.param.domain().contains(ramp.from));
        debug_assert!(ramp.param.domain().contains(ramp.to));
        Self {
            start: PitchRoll::checked(params.with(ramp.param, ramp.from)),
            ramp,
            rate: (ramp.to - ramp.from) / duration,
        }
    }

    /// The ramp.
    pub fn ramp(&self) -> &Ramp {
        &self.ramp
    }

    /// The drift of the parameter per unit of time, `(to − from)/T`.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The drifting parameter's value at time `t` (kept between the ramp's two ends).
    #[inline]
    pub fn value_at(&self, t: f64) -> f64 {
        let (low, high) = (
            self.ramp.from.min(self.ramp.to),
            self.ramp.from.max(self.ramp.to),
        );
        (self.ramp.from + self.rate * t).clamp(low, high)
    }

    /// The forcing's phase θ at time `t`: `Ω₀·t + ½·rate·t²` when Ω drifts, `Ω t` otherwise.
    #[inline]
    pub fn forcing_phase(&self, t: f64) -> f64 {
        match self.ramp.param {
            Param::Omega => self.ramp.from * t + 0.5 * self.rate * t * t,
            _ => self.start.params().omega * t,
        }
    }

    /// The system with the parameters in force at `t`.
    #[inline]
    fn system_at(&self, t: f64) -> PitchRoll {
        self.start.with_checked(self.ramp.param, self.value_at(t))
    }

    /// The time derivative `ẏ = (ẋ, ẍ, φ̇, φ̈)` of the state at time `t`, with the parameters
    /// and the forcing's phase of that time.
    #[inline]
    pub fn derivative(&self, t: f64, y: &State) -> State {
        self.system_at(t)
            .derivative_at_phase(self.forcing_phase(t), y)
    }
}

impl VectorField<4> for RampedPitchRoll {
    #[inline]
    fn eval(&self, t: f64, y: &State) -> State {
        self.derivative(t, y)
    }
}

impl ForcedSystem for RampedPitchRoll {
    fn params_at(&self, t: f64) -> Params {
        *self.system_at(t).params()
    }

    #[inline]
    fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        self.system_at(t)
            .derivative_and_jacobian_at_phase(self.forcing_phase(t), y)
    }

    /// With Ω drifting, the root of `Ω₀·t + ½·rate·t² = 2πk`: `t = 2·2πk / (Ω₀ + Ω(t))`, where
    /// `Ω(t)² = Ω₀² + 2·rate·2πk` (`+∞` when Ω, falling, would reach zero first); otherwise
    /// `k · 2π/Ω`.
    fn section_time(&self, k: u64) -> f64 {
        if self.ramp.param != Param::Omega || self.rate == 0.0 {
            return self.start.section_time(k);
        }
        let phase = TAU * k as f64;
        let omega0 = self.ramp.from;
        let squared = omega0 * omega0 + 2.0 * self.rate * phase;
        if squared < 0.0 {
            return f64::INFINITY;
        }
        2.0 * phase / (omega0 + squared.sqrt())
    }
}

/// Parameters away from the paper's special values (ω1 = 1, where ω1 = ω1²; c1 = c2; f2 = 0),
/// for the tests: a dropped or mis-squared ω1, swapped dampings or a lost roll forcing change
/// what is computed with them. Near the internal resonance (Ω ≈ ω1 ≈ 2·ω2), where the
/// roll-free response is unstable.
#[cfg(test)]
pub(crate) const OFF_PAPER: Params = Params {
    omega1: 1.2,
    omega2: 0.6,
    c1: 0.008,
    c2: 0.003,
    f1: 0.003,
    f2: 0.004,
    omega: 1.22,
};

/// Four systems off the paper's special values, each its own (ω1 above and below 1, the
/// dampings swapped, another Ω and ω2, the roll forcing on and off), for the tests of lanes
/// side by side.
#[cfg(test)]
pub(crate) const OFF_PAPER_LANES: [Params; 4] = [
    OFF_PAPER,
    Params {
        omega1: 0.8,
        c1: 0.002,
        c2: 0.011,
        f2: 0.02,
        ..OFF_PAPER
    },
    Params {
        omega2: 0.45,
        omega: 0.93,
        f1: 0.02,
        ..OFF_PAPER
    },
    Params {
        omega1: 1.5,
        omega2: 0.7,
        f2: 0.0,
        ..OFF_PAPER
    },
];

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
    fn the_ramped_field_is_the_model_at_the_parameters_and_phase_of_each_time() {
        let params = Params {
            f2: 0.01,
            ..Params::default()
        };
        let y = State::new(0.13, -0.07, 0.4, 0.21);
        for ramp in [
            Ramp {
                param: Param::Omega2,
                from: 0.4,
                to: 0.6,
            },
            Ramp {
                param: Param::Omega,
                from: 0.9,
                to: 1.2,
            },
        ] {
            let ramped = RampedPitchRoll::new(params, ramp, 100.0);
            for t in [0.0, 37.5, 100.0] {
                let value = ramp.from + (ramp.to - ramp.from) * t / 100.0;
                assert!((ramped.value_at(t) - value).abs() < 1e-15);
                let frozen = PitchRoll::new(params.with(ramp.param, value)).unwrap();
                let phase = ramped.forcing_phase(t);
                let expected = frozen.derivative_at_phase(phase, &y);
                assert!(
                    (ramped.derivative(t, &y) - expected).norm() < 1e-14,
                    "{ramp} at {t}"
                );
                // The phase's rate is the forcing frequency in force.
                let h = 1e-4;
                let rate = (ramped.forcing_phase(t + h) - ramped.forcing_phase(t - h)) / (2.0 * h);
                assert!(
                    (rate - ramped.params_at(t).omega).abs() < 1e-9,
                    "{ramp} at {t}"
                );
                // The Jacobian is that of the derivative at this time.
                let (derivative, jacobian) = ForcedSystem::derivative_and_jacobian(&ramped, t, &y);
                assert_eq!(derivative, ramped.derivative(t, &y));
                for j in 0..4 {
                    let mut up = y;
                    let mut down = y;
                    up[j] += 1e-6;
                    down[j] -= 1e-6;
                    let column = (ramped.derivative(t, &up) - ramped.derivative(t, &down)) / 2e-6;
                    assert!(
                        (jacobian.column(j) - column).norm() < 1e-8,
                        "{ramp}: column {j}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_ramp_reads_and_writes_as_param_from_to() {
        let ramp: Ramp = "f1:0:0.03".parse().unwrap();
        assert_eq!(
            ramp,
            Ramp {
                param: Param::F1,
                from: 0.0,
                to: 0.03
            }
        );
        assert_eq!(ramp.to_string(), "f1:0:0.03");
        for (bad, needle) in [
            ("f1:0", "expected param:from:to"),
            ("f1:0:0.03:5", "expected param:from:to"),
            ("f9:0:1", "unknown parameter \"f9\""),
            ("omega:one:2", "\"one\" is not a number"),
        ] {
            let e = bad.parse::<Ramp>().unwrap_err();
            assert!(e.contains(needle), "{bad}: {e}");
        }
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let bad = Params {
            omega2: -0.5,
            ..Params::default()
        };
        let err = bad.validate().unwrap_err();
        assert_eq!(
            err,
            ModelError::Parameter {
                param: Param::Omega2,
                value: -0.5
            }
        );
        let text = err.to_string();
        assert!(text.contains("omega2") && text.contains("-0.5"), "{text}");
        let nan = Params {
            c1: f64::NAN,
            ..Params::default()
        };
        assert!(nan.validate().unwrap_err().to_string().contains("c1"));
    }

    #[test]
    fn rejects_collapsed_spring() {
        let err = validate_state(&State::new(-1.0, 0.0, 0.0, 0.0)).unwrap_err();
        assert!(err.to_string().contains("1 + x"));
    }

    #[test]
    fn params_by_name_round_trip() {
        let p = Params::default();
        for param in Param::ALL {
            let q = p.with(param, 0.123);
            assert_eq!(q.get(param), 0.123);
            assert_eq!(param.name().parse::<Param>(), Ok(param));
        }
        let err = "bogus".parse::<Param>().unwrap_err().to_string();
        assert!(err.contains("bogus") && err.contains("omega2"), "{err}");
    }

    #[test]
    fn params_display_with_symbols_and_skips() {
        let p = Params::default();
        assert_eq!(
            p.to_string(),
            "ω₁ = 1, ω₂ = 0.51, c₁ = 0.005, c₂ = 0.005, f₁ = 0.004, f₂ = 0, Ω = 1.04"
        );
        assert_eq!(
            p.except(&[Param::Omega2, Param::F2]).to_string(),
            "ω₁ = 1, c₁ = 0.005, c₂ = 0.005, f₁ = 0.004, Ω = 1.04"
        );
    }

    /// States inside the domain: pitch stretched and compressed, roll small and large,
    /// rates of both signs.
    const STATES: [[f64; 4]; 4] = [
        [0.13, -0.07, 0.4, 0.21],
        [-0.35, 0.3, -1.2, -0.6],
        [0.6, 0.05, 2.5, 1.4],
        [0.0, 0.0, 0.0, 0.0],
    ];

    #[test]
    fn the_jacobian_matches_finite_differences_off_the_papers_values() {
        let sys = PitchRoll::new(OFF_PAPER).unwrap();
        for state in STATES {
            let y = State::from(state);
            for t in [0.0, 1.7, 4.1] {
                let (derivative, jacobian) = sys.derivative_and_jacobian(t, &y);
                assert_eq!(derivative, sys.derivative(t, &y));
                assert_eq!(jacobian, sys.jacobian(t, &y));
                for j in 0..4 {
                    let h = 1e-6;
                    let (mut up, mut down) = (y, y);
                    up[j] += h;
                    down[j] -= h;
                    let column = (sys.derivative(t, &up) - sys.derivative(t, &down)) / (2.0 * h);
                    for i in 0..4 {
                        assert!(
                            (jacobian[(i, j)] - column[i]).abs() < 1e-8 * (1.0 + column[i].abs()),
                            "at {y:?}, t = {t}: J[{i},{j}] = {} but finite differences give {}",
                            jacobian[(i, j)],
                            column[i]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_energy_changes_at_the_forcings_power_less_the_dampings() {
        // Along the flow, dE/dt = (f1·ẋ + f2·φ̇)·cos(Ω t) − c1·ẋ² − c2·φ̇² (the power balance
        // of (1a)–(1b)); here from E's change over ±h along the derivative.
        let sys = PitchRoll::new(OFF_PAPER).unwrap();
        let p = OFF_PAPER;
        for state in STATES {
            let y = State::from(state);
            for t in [0.0, 0.9, 2.3] {
                let v = sys.derivative(t, &y);
                let h = 1e-5;
                let rate = (sys.energy(&(y + v * h)) - sys.energy(&(y - v * h))) / (2.0 * h);
                let (xd, phid) = (y[X_DOT], y[PHI_DOT]);
                let power = (p.f1 * xd + p.f2 * phid) * (p.omega * t).cos()
                    - p.c1 * xd * xd
                    - p.c2 * phid * phid;
                assert!(
                    (rate - power).abs() < 1e-8,
                    "at {y:?}, t = {t}: dE/dt = {rate}, the power balance {power}"
                );
            }
        }
        // The energy itself: a spring stretched by x at rest stores ½ω1²x²; a pendulum at
        // rest at φ, ω2²(1 + x)(1 − cos φ).
        let stretched = sys.energy(&State::new(0.3, 0.0, 0.0, 0.0));
        assert!((stretched - 0.5 * 1.44 * 0.09).abs() < 1e-15);
        let swung = sys.energy(&State::new(0.0, 0.0, 0.5, 0.0));
        assert!((swung - 0.36 * (1.0 - 0.5f64.cos())).abs() < 1e-15);
    }

    #[test]
    fn the_linear_pitch_amplitude_is_that_of_the_forced_damped_oscillator() {
        // With φ ≡ 0 the pitch is ẍ + c1·ẋ + ω1²·x = f1·cos Ωt: x = a1·cos(Ωt − δ) solves it
        // when (ω1² − Ω²)·a1 = f1·cos δ and c1·Ω·a1 = f1·sin δ.
        let sys = PitchRoll::new(OFF_PAPER).unwrap();
        let p = OFF_PAPER;
        let a1 = sys.linear_pitch_amplitude();
        let delta = (p.c1 * p.omega).atan2(p.omega1 * p.omega1 - p.omega * p.omega);
        for t in [0.0, 0.7, 3.0] {
            let phase = p.omega * t - delta;
            let y = State::new(a1 * phase.cos(), -p.omega * a1 * phase.sin(), 0.0, 0.0);
            let xdd = -p.omega * p.omega * a1 * phase.cos();
            // The roll forcing f2 moves φ̈ only.
            assert!(
                (sys.derivative(t, &y)[X_DOT] - xdd).abs() < 1e-15,
                "t = {t}"
            );
        }
    }

    #[test]
    fn frequencies_must_be_positive_dampings_and_forcings_may_be_zero() {
        for param in Param::ALL {
            let positive = matches!(param, Param::Omega1 | Param::Omega2 | Param::Omega);
            let refused = |value: f64| Err(ModelError::Parameter { param, value });
            assert_eq!(
                param.check(0.0),
                if positive { refused(0.0) } else { Ok(()) },
                "{param}"
            );
            assert_eq!(param.check(1e-300), Ok(()), "{param}");
            assert_eq!(param.check(-1e-300), refused(-1e-300), "{param}");
            assert_eq!(
                param.check(f64::INFINITY),
                refused(f64::INFINITY),
                "{param}"
            );
            assert!(param.check(f64::NAN).is_err(), "{param}");
        }
    }
}
