//! A sea state's discretisation into components, and its seeded realisations.
//!
//! A [`SeaSpec`] says which spectrum, over which band of frequencies, in how many components,
//! spaced and given amplitudes how, from which seed; [`SeaSpec::validate`] makes the
//! [`SeaState`]: the spectrum normalised and the band cut into N bins. Each realisation r of
//! it is a [`Sea`]: component i has a frequency Ωᵢ in bin i, of width ΔΩᵢ, an amplitude aᵢ
//! and a phase εᵢ uniform in [0, 2π).
//!
//! **Bins** ([`Spacing`]): of equal variance (`∫S` over each bin the same; the default) or of
//! equal width, with Ωᵢ drawn uniformly inside its bin; or of equal width with Ωᵢ at the
//! bin's centre, which makes a record that repeats itself after `2π/ΔΩ`
//! ([`SeaState::repetition_period`]). A frequency drawn uniformly in its bin makes
//! `E[S(Ωᵢ)·ΔΩᵢ]` the bin's variance exactly, so the sea's variance is unbiased.
//!
//! **Amplitudes** ([`Amplitudes`]): `aᵢ = √(2 S(Ωᵢ) ΔΩᵢ)` (the default), or Rayleigh
//! distributed, `aᵢ = √(S(Ωᵢ) ΔΩᵢ · (−2 ln U))` with U uniform, so that `E[aᵢ²] = 2 S ΔΩ`:
//! Tucker, Challenor & Carter (1984) show that only random amplitudes make the sum a Gaussian
//! process; with many components the difference in wave-group statistics is small.
//!
//! **Random numbers.** Realisation r draws from ChaCha8 seeded by the spec's seed, on its own
//! stream r (`ChaCha8Rng::seed_from_u64(seed)` then `set_stream(r)`), so any thread, lane or
//! shard makes realisation r alone, without drawing the others, on every machine and
//! version. The draws, each a uniform `U` in [0, 1) (53 random bits), come in this order:
//! first the N bin frequencies `Ωᵢ = loᵢ + U·ΔΩᵢ` (for the jittered spacings only), then the N
//! phases `εᵢ = 2π·U`, then the N Rayleigh factors `−2 ln(1 − U)` (for Rayleigh amplitudes
//! only).

use super::spectrum::{Jonswap, Spectrum};
use super::SeaError;
use crate::model::forcing::{Forces, Forcing};
use crate::work::number;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;
use std::sync::Arc;

/// The default number of components.
pub const DEFAULT_COMPONENTS: usize = 200;
/// The most components a sea may have: every evaluation of the forcing sums one cosine per
/// component (four per step of the paper's RK4), so beyond this a run of 10⁵ steps takes
/// hours.
pub const MAX_COMPONENTS: usize = 100_000;
/// The default band, in units of the peak frequency Ωp: [0.5 Ωp, 4 Ωp].
pub const DEFAULT_BAND: (f64, f64) = (0.5, 4.0);

/// How the band is cut into bins and where in its bin each component's frequency lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Spacing {
    /// Bins of equal variance (`∫S` the same over each), the frequency uniform inside its
    /// bin. Fine bins where the energy is, no repetition.
    #[default]
    EqualEnergyJitter,
    /// Bins of equal width, the frequency uniform inside its bin: no repetition.
    Jitter,
    /// Bins of equal width ΔΩ, the frequency at the bin's centre: the record repeats after
    /// `2π/ΔΩ`.
    Equal,
}

/// How each component's amplitude is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Amplitudes {
    /// `aᵢ = √(2 S(Ωᵢ) ΔΩᵢ)`.
    #[default]
    Deterministic,
    /// `aᵢ = √(S(Ωᵢ) ΔΩᵢ · (−2 ln U))`, Rayleigh distributed with `E[aᵢ²] = 2 S(Ωᵢ) ΔΩᵢ`
    /// (Tucker, Challenor & Carter 1984).
    Rayleigh,
}

/// An irregular sea state, unchecked: a spectrum and how it is discretised and drawn.
/// [`SeaSpec::validate`] checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeaSpec {
    /// The spectrum of the forcing.
    pub spectrum: Jonswap,
    /// The number of components N, 1 to [`MAX_COMPONENTS`].
    pub components: usize,
    /// The band of frequencies [lo, hi] the components lie in; it must hold the peak (`None`:
    /// [`DEFAULT_BAND`], [0.5 Ωp, 4 Ωp]).
    pub band: Option<(f64, f64)>,
    /// How the band is cut into bins.
    pub spacing: Spacing,
    /// How the amplitudes are made.
    pub amplitudes: Amplitudes,
    /// The seed of the draws (every realisation draws on its own stream of it).
    pub seed: u64,
    /// The roll ratio κ ≥ 0: the moment on roll is κ times the force on pitch. A crude
    /// stand-in for oblique seas (0: head or following seas, no direct roll moment).
    pub roll_ratio: f64,
}

impl SeaSpec {
    /// A sea state of `spectrum` with the defaults: 200 components over [0.5 Ωp, 4 Ωp] in
    /// bins of equal variance, deterministic amplitudes, seed 0, no moment on roll.
    pub fn new(spectrum: Jonswap) -> Self {
        Self {
            spectrum,
            components: DEFAULT_COMPONENTS,
            band: None,
            spacing: Spacing::default(),
            amplitudes: Amplitudes::default(),
            seed: 0,
            roll_ratio: 0.0,
        }
    }

    /// The band [lo, hi], the default one made of the peak.
    pub fn band(&self) -> (f64, f64) {
        self.band.unwrap_or((
            DEFAULT_BAND.0 * self.spectrum.peak,
            DEFAULT_BAND.1 * self.spectrum.peak,
        ))
    }

    /// Checks the spectrum, the number of components, the band and the roll ratio, naming
    /// the first bad one, and cuts the band into its bins.
    pub fn validate(&self) -> Result<SeaState, SeaError> {
        let spectrum = self.spectrum.spectrum()?;
        let n = self.components;
        if n == 0 || n > MAX_COMPONENTS {
            return Err(SeaError::Setting {
                field: "components",
                value: n.to_string(),
                allowed: "the number of components must be 1 to 100000",
            });
        }
        let (lo, hi) = self.band();
        let peak = self.spectrum.peak;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi && lo <= peak && peak <= hi) {
            return Err(SeaError::Setting {
                field: "band",
                value: format!("{}:{}", number(lo), number(hi)),
                allowed: "the band lo:hi must have 0 < lo < hi, both finite, and hold the peak \
                          frequency Ωp",
            });
        }
        if !(self.roll_ratio.is_finite() && self.roll_ratio >= 0.0) {
            return Err(SeaError::setting(
                "roll_ratio",
                self.roll_ratio,
                "the roll ratio κ must be a finite number >= 0",
            ));
        }
        let edges: Vec<f64> = match self.spacing {
            Spacing::EqualEnergyJitter => {
                let share = spectrum.band_variance(lo, hi) / n as f64;
                let mut edges = Vec::with_capacity(n + 1);
                edges.push(lo);
                for _ in 1..n {
                    let from = *edges.last().expect("the band's start is an edge");
                    edges.push(spectrum.frequency_above(from, share, hi));
                }
                edges.push(hi);
                edges
            }
            Spacing::Jitter | Spacing::Equal => (0..=n)
                .map(|k| {
                    if k == n {
                        hi
                    } else {
                        lo + (hi - lo) * k as f64 / n as f64
                    }
                })
                .collect(),
        };
        Ok(SeaState {
            spec: self.clone(),
            spectrum,
            edges: edges.into(),
        })
    }
}

/// A checked sea state: its spectrum normalised and its band cut into bins. Makes its
/// realisations ([`SeaState::realisation`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SeaState {
    spec: SeaSpec,
    spectrum: Spectrum,
    edges: Arc<[f64]>,
}

impl SeaState {
    /// What it was made from.
    pub fn spec(&self) -> &SeaSpec {
        &self.spec
    }

    /// The spectrum, normalised over all frequencies.
    pub fn spectrum(&self) -> &Spectrum {
        &self.spectrum
    }

    /// The band [lo, hi].
    pub fn band(&self) -> (f64, f64) {
        self.spec.band()
    }

    /// The N + 1 edges of the N bins, from lo to hi.
    pub fn bin_edges(&self) -> &[f64] {
        &self.edges
    }

    /// The share of the spectrum's m0 that the band keeps, `∫_band S / m0` (0.99680585 for
    /// the JONSWAP mean over the default band).
    pub fn band_share(&self) -> f64 {
        let (lo, hi) = self.band();
        self.spectrum.band_share(lo, hi)
    }

    /// For [`Spacing::Equal`], `2π/ΔΩ`, after which the record's envelope repeats itself (and
    /// the record too when the frequencies are whole multiples of ΔΩ: otherwise its carrier
    /// comes back shifted by one common phase); `None` for the jittered spacings, which do
    /// not repeat.
    pub fn repetition_period(&self) -> Option<f64> {
        match self.spec.spacing {
            Spacing::Equal => {
                let (lo, hi) = self.band();
                Some(TAU * self.spec.components as f64 / (hi - lo))
            }
            Spacing::EqualEnergyJitter | Spacing::Jitter => None,
        }
    }

    /// Refuses a run of length `t_end` in a record that repeats itself before it ends
    /// ([`SeaState::repetition_period`]) unless `allow_repetition`.
    pub fn check_duration(&self, t_end: f64, allow_repetition: bool) -> Result<(), SeaError> {
        match self.repetition_period() {
            Some(period) if t_end > period && !allow_repetition => Err(SeaError::Repeats {
                components: self.spec.components,
                period,
                t_end,
            }),
            _ => Ok(()),
        }
    }

    /// Realisation `r`: drawn on stream r of the seed, in the order the module documents.
    pub fn realisation(&self, r: u64) -> Sea {
        let mut rng = ChaCha8Rng::seed_from_u64(self.spec.seed);
        rng.set_stream(r);
        let bins = self.edges.windows(2).map(|e| (e[0], e[1] - e[0]));
        let omegas: Vec<f64> = match self.spec.spacing {
            Spacing::Equal => bins.map(|(lo, width)| lo + 0.5 * width).collect(),
            Spacing::EqualEnergyJitter | Spacing::Jitter => bins
                .map(|(lo, width)| lo + rng.random::<f64>() * width)
                .collect(),
        };
        let phases: Vec<f64> = omegas.iter().map(|_| TAU * rng.random::<f64>()).collect();
        let components = omegas
            .iter()
            .zip(&phases)
            .zip(self.edges.windows(2))
            .map(|((&omega, &phase), edges)| {
                let variance = self.spectrum.density(omega) * (edges[1] - edges[0]);
                let factor = match self.spec.amplitudes {
                    Amplitudes::Deterministic => 2.0,
                    Amplitudes::Rayleigh => -2.0 * (1.0 - rng.random::<f64>()).ln(),
                };
                Component {
                    omega,
                    amplitude: (variance * factor).sqrt(),
                    phase,
                }
            })
            .collect();
        Sea {
            components,
            roll_ratio: self.spec.roll_ratio,
            label: format!("realisation {r} of seed {}", self.spec.seed),
        }
    }
}

/// One harmonic of a sea: `amplitude·cos(omega·t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Component {
    /// Its (encounter) frequency Ωᵢ > 0.
    pub omega: f64,
    /// Its amplitude aᵢ ≥ 0.
    pub amplitude: f64,
    /// Its phase εᵢ, radians.
    pub phase: f64,
}

/// An irregular sea: one realisation, the forcing `f(t) = Σᵢ aᵢ·cos(Ωᵢ t + εᵢ)` on pitch and
/// `κ·f(t)` on roll. It has no period. As data (an experiment's specification) it is its
/// components, roll ratio and label, checked again when read ([`Sea::from_components`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "SeaData", try_from = "SeaData")]
pub struct Sea {
    components: Arc<[Component]>,
    roll_ratio: f64,
    label: String,
}

impl Sea {
    /// A sea of given components (replayed from a file, say) and roll ratio κ, checked:
    /// at least one component, each of finite frequency > 0, finite amplitude ≥ 0 and finite
    /// phase; κ finite ≥ 0.
    pub fn from_components(components: Vec<Component>, roll_ratio: f64) -> Result<Sea, SeaError> {
        if components.is_empty() {
            return Err(SeaError::NoComponents);
        }
        for (index, c) in components.iter().enumerate() {
            let bad = |field, value, allowed| SeaError::Component {
                index,
                field,
                value,
                allowed,
            };
            if !(c.omega.is_finite() && c.omega > 0.0) {
                return Err(bad("omega", c.omega, "must be a finite number > 0"));
            }
            if !(c.amplitude.is_finite() && c.amplitude >= 0.0) {
                return Err(bad(
                    "amplitude",
                    c.amplitude,
                    "must be a finite number >= 0",
                ));
            }
            if !c.phase.is_finite() {
                return Err(bad("phase", c.phase, "must be a finite number"));
            }
        }
        if !(roll_ratio.is_finite() && roll_ratio >= 0.0) {
            return Err(SeaError::setting(
                "roll_ratio",
                roll_ratio,
                "the roll ratio κ must be a finite number >= 0",
            ));
        }
        Ok(Sea {
            components: components.into(),
            roll_ratio,
            label: "given components".into(),
        })
    }

    /// The same sea named `label` (`realisation 3 of seed 7`) in its description.
    pub fn with_label(self, label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            ..self
        }
    }

    /// The same sea on pitch alone (κ = 0): it leaves the no-roll plane invariant.
    pub fn on_pitch_only(&self) -> Sea {
        Sea {
            roll_ratio: 0.0,
            ..self.clone()
        }
    }

    /// Its components, in order.
    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// The roll ratio κ.
    pub fn roll_ratio(&self) -> f64 {
        self.roll_ratio
    }

    /// What it is (`realisation 3 of seed 7`, `given components`).
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The force on pitch, `f(t) = Σᵢ aᵢ·cos(Ωᵢ t + εᵢ)`, summed in index order from −0.0
    /// (the exact identity of addition, so one component of phase 0 is `a·cos(Ω t)` bit for
    /// bit, as the harmonic forcing computes it).
    #[inline]
    pub fn pitch(&self, t: f64) -> f64 {
        self.components.iter().fold(-0.0, |sum, c| {
            sum + c.amplitude * (c.omega * t + c.phase).cos()
        })
    }

    /// The variance of the realisation, `Σᵢ aᵢ²/2`.
    pub fn variance(&self) -> f64 {
        self.components
            .iter()
            .map(|c| 0.5 * c.amplitude * c.amplitude)
            .sum()
    }

    /// The realisation's significant forcing amplitude, `4·√(Σᵢ aᵢ²/2)`: its own fs (near the
    /// sea state's times the square root of the share of m0 its band keeps).
    pub fn significant(&self) -> f64 {
        4.0 * self.variance().sqrt()
    }

    /// The autocorrelation of the forcing at lag τ, `ρ(τ) = Σᵢ aᵢ² cos(Ωᵢ τ) / Σᵢ aᵢ²`: 1 at
    /// τ = 0; back to 1 at the repetition period of a record that repeats itself.
    pub fn autocorrelation(&self, tau: f64) -> f64 {
        let (correlated, total) = self.components.iter().fold((0.0, 0.0), |(c, s), k| {
            let power = k.amplitude * k.amplitude;
            (c + power * (k.omega * tau).cos(), s + power)
        });
        correlated / total
    }
}

/// A [`Sea`] as plain data, unchecked.
#[derive(serde::Serialize, serde::Deserialize)]
struct SeaData {
    components: Vec<Component>,
    roll_ratio: f64,
    label: String,
}

impl From<Sea> for SeaData {
    fn from(sea: Sea) -> Self {
        Self {
            components: sea.components.to_vec(),
            roll_ratio: sea.roll_ratio,
            label: sea.label,
        }
    }
}

impl TryFrom<SeaData> for Sea {
    type Error = SeaError;

    fn try_from(data: SeaData) -> Result<Self, SeaError> {
        Ok(Sea::from_components(data.components, data.roll_ratio)?.with_label(data.label))
    }
}

impl Forcing for Sea {
    #[inline]
    fn forces(&self, t: f64) -> Forces {
        let pitch = self.pitch(t);
        Forces {
            pitch,
            roll: self.roll_ratio * pitch,
        }
    }

    /// `None`: an irregular sea does not repeat.
    fn period(&self) -> Option<f64> {
        None
    }

    fn describe(&self) -> String {
        let n = self.components.len();
        format!(
            "an irregular sea of {n} component{} ({})",
            if n == 1 { "" } else { "s" },
            self.label
        )
    }

    /// The fastest component's frequency.
    fn fastest_frequency(&self) -> f64 {
        self.components.iter().map(|c| c.omega).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests;
