//! The batched RK4 step: `L` trajectories of the pitch–roll model advanced in lockstep, in
//! structure-of-arrays lanes, with a vectorised `sin`/`cos`.
//!
//! The arithmetic is written once, on the vectors of a [`pulp::Simd`] instruction set: AVX2
//! with FMA (four lanes per register) when the processor has it, chosen at run time by
//! [`pulp::Arch`], one lane at a time ([`pulp::Scalar`]) otherwise. The lanes' arrays are
//! `[f64; L]`; each step loads them two registers at a time and runs the whole RK4 step on
//! those, stage by stage, so that a step's intermediate values stay in registers and the two
//! registers' chains of dependent operations interleave. Every instruction
//! set executes the same IEEE operations in the same order, with fused multiply-adds (a
//! correctly rounded `f64::mul_add` where the processor has no FMA), so a trajectory's
//! numbers do not depend on the instruction set, on the lane it runs in, or on its
//! neighbours.
//!
//! The model arithmetic is that of [`crate::model::PitchRoll::derivative`] and
//! [`crate::integrator::Rk4`], with fused multiply-adds, and `sin φ`, `cos φ` and the forcing
//! `cos(Ω t)` come from [`sin_cos`] and [`shifted`] instead of the C library: each differs from
//! the plain path by an ulp or two (the tests measure what that does to a trajectory).

use pulp::Simd;

/// One register of lanes of the instruction set `S`.
type V<S> = <S as Simd>::f64s;

/// Register `j` of the lane array `a`.
#[inline(always)]
pub(crate) fn load<S: Simd, const L: usize>(a: &[f64; L], j: usize) -> V<S> {
    S::as_simd_f64s(a).0[j]
}

/// Writes register `j` of the lane array `a`.
#[inline(always)]
pub(crate) fn store<S: Simd, const L: usize>(a: &mut [f64; L], j: usize, v: V<S>) {
    S::as_mut_simd_f64s(a).0[j] = v;
}

/// `v` on every lane of a register.
#[inline(always)]
fn splat<S: Simd>(s: S, v: f64) -> V<S> {
    s.splat_f64s(v)
}

/// `c[0]·z + c[1]` with a fused multiply-add.
#[inline(always)]
fn linear<S: Simd>(s: S, c: [f64; 2], z: V<S>) -> V<S> {
    s.mul_add_f64s(splat(s, c[0]), z, splat(s, c[1]))
}

/// The polynomials of 3, 4 and 6 coefficients `c` (highest degree first) at `z`, by Estrin's
/// scheme with fused multiply-adds (`z2` being `z²`): pairs of terms evaluated side by side,
/// half the latency of Horner's rule, which the step's chain of stages waits on.
#[inline(always)]
fn polynomial3<S: Simd>(s: S, c: [f64; 3], z: V<S>, z2: V<S>) -> V<S> {
    s.mul_add_f64s(splat(s, c[0]), z2, linear(s, [c[1], c[2]], z))
}

/// See [`polynomial3`].
#[inline(always)]
fn polynomial4<S: Simd>(s: S, c: [f64; 4], z: V<S>, z2: V<S>) -> V<S> {
    s.mul_add_f64s(linear(s, [c[0], c[1]], z), z2, linear(s, [c[2], c[3]], z))
}

/// See [`polynomial3`].
#[inline(always)]
fn polynomial6<S: Simd>(s: S, c: [f64; 6], z: V<S>, z2: V<S>) -> V<S> {
    s.mul_add_f64s(
        linear(s, [c[0], c[1]], z),
        s.mul_f64s(z2, z2),
        s.mul_add_f64s(linear(s, [c[2], c[3]], z), z2, linear(s, [c[4], c[5]], z)),
    )
}

/// Whether bit `b` of each lane's `q` is set.
#[inline(always)]
fn bit_set<S: Simd>(s: S, q: S::u64s, b: u64) -> S::m64s {
    let b = s.splat_u64s(b);
    s.equal_u64s(s.and_u64s(q, b), b)
}

/// `v` with its sign flipped on the lanes of `mask`.
#[inline(always)]
fn negated_where<S: Simd>(s: S, mask: S::m64s, v: V<S>) -> V<S> {
    s.xor_f64s(v, s.select_f64s(mask, splat(s, -0.0), splat(s, 0.0)))
}

/// `sin(a + b)`, `cos(a + b)` from the sines and cosines of `a` and `b`: the angle-addition
/// formulas, with fused multiply-adds.
#[inline(always)]
pub(crate) fn rotated<S: Simd>(
    s: S,
    (sin_a, cos_a): (V<S>, V<S>),
    (sin_b, cos_b): (V<S>, V<S>),
) -> (V<S>, V<S>) {
    (
        s.mul_add_f64s(sin_a, cos_b, s.mul_f64s(cos_a, sin_b)),
        s.mul_add_f64s(cos_a, cos_b, s.neg_f64s(s.mul_f64s(sin_a, sin_b))),
    )
}

/// The registers an array of `L` lanes takes with the instruction set `S`.
#[inline(always)]
pub(crate) fn registers<S: Simd, const L: usize>() -> usize {
    assert_eq!(L % S::F64_LANES, 0, "{L} lanes are not whole registers");
    L / S::F64_LANES
}

/// A `sin`/`cos` pair on each lane: Cody–Waite reduction by π/2 into [−π/4, π/4], then the
/// minimax polynomials of Cephes' `sin.c` (degree 13 for sine, 14 for cosine), then the
/// quadrant's swap and signs, all branch-free. Accurate to about one ulp for |x| < 2⁵⁰·π/2;
/// non-finite input gives NaN.
// The constants keep the digits fdlibm and Cephes publish them with (the same doubles).
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn sin_cos_vector<S: Simd>(s: S, x: V<S>) -> (V<S>, V<S>) {
    // 1.5·2⁵²: adding it rounds to an integer held in the low bits of the mantissa.
    const ROUNDER: f64 = 6755399441055744.0;
    const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
    // π/2 in three parts, the first two of 33 significant bits (fdlibm's pio2_1, pio2_2,
    // pio2_2t), so that k·part is exact for |k| < 2²⁰ and the reduction loses nothing.
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
    const PIO2_3: f64 = 2.022_266_248_795_950_631_54e-21;
    const S: [f64; 6] = [
        1.589_623_015_765_465_680_60e-10,
        -2.505_074_776_285_780_728_66e-8,
        2.755_731_362_138_572_452_13e-6,
        -1.984_126_982_958_953_859_96e-4,
        8.333_333_333_322_118_588_78e-3,
        -1.666_666_666_666_663_072_95e-1,
    ];
    const C: [f64; 6] = [
        -1.135_853_652_138_768_173_00e-11,
        2.087_570_084_197_473_167_78e-9,
        -2.755_731_417_929_673_881_12e-7,
        2.480_158_728_885_170_453_48e-5,
        -1.388_888_888_887_305_641_16e-3,
        4.166_666_666_666_659_292_18e-2,
    ];
    let shifted = s.mul_add_f64s(x, splat(s, TWO_OVER_PI), splat(s, ROUNDER));
    let k = s.sub_f64s(shifted, splat(s, ROUNDER));
    let quadrant = s.transmute_u64s_f64s(shifted);
    let r = s.negate_mul_add_f64s(
        k,
        splat(s, PIO2_3),
        s.negate_mul_add_f64s(
            k,
            splat(s, PIO2_2),
            s.negate_mul_add_f64s(k, splat(s, PIO2_1), x),
        ),
    );
    let z = s.mul_f64s(r, r);
    let z2 = s.mul_f64s(z, z);
    let (ps, pc) = (polynomial6(s, S, z, z2), polynomial6(s, C, z, z2));
    let sin_r = s.mul_add_f64s(s.mul_f64s(r, z), ps, r);
    let cos_r = s.mul_add_f64s(z2, pc, s.mul_add_f64s(splat(s, -0.5), z, splat(s, 1.0)));
    // Odd quadrants swap sine and cosine; quadrants 2, 3 negate the sine, 1, 2 the cosine.
    let odd = bit_set(s, quadrant, 1);
    let sin = s.select_f64s(odd, cos_r, sin_r);
    let cos = s.select_f64s(odd, sin_r, cos_r);
    let next_quadrant = s.add_u64s(quadrant, s.splat_u64s(1));
    (
        negated_where(s, bit_set(s, quadrant, 2), sin),
        negated_where(s, bit_set(s, next_quadrant, 2), cos),
    )
}

/// [`sin_cos_vector`] on every lane of `x`.
#[inline(always)]
pub(crate) fn sin_cos<S: Simd, const L: usize>(s: S, x: &[f64; L]) -> ([f64; L], [f64; L]) {
    let mut sin = [0.0; L];
    let mut cos = [0.0; L];
    for j in 0..registers::<S, L>() {
        let (sv, cv) = sin_cos_vector(s, load::<S, L>(x, j));
        store::<S, L>(&mut sin, j, sv);
        store::<S, L>(&mut cos, j, cv);
    }
    (sin, cos)
}

/// The parameters of each lane's system, as the derivative uses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LaneParams<const L: usize> {
    pub omega1_sq: [f64; L],
    pub omega2_sq: [f64; L],
    pub c1: [f64; L],
    pub c2: [f64; L],
    pub f1: [f64; L],
    pub f2: [f64; L],
    pub omega: [f64; L],
}

impl<const L: usize> Default for LaneParams<L> {
    /// Every lane with the default parameters (idle lanes keep them: finite, harmless).
    fn default() -> Self {
        let mut p = Self {
            omega1_sq: [0.0; L],
            omega2_sq: [0.0; L],
            c1: [0.0; L],
            c2: [0.0; L],
            f1: [0.0; L],
            f2: [0.0; L],
            omega: [0.0; L],
        };
        for lane in 0..L {
            p.set(lane, &crate::model::Params::default());
        }
        p
    }
}

impl LaneParams<1> {
    /// One lane with a system's parameters.
    pub fn single(p: &crate::model::Params) -> Self {
        let mut params = Self::default();
        params.set(0, p);
        params
    }
}

impl<const L: usize> LaneParams<L> {
    /// Puts a system's parameters into `lane`.
    pub fn set(&mut self, lane: usize, p: &crate::model::Params) {
        // The scalar derivative computes `ω1 · ω1` and `ω2 · ω2` the same way.
        self.omega1_sq[lane] = p.omega1 * p.omega1;
        self.omega2_sq[lane] = p.omega2 * p.omega2;
        self.c1[lane] = p.c1;
        self.c2[lane] = p.c2;
        self.f1[lane] = p.f1;
        self.f2[lane] = p.f2;
        self.omega[lane] = p.omega;
    }
}

/// Lane states: `y[component][lane]`, components in the order of [`crate::model::State`].
pub(crate) type LaneStates<const L: usize> = [[f64; L]; 4];

/// One register of [`LaneParams`].
#[derive(Clone, Copy)]
struct ParamsVector<S: Simd> {
    omega1_sq: V<S>,
    omega2_sq: V<S>,
    c1: V<S>,
    c2: V<S>,
    f1: V<S>,
    f2: V<S>,
}

/// One register of states, or of derivatives.
type StateVector<S> = [V<S>; 4];

/// `ẏ` on a register of lanes, given the forcing `cos(Ω t)` and `sin φ`, `cos φ` of each: the
/// model's right-hand side, operation for operation as
/// [`crate::model::PitchRoll::derivative`].
#[inline(always)]
fn derivative<S: Simd>(
    s: S,
    p: &ParamsVector<S>,
    forcing: V<S>,
    y: &StateVector<S>,
    (sin_phi, cos_phi): (V<S>, V<S>),
) -> StateVector<S> {
    let [x, xd, _, phid] = *y;
    let one = s.splat_f64s(1.0);
    let r = s.add_f64s(one, x);
    // The same sums as the scalar derivative, with fused multiply-adds.
    let xdd = s.mul_add_f64s(
        p.f1,
        forcing,
        s.negate_mul_add_f64s(
            p.c1,
            xd,
            s.negate_mul_add_f64s(
                p.omega1_sq,
                x,
                s.mul_add_f64s(
                    s.mul_f64s(r, phid),
                    phid,
                    s.mul_f64s(p.omega2_sq, s.sub_f64s(cos_phi, one)),
                ),
            ),
        ),
    );
    // 1/r² does not wait for sin φ: the division overlaps the rest.
    let inv_r2 = s.div_f64s(one, s.mul_f64s(r, r));
    let phidd = s.mul_f64s(
        s.mul_add_f64s(
            p.f2,
            forcing,
            s.negate_mul_add_f64s(
                p.c2,
                phid,
                s.mul_add_f64s(
                    s.mul_f64s(s.mul_f64s(splat(s, -2.0), r), xd),
                    phid,
                    s.neg_f64s(s.mul_f64s(s.mul_f64s(p.omega2_sq, r), sin_phi)),
                ),
            ),
        ),
        inv_r2,
    );
    [xd, xdd, phid, phidd]
}

/// `J·v` on a register of lanes: the variational (tangent) equations at the state `y` with
/// the forcing `cos(Ω t)` and `sin φ`, `cos φ` of the state, the Jacobian as
/// [`crate::model::PitchRoll::derivative_and_jacobian`] has it.
#[inline(always)]
fn tangent_derivative<S: Simd>(
    s: S,
    p: &ParamsVector<S>,
    forcing: V<S>,
    y: &StateVector<S>,
    (sin_phi, cos_phi): (V<S>, V<S>),
    v: &StateVector<S>,
) -> StateVector<S> {
    let two = splat(s, 2.0);
    let [x, xd, _, phid] = *y;
    let r = s.add_f64s(splat(s, 1.0), x);
    let inv_r = s.div_f64s(splat(s, 1.0), r);
    let inv_r2 = s.mul_f64s(inv_r, inv_r);
    let w2 = p.omega2_sq;
    // ∂φ̈/∂x of φ̈ = f2·F/r² − c2·φ̇/r² − 2·ẋ·φ̇/r − ω2²·sin φ/r.
    let dphidd_dx = s.add_f64s(
        s.mul_f64s(
            s.mul_f64s(
                s.add_f64s(
                    s.mul_f64s(s.mul_f64s(splat(s, -2.0), p.f2), forcing),
                    s.mul_f64s(s.mul_f64s(two, p.c2), phid),
                ),
                inv_r2,
            ),
            inv_r,
        ),
        s.mul_f64s(
            s.add_f64s(
                s.mul_f64s(s.mul_f64s(two, xd), phid),
                s.mul_f64s(w2, sin_phi),
            ),
            inv_r2,
        ),
    );
    let [v0, v1, v2, v3] = *v;
    let xdd = s.add_f64s(
        s.sub_f64s(
            s.sub_f64s(
                s.mul_f64s(s.sub_f64s(s.mul_f64s(phid, phid), p.omega1_sq), v0),
                s.mul_f64s(p.c1, v1),
            ),
            s.mul_f64s(s.mul_f64s(w2, sin_phi), v2),
        ),
        s.mul_f64s(s.mul_f64s(s.mul_f64s(two, r), phid), v3),
    );
    let phidd = s.add_f64s(
        s.sub_f64s(
            s.sub_f64s(
                s.mul_f64s(dphidd_dx, v0),
                s.mul_f64s(s.mul_f64s(s.mul_f64s(two, phid), inv_r), v1),
            ),
            s.mul_f64s(s.mul_f64s(s.mul_f64s(w2, cos_phi), inv_r), v2),
        ),
        s.mul_f64s(
            s.sub_f64s(
                s.mul_f64s(s.neg_f64s(p.c2), inv_r2),
                s.mul_f64s(s.mul_f64s(two, xd), inv_r),
            ),
            v3,
        ),
    );
    [v1, xdd, v3, phidd]
}

/// `y + k·h` on a register of lanes.
#[inline(always)]
fn displaced<S: Simd>(s: S, y: &StateVector<S>, k: &StateVector<S>, h: V<S>) -> StateVector<S> {
    [
        s.mul_add_f64s(k[0], h, y[0]),
        s.mul_add_f64s(k[1], h, y[1]),
        s.mul_add_f64s(k[2], h, y[2]),
        s.mul_add_f64s(k[3], h, y[3]),
    ]
}

/// The largest angle step [`shifted`] takes; beyond it a stage computes `sin`/`cos` afresh.
const SMALL_ANGLE: f64 = 0.02;

/// `sin(a + δ)`, `cos(a + δ)` from `sin a`, `cos a` and a small `δ` (|δ| ≤ [`SMALL_ANGLE`]):
/// the angle-addition formulas with Taylor polynomials of `sin δ` (degree 7) and `cos δ`
/// (degree 6), whose truncation errors there are below 10⁻¹⁸ (δ⁹/9! and δ⁸/8!) — a third of
/// the work of [`sin_cos`]. (A stage's angle step is `h/2·φ̇` or `h·φ̇`: 0.005 at φ̇ = 1 rad/s
/// with the paper's step.)
#[inline(always)]
fn shifted<S: Simd>(s: S, trig: (V<S>, V<S>), d: V<S>) -> (V<S>, V<S>) {
    let z = s.mul_f64s(d, d);
    let z2 = s.mul_f64s(z, z);
    let sin_d = s.mul_add_f64s(
        s.mul_f64s(d, z),
        polynomial3(s, [-1.0 / 5040.0, 1.0 / 120.0, -1.0 / 6.0], z, z2),
        d,
    );
    let cos_d = polynomial4(s, [-1.0 / 720.0, 1.0 / 24.0, -0.5, 1.0], z, z2);
    rotated(s, trig, (sin_d, cos_d))
}

/// `sin`, `cos` of `a + δ` on a register of lanes: by [`shifted`] on the lanes whose `δ` is
/// small, afresh on the others (a lane's choice depends on its own `δ` alone, so that its
/// numbers do not depend on its neighbours).
#[inline(always)]
fn sin_cos_near<S: Simd>(s: S, a: V<S>, trig: (V<S>, V<S>), delta: V<S>) -> (V<S>, V<S>) {
    let near = shifted(s, trig, delta);
    let large = s.greater_than_f64s(s.abs_f64s(delta), s.splat_f64s(SMALL_ANGLE));
    if s.first_true_m64s(large) == S::F64_LANES {
        return near;
    }
    let fresh = sin_cos_vector(s, s.add_f64s(a, delta));
    (
        s.select_f64s(large, fresh.0, near.0),
        s.select_f64s(large, fresh.1, near.1),
    )
}

/// `sin` and `cos` of the forcing phase `Ω t` on every lane.
#[inline(always)]
pub(crate) fn forcing_phase<S: Simd, const L: usize>(
    s: S,
    p: &LaneParams<L>,
    t: &[f64; L],
) -> ([f64; L], [f64; L]) {
    let mut phase = [0.0; L];
    for i in 0..L {
        phase[i] = p.omega[i] * t[i];
    }
    sin_cos(s, &phase)
}

/// `sin` and `cos` of the forcing's advance over half a step and over a whole step, `Ω·h/2`
/// and `Ω·h`, on every lane: constant while the step is (the engine keeps them per run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Turns<const L: usize> {
    pub half: ([f64; L], [f64; L]),
    pub full: ([f64; L], [f64; L]),
}

impl<const L: usize> Turns<L> {
    /// The turns of steps `h`.
    #[inline(always)]
    pub fn of<S: Simd>(s: S, p: &LaneParams<L>, h: &[f64; L]) -> Self {
        let mut half = [0.0; L];
        let mut full = [0.0; L];
        for i in 0..L {
            half[i] = p.omega[i] * (0.5 * h[i]);
            full[i] = p.omega[i] * h[i];
        }
        Self {
            half: sin_cos(s, &half),
            full: sin_cos(s, &full),
        }
    }

    /// Lane `i`'s turns, taken from `other`'s lane `j`.
    pub fn set_lane<const M: usize>(&mut self, i: usize, other: &Turns<M>, j: usize) {
        self.half.0[i] = other.half.0[j];
        self.half.1[i] = other.half.1[j];
        self.full.0[i] = other.full.0[j];
        self.full.1[i] = other.full.1[j];
    }
}

/// One classical RK4 step on every lane by steps `h` whose [`Turns`] are `turns`, from states
/// whose forcing phase `Ω t` has the sines and cosines `(sin_f, cos_f)`, in the order of
/// operations of [`crate::integrator::Rk4`].
///
/// The forcing at the stage times `t + h/2` and `t + h` comes from that at `t` by the
/// angle-addition formulas with the turns, and `sin φ`, `cos φ` at the stage states from those
/// at the step's start by [`shifted`]: the step's only full `sin`/`cos` evaluation is of `φ`
/// at its start.
///
/// With `tangent`, the tangent vector `v` is advanced by the same step of the variational
/// equations `v̇ = J(t, y)·v`, along the stage states of `y`.
#[inline(always)]
pub(crate) fn rk4<S: Simd, const L: usize>(
    s: S,
    p: &LaneParams<L>,
    y: &mut LaneStates<L>,
    (sin_f, cos_f): (&[f64; L], &[f64; L]),
    h: &[f64; L],
    turns: &Turns<L>,
    mut tangent: Option<&mut LaneStates<L>>,
) {
    // The registers in groups of `G`, stage by stage over a group, so that the processor has
    // the registers' independent chains of operations to interleave. (A group past the last
    // register repeats it, without storing.)
    const G: usize = INTERLEAVED;
    let registers = registers::<S, L>();
    for first in (0..registers).step_by(G) {
        let mut starts = [Start::load(s, p, y, (sin_f, cos_f), h, turns, first); G];
        let mut v = [starts[0].y; G];
        for g in 0..G {
            let j = (first + g).min(registers - 1);
            if g > 0 {
                starts[g] = Start::load(s, p, y, (sin_f, cos_f), h, turns, j);
            }
            if let Some(v_lanes) = tangent.as_deref() {
                v[g] = load_state::<S, L>(v_lanes, j);
            }
        }
        let mut k = [[starts[0].y; 4]; G];
        let mut kv = k;
        for g in 0..G {
            let start = &starts[g];
            k[g][0] = derivative(s, &start.params, start.forcing[0], &start.y, start.trig);
            if tangent.is_some() {
                kv[g][0] = tangent_derivative(
                    s,
                    &start.params,
                    start.forcing[0],
                    &start.y,
                    start.trig,
                    &v[g],
                );
            }
        }
        // Written out stage by stage: the measured loop is faster so.
        next_stage(s, &starts, &mut k, &mut kv, &v, 1, tangent.is_some());
        next_stage(s, &starts, &mut k, &mut kv, &v, 2, tangent.is_some());
        next_stage(s, &starts, &mut k, &mut kv, &v, 3, tangent.is_some());
        for g in 0..G {
            if first + g >= registers {
                break;
            }
            let (j, sixth) = (first + g, starts[g].sixth);
            let [k1, k2, k3, k4] = &k[g];
            store_state::<S, L>(y, j, &combine(s, &starts[g].y, [k1, k2, k3, k4], sixth));
            if let Some(v_lanes) = tangent.as_deref_mut() {
                let [k1, k2, k3, k4] = &kv[g];
                store_state::<S, L>(v_lanes, j, &combine(s, &v[g], [k1, k2, k3, k4], sixth));
            }
        }
    }
}

/// The derivatives of RK4 stage `stage` (1, 2 or 3) of a group of registers, from those of
/// the stage before; with `tangent`, those of the tangent vectors too.
#[inline(always)]
fn next_stage<S: Simd, const G: usize>(
    s: S,
    starts: &[Start<S>; G],
    k: &mut [[StateVector<S>; 4]; G],
    kv: &mut [[StateVector<S>; 4]; G],
    v: &[StateVector<S>; G],
    stage: usize,
    tangent: bool,
) {
    for g in 0..G {
        let start = &starts[g];
        let (step, forcing) = (start.steps[stage], start.forcing[stage]);
        if tangent {
            (k[g][stage], kv[g][stage]) = start.stage_with_tangent(
                s,
                &k[g][stage - 1],
                step,
                forcing,
                &v[g],
                &kv[g][stage - 1],
            );
        } else {
            k[g][stage] = start.stage(s, &k[g][stage - 1], step, forcing);
        }
    }
}

/// Registers stepped together (see [`rk4`]): two, measured faster than one (whose stages
/// wait on each other) and than four (whose values no longer fit the registers).
const INTERLEAVED: usize = 2;

/// Register `j` of lane states.
#[inline(always)]
fn load_state<S: Simd, const L: usize>(y: &LaneStates<L>, j: usize) -> StateVector<S> {
    [
        load::<S, L>(&y[0], j),
        load::<S, L>(&y[1], j),
        load::<S, L>(&y[2], j),
        load::<S, L>(&y[3], j),
    ]
}

/// Writes register `j` of lane states.
#[inline(always)]
fn store_state<S: Simd, const L: usize>(y: &mut LaneStates<L>, j: usize, v: &StateVector<S>) {
    for c in 0..4 {
        store::<S, L>(&mut y[c], j, v[c]);
    }
}

/// A register of lanes at the start of an RK4 step: parameters, state, `sin φ` and `cos φ`,
/// and the stages' steps and forcings.
#[derive(Clone, Copy)]
struct Start<S: Simd> {
    params: ParamsVector<S>,
    y: StateVector<S>,
    trig: (V<S>, V<S>),
    /// The step from the start to each stage's state (the first unused), and the forcing
    /// `cos(Ω t)` at each stage's time.
    steps: [V<S>; 4],
    forcing: [V<S>; 4],
    /// `h/6`.
    sixth: V<S>,
}

impl<S: Simd> Start<S> {
    /// Register `j` of the lanes, at the start of a step `h` whose forcing phase has the
    /// sines and cosines `(sin_f, cos_f)`.
    #[inline(always)]
    fn load<const L: usize>(
        s: S,
        p: &LaneParams<L>,
        y: &LaneStates<L>,
        (sin_f, cos_f): (&[f64; L], &[f64; L]),
        h: &[f64; L],
        turns: &Turns<L>,
        j: usize,
    ) -> Self {
        let params = ParamsVector::<S> {
            omega1_sq: load::<S, L>(&p.omega1_sq, j),
            omega2_sq: load::<S, L>(&p.omega2_sq, j),
            c1: load::<S, L>(&p.c1, j),
            c2: load::<S, L>(&p.c2, j),
            f1: load::<S, L>(&p.f1, j),
            f2: load::<S, L>(&p.f2, j),
        };
        let forcing = (load::<S, L>(sin_f, j), load::<S, L>(cos_f, j));
        let h = load::<S, L>(h, j);
        let half_turn = (
            load::<S, L>(&turns.half.0, j),
            load::<S, L>(&turns.half.1, j),
        );
        let full_turn = (
            load::<S, L>(&turns.full.0, j),
            load::<S, L>(&turns.full.1, j),
        );
        let half = s.mul_f64s(splat(s, 0.5), h);
        // Only the cosines are used (the sines' operations are dropped by the compiler).
        let (_, forcing_half) = rotated(s, forcing, half_turn);
        let (_, forcing_full) = rotated(s, forcing, full_turn);
        let y = load_state::<S, L>(y, j);
        Self {
            params,
            y,
            trig: sin_cos_vector(s, y[2]),
            steps: [splat(s, 0.0), half, half, h],
            forcing: [forcing.1, forcing_half, forcing_half, forcing_full],
            sixth: s.div_f64s(h, splat(s, 6.0)),
        }
    }

    /// The stage state `y + k·step`, with its `sin φ` and `cos φ`.
    #[inline(always)]
    fn stage_state(&self, s: S, k: &StateVector<S>, step: V<S>) -> (StateVector<S>, (V<S>, V<S>)) {
        let at = displaced(s, &self.y, k, step);
        let trig = sin_cos_near(s, self.y[2], self.trig, s.mul_f64s(k[2], step));
        (at, trig)
    }

    /// The derivative at the stage state `y + k·step`, with the forcing `forcing` there.
    #[inline(always)]
    fn stage(&self, s: S, k: &StateVector<S>, step: V<S>, forcing: V<S>) -> StateVector<S> {
        let (at, trig) = self.stage_state(s, k, step);
        derivative(s, &self.params, forcing, &at, trig)
    }

    /// [`Start::stage`], and `J·(v + kv·step)` at the stage state.
    #[inline(always)]
    fn stage_with_tangent(
        &self,
        s: S,
        k: &StateVector<S>,
        step: V<S>,
        forcing: V<S>,
        v: &StateVector<S>,
        kv: &StateVector<S>,
    ) -> (StateVector<S>, StateVector<S>) {
        let (at, trig) = self.stage_state(s, k, step);
        let stage_v = displaced(s, v, kv, step);
        (
            derivative(s, &self.params, forcing, &at, trig),
            tangent_derivative(s, &self.params, forcing, &at, trig, &stage_v),
        )
    }
}

/// `y + (k1 + 2·k2 + 2·k3 + k4)·h/6` on a register of lanes, `sixth` being `h/6`.
#[inline(always)]
fn combine<S: Simd>(
    s: S,
    y: &StateVector<S>,
    [k1, k2, k3, k4]: [&StateVector<S>; 4],
    sixth: V<S>,
) -> StateVector<S> {
    let mut out = *y;
    for c in 0..4 {
        let slope = s.mul_add_f64s(
            s.add_f64s(k2[c], k3[c]),
            splat(s, 2.0),
            s.add_f64s(k1[c], k4[c]),
        );
        out[c] = s.mul_add_f64s(slope, sixth, y[c]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Params, PitchRoll, State};
    use pulp::Scalar;

    /// `f` with every instruction set this processor has.
    fn on_every_instruction_set(
        mut f: impl FnMut(&str, &dyn Fn(&[f64; 4]) -> ([f64; 4], [f64; 4])),
    ) {
        f("scalar", &|x| sin_cos(Scalar, x));
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            struct SinCos<'a>(&'a [f64; 4]);
            impl pulp::WithSimd for SinCos<'_> {
                type Output = ([f64; 4], [f64; 4]);
                #[inline(always)]
                fn with_simd<S: Simd>(self, s: S) -> Self::Output {
                    sin_cos(s, self.0)
                }
            }
            f("avx2", &|x| Simd::vectorize(v3, SinCos(x)));
        }
    }

    #[test]
    fn sin_cos_is_within_two_ulps_of_the_c_library_with_the_same_bits_everywhere() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        let ulps =
            |got: f64, want: f64| (got - want).abs() / f64::EPSILON.max(want.abs() * f64::EPSILON);
        let scalar: Vec<_> = (0..n / 4)
            .map(|j| {
                let x: [f64; 4] =
                    std::array::from_fn(|i| -40.0 + 80.0 * (4 * j + i) as f64 / n as f64);
                (x, sin_cos(Scalar, &x))
            })
            .collect();
        for (x, (s, c)) in &scalar {
            for i in 0..4 {
                worst = worst
                    .max(ulps(s[i], x[i].sin()))
                    .max(ulps(c[i], x[i].cos()));
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulps");
        on_every_instruction_set(|name, f| {
            for (x, want) in &scalar {
                assert_eq!(&f(x), want, "{name} at {x:?}");
            }
            let (s, c) = f(&[f64::NAN, f64::INFINITY, 0.0, -0.0]);
            assert!(s[0].is_nan() && c[0].is_nan() && s[1].is_nan() && c[1].is_nan());
            assert_eq!((s[2], c[2], c[3]), (0.0, 1.0, 1.0), "{name}");
        });
    }

    #[test]
    fn the_angle_addition_is_exact_to_rounding_up_to_the_small_angle() {
        let mut worst: f64 = 0.0;
        for i in 0..=400 {
            let a = -7.0 + 14.0 * i as f64 / 400.0;
            for j in 0..=200 {
                let d = SMALL_ANGLE * (2.0 * j as f64 / 200.0 - 1.0);
                let (sin, cos) = shifted(Scalar, (a.sin(), a.cos()), d);
                let want_sin = a.sin() * d.cos() + a.cos() * d.sin();
                let want_cos = a.cos() * d.cos() - a.sin() * d.sin();
                worst = worst
                    .max((sin - want_sin).abs())
                    .max((cos - want_cos).abs());
            }
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst {worst:e}");
    }

    #[test]
    fn one_lane_step_matches_the_scalar_rk4_to_rounding() {
        let params = Params {
            omega2: 0.46,
            f1: 0.02,
            f2: 0.003,
            ..Params::default()
        };
        let system = PitchRoll::new(params).unwrap();
        let mut lanes = LaneParams::<4>::default();
        for lane in 0..4 {
            lanes.set(lane, &params);
        }
        let y0 = State::new(0.2, 0.04, 1.1, -0.3);
        let mut y: LaneStates<4> = [[y0[0]; 4], [y0[1]; 4], [y0[2]; 4], [y0[3]; 4]];
        let mut scalar = y0;
        let mut stepper = crate::integrator::Rk4::new(0.01);
        for n in 0..1000 {
            let t = n as f64 * 0.01;
            crate::integrator::Stepper::step_by(&mut stepper, &system, t, &mut scalar, 0.01);
            let (sin_f, cos_f) = forcing_phase(Scalar, &lanes, &[t; 4]);
            rk4(
                Scalar,
                &lanes,
                &mut y,
                (&sin_f, &cos_f),
                &[0.01; 4],
                &Turns::of(Scalar, &lanes, &[0.01; 4]),
                None,
            );
        }
        for c in 0..4 {
            for lane in 0..4 {
                assert_eq!(y[c][lane], y[c][0]);
            }
            assert!(
                (y[c][0] - scalar[c]).abs() <= 1e-13,
                "{c}: {} vs {}",
                y[c][0],
                scalar[c]
            );
        }
    }

    #[test]
    fn lanes_of_different_systems_follow_the_scalar_rk4_and_its_tangent_equations() {
        // Four lanes, each its own system off the paper's values (ω1 ≠ 1, c1 ≠ c2, f2 ≠ 0),
        // state, step and tangent vector, against the plain path: RK4 on the model and on
        // its tangent equations (the extended system the plain Lyapunov flow integrates).
        use crate::analysis::lyapunov::TangentField;
        use crate::model::OFF_PAPER;
        use nalgebra::SVector;
        let systems = [
            OFF_PAPER,
            Params {
                omega1: 0.8,
                c1: 0.002,
                c2: 0.011,
                f2: 0.02,
                ..OFF_PAPER
            },
            Params {
                omega2: 0.45,
                omega: 0.93,
                f1: 0.02,
                ..OFF_PAPER
            },
            Params {
                omega1: 1.5,
                omega2: 0.7,
                f2: 0.0,
                ..OFF_PAPER
            },
        ];
        let states = [
            [0.2, 0.04, 0.1, 0.02],
            [-0.3, 0.2, 1.1, -0.3],
            [0.1, -0.05, -0.6, 0.9],
            [0.05, 0.0, 0.02, 0.0],
        ];
        let tangents = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.5, -0.5, 0.5, 0.5],
        ];
        let h = [0.01, 0.013, 0.007, 0.011];
        let mut lanes = LaneParams::<4>::default();
        let mut y: LaneStates<4> = [[0.0; 4]; 4];
        let mut v: LaneStates<4> = [[0.0; 4]; 4];
        let mut plain = [SVector::<f64, 8>::zeros(); 4];
        for lane in 0..4 {
            lanes.set(lane, &systems[lane]);
            for c in 0..4 {
                y[c][lane] = states[lane][c];
                v[c][lane] = tangents[lane][c];
                plain[lane][c] = states[lane][c];
                plain[lane][4 + c] = tangents[lane][c];
            }
        }
        let models = systems.map(|p| PitchRoll::new(p).unwrap());
        let turns = Turns::of(Scalar, &lanes, &h);
        for n in 0..600 {
            let t: [f64; 4] = std::array::from_fn(|lane| n as f64 * h[lane]);
            for lane in 0..4 {
                let field = TangentField::new(&models[lane]);
                let mut stepper = crate::integrator::Rk4::new(h[lane]);
                crate::integrator::Stepper::step_by(
                    &mut stepper,
                    &field,
                    t[lane],
                    &mut plain[lane],
                    h[lane],
                );
            }
            let (sin_f, cos_f) = forcing_phase(Scalar, &lanes, &t);
            rk4(
                Scalar,
                &lanes,
                &mut y,
                (&sin_f, &cos_f),
                &h,
                &turns,
                Some(&mut v),
            );
        }
        for lane in 0..4 {
            let scale = plain[lane].fixed_rows::<4>(4).amax();
            for c in 0..4 {
                assert!(
                    (y[c][lane] - plain[lane][c]).abs() <= 1e-12,
                    "lane {lane}, component {c}: {} against {}",
                    y[c][lane],
                    plain[lane][c]
                );
                assert!(
                    (v[c][lane] - plain[lane][4 + c]).abs() <= 1e-11 * scale,
                    "lane {lane}, tangent component {c}: {} against {}",
                    v[c][lane],
                    plain[lane][4 + c]
                );
            }
        }
    }
}
