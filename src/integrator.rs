//! Time steppers for ordinary differential equations `ẏ = f(t, y)`.
//!
//! A [`VectorField`] is what gets integrated; a [`Stepper`] advances it. Callers drive a
//! stepper through [`Stepper::step`] (a step of the stepper's own choosing) and
//! [`Stepper::step_by`] (a step of a given length, to land exactly on an event time such as a
//! stroboscopic sample). The paper's classical fixed-step fourth-order Runge–Kutta is [`Rk4`];
//! an adaptive embedded pair or a batched ensemble stepper implements the same trait.

use nalgebra::SVector;

/// The right-hand side `f(t, y)` of a first-order system of dimension `D`.
pub trait VectorField<const D: usize> {
    /// `ẏ` at time `t` and state `y`.
    fn eval(&self, t: f64, y: &SVector<f64, D>) -> SVector<f64, D>;
}

impl<const D: usize, F> VectorField<D> for F
where
    F: Fn(f64, &SVector<f64, D>) -> SVector<f64, D>,
{
    fn eval(&self, t: f64, y: &SVector<f64, D>) -> SVector<f64, D> {
        self(t, y)
    }
}

/// Advances a [`VectorField`] in time.
pub trait Stepper {
    /// The step length the next call of [`Stepper::step`] will take.
    fn step_size(&self) -> f64;

    /// Advances `y` from `t` by one step of [`Stepper::step_size`]; returns the length taken.
    fn step<const D: usize, F: VectorField<D>>(
        &mut self,
        field: &F,
        t: f64,
        y: &mut SVector<f64, D>,
    ) -> f64 {
        let h = self.step_size();
        self.step_by(field, t, y, h);
        h
    }

    /// Advances `y` from `t` to exactly `t + h`.
    fn step_by<const D: usize, F: VectorField<D>>(
        &mut self,
        field: &F,
        t: f64,
        y: &mut SVector<f64, D>,
        h: f64,
    );
}

/// The classical fourth-order Runge–Kutta method with a fixed step, as the paper uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// The step length.
    pub dt: f64,
}

impl Rk4 {
    /// A stepper with step length `dt`.
    pub fn new(dt: f64) -> Self {
        Self { dt }
    }
}

impl Stepper for Rk4 {
    fn step_size(&self) -> f64 {
        self.dt
    }

    #[inline]
    fn step_by<const D: usize, F: VectorField<D>>(
        &mut self,
        field: &F,
        t: f64,
        y: &mut SVector<f64, D>,
        h: f64,
    ) {
        let half = 0.5 * h;
        let k1 = field.eval(t, y);
        let k2 = field.eval(t + half, &(*y + k1 * half));
        let k3 = field.eval(t + half, &(*y + k2 * half));
        let k4 = field.eval(t + h, &(*y + k3 * h));
        *y += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// The harmonic oscillator `ẍ = −x`, solved exactly by `(cos t, −sin t)`.
    fn oscillator(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -y[0])
    }

    fn error_at(t_end: f64, n: usize) -> f64 {
        let dt = t_end / n as f64;
        let mut stepper = Rk4::new(dt);
        let mut y = Vector2::new(1.0, 0.0);
        for i in 0..n {
            stepper.step(&oscillator, i as f64 * dt, &mut y);
        }
        (y - Vector2::new(t_end.cos(), -t_end.sin())).norm()
    }

    #[test]
    fn rk4_is_fourth_order_on_the_harmonic_oscillator() {
        let coarse = error_at(10.0, 100);
        let fine = error_at(10.0, 200);
        let ratio = coarse / fine;
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }

    #[test]
    fn step_by_lands_on_the_requested_time() {
        let mut stepper = Rk4::new(0.1);
        let mut y = Vector2::new(1.0, 0.0);
        stepper.step_by(&oscillator, 0.0, &mut y, 0.05);
        assert!((y[0] - 0.05f64.cos()).abs() < 1e-10);
    }
}
