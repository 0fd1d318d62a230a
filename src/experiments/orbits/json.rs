//! The JSON document of `pitchroll continue --json`: the parameter, the branches with their
//! points, the bifurcations.

use super::OrbitContinuationResult;
use crate::continuation::branch;
use nalgebra::Complex;

impl OrbitContinuationResult {
    /// The result as the JSON document of `--json`: the parameter, the branches with their
    /// points, the bifurcations.
    pub fn json(&self) -> JsonDiagram {
        let pair = |m: &Complex<f64>| [m.re, m.im];
        JsonDiagram {
            param: self.spec.param.name(),
            ship: self.spec.ship.as_ref().map(|ship| ship.name.clone()),
            from: self.spec.from,
            to: self.spec.to,
            complete: self.completeness.is_complete(),
            error: self.diagram.as_ref().err().cloned(),
            branches: self
                .branches()
                .iter()
                .map(|b| JsonBranch {
                    id: b.id,
                    period: b.period,
                    born_at: b.born_at,
                    ends: [b.ends.0.map(|e| e.to_string()), Some(b.ends.1.to_string())],
                    points: b
                        .points
                        .iter()
                        .map(|p| JsonPoint {
                            value: p.value,
                            state: p.orbit.point.into(),
                            a1: p.orbit.a1,
                            a2: p.orbit.a2,
                            stable: p.orbit.stable(),
                            max_abs_multiplier: p.orbit.max_abs_multiplier(),
                            multipliers: p.orbit.multipliers.map(|m| pair(&m)),
                        })
                        .collect(),
                })
                .collect(),
            bifurcations: self
                .bifurcations()
                .iter()
                .map(|f| JsonBifurcation {
                    kind: f.kind,
                    value: f.value,
                    branch: f.branch,
                    period: f.period,
                    state: f.orbit.point.into(),
                    a1: f.orbit.a1,
                    a2: f.orbit.a2,
                    multipliers: f.orbit.multipliers.map(|m| pair(&m)),
                })
                .collect(),
        }
    }
}

/// `--json`'s document (see [`OrbitContinuationResult::json`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JsonDiagram {
    /// The parameter's name.
    pub param: &'static str,
    /// The ship's name, for a ship's orbits (absent for the paper's pendulum).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ship: Option<String>,
    /// The start's end of the range.
    pub from: f64,
    /// The other end.
    pub to: f64,
    /// `false` when a stop cut the continuation short.
    pub complete: bool,
    /// Why the start found no orbit, if it did not.
    pub error: Option<String>,
    /// The branches.
    pub branches: Vec<JsonBranch>,
    /// The bifurcations.
    pub bifurcations: Vec<JsonBifurcation>,
}

/// A branch in [`JsonDiagram`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JsonBranch {
    /// Its index.
    pub id: usize,
    /// Its period, in forcing periods.
    pub period: u32,
    /// The bifurcation it was switched onto from.
    pub born_at: Option<usize>,
    /// How its two ends ended (the first `null` for a branch that starts at a flip).
    pub ends: [Option<String>; 2],
    /// Its points, in the order of the arclength.
    pub points: Vec<JsonPoint>,
}

/// A branch point in [`JsonBranch`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JsonPoint {
    /// The parameter's value.
    pub value: f64,
    /// The orbit's state `(x, ẋ, φ, φ̇)` at `t ≡ 0 (mod 2π/Ω)`.
    pub state: [f64; 4],
    /// Pitch amplitude over the orbit.
    pub a1: f64,
    /// Roll amplitude over the orbit.
    pub a2: f64,
    /// Every multiplier inside the unit circle.
    pub stable: bool,
    /// The largest modulus of the multipliers.
    pub max_abs_multiplier: f64,
    /// The Floquet multipliers `[re, im]`, largest modulus first.
    pub multipliers: [[f64; 2]; 4],
}

/// A bifurcation in [`JsonDiagram`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JsonBifurcation {
    /// `fold`, `flip` or `neimark-sacker`.
    pub kind: branch::BifurcationKind,
    /// The parameter's value there.
    pub value: f64,
    /// The branch it is on.
    pub branch: usize,
    /// That branch's period.
    pub period: u32,
    /// The orbit's state there.
    pub state: [f64; 4],
    /// Pitch amplitude of the orbit there.
    pub a1: f64,
    /// Roll amplitude of the orbit there.
    pub a2: f64,
    /// The Floquet multipliers `[re, im]`.
    pub multipliers: [[f64; 2]; 4],
}
