//! The batched RK4 step: `L` trajectories of the pitch–roll model advanced in lockstep, in
//! structure-of-arrays lanes, with a vectorised `sin`/`cos`.
//!
//! Everything here is written on plain `[f64; L]` arrays with branch-free lane loops, which
//! LLVM turns into SIMD instructions: SSE2 (two lanes per instruction) on any x86-64, AVX2
//! (four) when the processor has it, detected at run time ([`step`] dispatches). Both give
//! the same bits: they execute the same IEEE operations in the same order, without fused
//! multiply-adds (Rust never contracts `a * b + c`), so a trajectory's numbers do not depend
//! on the machine's vector width, on the lane it runs in, or on its neighbours.
//!
//! The model arithmetic is that of [`crate::model::PitchRoll::derivative`] and
//! [`crate::integrator::Rk4`], with fused multiply-adds, and `sin φ`, `cos φ` and the forcing
//! `cos(Ω t)` come from [`sin_cos`] and [`shifted`] instead of the C library: each differs from
//! the plain path by an ulp or two (the tests measure what that does to a trajectory).
//! `f64::mul_add` is one rounding on every machine (an FMA instruction where there is one, a
//! correctly rounded library call elsewhere), so the bits stay the same everywhere.

// Lane loops run over the lane index, which indexes several arrays at once: the form LLVM
// vectorises.
#![allow(clippy::needless_range_loop)]

/// A `sin`/`cos` pair on each lane: Cody–Waite reduction by π/2 into [−π/4, π/4], then the
/// minimax polynomials of Cephes' `sin.c` (degree 13 for sine, 14 for cosine), then the
/// quadrant's swap and signs, all branch-free. Accurate to about one ulp for |x| < 2⁵⁰·π/2;
/// non-finite input gives NaN.
// The constants keep the digits fdlibm and Cephes publish them with (the same doubles).
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub(crate) fn sin_cos<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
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
    let mut sin = [0.0; L];
    let mut cos = [0.0; L];
    for i in 0..L {
        let shifted = x[i].mul_add(TWO_OVER_PI, ROUNDER);
        let k = shifted - ROUNDER;
        let quadrant = shifted.to_bits();
        let r = (-k).mul_add(PIO2_3, (-k).mul_add(PIO2_2, (-k).mul_add(PIO2_1, x[i])));
        let z = r * r;
        let ps = S[0]
            .mul_add(z, S[1])
            .mul_add(z, S[2])
            .mul_add(z, S[3])
            .mul_add(z, S[4])
            .mul_add(z, S[5]);
        let pc = C[0]
            .mul_add(z, C[1])
            .mul_add(z, C[2])
            .mul_add(z, C[3])
            .mul_add(z, C[4])
            .mul_add(z, C[5]);
        let s = (r * z).mul_add(ps, r);
        let c = (z * z).mul_add(pc, (-0.5f64).mul_add(z, 1.0));
        // Odd quadrants swap sine and cosine; quadrants 2, 3 negate the sine, 1, 2 the cosine.
        let swap = 0u64.wrapping_sub(quadrant & 1);
        let (s, c) = (s.to_bits(), c.to_bits());
        let sin_bits = ((c & swap) | (s & !swap)) ^ ((quadrant & 2) << 62);
        let cos_bits = ((s & swap) | (c & !swap)) ^ ((quadrant.wrapping_add(1) & 2) << 62);
        sin[i] = f64::from_bits(sin_bits);
        cos[i] = f64::from_bits(cos_bits);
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

/// `ẏ` on every lane, given the forcing `cos(Ω t)` and `sin φ`, `cos φ` of each: the model's right-hand side, operation for operation as
/// [`crate::model::PitchRoll::derivative`].
#[inline(always)]
fn derivative<const L: usize>(
    p: &LaneParams<L>,
    forcing: &[f64; L],
    y: &LaneStates<L>,
    (sin_phi, cos_phi): (&[f64; L], &[f64; L]),
) -> LaneStates<L> {
    let mut out = [[0.0; L]; 4];
    for i in 0..L {
        let (x, xd, phid) = (y[0][i], y[1][i], y[3][i]);
        let r = 1.0 + x;
        // The same sums as the scalar derivative, with fused multiply-adds.
        let xdd = p.f1[i].mul_add(
            forcing[i],
            (-p.c1[i]).mul_add(
                xd,
                (-p.omega1_sq[i]).mul_add(
                    x,
                    (r * phid).mul_add(phid, p.omega2_sq[i] * (cos_phi[i] - 1.0)),
                ),
            ),
        );
        let phidd = p.f2[i].mul_add(
            forcing[i],
            (-p.c2[i]).mul_add(
                phid,
                (-2.0 * r * xd).mul_add(phid, -(p.omega2_sq[i] * r * sin_phi[i])),
            ),
        ) / (r * r);
        out[0][i] = xd;
        out[1][i] = xdd;
        out[2][i] = phid;
        out[3][i] = phidd;
    }
    out
}

/// `J·v` on every lane: the variational (tangent) equations at the state `y` with the forcing
/// `cos(Ω t)` and `sin φ`, `cos φ` of the state, the Jacobian as
/// [`crate::model::PitchRoll::derivative_and_jacobian`] has it.
#[inline(always)]
fn tangent_derivative<const L: usize>(
    p: &LaneParams<L>,
    forcing: &[f64; L],
    y: &LaneStates<L>,
    (sin_phi, cos_phi): (&[f64; L], &[f64; L]),
    v: &LaneStates<L>,
) -> LaneStates<L> {
    let mut out = [[0.0; L]; 4];
    for i in 0..L {
        let (x, xd, phid) = (y[0][i], y[1][i], y[3][i]);
        let r = 1.0 + x;
        let inv_r = 1.0 / r;
        let inv_r2 = inv_r * inv_r;
        let w2 = p.omega2_sq[i];
        // ∂φ̈/∂x of φ̈ = f2·F/r² − c2·φ̇/r² − 2·ẋ·φ̇/r − ω2²·sin φ/r.
        let dphidd_dx = (-2.0 * p.f2[i] * forcing[i] + 2.0 * p.c2[i] * phid) * inv_r2 * inv_r
            + (2.0 * xd * phid + w2 * sin_phi[i]) * inv_r2;
        let (v0, v1, v2, v3) = (v[0][i], v[1][i], v[2][i], v[3][i]);
        out[0][i] = v1;
        out[1][i] = (phid * phid - p.omega1_sq[i]) * v0 - p.c1[i] * v1 - w2 * sin_phi[i] * v2
            + 2.0 * r * phid * v3;
        out[2][i] = v3;
        out[3][i] = dphidd_dx * v0 - 2.0 * phid * inv_r * v1 - w2 * cos_phi[i] * inv_r * v2
            + (-p.c2[i] * inv_r2 - 2.0 * xd * inv_r) * v3;
    }
    out
}

/// `y + k·h` on every lane.
#[inline(always)]
fn displaced<const L: usize>(y: &LaneStates<L>, k: &LaneStates<L>, h: &[f64; L]) -> LaneStates<L> {
    let mut out = [[0.0; L]; 4];
    for c in 0..4 {
        for i in 0..L {
            out[c][i] = k[c][i].mul_add(h[i], y[c][i]);
        }
    }
    out
}

/// The largest angle step [`shifted`] takes; beyond it a stage computes `sin`/`cos` afresh.
const SMALL_ANGLE: f64 = 0.1;

/// `sin(a + δ)`, `cos(a + δ)` from `sin a`, `cos a` and a small `δ` (|δ| ≤ [`SMALL_ANGLE`]):
/// the angle-addition formulas with Taylor polynomials of `sin δ` (degree 9) and `cos δ`
/// (degree 10), whose truncation errors there are below 10⁻¹⁸ — half the work of
/// [`sin_cos`].
#[inline(always)]
fn shifted<const L: usize>(
    (sin_a, cos_a): (&[f64; L], &[f64; L]),
    delta: &[f64; L],
) -> ([f64; L], [f64; L]) {
    let mut sin = [0.0; L];
    let mut cos = [0.0; L];
    for i in 0..L {
        let d = delta[i];
        let z = d * d;
        let sin_d = (d * z).mul_add(
            (1.0 / 362_880.0f64)
                .mul_add(z, -1.0 / 5040.0)
                .mul_add(z, 1.0 / 120.0)
                .mul_add(z, -1.0 / 6.0),
            d,
        );
        let cos_d = (-1.0 / 3_628_800.0f64)
            .mul_add(z, 1.0 / 40_320.0)
            .mul_add(z, -1.0 / 720.0)
            .mul_add(z, 1.0 / 24.0)
            .mul_add(z, -0.5)
            .mul_add(z, 1.0);
        sin[i] = sin_a[i].mul_add(cos_d, cos_a[i] * sin_d);
        cos[i] = cos_a[i].mul_add(cos_d, -(sin_a[i] * sin_d));
    }
    (sin, cos)
}

/// `sin`, `cos` of `a + δ` on every lane: by [`shifted`] on the lanes whose `δ` is small,
/// afresh on the others (a lane's choice depends on its own `δ` alone, so that its numbers do
/// not depend on its neighbours).
#[inline(always)]
fn sin_cos_near<const L: usize>(
    a: &[f64; L],
    (sin_a, cos_a): (&[f64; L], &[f64; L]),
    delta: &[f64; L],
) -> ([f64; L], [f64; L]) {
    let mut all_small = true;
    for i in 0..L {
        all_small &= delta[i].abs() <= SMALL_ANGLE;
    }
    if all_small {
        return shifted((sin_a, cos_a), delta);
    }
    let (mut sin, mut cos) = shifted((sin_a, cos_a), delta);
    {
        let mut at = [0.0; L];
        for i in 0..L {
            at[i] = a[i] + delta[i];
        }
        let (fresh_sin, fresh_cos) = sin_cos(&at);
        for i in 0..L {
            if delta[i].abs() > SMALL_ANGLE {
                sin[i] = fresh_sin[i];
                cos[i] = fresh_cos[i];
            }
        }
    }
    (sin, cos)
}

/// `sin` and `cos` of the forcing phase `Ω t` on every lane.
#[inline(always)]
pub(crate) fn forcing_phase<const L: usize>(
    p: &LaneParams<L>,
    t: &[f64; L],
) -> ([f64; L], [f64; L]) {
    let mut phase = [0.0; L];
    for i in 0..L {
        phase[i] = p.omega[i] * t[i];
    }
    sin_cos(&phase)
}

/// The derivative at the stage state `y + k·step` of an RK4 step from `y`, whose `sin φ`,
/// `cos φ` are `trig`; with a tangent vector `(v, kv)`, also `J·(v + kv·step)` there.
#[inline(always)]
fn stage<const L: usize>(
    p: &LaneParams<L>,
    y: &LaneStates<L>,
    trig: (&[f64; L], &[f64; L]),
    k: &LaneStates<L>,
    step: &[f64; L],
    forcing: &[f64; L],
    tangent: Option<(&LaneStates<L>, &LaneStates<L>)>,
) -> (LaneStates<L>, LaneStates<L>) {
    let at = displaced(y, k, step);
    let mut delta = [0.0; L];
    for i in 0..L {
        delta[i] = k[2][i] * step[i];
    }
    let (s, c) = sin_cos_near(&y[2], trig, &delta);
    let kv = match tangent {
        Some((v, kv)) => tangent_derivative(p, forcing, &at, (&s, &c), &displaced(v, kv, step)),
        None => [[0.0; L]; 4],
    };
    (derivative(p, forcing, &at, (&s, &c)), kv)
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
    pub fn of(p: &LaneParams<L>, h: &[f64; L]) -> Self {
        let mut half = [0.0; L];
        let mut full = [0.0; L];
        for i in 0..L {
            half[i] = p.omega[i] * (0.5 * h[i]);
            full[i] = p.omega[i] * h[i];
        }
        Self {
            half: sin_cos(&half),
            full: sin_cos(&full),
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
pub(crate) fn rk4<const L: usize>(
    p: &LaneParams<L>,
    y: &mut LaneStates<L>,
    (sin_f, cos_f): (&[f64; L], &[f64; L]),
    h: &[f64; L],
    turns: &Turns<L>,
    tangent: Option<&mut LaneStates<L>>,
) {
    let mut half = [0.0; L];
    let mut sixth = [0.0; L];
    for i in 0..L {
        half[i] = 0.5 * h[i];
        sixth[i] = h[i] / 6.0;
    }
    let mut forcing_half = [0.0; L];
    let mut forcing_full = [0.0; L];
    for i in 0..L {
        let ((sh, ch), (sf, cf)) = (
            (turns.half.0[i], turns.half.1[i]),
            (turns.full.0[i], turns.full.1[i]),
        );
        forcing_half[i] = cos_f[i].mul_add(ch, -(sin_f[i] * sh));
        forcing_full[i] = cos_f[i].mul_add(cf, -(sin_f[i] * sf));
    }
    let (sin_phi, cos_phi) = sin_cos(&y[2]);
    let trig = (&sin_phi, &cos_phi);
    let k1 = derivative(p, cos_f, y, trig);
    if let Some(v) = tangent {
        let kv1 = tangent_derivative(p, cos_f, y, trig, v);
        let (k2, kv2) = stage(p, y, trig, &k1, &half, &forcing_half, Some((v, &kv1)));
        let (k3, kv3) = stage(p, y, trig, &k2, &half, &forcing_half, Some((v, &kv2)));
        let (k4, kv4) = stage(p, y, trig, &k3, h, &forcing_full, Some((v, &kv3)));
        combine(y, [&k1, &k2, &k3, &k4], &sixth);
        combine(v, [&kv1, &kv2, &kv3, &kv4], &sixth);
    } else {
        let (k2, _) = stage(p, y, trig, &k1, &half, &forcing_half, None);
        let (k3, _) = stage(p, y, trig, &k2, &half, &forcing_half, None);
        let (k4, _) = stage(p, y, trig, &k3, h, &forcing_full, None);
        combine(y, [&k1, &k2, &k3, &k4], &sixth);
    }
}

/// `y += (k1 + 2·k2 + 2·k3 + k4)·h/6` on every lane.
#[inline(always)]
fn combine<const L: usize>(
    y: &mut LaneStates<L>,
    [k1, k2, k3, k4]: [&LaneStates<L>; 4],
    sixth: &[f64; L],
) {
    for c in 0..4 {
        for i in 0..L {
            let slope = (k2[c][i] + k3[c][i]).mul_add(2.0, k1[c][i] + k4[c][i]);
            y[c][i] = slope.mul_add(sixth[i], y[c][i]);
        }
    }
}

/// Whether this processor runs the AVX2 and FMA build of the engine's loops.
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Params, PitchRoll, State};

    #[test]
    fn sin_cos_is_within_two_ulps_of_the_c_library() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for j in 0..n {
            let x = -40.0 + 80.0 * j as f64 / n as f64;
            let (s, c) = sin_cos(&[x]);
            let ulps = |got: f64, want: f64| {
                (got - want).abs() / f64::EPSILON.max(want.abs() * f64::EPSILON)
            };
            worst = worst.max(ulps(s[0], x.sin())).max(ulps(c[0], x.cos()));
        }
        assert!(worst <= 2.0, "worst {worst} ulps");
        let (s, c) = sin_cos(&[f64::NAN, f64::INFINITY, 0.0, -0.0]);
        assert!(s[0].is_nan() && c[0].is_nan() && s[1].is_nan() && c[1].is_nan());
        assert_eq!((s[2], c[2], c[3]), (0.0, 1.0, 1.0));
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
            let (sin_f, cos_f) = forcing_phase(&lanes, &[t; 4]);
            rk4(
                &lanes,
                &mut y,
                (&sin_f, &cos_f),
                &[0.01; 4],
                &Turns::of(&lanes, &[0.01; 4]),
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
}
