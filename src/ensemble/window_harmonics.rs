//! The harmonic amplitudes of the lanes' runs over their steady windows' whole roll cycles,
//! summed as the lanes step: the trapezoidal sums of `x·e^{−iΩt}`, `φ·e^{−iΩt/2}` and `x`
//! that [`crate::analysis::harmonics`] takes over the plain path's points — every step and
//! every section from the section that opens the window to the one that closes it.
//!
//! A lane's sums are open from the window's first section to its last: the section path
//! opens them ([`WindowSums::open`]), adds the sections between ([`WindowSums::section`]) and
//! closes them ([`WindowSums::close`]), and each step between adds its trapezoid
//! ([`WindowSums::step`]) with the forcing phase `Ω t` the lane
//! already carries and the half phase `Ω t / 2` turned on by the step's half turn (computed
//! afresh whenever the forcing phase is). Outside the windows, nothing is done.

use crate::analysis::Harmonics;
use crate::model::{State, PHI, X};
use nalgebra::Complex;

/// The five integrands at a point: `x cos Ωt`, `x sin Ωt`, `φ cos(Ωt/2)`, `φ sin(Ωt/2)`, `x`.
type Integrands = [f64; 5];

/// Each lane's sums, in arrays across the lanes (see the module documentation). Every lane's
/// last point and half phase follow its steps, open or not, so that a step's pass over the
/// lanes has no branch; a closed lane's trapezoids weigh nothing.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WindowSums<const L: usize> {
    /// 1 where the lane's sums are open, 0 where not: the weight of its trapezoids.
    open: [f64; L],
    /// How many are open.
    open_lanes: usize,
    /// The time of the last point, and its integrands.
    t_last: [f64; L],
    last: [[f64; L]; 5],
    /// `sin` and `cos` of the half phase `Ω t / 2` at the lane's time (the end of its last
    /// step, which the next step's half turn starts from).
    half_sin: [f64; L],
    half_cos: [f64; L],
    /// The sums so far, and the window's start.
    sums: [[f64; L]; 5],
    from: [f64; L],
}

impl<const L: usize> Default for WindowSums<L> {
    fn default() -> Self {
        Self {
            open: [0.0; L],
            open_lanes: 0,
            t_last: [0.0; L],
            last: [[0.0; L]; 5],
            half_sin: [0.0; L],
            half_cos: [1.0; L],
            sums: [[0.0; L]; 5],
            from: [0.0; L],
        }
    }
}

/// The integrands at a section `(t, y)` of a run forced at `omega`, its phases computed afresh.
fn section_integrands(omega: f64, t: f64, y: &State) -> Integrands {
    let (sin, cos) = (omega * t).sin_cos();
    let (half_sin, half_cos) = (0.5 * omega * t).sin_cos();
    [
        y[X] * cos,
        y[X] * sin,
        y[PHI] * half_cos,
        y[PHI] * half_sin,
        y[X],
    ]
}

impl<const L: usize> WindowSums<L> {
    /// Whether any lane's sums are open (else the steps need not be looked at).
    #[inline(always)]
    pub(crate) fn any_open(&self) -> bool {
        self.open_lanes > 0
    }

    /// Opens `lane`'s sums at its window's first section `(t, y)`, forced at `omega`, inside
    /// the step that starts at `t_step`.
    pub(crate) fn open(&mut self, lane: usize, omega: f64, t: f64, y: &State, t_step: f64) {
        if self.open[lane] == 0.0 {
            self.open_lanes += 1;
        }
        self.open[lane] = 1.0;
        (self.half_sin[lane], self.half_cos[lane]) = (0.5 * omega * t_step).sin_cos();
        self.set_last(lane, t, section_integrands(omega, t, y));
        for c in 0..5 {
            self.sums[c][lane] = 0.0;
        }
        self.from[lane] = t;
    }

    /// Adds `lane`'s section `(t, y)` inside its window, inside the step now coming: a point
    /// of the sums as every step's end is (the plain path's points).
    pub(crate) fn section(&mut self, lane: usize, omega: f64, t: f64, y: &State) {
        if self.open[lane] != 0.0 {
            self.add(lane, t, section_integrands(omega, t, y));
        }
    }

    /// Adds the trapezoids of the lanes' steps to `t_next` (the lanes' state `y` there, the
    /// forcing phase `forcing` there), the half phase turned by `half_turn` (`sin`, `cos` of
    /// `Ω h / 2`); where `fresh` says the forcing phase was computed afresh (`None`: nowhere),
    /// the half phase is computed afresh too, from the lanes' `omega`.
    #[inline(always)]
    pub(crate) fn step(
        &mut self,
        t_next: &[f64; L],
        y: &[[f64; L]; 4],
        forcing: (&[f64; L], &[f64; L]),
        half_turn: (&[f64; L], &[f64; L]),
        fresh: Option<&dyn Fn(usize) -> bool>,
        omega: &[f64; L],
    ) {
        for i in 0..L {
            let (s, c) = (self.half_sin[i], self.half_cos[i]);
            let (ts, tc) = (half_turn.0[i], half_turn.1[i]);
            self.half_sin[i] = s.mul_add(tc, c * ts);
            self.half_cos[i] = c.mul_add(tc, -(s * ts));
        }
        if let Some(fresh) = fresh {
            for i in 0..L {
                if fresh(i) {
                    (self.half_sin[i], self.half_cos[i]) = (0.5 * omega[i] * t_next[i]).sin_cos();
                }
            }
        }
        for i in 0..L {
            let (x, phi) = (y[0][i], y[2][i]);
            let point = [
                x * forcing.1[i],
                x * forcing.0[i],
                phi * self.half_cos[i],
                phi * self.half_sin[i],
                x,
            ];
            let weight = self.open[i] * 0.5 * (t_next[i] - self.t_last[i]);
            for c in 0..5 {
                self.sums[c][i] = (self.last[c][i] + point[c]).mul_add(weight, self.sums[c][i]);
                self.last[c][i] = point[c];
            }
            self.t_last[i] = t_next[i];
        }
    }

    /// `lane`'s last point.
    fn set_last(&mut self, lane: usize, t: f64, point: Integrands) {
        for c in 0..5 {
            self.last[c][lane] = point[c];
        }
        self.t_last[lane] = t;
    }

    /// `lane`'s trapezoid from its last point to `(t, point)`, which becomes its last.
    fn add(&mut self, lane: usize, t: f64, point: Integrands) {
        let weight = 0.5 * (t - self.t_last[lane]);
        for c in 0..5 {
            self.sums[c][lane] =
                (self.last[c][lane] + point[c]).mul_add(weight, self.sums[c][lane]);
        }
        self.set_last(lane, t, point);
    }

    /// Closes `lane`'s sums at its window's last section `(t, y)`, `periods` forcing periods
    /// after the first: its harmonics (`None` if its sums were not open).
    pub(crate) fn close(
        &mut self,
        lane: usize,
        omega: f64,
        t: f64,
        y: &State,
        periods: u64,
    ) -> Option<Harmonics> {
        if self.open[lane] == 0.0 {
            return None;
        }
        self.add(lane, t, section_integrands(omega, t, y));
        self.clear(lane);
        let [xc, xs, pc, ps, mean] = std::array::from_fn(|c| self.sums[c][lane]);
        Some(Harmonics::of_sums(
            Complex::new(xc, xs),
            Complex::new(pc, ps),
            mean,
            t - self.from[lane],
            periods,
        ))
    }

    /// Closes `lane`'s sums without a result (its run ended inside the window).
    pub(crate) fn clear(&mut self, lane: usize) {
        if self.open[lane] != 0.0 {
            self.open_lanes -= 1;
        }
        self.open[lane] = 0.0;
    }
}
