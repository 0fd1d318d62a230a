//! First-order theory of the 2:1 internal resonance: the slow flow of the method of multiple
//! scales (equivalently, first-order averaging), its fixed points with their stability, the
//! closed-form boundaries where the roll-free response loses stability, and the saturated
//! pitch amplitude. The derivation is in `docs/THEORY.md`.
//!
//! With pitch near the excitation, `x ≈ Re(X·e^{iΩt})`, and roll near half of it,
//! `φ ≈ Re(Y·e^{iΩt/2})`, the complex amplitudes `X = a1·e^{iγ1}` and `Y` drift slowly by
//!
//! ```text
//! dX/dt = −(i/2Ω)·[ (Ω² − ω1² − i·c1·Ω)·X + f1 − k1·Y² ]
//! dY/dt = −(i/Ω) ·[ (Ω²/4 − ω2² − i·c2·Ω/2)·Y − k2·X·Ȳ ]
//! k1 = (Ω² + 2ω2²)/8,   k2 = (Ω² − ω2²)/2
//! ```
//!
//! from the model's quadratic terms (`(1 + x)·φ̇²`, `ω2²·(1 − cos φ)`, `2ẋφ̇`, `ω2²·x·φ`). The
//! coefficients are evaluated at the actual ω2 and Ω, not at the exact resonance: the roll-free
//! branch is then the exact linear response, and the coupling keeps its size where the
//! paper's ranges detune it by up to 20 %. A fixed point of the slow flow is a periodic orbit of
//! the model (roll-free: period 1; coupled: period 2, roll at Ω/2); a limit cycle of the slow
//! flow is a quasi-periodic motion.
//!
//! ```
//! use pitchroll::theory::SlowFlow;
//! use pitchroll::Params;
//!
//! // Fig 3's parameters: the roll-free response is unstable, roll saturates the pitch.
//! let flow = SlowFlow::new(&Params::default())?;
//! let roll_free = flow.roll_free();
//! assert!(!roll_free.stable());
//! let coupled = flow.coupled();
//! assert!((coupled[0].a1 - flow.saturated_pitch()).abs() < 1e-12);
//! # Ok::<(), pitchroll::ModelError>(())
//! ```

use crate::integrator::VectorField;
use crate::model::{ModelError, Param, Params, State, PHI, PHI_DOT, X, X_DOT};
use nalgebra::{Complex, DMatrix, Matrix4, SVector};

/// A state of the slow flow: `(Re X, Im X, Re Y, Im Y)`, the complex amplitudes of pitch at
/// Ω and of roll at Ω/2.
pub type SlowState = SVector<f64, 4>;

/// The slow flow of a set of parameters: its vector field (autonomous: the slow time is the
/// model's time), fixed points and their stability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlowFlow {
    params: Params,
    /// Pitch detuning `Ω² − ω1²`.
    d1: f64,
    /// Roll detuning `Ω²/4 − ω2²`.
    d2: f64,
    /// Coupling of roll into pitch, `(Ω² + 2ω2²)/8`.
    k1: f64,
    /// Coupling of pitch into roll, `(Ω² − ω2²)/2`.
    k2: f64,
}

/// Which of the slow flow's fixed points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Branch {
    /// No roll: the semi-trivial response, a period-1 orbit of the model.
    RollFree,
    /// Roll at Ω/2 with the larger of the two roll amplitudes the pitch equation allows.
    CoupledUpper,
    /// Roll at Ω/2 with the smaller one (where both exist: between a fold and a flip).
    CoupledLower,
}

impl Branch {
    /// The name files use: `roll-free`, `coupled-upper`, `coupled-lower`.
    pub fn name(self) -> &'static str {
        match self {
            Branch::RollFree => "roll-free",
            Branch::CoupledUpper => "coupled-upper",
            Branch::CoupledLower => "coupled-lower",
        }
    }

    /// The three, in the order files list them.
    pub const ALL: [Branch; 3] = [Branch::RollFree, Branch::CoupledUpper, Branch::CoupledLower];

    /// The period, in forcing periods, of the model's orbit its fixed points stand for: 1
    /// without roll, 2 with roll at Ω/2.
    pub fn model_period(self) -> u32 {
        match self {
            Branch::RollFree => 1,
            Branch::CoupledUpper | Branch::CoupledLower => 2,
        }
    }
}

impl std::fmt::Display for Branch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A fixed point of the slow flow, with its stability.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FixedPoint {
    /// Which one.
    pub branch: Branch,
    /// Where: `(Re X, Im X, Re Y, Im Y)`.
    pub state: SlowState,
    /// Pitch amplitude `|X|`: the amplitude of `x`'s harmonic at Ω.
    pub a1: f64,
    /// Roll amplitude `|Y|`: the amplitude of `φ`'s harmonic at Ω/2.
    pub a2: f64,
    /// The eigenvalues of the slow flow's Jacobian there, largest real part first.
    pub eigenvalues: [Complex<f64>; 4],
}

impl FixedPoint {
    /// The largest real part of its eigenvalues: the growth rate of the fastest-growing
    /// perturbation (negative when stable).
    pub fn growth_rate(&self) -> f64 {
        self.eigenvalues[0].re
    }

    /// Whether every perturbation decays.
    pub fn stable(&self) -> bool {
        self.growth_rate() < 0.0
    }

    /// The pitch phase `γ1`: `x ≈ a1·cos(Ωt + γ1)`.
    pub fn gamma1(&self) -> f64 {
        self.state[1].atan2(self.state[0])
    }

    /// The relative phase `γ2 = γ1 − 2·arg Y` of the resonant coupling, in (−π, π] (zero when
    /// there is no roll).
    pub fn gamma2(&self) -> f64 {
        if self.a2 == 0.0 {
            return 0.0;
        }
        let theta2 = self.state[3].atan2(self.state[2]);
        let g = self.gamma1() - 2.0 * theta2;
        (g + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    }
}

impl SlowFlow {
    /// The slow flow of these parameters, after [`Params::validate`]. The roll forcing `f2`
    /// acts at Ω, off roll's resonance at Ω/2, and drops out at first order.
    pub fn new(params: &Params) -> Result<Self, ModelError> {
        params.validate()?;
        let p = params;
        let (w, w2) = (p.omega * p.omega, p.omega2 * p.omega2);
        Ok(Self {
            params: *p,
            d1: w - p.omega1 * p.omega1,
            d2: w / 4.0 - w2,
            k1: (w + 2.0 * w2) / 8.0,
            k2: (w - w2) / 2.0,
        })
    }

    /// Its parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// `(dX/dt, dY/dt)` at `(X, Y)`.
    fn rates(&self, x: Complex<f64>, y: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
        let p = &self.params;
        let i = Complex::i();
        let pitch = Complex::new(self.d1, -p.c1 * p.omega) * x + p.f1 - self.k1 * y * y;
        let roll = Complex::new(self.d2, -p.c2 * p.omega / 2.0) * y - self.k2 * x * y.conj();
        (-i / (2.0 * p.omega) * pitch, -i / p.omega * roll)
    }

    /// The Jacobian of the slow flow at `z`.
    pub fn jacobian(&self, z: &SlowState) -> Matrix4<f64> {
        let p = &self.params;
        let (x, y) = split(z);
        let i = Complex::i();
        let w = p.omega;
        // Derivatives with respect to X, Y (holomorphic parts) and Ȳ (the anti-holomorphic).
        let dx_dx = -i / (2.0 * w) * Complex::new(self.d1, -p.c1 * w);
        let dx_dy = i * self.k1 / w * y;
        let dy_dx = i * self.k2 / w * y.conj();
        let dy_dy = -i / w * Complex::new(self.d2, -p.c2 * w / 2.0);
        let dy_dybar = i * self.k2 / w * x;
        let mut m = Matrix4::zeros();
        holomorphic(&mut m, 0, 0, dx_dx);
        holomorphic(&mut m, 0, 2, dx_dy);
        holomorphic(&mut m, 2, 0, dy_dx);
        holomorphic(&mut m, 2, 2, dy_dy);
        let anti = [[dy_dybar.re, dy_dybar.im], [dy_dybar.im, -dy_dybar.re]];
        for (r, row) in anti.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                m[(2 + r, 2 + c)] += v;
            }
        }
        m
    }

    /// The pitch amplitude of the roll-free response,
    /// `a1 = f1 / sqrt((Ω² − ω1²)² + (c1·Ω)²)`: exact in the model, whose no-roll plane is
    /// invariant and linear.
    pub fn roll_free_pitch(&self) -> f64 {
        let p = &self.params;
        p.f1 / self.d1.hypot(p.c1 * p.omega)
    }

    /// The saturated pitch amplitude `a1* = sqrt((Ω²/4 − ω2²)² + (c2·Ω/2)²) / k2`: the pitch
    /// amplitude of every coupled fixed point, whatever the forcing, and the threshold above
    /// which the roll-free response is unstable to roll.
    pub fn saturated_pitch(&self) -> f64 {
        let p = &self.params;
        self.d2.hypot(p.c2 * p.omega / 2.0) / self.k2
    }

    /// The roll-free fixed point.
    pub fn roll_free(&self) -> FixedPoint {
        let p = &self.params;
        let x = -Complex::new(p.f1, 0.0) / Complex::new(self.d1, -p.c1 * p.omega);
        self.fixed_point(Branch::RollFree, x, Complex::new(0.0, 0.0))
    }

    /// `(P, D)`: the coupled branches' `k1·a2² = P ± sqrt(D)`, real where `D ≥ 0`.
    fn coupled_roots(&self) -> (f64, f64) {
        let p = &self.params;
        let a1 = self.saturated_pitch();
        let w = p.omega;
        let centre = (self.d1 * self.d2 - p.c1 * p.c2 * w * w / 2.0) / self.k2;
        let b2 = a1 * a1 * (self.d1 * self.d1 + (p.c1 * w).powi(2));
        (centre, centre * centre - b2 + p.f1 * p.f1)
    }

    /// The discriminant of the coupled branches: they exist where it is `≥ 0` and meet in a
    /// fold where it is zero.
    pub fn coupled_discriminant(&self) -> f64 {
        self.coupled_roots().1
    }

    /// The coupled fixed points that exist (none, the upper one, or both), each with the
    /// roll's phase of one of the two mirror twins (`Y` and `−Y`).
    pub fn coupled(&self) -> Vec<FixedPoint> {
        let p = &self.params;
        let (centre, disc) = self.coupled_roots();
        if disc < 0.0 || p.f1 == 0.0 {
            return Vec::new();
        }
        let a1 = self.saturated_pitch();
        let w = p.omega;
        // e^{−iγ2}, from the roll equation at a fixed point.
        let e = Complex::new(self.d2, p.c2 * w / 2.0) / (self.k2 * a1);
        let b = Complex::new(self.d1, -p.c1 * w) * a1;
        let mut points = Vec::new();
        for (branch, u) in [
            (Branch::CoupledUpper, centre + disc.sqrt()),
            (Branch::CoupledLower, centre - disc.sqrt()),
        ] {
            if u <= 0.0 || (branch == Branch::CoupledLower && disc == 0.0) {
                continue;
            }
            let a2 = (u / self.k1).sqrt();
            // f1·e^{−iγ1} = u·e^{−iγ2} − (d1 − i·c1·Ω)·a1.
            let gamma1 = -(u * e - b).arg();
            let gamma2 = -e.arg();
            let theta2 = (gamma1 - gamma2) / 2.0;
            let x = Complex::from_polar(a1, gamma1);
            let y = Complex::from_polar(a2, theta2);
            points.push(self.fixed_point(branch, x, y));
        }
        points
    }

    /// Every fixed point: the roll-free one, then the coupled ones that exist.
    pub fn fixed_points(&self) -> Vec<FixedPoint> {
        let mut points = vec![self.roll_free()];
        points.extend(self.coupled());
        points
    }

    fn fixed_point(&self, branch: Branch, x: Complex<f64>, y: Complex<f64>) -> FixedPoint {
        let state = SlowState::new(x.re, x.im, y.re, y.im);
        let values = self.jacobian(&state).complex_eigenvalues();
        let mut eigenvalues = [values[0], values[1], values[2], values[3]];
        eigenvalues.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        FixedPoint {
            branch,
            state,
            a1: x.norm(),
            a2: y.norm(),
            eigenvalues,
        }
    }

    /// The second-order mean of the pitch on a coupled motion of roll amplitude `a2`:
    /// `x̄ = a2²·(Ω²/8 − ω2²/4)/ω1²`, the offset the paper's `max |x|` carries and the
    /// first-order harmonics leave out.
    pub fn pitch_mean(&self, a2: f64) -> f64 {
        let p = &self.params;
        a2 * a2 * (p.omega * p.omega / 8.0 - p.omega2 * p.omega2 / 4.0) / (p.omega1 * p.omega1)
    }

    /// The slow state of the model's state `y` at time `t`: `X = (x − i·ẋ/Ω)·e^{−iΩt}`,
    /// `Y = (φ − 2i·φ̇/Ω)·e^{−iΩt/2}`, exact inverses of the first-order motion (the model's
    /// own envelope and phases, with a ripple at the fast frequencies).
    pub fn slow_state(&self, t: f64, y: &State) -> SlowState {
        let w = self.params.omega;
        let x = Complex::new(y[X], -y[X_DOT] / w) * Complex::from_polar(1.0, -w * t);
        let r =
            Complex::new(y[PHI], -2.0 * y[PHI_DOT] / w) * Complex::from_polar(1.0, -w * t / 2.0);
        SlowState::new(x.re, x.im, r.re, r.im)
    }

    /// The model's state at time `t` on the first-order motion of slow state `z`.
    pub fn model_state(&self, t: f64, z: &SlowState) -> State {
        let w = self.params.omega;
        let (x, y) = split(z);
        let px = x * Complex::from_polar(1.0, w * t);
        let py = y * Complex::from_polar(1.0, w * t / 2.0);
        State::new(px.re, -w * px.im, py.re, -w / 2.0 * py.im)
    }
}

impl VectorField<4> for SlowFlow {
    fn eval(&self, _t: f64, z: &SlowState) -> SlowState {
        let (x, y) = split(z);
        let (dx, dy) = self.rates(x, y);
        SlowState::new(dx.re, dx.im, dy.re, dy.im)
    }
}

/// The pitch amplitude `a1 = |X|` and roll amplitude `a2 = |Y|` of a slow state.
pub fn amplitudes(z: &SlowState) -> (f64, f64) {
    let (x, y) = split(z);
    (x.norm(), y.norm())
}

fn split(z: &SlowState) -> (Complex<f64>, Complex<f64>) {
    (Complex::new(z[0], z[1]), Complex::new(z[2], z[3]))
}

/// Writes the real 2 × 2 block of a complex derivative `a` (of a holomorphic term `a·z`).
fn holomorphic(m: &mut Matrix4<f64>, row: usize, col: usize, a: Complex<f64>) {
    m[(row, col)] += a.re;
    m[(row, col + 1)] -= a.im;
    m[(row + 1, col)] += a.im;
    m[(row + 1, col + 1)] += a.re;
}

/// The values of `param` (the others as in `base`) where the roll-free response loses or
/// regains its stability to roll — where its pitch amplitude equals [`SlowFlow::saturated_pitch`]
/// — in closed form, ascending. These are the model's flips of the no-roll orbit, to first
/// order. ω2 solves a quadratic in ω2², Ω a quartic in Ω², ω1 a quadratic in ω1², f1, c1 and c2
/// are explicit; f2 does not enter (none).
pub fn roll_free_boundaries(base: &Params, param: Param) -> Vec<f64> {
    let p = base;
    let (w, s) = (p.omega * p.omega, p.omega2 * p.omega2);
    let semi2 =
        |p: &Params| p.f1 * p.f1 / ((w - p.omega1 * p.omega1).powi(2) + (p.c1 * p.omega).powi(2));
    let threshold2 = |p: &Params| {
        let k2 = (w - s) / 2.0;
        ((w / 4.0 - s).powi(2) + (p.c2 * p.omega / 2.0).powi(2)) / (k2 * k2)
    };
    let mut roots: Vec<f64> = match param {
        Param::F2 => Vec::new(),
        Param::F1 => {
            let d1 = w - p.omega1 * p.omega1;
            vec![(threshold2(p) * (d1 * d1 + (p.c1 * p.omega).powi(2))).sqrt()]
        }
        Param::C1 => {
            let d1 = w - p.omega1 * p.omega1;
            let c1w2 = p.f1 * p.f1 / threshold2(p) - d1 * d1;
            positive_sqrt(c1w2)
                .map(|v| v / p.omega)
                .into_iter()
                .collect()
        }
        Param::C2 => {
            let k2 = (w - s) / 2.0;
            let half = k2 * k2 * semi2(p) - (w / 4.0 - s).powi(2);
            positive_sqrt(half)
                .map(|v| 2.0 * v / p.omega)
                .into_iter()
                .collect()
        }
        Param::Omega1 => {
            // (ω1² − Ω²)² = f1²/a1*² − (c1·Ω)².
            let d = positive_sqrt(p.f1 * p.f1 / threshold2(p) - (p.c1 * p.omega).powi(2));
            d.map_or(Vec::new(), |d| vec![w - d, w + d])
                .into_iter()
                .filter_map(positive_sqrt)
                .collect()
        }
        Param::Omega2 => {
            // (a²/4)·(Ω² − s)² − (Ω²/4 − s)² − (c2·Ω/2)² = 0 in s = ω2².
            let a2 = semi2(p);
            let quad = [
                a2 / 4.0 * w * w - w * w / 16.0 - (p.c2 * p.omega / 2.0).powi(2),
                -a2 / 2.0 * w + w / 2.0,
                a2 / 4.0 - 1.0,
            ];
            real_roots(&quad)
                .into_iter()
                .filter_map(positive_sqrt)
                .collect()
        }
        Param::Omega => {
            // (f1²/4)·(v − s)² = ((v/4 − s)² + c2²·v/4)·((v − ω1²)² + c1²·v) in v = Ω².
            let o = p.omega1 * p.omega1;
            let lhs = scale(&[s * s, -2.0 * s, 1.0], p.f1 * p.f1 / 4.0);
            let rhs = multiply(
                &[s * s, -s / 2.0 + p.c2 * p.c2 / 4.0, 1.0 / 16.0],
                &[o * o, -2.0 * o + p.c1 * p.c1, 1.0],
            );
            let poly: Vec<f64> = (0..rhs.len())
                .map(|k| lhs.get(k).copied().unwrap_or(0.0) - rhs[k])
                .collect();
            real_roots(&poly)
                .into_iter()
                .filter_map(positive_sqrt)
                .collect()
        }
    };
    roots.retain(|v| v.is_finite() && param.domain().contains(*v));
    roots.sort_by(f64::total_cmp);
    roots
}

/// What happens to the slow flow's fixed points at a bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TheoryBifurcationKind {
    /// The roll-free branch changes stability and a coupled branch leaves it: the model's flip
    /// (period doubling) of the no-roll orbit.
    Flip,
    /// The two coupled branches meet and end: the model's fold of its period-2 orbits, a jump.
    Fold,
    /// A complex pair of eigenvalues crosses on a coupled branch: a limit cycle of the slow flow
    /// is born, the model's Neimark–Sacker point (quasi-periodic motion).
    Hopf,
}

impl std::fmt::Display for TheoryBifurcationKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TheoryBifurcationKind::Flip => "flip",
            TheoryBifurcationKind::Fold => "fold",
            TheoryBifurcationKind::Hopf => "hopf",
        })
    }
}

/// A bifurcation of the slow flow, located in a parameter.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TheoryBifurcation {
    /// Its kind.
    pub kind: TheoryBifurcationKind,
    /// The parameter's value there.
    pub value: f64,
    /// The branch it is on (the roll-free one for a flip; the upper for a fold).
    pub branch: Branch,
    /// The pitch amplitude there.
    pub a1: f64,
    /// The roll amplitude there.
    pub a2: f64,
}

/// The slow flow's fixed points at each of `values` of `param` (the others as in `base`),
/// every value valid (checked by the caller).
pub fn fixed_points_over(base: &Params, param: Param, values: &[f64]) -> Vec<Vec<FixedPoint>> {
    values
        .iter()
        .map(|&v| flow_at(base, param, v).fixed_points())
        .collect()
}

/// The bifurcations of the slow flow over `values` of `param` (ascending or descending, every
/// value valid): the flips in closed form ([`roll_free_boundaries`]) within the values' range;
/// the folds and the Hopf points bracketed between neighbouring values (where the coupled
/// branches appear or disappear, where a branch's growth rate changes sign on a complex pair)
/// and located by bisection to 10⁻¹² of the range. In the order of the parameter.
pub fn bifurcations_over(base: &Params, param: Param, values: &[f64]) -> Vec<TheoryBifurcation> {
    let (Some(&first), Some(&last)) = (values.first(), values.last()) else {
        return Vec::new();
    };
    let (lo, hi) = (first.min(last), first.max(last));
    let mut found: Vec<TheoryBifurcation> = roll_free_boundaries(base, param)
        .into_iter()
        .filter(|v| (lo..=hi).contains(v))
        .map(|v| {
            let rf = flow_at(base, param, v).roll_free();
            TheoryBifurcation {
                kind: TheoryBifurcationKind::Flip,
                value: v,
                branch: Branch::RollFree,
                a1: rf.a1,
                a2: 0.0,
            }
        })
        .collect();
    let tolerance = 1e-12 * (hi - lo).max(f64::MIN_POSITIVE);
    for pair in values.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let disc = |v: f64| flow_at(base, param, v).coupled_discriminant();
        if disc(a).signum() != disc(b).signum() {
            let v = bisect(a, b, tolerance, &disc);
            let flow = flow_at(base, param, v);
            let (centre, _) = flow.coupled_roots();
            if centre > 0.0 && flow.params.f1 > 0.0 {
                found.push(TheoryBifurcation {
                    kind: TheoryBifurcationKind::Fold,
                    value: v,
                    branch: Branch::CoupledUpper,
                    a1: flow.saturated_pitch(),
                    a2: (centre / flow.k1).sqrt(),
                });
            }
        }
        for branch in [Branch::CoupledUpper, Branch::CoupledLower] {
            let on = |v: f64| {
                flow_at(base, param, v)
                    .coupled()
                    .into_iter()
                    .find(|p| p.branch == branch)
            };
            let (Some(pa), Some(pb)) = (on(a), on(b)) else {
                continue;
            };
            if pa.growth_rate().signum() == pb.growth_rate().signum() {
                continue;
            }
            let rate = |v: f64| on(v).map_or(f64::NAN, |p| p.growth_rate());
            let v = bisect(a, b, tolerance, &rate);
            let Some(p) = on(v) else { continue };
            // A complex pair (not a real eigenvalue through zero, as at a fold or a flip).
            if p.eigenvalues[0].im.abs() > 1e-9 {
                found.push(TheoryBifurcation {
                    kind: TheoryBifurcationKind::Hopf,
                    value: v,
                    branch,
                    a1: p.a1,
                    a2: p.a2,
                });
            }
        }
    }
    found.sort_by(|x, y| x.value.total_cmp(&y.value));
    found
}

/// The slow flow with `param` at `value`: valid by the callers' checks.
fn flow_at(base: &Params, param: Param, value: f64) -> SlowFlow {
    SlowFlow::new(&base.with(param, value)).expect("a value inside a checked range")
}

/// A root of `f` between `a` and `b` (where `f` changes sign), to `tolerance`.
fn bisect(mut a: f64, mut b: f64, tolerance: f64, f: &dyn Fn(f64) -> f64) -> f64 {
    let mut fa = f(a);
    for _ in 0..200 {
        if (b - a).abs() <= tolerance {
            break;
        }
        let m = 0.5 * (a + b);
        let fm = f(m);
        if fm.signum() == fa.signum() {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

fn positive_sqrt(v: f64) -> Option<f64> {
    (v > 0.0).then(|| v.sqrt())
}

fn scale(a: &[f64], k: f64) -> Vec<f64> {
    a.iter().map(|v| v * k).collect()
}

/// The product of two polynomials, coefficients from the constant term up.
fn multiply(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// The real roots of the polynomial `Σ c[k]·v^k`: the eigenvalues of its companion matrix
/// whose imaginary part vanishes, each polished by Newton's method on the polynomial.
fn real_roots(c: &[f64]) -> Vec<f64> {
    let mut c = c.to_vec();
    while c.len() > 1 && c[c.len() - 1] == 0.0 {
        c.pop();
    }
    let n = c.len() - 1;
    if n == 0 {
        return Vec::new();
    }
    let lead = c[n];
    let mut companion = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        companion[(0, k)] = -c[n - 1 - k] / lead;
        if k + 1 < n {
            companion[(k + 1, k)] = 1.0;
        }
    }
    let value = |v: f64| c.iter().rev().fold(0.0, |acc, k| acc * v + k);
    let slope = |v: f64| {
        c.iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (k, ck)| acc * v + k as f64 * ck)
    };
    companion
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im.abs() <= 1e-7 * z.norm().max(1e-300))
        .map(|z| {
            let mut v = z.re;
            for _ in 0..4 {
                let d = slope(v);
                if d == 0.0 {
                    break;
                }
                v -= value(v) / d;
            }
            v
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::{Rk4, Stepper};
    use crate::model::{PitchRoll, OFF_PAPER};

    fn fig1a(omega2: f64) -> Params {
        Params {
            omega2,
            ..Params::default()
        }
    }

    #[test]
    fn the_jacobian_is_the_vector_fields_derivative() {
        for params in [
            fig1a(0.51),
            fig1a(0.46),
            Params {
                f1: 0.02,
                ..fig1a(0.47)
            },
        ] {
            let flow = SlowFlow::new(&params).unwrap();
            let z = SlowState::new(0.031, -0.012, 0.21, 0.07);
            let m = flow.jacobian(&z);
            for k in 0..4 {
                let mut e = SlowState::zeros();
                e[k] = 1e-6;
                let fd = (flow.eval(0.0, &(z + e)) - flow.eval(0.0, &(z - e))) / 2e-6;
                for r in 0..4 {
                    assert!(
                        (m[(r, k)] - fd[r]).abs() < 1e-9,
                        "({r}, {k}): {} vs {}",
                        m[(r, k)],
                        fd[r]
                    );
                }
            }
        }
    }

    #[test]
    fn fixed_points_are_zeros_of_the_flow_and_coupled_ones_saturate() {
        for params in [
            fig1a(0.51),
            fig1a(0.46),
            fig1a(0.53),
            Params {
                f1: 0.02,
                ..fig1a(0.47)
            },
        ] {
            let flow = SlowFlow::new(&params).unwrap();
            let coupled = flow.coupled();
            assert!(!coupled.is_empty(), "{params:?}");
            for fp in flow.fixed_points() {
                let rate = flow.eval(0.0, &fp.state).norm();
                assert!(rate < 1e-14, "{:?}: |rate| = {rate}", fp.branch);
            }
            for fp in coupled {
                assert!((fp.a1 - flow.saturated_pitch()).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn the_roll_free_branch_is_the_linear_response_and_its_roll_rate_is_the_mathieu_rate() {
        let params = fig1a(0.51);
        let flow = SlowFlow::new(&params).unwrap();
        let rf = flow.roll_free();
        let linear = crate::model::PitchRoll::new(params)
            .unwrap()
            .linear_pitch_amplitude();
        assert!((rf.a1 - linear).abs() < 1e-15);
        assert_eq!(rf.a2, 0.0);
        // The roll perturbation grows at −c2/2 + sqrt((k2·a1/Ω)² − (d2/Ω)²).
        let w = params.omega;
        let expected =
            -params.c2 / 2.0 + ((flow.k2 * rf.a1 / w).powi(2) - (flow.d2 / w).powi(2)).sqrt();
        assert!((rf.growth_rate() - expected).abs() < 1e-12);
        // Unstable exactly when a1 exceeds the saturated pitch amplitude.
        assert_eq!(rf.stable(), rf.a1 < flow.saturated_pitch());
    }

    /// The closed-form boundaries about `base` in every parameter are where the roll-free
    /// growth rate passes zero (none in f2, which the roll-free branch does not feel).
    fn assert_boundaries_change_stability(base: &Params) {
        for param in [
            Param::Omega2,
            Param::Omega,
            Param::F1,
            Param::C1,
            Param::C2,
            Param::Omega1,
        ] {
            let roots = roll_free_boundaries(base, param);
            assert!(!roots.is_empty(), "{param}");
            for v in roots {
                let at = |v: f64| {
                    SlowFlow::new(&base.with(param, v))
                        .unwrap()
                        .roll_free()
                        .growth_rate()
                };
                let h = 1e-6 * v.abs().max(1e-3);
                assert!(at(v).abs() < 1e-9, "{param} = {v}: rate {}", at(v));
                assert!(at(v - h).signum() != at(v + h).signum(), "{param} = {v}");
            }
        }
        assert!(roll_free_boundaries(base, Param::F2).is_empty());
    }

    #[test]
    fn the_boundaries_are_where_the_roll_free_branch_changes_stability() {
        let base = Params::default();
        assert_boundaries_change_stability(&base);
        // Fig 1a's unstable range, as docs/MODEL.md states it.
        let b = roll_free_boundaries(&base, Param::Omega2);
        assert_eq!(b.len(), 2);
        assert!(
            (b[0] - 0.5002).abs() < 5e-5 && (b[1] - 0.5381).abs() < 5e-5,
            "{b:?}"
        );
    }

    #[test]
    fn the_slow_flow_integrated_settles_on_its_stable_fixed_point() {
        for params in [fig1a(0.51), fig1a(0.53)] {
            let flow = SlowFlow::new(&params).unwrap();
            let stable: Vec<FixedPoint> = flow
                .fixed_points()
                .into_iter()
                .filter(FixedPoint::stable)
                .collect();
            assert_eq!(stable.len(), 1, "{params:?}");
            let mut z = SlowState::new(0.01, 0.0, 0.05, 0.02);
            let mut rk4 = Rk4::new(0.5);
            for k in 0..40_000 {
                rk4.step(&flow, k as f64 * 0.5, &mut z);
            }
            let (a1, a2) = amplitudes(&z);
            assert!(
                (a1 - stable[0].a1).abs() < 1e-9 && (a2 - stable[0].a2).abs() < 1e-9,
                "{a1} {a2} vs {:?}",
                stable[0]
            );
        }
    }

    #[test]
    fn slow_and_model_states_are_inverse() {
        let flow = SlowFlow::new(&Params::default()).unwrap();
        let z = SlowState::new(0.03, -0.01, 0.2, 0.1);
        for t in [0.0, 1.3, 2500.0] {
            let back = flow.slow_state(t, &flow.model_state(t, &z));
            assert!((back - z).norm() < 1e-13);
        }
    }

    #[test]
    fn the_bifurcations_over_fig_6s_range_are_its_flips_a_fold_and_hopf_points() {
        // Fig 6a–b's neighbourhood (ω2 = 0.51, f1 = 0.004), Ω over a widened range.
        let base = Params::default();
        let values: Vec<f64> = (0..=120)
            .map(|i| 0.85 + 0.3 * f64::from(i) / 120.0)
            .collect();
        let found = bifurcations_over(&base, Param::Omega, &values);
        let of = |kind| found.iter().filter(move |b| b.kind == kind);
        let flips: Vec<f64> = of(TheoryBifurcationKind::Flip).map(|b| b.value).collect();
        assert_eq!(flips, roll_free_boundaries(&base, Param::Omega));
        assert_eq!(of(TheoryBifurcationKind::Fold).count(), 1, "{found:?}");
        for fold in of(TheoryBifurcationKind::Fold) {
            let flow = SlowFlow::new(&base.with(Param::Omega, fold.value)).unwrap();
            assert!(flow.coupled_discriminant().abs() < 1e-12, "{fold:?}");
            // Both coupled branches on one side of it, neither on the other.
            let count = |v: f64| {
                SlowFlow::new(&base.with(Param::Omega, v))
                    .unwrap()
                    .coupled()
                    .len()
            };
            let (a, b) = (count(fold.value - 1e-6), count(fold.value + 1e-6));
            assert_eq!((a.min(b), a.max(b)), (0, 2), "{fold:?}");
        }
        // Near Ω = ω1 the coupled branch loses stability through a complex pair, twice.
        let hopfs: Vec<&TheoryBifurcation> = of(TheoryBifurcationKind::Hopf).collect();
        assert_eq!(hopfs.len(), 2, "{found:?}");
        for hopf in hopfs {
            let at = |v: f64| {
                SlowFlow::new(&base.with(Param::Omega, v))
                    .unwrap()
                    .coupled()
                    .into_iter()
                    .find(|p| p.branch == hopf.branch)
                    .unwrap()
            };
            let p = at(hopf.value);
            assert!(
                p.growth_rate().abs() < 1e-9 && p.eigenvalues[0].im.abs() > 1e-6,
                "{p:?}"
            );
            assert_ne!(
                at(hopf.value - 1e-6).stable(),
                at(hopf.value + 1e-6).stable()
            );
        }
        let points = fixed_points_over(&base, Param::Omega, &values);
        assert!(points.iter().all(|p| p[0].branch == Branch::RollFree));
        assert!(points.iter().any(|p| p.len() == 3) && points.iter().any(|p| p.len() == 2));
    }

    #[test]
    fn polynomial_roots_are_found_and_polished() {
        // (v − 1)(v − 2)(v + 3)(v² + 1)
        let p = multiply(
            &multiply(&[-1.0, 1.0], &[-2.0, 1.0]),
            &multiply(&[3.0, 1.0], &[1.0, 0.0, 1.0]),
        );
        let mut r = real_roots(&p);
        r.sort_by(f64::total_cmp);
        assert_eq!(r.len(), 3);
        for (got, want) in r.iter().zip([-3.0, 1.0, 2.0]) {
            assert!((got - want).abs() < 1e-13);
        }
    }

    /// Slow states of a few sizes and phases, pitch and roll both present.
    const SLOW_STATES: [[f64; 4]; 3] = [
        [0.031, -0.012, 0.21, 0.07],
        [-0.004, 0.05, -0.03, 0.11],
        [0.02, 0.0, 0.0, -0.3],
    ];

    #[test]
    fn the_jacobian_is_the_vector_fields_derivative_off_the_papers_values() {
        let flow = SlowFlow::new(&OFF_PAPER).unwrap();
        for z in SLOW_STATES {
            let z = SlowState::from(z);
            let m = flow.jacobian(&z);
            for k in 0..4 {
                let e = SlowState::ith(k, 1e-6);
                let fd = (flow.eval(0.0, &(z + e)) - flow.eval(0.0, &(z - e))) / 2e-6;
                for r in 0..4 {
                    assert!(
                        (m[(r, k)] - fd[r]).abs() < 1e-9,
                        "at {z:?} ({r}, {k}): {} vs {}",
                        m[(r, k)],
                        fd[r]
                    );
                }
            }
        }
    }

    /// The slow state's rates from the model itself: on the model's state `y` at time `t`,
    /// `dX/dt = −(i/Ω)·(ẍ + Ω²x)·e^{−iΩt}` and `dY/dt = −(2i/Ω)·(φ̈ + Ω²φ/4)·e^{−iΩt/2}`
    /// exactly (differentiating [`SlowFlow::slow_state`]), averaged over a roll period
    /// `4π/Ω` of the first-order motion of `z` ([`SlowFlow::model_state`]) by the
    /// trapezoidal rule, exact for the motion's harmonics.
    fn averaged_model_rates(flow: &SlowFlow, z: &SlowState) -> SlowState {
        let p = flow.params();
        let model = PitchRoll::new(*p).unwrap();
        let w = p.omega;
        let n = 256;
        let mut sum = SlowState::zeros();
        for j in 0..n {
            let t = 4.0 * std::f64::consts::PI / w * j as f64 / n as f64;
            let y = flow.model_state(t, z);
            let d = model.derivative(t, &y);
            let pitch = Complex::new(0.0, -1.0 / w)
                * (d[X_DOT] + w * w * y[X])
                * Complex::from_polar(1.0, -w * t);
            let roll = Complex::new(0.0, -2.0 / w)
                * (d[PHI_DOT] + w * w / 4.0 * y[PHI])
                * Complex::from_polar(1.0, -w * t / 2.0);
            sum += SlowState::new(pitch.re, pitch.im, roll.re, roll.im);
        }
        sum / n as f64
    }

    #[test]
    fn the_slow_flow_is_the_models_rate_averaged_over_its_first_order_motion() {
        // Off the paper's values and at one of its panels: the averaged rates at rest are
        // the forcing's (f2, at Ω, off roll's resonance, drops out); their derivative there is
        // the slow flow's linear part (detunings, dampings); their second difference at zero
        // damping its quadratic part (the couplings k1, k2) — each to the size of the next
        // order, the cubic terms the slow flow leaves out.
        for params in [OFF_PAPER, fig1a(0.47)] {
            let flow = SlowFlow::new(&params).unwrap();
            let rest = SlowState::zeros();
            let forcing = averaged_model_rates(&flow, &rest);
            assert!(
                (forcing - flow.eval(0.0, &rest)).amax() < 1e-15,
                "{params:?}: {forcing:?} against {:?}",
                flow.eval(0.0, &rest)
            );
            let h = 1e-4;
            let linear = flow.jacobian(&rest);
            for k in 0..4 {
                let e = SlowState::ith(k, h);
                let column = (averaged_model_rates(&flow, &e) - averaged_model_rates(&flow, &-e))
                    / (2.0 * h);
                assert!(
                    (column - linear.column(k)).amax() < 1e-8,
                    "{params:?}, column {k}: {column:?} against {:?}",
                    linear.column(k)
                );
            }
            let undamped = SlowFlow::new(&Params {
                c1: 0.0,
                c2: 0.0,
                ..params
            })
            .unwrap();
            for z in SLOW_STATES {
                let z = SlowState::from(z);
                let second = |rates: &dyn Fn(&SlowState) -> SlowState| {
                    (rates(&(z * h)) + rates(&(-z * h)) - 2.0 * rates(&rest)) / (2.0 * h * h)
                };
                let model = second(&|v| averaged_model_rates(&undamped, v));
                let theory = second(&|v| undamped.eval(0.0, v));
                assert!(
                    (model - theory).amax() < 1e-6,
                    "{params:?} at {z:?}: {model:?} against {theory:?}"
                );
            }
        }
    }

    #[test]
    fn the_pitch_mean_is_the_mean_the_roll_drives_in_the_pitch_equation() {
        // Averaged over a roll cycle φ = a2·cos(Ωt/2) with x ≡ 0, the pitch equation's
        // mean is ω1²·x̄ = ⟨φ̇² − ω2²·(1 − cos φ)⟩, to order a2⁴.
        let flow = SlowFlow::new(&OFF_PAPER).unwrap();
        let p = OFF_PAPER;
        let model = PitchRoll::new(p).unwrap();
        for a2 in [1e-2, 3e-3] {
            let z = SlowState::new(0.0, 0.0, a2, 0.0);
            let n = 256;
            let mut sum = 0.0;
            for j in 0..n {
                let t = 4.0 * std::f64::consts::PI / p.omega * j as f64 / n as f64;
                let y = flow.model_state(t, &z);
                // ẍ less its forcing and linear terms: the roll's drive.
                let free = State::new(0.0, 0.0, y[PHI], y[PHI_DOT]);
                let drive = model.derivative(t, &free)[X_DOT] - p.f1 * (p.omega * t).cos();
                sum += drive / (p.omega1 * p.omega1);
            }
            let mean = sum / n as f64;
            assert!(
                (mean - flow.pitch_mean(a2)).abs() < 1e-4 * flow.pitch_mean(a2).abs(),
                "a2 = {a2}: {mean} against {}",
                flow.pitch_mean(a2)
            );
        }
    }

    #[test]
    fn fixed_points_and_boundaries_off_the_papers_values() {
        let flow = SlowFlow::new(&OFF_PAPER).unwrap();
        let coupled = flow.coupled();
        assert!(!coupled.is_empty());
        for fp in flow.fixed_points() {
            let rate = flow.eval(0.0, &fp.state).norm();
            assert!(rate < 1e-14, "{:?}: |rate| = {rate}", fp.branch);
            let (a1, a2) = amplitudes(&fp.state);
            assert_eq!((fp.a1, fp.a2), (a1, a2));
        }
        for fp in &coupled {
            assert!((fp.a1 - flow.saturated_pitch()).abs() < 1e-14);
        }
        let rf = flow.roll_free();
        let linear = PitchRoll::new(OFF_PAPER).unwrap().linear_pitch_amplitude();
        assert!((rf.a1 - linear).abs() < 1e-15 && (rf.a1 - flow.roll_free_pitch()).abs() < 1e-15);
        assert_eq!(rf.stable(), rf.a1 < flow.saturated_pitch());
        // The closed-form boundaries in every parameter: where the roll-free growth rate
        // passes zero.
        assert_boundaries_change_stability(&OFF_PAPER);
    }
}
