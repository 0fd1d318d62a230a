//! `pitchroll seaway`: the probability of dangerous roll in an irregular sea, by Monte Carlo
//! over the sea's realisations — what the IMO's second-generation intact stability criteria
//! ask of parametric roll in a direct stability assessment (failure: roll beyond 40°).
//!
//! Each realisation r of the sea state ([`SeaSpec`], made by stream r of its seed) drives one
//! run from the same initial state to `t_end`, or to its first `|φ|` beyond the threshold (the
//! run's capsize angle: the failure), or to its leaving the model's domain. A realisation
//! records its first exceedance time (none when it did not fail), its largest |φ| and its
//! forcing's significant amplitude. From them:
//!
//! - **the probability of failure within each exposure time T**, k/n with Wilson's and
//!   Clopper–Pearson's intervals ([`statistics`]), n the realisations observed to T;
//! - **the survival function** P(no exceedance by t), Kaplan–Meier's, a realisation that left
//!   the domain without failing censored at its time, the others that did not fail censored at
//!   `t_end`; with Greenwood's standard error;
//! - **the upcrossing rates** of |φ| through each of the `levels` (an upcrossing: |φ| passes
//!   the level from below, at φ = +level going up or φ = −level going down), counted from
//!   `spin_up` to each realisation's end or failure: the rate pooled over the realisations,
//!   ν = Σ cᵢ / Σ Tᵢ, with the ratio estimator's standard error
//!   `√(n/(n−1) · Σ (cᵢ − ν Tᵢ)²) / Σ Tᵢ` (Cochran, *Sampling Techniques*, §6.3).
//!
//! - **the tail rate**: the failures past `tail_from` (the spin-up by default) per unit of
//!   time at risk past it, `λ = d / Σ (tᵢ − t0)⁺`, with Garwood's exact Poisson interval, and,
//!   with at least ten failures there, the Kolmogorov–Smirnov distance between the survival
//!   past t0 (Kaplan–Meier's, conditional on reaching t0) and `e^{−λ(t − t0)}`, with its
//!   p-value by the parametric bootstrap (exponential lifetimes censored as these are, λ
//!   refitted: the transient study's test). A small p-value says the failures do not come
//!   at a constant rate, and the probability at a longer exposure than was run should not be
//!   extrapolated as `1 − e^{−λT}`.
//!
//! - **the spectra of x and φ**, Welch's estimates ([`Welch`]: Hann
//!   windows of [`SPECTRUM_SEGMENT`] samples overlapping by half, x and φ sampled at an
//!   interval whose Nyquist frequency is twice the band's top) pooled over the realisations'
//!   segments (those completed before a failure), beside the forcing's spectrum S(Ω) and
//!   pitch's linear response to it, `|H|²S`; and, from the self-check's runs, that of pitch on
//!   the no-roll plane, the linear response itself seen through the window.
//!
//! **A self-check in every study.** The first [`SeawaySpec::self_check`] realisations also
//! drive a second run, on the no-roll plane (the sea on pitch alone, so that the plane is
//! invariant), started on pitch's stationary linear response ([`PitchResponse`]): pitch is
//! then the linear oscillator, and the realisations' mean squares of x and ẋ estimate the
//! closed forms `∫|H|²S dΩ` and `∫Ω²|H|²S dΩ` over the band, their zero upcrossings Rice's
//! rate `√(m2x/m0x)/2π`. The study reports each against its closed form with its standard
//! error (over the realisations: their spread holds both the random frequencies and the
//! finite record) and z-score; a sea normalised wrongly (by 2 or 2π: the mistakes users of
//! wave tools report most) is many standard errors off.
//!
//! A sea has no period, so nothing here is read at stroboscopic sections: no early stop, and
//! every realisation is run to its end or its failure. The units of checkpoints and shards are
//! the realisations, each made from its stream alone, so any shard computes any of them.

#[cfg(feature = "cli")]
pub(crate) mod command;
#[cfg(feature = "figures")]
mod figure;
#[cfg(feature = "recording")]
mod recording;
pub mod statistics;
#[cfg(test)]
mod tests;

use super::error::{ExperimentError, ScanSetting};
use super::shard::{run_whole, Divisible};
use super::transient::statistics::{
    at_risk_past, escape, kaplan_meier, EscapeFit, Lifetime, SurvivalStep, MIN_TAIL_EVENTS,
};
use super::ExperimentSpec;
use super::{Experiment, ExperimentResult, Plan};
use crate::analysis::{density, Density, Welch};
use crate::model::forcing::Harmonic;
use crate::model::lanes::LaneModel;
use crate::model::ship::ShipSpec;
use crate::sea::{Component, PitchResponse, ResponseMoments, SeaSpec, SeaState};
use crate::simulation::{Ending, ModelChoice, Run, RunSpec, WithModel};
use crate::work::{columns, number, optional, Completeness, Control, Estimate, Table};
use rayon::prelude::*;
use statistics::{clopper_pearson, garwood, wilson, Interval};

/// The most realisations a study may have.
pub const MAX_REALISATIONS: u64 = 10_000_000;
/// The default threshold of roll, in degrees: the IMO's failure criterion.
pub const DEFAULT_THRESHOLD_DEGREES: f64 = 40.0;
/// The realisations a block holds per thread, at most (see [`Divisible::run_units`]).
const REALISATIONS_PER_THREAD: usize = 8;
/// The default levels of the upcrossing rates, in degrees.
pub const DEFAULT_LEVELS_DEGREES: [f64; 5] = [10.0, 15.0, 20.0, 25.0, 30.0];
/// The default confidence of the intervals.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;
/// The samples in a segment of the spectra's estimates.
pub const SPECTRUM_SEGMENT: usize = 512;
/// The realisations checked on the no-roll plane by default (see [`SeawaySpec::self_check`]).
pub const DEFAULT_SELF_CHECK: u64 = 100;
/// The z-score of σ_x or σ_ẋ beyond which the report says the self-check failed.
pub const SELF_CHECK_ALARM: f64 = 4.0;
/// The relative difference from Rice's rate beyond which the report says the self-check
/// failed (see [`SelfCheck::zero_upcrossing_rate`]).
pub const RICE_TOLERANCE: f64 = 0.01;

/// A Monte Carlo study of roll in an irregular sea, unchecked; [`SeawaySpec::validate`]
/// checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeawaySpec {
    /// Every realisation's run: its parameters (f1, f2 and Ω unused: the sea drives it), its
    /// initial state, `t_end`, step and method; its capsize angle is the **threshold** of
    /// roll whose first crossing is a failure.
    pub base: RunSpec,
    /// The sea state the realisations are drawn from.
    pub sea: SeaSpec,
    /// How many realisations, 0 to R − 1.
    pub realisations: u64,
    /// The exposure times T at which the probability of a failure by T is estimated, each in
    /// (0, `t_end`], increasing.
    pub exposures: Vec<f64>,
    /// The confidence of the intervals, in [0.5, 0.9999].
    pub confidence: f64,
    /// The levels of |φ| whose upcrossings are counted, in degrees: increasing, each in
    /// (0, 180].
    pub levels_degrees: Vec<f64>,
    /// The time from which upcrossings are counted, in [0, `t_end`).
    pub spin_up: f64,
    /// Allow a run longer than the repetition period of a record of bins at their centres.
    pub allow_repetition: bool,
    /// Where the tail rate's tail starts (`None`: at the spin-up), in [0, `t_end`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tail_from: Option<f64>,
    /// How many realisations (the first ones, at most all) also run on the no-roll plane from
    /// pitch's stationary linear response, to check the sea against its closed forms (0:
    /// none). It costs a run each.
    pub self_check: u64,
    /// The ship whose runs these are (`None`: the paper's pendulum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ship: Option<ShipSpec>,
    /// The figure title, if not the default one.
    pub title: Option<String>,
}

impl SeawaySpec {
    /// R realisations of `sea` from `base`, the probability of a failure estimated at
    /// `base.t_end` with 95 % intervals.
    pub fn new(base: RunSpec, sea: SeaSpec, realisations: u64) -> Self {
        Self {
            exposures: vec![base.t_end],
            base,
            sea,
            realisations,
            confidence: DEFAULT_CONFIDENCE,
            levels_degrees: DEFAULT_LEVELS_DEGREES.to_vec(),
            spin_up: 0.0,
            allow_repetition: false,
            tail_from: None,
            self_check: DEFAULT_SELF_CHECK,
            ship: None,
            title: None,
        }
    }

    /// Checks the run, the sea state (and its record against the run's length), the step
    /// against the band's fastest frequency, the number of realisations, the exposures and
    /// the confidence.
    pub fn validate(&self) -> Result<Seaway, ExperimentError> {
        let run = self.base.validate()?;
        let state = self.sea.validate()?;
        state.check_duration(self.base.t_end, self.allow_repetition)?;
        // Every realisation's components lie in the band: the step must resolve its top.
        let (lo, hi) = state.band();
        self.base.check_step_resolves(
            hi,
            &format!(
                "the sea state, whose components lie in its band [{}, {}]",
                number(lo),
                number(hi)
            ),
        )?;
        if !(1..=MAX_REALISATIONS).contains(&self.realisations) {
            return Err(ExperimentError::setting(
                ScanSetting::Option("realisations"),
                self.realisations,
                format!("must be 1 to {MAX_REALISATIONS}"),
            ));
        }
        let t_end = self.base.t_end;
        if self.exposures.is_empty() || !increasing_in(&self.exposures, t_end) {
            return Err(ExperimentError::setting(
                ScanSetting::Option("exposure"),
                listed(&self.exposures),
                format!(
                    "must be one or more increasing times in (0, t_end = {}]",
                    number(t_end)
                ),
            ));
        }
        if !increasing_in(&self.levels_degrees, 180.0) {
            return Err(ExperimentError::setting(
                ScanSetting::Option("levels"),
                listed(&self.levels_degrees),
                "must be increasing angles in degrees, each in (0, 180] (none: no rates)",
            ));
        }
        let before_the_end = |name: &'static str, t: f64| {
            if t.is_finite() && t >= 0.0 && t < t_end {
                Ok(())
            } else {
                Err(ExperimentError::setting(
                    ScanSetting::Option(name),
                    number(t),
                    format!("must be a time in [0, t_end = {})", number(t_end)),
                ))
            }
        };
        before_the_end("spin-up", self.spin_up)?;
        if let Some(t0) = self.tail_from {
            before_the_end("tail-from", t0)?;
        }
        if !(self.confidence.is_finite() && (0.5..=0.9999).contains(&self.confidence)) {
            return Err(ExperimentError::setting(
                ScanSetting::Option("confidence"),
                number(self.confidence),
                "must be a number in [0.5, 0.9999]",
            ));
        }
        Ok(Seaway {
            spec: self.clone(),
            state,
            sampling: Sampling::of(hi, self.base.dt),
            reference: std::sync::OnceLock::new(),
            run,
            model: ModelChoice::of(self.ship.as_ref()),
        })
    }

    /// Where the tail rate's tail starts: `tail_from`, or the spin-up.
    pub fn tail_start(&self) -> f64 {
        self.tail_from.unwrap_or(self.spin_up)
    }

    /// The threshold of roll, in degrees (rounded to 1e-9°, so that the 40° given reads back
    /// as 40 and not as its radians' rounding, 39.99999999999999).
    pub fn threshold_degrees(&self) -> f64 {
        (self.base.capsize_angle.to_degrees() * 1e9).round() / 1e9
    }
}

/// Whether `values` increase, each finite in (0, `most`].
fn increasing_in(values: &[f64], most: f64) -> bool {
    values.windows(2).all(|w| w[0] < w[1])
        && values
            .iter()
            .all(|&v| v.is_finite() && v > 0.0 && v <= most)
}

/// `values` as the command line lists them, `a,b,c`.
fn listed(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| number(v))
        .collect::<Vec<_>>()
        .join(",")
}

/// How x and φ are sampled for their spectra: every `stride` steps, at an interval whose
/// Nyquist frequency is at least twice the band's top.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sampling {
    stride: u64,
    interval: f64,
}

impl Sampling {
    fn of(band_top: f64, dt: f64) -> Self {
        let stride = ((std::f64::consts::PI / (2.0 * band_top * dt)).floor() as u64).max(1);
        Self {
            stride,
            interval: stride as f64 * dt,
        }
    }

    /// An estimator fed at this sampling.
    fn welch(&self) -> Welch {
        Welch::new(SPECTRUM_SEGMENT, self.interval)
    }
}

/// A checked seaway study, ready to run.
#[derive(Debug, Clone)]
pub struct Seaway {
    spec: SeawaySpec,
    state: SeaState,
    sampling: Sampling,
    /// Made once, at the first result assembled (a live study assembles one a block).
    reference: std::sync::OnceLock<ReferenceSpectra>,
    /// The run every realisation drives (the pendulum's; the ship's through `model`).
    run: Run,
    model: ModelChoice,
}

/// A checked study is its specification: the rest is made from it (the reference spectra
/// too, once made).
impl PartialEq for Seaway {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec
    }
}

impl Seaway {
    /// What it computes.
    pub fn spec(&self) -> &SeawaySpec {
        &self.spec
    }

    /// The sea state.
    pub fn sea_state(&self) -> &SeaState {
        &self.state
    }

    /// What its spectra are drawn against, made at the first call.
    fn reference_spectra(&self) -> &ReferenceSpectra {
        self.reference.get_or_init(|| ReferenceSpectra::of(self))
    }

    /// Realisation `r` run, as [`Divisible::run_units`] runs it.
    pub fn realisation(&self, r: u64, ctl: &Control) -> Option<Realisation> {
        self.model.dispatch(Realise {
            seaway: self,
            r,
            ctl,
        })
    }
}

/// One realisation run with the chosen model.
struct Realise<'a> {
    seaway: &'a Seaway,
    r: u64,
    ctl: &'a Control<'a>,
}

impl WithModel for Realise<'_> {
    type Output = Option<Realisation>;

    fn with_model<M: LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Option<Realisation> {
        let sea = self.seaway.state.realisation(self.r);
        let significant = sea.significant();
        let spec = &self.seaway.spec;
        let checked_sea = (self.r < spec.self_check).then(|| sea.on_pitch_only());
        let run = model(&self.seaway.run)
            .driven_by(sea)
            .expect("the step was checked against the band's top at validation");
        let levels: Vec<f64> = spec.levels_degrees.iter().map(|l| l.to_radians()).collect();
        let mut upcrossings = vec![0_u64; levels.len()];
        let mut time_above = vec![0.0_f64; levels.len()];
        let (mut max_roll, mut max_pitch) = (0.0_f64, 0.0_f64);
        // The previous sample from the spin-up on: its time and |φ|.
        let mut before: Option<(f64, f64)> = None;
        let sampling = self.seaway.sampling;
        let (mut pitch_welch, mut roll_welch) = (sampling.welch(), sampling.welch());
        let outcome = run.simulate(
            &mut |step, t: f64, y: &crate::model::State| {
                if step % sampling.stride == 0 {
                    pitch_welch.push(y[crate::model::X]);
                    roll_welch.push(y[crate::model::PHI]);
                }
                let roll = y[crate::model::PHI].abs();
                max_roll = max_roll.max(roll);
                max_pitch = max_pitch.max(y[crate::model::X].abs());
                if t >= spec.spin_up {
                    if let Some((t_before, roll_before)) = before {
                        for ((count, above), &level) in
                            upcrossings.iter_mut().zip(&mut time_above).zip(&levels)
                        {
                            *count += u64::from(roll_before <= level && roll > level);
                            if roll > level {
                                *above += t - t_before;
                            }
                        }
                    }
                    before = Some((t, roll));
                }
            },
            self.ctl.stop,
        );
        let (exceedance, left_domain) = match outcome.ending {
            Ending::Interrupted { .. } => return None,
            Ending::Capsized { t } => (Some(t), None),
            Ending::Diverged { t, .. } => (None, Some(t)),
            Ending::Completed => (None, None),
        };
        let end = exceedance.or(left_domain).unwrap_or(spec.base.t_end);
        let self_check = match checked_sea {
            Some(sea) => Some(self.on_the_no_roll_plane(model, sea)?),
            None => None,
        };
        Some(Realisation {
            realisation: self.r,
            exceedance,
            left_domain,
            max_roll,
            max_pitch,
            significant,
            upcrossings,
            time_above,
            counted_for: (end - spec.spin_up).max(0.0),
            self_check,
            spectra: Some(Spectra {
                pitch: pitch_welch.finish(),
                roll: roll_welch.finish(),
            }),
        })
    }
}

impl Realise<'_> {
    /// The realisation's self-check: its sea on pitch alone, `sea`, from pitch's stationary
    /// linear response on the no-roll plane, to `t_end` (`None` when interrupted).
    fn on_the_no_roll_plane<M: LaneModel>(
        &self,
        model: impl Fn(&Run) -> Run<M>,
        sea: crate::sea::Sea,
    ) -> Option<PitchCheck> {
        let run = model(&self.seaway.run);
        let (x, xd) = PitchResponse::of(run.params()).stationary_state(&sea);
        let left_at = |t: f64, upcrossings: u64, time: f64| PitchCheck {
            mean_square: f64::NAN,
            rate_mean_square: f64::NAN,
            zero_upcrossings: upcrossings,
            time,
            left_domain: Some(t),
            pitch_spectrum: None,
        };
        // A sea so violent that its stationary pitch starts outside the model's domain
        // (1 + x ≤ 0) leaves it at t = 0.
        let Ok(run) = run.with_initial(crate::model::State::new(x, xd, 0.0, 0.0)) else {
            return Some(left_at(0.0, 0, 0.0));
        };
        let run = run
            .driven_by(sea)
            .expect("the step was checked against the band's top at validation");
        let (mut square, mut rate_square, mut upcrossings) = (0.0, 0.0, 0_u64);
        let mut before: Option<(f64, f64)> = None;
        let sampling = self.seaway.sampling;
        let mut welch = sampling.welch();
        let outcome = run.simulate(
            &mut |step, t: f64, y: &crate::model::State| {
                let (x, xd) = (y[crate::model::X], y[crate::model::X_DOT]);
                if step % sampling.stride == 0 {
                    welch.push(x);
                }
                if let Some((t_before, x_before)) = before {
                    square += x * x * (t - t_before);
                    rate_square += xd * xd * (t - t_before);
                    upcrossings += u64::from(x_before <= 0.0 && x > 0.0);
                }
                before = Some((t, x));
            },
            self.ctl.stop,
        );
        let time = before.map_or(0.0, |(t, _)| t);
        match outcome.ending {
            Ending::Interrupted { .. } => None,
            Ending::Completed => Some(PitchCheck {
                mean_square: square / time,
                rate_mean_square: rate_square / time,
                zero_upcrossings: upcrossings,
                time,
                left_domain: None,
                pitch_spectrum: Some(welch.finish()),
            }),
            Ending::Capsized { t } | Ending::Diverged { t, .. } => {
                Some(left_at(t, upcrossings, time))
            }
        }
    }
}

/// What a realisation's self-check on the no-roll plane measured, from t = 0 (the run starts
/// stationary) to `t_end`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PitchCheck {
    /// The time average of x², each step's end weighted by its length.
    pub mean_square: f64,
    /// The time average of ẋ², the same way.
    pub rate_mean_square: f64,
    /// The upcrossings of x through 0.
    pub zero_upcrossings: u64,
    /// The time they were taken over.
    pub time: f64,
    /// The time the run left the model's domain (the spring collapsed in a sea too violent
    /// for the model): its averages are then not numbers, and it is left out.
    pub left_domain: Option<f64>,
    /// The periodograms of x (`None` once pooled into the result's spectra, or when the run
    /// left the domain).
    pub pitch_spectrum: Option<Density>,
}

/// A realisation's periodograms of x and φ, to its end or failure.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spectra {
    /// Of x.
    pub pitch: Density,
    /// Of φ.
    pub roll: Density,
}

/// What one realisation did.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Realisation {
    /// Its number r.
    pub realisation: u64,
    /// The time of its first |φ| beyond the threshold: a failure (`None`: it did not fail).
    pub exceedance: Option<f64>,
    /// The time it left the model's domain (the spring collapsed, or the state stopped being
    /// finite) without having failed (`None`: it did not).
    pub left_domain: Option<f64>,
    /// Its largest |φ| (radians), to its end or failure.
    pub max_roll: f64,
    /// Its largest |x|, to its end or failure.
    pub max_pitch: f64,
    /// Its forcing's significant amplitude, `4·√(Σᵢ aᵢ²/2)`.
    pub significant: f64,
    /// Its upcrossings of |φ| through each level, from the spin-up on.
    pub upcrossings: Vec<u64>,
    /// The time |φ| spent above each level, from the spin-up on: the steps that end above it,
    /// each for its length.
    pub time_above: Vec<f64>,
    /// The time over which they were counted: from the spin-up to its end or failure.
    pub counted_for: f64,
    /// Its self-check on the no-roll plane (`None`: not one of those checked).
    pub self_check: Option<PitchCheck>,
    /// Its periodograms (`None` once pooled into the result's spectra: a result keeps the
    /// pooled ones alone, so that its memory does not grow by a spectrum a realisation).
    pub spectra: Option<Spectra>,
}

impl Plan for Seaway {
    fn planned(&self) -> usize {
        self.spec.realisations as usize
    }

    /// Every realisation to its end (a failure ends one early), and those checked once more;
    /// each step sums one cosine per component, four times.
    ///
    /// Memory: the realisations kept, and on each thread a sea's components, a block's
    /// periodograms (three of them a realisation, until pooled) and the estimators at work (a
    /// segment's samples and its transform, three of them).
    fn estimate(&self) -> Estimate {
        let runs = self.spec.realisations + self.spec.self_check.min(self.spec.realisations);
        let threads = rayon::current_num_threads() as f64;
        let spectra = 3 * (SPECTRUM_SEGMENT / 2 + 1) * std::mem::size_of::<f64>();
        let welch = 3 * SPECTRUM_SEGMENT * (std::mem::size_of::<f64>() + 16);
        Estimate {
            runs,
            steps: runs as f64 * self.run.steps() as f64,
            bytes: self.spec.realisations as f64 * std::mem::size_of::<Realisation>() as f64
                + threads
                    * (self.spec.sea.components * std::mem::size_of::<Component>()
                        + REALISATIONS_PER_THREAD * spectra
                        + welch) as f64,
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        &[
            "exposure",
            "survival",
            "upcrossings",
            "selfcheck",
            "spectra",
        ]
    }
}

impl Experiment for Seaway {
    type Result = SeawayResult;

    fn run(&self, ctl: Control) -> SeawayResult {
        run_whole(self, ctl)
    }
}

/// The units are the realisations, in order.
impl Divisible for Seaway {
    type Unit = Realisation;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Seaway(self.spec.clone())
    }

    fn units(&self) -> usize {
        self.spec.realisations as usize
    }

    fn run_units<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> Box<dyn Iterator<Item = Option<Realisation>> + 'a> {
        ctl.progress.add_planned(units.len() as u64);
        // A realisation is a whole plain run (about a second at T = 3000 with 200
        // components), so a block is a few per thread, not the engine's thousands: its units
        // reach the checkpoint, and a live viewer, every few seconds.
        let block = ctl
            .block
            .min(REALISATIONS_PER_THREAD * rayon::current_num_threads())
            .max(1);
        Box::new((0..units.len()).step_by(block).flat_map(move |start| {
            let block = &units[start..(start + block).min(units.len())];
            block
                .par_iter()
                .map(|&r| {
                    let done = self.realisation(r as u64, ctl);
                    ctl.progress.point_done();
                    done
                })
                .collect::<Vec<_>>()
        }))
    }

    /// The realisations' spectra are pooled as they come and taken out of them, so that what
    /// is kept of a realisation does not hold a spectrum.
    fn assemble(&self, units: &mut dyn Iterator<Item = Option<Realisation>>) -> SeawayResult {
        let mut pool = SpectraPool::new();
        let realisations: Vec<Realisation> = units
            .flatten()
            .map(|mut r| {
                pool.take(&mut r);
                r
            })
            .collect();
        SeawayResult::of(self, realisations, &pool)
    }
}

/// The probability of a failure by one exposure time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Exposure {
    /// The exposure time T.
    pub time: f64,
    /// The failures by T, k.
    pub failures: u64,
    /// The realisations observed to T, n (those that left the domain before T without
    /// failing are not).
    pub observed: u64,
    /// k/n (`None` when n = 0).
    pub probability: Option<f64>,
    /// Wilson's interval.
    pub wilson: Option<Interval>,
    /// Clopper–Pearson's interval.
    pub clopper_pearson: Option<Interval>,
}

/// The upcrossing rate of |φ| through one level, pooled over the realisations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Upcrossings {
    /// The level, in degrees.
    pub level_degrees: f64,
    /// The upcrossings counted, all realisations together.
    pub count: u64,
    /// The time they were counted over, all realisations together.
    pub time: f64,
    /// The rate ν = count/time (`None` when no time was counted).
    pub rate: Option<f64>,
    /// The ratio estimator's standard error of ν (`None` with fewer than two realisations).
    pub standard_error: Option<f64>,
    /// The share of the time |φ| spent above the level, all realisations together (`None`
    /// when no time was counted).
    pub time_fraction_above: Option<f64>,
}

/// A step of the survival function with Greenwood's standard error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurvivalPoint {
    /// The Kaplan–Meier step.
    #[serde(flatten)]
    pub step: SurvivalStep,
    /// Greenwood's standard error of the survival, `S·√Σ dᵢ/(nᵢ(nᵢ − dᵢ))` (`None` once the
    /// survival is 0).
    pub standard_error: Option<f64>,
}

/// A seaway study's result.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeawayResult {
    /// What was computed.
    pub spec: SeawaySpec,
    /// The share of m0 the sea state's band keeps.
    pub band_share: f64,
    /// The realisations present, in order.
    pub realisations: Vec<Realisation>,
    /// The probability of a failure by each exposure time.
    pub exposures: Vec<Exposure>,
    /// The survival function, P(no failure by t).
    pub survival: Vec<SurvivalPoint>,
    /// The upcrossing rate through each level.
    pub upcrossings: Vec<Upcrossings>,
    /// The failures' rate past the tail's start.
    pub tail: TailRate,
    /// The pooled spectra of x and φ, beside the forcing's and pitch's linear response.
    pub spectra: PooledSpectra,
    /// The self-check against pitch's linear response (`None` when no realisation present was
    /// checked, or when the response has no finite variance: undamped pitch resonant in the
    /// band).
    pub self_check: Option<SelfCheck>,
    /// Planned and present realisations.
    pub completeness: Completeness,
}

impl SeawayResult {
    /// The result of `seaway` from the realisations present.
    fn of(seaway: &Seaway, realisations: Vec<Realisation>, pool: &SpectraPool) -> Self {
        let spectra = PooledSpectra::of(seaway, pool);
        let spec = &seaway.spec;
        let t_end = spec.base.t_end;
        let exposures = spec
            .exposures
            .iter()
            .map(|&time| {
                let failures = realisations
                    .iter()
                    .filter(|r| r.exceedance.is_some_and(|t| t <= time))
                    .count() as u64;
                let observed = realisations
                    .iter()
                    .filter(|r| {
                        r.exceedance.is_some_and(|t| t <= time)
                            || r.left_domain.is_none_or(|t| t >= time)
                    })
                    .count() as u64;
                Exposure {
                    time,
                    failures,
                    observed,
                    probability: (observed > 0).then(|| failures as f64 / observed as f64),
                    wilson: wilson(failures, observed, spec.confidence),
                    clopper_pearson: clopper_pearson(failures, observed, spec.confidence),
                }
            })
            .collect();
        let lifetimes: Vec<Lifetime> = realisations
            .iter()
            .map(|r| match (r.exceedance, r.left_domain) {
                (Some(t), _) => Lifetime {
                    time: t,
                    censored: false,
                },
                (None, Some(t)) => Lifetime {
                    time: t,
                    censored: true,
                },
                (None, None) => Lifetime {
                    time: t_end,
                    censored: true,
                },
            })
            .collect();
        let tail = TailRate::of(&lifetimes, spec);
        let mut greenwood = 0.0;
        let survival = kaplan_meier(&lifetimes)
            .into_iter()
            .map(|step| {
                let (n, d) = (step.at_risk as f64, step.events as f64);
                if n > d {
                    greenwood += d / (n * (n - d));
                }
                SurvivalPoint {
                    step,
                    standard_error: (step.survival > 0.0).then(|| step.survival * greenwood.sqrt()),
                }
            })
            .collect();
        let upcrossings = spec
            .levels_degrees
            .iter()
            .enumerate()
            .map(|(i, &level_degrees)| upcrossing_rate(level_degrees, i, &realisations))
            .collect();
        let self_check = SelfCheck::of(seaway, &realisations);
        Self {
            spec: spec.clone(),
            band_share: seaway.state.band_share(),
            upcrossings,
            tail,
            spectra,
            self_check,
            completeness: Completeness {
                planned: spec.realisations as usize,
                present: realisations.len(),
            },
            realisations,
            exposures,
            survival,
        }
    }
}

/// The realisations' periodograms summed, in their order.
struct SpectraPool {
    pitch: Density,
    roll: Density,
    check: Density,
}

impl SpectraPool {
    fn new() -> Self {
        let bins = SPECTRUM_SEGMENT / 2 + 1;
        Self {
            pitch: Density::empty(bins),
            roll: Density::empty(bins),
            check: Density::empty(bins),
        }
    }

    /// Adds `r`'s periodograms, and takes them out of it.
    fn take(&mut self, r: &mut Realisation) {
        if let Some(s) = r.spectra.take() {
            self.pitch.add(&s.pitch);
            self.roll.add(&s.roll);
        }
        if let Some(c) = r.self_check.as_mut().and_then(|c| c.pitch_spectrum.take()) {
            self.check.add(&c);
        }
    }
}

/// The spectra of x and φ pooled over the realisations (Welch's estimates, see the module's
/// documentation), at the bins `omega`, beside the forcing's and pitch's linear response.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PooledSpectra {
    /// The bins' angular frequencies, 0 to the Nyquist frequency.
    pub omega: Vec<f64>,
    /// The sampling interval of x and φ.
    pub interval: f64,
    /// The forcing's spectrum S(Ω) (0 outside the band, where the sea has no component).
    pub forcing: Vec<f64>,
    /// Pitch's linear response to it on the no-roll plane, `|H(Ω)|² S(Ω)`.
    pub linear_pitch: Vec<f64>,
    /// The same seen through the estimates' window: what the self-check's estimate of pitch
    /// should read, the resonance narrower than a bin spread over the window's lobe (`None`:
    /// undamped pitch resonant in the band).
    pub linear_pitch_windowed: Option<Vec<f64>>,
    /// The segments of the realisations' spectra.
    pub segments: u32,
    /// Their pooled spectrum of x (`None` with no segment: runs shorter than a segment).
    pub pitch: Option<Vec<f64>>,
    /// Of φ.
    pub roll: Option<Vec<f64>>,
    /// The segments of the self-check's runs.
    pub check_segments: u32,
    /// Their pooled spectrum of x, on the no-roll plane.
    pub check_pitch: Option<Vec<f64>>,
}

impl PooledSpectra {
    /// The pooled spectra, beside the forcing's and pitch's linear response.
    fn of(seaway: &Seaway, pool: &SpectraPool) -> Self {
        let SpectraPool { pitch, roll, check } = pool;
        let reference = seaway.reference_spectra();
        Self {
            omega: reference.omega.clone(),
            interval: seaway.sampling.interval,
            forcing: reference.forcing.clone(),
            linear_pitch: reference.linear_pitch.clone(),
            linear_pitch_windowed: reference.linear_pitch_windowed.clone(),
            segments: pitch.segments,
            pitch: pitch.mean(),
            roll: roll.mean(),
            check_segments: check.segments,
            check_pitch: check.mean(),
        }
    }
}

/// What a study's spectra are drawn against, made from its specification alone: the bins,
/// the forcing's S(Ω), pitch's linear response |H|²S and the same seen through the window.
#[derive(Debug, Clone, PartialEq)]
struct ReferenceSpectra {
    omega: Vec<f64>,
    forcing: Vec<f64>,
    linear_pitch: Vec<f64>,
    linear_pitch_windowed: Option<Vec<f64>>,
}

impl ReferenceSpectra {
    /// The reference of `seaway` (a quadrature a bin: a second or so of work).
    fn of(seaway: &Seaway) -> Self {
        let interval = seaway.sampling.interval;
        let omega = density::frequencies(SPECTRUM_SEGMENT, interval);
        let (lo, hi) = seaway.state.band();
        let spectrum = seaway.state.spectrum();
        let forcing: Vec<f64> = omega
            .iter()
            .map(|&w| {
                if (lo..=hi).contains(&w) {
                    spectrum.density(w)
                } else {
                    0.0
                }
            })
            .collect();
        let response = PitchResponse::of(&seaway.spec.base.params);
        let bin = omega[1];
        let linear_pitch_windowed = omega
            .iter()
            .map(|&at| {
                let kernel = |w: f64| {
                    density::window_kernel(SPECTRUM_SEGMENT, interval, at - w)
                        + density::window_kernel(SPECTRUM_SEGMENT, interval, at + w)
                };
                response.expected_through(&seaway.state, bin / 8.0, &kernel)
            })
            .collect();
        Self {
            linear_pitch: omega
                .iter()
                .zip(&forcing)
                .map(|(&w, s)| response.gain(w) * s)
                .collect(),
            linear_pitch_windowed,
            omega,
            forcing,
        }
    }
}

/// The failures' rate past the tail's start, with its interval and a test of the constant
/// rate it assumes (see the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TailRate {
    /// Where the tail starts, t0.
    pub tail_from: f64,
    /// The failures past t0, d.
    pub failures: u64,
    /// The time at risk past t0, `Σ (tᵢ − t0)⁺` over the realisations' failure or censoring
    /// times.
    pub exposure: f64,
    /// λ = d / exposure (`None` with no time at risk).
    pub rate: Option<f64>,
    /// Garwood's interval of λ at the study's confidence.
    pub garwood: Option<Interval>,
    /// The Kolmogorov–Smirnov distance between the survival past t0 and `e^{−λ(t − t0)}`
    /// (`None` with fewer than ten failures past t0).
    pub ks_distance: Option<f64>,
    /// Its p-value by the parametric bootstrap (`None` with it).
    pub ks_p_value: Option<f64>,
}

/// The bootstrap's resamples of the tail's Kolmogorov–Smirnov test.
const TAIL_RESAMPLES: usize = 200;

impl TailRate {
    /// The tail rate of `lifetimes` (failures, and times censored at) as `spec` asks.
    fn of(lifetimes: &[Lifetime], spec: &SeawaySpec) -> Self {
        let t0 = spec.tail_start();
        let (events, exposure) = at_risk_past(lifetimes, t0);
        let failures = events as u64;
        let test = (events >= MIN_TAIL_EVENTS)
            .then(|| {
                escape(
                    lifetimes,
                    &EscapeFit {
                        tail_from: Some(t0),
                        lattice: None,
                        resamples: TAIL_RESAMPLES,
                        seed: spec.sea.seed,
                    },
                )
            })
            .flatten();
        TailRate {
            tail_from: t0,
            failures,
            exposure,
            rate: (exposure > 0.0).then(|| failures as f64 / exposure),
            garwood: garwood(failures, exposure, spec.confidence),
            ks_distance: test.map(|e| e.ks_distance),
            ks_p_value: test.map(|e| e.ks_p_value),
        }
    }
}

/// One quantity of the self-check: the realisations' estimate with its standard error, and
/// the closed form it estimates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Checked {
    /// The realisations' estimate.
    pub ensemble: f64,
    /// Its standard error (`None` with fewer than two realisations).
    pub standard_error: Option<f64>,
    /// The closed form.
    pub expected: f64,
}

impl Checked {
    /// `(ensemble − expected) / standard_error`.
    pub fn z(&self) -> Option<f64> {
        self.standard_error
            .filter(|&se| se > 0.0)
            .map(|se| (self.ensemble - self.expected) / se)
    }

    /// `ensemble / expected − 1`.
    pub fn relative_difference(&self) -> f64 {
        self.ensemble / self.expected - 1.0
    }
}

/// The self-check on the no-roll plane (see the module's documentation): the realisations'
/// σ_x, σ_ẋ and rate of zero upcrossings of x against pitch's linear response to the sea
/// state, `√∫|H|²S`, `√∫Ω²|H|²S` and Rice's rate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SelfCheck {
    /// The realisations checked whose run stayed in the model's domain.
    pub realisations: u64,
    /// Those whose run left it (a sea too violent for the model), left out.
    pub left_domain: u64,
    /// The response's closed-form variances.
    pub expected: ResponseMoments,
    /// σ_x: the square root of the realisations' mean of their mean squares; its standard
    /// error by the delta method, `SE(mean)/(2σ)`.
    pub sigma_x: Checked,
    /// σ_ẋ, the same way.
    pub sigma_x_rate: Checked,
    /// The rate of zero upcrossings of x, pooled (count over time) with the ratio
    /// estimator's standard error, against Rice's rate. Rice's formula is exact for a
    /// Gaussian x; a record whose variance is carried by the few components inside pitch's
    /// narrow resonance is not Gaussian, and its zeros follow its dominant component: at the
    /// default sea near ω1 its rate is below Rice's by 6·10⁻⁴ relative, many of its small
    /// standard errors. So the check of this one is its relative difference, within
    /// [`RICE_TOLERANCE`]: a frequency in the wrong unit (a factor 2π) or the wrong moment
    /// moves it much further.
    pub zero_upcrossing_rate: Checked,
}

impl SelfCheck {
    /// The self-check of `realisations` (`None` when none of them was checked, or the
    /// response has no finite variance).
    fn of(seaway: &Seaway, realisations: &[Realisation]) -> Option<Self> {
        let checks: Vec<&PitchCheck> = realisations
            .iter()
            .filter_map(|r| r.self_check.as_ref())
            .collect();
        let expected = PitchResponse::of(&seaway.spec.base.params).expected(&seaway.state)?;
        let inside: Vec<&PitchCheck> = checks
            .iter()
            .copied()
            .filter(|c| c.left_domain.is_none())
            .collect();
        if inside.is_empty() {
            return None;
        }
        let n = inside.len() as f64;
        let sigma = |square: &dyn Fn(&PitchCheck) -> f64, expected: f64| {
            let mean = inside.iter().map(|c| square(c)).sum::<f64>() / n;
            let spread = inside
                .iter()
                .map(|c| (square(c) - mean).powi(2))
                .sum::<f64>();
            let sigma = mean.sqrt();
            Checked {
                ensemble: sigma,
                standard_error: (inside.len() >= 2)
                    .then(|| (spread / (n - 1.0) / n).sqrt() / (2.0 * sigma)),
                expected: expected.sqrt(),
            }
        };
        let (_, _, rate, standard_error) =
            pooled_rate(inside.iter().map(|c| (c.zero_upcrossings, c.time)));
        Some(SelfCheck {
            realisations: inside.len() as u64,
            left_domain: (checks.len() - inside.len()) as u64,
            expected,
            sigma_x: sigma(&|c| c.mean_square, expected.variance),
            sigma_x_rate: sigma(&|c| c.rate_mean_square, expected.rate_variance),
            zero_upcrossing_rate: Checked {
                ensemble: rate?,
                standard_error,
                expected: expected.rice_rate(),
            },
        })
    }

    /// Its quantities, named as its table names them.
    pub fn quantities(&self) -> [(&'static str, Checked); 3] {
        [
            ("sigma_x", self.sigma_x),
            ("sigma_xdot", self.sigma_x_rate),
            ("zero_upcrossing_rate", self.zero_upcrossing_rate),
        ]
    }

    /// Whether σ_x's and σ_ẋ's z-scores are within [`SELF_CHECK_ALARM`] and the rate of zero
    /// upcrossings within [`RICE_TOLERANCE`] of Rice's.
    pub fn passed(&self) -> bool {
        [self.sigma_x, self.sigma_x_rate]
            .iter()
            .all(|q| q.z().is_none_or(|z| z.abs() <= SELF_CHECK_ALARM))
            && self.zero_upcrossing_rate.relative_difference().abs() <= RICE_TOLERANCE
    }
}

/// The band the figure and the recording draw about the survival: this many Greenwood
/// standard errors each side (a pointwise 95 % band).
pub const SURVIVAL_BAND_ERRORS: f64 = 1.96;

impl SeawayResult {
    /// The survival function as a staircase of `(t, value)` from `(0, 1)` to `t_end`: each
    /// step drawn at its time, from the value before it to `value` of it; the staircase ends
    /// at the first step that has no value.
    pub fn survival_staircase(
        &self,
        value: impl Fn(&SurvivalPoint) -> Option<f64>,
    ) -> Vec<(f64, f64)> {
        let mut points = vec![(0.0, 1.0)];
        for p in &self.survival {
            let Some(v) = value(p) else { break };
            let before = points.last().map_or(1.0, |&(_, v)| v);
            points.push((p.step.time, before));
            points.push((p.step.time, v));
        }
        if let Some(&(_, last)) = points.last() {
            points.push((self.spec.base.t_end, last));
        }
        points
    }

    /// The staircase of the survival's band, [`SURVIVAL_BAND_ERRORS`] Greenwood standard
    /// errors below it (`side` −1) or above it (`side` +1), within [0, 1].
    pub fn survival_band(&self, side: f64) -> Vec<(f64, f64)> {
        self.survival_staircase(|p| {
            p.standard_error
                .map(|se| (p.step.survival + side * SURVIVAL_BAND_ERRORS * se).clamp(0.0, 1.0))
        })
    }
}

impl SeawayResult {
    /// The tail rate's line of the report.
    pub(super) fn tail_report(&self) -> String {
        let t = &self.tail;
        let (Some(rate), Some(g)) = (t.rate, t.garwood) else {
            return format!("no time at risk past t = {}\n", number(t.tail_from));
        };
        let c = (self.spec.confidence * 100.0).to_string();
        let ks = match (t.ks_distance, t.ks_p_value) {
            (Some(d), Some(p)) => format!(
                "; Kolmogorov–Smirnov against e^(−λ(t − t0)): D = {d:.4}, p = {p:.3}{}",
                if p < 0.05 {
                    " (not a constant rate: do not extrapolate 1 − e^(−λT))"
                } else {
                    ""
                }
            ),
            _ => format!("; no test of a constant rate with fewer than {MIN_TAIL_EVENTS} failures"),
        };
        format!(
            "failures past t0 = {}: {} over {} of time at risk, rate λ = {rate:.4e}, {c} % \
             Garwood [{:.4e}, {:.4e}]{ks}\n",
            number(t.tail_from),
            t.failures,
            number(t.exposure),
            g.lo,
            g.hi
        )
    }

    /// The self-check's lines of the report.
    fn self_check_report(&self) -> String {
        let Some(check) = &self.self_check else {
            return if self.spec.self_check == 0 {
                "no self-check (--self-check 0)\n".into()
            } else {
                "no self-check: no checked realisation stayed in the model's domain, or pitch \
                 is undamped (c1 = 0) at a resonance in the band\n"
                    .into()
            };
        };
        let z = |q: &Checked| q.z().map_or("no z".into(), |z| format!("z = {z:+.2}"));
        let se = |q: &Checked| {
            q.standard_error
                .map_or(String::new(), |se| format!(" ± {se:.2e}"))
        };
        let mut text = format!(
            "self-check on the no-roll plane ({} realisations{}, the sea on pitch from its \
             stationary linear response):\n",
            check.realisations,
            if check.left_domain > 0 {
                format!(", {} more left the domain", check.left_domain)
            } else {
                String::new()
            }
        );
        for (what, q, closed_form) in [
            ("σ_x", &check.sigma_x, "√∫|H|²S dΩ"),
            ("σ_ẋ", &check.sigma_x_rate, "√∫Ω²|H|²S dΩ"),
            (
                "zero upcrossings of x",
                &check.zero_upcrossing_rate,
                "Rice's √(m2/m0)/2π",
            ),
        ] {
            text.push_str(&format!(
                "  {what} = {:.5e}{} against {closed_form} = {:.5e} ({}, {:+.3} %)\n",
                q.ensemble,
                se(q),
                q.expected,
                z(q),
                100.0 * q.relative_difference()
            ));
        }
        if !check.passed() {
            text.push_str(&format!(
                "  the self-check FAILED (σ's z-score beyond ±{SELF_CHECK_ALARM}, or the \
                 zeros' rate more than {} % from Rice's): the sea's normalisation, the step or \
                 the model is not what the closed forms assume\n",
                100.0 * RICE_TOLERANCE
            ));
        }
        text
    }
}

/// The pooled upcrossing rate through level number `i` (`level_degrees`) of `realisations`.
fn upcrossing_rate(level_degrees: f64, i: usize, realisations: &[Realisation]) -> Upcrossings {
    let (count, time, rate, standard_error) = pooled_rate(
        realisations
            .iter()
            .map(|r| (r.upcrossings[i], r.counted_for)),
    );
    let above: f64 = realisations.iter().map(|r| r.time_above[i]).sum();
    Upcrossings {
        level_degrees,
        count,
        time,
        rate,
        standard_error,
        time_fraction_above: (time > 0.0).then(|| above / time),
    }
}

/// The rate of events pooled over records of (count cᵢ, time Tᵢ): Σcᵢ, ΣTᵢ, ν = Σcᵢ/ΣTᵢ
/// (`None` with no time) and the ratio estimator's standard error
/// `√(n/(n−1) · Σ (cᵢ − ν Tᵢ)²) / ΣTᵢ` (`None` with fewer than two records).
fn pooled_rate(
    records: impl Iterator<Item = (u64, f64)> + Clone,
) -> (u64, f64, Option<f64>, Option<f64>) {
    let (count, time, n) = records
        .clone()
        .fold((0_u64, 0.0, 0_usize), |(c, t, n), (ci, ti)| {
            (c + ci, t + ti, n + 1)
        });
    let rate = (time > 0.0).then(|| count as f64 / time);
    let standard_error = rate.filter(|_| n >= 2).map(|rate| {
        let squares: f64 = records.map(|(c, t)| (c as f64 - rate * t).powi(2)).sum();
        let n = n as f64;
        (n / (n - 1.0) * squares).sqrt() / time
    });
    (count, time, rate, standard_error)
}

impl ExperimentResult for SeawayResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        s.title.clone().unwrap_or_else(|| {
            let j = &s.sea.spectrum;
            format!(
                "roll beyond {}° in an irregular sea{}, {} realisations — JONSWAP fs = {}, Ωp = \
                 {}, γ = {}, {} components, seed {}; {}; {}",
                number(s.threshold_degrees()),
                super::range::of_ship(s.ship.as_ref()),
                s.realisations,
                number(j.significant),
                number(j.peak),
                number(j.gamma),
                s.sea.components,
                s.sea.seed,
                s.base.params.except(&Harmonic::PARAMS),
                super::settings(&s.base)
            )
        })
    }

    /// The realisations; the exposures (`time,failures,observed,p,wilson_lo,wilson_hi,cp_lo,
    /// cp_hi`); the survival function.
    fn tables(&self) -> Vec<Table<'_>> {
        let interval = |i: Option<Interval>| match i {
            Some(i) => [number(i.lo), number(i.hi)],
            None => [String::new(), String::new()],
        };
        let mut header = columns(&[
            "realisation",
            "exceedance_t",
            "left_domain_t",
            "max_abs_phi",
            "max_abs_x",
            "significant",
            "counted_for",
        ]);
        for prefix in ["upcrossings", "time_above"] {
            header.extend(
                self.spec
                    .levels_degrees
                    .iter()
                    .map(|&l| format!("{prefix}_{}", number(l)).into()),
            );
        }
        header.extend(columns(&[
            "check_mean_square_x",
            "check_mean_square_xdot",
            "check_zero_upcrossings",
            "check_left_domain_t",
        ]));
        vec![
            Table {
                companion: None,
                header,
                rows: Box::new(self.realisations.iter().map(|r| {
                    let mut row = vec![
                        r.realisation.to_string(),
                        optional(r.exceedance),
                        optional(r.left_domain),
                        number(r.max_roll),
                        number(r.max_pitch),
                        number(r.significant),
                        number(r.counted_for),
                    ];
                    row.extend(r.upcrossings.iter().map(u64::to_string));
                    row.extend(r.time_above.iter().map(|&t| number(t)));
                    row.extend(match &r.self_check {
                        Some(c) => [
                            optional(c.left_domain.is_none().then_some(c.mean_square)),
                            optional(c.left_domain.is_none().then_some(c.rate_mean_square)),
                            c.zero_upcrossings.to_string(),
                            optional(c.left_domain),
                        ],
                        None => Default::default(),
                    });
                    row
                })),
            },
            Table {
                companion: Some("exposure"),
                header: columns(&[
                    "exposure_t",
                    "failures",
                    "observed",
                    "p",
                    "wilson_lo",
                    "wilson_hi",
                    "cp_lo",
                    "cp_hi",
                ]),
                rows: Box::new(self.exposures.iter().map(move |e| {
                    let [wl, wh] = interval(e.wilson);
                    let [cl, ch] = interval(e.clopper_pearson);
                    vec![
                        number(e.time),
                        e.failures.to_string(),
                        e.observed.to_string(),
                        optional(e.probability),
                        wl,
                        wh,
                        cl,
                        ch,
                    ]
                })),
            },
            Table {
                companion: Some("survival"),
                header: columns(&[
                    "t",
                    "at_risk",
                    "failures",
                    "censored",
                    "survival",
                    "standard_error",
                ]),
                rows: Box::new(self.survival.iter().map(|p| {
                    vec![
                        number(p.step.time),
                        p.step.at_risk.to_string(),
                        p.step.events.to_string(),
                        p.step.censored.to_string(),
                        number(p.step.survival),
                        optional(p.standard_error),
                    ]
                })),
            },
            Table {
                companion: Some("upcrossings"),
                header: columns(&[
                    "level_deg",
                    "count",
                    "time",
                    "rate",
                    "standard_error",
                    "time_fraction_above",
                ]),
                rows: Box::new(self.upcrossings.iter().map(|u| {
                    vec![
                        number(u.level_degrees),
                        u.count.to_string(),
                        number(u.time),
                        optional(u.rate),
                        optional(u.standard_error),
                        optional(u.time_fraction_above),
                    ]
                })),
            },
            Table {
                companion: Some("spectra"),
                header: columns(&[
                    "omega",
                    "forcing_S",
                    "linear_pitch_H2S",
                    "linear_pitch_windowed",
                    "pitch",
                    "roll",
                    "check_pitch",
                ]),
                rows: Box::new(self.spectra.omega.iter().enumerate().map(|(k, &w)| {
                    let s = &self.spectra;
                    let bin = |v: &Option<Vec<f64>>| optional(v.as_ref().map(|v| v[k]));
                    vec![
                        number(w),
                        number(s.forcing[k]),
                        number(s.linear_pitch[k]),
                        bin(&s.linear_pitch_windowed),
                        bin(&s.pitch),
                        bin(&s.roll),
                        bin(&s.check_pitch),
                    ]
                })),
            },
            Table {
                companion: Some("selfcheck"),
                header: columns(&[
                    "quantity",
                    "ensemble",
                    "standard_error",
                    "expected",
                    "z",
                    "relative_difference",
                    "realisations",
                ]),
                rows: Box::new(self.self_check.iter().flat_map(|check| {
                    check.quantities().into_iter().map(move |(name, q)| {
                        vec![
                            name.to_string(),
                            number(q.ensemble),
                            optional(q.standard_error),
                            number(q.expected),
                            optional(q.z()),
                            number(q.relative_difference()),
                            check.realisations.to_string(),
                        ]
                    })
                })),
            },
        ]
    }

    fn report(&self) -> Option<String> {
        let c = (self.spec.confidence * 100.0).to_string();
        let mut text = format!(
            "the sea state's band keeps {:.6} of m0; {} of {} realisations, each to t = {} or \
             its first |φ| > {}°\n",
            self.band_share,
            self.completeness.present,
            self.completeness.planned,
            number(self.spec.base.t_end),
            number(self.spec.threshold_degrees())
        );
        for e in &self.exposures {
            let (Some(p), Some(w), Some(cp)) = (e.probability, e.wilson, e.clopper_pearson) else {
                text.push_str(&format!(
                    "P(failure by t = {}): no realisation observed\n",
                    number(e.time)
                ));
                continue;
            };
            text.push_str(&format!(
                "P(failure by t = {}) = {}/{} = {p:.4}, {c} % Wilson [{:.4}, {:.4}], \
                 Clopper–Pearson [{:.4}, {:.4}]\n",
                number(e.time),
                e.failures,
                e.observed,
                w.lo,
                w.hi,
                cp.lo,
                cp.hi
            ));
        }
        for u in &self.upcrossings {
            if let (Some(rate), se) = (u.rate, u.standard_error) {
                text.push_str(&format!(
                    "upcrossings of |φ| through {}°: {} over t = {}, rate {rate:.4e}{} per unit \
                     time\n",
                    number(u.level_degrees),
                    u.count,
                    number(u.time),
                    se.map_or(String::new(), |se| format!(" ± {se:.1e}"))
                ));
            }
        }
        text.push_str(&self.tail_report());
        text.push_str(&self.self_check_report());
        Some(text)
    }

    /// The probabilities, the survival, the upcrossing rates, the tail rate and the
    /// self-check, with the study's size.
    fn json(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({
            "realisations": self.completeness.planned,
            "present": self.completeness.present,
            "complete": self.completeness.is_complete(),
            "t_end": self.spec.base.t_end,
            "threshold_degrees": self.spec.threshold_degrees(),
            "confidence": self.spec.confidence,
            "band_share": self.band_share,
            "exposures": self.exposures.iter().map(|e| serde_json::json!({
                "exposure": e.time,
                "k": e.failures,
                "n": e.observed,
                "p": e.probability,
                "wilson": e.wilson.map(|i| [i.lo, i.hi]),
                "clopper_pearson": e.clopper_pearson.map(|i| [i.lo, i.hi]),
            })).collect::<Vec<_>>(),
            "survival": self.survival,
            "upcrossings": self.upcrossings,
            "tail": serde_json::json!({
                "tail_from": self.tail.tail_from,
                "failures": self.tail.failures,
                "exposure": self.tail.exposure,
                "rate": self.tail.rate,
                "garwood": self.tail.garwood.map(|i| [i.lo, i.hi]),
                "ks_distance": self.tail.ks_distance,
                "ks_p_value": self.tail.ks_p_value,
            }),
            "self_check": self.self_check.map(|c| serde_json::json!({
                "realisations": c.realisations,
                "left_domain": c.left_domain,
                "passed": c.passed(),
                "quantities": c.quantities().iter().map(|(name, q)| serde_json::json!({
                    "quantity": name,
                    "ensemble": q.ensemble,
                    "standard_error": q.standard_error,
                    "expected": q.expected,
                    "z": q.z(),
                    "relative_difference": q.relative_difference(),
                })).collect::<Vec<_>>(),
            })),
        }))
    }
}
