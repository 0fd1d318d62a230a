//! Periodic orbits of the forced model, followed through a parameter: the bifurcation
//! structure a sweep cannot show (unstable orbits, the exact jump points).
//!
//! [`Shooting`] finds an orbit of period `k` forcing periods as a fixed point of the `k`-th
//! stroboscopic map by Newton's method, with its monodromy matrix and Floquet multipliers
//! ([`PeriodicOrbit`]); [`continue_orbit`] follows it in a [`crate::Param`] by
//! pseudo-arclength continuation, locates its folds, flips (period doublings) and
//! Neimark–Sacker points, and switches at a flip onto the period-doubled branch
//! ([`Diagram`]).

pub(crate) mod branch;
pub(crate) mod orbit;

pub use branch::{
    continue_orbit, continue_orbit_observed, Bifurcation, BifurcationKind, Branch, BranchEnd,
    BranchPoint, Diagram, Settings, StartError, LOCATION_TOLERANCE,
};
pub use orbit::{
    floquet_multipliers, settled_exponent, settled_orbit, MapImage, PeriodicOrbit, Shooting,
    ShootingError,
};
