//! When a run has converged on a periodic orbit: the test the ensemble engine applies to each
//! run's stroboscopic sections, one forcing period at a time.
//!
//! For each candidate period `p = 1, 2, …, MAX_PERIOD` (the first that passes wins), the
//! return steps `e(j) = |s(j) − s(j − p)|` of the sections `s` are taken component by
//! component over the last two blocks of `B` sections (`B` = the smallest multiple of `p` that
//! is at least [`BLOCK`]). The run has converged with period `p` when
//!
//! 1. **every component contracts**: its largest return step over the last block is at most
//!    [`SHRINK`] times that over the block before, or below [`NOISE_FLOOR`] in both (a
//!    component still growing, such as roll leaving an unstable no-roll orbit while pitch
//!    settles, vetoes the stop however small the total is);
//! 2. **what is left is small**: with `q` the measured contraction per `p` periods, the
//!    geometric tail `M/(1 − q)` of the largest last-block step `M` bounds how far the sections
//!    still have to go; it must be below [`TOLERANCE`].
//!
//! The period reported is the smallest divisor of `p` with which the last block already repeats
//! within the tolerance (a slowly turning spiral can pass the test first at a multiple of the
//! period). Amplitudes measured over one cycle after that are within the tolerance of the orbit's (see
//! `docs/CALIBRATION.md`, which also gives how much earlier than `T` the paper's runs stop).

use crate::model::State;
use std::collections::VecDeque;

/// The longest period looked for, in forcing periods (the bound of a basin's signatures too).
pub const MAX_PERIOD: usize = 16;

/// Sections per block of the contraction test, at least.
pub const BLOCK: usize = 8;

/// A component contracts when its block maximum shrinks at least by this factor.
pub const SHRINK: f64 = 0.98;

/// Return steps below this (absolute) are rounding noise: the component has converged.
pub const NOISE_FLOOR: f64 = 1e-12;

/// The bound on the distance still to go, in the state's max-norm, below which a run has
/// converged: ten times below the 10⁻⁴ to which early-stopped amplitudes must agree with the
/// full-length run.
pub const TOLERANCE: f64 = 1e-5;

/// The block length for period `p`.
fn block(p: usize) -> usize {
    p * BLOCK.div_ceil(p)
}

/// The most sections the test looks back over.
pub(crate) const HISTORY: usize = {
    let mut most = 0;
    let mut p = 1;
    while p <= MAX_PERIOD {
        let need = 2 * (p * BLOCK.div_ceil(p)) + p;
        if need > most {
            most = need;
        }
        p += 1;
    }
    most
};

/// The recent sections of one run and the verdict on them.
#[derive(Debug, Clone, Default)]
pub(crate) struct Convergence {
    recent: VecDeque<State>,
}

impl Convergence {
    /// Takes the next section; returns the period once the sections have converged.
    pub fn push(&mut self, section: State) -> Option<usize> {
        if self.recent.len() == HISTORY {
            self.recent.pop_front();
        }
        self.recent.push_back(section);
        let p = (1..=MAX_PERIOD).find(|&p| self.converged_with(p))?;
        Some(self.smallest_period_dividing(p))
    }

    /// The smallest divisor `d` of `p` with which the last block of sections already repeats
    /// within the tolerance: an orbit approached along a slow spiral can pass the contraction
    /// test first at a multiple of its period.
    fn smallest_period_dividing(&self, p: usize) -> usize {
        let n = self.recent.len();
        let b = block(p);
        (1..p)
            .filter(|d| p.is_multiple_of(*d))
            .find(|&d| {
                (n - b..n).all(|j| (self.recent[j] - self.recent[j - d]).amax() <= TOLERANCE)
            })
            .unwrap_or(p)
    }

    fn converged_with(&self, p: usize) -> bool {
        let b = block(p);
        let n = self.recent.len();
        if n < 2 * b + p {
            return false;
        }
        // The latest step alone must already be below the tolerance (a cheap first test).
        if (self.recent[n - 1] - self.recent[n - 1 - p]).amax() > TOLERANCE {
            return false;
        }
        let step = |j: usize, c: usize| (self.recent[j][c] - self.recent[j - p][c]).abs();
        let mut last = [0.0f64; 4];
        let mut before = [0.0f64; 4];
        for c in 0..4 {
            for j in n - b..n {
                last[c] = last[c].max(step(j, c));
            }
            for j in n - 2 * b..n - b {
                before[c] = before[c].max(step(j, c));
            }
            let settled = last[c] <= NOISE_FLOOR && before[c] <= NOISE_FLOOR;
            if !(settled || last[c] <= SHRINK * before[c]) {
                return false;
            }
        }
        let largest_last = last.iter().copied().fold(0.0, f64::max);
        let largest_before = before.iter().copied().fold(0.0, f64::max);
        if largest_last <= NOISE_FLOOR {
            return true;
        }
        let q = (largest_last / largest_before).powf(p as f64 / b as f64);
        largest_last / (1.0 - q) <= TOLERANCE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(points: impl Iterator<Item = State>) -> Option<(usize, usize)> {
        let mut c = Convergence::default();
        for (k, s) in points.enumerate() {
            if let Some(p) = c.push(s) {
                return Some((k, p));
            }
        }
        None
    }

    #[test]
    fn a_geometric_approach_to_a_period_two_orbit_stops_with_period_two() {
        // Sections alternate between ±0.2 in φ, approached at 0.9 per period.
        let points = (0..400).map(|k| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let off = 0.1 * 0.9f64.powi(k);
            State::new(0.05 + off, 0.01, 0.2 * sign + off, -0.03 * sign)
        });
        let (k, p) = feed(points).expect("converges");
        assert_eq!(p, 2);
        // The remaining distance 0.1·0.9^k/(1 − 0.9) falls below 1e-5 at k ≈ 109; the test
        // bounds it by the largest step of the last block of 8, a little above the latest.
        assert!((90..=115).contains(&k), "stopped at section {k}");
    }

    #[test]
    fn a_growing_component_vetoes_the_stop() {
        // Pitch settles fast, roll grows slowly from 1e-9: never converged.
        let points = (0..400).map(|k| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            State::new(
                0.05 + 0.1 * 0.5f64.powi(k),
                0.0,
                1e-9 * 1.01f64.powi(k) * sign,
                0.0,
            )
        });
        assert_eq!(feed(points), None);
    }

    #[test]
    fn quasi_periodic_sections_never_converge() {
        let rotation = std::f64::consts::TAU * (5f64.sqrt() - 1.0) / 2.0;
        let points = (0..400).map(|k| {
            let a = rotation * k as f64;
            State::new(0.1 * a.cos(), 0.1 * a.sin(), 0.0, 0.0)
        });
        assert_eq!(feed(points), None);
    }

    #[test]
    fn exactly_repeating_sections_converge_at_once() {
        let points = (0..100).map(|k| State::new([0.1, 0.2, 0.3][k % 3], 0.0, 0.0, 0.0));
        assert_eq!(feed(points), Some((2 * 9 + 3 - 1, 3)));
    }
}
