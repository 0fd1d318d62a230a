//! Pseudo-arclength continuation of periodic orbits in a parameter, with the bifurcations on
//! the way located and the period-doubled branches followed from their flips.
//!
//! ## The method
//!
//! A point of a branch is `z = (u, λ)`: the orbit's state `u` at `t ≡ 0 (mod 2π/Ω)` and the
//! parameter `λ`, solving `F(z) = P^k(u; λ) − u = 0`, whose Jacobian is `[M − I | ∂P^k/∂λ]`
//! (`M` the monodromy matrix; `∂P^k/∂λ` by central differences). From a point and the unit
//! tangent `τ` of the branch there (the null vector of the Jacobian), the next point is
//! predicted at `z + Δs·τ` and corrected by Newton's method on `F(z) = 0` together with
//! `τ·(z − z_predicted) = 0` (Keller's pseudo-arclength condition), which goes through folds:
//! the branch turns back in `λ` and the continuation follows it. The step `Δs` grows by half
//! after a correction of at most three iterations, shrinks by 0.7 after one of more than six
//! and halves when Newton fails; below [`Settings::min_step`] the branch ends there.
//!
//! ## Bifurcations
//!
//! Between two consecutive points, a sign change of a test function:
//!
//! - **fold** (a real multiplier through +1): the `λ` component of the tangent;
//! - **flip** (period doubling, a real multiplier through −1): `det(M + I) = ∏(1 + μᵢ)`;
//! - **Neimark–Sacker** (a complex pair through the unit circle): `∏_{i<j}(μᵢμⱼ − 1)`, kept
//!   only where a complex pair is then on the unit circle (it also changes sign at a neutral
//!   saddle, two real multipliers with `μᵢμⱼ = 1`).
//!
//! The point is located by bisection in the arclength, each trial point corrected onto the
//! branch, until the parameter is known to [`LOCATION_TOLERANCE`].
//!
//! ## Branch switching
//!
//! At a flip of a period-`k` orbit the period-`2k` orbit is born: near the flip its two section
//! points are `u* ± a·v + …`, `v` the eigenvector of the multiplier −1 (as fixed points of
//! `P^2k`, a pitchfork). Its branch is continued from `(u*, λ*)` along `(v, 0)`; it ends where
//! it rejoins a period-`k` orbit (at another flip), leaves the range or capsizes. (Starting
//! along `−v` gives the same orbit, its section started at the other point.) A flip that ends a
//! period-`2k` branch already followed starts no new one.

use super::orbit::{PeriodicOrbit, Shooting};
use crate::model::{Model, ModelError, Param, State};
use nalgebra::{Complex, Matrix4, SMatrix, SVector};
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

/// A point of the continuation space: the orbit's section state and the parameter.
type Point = SVector<f64, 5>;

/// The parameter is located to this at a bifurcation.
pub const LOCATION_TOLERANCE: f64 = 1e-7;

/// Newton iterations of one correction.
const MAX_CORRECTIONS: usize = 10;

/// What to continue and how.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// The parameter continued.
    pub param: Param,
    /// One end of its range.
    pub from: f64,
    /// The other end.
    pub to: f64,
    /// The first arclength step, and the smallest and largest the step control takes.
    pub step: f64,
    /// See `step`.
    pub min_step: f64,
    /// See `step`.
    pub max_step: f64,
    /// The most points of one branch.
    pub max_points: usize,
    /// Branches are switched onto at flips up to this period (in forcing periods).
    pub max_period: u32,
    /// The most branches followed.
    pub max_branches: usize,
    /// The runs' time step: orbits are integrated with `⌈T/dt⌉` steps per forcing period.
    pub dt: f64,
    /// Orbits whose roll exceeds this angle (radians) end their branch: capsize.
    pub capsize_angle: f64,
    /// How far beyond each end of the range branches are followed, as a fraction of its
    /// span: a branch that leaves the range and turns back at a fold close outside comes back
    /// in (the stable roll branches of the paper's fig 6 do).
    pub margin: f64,
}

impl Settings {
    /// The defaults for continuing `param` over `from..to`: a first step of 1 % of the range,
    /// steps from 10⁻⁶ to 5 % of it, 2000 points a branch, flips up to period 8, 16 branches,
    /// `dt = 0.01`, capsize at π/2, branches followed to half the span beyond each end.
    pub fn new(param: Param, from: f64, to: f64) -> Self {
        let span = (to - from).abs().max(1e-6);
        Self {
            param,
            from,
            to,
            step: 0.01 * span,
            min_step: 1e-6 * span,
            max_step: 0.05 * span,
            max_points: 2000,
            max_period: 8,
            max_branches: 16,
            dt: 0.01,
            capsize_angle: std::f64::consts::FRAC_PI_2,
            margin: 0.5,
        }
    }

    /// The range branches are followed over: the range with its margins, on each side
    /// where the parameters there are valid (no negative f1 below f1 = 0, …).
    pub fn followed<M: Model>(&self, base: &M) -> (f64, f64) {
        let (lo, hi) = (self.from.min(self.to), self.from.max(self.to));
        let extra = self.margin * (hi - lo);
        let valid = |v: f64| base.at(base.params().with(self.param, v)).is_ok();
        (
            if valid(lo - extra) { lo - extra } else { lo },
            if valid(hi + extra) { hi + extra } else { hi },
        )
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BranchPoint {
    /// The parameter's value.
    pub value: f64,
    /// The orbit there.
    pub orbit: PeriodicOrbit,
}

/// Why a branch ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum BranchEnd {
    /// It left the parameter's range.
    LeftRange,
    /// It rejoined an orbit of half its period, at a flip.
    Rejoined,
    /// It came back to its first point: a closed branch.
    Closed,
    /// Its roll passed the capsize angle.
    Capsized,
    /// Newton did not converge even with the smallest step.
    Stalled,
    /// The orbits left the model's domain (the spring length `1 + x` reached zero).
    LeftDomain,
    /// It reached the most points a branch takes.
    MaxPoints,
    /// The continuation was stopped (Ctrl-C).
    Interrupted,
}

impl fmt::Display for BranchEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BranchEnd::LeftRange => "left the range",
            BranchEnd::Rejoined => "rejoined the orbit of half its period",
            BranchEnd::Closed => "closed on itself",
            BranchEnd::Capsized => "reached the capsize angle",
            BranchEnd::Stalled => "Newton stalled at the smallest step",
            BranchEnd::LeftDomain => "left the model's domain (1 + x reached 0)",
            BranchEnd::MaxPoints => "reached the most points a branch takes",
            BranchEnd::Interrupted => "interrupted",
        })
    }
}

/// A branch of periodic orbits of one period.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Branch {
    /// Its index in [`Diagram::branches`].
    pub id: usize,
    /// Its period, in forcing periods.
    pub period: u32,
    /// Its points, in the order of the arclength.
    pub points: Vec<BranchPoint>,
    /// The bifurcation (index in [`Diagram::bifurcations`]) it was switched onto from, if any.
    pub born_at: Option<usize>,
    /// How each end ended: the start's side first (`None` for a branch switched onto at a
    /// flip, which starts there), then the other.
    pub ends: (Option<BranchEnd>, BranchEnd),
}

/// The kinds of bifurcation located.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BifurcationKind {
    /// A real multiplier through +1: the branch turns back.
    Fold,
    /// A real multiplier through −1: period doubling.
    Flip,
    /// A complex pair through the unit circle: a torus is born.
    NeimarkSacker,
}

impl fmt::Display for BifurcationKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BifurcationKind::Fold => "fold",
            BifurcationKind::Flip => "flip",
            BifurcationKind::NeimarkSacker => "neimark-sacker",
        })
    }
}

/// A located bifurcation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bifurcation {
    /// Its kind.
    pub kind: BifurcationKind,
    /// The parameter's value there.
    pub value: f64,
    /// The branch it is on.
    pub branch: usize,
    /// That branch's period.
    pub period: u32,
    /// The orbit there.
    pub orbit: PeriodicOrbit,
}

/// Every branch followed and every bifurcation located.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Diagram {
    /// What was continued.
    pub settings: Settings,
    /// The branches, the starting one first.
    pub branches: Vec<Branch>,
    /// The bifurcations, in the order they were found.
    pub bifurcations: Vec<Bifurcation>,
}

/// A failure to start the continuation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StartError {
    /// The parameters at the start are invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// No orbit near the start.
    #[error("no periodic orbit of period {period} near the start: {why}")]
    NoOrbit {
        /// The period looked for.
        period: u32,
        /// Newton's complaint.
        why: String,
    },
}

/// A corrected point, with what was computed there.
struct Corrected {
    z: Point,
    jacobian: SMatrix<f64, 4, 5>,
    orbit: PeriodicOrbit,
    iterations: usize,
}

impl Corrected {
    /// The branch point it is.
    fn point(&self) -> BranchPoint {
        BranchPoint {
            value: self.z[4],
            orbit: self.orbit.clone(),
        }
    }
}

/// The continuation of one diagram.
struct Continuer<'a, M> {
    /// The model, at the parameters the continued one is varied from.
    base: M,
    settings: Settings,
    /// [`Settings::followed`].
    bounds: (f64, f64),
    shooting: Shooting,
    stop: Option<&'a AtomicBool>,
}

/// The test functions at a point: fold, flip, Neimark–Sacker.
fn test_functions(orbit: &PeriodicOrbit, tangent: &Point) -> [f64; 3] {
    let mu = &orbit.multipliers;
    let flip = mu
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, m| acc * (m + 1.0));
    let mut ns = Complex::new(1.0, 0.0);
    for i in 0..4 {
        for j in i + 1..4 {
            ns *= mu[i] * mu[j] - 1.0;
        }
    }
    [tangent[4], flip.re, ns.re]
}

/// Whether the located point is the bifurcation its test function says (see the module
/// documentation).
fn confirmed(kind: BifurcationKind, orbit: &PeriodicOrbit) -> bool {
    match kind {
        BifurcationKind::Fold => true,
        BifurcationKind::Flip => orbit
            .multipliers
            .iter()
            .any(|m| m.im.abs() < 1e-6 && (m.re + 1.0).abs() < 1e-3),
        BifurcationKind::NeimarkSacker => orbit
            .multipliers
            .iter()
            .any(|m| m.im.abs() > 1e-6 && (m.norm() - 1.0).abs() < 1e-3),
    }
}

impl<M: Model> Continuer<'_, M> {
    fn contains(&self, value: f64) -> bool {
        (self.bounds.0..=self.bounds.1).contains(&value)
    }

    fn system(&self, value: f64) -> Result<M, ModelError> {
        self.base
            .at(self.base.params().with(self.settings.param, value))
    }

    /// `F(z)` and its Jacobian, with the orbit integration's measurements.
    fn residual(
        &self,
        z: &Point,
        k: u32,
    ) -> Result<(State, SMatrix<f64, 4, 5>, PeriodicOrbit), ModelError> {
        let value = z[4];
        let u: State = z.fixed_rows::<4>(0).into_owned();
        crate::model::validate_state(&u)?;
        let system = self.system(value)?;
        let image = self.shooting.map(&system, &u, k, true);
        image.check_domain()?;
        let m = image.jacobian.expect("asked for");
        let eps = 1e-6 * value.abs().max(1.0);
        let shifted = |v: f64| -> Result<State, ModelError> {
            Ok(self.shooting.map(&self.system(v)?, &u, k, false).state)
        };
        // Central differences, one-sided at the end of the parameter's domain (f1 = 0, …).
        let d_value = match (shifted(value + eps), shifted(value - eps)) {
            (Ok(up), Ok(down)) => (up - down) / (2.0 * eps),
            (Ok(up), Err(_)) => (up - image.state) / eps,
            (Err(_), Ok(down)) => (image.state - down) / eps,
            (Err(e), Err(_)) => return Err(e),
        };
        let mut jacobian = SMatrix::<f64, 4, 5>::zeros();
        jacobian
            .fixed_view_mut::<4, 4>(0, 0)
            .copy_from(&(m - Matrix4::identity()));
        jacobian.fixed_view_mut::<4, 1>(0, 4).copy_from(&d_value);
        let residual = image.state - u;
        let orbit = PeriodicOrbit::from_image(k, u, &image);
        Ok((residual, jacobian, orbit))
    }

    /// The unit null vector of `jacobian`, on the side of `previous`.
    fn tangent(jacobian: &SMatrix<f64, 4, 5>, previous: &Point) -> Option<Point> {
        let mut a = SMatrix::<f64, 5, 5>::zeros();
        a.fixed_view_mut::<4, 5>(0, 0).copy_from(jacobian);
        a.fixed_view_mut::<1, 5>(4, 0)
            .copy_from(&previous.transpose());
        let t = a.lu().solve(&Point::new(0.0, 0.0, 0.0, 0.0, 1.0))?;
        let t = t.normalize();
        (t.iter().all(|v| v.is_finite())).then_some(if t.dot(previous) < 0.0 { -t } else { t })
    }

    /// Newton's method from `predicted` on `F(z) = 0`, `τ·(z − predicted) = 0`.
    fn correct(&self, predicted: &Point, tangent: &Point, k: u32) -> Option<Corrected> {
        self.try_correct(predicted, tangent, k).ok()
    }

    /// [`Continuer::correct`], saying whether a failure was Newton's or the model's domain's
    /// (`true`).
    fn try_correct(&self, predicted: &Point, tangent: &Point, k: u32) -> Result<Corrected, bool> {
        let mut z = *predicted;
        for iterations in 0..=MAX_CORRECTIONS {
            let (f, jacobian, orbit) = self.residual(&z, k).map_err(|_| true)?;
            if orbit.residual <= self.shooting.tolerance {
                return Ok(Corrected {
                    z,
                    jacobian,
                    orbit,
                    iterations,
                });
            }
            let mut a = SMatrix::<f64, 5, 5>::zeros();
            a.fixed_view_mut::<4, 5>(0, 0).copy_from(&jacobian);
            a.fixed_view_mut::<1, 5>(4, 0)
                .copy_from(&tangent.transpose());
            let g = Point::new(f[0], f[1], f[2], f[3], tangent.dot(&(z - predicted)));
            z -= a.lu().solve(&g).ok_or(false)?;
        }
        Err(false)
    }

    /// Bisects in the arclength between `a` (with tangent `tangent`) and the point `step`
    /// along it, each trial point corrected onto the branch, for where `side` changes from
    /// its value at `a`; until the parameter is known to [`LOCATION_TOLERANCE`] (and, with
    /// `arclength`, the step to that fraction of `step`). The last bracket `(lo, hi)` and the
    /// point at `lo`.
    fn bisect(
        &self,
        (a, tangent, step, k): (&Point, &Point, f64, u32),
        arclength: Option<f64>,
        side: impl Fn(&Corrected) -> Option<bool>,
    ) -> Option<(f64, f64, Corrected)> {
        let at = |s: f64| self.correct(&(a + tangent * s), tangent, k);
        let (mut lo, mut hi) = (0.0, step);
        let mut lo_point = at(lo)?;
        let mut hi_point = at(hi)?;
        let start = side(&lo_point)?;
        for _ in 0..80 {
            let narrow = arclength.is_none_or(|fraction| hi - lo < fraction * step);
            if (hi_point.z[4] - lo_point.z[4]).abs() < LOCATION_TOLERANCE && narrow {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let mid_point = at(mid)?;
            if side(&mid_point)? == start {
                (lo, lo_point) = (mid, mid_point);
            } else {
                (hi, hi_point) = (mid, mid_point);
            }
        }
        Some((lo, hi, lo_point))
    }

    /// Locates the bifurcation whose test function `which` changes sign between `a` (with
    /// tangent `tangent`) and the point `step` along it.
    fn locate(
        &self,
        a: &Point,
        tangent: &Point,
        step: f64,
        k: u32,
        which: usize,
    ) -> Option<Corrected> {
        // The parameter hardly moves near a fold: the arclength is narrowed too.
        let (lo, hi, _) = self.bisect((a, tangent, step, k), Some(1e-3), |c| {
            let t = Self::tangent(&c.jacobian, tangent)?;
            Some(test_functions(&c.orbit, &t)[which] > 0.0)
        })?;
        self.correct(&(a + tangent * (0.5 * (lo + hi))), tangent, k)
    }

    /// Follows a branch of period `k` from `start` along `tangent` until it ends; the points
    /// (the start excluded) and the bifurcations passed (kind, located point).
    fn follow(
        &self,
        start: &Corrected,
        mut tangent: Point,
        k: u32,
    ) -> (
        Vec<BranchPoint>,
        Vec<(BifurcationKind, Corrected)>,
        BranchEnd,
    ) {
        let s = &self.settings;
        let mut points = Vec::new();
        let mut found = Vec::new();
        let mut step = s.step;
        let mut z = start.z;
        let mut tests = test_functions(&start.orbit, &tangent);
        // Whether a correction since the last point failed by leaving the model's domain.
        let mut domain_failures = false;
        // For a branch of even period 2h: `P^h(u) − u` at the last point.
        let mut split = half_period_split(self, start, k);
        let end = loop {
            if points.len() >= s.max_points {
                break BranchEnd::MaxPoints;
            }
            if self.stop.is_some_and(|stop| stop.load(Ordering::Relaxed)) {
                break BranchEnd::Interrupted;
            }
            let predicted = z + tangent * step;
            if !self.contains(predicted[4]) {
                points.extend(self.at_range_end(&z, &predicted, k));
                break BranchEnd::LeftRange;
            }
            let next = match self.try_correct(&predicted, &tangent, k) {
                Ok(next) => next,
                Err(out_of_domain) => {
                    step *= 0.5;
                    domain_failures |= out_of_domain;
                    if step < s.min_step {
                        // Newton fails near the singularity even before an orbit crosses it.
                        let last = points
                            .last()
                            .map_or(&start.orbit, |p: &BranchPoint| &p.orbit);
                        break if domain_failures || last.shortest_spring < 0.1 {
                            BranchEnd::LeftDomain
                        } else {
                            BranchEnd::Stalled
                        };
                    }
                    continue;
                }
            };
            let Some(next_tangent) = Self::tangent(&next.jacobian, &tangent) else {
                break BranchEnd::Stalled;
            };
            if !self.contains(next.z[4]) {
                points.extend(self.at_range_end(&z, &next.z, k));
                break BranchEnd::LeftRange;
            }
            if next.orbit.a2 > s.capsize_angle {
                break BranchEnd::Capsized;
            }
            // A period-2h branch that passes through an orbit of period h (the pitchfork of
            // P^2h at a flip) would go on as the same orbit with its section started at the
            // other point: `P^h(u) − u` turns round. It ends there, at the located crossing.
            let next_split = half_period_split(self, &next, k);
            if let (Some(before), Some(after)) = (split, next_split) {
                if before.dot(&after) < 0.0 {
                    points.extend(self.locate_rejoin(&z, &tangent, step, k, &before));
                    break BranchEnd::Rejoined;
                }
            }
            let next_tests = test_functions(&next.orbit, &next_tangent);
            found.extend(self.crossed((&z, &tangent, step, k), &tests, &next_tests));
            domain_failures = false;
            split = next_split;
            points.push(next.point());
            if points.len() > 10 && (next.z - start.z).amax() < 0.5 * step {
                break BranchEnd::Closed;
            }
            step = self.next_step(step, next.iterations);
            (z, tangent, tests) = (next.z, next_tangent, next_tests);
        };
        (points, found, end)
    }

    /// The bifurcations between the point `z` and the one `step` along `tangent` (period
    /// `k`): where a test function changes sign from `tests` to `next_tests`, located and
    /// confirmed.
    fn crossed(
        &self,
        (z, tangent, step, k): (&Point, &Point, f64, u32),
        tests: &[f64; 3],
        next_tests: &[f64; 3],
    ) -> Vec<(BifurcationKind, Corrected)> {
        [
            BifurcationKind::Fold,
            BifurcationKind::Flip,
            BifurcationKind::NeimarkSacker,
        ]
        .into_iter()
        .enumerate()
        .filter(|&(which, _)| (tests[which] > 0.0) != (next_tests[which] > 0.0))
        .filter_map(|(which, kind)| {
            let at = self.locate(z, tangent, step, k, which)?;
            confirmed(kind, &at.orbit).then_some((kind, at))
        })
        .collect()
    }

    /// The next step length after a correction that took `iterations`: longer after a quick
    /// one, shorter after a slow one, within the settings' bounds.
    fn next_step(&self, step: f64, iterations: usize) -> f64 {
        let s = &self.settings;
        if iterations <= 3 {
            (step * 1.5).min(s.max_step)
        } else if iterations > 6 {
            (step * 0.7).max(s.min_step)
        } else {
            step
        }
    }

    /// The branch's point on the end of the range that lies between `inside` and `outside`,
    /// by Newton at that value from the point interpolated there (none if `inside` is on it
    /// already, or Newton fails, or the orbit there capsizes).
    fn at_range_end(&self, inside: &Point, outside: &Point, k: u32) -> Option<BranchPoint> {
        let (lo, hi) = self.bounds;
        let end = if outside[4] > hi { hi } else { lo };
        if (end - inside[4]).abs() <= 1e-12 * end.abs().max(1.0) {
            return None;
        }
        let guess = inside + (outside - inside) * ((end - inside[4]) / (outside[4] - inside[4]));
        let fixed = Point::new(0.0, 0.0, 0.0, 0.0, 1.0);
        let last = self.correct(&guess, &fixed, k)?;
        (last.orbit.a2 <= self.settings.capsize_angle).then(|| last.point())
    }

    /// The point where a period-`k` branch meets an orbit of period `k/2`, between `a` and
    /// the point `step` along `tangent` (where `P^(k/2)(u) − u` has turned round from
    /// `before`), located by [`Continuer::bisect`] like a bifurcation.
    fn locate_rejoin(
        &self,
        a: &Point,
        tangent: &Point,
        step: f64,
        k: u32,
        before: &State,
    ) -> Option<BranchPoint> {
        let (_, _, last) = self.bisect((a, tangent, step, k), None, |c| {
            half_period_split(self, c, k).map(|d| d.dot(before) > 0.0)
        })?;
        Some(last.point())
    }
}

/// `P^(k/2)(u) − u` at a point of a branch of even period `k`; `None` for an odd period, or
/// at an orbit of period `k/2` (the flip a branch starts from), where it has no direction.
fn half_period_split<M: Model>(
    continuer: &Continuer<'_, M>,
    c: &Corrected,
    k: u32,
) -> Option<State> {
    if !k.is_multiple_of(2) {
        return None;
    }
    let system = continuer.system(c.z[4]).ok()?;
    let u: State = c.z.fixed_rows::<4>(0).into_owned();
    let split = continuer.shooting.map(&system, &u, k / 2, false).state - u;
    (split.amax() > 1e-8).then_some(split)
}

/// Continues the orbit of period `k` of the model `base` through `point` at the parameter's
/// value `value` (the orbit converged there first) over the settings' range, both ways,
/// switching onto the period-doubled branches at its flips; the other parameters are
/// `base`'s. Once `stop` is set, every branch ends where it is ([`BranchEnd::Interrupted`]).
pub fn continue_orbit<M: Model>(
    base: &M,
    point: &State,
    value: f64,
    k: u32,
    settings: Settings,
    stop: Option<&AtomicBool>,
) -> Result<Diagram, StartError> {
    continue_orbit_observed(base, point, value, k, settings, stop, &mut |_| {})
}

/// [`continue_orbit`], showing `on_branch` the diagram each time a branch has been followed
/// to its end (a live view of the diagram growing).
pub fn continue_orbit_observed<M: Model>(
    base: &M,
    point: &State,
    value: f64,
    k: u32,
    settings: Settings,
    stop: Option<&AtomicBool>,
    on_branch: &mut dyn FnMut(&Diagram),
) -> Result<Diagram, StartError> {
    let (continuer, start, forward, k) = start(base, point, value, k, settings, stop)?;
    let mut diagram = Diagram {
        settings,
        branches: Vec::new(),
        bifurcations: Vec::new(),
    };
    // The starting branch, both ways from the start.
    let (back_points, back_found, back_end) = continuer.follow(&start, -forward, k);
    let (points, found, end) = continuer.follow(&start, forward, k);
    let mut all: Vec<BranchPoint> = back_points.into_iter().rev().collect();
    all.push(start.point());
    all.extend(points);
    diagram.branches.push(Branch {
        id: 0,
        period: k,
        points: all,
        born_at: None,
        ends: (Some(back_end), end),
    });
    record(&mut diagram, 0, k, back_found.into_iter().chain(found));
    on_branch(&diagram);
    // Branch switching at the flips, in the order found, while branches remain to follow.
    let mut next_flip = 0;
    while next_flip < diagram.bifurcations.len()
        && diagram.branches.len() < settings.max_branches
        && !diagram.interrupted()
    {
        let b = next_flip;
        next_flip += 1;
        if let Some((branch, found)) = switch_at(&continuer, &diagram, b) {
            let (id, period) = (branch.id, branch.period);
            diagram.branches.push(branch);
            record(&mut diagram, id, period, found.into_iter());
            on_branch(&diagram);
        }
    }
    Ok(diagram)
}

/// The continuation's start: the continuer over the settings' range, the orbit of period `k`
/// through `point` at `value` converged and corrected there, the tangent towards the range's
/// other end, and the orbit's minimal period (an orbit of a smaller period is continued as
/// such, so that its flips switch onto the right periods).
fn start<'a, M: Model>(
    base: &M,
    point: &State,
    value: f64,
    k: u32,
    settings: Settings,
    stop: Option<&'a AtomicBool>,
) -> Result<(Continuer<'a, M>, Corrected, Point, u32), StartError> {
    let param = settings.param;
    let longest = match param {
        Param::Omega => {
            let (lo, hi) = settings.followed(base);
            let slowest = lo.abs().min(hi.abs()).max(1e-3 * (hi - lo).abs());
            2.0 * std::f64::consts::PI / slowest
        }
        _ => base.params().forcing_period(),
    };
    let system = base.at(base.params().with(param, value))?;
    let mut shooting = Shooting::for_step(&system, settings.dt);
    shooting.steps_per_period = ((longest / settings.dt).ceil() as usize).max(1);
    let continuer = Continuer {
        base: base.clone(),
        settings,
        bounds: settings.followed(base),
        shooting,
        stop,
    };
    let orbit = shooting
        .converge(&system, point, k)
        .map_err(|e| StartError::NoOrbit {
            period: k,
            why: e.to_string(),
        })?;
    let k = shooting.minimal_period(&system, &orbit.point, k);
    let z0 = Point::new(
        orbit.point[0],
        orbit.point[1],
        orbit.point[2],
        orbit.point[3],
        value,
    );
    let towards_to = if settings.to >= value { 1.0 } else { -1.0 };
    let direction = Point::new(0.0, 0.0, 0.0, 0.0, towards_to);
    let start = continuer
        .correct(&z0, &direction, k)
        .ok_or_else(|| StartError::NoOrbit {
            period: k,
            why: "the augmented Newton did not converge at the start".into(),
        })?;
    let forward = Continuer::<M>::tangent(&start.jacobian, &direction).ok_or_else(|| {
        StartError::NoOrbit {
            period: k,
            why: "no tangent at the start".into(),
        }
    })?;
    Ok((continuer, start, forward, k))
}

/// The period-doubled branch switched onto at bifurcation `b` of `diagram`, with the
/// bifurcations found along it: `None` when `b` is not a flip, the doubled period is beyond
/// the settings' or already followed from another flip, or nothing could be followed.
fn switch_at<M: Model>(
    continuer: &Continuer<'_, M>,
    diagram: &Diagram,
    b: usize,
) -> Option<(Branch, Vec<(BifurcationKind, Corrected)>)> {
    let flip = &diagram.bifurcations[b];
    let doubled = 2 * flip.period;
    if flip.kind != BifurcationKind::Flip || doubled > continuer.settings.max_period {
        return None;
    }
    if already_followed(diagram, flip, doubled) {
        return None;
    }
    // Along the eigenvector of the multiplier −1: the smallest singular vector of M + I.
    let m = flip.orbit.monodromy + Matrix4::identity();
    let svd = m.svd(false, true);
    let v_t = svd.v_t?;
    let v = v_t.row(svd.singular_values.imin()).transpose();
    let u = flip.orbit.point;
    let z = Point::new(u[0], u[1], u[2], u[3], flip.value);
    let (_, jacobian, orbit) = continuer.residual(&z, doubled).ok()?;
    let at_flip = Corrected {
        z,
        jacobian,
        orbit,
        iterations: 0,
    };
    let along = Point::new(v[0], v[1], v[2], v[3], 0.0).normalize();
    let (points, found, end) = continuer.follow(&at_flip, along, doubled);
    if points.is_empty() {
        return None;
    }
    let mut all = vec![at_flip.point()];
    all.extend(points);
    let branch = Branch {
        id: diagram.branches.len(),
        period: doubled,
        points: all,
        born_at: Some(b),
        ends: (None, end),
    };
    Some((branch, found))
}

impl Diagram {
    /// Adds `other`'s branches and bifurcations (a continuation of the same settings from
    /// another start), renumbered after this one's, leaving out the branches it switched onto
    /// at flips this diagram has already located (and their bifurcations).
    pub fn merge(&mut self, other: Diagram) {
        let known_flip = |f: &Bifurcation| {
            self.bifurcations.iter().any(|g| {
                g.kind == BifurcationKind::Flip
                    && g.period == f.period
                    && (g.value - f.value).abs() < 1e-6
            })
        };
        // Other's branches kept, and other's bifurcations kept (indices into other's lists).
        let skipped_branches: Vec<bool> = other
            .branches
            .iter()
            .map(|b| {
                b.born_at
                    .is_some_and(|f| known_flip(&other.bifurcations[f]))
            })
            .collect();
        let kept_bifurcations: Vec<bool> = other
            .bifurcations
            .iter()
            .map(|f| {
                let repeated_flip = f.kind == BifurcationKind::Flip && known_flip(f);
                !(skipped_branches[f.branch] || repeated_flip)
            })
            .collect();
        let mut branch_id = vec![0; other.branches.len()];
        let mut next = self.branches.len();
        for (i, skipped) in skipped_branches.iter().enumerate() {
            if !skipped {
                branch_id[i] = next;
                next += 1;
            }
        }
        let mut bifurcation_id = vec![None; other.bifurcations.len()];
        let mut next = self.bifurcations.len();
        for (i, kept) in kept_bifurcations.iter().enumerate() {
            if *kept {
                bifurcation_id[i] = Some(next);
                next += 1;
            }
        }
        for (i, f) in other.bifurcations.into_iter().enumerate() {
            if kept_bifurcations[i] {
                self.bifurcations.push(Bifurcation {
                    branch: branch_id[f.branch],
                    ..f
                });
            }
        }
        for (i, b) in other.branches.into_iter().enumerate() {
            if !skipped_branches[i] {
                self.branches.push(Branch {
                    id: branch_id[i],
                    born_at: b.born_at.and_then(|f| bifurcation_id[f]),
                    ..b
                });
            }
        }
    }

    /// Whether a stop cut a branch short.
    pub fn interrupted(&self) -> bool {
        self.branches
            .iter()
            .any(|b| b.ends.0 == Some(BranchEnd::Interrupted) || b.ends.1 == BranchEnd::Interrupted)
    }
}

/// Adds the bifurcations `found` on branch `branch` of period `k`, by parameter value along
/// the branch's order of finding.
fn record(
    diagram: &mut Diagram,
    branch: usize,
    k: u32,
    found: impl Iterator<Item = (BifurcationKind, Corrected)>,
) {
    for (kind, at) in found {
        diagram.bifurcations.push(Bifurcation {
            kind,
            value: at.z[4],
            branch,
            period: k,
            orbit: at.orbit,
        });
    }
}

/// Whether a branch of period `doubled` already ends or starts at `flip`.
fn already_followed(diagram: &Diagram, flip: &Bifurcation, doubled: u32) -> bool {
    diagram.branches.iter().any(|b| {
        b.period == doubled
            && [b.points.first(), b.points.last()]
                .into_iter()
                .flatten()
                .any(|p| {
                    (p.value - flip.value).abs() < 1e-4
                        && (p.orbit.point - flip.orbit.point).amax() < 1e-3
                })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::DiagnosticsOptions;
    use crate::model::{Params, PitchRoll, IC_A};
    use crate::simulation::RunSpec;

    /// Fig 1a's no-roll orbit continued over ω2 from 0.40 to 0.60, with its roll branches.
    fn fig1a() -> Diagram {
        let base = Params::default().with(Param::Omega2, 0.40);
        let settings = Settings::new(Param::Omega2, 0.40, 0.60);
        continue_orbit(
            &PitchRoll::new(base).unwrap(),
            &State::zeros(),
            0.40,
            1,
            settings,
            None,
        )
        .unwrap()
    }

    /// Fig 1a's continuation for the model `base` at fig 1a's parameters.
    fn fig1a_of<M: Model>(base: &M) -> Diagram {
        continue_orbit(
            base,
            &State::zeros(),
            0.40,
            1,
            Settings::new(Param::Omega2, 0.40, 0.60),
            None,
        )
        .unwrap()
    }

    /// A softening ship, `g(φ) = φ − 0.2·φ³`, with quadratic roll damping.
    fn softening_ship() -> crate::model::ship::Ship {
        let ship = crate::model::ship::ShipSpec {
            name: "softening".into(),
            source: "test".into(),
            righting: crate::model::righting::RightingArm::polynomial(vec![1.0, -0.2]).unwrap(),
            quadratic_damping: 0.01,
            cubic_damping: 0.0,
        }
        .interned();
        crate::model::ship::Ship::new(Params::default().with(Param::Omega2, 0.40), ship)
    }

    #[test]
    fn the_pendulum_as_a_ship_continues_the_papers_branches_bit_for_bit() {
        let pendulum = crate::model::ship::Ship::new(
            Params::default().with(Param::Omega2, 0.40),
            crate::model::ship::ShipSpec::pendulum().interned(),
        );
        assert_eq!(fig1a_of(&pendulum), fig1a());
    }

    #[test]
    fn a_ships_no_roll_orbit_flips_where_the_pendulums_does_and_its_roll_branches_are_its_own() {
        // With f2 = 0 the no-roll orbit has φ ≡ 0, where the ship's curve is the pendulum's to
        // first order (g(0) = 0, g'(0) = 1) and its nonlinear damping vanishes: the same
        // orbit, the same monodromy matrix, the same flips. Off it, the period-2 branches are
        // the ship's: its largest roll is not the pendulum's, and every point of them is an
        // orbit of the ship's own equations — DOP853 at rtol 1e-12 over two periods brings it
        // back.
        let ship = softening_ship();
        let theirs = fig1a();
        let ours = fig1a_of(&ship);
        let (flips, paper_flips) = (
            flips_on_the_no_roll_branch(&ours),
            flips_on_the_no_roll_branch(&theirs),
        );
        assert_eq!(flips.len(), 2, "{:?}", ours.bifurcations);
        for (a, b) in flips.iter().zip(&paper_flips) {
            assert!(
                (a - b).abs() < 1e-9,
                "flip at ω2 = {a} against the pendulum's {b}"
            );
        }
        let top = |d: &Diagram| {
            d.branches
                .iter()
                .filter(|b| b.period == 2)
                .flat_map(|b| &b.points)
                .map(|p| p.orbit.a2)
                .fold(0.0, f64::max)
        };
        // Measured: 0.4315 against 0.4384 (the quadratic damping outweighs the softening).
        assert!(
            (top(&ours) - top(&theirs)).abs() > 1e-3,
            "the ship's largest roll {} against the pendulum's {}",
            top(&ours),
            top(&theirs)
        );
        let mut checked = 0;
        for mine in ours.branches.iter().filter(|b| b.period == 2) {
            for point in mine.points.iter().step_by(25) {
                let system = ship
                    .at(ship.params().with(Param::Omega2, point.value))
                    .unwrap();
                let period = system.params().forcing_period();
                let field = |t: f64, y: &State| crate::integrator::VectorField::eval(&system, t, y);
                let mut reference = crate::integrator::Dop853::new(
                    &field,
                    0.0,
                    point.orbit.point,
                    crate::integrator::Tolerances {
                        rtol: 1e-12,
                        atol: 1e-14,
                    },
                    2.0 * period,
                );
                let back = reference.solution_at(&field, 2.0 * period).unwrap();
                // The shooting's RK4 at h ≤ 0.01 is off the exact flow by its truncation error.
                assert!(
                    (back - point.orbit.point).amax() < 1e-6,
                    "ω2 = {}: {back:?} against {:?}",
                    point.value,
                    point.orbit.point
                );
                checked += 1;
            }
        }
        assert!(checked >= 6, "{checked} points checked");
    }

    fn flips_on_the_no_roll_branch(d: &Diagram) -> Vec<f64> {
        d.bifurcations
            .iter()
            .filter(|b| b.kind == BifurcationKind::Flip && b.branch == 0)
            .map(|b| b.value)
            .collect()
    }

    #[test]
    fn the_no_roll_orbit_loses_stability_between_two_flips_each_giving_a_roll_branch() {
        let d = fig1a();
        let flips = flips_on_the_no_roll_branch(&d);
        assert_eq!(flips.len(), 2, "{:?}", d.bifurcations);
        let no_roll = &d.branches[0];
        assert_eq!((no_roll.period, no_roll.ends.1), (1, BranchEnd::LeftRange));
        for p in &no_roll.points {
            assert_eq!(p.orbit.point[crate::model::PHI], 0.0);
            let inside = p.value > flips[0] && p.value < flips[1];
            assert_eq!(p.orbit.stable(), !inside, "ω2 = {}", p.value);
        }
        // At each flip a multiplier is at −1 to the location tolerance's effect.
        for b in &d.bifurcations {
            let nearest = b
                .orbit
                .multipliers
                .iter()
                .map(|m| (m + 1.0).norm())
                .fold(1.0, f64::min);
            assert!(nearest < 1e-4, "{b:?}");
        }
        // Each flip starts a period-2 branch with roll, which grows from zero there.
        let roll: Vec<&Branch> = d.branches.iter().filter(|b| b.period == 2).collect();
        assert_eq!(roll.len(), 2);
        for b in roll {
            let flip = &d.bifurcations[b.born_at.unwrap()];
            assert_eq!(b.points[0].value, flip.value);
            assert!(b.points[1].orbit.a2 > 0.0 && b.points[1].orbit.a2 < 0.05);
            assert!(b.points.iter().all(|p| p.orbit.residual <= 1e-10));
        }
    }

    #[test]
    fn the_flips_are_located_to_a_ten_millionth_of_the_parameter() {
        // Independently: the no-roll orbit converged at fixed ω2, and the ω2 where the
        // roll block's real multiplier passes −1 found by bisection to 1e-10. Measured: the
        // flips within 2.2e-8 and 8.3e-9 of it (LOCATION_TOLERANCE is 1e-7).
        let roll_multiplier = |omega2: f64| {
            let system = PitchRoll::new(Params::default().with(Param::Omega2, omega2)).unwrap();
            let orbit = Shooting::for_step(&system, 0.01)
                .converge(&system, &State::zeros(), 1)
                .unwrap();
            let roll = orbit.monodromy.fixed_view::<2, 2>(2, 2).into_owned();
            roll.complex_eigenvalues()
                .iter()
                .filter(|m| m.im == 0.0)
                .map(|m| m.re)
                .fold(f64::INFINITY, f64::min)
        };
        let flips = flips_on_the_no_roll_branch(&fig1a());
        for (flip, (mut lo, mut hi)) in flips.iter().zip([(0.49, 0.51), (0.53, 0.55)]) {
            let lo_below = roll_multiplier(lo) < -1.0;
            assert_ne!(lo_below, roll_multiplier(hi) < -1.0);
            while hi - lo > 1e-10 {
                let mid = 0.5 * (lo + hi);
                if (roll_multiplier(mid) < -1.0) == lo_below {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            assert!(
                (flip - lo).abs() < LOCATION_TOLERANCE,
                "flip at {flip}, independently {lo}"
            );
        }
    }

    #[test]
    fn the_roll_branch_turns_back_at_a_fold_in_f1() {
        // Fig 8's parameters: roll is born subcritically at the no-roll orbit's flip, its
        // branch turns back at a fold at smaller forcing, then grows stable.
        let base = Params {
            omega2: 0.51,
            omega: 0.96,
            f1: 0.0,
            ..Params::default()
        };
        let settings = Settings::new(Param::F1, 0.0, 0.03);
        let d = continue_orbit(
            &PitchRoll::new(base).unwrap(),
            &State::zeros(),
            0.0,
            1,
            settings,
            None,
        )
        .unwrap();
        let folds: Vec<&Bifurcation> = d
            .bifurcations
            .iter()
            .filter(|b| b.kind == BifurcationKind::Fold)
            .collect();
        assert_eq!(folds.len(), 1, "{:?}", d.bifurcations);
        let fold = folds[0];
        let flip = flips_on_the_no_roll_branch(&d)[0];
        assert!(fold.value < flip, "fold {} flip {flip}", fold.value);
        // The branch lies on one side of the fold (to the location tolerance) …
        let branch = &d.branches[fold.branch];
        assert!(branch.points.iter().all(|p| p.value >= fold.value - 1e-6));
        // … and a real multiplier passes through +1 there (|μ − 1| grows like the square
        // root of the distance to the fold).
        let nearest = fold
            .orbit
            .multipliers
            .iter()
            .map(|m| (m - 1.0).norm())
            .fold(1.0, f64::min);
        assert!(nearest < 1e-2, "{:?}", fold.orbit.multipliers);
        // The stretch from the flip to the fold is unstable, beyond the fold stable.
        let before: Vec<&BranchPoint> = branch
            .points
            .iter()
            .take_while(|p| p.value > fold.value + 1e-6)
            .collect();
        assert!(!before.is_empty() && before.iter().skip(1).all(|p| !p.orbit.stable()));
        assert!(branch.points.last().unwrap().orbit.stable());
    }

    #[test]
    fn the_roll_branch_loses_stability_to_a_torus_where_the_sweep_is_not_periodic() {
        // Fig 1d's forcing, f1 = 0.02, over a range that holds the upper flip.
        let base = Params {
            f1: 0.02,
            omega2: 0.40,
            ..Params::default()
        };
        let settings = Settings::new(Param::Omega2, 0.40, 0.70);
        let d = continue_orbit(
            &PitchRoll::new(base).unwrap(),
            &State::zeros(),
            0.40,
            1,
            settings,
            None,
        )
        .unwrap();
        let ns: Vec<&Bifurcation> = d
            .bifurcations
            .iter()
            .filter(|b| b.kind == BifurcationKind::NeimarkSacker)
            .collect();
        assert_eq!(ns.len(), 2, "{:?}", d.bifurcations);
        for b in &ns {
            assert_eq!(b.period, 2);
            let on_circle = b
                .orbit
                .multipliers
                .iter()
                .filter(|m| m.im.abs() > 1e-6)
                .map(|m| (m.norm() - 1.0).abs())
                .fold(1.0, f64::min);
            assert!(on_circle < 1e-4, "{:?}", b.orbit.multipliers);
        }
        let (lo, hi) = (ns[0].value.min(ns[1].value), ns[0].value.max(ns[1].value));
        // Between them the orbit is unstable through a complex pair outside the circle …
        let branch = &d.branches[ns[0].branch];
        for p in branch
            .points
            .iter()
            .filter(|p| p.value > lo + 1e-3 && p.value < hi - 1e-3)
        {
            assert!(!p.orbit.stable());
            assert!(
                p.orbit.multipliers[0].im.abs() > 1e-6,
                "{:?}",
                p.orbit.multipliers
            );
        }
        // … and the runs from IC A find no periodic motion there.
        let mid = 0.5 * (lo + hi);
        let run = RunSpec::paper(base.with(Param::Omega2, mid), State::from(IC_A))
            .validate()
            .unwrap()
            .diagnose(&DiagnosticsOptions::default(), &mut (), None);
        assert_ne!(
            run.classification.regime,
            crate::analysis::regime::Regime::Periodic,
            "ω2 = {mid}"
        );
    }

    #[test]
    fn the_largest_multiplier_gives_the_largest_lyapunov_exponent() {
        let d = fig1a();
        let mut checked = 0;
        let exponent = |p: &BranchPoint, period: u32| {
            p.orbit.max_abs_multiplier().ln()
                / (f64::from(period) * Params::default().forcing_period())
        };
        for b in &d.branches {
            // Stable orbits away from their bifurcations (there the exponent tends to 0 and
            // any finite average is dominated by how the vector started).
            let away = |p: &&BranchPoint| p.orbit.stable() && exponent(p, b.period) < -5e-4;
            for p in b.points.iter().filter(away).step_by(7).take(3) {
                let params = Params::default().with(Param::Omega2, p.value);
                let floquet = exponent(p, b.period);
                let opts = DiagnosticsOptions {
                    lyapunov: true,
                    ..DiagnosticsOptions::default()
                };
                // Over a long run: at c1 = c2 the pitch and roll multipliers of the no-roll
                // orbit have nearly the same modulus, and Benettin's vector takes long to
                // choose between them (over T = 3000 it is 16 % off at ω2 = 0.446).
                let long = RunSpec {
                    t_end: 20000.0,
                    ..RunSpec::paper(params, p.orbit.point)
                };
                let benettin = long
                    .validate()
                    .unwrap()
                    .diagnose(&opts, &mut (), None)
                    .lyapunov
                    .unwrap();
                assert!(
                    (benettin - floquet).abs() <= 0.05 * floquet.abs(),
                    "ω2 = {}: Benettin {benettin}, Floquet {floquet}",
                    p.value
                );
                checked += 1;
            }
        }
        assert!(checked >= 6);
    }

    #[test]
    fn a_branch_continued_off_the_papers_values_is_made_of_orbits_plain_steps_repeat() {
        // Continued in ω1 itself, with c1 ≠ c2 and f2 ≠ 0: every point of the branch is an
        // orbit of its own ω1 — plain RK4 steps over its period bring it back — and the
        // branch passes the middle of the range where Newton, started afresh, finds the same
        // orbit.
        let base = crate::model::OFF_PAPER;
        let settings = Settings {
            max_period: 1,
            margin: 0.0,
            ..Settings::new(Param::Omega1, 1.25, 1.4)
        };
        let start = base.with(Param::Omega1, 1.25);
        let d = continue_orbit(
            &PitchRoll::new(start).unwrap(),
            &State::zeros(),
            1.25,
            1,
            settings,
            None,
        )
        .unwrap();
        let branch = &d.branches[0];
        assert_eq!(branch.ends.1, BranchEnd::LeftRange, "{:?}", branch.ends);
        assert!(branch.points.len() > 5);
        let last = branch.points.last().unwrap().value;
        assert!((last - 1.4).abs() < 1e-9, "the branch ends at ω1 = {last}");
        for point in &branch.points {
            let system = PitchRoll::new(base.with(Param::Omega1, point.value)).unwrap();
            let n = (base.forcing_period() / settings.dt).ceil() as usize;
            let h = base.forcing_period() / n as f64;
            let mut stepper = crate::integrator::Rk4::new(h);
            let mut y = point.orbit.point;
            for i in 0..n {
                crate::integrator::Stepper::step_by(&mut stepper, &system, i as f64 * h, &mut y, h);
            }
            assert!(
                (y - point.orbit.point).amax() < 1e-9,
                "ω1 = {}: {y:?} against {:?}",
                point.value,
                point.orbit.point
            );
        }
        let middle = branch
            .points
            .iter()
            .min_by(|a, b| (a.value - 1.3).abs().total_cmp(&(b.value - 1.3).abs()))
            .unwrap();
        let system = PitchRoll::new(base.with(Param::Omega1, middle.value)).unwrap();
        let afresh = Shooting::for_step(&system, settings.dt)
            .converge(&system, &State::zeros(), 1)
            .unwrap();
        assert!((afresh.point - middle.orbit.point).amax() < 1e-9);
        assert!((afresh.max_abs_multiplier() - middle.orbit.max_abs_multiplier()).abs() < 1e-9);
    }
}
