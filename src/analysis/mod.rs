//! Diagnostics of one run: the paper's amplitudes, the stroboscopic sections of the steady
//! window, the largest Lyapunov exponent (or all four), the dominant frequencies, and the
//! verdict on the kind of motion.
//!
//! [`Run::diagnose`] integrates a run with the flow the [`DiagnosticsOptions`] need and returns
//! a [`Diagnosis`]. [`live::LiveMonitor`] gives the same kind of verdict while a run streams.
//! How each measure works and how its tolerances were calibrated: `docs/CALIBRATION.md`.
//!
//! ```
//! use pitchroll::analysis::{DiagnosticsOptions, Regime};
//! use pitchroll::{Params, RunSpec, State, IC_A};
//!
//! // The paper's fig 3: periodic roll at half the excitation frequency.
//! let run = RunSpec::paper(Params::default(), State::from(IC_A)).validate()?;
//! let opts = DiagnosticsOptions { lyapunov: true, spectrum: true, ..DiagnosticsOptions::default() };
//! let d = run.diagnose(&opts, &mut (), None);
//! assert_eq!(d.classification.regime, Regime::Periodic);
//! assert_eq!(d.classification.period, Some(2));
//! assert!(d.lyapunov.unwrap() < 0.0);
//! # Ok::<(), pitchroll::SpecError>(())
//! ```

pub(crate) mod density;
pub(crate) mod harmonics;
pub(crate) mod live;
pub(crate) mod lyapunov;
pub(crate) mod regime;
pub(crate) mod spectrum;

pub use density::{window_kernel, Density, Welch};
pub use harmonics::Harmonics;
pub use live::{Event, LiveMonitor, Snapshot, CONFIRM_SECTIONS, WINDOW_SECTIONS};
pub use lyapunov::{ExponentConvergence, ExponentSpectrumFlow, LargestExponentFlow, TangentFlow};
pub use regime::{
    classify, thickness, Classification, Regime, SectionMeasures, CURVE_THICKNESS, DRIFT_RATE,
    MIN_SECTIONS, NEAR_RETURN, NEUTRAL_EXPONENT, PERIODIC_TOLERANCE, QUIET_AMPLITUDE,
};
pub use spectrum::{Frequencies, Spectra, SteadySignal, MAX_BYTES, MIN_SAMPLES, SEGMENT};

use crate::model::{ForcedSystem, State};
use crate::simulation::{
    Flow, Observer, Run, RunOutcome, Section, SectionCollector, SteadyAmplitudes,
};
use std::sync::atomic::AtomicBool;

/// How many of the steady window's most recent sections a diagnosis keeps by default (and
/// classifies): far more than the paper's windows hold (about 50 at T = 3000, 320 for fig 7),
/// and a bound on memory and classification time however long the run.
pub const SECTION_LIMIT: usize = 1024;

/// Which of the costlier diagnostics to compute, and how much to keep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DiagnosticsOptions {
    /// The largest Lyapunov exponent, by Benettin's method on the tangent equations (the cost
    /// against the plain run is measured in BENCHMARKS.md).
    pub lyapunov: bool,
    /// All four Lyapunov exponents, by the QR method (implies `lyapunov`).
    pub lyapunov_spectrum: bool,
    /// The dominant frequencies of `x` and `φ` in the steady window, and their amplitude
    /// spectra.
    pub spectrum: bool,
    /// How many of the steady window's most recent sections to keep and classify.
    pub section_limit: usize,
    /// End a run once it has converged on a periodic orbit, after measuring one cycle of it
    /// (on by default). Honoured by the ensemble engine ([`crate::diagnose_all`]), on which the
    /// experiments run; [`Run::diagnose`], the plain path that reports every step, always
    /// runs to `t_end`.
    pub early_stop: bool,
}

impl Default for DiagnosticsOptions {
    /// Amplitudes, sections (the last [`SECTION_LIMIT`]) and regime only.
    fn default() -> Self {
        Self {
            lyapunov: false,
            lyapunov_spectrum: false,
            spectrum: false,
            section_limit: SECTION_LIMIT,
            early_stop: true,
        }
    }
}

/// Everything [`Run::diagnose`] found about one run. Every number in it is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// How the run ended, and its last state.
    pub outcome: RunOutcome,
    /// Pitch amplitude: the largest `|x|` over the steady window (over the whole run if it
    /// ended before the window began).
    pub a1: f64,
    /// Roll amplitude: the largest `|φ|` over the steady window (over the whole run if it
    /// ended before the window began).
    pub a2: f64,
    /// The most recent stroboscopic sections `t = k·2π/Ω` inside the steady window (at most
    /// [`DiagnosticsOptions::section_limit`]), oldest first.
    pub sections: Vec<Section>,
    /// The kind of motion in the steady window.
    pub classification: regime::Classification,
    /// The largest Lyapunov exponent per unit of model time, averaged over the steady window
    /// (over the whole run if it ended before the window began), when asked for. With
    /// `lyapunov_spectrum` it is the first exponent of the spectrum.
    pub lyapunov: Option<f64>,
    /// How far `lyapunov` can be trusted: the window it was averaged over and its halves'
    /// estimates (`None` for a run that ended before the window's middle).
    pub lyapunov_convergence: Option<ExponentConvergence>,
    /// The four Lyapunov exponents, averaged like `lyapunov`, when asked for; in the order of
    /// the QR vectors, largest first once they have aligned (exponents of nearly equal size
    /// may come in either order over a finite window).
    pub lyapunov_spectrum: Option<[f64; 4]>,
    /// The dominant angular frequencies of `x` and `φ` over the steady window, in the units of
    /// Ω, when asked for and the window holds enough steps.
    pub frequencies: Option<spectrum::Frequencies>,
    /// The amplitude spectra of `x` and `φ` over the steady window, up to 3Ω, with the
    /// frequencies.
    pub spectra: Option<spectrum::Spectra>,
    /// The harmonic amplitudes of `x` at Ω and `φ` at Ω/2, and `x`'s mean, over the steady
    /// window's whole roll cycles (over the converged cycle after an early stop); `None` when
    /// the run ended before the window was whole, the window holds fewer than two forcing
    /// periods, Ω drifts over it, or (for now) the ensemble engine ran it to its end.
    pub harmonics: Option<Harmonics>,
    /// Set when the ensemble engine ended the run early, on a converged periodic orbit (see
    /// [`DiagnosticsOptions::early_stop`]).
    pub early_stop: Option<EarlyStop>,
    /// Set when the ensemble engine ended the run on reaching an attractor its job source
    /// knew (a basin's recurrence): that attractor's index. The amplitudes and
    /// sections are then those of the run so far, not of a steady window.
    pub reached: Option<usize>,
}

/// Where a run that the ensemble engine ended early had converged.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EarlyStop {
    /// The time of the section at which the run had converged.
    pub converged_at: f64,
    /// The period of the orbit, in forcing periods.
    pub period: u32,
    /// The time at which the run ended, one cycle of the orbit later.
    pub t: f64,
}

/// The observers [`Run::diagnose`] runs beside the caller's.
struct WindowRecorder {
    window: SteadyAmplitudes,
    whole_run: SteadyAmplitudes,
    sections: SectionCollector,
    signal: Option<SteadySignal>,
    harmonics: Option<harmonics::HarmonicSums>,
}

impl Observer for WindowRecorder {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        self.window.on_step(step, t, y);
        self.whole_run.on_step(step, t, y);
        if let Some(signal) = &mut self.signal {
            signal.on_step(step, t, y);
        }
        if let Some(sums) = &mut self.harmonics {
            sums.on_step(step, t, y);
        }
    }

    fn on_section(&mut self, section: &Section) {
        self.sections.on_section(section);
        if let Some(sums) = &mut self.harmonics {
            sums.on_section(section);
        }
    }
}

impl<S: ForcedSystem + Clone> Run<S> {
    /// Integrates the run with the flow the options need — the plain model, or the model with
    /// one or four tangent vectors — feeding `observer` every step and section as
    /// [`Run::simulate`] does, and returns the diagnosis.
    ///
    /// `stop` is polled as in [`Run::simulate`]; an interrupted run is diagnosed on what exists
    /// of its window. When the run capsized or diverged, the amplitudes and the exponent are
    /// over what exists of the window, or of the run if it ended before the window began.
    /// The spectra reach up to 3Ω, Ω as at the end of the run (where the window is; for a
    /// forcing of many frequencies, its fastest).
    pub fn diagnose<O: Observer + ?Sized>(
        &self,
        opts: &DiagnosticsOptions,
        observer: &mut O,
        stop: Option<&AtomicBool>,
    ) -> Diagnosis {
        let window_start = self.steady_start();
        let mut recorder = WindowRecorder {
            window: SteadyAmplitudes::new(window_start),
            whole_run: SteadyAmplitudes::new(0.0),
            sections: SectionCollector::new(window_start, opts.section_limit),
            signal: opts
                .spectrum
                .then(|| SteadySignal::new(window_start, self.spec().dt)),
            harmonics: self.harmonic_sums(),
        };
        let mut observers = (observer, &mut recorder);
        let (outcome, lyapunov, lyapunov_convergence, lyapunov_spectrum) = if opts.lyapunov_spectrum
        {
            let mut flow = TangentFlow::<20, S>::for_run(self);
            let outcome = self.integrate(&mut flow, &mut observers, stop);
            let exponents = flow.spectrum();
            (
                outcome,
                exponents.map(|e| e[0]),
                flow.convergence(),
                exponents,
            )
        } else if opts.lyapunov {
            let mut flow = TangentFlow::<8, S>::for_run(self);
            let outcome = self.integrate(&mut flow, &mut observers, stop);
            (outcome, flow.running_exponent(), flow.convergence(), None)
        } else {
            (self.simulate(&mut observers, stop), None, None, None)
        };
        let amplitudes = if recorder.window.samples > 0 {
            recorder.window
        } else {
            recorder.whole_run
        };
        let sections = recorder.sections.into_sections();
        let classification = regime::classify(
            &outcome.ending,
            &sections,
            amplitudes.a1,
            amplitudes.a2,
            lyapunov,
        );
        let analysed = recorder.signal.and_then(|signal| {
            signal.analyse(3.0 * self.system().forcing_frequency(self.spec().t_end))
        });
        let (frequencies, spectra) = match analysed {
            Some((frequencies, spectra)) => (Some(frequencies), Some(spectra)),
            None => (None, None),
        };
        Diagnosis {
            outcome,
            a1: amplitudes.a1,
            a2: amplitudes.a2,
            sections,
            classification,
            lyapunov,
            lyapunov_convergence,
            lyapunov_spectrum,
            frequencies,
            spectra,
            harmonics: recorder.harmonics.and_then(|sums| sums.harmonics()),
            early_stop: None,
            reached: None,
        }
    }

    /// The sums of the harmonic amplitudes over the steady window, if the forcing is one
    /// harmonic and Ω holds still over the window.
    fn harmonic_sums(&self) -> Option<harmonics::HarmonicSums> {
        if !self.system().has_sections() {
            return None;
        }
        let (start, end) = (self.steady_start(), self.spec().t_end);
        let omega = self.system().params_at(start).omega;
        (self.system().params_at(end).omega == omega)
            .then(|| harmonics::HarmonicSums::over_window(omega, start, end))
            .flatten()
    }
}

#[cfg(test)]
mod tests {
    use super::regime::Regime;
    use super::*;
    use crate::model::{Params, IC_A, IC_B};
    use crate::simulation::{Ending, RunSpec};

    fn paper_run(omega2: f64, f1: f64, initial: [f64; 4]) -> Run {
        let params = Params {
            omega2,
            f1,
            ..Params::default()
        };
        RunSpec::paper(params, State::from(initial))
            .validate()
            .unwrap()
    }

    fn everything() -> DiagnosticsOptions {
        DiagnosticsOptions {
            lyapunov: true,
            spectrum: true,
            ..DiagnosticsOptions::default()
        }
    }

    fn diagnosed(run: &Run, opts: &DiagnosticsOptions) -> Diagnosis {
        run.diagnose(opts, &mut (), None)
    }

    #[test]
    fn fig3_is_periodic_with_roll_at_half_the_excitation_frequency() {
        let spec = paper_run(0.51, 0.004, IC_A);
        let d = diagnosed(&spec, &everything());
        assert_eq!(d.outcome.ending, Ending::Completed);
        assert_eq!(d.classification.regime, Regime::Periodic, "{d:?}");
        assert_eq!(d.classification.period, Some(2));
        assert!(d.classification.roll_excited);
        assert!(
            d.lyapunov.unwrap() < -regime::NEUTRAL_EXPONENT,
            "{:?}",
            d.lyapunov
        );
        // Measured: 8.9e-6 and 4.1e-5 off, relative.
        let f = d.frequencies.unwrap();
        assert!((f.x / 1.04 - 1.0).abs() < 1e-4, "pitch at {}", f.x);
        assert!((f.phi / 0.52 - 1.0).abs() < 1e-4, "roll at {}", f.phi);
        let spectra = d.spectra.unwrap();
        // The spectra reach up to 3Ω, within one bin of the window's (2π/300).
        let top = *spectra.omega.last().unwrap();
        assert!(
            top <= 3.0 * 1.04 && top > 3.0 * 1.04 - 0.05,
            "spectra up to {top}"
        );
        assert!(spectra.omega.len() < 400);
        // Ω holds still: the harmonics over the window's whole roll cycles are there, the
        // roll's at Ω/2 that of a nearly sinusoidal roll of amplitude a2.
        let h = d.harmonics.expect("harmonics of a fixed-Ω run");
        assert!(h.periods > 0 && h.periods.is_multiple_of(2), "{h:?}");
        assert!(
            (h.roll / d.a2 - 1.0).abs() < 0.1,
            "{h:?} against a2 = {}",
            d.a2
        );
    }

    #[test]
    fn fig4_has_settled_into_periodic_motion_by_the_steady_window() {
        // The paper calls fig 4 a "very slowly decreasing beating motion". By t = 2700 the
        // beating has decayed to a return distance of 2·10⁻³ of the amplitude: the window is
        // periodic with period 2 and a negative exponent (see the report in the notes).
        let d = diagnosed(&paper_run(0.54, 0.008, IC_A), &everything());
        assert_eq!(d.classification.regime, Regime::Periodic, "{d:?}");
        assert_eq!(d.classification.period, Some(2));
        assert!(d.lyapunov.unwrap() < -regime::NEUTRAL_EXPONENT);
        let f = d.frequencies.unwrap();
        assert!((f.x / 1.04 - 1.0).abs() < 1e-4 && (f.phi / 0.52 - 1.0).abs() < 1e-4);
    }

    #[test]
    fn fig5_is_chaotic_in_the_steady_window() {
        let spec = paper_run(0.47, 0.02, IC_A);
        let d = diagnosed(&spec, &everything());
        assert_eq!(d.classification.regime, Regime::Chaotic, "{d:?}");
        assert!(d.lyapunov.unwrap() > 3.0 * regime::NEUTRAL_EXPONENT);
        // The section-only rule agrees.
        let sections_only = diagnosed(&spec, &DiagnosticsOptions::default());
        assert_eq!(sections_only.classification.regime, Regime::Chaotic);
        assert_eq!(sections_only.a2, d.a2);
    }

    #[test]
    fn two_attractors_coexist_at_omega2_0_46() {
        let opts = DiagnosticsOptions::default();
        let coupled = diagnosed(&paper_run(0.46, 0.004, IC_A), &opts);
        assert!((coupled.a2 - 0.2785).abs() < 0.005, "a2 = {}", coupled.a2);
        assert!(coupled.classification.roll_excited);
        assert_eq!(coupled.classification.regime, Regime::Periodic);
        assert_eq!(coupled.classification.period, Some(2));
        let pitch_only = diagnosed(&paper_run(0.46, 0.004, IC_B), &opts);
        assert!(pitch_only.a2 < 1e-4, "a2 = {}", pitch_only.a2);
        assert!(!pitch_only.classification.roll_excited);
        assert_eq!(pitch_only.classification.regime, Regime::Periodic);
        assert_eq!(pitch_only.classification.period, Some(1));
    }

    #[test]
    fn a_capsized_run_is_diagnosed_with_finite_numbers() {
        let spec = RunSpec {
            initial: State::new(0.0, 0.0, 1.5, 2.0),
            t_end: 100.0,
            ..RunSpec::paper(Params::default(), State::from(IC_A))
        }
        .validate()
        .unwrap();
        let opts = DiagnosticsOptions {
            lyapunov_spectrum: true,
            ..everything()
        };
        let d = diagnosed(&spec, &opts);
        assert!(matches!(d.outcome.ending, Ending::Capsized { .. }));
        assert_eq!(d.classification.regime, Regime::Capsized);
        assert!(d.a2 > 1.5 && d.a2.is_finite() && d.a1.is_finite());
        assert!(d.sections.is_empty());
        assert!(d.lyapunov_spectrum.unwrap().iter().all(|e| e.is_finite()));
        assert_eq!(d.lyapunov, d.lyapunov_spectrum.map(|e| e[0]));
        assert!(d.frequencies.is_none());
    }

    #[test]
    fn a_ramp_that_stays_put_is_diagnosed_as_the_fixed_run_exponents_and_all() {
        let spec = RunSpec {
            t_end: 300.0,
            ..*paper_run(0.47, 0.02, IC_A).spec()
        };
        let opts = DiagnosticsOptions {
            lyapunov_spectrum: true,
            ..everything()
        };
        let fixed = diagnosed(&spec.validate().unwrap(), &opts);
        for param in [crate::model::Param::F1, crate::model::Param::Omega] {
            let value = spec.params.get(param);
            let ramp = crate::model::Ramp {
                param,
                from: value,
                to: value,
            };
            let ramped = spec.ramped(ramp).unwrap().diagnose(&opts, &mut (), None);
            assert_eq!(ramped, fixed, "{ramp}");
        }
    }

    #[test]
    fn the_callers_observer_sees_every_step_and_section() {
        #[derive(Default)]
        struct Count {
            steps: u64,
            sections: usize,
        }
        impl Observer for Count {
            fn on_step(&mut self, _: u64, _: f64, _: &State) {
                self.steps += 1;
            }
            fn on_section(&mut self, _: &Section) {
                self.sections += 1;
            }
        }
        let spec = RunSpec {
            t_end: 100.0,
            ..*paper_run(0.51, 0.004, IC_A).spec()
        }
        .validate()
        .unwrap();
        let mut count = Count::default();
        let d = spec.diagnose(&everything(), &mut count, None);
        assert_eq!(count.steps, spec.steps() + 1);
        assert_eq!(
            count.sections,
            (100.0 / spec.params().forcing_period()) as usize + 1
        );
        assert_eq!(d.sections.len(), 2);
        assert_eq!(d.classification.regime, Regime::Transient);
    }
}
