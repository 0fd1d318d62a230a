//! A ship's righting-arm curve, normalised: `g(φ) = GZ(φ) / GM`, with `g(0) = 0` and
//! `g'(0) = 1`, and its potential `G(φ) = ∫₀^φ g`.
//!
//! The paper's pendulum restores with `g = sin` (and `G = 1 − cos φ`). A ship restores with its
//! own curve of statical stability: the righting arm GZ against heel, which rises with slope GM
//! at zero heel, reaches a maximum and falls to zero at the angle of vanishing stability. The
//! curve is given either as an odd polynomial `φ + a₃φ³ + a₅φ⁵ + …` or as a table of GZ against
//! heel; a table is extended to negative heel as an odd function (a symmetric hull) and
//! interpolated by a natural cubic spline through the mirrored points, which is odd, has a
//! continuous second derivative (the Jacobian needs `g'`), and integrates in closed form.
//!
//! No crate gave this: `rsl-interpolation` (GSL's splines) pulls in LAPACK, `numra-interp`'s
//! licence forbids commercial use, and `cubic-splines`, `ndarray-interp` and `splines`
//! evaluate values only (no derivative or integral) or interpolate without a continuous second
//! derivative. The spline here is the textbook tridiagonal solve, tested below against curves
//! it must reproduce.

use std::f64::consts::PI;
use std::fmt;

/// The normalised righting-arm curve `g(φ)` of a model.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RightingArm {
    /// `g(φ) = sin φ`: the pendulum's own, the paper's model.
    Sine,
    /// `g(φ) = φ + a₃φ³ + a₅φ⁵ + …`, the coefficients of `φ, φ³, φ⁵, …` (the first is 1).
    Polynomial(Vec<f64>),
    /// A GZ table, interpolated.
    Table(GzTable),
}

/// Why a righting-arm curve cannot be used, naming the key or row at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RightingError {
    /// The polynomial has no coefficients, or its first is not 1.
    #[error(
        "righting.polynomial = {0:?}: the coefficients of φ, φ³, φ⁵, … must start with 1 \
         (g'(0) = 1: the curve is normalised by GM)"
    )]
    PolynomialStart(Vec<f64>),
    /// A coefficient is not finite.
    #[error("righting.polynomial[{index}] = {value} must be a finite number")]
    PolynomialCoefficient {
        /// Its position in the list.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// `gm` is not a positive length.
    #[error("righting.gm = {0} must be a finite number of metres > 0")]
    Gm(f64),
    /// The table's columns have different lengths, or too few rows.
    #[error(
        "righting: heel_deg has {heel} rows and gz_m {gz}: both need the same number of rows, \
         at least {MIN_ROWS}"
    )]
    Rows {
        /// Rows of `heel_deg`.
        heel: usize,
        /// Rows of `gz_m`.
        gz: usize,
    },
    /// A row is not finite, or the heel does not increase from 0.
    #[error("righting row {row} (heel {heel}°, GZ {gz} m): {why}")]
    Row {
        /// The row (from 0).
        row: usize,
        /// Its heel in degrees.
        heel: f64,
        /// Its righting arm in metres.
        gz: f64,
        /// What is wrong with it.
        why: &'static str,
    },
    /// The table's slope at zero heel is not GM.
    #[error(
        "righting: the table's slope at 0° is {slope:.4} m per radian but gm = {gm} m \
         ({percent:+.1} %): GM is the slope of GZ at zero heel, so they must agree within \
         {SLOPE_TOLERANCE_PERCENT} %; correct gm or the table's first rows"
    )]
    Slope {
        /// The interpolated table's slope at 0, in metres per radian.
        slope: f64,
        /// The file's GM.
        gm: f64,
        /// Their difference in percent of GM.
        percent: f64,
    },
    /// `g'(0) ≤ 0`: the upright ship is not stable.
    #[error("righting: g'(0) = {0} ≤ 0: the upright ship would be unstable")]
    Unstable(f64),
}

/// The fewest rows a GZ table may have.
pub const MIN_ROWS: usize = 4;

/// How far (in percent) a table's slope at 0 may differ from its GM.
pub const SLOPE_TOLERANCE_PERCENT: f64 = 5.0;

impl RightingArm {
    /// The polynomial `φ + a₃φ³ + …` with these coefficients of `φ, φ³, φ⁵, …`, checked.
    pub fn polynomial(coefficients: Vec<f64>) -> Result<Self, RightingError> {
        if coefficients.first() != Some(&1.0) {
            return Err(RightingError::PolynomialStart(coefficients));
        }
        if let Some((index, &value)) = coefficients
            .iter()
            .enumerate()
            .find(|(_, c)| !c.is_finite())
        {
            return Err(RightingError::PolynomialCoefficient { index, value });
        }
        Ok(Self::Polynomial(coefficients))
    }

    /// `g(φ)`.
    #[inline]
    pub fn value(&self, phi: f64) -> f64 {
        match self {
            Self::Sine => phi.sin(),
            Self::Polynomial(c) => phi * even_part(c, phi * phi),
            Self::Table(t) => t.value(phi),
        }
    }

    /// `g'(φ)`.
    #[inline]
    pub fn slope(&self, phi: f64) -> f64 {
        match self {
            Self::Sine => phi.cos(),
            Self::Polynomial(c) => {
                // d/dφ Σ aₖ φ^(2k+1) = Σ (2k+1) aₖ φ^(2k).
                let z = phi * phi;
                c.iter()
                    .enumerate()
                    .rev()
                    .fold(0.0, |acc, (k, a)| acc * z + (2 * k + 1) as f64 * a)
            }
            Self::Table(t) => t.slope(phi),
        }
    }

    /// `G(φ) = ∫₀^φ g`, the potential energy of heel per unit of `ω2²`.
    #[inline]
    pub fn potential(&self, phi: f64) -> f64 {
        match self {
            Self::Sine => 1.0 - phi.cos(),
            Self::Polynomial(c) => {
                // ∫₀^φ Σ aₖ ψ^(2k+1) dψ = Σ aₖ φ^(2k+2)/(2k+2).
                let z = phi * phi;
                z * c
                    .iter()
                    .enumerate()
                    .rev()
                    .fold(0.0, |acc, (k, a)| acc * z + a / (2 * k + 2) as f64)
            }
            Self::Table(t) => t.potential(phi),
        }
    }

    /// The angle of vanishing stability: the first `φ > 0` where `g` falls to zero (radians);
    /// `None` when `g` stays positive up to 180° (a polynomial) or to the table's last heel.
    pub fn vanishing_angle(&self) -> Option<f64> {
        match self {
            Self::Sine => Some(PI),
            Self::Polynomial(_) => first_root(|phi| self.value(phi), 0.0, PI),
            Self::Table(t) => t.vanishing_angle(),
        }
    }

    /// The largest heel at which the curve is known (radians): a table's last heel; π for a
    /// formula.
    pub fn known_to(&self) -> f64 {
        match self {
            Self::Table(t) => t.known_to(),
            _ => PI,
        }
    }
}

impl fmt::Display for RightingArm {
    /// `sin φ`, `φ − 0.35·φ³`, or `GZ/GM from a table of 13 rows to 60°`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Sine => f.write_str("sin φ"),
            Self::Polynomial(c) => {
                f.write_str("φ")?;
                for (k, a) in c.iter().enumerate().skip(1) {
                    let sign = if *a < 0.0 { '−' } else { '+' };
                    write!(f, " {sign} {}·φ{}", a.abs(), superscript(2 * k + 1))?;
                }
                Ok(())
            }
            Self::Table(t) => write!(
                f,
                "GZ/GM from a table of {} rows to {}°",
                t.rows(),
                crate::work::number(t.known_to().to_degrees())
            ),
        }
    }
}

/// `n` in superscript digits.
fn superscript(n: usize) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    n.to_string()
        .chars()
        .map(|d| DIGITS[d.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

/// `Σ aₖ zᵏ` by Horner's rule: the even part `g(φ)/φ` of an odd polynomial at `z = φ²`.
#[inline]
fn even_part(c: &[f64], z: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, a| acc * z + a)
}

/// The first root of `f` in `(lo, hi]` where `f` passes from positive to non-positive, found by
/// a scan in steps of half a degree and bisection to 10⁻¹⁴; `None` if there is none.
fn first_root(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<f64> {
    let steps = ((hi - lo) / 0.5f64.to_radians()).ceil() as usize;
    let at = |i: usize| lo + (hi - lo) * i as f64 / steps as f64;
    let i = (1..=steps).find(|&i| f(at(i)) <= 0.0)?;
    let (mut a, mut b) = (at(i - 1), at(i));
    if a == lo {
        // g(0) = 0: the scan starts just above it.
        a = lo + 1e-9;
    }
    while b - a > 1e-14 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    Some(b)
}

/// A table of GZ against heel, normalised by its own slope at zero heel (which agrees with the
/// given GM within [`SLOPE_TOLERANCE_PERCENT`]), interpolated by the natural cubic spline
/// through its points mirrored to negative heel.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "GzTableData", into = "GzTableData")]
pub struct GzTable {
    data: GzTableData,
    /// The spline's knots (radians, from −last to last) and, per knot, the normalised value
    /// and second derivative; per interval, `G` at its left knot.
    knots: Vec<f64>,
    values: Vec<f64>,
    curvatures: Vec<f64>,
    potentials: Vec<f64>,
    /// `G(0)` of the spline as integrated from its left end.
    potential_at_zero: f64,
    /// The slope of GZ at zero heel (metres per radian), by which the table is normalised.
    slope_at_zero: f64,
}

/// A GZ table as a ship file gives it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GzTableData {
    /// The metacentric height GM, metres.
    pub gm: f64,
    /// Heel angles, degrees, increasing from 0.
    pub heel_deg: Vec<f64>,
    /// The righting arm GZ at each heel, metres.
    pub gz_m: Vec<f64>,
}

impl TryFrom<GzTableData> for GzTable {
    type Error = RightingError;

    fn try_from(data: GzTableData) -> Result<Self, RightingError> {
        Self::new(data)
    }
}

impl From<GzTable> for GzTableData {
    fn from(table: GzTable) -> Self {
        table.data
    }
}

impl GzTable {
    /// The table, checked: `gm > 0`; at least [`MIN_ROWS`] rows, finite, the heel increasing
    /// from 0° to at most 180° and GZ = 0 at 0°; the slope at 0 within
    /// [`SLOPE_TOLERANCE_PERCENT`] of `gm`.
    pub fn new(data: GzTableData) -> Result<Self, RightingError> {
        let GzTableData {
            gm,
            ref heel_deg,
            ref gz_m,
        } = data;
        if !(gm.is_finite() && gm > 0.0) {
            return Err(RightingError::Gm(gm));
        }
        if heel_deg.len() != gz_m.len() || heel_deg.len() < MIN_ROWS {
            return Err(RightingError::Rows {
                heel: heel_deg.len(),
                gz: gz_m.len(),
            });
        }
        for (row, (&heel, &gz)) in heel_deg.iter().zip(gz_m).enumerate() {
            let bad = |why| Err(RightingError::Row { row, heel, gz, why });
            if !heel.is_finite() || !gz.is_finite() {
                return bad("heel and GZ must be finite numbers");
            }
            if row == 0 && heel != 0.0 {
                return bad("the table must start at 0° heel");
            }
            if row == 0 && gz != 0.0 {
                return bad("GZ must be 0 at 0° heel (the upright ship has no righting arm)");
            }
            if row > 0 && heel <= heel_deg[row - 1] {
                return bad("the heel must increase from row to row");
            }
            if heel > 180.0 {
                return bad("the heel must be at most 180°");
            }
        }
        // The odd extension: (−φ, −GZ) for every row but the first, then the rows.
        let n = heel_deg.len();
        let mut knots = Vec::with_capacity(2 * n - 1);
        let mut arms = Vec::with_capacity(2 * n - 1);
        for i in (1..n).rev() {
            knots.push(-heel_deg[i].to_radians());
            arms.push(-gz_m[i]);
        }
        for i in 0..n {
            knots.push(heel_deg[i].to_radians());
            arms.push(gz_m[i]);
        }
        let curvatures = natural_spline_curvatures(&knots, &arms);
        let centre = n - 1;
        let slope_at_zero = spline_slope(&knots, &arms, &curvatures, centre, 0.0);
        if slope_at_zero <= 0.0 {
            return Err(RightingError::Unstable(slope_at_zero / gm));
        }
        let percent = 100.0 * (slope_at_zero - gm) / gm;
        if percent.abs() > SLOPE_TOLERANCE_PERCENT {
            return Err(RightingError::Slope {
                slope: slope_at_zero,
                gm,
                percent,
            });
        }
        // Normalised by the slope at zero, so that g'(0) = 1 exactly.
        let values: Vec<f64> = arms.iter().map(|a| a / slope_at_zero).collect();
        let curvatures: Vec<f64> = curvatures.iter().map(|c| c / slope_at_zero).collect();
        let mut potentials = Vec::with_capacity(knots.len());
        let mut sum = 0.0;
        for i in 0..knots.len() {
            potentials.push(sum);
            if i + 1 < knots.len() {
                sum += interval_integral(&knots, &values, &curvatures, i, knots[i + 1]);
            }
        }
        let potential_at_zero = potentials[centre];
        Ok(Self {
            data,
            knots,
            values,
            curvatures,
            potentials,
            potential_at_zero,
            slope_at_zero,
        })
    }

    /// The table as given.
    pub fn data(&self) -> &GzTableData {
        &self.data
    }

    /// The number of rows given.
    pub fn rows(&self) -> usize {
        self.data.heel_deg.len()
    }

    /// The table's slope of GZ at zero heel (metres per radian), by which it is normalised.
    pub fn slope_at_zero(&self) -> f64 {
        self.slope_at_zero
    }

    /// The last heel of the table, radians.
    pub fn known_to(&self) -> f64 {
        *self.knots.last().expect("at least MIN_ROWS knots")
    }

    /// The interval `[knots[i], knots[i + 1]]` holding `phi` (the first or last beyond the
    /// table).
    #[inline]
    fn interval(&self, phi: f64) -> usize {
        let i = self.knots.partition_point(|&k| k <= phi);
        i.clamp(1, self.knots.len() - 1) - 1
    }

    /// `g(φ)`.
    pub fn value(&self, phi: f64) -> f64 {
        let i = self.interval(phi);
        spline_value(&self.knots, &self.values, &self.curvatures, i, phi)
    }

    /// `g'(φ)`.
    pub fn slope(&self, phi: f64) -> f64 {
        let i = self.interval(phi);
        spline_slope(&self.knots, &self.values, &self.curvatures, i, phi)
    }

    /// `G(φ) = ∫₀^φ g`.
    pub fn potential(&self, phi: f64) -> f64 {
        let i = self.interval(phi);
        self.potentials[i] + interval_integral(&self.knots, &self.values, &self.curvatures, i, phi)
            - self.potential_at_zero
    }

    /// The first heel above 0 where the interpolated GZ falls to zero, if the table reaches it.
    pub fn vanishing_angle(&self) -> Option<f64> {
        first_root(|phi| self.value(phi), 0.0, self.known_to())
    }
}

/// The second derivatives at the knots of the natural cubic spline through `(x, y)` (zero at
/// both ends), by the tridiagonal solve (Thomas' algorithm; the system is diagonally
/// dominant).
fn natural_spline_curvatures(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    // Rows 1..n-1: h[i-1]·m[i-1] + 2(h[i-1] + h[i])·m[i] + h[i]·m[i+1] = 6·(Δ slopes).
    let mut diagonal = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    for i in 1..n - 1 {
        diagonal[i] = 2.0 * (h[i - 1] + h[i]);
        rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
    }
    for i in 2..n - 1 {
        let w = h[i - 1] / diagonal[i - 1];
        diagonal[i] -= w * h[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    for i in (1..n - 1).rev() {
        m[i] = (rhs[i] - h[i] * m[i + 1]) / diagonal[i];
    }
    m
}

/// The spline's value on interval `i` at `t`, from the knots' values `y` and second
/// derivatives `m`.
#[inline]
fn spline_value(x: &[f64], y: &[f64], m: &[f64], i: usize, t: f64) -> f64 {
    let h = x[i + 1] - x[i];
    let (a, b) = ((x[i + 1] - t) / h, (t - x[i]) / h);
    a * y[i] + b * y[i + 1] + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0
}

/// The spline's derivative on interval `i` at `t`.
#[inline]
fn spline_slope(x: &[f64], y: &[f64], m: &[f64], i: usize, t: f64) -> f64 {
    let h = x[i + 1] - x[i];
    let (a, b) = ((x[i + 1] - t) / h, (t - x[i]) / h);
    (y[i + 1] - y[i]) / h + ((1.0 - 3.0 * a * a) * m[i] + (3.0 * b * b - 1.0) * m[i + 1]) * h / 6.0
}

/// `∫ from x[i] to t` of the spline on interval `i`.
#[inline]
fn interval_integral(x: &[f64], y: &[f64], m: &[f64], i: usize, t: f64) -> f64 {
    let h = x[i + 1] - x[i];
    let (a, b) = ((x[i + 1] - t) / h, (t - x[i]) / h);
    // With a = 1 − b and dt = h·db: ∫ a dt = h(1 − a²)/2, ∫ b dt = h·b²/2,
    // ∫ (a³ − a) dt = h(−(a⁴ − 1)/4 + (a² − 1)/2), ∫ (b³ − b) dt = h(b⁴/4 − b²/2).
    h * (y[i] * (1.0 - a * a) / 2.0 + y[i + 1] * b * b / 2.0)
        + h * h * h / 6.0
            * (m[i] * ((a * a - 1.0) / 2.0 - (a.powi(4) - 1.0) / 4.0)
                + m[i + 1] * (b.powi(4) / 4.0 - b * b / 2.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// GM·sin φ sampled every `step` degrees to `last`.
    fn sine_table(gm: f64, step: f64, last: f64) -> GzTableData {
        let heel_deg: Vec<f64> = (0..)
            .map(|i| i as f64 * step)
            .take_while(|h| *h <= last + 1e-9)
            .collect();
        let gz_m = heel_deg.iter().map(|h| gm * h.to_radians().sin()).collect();
        GzTableData { gm, heel_deg, gz_m }
    }

    #[test]
    fn a_table_of_gm_sin_every_degree_is_the_sine_to_interpolation_accuracy() {
        let mut data = sine_table(1.2, 1.0, 180.0);
        // A table that reaches its angle of vanishing stability says GZ = 0 there (the sine of
        // π in doubles is 1.2·10⁻¹⁶).
        *data.gz_m.last_mut().unwrap() = 0.0;
        let table = GzTable::new(data).unwrap();
        let mut worst = [0.0f64; 3];
        for i in -1000..=1000 {
            let phi = 3.0 * i as f64 / 1000.0;
            worst[0] = worst[0].max((table.value(phi) - phi.sin()).abs());
            worst[1] = worst[1].max((table.slope(phi) - phi.cos()).abs());
            worst[2] = worst[2].max((table.potential(phi) - (1.0 - phi.cos())).abs());
        }
        // A cubic spline's errors: h⁴/384·max|g⁗| in value, h³/24 in slope (h = 1° here);
        // the natural end conditions at ±180°, where sin'' = 0, cost nothing.
        let h = 1f64.to_radians();
        assert!(worst[0] < h.powi(4) / 100.0, "value {worst:?}");
        assert!(worst[1] < h.powi(3) / 10.0, "slope {worst:?}");
        assert!(worst[2] < h.powi(4) / 100.0, "potential {worst:?}");
        assert!((table.slope_at_zero() - 1.2).abs() < 1.2 * 1e-6);
        let vanishing = table.vanishing_angle().unwrap();
        assert!((vanishing - PI).abs() < 1e-6, "{vanishing}");
    }

    #[test]
    fn the_spline_is_odd_and_its_potential_even_and_zero_upright() {
        let data = GzTableData {
            gm: 1.0,
            heel_deg: vec![0.0, 10.0, 20.0, 35.0, 50.0, 70.0],
            gz_m: vec![0.0, 0.172, 0.33, 0.48, 0.42, 0.1],
        };
        let table = GzTable::new(data).unwrap();
        assert_eq!(table.value(0.0), 0.0);
        assert!((table.slope(0.0) - 1.0).abs() < 1e-14);
        assert!(table.potential(0.0).abs() < 1e-15);
        for phi in [0.05, 0.3, 0.7, 1.1] {
            assert!((table.value(-phi) + table.value(phi)).abs() < 1e-14);
            assert!((table.potential(-phi) - table.potential(phi)).abs() < 1e-14);
        }
        // The potential is the integral of the value: Simpson on a fine grid.
        let n = 2000;
        let b = 1.1;
        let simpson: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * table.value(b * i as f64 / n as f64)
            })
            .sum::<f64>()
            * b
            / (3.0 * n as f64);
        assert!((table.potential(b) - simpson).abs() < 1e-12, "{simpson}");
        // The slope is the derivative of the value.
        for phi in [0.01, 0.4, 0.87, 1.2] {
            let fd = (table.value(phi + 1e-6) - table.value(phi - 1e-6)) / 2e-6;
            assert!((table.slope(phi) - fd).abs() < 1e-8, "{phi}");
        }
        // The natural spline reproduces the rows it is given.
        for (h, gz) in [(10.0, 0.172), (35.0, 0.48), (70.0, 0.1)] {
            let g = table.value(f64::to_radians(h)) * table.slope_at_zero();
            assert!((g - gz).abs() < 1e-14, "{h}: {g}");
        }
        assert!(
            table.vanishing_angle().is_none(),
            "GZ stays positive to 70°"
        );
    }

    #[test]
    fn a_straight_line_table_is_reproduced_to_rounding() {
        // A straight line is a natural spline: the table reproduces it exactly, to rounding,
        // with its uneven rows.
        let line = GzTableData {
            gm: 2.0,
            heel_deg: vec![0.0, 5.0, 15.0, 30.0],
            gz_m: vec![
                0.0,
                2.0 * 5f64.to_radians(),
                2.0 * 15f64.to_radians(),
                2.0 * 30f64.to_radians(),
            ],
        };
        let table = GzTable::new(line).unwrap();
        for phi in [-0.5, -0.1, 0.0, 0.2, 0.45] {
            assert!((table.value(phi) - phi).abs() < 1e-15, "{phi}");
            assert!((table.slope(phi) - 1.0).abs() < 1e-14, "{phi}");
            assert!(
                (table.potential(phi) - phi * phi / 2.0).abs() < 1e-15,
                "{phi}"
            );
        }
    }

    #[test]
    fn the_polynomial_and_its_potential_and_slope_agree() {
        let g = RightingArm::polynomial(vec![1.0, -0.35, 0.02]).unwrap();
        for phi in [-1.3f64, -0.4, 0.0, 0.25, 0.9, 1.5] {
            let want = phi - 0.35 * phi.powi(3) + 0.02 * phi.powi(5);
            assert!((g.value(phi) - want).abs() < 1e-15);
            let slope = 1.0 - 1.05 * phi.powi(2) + 0.1 * phi.powi(4);
            assert!((g.slope(phi) - slope).abs() < 1e-14);
            let potential = phi.powi(2) / 2.0 - 0.35 * phi.powi(4) / 4.0 + 0.02 * phi.powi(6) / 6.0;
            assert!((g.potential(phi) - potential).abs() < 1e-15);
        }
        // φ − 0.35φ³ vanishes at √(1/0.35).
        let cubic = RightingArm::polynomial(vec![1.0, -0.35]).unwrap();
        let vanishing = cubic.vanishing_angle().unwrap();
        assert!(
            (vanishing - (1.0f64 / 0.35).sqrt()).abs() < 1e-12,
            "{vanishing}"
        );
        assert_eq!(
            RightingArm::polynomial(vec![1.0, 0.1])
                .unwrap()
                .vanishing_angle(),
            None
        );
        assert_eq!(cubic.to_string(), "φ − 0.35·φ³");
    }

    #[test]
    fn bad_curves_are_refused_by_key_or_row() {
        let refused = |r: Result<RightingArm, RightingError>, needle: &str| {
            let e = r.unwrap_err().to_string();
            assert!(e.contains(needle), "{needle:?} not in {e}");
        };
        refused(RightingArm::polynomial(vec![]), "must start with 1");
        refused(
            RightingArm::polynomial(vec![0.9, -0.3]),
            "must start with 1",
        );
        refused(
            RightingArm::polynomial(vec![1.0, f64::NAN]),
            "righting.polynomial[1]",
        );
        let table = |gm, heel_deg: Vec<f64>, gz_m: Vec<f64>| {
            GzTable::new(GzTableData { gm, heel_deg, gz_m }).map(RightingArm::Table)
        };
        refused(
            table(1.0, vec![0.0, 10.0, 20.0], vec![0.0, 0.17, 0.33]),
            "at least 4",
        );
        refused(
            table(1.0, vec![0.0, 10.0, 20.0, 30.0], vec![0.0, 0.17, 0.33]),
            "gz_m 3",
        );
        refused(
            table(1.0, vec![0.0, 10.0, 10.0, 30.0], vec![0.0, 0.17, 0.3, 0.4]),
            "row 2 (heel 10°",
        );
        refused(
            table(1.0, vec![2.0, 10.0, 20.0, 30.0], vec![0.0, 0.17, 0.3, 0.4]),
            "start at 0°",
        );
        refused(
            table(1.0, vec![0.0, 10.0, 20.0, 30.0], vec![0.01, 0.17, 0.3, 0.4]),
            "GZ must be 0",
        );
        refused(
            table(0.0, vec![0.0, 10.0, 20.0, 30.0], vec![0.0, 0.17, 0.3, 0.4]),
            "righting.gm = 0",
        );
        refused(
            table(
                1.5,
                vec![0.0, 10.0, 20.0, 30.0],
                vec![0.0, 0.17, 0.33, 0.48],
            ),
            "slope at 0°",
        );
        refused(
            table(
                1.0,
                vec![0.0, 10.0, 20.0, 30.0],
                vec![0.0, -0.17, -0.3, -0.4],
            ),
            "unstable",
        );
    }
}
