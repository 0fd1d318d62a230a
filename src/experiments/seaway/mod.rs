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
use super::transient::statistics::{kaplan_meier, Lifetime, SurvivalStep};
use super::ExperimentSpec;
use super::{Experiment, ExperimentResult, Plan};
use crate::model::forcing::Harmonic;
use crate::model::lanes::LaneModel;
use crate::model::ship::ShipSpec;
use crate::sea::{Component, SeaSpec, SeaState};
use crate::simulation::{Ending, ModelChoice, Run, RunSpec, WithModel};
use crate::work::{columns, number, optional, Completeness, Control, Estimate, Table};
use rayon::prelude::*;
use statistics::{clopper_pearson, wilson, Interval};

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
        if !(self.spin_up.is_finite() && self.spin_up >= 0.0 && self.spin_up < t_end) {
            return Err(ExperimentError::setting(
                ScanSetting::Option("spin-up"),
                number(self.spin_up),
                format!("must be a time in [0, t_end = {})", number(t_end)),
            ));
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
            run,
            model: ModelChoice::of(self.ship.as_ref()),
        })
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

/// A checked seaway study, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Seaway {
    spec: SeawaySpec,
    state: SeaState,
    /// The run every realisation drives (the pendulum's; the ship's through `model`).
    run: Run,
    model: ModelChoice,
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
        let run = model(&self.seaway.run)
            .driven_by(sea)
            .expect("the step was checked against the band's top at validation");
        let spec = &self.seaway.spec;
        let levels: Vec<f64> = spec.levels_degrees.iter().map(|l| l.to_radians()).collect();
        let mut upcrossings = vec![0_u64; levels.len()];
        let mut time_above = vec![0.0_f64; levels.len()];
        let (mut max_roll, mut max_pitch) = (0.0_f64, 0.0_f64);
        // The previous sample from the spin-up on: its time and |φ|.
        let mut before: Option<(f64, f64)> = None;
        let outcome = run.simulate(
            &mut |_step, t: f64, y: &crate::model::State| {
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
        })
    }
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
}

impl Plan for Seaway {
    fn planned(&self) -> usize {
        self.spec.realisations as usize
    }

    /// Every realisation to its end (a failure ends one early); each step sums one cosine
    /// per component, four times.
    fn estimate(&self) -> Estimate {
        let runs = self.spec.realisations;
        Estimate {
            runs,
            steps: runs as f64 * self.run.steps() as f64,
            bytes: runs as f64 * std::mem::size_of::<Realisation>() as f64
                + rayon::current_num_threads() as f64
                    * self.spec.sea.components as f64
                    * std::mem::size_of::<Component>() as f64,
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        &["exposure", "survival", "upcrossings"]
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

    fn assemble(&self, units: &mut dyn Iterator<Item = Option<Realisation>>) -> SeawayResult {
        let realisations: Vec<Realisation> = units.flatten().collect();
        SeawayResult::of(self, realisations)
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
    /// Planned and present realisations.
    pub completeness: Completeness,
}

impl SeawayResult {
    /// The result of `seaway` from the realisations present.
    fn of(seaway: &Seaway, realisations: Vec<Realisation>) -> Self {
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
        Self {
            spec: spec.clone(),
            band_share: seaway.state.band_share(),
            upcrossings,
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

/// The pooled upcrossing rate through level number `i` (`level_degrees`) of `realisations`.
fn upcrossing_rate(level_degrees: f64, i: usize, realisations: &[Realisation]) -> Upcrossings {
    let count: u64 = realisations.iter().map(|r| r.upcrossings[i]).sum();
    let time: f64 = realisations.iter().map(|r| r.counted_for).sum();
    let above: f64 = realisations.iter().map(|r| r.time_above[i]).sum();
    let rate = (time > 0.0).then(|| count as f64 / time);
    let n = realisations.len() as f64;
    let standard_error = rate.filter(|_| realisations.len() >= 2).map(|rate| {
        let squares: f64 = realisations
            .iter()
            .map(|r| (r.upcrossings[i] as f64 - rate * r.counted_for).powi(2))
            .sum();
        (n / (n - 1.0) * squares).sqrt() / time
    });
    Upcrossings {
        level_degrees,
        count,
        time,
        rate,
        standard_error,
        time_fraction_above: (time > 0.0).then(|| above / time),
    }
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
        Some(text)
    }
}
