//! Welch's estimate of a signal's power spectral density, in memory of one segment.
//!
//! The signal, sampled every Δ, is cut into segments of L samples overlapping by half; each
//! has its mean removed, is multiplied by the Hann window `w`, and transformed (`rustfft`, no
//! padding); its periodogram is `|X_k|²·Δ / (π Σw²)` at `Ω_k = 2πk/(LΔ)` for 0 < k < L/2
//! (half that at k = 0 and at L/2): the **one-sided density in angular frequency**, whose
//! integral `Σ_k S_k·ΔΩ` over 0 ≤ Ω ≤ π/Δ is the segment's windowed mean square — the
//! convention of the forcing spectrum S(Ω) (`crate::sea::spectrum`), so the two are drawn on
//! one axis. The periodograms are summed ([`Density`]), so that the sums of several signals
//! (realisations) pool by addition; their mean is Welch's estimate, whose resolution is the
//! Hann window's main lobe, about `4π/(LΔ)`.
//!
//! What the estimate estimates is the density seen through the window: of a stationary signal
//! of density S, the mean periodogram at Ω_k is `∫ S(Ω) K(Ω_k − Ω) dΩ` (and the image of the
//! negative frequencies, `K(Ω_k + Ω)`), with the window's kernel `K(ν) = Δ|W(ν)|²/(2π Σw²)`
//! ([`window_kernel`]), `W(ν) = Σₙ wₙ e^{−iνnΔ}` in closed form from Dirichlet's kernel. A
//! density narrower than the main lobe (a lightly damped resonance) is read as the kernel's
//! shape, its area kept.

use rustfft::{num_complex::Complex, Fft, FftPlanner};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// The sum of some segments' periodograms: add two to pool them.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Density {
    /// The segments summed.
    pub segments: u32,
    /// The sum of their one-sided densities, at bins 0 to L/2.
    pub sum: Vec<f64>,
}

impl Density {
    /// No segment, at `bins` bins.
    pub fn empty(bins: usize) -> Self {
        Self {
            segments: 0,
            sum: vec![0.0; bins],
        }
    }

    /// Adds `other`'s segments (of the same bins).
    pub fn add(&mut self, other: &Density) {
        self.segments += other.segments;
        for (a, b) in self.sum.iter_mut().zip(&other.sum) {
            *a += b;
        }
    }

    /// Welch's estimate: the mean periodogram (`None` with no segment).
    pub fn mean(&self) -> Option<Vec<f64>> {
        (self.segments > 0).then(|| {
            let n = f64::from(self.segments);
            self.sum.iter().map(|s| s / n).collect()
        })
    }
}

/// The angular frequencies of the bins of segments of `segment` samples `interval` apart:
/// `2πk/(LΔ)`, k = 0 to L/2.
pub fn frequencies(segment: usize, interval: f64) -> Vec<f64> {
    (0..=segment / 2)
        .map(|k| TAU * k as f64 / (segment as f64 * interval))
        .collect()
}

/// The Hann window's kernel `K(ν) = Δ|W(ν)|²/(2π Σw²)` of segments of `segment` samples
/// `interval` apart (see the module's documentation): its integral over a period `2π/Δ` is 1.
pub fn window_kernel(segment: usize, interval: f64, nu: f64) -> f64 {
    let l = segment as f64;
    // Σₙ e^{−iνnΔ}, n = 0 … L − 1.
    let dirichlet = |nu: f64| {
        let half = 0.5 * nu * interval;
        let ratio = if half.sin().abs() < 1e-12 {
            l * (l * half).cos() / half.cos()
        } else {
            (l * half).sin() / half.sin()
        };
        Complex::from_polar(ratio, -(l - 1.0) * half)
    };
    let shift = TAU / (l * interval);
    // The periodic Hann window, 1/2 − (e^{2πin/L} + e^{−2πin/L})/4.
    let w = dirichlet(nu) * 0.5 - (dirichlet(nu - shift) + dirichlet(nu + shift)) * 0.25;
    // Σw² = 3L/8.
    interval * w.norm_sqr() / (TAU * 0.375 * l)
}

/// Welch's estimator at work on one signal: the samples of the segment being filled. Its
/// segments overlap by half, are Hann-windowed with their mean removed, and give one-sided
/// densities in angular frequency, `|X_k|²·Δ / (π Σw²)` at `Ω_k = 2πk/(LΔ)` (halved at
/// k = 0 and L/2), whose sum times the bin width is the segment's windowed mean square; what
/// they estimate is the density seen through [`window_kernel`].
pub struct Welch {
    fft: Arc<dyn Fft<f64>>,
    window: Arc<[f64]>,
    /// `Δ / (π Σw²)`: a periodogram's scale.
    scale: f64,
    samples: Vec<f64>,
    density: Density,
}

impl std::fmt::Debug for Welch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Welch")
            .field("segment", &self.window.len())
            .field("segments", &self.density.segments)
            .finish_non_exhaustive()
    }
}

impl Welch {
    /// An estimator on segments of `segment` samples, `interval` apart.
    ///
    /// # Panics
    ///
    /// If `segment` is odd or below 4 (a caller's constant, not an input).
    pub fn new(segment: usize, interval: f64) -> Self {
        assert!(
            segment >= 4 && segment.is_multiple_of(2),
            "an even segment of 4 or more"
        );
        let window: Arc<[f64]> = (0..segment)
            .map(|i| 0.5 - 0.5 * (TAU * i as f64 / segment as f64).cos())
            .collect();
        let power: f64 = window.iter().map(|w| w * w).sum();
        Self {
            fft: FftPlanner::new().plan_fft_forward(segment),
            scale: interval / (PI * power),
            window,
            samples: Vec::with_capacity(segment),
            density: Density::empty(segment / 2 + 1),
        }
    }

    /// Adds the next sample; a full segment is transformed and the next starts half way
    /// through it.
    pub fn push(&mut self, value: f64) {
        self.samples.push(value);
        let segment = self.window.len();
        if self.samples.len() == segment {
            self.add_segment();
            self.samples.drain(..segment / 2);
        }
    }

    /// The periodograms of the segments completed (a last, partial one is left out).
    pub fn finish(self) -> Density {
        self.density
    }

    fn add_segment(&mut self) {
        let n = self.samples.len();
        let mean = self.samples.iter().sum::<f64>() / n as f64;
        let mut buffer: Vec<Complex<f64>> = self
            .samples
            .iter()
            .zip(self.window.iter())
            .map(|(s, w)| Complex::new(w * (s - mean), 0.0))
            .collect();
        self.fft.process(&mut buffer);
        let half = n / 2;
        for (k, (sum, c)) in self.density.sum.iter_mut().zip(&buffer).enumerate() {
            let edge = if k == 0 || k == half { 0.5 } else { 1.0 };
            *sum += edge * self.scale * c.norm_sqr();
        }
        self.density.segments += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Welch's estimate of a signal sampled at `interval`, on segments of `segment`.
    fn estimate(
        signal: impl Fn(f64) -> f64,
        samples: usize,
        segment: usize,
        interval: f64,
    ) -> Vec<f64> {
        let mut welch = Welch::new(segment, interval);
        for n in 0..samples {
            welch.push(signal(n as f64 * interval));
        }
        welch.finish().mean().unwrap()
    }

    /// A flat spectrum S0 over [1, 2] (400 tones of random phase, `a = √(2 S0 δ)`) reads as S0
    /// inside the band, to the estimate's scatter, and its integral is the variance.
    #[test]
    fn a_flat_band_reads_as_its_density_and_integrates_to_its_variance() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let (s0, tones) = (0.3, 400);
        let delta = 1.0 / tones as f64;
        let components: Vec<(f64, f64)> = (0..tones)
            .map(|i| (1.0 + (i as f64 + 0.5) * delta, TAU * rng.random::<f64>()))
            .collect();
        let amplitude = (2.0 * s0 * delta).sqrt();
        let signal = |t: f64| {
            components
                .iter()
                .map(|&(w, e)| amplitude * (w * t + e).cos())
                .sum::<f64>()
        };
        let (segment, interval) = (256, 0.25);
        let density = estimate(signal, 64 * 256, segment, interval);
        let omega = frequencies(segment, interval);
        let bin = omega[1];
        let inside: Vec<f64> = omega
            .iter()
            .zip(&density)
            .filter(|(w, _)| (1.1..=1.9).contains(*w))
            .map(|(_, s)| *s)
            .collect();
        let mean = inside.iter().sum::<f64>() / inside.len() as f64;
        assert!((mean / s0 - 1.0).abs() < 0.03, "{mean} against {s0}");
        assert!(
            inside.iter().all(|s| (s / s0 - 1.0).abs() < 0.3),
            "{inside:?}"
        );
        // Five bins or more outside the band (beyond the window's leakage), nothing; but for
        // the two lowest bins, where removing each segment's mean leaves the window's own lobe.
        let outside = omega
            .iter()
            .zip(&density)
            .skip(2)
            .filter(|(w, _)| **w < 0.5 || **w > 2.5)
            .map(|(_, s)| *s)
            .fold(0.0, f64::max);
        assert!(outside < 1e-3 * s0, "{outside}");
        // ∫S dΩ = the variance, S0 over a band of width 1.
        let variance: f64 = density.iter().sum::<f64>() * bin;
        assert!((variance / s0 - 1.0).abs() < 0.02, "{variance}");
    }

    /// A sinusoid of amplitude a: its peak's integral is a²/2, at its frequency.
    #[test]
    fn a_sinusoids_power_is_half_its_amplitude_squared_at_its_frequency() {
        let (segment, interval) = (512, 0.1);
        let omega = frequencies(segment, interval);
        let at = omega[40] + 0.3 * omega[1];
        let density = estimate(
            |t| 0.7 * (at * t + 0.4).cos() + 5.0,
            20 * 512,
            segment,
            interval,
        );
        let power: f64 = density.iter().sum::<f64>() * omega[1];
        assert!((power / (0.5 * 0.49) - 1.0).abs() < 2e-3, "{power}");
        let peak = (0..density.len())
            .max_by(|&a, &b| density[a].total_cmp(&density[b]))
            .unwrap();
        assert!(peak == 40, "{peak}");
    }

    /// The kernel's closed form is the window's transform summed term by term, and integrates
    /// to 1 over a period.
    #[test]
    fn the_window_kernel_is_the_hann_windows_transform() {
        let (segment, interval) = (64, 0.3);
        let window: Vec<f64> = (0..segment)
            .map(|i| 0.5 - 0.5 * (TAU * i as f64 / segment as f64).cos())
            .collect();
        let power: f64 = window.iter().map(|w| w * w).sum();
        assert!((power - 0.375 * segment as f64).abs() < 1e-12);
        let bin = TAU / (segment as f64 * interval);
        for nu in [
            0.0,
            0.01,
            bin,
            1.5 * bin,
            2.0 * bin,
            3.7,
            -0.4,
            TAU / interval,
        ] {
            let sum: Complex<f64> = window
                .iter()
                .enumerate()
                .map(|(n, w)| Complex::from_polar(*w, -nu * n as f64 * interval))
                .sum();
            let direct = interval * sum.norm_sqr() / (TAU * power);
            let closed = window_kernel(segment, interval, nu);
            assert!(
                (closed - direct).abs() < 1e-12 * direct.max(1e-3),
                "ν = {nu}: {closed} against {direct}"
            );
        }
        // Over a period, by the rectangle rule on a fine grid (exact for a trigonometric
        // polynomial of lower degree).
        let period = TAU / interval;
        let n = 4 * segment;
        let integral: f64 = (0..n)
            .map(|i| window_kernel(segment, interval, i as f64 * period / n as f64))
            .sum::<f64>()
            * period
            / n as f64;
        assert!((integral - 1.0).abs() < 1e-12, "{integral}");
    }

    #[test]
    fn densities_pool_by_addition_and_a_partial_segment_is_left_out() {
        let mut welch = Welch::new(8, 1.0);
        for n in 0..11 {
            welch.push((n as f64).sin());
        }
        // Segments at samples 0–7 and 4–11: the second is not full.
        let one = welch.finish();
        assert_eq!(one.segments, 1);
        let mut pooled = Density::empty(5);
        assert_eq!(pooled.mean(), None);
        pooled.add(&one);
        pooled.add(&one);
        assert_eq!(pooled.segments, 2);
        assert_eq!(pooled.mean().unwrap(), one.mean().unwrap());
        assert_eq!(
            frequencies(8, 0.5),
            vec![0.0, TAU / 4.0, TAU / 2.0, TAU * 0.75, TAU]
        );
    }
}
