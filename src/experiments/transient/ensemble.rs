//! The initial conditions of a transient study: drawn uniformly in a box (seeded, so a study
//! is repeatable and its shards draw the same), a plane's grid as a basin's, or given.

use crate::experiments::basin::Axis;
use crate::experiments::{ExperimentError, ScanSetting};
use crate::model::{State, STATE_NAMES};
use crate::simulation::RunSpec;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt;

/// Where a transient study's trajectories start.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Ensemble {
    /// `n` states drawn uniformly in the box `base.initial ± spread` (per component), from
    /// the spec's seed (ChaCha8, so the draw is the same on every machine and version).
    Box {
        /// How many.
        n: usize,
        /// The box's half-widths in x, ẋ, φ, φ̇.
        spread: [f64; 4],
    },
    /// The grid of a plane of initial conditions, as a basin's (the other two coordinates
    /// from `base.initial`), row-major: v outer, u inner.
    Plane {
        /// The horizontal axis.
        u: Axis,
        /// The vertical axis.
        v: Axis,
    },
    /// Given states, in order.
    Given(Vec<[f64; 4]>),
}

impl fmt::Display for Ensemble {
    /// `uniform in a box ± (0.1, 0, 0.1, 0) around (0.2, 0.04, 0.1, 0.02)`-like words, short.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Ensemble::Box { spread, .. } => write!(
                f,
                "uniform in ± ({}, {}, {}, {})",
                spread[0], spread[1], spread[2], spread[3]
            ),
            Ensemble::Plane { u, v } => write!(
                f,
                "a {}×{} grid of ({}, {})",
                u.points,
                v.points,
                u.name(),
                v.name()
            ),
            Ensemble::Given(states) => write!(f, "{} given initial conditions", states.len()),
        }
    }
}

impl Ensemble {
    /// The initial states, drawn from `seed` for a box; the box and the plane checked.
    pub fn initials(&self, base: &RunSpec, seed: u64) -> Result<Vec<State>, ExperimentError> {
        match self {
            Ensemble::Box { n, spread } => {
                for (c, s) in spread.iter().enumerate() {
                    if !(s.is_finite() && *s >= 0.0) {
                        return Err(ExperimentError::setting(
                            ScanSetting::Option("spread"),
                            format!("{} = {s}", STATE_NAMES[c]),
                            "must be a finite half-width >= 0",
                        ));
                    }
                }
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                Ok((0..*n)
                    .map(|_| {
                        State::from_fn(|c, _| {
                            base.initial[c] + spread[c] * (2.0 * rng.random::<f64>() - 1.0)
                        })
                    })
                    .collect())
            }
            Ensemble::Plane { u, v } => {
                let plane = crate::experiments::basin::BasinSpec::new(*base, *u, *v);
                plane.validate()?;
                let (us, vs) = (u.values(), v.values());
                Ok(vs
                    .iter()
                    .flat_map(|&b| us.iter().map(move |&a| (a, b)))
                    .map(|(a, b)| plane.initial(a, b))
                    .collect())
            }
            Ensemble::Given(states) => Ok(states.iter().map(|s| State::from(*s)).collect()),
        }
    }
}
