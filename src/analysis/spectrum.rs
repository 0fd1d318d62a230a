//! Dominant frequencies and amplitude spectra of pitch `x(t)` and roll `φ(t)` over the steady
//! window.
//!
//! Each signal has its mean removed, is multiplied by a Hann window, zero-padded to a power of
//! two at least twice its length and Fourier transformed (`rustfft`). The dominant frequency is
//! the highest bin above the window's zero-frequency lobe, refined by fitting a parabola to
//! the logarithm of the three amplitudes around it (Gaussian interpolation). On the paper's
//! window (300 time units sampled every 0.01) the bins are 2π/300 ≈ 0.021 apart before
//! padding, and the refined peak of a pure sinusoid between 0.15 and 1 is within 1.5·10⁻⁴
//! relative of the true frequency (see the tests), far inside the 0.5 % required.
//!
//! All frequencies are angular, in the same units as the excitation frequency Ω.

use crate::model::{State, PHI, X};
use crate::simulation::Observer;
use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::TAU;

/// Below this largest deviation from its mean over the window (radians for φ, spring
/// extensions for x), a signal counts as at rest and its frequency is reported as `0.0`. The
/// same number decides [`crate::analysis::regime`]'s `roll_excited` (on the roll amplitude
/// `a2`) and is the absolute floor below which sections count as the same point.
///
/// When roll is not excited, φ still decays from its initial value at about the roll
/// damping rate. In the calibration sweep described in [`crate::analysis::regime`], the 126
/// runs whose roll has died out by T = 30 000 still had a2 of median 8·10⁻⁵ at T = 3000
/// (7·10⁻⁵ at ω2 = 0.46, IC B), at most 6.5·10⁻⁴ in 124 of them; the other two (ω2 = 0.555,
/// f1 = 0.006, close to the parametric threshold) decay slowly and still had 3.3·10⁻³ and
/// 3.7·10⁻³, so they count as excited in that window. The 286 runs with roll excited had
/// a2 ≥ 0.062.
pub const QUIET_AMPLITUDE: f64 = 1e-3;

/// Fewest samples in the window for a spectrum to be computed.
pub const MIN_SAMPLES: usize = 64;

/// The dominant angular frequencies of pitch and roll over the steady window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Frequencies {
    /// Dominant angular frequency of the pitch `x`, or `0.0` if pitch is at rest
    /// (see [`QUIET_AMPLITUDE`]).
    pub x: f64,
    /// Dominant angular frequency of the roll `φ`, or `0.0` if roll is at rest
    /// (see [`QUIET_AMPLITUDE`]).
    pub phi: f64,
}

/// Amplitude spectra of pitch and roll over the steady window, from zero up to a chosen
/// highest frequency.
///
/// A sinusoid of amplitude `a` at a bin's frequency shows as a peak of height `a`. The bins
/// are those of the zero-padded transform, `2π / (padded length · dt)` apart: about 0.0096 on
/// the paper's window, 326 bins up to 3Ω.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spectra {
    /// Angular frequency of each bin, in the units of Ω.
    pub omega: Vec<f64>,
    /// Amplitude of the pitch `x` at each bin.
    pub x: Vec<f64>,
    /// Amplitude of the roll `φ` at each bin.
    pub phi: Vec<f64>,
}

/// An [`Observer`] that records `x` and `φ` at every step of the steady window.
///
/// Only samples on the regular grid `t = n·dt` are kept, so a shortened last step (when
/// `t_end` is not a multiple of `dt`) is left out.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadySignal {
    window_start: f64,
    dt: f64,
    first: Option<f64>,
    x: Vec<f64>,
    phi: Vec<f64>,
}

impl SteadySignal {
    /// Records the steps at or after `window_start`, which are `dt` apart.
    pub fn new(window_start: f64, dt: f64) -> Self {
        Self {
            window_start,
            dt,
            first: None,
            x: Vec::new(),
            phi: Vec::new(),
        }
    }

    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// `true` when nothing has been recorded.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The dominant frequencies and the amplitude spectra up to `highest` (angular). `None`
    /// when the window holds fewer than [`MIN_SAMPLES`] samples.
    pub fn analyse(&self, highest: f64) -> Option<(Frequencies, Spectra)> {
        if self.len() < MIN_SAMPLES {
            return None;
        }
        let padded = (2 * self.len()).next_power_of_two();
        let bin = TAU / (padded as f64 * self.dt);
        let mut planner = FftPlanner::new();
        let fft = planner.plan_fft_forward(padded);
        let x = amplitude_spectrum(&self.x, padded, fft.as_ref());
        let phi = amplitude_spectrum(&self.phi, padded, fft.as_ref());
        // The Hann window's zero-frequency lobe spans two unpadded bins.
        let lowest = 2 * padded.div_ceil(self.len()) + 1;
        let frequency = |samples: &[f64], amplitudes: &[f64]| {
            if deviation(samples) < QUIET_AMPLITUDE {
                0.0
            } else {
                dominant_bin(amplitudes, lowest) * bin
            }
        };
        let frequencies = Frequencies {
            x: frequency(&self.x, &x),
            phi: frequency(&self.phi, &phi),
        };
        let shown = ((highest / bin).floor() as usize + 1).min(padded / 2);
        let spectra = Spectra {
            omega: (0..shown).map(|k| k as f64 * bin).collect(),
            x: x[..shown].to_vec(),
            phi: phi[..shown].to_vec(),
        };
        Some((frequencies, spectra))
    }
}

impl Observer for SteadySignal {
    fn on_step(&mut self, _step: u64, t: f64, y: &State) {
        if t < self.window_start {
            return;
        }
        let first = *self.first.get_or_insert(t);
        let expected = first + self.len() as f64 * self.dt;
        if (t - expected).abs() <= 1e-3 * self.dt {
            self.x.push(y[X]);
            self.phi.push(y[PHI]);
        }
    }
}

/// The largest deviation of the samples from their mean.
fn deviation(samples: &[f64]) -> f64 {
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    samples.iter().map(|s| (s - mean).abs()).fold(0.0, f64::max)
}

/// The amplitude spectrum (bins `0 ..= padded/2`) of the mean-removed, Hann-windowed samples,
/// zero-padded to `padded`, scaled so that a sinusoid of amplitude `a` peaks at `a`.
fn amplitude_spectrum(samples: &[f64], padded: usize, fft: &dyn rustfft::Fft<f64>) -> Vec<f64> {
    let n = samples.len();
    let mean = samples.iter().sum::<f64>() / n as f64;
    let hann = |i: usize| 0.5 - 0.5 * (TAU * i as f64 / (n - 1) as f64).cos();
    let mut buffer = vec![Complex::new(0.0, 0.0); padded];
    let mut window_sum = 0.0;
    for (i, (b, s)) in buffer.iter_mut().zip(samples).enumerate() {
        let w = hann(i);
        window_sum += w;
        b.re = w * (s - mean);
    }
    fft.process(&mut buffer);
    buffer[..=padded / 2]
        .iter()
        .map(|c| 2.0 * c.norm() / window_sum)
        .collect()
}

/// The position, in (fractional) bins, of the highest amplitude at or above bin `lowest`,
/// refined by a parabola through the logarithms of it and its two neighbours.
fn dominant_bin(amplitudes: &[f64], lowest: usize) -> f64 {
    let last = amplitudes.len() - 2;
    let lowest = lowest.clamp(1, last);
    let k = (lowest..=last)
        .max_by(|&a, &b| amplitudes[a].total_cmp(&amplitudes[b]))
        .unwrap_or(lowest);
    let (left, centre, right) = (
        amplitudes[k - 1].ln(),
        amplitudes[k].ln(),
        amplitudes[k + 1].ln(),
    );
    let curvature = left - 2.0 * centre + right;
    let offset = if curvature < 0.0 && curvature.is_finite() {
        (0.5 * (left - right) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    k as f64 + offset
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(signal: impl Fn(f64) -> (f64, f64), samples: usize, dt: f64) -> SteadySignal {
        let mut recorder = SteadySignal::new(0.0, dt);
        for n in 0..samples {
            let t = n as f64 * dt;
            let (x, phi) = signal(t);
            recorder.on_step(n as u64, t, &State::new(x, 0.0, phi, 0.0));
        }
        recorder
    }

    #[test]
    fn finds_the_frequency_and_amplitude_of_pure_sinusoids() {
        // The paper's window: 300 time units every 0.01. Frequencies on and between bins.
        let mut worst: f64 = 0.0;
        for i in 0..40 {
            let omega = 0.3 + 0.0173 * i as f64;
            let rec = record(
                |t| {
                    (
                        0.05 * (omega * t + 0.3).cos() + 0.01,
                        0.2 * (0.5 * omega * t - 1.0).sin(),
                    )
                },
                30_000,
                0.01,
            );
            let (freq, spectra) = rec.analyse(3.0).unwrap();
            worst = worst
                .max((freq.x / omega - 1.0).abs())
                .max((freq.phi / (0.5 * omega) - 1.0).abs());
            let peak = spectra.x.iter().cloned().fold(0.0, f64::max);
            assert!((peak / 0.05 - 1.0).abs() < 0.05, "ω = {omega}: peak {peak}");
            assert_eq!(spectra.omega.len(), spectra.phi.len());
            assert!(*spectra.omega.last().unwrap() <= 3.0);
        }
        // Measured: 1.5·10⁻⁴ at worst (the lowest roll frequencies, nearest the mirror image).
        assert!(worst < 5e-4, "worst relative error {worst}");
    }

    #[test]
    fn a_signal_at_rest_has_frequency_zero() {
        let rec = record(|t| (0.05 * t.cos(), 1e-5 * (0.5 * t).cos()), 10_000, 0.01);
        let (freq, _) = rec.analyse(3.0).unwrap();
        assert_eq!(freq.phi, 0.0);
        assert!((freq.x - 1.0).abs() < 1e-3);
        let silent = record(|_| (0.0, 0.0), 1000, 0.01);
        let (freq, spectra) = silent.analyse(3.0).unwrap();
        assert_eq!((freq.x, freq.phi), (0.0, 0.0));
        assert!(spectra.x.iter().all(|a| *a == 0.0));
    }

    #[test]
    fn too_short_a_window_gives_nothing() {
        assert!(record(|t| (t.cos(), 0.0), 10, 0.01).analyse(3.0).is_none());
    }
}
