//! Stroboscopic bifurcation diagrams: for each value of a parameter, the Poincaré points
//! (x, φ at t = k·2π/Ω) of the steady window (the paper's figure 8).
//!
//! Like the paper, every value starts from the same initial condition by default; with
//! `continuation` each value starts from the previous value's last stroboscopic section
//! (sequential, see [`super::sweep`] for the details, including the roll seed).

use super::shard::{Divisible, ExperimentSpec};
use super::{
    continue_passes, diagnosis_bytes, settings, Completeness, Control, Estimate, Experiment,
    ExperimentError, ExperimentResult, NamedIc, ParamRange, Pass, Table,
};
use crate::analysis::regime::Regime;
use crate::analysis::{Diagnosis, DiagnosticsOptions};
use crate::model::{IC_A, PHI, X};
use crate::simulation::{Run, RunSpec};

/// What a bifurcation diagram computes, unchecked; [`BifurcationSpec::validate`] makes it a
/// [`Bifurcation`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BifurcationSpec {
    /// Parameters and run settings; the varied parameter is overwritten, `base.initial` unused.
    pub base: RunSpec,
    /// The parameter varied and its values.
    pub range: ParamRange,
    /// The initial condition of every value (or of the first value, with continuation).
    pub ic: NamedIc,
    /// `false`: every value from `ic`, in parallel (the paper). `true`: each value from the
    /// previous value's final state, in `from` → `to` order, sequentially.
    pub continuation: bool,
    /// Continuation only: see [`super::sweep::SweepSpec::roll_seed`].
    pub roll_seed: f64,
    /// End each run once it has converged on a periodic orbit (see
    /// [`DiagnosticsOptions::early_stop`]); `false` runs every value to `t_end`.
    pub early_stop: bool,
    /// The figure title, if not the default one.
    pub title: Option<String>,
}

impl BifurcationSpec {
    /// A diagram over `range` from IC A without continuation.
    pub fn new(base: RunSpec, range: ParamRange) -> Self {
        Self {
            base,
            range,
            ic: NamedIc::new("A", IC_A),
            continuation: false,
            roll_seed: super::ROLL_SEED,
            early_stop: true,
            title: None,
        }
    }

    /// Checks the range and the runs, and returns the diagram.
    pub fn validate(&self) -> Result<Bifurcation, ExperimentError> {
        let base = self.range.check(&self.base)?;
        if !(self.roll_seed.is_finite() && self.roll_seed >= 0.0) {
            return Err(ExperimentError::setting(
                super::ScanSetting::RollSeed,
                self.roll_seed,
                "must be a finite number >= 0",
            ));
        }
        let start = base.with_initial(self.ic.state)?;
        Ok(Bifurcation {
            spec: self.clone(),
            start,
        })
    }
}

/// A checked bifurcation diagram, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Bifurcation {
    spec: BifurcationSpec,
    start: Run,
}

impl Bifurcation {
    /// What it computes.
    pub fn spec(&self) -> &BifurcationSpec {
        &self.spec
    }

    /// The run at `value` (one of the range's values) from the initial condition.
    pub fn run_at(&self, value: f64) -> Run {
        self.start.at(self.spec.range.param, value)
    }

    /// The diagnostics of every value: amplitudes and sections, with the early stop or not.
    fn options(&self) -> DiagnosticsOptions {
        DiagnosticsOptions {
            early_stop: self.spec.early_stop,
            ..DiagnosticsOptions::default()
        }
    }

    /// Runs the diagram on rayon's current pool.
    pub fn run(&self, ctl: Control) -> BifurcationResult {
        let units = (0..Divisible::units(self)).collect();
        self.result(&mut self.run_units(units, &ctl))
    }

    /// The diagram from its units' columns, in unit order.
    fn result(
        &self,
        units: &mut dyn Iterator<Item = Option<Vec<BifurcationColumn>>>,
    ) -> BifurcationResult {
        let columns: Vec<BifurcationColumn> = units.flatten().flatten().collect();
        BifurcationResult {
            spec: self.spec.clone(),
            completeness: Completeness {
                planned: self.spec.range.points,
                present: columns.len(),
            },
            columns,
        }
    }
}

/// Every value is a unit of an independent diagram; a continued diagram is one pass, one
/// unit.
impl Divisible for Bifurcation {
    type Unit = Vec<BifurcationColumn>;

    fn specification(&self) -> ExperimentSpec {
        ExperimentSpec::Bifurcation(self.spec.clone())
    }

    fn units(&self) -> usize {
        if self.spec.continuation {
            1
        } else {
            self.spec.range.points
        }
    }

    fn unit_points(&self, _unit: usize) -> usize {
        if self.spec.continuation {
            self.spec.range.points
        } else {
            1
        }
    }

    fn points_in(&self, unit: &Vec<BifurcationColumn>) -> usize {
        unit.len()
    }

    fn run_units<'a>(
        &'a self,
        units: Vec<usize>,
        ctl: &'a Control<'a>,
    ) -> Box<dyn Iterator<Item = Option<Vec<BifurcationColumn>>> + 'a> {
        let spec = &self.spec;
        let planned: usize = units.iter().map(|&u| self.unit_points(u)).sum();
        ctl.progress.add_planned(planned as u64);
        let values = spec.range.values();
        let opts = self.options();
        if spec.continuation {
            if units.is_empty() {
                return Box::new(std::iter::empty());
            }
            let pass = Pass {
                first: self.start,
                param: spec.range.param,
                values,
                roll_seed: spec.roll_seed,
            };
            let columns: Vec<BifurcationColumn> = continue_passes(&[pass], &opts, ctl)
                .remove(0)
                .iter()
                .map(|p| column(p.value, &p.diagnosis))
                .collect();
            return Box::new(std::iter::once((!columns.is_empty()).then_some(columns)));
        }
        super::diagnosed_in_blocks(
            units,
            opts,
            ctl,
            move |u| self.run_at(values[u]),
            move |_, run, d| vec![column(run.params().get(spec.range.param), d)],
        )
    }

    fn assemble(
        &self,
        units: &mut dyn Iterator<Item = Option<Vec<BifurcationColumn>>>,
    ) -> Box<dyn ExperimentResult> {
        Box::new(self.result(units))
    }
}

impl Experiment for Bifurcation {
    fn planned(&self) -> usize {
        self.spec.range.points
    }

    fn estimate(&self) -> Estimate {
        let runs = self.planned() as u64;
        let opts = self.options();
        let column = std::mem::size_of::<BifurcationColumn>() as f64
            + super::kept_sections(&opts, &self.start) * std::mem::size_of::<(f64, f64)>() as f64;
        let threads = rayon::current_num_threads() as f64;
        Estimate {
            runs,
            steps: runs as f64 * self.start.steps() as f64,
            bytes: runs as f64 * column + threads * diagnosis_bytes(&opts, &self.start),
        }
    }

    fn run_boxed(&self, ctl: Control) -> Box<dyn ExperimentResult> {
        Box::new(self.run(ctl))
    }
}

/// The stroboscopic points of one parameter value.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BifurcationColumn {
    /// The parameter value.
    pub value: f64,
    /// The (x, φ) of each steady section, in time order.
    pub points: Vec<(f64, f64)>,
    /// The regime of the run.
    pub regime: Regime,
    /// Its period, when periodic.
    pub period: Option<u32>,
    /// Pitch amplitude of the run.
    pub a1: f64,
    /// Roll amplitude of the run.
    pub a2: f64,
}

/// A bifurcation diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationResult {
    /// What was computed.
    pub spec: BifurcationSpec,
    /// One column per value present, in `from` → `to` order.
    pub columns: Vec<BifurcationColumn>,
    /// Planned and present values.
    pub completeness: Completeness,
}

impl BifurcationResult {
    /// Every point as a row `(value, x, φ)`.
    pub fn rows(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.columns
            .iter()
            .flat_map(|c| c.points.iter().map(move |&(x, p)| (c.value, x, p)))
    }
}

impl ExperimentResult for BifurcationResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        let s = &self.spec;
        s.title.clone().unwrap_or_else(|| {
            let param = s.range.param;
            format!(
                "stroboscopic x and φ vs {} (t = k·2π/Ω) — {}; {}; IC {}",
                param.symbol(),
                s.base.params.except(&[param]),
                settings(&s.base),
                s.ic.label
            )
        })
    }

    /// `value,x,phi`, one row per stroboscopic point.
    fn tables(&self) -> Vec<Table<'_>> {
        vec![Table {
            companion: None,
            header: vec!["value", "x", "phi"],
            rows: Box::new(self.rows().map(|(v, x, p)| {
                vec![
                    crate::output::number(v),
                    crate::output::number(x),
                    crate::output::number(p),
                ]
            })),
        }]
    }

    #[cfg(feature = "figures")]
    fn figure(&self) -> Result<crate::figures::Figure, crate::figures::FigureError> {
        crate::figures::draw_bifurcation(self, &self.title())
    }

    #[cfg(feature = "recording")]
    fn record(&self, rec: &rerun::RecordingStream) -> rerun::RecordingStreamResult<()> {
        crate::recording::results::log_bifurcation(rec, self)
    }

    #[cfg(feature = "recording")]
    fn layout(&self) -> crate::recording::blueprint::ExperimentLayout {
        crate::recording::results::bifurcation_layout(self.spec.range.param)
    }
}

fn column(value: f64, d: &Diagnosis) -> BifurcationColumn {
    BifurcationColumn {
        value,
        points: d
            .sections
            .iter()
            .map(|s| (s.state[X], s.state[PHI]))
            .collect(),
        regime: d.classification.regime,
        period: d.classification.period,
        a1: d.a1,
        a2: d.a2,
    }
}
