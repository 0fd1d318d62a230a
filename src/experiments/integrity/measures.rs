//! The integrity measures of one basin (see the module documentation of [`super`]): its safe
//! cells, the attractor they are measured from, and the safe area, LIM and IF in the plane's
//! scaled coordinates.

use crate::analysis::regime::Regime;
use crate::experiments::basin::{Attractor, BasinResult};

/// The unnormalised measures of one basin, in the plane's scaled coordinates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measures {
    /// Safe cells over cells present.
    pub safe_fraction: f64,
    /// The safe area (cells × cell area).
    pub safe_area: f64,
    /// The attractor's distance to the nearest capsizing cell (or to the window's edge).
    pub lim: f64,
    /// The largest safe disc's radius.
    pub integrity_factor: f64,
}

/// The measures of a grid of `nu × nv` cells (row-major, `safe[j * nu + i]`), `attractor`
/// the attractor's points in scaled coordinates (none: LIM is NaN).
pub fn measures(nu: usize, nv: usize, safe: &[bool], attractor: &[(f64, f64)]) -> Measures {
    let centre = |k: usize| {
        let (i, j) = (k % nu, k / nu);
        let scaled = |i: usize, n: usize| {
            if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.5
            }
        };
        (scaled(i, nu), scaled(j, nv))
    };
    let unsafe_cells: Vec<(f64, f64)> = (0..safe.len()).filter(|&k| !safe[k]).map(centre).collect();
    // The distance from a point to the nearest capsizing cell, or to the window's edge.
    let clearance = |(x, y): (f64, f64)| {
        let edge = x.min(1.0 - x).min(y).min(1.0 - y).max(0.0);
        unsafe_cells
            .iter()
            .map(|&(a, b)| ((x - a).powi(2) + (y - b).powi(2)).sqrt())
            .fold(edge, f64::min)
    };
    let n_safe = safe.iter().filter(|&&s| s).count();
    let cell_area = 1.0 / (nu.max(2) - 1) as f64 / (nv.max(2) - 1) as f64;
    let integrity_factor = (0..safe.len())
        .filter(|&k| safe[k])
        .map(|k| clearance(centre(k)))
        .fold(0.0, f64::max);
    let lim = attractor
        .iter()
        .map(|&p| clearance(p))
        .reduce(f64::min)
        .unwrap_or(f64::NAN);
    Measures {
        safe_fraction: n_safe as f64 / safe.len().max(1) as f64,
        safe_area: n_safe as f64 * cell_area,
        lim,
        integrity_factor,
    }
}

/// The safe cells of a basin and its attractor's points, in scaled coordinates.
pub(super) fn safe_cells(r: &BasinResult) -> (Vec<bool>, Vec<(f64, f64)>) {
    let (nu, nv) = (r.spec.u.points, r.spec.v.points);
    let mut safe = vec![true; nu * nv];
    for c in &r.cells {
        safe[c.j * nu + c.i] = !matches!(c.regime, Regime::Capsized | Regime::Diverged);
    }
    let unsafe_attractor =
        |a: &&Attractor| matches!(a.regime, Regime::Capsized | Regime::Diverged) || !a.settled;
    let safe_attractors: Vec<_> = r
        .attractors
        .iter()
        .filter(|a| !unsafe_attractor(a))
        .collect();
    let chosen = safe_attractors
        .iter()
        .find(|a| a.no_roll)
        .or_else(|| safe_attractors.iter().max_by_key(|a| a.cells));
    let scale = |v: f64, from: f64, to: f64| (v - from) / (to - from);
    let points = chosen.map_or_else(Vec::new, |a| {
        a.section_points
            .iter()
            .map(|p| {
                (
                    scale(p[r.spec.u.coord], r.spec.u.from, r.spec.u.to),
                    scale(p[r.spec.v.coord], r.spec.v.from, r.spec.v.to),
                )
            })
            .collect()
    });
    (safe, points)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disc of safe cells of radius `r` (scaled) around the centre of an `n × n` grid.
    fn disc(n: usize, r: f64) -> Vec<bool> {
        (0..n * n)
            .map(|k| {
                let (x, y) = (
                    (k % n) as f64 / (n - 1) as f64,
                    (k / n) as f64 / (n - 1) as f64,
                );
                ((x - 0.5).powi(2) + (y - 0.5).powi(2)).sqrt() <= r
            })
            .collect()
    }

    #[test]
    fn a_safe_disc_has_its_area_and_radius_as_gim_and_if() {
        for n in [41, 81, 161] {
            let m = measures(n, n, &disc(n, 0.3), &[(0.5, 0.5)]);
            let cell = 1.0 / (n - 1) as f64;
            // Area π r² to the cells along the rim; the radius to a cell.
            assert!(
                (m.safe_area - std::f64::consts::PI * 0.09).abs()
                    < 4.0 * 0.3 * cell * std::f64::consts::PI,
                "{n}: {}",
                m.safe_area
            );
            assert!(
                (m.integrity_factor - 0.3).abs() <= 1.5 * cell,
                "{n}: {}",
                m.integrity_factor
            );
            // The attractor at the centre: its distance to the nearest capsizing cell.
            assert!((m.lim - 0.3).abs() <= 1.5 * cell, "{n}: {}", m.lim);
            assert!(
                (m.safe_fraction - m.safe_area * ((n - 1) as f64).powi(2) / (n * n) as f64).abs()
                    < 1e-12
            );
        }
    }

    #[test]
    fn lim_is_local_and_if_is_the_largest_disc_anywhere() {
        // A safe half-plane x < 0.6 with a capsizing notch near the attractor at (0.2, 0.5).
        let n = 101;
        let mut safe: Vec<bool> = (0..n * n).map(|k| ((k % n) as f64 / 100.0) < 0.6).collect();
        safe[50 * n + 30] = false; // (0.30, 0.50)
        let m = measures(n, n, &safe, &[(0.2, 0.5)]);
        assert!((m.lim - 0.1).abs() < 1e-9, "{}", m.lim);
        // The largest disc: up to the window's edge or the notch or x = 0.6, about 0.24.
        assert!(
            m.integrity_factor > 0.2 && m.integrity_factor < 0.3,
            "{}",
            m.integrity_factor
        );
        // Everything safe: bounded by the window.
        let all = measures(n, n, &vec![true; n * n], &[(0.5, 0.5)]);
        assert!((all.integrity_factor - 0.5).abs() < 1e-12 && (all.lim - 0.5).abs() < 1e-12);
        // Nothing safe.
        let none = measures(n, n, &vec![false; n * n], &[]);
        assert_eq!((none.safe_area, none.integrity_factor), (0.0, 0.0));
        assert!(none.lim.is_nan());
    }
}
