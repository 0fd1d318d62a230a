//! The probability of a failure within an exposure time, from R realisations, with its
//! confidence interval.
//!
//! Of the n realisations observed to the exposure time T (those run to T or failed before it;
//! a realisation that left the model's domain before T without failing is censored, and not
//! counted), k failed by T. The estimate is k/n; its interval at confidence 1 − α is
//!
//! - **Wilson's** (the default, Wilson 1927): the p for which the normal test of k/n against p
//!   is not rejected, `(p̂ + z²/2n ± z·√(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n)` with `z` the normal
//!   quantile at 1 − α/2. Its coverage is close to 1 − α on average, and it stays inside
//!   [0, 1] and away from a zero width at k = 0 or k = n (Brown, Cai & DasGupta 2001);
//! - **Clopper–Pearson's** (1934), the exact one: `[B(α/2; k, n−k+1), B(1−α/2; k+1, n−k)]`
//!   with `B(q; a, b)` the q-quantile of the beta distribution (0 at k = 0, 1 at k = n). Its
//!   coverage is at least 1 − α for every p: conservative, as a rule wider than Wilson's
//!   (not always at k = 0 or k = n, where Wilson's end z²/(n + z²) passes it for n ≳ 30).
//!
//! Both are what `scipy.stats.binomtest(k, n).proportion_ci(confidence, method)` gives with
//! `method="wilson"` and `"exact"` (the Python tests check them against it).
//!
//! A **rate** of events (failures per unit of time at risk, past the tail's start) has
//! **Garwood's** exact Poisson interval (1936): d events over an exposure E give
//! `[χ²(α/2; 2d) / 2E, χ²(1 − α/2; 2d + 2) / 2E]`, `χ²(q; ν)` the q-quantile of the χ²
//! distribution of ν degrees of freedom (the lower end 0 at d = 0): what
//! `scipy.stats.chi2.ppf` gives.

use statrs::distribution::{Beta, ChiSquared, ContinuousCDF, Normal};

/// A confidence interval [lo, hi] of a probability.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    /// The lower end.
    pub lo: f64,
    /// The upper end.
    pub hi: f64,
}

/// The normal quantile at `1 − α/2` for confidence `confidence = 1 − α`.
fn z(confidence: f64) -> f64 {
    Normal::standard().inverse_cdf(0.5 + 0.5 * confidence)
}

/// Wilson's score interval of `k` successes in `n` trials at `confidence`; `None` when
/// `n = 0`.
pub fn wilson(k: u64, n: u64, confidence: f64) -> Option<Interval> {
    if n == 0 {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z = z(confidence);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At k = 0 the lower end is 0 exactly, at k = n the upper 1 (their rounding left out).
    Some(Interval {
        lo: if k == 0.0 { 0.0 } else { centre - half },
        hi: if k == n { 1.0 } else { centre + half },
    })
}

/// Garwood's exact interval of the rate of `events` Poisson events over `exposure` at
/// `confidence`; `None` when the exposure is not positive.
pub fn garwood(events: u64, exposure: f64, confidence: f64) -> Option<Interval> {
    if exposure.is_nan() || exposure <= 0.0 {
        return None;
    }
    let alpha = 1.0 - confidence;
    let quantile = |q: f64, freedom: f64| {
        ChiSquared::new(freedom)
            .expect("the degrees of freedom are positive")
            .inverse_cdf(q)
    };
    let d = events as f64;
    Some(Interval {
        lo: if events == 0 {
            0.0
        } else {
            quantile(0.5 * alpha, 2.0 * d) / (2.0 * exposure)
        },
        hi: quantile(1.0 - 0.5 * alpha, 2.0 * d + 2.0) / (2.0 * exposure),
    })
}

/// Clopper and Pearson's exact interval of `k` successes in `n` trials at `confidence`;
/// `None` when `n = 0`.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> Option<Interval> {
    if n == 0 {
        return None;
    }
    let alpha = 1.0 - confidence;
    let quantile = |q: f64, a: f64, b: f64| {
        Beta::new(a, b)
            .expect("both shapes are positive")
            .inverse_cdf(q)
    };
    let (kf, nf) = (k as f64, n as f64);
    let lo = if k == 0 {
        0.0
    } else {
        quantile(0.5 * alpha, kf, nf - kf + 1.0)
    };
    let hi = if k == n {
        1.0
    } else {
        quantile(1.0 - 0.5 * alpha, kf + 1.0, nf - kf)
    };
    Some(Interval { lo, hi })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_failures_have_the_rule_of_three_and_its_exact_bound() {
        // k = 0: Clopper–Pearson's upper end is 1 − (α/2)^(1/n) exactly, about 3.69/n at 95 %
        // (the "rule of three" is its one-sided version).
        for n in [10_u64, 100, 1000] {
            let cp = clopper_pearson(0, n, 0.95).unwrap();
            assert_eq!(cp.lo, 0.0);
            let exact = 1.0 - 0.025_f64.powf(1.0 / n as f64);
            assert!(
                (cp.hi - exact).abs() < 1e-12 * exact.max(1e-3),
                "{n}: {cp:?}"
            );
            // Wilson's at k = 0 is [0, z²/(n + z²)].
            let w = wilson(0, n, 0.95).unwrap();
            let z2 = z(0.95).powi(2);
            assert_eq!(w.lo, 0.0);
            assert!((w.hi - z2 / (n as f64 + z2)).abs() < 1e-15);
        }
        // k = n mirrors k = 0.
        let (cp0, cpn) = (
            clopper_pearson(0, 40, 0.9).unwrap(),
            clopper_pearson(40, 40, 0.9).unwrap(),
        );
        assert!((cpn.lo - (1.0 - cp0.hi)).abs() < 1e-12 && cpn.hi == 1.0);
        let (w0, wn) = (wilson(0, 40, 0.9).unwrap(), wilson(40, 40, 0.9).unwrap());
        assert!((wn.lo - (1.0 - w0.hi)).abs() < 1e-15 && wn.hi == 1.0);
    }

    #[test]
    fn the_intervals_hold_the_estimate_and_the_exact_one_is_the_wider_one() {
        assert_eq!(wilson(3, 0, 0.95), None);
        assert_eq!(clopper_pearson(3, 0, 0.95), None);
        // z at 95 %: 1.959963984540054.
        assert!((z(0.95) - 1.959963984540054).abs() < 1e-12);
        for (k, n) in [
            (1_u64, 10_u64),
            (5, 10),
            (17, 200),
            (500, 1000),
            (999, 1000),
        ] {
            let p = k as f64 / n as f64;
            let (w, cp) = (
                wilson(k, n, 0.95).unwrap(),
                clopper_pearson(k, n, 0.95).unwrap(),
            );
            for i in [w, cp] {
                assert!(
                    0.0 <= i.lo && i.lo < p && p < i.hi && i.hi <= 1.0,
                    "{k}/{n}: {i:?}"
                );
            }
            assert!(cp.hi - cp.lo > w.hi - w.lo, "{k}/{n}: {w:?} {cp:?}");
            // A higher confidence, a wider interval.
            let w99 = wilson(k, n, 0.99).unwrap();
            assert!(w99.lo < w.lo && w.hi < w99.hi);
        }
        // Wilson's interval at k/n = 1/2 is centred on it.
        let w = wilson(500, 1000, 0.95).unwrap();
        assert!((w.lo + w.hi - 1.0).abs() < 1e-15);
        // The exact interval's ends are where the binomial tails are α/2: at hi, P(K ≤ k).
        let (k, n) = (17_u64, 200_u64);
        let cp = clopper_pearson(k, n, 0.95).unwrap();
        assert!((binomial_cdf(k, n, cp.hi) - 0.025).abs() < 1e-10);
        // At lo, P(K ≥ k) = α/2.
        assert!((1.0 - binomial_cdf(k - 1, n, cp.lo) - 0.025).abs() < 1e-10);
    }

    /// Garwood's intervals against SciPy 1.17.1's `chi2.ppf(α/2, 2d)/2E` and
    /// `chi2.ppf(1 − α/2, 2d + 2)/2E`, to 1e-10 relative.
    #[test]
    fn garwoods_interval_is_scipys() {
        let scipy: [(u64, f64, f64, [f64; 2]); 5] = [
            (0, 1000.0, 0.95, [0.0, 0.003688879454113935]),
            (1, 250.0, 0.95, [0.0001012712319371596, 0.02228657356375559]),
            (
                7,
                3000.0,
                0.95,
                [0.000938121017173289, 0.004807558453900792],
            ),
            (
                40,
                12345.6,
                0.9,
                [0.0024458705283133043, 0.004217645891259796],
            ),
            (
                250,
                1e5,
                0.99,
                [0.002111516824311639, 0.0029368468832742987],
            ),
        ];
        for (d, exposure, c, [lo, hi]) in scipy {
            let g = garwood(d, exposure, c).unwrap();
            for (ours, theirs) in [(g.lo, lo), (g.hi, hi)] {
                assert!(
                    (ours - theirs).abs() <= 1e-10 * theirs.max(1e-6),
                    "{d} over {exposure}: {ours} against scipy's {theirs}"
                );
            }
            assert!(g.lo <= d as f64 / exposure && d as f64 / exposure < g.hi);
        }
        // At d = 0 the upper end is −ln(α/2)/E (χ² of 2 degrees of freedom is exponential).
        let g = garwood(0, 500.0, 0.95).unwrap();
        let exact = -(0.025_f64.ln()) / 500.0;
        assert!((g.hi / exact - 1.0).abs() < 1e-10, "{g:?}");
        assert_eq!(garwood(3, 0.0, 0.95), None);
    }

    /// P(K ≤ k) for K binomial(n, p), summed term by term.
    fn binomial_cdf(k: u64, n: u64, p: f64) -> f64 {
        (0..=k)
            .map(|j| {
                let ln_choose = (1..=j)
                    .map(|i| ((n - j + i) as f64 / i as f64).ln())
                    .sum::<f64>();
                (ln_choose + j as f64 * p.ln() + (n - j) as f64 * (1.0 - p).ln()).exp()
            })
            .sum()
    }
}
