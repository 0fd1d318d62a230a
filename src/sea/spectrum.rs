//! The JONSWAP spectrum of the forcing (Hasselmann et al. 1973), Pierson–Moskowitz at γ = 1.
//!
//! The shape, at the non-dimensional (encounter) frequency Ω, is
//!
//! ```text
//! S̃(Ω) = Ω⁻⁵ · exp(−1.25 (Ωp/Ω)⁴) · γ^r,   r = exp(−(Ω − Ωp)² / (2 σ² Ωp²)),
//! ```
//!
//! with σ = `sigma_below` (0.07) for Ω ≤ Ωp and `sigma_above` (0.09) above. The density is
//! `S(Ω) = C·S̃(Ω)`, the constant C set so that `∫₀^∞ S dΩ = m0 = (fs/4)²`: the normalisation
//! is over all frequencies, never over the band a sea is discretised on, so that the band's
//! share of m0 ([`Spectrum::band_share`]) says what the band leaves out.
//!
//! At γ = 1 the shape's integral is `1/(5 Ωp⁴)`, so `C = (5/16)·fs²·Ωp⁴` and
//! `∫₀^Ω S = m0·exp(−1.25 (Ωp/Ω)⁴)`. At γ > 1 the integrals are by composite Gauss–Legendre
//! quadrature in Ω, split at the peak (where σ changes), up to 8 Ωp, and beyond in
//! `u = exp(−1.25 (Ωp/Ω)⁴)`, the cumulative fraction of the Pierson–Moskowitz spectrum, which
//! maps [8 Ωp, ∞) onto a short interval (`S̃(Ω) dΩ = γ^r du / (5 Ωp⁴)`, a bounded integrand).
//! They are accurate to 1e-13 relative: tested against doubled panels, against the closed
//! form at γ = 1, and against a quadrature on other panels with the tails in closed form.

use super::SeaError;
use gauss_quad::legendre::GaussLegendre;
use std::num::NonZeroUsize;
use std::sync::OnceLock;

/// The default peak enhancement γ (the JONSWAP mean).
pub const DEFAULT_GAMMA: f64 = 3.3;
/// The default width of the peak below it, σ for Ω ≤ Ωp.
pub const DEFAULT_SIGMA_BELOW: f64 = 0.07;
/// The default width of the peak above it, σ for Ω > Ωp.
pub const DEFAULT_SIGMA_ABOVE: f64 = 0.09;
/// The largest peak enhancement γ allowed. Measured wind seas have γ between 1 and about 7;
/// up to 20 leaves room for narrow, swell-like spectra. Beyond, nearly all of m0 lies in a
/// spike of relative width σ at the peak, narrower than a discretisation's bins resolve: a
/// regular wave, for which the harmonic forcing is the model.
pub const MAX_GAMMA: f64 = 20.0;

/// The exponent's coefficient, 5/4, in `exp(−1.25 (Ωp/Ω)⁴)`.
const PEAK_FORM: f64 = 1.25;

/// The parameters of a JONSWAP spectrum of the forcing, unchecked ([`Jonswap::new`] and
/// [`Jonswap::spectrum`] check them).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Jonswap {
    /// The significant forcing amplitude fs = 4√m0, the analogue of the significant wave
    /// height Hs for the force on pitch (in the model's units of f1).
    pub significant: f64,
    /// The peak (encounter) frequency Ωp, non-dimensional like Ω.
    pub peak: f64,
    /// The peak enhancement γ, 1 ≤ γ ≤ [`MAX_GAMMA`]: 3.3 for the JONSWAP mean, 1 for
    /// Pierson–Moskowitz.
    pub gamma: f64,
    /// The peak's relative width below it, σ for Ω ≤ Ωp (0.07).
    pub sigma_below: f64,
    /// The peak's relative width above it, σ for Ω > Ωp (0.09).
    pub sigma_above: f64,
}

impl Jonswap {
    /// A JONSWAP spectrum of significant forcing amplitude `significant` (fs), peak
    /// frequency `peak` (Ωp), peak enhancement `gamma` (γ) and peak widths `sigma_below` and
    /// `sigma_above`, checked.
    pub fn new(
        significant: f64,
        peak: f64,
        gamma: f64,
        sigma_below: f64,
        sigma_above: f64,
    ) -> Result<Self, SeaError> {
        let jonswap = Self {
            significant,
            peak,
            gamma,
            sigma_below,
            sigma_above,
        };
        jonswap.validate()?;
        Ok(jonswap)
    }

    /// The JONSWAP mean: γ = 3.3, σ = 0.07 below the peak and 0.09 above.
    pub fn standard(significant: f64, peak: f64) -> Result<Self, SeaError> {
        Self::new(
            significant,
            peak,
            DEFAULT_GAMMA,
            DEFAULT_SIGMA_BELOW,
            DEFAULT_SIGMA_ABOVE,
        )
    }

    /// The Pierson–Moskowitz spectrum, γ = 1 (a fully developed sea).
    pub fn pierson_moskowitz(significant: f64, peak: f64) -> Result<Self, SeaError> {
        Self::new(
            significant,
            peak,
            1.0,
            DEFAULT_SIGMA_BELOW,
            DEFAULT_SIGMA_ABOVE,
        )
    }

    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<(), SeaError> {
        let check = |field, value: f64, ok: bool, allowed| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SeaError::setting(field, value, allowed))
            }
        };
        check(
            "significant",
            self.significant,
            self.significant > 0.0,
            "the significant forcing amplitude fs = 4√m0 must be a finite number > 0",
        )?;
        check(
            "peak",
            self.peak,
            self.peak > 0.0,
            "the peak frequency Ωp must be a finite number > 0",
        )?;
        check(
            "gamma",
            self.gamma,
            (1.0..=MAX_GAMMA).contains(&self.gamma),
            "the peak enhancement γ must be in [1, 20] (1: Pierson–Moskowitz; measured seas \
             lie below about 7, and a larger γ is a single spike at the peak, a regular wave)",
        )?;
        for (field, sigma) in [
            ("sigma_below", self.sigma_below),
            ("sigma_above", self.sigma_above),
        ] {
            check(
                field,
                sigma,
                sigma > 0.0 && sigma < 1.0,
                "the peak's relative width σ must be a number in (0, 1) (0.07 below the peak \
                 and 0.09 above by default)",
            )?;
        }
        Ok(())
    }

    /// The spectrum, checked and normalised to m0 = (fs/4)² over all frequencies.
    pub fn spectrum(&self) -> Result<Spectrum, SeaError> {
        self.validate()?;
        let shape = Shape(*self);
        // 1 exactly at γ = 1 (Pierson–Moskowitz), where the quadrature gives 1 to 1e-15.
        let integral = if self.gamma == 1.0 {
            1.0
        } else {
            shape.integral(0.0, f64::INFINITY, 0, 1)
        };
        let m0 = (self.significant / 4.0).powi(2);
        Ok(Spectrum {
            shape,
            m0,
            // m0 = C·∫S̃ = C·integral/(5 Ωp⁴).
            scale: 5.0 * m0 * self.peak.powi(4) / integral,
        })
    }
}

/// A checked JONSWAP spectrum of the forcing, normalised: `∫₀^∞ S dΩ = m0 = (fs/4)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum {
    shape: Shape,
    m0: f64,
    scale: f64,
}

impl Spectrum {
    /// Its parameters.
    pub fn jonswap(&self) -> &Jonswap {
        &self.shape.0
    }

    /// The zeroth moment, the variance of the forcing over all frequencies: m0 = (fs/4)².
    pub fn m0(&self) -> f64 {
        self.m0
    }

    /// The normalising constant C of `S = C·S̃`: `(5/16)·fs²·Ωp⁴` at γ = 1.
    pub fn normalisation(&self) -> f64 {
        self.scale
    }

    /// The spectral density S(Ω) (0 at Ω ≤ 0).
    pub fn density(&self, omega: f64) -> f64 {
        if omega.is_nan() || omega <= 0.0 {
            return 0.0;
        }
        let x = omega / self.shape.0.peak;
        let y = x.powi(-4);
        self.scale / self.shape.0.peak.powi(5) * y * (-PEAK_FORM * y).exp() / x
            * self.shape.enhancement(x)
    }

    /// The variance below Ω, `∫₀^Ω S dΩ'` (m0 at Ω = ∞).
    pub fn cumulative(&self, omega: f64) -> f64 {
        self.band_variance(0.0, omega)
    }

    /// The variance of the band [lo, hi], `∫_lo^hi S dΩ` (negative if hi < lo).
    pub fn band_variance(&self, lo: f64, hi: f64) -> f64 {
        self.band_moment(0, lo, hi)
    }

    /// The share of m0 that the band [lo, hi] keeps, `∫_lo^hi S dΩ / m0`.
    pub fn band_share(&self, lo: f64, hi: f64) -> f64 {
        self.band_variance(lo, hi) / self.m0
    }

    /// The spectral moment of order `order` over the band [lo, hi], `∫_lo^hi Ω^order S dΩ`:
    /// order 0 is the band's variance, order 2 the variance of the forcing's rate (for
    /// Rice's rate of upcrossings, `√(m2/m0)/2π`). Over a finite band: with hi = ∞, the
    /// moments of order 4 and above diverge (S falls as Ω⁻⁵).
    pub fn band_moment(&self, order: i32, lo: f64, hi: f64) -> f64 {
        self.moment_with(order, lo, hi, 1)
    }

    fn moment_with(&self, order: i32, lo: f64, hi: f64, refine: usize) -> f64 {
        let peak = self.shape.0.peak;
        let x = |omega: f64| omega.max(0.0) / peak;
        self.scale * peak.powi(order - 4) / 5.0 * self.shape.integral(x(lo), x(hi), order, refine)
    }

    /// The frequency Ω above `from` where the band [from, Ω] holds the variance `variance`,
    /// at most `limit` (where the band ends): to full precision, by Newton's method inside a
    /// bracket (bisection when a step leaves it).
    pub(crate) fn frequency_above(&self, from: f64, variance: f64, limit: f64) -> f64 {
        let (mut below, mut above) = (from, limit);
        let mut omega = from + variance / self.density(from);
        for _ in 0..200 {
            if !(omega > below && omega < above) {
                omega = 0.5 * (below + above);
            }
            let excess = self.band_variance(from, omega) - variance;
            if excess == 0.0 {
                return omega;
            }
            if excess < 0.0 {
                below = omega;
            } else {
                above = omega;
            }
            let step = excess / self.density(omega);
            if step.abs() <= 2.0 * f64::EPSILON * omega || below.next_up() >= above {
                return (omega - step).clamp(below, above);
            }
            omega -= step;
        }
        omega.clamp(below, above)
    }
}

/// The JONSWAP shape's parameters with its integrals.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Shape(Jonswap);

/// The Pierson–Moskowitz cumulative fraction at x = Ω/Ωp: `u = exp(−1.25 x⁻⁴)`.
fn pm_fraction(x: f64) -> f64 {
    (-PEAK_FORM * x.powi(-4)).exp()
}

/// Gauss–Legendre panels per unit of x = Ω/Ωp; a shorter interval gets its share of them (at
/// least one).
const PANELS: usize = 8;

/// Where the quadrature in x ends, in units of Ωp: beyond, it is in u = exp(−1.25 x⁻⁴), which
/// maps [8 Ωp, ∞) onto an interval of length 2·10⁻⁴.
const TAIL: f64 = 8.0;

impl Shape {
    /// The peak enhancement `γ^r` at x = Ω/Ωp.
    fn enhancement(&self, x: f64) -> f64 {
        let Jonswap {
            gamma,
            sigma_below,
            sigma_above,
            ..
        } = self.0;
        if gamma == 1.0 {
            return 1.0;
        }
        let sigma = if x <= 1.0 { sigma_below } else { sigma_above };
        gamma.powf((-(x - 1.0).powi(2) / (2.0 * sigma * sigma)).exp())
    }

    /// `∫_a^b 5 x^(order−5) exp(−1.25 x⁻⁴) γ^r dx`, x = Ω/Ωp, for 0 ≤ a ≤ b ≤ ∞: the shape's
    /// moment `∫ Ω^order S̃ dΩ` in units of `Ωp^(order−4)/5` (1 at γ = 1, order 0, over all
    /// frequencies). In x up to `TAIL`, split at the peak (where σ changes), on `PANELS·refine`
    /// panels per unit; beyond, in u = exp(−1.25 x⁻⁴) (where the integrand is `x^order γ^r`),
    /// on `refine` panels.
    fn integral(&self, a: f64, b: f64, order: i32, refine: usize) -> f64 {
        if b < a {
            return -self.integral(b, a, order, refine);
        }
        let in_x = |lo: f64, hi: f64| {
            if hi <= lo {
                return 0.0;
            }
            let panels = ((PANELS * refine) as f64 * (hi - lo)).ceil().max(1.0) as usize;
            gauss_legendre(lo, hi, panels, |x| {
                let y = x.powi(-4);
                5.0 * x.powi(order - 5) * (-PEAK_FORM * y).exp() * self.enhancement(x)
            })
        };
        let end = b.min(TAIL);
        let mut sum = in_x(a, end.min(1.0)) + in_x(a.max(1.0), end);
        if b > TAIL {
            sum += gauss_legendre(pm_fraction(a.max(TAIL)), pm_fraction(b), refine, |u| {
                let x = (PEAK_FORM / -u.ln()).sqrt().sqrt();
                x.powi(order) * self.enhancement(x)
            });
        }
        sum
    }
}

/// Nodes of the Gauss–Legendre rule.
const NODES: usize = 20;

/// The `NODES`-point Gauss–Legendre rule (the `gauss-quad` crate's, its nodes by the
/// Golub–Welsch eigenvalues refined by Newton's method).
fn legendre_rule() -> &'static GaussLegendre {
    static RULE: OnceLock<GaussLegendre> = OnceLock::new();
    RULE.get_or_init(|| GaussLegendre::new(NonZeroUsize::new(NODES).expect("NODES > 0")))
}

/// `∫_a^b f` by the Gauss–Legendre rule on `panels` equal panels.
pub(super) fn gauss_legendre(a: f64, b: f64, panels: usize, f: impl Fn(f64) -> f64) -> f64 {
    let width = (b - a) / panels as f64;
    (0..panels)
        .map(|p| {
            let start = a + p as f64 * width;
            legendre_rule().integrate(start, start + width, &f)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn relative(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn the_legendre_rule_integrates_polynomials_of_degree_below_twice_its_nodes() {
        let weights = gauss_legendre(-1.0, 1.0, 1, |_| 1.0);
        assert!(relative(weights, 2.0) < 1e-15, "{weights}");
        let panels = gauss_legendre(0.0, 3.0, 7, |x| x.powi(5));
        assert!(relative(panels, 3f64.powi(6) / 6.0) < 1e-14, "{panels}");
        let top = 2 * NODES as i32 - 2;
        let exact = 2.0 / (top + 1) as f64;
        let rule = gauss_legendre(-1.0, 1.0, 1, |x| x.powi(top));
        assert!(relative(rule, exact) < 1e-14, "{rule} vs {exact}");
        // One degree above what it integrates exactly, it is off.
        let beyond = 2.0 / (top + 3) as f64;
        let rule = gauss_legendre(-1.0, 1.0, 1, |x| x.powi(top + 2));
        assert!(relative(rule, beyond) > 1e-11, "{rule} vs {beyond}");
    }

    #[test]
    fn pierson_moskowitz_is_normalised_by_its_closed_form() {
        for (fs, peak) in [(0.004, 1.04), (2.5, 0.3), (1e-3, 7.0)] {
            let spectrum = Jonswap::pierson_moskowitz(fs, peak)
                .unwrap()
                .spectrum()
                .unwrap();
            let closed = 5.0 / 16.0 * fs * fs * peak.powi(4);
            assert!(
                relative(spectrum.normalisation(), closed) < 4.0 * f64::EPSILON,
                "{} vs {closed}",
                spectrum.normalisation()
            );
            assert_eq!(spectrum.m0(), (fs / 4.0).powi(2));
            // The cumulative and the band's share, in closed form.
            let m0 = spectrum.m0();
            for x in [0.3f64, 0.7, 1.0, 1.6, 4.0, 12.0] {
                let closed = m0 * (-1.25 * x.powi(-4)).exp();
                let cumulative = spectrum.cumulative(x * peak);
                assert!(
                    (cumulative - closed).abs() < 1e-14 * m0,
                    "x = {x}: {cumulative} vs {closed}"
                );
            }
            let (lo, hi) = (0.5 * peak, 4.0 * peak);
            let kept = (-1.25f64 / 256.0).exp() - (-1.25f64 * 16.0).exp();
            assert!(relative(spectrum.band_share(lo, hi), kept) < 1e-14);
            // Its density is the textbook one, (5/16) Hs² Ωp⁴ Ω⁻⁵ exp(−1.25 (Ωp/Ω)⁴).
            let omega = 1.3 * peak;
            let textbook = closed * omega.powi(-5) * (-1.25 * (peak / omega).powi(4)).exp();
            assert!(relative(spectrum.density(omega), textbook) < 1e-14);
        }
    }

    #[test]
    fn the_standard_sea_keeps_its_share_in_the_default_band() {
        let spectrum = Jonswap::standard(1.0, 1.0).unwrap().spectrum().unwrap();
        let share = spectrum.band_share(0.5, 4.0);
        assert_eq!(format!("{share:.8}"), "0.99680585");
        // The same at another peak and fs: the share is a property of the shape.
        let other = Jonswap::standard(0.02, 0.8).unwrap().spectrum().unwrap();
        assert!(relative(other.band_share(0.4, 3.2), share) < 1e-13);
    }

    /// `∫ Ω^order S dΩ` over [lo, hi] ∋ Ωp by Gauss–Legendre in ln Ω, on fine panels split at
    /// the peak (where σ changes): a path independent of the shape's quadrature (it uses
    /// [`Spectrum::density`]).
    fn in_omega(spectrum: &Spectrum, order: i32, lo: f64, hi: f64) -> f64 {
        let part = |a: f64, b: f64| {
            gauss_legendre(a.ln(), b.ln(), 1000, |t| {
                let w = t.exp();
                w.powi(order + 1) * spectrum.density(w)
            })
        };
        let peak = spectrum.jonswap().peak;
        part(lo, peak) + part(peak, hi)
    }

    #[test]
    fn the_quadrature_gives_pierson_moskowitz_its_closed_form() {
        let shape = Shape(Jonswap::pierson_moskowitz(1.0, 1.0).unwrap());
        let total = shape.integral(0.0, f64::INFINITY, 0, 1);
        assert!(relative(total, 1.0) < 1e-14, "{total}");
        for (a, b) in [(0.5, 4.0), (0.2, 1.0), (1.0, 9.0), (3.0, f64::INFINITY)] {
            let closed = pm_fraction(b) - pm_fraction(a);
            let got = shape.integral(a, b, 0, 1);
            assert!(
                relative(got, closed) < 1e-14,
                "[{a}, {b}]: {got} vs {closed}"
            );
        }
    }

    #[test]
    fn the_normalisation_is_accurate_to_1e_13() {
        for gamma in [1.5, 3.3, 7.0, 20.0] {
            let jonswap = Jonswap::new(0.1, 1.2, gamma, 0.07, 0.09).unwrap();
            let spectrum = jonswap.spectrum().unwrap();
            let shape = Shape(jonswap);
            // Doubled and quadrupled panels change nothing.
            let base = shape.integral(0.0, f64::INFINITY, 0, 1);
            for refine in [2, 4] {
                let finer = shape.integral(0.0, f64::INFINITY, 0, refine);
                assert!(
                    relative(base, finer) < 1e-14,
                    "γ = {gamma}: {base} vs {finer}"
                );
            }
            // Fewer panels do change it: the check can fail.
            let coarse = gauss_legendre(0.0, 1.0, 1, |u| {
                shape.enhancement((1.25 / -u.ln()).sqrt().sqrt())
            });
            assert!(relative(coarse, base) > 1e-9, "γ = {gamma}");
            // In Ω itself: below 0.1 Ωp and above 100 Ωp, γ^r is 1 to rounding and the
            // shape is Pierson–Moskowitz's, whose tails are in closed form.
            let peak = jonswap.peak;
            let (lo, hi) = (0.1 * peak, 100.0 * peak);
            let pm_tails = (-1.25f64 * 1e4).exp() - (-1.25f64 * 1e-8).exp_m1();
            let tails = spectrum.normalisation() / (5.0 * peak.powi(4)) * pm_tails;
            let total = in_omega(&spectrum, 0, lo, hi) + tails;
            assert!(
                relative(total, spectrum.m0()) < 1e-13,
                "γ = {gamma}: {total} vs {}",
                spectrum.m0()
            );
        }
    }

    #[test]
    fn the_band_moments_agree_with_a_quadrature_in_omega() {
        let spectrum = Jonswap::standard(0.3, 0.9).unwrap().spectrum().unwrap();
        let (lo, hi) = (0.45, 3.6);
        for order in [0, 1, 2, 4] {
            let moment = spectrum.band_moment(order, lo, hi);
            let direct = in_omega(&spectrum, order, lo, hi);
            assert!(
                relative(moment, direct) < 1e-13,
                "order {order}: {moment} vs {direct}"
            );
            let finer = spectrum.moment_with(order, lo, hi, 2);
            assert!(relative(moment, finer) < 1e-14, "order {order}");
        }
        assert_eq!(
            spectrum.band_variance(lo, hi),
            spectrum.band_moment(0, lo, hi)
        );
        assert!(relative(spectrum.cumulative(f64::INFINITY), spectrum.m0()) < 1e-15);
        assert_eq!(spectrum.cumulative(0.0), 0.0);
        assert_eq!(spectrum.density(0.0), 0.0);
        assert_eq!(spectrum.density(-1.0), 0.0);
    }

    #[test]
    fn the_density_has_its_peak_enhancement() {
        let jonswap = Jonswap::standard(1.0, 1.0).unwrap();
        let spectrum = jonswap.spectrum().unwrap();
        let pm = Jonswap::pierson_moskowitz(1.0, 1.0)
            .unwrap()
            .spectrum()
            .unwrap();
        let c_ratio = spectrum.normalisation() / pm.normalisation();
        // γ at the peak, γ^exp(−1/2) one σ away, on either side with its own σ.
        let ratio = |w: f64| spectrum.density(w) / pm.density(w) / c_ratio;
        assert!(relative(ratio(1.0), 3.3) < 1e-14);
        assert!(relative(ratio(1.0 - 0.07), 3.3f64.powf((-0.5f64).exp())) < 1e-14);
        assert!(relative(ratio(1.0 + 0.09), 3.3f64.powf((-0.5f64).exp())) < 1e-14);
    }

    #[test]
    fn frequencies_above_invert_the_band_variance() {
        let spectrum = Jonswap::standard(1.0, 1.0).unwrap().spectrum().unwrap();
        for (from, share) in [(0.5, 0.001), (0.9, 0.2), (1.0, 0.05), (2.0, 0.001)] {
            let variance = share * spectrum.m0();
            let omega = spectrum.frequency_above(from, variance, 4.0);
            assert!(omega > from && omega < 4.0);
            let got = spectrum.band_variance(from, omega);
            assert!(
                relative(got, variance) < 1e-13,
                "{from}: {got} vs {variance}"
            );
            // To full precision: the neighbouring frequencies bracket it.
            let below = spectrum.band_variance(from, omega.next_down().next_down());
            let above = spectrum.band_variance(from, omega.next_up().next_up());
            assert!(below <= variance && above >= variance, "{from}");
        }
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let good = Jonswap::standard(1.0, 1.0).unwrap();
        let cases = [
            (
                Jonswap {
                    significant: 0.0,
                    ..good
                },
                "sea significant = 0",
            ),
            (
                Jonswap {
                    significant: f64::NAN,
                    ..good
                },
                "sea significant = NaN",
            ),
            (Jonswap { peak: -1.0, ..good }, "sea peak = -1"),
            (
                Jonswap {
                    peak: f64::INFINITY,
                    ..good
                },
                "sea peak = inf",
            ),
            (
                Jonswap { gamma: 0.9, ..good },
                "sea gamma = 0.9: the peak enhancement γ must be in [1, 20]",
            ),
            (
                Jonswap {
                    gamma: 21.0,
                    ..good
                },
                "sea gamma = 21",
            ),
            (
                Jonswap {
                    sigma_below: 0.0,
                    ..good
                },
                "sea sigma_below = 0",
            ),
            (
                Jonswap {
                    sigma_above: 1.0,
                    ..good
                },
                "sea sigma_above = 1: the peak's relative width σ must be a number in (0, 1)",
            ),
        ];
        for (jonswap, message) in cases {
            let err = jonswap.spectrum().unwrap_err().to_string();
            assert!(err.starts_with(message), "{err}");
        }
        assert!(Jonswap::new(1.0, 1.0, 20.0, 0.5, 0.5).is_ok());
        assert!(Jonswap::new(1.0, 1.0, 1.0, 0.07, 0.09).is_ok());
    }
}
