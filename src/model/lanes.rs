//! The arithmetic of a model's lane form: registers of `f64` lanes of a [`pulp::Simd`]
//! instruction set (AVX2 with FMA, four lanes per register, when the processor has it; one
//! lane at a time otherwise), a vectorised `sin`/`cos`, and [`LaneModel`], the trait by which a
//! model gives the ensemble engine its right-hand side and tangent equations on them.
//!
//! Every instruction set executes the same IEEE operations in the same order, with fused
//! multiply-adds (a correctly rounded `f64::mul_add` where the processor has no FMA), so a
//! trajectory's numbers do not depend on the instruction set, on the lane it runs in, or on
//! its neighbours. `sin φ`, `cos φ` come from [`sin_cos`] and [`shifted`] instead of the C
//! library: each differs from it by an ulp or two.

// Lane loops run over the lane index, which indexes several arrays at once: the form LLVM
// vectorises.
#![allow(clippy::needless_range_loop)]

use super::Model;
#[cfg(test)]
use super::State;
use pulp::Simd;

/// One register of lanes of the instruction set `S`.
pub type V<S> = <S as Simd>::f64s;

/// Register `j` of the lane array `a`.
#[inline(always)]
pub fn load<S: Simd, const L: usize>(a: &[f64; L], j: usize) -> V<S> {
    S::as_simd_f64s(a).0[j]
}

/// Writes register `j` of the lane array `a`.
#[inline(always)]
pub fn store<S: Simd, const L: usize>(a: &mut [f64; L], j: usize, v: V<S>) {
    S::as_mut_simd_f64s(a).0[j] = v;
}

/// `v` on every lane of a register.
#[inline(always)]
pub fn splat<S: Simd>(s: S, v: f64) -> V<S> {
    s.splat_f64s(v)
}

/// `c[0]·z + c[1]` with a fused multiply-add.
#[inline(always)]
pub fn linear<S: Simd>(s: S, c: [f64; 2], z: V<S>) -> V<S> {
    s.mul_add_f64s(splat(s, c[0]), z, splat(s, c[1]))
}

/// The polynomials of 3, 4 and 6 coefficients `c` (highest degree first) at `z`, by Estrin's
/// scheme with fused multiply-adds (`z2` being `z²`): pairs of terms evaluated side by side,
/// half the latency of Horner's rule, which the step's chain of stages waits on.
#[inline(always)]
pub fn polynomial3<S: Simd>(s: S, c: [f64; 3], z: V<S>, z2: V<S>) -> V<S> {
    s.mul_add_f64s(splat(s, c[0]), z2, linear(s, [c[1], c[2]], z))
}

/// See [`polynomial3`].
#[inline(always)]
pub fn polynomial4<S: Simd>(s: S, c: [f64; 4], z: V<S>, z2: V<S>) -> V<S> {
    s.mul_add_f64s(linear(s, [c[0], c[1]], z), z2, linear(s, [c[2], c[3]], z))
}

/// See [`polynomial3`].
#[inline(always)]
pub fn polynomial6<S: Simd>(s: S, c: [f64; 6], z: V<S>, z2: V<S>) -> V<S> {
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
pub fn rotated<S: Simd>(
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
pub fn registers<S: Simd, const L: usize>() -> usize {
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
pub fn sin_cos_vector<S: Simd>(s: S, x: V<S>) -> (V<S>, V<S>) {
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
pub fn sin_cos<S: Simd, const L: usize>(s: S, x: &[f64; L]) -> ([f64; L], [f64; L]) {
    let mut sin = [0.0; L];
    let mut cos = [0.0; L];
    for j in 0..registers::<S, L>() {
        let (sv, cv) = sin_cos_vector(s, load::<S, L>(x, j));
        store::<S, L>(&mut sin, j, sv);
        store::<S, L>(&mut cos, j, cv);
    }
    (sin, cos)
}

/// Lane states: `y[component][lane]`, components in the order of [`super::State`].
pub type LaneStates<const L: usize> = [[f64; L]; 4];

/// One register of states, or of derivatives.
pub type StateVector<S> = [V<S>; 4];

/// A model's lane form: its right-hand side and tangent (variational) equations on registers
/// of lanes, each lane its own system, for the ensemble engine, which steps `L` runs of the
/// model in lockstep. Kept in the model's own file beside its scalar form, and tested there
/// against it, lane by lane.
///
/// The forcing enters as `cos(Ω t)` on each lane (the engine turns the phase on from stage to
/// stage); the model multiplies it by its amplitudes. The roll angle's restoring terms (the
/// pendulum's `sin φ` and `1 − cos φ`, a ship's `g(φ)` and `G(φ)`) are computed once per
/// stage by [`LaneModel::restoring_near`], from those at the step's start where the model
/// can do that more cheaply than afresh.
pub trait LaneModel: Model + Copy + 'static {
    /// The parameters of `L` lanes' systems, as the lane form uses them (every lane of the
    /// default a harmless, finite system: idle lanes keep it).
    type Lanes<const L: usize>: Copy + Default;
    /// One register of [`LaneModel::Lanes`].
    type Registers<S: Simd>: Copy;
    /// What the restoring terms need of `φ`, on a register.
    type Restoring<S: Simd>: Copy;

    /// Puts this system's parameters into `lane`.
    fn set_lane<const L: usize>(&self, lanes: &mut Self::Lanes<L>, lane: usize);

    /// Register `j` of the lanes' parameters.
    fn load<S: Simd, const L: usize>(lanes: &Self::Lanes<L>, j: usize) -> Self::Registers<S>;

    /// The restoring terms at `phi`.
    fn restoring<S: Simd>(s: S, p: &Self::Registers<S>, phi: V<S>) -> Self::Restoring<S>;

    /// The restoring terms at a stage's roll angle `phi`, `φ0 + δ` to rounding, given those
    /// at the step's start `φ0` and `start_and_delta = (φ0, δ)`.
    fn restoring_near<S: Simd>(
        s: S,
        p: &Self::Registers<S>,
        start: &Self::Restoring<S>,
        start_and_delta: (V<S>, V<S>),
        phi: V<S>,
    ) -> Self::Restoring<S>;

    /// `ẏ` at the states `y` with the forcing `cos(Ω t)` and the restoring terms of their `φ`.
    fn derivative<S: Simd>(
        s: S,
        p: &Self::Registers<S>,
        forcing: V<S>,
        y: &StateVector<S>,
        restoring: &Self::Restoring<S>,
    ) -> StateVector<S>;

    /// `J·v`: the tangent equations at the states `y`, as [`LaneModel::derivative`] has them.
    fn tangent<S: Simd>(
        s: S,
        p: &Self::Registers<S>,
        forcing: V<S>,
        y: &StateVector<S>,
        restoring: &Self::Restoring<S>,
        v: &StateVector<S>,
    ) -> StateVector<S>;
}

/// Register `j` of lane states.
#[inline(always)]
pub fn load_state<S: Simd, const L: usize>(y: &LaneStates<L>, j: usize) -> StateVector<S> {
    [
        load::<S, L>(&y[0], j),
        load::<S, L>(&y[1], j),
        load::<S, L>(&y[2], j),
        load::<S, L>(&y[3], j),
    ]
}

/// Writes register `j` of lane states.
#[inline(always)]
pub fn store_state<S: Simd, const L: usize>(y: &mut LaneStates<L>, j: usize, v: &StateVector<S>) {
    for c in 0..4 {
        store::<S, L>(&mut y[c], j, v[c]);
    }
}

/// The largest angle step [`shifted`] takes; beyond it a stage computes `sin`/`cos` afresh.
const SMALL_ANGLE: f64 = 0.02;

/// `sin(a + δ)`, `cos(a + δ)` from `sin a`, `cos a` and a small `δ` (|δ| ≤ [`SMALL_ANGLE`]):
/// the angle-addition formulas with Taylor polynomials of `sin δ` (degree 7) and `cos δ`
/// (degree 6), whose truncation errors there are below 10⁻¹⁸ (δ⁹/9! and δ⁸/8!) — a third of
/// the work of [`sin_cos`]. (A stage's angle step is `h/2·φ̇` or `h·φ̇`: 0.005 at φ̇ = 1 rad/s
/// with the paper's step.)
#[inline(always)]
pub fn shifted<S: Simd>(s: S, trig: (V<S>, V<S>), d: V<S>) -> (V<S>, V<S>) {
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
pub fn sin_cos_near<S: Simd>(s: S, a: V<S>, trig: (V<S>, V<S>), delta: V<S>) -> (V<S>, V<S>) {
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

/// How far a model's lane form is from its scalar form: four lanes, each its own system
/// (`models`) at its own state (`states`) and time `t` — the forcing `cos(Ω t)` from the C
/// library — on one-lane registers; the largest difference of the derivatives, and of the
/// Jacobians (the lane form's tangent of each unit vector is a column), each relative to the
/// entry's size (at least 1).
#[cfg(test)]
pub(crate) fn lane_form_against_scalar<M: LaneModel>(
    models: [M; 4],
    states: [State; 4],
    t: f64,
) -> (f64, f64) {
    use pulp::Scalar;
    let mut lanes = M::Lanes::<4>::default();
    let mut y: LaneStates<4> = [[0.0; 4]; 4];
    for lane in 0..4 {
        models[lane].set_lane(&mut lanes, lane);
        for c in 0..4 {
            y[c][lane] = states[lane][c];
        }
    }
    let relative = |got: f64, want: f64| (got - want).abs() / want.abs().max(1.0);
    let (mut derivative_error, mut jacobian_error) = (0.0f64, 0.0f64);
    for lane in 0..4 {
        let s = Scalar;
        let p = M::load::<Scalar, 4>(&lanes, lane);
        let at = load_state::<Scalar, 4>(&y, lane);
        let forcing = (models[lane].params().omega * t).cos();
        let restoring = M::restoring(s, &p, at[2]);
        let (want, jacobian) = models[lane].derivative_and_jacobian(t, &states[lane]);
        let got = M::derivative(s, &p, forcing, &at, &restoring);
        for c in 0..4 {
            derivative_error = derivative_error.max(relative(got[c], want[c]));
            let mut unit = [0.0; 4];
            unit[c] = 1.0;
            let column = M::tangent(s, &p, forcing, &at, &restoring, &unit);
            for row in 0..4 {
                jacobian_error = jacobian_error.max(relative(column[row], jacobian[(row, c)]));
            }
        }
    }
    (derivative_error, jacobian_error)
}

#[cfg(test)]
mod tests {
    use super::*;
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
}
