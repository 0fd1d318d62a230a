//! `pitchroll continue`: periodic orbits followed through a parameter, stable and unstable,
//! with their folds, flips and Neimark–Sacker points ([`crate::continuation`]).
//!
//! The start is, by default, the **no-roll orbit**: the period-1 orbit Newton finds from rest
//! (with f2 = 0 it has φ ≡ 0, x the forced linear oscillation). Or an initial condition: its
//! run is integrated for `t_end` (a whole number of forcing periods) and Newton starts from its
//! last stroboscopic section with the period given. From the start the orbit is continued both
//! ways over the range, and at every flip onto the period-doubled branch (roll at Ω/2 is born
//! in a flip of the no-roll orbit).

use super::{settings, Completeness, Control, Estimate, Experiment, ExperimentError};
use super::{ExperimentResult, ScanSetting, Table, MAX_PARAMETER_VALUE};
use crate::continuation::branch::{self, Bifurcation, Branch, Diagram, Settings};
use crate::integrator::{Rk4, Stepper};
use crate::model::{Param, PitchRoll, State};
use crate::simulation::RunSpec;
use nalgebra::Complex;

/// The longest period an orbit is looked for with, in forcing periods.
pub const MAX_START_PERIOD: u32 = 64;

/// Where the continuation starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// The period-1 orbit found by Newton from rest (the no-roll orbit when f2 = 0).
    NoRoll,
    /// The orbit of this period near where the run from this initial condition is at `t_end`.
    FromIc {
        /// The initial condition.
        state: State,
        /// The orbit's period, in forcing periods.
        period: u32,
    },
}

/// What a continuation computes, unchecked; [`OrbitContinuationSpec::validate`] checks it.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitContinuationSpec {
    /// Parameters at the start (the continued one is set to `from`), `dt`, the capsize angle,
    /// and `t_end` for a start from an initial condition.
    pub base: RunSpec,
    /// The parameter continued.
    pub param: Param,
    /// The start's end of the range.
    pub from: f64,
    /// The other end.
    pub to: f64,
    /// Where it starts.
    pub start: Start,
    /// The figure title, if not the default one.
    pub title: Option<String>,
}

/// A checked continuation, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitContinuation {
    spec: OrbitContinuationSpec,
}

/// The branches and bifurcations found.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitContinuationResult {
    /// What was computed.
    pub spec: OrbitContinuationSpec,
    /// The branches and bifurcations, or why the start found no orbit.
    pub diagram: Result<Diagram, String>,
    /// One planned diagram, present unless a stop cut it short.
    pub completeness: Completeness,
}

impl OrbitContinuationSpec {
    /// A continuation of `param` from `from` to `to`, from the no-roll orbit.
    pub fn new(base: RunSpec, param: Param, from: f64, to: f64) -> Self {
        Self {
            base,
            param,
            from,
            to,
            start: Start::NoRoll,
            title: None,
        }
    }

    /// Checks the range, the start and the parameters at both ends.
    pub fn validate(&self) -> Result<OrbitContinuation, ExperimentError> {
        for (setting, value) in [(ScanSetting::From, self.from), (ScanSetting::To, self.to)] {
            if !(value.is_finite() && value.abs() <= MAX_PARAMETER_VALUE) {
                return Err(ExperimentError::setting(
                    setting,
                    crate::output::number(value),
                    format!("must be a finite number of magnitude at most {MAX_PARAMETER_VALUE:e}"),
                ));
            }
        }
        if self.from == self.to {
            return Err(ExperimentError::setting(
                ScanSetting::To,
                crate::output::number(self.to),
                "must differ from the first value: a continuation needs a range",
            ));
        }
        for value in [self.from, self.to] {
            RunSpec {
                params: self.base.params.with(self.param, value),
                ..self.base
            }
            .validate()?;
        }
        if let Start::FromIc { state, period } = self.start {
            if !(1..=MAX_START_PERIOD).contains(&period) {
                return Err(ExperimentError::setting(
                    ScanSetting::Period,
                    period,
                    format!("must be from 1 to {MAX_START_PERIOD} forcing periods"),
                ));
            }
            RunSpec {
                initial: state,
                params: self.start_params(),
                ..self.base
            }
            .validate()?;
        }
        Ok(OrbitContinuation { spec: self.clone() })
    }

    fn start_params(&self) -> crate::model::Params {
        self.base.params.with(self.param, self.from)
    }

    fn settings(&self) -> Settings {
        Settings {
            dt: self.base.dt,
            capsize_angle: self.base.capsize_angle,
            ..Settings::new(self.param, self.from, self.to)
        }
    }
}

impl OrbitContinuation {
    /// What it computes.
    pub fn spec(&self) -> &OrbitContinuationSpec {
        &self.spec
    }

    /// The start's guess and period: rest for the no-roll orbit, or the last stroboscopic
    /// section of the run from the initial condition.
    fn guess(&self) -> (State, u32) {
        let spec = &self.spec;
        match spec.start {
            Start::NoRoll => (State::zeros(), 1),
            Start::FromIc { state, period } => {
                let params = spec.start_params();
                let system = PitchRoll::new(params).expect("validated");
                let forcing_period = params.forcing_period();
                let steps_per_period = ((forcing_period / spec.base.dt).ceil() as usize).max(1);
                let h = forcing_period / steps_per_period as f64;
                let periods = (spec.base.t_end / forcing_period).floor() as usize;
                let mut y = state;
                let mut stepper = Rk4::new(h);
                for i in 0..periods * steps_per_period {
                    let t = (i % steps_per_period) as f64 * h;
                    stepper.step_by(&system, t, &mut y, h);
                    if !y.iter().all(|v| v.is_finite()) {
                        break;
                    }
                }
                (y, period)
            }
        }
    }

    /// Runs it (on this thread: the continuation is sequential).
    pub fn run(&self, ctl: Control) -> OrbitContinuationResult {
        let spec = &self.spec;
        ctl.progress.add_planned(1);
        let (guess, period) = self.guess();
        let diagram = branch::continue_orbit(
            &spec.start_params(),
            &guess,
            spec.from,
            period,
            spec.settings(),
            ctl.stop,
        )
        .map_err(|e| e.to_string());
        let complete = diagram.as_ref().map_or(true, |d| !d.interrupted());
        ctl.progress.point_done();
        OrbitContinuationResult {
            spec: spec.clone(),
            diagram,
            completeness: Completeness {
                planned: 1,
                present: usize::from(complete),
            },
        }
    }
}

impl Experiment for OrbitContinuation {
    fn planned(&self) -> usize {
        1
    }

    /// At most: every branch to its most points, each point corrected in at most ten
    /// iterations of three integrations of the orbit (the map with its monodromy, and two for
    /// the parameter derivative), at the largest period.
    fn estimate(&self) -> Estimate {
        let s = self.spec.settings();
        let per_period = (self.spec.start_params().forcing_period() / s.dt).ceil();
        let per_point = 11.0 * 3.0 * per_period * f64::from(s.max_period);
        let points = (s.max_points * s.max_branches) as f64;
        Estimate {
            runs: 1,
            steps: points * per_point,
            bytes: points * std::mem::size_of::<branch::BranchPoint>() as f64,
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        &["bifurcations"]
    }

    fn run_boxed(&self, ctl: Control) -> Box<dyn ExperimentResult> {
        Box::new(self.run(ctl))
    }
}

/// A multiplier as `re`, `re+imi` or `re-imi`.
fn complex(m: &Complex<f64>) -> String {
    use crate::output::number;
    if m.im == 0.0 {
        number(m.re)
    } else if m.im > 0.0 {
        format!("{}+{}i", number(m.re), number(m.im))
    } else {
        format!("{}-{}i", number(m.re), number(-m.im))
    }
}

/// The multipliers, `;`-separated, largest modulus first.
fn multipliers(ms: &[Complex<f64>; 4]) -> String {
    ms.iter().map(complex).collect::<Vec<_>>().join(";")
}

impl OrbitContinuationResult {
    /// The branches (none when the start found no orbit).
    pub fn branches(&self) -> &[Branch] {
        self.diagram.as_ref().map_or(&[], |d| &d.branches)
    }

    /// The bifurcations (none when the start found no orbit).
    pub fn bifurcations(&self) -> &[Bifurcation] {
        self.diagram.as_ref().map_or(&[], |d| &d.bifurcations)
    }

    /// A line per branch and per bifurcation, for people.
    pub fn summary(&self) -> String {
        let mut out = String::new();
        if let Err(why) = &self.diagram {
            out.push_str(&format!("no continuation: {why}\n"));
        }
        let sym = self.spec.param.symbol();
        for b in self.branches() {
            let (lo, hi) = b
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.value), hi.max(p.value))
                });
            let stable = b.points.iter().filter(|p| p.orbit.stable()).count();
            out.push_str(&format!(
                "branch {}: period {}, {} points over {sym} ∈ [{lo:.5}, {hi:.5}], {stable} stable; {}\n",
                b.id,
                b.period,
                b.points.len(),
                match b.ends.0 {
                    Some(start) => format!("ends: {start} / {}", b.ends.1),
                    None => format!("from bifurcation {}, ends: {}", b.born_at.unwrap_or(0), b.ends.1),
                },
            ));
        }
        for (i, f) in self.bifurcations().iter().enumerate() {
            out.push_str(&format!(
                "bifurcation {i}: {} at {sym} = {:.7} on branch {} (period {}), a2 = {:.4}\n",
                f.kind, f.value, f.branch, f.period, f.orbit.a2
            ));
        }
        out
    }

    /// The result as the JSON document of `--json`: the parameter, the branches with their
    /// points, the bifurcations.
    pub fn json(&self) -> JsonDiagram {
        let pair = |m: &Complex<f64>| [m.re, m.im];
        JsonDiagram {
            param: self.spec.param.name(),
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

impl ExperimentResult for OrbitContinuationResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        s.title.clone().unwrap_or_else(|| {
            let start = match s.start {
                Start::NoRoll => "from the no-roll orbit".to_owned(),
                Start::FromIc { state, period } => format!(
                    "from the period-{period} orbit reached from ({}, {}, {}, {})",
                    state[0], state[1], state[2], state[3]
                ),
            };
            format!(
                "periodic orbits continued in {} over [{}, {}], {start} — {}; {}",
                s.param.symbol(),
                s.from,
                s.to,
                s.base.params.except(&[s.param]),
                settings(&s.base),
            )
        })
    }

    /// `value,branch,period,a1,a2,stable,max_abs_multiplier,multipliers`, a row per branch
    /// point, and the companion `bifurcations`: `kind,value,branch,period,a1,a2,multipliers`.
    fn tables(&self) -> Vec<Table<'_>> {
        use crate::output::number;
        let points = Table {
            companion: None,
            header: vec![
                "value",
                "branch",
                "period",
                "a1",
                "a2",
                "stable",
                "max_abs_multiplier",
                "multipliers",
            ],
            rows: Box::new(self.branches().iter().flat_map(|b| {
                b.points.iter().map(move |p| {
                    vec![
                        number(p.value),
                        b.id.to_string(),
                        b.period.to_string(),
                        number(p.orbit.a1),
                        number(p.orbit.a2),
                        p.orbit.stable().to_string(),
                        number(p.orbit.max_abs_multiplier()),
                        multipliers(&p.orbit.multipliers),
                    ]
                })
            })),
        };
        let bifurcations = Table {
            companion: Some("bifurcations"),
            header: vec![
                "kind",
                "value",
                "branch",
                "period",
                "a1",
                "a2",
                "multipliers",
            ],
            rows: Box::new(self.bifurcations().iter().map(|f| {
                vec![
                    f.kind.to_string(),
                    number(f.value),
                    f.branch.to_string(),
                    f.period.to_string(),
                    number(f.orbit.a1),
                    number(f.orbit.a2),
                    multipliers(&f.orbit.multipliers),
                ]
            })),
        };
        vec![points, bifurcations]
    }

    fn report(&self) -> Option<String> {
        Some(self.summary())
    }

    #[cfg(feature = "figures")]
    fn figure(&self) -> Result<crate::figures::Figure, crate::figures::FigureError> {
        crate::figures::draw_orbit_continuation(self, &self.title())
    }

    #[cfg(feature = "recording")]
    fn record(&self, rec: &rerun::RecordingStream) -> rerun::RecordingStreamResult<()> {
        crate::recording::results::log_orbit_continuation(rec, self)
    }

    #[cfg(feature = "recording")]
    fn layout(&self) -> crate::recording::blueprint::ExperimentLayout {
        crate::recording::results::orbit_continuation_layout(self)
    }

    #[cfg(feature = "cli")]
    fn json(&self) -> Option<serde_json::Value> {
        serde_json::to_value(OrbitContinuationResult::json(self)).ok()
    }
}
