//! Time steppers for ordinary differential equations `ẏ = f(t, y)`.
//!
//! A [`VectorField`] is what gets integrated; a [`Stepper`] advances it. Callers drive a
//! stepper through [`Stepper::step`] (a step of the stepper's own choosing) and
//! [`Stepper::step_by`] (a step of a given length, to land exactly on an event time such as a
//! stroboscopic sample). The paper's classical fixed-step fourth-order Runge–Kutta is [`Rk4`].
//!
//! The second, independent integrator is [`Dop853`]: Dormand and Prince's adaptive pair of
//! order 8 with error control and a dense output, which samples where a caller asks without
//! shortening its steps. A run says which of the two integrates it by its [`Method`];
//! [`Integrator`] is that method at work on one state, advanced from output time to output
//! time the same way for both.

mod dop853;

pub use dop853::{Dop853, StepCounts, StepSizeUnderflow, Tolerances};

use nalgebra::SVector;
use std::fmt;

/// The right-hand side `f(t, y)` of a first-order system of dimension `D`.
pub trait VectorField<const D: usize> {
    /// `ẏ` at time `t` and state `y`.
    fn eval(&self, t: f64, y: &SVector<f64, D>) -> SVector<f64, D>;
}

impl<const D: usize, F> VectorField<D> for F
where
    F: Fn(f64, &SVector<f64, D>) -> SVector<f64, D>,
{
    fn eval(&self, t: f64, y: &SVector<f64, D>) -> SVector<f64, D> {
        self(t, y)
    }
}

/// Advances a [`VectorField`] in time.
pub trait Stepper {
    /// The step length the next call of [`Stepper::step`] will take.
    fn step_size(&self) -> f64;

    /// Advances `y` from `t` by one step of [`Stepper::step_size`]; returns the length taken.
    fn step<const D: usize, F: VectorField<D>>(
        &mut self,
        field: &F,
        t: f64,
        y: &mut SVector<f64, D>,
    ) -> f64 {
        let h = self.step_size();
        self.step_by(field, t, y, h);
        h
    }

    /// Advances `y` from `t` to exactly `t + h`.
    fn step_by<const D: usize, F: VectorField<D>>(
        &mut self,
        field: &F,
        t: f64,
        y: &mut SVector<f64, D>,
        h: f64,
    );
}

/// The classical fourth-order Runge–Kutta method with a fixed step, as the paper uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// The step length.
    pub dt: f64,
}

impl Rk4 {
    /// A stepper with step length `dt`.
    pub fn new(dt: f64) -> Self {
        Self { dt }
    }
}

impl Stepper for Rk4 {
    fn step_size(&self) -> f64 {
        self.dt
    }

    #[inline]
    fn step_by<const D: usize, F: VectorField<D>>(
        &mut self,
        field: &F,
        t: f64,
        y: &mut SVector<f64, D>,
        h: f64,
    ) {
        let half = 0.5 * h;
        let k1 = field.eval(t, y);
        let k2 = field.eval(t + half, &(*y + k1 * half));
        let k3 = field.eval(t + half, &(*y + k2 * half));
        let k4 = field.eval(t + h, &(*y + k3 * h));
        *y += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
    }
}

/// How a run is integrated.
///
/// With [`Method::Rk4`] the run's `dt` is the step; with [`Method::Dop853`] the steps are the
/// method's own and `dt` is the output step: the run is sampled (its amplitudes measured, its
/// steps reported) every `dt` by the dense output, and its sections are the dense output at
/// θ = 2πk.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "name")]
pub enum Method {
    /// The paper's classical fourth-order Runge–Kutta with the fixed step `dt`.
    #[default]
    Rk4,
    /// DOP853 with these tolerances.
    Dop853(Tolerances),
}

/// The tolerances of `--method dop853` unless told otherwise.
pub const DEFAULT_TOLERANCES: Tolerances = Tolerances {
    rtol: 1e-10,
    atol: 1e-12,
};

/// The tightest relative tolerance accepted: below it the rounding of `f64` dominates the
/// local error the control measures.
pub const TIGHTEST_RTOL: f64 = 1e-14;

impl Method {
    /// DOP853 with the default tolerances ([`DEFAULT_TOLERANCES`]).
    pub fn dop853() -> Self {
        Method::Dop853(DEFAULT_TOLERANCES)
    }

    /// The method named `name` (`rk4` or `dop853`, as `--method` takes it), DOP853 with
    /// `rtol` and `atol` where given and [`DEFAULT_TOLERANCES`] where not. Tolerances given
    /// with RK4, and other names, are refused (the tolerances' ranges are checked with the
    /// run, by [`crate::RunSpec::validate`]).
    pub fn from_name(
        name: &str,
        rtol: Option<f64>,
        atol: Option<f64>,
    ) -> Result<Self, MethodError> {
        match name {
            "rk4" => match (rtol, atol) {
                (None, None) => Ok(Method::Rk4),
                _ => Err(MethodError::TolerancesWithRk4),
            },
            "dop853" => Ok(Method::Dop853(Tolerances {
                rtol: rtol.unwrap_or(DEFAULT_TOLERANCES.rtol),
                atol: atol.unwrap_or(DEFAULT_TOLERANCES.atol),
            })),
            other => Err(MethodError::Unknown(other.to_owned())),
        }
    }

    /// The other method, for a verification: DOP853 at the default tolerances for RK4, RK4
    /// for DOP853.
    pub fn other(&self) -> Self {
        match self {
            Method::Rk4 => Method::dop853(),
            Method::Dop853(_) => Method::Rk4,
        }
    }

    /// Its name as `--method` takes it.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Rk4 => "rk4",
            Method::Dop853(_) => "dop853",
        }
    }
}

/// A method that [`Method::from_name`] cannot make.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MethodError {
    /// Tolerances were given with RK4, which has none.
    #[error(
        "rtol and atol are DOP853's tolerances: give them with the method dop853 (RK4's \
         accuracy is set by the step dt)"
    )]
    TolerancesWithRk4,
    /// No method has this name.
    #[error("unknown method {0:?}: rk4 or dop853")]
    Unknown(String),
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Rk4 => f.write_str("RK4"),
            Method::Dop853(Tolerances { rtol, atol }) => {
                write!(f, "DOP853 (rtol {rtol:e}, atol {atol:e})")
            }
        }
    }
}

/// A [`Method`] at work on a state of dimension `D`, moved from one output time to the next:
/// RK4 steps from output time to output time; DOP853 steps on its own and gives the state at
/// each output time by its dense output. The state it holds is the one at the last output
/// time.
#[derive(Debug, Clone)]
pub(crate) enum Integrator<const D: usize> {
    /// RK4 and the state.
    Rk4 {
        /// The stepper.
        stepper: Rk4,
        /// The state.
        y: SVector<f64, D>,
    },
    /// DOP853, ahead of the last output time by up to a step, and the state at that time.
    Dop853 {
        /// The solver.
        solver: Box<Dop853<D>>,
        /// The state at the last output time.
        y: SVector<f64, D>,
    },
}

impl<const D: usize> Integrator<D> {
    /// `method` with step (or output step) `dt`, starting at `(t0, y0)`, never stepping past
    /// `t_bound` (where a drifting parameter's ramp ends).
    pub(crate) fn new<F: VectorField<D>>(
        method: Method,
        dt: f64,
        field: &F,
        t0: f64,
        y0: SVector<f64, D>,
        t_bound: f64,
    ) -> Self {
        match method {
            Method::Rk4 => Integrator::Rk4 {
                stepper: Rk4::new(dt),
                y: y0,
            },
            Method::Dop853(tolerances) => Integrator::Dop853 {
                solver: Box::new(Dop853::new(field, t0, y0, tolerances, t_bound)),
                y: y0,
            },
        }
    }

    /// The state at the last output time.
    #[inline]
    pub(crate) fn state(&self) -> &SVector<f64, D> {
        match self {
            Integrator::Rk4 { y, .. } | Integrator::Dop853 { y, .. } => y,
        }
    }

    /// Moves the output time from `t` to `t + h`.
    #[inline]
    pub(crate) fn advance<F: VectorField<D>>(&mut self, field: &F, t: f64, h: f64) {
        match self {
            Integrator::Rk4 { stepper, y } => stepper.step_by(field, t, y, h),
            Integrator::Dop853 { solver, y } => *y = solution_or_nan(solver, field, t + h),
        }
    }

    /// The state at `t + h`, between the output time `t` and the next, the output time left
    /// where it is. (DOP853 may step on to reach it: its steps do not depend on where it is
    /// sampled.)
    pub(crate) fn probe<F: VectorField<D>>(
        &mut self,
        field: &F,
        t: f64,
        h: f64,
    ) -> SVector<f64, D> {
        match self {
            Integrator::Rk4 { stepper, y } => {
                let mut probed = *y;
                stepper.step_by(field, t, &mut probed, h);
                probed
            }
            Integrator::Dop853 { solver, .. } => solution_or_nan(solver, field, t + h),
        }
    }

    /// Sets the state at the output time `t` from outside (the tangent vectors renormalised):
    /// DOP853 starts again from it.
    pub(crate) fn reset<F: VectorField<D>>(&mut self, field: &F, t: f64, state: SVector<f64, D>) {
        match self {
            Integrator::Rk4 { y, .. } => *y = state,
            Integrator::Dop853 { solver, y } => {
                *y = state;
                solver.restart(field, t, state);
            }
        }
    }
}

/// The solution at `t`, or not-a-number everywhere where DOP853's step size underflowed: the
/// run that samples it ends there as diverged.
fn solution_or_nan<const D: usize, F: VectorField<D>>(
    solver: &mut Dop853<D>,
    field: &F,
    t: f64,
) -> SVector<f64, D> {
    solver
        .solution_at(field, t)
        .unwrap_or_else(|_| SVector::repeat(f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// The harmonic oscillator `ẍ = −x`, solved exactly by `(cos t, −sin t)`.
    fn oscillator(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -y[0])
    }

    /// RK4's error at `t_end` after `n` steps of `field` from `(1, 0)` at 0, against `exact`.
    fn error_at(
        field: fn(f64, &Vector2<f64>) -> Vector2<f64>,
        exact: fn(f64) -> Vector2<f64>,
        t_end: f64,
        n: usize,
    ) -> f64 {
        let dt = t_end / n as f64;
        let mut stepper = Rk4::new(dt);
        let mut y = Vector2::new(1.0, 0.0);
        for i in 0..n {
            stepper.step(&field, i as f64 * dt, &mut y);
        }
        (y - exact(t_end)).norm()
    }

    #[test]
    fn rk4_is_fourth_order_on_the_harmonic_oscillator() {
        let exact = |t: f64| Vector2::new(t.cos(), -t.sin());
        let coarse = error_at(oscillator, exact, 10.0, 100);
        let fine = error_at(oscillator, exact, 10.0, 200);
        let ratio = coarse / fine;
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }

    /// The oscillator driven at twice its frequency, `ẍ + x = cos 2t`, from rest at x = 1:
    /// `x = (4/3)·cos t − (1/3)·cos 2t` exactly. Its field depends on time, as a forced model's
    /// does: RK4 must take each stage's time right to stay fourth order.
    fn driven(t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -y[0] + (2.0 * t).cos())
    }

    #[test]
    fn rk4_is_fourth_order_on_a_driven_oscillator() {
        let coarse = error_at(driven, driven_exact, 10.0, 100);
        let fine = error_at(driven, driven_exact, 10.0, 200);
        let ratio = coarse / fine;
        assert!(
            (ratio - 16.0).abs() < 1.0,
            "error ratio {ratio} ({coarse:e}, {fine:e})"
        );
        assert!(
            fine < 1.5e-6,
            "error {fine:e} at dt = 0.05 (7.4e-7 measured)"
        );
    }

    /// The driven oscillator's exact state at `t`.
    fn driven_exact(t: f64) -> Vector2<f64> {
        Vector2::new(
            4.0 / 3.0 * t.cos() - (2.0 * t).cos() / 3.0,
            -4.0 / 3.0 * t.sin() + 2.0 / 3.0 * (2.0 * t).sin(),
        )
    }

    #[test]
    fn methods_are_named_as_method_takes_them_and_tolerances_go_with_dop853_alone() {
        assert_eq!(Method::dop853(), Method::Dop853(DEFAULT_TOLERANCES));
        assert_eq!(Method::from_name("rk4", None, None), Ok(Method::Rk4));
        assert_eq!(
            Method::from_name("dop853", None, None),
            Ok(Method::dop853())
        );
        let given = Tolerances {
            rtol: 1e-9,
            atol: DEFAULT_TOLERANCES.atol,
        };
        assert_eq!(
            Method::from_name("dop853", Some(1e-9), None),
            Ok(Method::Dop853(given))
        );
        for (rtol, atol) in [(Some(1e-9), None), (None, Some(1e-9))] {
            assert_eq!(
                Method::from_name("rk4", rtol, atol),
                Err(MethodError::TolerancesWithRk4)
            );
        }
        assert_eq!(
            Method::from_name("euler", None, None),
            Err(MethodError::Unknown("euler".into()))
        );
        assert_eq!(
            (Method::Rk4.name(), Method::dop853().name()),
            ("rk4", "dop853")
        );
        assert_eq!(Method::Rk4.other(), Method::dop853());
        assert_eq!(Method::Dop853(given).other(), Method::Rk4);
    }

    #[test]
    fn both_methods_advance_probe_and_restart_on_the_exact_solution() {
        for method in [Method::Rk4, Method::dop853()] {
            let tolerance = if method == Method::Rk4 { 1e-6 } else { 1e-9 };
            let (dt, t_end) = (0.05, 4.0);
            let mut integrator =
                Integrator::new(method, dt, &driven, 0.0, driven_exact(0.0), t_end);
            for i in 0..40 {
                let t = i as f64 * dt;
                let before = *integrator.state();
                // A probe part way gives the state there and leaves the output time alone.
                let probed = integrator.probe(&driven, t, 0.3 * dt);
                assert!(
                    (probed - driven_exact(t + 0.3 * dt)).norm() < tolerance,
                    "{method}"
                );
                assert_eq!(*integrator.state(), before, "{method}");
                integrator.advance(&driven, t, dt);
                let error = (integrator.state() - driven_exact(t + dt)).norm();
                assert!(error < tolerance, "{method}: {error:e} at t = {}", t + dt);
            }
            // Restarted at t = 2 from another state, it goes on as a fresh start there does.
            let (t, restart) = (2.0, Vector2::new(0.5, -0.25));
            integrator.reset(&driven, t, restart);
            let mut fresh = Integrator::new(method, dt, &driven, t, restart, t_end);
            for i in 0..20 {
                let s = t + i as f64 * dt;
                integrator.advance(&driven, s, dt);
                fresh.advance(&driven, s, dt);
            }
            // RK4 to the bit; DOP853 within its tolerance (its restarted step size is not a
            // fresh start's: 1.3e-11 apart here).
            let apart = (integrator.state() - fresh.state()).norm();
            let agree = if method == Method::Rk4 { 0.0 } else { 1e-9 };
            assert!(apart <= agree, "{method}: {apart:e} from a fresh start");
        }
    }

    #[test]
    fn step_by_lands_on_the_requested_time() {
        let mut stepper = Rk4::new(0.1);
        let mut y = Vector2::new(1.0, 0.0);
        stepper.step_by(&oscillator, 0.0, &mut y, 0.05);
        assert!((y[0] - 0.05f64.cos()).abs() < 1e-10);
    }
}
