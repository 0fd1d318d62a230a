//! A drifting parameter against the static diagram, at fig 8's parameters (ω2 = 0.51,
//! Ω = 0.96, c1 = c2 = 0.005, f1 drifting): below the no-roll orbit's flip a slow ramp's
//! sections lie on the static diagram's; past it the roll switches on late — a delayed
//! bifurcation — the later the faster the ramp crosses the flip from a given roll.

use pitchroll::analysis::{Event, LiveMonitor};
use pitchroll::continuation::BifurcationKind;
use pitchroll::experiments::bifurcation::BifurcationSpec;
use pitchroll::experiments::orbits::OrbitContinuationSpec;
use pitchroll::experiments::ParamRange;
use pitchroll::experiments::{Experiment, ExperimentResult};
use pitchroll::Control;
use pitchroll::DiagnosticsOptions;
use pitchroll::{Param, Params, Ramp, RampedPitchRoll, State, IC_A, PHI, X};
use pitchroll::{Run, RunSpec, SectionCollector};

/// Fig 8's parameters, f1 = 0 (the preset `fig8`).
fn fig8() -> Params {
    Params {
        omega1: 1.0,
        omega2: 0.51,
        c1: 0.005,
        c2: 0.005,
        f1: 0.0,
        f2: 0.0,
        omega: 0.96,
    }
}

/// f1 from `from` to `to` over `t_end`, from `initial`.
fn ramped(from: f64, to: f64, t_end: f64, initial: State) -> Run<RampedPitchRoll> {
    let ramp = Ramp {
        param: Param::F1,
        from,
        to,
    };
    RunSpec {
        t_end,
        ..RunSpec::paper(fig8(), initial)
    }
    .ramped(ramp)
    .unwrap()
}

/// The no-roll orbit continued in f1 over fig 8's range: its points `(f1, section state)`
/// in order of f1, and the flip where it loses stability.
struct NoRollOrbit {
    points: Vec<(f64, State)>,
    flip: f64,
    flip_state: State,
}

fn no_roll_orbit() -> NoRollOrbit {
    let spec = OrbitContinuationSpec::new(
        RunSpec::paper(fig8(), State::from(IC_A)),
        Param::F1,
        0.0,
        0.03,
    );
    let result = spec.validate().unwrap().run(Control::default());
    assert!(result.completeness().is_complete());
    let branch = &result.branches()[0];
    assert_eq!(branch.period, 1);
    let mut points: Vec<(f64, State)> = branch
        .points
        .iter()
        .map(|p| (p.value, p.orbit.point))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let flip = result
        .bifurcations()
        .iter()
        .find(|b| b.kind == BifurcationKind::Flip && b.branch == 0)
        .expect("the no-roll orbit has a flip in fig 8's range");
    NoRollOrbit {
        points,
        flip: flip.value,
        flip_state: flip.orbit.point,
    }
}

impl NoRollOrbit {
    /// The orbit's section x at `f1`, interpolated between its two nearest points.
    fn x_at(&self, f1: f64) -> f64 {
        let i = self
            .points
            .partition_point(|p| p.0 < f1)
            .clamp(1, self.points.len() - 1);
        let ((a, ya), (b, yb)) = (self.points[i - 1], self.points[i]);
        ya[X] + (yb[X] - ya[X]) * (f1 - a) / (b - a)
    }
}

/// Where the live monitor saw the roll switch on after having seen it off: the time and
/// the parameter's value then.
fn roll_onset(run: &Run<RampedPitchRoll>) -> Option<(f64, f64)> {
    let mut monitor = LiveMonitor::new(run);
    run.diagnose(&DiagnosticsOptions::default(), &mut monitor, None);
    let events = monitor.drain_events();
    let off = events
        .iter()
        .position(|e| matches!(e, Event::RollSwitchedOff { .. }));
    let on = events[off.map_or(0, |i| i + 1)..]
        .iter()
        .find(|e| matches!(e, Event::RollSwitchedOn { .. }))?;
    Some((on.t(), run.system().value_at(on.t())))
}

#[test]
fn below_the_flip_a_slow_ramp_lies_on_the_static_diagram() {
    let orbit = no_roll_orbit();
    // `pitchroll continue --param f1 --from 0 --to 0.03 --omega2 0.51 --omega 0.96`.
    assert!(
        (orbit.flip - 0.0065967).abs() < 1e-6,
        "flip at {}",
        orbit.flip
    );
    let t_end = 100_000.0;
    let run = ramped(0.0, 0.03, t_end, State::from(IC_A));
    let mut sections = SectionCollector::new(0.0, usize::MAX);
    run.simulate(&mut sections, None);
    // IC A's free oscillations have died out (to 0.2·e^(−c/2·t) ≈ 1e-5) by t = 4000; the
    // margin keeps clear of the flip.
    let below: Vec<(f64, f64, f64)> = sections
        .sections()
        .filter(|s| s.t >= 4000.0)
        .map(|s| (run.system().value_at(s.t), s.state[X], s.state[PHI]))
        .filter(|&(f1, _, _)| f1 <= orbit.flip - 5e-4)
        .collect();
    assert!(below.len() > 2000, "{} sections", below.len());
    let mut worst: f64 = 0.0;
    for &(f1, x, phi) in &below {
        worst = worst.max((x - orbit.x_at(f1)).abs());
        assert!(phi.abs() < 1e-3, "roll {phi} at f1 = {f1}");
    }
    // Measured: 1.8e-5 (the orbit's x interpolated between its continued points).
    assert!(
        worst < 3e-5,
        "the ramp's x is {worst} off the no-roll orbit's"
    );

    // Against the paper's static diagram (every value from IC A, T = 3000), where it has no
    // roll: at each of its values, the ramp's nearest section. Measured: within 2.0e-4, the
    // diagram's runs still carrying IC A's transient at T = 3000.
    let diagram = BifurcationSpec::new(
        RunSpec::paper(fig8(), State::from(IC_A)),
        ParamRange::new(Param::F1, 0.0, 0.03, 121),
    )
    .validate()
    .unwrap()
    .run(Control::default());
    let (mut compared, mut worst_static): (usize, f64) = (0, 0.0);
    for column in &diagram.columns {
        let quiet = column.points.iter().all(|p| p.1.abs() < 1e-3);
        if !quiet || column.value < below[0].0 || column.value > orbit.flip - 5e-4 {
            continue;
        }
        let nearest = below
            .iter()
            .min_by(|a, b| {
                (a.0 - column.value)
                    .abs()
                    .total_cmp(&(b.0 - column.value).abs())
            })
            .unwrap();
        for &(x, _) in &column.points {
            worst_static = worst_static.max((x - nearest.1).abs());
            assert!(
                (x - nearest.1).abs() < 3e-4,
                "at f1 = {}: static x = {x}, ramp x = {} (at f1 = {})",
                column.value,
                nearest.1,
                nearest.0
            );
        }
        compared += 1;
    }
    assert!(
        compared >= 4,
        "only {compared} roll-free values of the static diagram"
    );
    eprintln!(
        "f1 ramp over {t_end}: {} sections with f1 from {:.6} to {:.6} within {worst:.1e} of the \
         no-roll orbit's x (flip at {:.7}); within {worst_static:.1e} of the static diagram's \
         at its {compared} roll-free values there",
        below.len(),
        below[0].0,
        below[below.len() - 1].0,
        orbit.flip
    );
}

#[test]
fn the_roll_switches_on_past_the_flip_the_later_the_faster_the_ramp_crosses_it() {
    let orbit = no_roll_orbit();
    // From the no-roll orbit at the flip with a roll of 1e-6, f1 rising by 0.003.
    let mut seeded = orbit.flip_state;
    seeded[PHI] = 1e-6;
    let onsets: Vec<f64> = [2_000.0, 10_000.0, 50_000.0]
        .iter()
        .map(|&t_end| {
            let run = ramped(orbit.flip, orbit.flip + 0.003, t_end, seeded);
            roll_onset(&run).expect("the roll switches on").1
        })
        .collect();
    eprintln!(
        "from a roll of 1e-6 at the flip: roll on at f1 = {onsets:?} for ramps over 2000, \
         10000, 50000"
    );
    assert!(
        onsets.windows(2).all(|w| w[0] > w[1]) && onsets[2] > orbit.flip + 1e-4,
        "roll onsets at f1 = {onsets:?} for ramps over 2000, 10000, 50000 (flip at {})",
        orbit.flip
    );
}

#[test]
fn from_far_below_the_delay_does_not_vanish_as_the_ramp_slows() {
    // f1 from 0, IC A: the roll decays for as long as the no-roll orbit is stable, the more
    // the slower the ramp, and must grow back as much past the flip.
    let flip = no_roll_orbit().flip;
    let onsets: Vec<f64> = [50_000.0, 100_000.0]
        .iter()
        .map(|&t_end| {
            let run = ramped(0.0, 0.03, t_end, State::from(IC_A));
            roll_onset(&run).expect("the roll switches off, then on").1
        })
        .collect();
    eprintln!("from f1 = 0, IC A: roll on at f1 = {onsets:?} for ramps over 50000, 100000");
    for &onset in &onsets {
        assert!(
            onset > flip + 1e-3,
            "roll onset at f1 = {onset}, flip at {flip}"
        );
    }
    assert!(
        (onsets[0] - onsets[1]).abs() < 2e-4,
        "onsets at f1 = {onsets:?} for ramps over 50000 and 100000"
    );
}
