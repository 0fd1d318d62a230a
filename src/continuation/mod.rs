//! Periodic orbits of the forced model, followed through a parameter: the bifurcation
//! structure a sweep cannot show (unstable orbits, the exact jump points).
//!
//! [`orbit`] finds an orbit of period `k` forcing periods as a fixed point of the `k`-th
//! stroboscopic map by Newton's method, with its monodromy matrix and Floquet multipliers;
//! [`branch`] follows it in a [`crate::model::Param`] by pseudo-arclength continuation, locates
//! its folds, flips (period doublings) and Neimark–Sacker points, and switches at a flip onto
//! the period-doubled branch.

pub mod branch;
pub mod orbit;
