//! The statistics of lifetimes: the survival function with censoring (Kaplan–Meier), the
//! escape rate of its tail with a bootstrap confidence interval, whether the tail is
//! exponential at all, and the median lifetime.
//!
//! A lifetime is an event (the trajectory settled, or capsized, at that time) or censored (it
//! had not settled by the end of its run, and is known only to be longer).
//!
//! **The escape rate.** Past the tail's start `t0`, a chaotic saddle empties exponentially:
//! P(τ > t | τ > t0) = e^{−κ (t − t0)}. The maximum-likelihood estimate of κ from the
//! lifetimes beyond `t0`, censored ones included, is the number of events over the time spent
//! at risk, κ̂ = d / Σ (min(τᵢ, Tᵢ) − t0) (Lawless, *Statistical Models and Methods for
//! Lifetime Data*, §3.1). Lifetimes read at stroboscopic sections lie on a lattice (multiples
//! of the forcing period Δ) and their likelihood is geometric instead: the hazard per step is
//! h = d / (steps at risk) and κ̂ = −ln(1 − h)/Δ ([`EscapeFit::rate`]). The confidence
//! interval is the bootstrap's (the lifetimes resampled with replacement, the tail's start
//! re-estimated in each resample when it is the median), and its standard error κ̂/√d. By
//! default the tail starts at the median lifetime.
//!
//! **Is the tail exponential?** Three checks, all reported: the Kolmogorov–Smirnov distance
//! between the tail's survival and the fitted exponential, with its p-value from a parametric
//! bootstrap (exponential lifetimes of rate κ̂, censored as the data are); and κ fitted on the
//! first and on the second half of the tail, which agree for a constant escape rate and not
//! for, say, a power law.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One lifetime: `time`, an event or censored there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lifetime {
    /// The time of the event, or of the censoring.
    pub time: f64,
    /// `true` when the lifetime is only known to be longer than `time`.
    pub censored: bool,
}

/// A step of the survival function: from `time` on, `survival`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurvivalStep {
    /// The time of the events.
    pub time: f64,
    /// The lifetimes still at risk just before `time`.
    pub at_risk: usize,
    /// The events at `time`.
    pub events: usize,
    /// The lifetimes censored at `time`.
    pub censored: usize,
    /// P(τ > time), the Kaplan–Meier estimate.
    pub survival: f64,
}

/// The Kaplan–Meier estimate of P(τ > t): a step at every time with an event or a censoring,
/// in increasing time (censorings at a time count as after its events, the usual convention).
pub fn kaplan_meier(lifetimes: &[Lifetime]) -> Vec<SurvivalStep> {
    let mut sorted: Vec<Lifetime> = lifetimes.to_vec();
    sorted.sort_by(|a, b| a.time.total_cmp(&b.time));
    let mut steps = Vec::new();
    let mut at_risk = sorted.len();
    let mut survival = 1.0;
    let mut i = 0;
    while i < sorted.len() {
        let time = sorted[i].time;
        let same = sorted[i..].iter().take_while(|l| l.time == time).count();
        let events = sorted[i..i + same].iter().filter(|l| !l.censored).count();
        if events > 0 {
            survival *= 1.0 - events as f64 / at_risk as f64;
        }
        steps.push(SurvivalStep {
            time,
            at_risk,
            events,
            censored: same - events,
            survival,
        });
        at_risk -= same;
        i += same;
    }
    steps
}

/// P(τ > t) from the survival steps (1 before the first).
pub fn survival_at(steps: &[SurvivalStep], t: f64) -> f64 {
    steps
        .iter()
        .take_while(|s| s.time <= t)
        .last()
        .map_or(1.0, |s| s.survival)
}

/// The median lifetime: the first time at which the survival falls to one half or below
/// (`None` when it stays above: more than half censored).
pub fn median(steps: &[SurvivalStep]) -> Option<f64> {
    steps.iter().find(|s| s.survival <= 0.5).map(|s| s.time)
}

/// The events past `t0` among `lifetimes` and the time at risk past it, `Σ (tᵢ − t0)⁺`.
pub fn at_risk_past(lifetimes: &[Lifetime], t0: f64) -> (usize, f64) {
    let (mut events, mut exposure) = (0usize, 0.0);
    for l in lifetimes.iter().filter(|l| l.time > t0) {
        exposure += l.time - t0;
        events += usize::from(!l.censored);
    }
    (events, exposure)
}

/// How an escape rate is fitted to a set of lifetimes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EscapeFit {
    /// Where the tail starts (`None`: at the median lifetime).
    pub tail_from: Option<f64>,
    /// The spacing of the lattice the lifetimes lie on (the forcing period, for lifetimes
    /// read at stroboscopic sections), or `None` for lifetimes that take any value.
    pub lattice: Option<f64>,
    /// Bootstrap resamples for the confidence intervals (and, up to 500, the Kolmogorov–
    /// Smirnov test's simulated sets).
    pub resamples: usize,
    /// The seed of the resampling.
    pub seed: u64,
}

impl EscapeFit {
    /// κ̂ from the lifetimes beyond `t0`, with the events counted (`None` with no event, no
    /// time at risk, or, on a lattice, every lifetime of the tail ending at its first step).
    ///
    /// For continuous lifetimes, the events over the time at risk past `t0`. On a lattice of
    /// spacing Δ, a lifetime is only known to the step, so the likelihood is geometric: the
    /// hazard per step is h = d / (steps at risk), and κ̂ = −ln(1 − h)/Δ (the continuous
    /// estimate d/exposure would be biased low by about κΔ/2, a sixth at the tent map's
    /// κΔ = ln 1.5).
    pub fn rate(&self, lifetimes: &[Lifetime], t0: f64) -> Option<(f64, usize)> {
        let (events, exposure) = at_risk_past(lifetimes, t0);
        if events == 0 || exposure <= 0.0 {
            return None;
        }
        let kappa = match self.lattice {
            None => events as f64 / exposure,
            Some(step) => {
                let hazard = events as f64 * step / exposure;
                if hazard >= 1.0 {
                    return None;
                }
                -(-hazard).ln_1p() / step
            }
        };
        Some((kappa, events))
    }

    /// `t` moved down onto the lattice (unchanged without one).
    fn on_lattice(&self, t: f64) -> f64 {
        match self.lattice {
            Some(step) => step * (t / step + 1e-9).floor(),
            None => t,
        }
    }

    /// Where the tail starts: the given start, or the median lifetime; on the lattice.
    fn tail_start(&self, lifetimes: &[Lifetime]) -> Option<f64> {
        let t0 = self
            .tail_from
            .or_else(|| median(&kaplan_meier(lifetimes)))?;
        Some(self.on_lattice(t0))
    }

    /// The model's survival past `t0`, e^{−κ (t − t0)}, against the Kaplan–Meier survival of
    /// `tail` (lifetimes beyond `t0`, conditional on them): their largest distance, at each
    /// step and, for continuous lifetimes, just before it.
    fn ks_distance(&self, tail: &[Lifetime], t0: f64, kappa: f64) -> f64 {
        let model = |t: f64| (-kappa * (t - t0)).exp();
        let mut before = 1.0;
        let mut largest: f64 = 0.0;
        for step in kaplan_meier(tail) {
            let m = model(step.time);
            largest = largest.max((step.survival - m).abs());
            if self.lattice.is_none() {
                largest = largest.max((before - m).abs());
            }
            before = step.survival;
        }
        largest
    }

    /// The parametric bootstrap's p-value of a Kolmogorov–Smirnov distance `observed`: the
    /// share of `samples` sets of exponential lifetimes (rate `kappa`, on the lattice when
    /// there is one, as many as `tail`, each censored at its own lifetime's censoring time in
    /// `tail` when that one is censored, else at the tail's last time) whose distance, with κ
    /// refitted, is at least `observed`.
    fn ks_p_value(
        &self,
        tail: &[Lifetime],
        (t0, kappa, observed): (f64, f64, f64),
        samples: usize,
        rng: &mut ChaCha8Rng,
    ) -> f64 {
        let horizon = tail.iter().map(|l| l.time).fold(t0, f64::max);
        let mut at_least = 0usize;
        let mut simulated = vec![tail[0]; tail.len()];
        for _ in 0..samples {
            for (slot, original) in simulated.iter_mut().zip(tail) {
                let limit = if original.censored {
                    original.time
                } else {
                    horizon
                };
                let u: f64 = rng.random();
                let wait = -(-u).ln_1p() / kappa;
                let wait = match self.lattice {
                    Some(step) => step * (wait / step).ceil().max(1.0),
                    None => wait,
                };
                let time = t0 + wait;
                *slot = Lifetime {
                    time: time.min(limit),
                    censored: time >= limit,
                };
            }
            if let Some((k, _)) = self.rate(&simulated, t0) {
                if self.ks_distance(&simulated, t0, k) >= observed {
                    at_least += 1;
                }
            }
        }
        if samples == 0 {
            return f64::NAN;
        }
        (at_least as f64 + 1.0) / (samples as f64 + 1.0)
    }
}

/// The escape rate of a set of lifetimes and how far it can be trusted (see the module
/// documentation).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Escape {
    /// Where the tail starts.
    pub tail_from: f64,
    /// The events in the tail.
    pub tail_events: usize,
    /// The lifetimes in the tail (beyond `tail_from`), censored ones included.
    pub tail_lifetimes: usize,
    /// κ̂, per unit of model time.
    pub kappa: f64,
    /// Its standard error, κ̂/√d.
    pub kappa_error: f64,
    /// The bootstrap's 95 % confidence interval: 2.5 % and 97.5 % quantiles.
    pub kappa_interval: [f64; 2],
    /// κ̂ on the first and on the second half of the tail (the time from `tail_from` to the
    /// last lifetime halved); `NaN` where a half has no event.
    pub kappa_halves: [f64; 2],
    /// The Kolmogorov–Smirnov distance between the tail's survival and e^{−κ̂ (t − t0)}.
    pub ks_distance: f64,
    /// The probability of a distance at least as large for exponential lifetimes of rate κ̂,
    /// censored as these are (parametric bootstrap; `NaN` without resamples).
    pub ks_p_value: f64,
    /// The median lifetime and its bootstrap 95 % interval (`NaN` where undefined).
    pub median: f64,
    /// See `median`.
    pub median_interval: [f64; 2],
}

/// The fewest events in the tail for an escape rate to be reported.
pub const MIN_TAIL_EVENTS: usize = 10;

/// The escape rate of `lifetimes` as `fit` says; `None` when the tail has fewer than
/// [`MIN_TAIL_EVENTS`] events.
pub fn escape(lifetimes: &[Lifetime], fit: &EscapeFit) -> Option<Escape> {
    let t0 = fit.tail_start(lifetimes)?;
    let (kappa, tail_events) = fit.rate(lifetimes, t0)?;
    if tail_events < MIN_TAIL_EVENTS {
        return None;
    }
    let tail: Vec<Lifetime> = lifetimes.iter().copied().filter(|l| l.time > t0).collect();
    let end = tail.iter().map(|l| l.time).fold(t0, f64::max);
    let mid = fit.on_lattice(0.5 * (t0 + end));
    let first_half: Vec<Lifetime> = tail
        .iter()
        .map(|l| Lifetime {
            time: l.time.min(mid),
            censored: l.censored || l.time > mid,
        })
        .collect();
    let halves = [
        fit.rate(&first_half, t0).map_or(f64::NAN, |(k, _)| k),
        fit.rate(&tail, mid).map_or(f64::NAN, |(k, _)| k),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(fit.seed);
    let mut kappas = Vec::with_capacity(fit.resamples);
    let mut medians = Vec::with_capacity(fit.resamples);
    let mut sample = vec![lifetimes[0]; lifetimes.len()];
    for _ in 0..fit.resamples {
        for slot in sample.iter_mut() {
            *slot = lifetimes[rng.random_range(0..lifetimes.len())];
        }
        if let Some(t) = fit.tail_start(&sample) {
            if let Some((k, _)) = fit.rate(&sample, t) {
                kappas.push(k);
            }
        }
        medians.push(median(&kaplan_meier(&sample)).unwrap_or(f64::NAN));
    }
    let ks_distance = fit.ks_distance(&tail, t0, kappa);
    let ks_p_value = fit.ks_p_value(
        &tail,
        (t0, kappa, ks_distance),
        fit.resamples.min(500),
        &mut rng,
    );
    Some(Escape {
        tail_from: t0,
        tail_events,
        tail_lifetimes: tail.len(),
        kappa,
        kappa_error: kappa / (tail_events as f64).sqrt(),
        kappa_interval: interval(&mut kappas),
        kappa_halves: halves,
        ks_distance,
        ks_p_value,
        median: median(&kaplan_meier(lifetimes)).unwrap_or(f64::NAN),
        median_interval: interval(&mut medians),
    })
}

/// A mean with its standard error, over `n` values.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mean {
    /// The mean.
    pub mean: f64,
    /// Its standard error, the sample's standard deviation over √n (`NaN` for one value).
    pub error: f64,
    /// How many values.
    pub n: usize,
}

impl Mean {
    /// The mean of the finite `values` (`None` when there are none).
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let values: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        Some(Self {
            mean,
            error: (variance / n as f64).sqrt(),
            n,
        })
    }
}

/// The chaotic saddle's invariants from its Lyapunov exponent λ and escape rate κ (Kantz &
/// Grassberger, Physica D 17, 1985): for a saddle with one unstable direction, the
/// Kolmogorov–Sinai entropy of the trajectories that stay on it, h = λ − κ, and its partial
/// information dimension along the unstable direction, d = 1 − κ/λ. Defined when λ > 0 (a
/// saddle that stretches: a chaotic transient).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KantzGrassberger {
    /// h = λ − κ, per unit of model time.
    pub ks_entropy: f64,
    /// d = 1 − κ/λ.
    pub partial_dimension: f64,
}

impl KantzGrassberger {
    /// From λ and κ; `None` unless λ > 0.
    pub fn of(lyapunov: f64, kappa: f64) -> Option<Self> {
        (lyapunov > 0.0 && kappa.is_finite()).then(|| Self {
            ks_entropy: lyapunov - kappa,
            partial_dimension: 1.0 - kappa / lyapunov,
        })
    }
}

/// The 2.5 % and 97.5 % quantiles of `values` (`NaN`s left out; `NaN` when none is left).
fn interval(values: &mut Vec<f64>) -> [f64; 2] {
    values.retain(|v| v.is_finite());
    if values.is_empty() {
        return [f64::NAN; 2];
    }
    values.sort_by(f64::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    [at(0.025), at(0.975)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(tail_from: Option<f64>, lattice: Option<f64>, resamples: usize, seed: u64) -> EscapeFit {
        EscapeFit {
            tail_from,
            lattice,
            resamples,
            seed,
        }
    }

    /// `n` exponential lifetimes of rate `kappa` after `t0`, censored at `end`.
    fn exponential(n: usize, kappa: f64, t0: f64, end: f64, seed: u64) -> Vec<Lifetime> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let u: f64 = rng.random();
                let t = t0 - (1.0 - u).ln() / kappa;
                Lifetime {
                    time: t.min(end),
                    censored: t >= end,
                }
            })
            .collect()
    }

    #[test]
    fn kaplan_meier_is_the_empirical_survival_without_censoring_and_handles_it_with() {
        let l = |time, censored| Lifetime { time, censored };
        let steps = kaplan_meier(&[l(1.0, false), l(2.0, false), l(2.0, false), l(3.0, false)]);
        let s: Vec<f64> = steps.iter().map(|s| s.survival).collect();
        assert_eq!(s, [0.75, 0.25, 0.0]);
        // A censored lifetime leaves the risk set without an event: the next event's drop
        // is over the three left (the textbook example, 1 − 1/3 after 3/4).
        let steps = kaplan_meier(&[l(1.0, false), l(1.5, true), l(2.0, false), l(3.0, false)]);
        assert_eq!(steps[1].survival, 0.75);
        assert!((steps[2].survival - 0.75 * 0.5).abs() < 1e-15);
        assert_eq!(median(&steps), Some(2.0));
        assert_eq!(survival_at(&steps, 0.5), 1.0);
        assert_eq!(survival_at(&steps, 2.5), steps[2].survival);
    }

    #[test]
    fn the_escape_rate_of_exponential_lifetimes_is_found_within_its_interval() {
        // Censored at a time where a fifth still survive: the censoring must not bias κ.
        for (kappa, seed) in [(0.01, 1), (0.002, 2), (0.05, 3)] {
            let end = 1.6 / kappa;
            let lifetimes = exponential(4000, kappa, 0.0, end, seed);
            let censored = lifetimes.iter().filter(|l| l.censored).count();
            assert!(censored > 500, "{censored}");
            let e = escape(&lifetimes, &fit(Some(0.0), None, 400, 7)).unwrap();
            assert!(
                e.kappa_interval[0] <= kappa && kappa <= e.kappa_interval[1],
                "κ = {kappa}: {e:?}"
            );
            assert!((e.kappa - kappa).abs() < 3.0 * e.kappa_error, "{e:?}");
            // Exponential: the halves agree and the distance is not significant.
            assert!(
                (e.kappa_halves[0] - e.kappa_halves[1]).abs() < 0.15 * kappa,
                "{e:?}"
            );
            assert!(e.ks_p_value > 0.01, "{e:?}");
        }
    }

    #[test]
    fn a_power_law_tail_is_told_apart_from_an_exponential_one() {
        // P(τ > t) = (1 + t)^−1.5: the hazard falls with time.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let lifetimes: Vec<Lifetime> = (0..4000)
            .map(|_| {
                let u: f64 = rng.random();
                let t = (1.0 - u).powf(-1.0 / 1.5) - 1.0;
                Lifetime {
                    time: t.min(200.0),
                    censored: t >= 200.0,
                }
            })
            .collect();
        let e = escape(&lifetimes, &fit(None, None, 200, 3)).unwrap();
        assert!(e.kappa_halves[1] < 0.5 * e.kappa_halves[0], "{e:?}");
        assert!(e.ks_p_value < 0.01, "{e:?}");
    }

    #[test]
    fn the_escape_rate_of_an_open_tent_map_is_its_known_one() {
        // x → 3x (x < 1/2), 3(1 − x) (x ≥ 1/2) on [0, 1]: a third of the interval escapes
        // at each step, so P(τ > n) = (2/3)^n and κ = ln(3/2) per step.
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let lifetimes: Vec<Lifetime> = (0..20_000)
            .map(|_| {
                let mut x: f64 = rng.random();
                let mut n = 0;
                while (0.0..=1.0).contains(&x) && n < 40 {
                    x = if x < 0.5 { 3.0 * x } else { 3.0 * (1.0 - x) };
                    n += 1;
                }
                Lifetime {
                    time: f64::from(n),
                    censored: n == 40,
                }
            })
            .collect();
        let e = escape(&lifetimes, &fit(Some(2.0), Some(1.0), 400, 5)).unwrap();
        let kappa = 1.5f64.ln();
        // The map's lifetimes are whole steps: on the lattice the hazard per step is 1/3 and
        // κ = −ln(1 − 1/3) = ln(3/2) (the continuous estimate would give 1/3).
        assert!(
            e.kappa_interval[0] <= kappa && kappa <= e.kappa_interval[1],
            "{e:?} against {kappa}"
        );
        // And geometric lifetimes pass the lattice's goodness of fit, both halves alike.
        assert!(e.ks_p_value > 0.01, "{e:?}");
        assert!(
            (e.kappa_halves[0] - e.kappa_halves[1]).abs() < 0.1 * kappa,
            "{e:?}"
        );
        let continuous = escape(&lifetimes, &fit(Some(2.0), None, 0, 5)).unwrap();
        assert!(
            (continuous.kappa - 1.0 / 3.0).abs() < 0.01,
            "{continuous:?}"
        );
    }

    #[test]
    fn the_kantz_grassberger_relations_hold_for_the_open_tent_map() {
        // The open tent map of slope 3: λ = ln 3 on its saddle (a Cantor set), κ = ln(3/2),
        // so h = ln 2 (two branches, each visited alike) and d = ln 2 / ln 3, the middle-
        // thirds Cantor set's dimension.
        let kg = KantzGrassberger::of(3f64.ln(), 1.5f64.ln()).unwrap();
        assert!((kg.ks_entropy - 2f64.ln()).abs() < 1e-15);
        assert!((kg.partial_dimension - 2f64.ln() / 3f64.ln()).abs() < 1e-15);
        assert!(KantzGrassberger::of(-0.01, 0.002).is_none());
        let m = Mean::of([1.0, 2.0, 3.0, f64::NAN]).unwrap();
        assert_eq!((m.mean, m.n), (2.0, 3));
        assert!((m.error - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn too_few_events_give_no_escape_rate() {
        let lifetimes = exponential(30, 0.01, 0.0, 10.0, 5);
        assert!(escape(&lifetimes, &fit(None, None, 100, 1)).is_none());
    }
}
