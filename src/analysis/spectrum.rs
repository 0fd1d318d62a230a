//! Dominant frequencies and amplitude spectra of pitch `x(t)` and roll `φ(t)` over the steady
//! window, in memory that does not grow with the window.
//!
//! A window of at most [`SEGMENT`] samples (the paper's 300 time units at dt = 0.01 hold
//! 30 000) is transformed whole: mean removed, Hann window, zero padding to a power of two at
//! least twice its length, FFT (`rustfft`). A longer window is cut into segments of [`SEGMENT`]
//! samples overlapping by half, each transformed the same way (padded to `2·SEGMENT`), and their
//! power spectra averaged (Welch's method): the bins are then `2π / (2·SEGMENT·dt)` apart
//! (0.0096 rad per time unit at dt = 0.01) and the resolution is that of one segment,
//! `SEGMENT·dt` = 327.68 time units at dt = 0.01, however long the window. The dominant
//! frequency is the highest bin above the window's zero-frequency lobe, refined by a parabola
//! through the logarithms of the three amplitudes around it (Gaussian interpolation); a pure
//! sinusoid's is found to 1.5·10⁻⁴ (see the tests and `docs/CALIBRATION.md`).
//!
//! All frequencies are angular, in the same units as the excitation frequency Ω.

use super::regime::QUIET_AMPLITUDE;
use crate::model::{State, PHI, X};
use crate::simulation::Observer;
use rustfft::{num_complex::Complex, Fft, FftPlanner};
use std::f64::consts::TAU;
use std::sync::Arc;

/// Fewest samples in the window for a spectrum to be computed.
pub const MIN_SAMPLES: usize = 64;

/// Samples per segment: a window longer than this is analysed by averaging the spectra of
/// half-overlapping segments of this length.
pub const SEGMENT: usize = 1 << 15;

/// The most memory a [`SteadySignal`] holds, in bytes: two segment buffers, two averaged power
/// spectra, and the transform of twice a segment (zero-padded): its plan's twiddle factors,
/// its buffer and its scratch, of a complex number a point, and 4 KiB for the plan's own
/// structures (measured: 820 bytes). Held at most while a segment is transformed
/// (`analysis::spectrum::tests::it_holds_at_most_max_bytes_and_a_long_window_comes_near_it`).
pub const MAX_BYTES: usize =
    2 * SEGMENT * 8 + 2 * (SEGMENT + 1) * 8 + 3 * (2 * SEGMENT) * 16 + 4096;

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
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spectra {
    /// Angular frequency of each bin, in the units of Ω.
    pub omega: Vec<f64>,
    /// Amplitude of the pitch `x` at each bin.
    pub x: Vec<f64>,
    /// Amplitude of the roll `φ` at each bin.
    pub phi: Vec<f64>,
}

/// Running extremes and mean of a signal: its largest deviation from the mean, without keeping
/// the samples.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Extent {
    min: f64,
    max: f64,
    sum: f64,
    count: u64,
}

impl Extent {
    fn new() -> Self {
        Self {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            sum: 0.0,
            count: 0,
        }
    }

    fn add(&mut self, v: f64) {
        self.min = self.min.min(v);
        self.max = self.max.max(v);
        self.sum += v;
        self.count += 1;
    }

    /// `max |v − mean|` over the samples seen.
    fn deviation(&self) -> f64 {
        let mean = self.sum / self.count.max(1) as f64;
        (self.max - mean).max(mean - self.min)
    }
}

/// Averaged power spectra of the completed segments.
struct Averaged {
    fft: Arc<dyn Fft<f64>>,
    x: Vec<f64>,
    phi: Vec<f64>,
    segments: u32,
    /// The Hann window's sum over a segment.
    window_sum: f64,
}

/// An [`Observer`] that records `x` and `φ` at every step of the steady window, in bounded
/// memory (see the module documentation).
///
/// Only samples on the regular grid `t = n·dt` are kept, so a shortened last step (when
/// `t_end` is not a multiple of `dt`) is left out.
pub struct SteadySignal {
    window_start: f64,
    dt: f64,
    first: Option<f64>,
    samples: u64,
    x: Vec<f64>,
    phi: Vec<f64>,
    extent_x: Extent,
    extent_phi: Extent,
    averaged: Option<Averaged>,
}

impl std::fmt::Debug for SteadySignal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SteadySignal")
            .field("window_start", &self.window_start)
            .field("dt", &self.dt)
            .field("samples", &self.samples)
            .finish_non_exhaustive()
    }
}

impl SteadySignal {
    /// Records the steps at or after `window_start`, which are `dt` apart.
    pub fn new(window_start: f64, dt: f64) -> Self {
        Self {
            window_start,
            dt,
            first: None,
            samples: 0,
            x: Vec::new(),
            phi: Vec::new(),
            extent_x: Extent::new(),
            extent_phi: Extent::new(),
            averaged: None,
        }
    }

    /// Number of samples recorded.
    pub fn len(&self) -> u64 {
        self.samples
    }

    /// `true` when nothing has been recorded.
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// Number of segments averaged so far (0 while the window fits one transform).
    pub fn segments(&self) -> u32 {
        self.averaged.as_ref().map_or(0, |a| a.segments)
    }

    /// Adds the current full segment's power spectra to the average and keeps its second
    /// half as the start of the next segment.
    fn close_segment(&mut self) {
        let padded = 2 * SEGMENT;
        let averaged = self.averaged.get_or_insert_with(|| Averaged {
            fft: FftPlanner::new().plan_fft_forward(padded),
            x: vec![0.0; padded / 2 + 1],
            phi: vec![0.0; padded / 2 + 1],
            segments: 0,
            window_sum: 0.0,
        });
        let window_sum = add_power_spectrum(&self.x, averaged.fft.as_ref(), &mut averaged.x);
        add_power_spectrum(&self.phi, averaged.fft.as_ref(), &mut averaged.phi);
        averaged.segments += 1;
        averaged.window_sum = window_sum;
        self.x.drain(..SEGMENT / 2);
        self.phi.drain(..SEGMENT / 2);
    }

    /// The dominant frequencies and the amplitude spectra up to `highest` (angular). `None`
    /// when the window holds fewer than [`MIN_SAMPLES`] samples.
    pub fn analyse(&self, highest: f64) -> Option<(Frequencies, Spectra)> {
        if self.samples < MIN_SAMPLES as u64 {
            return None;
        }
        let (padded, samples_per_transform, x, phi) = match &self.averaged {
            Some(a) => {
                let amplitude = |power: &[f64]| -> Vec<f64> {
                    power
                        .iter()
                        .map(|p| 2.0 * (p / f64::from(a.segments)).sqrt() / a.window_sum)
                        .collect()
                };
                (2 * SEGMENT, SEGMENT, amplitude(&a.x), amplitude(&a.phi))
            }
            None => {
                let n = self.x.len();
                let padded = (2 * n).next_power_of_two();
                let fft = FftPlanner::new().plan_fft_forward(padded);
                let amplitude = |samples: &[f64]| -> Vec<f64> {
                    let mut power = vec![0.0; padded / 2 + 1];
                    let window_sum = add_power_spectrum(samples, fft.as_ref(), &mut power);
                    power
                        .iter_mut()
                        .for_each(|p| *p = 2.0 * p.sqrt() / window_sum);
                    power
                };
                (padded, n, amplitude(&self.x), amplitude(&self.phi))
            }
        };
        let bin = TAU / (padded as f64 * self.dt);
        // The Hann window's zero-frequency lobe spans two unpadded bins.
        let lowest = 2 * padded.div_ceil(samples_per_transform) + 1;
        let frequency = |extent: &Extent, amplitudes: &[f64]| {
            if extent.deviation() < QUIET_AMPLITUDE {
                0.0
            } else {
                dominant_bin(amplitudes, lowest) * bin
            }
        };
        let frequencies = Frequencies {
            x: frequency(&self.extent_x, &x),
            phi: frequency(&self.extent_phi, &phi),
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
        let expected = first + self.samples as f64 * self.dt;
        if (t - expected).abs() <= 1e-3 * self.dt {
            self.x.push(y[X]);
            self.phi.push(y[PHI]);
            self.extent_x.add(y[X]);
            self.extent_phi.add(y[PHI]);
            self.samples += 1;
            if self.x.len() == SEGMENT {
                self.close_segment();
            }
        }
    }
}

/// Adds to `power` the power spectrum `|X_k|²` (bins `0 ..= padded/2`) of the mean-removed,
/// Hann-windowed samples, zero-padded to the transform's length `padded`; the window's sum (the
/// amplitude of a sinusoid at bin `k` is `2·|X_k| / sum`).
fn add_power_spectrum(samples: &[f64], fft: &dyn Fft<f64>, power: &mut [f64]) -> f64 {
    let padded = fft.len();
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
    for (acc, c) in power.iter_mut().zip(&buffer[..=padded / 2]) {
        *acc += c.norm_sqr();
    }
    window_sum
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
        assert!(worst < 2e-4, "worst relative error {worst}");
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
    fn a_long_window_is_averaged_in_bounded_memory_and_finds_the_same_peak() {
        // Six segments' worth of a sinusoid: eleven half-overlapping segments averaged (Welch)
        // in place of one transform.
        let omega = 0.7123;
        let n = 6 * SEGMENT;
        let rec = record(
            |t| (0.05 * (omega * t).cos(), 0.2 * (0.5 * omega * t).sin()),
            n,
            0.01,
        );
        assert_eq!(rec.len(), n as u64);
        assert_eq!(rec.segments(), 11);
        assert!(rec.x.capacity() <= 2 * SEGMENT, "buffers stay bounded");
        let (freq, spectra) = rec.analyse(3.0).unwrap();
        assert!((freq.x / omega - 1.0).abs() < 5e-4, "{}", freq.x);
        assert!(
            (freq.phi / (0.5 * omega) - 1.0).abs() < 5e-4,
            "{}",
            freq.phi
        );
        let peak = spectra.x.iter().cloned().fold(0.0, f64::max);
        assert!((peak / 0.05 - 1.0).abs() < 0.05, "peak {peak}");
        let bin = spectra.omega[1];
        assert!((bin - TAU / (2.0 * SEGMENT as f64 * 0.01)).abs() < 1e-12);
    }

    #[test]
    fn too_short_a_window_gives_nothing() {
        assert!(record(|t| (t.cos(), 0.0), 10, 0.01).analyse(3.0).is_none());
        let signal = |t: f64| (t.cos(), 0.0);
        assert!(record(signal, MIN_SAMPLES - 1, 0.01).analyse(3.0).is_none());
        assert!(record(signal, MIN_SAMPLES, 0.01).analyse(3.0).is_some());
        let empty = SteadySignal::new(0.0, 0.01);
        assert!(empty.is_empty() && !record(signal, 1, 0.01).is_empty());
    }

    #[test]
    fn it_holds_at_most_max_bytes_and_a_long_window_comes_near_it() {
        let omega = 0.7123;
        let (rec, held) = crate::heap::peak_of(|| {
            let rec = record(
                |t| (0.05 * (omega * t).cos(), 0.2 * (0.5 * omega * t).sin()),
                3 * SEGMENT,
                0.01,
            );
            rec.analyse(3.0).unwrap();
            rec
        });
        assert_eq!(rec.segments(), 5);
        assert!(
            held <= MAX_BYTES,
            "held {held} bytes against the bound {MAX_BYTES}"
        );
        assert!(
            10 * held >= 9 * MAX_BYTES,
            "held {held} bytes, the bound {MAX_BYTES} loose"
        );
        assert!(rec.phi.len() < SEGMENT && rec.x.len() < SEGMENT);
    }

    #[test]
    fn a_still_signal_away_from_zero_is_still_and_the_quiet_bound_is_strict() {
        // The extent is measured from the mean: an offset is no motion.
        let rec = record(
            |t| (0.3 + 1e-5 * t.cos(), -0.2 + 1e-5 * t.sin()),
            10_000,
            0.01,
        );
        let (freq, _) = rec.analyse(3.0).unwrap();
        assert_eq!((freq.x, freq.phi), (0.0, 0.0));
        let moving = record(|t| (0.3 + 0.01 * t.cos(), -0.2), 10_000, 0.01);
        let (freq, spectra) = moving.analyse(3.0).unwrap();
        assert!((freq.x - 1.0).abs() < 1e-3);
        // The mean is removed before the transform: nothing of the offset at zero frequency.
        assert!(
            spectra.x[0] < 1e-3 && spectra.phi[0] < 1e-12,
            "{} {}",
            spectra.x[0],
            spectra.phi[0]
        );
        // A deviation of exactly the bound is motion.
        let q = QUIET_AMPLITUDE;
        let square = record(
            |t| {
                let even = (t / 0.01).round() as i64 % 2 == 0;
                (if even { q } else { -q }, 0.0)
            },
            1024,
            0.01,
        );
        assert_eq!(square.extent_x.deviation(), q);
        assert!(square.analyse(3.0).unwrap().0.x > 0.0);
    }

    #[test]
    fn the_spectra_reach_the_highest_frequency_asked_for() {
        let rec = record(|t| (0.05 * t.cos(), 0.0), 30_000, 0.01);
        for highest in [0.5, 3.0, 7.25] {
            let (_, spectra) = rec.analyse(highest).unwrap();
            let bin = spectra.omega[1];
            let last = *spectra.omega.last().unwrap();
            assert!(
                last <= highest && last + bin > highest,
                "{last} for {highest}"
            );
        }
    }

    #[test]
    fn a_slow_drift_is_not_taken_for_the_frequency_of_the_motion() {
        // A run still settling: x drifts by 0.01 over the window beneath an oscillation of
        // 1.2e-4 at 0.5 rad/s. The drift's leakage fills the Hann window's zero-frequency
        // lobe, above the oscillation's peak up to bin 6 (30 000 samples padded to 65 536: a
        // bin of the samples is three padded ones, the lobe two of those, bins below 7), and
        // falls below it past the lobe, where the peak is looked for.
        let rec = record(
            |t| (0.01 * t / 300.0 + 0.00012 * (0.5 * t).cos(), 0.0),
            30_000,
            0.01,
        );
        let (freq, spectra) = rec.analyse(3.0).unwrap();
        assert!((freq.x / 0.5 - 1.0).abs() < 1e-3, "{}", freq.x);
        let peak = spectra.x[(0.5 / spectra.omega[1]).round() as usize];
        assert!(
            spectra.x[2] > peak && spectra.x[6] > peak,
            "the drift's lobe is below the peak"
        );
    }

    #[test]
    fn the_peak_is_refined_between_bins_and_a_flat_or_empty_neighbourhood_is_not() {
        // Anywhere in the spectrum, up to its last bin but one.
        let rec = record(|t| (0.05 * (250.0 * t).cos(), 0.0), 30_000, 0.01);
        assert!((rec.analyse(3.0).unwrap().0.x / 250.0 - 1.0).abs() < 1e-3);
        // A parabola through the logarithms: a peak between two equal bins is half-way.
        assert_eq!(dominant_bin(&[1.0, 1.0, 4.0, 4.0, 1.0, 1.0], 1), 2.5);
        // Three equal bins (no curvature), or a neighbour of no amplitude: the bin itself.
        assert_eq!(dominant_bin(&[2.0; 4], 1), 2.0);
        assert_eq!(dominant_bin(&[1.0, 0.0, 3.0, 1.0, 1.0], 1), 2.0);
    }

    #[test]
    fn steps_off_the_sampling_grid_are_left_out() {
        // A shortened last step (t_end not a multiple of dt) ends off the grid.
        let mut rec = record(|t| (t.cos(), 0.0), 100, 0.01);
        for off in [0.3, 0.7, 1.3] {
            rec.on_step(100, (99.0 + off) * 0.01, &State::new(0.5, 0.0, 0.0, 0.0));
            assert_eq!(rec.len(), 100, "a step {off}·dt past the last one");
        }
        rec.on_step(100, 100.0 * 0.01, &State::new(0.5, 0.0, 0.0, 0.0));
        assert_eq!(rec.len(), 101);
    }
}
