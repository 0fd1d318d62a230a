//! What kind of motion a run settles into, judged from its stroboscopic sections (the state
//! once per forcing period, `t = k·2π/Ω`) over the steady window and, when it was computed,
//! the largest Lyapunov exponent.
//!
//! # The rules, in order
//!
//! 1. A run that capsized or diverged is [`Regime::Capsized`] or [`Regime::Diverged`].
//! 2. Fewer than [`MIN_SECTIONS`] sections: [`Regime::Transient`] (too few to tell).
//! 3. **Periodic** with period `p`: the smallest `p` (at most a quarter of the sections, so
//!    that the pattern repeats at least four times) such that every section is within
//!    [`PERIODIC_TOLERANCE`] of the motion's amplitude (or within
//!    [`QUIET_AMPLITUDE`] absolutely) of the section `p` periods later. Roll at Ω/2 with
//!    pitch at Ω is period 2. But if the sections are still converging (rule 5) at a proper
//!    divisor of `p`, the motion is **transient**: the spiral along which a period-2 motion
//!    is approached can bring sections 6 or 8 periods apart together first.
//! 4. **Chaotic** when the exponent exceeds [`NEUTRAL_EXPONENT`].
//! 5. **Transient** when the sections are still converging: some return time brings them
//!    within [`NEAR_RETURN`] of the amplitude, and the return distance shrinks faster than
//!    [`DRIFT_RATE`].
//! 6. With an exponent: **quasi-periodic** when it is within ±[`NEUTRAL_EXPONENT`] of zero, or
//!    below that but the sections lie on a curve (their [`thickness`] is
//!    under [`CURVE_THICKNESS`]: a torus whose finite-window exponent happened to dip);
//!    otherwise **transient** (contracting towards an attractor not yet reached).
//!    Without an exponent: **quasi-periodic** when the sections lie on a curve, otherwise
//!    **chaotic**.
//!
//! The tolerances below were measured on a calibration sweep of 412 runs of the paper's kind,
//! each also run ten times longer; `docs/CALIBRATION.md` gives the study and how each number
//! follows from it.

use crate::simulation::{Ending, Section};
use nalgebra::{Matrix4, Vector4};
use std::fmt;

/// Below this amplitude (radians for φ, spring extensions for x) a mode counts as at rest: the
/// roll amplitude `a2` decides [`Classification::roll_excited`], a signal whose largest
/// deviation from its mean is smaller has frequency 0 in its spectrum ([`crate::analysis::Frequencies`]), and sections
/// closer than this always count as the same point. Roll that has died out still decays from
/// its initial value at about the damping rate: after T = 3000 it is of order 10⁻⁴, while
/// excited roll has a2 ≥ 0.06 (see `docs/CALIBRATION.md`).
pub const QUIET_AMPLITUDE: f64 = 1e-3;

/// Fewest sections in the window for a verdict other than [`Regime::Transient`].
pub const MIN_SECTIONS: usize = 16;

/// Sections this close, relative to the motion's amplitude, count as the same point.
pub const PERIODIC_TOLERANCE: f64 = 0.02;

/// Exponents within ± this of zero (per unit time) are neutral: the finite-window estimate
/// cannot be told from zero.
pub const NEUTRAL_EXPONENT: f64 = 1.5e-3;

/// Sections whose return distance shrinks faster than this (log per unit time) are still
/// converging.
pub const DRIFT_RATE: f64 = -1e-3;

/// Sections whose best return distance, relative to the amplitude, is above this are not
/// converging towards a periodic motion, whatever the fitted drift.
pub const NEAR_RETURN: f64 = 0.1;

/// Sections thinner than this (see [`thickness`]) lie on a curve.
pub const CURVE_THICKNESS: f64 = 0.3;

/// Number of nearest neighbours in the groups of [`thickness`].
const NEIGHBOURS: usize = 5;

/// The kind of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// The sections repeat with some period (in forcing periods).
    Periodic,
    /// Bounded, not periodic, with no sensitive dependence: motion on a torus.
    QuasiPeriodic,
    /// Bounded, not periodic, with a positive largest Lyapunov exponent.
    Chaotic,
    /// The roll angle passed the capsize angle.
    Capsized,
    /// The state left the physical domain or stopped being finite.
    Diverged,
    /// Not settled yet: too few sections, or the sections are still converging.
    Transient,
}

impl fmt::Display for Regime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Regime::Periodic => "periodic",
            Regime::QuasiPeriodic => "quasi-periodic",
            Regime::Chaotic => "chaotic",
            Regime::Capsized => "capsized",
            Regime::Diverged => "diverged",
            Regime::Transient => "transient",
        })
    }
}

impl Regime {
    /// The regime in words with its period where it has one: `periodic, period 2`, `chaotic`.
    pub fn with_period(self, period: Option<u32>) -> String {
        match period {
            Some(k) => format!("{self}, period {k}"),
            None => self.to_string(),
        }
    }
}

/// The verdict on a window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Classification {
    /// The kind of motion.
    pub regime: Regime,
    /// The period in forcing periods, for periodic motion.
    pub period: Option<u32>,
    /// Whether the roll mode is on: the roll amplitude `a2` over the window is at least
    /// [`QUIET_AMPLITUDE`].
    pub roll_excited: bool,
}

/// Numbers measured on the stroboscopic sections of a window, on which the classification
/// rests.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SectionMeasures {
    /// Number of sections in the window.
    pub sections: usize,
    /// The length distances are divided by: the larger of `a1` and `a2`, but at least
    /// [`QUIET_AMPLITUDE`] / [`PERIODIC_TOLERANCE`] = 0.05, so that sections closer than
    /// [`QUIET_AMPLITUDE`] always count as the same point.
    pub scale: f64,
    /// The smallest return time (forcing periods) at which the sections repeat to within
    /// [`PERIODIC_TOLERANCE`], if any.
    pub period: Option<u32>,
    /// The return time, in forcing periods, whose return distance is smallest.
    pub best_return: u32,
    /// `max_k |s(k+p) − s(k)|` at `p = best_return`, divided by `scale`.
    pub return_distance: f64,
    /// The slope, per unit of model time, of the logarithm of `|s(k+p) − s(k)|` at
    /// `p = best_return`: negative while the sections still converge.
    pub drift_rate: f64,
}

impl SectionMeasures {
    /// Measures the sections of a window (at least two) of a motion whose pitch and roll
    /// amplitudes over the window are `a1` and `a2`.
    pub fn new(sections: &[Section], a1: f64, a2: f64) -> Self {
        let n = sections.len();
        let scale = a1.max(a2).max(QUIET_AMPLITUDE / PERIODIC_TOLERANCE);
        let returns: Vec<f64> = (1..=(n / 4).max(1))
            .map(|p| return_distance(sections, p) / scale)
            .collect();
        let period = returns
            .iter()
            .position(|&r| r <= PERIODIC_TOLERANCE)
            .map(|i| i as u32 + 1);
        let best = (0..returns.len())
            .min_by(|&a, &b| returns[a].total_cmp(&returns[b]))
            .unwrap_or(0);
        Self {
            sections: n,
            scale,
            period,
            best_return: best as u32 + 1,
            return_distance: returns.get(best).copied().unwrap_or(0.0),
            drift_rate: drift_rate(sections, best + 1),
        }
    }

    /// Whether the sections are still converging (rule 5 of the module documentation).
    pub fn converging(&self) -> bool {
        self.return_distance <= NEAR_RETURN && self.drift_rate < DRIFT_RATE
    }

    /// Whether the sections are converging towards a motion whose period is a proper divisor
    /// of `period`: while a period-2 motion is approached along a slowly turning spiral,
    /// sections 6 or 8 periods apart can repeat within the tolerance before sections 2 apart
    /// do.
    fn converging_to_a_divisor_of(&self, sections: &[Section], period: u32) -> bool {
        (1..period).filter(|&d| period.is_multiple_of(d)).any(|d| {
            let d = d as usize;
            return_distance(sections, d) / self.scale <= NEAR_RETURN
                && drift_rate(sections, d) < DRIFT_RATE
        })
    }
}

/// Classifies the steady window of a run that ended with `ending`, from its sections, its
/// pitch and roll amplitudes `a1`, `a2` over the window, and the largest Lyapunov exponent
/// over the window when it was computed. See the module documentation for the rules.
pub fn classify(
    ending: &Ending,
    sections: &[Section],
    a1: f64,
    a2: f64,
    exponent: Option<f64>,
) -> Classification {
    let roll_excited = a2 >= QUIET_AMPLITUDE;
    let verdict = |regime, period| Classification {
        regime,
        period,
        roll_excited,
    };
    match ending {
        Ending::Capsized { .. } => return verdict(Regime::Capsized, None),
        Ending::Diverged { .. } => return verdict(Regime::Diverged, None),
        Ending::Completed | Ending::Interrupted { .. } => {}
    }
    if sections.len() < MIN_SECTIONS {
        return verdict(Regime::Transient, None);
    }
    let measures = SectionMeasures::new(sections, a1, a2);
    if let Some(period) = measures.period {
        return if measures.converging_to_a_divisor_of(sections, period) {
            verdict(Regime::Transient, None)
        } else {
            verdict(Regime::Periodic, Some(period))
        };
    }
    if exponent.is_some_and(|e| e > NEUTRAL_EXPONENT) {
        return verdict(Regime::Chaotic, None);
    }
    if measures.converging() {
        return verdict(Regime::Transient, None);
    }
    let on_a_curve = || thickness(sections) < CURVE_THICKNESS;
    let regime = match exponent {
        Some(e) if e >= -NEUTRAL_EXPONENT || on_a_curve() => Regime::QuasiPeriodic,
        Some(_) => Regime::Transient,
        None if on_a_curve() => Regime::QuasiPeriodic,
        None => Regime::Chaotic,
    };
    verdict(regime, None)
}

/// `max_k |s(k+p) − s(k)|` over the window.
fn return_distance(sections: &[Section], p: usize) -> f64 {
    sections
        .windows(p + 1)
        .map(|w| (w[p].state - w[0].state).norm())
        .fold(0.0, f64::max)
}

/// Least-squares slope of `ln |s(k+p) − s(k)|` against time (0 with fewer than 3 points).
fn drift_rate(sections: &[Section], p: usize) -> f64 {
    let points: Vec<(f64, f64)> = sections
        .windows(p + 1)
        .map(|w| (w[0].t, (w[p].state - w[0].state).norm()))
        .filter(|&(_, d)| d > 0.0)
        .map(|(t, d)| (t, d.ln()))
        .collect();
    if points.len() < 3 {
        return 0.0;
    }
    let n = points.len() as f64;
    let mean_t = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_log = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut tt, mut tl) = (0.0, 0.0);
    for &(t, l) in &points {
        tt += (t - mean_t) * (t - mean_t);
        tl += (t - mean_t) * (l - mean_log);
    }
    if tt > 0.0 {
        tl / tt
    } else {
        0.0
    }
}

/// How far the sections are from lying on a curve: for each section and its five nearest
/// neighbours, the ratio of the second to the first principal axis of the group; the median
/// over the sections. Near 0 on a smooth curve, of order 1 for a cloud (0 for fewer than three
/// sections).
pub fn thickness(sections: &[Section]) -> f64 {
    let n = sections.len();
    if n < 3 {
        return 0.0;
    }
    let neighbours = NEIGHBOURS.min(n - 1);
    let points: Vec<Vector4<f64>> = sections.iter().map(|s| s.state).collect();
    let mut ratios: Vec<f64> = points
        .iter()
        .map(|p| {
            let mut by_distance: Vec<(f64, usize)> = points
                .iter()
                .enumerate()
                .map(|(j, q)| ((q - p).norm(), j))
                .collect();
            by_distance.select_nth_unstable_by(neighbours, |a, b| a.0.total_cmp(&b.0));
            let group = &by_distance[..=neighbours];
            let centre =
                group.iter().map(|&(_, j)| points[j]).sum::<Vector4<f64>>() / group.len() as f64;
            let mut covariance = Matrix4::zeros();
            for &(_, j) in group {
                let d = points[j] - centre;
                covariance += d * d.transpose();
            }
            let mut axes = covariance.symmetric_eigenvalues();
            axes.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
            if axes[0] > 0.0 {
                (axes[1].max(0.0) / axes[0]).sqrt()
            } else {
                0.0
            }
        })
        .collect();
    let middle = n / 2;
    *ratios.select_nth_unstable_by(middle, f64::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::State;
    use std::f64::consts::TAU;

    fn sections(point: impl Fn(usize) -> State, n: usize) -> Vec<Section> {
        (0..n)
            .map(|k| Section {
                k: k as u64,
                t: k as f64 * 6.0,
                state: point(k),
                running_exponent: None,
                log_stretch: None,
            })
            .collect()
    }

    /// Fifty sections turning by the golden angle on a circle: a quasi-periodic motion's.
    fn turning_on_a_circle() -> Vec<Section> {
        let rotation = TAU * (5f64.sqrt() - 1.0) / 2.0;
        sections(
            |k| {
                let a = rotation * k as f64;
                State::new(0.1 * a.cos(), 0.1 * a.sin(), 0.2 * a.cos(), 0.0)
            },
            50,
        )
    }

    /// Fifty sections scattered deterministically: the logistic map at r = 4 drives each
    /// component.
    fn scattered() -> Vec<Section> {
        let mut u = [0.1, 0.2, 0.3, 0.4];
        let points: Vec<State> = (0..50)
            .map(|_| {
                for v in &mut u {
                    *v = 4.0 * *v * (1.0 - *v);
                }
                State::from(u) * 0.3
            })
            .collect();
        sections(|k| points[k], 50)
    }

    #[test]
    fn regimes_display_in_kebab_case() {
        assert_eq!(Regime::QuasiPeriodic.to_string(), "quasi-periodic");
        assert_eq!(
            serde_json::to_string(&Regime::QuasiPeriodic).unwrap(),
            "\"quasi-periodic\""
        );
        assert_eq!(Regime::Transient.to_string(), "transient");
    }

    #[test]
    fn alternating_sections_are_period_two() {
        let s = sections(
            |k| {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                State::new(0.03, 0.01, 0.2 * sign, 0.05 * sign)
            },
            50,
        );
        let c = classify(&Ending::Completed, &s, 0.03, 0.2, Some(-0.002));
        assert_eq!(c.regime, Regime::Periodic);
        assert_eq!(c.period, Some(2));
        assert!(c.roll_excited);
    }

    #[test]
    fn points_turning_on_a_circle_are_quasi_periodic() {
        let s = turning_on_a_circle();
        for exponent in [Some(0.0003), None] {
            let c = classify(&Ending::Completed, &s, 0.1, 0.2, exponent);
            assert_eq!(c.regime, Regime::QuasiPeriodic, "{exponent:?}");
        }
        let c = classify(&Ending::Completed, &s, 0.1, 0.2, Some(0.01));
        assert_eq!(c.regime, Regime::Chaotic);
    }

    #[test]
    fn a_spiral_into_a_point_is_transient() {
        let s = sections(
            |k| {
                let r = 0.02 * (-0.003 * 6.0 * k as f64).exp();
                let a = 0.7 * k as f64;
                State::new(0.05 + r * a.cos(), r * a.sin(), 0.0, 0.0)
            },
            50,
        );
        let c = classify(&Ending::Completed, &s, 0.07, 0.0, None);
        assert_eq!(c.regime, Regime::Transient);
        assert!(!c.roll_excited);
    }

    #[test]
    fn scattered_sections_without_an_exponent_are_chaotic() {
        let s = scattered();
        let c = classify(&Ending::Completed, &s, 0.3, 0.3, None);
        assert_eq!(c.regime, Regime::Chaotic);
    }

    #[test]
    fn the_drift_rate_is_the_logarithmic_slope_of_the_return_distances() {
        // Sections closing in exponentially, at λ per unit time: every return distance shrinks
        // so, whatever the lag; with fewer than three distances there is no slope.
        let lambda = 0.004;
        let s = sections(
            |k| State::new(0.3 * (-lambda * 6.0 * k as f64).exp(), 0.0, 0.1, 0.0),
            40,
        );
        for lag in [1, 2, 5] {
            let rate = drift_rate(&s, lag);
            assert!((rate + lambda).abs() < 1e-12, "lag {lag}: {rate}");
        }
        assert_eq!(drift_rate(&s[..3], 1), 0.0);
        assert!((drift_rate(&s[..4], 1) + lambda).abs() < 1e-12);
        // Sections that repeat exactly (a distance of 0 has no logarithm) are left out.
        let settled_first = sections(
            |k| {
                let t = 6.0 * k.saturating_sub(10) as f64;
                State::new(0.3 * (-lambda * t).exp(), 0.0, 0.1, 0.0)
            },
            40,
        );
        let rate = drift_rate(&settled_first, 1);
        assert!((rate + lambda).abs() < 1e-12, "{rate}");
    }

    #[test]
    fn the_thickness_is_zero_on_a_line_or_a_point_and_of_order_one_in_a_cloud() {
        let line = sections(
            |k| State::new(0.1 + 0.01 * k as f64, 0.2 - 0.02 * k as f64, 0.05, 0.0),
            30,
        );
        assert!(thickness(&line) < 1e-6, "{}", thickness(&line));
        let point = sections(|_| State::new(0.1, 0.2, 0.3, 0.0), 30);
        assert_eq!(thickness(&point), 0.0);
        let grid = sections(
            |k| State::new((k % 6) as f64 * 0.01, (k / 6) as f64 * 0.01, 0.0, 0.0),
            36,
        );
        assert!(thickness(&grid) > 0.3, "{}", thickness(&grid));
        // Few sections: three or four (each then a neighbour of every other) have a
        // thickness, fewer none.
        let triangle = [
            State::new(0.0, 0.0, 0.0, 0.0),
            State::new(1.0, 0.0, 0.0, 0.0),
            State::new(0.0, 1.0, 0.0, 0.0),
        ];
        assert!(thickness(&sections(|k| triangle[k], 3)) > 0.3);
        let square = [
            triangle[0],
            triangle[1],
            triangle[2],
            State::new(1.0, 1.0, 0.0, 0.0),
        ];
        assert!(thickness(&sections(|k| square[k], 4)) > 0.3);
        assert_eq!(thickness(&sections(|k| triangle[k], 2)), 0.0);
        assert_eq!(thickness(&[]), 0.0);
    }

    #[test]
    fn a_regime_reads_with_its_period() {
        assert_eq!(Regime::Periodic.with_period(Some(2)), "periodic, period 2");
        assert_eq!(Regime::Chaotic.with_period(None), "chaotic");
    }

    #[test]
    fn near_returns_that_do_not_shrink_are_no_convergence() {
        // Turning by a third of a turn and a little more: every third section comes back
        // within 6 % of the amplitude (inside NEAR_RETURN, outside PERIODIC_TOLERANCE), by
        // the same distance all along — no drift: a motion on a curve, not one still
        // converging.
        let rotation = TAU * (1.0 / 3.0 + 0.005);
        let s = sections(
            |k| {
                let a = rotation * k as f64;
                State::new(0.1 * a.cos(), 0.1 * a.sin(), 0.0, 0.0)
            },
            50,
        );
        let m = SectionMeasures::new(&s, 0.1, 0.0);
        assert_eq!(m.best_return, 3);
        assert!(m.return_distance > PERIODIC_TOLERANCE && m.return_distance < NEAR_RETURN);
        assert!(m.drift_rate.abs() < 1e-9, "{m:?}");
        assert!(!m.converging());
        let c = classify(&Ending::Completed, &s, 0.1, 0.0, None);
        assert_eq!(c.regime, Regime::QuasiPeriodic);
    }

    /// Sections of a motion alternating in roll (period 2), with a spiral in (x, ẋ) of radius
    /// `r·e^{−λt}` turning by a sixth of a turn a section: sections six apart come back
    /// close long before sections two apart do.
    fn period_two_with_a_spiral(r: f64, lambda: f64) -> Vec<Section> {
        sections(
            |k| {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let (a, radius) = (TAU / 6.0 * k as f64, r * (-lambda * 6.0 * k as f64).exp());
                State::new(radius * a.cos(), radius * a.sin(), 0.2 * sign, 0.0)
            },
            50,
        )
    }

    #[test]
    fn a_spiral_into_a_period_two_orbit_is_transient_though_sections_six_apart_repeat() {
        // Still converging (λ = 0.003 > −DRIFT_RATE) towards period 2, its sections two apart
        // near (0.087 of the amplitude): transient, not period 6.
        let s = period_two_with_a_spiral(0.01, 0.003);
        assert_eq!(SectionMeasures::new(&s, 0.01, 0.2).period, Some(6));
        let c = classify(&Ending::Completed, &s, 0.01, 0.2, None);
        assert_eq!((c.regime, c.period), (Regime::Transient, None));
        // Not shrinking: a period-6 motion.
        let steady = period_two_with_a_spiral(0.01, 0.0);
        let c = classify(&Ending::Completed, &steady, 0.01, 0.2, None);
        assert_eq!((c.regime, c.period), (Regime::Periodic, Some(6)));
        // Shrinking, but sections two apart not near (0.15 of the amplitude): period 6 too.
        let far = period_two_with_a_spiral(0.0175, 0.003);
        let c = classify(&Ending::Completed, &far, 0.0175, 0.2, None);
        assert_eq!((c.regime, c.period), (Regime::Periodic, Some(6)));
    }

    #[test]
    fn the_exponent_decides_between_a_torus_and_a_transient_off_a_curve() {
        // A cloud of sections: a neutral exponent is a motion on a torus of higher dimension
        // (quasi-periodic), a negative one a motion still contracting (transient); on a curve
        // the sections say quasi-periodic whatever the exponent below the chaotic one.
        let cloud = scattered();
        let regime = |s: &[Section], e| classify(&Ending::Completed, s, 0.3, 0.3, Some(e)).regime;
        assert_eq!(regime(&cloud, 0.0), Regime::QuasiPeriodic);
        assert_eq!(regime(&cloud, -0.001), Regime::QuasiPeriodic);
        assert_eq!(regime(&cloud, -0.01), Regime::Transient);
        let circle = turning_on_a_circle();
        assert_eq!(regime(&circle, -0.01), Regime::QuasiPeriodic);
    }

    #[test]
    fn endings_and_short_windows_decide_first() {
        let s = sections(|_| State::new(0.1, 0.0, 0.0, 0.0), 50);
        let capsized = classify(&Ending::Capsized { t: 5.0 }, &s, 0.1, 1.6, None);
        assert_eq!(capsized.regime, Regime::Capsized);
        assert!(capsized.roll_excited);
        let diverged = Ending::Diverged {
            t: 1.0,
            why: crate::simulation::Divergence::SpringCollapsed,
        };
        assert_eq!(
            classify(&diverged, &s, 0.1, 0.0, None).regime,
            Regime::Diverged
        );
        assert_eq!(
            classify(&Ending::Completed, &s[..MIN_SECTIONS - 1], 0.1, 0.0, None).regime,
            Regime::Transient
        );
        assert_eq!(
            classify(&Ending::Completed, &s[..MIN_SECTIONS], 0.1, 0.0, None).regime,
            Regime::Periodic
        );
        let rest = classify(&Ending::Completed, &s, 0.1, 0.0, None);
        assert_eq!((rest.regime, rest.period), (Regime::Periodic, Some(1)));
    }
}
