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

use statrs::distribution::{Beta, ContinuousCDF, Normal};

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
