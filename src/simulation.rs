//! One run of the model: a [`RunSpec`] checked once into a [`Run`], integrated from its
//! initial condition to `t_end`, reporting every step and every stroboscopic section to an
//! [`Observer`], and stopping early on capsize, divergence or a request to stop.
//!
//! A run holds its parameters fixed ([`RunSpec::validate`]) or lets one of them drift
//! linearly over the run ([`RunSpec::ramped`]: a `Run<RampedPitchRoll>`, see
//! [`RampedPitchRoll`]); both integrate, report and diagnose themselves the same way.
//!
//! ```
//! use pitchroll::{Params, RunSpec, State, IC_A, X};
//!
//! let run = RunSpec { t_end: 100.0, ..RunSpec::paper(Params::default(), State::from(IC_A)) }
//!     .validate()?;
//! let mut largest_x: f64 = 0.0;
//! // A closure is an observer: it sees the initial state and every step.
//! let outcome = run.simulate(&mut |_step, _t, y: &State| largest_x = largest_x.max(y[X].abs()), None);
//! assert!(outcome.ending.is_complete());
//! assert_eq!(outcome.steps, run.steps());
//! assert!(largest_x >= 0.2);
//! # Ok::<(), pitchroll::SpecError>(())
//! ```

use crate::integrator::{Integrator, Method, Tolerances, TIGHTEST_RTOL};
use crate::model::forcing::{Driven, Forcing};
use crate::model::ship::{Ship, ShipSpec};
use crate::model::{
    validate_state, ForcedSystem, Model, ModelError, Param, Params, PitchRoll, Ramp,
    RampedPitchRoll, State, PHI, X,
};
use std::collections::VecDeque;
use std::f64::consts::TAU;
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

/// The longest run accepted, in model time units: the recordings' `t` timeline counts
/// nanoseconds in an `i64`, which holds up to 9.2·10⁹ time units.
pub const MAX_T_END: f64 = 1e9;

/// The most RK4 steps one run may take (more than a day at 100 ns a step): beyond it a typo
/// in `t_end` or `dt` is far likelier than a wish.
pub const MAX_STEPS: f64 = 1e12;

/// Everything that defines one run, unchecked. [`RunSpec::validate`] turns it into a [`Run`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunSpec {
    /// The model's parameters.
    pub params: Params,
    /// The initial state `(x, ẋ, φ, φ̇)` at `t = 0`.
    pub initial: State,
    /// The end time of the run.
    pub t_end: f64,
    /// The RK4 step length; with an adaptive [`Method`], the output step (every `dt` the run
    /// is sampled).
    pub dt: f64,
    /// How the run is integrated: the paper's RK4 unless told otherwise.
    #[serde(default)]
    pub method: Method,
    /// The fraction of the run, at its end, that is the steady-state window (the paper: 0.1).
    pub steady_fraction: f64,
    /// A roll angle beyond this, in radians, is a capsize.
    pub capsize_angle: f64,
}

/// A setting of a run (as opposed to a model parameter), for error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunSetting {
    /// The end time `t_end`.
    TEnd,
    /// The RK4 step `dt`.
    Dt,
    /// The steady-state fraction.
    SteadyFraction,
    /// The capsize angle (reported in degrees).
    CapsizeAngle,
    /// DOP853's relative tolerance.
    Rtol,
    /// DOP853's absolute tolerance.
    Atol,
}

impl fmt::Display for RunSetting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RunSetting::TEnd => "end time t_end",
            RunSetting::Dt => "step dt",
            RunSetting::SteadyFraction => "steady fraction",
            RunSetting::CapsizeAngle => "capsize angle in degrees",
            RunSetting::Rtol => "relative tolerance rtol",
            RunSetting::Atol => "absolute tolerance atol",
        })
    }
}

/// A run specification that cannot be integrated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// A model parameter or the initial state is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A setting of the run itself is invalid.
    #[error("{setting} = {} {allowed}", crate::work::number(*value))]
    Setting {
        /// The setting.
        setting: RunSetting,
        /// The value given.
        value: f64,
        /// What is allowed, in words.
        allowed: String,
    },
    /// One end of a ramp gives no valid run: the drifting parameter's value is outside its
    /// domain there, or the step does not resolve the forcing there.
    #[error("ramp {ramp} at {} = {}: {source}", ramp.param, crate::work::number(*value))]
    Ramp {
        /// The ramp.
        ramp: Ramp,
        /// The value at that end.
        value: f64,
        /// What is wrong there.
        source: Box<SpecError>,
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
            method: Method::Rk4,
            steady_fraction: 0.1,
            capsize_angle: std::f64::consts::FRAC_PI_2,
        }
    }

    /// Checks parameters, initial state and run settings, naming the first bad value, and
    /// returns the run.
    ///
    /// Besides each value's own range: the run takes at most [`MAX_STEPS`] steps, and the
    /// step resolves the forcing (at least two steps per forcing period, `Ω·dt ≤ π`).
    pub fn validate(&self) -> Result<Run, SpecError> {
        let system = PitchRoll::new(self.params)?;
        validate_state(&self.initial)?;
        let setting = |setting, value: f64, ok: bool, allowed: String| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SpecError::Setting {
                    setting,
                    value,
                    allowed,
                })
            }
        };
        setting(
            RunSetting::TEnd,
            self.t_end,
            self.t_end > 0.0 && self.t_end <= MAX_T_END,
            format!("must be a finite number > 0 and at most {MAX_T_END:e}"),
        )?;
        setting(
            RunSetting::Dt,
            self.dt,
            self.dt > 0.0,
            "must be a finite number > 0".into(),
        )?;
        setting(
            RunSetting::Dt,
            self.dt,
            self.dt <= self.t_end,
            format!(
                "must not exceed the end time t_end = {}",
                crate::work::number(self.t_end)
            ),
        )?;
        let steps = (self.t_end / self.dt).ceil();
        setting(
            RunSetting::Dt,
            self.dt,
            steps <= MAX_STEPS,
            format!(
                "gives {steps:.3e} steps to t_end = {}; at most {MAX_STEPS:e} are allowed",
                crate::work::number(self.t_end)
            ),
        )?;
        let period = self.params.forcing_period();
        setting(
            RunSetting::Dt,
            self.dt,
            2.0 * self.dt <= period,
            format!(
                "must be at most half the forcing period 2π/Ω = {} (Ω = {}), so that \
                 the step resolves the forcing",
                crate::work::number(period),
                crate::work::number(self.params.omega)
            ),
        )?;
        setting(
            RunSetting::SteadyFraction,
            self.steady_fraction,
            self.steady_fraction > 0.0 && self.steady_fraction <= 1.0,
            "must lie in (0, 1]".into(),
        )?;
        setting(
            RunSetting::CapsizeAngle,
            self.capsize_angle.to_degrees(),
            self.capsize_angle > 0.0 && self.capsize_angle <= std::f64::consts::PI,
            "must be an angle in degrees in (0, 180]".into(),
        )?;
        if let Method::Dop853(Tolerances { rtol, atol }) = self.method {
            setting(
                RunSetting::Rtol,
                rtol,
                (TIGHTEST_RTOL..=0.1).contains(&rtol),
                format!("must lie in [{TIGHTEST_RTOL:e}, 0.1]"),
            )?;
            setting(
                RunSetting::Atol,
                atol,
                atol > 0.0 && atol <= 1.0,
                "must lie in (0, 1]".into(),
            )?;
        }
        Ok(Run {
            spec: *self,
            system,
        })
    }

    /// Refuses a step that does not resolve the angular frequency `fastest`, the fastest of
    /// `what` (at least two steps a period, `fastest·dt ≤ π`).
    pub fn check_step_resolves(&self, fastest: f64, what: &str) -> Result<(), SpecError> {
        let period = TAU / fastest;
        if 2.0 * self.dt > period {
            return Err(SpecError::Setting {
                setting: RunSetting::Dt,
                value: self.dt,
                allowed: format!(
                    "must be at most half the period 2π/Ωmax = {} of the fastest frequency \
                     Ωmax = {} of {what}, so that the step resolves the forcing",
                    crate::work::number(period),
                    crate::work::number(fastest),
                ),
            });
        }
        Ok(())
    }

    /// The run with `ramp.param` drifting linearly from `ramp.from` at `t = 0` to `ramp.to`
    /// at `t_end` instead of held at its value in `params`, checked like
    /// [`RunSpec::validate`] at both ends of the ramp: every value between two valid ends is
    /// valid, and Ω, linear in time, is largest at one of them, so the step resolves the
    /// forcing all along.
    ///
    /// A drifting value outside its domain, and a step that resolves the forcing at the
    /// ramp's slower end but not at its faster one, are a [`SpecError::Ramp`]; any other
    /// error is the run's own. The run's [`RunSpec::params`] are those at `t = 0`.
    pub fn ramped(&self, ramp: Ramp) -> Result<Run<RampedPitchRoll>, SpecError> {
        let at = |value| RunSpec {
            params: self.params.with(ramp.param, value),
            ..*self
        };
        let blame = |value| {
            move |source: SpecError| SpecError::Ramp {
                ramp,
                value,
                source: Box::new(source),
            }
        };
        for value in [ramp.from, ramp.to] {
            ramp.param
                .check(value)
                .map_err(|e| blame(value)(e.into()))?;
        }
        // The end with the slower forcing first: what fails there fails all along the ramp.
        let (slower, faster) = match ramp.param {
            Param::Omega if ramp.to < ramp.from => (ramp.to, ramp.from),
            _ => (ramp.from, ramp.to),
        };
        at(slower).validate()?;
        // Only the step against the forcing can fail here: all else is as at the other end.
        at(faster).validate().map_err(blame(faster))?;
        Ok(Run {
            spec: at(ramp.from),
            system: RampedPitchRoll::new(self.params, ramp, self.t_end),
        })
    }
}

/// A checked run: what [`RunSpec::validate`] returns (`Run<PitchRoll>`, its parameters
/// fixed) or [`RunSpec::ramped`] (`Run<RampedPitchRoll>`, one of them drifting). It
/// integrates itself ([`Run::simulate`]) and diagnoses itself ([`Run::diagnose`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run<S = PitchRoll> {
    spec: RunSpec,
    system: S,
}

impl<S> Run<S> {
    /// The specification.
    pub fn spec(&self) -> &RunSpec {
        &self.spec
    }

    /// The model's parameters (with a ramp: at `t = 0`).
    pub fn params(&self) -> &Params {
        &self.spec.params
    }

    /// The system integrated.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The initial state.
    pub fn initial(&self) -> State {
        self.spec.initial
    }

    /// The number of RK4 steps (with an adaptive method: of output steps): `t_end / dt`
    /// rounded up; the last step is shortened to land on `t_end`.
    pub fn steps(&self) -> u64 {
        ((self.spec.t_end / self.spec.dt) - 1e-9).ceil().max(1.0) as u64
    }

    /// The time at which the steady-state window starts: `t_end · (1 − steady_fraction)`.
    pub fn steady_start(&self) -> f64 {
        self.spec.t_end * (1.0 - self.spec.steady_fraction)
    }

    /// The time of step `n`.
    pub fn time_of_step(&self, n: u64) -> f64 {
        (n as f64 * self.spec.dt).min(self.spec.t_end)
    }
}

impl<S: Clone> Run<S> {
    /// The same run from another initial state, which is checked.
    pub fn with_initial(&self, initial: State) -> Result<Run<S>, ModelError> {
        validate_state(&initial)?;
        Ok(self.starting_at(initial))
    }

    /// The same run from `initial`, a state that a run of the model produced or that lies in
    /// a region of initial states already checked (finite, `1 + x > 0`: both convex).
    pub(crate) fn starting_at(&self, initial: State) -> Run<S> {
        Run {
            spec: RunSpec {
                initial,
                ..self.spec
            },
            system: self.system.clone(),
        }
    }
}

impl<M: Model> Run<M> {
    /// The same run driven by `forcing` in place of its parameters' harmonic forcing (their
    /// f1, f2 and Ω unused), checked: the step resolves the forcing's fastest frequency Ωmax
    /// (at least two steps a period, `Ωmax·dt ≤ π`).
    ///
    /// Under a forcing with no period the run has no stroboscopic section after `t = 0`: its
    /// [`Run::diagnose`] gives the amplitudes, exponents and spectra, no harmonic amplitudes,
    /// and a regime by sections that is `transient` (too few sections to tell one).
    pub fn driven_by<F: Forcing>(&self, forcing: F) -> Result<Run<Driven<M, F>>, SpecError> {
        self.spec
            .check_step_resolves(forcing.fastest_frequency(), &forcing.describe())?;
        Ok(Run {
            spec: self.spec,
            system: Driven::new(self.system.clone(), forcing),
        })
    }
}

impl Run {
    /// The same run of `ship`: its righting curve and roll damping at these parameters (the
    /// run's checks are the paper model's: the same parameters, state and settings).
    pub fn with_ship(&self, ship: &'static ShipSpec) -> Run<Ship> {
        self.of_model(Ship::new(self.spec.params, ship))
    }

    /// The same run of `model`, a model at these parameters (the run's checks are the paper
    /// model's: the same parameters, state and settings).
    pub(crate) fn of_model<M: crate::model::Model>(&self, model: M) -> Run<M> {
        debug_assert_eq!(model.params(), &self.spec.params);
        Run {
            spec: self.spec,
            system: model,
        }
    }

    /// The same run with `param` set to `value`, a value of a range whose two ends were
    /// checked against this run (each parameter's domain is an interval, so every value
    /// between valid ends is valid).
    pub(crate) fn at(&self, param: Param, value: f64) -> Run {
        let system = self.system.with_checked(param, value);
        Run {
            spec: RunSpec {
                params: *system.params(),
                ..self.spec
            },
            system,
        }
    }
}

/// The model an experiment's runs integrate, chosen when it is set up (the command line's
/// `--ship`), its runs described by the paper model's [`Run`]s (parameters, state, settings)
/// and made runs of the chosen model by [`ModelChoice::dispatch`] — the one place where the
/// choice becomes a type: below it, the engine is monomorphised for the model. A new model
/// is a variant here and its arm in `dispatch`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) enum ModelChoice {
    /// The paper's spring pendulum.
    #[default]
    Pendulum,
    /// A ship's righting curve and roll damping at the runs' parameters.
    Ship(&'static ShipSpec),
}

/// Work done with the chosen model as a type (see [`ModelChoice::dispatch`]).
pub(crate) trait WithModel {
    /// What the work gives.
    type Output;
    /// The work, `model` making the paper model's runs runs of the chosen model.
    fn with_model<M: crate::model::lanes::LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Self::Output;
}

impl ModelChoice {
    /// The choice of `ship` (`None`: the pendulum), interned.
    pub(crate) fn of(ship: Option<&ShipSpec>) -> Self {
        ship.map_or(Self::Pendulum, |ship| Self::Ship(ship.clone().interned()))
    }

    /// `work` with the chosen model.
    pub(crate) fn dispatch<W: WithModel>(self, work: W) -> W::Output {
        match self {
            Self::Pendulum => work.with_model(|run: &Run| *run),
            Self::Ship(ship) => work.with_model(move |run: &Run| run.with_ship(ship)),
        }
    }
}

impl<S> Run<S> {
    /// The run's method at work on `field` (the model, or the model with tangent vectors)
    /// from `y0` at `t = 0`, with the run's step, never stepping past `t_end`.
    pub(crate) fn integrator<const D: usize, F: crate::VectorField<D>>(
        &self,
        field: &F,
        y0: nalgebra::SVector<f64, D>,
    ) -> Integrator<D> {
        Integrator::new(
            self.spec.method,
            self.spec.dt,
            field,
            0.0,
            y0,
            self.spec.t_end,
        )
    }
}

impl<S: ForcedSystem + Clone> Run<S> {
    /// The plain model's flow at the initial state.
    pub(crate) fn model_flow(&self) -> ModelFlow<S> {
        ModelFlow {
            system: self.system.clone(),
            integrator: self.integrator(&self.system, self.spec.initial),
        }
    }

    /// Integrates the run with the paper's RK4, reporting to `observer`.
    ///
    /// `stop` is polled every few hundred steps; once it is set, the run ends as
    /// [`Ending::Interrupted`]. A closure `|step, t, y: &State| …` is an observer.
    pub fn simulate<O: Observer + ?Sized>(
        &self,
        observer: &mut O,
        stop: Option<&AtomicBool>,
    ) -> RunOutcome {
        self.integrate(&mut self.model_flow(), observer, stop)
    }

    /// Integrates the run with `flow` (which starts at the initial state), reporting to
    /// `observer`.
    pub(crate) fn integrate<F: Flow, O: Observer + ?Sized>(
        &self,
        flow: &mut F,
        observer: &mut O,
        stop: Option<&AtomicBool>,
    ) -> RunOutcome {
        let spec = &self.spec;
        let total = self.steps();
        let stopped = || stop.is_some_and(|s| s.load(Ordering::Relaxed));
        let mut y = flow.state();
        let mut t = 0.0;
        observer.on_section(&Section {
            k: 0,
            t: 0.0,
            state: y,
            running_exponent: flow.running_exponent(),
            log_stretch: flow.log_stretch(),
        });
        observer.on_step(0, 0.0, &y);
        let mut next_k: u64 = 1;
        let mut ending = Ending::Completed;
        let mut steps = 0;
        for n in 1..=total {
            if n % POLL_EVERY == 0 && (stopped() || !observer.keep_going()) {
                ending = Ending::Interrupted { t };
                break;
            }
            let t_next = self.time_of_step(n);
            // Sections that fall inside this step, landed on exactly from the step's start.
            loop {
                let t_k = self.system.section_time(next_k);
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
                        log_stretch: flow.log_stretch(),
                    });
                }
                next_k += 1;
            }
            flow.advance(t, t_next - t);
            let y_next = flow.state();
            if !y_next.iter().all(|v| v.is_finite()) {
                ending = Ending::Diverged {
                    t,
                    why: Divergence::NonFinite,
                };
                break;
            }
            if 1.0 + y_next[X] <= 0.0 {
                ending = Ending::Diverged {
                    t,
                    why: Divergence::SpringCollapsed,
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
}

/// What made a run leave the model's domain (written as the words of its [`fmt::Display`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Divergence {
    /// A coordinate became infinite or NaN.
    #[serde(rename = "the state became non-finite")]
    NonFinite,
    /// The spring length `1 + x` reached zero.
    #[serde(rename = "the spring length 1 + x reached zero")]
    SpringCollapsed,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Divergence::NonFinite => "the state became non-finite",
            Divergence::SpringCollapsed => "the spring length 1 + x reached zero",
        })
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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
        /// What went wrong.
        why: Divergence,
    },
    /// The run was asked to stop (Ctrl-C, or an observer) at time `t`.
    Interrupted {
        /// Time of the last state integrated.
        t: f64,
    },
}

impl fmt::Display for Ending {
    /// `completed`, `capsized at t = …`, `diverged at t = … (why)`, `interrupted at t = …`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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

    /// `true` when the run was cut short by a stop request.
    pub fn is_interrupted(&self) -> bool {
        matches!(self, Ending::Interrupted { .. })
    }
}

/// A stroboscopic sample: the state where the forcing's phase is `2πk` (at `t = k · 2π/Ω`
/// when Ω is fixed), a point of the Poincaré section of the forced system.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Section {
    /// The number of forcing periods elapsed.
    pub k: u64,
    /// The sample time (`k · 2π/Ω` when Ω is fixed, see [`ForcedSystem::section_time`]).
    pub t: f64,
    /// The state at that time.
    pub state: State,
    /// The flow's running estimate of the largest Lyapunov exponent at this time, when the
    /// flow integrates tangent vectors (see [`Flow::running_exponent`]).
    pub running_exponent: Option<f64>,
    /// The log of the growth of the flow's (first) tangent vector from `t = 0` to the start of
    /// the step that holds this section, when the flow integrates tangent vectors (see
    /// [`Flow::log_stretch`]): the finite-time Lyapunov exponent over `[a, b]` is the
    /// difference of two sections' log stretches over `b − a`.
    pub log_stretch: Option<f64>,
}

/// Receives what a run produces, in time order.
///
/// Implemented for `()` (nothing), for closures `FnMut(step, t, &State)` (every step), and for
/// pairs `(&mut A, &mut B)` of observers (both, in order).
pub trait Observer {
    /// Called for the initial state (step 0) and after every step with a valid state.
    fn on_step(&mut self, _step: u64, _t: f64, _y: &State) {}

    /// Called once per forcing period, with the state at exactly the section's time (`t = k ·
    /// 2π/Ω` when Ω is fixed), before the step that passes that time is reported.
    fn on_section(&mut self, _section: &Section) {}

    /// Asked every few hundred steps; returning `false` ends the run as interrupted.
    fn keep_going(&mut self) -> bool {
        true
    }
}

impl Observer for () {}

impl<F: FnMut(u64, f64, &State)> Observer for F {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        self(step, t, y);
    }
}

impl<A: Observer + ?Sized, B: Observer + ?Sized> Observer for (&mut A, &mut B) {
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

/// Something that carries the model's state forward in time: the plain model, or the model
/// together with extra equations (tangent vectors for Lyapunov exponents, …). Flows are built
/// by [`Run`] for the diagnostics asked for.
pub trait Flow {
    /// The current model state.
    fn state(&self) -> State;
    /// Advances by one step of length `h` from time `t`.
    fn advance(&mut self, t: f64, h: f64);
    /// The model state at `t + h`, from the current state at `t`, without advancing.
    fn probe(&mut self, t: f64, h: f64) -> State;
    /// The running estimate of the largest Lyapunov exponent, for flows that integrate
    /// tangent vectors; `None` for the plain model.
    fn running_exponent(&self) -> Option<f64> {
        None
    }
    /// The log of the growth of the (first) tangent vector since `t = 0`, in the energy norm
    /// and through every renormalisation, for flows that integrate tangent vectors; `None`
    /// for the plain model.
    fn log_stretch(&self) -> Option<f64> {
        None
    }
}

/// The plain model advanced by the run's [`Method`] (the paper's [`crate::Rk4`] unless told
/// otherwise).
#[derive(Debug, Clone)]
pub struct ModelFlow<S = PitchRoll> {
    system: S,
    integrator: Integrator<4>,
}

impl<S: ForcedSystem> Flow for ModelFlow<S> {
    fn state(&self) -> State {
        *self.integrator.state()
    }
    #[inline]
    fn advance(&mut self, t: f64, h: f64) {
        self.integrator.advance(&self.system, t, h);
    }
    fn probe(&mut self, t: f64, h: f64) -> State {
        self.integrator.probe(&self.system, t, h)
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

/// Keeps the most recent stroboscopic sections of a time window: at most `limit` of them, so
/// that its memory does not grow with the length of the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SectionCollector {
    window_start: f64,
    limit: usize,
    sections: VecDeque<Section>,
    /// Sections of the window seen, kept or not.
    pub seen: u64,
}

impl SectionCollector {
    /// Collects the sections at or after `window_start`, keeping the last `limit` (at least
    /// one).
    pub fn new(window_start: f64, limit: usize) -> Self {
        let limit = limit.max(1);
        Self {
            window_start,
            limit,
            sections: VecDeque::with_capacity(limit.min(4096)),
            seen: 0,
        }
    }

    /// The sections kept, oldest first.
    pub fn into_sections(self) -> Vec<Section> {
        self.sections.into()
    }

    /// The sections kept, oldest first.
    pub fn sections(&self) -> impl ExactSizeIterator<Item = &Section> {
        self.sections.iter()
    }
}

impl Observer for SectionCollector {
    fn on_section(&mut self, section: &Section) {
        if section.t >= self.window_start {
            if self.sections.len() == self.limit {
                self.sections.pop_front();
            }
            self.sections.push_back(*section);
            self.seen += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::forcing::{Harmonic, TwoTones};
    use crate::model::IC_A;

    #[test]
    fn a_run_driven_by_its_own_harmonic_forcing_is_the_run_bit_for_bit() {
        let run = RunSpec {
            t_end: 300.0,
            ..RunSpec::paper(crate::model::OFF_PAPER, State::from(IC_A))
        }
        .validate()
        .unwrap();
        let driven = run.driven_by(Harmonic::of(run.params())).unwrap();
        let trajectory = |run: &dyn Fn(&mut SectionCollector, &mut Vec<State>)| {
            let (mut sections, mut states) = (SectionCollector::new(0.0, 10_000), Vec::new());
            run(&mut sections, &mut states);
            (sections.into_sections(), states)
        };
        let plain = trajectory(&|sections, states| {
            run.simulate(
                &mut (sections, &mut |_: u64, _: f64, y: &State| states.push(*y)),
                None,
            );
        });
        let forced = trajectory(&|sections, states| {
            driven.simulate(
                &mut (sections, &mut |_: u64, _: f64, y: &State| states.push(*y)),
                None,
            );
        });
        assert!(plain.0.len() > 40);
        assert_eq!(plain, forced);
    }

    /// On the no-roll plane (φ = φ̇ = 0, invariant) pitch is the linear oscillator
    /// `ẍ + c1·ẋ + ω1²·x = f(t)`: started on its steady response to two tones, the run stays
    /// on it, `x(t) = Σ Re(aᵢ·e^{iΩᵢt} / (ω1² − Ωᵢ² + i·c1·Ωᵢ))`, to RK4's error at dt = 0.01.
    #[test]
    fn an_aperiodic_forcing_drives_pitch_on_the_no_roll_plane_as_its_linear_response() {
        use nalgebra::Complex;
        let params = crate::model::OFF_PAPER;
        let response = |t: f64| {
            TwoTones::TONES.iter().fold((0.0, 0.0), |(x, xd), &(a, w)| {
                let z = Complex::new(0.0, w * t).exp() * a
                    / Complex::new(params.omega1 * params.omega1 - w * w, params.c1 * w);
                (x + z.re, xd + (z * Complex::new(0.0, w)).re)
            })
        };
        let (x0, xd0) = response(0.0);
        let run = RunSpec {
            t_end: 400.0,
            ..RunSpec::paper(params, State::new(x0, xd0, 0.0, 0.0))
        }
        .validate()
        .unwrap()
        .driven_by(TwoTones)
        .unwrap();
        let mut sections = SectionCollector::new(0.0, 10_000);
        let mut largest_error: f64 = 0.0;
        let outcome = run.simulate(
            &mut (&mut sections, &mut |_: u64, t: f64, y: &State| {
                let (x, xd) = response(t);
                largest_error = largest_error.max((y[X] - x).abs().max((y[1] - xd).abs()));
                assert_eq!((y[PHI], y[3]), (0.0, 0.0));
            }),
            None,
        );
        assert!(outcome.ending.is_complete());
        assert!(largest_error < 1e-9, "{largest_error:e}");
        let sections = sections.into_sections();
        assert_eq!(sections.len(), 1, "the section at t = 0 alone");
        assert_eq!(sections[0].t, 0.0);
        let diagnosis = run.diagnose(&crate::DiagnosticsOptions::default(), &mut (), None);
        assert_eq!(
            diagnosis.harmonics, None,
            "no harmonic of a forcing with none"
        );
        assert_eq!(
            diagnosis.classification.regime,
            crate::Regime::Transient,
            "too few sections to tell a regime"
        );
    }

    #[test]
    fn a_step_too_long_for_the_fastest_frequency_of_a_forcing_is_refused_by_name() {
        let run = RunSpec {
            dt: 2.3,
            t_end: 100.0,
            ..RunSpec::paper(Params::default(), State::from(IC_A))
        };
        // Half the period of Ω = 1.04 is 3.02: the step resolves the paper's forcing ...
        let run = run.validate().unwrap();
        // ... but not the tone at √2, whose half period is 2.22.
        let refused = run.driven_by(TwoTones).unwrap_err().to_string();
        assert!(
            refused.contains("step dt = 2.3")
                && refused.contains("Ωmax = 1.414213562")
                && refused.contains("two tones"),
            "{refused}"
        );
    }

    fn spec(t_end: f64) -> RunSpec {
        RunSpec {
            t_end,
            ..RunSpec::paper(Params::default(), State::from(IC_A))
        }
    }

    #[test]
    fn lands_on_t_end_and_every_section() {
        let run = RunSpec {
            dt: 0.03,
            ..spec(10.0)
        }
        .validate()
        .unwrap();
        let mut sections = SectionCollector::new(0.0, 1000);
        let out = run.simulate(&mut sections, None);
        assert_eq!(out.ending, Ending::Completed);
        assert_eq!(out.t_last, 10.0);
        assert_eq!(out.steps, 334);
        let period = run.params().forcing_period();
        let expected = (10.0 / period).floor() as usize + 1;
        let sections = sections.into_sections();
        assert_eq!(sections.len(), expected);
        for (i, sec) in sections.iter().enumerate() {
            assert_eq!(sec.k, i as u64);
            assert!((sec.t - i as f64 * period).abs() < 1e-12);
        }
    }

    #[test]
    fn the_section_collector_keeps_the_most_recent() {
        let run = spec(100.0).validate().unwrap();
        let mut last_three = SectionCollector::new(0.0, 3);
        run.simulate(&mut last_three, None);
        let kept: Vec<u64> = last_three.sections().map(|s| s.k).collect();
        let n = (100.0 / run.params().forcing_period()).floor() as u64;
        assert_eq!(kept, [n - 2, n - 1, n]);
        assert_eq!(last_three.seen, n + 1);
    }

    #[test]
    fn stop_flag_interrupts() {
        let run = spec(100.0).validate().unwrap();
        let out = run.simulate(&mut (), Some(&AtomicBool::new(true)));
        assert!(matches!(out.ending, Ending::Interrupted { .. }));
        assert!(out.steps < run.steps());
    }

    #[test]
    fn capsize_stops_the_run() {
        let run = RunSpec {
            initial: State::new(0.0, 0.0, 1.5, 2.0),
            params: Params {
                c1: 0.0,
                c2: 0.0,
                ..Params::default()
            },
            ..spec(100.0)
        }
        .validate()
        .unwrap();
        let out = run.simulate(&mut (), None);
        assert!(matches!(out.ending, Ending::Capsized { .. }), "{out:?}");
        assert!(out.last_state[PHI].abs() > run.spec().capsize_angle);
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
            "step dt",
        );
        bad(
            RunSpec {
                dt: -1.0,
                ..spec(1.0)
            },
            "step dt",
        );
        bad(spec(-3.0), "end time");
        bad(spec(f64::NAN), "end time");
        bad(spec(1e300), "end time");
        bad(
            RunSpec {
                steady_fraction: 0.0,
                ..spec(1.0)
            },
            "steady fraction",
        );
        bad(
            RunSpec {
                steady_fraction: 1.5,
                ..spec(1.0)
            },
            "steady fraction",
        );
        bad(
            RunSpec {
                initial: State::new(-1.2, 0.0, 0.0, 0.0),
                ..spec(1.0)
            },
            "1 + x",
        );
        bad(
            RunSpec {
                dt: 1e-9,
                ..spec(3000.0)
            },
            "steps",
        );
        let fast_forcing = RunSpec {
            params: Params {
                omega: 1e4,
                ..Params::default()
            },
            ..spec(1.0)
        };
        bad(fast_forcing, "forcing period");
    }

    /// Every step and section of a run, as it reports them.
    #[derive(Default)]
    struct Everything {
        steps: Vec<(u64, f64, State)>,
        sections: Vec<Section>,
    }

    impl Observer for Everything {
        fn on_step(&mut self, step: u64, t: f64, y: &State) {
            self.steps.push((step, t, *y));
        }
        fn on_section(&mut self, section: &Section) {
            self.sections.push(*section);
        }
    }

    fn everything<S: ForcedSystem + Clone>(run: &Run<S>) -> (RunOutcome, Everything) {
        let mut seen = Everything::default();
        let outcome = run.simulate(&mut seen, None);
        (outcome, seen)
    }

    #[test]
    fn a_ramp_that_stays_put_is_the_fixed_run_bit_for_bit() {
        let base = spec(200.0);
        let (fixed_outcome, fixed) = everything(&base.validate().unwrap());
        for param in Param::ALL {
            let value = base.params.get(param);
            let ramp = Ramp {
                param,
                from: value,
                to: value,
            };
            let (outcome, ramped) = everything(&base.ramped(ramp).unwrap());
            assert_eq!(outcome, fixed_outcome, "{ramp}");
            assert_eq!(ramped.steps, fixed.steps, "{ramp}: the steps differ");
            assert_eq!(
                ramped.sections, fixed.sections,
                "{ramp}: the sections differ"
            );
        }
    }

    #[test]
    fn the_pendulum_as_a_ship_is_the_papers_model_bit_for_bit() {
        let pendulum = ShipSpec::pendulum().interned();
        for params in [Params::default(), crate::model::OFF_PAPER] {
            for method in [
                Method::Rk4,
                Method::Dop853(crate::integrator::DEFAULT_TOLERANCES),
            ] {
                let paper_run = RunSpec {
                    method,
                    params,
                    ..spec(300.0)
                }
                .validate()
                .unwrap();
                let (paper_outcome, paper) = everything(&paper_run);
                let (ship_outcome, ship) = everything(&paper_run.with_ship(pendulum));
                assert_eq!(ship_outcome, paper_outcome, "{method} at {params:?}");
                assert_eq!(ship.steps, paper.steps, "{method} at {params:?}: the steps");
                assert_eq!(ship.sections, paper.sections, "{method}: the sections");
            }
        }
    }

    #[test]
    fn a_ships_run_is_an_independent_integration_of_its_equations() {
        // g(φ) = φ − 0.35·φ³ + 0.01·φ⁵, G = φ²/2 − 0.35·φ⁴/4 + 0.01·φ⁶/6, roll damping
        // c2·φ̇ + 0.02·φ̇|φ̇| + 0.005·φ̇³: the equations written out here, by hand, integrated by
        // DOP853 at rtol 1e-13, against the run's RK4 at a tenth of the paper's step.
        let ship = ShipSpec {
            name: "quintic".into(),
            source: "test".into(),
            righting: crate::model::righting::RightingArm::polynomial(vec![1.0, -0.35, 0.01])
                .unwrap(),
            quadratic_damping: 0.02,
            cubic_damping: 0.005,
        }
        .interned();
        let p = crate::model::OFF_PAPER;
        let field = |t: f64, y: &State| {
            let (x, xd, phi, phid) = (y[0], y[1], y[2], y[3]);
            let r = 1.0 + x;
            let g = phi - 0.35 * phi.powi(3) + 0.01 * phi.powi(5);
            let big_g = phi.powi(2) / 2.0 - 0.35 * phi.powi(4) / 4.0 + 0.01 * phi.powi(6) / 6.0;
            let drive = (p.omega * t).cos();
            let damping = p.c2 * phid + 0.02 * phid * phid.abs() + 0.005 * phid.powi(3);
            State::new(
                xd,
                p.f1 * drive - p.c1 * xd - p.omega1.powi(2) * x + r * phid * phid
                    - p.omega2.powi(2) * big_g,
                phid,
                (p.f2 * drive - damping - 2.0 * r * xd * phid - p.omega2.powi(2) * r * g) / (r * r),
            )
        };
        let t_end = 600.0;
        let y0 = State::new(0.2, 0.04, 0.3, 0.02);
        let mut reference = crate::integrator::Dop853::new(
            &field,
            0.0,
            y0,
            crate::integrator::Tolerances {
                rtol: 1e-13,
                atol: 1e-15,
            },
            t_end,
        );
        let run = RunSpec {
            params: p,
            initial: y0,
            t_end,
            dt: 0.001,
            ..RunSpec::paper(p, y0)
        }
        .validate()
        .unwrap()
        .with_ship(ship);
        let (outcome, seen) = everything(&run);
        assert!(
            matches!(outcome.ending, Ending::Completed),
            "{:?}",
            outcome.ending
        );
        let mut worst: f64 = 0.0;
        for &(_, t, y) in seen.steps.iter().step_by(10_000) {
            let exact = reference.solution_at(&field, t).unwrap();
            worst = worst.max((y - exact).amax());
        }
        let exact = reference.solution_at(&field, t_end).unwrap();
        worst = worst.max((outcome.last_state - exact).amax());
        assert!(worst < 1e-8, "the run is {worst:e} from the reference");
    }

    #[test]
    fn a_ramp_drifts_its_parameter_from_one_end_to_the_other() {
        let ramp = Ramp {
            param: Param::F1,
            from: 0.0,
            to: 0.03,
        };
        let run = spec(300.0).ramped(ramp).unwrap();
        let system = run.system();
        assert_eq!(
            run.params().f1,
            0.0,
            "the run's parameters are those at t = 0"
        );
        assert_eq!(system.value_at(0.0), 0.0);
        assert!((system.value_at(150.0) - 0.015).abs() < 1e-15);
        assert!((system.value_at(300.0) - 0.03).abs() < 1e-15);
        assert_eq!(system.params_at(300.0).f1, system.value_at(300.0));
        assert_eq!(system.params_at(300.0).omega2, run.params().omega2);
        // The forcing's phase is Ω t: only a drifting Ω changes the sections.
        let (_, seen) = everything(&run);
        let period = run.params().forcing_period();
        for section in &seen.sections {
            assert_eq!(section.t, section.k as f64 * period);
        }
    }

    #[test]
    fn a_drifting_forcing_frequency_has_its_sections_where_the_phase_is_whole_cycles() {
        for (from, to) in [(0.9, 1.2), (1.2, 0.9)] {
            let ramp = Ramp {
                param: Param::Omega,
                from,
                to,
            };
            let run = spec(500.0).ramped(ramp).unwrap();
            let system = run.system();
            let (_, seen) = everything(&run);
            let cycles = system.forcing_phase(500.0) / std::f64::consts::TAU;
            assert_eq!(seen.sections.len(), cycles.floor() as usize + 1, "{ramp}");
            for section in &seen.sections {
                let phase = system.forcing_phase(section.t);
                let whole = std::f64::consts::TAU * section.k as f64;
                assert!(
                    (phase - whole).abs() < 1e-12 * whole.max(1.0),
                    "{ramp}: section {} at θ = {phase}, not {whole}",
                    section.k
                );
            }
            // Between two sections the forcing frequency is that of the ramp in between.
            let (a, b) = (seen.sections[10].t, seen.sections[11].t);
            let mean = std::f64::consts::TAU / (b - a);
            assert!(
                (mean - system.value_at(0.5 * (a + b))).abs() < 1e-9,
                "{ramp}"
            );
        }
    }

    #[test]
    fn a_ramp_is_refused_by_its_bad_end() {
        let ramp = |param, from, to| Ramp { param, from, to };
        let refused = |spec: RunSpec, ramp: Ramp, value: f64, needle: &str| {
            let e = spec.ramped(ramp).unwrap_err();
            assert!(
                matches!(&e, SpecError::Ramp { ramp: r, value: v, .. }
                    if r.param == ramp.param && v.total_cmp(&value).is_eq()),
                "{ramp}: {e:?}"
            );
            let text = e.to_string();
            assert!(text.contains(needle), "{text} should mention {needle}");
        };
        refused(
            spec(10.0),
            ramp(Param::Omega2, 0.5, -0.1),
            -0.1,
            "omega2 = -0.1 must be a finite number > 0",
        );
        refused(
            spec(10.0),
            ramp(Param::F1, -0.001, 0.01),
            -0.001,
            "f1 = -0.001 must be a finite number >= 0",
        );
        refused(spec(10.0), ramp(Param::C2, 0.0, f64::NAN), f64::NAN, "c2");
        // The step must resolve the forcing at the ramp's fastest Ω.
        refused(
            spec(10.0),
            ramp(Param::Omega, 1.0, 400.0),
            400.0,
            "half the forcing period",
        );
        refused(
            spec(10.0),
            ramp(Param::Omega, 400.0, 1.0),
            400.0,
            "half the forcing period",
        );
        // The ramp overrides the parameter's own value; the run's own errors stay its own.
        let bad_f1 = RunSpec {
            params: Params {
                f1: -1.0,
                ..Params::default()
            },
            ..spec(10.0)
        };
        let run = bad_f1.ramped(ramp(Param::F1, 0.0, 0.01)).unwrap();
        assert_eq!(run.params().f1, 0.0);
        assert_eq!(*run.system().ramp(), ramp(Param::F1, 0.0, 0.01));
        let e = spec(-1.0).ramped(ramp(Param::F1, 0.0, 0.01)).unwrap_err();
        assert!(
            matches!(
                e,
                SpecError::Setting {
                    setting: RunSetting::TEnd,
                    ..
                }
            ),
            "{e:?}"
        );
    }
}
