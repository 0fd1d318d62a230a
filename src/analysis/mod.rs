//! TEMPORARY STAND-IN (lead's compile stub; replaced by the diagnostics helper's module).
pub mod regime {
    #[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
    pub enum Regime {
        Periodic,
        Transient,
    }
    impl std::fmt::Display for Regime {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "{self:?}")
        }
    }
    #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
    pub struct Classification {
        pub regime: Regime,
        pub period: Option<u32>,
        pub roll_excited: bool,
    }
}
pub mod spectrum {
    #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
    pub struct Frequencies {
        pub x: f64,
        pub phi: f64,
    }
    #[derive(Debug, Clone, PartialEq)]
    pub struct Spectra;
}
use crate::simulation::*;
use std::sync::atomic::AtomicBool;
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DiagnosticsOptions {
    pub lyapunov: bool,
    pub lyapunov_spectrum: bool,
    pub spectrum: bool,
}
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    pub outcome: RunOutcome,
    pub a1: f64,
    pub a2: f64,
    pub sections: Vec<Section>,
    pub classification: regime::Classification,
    pub lyapunov: Option<f64>,
    pub lyapunov_spectrum: Option<[f64; 4]>,
    pub frequencies: Option<spectrum::Frequencies>,
    pub spectra: Option<spectrum::Spectra>,
}
pub fn diagnose<O: Observer>(
    spec: &RunSpec,
    _opts: &DiagnosticsOptions,
    observer: &mut O,
    stop: &AtomicBool,
) -> Diagnosis {
    let mut flow = ModelFlow::for_spec(spec);
    let mut obs = (
        observer,
        (
            SteadyAmplitudes::new(spec.steady_start()),
            SectionCollector::new(spec.steady_start()),
        ),
    );
    let outcome = simulate(spec, &mut flow, &mut obs, stop);
    let (_, (amp, sec)) = obs;
    Diagnosis {
        outcome,
        a1: amp.a1,
        a2: amp.a2,
        sections: sec.sections,
        classification: regime::Classification {
            regime: regime::Regime::Transient,
            period: None,
            roll_excited: amp.a2 > 1e-3,
        },
        lyapunov: None,
        lyapunov_spectrum: None,
        frequencies: None,
        spectra: None,
    }
}
