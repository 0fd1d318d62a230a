//! `pitchroll continue`: periodic orbits followed through a parameter, stable and unstable,
//! with their folds, flips and Neimark–Sacker points ([`crate::continuation`]).
//!
//! The start is, by default, the **no-roll orbit**: the period-1 orbit Newton finds from rest
//! (with f2 = 0 it has φ ≡ 0, x the forced linear oscillation); when its branch stops short of
//! the range's other end (near the pitch resonance Ω = ω1 its pitch swing reaches the spring's
//! length), the no-roll orbit at that end is continued too. Or an initial condition: its
//! run is integrated for `t_end` (a whole number of forcing periods) and Newton starts from its
//! last stroboscopic section with the period given. From the start the orbit is continued both
//! ways over the range, and at every flip onto the period-doubled branch (roll at Ω/2 is born
//! in a flip of the no-roll orbit).
//!
//! With a sweep of the same parameters ([`OrbitContinuationSpec::sweep`]), the brute-force
//! points are computed too and drawn over the branches: which branch each initial condition

#[cfg(feature = "cli")]
pub(crate) mod command;
#[cfg(feature = "figures")]
mod figure;
mod json;
#[cfg(feature = "recording")]
mod recording;
#[cfg(test)]
mod tests;

pub use json::{JsonBifurcation, JsonBranch, JsonDiagram, JsonPoint};

use super::live::{Watchable, LIVE_INTERVAL};
use super::sweep::{Sweep, SweepResult, SweepSpec};
use super::ScanSetting;
use super::{
    settings, Experiment, ExperimentError, ExperimentResult, ParamRange, Plan, MAX_POINTS,
};
use crate::continuation::branch::{self, Bifurcation, Branch, Diagram, Settings};
use crate::integrator::{Rk4, Stepper};
use crate::model::ship::{Ship, ShipSpec};
use crate::model::{Model, Param, PitchRoll, State};
use crate::simulation::RunSpec;
use crate::work::{columns, Completeness, Control, Estimate, Table};
use nalgebra::Complex;

/// The longest period an orbit is looked for with, in forcing periods.
pub const MAX_START_PERIOD: u32 = 64;

/// The paper's sweep over a continuation's range (ICs A and B from `base`, `range.points`
/// values), to draw over its branches (`--with-sweep`), of the continuation's ship (`None`:
/// the pendulum); `early_stop` ends each run once it has settled. Refused: a number of values
/// outside 1 to [`MAX_POINTS`] (the refusal starts with the number).
pub fn beside_sweep(
    base: RunSpec,
    range: ParamRange,
    early_stop: bool,
    ship: Option<ShipSpec>,
) -> Result<SweepSpec, String> {
    let points = range.points;
    if !(1..=MAX_POINTS).contains(&points) {
        return Err(format!("{points}: must be from 1 to {MAX_POINTS} values"));
    }
    let mut sweep = SweepSpec::new(base, range);
    sweep.diagnostics.early_stop = early_stop;
    sweep.ship = ship;
    Ok(sweep)
}

/// Where the continuation starts.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// A sweep to run beside it and draw over its branches (its range should be the
    /// continuation's).
    pub sweep: Option<SweepSpec>,
    /// The figure title, if not the default one.
    pub title: Option<String>,
    /// Draw the first-order theory's branches over the continued ones (`--overlay`).
    #[serde(default)]
    pub overlay: bool,
    /// The ship whose orbits are continued, its righting curve and roll damping in place of
    /// the pendulum's (`None`: the paper's pendulum). Its linear roll damping is `base`'s `c2`.
    #[serde(default)]
    pub ship: Option<ShipSpec>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since its orbits are fixed points of the period map (`None`: the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

/// A checked continuation, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitContinuation {
    spec: OrbitContinuationSpec,
    sweep: Option<Sweep>,
}

/// The branches and bifurcations found.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrbitContinuationResult {
    /// What was computed.
    pub spec: OrbitContinuationSpec,
    /// The branches and bifurcations, or why the start found no orbit.
    pub diagram: Result<Diagram, String>,
    /// The sweep run beside it, if one was asked for.
    pub sweep: Option<SweepResult>,
    /// One planned diagram (and the sweep's points), present unless a stop cut them short.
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
            sweep: None,
            title: None,
            overlay: false,
            ship: None,
            sea: None,
        }
    }

    /// Checks the range, the start and the parameters at both ends.
    pub fn validate(&self) -> Result<OrbitContinuation, ExperimentError> {
        ExperimentError::periodic_only(
            "continue",
            "a forcing period: its orbits are fixed points of the period map",
            self.sea.as_ref(),
        )?;
        ExperimentError::rk4_only(&self.base, "the shooting map integrates by RK4 at dt")?;
        if self.from == self.to {
            return Err(ExperimentError::setting(
                ScanSetting::To,
                crate::work::number(self.to),
                "must differ from the first value: a continuation needs a range",
            ));
        }
        // The ends as a range's: finite, bounded, valid runs at both.
        ParamRange::new(self.param, self.from, self.to, 2).check(&self.base)?;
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
        if let Some(sweep) = self.sweep.as_ref().filter(|s| s.ship != self.ship) {
            let name = |ship: &Option<ShipSpec>| {
                ship.as_ref().map_or_else(
                    || "the paper's pendulum".to_owned(),
                    |s| format!("{:?}", s.name),
                )
            };
            return Err(ExperimentError::setting(
                ScanSetting::Option("with_sweep"),
                name(&sweep.ship),
                format!(
                    "the sweep beside the orbits must be of their model, {}",
                    name(&self.ship)
                ),
            ));
        }
        if let Some(ship) = &self.ship {
            let refused = |why: &str| {
                ExperimentError::setting(
                    ScanSetting::Option("ship"),
                    format!("{:?}", ship.name),
                    why,
                )
            };
            if self.overlay {
                return Err(refused(
                    "the first-order theory it would be drawn over is the paper's pendulum's \
                     alone: its slow flow is derived for the restoring sin φ and linear roll \
                     damping",
                ));
            }
        }
        let sweep = self.sweep.as_ref().map(SweepSpec::validate).transpose()?;
        Ok(OrbitContinuation {
            spec: self.clone(),
            sweep,
        })
    }

    /// The title of its result.
    pub fn title(&self) -> String {
        let s = self;
        s.title.clone().unwrap_or_else(|| {
            let start = match s.start {
                Start::NoRoll => "from the no-roll orbit".to_owned(),
                Start::FromIc { state, period } => format!(
                    "from the period-{period} orbit reached from ({}, {}, {}, {})",
                    state[0], state[1], state[2], state[3]
                ),
            };
            let of = super::range::of_ship(s.ship.as_ref());
            format!(
                "periodic orbits{of} continued in {} over [{}, {}], {start} — {}; {}",
                s.param.symbol(),
                s.from,
                s.to,
                s.base.params.except(&[s.param]),
                settings(&s.base),
            )
        })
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
    fn guess<M: Model>(&self, system: &M) -> (State, u32) {
        let spec = &self.spec;
        match spec.start {
            Start::NoRoll => (State::zeros(), 1),
            Start::FromIc { state, period } => {
                let params = system.params();
                let forcing_period = params.forcing_period();
                let steps_per_period = ((forcing_period / spec.base.dt).ceil() as usize).max(1);
                let h = forcing_period / steps_per_period as f64;
                let periods = (spec.base.t_end / forcing_period).floor() as usize;
                let mut y = state;
                let mut stepper = Rk4::new(h);
                for i in 0..periods * steps_per_period {
                    let t = (i % steps_per_period) as f64 * h;
                    stepper.step_by(system, t, &mut y, h);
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
        self.run_observed(ctl, &mut |_| {})
    }

    /// [`OrbitContinuation::run`], showing `on_branch` the result so far (its branches, no
    /// sweep yet) each time a branch has been followed to its end.
    pub fn run_observed(
        &self,
        ctl: Control,
        on_branch: &mut dyn FnMut(&OrbitContinuationResult),
    ) -> OrbitContinuationResult {
        let params = self.spec.start_params();
        match &self.spec.ship {
            None => self.run_model(&PitchRoll::new(params).expect("validated"), ctl, on_branch),
            Some(ship) => {
                self.run_model(&Ship::new(params, ship.clone().interned()), ctl, on_branch)
            }
        }
    }

    /// [`OrbitContinuation::run_observed`] of `model`, the continuation's model at its start.
    fn run_model<M: Model>(
        &self,
        model: &M,
        ctl: Control,
        on_branch: &mut dyn FnMut(&OrbitContinuationResult),
    ) -> OrbitContinuationResult {
        let spec = &self.spec;
        ctl.progress.add_planned(1);
        let (guess, period) = self.guess(model);
        let partial = |diagram: &branch::Diagram| OrbitContinuationResult {
            spec: spec.clone(),
            diagram: Ok(diagram.clone()),
            sweep: None,
            completeness: Completeness {
                planned: self.planned(),
                present: 0,
            },
        };
        let mut diagram = branch::continue_orbit_observed(
            model,
            &guess,
            spec.from,
            period,
            spec.settings(),
            ctl.stop,
            &mut |d| on_branch(&partial(d)),
        )
        .map_err(|e| e.to_string());
        // A no-roll branch that stops short of the range's other end (at the pitch resonance
        // its orbit swings the spring through zero length) is continued from there too.
        if let (Start::NoRoll, Ok(d)) = (spec.start, &mut diagram) {
            let towards = (spec.to - spec.from).signum();
            let reached = d.branches[0]
                .points
                .iter()
                .any(|p| (p.value - spec.to) * towards >= -1e-9 * spec.to.abs().max(1.0));
            if !reached && !d.interrupted() {
                let first = d.clone();
                let at_end = model
                    .at(spec.base.params.with(spec.param, spec.to))
                    .expect("validated at both ends");
                if let Ok(other) = branch::continue_orbit_observed(
                    &at_end,
                    &State::zeros(),
                    spec.to,
                    1,
                    spec.settings(),
                    ctl.stop,
                    &mut |other| {
                        let mut both = first.clone();
                        both.merge(other.clone());
                        on_branch(&partial(&both));
                    },
                ) {
                    d.merge(other);
                }
            }
        }
        let complete = diagram.as_ref().map_or(true, |d| !d.interrupted());
        ctl.progress.point_done();
        let sweep = self.sweep.as_ref().map(|s| s.run(ctl));
        let mut completeness = Completeness {
            planned: 1,
            present: usize::from(complete),
        };
        if let Some(s) = &sweep {
            completeness.planned += s.completeness.planned;
            completeness.present += s.completeness.present;
        }
        OrbitContinuationResult {
            spec: spec.clone(),
            diagram,
            sweep,
            completeness,
        }
    }
}

impl Plan for OrbitContinuation {
    fn planned(&self) -> usize {
        1 + self.sweep.as_ref().map_or(0, Plan::planned)
    }

    /// At most: every branch to its most points, each point corrected in at most ten
    /// iterations of three integrations of the orbit (the map with its monodromy, and two for
    /// the parameter derivative), at the largest period.
    fn estimate(&self) -> Estimate {
        let s = self.spec.settings();
        let per_period = (self.spec.start_params().forcing_period() / s.dt).ceil();
        let per_point = 11.0 * 3.0 * per_period * f64::from(s.max_period);
        let points = (s.max_points * s.max_branches) as f64;
        let own = Estimate {
            runs: 1,
            steps: points * per_point,
            bytes: points * std::mem::size_of::<branch::BranchPoint>() as f64,
        };
        match &self.sweep {
            Some(sweep) => own + sweep.estimate(),
            None => own,
        }
    }

    fn companion_tables(&self) -> &'static [&'static str] {
        if self.sweep.is_some() {
            &["bifurcations", "sweep"]
        } else {
            &["bifurcations"]
        }
    }
}

impl Experiment for OrbitContinuation {
    type Result = OrbitContinuationResult;

    fn run(&self, ctl: Control) -> OrbitContinuationResult {
        self.run_observed(ctl, &mut |_| {})
    }
}

/// Live, the diagram so far each time a branch has been followed to its end (at most every
/// [`LIVE_INTERVAL`]): a branch takes a fraction of a second.
impl Watchable for OrbitContinuation {
    fn run_watched(
        &self,
        ctl: Control,
        watch: &mut dyn FnMut(&OrbitContinuationResult, &str),
    ) -> OrbitContinuationResult {
        let mut last: Option<std::time::Instant> = None;
        let mut branches = 0;
        self.run_observed(ctl, &mut |partial| {
            branches += 1;
            if last.is_some_and(|t| t.elapsed() < LIVE_INTERVAL) {
                return;
            }
            watch(partial, &format!("{branches} branch(es) followed"));
            last = Some(std::time::Instant::now());
        })
    }

    fn title(&self) -> String {
        self.spec.title()
    }
}

/// A multiplier as `re`, `re+imi` or `re-imi`.
fn complex(m: &Complex<f64>) -> String {
    use crate::work::number;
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
}

impl ExperimentResult for OrbitContinuationResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        self.spec.title()
    }

    /// `value,branch,period,a1,a2,pitch_harmonic,roll_harmonic,pitch_mean,stable,
    /// max_abs_multiplier,multipliers`, a row per branch point, and the companion `bifurcations`: `kind,value,branch,period,a1,a2,multipliers`.
    fn tables(&self) -> Vec<Table<'_>> {
        use crate::work::number;
        let points = Table {
            companion: None,
            header: columns(&[
                "value",
                "branch",
                "period",
                "a1",
                "a2",
                "pitch_harmonic",
                "roll_harmonic",
                "pitch_mean",
                "stable",
                "max_abs_multiplier",
                "multipliers",
            ]),
            rows: Box::new(self.branches().iter().flat_map(|b| {
                b.points.iter().map(move |p| {
                    vec![
                        number(p.value),
                        b.id.to_string(),
                        b.period.to_string(),
                        number(p.orbit.a1),
                        number(p.orbit.a2),
                        number(p.orbit.harmonics.pitch),
                        number(p.orbit.harmonics.roll),
                        number(p.orbit.harmonics.pitch_mean),
                        p.orbit.stable().to_string(),
                        number(p.orbit.max_abs_multiplier()),
                        multipliers(&p.orbit.multipliers),
                    ]
                })
            })),
        };
        let bifurcations = Table {
            companion: Some("bifurcations"),
            header: columns(&[
                "kind",
                "value",
                "branch",
                "period",
                "a1",
                "a2",
                "multipliers",
            ]),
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
        let mut tables = vec![points, bifurcations];
        if let Some(sweep) = &self.sweep {
            tables.extend(sweep.tables().into_iter().take(1).map(|t| Table {
                companion: Some("sweep"),
                ..t
            }));
        }
        tables
    }

    fn report(&self) -> Option<String> {
        Some(self.summary())
    }

    fn json(&self) -> Option<serde_json::Value> {
        serde_json::to_value(OrbitContinuationResult::json(self)).ok()
    }
}
