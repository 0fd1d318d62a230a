//! `pitchroll theory --simulate`: the slow flow integrated in time from an initial condition,
//! beside the model's own envelope from the same one — the amplitudes `|X|`, `|Y|` of the
//! model's slow state ([`SlowFlow::slow_state`]) at every stroboscopic section. A stable fixed
//! point of the slow flow is a periodic motion of the model; a limit cycle of the slow flow, a
//! quasi-periodic one.

use crate::experiments::live::Watchable;
use crate::experiments::{settings, Experiment, ExperimentError, ExperimentResult, Plan};
use crate::integrator::{Rk4, Stepper};
use crate::simulation::{Ending, Observer, Run, RunSpec, Section};
use crate::theory::{amplitudes, SlowFlow, SlowState};
use crate::work::{columns, number, Completeness, Control, Estimate, Table};

/// Slow-flow steps per forcing period: its RK4 error is far below the theory's own.
const STEPS_PER_PERIOD: usize = 32;

/// What `--simulate` integrates, unchecked; [`EnvelopeSpec::validate`] checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvelopeSpec {
    /// The model's run: its parameters, initial condition, end and step.
    pub run: RunSpec,
    /// The figure title, if not the default one.
    pub title: Option<String>,
    /// The forcing, when it is an irregular sea in place of the harmonic forcing of the
    /// parameters: refused, since the slow flow averages over the forcing's period (`None`:
    /// the paper's forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<crate::sea::Sea>,
}

impl EnvelopeSpec {
    /// The slow flow beside the run `run`.
    pub fn new(run: RunSpec) -> Self {
        Self {
            run,
            title: None,
            sea: None,
        }
    }

    /// Checks the run.
    pub fn validate(&self) -> Result<Envelope, ExperimentError> {
        ExperimentError::periodic_only(
            "theory --simulate",
            "a harmonic forcing: the slow flow averages over its period",
            self.sea.as_ref(),
        )?;
        let run = self.run.validate()?;
        ExperimentError::rk4_only(&self.run, "the model's envelope is integrated by RK4 at dt")?;
        let flow = SlowFlow::new(&self.run.params)?;
        Ok(Envelope {
            spec: self.clone(),
            run,
            flow,
        })
    }

    /// The title of its result.
    pub fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| {
            let y = self.run.initial;
            format!(
                "the slow flow against the model's envelope from ({}, {}, {}, {}) — {}; {}",
                y[0],
                y[1],
                y[2],
                y[3],
                self.run.params,
                settings(&self.run)
            )
        })
    }
}

/// A checked `--simulate`, ready to run.
#[derive(Debug, Clone)]
pub struct Envelope {
    spec: EnvelopeSpec,
    run: Run,
    flow: SlowFlow,
}

/// The model's and the slow flow's slow states at one section.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvelopeSample {
    /// The section's time `k·2π/Ω`.
    pub t: f64,
    /// The model's slow state there.
    pub model: SlowState,
    /// The slow flow's.
    pub theory: SlowState,
}

/// The two envelopes side by side.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvelopeResult {
    /// What was integrated.
    pub spec: EnvelopeSpec,
    /// One sample per forcing period, from t = 0 to where the model's run ended.
    pub samples: Vec<EnvelopeSample>,
    /// How the model's run ended.
    pub ending: Ending,
    /// The one run, present unless interrupted.
    pub completeness: Completeness,
}

impl Plan for Envelope {
    fn planned(&self) -> usize {
        1
    }

    /// The model's run, and the slow flow at 32 steps a forcing period.
    fn estimate(&self) -> Estimate {
        let periods = (self.spec.run.t_end / self.spec.run.params.forcing_period()).ceil() + 1.0;
        Estimate {
            runs: 1,
            steps: (self.spec.run.t_end / self.spec.run.dt).ceil()
                + periods * STEPS_PER_PERIOD as f64,
            bytes: periods * std::mem::size_of::<EnvelopeSample>() as f64,
        }
    }
}

/// The model's slow state at every section.
struct SectionEnvelope<'a> {
    flow: &'a SlowFlow,
    model: Vec<(f64, SlowState)>,
}

impl Observer for SectionEnvelope<'_> {
    fn on_section(&mut self, section: &Section) {
        self.model
            .push((section.t, self.flow.slow_state(section.t, &section.state)));
    }
}

impl Experiment for Envelope {
    type Result = EnvelopeResult;

    fn run(&self, ctl: Control) -> EnvelopeResult {
        ctl.progress.add_planned(1);
        let mut observer = SectionEnvelope {
            flow: &self.flow,
            model: Vec::new(),
        };
        let outcome = (!ctl.stopped()).then(|| self.run.simulate(&mut observer, ctl.stop));
        ctl.progress.point_done();
        let ending = outcome.map_or(Ending::Interrupted { t: 0.0 }, |o| o.ending);
        let h = self.spec.run.params.forcing_period() / STEPS_PER_PERIOD as f64;
        let mut stepper = Rk4::new(h);
        let mut z = self.flow.slow_state(0.0, &self.spec.run.initial);
        let mut at = 0.0;
        let samples = observer
            .model
            .iter()
            .map(|&(t, model)| {
                // From the last section to this one (the slow flow is autonomous).
                let steps = ((t - at) / h).round() as usize;
                for _ in 0..steps {
                    stepper.step_by(&self.flow, 0.0, &mut z, h);
                }
                at = t;
                EnvelopeSample {
                    t,
                    model,
                    theory: z,
                }
            })
            .collect();
        EnvelopeResult {
            spec: self.spec.clone(),
            samples,
            ending,
            completeness: Completeness {
                planned: 1,
                present: usize::from(!ending.is_interrupted()),
            },
        }
    }
}

/// One run: shown once, whole.
impl Watchable for Envelope {
    fn run_watched(
        &self,
        ctl: Control,
        watch: &mut dyn FnMut(&EnvelopeResult, &str),
    ) -> EnvelopeResult {
        let result = self.run(ctl);
        watch(&result, "integrated");
        result
    }

    fn title(&self) -> String {
        self.spec.title()
    }
}

impl EnvelopeResult {
    /// `(t, a1, a2)` of the model's envelope.
    pub fn model_amplitudes(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.samples.iter().map(|s| {
            let (a1, a2) = amplitudes(&s.model);
            (s.t, a1, a2)
        })
    }

    /// `(t, a1, a2)` of the slow flow's.
    pub fn theory_amplitudes(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.samples.iter().map(|s| {
            let (a1, a2) = amplitudes(&s.theory);
            (s.t, a1, a2)
        })
    }
}

impl ExperimentResult for EnvelopeResult {
    fn completeness(&self) -> Completeness {
        self.completeness
    }

    fn title(&self) -> String {
        self.spec.title()
    }

    /// `t,model_a1,model_a2,theory_a1,theory_a2`, a row per forcing period.
    fn tables(&self) -> Vec<Table<'_>> {
        vec![Table {
            companion: None,
            header: columns(&["t", "model_a1", "model_a2", "theory_a1", "theory_a2"]),
            rows: Box::new(self.samples.iter().map(|s| {
                let (m1, m2) = amplitudes(&s.model);
                let (t1, t2) = amplitudes(&s.theory);
                vec![number(s.t), number(m1), number(m2), number(t1), number(t2)]
            })),
        }]
    }

    fn report(&self) -> Option<String> {
        let last = self.samples.last()?;
        let (m1, m2) = amplitudes(&last.model);
        let (t1, t2) = amplitudes(&last.theory);
        Some(format!(
            "{} at t = {:.1}: model a1 = {m1:.5}, a2 = {m2:.5}; slow flow a1 = {t1:.5}, a2 = {t2:.5}\n",
            self.ending, last.t
        ))
    }

    fn json(&self) -> Option<serde_json::Value> {
        serde_json::to_value(self).ok()
    }
}
