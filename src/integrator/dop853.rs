//! Dormand and Prince's explicit Runge–Kutta pair of order 8 with error estimators of orders 5
//! and 3 and a dense output of order 7: DOP853 as Hairer, Nørsett and Wanner give it
//! (*Solving Ordinary Differential Equations I*, 2nd ed., §II.10; their Fortran code
//! `dop853.f`), with its coefficients, its error norm and its step-size control.
//!
//! [`Dop853`] takes steps of its own choosing ([`Dop853::step`]) and gives the solution
//! anywhere inside its last step by the dense output ([`Dop853::dense`]), so that a caller
//! samples on its own grid — the stroboscopic sections at θ = 2πk, a fixed output step —
//! without the sampling shortening or aligning the steps.

// The coefficients as Hairer, Nørsett and Wanner publish them, to 30 digits; `f64` keeps 17.
#![allow(clippy::excessive_precision)]

use super::VectorField;
use nalgebra::SVector;

/// The stages of the method proper; the thirteenth is the derivative at the step's end (the
/// first of the next step), the last three serve the dense output.
const STAGES: usize = 12;
/// Every stage, the dense output's among them.
const ALL_STAGES: usize = 16;

/// The nodes `c_i`.
const C: [f64; ALL_STAGES] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

/// The coupling coefficients `a_ij` (row `i` uses the stages before it); row 12 is the
/// weights `b_j` of the eighth-order solution.
const A: [[f64; ALL_STAGES - 1]; ALL_STAGES] = {
    let mut a = [[0.0; ALL_STAGES - 1]; ALL_STAGES];
    a[1][0] = 5.26001519587677318785587544488e-2;

    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;

    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;

    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;

    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;

    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;

    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;

    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;

    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;

    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209;
    a[10][4] = 1.09143734899672957818500254654;
    a[10][5] = -8.14978701074692612513997267357;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762;
    a[10][9] = -3.0467644718982195003823669022;

    a[11][0] = 2.27331014751653820792359768449;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674;
    a[11][8] = -8.87285693353062954433549289258;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;

    a[12][0] = 5.42937341165687622380535766363e-2;
    a[12][5] = 4.45031289275240888144113950566;
    a[12][6] = 1.89151789931450038304281599044;
    a[12][7] = -5.8012039600105847814672114227;
    a[12][8] = 3.1116436695781989440891606237e-1;
    a[12][9] = -1.52160949662516078556178806805e-1;
    a[12][10] = 2.01365400804030348374776537501e-1;
    a[12][11] = 4.47106157277725905176885569043e-2;

    a[13][0] = 5.61675022830479523392909219681e-2;
    a[13][6] = 2.53500210216624811088794765333e-1;
    a[13][7] = -2.46239037470802489917441475441e-1;
    a[13][8] = -1.24191423263816360469010140626e-1;
    a[13][9] = 1.5329179827876569731206322685e-1;
    a[13][10] = 8.20105229563468988491666602057e-3;
    a[13][11] = 7.56789766054569976138603589584e-3;
    a[13][12] = -8.298e-3;

    a[14][0] = 3.18346481635021405060768473261e-2;
    a[14][5] = 2.83009096723667755288322961402e-2;
    a[14][6] = 5.35419883074385676223797384372e-2;
    a[14][7] = -5.49237485713909884646569340306e-2;
    a[14][10] = -1.08347328697249322858509316994e-4;
    a[14][11] = 3.82571090835658412954920192323e-4;
    a[14][12] = -3.40465008687404560802977114492e-4;
    a[14][13] = 1.41312443674632500278074618366e-1;

    a[15][0] = -4.28896301583791923408573538692e-1;
    a[15][5] = -4.69762141536116384314449447206;
    a[15][6] = 7.68342119606259904184240953878;
    a[15][7] = 4.06898981839711007970213554331;
    a[15][8] = 3.56727187455281109270669543021e-1;
    a[15][12] = -1.39902416515901462129418009734e-3;
    a[15][13] = 2.9475147891527723389556272149;
    a[15][14] = -9.15095847217987001081870187138;
    a
};

/// The fifth-order error estimator's weights (the eighth-order solution minus the fifth).
const E5: [f64; STAGES] = [
    0.1312004499419488073250102996e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e1,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e1,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1,
    -0.2235530786388629525884427845e-1,
];

/// The third-order error estimator's weights: the eighth-order weights `b` minus those of
/// the third-order solution (`b̂_1 = 0.2440944881889764`, `b̂_9 = 0.7338466882816119`,
/// `b̂_12 = 0.022058823529411766`).
const E3: [f64; STAGES] = {
    let mut e = [0.0; STAGES];
    let mut j = 0;
    while j < STAGES {
        e[j] = A[12][j];
        j += 1;
    }
    e[0] -= 0.244094488188976377952755905512;
    e[8] -= 0.733846688281611857341361741547;
    e[11] -= 0.220588235294117647058823529412e-1;
    e
};

/// The dense output's higher coefficients: row `i` gives `cont[4 + i] = h·Σ_j D[i][j]·k_j`.
const D: [[f64; ALL_STAGES]; 4] = {
    let mut d = [[0.0; ALL_STAGES]; 4];
    d[0][0] = -0.84289382761090128651353491142e1;
    d[0][5] = 0.56671495351937776962531783590;
    d[0][6] = -0.30689499459498916912797304727e1;
    d[0][7] = 0.23846676565120698287728149680e1;
    d[0][8] = 0.21170345824450282767155149946e1;
    d[0][9] = -0.87139158377797299206789907490;
    d[0][10] = 0.22404374302607882758541771650e1;
    d[0][11] = 0.63157877876946881815570249290;
    d[0][12] = -0.88990336451333310820698117400e-1;
    d[0][13] = 0.18148505520854727256656404962e2;
    d[0][14] = -0.91946323924783554000451984436e1;
    d[0][15] = -0.44360363875948939664310572000e1;

    d[1][0] = 0.10427508642579134603413151009e2;
    d[1][5] = 0.24228349177525818288430175319e3;
    d[1][6] = 0.16520045171727028198505394887e3;
    d[1][7] = -0.37454675472269020279518312152e3;
    d[1][8] = -0.22113666853125306036270938578e2;
    d[1][9] = 0.77334326684722638389603898808e1;
    d[1][10] = -0.30674084731089398182061213626e2;
    d[1][11] = -0.93321305264302278729567221706e1;
    d[1][12] = 0.15697238121770843886131091075e2;
    d[1][13] = -0.31139403219565177677282850411e2;
    d[1][14] = -0.93529243588444783865713862664e1;
    d[1][15] = 0.35816841486394083752465898540e2;

    d[2][0] = 0.19985053242002433820987653617e2;
    d[2][5] = -0.38703730874935176555105901742e3;
    d[2][6] = -0.18917813819516756882830838328e3;
    d[2][7] = 0.52780815920542364900561016686e3;
    d[2][8] = -0.11573902539959630126141871134e2;
    d[2][9] = 0.68812326946963000169666922661e1;
    d[2][10] = -0.10006050966910838403183860980e1;
    d[2][11] = 0.77771377980534432092869265740;
    d[2][12] = -0.27782057523535084065932004339e1;
    d[2][13] = -0.60196695231264120758267380846e2;
    d[2][14] = 0.84320405506677161018159903784e2;
    d[2][15] = 0.11992291136182789328035130030e2;

    d[3][0] = -0.25693933462703749003312586129e2;
    d[3][5] = -0.15418974869023643374053993627e3;
    d[3][6] = -0.23152937917604549567536039109e3;
    d[3][7] = 0.35763911791061412378285349910e3;
    d[3][8] = 0.93405324183624310003907691704e2;
    d[3][9] = -0.37458323136451633156875139351e2;
    d[3][10] = 0.10409964950896230045147246184e3;
    d[3][11] = 0.29840293426660503123344363579e2;
    d[3][12] = -0.43533456590011143754432175058e2;
    d[3][13] = 0.96324553959188282948394950600e2;
    d[3][14] = -0.39177261675615439165231486172e2;
    d[3][15] = -0.14972683625798562581422125276e3;
    d
};

/// Hairer's step-size control: the safety factor, and the largest factors by which a step
/// may shrink and grow.
const SAFETY: f64 = 0.9;
const MOST_SHRINK: f64 = 1.0 / 0.333;
const MOST_GROWTH: f64 = 6.0;

/// The tolerances of an adaptive step: each component's local error is held below
/// `atol + rtol·|y|` (in the root-mean-square norm over the components).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerances {
    /// The relative tolerance.
    pub rtol: f64,
    /// The absolute tolerance.
    pub atol: f64,
}

/// The step size fell below what `f64` resolves at this time: the solution is singular or
/// has left every scale the tolerances allow.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("DOP853's step size fell to {h:e} at t = {t}: the solution is singular there")]
pub struct StepSizeUnderflow {
    /// Where.
    pub t: f64,
    /// The step size it came to.
    pub h: f64,
}

/// What DOP853 counts of its work.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepCounts {
    /// Steps accepted.
    pub accepted: u64,
    /// Steps rejected (and tried again shorter).
    pub rejected: u64,
    /// Evaluations of the vector field.
    pub evaluations: u64,
}

/// DOP853 integrating `ẏ = f(t, y)` of dimension `N` from a start towards a bound it never
/// steps beyond (see the module documentation).
#[derive(Debug, Clone)]
pub struct Dop853<const N: usize> {
    tolerances: Tolerances,
    t_bound: f64,
    /// The end of the last accepted step, the solution and its derivative there.
    t: f64,
    y: SVector<f64, N>,
    f: SVector<f64, N>,
    /// The step to try next.
    h: f64,
    rejected_last: bool,
    /// The last accepted step, `[t_start, t_start + length]`, and its dense output's
    /// coefficients.
    t_start: f64,
    length: f64,
    cont: [SVector<f64, N>; 8],
    counts: StepCounts,
}

impl<const N: usize> Dop853<N> {
    /// Starts at `(t0, y0)`, with Hairer's estimate of a first step, to integrate up to
    /// `t_bound > t0` at most.
    pub fn new<F: VectorField<N>>(
        field: &F,
        t0: f64,
        y0: SVector<f64, N>,
        tolerances: Tolerances,
        t_bound: f64,
    ) -> Self {
        let mut solver = Self {
            tolerances,
            t_bound,
            t: t0,
            y: y0,
            f: SVector::zeros(),
            h: 0.0,
            rejected_last: false,
            t_start: t0,
            length: 0.0,
            cont: [SVector::zeros(); 8],
            counts: StepCounts::default(),
        };
        solver.restart(field, t0, y0);
        solver.h = solver.first_step(field);
        solver
    }

    /// Starts again at `(t, y)`, a state set from outside (the tangent vectors renormalised),
    /// keeping the step size it had come to.
    pub fn restart<F: VectorField<N>>(&mut self, field: &F, t: f64, y: SVector<f64, N>) {
        self.t = t;
        self.y = y;
        self.f = field.eval(t, &y);
        self.counts.evaluations += 1;
        self.t_start = t;
        self.length = 0.0;
        self.cont = [SVector::zeros(); 8];
        self.cont[0] = y;
        self.rejected_last = false;
    }

    /// The end of the last accepted step.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The solution at [`Dop853::t`].
    pub fn y(&self) -> &SVector<f64, N> {
        &self.y
    }

    /// What it has done so far.
    pub fn counts(&self) -> StepCounts {
        self.counts
    }

    /// The weights `1 / (atol + rtol·max(|a|, |b|))` of the error norm.
    fn scale(&self, a: &SVector<f64, N>, b: &SVector<f64, N>) -> SVector<f64, N> {
        a.zip_map(b, |a, b| {
            1.0 / (self.tolerances.atol + self.tolerances.rtol * a.abs().max(b.abs()))
        })
    }

    /// Hairer's first step (`hinit` of `dop853.f`): an explicit Euler step of size `h`
    /// compared with the second derivative it implies, for a local error of order 8 near the
    /// tolerance.
    fn first_step<F: VectorField<N>>(&mut self, field: &F) -> f64 {
        let most = self.t_bound - self.t;
        let sk = self.scale(&self.y, &self.y);
        let dnf = self.f.component_mul(&sk).norm_squared();
        let dny = self.y.component_mul(&sk).norm_squared();
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(most);
        let y1 = self.y + self.f * h;
        let f1 = field.eval(self.t + h, &y1);
        self.counts.evaluations += 1;
        let der2 = (f1 - self.f).component_mul(&sk).norm() / h;
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 8.0)
        };
        (100.0 * h).min(h1).min(most)
    }

    /// Takes one accepted step (trying shorter ones as long as the error estimate rejects
    /// them), not beyond the bound, and prepares its dense output. Nothing is done once the
    /// bound is reached.
    pub fn step<F: VectorField<N>>(&mut self, field: &F) -> Result<(), StepSizeUnderflow> {
        if self.t >= self.t_bound {
            return Ok(());
        }
        let mut k = [SVector::<f64, N>::zeros(); ALL_STAGES];
        loop {
            let mut h = self.h;
            if self.t + 1.01 * h >= self.t_bound {
                h = self.t_bound - self.t;
            }
            if h <= 1e-14 * self.t.abs().max(1.0) {
                return Err(StepSizeUnderflow { t: self.t, h });
            }
            k[0] = self.f;
            for i in 1..STAGES {
                k[i] = field.eval(self.t + C[i] * h, &self.stage_state(&k, i, h));
            }
            self.counts.evaluations += STAGES as u64 - 1;
            let increment = combination(&A[12][..STAGES], &k);
            let y_new = self.y + increment * h;
            let sk = self.scale(&self.y, &y_new);
            let err5 = combination(&E5, &k).component_mul(&sk).norm_squared();
            let err3 = combination(&E3, &k).component_mul(&sk).norm_squared();
            // Hairer's DENO, 1 where both estimates vanish (the error is then 0, not 0/0).
            let denominator = match err5 + 0.01 * err3 {
                positive if positive > 0.0 => positive,
                _ => 1.0,
            };
            let err = h * err5 * (1.0 / (N as f64 * denominator)).sqrt();
            if !err.is_finite() {
                // Not a number to control with: the stages left every scale; try far shorter.
                self.h = 0.1 * h;
                self.rejected_last = true;
                self.counts.rejected += 1;
                continue;
            }
            let fac11 = err.powf(1.0 / 8.0);
            if err > 1.0 {
                self.h = h / MOST_SHRINK.min(fac11 / SAFETY);
                self.rejected_last = true;
                self.counts.rejected += 1;
                continue;
            }
            // Accepted.
            let t_new = self.t + h;
            k[12] = field.eval(t_new, &y_new);
            for i in 13..ALL_STAGES {
                k[i] = field.eval(self.t + C[i] * h, &self.stage_state(&k, i, h));
            }
            self.counts.evaluations += 4;
            let ydiff = y_new - self.y;
            let bspl = k[0] * h - ydiff;
            self.cont[0] = self.y;
            self.cont[1] = ydiff;
            self.cont[2] = bspl;
            self.cont[3] = ydiff - k[12] * h - bspl;
            for (i, row) in D.iter().enumerate() {
                self.cont[4 + i] = combination(row, &k) * h;
            }
            self.t_start = self.t;
            self.length = h;
            let fac = (fac11 / SAFETY).clamp(1.0 / MOST_GROWTH, MOST_SHRINK);
            let mut h_new = h / fac;
            if self.rejected_last {
                h_new = h_new.min(h);
            }
            self.rejected_last = false;
            self.h = h_new;
            self.t = t_new;
            self.y = y_new;
            self.f = k[12];
            self.counts.accepted += 1;
            return Ok(());
        }
    }

    /// `y + h·Σ_{j<i} a_ij k_j`, the state at which stage `i` is evaluated.
    #[inline]
    fn stage_state(&self, k: &[SVector<f64, N>; ALL_STAGES], i: usize, h: f64) -> SVector<f64, N> {
        self.y + combination(&A[i][..i], k) * h
    }

    /// The dense output at `t` inside the last accepted step (to rounding; at its start
    /// before any step): Hairer's `contd8`, of order 7.
    pub fn dense(&self, t: f64) -> SVector<f64, N> {
        if self.length == 0.0 {
            return self.cont[0];
        }
        let s = (t - self.t_start) / self.length;
        let s1 = 1.0 - s;
        let c = &self.cont;
        let higher = c[4] + (c[5] + (c[6] + c[7] * s) * s1) * s;
        c[0] + (c[1] + (c[2] + (c[3] + higher * s1) * s) * s1) * s
    }

    /// The solution at `t` (at least the end of the last accepted step's start): steps until a
    /// step covers `t`, then the dense output there — or the step's end itself when `t` is it.
    pub fn solution_at<F: VectorField<N>>(
        &mut self,
        field: &F,
        t: f64,
    ) -> Result<SVector<f64, N>, StepSizeUnderflow> {
        while self.t < t && self.t < self.t_bound {
            self.step(field)?;
        }
        Ok(if t == self.t { self.y } else { self.dense(t) })
    }
}

/// `Σ_j w_j k_j` over the weights given.
#[inline]
fn combination<const N: usize>(weights: &[f64], k: &[SVector<f64, N>]) -> SVector<f64, N> {
    let mut sum = SVector::<f64, N>::zeros();
    for (w, kj) in weights.iter().zip(k) {
        if *w != 0.0 {
            sum += kj * *w;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// The harmonic oscillator `ẍ = −x`, solved exactly by `(cos t, −sin t)`.
    fn oscillator(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -y[0])
    }

    fn exact(t: f64) -> Vector2<f64> {
        Vector2::new(t.cos(), -t.sin())
    }

    fn tolerances(tol: f64) -> Tolerances {
        Tolerances {
            rtol: tol,
            atol: tol,
        }
    }

    #[test]
    fn the_coefficients_are_consistent() {
        // Each row of a sums to its node, the weights to 1, the error estimators to 0.
        for (i, row) in A.iter().enumerate() {
            let sum: f64 = row.iter().sum();
            assert!(
                (sum - C[i]).abs() < 1e-12,
                "row {i}: {sum} against {}",
                C[i]
            );
        }
        assert!((E5.iter().sum::<f64>()).abs() < 1e-12);
        assert!((E3.iter().sum::<f64>()).abs() < 1e-12);
    }

    /// Fixed steps of length `h` (the bound at each step's end, the control left out): the
    /// error at t = 10.
    fn fixed_step_error(h: f64) -> f64 {
        let n = (10.0 / h).round() as usize;
        let mut y = Vector2::new(1.0, 0.0);
        for i in 0..n {
            let t = i as f64 * h;
            let mut solver = Dop853::new(&oscillator, t, y, tolerances(1.0), t + h);
            solver.h = h;
            solver.step(&oscillator).unwrap();
            y = *solver.y();
        }
        (y - exact(10.0)).norm()
    }

    #[test]
    fn the_method_is_of_order_eight() {
        let ratio = fixed_step_error(0.5) / fixed_step_error(0.25);
        let order = ratio.log2();
        assert!((order - 8.0).abs() < 0.5, "observed order {order}");
    }

    #[test]
    fn the_global_error_falls_with_the_tolerance_and_stays_near_it() {
        let mut last = f64::INFINITY;
        for tol in [1e-6, 1e-8, 1e-10, 1e-12] {
            let mut solver = Dop853::new(
                &oscillator,
                0.0,
                Vector2::new(1.0, 0.0),
                tolerances(tol),
                100.0,
            );
            let y = solver.solution_at(&oscillator, 100.0).unwrap();
            let error = (y - exact(100.0)).norm();
            assert!(error < last / 10.0, "tol {tol:e}: {error:e} after {last:e}");
            assert!(error < 1e3 * tol, "tol {tol:e}: error {error:e}");
            last = error;
        }
    }

    #[test]
    fn the_dense_output_is_of_order_seven_and_as_good_as_the_steps() {
        // Inside one step of length h the dense output's error falls as h⁸ (local order 7 + 1).
        let worst_inside = |h: f64| {
            let mut solver =
                Dop853::new(&oscillator, 0.0, Vector2::new(1.0, 0.0), tolerances(1.0), h);
            solver.h = h;
            solver.step(&oscillator).unwrap();
            (1..10)
                .map(|j| {
                    let t = h * j as f64 / 10.0;
                    (solver.dense(t) - exact(t)).norm()
                })
                .fold(0.0, f64::max)
        };
        let order = (worst_inside(0.8) / worst_inside(0.4)).log2();
        assert!((order - 8.0).abs() < 0.6, "observed local order {order}");
        // Over a long run at a tight tolerance, between the steps as at them.
        let mut solver = Dop853::new(
            &oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            tolerances(1e-12),
            100.0,
        );
        let mut worst: f64 = 0.0;
        let mut t: f64 = 0.0;
        while t < 100.0 {
            t = (t + 0.0137).min(100.0);
            let y = solver.solution_at(&oscillator, t).unwrap();
            worst = worst.max((y - exact(t)).norm());
        }
        assert!(worst < 1e-10, "worst dense error {worst:e}");
    }

    #[test]
    fn it_never_steps_beyond_its_bound() {
        let mut solver = Dop853::new(
            &oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            tolerances(1e-6),
            3.3,
        );
        while solver.t() < 3.3 {
            solver.step(&oscillator).unwrap();
            assert!(solver.t() <= 3.3);
        }
        assert_eq!(solver.t(), 3.3);
        let before = solver.counts();
        solver.step(&oscillator).unwrap();
        assert_eq!(solver.counts(), before);
    }

    #[test]
    fn it_counts_every_evaluation_of_the_field_and_every_step() {
        // A field that counts its own calls: the solver's count is the same number through
        // the start (with its first-step estimate), rejected and accepted steps, and a restart.
        let calls = std::cell::Cell::new(0u64);
        let field = |_t: f64, y: &Vector2<f64>| {
            calls.set(calls.get() + 1);
            Vector2::new(y[1], -y[0])
        };
        let mut solver = Dop853::new(&field, 0.0, Vector2::new(1.0, 0.0), tolerances(1e-10), 9.0);
        assert_eq!(solver.counts().evaluations, calls.get());
        assert_eq!(
            calls.get(),
            2,
            "the start's derivative and the first step's estimate"
        );
        // A first step far too long: rejected, then shorter ones until one is accepted.
        solver.h = 4.0;
        solver.step(&field).unwrap();
        let counts = solver.counts();
        assert!(counts.rejected >= 1, "{counts:?}");
        assert_eq!((counts.accepted, counts.evaluations), (1, calls.get()));
        solver.restart(&field, solver.t(), *solver.y());
        assert_eq!(solver.counts().evaluations, calls.get());
        let mut steps = 1;
        while solver.t() < 9.0 {
            solver.step(&field).unwrap();
            steps += 1;
        }
        let counts = solver.counts();
        assert_eq!((counts.accepted, counts.evaluations), (steps, calls.get()));
        // Each attempt evaluates its 11 new stages, an accepted one 4 more (the derivative at
        // its end and the dense output's 3 stages); the start 2, the restart 1: so the
        // rejections are counted as they happened.
        assert_eq!(
            counts.evaluations,
            3 + 11 * (counts.accepted + counts.rejected) + 4 * counts.accepted,
            "{counts:?}"
        );
    }

    /// HINIT of Hairer's dop853.f, as written there (norms over `sk = atol + rtol·|y0|`, its
    /// branches for a vanishing derivative or state): the first step from `(t0, y0)`.
    fn hinit(
        field: &dyn Fn(f64, &Vector2<f64>) -> Vector2<f64>,
        t0: f64,
        y0: Vector2<f64>,
        tol: Tolerances,
        t_bound: f64,
    ) -> f64 {
        let hmax = t_bound - t0;
        let f0 = field(t0, &y0);
        let sk = y0.map(|y| tol.atol + tol.rtol * y.abs());
        let dnf: f64 = (0..2).map(|i| (f0[i] / sk[i]).powi(2)).sum();
        let dny: f64 = (0..2).map(|i| (y0[i] / sk[i]).powi(2)).sum();
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(hmax);
        let f1 = field(t0 + h, &(y0 + h * f0));
        let der2 = (0..2)
            .map(|i| ((f1[i] - f0[i]) / sk[i]).powi(2))
            .sum::<f64>()
            .sqrt()
            / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 8.0)
        };
        (100.0 * h).min(h1).min(hmax)
    }

    #[test]
    fn the_error_weights_and_the_first_step_are_hairers() {
        // Away from |y| = 1, rtol = atol and t = 0, where `rtol·|y|` and `rtol/|y|`, or the
        // room left to the bound and the bound itself, agree.
        let tol = Tolerances {
            rtol: 1e-6,
            atol: 1e-9,
        };
        let y0 = Vector2::new(300.0, -0.5);
        let solver = Dop853::new(&oscillator, 2.0, y0, tol, 100.0);
        let weights = solver.scale(&Vector2::new(2.0, -7.0), &Vector2::new(-5.0, 3.0));
        assert_eq!(
            weights,
            Vector2::new(1.0 / (1e-9 + 1e-6 * 5.0), 1.0 / (1e-9 + 1e-6 * 7.0))
        );
        let constant = |_t: f64, _y: &Vector2<f64>| Vector2::new(1.0, -2.0);
        let still = |_t: f64, _y: &Vector2<f64>| Vector2::zeros();
        // Its derivative's change over the Euler step (HINIT's `der2`, taken at t0 + h)
        // outweighs the derivative itself.
        let fast = |t: f64, y: &Vector2<f64>| Vector2::new((1000.0 * t).sin(), y[0]);
        // Nonlinear in the state: the Euler step's direction (y0 + h·f0, not y0 − h·f0)
        // changes the derivative's change, where for a linear field only its sign flips.
        let square = |_t: f64, y: &Vector2<f64>| Vector2::new(y[0] * y[0], -y[1]);
        type Field = fn(f64, &Vector2<f64>) -> Vector2<f64>;
        let cases: [(&str, Field, Vector2<f64>, f64); 6] = [
            ("the oscillator", oscillator, y0, 100.0),
            ("the oscillator near its bound", oscillator, y0, 2.0 + 1e-4),
            (
                "a constant field from 0 (no state to scale)",
                constant,
                Vector2::zeros(),
                100.0,
            ),
            (
                "a field that vanishes (no derivative)",
                still,
                Vector2::new(1.0, 1.0),
                100.0,
            ),
            (
                "a field that varies fast in time",
                fast,
                Vector2::new(1.0, 1.0),
                100.0,
            ),
            (
                "a field nonlinear in the state",
                square,
                Vector2::new(1.0, 1.0),
                100.0,
            ),
        ];
        for (case, field, y0, t_bound) in cases {
            let solver = Dop853::new(&field, 2.0, y0, tol, t_bound);
            let expected = hinit(&field, 2.0, y0, tol, t_bound);
            assert!(
                (solver.h - expected).abs() <= 1e-12 * expected,
                "{case}: {} against HINIT's {expected}",
                solver.h
            );
        }
    }

    #[test]
    fn a_try_whose_error_is_not_a_number_is_rejected_for_a_tenth_of_it() {
        // ẏ = 1, but the field is not a number past t = 1.5: a try of 4 reaches there in its
        // stages, is rejected, and the next try is 0.4, inside, and accepted.
        let field = |t: f64, _y: &nalgebra::Vector1<f64>| {
            nalgebra::Vector1::new(if t > 1.5 { f64::NAN } else { 1.0 })
        };
        let mut solver = Dop853::new(
            &field,
            0.0,
            nalgebra::Vector1::new(0.0),
            tolerances(1e-8),
            10.0,
        );
        solver.h = 4.0;
        solver.step(&field).unwrap();
        let counts = solver.counts();
        assert_eq!((counts.accepted, counts.rejected), (1, 1), "{counts:?}");
        assert_eq!(solver.t(), 0.1 * 4.0);
        assert!((solver.y()[0] - 0.4).abs() < 1e-15, "{}", solver.y());
    }

    #[test]
    fn a_field_that_vanishes_is_stepped_over_with_steps_that_grow() {
        // ẏ = 0: every stage is zero, so both error estimates are exactly zero, the error is
        // 0 (not 0/0), each step is accepted and the next is the growth bound's 6 times longer.
        let still = |_t: f64, _y: &Vector2<f64>| Vector2::zeros();
        let y0 = Vector2::new(0.5, -2.0);
        let mut solver = Dop853::new(&still, 0.0, y0, tolerances(1e-10), 1e6);
        let mut last = 0.0;
        for _ in 0..5 {
            let before = solver.t();
            solver.step(&still).unwrap();
            let h = solver.t() - before;
            if last > 0.0 {
                assert!((h / last - 6.0).abs() < 1e-12, "{h} after {last}");
            }
            last = h;
        }
        assert_eq!(*solver.y(), y0);
        assert_eq!((solver.counts().accepted, solver.counts().rejected), (5, 0));
    }

    #[test]
    fn the_solution_where_it_already_is_takes_no_step() {
        let mut solver = Dop853::new(
            &oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            tolerances(1e-10),
            2.0,
        );
        solver.step(&oscillator).unwrap();
        let (t, y, counts) = (solver.t(), *solver.y(), solver.counts());
        assert_eq!(solver.solution_at(&oscillator, t).unwrap(), y);
        assert_eq!(solver.counts(), counts);
        // At the bound, and past it: nothing more to step (the last step's dense output).
        let at_bound = solver.solution_at(&oscillator, 2.0).unwrap();
        let counts = solver.counts();
        assert_eq!(solver.t(), 2.0);
        assert!((at_bound - exact(2.0)).amax() < 1e-9);
        solver.solution_at(&oscillator, 2.5).unwrap();
        assert_eq!(solver.counts(), counts);
    }

    #[test]
    fn a_singular_solution_is_an_error_at_the_step_size_bound_not_a_hang() {
        // ẏ = y², y(t0) = 1: y = 1/(t0 + 1 − t), singular at t0 + 1. The steps shrink
        // towards the singularity until one is at most 1e-14·max(|t|, 1): there it stops,
        // with a step between a tenth of that and that (a rejection shortens a step by a
        // factor of 3.003 at most, or of 10 where the stages overflow). From t0 = 0, where
        // the bound is 1e-14, and from t0 = 1000, where it is 1e-11.
        let blowup = |_t: f64, y: &nalgebra::Vector1<f64>| nalgebra::Vector1::new(y[0] * y[0]);
        for t0 in [0.0, 1000.0] {
            let mut solver = Dop853::new(
                &blowup,
                t0,
                nalgebra::Vector1::new(1.0),
                tolerances(1e-10),
                t0 + 2.0,
            );
            let e = solver.solution_at(&blowup, t0 + 2.0).unwrap_err();
            assert!(e.t > t0 + 0.99 && e.t < t0 + 1.001, "{e}");
            let bound = 1e-14 * e.t.max(1.0);
            assert!(e.h <= bound && e.h > 0.1 * bound, "{e}: against {bound:e}");
        }
    }

    /// What Hairer's `dop853.f` does on one problem (`tests/reference/hairer_dop853.py`
    /// prints it, from SciPy 1.16.3, the last SciPy that runs Hairer's Fortran).
    struct HairersSteps<const N: usize> {
        /// NSTEP, NACCPT and NREJCT (the rejections after the first acceptance).
        tried: u64,
        accepted: u64,
        rejected_after_the_first_acceptance: u64,
        /// NFCN: evaluations, without the dense output's three stages a step (computed only
        /// when dense output is asked for).
        evaluations: u64,
        /// The ends of the first eight accepted steps.
        first_ends: [f64; 8],
        /// The state at the end.
        end: [f64; N],
    }

    /// Integrates like `dop853.f`, from 0 to `t_end`, and checks that the same steps are
    /// taken: the first eight step ends to `ε / rtol` relative, the step counts exactly, the
    /// final state to 1e-9. (The error estimate is a combination of the stages that cancels to
    /// about `rtol` of them, so a summation order other than Fortran's changes it by about
    /// `ε / rtol` relative, and the step, its eighth root, by less; a different controller
    /// changes the steps by percents.)
    fn takes_hairers_steps<const N: usize, F: VectorField<N>>(
        name: &str,
        field: &F,
        y0: [f64; N],
        t_end: f64,
        tolerances: Tolerances,
        hairer: HairersSteps<N>,
    ) {
        let mut solver = Dop853::new(field, 0.0, SVector::from(y0), tolerances, t_end);
        let mut ends = Vec::new();
        solver.step(field).unwrap();
        let rejected_before_the_first_acceptance = solver.counts().rejected;
        ends.push(solver.t());
        while solver.t() < t_end {
            solver.step(field).unwrap();
            ends.push(solver.t());
        }
        for (k, (ours, theirs)) in ends.iter().zip(hairer.first_ends).enumerate() {
            assert!(
                (ours - theirs).abs() <= f64::EPSILON / tolerances.rtol * theirs,
                "{name}: step {} ends at {ours}, Hairer's at {theirs}",
                k + 1
            );
        }
        let counts = solver.counts();
        assert_eq!(
            (
                counts.accepted + counts.rejected,
                counts.accepted,
                counts.rejected - rejected_before_the_first_acceptance
            ),
            (
                hairer.tried,
                hairer.accepted,
                hairer.rejected_after_the_first_acceptance
            ),
            "{name}: (tried, accepted, rejected after the first acceptance)"
        );
        // Ours: the start's derivative, HINIT's Euler step, 11 stages a try, the step's end
        // and the dense output's three a step; dop853.f counts 2 for the first two.
        assert_eq!(
            counts.evaluations,
            hairer.evaluations + 3 * hairer.accepted,
            "{name}: evaluations"
        );
        let theirs = SVector::from(hairer.end);
        assert!(
            (solver.y() - theirs).amax() <= 1e-9 * theirs.amax(),
            "{name}: ends at {}, Hairer's code at {theirs}",
            solver.y()
        );
    }

    #[test]
    fn it_takes_hairers_steps() {
        // The restricted three-body problem's periodic orbit: rejections all along.
        const MU: f64 = 0.012277471;
        let arenstorf = |_t: f64, y: &nalgebra::Vector4<f64>| {
            let mup = 1.0 - MU;
            let d1 = ((y[0] + MU).powi(2) + y[1] * y[1]).powf(1.5);
            let d2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
            nalgebra::Vector4::new(
                y[2],
                y[3],
                y[0] + 2.0 * y[3] - mup * (y[0] + MU) / d1 - MU * (y[0] - mup) / d2,
                y[1] - 2.0 * y[2] - mup * y[1] / d1 - MU * y[1] / d2,
            )
        };
        takes_hairers_steps(
            "Arenstorf",
            &arenstorf,
            [0.994, 0.0, 0.0, -2.00158510637908252240537862224],
            17.0652165601579625588917206249,
            tolerances(1e-7),
            HairersSteps {
                tried: 116,
                accepted: 83,
                rejected_after_the_first_acceptance: 32,
                evaluations: 1361,
                first_ends: [
                    0.0016062465141270465,
                    0.0030982751353369874,
                    0.005311683155711354,
                    0.007463506217802512,
                    0.010582696586298585,
                    0.014901055747152997,
                    0.020794105125636935,
                    0.0286121918880621,
                ],
                end: [
                    0.9940016115886628,
                    4.0977101750231705e-06,
                    0.0006714465242376177,
                    -2.001333790963211,
                ],
            },
        );
        // Van der Pol's oscillator at μ = 5: the step follows the relaxation.
        let van_der_pol =
            |_t: f64, y: &Vector2<f64>| Vector2::new(y[1], 5.0 * (1.0 - y[0] * y[0]) * y[1] - y[0]);
        takes_hairers_steps(
            "Van der Pol",
            &van_der_pol,
            [2.0, 0.0],
            20.0,
            tolerances(1e-6),
            HairersSteps {
                tried: 119,
                accepted: 93,
                rejected_after_the_first_acceptance: 26,
                evaluations: 1404,
                first_ends: [
                    0.065365177118947,
                    0.154664428072669,
                    0.2504955282734751,
                    0.3630234621340559,
                    0.49775961536623264,
                    0.6641703271183597,
                    0.8748117137656595,
                    1.1368179362347781,
                ],
                end: [-1.6012975142783283, 0.198326661631613],
            },
        );
        // The harmonic oscillator at a tight tolerance: the growth bound and no rejection.
        takes_hairers_steps(
            "the oscillator",
            &oscillator,
            [1.0, 0.0],
            9.0,
            Tolerances {
                rtol: 1e-10,
                atol: 1e-12,
            },
            HairersSteps {
                tried: 30,
                accepted: 30,
                rejected_after_the_first_acceptance: 0,
                evaluations: 362,
                first_ends: [
                    0.009900990099009901,
                    0.06930693069306931,
                    0.40314643249640214,
                    0.7368828287780549,
                    1.062961034555186,
                    1.3828198724322869,
                    1.6971127109866897,
                    2.0029910889954743,
                ],
                end: [-0.9111302618509483, -0.41211848529810646],
            },
        );
    }
}
