//! Periodic orbits of the forced model by shooting on the stroboscopic map.
//!
//! The forcing has the period `T = 2π/Ω`. The stroboscopic (Poincaré) map `P` takes a state at
//! a time `t ≡ 0 (mod T)` to the state one forcing period later; an orbit of period `k` forcing
//! periods is a fixed point of `P^k`. [`Shooting::converge`] finds it by Newton's method on
//! `P^k(u) − u = 0`, the Jacobian `∂P^k/∂u` being the **monodromy matrix** `M`, integrated with
//! the orbit as the flow of the variational equations `Φ̇ = J(t, y)·Φ`, `Φ(0) = I`. The
//! eigenvalues of `M` are the orbit's **Floquet multipliers**: it is stable when they all lie
//! inside the unit circle.
//!
//! Both are integrated by the classical RK4 of the runs, with `n = ⌈T/dt⌉` equal steps per
//! forcing period (`h = T/n ≤ dt`, so that the section falls on a step): an orbit is a fixed
//! point of the map of the discretised flow the brute-force runs integrate.

use crate::analysis::harmonics::HarmonicSums;
use crate::analysis::lyapunov::TangentField;
use crate::analysis::Harmonics;
use crate::analysis::{Diagnosis, Regime};
use crate::integrator::{Rk4, Stepper};
use crate::model::{validate_state, ForcedSystem, ModelError, State, PHI, X};
use crate::simulation::Ending;
use nalgebra::{Complex, Matrix4, SVector};

/// How orbits are integrated and converged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shooting {
    /// RK4 steps per forcing period.
    pub steps_per_period: usize,
    /// Newton ends once the max-norm of `P^k(u) − u` is below this.
    pub tolerance: f64,
    /// Newton gives up after this many iterations.
    pub max_iterations: usize,
}

/// A shooting that did not end on an orbit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShootingError {
    /// Newton's iterations did not bring the residual below the tolerance.
    #[error("Newton did not converge in {iterations} iterations (residual {residual:e})")]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// The max-norm of `P^k(u) − u` at the last iterate.
        residual: f64,
    },
    /// The orbit left the model's domain (`1 + x ≤ 0`, or a non-finite state).
    #[error("the orbit left the model's domain: {0}")]
    Domain(#[from] ModelError),
    /// `M − I` is singular: the orbit is at a fold (continue through it instead).
    #[error("the monodromy matrix has a multiplier at 1: a fold")]
    Singular,
}

/// The image of a state under `P^k`, with what the orbit integration measured along the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapImage {
    /// `P^k(u)`.
    pub state: State,
    /// `∂P^k/∂u` (when asked for).
    pub jacobian: Option<Matrix4<f64>>,
    /// The largest `|x|` and `|φ|` at the steps of the `k` periods (from `u` included).
    pub a1: f64,
    /// See `a1`.
    pub a2: f64,
    /// The smallest spring length `1 + x` at the steps: the orbit is in the model's domain
    /// only where it is positive.
    pub shortest_spring: f64,
    /// The harmonic amplitudes over the `k` periods, as those of a motion of period `k`
    /// ([`Harmonics`]: with `k` odd, it has no component at Ω/2).
    pub harmonics: Harmonics,
}

/// A periodic orbit: a fixed point of `P^k`, its monodromy matrix and Floquet multipliers,
/// and its amplitudes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodicOrbit {
    /// Its period, in forcing periods.
    pub period: u32,
    /// Its state at `t ≡ 0 (mod 2π/Ω)`.
    pub point: State,
    /// `∂P^k/∂u` at the orbit.
    pub monodromy: Matrix4<f64>,
    /// The eigenvalues of `monodromy`, largest modulus first.
    pub multipliers: [Complex<f64>; 4],
    /// Pitch amplitude: the largest `|x|` over the orbit at every step, as the paper measures
    /// a converged run over its last tenth.
    pub a1: f64,
    /// Roll amplitude: the largest `|φ|` over the orbit, likewise.
    pub a2: f64,
    /// The max-norm of `P^k(u) − u` at `point`.
    pub residual: f64,
    /// The shortest spring length `1 + x` over the orbit: how close it comes to the model's
    /// singularity at `x = −1`.
    pub shortest_spring: f64,
    /// Its harmonic amplitudes: `x` at Ω, `φ` at Ω/2, `x`'s mean.
    pub harmonics: Harmonics,
}

impl PeriodicOrbit {
    /// The orbit of period `k` through `u`, from the integration of `P^k(u)` with its
    /// monodromy matrix.
    pub fn from_image(k: u32, u: State, image: &MapImage) -> Self {
        let m = image
            .jacobian
            .expect("the map's Jacobian is needed for an orbit");
        Self {
            period: k,
            point: u,
            monodromy: m,
            multipliers: floquet_multipliers(&m),
            a1: image.a1,
            a2: image.a2,
            residual: (image.state - u).amax(),
            shortest_spring: image.shortest_spring,
            harmonics: image.harmonics,
        }
    }

    /// The largest modulus of its multipliers.
    pub fn max_abs_multiplier(&self) -> f64 {
        self.multipliers[0].norm()
    }

    /// Whether it is stable: every multiplier strictly inside the unit circle.
    pub fn stable(&self) -> bool {
        self.max_abs_multiplier() < 1.0
    }

    /// Its Floquet exponent at excitation frequency `omega`: `ln|μ_max|` over its period
    /// `k·2π/Ω`, per unit of model time — the rate of its slowest perturbation, which the
    /// largest Lyapunov exponent of a motion settled on it converges to.
    pub fn floquet_exponent(&self, omega: f64) -> f64 {
        self.max_abs_multiplier().ln() / (f64::from(self.period) * std::f64::consts::TAU / omega)
    }
}

/// Beside a diagnosis's Lyapunov exponent, the Floquet exponent of the orbit the run of
/// `system` settled on ([`settled_orbit`], [`PeriodicOrbit::floquet_exponent`]): what the
/// exponent converges to. `None` for a diagnosis without an exponent, or a run that settled on
/// no orbit.
pub fn settled_exponent<S: ForcedSystem>(
    system: &S,
    dt: f64,
    diagnosis: &Diagnosis,
) -> Option<f64> {
    diagnosis.lyapunov?;
    settled_orbit(system, dt, diagnosis)
        .map(|orbit| orbit.floquet_exponent(system.params_at(0.0).omega))
}

/// The periodic orbit the run of `system` (at fixed parameters) settled on, converged by
/// Newton from the run's last section with the period its regime found (a fraction of the
/// run's cost: one orbit, a few iterations), at the run's `dt`. `None` unless the run
/// completed and was found periodic, or when Newton does not converge there.
pub fn settled_orbit<S: ForcedSystem>(
    system: &S,
    dt: f64,
    diagnosis: &Diagnosis,
) -> Option<PeriodicOrbit> {
    let periodic = diagnosis.classification.regime == Regime::Periodic
        && diagnosis.outcome.ending == Ending::Completed;
    let k = diagnosis.classification.period.filter(|_| periodic)?;
    let last = diagnosis.sections.last()?;
    Shooting::for_step(system, dt)
        .converge(system, &last.state, k)
        .ok()
}

/// The eigenvalues of `m`, largest modulus first (ties by argument, so the order is fixed).
pub fn floquet_multipliers(m: &Matrix4<f64>) -> [Complex<f64>; 4] {
    let values = m.complex_eigenvalues();
    let mut out = [values[0], values[1], values[2], values[3]];
    out.sort_by(|a, b| {
        b.norm()
            .total_cmp(&a.norm())
            .then(b.arg().total_cmp(&a.arg()))
    });
    out
}

impl MapImage {
    /// An error unless the orbit stayed in the model's domain: finite, the spring length
    /// positive at every step.
    pub fn check_domain(&self) -> Result<(), ModelError> {
        validate_state(&self.state)?;
        if self.shortest_spring > 0.0 {
            Ok(())
        } else {
            Err(ModelError::State {
                component: X,
                value: self.shortest_spring - 1.0,
                allowed: "an orbit whose spring length 1 + x stays positive",
            })
        }
    }
}

impl Shooting {
    /// Steps per period `⌈T/dt⌉` for the runs' step `dt`, converged to 10⁻¹⁰ in at most 30
    /// iterations, for a system at fixed parameters (its period is its first section's time).
    pub fn for_step<S: ForcedSystem>(system: &S, dt: f64) -> Self {
        let period = system.section_time(1);
        Self {
            steps_per_period: ((period / dt).ceil() as usize).max(1),
            tolerance: 1e-10,
            max_iterations: 30,
        }
    }

    /// `P^k(u)`, with `∂P^k/∂u` when `jacobian` is set, integrated from `t = 0`.
    pub fn map<S: ForcedSystem>(&self, system: &S, u: &State, k: u32, jacobian: bool) -> MapImage {
        let period = system.section_time(1);
        let n = self.steps_per_period;
        let h = period / n as f64;
        let mut stepper = Rk4::new(h);
        let (mut a1, mut a2) = (u[X].abs(), u[PHI].abs());
        let mut shortest = 1.0 + u[X];
        let steps = n * k as usize;
        let mut sums = HarmonicSums::new(system.params_at(0.0).omega, 0, u64::from(k));
        sums.add(0.0, u);
        if jacobian {
            let mut y = SVector::<f64, 20>::zeros();
            y.fixed_rows_mut::<4>(0).copy_from(u);
            for j in 0..4 {
                y[4 + 4 * j + j] = 1.0;
            }
            let field = TangentField::new(system);
            for i in 0..steps {
                // The step's time from its index: no drift over many periods.
                let t = (i % n) as f64 * h;
                stepper.step_by(&field, t, &mut y, h);
                a1 = a1.max(y[X].abs());
                a2 = a2.max(y[PHI].abs());
                shortest = shortest.min(1.0 + y[X]);
                sums.add((i + 1) as f64 * h, &y.fixed_rows::<4>(0).into_owned());
            }
            let m = Matrix4::from_fn(|r, c| y[4 + 4 * c + r]);
            MapImage {
                state: y.fixed_rows::<4>(0).into_owned(),
                jacobian: Some(m),
                a1,
                a2,
                shortest_spring: shortest,
                harmonics: sums.periodic(),
            }
        } else {
            let mut y = *u;
            for i in 0..steps {
                let t = (i % n) as f64 * h;
                stepper.step_by(system, t, &mut y, h);
                a1 = a1.max(y[X].abs());
                a2 = a2.max(y[PHI].abs());
                shortest = shortest.min(1.0 + y[X]);
                sums.add((i + 1) as f64 * h, &y);
            }
            MapImage {
                state: y,
                jacobian: None,
                a1,
                a2,
                shortest_spring: shortest,
                harmonics: sums.periodic(),
            }
        }
    }

    /// The smallest period `d` (a divisor of `k`) with which the orbit of period `k` through
    /// `u` repeats, to within 10⁻⁸ (a fixed point of `P` is one of `P^k` too).
    pub fn minimal_period<S: ForcedSystem>(&self, system: &S, u: &State, k: u32) -> u32 {
        (1..k)
            .filter(|d| k.is_multiple_of(*d))
            .find(|&d| (self.map(system, u, d, false).state - u).amax() < 1e-8)
            .unwrap_or(k)
    }

    /// The orbit of period `k` near `guess`, by Newton's method on `P^k(u) − u = 0`.
    pub fn converge<S: ForcedSystem>(
        &self,
        system: &S,
        guess: &State,
        k: u32,
    ) -> Result<PeriodicOrbit, ShootingError> {
        let mut u = *guess;
        let mut residual = f64::INFINITY;
        for _ in 0..=self.max_iterations {
            validate_state(&u)?;
            let image = self.map(system, &u, k, true);
            image.check_domain()?;
            let m = image.jacobian.expect("asked for");
            let r = image.state - u;
            residual = r.amax();
            if residual <= self.tolerance {
                return Ok(PeriodicOrbit::from_image(k, u, &image));
            }
            let step = (m - Matrix4::identity())
                .lu()
                .solve(&(-r))
                .ok_or(ShootingError::Singular)?;
            u += step;
        }
        Err(ShootingError::NotConverged {
            iterations: self.max_iterations,
            residual,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Params, PitchRoll};

    fn fig1a(omega2: f64) -> PitchRoll {
        PitchRoll::new(Params {
            omega2,
            ..Params::default()
        })
        .unwrap()
    }

    /// The no-roll orbit in closed form: with φ ≡ 0 the pitch equation is the linear
    /// `ẍ + c1·ẋ + ω1²·x = f1·cos Ωt`, whose periodic solution is `x = A·cos(Ωt − θ)`.
    fn no_roll_orbit(p: &Params) -> State {
        let (w1, om) = (p.omega1, p.omega);
        let detuning = w1 * w1 - om * om;
        let denominator = detuning * detuning + (p.c1 * om).powi(2);
        // x = a·cos Ωt + b·sin Ωt.
        let a = p.f1 * detuning / denominator;
        let b = p.f1 * p.c1 * om / denominator;
        State::new(a, b * om, 0.0, 0.0)
    }

    #[test]
    fn newton_finds_the_closed_form_no_roll_orbit_from_rest() {
        let system = fig1a(0.40);
        let shooting = Shooting::for_step(&system, 0.01);
        let orbit = shooting.converge(&system, &State::zeros(), 1).unwrap();
        let exact = no_roll_orbit(system.params());
        // The RK4 orbit differs from the exact one by the method's error, h⁴-small.
        assert!(
            (orbit.point - exact).amax() < 1e-9,
            "{:?} against {:?}",
            orbit.point,
            exact
        );
        assert!(orbit.residual <= 1e-10);
        assert!((orbit.a1 - system.linear_pitch_amplitude()).abs() < 1e-6);
        assert_eq!(orbit.a2, 0.0);
    }

    #[test]
    fn the_pendulum_as_a_ship_shoots_the_papers_roll_orbit_and_a_ships_curve_moves_it() {
        // IC A's period-2 roll orbit at ω2 = 0.46, settled by a run and converged by Newton:
        // the same orbit, bit for bit, through the ship with g = sin; a softening curve
        // g = φ − 0.2φ³ (a smaller restoring moment at large heel) gives another orbit with a
        // larger roll, and its own settled run's Floquet exponent.
        use crate::model::ship::{Ship, ShipSpec};
        let paper = fig1a(0.46);
        let spec =
            crate::simulation::RunSpec::paper(*paper.params(), State::from(crate::model::IC_A));
        let options = crate::analysis::DiagnosticsOptions {
            lyapunov: true,
            ..Default::default()
        };
        let diagnosis = spec.validate().unwrap().diagnose(&options, &mut (), None);
        let pendulum = Ship::new(*paper.params(), ShipSpec::pendulum().interned());
        let theirs = settled_orbit(&paper, 0.01, &diagnosis).unwrap();
        let ours = settled_orbit(&pendulum, 0.01, &diagnosis).unwrap();
        assert_eq!(ours.point, theirs.point);
        assert_eq!(ours.monodromy, theirs.monodromy);
        assert_eq!(
            settled_exponent(&pendulum, 0.01, &diagnosis),
            settled_exponent(&paper, 0.01, &diagnosis)
        );
        let softening = ShipSpec {
            name: "softening".into(),
            source: "test".into(),
            righting: crate::model::righting::RightingArm::polynomial(vec![1.0, -0.2]).unwrap(),
            quadratic_damping: 0.0,
            cubic_damping: 0.0,
        }
        .interned();
        let ship_run = spec.validate().unwrap().with_ship(softening);
        let ship_diagnosis = ship_run.diagnose(&options, &mut (), None);
        let orbit = settled_orbit(ship_run.system(), 0.01, &ship_diagnosis).unwrap();
        assert_eq!(orbit.period, 2);
        assert!(orbit.a2 > theirs.a2, "{} against {}", orbit.a2, theirs.a2);
        let exponent = settled_exponent(ship_run.system(), 0.01, &ship_diagnosis).unwrap();
        let lyapunov = ship_diagnosis.lyapunov.unwrap();
        assert!(
            (exponent - lyapunov).abs() < 2e-3,
            "Floquet {exponent} against the run's Lyapunov exponent {lyapunov}"
        );
    }

    #[test]
    fn an_orbit_found_as_period_k_has_its_minimal_period() {
        // The no-roll orbit is a fixed point of P, so of P² and P³ too.
        let system = fig1a(0.40);
        let shooting = Shooting::for_step(&system, 0.01);
        for k in [2, 3, 4] {
            let orbit = shooting.converge(&system, &State::zeros(), k).unwrap();
            assert_eq!(shooting.minimal_period(&system, &orbit.point, k), 1);
        }
        // The roll orbit IC A reaches at ω2 = 0.46 has period 2, also looked for as period 4.
        let system = fig1a(0.46);
        let shooting = Shooting::for_step(&system, 0.01);
        let run =
            crate::simulation::RunSpec::paper(*system.params(), State::from(crate::model::IC_A))
                .validate()
                .unwrap()
                .diagnose(
                    &crate::analysis::DiagnosticsOptions::default(),
                    &mut (),
                    None,
                );
        let last = run.sections.last().unwrap().state;
        let orbit = shooting.converge(&system, &last, 4).unwrap();
        assert!(orbit.a2 > 0.2, "{}", orbit.a2);
        assert_eq!(shooting.minimal_period(&system, &orbit.point, 4), 2);
    }

    #[test]
    fn the_pitch_multipliers_are_those_of_the_damped_linear_oscillator() {
        // With φ ≡ 0 the monodromy is block-triangular: its pitch block is that of
        // ẍ + c1·ẋ + ω1²·x = 0 over T, whose eigenvalues are exp((−c1/2 ± i·ω_d)·T).
        let system = fig1a(0.40);
        let shooting = Shooting::for_step(&system, 0.01);
        let orbit = shooting.converge(&system, &State::zeros(), 1).unwrap();
        let p = system.params();
        let period = p.forcing_period();
        let omega_d = (p.omega1 * p.omega1 - p.c1 * p.c1 / 4.0).sqrt();
        let expected = Complex::from_polar((-p.c1 / 2.0 * period).exp(), omega_d * period);
        let pitch = orbit
            .monodromy
            .fixed_view::<2, 2>(0, 0)
            .complex_eigenvalues();
        for mu in pitch.iter() {
            let closest = (mu - expected).norm().min((mu - expected.conj()).norm());
            assert!(closest < 1e-9, "{mu} against {expected}");
        }
        // Liouville: det M = exp(−∫ div) and, with φ ≡ 0, the roll block's determinant is
        // exp(−∫ (c2/r² + 2ẋ/r) dt) — their product is checked by the determinant of M being
        // that of the pitch block times the roll block's.
        let det = orbit.monodromy.determinant();
        let pitch_det = orbit.monodromy.fixed_view::<2, 2>(0, 0).determinant();
        let roll_det = orbit.monodromy.fixed_view::<2, 2>(2, 2).determinant();
        assert!((det - pitch_det * roll_det).abs() < 1e-12);
        assert!((pitch_det - (-p.c1 * period).exp()).abs() < 1e-10);
    }

    /// The monodromy of the roll equation linearised about φ = 0 along the closed-form pitch
    /// motion, `φ̈ = −(c2/r² + 2ẋ/r)·φ̇ − (ω2²/r)·φ` with `r = 1 + x(t)`, integrated on its own
    /// with eight times finer steps.
    fn linearised_roll_monodromy(p: &Params) -> nalgebra::Matrix2<f64> {
        let u = no_roll_orbit(p);
        let (a, b) = (u[X], u[1] / p.omega);
        let field = |t: f64, y: &nalgebra::Vector2<f64>| {
            let (s, c) = (p.omega * t).sin_cos();
            let x = a * c + b * s;
            let xd = p.omega * (b * c - a * s);
            let r = 1.0 + x;
            let damping = p.c2 / (r * r) + 2.0 * xd / r;
            nalgebra::Vector2::new(y[1], -damping * y[1] - p.omega2 * p.omega2 / r * y[0])
        };
        let n = 8 * ((p.forcing_period() / 0.01).ceil() as usize);
        let h = p.forcing_period() / n as f64;
        let mut stepper = Rk4::new(h);
        let mut columns = [
            nalgebra::Vector2::new(1.0, 0.0),
            nalgebra::Vector2::new(0.0, 1.0),
        ];
        for y in &mut columns {
            for i in 0..n {
                stepper.step_by(&field, i as f64 * h, y, h);
            }
        }
        nalgebra::Matrix2::from_columns(&columns)
    }

    #[test]
    fn the_roll_multipliers_are_those_of_the_linearised_roll_equation() {
        // Inside the instability tongue (ω2 = 0.52 ≈ Ω/2, roll grows: a multiplier beyond
        // −1) and outside it (ω2 = 0.40).
        for omega2 in [0.40, 0.52] {
            let system = fig1a(omega2);
            let shooting = Shooting::for_step(&system, 0.01);
            let orbit = shooting.converge(&system, &State::zeros(), 1).unwrap();
            let roll = orbit.monodromy.fixed_view::<2, 2>(2, 2).into_owned();
            assert!(orbit.monodromy.fixed_view::<2, 2>(2, 0).amax() == 0.0);
            let independent = linearised_roll_monodromy(system.params());
            let (ours, theirs) = (
                roll.complex_eigenvalues(),
                independent.complex_eigenvalues(),
            );
            for mu in ours.iter() {
                let closest = theirs
                    .iter()
                    .map(|nu| (mu - nu).norm())
                    .fold(f64::MAX, f64::min);
                assert!(closest < 1e-7, "ω2 = {omega2}: {mu} against {theirs:?}");
            }
            let unstable = ours.iter().any(|mu| mu.norm() > 1.0);
            assert_eq!(unstable, omega2 == 0.52, "ω2 = {omega2}: {ours:?}");
            assert_eq!(orbit.stable(), omega2 == 0.40);
        }
    }

    #[test]
    fn off_the_papers_values_newton_finds_the_closed_form_no_roll_orbit_and_its_multipliers() {
        // ω1 ≠ 1 and c1 ≠ c2 (f2 = 0 keeps the no-roll plane invariant): the orbit, its
        // amplitude and its pitch multipliers exp((−c1/2 ± i·ω_d)·T), ω_d² = ω1² − c1²/4.
        let p = Params {
            f2: 0.0,
            ..crate::model::OFF_PAPER
        };
        let system = PitchRoll::new(p).unwrap();
        let shooting = Shooting::for_step(&system, 0.01);
        let orbit = shooting.converge(&system, &State::zeros(), 1).unwrap();
        let exact = no_roll_orbit(&p);
        assert!(
            (orbit.point - exact).amax() < 1e-9,
            "{:?} against {:?}",
            orbit.point,
            exact
        );
        assert!((orbit.a1 - system.linear_pitch_amplitude()).abs() < 1e-6);
        assert!((orbit.harmonics.pitch - system.linear_pitch_amplitude()).abs() < 1e-6);
        let period = p.forcing_period();
        let omega_d = (p.omega1 * p.omega1 - p.c1 * p.c1 / 4.0).sqrt();
        let expected = Complex::from_polar((-p.c1 / 2.0 * period).exp(), omega_d * period);
        for mu in orbit
            .monodromy
            .fixed_view::<2, 2>(0, 0)
            .complex_eigenvalues()
            .iter()
        {
            // RK4's phase error over the period, ω_d⁵·h⁴·T/120: 10⁻⁹ here.
            let closest = (mu - expected).norm().min((mu - expected.conj()).norm());
            assert!(closest < 5e-9, "{mu} against {expected}");
        }
        // The roll block: its determinant by Liouville, exp(−∫ (c2/r² + 2ẋ/r) dt), here
        // against the independent integration of the linearised roll equation.
        let roll = orbit.monodromy.fixed_view::<2, 2>(2, 2).determinant();
        let independent = linearised_roll_monodromy(&p).determinant();
        assert!(
            (roll - independent).abs() < 1e-7 * independent.abs(),
            "{roll} against {independent}"
        );
    }

    #[test]
    fn the_monodromy_is_the_maps_derivative_and_the_orbit_a_run_repeats() {
        // Off the paper's values, f2 ≠ 0 among them (the orbit rolls at Ω): the monodromy
        // matrix against central differences of the map, its multipliers against those of
        // the differences, and the orbit against plain RK4 steps over its period.
        let p = crate::model::OFF_PAPER;
        let system = PitchRoll::new(p).unwrap();
        let shooting = Shooting::for_step(&system, 0.01);
        let orbit = shooting.converge(&system, &State::zeros(), 1).unwrap();
        assert!(orbit.a2 > 1e-4, "f2 rolls the orbit: a2 = {}", orbit.a2);
        let h = 1e-6;
        let mut differences = Matrix4::zeros();
        for j in 0..4 {
            let mut up = orbit.point;
            let mut down = orbit.point;
            up[j] += h;
            down[j] -= h;
            let column = (shooting.map(&system, &up, 1, false).state
                - shooting.map(&system, &down, 1, false).state)
                / (2.0 * h);
            differences.set_column(j, &column);
        }
        assert!(
            (orbit.monodromy - differences).amax() < 1e-7,
            "{} against {differences}",
            orbit.monodromy
        );
        for (mu, nu) in orbit
            .multipliers
            .iter()
            .zip(floquet_multipliers(&differences).iter())
        {
            assert!((mu - nu).norm() < 1e-6, "{mu} against {nu}");
        }
        let n = shooting.steps_per_period;
        let step = p.forcing_period() / n as f64;
        let mut stepper = Rk4::new(step);
        let mut y = orbit.point;
        for i in 0..n {
            stepper.step_by(&system, i as f64 * step, &mut y, step);
        }
        assert!(
            (y - orbit.point).amax() < 1e-10,
            "{y:?} against {:?}",
            orbit.point
        );
        assert!(orbit.residual <= 1e-10);
    }
}
