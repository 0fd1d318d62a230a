//! A transient study's own behaviour: lifetimes ordered by δ, censoring that is reported as
//! such, attractors found by Newton with their Floquet rates, results independent of how the
//! trajectories are blocked.

use super::{Ensemble, Settling, TransientSpec};
use crate::analysis::DiagnosticsOptions;
use crate::experiments::{Experiment, ExperimentResult};
use crate::model::{Params, State, IC_A};
use crate::simulation::RunSpec;
use crate::work::Control;

/// Fig 3's parameters (ω2 = 0.51, f1 = 0.004, Ω = 1.04): every start near IC A settles on the
/// period-2 roll orbit.
fn fig3(t_end: f64, n: usize) -> TransientSpec {
    let base = RunSpec {
        t_end,
        ..RunSpec::paper(Params::default(), State::from(IC_A))
    };
    let mut spec = TransientSpec::new(
        base,
        Ensemble::Box {
            n,
            spread: [0.02, 0.0, 0.02, 0.0],
        },
    );
    spec.resamples = 50;
    spec
}

#[test]
fn lifetimes_grow_as_the_distance_shrinks_and_end_on_newtons_orbit() {
    let r = fig3(3000.0, 24).validate().unwrap().run(Control::default());
    assert!(r.completeness.is_complete());
    for (_, t) in &r.trajectories {
        // A tighter δ is reached later (or not at all: censored).
        let known: Vec<f64> = t.lifetimes.iter().map_while(|l| *l).collect();
        assert!(known.windows(2).all(|w| w[0] <= w[1]), "{:?}", t.lifetimes);
        assert!(t.lifetimes.iter().skip(known.len()).all(Option::is_none));
    }
    let orbits: Vec<_> = r
        .attractors
        .iter()
        .filter(|a| a.settling == Settling::Orbit)
        .collect();
    assert_eq!(orbits.len(), 1, "{}", r.summary());
    let orbit = orbits[0];
    assert_eq!(orbit.period, Some(2));
    // The orbit's roll amplitude is the plain run's from IC A (its largest |φ| on the steady
    // window, sampled every step: within a few thousandths).
    let run = r.spec.base.validate().unwrap();
    let plain = run.diagnose(&DiagnosticsOptions::default(), &mut (), None);
    assert!(
        (orbit.a2.unwrap() - plain.a2).abs() < 2e-3,
        "{} against {}",
        r.summary(),
        plain.a2
    );
    // Stable, and its slowest rate near the damping's (−c/2 = −0.0025).
    let mu = orbit.floquet_rate.unwrap();
    assert!((-0.004..-0.001).contains(&mu), "μ = {mu}");
    // The linear approach: from 0.1 to 0.01 takes about ln(10)/|μ| for every trajectory that
    // gets that close, whatever its start.
    let expected = (10f64).ln() / mu.abs();
    for (_, t) in &r.trajectories {
        if let (Some(a), Some(b)) = (t.lifetimes[1], t.lifetimes[4]) {
            assert!(
                ((b - a) - expected).abs() < 0.35 * expected,
                "{a} → {b}, against {expected}"
            );
        }
    }
}

#[test]
fn trajectories_not_settled_by_t_end_are_censored_never_given_t_end() {
    // At T = 300 nothing is within 0.005 of its orbit yet.
    let mut spec = fig3(300.0, 12);
    spec.deltas = vec![0.2, 0.005];
    let r = spec.validate().unwrap().run(Control::default());
    let tight = &r.distances[1];
    assert_eq!(tight.events, 0, "{}", r.summary());
    assert_eq!(tight.censored, 12);
    assert!(tight.escape.is_none());
    for (_, t) in &r.trajectories {
        assert_ne!(t.lifetimes[1], Some(300.0));
        assert_eq!(t.lifetimes[1], None);
    }
    let table = r.tables().remove(0);
    let tight = table.header.iter().position(|h| h == "tau_0.005").unwrap();
    for row in table.rows {
        assert_eq!(row[tight], "", "a censored lifetime is written empty");
    }
}

#[test]
fn results_do_not_depend_on_the_block_size() {
    let study = fig3(1500.0, 20).validate().unwrap();
    let whole = study.run(Control::default());
    let blocked = study.run(Control::default().with_blocks(3));
    assert_eq!(whole.trajectories, blocked.trajectories);
    assert_eq!(whole.attractors, blocked.attractors);
}

#[test]
fn bad_settings_are_refused_by_name() {
    let bad = |spec: TransientSpec, needle: &str| {
        let e = spec.validate().unwrap_err().to_string();
        assert!(e.contains(needle), "{e} should name {needle}");
    };
    let mut s = fig3(100.0, 4);
    s.deltas = vec![0.01, 0.1];
    bad(s, "delta");
    let mut s = fig3(100.0, 4);
    s.deltas = vec![1e-6];
    bad(s, "delta");
    let mut s = fig3(100.0, 4);
    s.tail_from = Some(200.0);
    bad(s, "tail-from");
    bad(fig3(100.0, 0), "n");
    let mut s = fig3(100.0, 4);
    s.ensemble = Ensemble::Box {
        n: 4,
        spread: [f64::NAN, 0.0, 0.0, 0.0],
    };
    bad(s, "spread");
    let mut s = fig3(100.0, 4);
    s.ensemble = Ensemble::Given(vec![[-1.5, 0.0, 0.0, 0.0]]);
    bad(s, "1 + x");
}

#[test]
fn the_exponent_on_the_attractor_is_the_orbits_floquet_rate() {
    // Settled within 0.01 of fig 3's roll orbit, a trajectory's tangent vector shrinks at the
    // orbit's slowest Floquet rate ln|m_max| / (2·2π/Ω); over the ~17 000 time units after
    // settling the finite-time exponent must be that rate within 5 %.
    let mut spec = fig3(20_000.0, 4);
    spec.deltas = vec![0.1, 0.01];
    let r = spec.validate().unwrap().run(Control::default());
    let orbit = &r.attractors[0];
    let mu = orbit.floquet_rate.unwrap();
    for (_, t) in &r.trajectories {
        assert_eq!(t.settling, Settling::Orbit);
        let ftle = t.ftle_attractor.expect("settled long before T");
        assert!(
            (ftle - mu).abs() < 0.05 * mu.abs(),
            "FTLE {ftle:e} against the Floquet rate {mu:e}"
        );
        assert!(t.ftle_transient.is_some_and(f64::is_finite));
    }
}

/// A chaotic transient (calibrated here): ω2 = 0.4175, f1 = 0.02, Ω = 1.04, where the
/// trajectories from around IC A wander on a chaotic saddle (positive exponent over their
/// transient) before settling on the period-2 roll orbit.
fn chaotic_transient(dt: f64, n: usize) -> TransientSpec {
    let params = Params {
        omega2: 0.4175,
        f1: 0.02,
        ..Params::default()
    };
    let base = RunSpec {
        dt,
        ..RunSpec::paper(params, State::from(IC_A))
    };
    let mut spec = TransientSpec::new(
        base,
        Ensemble::Box {
            n,
            spread: [0.1, 0.0, 0.1, 0.0],
        },
    );
    spec.deltas = vec![0.2, 0.05, 0.02];
    spec.resamples = 300;
    spec
}

#[test]
fn a_chaotic_transients_escape_rate_depends_neither_on_the_distance_nor_on_the_step() {
    let r = chaotic_transient(0.01, 400)
        .validate()
        .unwrap()
        .run(Control::default());
    let summary = r.summary();
    let escapes: Vec<_> = r
        .distances
        .iter()
        .map(|d| d.escape.expect("an exponential tail at every δ"))
        .collect();
    for (i, a) in escapes.iter().enumerate() {
        // Exponential, and the same κ at every δ: each within the others' intervals.
        assert!(a.ks_p_value > 0.01, "{summary}");
        for b in &escapes[i + 1..] {
            assert!(
                b.kappa_interval[0] <= a.kappa && a.kappa <= b.kappa_interval[1],
                "{summary}"
            );
        }
    }
    // Not the linear approach: the orbit's |μ| is outside the interval, and the saddle
    // stretches (its exponent positive by many standard errors).
    let mu = r.attractors[0].floquet_rate.unwrap().abs();
    assert!(escapes[0].kappa_interval[1] < mu, "{summary}");
    let lyapunov = r.saddle.lyapunov.unwrap();
    assert!(lyapunov.mean > 5.0 * lyapunov.error, "{summary}");
    let kg = r.distances[0].kantz_grassberger.unwrap();
    assert!(kg.ks_entropy > 0.0 && (0.0..1.0).contains(&kg.partial_dimension));
    // The numbers README.md quotes ("Transients"), to the digits it quotes them: κ = 1.20–1.26
    // × 10⁻³ at every δ, each interval within 1.04–1.44 × 10⁻³, |μ| = 1.92 × 10⁻³, λ = 0.0159
    // ± 0.0003.
    let rounds_to = |value: f64, quoted: f64, unit: f64| (value - quoted).abs() <= 0.5 * unit;
    for e in &escapes {
        assert!((1.195e-3..1.265e-3).contains(&e.kappa), "{summary}");
        assert!(e.kappa_interval[0] >= 1.035e-3 && e.kappa_interval[1] < 1.445e-3);
    }
    assert!(rounds_to(mu, 1.92e-3, 1e-5), "{summary}");
    assert!(rounds_to(lyapunov.mean, 0.0159, 1e-4), "{lyapunov:?}");
    assert!(rounds_to(lyapunov.error, 0.0003, 1e-4), "{lyapunov:?}");

    // dt halved: the same escape rate, and most lifetimes within one forcing period.
    let half = chaotic_transient(0.005, 400)
        .validate()
        .unwrap()
        .run(Control::default());
    let e = half.distances[0].escape.unwrap();
    assert!(
        e.kappa_interval[0] <= escapes[0].kappa && escapes[0].kappa <= e.kappa_interval[1],
        "{summary}\n{}",
        half.summary()
    );
    // As quoted: κ = 1.23–1.27 × 10⁻³ at every δ, λ = 0.0156 ± 0.0003.
    for d in &half.distances {
        let kappa = d.escape.unwrap().kappa;
        assert!((1.225e-3..1.275e-3).contains(&kappa), "{}", half.summary());
    }
    let lyapunov = half.saddle.lyapunov.unwrap();
    assert!(rounds_to(lyapunov.mean, 0.0156, 1e-4), "{lyapunov:?}");
    assert!(rounds_to(lyapunov.error, 0.0003, 1e-4), "{lyapunov:?}");
    let period = r.spec.base.params.forcing_period();
    let (mut both, mut close) = (0, 0);
    for ((_, a), (_, b)) in r.trajectories.iter().zip(&half.trajectories) {
        if let (Some(x), Some(y)) = (a.lifetimes[0], b.lifetimes[0]) {
            both += 1;
            close += usize::from((x - y).abs() <= period * 1.001);
        }
    }
    // A chaotic trajectory's lifetime is sensitive: the step's error grows like e^{λt} and
    // moves the lifetimes past t ≈ ln(10⁹)/λ ≈ 1300; the median is 600.
    assert!(close * 10 >= both * 7, "{close} of {both} within a period");
}

/// What a cloud watcher was shown: the attractors, and per section its index, time, present
/// count and points.
#[derive(Default)]
struct Shown {
    attractors: Vec<super::Attractor>,
    sections: Vec<(u64, f64, usize, Vec<super::CloudPoint>)>,
}

impl super::CloudWatcher for Shown {
    fn attractors(&mut self, attractors: &[super::Attractor]) {
        self.attractors = attractors.to_vec();
    }
    fn section(&mut self, k: u64, t: f64, points: &[super::CloudPoint], present: usize) {
        self.sections.push((k, t, present, points.to_vec()));
    }
}

#[test]
fn the_cloud_run_is_the_plain_run_and_shows_every_trajectory_at_its_sections() {
    // Fig 2c's chaotic transient: some trajectories still far from their orbit at the end.
    let base = RunSpec {
        t_end: 600.0,
        ..RunSpec::paper(
            Params {
                omega2: 0.46,
                f1: 0.008,
                ..Params::default()
            },
            State::from(IC_A),
        )
    };
    let mut spec = TransientSpec::new(
        base,
        Ensemble::Box {
            n: 45,
            spread: [0.3, 0.0, 0.3, 0.0],
        },
    );
    spec.resamples = 20;
    let study = spec.validate().unwrap();
    let plain = study.run(Control::default());
    let mut shown = Shown::default();
    let every = 7;
    let cloud = study.run_with_cloud(Control::default(), every, &mut shown);
    assert_eq!(cloud, plain, "the same result, bit for bit");
    assert_eq!(shown.attractors, plain.attractors);
    // Sections 0, 7, 14, … and the last one (k = 99 at T = 600, Ω = 1.04).
    let period = base.params.forcing_period();
    let last = (600.0 / period).floor() as u64;
    let ks: Vec<u64> = shown.sections.iter().map(|s| s.0).collect();
    let mut expected: Vec<u64> = (0..=last).step_by(every as usize).collect();
    if !last.is_multiple_of(every) {
        expected.push(last);
    }
    assert_eq!(ks, expected);
    for (k, t, present, points) in &shown.sections {
        assert_eq!(*t, *k as f64 * period);
        assert_eq!(*present, 45);
        let mut ids: Vec<usize> = points.iter().map(|p| p.trajectory).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), points.len(), "each trajectory once at k = {k}");
    }
    // Everyone is in the cloud at the start, at its initial state.
    let (_, _, _, first) = &shown.sections[0];
    assert_eq!(first.len(), 45);
    for p in first {
        assert_eq!(p.state, study.initials()[p.trajectory]);
    }
    // At the last section: a trajectory is shown settled on its attractor exactly when its
    // lifetime at the largest δ is known; a capsized one has left the cloud.
    let (_, _, _, end) = shown.sections.last().unwrap();
    let at_end: std::collections::HashMap<usize, Option<usize>> =
        end.iter().map(|p| (p.trajectory, p.settled_on)).collect();
    let mut settled = 0;
    for ((i, t), &a) in plain.trajectories.iter().zip(&plain.attractor_of) {
        match t.settling {
            Settling::Capsized => assert!(!at_end.contains_key(i)),
            Settling::Orbit => {
                let expected = t.lifetimes[0].map(|_| a);
                assert_eq!(at_end[i], expected, "trajectory {i}");
                settled += usize::from(expected.is_some());
            }
            Settling::Unsettled => assert_eq!(at_end[i], None),
        }
    }
    assert!(settled > 0 && settled < 45, "{settled} settled by T = 600");
}

#[test]
fn a_stopped_cloud_run_keeps_no_trajectory_half_done() {
    let study = fig3(600.0, 20).validate().unwrap();
    let stop = std::sync::atomic::AtomicBool::new(true);
    let mut shown = Shown::default();
    let r = study.run_with_cloud(Control::new(&stop), 1, &mut shown);
    assert!(!r.completeness.is_complete());
    assert!(r.trajectories.is_empty());
    assert!(shown.sections.is_empty(), "a stopped study shows no cloud");
}

#[test]
fn a_ships_trajectories_end_on_the_ships_own_orbits() {
    // Fig 3's ensemble on a softening ship with quadratic and cubic roll damping: every orbit
    // Newton found is a periodic orbit of the ship's equations (integrated afresh from its
    // first section point, one period brings it back to 1e-8), not of the pendulum's.
    let ship = crate::model::ship::test_ships()[0];
    let mut spec = fig3(1500.0, 8);
    spec.ship = Some(ship.clone());
    let r = spec.validate().unwrap().run(Control::default());
    assert!(r.completeness.is_complete());
    assert!(r.title().contains(&ship.name), "{}", r.title());
    let mut checked = 0;
    for (_, t) in &r.trajectories {
        let Some(orbit) = &t.orbit else { continue };
        let period = f64::from(orbit.period) * r.spec.base.params.forcing_period();
        let once_round = RunSpec {
            t_end: period,
            initial: orbit.points[0],
            ..r.spec.base
        }
        .validate()
        .unwrap();
        let back = |end: State| (end - orbit.points[0]).amax();
        let opts = DiagnosticsOptions::default();
        let by_ship = once_round.with_ship(ship).diagnose(&opts, &mut (), None);
        assert!(
            back(by_ship.outcome.last_state) < 1e-8,
            "{}",
            back(by_ship.outcome.last_state)
        );
        let by_pendulum = once_round.diagnose(&opts, &mut (), None);
        assert!(back(by_pendulum.outcome.last_state) > 1e-4);
        checked += 1;
    }
    assert!(checked >= 4, "{}", r.summary());
}
