//! One run of the model: integrate from an initial condition to `t_end`, report every step
//! and every stroboscopic section to an [`Observer`], and stop early on capsize, divergence or
//! a request to stop.

use crate::integrator::{Rk4, Stepper};
use crate::model::{validate_state, ModelError, Params, PitchRoll, State, PHI, X};
use std::sync::atomic::{AtomicBool, Ordering};

/// Everything that defines one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSpec {
    /// The model's parameters.
    pub params: Params,
    /// The initial state `(x, ẋ, φ, φ̇)` at `t = 0`.
    pub initial: State,
    /// The end time of the run.
    pub t_end: f64,
    /// The RK4 step length.
    pub dt: f64,
    /// The fraction of the run, at its end, that is the steady-state window (the paper: 0.1).
    pub steady_fraction: f64,
    /// A roll angle beyond this, in radians, is a capsize.
    pub capsize_angle: f64,
}

/// A run specification that cannot be integrated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// A model parameter or the initial state is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A setting of the run itself is invalid.
    #[error("invalid --{name} = {value}: {allowed}")]
    Setting {
        /// The flag name of the setting.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed, in words.
        allowed: &'static str,
    },
}

impl RunSpec {
    /// The paper's run at these parameters from this initial state: T = 3000, dt = 0.01, the
    /// last tenth as the steady window, capsize at 90°.
    pub fn paper(params: Params, initial: State) -> Self {
        Self {
            params,
            initial,
            t_end: 3000.0,
            dt: 0.01,
            steady_fraction: 0.1,
            capsize_angle: std::f64::consts::FRAC_PI_2,
        }
    }

    /// Checks parameters, initial state and run settings, naming the first bad value.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.params.validate()?;
        validate_state(&self.initial)?;
        let setting = |name, value: f64, ok: bool, allowed| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SpecError::Setting {
                    name,
                    value,
                    allowed,
                })
            }
        };
        setting(
            "t-end",
            self.t_end,
            self.t_end > 0.0,
            "must be a finite number > 0",
        )?;
        setting("dt", self.dt, self.dt > 0.0, "must be a finite number > 0")?;
        setting(
            "dt",
            self.dt,
            self.dt <= self.t_end,
            "must not exceed --t-end",
        )?;
        setting(
            "steady-fraction",
            self.steady_fraction,
            self.steady_fraction > 0.0 && self.steady_fraction <= 1.0,
            "must lie in (0, 1]",
        )?;
        setting(
            "capsize-angle",
            self.capsize_angle.to_degrees(),
            self.capsize_angle > 0.0 && self.capsize_angle <= std::f64::consts::PI,
            "must be an angle in degrees in (0, 180]",
        )?;
        Ok(())
    }

    /// The number of RK4 steps: `t_end / dt` rounded up; the last step is shortened to land
    /// on `t_end`.
    pub fn steps(&self) -> u64 {
        ((self.t_end / self.dt) - 1e-9).ceil().max(1.0) as u64
    }

    /// The time at which the steady-state window starts: `t_end · (1 − steady_fraction)`.
    pub fn steady_start(&self) -> f64 {
        self.t_end * (1.0 - self.steady_fraction)
    }

    /// The time of step `n`.
    pub fn time_of_step(&self, n: u64) -> f64 {
        (n as f64 * self.dt).min(self.t_end)
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum Ending {
    /// The run reached `t_end`.
    Completed,
    /// The roll angle passed the capsize angle at time `t`.
    Capsized {
        /// Time of the first step beyond the capsize angle.
        t: f64,
    },
    /// The state left the physical domain (`1 + x ≤ 0`) or stopped being finite; `t` is the
    /// time of the last valid state.
    Diverged {
        /// Time of the last valid state.
        t: f64,
        /// What went wrong, in words.
        why: &'static str,
    },
    /// The run was asked to stop (Ctrl-C, or an observer) at time `t`.
    Interrupted {
        /// Time of the last state integrated.
        t: f64,
    },
}

impl std::fmt::Display for Ending {
    /// `completed`, `capsized at t = …`, `diverged at t = … (why)`, `interrupted at t = …`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ending::Completed => write!(f, "completed"),
            Ending::Capsized { t } => write!(f, "capsized at t = {t:.3}"),
            Ending::Diverged { t, why } => write!(f, "diverged at t = {t:.3} ({why})"),
            Ending::Interrupted { t } => write!(f, "interrupted at t = {t:.3}"),
        }
    }
}

impl Ending {
    /// `true` when the run reached its end time.
    pub fn is_complete(&self) -> bool {
        matches!(self, Ending::Completed)
    }
}

/// A stroboscopic sample: the state at `t = k · 2π/Ω`, a point of the Poincaré section of the
/// forced system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// The number of forcing periods elapsed.
    pub k: u64,
    /// The sample time `k · 2π/Ω`.
    pub t: f64,
    /// The state at that time.
    pub state: State,
    /// The flow's running estimate of the largest Lyapunov exponent at this time, when the
    /// flow integrates tangent vectors (see [`Flow::running_exponent`]).
    pub running_exponent: Option<f64>,
}

/// Receives what a run produces, in time order.
pub trait Observer {
    /// Called for the initial state (step 0) and after every step with a valid state.
    fn on_step(&mut self, _step: u64, _t: f64, _y: &State) {}

    /// Called once per forcing period, with the state at exactly `t = k · 2π/Ω`, before the
    /// step that passes that time is reported.
    fn on_section(&mut self, _section: &Section) {}

    /// Asked every few hundred steps; returning `false` ends the run as interrupted.
    fn keep_going(&mut self) -> bool {
        true
    }
}

impl Observer for () {}

impl<A: Observer, B: Observer> Observer for (A, B) {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        self.0.on_step(step, t, y);
        self.1.on_step(step, t, y);
    }
    fn on_section(&mut self, section: &Section) {
        self.0.on_section(section);
        self.1.on_section(section);
    }
    fn keep_going(&mut self) -> bool {
        // Both are asked, so that each sees the question.
        let a = self.0.keep_going();
        let b = self.1.keep_going();
        a && b
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        (**self).on_step(step, t, y);
    }
    fn on_section(&mut self, section: &Section) {
        (**self).on_section(section);
    }
    fn keep_going(&mut self) -> bool {
        (**self).keep_going()
    }
}

/// Something that carries the model's state forward in time: the plain model, or the model
/// together with extra equations (tangent vectors for Lyapunov exponents, …).
pub trait Flow {
    /// The current model state.
    fn state(&self) -> State;
    /// Advances by one step of length `h` from time `t`.
    fn advance(&mut self, t: f64, h: f64);
    /// The model state at `t + h`, from the current state at `t`, without advancing.
    fn probe(&self, t: f64, h: f64) -> State;
    /// The running estimate of the largest Lyapunov exponent, for flows that integrate
    /// tangent vectors; `None` for the plain model.
    fn running_exponent(&self) -> Option<f64> {
        None
    }
}

/// The plain model advanced by a [`Stepper`] (by default the paper's [`Rk4`]).
#[derive(Debug, Clone)]
pub struct ModelFlow<S: Stepper = Rk4> {
    /// The system being integrated.
    pub system: PitchRoll,
    /// The stepper.
    pub stepper: S,
    /// The current state.
    pub y: State,
}

impl ModelFlow<Rk4> {
    /// The flow of a validated run specification, at its initial state.
    pub fn for_spec(spec: &RunSpec) -> Self {
        Self {
            system: PitchRoll {
                params: spec.params,
            },
            stepper: Rk4::new(spec.dt),
            y: spec.initial,
        }
    }
}

impl<S: Stepper + Clone> Flow for ModelFlow<S> {
    fn state(&self) -> State {
        self.y
    }
    #[inline]
    fn advance(&mut self, t: f64, h: f64) {
        self.stepper.step_by(&self.system, t, &mut self.y, h);
    }
    fn probe(&self, t: f64, h: f64) -> State {
        let mut y = self.y;
        self.stepper.clone().step_by(&self.system, t, &mut y, h);
        y
    }
}

/// How a run went, counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOutcome {
    /// Why it ended.
    pub ending: Ending,
    /// Steps integrated (valid states after the initial one).
    pub steps: u64,
    /// Time of the last valid state.
    pub t_last: f64,
    /// The last valid state.
    pub last_state: State,
}

/// How often (in steps) the run asks observers and the stop flag whether to go on.
const POLL_EVERY: u64 = 256;

/// Integrates `spec` with `flow` (which must start at `spec.initial`), reporting to `observer`.
///
/// `stop` is polled every few hundred steps; once it is set, the run ends as
/// [`Ending::Interrupted`]. The spec must have been validated.
pub fn simulate<F: Flow, O: Observer>(
    spec: &RunSpec,
    flow: &mut F,
    observer: &mut O,
    stop: &AtomicBool,
) -> RunOutcome {
    let period = spec.params.forcing_period();
    let total = spec.steps();
    let mut y = flow.state();
    let mut t = 0.0;
    observer.on_section(&Section {
        k: 0,
        t: 0.0,
        state: y,
        running_exponent: flow.running_exponent(),
    });
    observer.on_step(0, 0.0, &y);
    let mut next_k: u64 = 1;
    let mut ending = Ending::Completed;
    let mut steps = 0;
    for n in 1..=total {
        if n % POLL_EVERY == 0 && (stop.load(Ordering::Relaxed) || !observer.keep_going()) {
            ending = Ending::Interrupted { t };
            break;
        }
        let t_next = spec.time_of_step(n);
        // Sections that fall inside this step, landed on exactly from the step's start.
        loop {
            let t_k = next_k as f64 * period;
            if t_k > t_next || t_k > spec.t_end {
                break;
            }
            let state = flow.probe(t, t_k - t);
            if state.iter().all(|v| v.is_finite()) {
                observer.on_section(&Section {
                    k: next_k,
                    t: t_k,
                    state,
                    running_exponent: flow.running_exponent(),
                });
            }
            next_k += 1;
        }
        flow.advance(t, t_next - t);
        let y_next = flow.state();
        if !y_next.iter().all(|v| v.is_finite()) {
            ending = Ending::Diverged {
                t,
                why: "the state became non-finite",
            };
            break;
        }
        if 1.0 + y_next[X] <= 0.0 {
            ending = Ending::Diverged {
                t,
                why: "the spring length 1 + x reached zero",
            };
            break;
        }
        y = y_next;
        t = t_next;
        steps = n;
        observer.on_step(n, t, &y);
        if y[PHI].abs() > spec.capsize_angle {
            ending = Ending::Capsized { t };
            break;
        }
    }
    RunOutcome {
        ending,
        steps,
        t_last: t,
        last_state: y,
    }
}

/// Tracks the paper's amplitudes: the largest |x| and |φ| over the steady-state window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyAmplitudes {
    window_start: f64,
    /// Largest |x| seen in the window so far (the pitch amplitude a1).
    pub a1: f64,
    /// Largest |φ| seen in the window so far (the roll amplitude a2).
    pub a2: f64,
    /// Number of steps seen in the window.
    pub samples: u64,
}

impl SteadyAmplitudes {
    /// Tracks the window that starts at `window_start`.
    pub fn new(window_start: f64) -> Self {
        Self {
            window_start,
            a1: 0.0,
            a2: 0.0,
            samples: 0,
        }
    }
}

impl Observer for SteadyAmplitudes {
    #[inline]
    fn on_step(&mut self, _step: u64, t: f64, y: &State) {
        if t >= self.window_start {
            self.a1 = self.a1.max(y[X].abs());
            self.a2 = self.a2.max(y[PHI].abs());
            self.samples += 1;
        }
    }
}

/// Collects the stroboscopic sections that fall in a time window.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SectionCollector {
    window_start: f64,
    /// The sections collected, in time order.
    pub sections: Vec<Section>,
}

impl SectionCollector {
    /// Collects the sections at or after `window_start`.
    pub fn new(window_start: f64) -> Self {
        Self {
            window_start,
            sections: Vec::new(),
        }
    }
}

impl Observer for SectionCollector {
    fn on_section(&mut self, section: &Section) {
        if section.t >= self.window_start {
            self.sections.push(*section);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::IC_A;

    fn spec(t_end: f64) -> RunSpec {
        RunSpec {
            t_end,
            ..RunSpec::paper(Params::default(), State::from(IC_A))
        }
    }

    #[test]
    fn lands_on_t_end_and_every_section() {
        let s = RunSpec {
            dt: 0.03,
            ..spec(10.0)
        };
        let mut flow = ModelFlow::for_spec(&s);
        let mut sections = SectionCollector::new(0.0);
        let out = simulate(&s, &mut flow, &mut sections, &AtomicBool::new(false));
        assert_eq!(out.ending, Ending::Completed);
        assert_eq!(out.t_last, 10.0);
        assert_eq!(out.steps, 334);
        let period = s.params.forcing_period();
        let expected = (10.0 / period).floor() as usize + 1;
        assert_eq!(sections.sections.len(), expected);
        for (i, sec) in sections.sections.iter().enumerate() {
            assert_eq!(sec.k, i as u64);
            assert!((sec.t - i as f64 * period).abs() < 1e-12);
        }
    }

    #[test]
    fn stop_flag_interrupts() {
        let s = spec(100.0);
        let mut flow = ModelFlow::for_spec(&s);
        let out = simulate(&s, &mut flow, &mut (), &AtomicBool::new(true));
        assert!(matches!(out.ending, Ending::Interrupted { .. }));
        assert!(out.steps < s.steps());
    }

    #[test]
    fn capsize_stops_the_run() {
        let s = RunSpec {
            initial: State::new(0.0, 0.0, 1.5, 2.0),
            params: Params {
                c1: 0.0,
                c2: 0.0,
                ..Params::default()
            },
            ..spec(100.0)
        };
        let mut flow = ModelFlow::for_spec(&s);
        let out = simulate(&s, &mut flow, &mut (), &AtomicBool::new(false));
        assert!(matches!(out.ending, Ending::Capsized { .. }), "{out:?}");
        assert!(out.last_state[PHI].abs() > s.capsize_angle);
    }

    #[test]
    fn validation_names_bad_settings() {
        let bad = |s: RunSpec, needle: &str| {
            let e = s.validate().unwrap_err().to_string();
            assert!(e.contains(needle), "{e} should mention {needle}");
        };
        bad(
            RunSpec {
                dt: 0.0,
                ..spec(1.0)
            },
            "--dt",
        );
        bad(
            RunSpec {
                dt: -1.0,
                ..spec(1.0)
            },
            "--dt",
        );
        bad(spec(-3.0), "--t-end");
        bad(spec(f64::NAN), "--t-end");
        bad(
            RunSpec {
                steady_fraction: 0.0,
                ..spec(1.0)
            },
            "--steady-fraction",
        );
        bad(
            RunSpec {
                steady_fraction: 1.5,
                ..spec(1.0)
            },
            "--steady-fraction",
        );
        bad(
            RunSpec {
                initial: State::new(-1.2, 0.0, 0.0, 0.0),
                ..spec(1.0)
            },
            "1 + x",
        );
    }
}
