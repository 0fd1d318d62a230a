//! The running verdict while a run streams: an [`Observer`] that, once per forcing period,
//! classifies the most recent stroboscopic sections and reports what changed as [`Event`]s.
//!
//! ```text
//! let mut monitor = LiveMonitor::new(&run);
//! run.diagnose(&options, &mut (&mut logger, &mut monitor), Some(&stop));
//! // between polls, in the logger or after the run:
//! for event in monitor.drain_events() { … }
//! if let Some(now) = monitor.latest() { … }
//! ```
//!
//! The verdict is [`regime::classify`] applied to the last [`WINDOW_SECTIONS`] sections (about
//! as many as the paper's steady window holds), with the pitch and roll amplitudes over the
//! same forcing periods and the flow's running exponent estimate from the newest section.
//! That estimate (see [`crate::analysis::lyapunov`]) averages over the whole run until the
//! steady window begins, so early on it still carries the transient; beside it the monitor
//! gives the exponent over the same recent sections alone ([`Snapshot::recent_exponent`], from
//! the tangent vector's log stretch at each), with its uncertainty from the two halves of that
//! window. The section tests (periodicity, convergence) come first and depend on neither.
//!
//! The verdict is recomputed at every section; what that costs against the integration is
//! measured in `docs/CALIBRATION.md`.

use super::regime::QUIET_AMPLITUDE;
use super::regime::{self, Classification, Regime};
use crate::model::{State, PHI, X};
use crate::simulation::{Ending, Observer, Run, Section};
use std::collections::VecDeque;
use std::fmt;

/// Number of recent sections the running verdict looks at.
pub const WINDOW_SECTIONS: usize = 48;

/// Number of consecutive sections with the same verdict before the motion counts as settled
/// into it.
pub const CONFIRM_SECTIONS: usize = 10;

/// Something that happened during the run, for a logger to report.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", tag = "event")]
pub enum Event {
    /// The roll amplitude over the last forcing period rose to [`QUIET_AMPLITUDE`] or more
    /// while the roll mode was off (quiet over the first forcing period, or switched off
    /// since).
    RollSwitchedOn {
        /// Time of the section that ends that forcing period.
        t: f64,
        /// The largest `|φ|` over that forcing period.
        amplitude: f64,
    },
    /// The roll amplitude stayed below [`QUIET_AMPLITUDE`] for the last
    /// [`WINDOW_SECTIONS`] forcing periods.
    RollSwitchedOff {
        /// Time of the section that ends the window.
        t: f64,
    },
    /// The running verdict on a full window of [`WINDOW_SECTIONS`] sections has been the same
    /// non-transient regime for [`CONFIRM_SECTIONS`] sections and differs from the last one
    /// settled into.
    Settled {
        /// Time of the first section of that run of identical verdicts.
        t: f64,
        /// The regime settled into.
        regime: Regime,
        /// Its period in forcing periods, for periodic motion.
        period: Option<u32>,
    },
    /// The roll angle passed the capsize angle.
    Capsized {
        /// Time of the step.
        t: f64,
        /// The roll angle there, in radians.
        phi: f64,
    },
}

impl Event {
    /// When it happened.
    pub fn t(&self) -> f64 {
        match *self {
            Event::RollSwitchedOn { t, .. }
            | Event::RollSwitchedOff { t }
            | Event::Settled { t, .. }
            | Event::Capsized { t, .. } => t,
        }
    }
}

impl fmt::Display for Event {
    /// What happened, in words: `roll mode switched on: |φ| reached 0.0123 rad over the last
    /// forcing period`, `motion settled into periodic with period 2 at t = 1234.5`, ….
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Event::RollSwitchedOn { amplitude, .. } => write!(
                f,
                "roll mode switched on: |φ| reached {amplitude:.4} rad over the last forcing period"
            ),
            Event::RollSwitchedOff { .. } => f.write_str(
                "roll mode switched off: |φ| stayed small over the recent forcing periods",
            ),
            Event::Settled { t, regime, period } => {
                let period = period.map_or(String::new(), |k| format!(" with period {k}"));
                write!(f, "motion settled into {regime}{period} at t = {t:.1}")
            }
            Event::Capsized { t, phi } => write!(
                f,
                "capsized: roll angle {:.1}° at t = {t:.3}",
                phi.to_degrees()
            ),
        }
    }
}

/// The running state of the monitor at the newest section.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    /// Time of the newest section.
    pub t: f64,
    /// Its number of forcing periods.
    pub k: u64,
    /// The flow's running estimate of the largest Lyapunov exponent, if it computes one
    /// (averaged over the whole run until the steady window, over the window after).
    pub exponent: Option<f64>,
    /// The largest exponent over the recent sections alone (the verdict's window), with its
    /// halves: what the motion of the last [`WINDOW_SECTIONS`] forcing periods does, without
    /// the run's earlier transient.
    pub recent_exponent: Option<super::ExponentConvergence>,
    /// The verdict on the last [`WINDOW_SECTIONS`] sections.
    pub classification: Classification,
    /// Distance in state space `(x, ẋ, φ, φ̇)` between the newest section and the one before.
    pub section_step: f64,
    /// Largest `|x|` over the forcing periods of the window.
    pub pitch_amplitude: f64,
    /// Largest `|φ|` over the forcing periods of the window.
    pub roll_amplitude: f64,
}

/// An [`Observer`] giving the running verdict and events of a run. Pure bookkeeping: it draws
/// nothing and logs nothing itself.
#[derive(Debug, Clone)]
pub struct LiveMonitor {
    capsize_angle: f64,
    sections: VecDeque<Section>,
    /// Largest `|x|` and `|φ|` of each of the recent forcing periods.
    period_amplitudes: VecDeque<(f64, f64)>,
    /// Largest `|x|` and `|φ|` so far in the current forcing period.
    current: (f64, f64),
    roll_on: Option<bool>,
    streak: Option<(Regime, Option<u32>, f64, usize)>,
    settled: Option<(Regime, Option<u32>)>,
    capsized: bool,
    latest: Option<Snapshot>,
    events: Vec<Event>,
}

impl LiveMonitor {
    /// A monitor for `run` (it needs the capsize angle).
    pub fn new<S>(run: &Run<S>) -> Self {
        Self {
            capsize_angle: run.spec().capsize_angle,
            sections: VecDeque::with_capacity(WINDOW_SECTIONS + 1),
            period_amplitudes: VecDeque::with_capacity(WINDOW_SECTIONS + 1),
            current: (0.0, 0.0),
            roll_on: None,
            streak: None,
            settled: None,
            capsized: false,
            latest: None,
            events: Vec::new(),
        }
    }

    /// The events since the last call, oldest first.
    pub fn drain_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    /// The state at the newest section, once there is one after the initial state.
    pub fn latest(&self) -> Option<&Snapshot> {
        self.latest.as_ref()
    }

    /// Updates the roll on/off state from the forcing period that just ended.
    fn track_roll(&mut self, t: f64, last_period_roll: f64) {
        let on_now = last_period_roll >= QUIET_AMPLITUDE;
        let quiet_window = self.period_amplitudes.len() >= WINDOW_SECTIONS
            && self
                .period_amplitudes
                .iter()
                .all(|&(_, roll)| roll < QUIET_AMPLITUDE);
        match self.roll_on {
            // The first forcing period sets the state without an event.
            None => self.roll_on = Some(on_now),
            Some(false) if on_now => {
                self.roll_on = Some(true);
                self.events.push(Event::RollSwitchedOn {
                    t,
                    amplitude: last_period_roll,
                });
            }
            Some(true) if quiet_window => {
                self.roll_on = Some(false);
                self.events.push(Event::RollSwitchedOff { t });
            }
            Some(_) => {}
        }
    }

    /// Updates the run of identical verdicts and reports a newly settled regime.
    fn track_verdict(&mut self, t: f64, verdict: &Classification) {
        let key = (verdict.regime, verdict.period);
        let (since, count) = match self.streak {
            Some((regime, period, since, count)) if (regime, period) == key => (since, count + 1),
            _ => (t, 1),
        };
        self.streak = Some((key.0, key.1, since, count));
        if count >= CONFIRM_SECTIONS && key.0 != Regime::Transient && self.settled != Some(key) {
            self.settled = Some(key);
            self.events.push(Event::Settled {
                t: since,
                regime: key.0,
                period: key.1,
            });
        }
    }
}

impl Observer for LiveMonitor {
    fn on_step(&mut self, _step: u64, t: f64, y: &State) {
        self.current.0 = self.current.0.max(y[X].abs());
        self.current.1 = self.current.1.max(y[PHI].abs());
        if !self.capsized && y[PHI].abs() > self.capsize_angle {
            self.capsized = true;
            self.events.push(Event::Capsized { t, phi: y[PHI] });
        }
    }

    fn on_section(&mut self, section: &Section) {
        let section_step = self
            .sections
            .back()
            .map_or(0.0, |previous| (section.state - previous.state).norm());
        self.sections.push_back(*section);
        if self.sections.len() > WINDOW_SECTIONS {
            self.sections.pop_front();
        }
        if section.k == 0 {
            return;
        }
        // The forcing period that ends here (its last step is reported after the section).
        let finished = std::mem::take(&mut self.current);
        self.period_amplitudes.push_back(finished);
        if self.period_amplitudes.len() > WINDOW_SECTIONS {
            self.period_amplitudes.pop_front();
        }
        self.track_roll(section.t, finished.1);
        let (pitch, roll) = self
            .period_amplitudes
            .iter()
            .fold((0.0, 0.0), |(p, r): (f64, f64), &(x, phi)| {
                (p.max(x), r.max(phi))
            });
        let recent = self.sections.make_contiguous();
        let classification = regime::classify(
            &Ending::Completed,
            recent,
            pitch,
            roll,
            section.running_exponent,
        );
        let recent_exponent = recent_exponent(recent);
        if recent.len() == WINDOW_SECTIONS {
            self.track_verdict(section.t, &classification);
        }
        self.latest = Some(Snapshot {
            t: section.t,
            k: section.k,
            exponent: section.running_exponent,
            recent_exponent,
            classification,
            section_step,
            pitch_amplitude: pitch,
            roll_amplitude: roll,
        });
    }
}

/// The largest exponent over `sections` (oldest first) from their tangent vector's log
/// stretch, split at the middle one; `None` without a tangent vector or with fewer than three.
fn recent_exponent(sections: &[Section]) -> Option<super::ExponentConvergence> {
    let (first, last) = (sections.first()?, sections.last()?);
    let middle = sections
        .get(sections.len() / 2)
        .filter(|_| sections.len() >= 3)?;
    let (l0, lm, l1) = (first.log_stretch?, middle.log_stretch?, last.log_stretch?);
    super::ExponentConvergence::from_sums(first.t, (middle.t, lm - l0), last.t, l1 - l0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::DiagnosticsOptions;
    use crate::model::{Params, IC_A, IC_B};
    use crate::simulation::RunSpec;

    fn monitored(spec: &RunSpec) -> LiveMonitor {
        let run = spec.validate().unwrap();
        let mut monitor = LiveMonitor::new(&run);
        let with_exponent = DiagnosticsOptions {
            lyapunov: true,
            ..DiagnosticsOptions::default()
        };
        run.diagnose(&with_exponent, &mut monitor, None);
        monitor
    }

    #[test]
    fn fig3_settles_into_period_two_with_roll_on() {
        let spec = RunSpec::paper(Params::default(), State::from(IC_A));
        let mut monitor = monitored(&spec);
        let events = monitor.drain_events();
        let settled: Vec<_> = events
            .iter()
            .filter_map(|e| match e {
                Event::Settled { t, regime, period } => Some((*t, *regime, *period)),
                _ => None,
            })
            .collect();
        let last = settled.last().expect("settles");
        assert_eq!((last.1, last.2), (Regime::Periodic, Some(2)), "{events:?}");
        assert!(last.0 < 2700.0, "settled at {}", last.0);
        assert!(!events.iter().any(|e| matches!(e, Event::Capsized { .. })));
        let now = monitor.latest().unwrap();
        assert_eq!(now.classification.regime, Regime::Periodic);
        assert!(now.classification.roll_excited);
        assert!(now.exponent.unwrap() < 0.0);
        assert!(monitor.drain_events().is_empty());
    }

    #[test]
    fn the_recent_exponent_of_a_free_decay_is_half_the_smaller_damping() {
        // Linearised at rest the modes decay as e^(−c·t/2): over any window, the recent
        // exponent is −min(c1, c2)/2, and its halves agree.
        let params = Params {
            c1: 0.01,
            f1: 0.0,
            ..Params::default()
        };
        let spec = RunSpec {
            t_end: 1000.0,
            ..RunSpec::paper(params, State::new(0.01, 0.0, 0.01, 0.0))
        };
        let monitor = monitored(&spec);
        let recent = monitor.latest().unwrap().recent_exponent.unwrap();
        let expected = -params.c2 / 2.0;
        assert!(
            (recent.value() - expected).abs() < 0.02 * expected.abs(),
            "{recent:?}"
        );
        assert!(recent.uncertainty() < 0.05 * expected.abs(), "{recent:?}");
        let span = recent.to - recent.from;
        let period = params.forcing_period();
        assert!(
            (span / period - (WINDOW_SECTIONS - 1) as f64).abs() < 1e-6,
            "{recent:?}"
        );
    }

    #[test]
    fn roll_switches_off_when_it_dies_out() {
        // ω2 = 0.46, IC B: the roll-free attractor.
        let params = Params {
            omega2: 0.46,
            ..Params::default()
        };
        let spec = RunSpec::paper(params, State::from(IC_B));
        let mut monitor = monitored(&spec);
        let events = monitor.drain_events();
        let off = events
            .iter()
            .position(|e| matches!(e, Event::RollSwitchedOff { .. }))
            .expect("roll switches off");
        assert!(!events[off..]
            .iter()
            .any(|e| matches!(e, Event::RollSwitchedOn { .. })));
        let now = monitor.latest().unwrap();
        assert_eq!(now.classification.period, Some(1));
        assert!(!now.classification.roll_excited);
    }

    #[test]
    fn capsize_is_an_event() {
        let spec = RunSpec {
            initial: State::new(0.0, 0.0, 1.5, 2.0),
            t_end: 50.0,
            ..RunSpec::paper(Params::default(), State::from(IC_A))
        };
        let mut monitor = monitored(&spec);
        let events = monitor.drain_events();
        assert!(
            matches!(events.last(), Some(Event::Capsized { phi, .. }) if phi.abs() > 1.5),
            "{events:?}"
        );
        let logged = serde_json::to_value(events.last().unwrap()).unwrap();
        assert_eq!(logged["event"], "capsized");
    }
}
