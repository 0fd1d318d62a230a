//! Harmonic amplitudes: the Fourier amplitude of the pitch `x` at the excitation frequency Ω
//! and of the roll `φ` at Ω/2, and the pitch's mean — what first-order theory predicts
//! ([`crate::theory`]), beside the paper's `max |x|` and `max |φ|`, which also carry the
//! mean offset and the higher harmonics.
//!
//! Over a window of whole roll cycles (an even number of forcing periods), `x`'s amplitude is
//! `2·|⟨x·e^{−iΩt}⟩|`, `φ`'s `2·|⟨φ·e^{−iΩt/2}⟩|`, and the mean `⟨x⟩`, the averages taken by the
//! trapezoidal rule over the points the run passes (its steps and its sections): spectrally accurate on a periodic motion sampled evenly, second order in
//! the step otherwise.

use crate::integrator::{Rk4, Stepper};
use crate::model::{Model, State, PHI, X};
use crate::simulation::{Observer, Section};
use nalgebra::Complex;

/// The harmonic amplitudes of a motion over a window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Harmonics {
    /// The amplitude of `x`'s harmonic at Ω.
    pub pitch: f64,
    /// The amplitude of `φ`'s harmonic at Ω/2.
    pub roll: f64,
    /// The mean of `x`.
    pub pitch_mean: f64,
    /// The window's length in forcing periods (even: whole roll cycles).
    pub periods: u64,
}

impl Harmonics {
    /// The amplitudes from the integrals over a window of `length` (`periods` forcing
    /// periods) of `x·e^{−iΩt}`, `φ·e^{−iΩt/2}` and `x`.
    pub(crate) fn of_sums(
        pitch: Complex<f64>,
        roll: Complex<f64>,
        mean: f64,
        length: f64,
        periods: u64,
    ) -> Self {
        Harmonics {
            pitch: 2.0 * pitch.norm() / length,
            roll: 2.0 * roll.norm() / length,
            pitch_mean: mean / length,
            periods,
        }
    }
}

/// The harmonic amplitudes of the motion of `system` from `start`, a state at a section
/// (θ = 2πk), over `periods` forcing periods, integrated by RK4 at ⌈2π/(Ω·dt)⌉ even steps a
/// period: those of the periodic orbit through `start` when `periods` is its period (as the
/// shooting map sums them).
pub(crate) fn of_cycle<M: Model>(system: &M, start: &State, periods: u32, dt: f64) -> Harmonics {
    let period = system.params().forcing_period();
    let n = ((period / dt).ceil() as usize).max(1);
    let h = period / n as f64;
    let mut stepper = Rk4::new(h);
    let mut y = *start;
    let mut sums = HarmonicSums::new(system.params().omega, 0, u64::from(periods));
    sums.add(0.0, &y);
    for i in 0..n * periods as usize {
        stepper.step_by(system, (i % n) as f64 * h, &mut y, h);
        sums.add((i + 1) as f64 * h, &y);
    }
    sums.periodic()
}

/// Trapezoidal sums of `x·e^{−iΩt}`, `φ·e^{−iΩt/2}` and `x` over `[from, to]`, fed the points
/// of a motion in time order.
#[derive(Debug, Clone)]
pub(crate) struct HarmonicSums {
    omega: f64,
    from: f64,
    to: f64,
    periods: u64,
    last: Option<(f64, Complex<f64>, Complex<f64>, f64)>,
    pitch: Complex<f64>,
    roll: Complex<f64>,
    mean: f64,
    covered: f64,
}

impl HarmonicSums {
    /// Sums over the forcing periods `first..first + periods` of a motion forced at `omega`.
    pub(crate) fn new(omega: f64, first: u64, periods: u64) -> Self {
        let period = std::f64::consts::TAU / omega;
        Self {
            omega,
            from: first as f64 * period,
            to: (first + periods) as f64 * period,
            periods,
            last: None,
            pitch: Complex::new(0.0, 0.0),
            roll: Complex::new(0.0, 0.0),
            mean: 0.0,
            covered: 0.0,
        }
    }

    /// The sums over the last whole roll cycles of the window `[window_start, t_end]`: from its
    /// first section to its last, less one forcing period if that makes them odd. `None` when
    /// the window holds fewer than two forcing periods.
    pub(crate) fn over_window(omega: f64, window_start: f64, t_end: f64) -> Option<Self> {
        let (first, periods) = Self::window_periods(omega, window_start, t_end)?;
        Some(Self::new(omega, first, periods))
    }

    /// The forcing periods [`HarmonicSums::over_window`] sums over: the first section's index
    /// and how many periods (even, at least two).
    pub(crate) fn window_periods(omega: f64, window_start: f64, t_end: f64) -> Option<(u64, u64)> {
        let period = std::f64::consts::TAU / omega;
        let first = (window_start / period - 1e-9).ceil().max(0.0) as u64;
        let last = (t_end / period + 1e-9).floor() as u64;
        let periods = last.checked_sub(first)? / 2 * 2;
        (periods >= 2).then_some((last - periods, periods))
    }

    /// Adds the point `(t, y)`; points outside the window are left out (to the rounding of
    /// the times of a grid of steps that ends on its edges: a run's step that falls just
    /// outside is not in it, whereas its sections at the edges are).
    pub(crate) fn add(&mut self, t: f64, y: &State) {
        let tolerance = 1e-12 * self.to.max(1.0);
        if t < self.from - tolerance || t > self.to + tolerance {
            return;
        }
        let x_term = y[X] * Complex::from_polar(1.0, -self.omega * t);
        let phi_term = y[PHI] * Complex::from_polar(1.0, -self.omega * t / 2.0);
        if let Some((t0, x0, phi0, mean0)) = self.last {
            let h = t - t0;
            if h <= 0.0 {
                return;
            }
            self.pitch += (x0 + x_term) * (h / 2.0);
            self.roll += (phi0 + phi_term) * (h / 2.0);
            self.mean += (mean0 + y[X]) * (h / 2.0);
            self.covered += h;
        }
        self.last = Some((t, x_term, phi_term, y[X]));
    }

    /// The amplitudes, once the whole window has been fed (`None` before: a run that ended
    /// early).
    pub(crate) fn harmonics(&self) -> Option<Harmonics> {
        let length = self.to - self.from;
        if (self.covered - length).abs() > 1e-6 * length {
            return None;
        }
        Some(Harmonics::of_sums(
            self.pitch,
            self.roll,
            self.mean,
            length,
            self.periods,
        ))
    }

    /// The amplitudes of the periodic motion whose one period the window covers, fed whole
    /// (NaN where it was not: a map that left the domain). Over an odd number of forcing
    /// periods the roll's sum is not its harmonic: repeated, the motion's copies cancel it at
    /// Ω/2, which the motion then lacks (its harmonic there is 0, over twice the window).
    pub(crate) fn periodic(&self) -> Harmonics {
        let nan = Harmonics {
            pitch: f64::NAN,
            roll: f64::NAN,
            pitch_mean: f64::NAN,
            periods: self.periods,
        };
        let whole = self.harmonics().unwrap_or(nan);
        if self.periods.is_multiple_of(2) {
            return whole;
        }
        Harmonics {
            roll: 0.0,
            periods: 2 * self.periods,
            ..whole
        }
    }
}

impl Observer for HarmonicSums {
    fn on_step(&mut self, _step: u64, t: f64, y: &State) {
        self.add(t, y);
    }

    fn on_section(&mut self, section: &Section) {
        self.add(section.t, &section.state);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trigonometric_motion_gives_its_amplitudes_on_any_grid() {
        let omega = 1.04;
        let motion = |t: f64| {
            State::new(
                0.02 + 0.03 * (omega * t + 0.4).cos() + 0.004 * (2.0 * omega * t).sin(),
                0.0,
                0.25 * (omega * t / 2.0 - 1.1).cos() + 0.01 * (1.5 * omega * t).cos(),
                0.0,
            )
        };
        let mut sums = HarmonicSums::over_window(omega, 2700.0, 3000.0).unwrap();
        assert_eq!(sums.periods % 2, 0);
        // The grid of a run: steps of 0.01 from 0, the sections at the window's ends between.
        let period = std::f64::consts::TAU / omega;
        let (from, to) = (sums.from, sums.to);
        sums.add(from, &motion(from));
        for n in ((from / 0.01).ceil() as u64)..=((to / 0.01).floor() as u64) {
            let t = n as f64 * 0.01;
            sums.add(t, &motion(t));
        }
        sums.add(to, &motion(to));
        let h = sums.harmonics().unwrap();
        assert!((to - from - h.periods as f64 * period).abs() < 1e-9);
        assert!((h.pitch - 0.03).abs() < 1e-7, "{h:?}");
        assert!((h.roll - 0.25).abs() < 1e-7, "{h:?}");
        assert!((h.pitch_mean - 0.02).abs() < 1e-7, "{h:?}");
    }

    #[test]
    fn a_no_roll_orbit_has_the_linear_oscillators_harmonic() {
        // With f2 = 0 and φ ≡ 0 the pitch equation is the linear oscillator's,
        // ẍ + c1·ẋ + ω1²·x = f1·cos Ωt, whose periodic solution is Re(A·e^{iΩt}) with
        // A = f1 / (ω1² − Ω² + i·c1·Ω): its harmonic |A| (to RK4's error at h ≤ 0.01), no roll,
        // no mean — over one forcing period or three.
        let params = crate::model::Params {
            f2: 0.0,
            ..crate::model::OFF_PAPER
        };
        let system = crate::model::PitchRoll::new(params).unwrap();
        let p = &params;
        let a = Complex::new(p.f1, 0.0)
            / Complex::new(p.omega1 * p.omega1 - p.omega * p.omega, p.c1 * p.omega);
        let start = State::new(a.re, (Complex::new(0.0, p.omega) * a).re, 0.0, 0.0);
        for periods in [1, 3] {
            let h = of_cycle(&system, &start, periods, 0.01);
            assert!(
                (h.pitch / a.norm() - 1.0).abs() < 1e-8,
                "{h:?} against |A| = {}",
                a.norm()
            );
            assert_eq!(h.roll, 0.0);
            assert!(h.pitch_mean.abs() < 1e-9 * a.norm(), "{h:?}");
            assert_eq!(h.periods, 2 * u64::from(periods));
        }
    }

    #[test]
    fn an_orbits_harmonics_do_not_depend_on_how_many_of_its_periods_are_summed() {
        // Off the paper's values (f2 ≠ 0: the period-1 orbit rolls at Ω): over one period its
        // sums are not its roll harmonic at Ω/2, which the orbit lacks; over two they are
        // that harmonic, 0 to rounding, and the pitch's harmonic and mean are the same.
        let system = crate::model::PitchRoll::new(crate::model::OFF_PAPER).unwrap();
        let orbit = crate::continuation::Shooting::for_step(&system, 0.01)
            .converge(&system, &State::zeros(), 1)
            .unwrap();
        assert!(orbit.a2 > 1e-3, "the orbit rolls: {}", orbit.a2);
        let one = of_cycle(&system, &orbit.point, 1, 0.01);
        let two = of_cycle(&system, &orbit.point, 2, 0.01);
        assert_eq!((one.roll, one.periods, two.periods), (0.0, 2, 2));
        assert!(two.roll < 1e-12, "{two:?}");
        assert!(
            (one.pitch - two.pitch).abs() < 1e-12 * one.pitch,
            "{one:?} {two:?}"
        );
        assert!(
            (one.pitch_mean - two.pitch_mean).abs() < 1e-12,
            "{one:?} {two:?}"
        );
        assert_eq!(one, orbit.harmonics);
    }

    #[test]
    fn a_window_fed_whole_to_rounding_has_its_harmonics_and_its_periods_are_whole_roll_cycles() {
        let period = std::f64::consts::TAU;
        // The window's ends on sections, to rounding: k·T/T may be k ± an ulp.
        assert_eq!(
            HarmonicSums::window_periods(1.0, 10.0 * period, 20.0 * period),
            Some((10, 10))
        );
        assert_eq!(
            HarmonicSums::window_periods(1.0, 10.5 * period, 19.5 * period),
            Some((11, 8))
        );
        assert_eq!(
            HarmonicSums::window_periods(2.0, 2700.0, 3000.0),
            Some((860, 94))
        );
        // Points off the window's edges by their rounding (here half of 10⁻¹² of the end
        // time) are in it: a window fed from just before its start to just past its end.
        let mut sums = HarmonicSums::new(1.0, 10, 2);
        let (from, to) = (10.0 * period, 12.0 * period);
        let rounding = 0.5e-12 * to;
        sums.add(from - rounding, &State::zeros());
        sums.add(to + rounding, &State::zeros());
        assert!(sums.harmonics().is_some());
        // Fed to within 3·10⁻⁸ of its length (the rounding of a sum of steps): whole.
        let mut sums = HarmonicSums::new(1.0, 0, 2);
        let length = 2.0 * period;
        sums.add(0.0, &State::zeros());
        sums.add(length * (1.0 - 3e-8), &State::zeros());
        assert!(sums.harmonics().is_some());
    }

    #[test]
    fn a_window_not_fed_whole_has_no_harmonics() {
        let mut sums = HarmonicSums::new(1.0, 10, 4);
        sums.add(10.0 * std::f64::consts::TAU, &State::zeros());
        sums.add(11.0 * std::f64::consts::TAU, &State::zeros());
        assert!(sums.harmonics().is_none());
        assert!(HarmonicSums::over_window(1.0, 0.0, 1.5 * std::f64::consts::TAU).is_none());
    }
}
