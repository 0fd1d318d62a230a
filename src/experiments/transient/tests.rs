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
    assert_eq!(table.header.last().unwrap(), "tau_0.005");
    for row in table.rows {
        assert_eq!(
            row.last().unwrap(),
            "",
            "a censored lifetime is written empty"
        );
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
