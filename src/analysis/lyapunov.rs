//! Lyapunov exponents of the forced pitch–roll model, from its variational (tangent)
//! equations.
//!
//! A [`TangentFlow`] integrates the model state `y` together with `n` tangent vectors `v`
//! obeying `v̇ = J(t, y)·v`, with `J` the exact Jacobian [`ForcedSystem::derivative_and_jacobian`]. The extended
//! system is advanced by the same classical RK4 step as the plain model, so the model state
//! follows exactly (bit for bit) the trajectory of [`crate::simulation::ModelFlow`].
//!
//! Once per forcing period (every `round(2π/(Ω·dt))` steps) the tangent vectors are
//! re-orthonormalised by Gram–Schmidt (Benettin's method; for one vector this is a plain
//! rescaling, for four it is the QR method for the whole spectrum). The logarithms of the
//! stretch factors are summed from the start of the steady window
//! ([`Run::steady_start`]) and divided by the time elapsed there, so every exponent is per
//! unit of model time. Before the window begins, the running estimate
//! ([`Flow::running_exponent`], also carried by each [`crate::simulation::Section`]) is the
//! average over the whole run so far; at the window's first step the sums restart.
//!
//! Checks (see the tests): small free oscillations give `−min(c1, c2)/2` to 0.5 %; the four
//! exponents sum to the window average of the divergence `tr J` to 10⁻⁶; QR's first
//! exponent equals Benettin's to 10⁻¹⁵ on chaotic motion. On a 300-time-unit window the
//! estimate of a periodic or quasi-periodic motion scatters by a few 10⁻⁴ (measured in
//! `docs/CALIBRATION.md`).
//!
//! Lengths of tangent vectors are measured in the energy norm of the small free
//! oscillations, `‖δ‖² = ω1²·δx² + δẋ² + ω2²·δφ² + δφ̇²`. Lyapunov exponents do not depend on
//! the norm, but in this one an undamped small oscillation of either mode keeps a constant
//! length, so the finite-time estimates do not carry the ripple that the plain Euclidean norm
//! shows (for roll at ω2 ≈ 0.5 the Euclidean length of a tangent vector swings by a factor of
//! two each half cycle, an error of up to ln 2 / 300 ≈ 0.0023 on a 300-time-unit window, as large
//! as the damping exponent itself).

use crate::integrator::{Integrator, Stepper, VectorField};
use crate::model::{ForcedSystem, Params, State};
use crate::simulation::{Flow, Run};
use nalgebra::{SVector, Vector4};

/// How far a finite-window estimate of the largest Lyapunov exponent can be trusted: the window
/// it was averaged over, and the estimates over the window's two halves (split at the first
/// renormalisation past its middle). A converged estimate has equal halves; on a periodic orbit
/// whose leading Floquet multipliers are a complex pair, or while the run still approaches its
/// attractor, they differ by about the estimate's own error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExponentConvergence {
    /// The start of the window (the steady window's first step).
    pub from: f64,
    /// Its end.
    pub to: f64,
    /// Where its halves meet.
    pub middle: f64,
    /// The exponent over `[from, middle]`.
    pub first_half: f64,
    /// The exponent over `[middle, to]`.
    pub second_half: f64,
}

impl ExponentConvergence {
    /// The exponent over the whole window: its halves' estimates weighted by their lengths.
    pub fn value(&self) -> f64 {
        ((self.middle - self.from) * self.first_half + (self.to - self.middle) * self.second_half)
            / (self.to - self.from)
    }

    /// Half the difference of the halves' estimates: how far the window's estimate is from
    /// converged, to first order (the whole window's estimate is their weighted mean).
    pub fn uncertainty(&self) -> f64 {
        0.5 * (self.second_half - self.first_half).abs()
    }

    /// The halves' sums of log stretch at the middle `(t_mid, sum_mid)` and at the end: the
    /// convergence of a window that began at `from`, or `None` before the middle is passed.
    pub(crate) fn from_sums(
        from: f64,
        (t_mid, sum_mid): (f64, f64),
        to: f64,
        sum: f64,
    ) -> Option<Self> {
        (to > t_mid && t_mid > from)
            .then_some(Self {
                from,
                to,
                middle: t_mid,
                first_half: sum_mid / (t_mid - from),
                second_half: (sum - sum_mid) / (to - t_mid),
            })
            .filter(|c| c.first_half.is_finite() && c.second_half.is_finite())
    }
}

/// `± 0.001403 over t = 2700 … 3000 (halves -0.002092, -0.004899)`: the uncertainty, the
/// window and the halves, as the run's summaries show them after the exponent.
impl std::fmt::Display for ExponentConvergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "± {:.6} over t = {:.0} … {:.0} (halves {:.6}, {:.6})",
            self.uncertainty(),
            self.from,
            self.to,
            self.first_half,
            self.second_half
        )
    }
}

/// The flow that estimates the largest Lyapunov exponent: the model and one tangent vector.
pub type LargestExponentFlow<S> = TangentFlow<8, S>;

/// The flow that estimates all four Lyapunov exponents: the model and four tangent vectors.
pub type ExponentSpectrumFlow<S> = TangentFlow<20, S>;

/// The model together with `(D − 4)/4` tangent vectors, as one state of dimension `D`:
/// components `0..4` are the model state, components `4 + 4j .. 8 + 4j` tangent vector `j`.
///
/// `D` must be 8 (one tangent vector, [`LargestExponentFlow`]) or 20 (four,
/// [`ExponentSpectrumFlow`]); other multiples of four from 8 to 20 also work. `S` is the
/// system integrated: the model at fixed parameters, or with one drifting.
#[derive(Debug, Clone)]
pub struct TangentFlow<const D: usize, S> {
    system: S,
    /// The run's method on the extended state.
    integrator: Integrator<D>,
    /// Time of the current state.
    t: f64,
    /// Weights of the energy norm, `(ω1, 1, ω2, 1)`.
    weights: Vector4<f64>,
    steps_per_renormalisation: u64,
    steps_since_renormalisation: u64,
    window_start: f64,
    /// Time at which accumulation over the steady window began, once it has.
    window_began: Option<f64>,
    /// Log stretch of each tangent vector since `t = 0`, up to the last renormalisation.
    log_growth_run: [f64; 4],
    /// Log stretch of each tangent vector since `window_began`, up to the last renormalisation.
    log_growth_window: [f64; 4],
    /// The middle of the steady window, and the time and the first vector's window sum at the
    /// first renormalisation past it.
    window_middle: f64,
    at_middle: Option<(f64, f64)>,
}

/// The right-hand side of the extended system: the model and `J·v` for each tangent vector
/// (with four, whose columns start as the identity, the flow's Jacobian: the monodromy
/// matrix over a period).
pub(crate) struct TangentField<'a, S> {
    system: &'a S,
}

impl<'a, S> TangentField<'a, S> {
    /// The tangent equations of `system`.
    pub(crate) fn new(system: &'a S) -> Self {
        Self { system }
    }
}

impl<const D: usize, S: ForcedSystem> VectorField<D> for TangentField<'_, S> {
    #[inline]
    fn eval(&self, t: f64, y: &SVector<f64, D>) -> SVector<f64, D> {
        let base: State = y.fixed_rows::<4>(0).into_owned();
        let (derivative, jacobian) = self.system.derivative_and_jacobian(t, &base);
        let mut out = SVector::<f64, D>::zeros();
        out.fixed_rows_mut::<4>(0).copy_from(&derivative);
        for j in 0..(D - 4) / 4 {
            let v = y.fixed_rows::<4>(4 + 4 * j);
            out.fixed_rows_mut::<4>(4 + 4 * j)
                .copy_from(&(jacobian * v));
        }
        out
    }
}

impl<const D: usize, S: ForcedSystem + Clone> TangentFlow<D, S> {
    /// Number of tangent vectors carried.
    const VECTORS: usize = {
        assert!(
            D >= 8 && D <= 20 && D.is_multiple_of(4),
            "a tangent flow carries 1 to 4 tangent vectors: D = 8, 12, 16 or 20"
        );
        (D - 4) / 4
    };

    /// The flow of a run, at its initial state.
    ///
    /// The tangent vectors start orthonormal in the energy norm: for one vector the
    /// direction `(1, 1, 1, 1)` (every component disturbed), for several the coordinate
    /// directions `x, ẋ, φ, φ̇` in turn.
    pub(crate) fn for_run(run: &Run<S>) -> Self {
        let vectors = Self::VECTORS;
        let spec = run.spec();
        let weights = energy_weights(run.params());
        let mut y = SVector::<f64, D>::zeros();
        y.fixed_rows_mut::<4>(0).copy_from(&spec.initial);
        for j in 0..vectors {
            let unit = if vectors == 1 {
                Vector4::repeat(0.5)
            } else {
                Vector4::ith(j, 1.0)
            };
            y.fixed_rows_mut::<4>(4 + 4 * j)
                .copy_from(&unit.component_div(&weights));
        }
        let period = run.params().forcing_period();
        let window_start = run.steady_start();
        Self {
            system: run.system().clone(),
            integrator: run.integrator(&TangentField::new(run.system()), y),
            t: 0.0,
            weights,
            steps_per_renormalisation: ((period / spec.dt).round() as u64).max(1),
            steps_since_renormalisation: 0,
            window_start,
            window_began: (window_start <= 0.0).then_some(0.0),
            log_growth_run: [0.0; 4],
            log_growth_window: [0.0; 4],
            window_middle: 0.5 * (window_start.max(0.0) + spec.t_end),
            at_middle: None,
        }
    }

    /// The tangent vectors in energy-norm coordinates (`u = W·v`).
    fn weighted_vectors(&self) -> [Vector4<f64>; 4] {
        let mut u = [Vector4::zeros(); 4];
        for (j, uj) in u.iter_mut().enumerate().take(Self::VECTORS) {
            *uj = self
                .integrator
                .state()
                .fixed_rows::<4>(4 + 4 * j)
                .component_mul(&self.weights);
        }
        u
    }

    /// Gram–Schmidt on the tangent vectors: makes them orthonormal (energy norm) in place and
    /// adds the log stretch factors to the run's (and, inside the window, the window's) sums.
    fn renormalise(&mut self) {
        let mut u = self.weighted_vectors();
        let logs = orthonormalise(&mut u[..Self::VECTORS]);
        let mut y = *self.integrator.state();
        for j in 0..Self::VECTORS {
            y.fixed_rows_mut::<4>(4 + 4 * j)
                .copy_from(&u[j].component_div(&self.weights));
            self.log_growth_run[j] += logs[j];
            self.log_growth_window[j] += logs[j];
        }
        let field = TangentField {
            system: &self.system,
        };
        self.integrator.reset(&field, self.t, y);
        self.steps_since_renormalisation = 0;
    }

    /// The exponent estimates at the current time, from the sums up to the last
    /// renormalisation plus the stretch since then; over the steady window once it has
    /// begun (and some time has passed in it), otherwise over the whole run so far. `None`
    /// at `t = 0` or when an estimate is not finite.
    fn estimates(&self) -> Option<[f64; 4]> {
        let mut u = self.weighted_vectors();
        let current = orthonormalise(&mut u[..Self::VECTORS]);
        let (sums, elapsed) = match self.window_began {
            Some(began) if self.t > began => (&self.log_growth_window, self.t - began),
            _ if self.t > 0.0 => (&self.log_growth_run, self.t),
            _ => return None,
        };
        let mut exponents = [0.0; 4];
        for j in 0..Self::VECTORS {
            exponents[j] = (sums[j] + current[j]) / elapsed;
        }
        exponents.iter().all(|e| e.is_finite()).then_some(exponents)
    }

    /// The estimate of the largest Lyapunov exponent, per unit of model time: averaged over
    /// the steady window once the run is inside it, otherwise over the whole run so far
    /// (`None` at `t = 0` or if the estimate is not finite). Same as
    /// [`Flow::running_exponent`].
    pub fn largest_exponent(&self) -> Option<f64> {
        self.estimates().map(|e| e[0])
    }

    /// How far the largest exponent's window estimate can be trusted (its halves), once the
    /// run has passed the middle of the steady window.
    pub fn convergence(&self) -> Option<ExponentConvergence> {
        let began = self.window_began?;
        let mut u = self.weighted_vectors();
        let current = orthonormalise(&mut u[..Self::VECTORS]);
        ExponentConvergence::from_sums(
            began,
            self.at_middle?,
            self.t,
            self.log_growth_window[0] + current[0],
        )
    }

    /// The time from which the exponents are being averaged: the start of the steady window
    /// once the run has reached it, otherwise `0`.
    pub fn averaging_start(&self) -> f64 {
        self.window_began.unwrap_or(0.0)
    }
}

impl<S: ForcedSystem + Clone> TangentFlow<20, S> {
    /// The four Lyapunov exponents, largest first, per unit of model time, averaged like
    /// [`TangentFlow::largest_exponent`]. Their sum is the average of the divergence of the
    /// flow (the trace of the Jacobian), `−c1 − c2/(1+x)² − 2ẋ/(1+x)`.
    pub fn spectrum(&self) -> Option<[f64; 4]> {
        self.estimates()
    }
}

impl<const D: usize, S: ForcedSystem + Clone> Flow for TangentFlow<D, S> {
    fn state(&self) -> State {
        self.integrator.state().fixed_rows::<4>(0).into_owned()
    }

    fn advance(&mut self, t: f64, h: f64) {
        let field = TangentField {
            system: &self.system,
        };
        self.integrator.advance(&field, t, h);
        self.t = t + h;
        self.steps_since_renormalisation += 1;
        if self.window_began.is_none() && self.t >= self.window_start {
            // Entering the steady window: what grew before it counts for the run only.
            self.renormalise();
            self.log_growth_window = [0.0; 4];
            self.window_began = Some(self.t);
        } else if self.steps_since_renormalisation >= self.steps_per_renormalisation {
            self.renormalise();
            if self.window_began.is_some()
                && self.at_middle.is_none()
                && self.t >= self.window_middle
            {
                self.at_middle = Some((self.t, self.log_growth_window[0]));
            }
        }
    }

    /// The model state at `t + h`: with RK4 by the plain model's step (the model components
    /// of the extended step are computed by the same operations, so this is what
    /// [`Flow::advance`] would give), with DOP853 by the extended state's dense output.
    fn probe(&mut self, t: f64, h: f64) -> State {
        match &mut self.integrator {
            Integrator::Rk4 {
                stepper,
                y: extended,
            } => {
                let mut y: State = extended.fixed_rows::<4>(0).into_owned();
                stepper.step_by(&self.system, t, &mut y, h);
                y
            }
            dop853 => {
                let field = TangentField {
                    system: &self.system,
                };
                dop853.probe(&field, t, h).fixed_rows::<4>(0).into_owned()
            }
        }
    }

    fn running_exponent(&self) -> Option<f64> {
        self.largest_exponent()
    }

    fn log_stretch(&self) -> Option<f64> {
        let mut u = self.weighted_vectors();
        let current = orthonormalise(&mut u[..Self::VECTORS]);
        let stretch = self.log_growth_run[0] + current[0];
        stretch.is_finite().then_some(stretch)
    }
}

/// The weights `(ω1, 1, ω2, 1)` of the energy norm of small free oscillations.
fn energy_weights(params: &Params) -> Vector4<f64> {
    Vector4::new(params.omega1, 1.0, params.omega2, 1.0)
}

/// Modified Gram–Schmidt: makes `vectors` orthonormal in place, in order, and returns the log
/// of each one's length after removing the earlier directions (`ln R_jj` of a QR
/// factorisation). Unused entries of the result are zero.
fn orthonormalise(vectors: &mut [Vector4<f64>]) -> [f64; 4] {
    let mut logs = [0.0; 4];
    for (j, log) in logs.iter_mut().enumerate().take(vectors.len()) {
        let (done, rest) = vectors.split_at_mut(j);
        let v = &mut rest[0];
        for q in done.iter() {
            *v -= *q * q.dot(v);
        }
        let length = v.norm();
        *v /= length;
        *log = length.ln();
    }
    logs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Params, PitchRoll, IC_A};
    use crate::simulation::{Observer, RunSpec, SectionCollector};

    fn free_decay(c1: f64, c2: f64) -> Run {
        RunSpec::paper(
            Params {
                c1,
                c2,
                f1: 0.0,
                f2: 0.0,
                ..Params::default()
            },
            State::new(0.01, 0.0, 0.01, 0.0),
        )
        .validate()
        .unwrap()
    }

    fn integrated<F: Flow>(run: &Run, mut flow: F) -> F {
        run.integrate(&mut flow, &mut (), None);
        flow
    }

    #[test]
    fn small_free_oscillations_decay_at_half_the_smaller_damping() {
        // Linearised at rest the two modes are damped oscillators, ẍ + c1·ẋ + x = 0 and
        // φ̈ + c2·φ̇ + ω2²·φ = 0, whose amplitudes decay as e^(−c1·t/2) and e^(−c2·t/2).
        for (c1, c2) in [(0.005, 0.005), (0.01, 0.005), (0.004, 0.008)] {
            let run = free_decay(c1, c2);
            let expected = -c1.min(c2) / 2.0;
            let flow = integrated(&run, LargestExponentFlow::for_run(&run));
            let lambda = flow.largest_exponent().unwrap();
            assert!(
                ((lambda - expected) / expected).abs() < 0.01,
                "c1 = {c1}, c2 = {c2}: exponent {lambda}, expected {expected}"
            );
            assert!((flow.averaging_start() - run.steady_start()).abs() <= run.spec().dt);
        }
    }

    #[test]
    fn model_state_follows_the_plain_flow_exactly() {
        let run = RunSpec {
            t_end: 200.0,
            ..RunSpec::paper(Params::default(), State::from(IC_A))
        }
        .validate()
        .unwrap();
        let mut tangent = ExponentSpectrumFlow::for_run(&run);
        let mut plain_sections = SectionCollector::new(0.0, 1000);
        let mut tangent_sections = SectionCollector::new(0.0, 1000);
        let a = run.simulate(&mut plain_sections, None);
        let b = run.integrate(&mut tangent, &mut tangent_sections, None);
        assert_eq!(a.last_state, b.last_state);
        let (plain_sections, tangent_sections) = (
            plain_sections.into_sections(),
            tangent_sections.into_sections(),
        );
        for (p, q) in plain_sections.iter().zip(&tangent_sections) {
            assert_eq!(p.state, q.state);
            assert!(p.running_exponent.is_none());
        }
        assert!(tangent_sections[0].running_exponent.is_none());
        assert!(tangent_sections[1].running_exponent.is_some());
    }

    /// Integrates the divergence of the flow, `tr J = −c1 − c2/(1+x)² − 2ẋ/(1+x)`, over the
    /// steady window by the trapezoidal rule.
    struct DivergenceAverage {
        system: PitchRoll,
        window_start: f64,
        last: Option<(f64, f64)>,
        integral: f64,
        first: f64,
    }

    impl Observer for DivergenceAverage {
        fn on_step(&mut self, _step: u64, t: f64, y: &State) {
            if t < self.window_start {
                return;
            }
            let trace = self.system.jacobian(t, y).trace();
            match self.last {
                Some((t0, tr0)) => self.integral += 0.5 * (trace + tr0) * (t - t0),
                None => self.first = t,
            }
            self.last = Some((t, trace));
        }
    }

    /// Runs the spectrum flow (with the divergence integrated alongside) and the
    /// largest-exponent flow; returns the spectrum, the mean divergence over the window and the
    /// Benettin exponent.
    fn spectrum_divergence_and_largest(run: &Run) -> ([f64; 4], f64, f64) {
        let mut divergence = DivergenceAverage {
            system: *run.system(),
            window_start: run.steady_start(),
            last: None,
            integral: 0.0,
            first: 0.0,
        };
        let mut flow = ExponentSpectrumFlow::for_run(run);
        run.integrate(&mut flow, &mut divergence, None);
        let mean_divergence = divergence.integral / (divergence.last.unwrap().0 - divergence.first);
        let largest = integrated(run, LargestExponentFlow::for_run(run))
            .largest_exponent()
            .unwrap();
        (flow.spectrum().unwrap(), mean_divergence, largest)
    }

    #[test]
    fn spectrum_sums_to_the_divergence_and_leads_with_the_largest_exponent() {
        // Chaotic motion (fig 5 in its steady window): the leading direction is well separated
        // (λ1 − λ2 ≈ 0.01), so QR's first vector and Benettin's single vector align during
        // the transient and give the same exponent (measured: equal to 1.7e-16).
        let fig5 = Params {
            omega2: 0.47,
            f1: 0.02,
            ..Params::default()
        };
        // Periodic motion (fig 3): the leading Floquet exponents are nearly equal (the
        // spectrum is about −0.0023, −0.0024, −0.0026, −0.0027), so the two vectors need not
        // align and their estimates differ by the finite-window ripple of vectors turning in
        // that plane: 1.3e-3 apart on the paper's 300-unit window, 4.5e-6 on a 6000-unit one.
        let fig3 = Params {
            omega2: 0.51,
            ..Params::default()
        };
        let cases = [
            (RunSpec::paper(fig5, State::from(IC_A)), 1e-15),
            (
                RunSpec {
                    t_end: 12_000.0,
                    steady_fraction: 0.5,
                    ..RunSpec::paper(fig3, State::from(IC_A))
                },
                1e-5,
            ),
        ];
        for (spec, tolerance) in cases {
            let run = spec.validate().unwrap();
            let (spectrum, mean_divergence, largest) = spectrum_divergence_and_largest(&run);
            let sum: f64 = spectrum.iter().sum();
            // Liouville: the volume of the tangent parallelepiped grows by the divergence.
            assert!(
                (sum - mean_divergence).abs() < 1e-6,
                "sum of {spectrum:?} = {sum}, mean divergence {mean_divergence}"
            );
            let damping = spec.params.c1 + spec.params.c2;
            assert!((sum + damping).abs() < 0.1 * damping, "{spectrum:?}");
            assert!(
                (largest - spectrum[0]).abs() < tolerance,
                "Benettin {largest}, QR {spectrum:?}"
            );
        }
    }
}
