//! What drives the model: a forcing gives the generalised forces on pitch (the right-hand side
//! of (1a)) and on roll (of (1b)) at each time, and says whether it has a period.
//!
//! The paper's forcing is [`Harmonic`], `f1·cos Ωt` on pitch and `f2·cos Ωt` on roll, made of
//! three of the model's [`Params`]; an irregular sea (`crate::sea`) is a sum of many harmonics
//! of incommensurate frequencies, with no period. Every diagnostic built on stroboscopic
//! sections (the early stop, the regime by period, a basin's attractor signatures, the
//! Lyapunov exponents' renormalisation, orbit continuation, transient lifetimes) needs
//! [`Forcing::period`] to be `Some`; an experiment that needs it says so in its validation and
//! refuses an aperiodic forcing by its [`Forcing::describe`].

use super::{ForcedSystem, Model, Param, Params, State};
use crate::integrator::VectorField;
use nalgebra::Matrix4;
use std::f64::consts::TAU;

/// The generalised forces at one instant: on pitch, the right-hand side of (1a), and on roll,
/// of (1b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// The force on pitch (`f1·cos Ωt` for the paper's forcing).
    pub pitch: f64,
    /// The moment on roll (`f2·cos Ωt` for the paper's forcing).
    pub roll: f64,
}

/// A forcing: the [`Forces`] at each time, and its period when it has one.
pub trait Forcing: Clone + Send + Sync {
    /// The forces at time `t`.
    fn forces(&self, t: f64) -> Forces;

    /// The forcing's period, `None` when it has none (an irregular sea): the stroboscopic
    /// (Poincaré) sampling interval of the section-based diagnostics.
    fn period(&self) -> Option<f64>;

    /// The forcing in words, for titles and refusals (`f1·cos Ωt (Ω = 1.04)`).
    fn describe(&self) -> String;

    /// The highest angular frequency in the forcing (Ω for one harmonic): what the step must
    /// resolve, and how far up the spectra of the motion reach.
    fn fastest_frequency(&self) -> f64;
}

/// The paper's forcing, one harmonic: `f1·cos Ωt` on pitch, `f2·cos Ωt` on roll.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// The amplitude on pitch, f1.
    pub f1: f64,
    /// The amplitude on roll, f2.
    pub f2: f64,
    /// The (encounter) frequency, Ω.
    pub omega: f64,
}

impl Harmonic {
    /// The parameters it is made of, f1, f2 and Ω: those another forcing leaves unused.
    pub const PARAMS: [Param; 3] = [Param::F1, Param::F2, Param::Omega];

    /// The harmonic forcing of a parameter set: its f1, f2 and Ω.
    pub fn of(params: &Params) -> Self {
        Self {
            f1: params.f1,
            f2: params.f2,
            omega: params.omega,
        }
    }

    /// The forces when the forcing's phase is `phase` (`Ω t` at fixed Ω; a drifting Ω drifts
    /// the phase, see [`RampedPitchRoll`](super::RampedPitchRoll)).
    #[inline]
    pub fn forces_at_phase(&self, phase: f64) -> Forces {
        let wave = phase.cos();
        Forces {
            pitch: self.f1 * wave,
            roll: self.f2 * wave,
        }
    }
}

impl Forcing for Harmonic {
    #[inline]
    fn forces(&self, t: f64) -> Forces {
        self.forces_at_phase(self.omega * t)
    }

    /// `2π/Ω`.
    fn period(&self) -> Option<f64> {
        Some(TAU / self.omega)
    }

    fn describe(&self) -> String {
        format!(
            "the harmonic forcing f·cos Ωt (Ω = {})",
            crate::work::number(self.omega)
        )
    }

    fn fastest_frequency(&self) -> f64 {
        self.omega
    }
}

/// A model driven by a forcing of its own, in place of the harmonic forcing of its
/// parameters (whose f1, f2 and Ω it then leaves unused): what a run integrates in an
/// irregular sea. Its stroboscopic sections are at whole periods of the forcing; an aperiodic
/// forcing has none after `t = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Driven<M, F> {
    model: M,
    forcing: F,
}

impl<M: Model, F: Forcing> Driven<M, F> {
    /// `model` driven by `forcing`.
    pub fn new(model: M, forcing: F) -> Self {
        Self { model, forcing }
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The forcing.
    pub fn forcing(&self) -> &F {
        &self.forcing
    }
}

impl<M: Model, F: Forcing> VectorField<4> for Driven<M, F> {
    #[inline]
    fn eval(&self, t: f64, y: &State) -> State {
        self.model.derivative_forced(y, self.forcing.forces(t))
    }
}

impl<M: Model, F: Forcing> ForcedSystem for Driven<M, F> {
    fn params_at(&self, _t: f64) -> Params {
        *self.model.params()
    }

    #[inline]
    fn derivative_and_jacobian(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        self.model
            .derivative_and_jacobian_forced(y, self.forcing.forces(t))
    }

    fn forcing_frequency(&self, _t: f64) -> f64 {
        self.forcing.fastest_frequency()
    }

    /// `k` whole periods of the forcing; `+∞` for `k > 0` when it has no period.
    fn section_time(&self, k: u64) -> f64 {
        match self.forcing.period() {
            Some(period) => k as f64 * period,
            None if k == 0 => 0.0,
            None => f64::INFINITY,
        }
    }
}

/// Two harmonics of incommensurate frequencies on pitch (1 and √2), none on roll: a forcing
/// with no period, for the tests.
#[cfg(test)]
#[derive(Debug, Clone)]
pub(crate) struct TwoTones;

#[cfg(test)]
impl TwoTones {
    /// Amplitude and frequency of each tone.
    pub(crate) const TONES: [(f64, f64); 2] = [(0.004, 1.0), (0.003, std::f64::consts::SQRT_2)];
}

#[cfg(test)]
impl Forcing for TwoTones {
    fn forces(&self, t: f64) -> Forces {
        Forces {
            pitch: Self::TONES.iter().map(|(a, w)| a * (w * t).cos()).sum(),
            roll: 0.0,
        }
    }

    fn period(&self) -> Option<f64> {
        None
    }

    fn describe(&self) -> String {
        "two tones".into()
    }

    fn fastest_frequency(&self) -> f64 {
        std::f64::consts::SQRT_2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_harmonic_forcing_is_f_cos_omega_t_with_its_period() {
        let params = Params {
            f2: 0.002,
            ..super::super::OFF_PAPER
        };
        let forcing = Harmonic::of(&params);
        let t = 7.3;
        let wave = (params.omega * t).cos();
        assert_eq!(
            forcing.forces(t),
            Forces {
                pitch: params.f1 * wave,
                roll: params.f2 * wave
            }
        );
        assert_eq!(forcing.period(), Some(params.forcing_period()));
        assert_eq!(forcing.fastest_frequency(), params.omega);
        assert!(forcing.describe().contains("Ω = 1.22"));
        // It is made of its PARAMS and of no other parameter.
        for param in Param::ALL {
            let moved = Harmonic::of(&params.with(param, 0.5 * params.get(param) + 0.1));
            assert_eq!(
                moved != forcing,
                Harmonic::PARAMS.contains(&param),
                "{param}"
            );
        }
    }

    /// Every model driven by the harmonic forcing of its own parameters is that model, bit for
    /// bit: the derivative, the Jacobian and the sections.
    fn driven_by_its_own_harmonic_is_itself<M: Model>(model: M) {
        let driven = Driven::new(model.clone(), Harmonic::of(model.params()));
        for i in 0..40 {
            let t = 0.37 * i as f64;
            let u = |k: u32| ((i * 7 + k * 13) % 31) as f64 / 31.0 - 0.5;
            let y = State::new(0.6 * u(1), u(2), 2.0 * u(3), 1.5 * u(4));
            assert_eq!(driven.eval(t, &y), model.eval(t, &y));
            assert_eq!(driven.params_at(t), model.params_at(t));
            assert_eq!(driven.forcing_frequency(t), model.forcing_frequency(t));
            assert_eq!(
                driven.derivative_and_jacobian(t, &y),
                model.derivative_and_jacobian(t, &y)
            );
        }
        for k in 0..5 {
            assert_eq!(driven.section_time(k), model.section_time(k));
        }
    }

    #[test]
    fn every_model_under_its_own_harmonic_forcing_is_the_model_bit_for_bit() {
        for params in super::super::OFF_PAPER_LANES {
            driven_by_its_own_harmonic_is_itself(super::super::PitchRoll::new(params).unwrap());
            driven_by_its_own_harmonic_is_itself(
                super::super::linear_pair::LinearPair::new(params).unwrap(),
            );
            for ship in super::super::ship::test_ships() {
                driven_by_its_own_harmonic_is_itself(super::super::ship::Ship::new(params, ship));
            }
        }
    }

    #[test]
    fn an_aperiodic_forcing_has_the_section_at_the_start_alone() {
        let driven = Driven::new(
            super::super::PitchRoll::new(Params::default()).unwrap(),
            TwoTones,
        );
        assert_eq!(driven.section_time(0), 0.0);
        assert_eq!(driven.section_time(1), f64::INFINITY);
        assert!(!driven.has_sections());
        assert_eq!(driven.forcing_frequency(3.0), std::f64::consts::SQRT_2);
        let y = State::new(0.1, 0.0, 0.2, 0.0);
        let t: f64 = 2.5;
        let [(a, w), (b, v)] = TwoTones::TONES;
        let forced = driven.model().derivative_forced(
            &y,
            Forces {
                pitch: a * (w * t).cos() + b * (v * t).cos(),
                roll: 0.0,
            },
        );
        assert_eq!(driven.eval(t, &y), forced);
    }
}
