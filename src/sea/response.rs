//! Pitch's linear response to a sea: the closed forms a study checks itself against.
//!
//! On the no-roll plane (φ = φ̇ = 0, invariant when nothing forces roll) both models' pitch is
//! the damped linear oscillator `ẍ + c1·ẋ + ω1²·x = f(t)`, whose transfer function is
//!
//! ```text
//! H(Ω) = 1 / (ω1² − Ω² + i·c1·Ω).
//! ```
//!
//! Driven by a sea `f(t) = Σᵢ aᵢ cos(Ωᵢ t + εᵢ)` it has one stationary motion,
//! `x(t) = Σᵢ Re(aᵢ H(Ωᵢ) e^{i(Ωᵢ t + εᵢ)})`, with no transient when started on it
//! ([`PitchResponse::stationary_state`]); its variance is `Σᵢ aᵢ²|H(Ωᵢ)|²/2`, and over the
//! realisations of a sea state whose frequencies are drawn uniformly in their bins its
//! expectation is exactly `m0x = ∫ |H|² S dΩ` over the band (and `m2x = ∫ Ω²|H|² S dΩ` that
//! of ẋ). Rice's formula then gives the rate of zero upcrossings of a Gaussian x,
//! `ν0 = √(m2x/m0x) / 2π`.
//!
//! The integrals are by composite Gauss–Legendre quadrature on panels of at most a hundredth
//! of the peak frequency, graded geometrically towards ω1, where `|H|²` peaks over a width of
//! about c1 (0.005 in the paper: narrower than the spectrum's peak by a factor of ten). They
//! are tested against the closed forms of white noise's response (`∫₀^∞ |H|² dΩ = π/(2 c1
//! ω1²)`, `∫₀^∞ Ω²|H|² dΩ = π/(2 c1)`) and against halved panels.

use super::realisation::{Sea, SeaState, Spacing};
use super::spectrum::{gauss_legendre, Spectrum};
use crate::model::Params;
use nalgebra::Complex;
use std::f64::consts::TAU;

/// The widest quadrature panel, in units of the spectrum's peak frequency.
const PANEL: f64 = 0.01;
/// The narrowest panel about ω1, in units of c1/2, the half width of `|H|²`'s peak.
const NARROWEST: f64 = 1.0 / 64.0;

/// Pitch's linear response on the no-roll plane, `ẍ + c1·ẋ + ω1²·x = f(t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchResponse {
    /// The pitch damping c1.
    pub c1: f64,
    /// The pitch natural frequency ω1.
    pub omega1: f64,
}

/// The variances of pitch and of its rate in a sea: the response spectrum's moments of order
/// 0 and 2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ResponseMoments {
    /// The variance of x, m0x.
    pub variance: f64,
    /// The variance of ẋ, m2x.
    pub rate_variance: f64,
}

impl ResponseMoments {
    /// Rice's rate of zero upcrossings of a Gaussian x, `√(m2x/m0x) / 2π`.
    pub fn rice_rate(&self) -> f64 {
        (self.rate_variance / self.variance).sqrt() / TAU
    }
}

impl PitchResponse {
    /// The response of the model at `params` (its c1 and ω1).
    pub fn of(params: &Params) -> Self {
        Self {
            c1: params.c1,
            omega1: params.omega1,
        }
    }

    /// The transfer function `H(Ω) = 1/(ω1² − Ω² + i·c1·Ω)` from force to x.
    pub fn transfer(&self, omega: f64) -> Complex<f64> {
        Complex::new(self.omega1 * self.omega1 - omega * omega, self.c1 * omega).inv()
    }

    /// `|H(Ω)|²`.
    pub fn gain(&self, omega: f64) -> f64 {
        self.transfer(omega).norm_sqr()
    }

    /// `(x, ẋ)` at t = 0 of the stationary response to `sea`'s force on pitch: a run started
    /// there (on the no-roll plane) has no transient.
    pub fn stationary_state(&self, sea: &Sea) -> (f64, f64) {
        sea.components().iter().fold((0.0, 0.0), |(x, xd), c| {
            let z = self.transfer(c.omega) * Complex::from_polar(c.amplitude, c.phase);
            (x + z.re, xd - c.omega * z.im)
        })
    }

    /// The expected variances of x and ẋ over the realisations of `state` (their amplitudes
    /// deterministic or Rayleigh alike): `∫ |H|² S` and `∫ Ω²|H|² S` over the band when the
    /// frequencies are drawn in their bins; the sums `Σ |H(Ωᵢ)|² S(Ωᵢ) ΔΩ` (and with Ωᵢ²) at
    /// the bins' centres when they are fixed there. `None` when they are infinite: undamped
    /// pitch (c1 = 0) with ω1 in the band.
    pub fn expected(&self, state: &SeaState) -> Option<ResponseMoments> {
        let flat = |_: f64| 1.0;
        Some(ResponseMoments {
            variance: self.expected_moment(state, 0, f64::INFINITY, &flat)?,
            rate_variance: self.expected_moment(state, 2, f64::INFINITY, &flat)?,
        })
    }

    /// The expected `∫ |H|² S(Ω) k(Ω) dΩ` over the realisations of `state`, as
    /// [`PitchResponse::expected`] makes the variance (a quadrature over the band, on panels
    /// at most `panel` wide, or the sum over the bins' centres): the response's density seen
    /// through a kernel `k` — a window's, for what a Welch estimate of pitch should read.
    /// `None` as for [`PitchResponse::expected`].
    pub fn expected_through(
        &self,
        state: &SeaState,
        panel: f64,
        kernel: &dyn Fn(f64) -> f64,
    ) -> Option<f64> {
        self.expected_moment(state, 0, panel, kernel)
    }

    /// The expected `∫ Ω^order |H|² S(Ω) k(Ω) dΩ` over the realisations of `state`, on panels
    /// at most `panel` wide (and a hundredth of the peak frequency), or summed over the bins'
    /// centres; `None` when infinite.
    fn expected_moment(
        &self,
        state: &SeaState,
        order: i32,
        panel: f64,
        kernel: &dyn Fn(f64) -> f64,
    ) -> Option<f64> {
        let (lo, hi) = state.band();
        if !(self.c1 > 0.0 || self.omega1 < lo || self.omega1 > hi) {
            return None;
        }
        let spectrum = state.spectrum();
        Some(match state.spec().spacing {
            Spacing::Equal => state
                .bin_edges()
                .windows(2)
                .map(|bin| {
                    let omega = 0.5 * (bin[0] + bin[1]);
                    omega.powi(order)
                        * (self.gain(omega)
                            * spectrum.density(omega)
                            * (bin[1] - bin[0])
                            * kernel(omega))
                })
                .sum(),
            Spacing::EqualEnergyJitter | Spacing::Jitter => {
                let peak = spectrum.jonswap().peak;
                self.integral(
                    &|omega| spectrum.density(omega) * kernel(omega),
                    order,
                    lo,
                    hi,
                    panel.min(PANEL * peak),
                    &[peak],
                )
            }
        })
    }

    /// `∫ |H|² S dΩ` and `∫ Ω²|H|² S dΩ` over the band [lo, hi].
    pub fn band_moments(&self, spectrum: &Spectrum, lo: f64, hi: f64) -> ResponseMoments {
        let panel = PANEL * spectrum.jonswap().peak;
        let breaks = [spectrum.jonswap().peak];
        let density = |omega: f64| spectrum.density(omega);
        ResponseMoments {
            variance: self.integral(&density, 0, lo, hi, panel, &breaks),
            rate_variance: self.integral(&density, 2, lo, hi, panel, &breaks),
        }
    }

    /// `∫_lo^hi Ω^order |H|² density dΩ` on panels at most `panel` wide, split at `breaks`
    /// (where the density has a kink) and graded geometrically towards ω1.
    fn integral(
        &self,
        density: &dyn Fn(f64) -> f64,
        order: i32,
        lo: f64,
        hi: f64,
        panel: f64,
        breaks: &[f64],
    ) -> f64 {
        let mut edges: Vec<f64> = vec![lo, hi, self.omega1];
        edges.extend_from_slice(breaks);
        let half_width = 0.5 * self.c1;
        if half_width > 0.0 {
            let mut offset = NARROWEST * half_width;
            while offset < panel {
                edges.extend([self.omega1 - offset, self.omega1 + offset]);
                offset *= 2.0;
            }
        }
        edges.retain(|&e| (lo..=hi).contains(&e));
        edges.sort_by(f64::total_cmp);
        edges.dedup();
        edges
            .windows(2)
            .map(|piece| {
                let panels = ((piece[1] - piece[0]) / panel).ceil().max(1.0) as usize;
                gauss_legendre(piece[0], piece[1], panels, |omega| {
                    omega.powi(order) * self.gain(omega) * density(omega)
                })
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sea::{Jonswap, SeaSpec};

    const PAPER: PitchResponse = PitchResponse {
        c1: 0.005,
        omega1: 1.0,
    };

    /// White noise's response over [0, L]: the closed forms over (0, ∞) less their tails past
    /// L, `∫_L^∞ |H|² = 1/(3L³) + b/(5L⁵) + (b² − ω1⁴)/(7L⁷) + …` with b = 2ω1² − c1²
    /// (and with Ω² the same series one power lower), to 1e-12 at L = 50.
    #[test]
    fn white_noise_has_its_closed_form_response() {
        for response in [
            PAPER,
            PitchResponse {
                c1: 0.03,
                omega1: 1.3,
            },
        ] {
            let (c, w) = (response.c1, response.omega1);
            let b = 2.0 * w * w - c * c;
            let d = b * b - w.powi(4);
            let l: f64 = 50.0;
            let flat = |_: f64| 1.0;
            let variance = response.integral(&flat, 0, 0.0, l, 0.01, &[]);
            let expected = std::f64::consts::PI / (2.0 * c * w * w)
                - (1.0 / (3.0 * l.powi(3)) + b / (5.0 * l.powi(5)) + d / (7.0 * l.powi(7)));
            assert!(
                (variance / expected - 1.0).abs() < 1e-12,
                "{variance} against {expected}"
            );
            let rate = response.integral(&flat, 2, 0.0, l, 0.01, &[]);
            let expected = std::f64::consts::PI / (2.0 * c)
                - (1.0 / l + b / (3.0 * l.powi(3)) + d / (5.0 * l.powi(5)));
            assert!(
                (rate / expected - 1.0).abs() < 1e-11,
                "{rate} against {expected}"
            );
        }
    }

    #[test]
    fn a_jonswap_response_does_not_move_when_the_panels_are_halved() {
        for peak in [0.8, 1.0, 1.04, 2.0] {
            let spectrum = Jonswap::standard(0.02, peak).unwrap().spectrum().unwrap();
            let (lo, hi) = (0.5 * peak, 4.0 * peak);
            let moments = PAPER.band_moments(&spectrum, lo, hi);
            let density = |omega: f64| spectrum.density(omega);
            for (order, value) in [(0, moments.variance), (2, moments.rate_variance)] {
                let halved = PAPER.integral(&density, order, lo, hi, 0.5 * PANEL * peak, &[peak]);
                assert!(
                    (value / halved - 1.0).abs() < 1e-12,
                    "peak {peak}, order {order}: {value} against {halved}"
                );
            }
        }
    }

    /// The expectation over a state's realisations is the average of their variances: the
    /// quadrature against 4000 realisations' `Σ aᵢ²|H(Ωᵢ)|²/2`, within 4 standard errors.
    #[test]
    fn the_expected_variance_is_the_realisations_mean() {
        for spacing in [Spacing::EqualEnergyJitter, Spacing::Jitter, Spacing::Equal] {
            let state = SeaSpec {
                spacing,
                ..SeaSpec::new(Jonswap::standard(0.02, 1.02).unwrap())
            }
            .validate()
            .unwrap();
            let expected = PAPER.expected(&state).unwrap();
            let n = 4000;
            let variances: Vec<f64> = (0..n)
                .map(|r| {
                    let sea = state.realisation(r);
                    sea.components()
                        .iter()
                        .map(|c| 0.5 * c.amplitude * c.amplitude * PAPER.gain(c.omega))
                        .sum()
                })
                .collect();
            let mean = variances.iter().sum::<f64>() / n as f64;
            let sd =
                (variances.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
            let error = sd / (n as f64).sqrt();
            if spacing == Spacing::Equal {
                // The bins' frequencies are fixed: every realisation has the same variance.
                assert!((mean / expected.variance - 1.0).abs() < 1e-12);
            } else {
                assert!(
                    (mean - expected.variance).abs() < 4.0 * error,
                    "{spacing:?}: {mean} ± {error} against {}",
                    expected.variance
                );
            }
        }
    }

    /// Through a kernel of 1, the variance; through a window's kernel (summed over its
    /// bins), the variance again: the window keeps the area.
    #[test]
    fn a_density_seen_through_a_kernel_keeps_its_variance() {
        for spacing in [Spacing::EqualEnergyJitter, Spacing::Equal] {
            let state = SeaSpec {
                spacing,
                ..SeaSpec::new(Jonswap::standard(0.02, 1.02).unwrap())
            }
            .validate()
            .unwrap();
            let variance = PAPER.expected(&state).unwrap().variance;
            let flat = PAPER.expected_through(&state, 1.0, &|_| 1.0).unwrap();
            assert!((flat / variance - 1.0).abs() < 1e-13, "{spacing:?}");
            let (segment, interval) = (512, 0.38);
            let bin = TAU / (segment as f64 * interval);
            let seen: f64 = (0..=segment / 2)
                .map(|k| {
                    let at = k as f64 * bin;
                    PAPER
                        .expected_through(&state, bin / 8.0, &|w| {
                            crate::analysis::window_kernel(segment, interval, at - w)
                                + crate::analysis::window_kernel(segment, interval, at + w)
                        })
                        .unwrap()
                })
                .sum::<f64>()
                * bin;
            assert!(
                (seen / variance - 1.0).abs() < 1e-3,
                "{spacing:?}: {seen} against {variance}"
            );
        }
    }

    #[test]
    fn the_stationary_state_is_the_response_at_t_zero() {
        let state = SeaSpec::new(Jonswap::standard(0.02, 1.04).unwrap())
            .validate()
            .unwrap();
        let sea = state.realisation(5);
        let (x, xd) = PAPER.stationary_state(&sea);
        // x(t) = Σ aᵢ|H| cos(Ωᵢt + εᵢ + arg H), ẋ its derivative, at t = 0.
        let (mut x_sum, mut xd_sum) = (0.0, 0.0);
        for c in sea.components() {
            let h = PAPER.transfer(c.omega);
            x_sum += c.amplitude * h.norm() * (c.phase + h.arg()).cos();
            xd_sum -= c.amplitude * h.norm() * c.omega * (c.phase + h.arg()).sin();
        }
        assert!((x - x_sum).abs() < 1e-12 && (xd - xd_sum).abs() < 1e-12);
    }

    #[test]
    fn undamped_pitch_resonant_in_the_band_has_no_finite_variance() {
        let state = SeaSpec::new(Jonswap::standard(0.02, 1.04).unwrap())
            .validate()
            .unwrap();
        let undamped = PitchResponse { c1: 0.0, ..PAPER };
        assert_eq!(undamped.expected(&state), None);
        let above = PitchResponse {
            c1: 0.0,
            omega1: 5.0,
        };
        assert!(above.expected(&state).unwrap().variance > 0.0);
    }

    /// Rice's rate of a narrow-band response near ω1 is ω1/2π.
    #[test]
    fn rices_rate_is_the_square_root_of_the_moments_ratio() {
        let moments = ResponseMoments {
            variance: 2.0,
            rate_variance: 8.0,
        };
        assert_eq!(moments.rice_rate(), 2.0 / TAU);
        let state = SeaSpec::new(Jonswap::standard(0.02, 1.0).unwrap())
            .validate()
            .unwrap();
        let rate = PAPER.expected(&state).unwrap().rice_rate();
        assert!((rate * TAU - 1.0).abs() < 0.01, "{}", rate * TAU);
    }
}
