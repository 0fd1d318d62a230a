//! What the experiments scan and start from: a parameter over evenly spaced values
//! ([`ParamRange`], [`linspace`]) and labelled initial conditions ([`NamedIc`]).

use super::{ExperimentError, ScanSetting};
use crate::model::{Param, State, IC_A, IC_B, MAX_PARAMETER_VALUE};
use crate::simulation::{Run, RunSpec};
use std::fmt;
use std::str::FromStr;

/// The most values a parameter range may have.
pub const MAX_POINTS: usize = 10_000_000;

/// One parameter scanned over evenly spaced values: what sweeps, bifurcation diagrams and
/// every later scan share. Written `param:from:to:points` (`omega2:0.40:0.60:81`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamRange {
    /// The parameter varied.
    pub param: Param,
    /// The first value.
    pub from: f64,
    /// The last value.
    pub to: f64,
    /// The number of values, both ends included.
    pub points: usize,
}

impl ParamRange {
    /// `points` values of `param` from `from` to `to`.
    pub fn new(param: Param, from: f64, to: f64, points: usize) -> Self {
        Self {
            param,
            from,
            to,
            points,
        }
    }

    /// The values, in the order `from` → `to` (see [`linspace`]).
    pub fn values(&self) -> Vec<f64> {
        linspace(self.from, self.to, self.points)
    }

    /// The step between consecutive values, or `single` for a range of one value.
    pub fn spacing_or(&self, single: f64) -> f64 {
        if self.points > 1 {
            (self.to - self.from) / (self.points - 1) as f64
        } else {
            single
        }
    }

    /// Checks the range on its own and the runs of `base` at both ends (every value between
    /// two valid ends is valid: each parameter's domain is an interval), and returns the run
    /// at the first value, from which every point of the range is derived.
    pub fn check(&self, base: &RunSpec) -> Result<Run, ExperimentError> {
        for (setting, value) in [(ScanSetting::From, self.from), (ScanSetting::To, self.to)] {
            if !(value.is_finite() && value.abs() <= MAX_PARAMETER_VALUE) {
                return Err(ExperimentError::setting(
                    setting,
                    crate::work::number(value),
                    format!("must be a finite number of magnitude at most {MAX_PARAMETER_VALUE:e}"),
                ));
            }
        }
        if !(1..=MAX_POINTS).contains(&self.points) {
            return Err(ExperimentError::setting(
                ScanSetting::Points,
                self.points,
                format!("must be from 1 to {MAX_POINTS}"),
            ));
        }
        if self.points > 1 && self.from == self.to {
            return Err(ExperimentError::setting(
                ScanSetting::Points,
                self.points,
                format!(
                    "needs a range of two different ends, not {} to {}",
                    self.from, self.to
                ),
            ));
        }
        let at = |value| RunSpec {
            params: base.params.with(self.param, value),
            ..*base
        };
        at(self.to).validate()?;
        Ok(at(self.from).validate()?)
    }
}

impl fmt::Display for ParamRange {
    /// `omega2:0.4:0.6:81`, the form [`ParamRange::from_str`] reads.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}:{}",
            self.param, self.from, self.to, self.points
        )
    }
}

impl FromStr for ParamRange {
    type Err = String;

    /// Reads `param:from:to:points`, e.g. `omega2:0.40:0.60:81`.
    fn from_str(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let [param, from, to, points] = parts[..] else {
            return Err(format!(
                "expected param:from:to:points (e.g. omega2:0.40:0.60:81), got {text:?}"
            ));
        };
        let number = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| format!("{s:?} is not a number (in {text:?})"))
        };
        Ok(Self {
            param: param
                .parse()
                .map_err(|e: crate::model::UnknownParam| e.to_string())?,
            from: number(from)?,
            to: number(to)?,
            points: points
                .parse()
                .map_err(|_| format!("{points:?} is not a count of points (in {text:?})"))?,
        })
    }
}

/// A labelled initial condition.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NamedIc {
    /// The label used in output (`A`, `B`, …).
    pub label: String,
    /// The state `(x, ẋ, φ, φ̇)` at `t = 0`.
    pub state: State,
}

impl NamedIc {
    /// A labelled initial condition.
    pub fn new(label: impl Into<String>, state: [f64; 4]) -> Self {
        Self {
            label: label.into(),
            state: State::from(state),
        }
    }

    /// The paper's two initial conditions, A and B.
    pub fn paper() -> Vec<NamedIc> {
        vec![NamedIc::new("A", IC_A), NamedIc::new("B", IC_B)]
    }

    /// Labels `A`, `B`, … for initial conditions given without names; the paper's A and B
    /// when none are given.
    pub fn labelled(ics: &[[f64; 4]]) -> Vec<NamedIc> {
        if ics.is_empty() {
            return NamedIc::paper();
        }
        ics.iter()
            .enumerate()
            .map(|(i, ic)| NamedIc::new(char::from(b'A' + (i % 26) as u8).to_string(), *ic))
            .collect()
    }
}

/// `n` evenly spaced values from `from` to `to`, both included (`n = 1` gives `from`).
///
/// Each value is rounded to 12 significant digits, so that grids like 0.40, 0.405, … are
/// written (and run) as such rather than as 0.40500000000000003.
pub fn linspace(from: f64, to: f64, n: usize) -> Vec<f64> {
    let round = |v: f64| -> f64 { format!("{v:.11e}").parse().unwrap_or(v) };
    match n {
        0 => Vec::new(),
        1 => vec![from],
        _ => (0..n)
            .map(|i| {
                if i == n - 1 {
                    to
                } else {
                    round(from + (to - from) * i as f64 / (n - 1) as f64)
                }
            })
            .collect(),
    }
}

/// `T = 3000, dt = 0.01`: the run settings a figure title names (and the integrator, when it
/// is not the paper's RK4: `T = 3000, DOP853 (rtol 1e-10, atol 1e-12) sampled every 0.01`).
pub(crate) fn settings(spec: &RunSpec) -> String {
    match spec.method {
        crate::Method::Rk4 => format!("T = {}, dt = {}", spec.t_end, spec.dt),
        method => format!("T = {}, {method} sampled every {}", spec.t_end, spec.dt),
    }
}

/// ` of <the ship's name>` for a ship's experiment, nothing for the paper's pendulum: what a
/// figure title says of the model.
pub(crate) fn of_ship(ship: Option<&crate::model::ship::ShipSpec>) -> String {
    ship.map_or_else(String::new, |ship| format!(" of {}", ship.name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_is_clean_and_includes_both_ends() {
        let v = linspace(0.40, 0.60, 41);
        assert_eq!(v.len(), 41);
        assert_eq!(v[0], 0.40);
        assert_eq!(v[4], 0.42);
        assert_eq!(v[15], 0.475);
        assert_eq!(v[40], 0.60);
        assert_eq!(linspace(1.0, 0.0, 3), vec![1.0, 0.5, 0.0]);
        assert_eq!(linspace(0.3, 0.9, 1), vec![0.3]);
    }

    #[test]
    fn parameter_ranges_read_and_check() {
        let r: ParamRange = "omega2:0.40:0.60:81".parse().unwrap();
        assert_eq!(r, ParamRange::new(Param::Omega2, 0.40, 0.60, 81));
        assert_eq!(r.to_string().parse::<ParamRange>().unwrap(), r);
        let e = "omega3:0:1:2".parse::<ParamRange>().unwrap_err();
        assert!(e.contains("omega3") && e.contains("omega2"), "{e}");
        assert!("omega2:0:1".parse::<ParamRange>().is_err());
        let base = RunSpec::paper(crate::model::Params::default(), State::from(IC_A));
        let first = r.check(&base).unwrap();
        assert_eq!(first.params().omega2, 0.40);
        let bad = |r: ParamRange, needle: &str| {
            let e = r.check(&base).unwrap_err().to_string();
            assert!(e.contains(needle), "{e} should mention {needle}");
        };
        bad(ParamRange::new(Param::Omega2, -0.1, 0.6, 3), "omega2");
        bad(
            ParamRange::new(Param::Omega2, 0.4, 0.6, 0),
            "number of points",
        );
        bad(
            ParamRange::new(Param::F1, 0.0, 1.0, MAX_POINTS + 1),
            "number of points",
        );
        bad(
            ParamRange::new(Param::F1, 0.1, 0.1, 3),
            "two different ends",
        );
        bad(ParamRange::new(Param::F1, 0.0, f64::NAN, 3), "last value");
        bad(ParamRange::new(Param::F1, 0.0, 1e300, 3), "last value");
    }
}
