//! The integrator and the model against analytic facts: RK4's fourth order on the pitch–roll
//! equations themselves, energy conservation without damping and forcing, energy decay with
//! damping alone, and the linear (semi-trivial) response amplitude.

use pitchroll::{Observer, RunSpec, SectionCollector, SteadyAmplitudes};
use pitchroll::{Params, PitchRoll, Ramp, State, IC_A, PHI, X};
use pitchroll::{Rk4, Stepper};

fn integrate(system: &PitchRoll, y0: State, t_end: f64, dt: f64) -> State {
    let n = (t_end / dt).round() as u64;
    let mut stepper = Rk4::new(dt);
    let mut y = y0;
    for i in 0..n {
        stepper.step(system, i as f64 * dt, &mut y);
    }
    y
}

#[test]
fn rk4_converges_at_fourth_order_on_the_model() {
    // A strongly coupled, forced case: both modes large, so the nonlinearity matters.
    let system = PitchRoll::new(Params {
        f1: 0.02,
        ..Params::default()
    })
    .unwrap();
    let y0 = State::from([0.2, 0.04, 0.6, 0.1]);
    let t_end = 20.0;
    let reference = integrate(&system, y0, t_end, 0.2 / 64.0);
    let error = |dt: f64| (integrate(&system, y0, t_end, dt) - reference).norm();
    let (e1, e2, e3) = (error(0.2), error(0.1), error(0.05));
    for (coarse, fine) in [(e1, e2), (e2, e3)] {
        let ratio = coarse / fine;
        assert!(
            (13.0..19.0).contains(&ratio),
            "halving dt divided the error by {ratio} (errors {e1:e}, {e2:e}, {e3:e}); fourth order gives ≈ 16"
        );
    }
}

#[test]
fn rk4_converges_at_fourth_order_on_a_ramped_model() {
    // Fast ramps, so that the field changes within a step: RK4 is fourth order only if each
    // stage sees the parameters (and the forcing's phase) of its own time.
    let base = RunSpec {
        t_end: 20.0,
        ..RunSpec::paper(
            Params {
                f1: 0.02,
                ..Params::default()
            },
            State::from(IC_A),
        )
    };
    for ramp in ["omega:0.6:1.6", "omega2:0.3:0.7", "f1:0:0.2"] {
        let run = base.ramped(ramp.parse::<Ramp>().unwrap()).unwrap();
        let system = run.system();
        let y0 = State::from([0.2, 0.04, 0.6, 0.1]);
        let integrate = |dt: f64| {
            let n = (20.0 / dt).round() as u64;
            let mut stepper = Rk4::new(dt);
            let mut y = y0;
            for i in 0..n {
                stepper.step(system, i as f64 * dt, &mut y);
            }
            y
        };
        let reference = integrate(0.2 / 64.0);
        let error = |dt: f64| (integrate(dt) - reference).norm();
        let (e1, e2, e3) = (error(0.2), error(0.1), error(0.05));
        for (coarse, fine) in [(e1, e2), (e2, e3)] {
            let ratio = coarse / fine;
            assert!(
                (13.0..19.0).contains(&ratio),
                "{ramp}: halving dt divided the error by {ratio} (errors {e1:e}, {e2:e}, {e3:e}); fourth order gives ≈ 16"
            );
        }
    }
}

#[test]
fn energy_is_conserved_without_damping_and_forcing() {
    let system = PitchRoll::new(Params {
        c1: 0.0,
        c2: 0.0,
        f1: 0.0,
        f2: 0.0,
        ..Params::default()
    })
    .unwrap();
    let y0 = State::from(IC_A);
    let e0 = system.energy(&y0);
    let dt = 0.01;
    let mut stepper = Rk4::new(dt);
    let mut y = y0;
    let mut worst: f64 = 0.0;
    for i in 0..300_000u64 {
        stepper.step(&system, i as f64 * dt, &mut y);
        worst = worst.max((system.energy(&y) - e0).abs() / e0);
    }
    // RK4's drift at dt = 0.01 over 3000 time units: far below any physical effect.
    assert!(
        worst < 1e-8,
        "relative energy drift {worst:e} over T = 3000"
    );
}

#[test]
fn damping_alone_dissipates_energy_at_the_rate_of_its_power() {
    // dE/dt = −c1·ẋ² − c2·φ̇² exactly, for the unforced model.
    let system = PitchRoll::new(Params {
        f1: 0.0,
        c1: 0.01,
        c2: 0.02,
        ..Params::default()
    })
    .unwrap();
    let dt = 0.001;
    let mut stepper = Rk4::new(dt);
    let mut y = State::from(IC_A);
    let mut dissipated = 0.0;
    let e0 = system.energy(&y);
    for i in 0..20_000u64 {
        let power = |y: &State| system.params().c1 * y[1] * y[1] + system.params().c2 * y[3] * y[3];
        let before = power(&y);
        stepper.step(&system, i as f64 * dt, &mut y);
        dissipated += 0.5 * (before + power(&y)) * dt; // trapezoid rule, O(dt²)
    }
    let lost = e0 - system.energy(&y);
    assert!(lost > 0.0);
    assert!(
        (lost - dissipated).abs() < 1e-6 * e0,
        "energy lost {lost:e}, damping work {dissipated:e}"
    );
}

#[test]
fn semi_trivial_response_matches_the_linear_amplitude() {
    // Without roll the pitch equation is linear: x = a1·cos(Ωt − δ) with
    // a1 = f1 / sqrt((ω1² − Ω²)² + (c1 Ω)²) and tan δ = c1·Ω / (ω1² − Ω²). Starting on that
    // solution leaves no transient, so the steady window sees a1 up to RK4's error and the
    // sampling of the peak (relative (Ω·dt/2)²/2 ≈ 1e-5).
    let params = Params {
        omega: 0.9,
        f1: 0.004,
        ..Params::default()
    };
    let system = PitchRoll::new(params).unwrap();
    let a1 = system.linear_pitch_amplitude();
    let lag = (params.c1 * params.omega).atan2(params.omega1.powi(2) - params.omega.powi(2));
    let initial = State::new(a1 * lag.cos(), a1 * params.omega * lag.sin(), 0.0, 0.0);
    let run = RunSpec::paper(params, initial).validate().unwrap();
    let mut amplitudes = SteadyAmplitudes::new(run.steady_start());
    run.simulate(&mut amplitudes, None);
    let expected = a1;
    assert_eq!(amplitudes.a2, 0.0, "roll stays exactly zero from φ = φ̇ = 0");
    let relative = (amplitudes.a1 - expected).abs() / expected;
    assert!(
        relative < 1e-4,
        "a1 = {} but linear theory gives {expected} (relative error {relative:e})",
        amplitudes.a1
    );
}

/// Records every state of a run.
#[derive(Default)]
struct Trajectory(Vec<(u64, f64, State)>);

impl Observer for Trajectory {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        self.0.push((step, t, *y));
    }
}

#[test]
fn sections_are_exact_samples_of_the_trajectory() {
    // The state reported at t = k·2π/Ω equals an integration that lands there on its own grid.
    let params = Params::default();
    let period = params.forcing_period();
    let run = RunSpec {
        t_end: 5.0 * period + 1.0,
        ..RunSpec::paper(params, State::from(IC_A))
    }
    .validate()
    .unwrap();
    let mut sections = SectionCollector::new(0.0, 100);
    let mut trajectory = Trajectory::default();
    run.simulate(&mut (&mut sections, &mut trajectory), None);
    let system = PitchRoll::new(params).unwrap();
    let fifth = *sections.sections().nth(5).unwrap();
    let direct = integrate(&system, run.initial(), 5.0 * period, 5.0 * period / 3000.0);
    assert!(
        (fifth.state - direct).norm() < 1e-7,
        "{:?} vs {direct:?}",
        fifth.state
    );
    assert!(trajectory.0.len() as u64 == run.steps() + 1);
    assert!(trajectory
        .0
        .iter()
        .all(|(_, _, y)| y[X].is_finite() && y[PHI].is_finite()));
}
