//! The continuation of periodic orbits as an experiment: stops, branches bridging two flips,
//! no-roll branches cut by the pitch resonance; and against sweeps of the same parameters —
//! tracked sweeps jump where the orbits flip, and the stable orbits are what the runs find.

use super::*;
use crate::analysis::DiagnosticsOptions;
use crate::continuation::branch::{BifurcationKind, BranchEnd};
use crate::continuation::orbit::Shooting;
use crate::experiments::sweep::Tracking;
use crate::experiments::NamedIc;
use crate::model::{Params, IC_A, IC_B};

fn fig6(f1: f64) -> OrbitContinuationResult {
    let params = Params {
        omega2: 0.51,
        f1,
        ..Params::default()
    };
    OrbitContinuationSpec::new(
        RunSpec::paper(params, State::zeros()),
        Param::Omega,
        0.90,
        1.10,
    )
    .validate()
    .unwrap()
    .run(Control::default())
}

#[test]
fn a_stop_ends_the_branches_and_marks_the_result_incomplete() {
    let params = Params {
        omega2: 0.40,
        ..Params::default()
    };
    let stop = std::sync::atomic::AtomicBool::new(true);
    let r = OrbitContinuationSpec::new(
        RunSpec::paper(params, State::zeros()),
        Param::Omega2,
        0.40,
        0.60,
    )
    .validate()
    .unwrap()
    .run(Control::new(&stop));
    assert!(!r.completeness.is_complete());
    let d = r.diagram.as_ref().unwrap();
    assert!(d.interrupted());
    // The start is kept; nothing was followed from it, and no branch was switched onto.
    assert_eq!(d.branches.len(), 1);
    assert_eq!(d.branches[0].points.len(), 1);
    assert_eq!(
        d.branches[0].ends,
        (Some(BranchEnd::Interrupted), BranchEnd::Interrupted)
    );
}

#[test]
fn a_roll_branch_that_bridges_two_flips_is_followed_once() {
    // Fig 6a: the no-roll orbit is unstable between two flips; the roll branch born at
    // the first turns back at a fold on either side and rejoins the no-roll orbit at the
    // second flip, which starts no second copy of it.
    let r = fig6(0.001);
    let flips: Vec<&Bifurcation> = r
        .bifurcations()
        .iter()
        .filter(|b| b.kind == BifurcationKind::Flip)
        .collect();
    assert_eq!(flips.len(), 2, "{}", r.summary());
    let roll: Vec<&Branch> = r.branches().iter().filter(|b| b.period == 2).collect();
    assert_eq!(roll.len(), 1, "{}", r.summary());
    assert_eq!(roll[0].ends.1, BranchEnd::Rejoined);
    let last = roll[0].points.last().unwrap();
    assert!(
        (last.value - flips[1].value).abs() < 1e-6,
        "{}",
        r.summary()
    );
    let count = |kind| r.bifurcations().iter().filter(|b| b.kind == kind).count();
    assert_eq!(count(BifurcationKind::Fold), 2, "{}", r.summary());
    assert_eq!(count(BifurcationKind::NeimarkSacker), 2, "{}", r.summary());
}

#[test]
fn a_no_roll_branch_cut_by_the_pitch_resonance_is_continued_from_the_other_end() {
    // Fig 6c: at f1 = 0.006 the no-roll orbit's pitch swing reaches the spring's length
    // near Ω = 1; the orbit beyond is continued from Ω = 1.10.
    let r = fig6(0.006);
    let no_roll: Vec<&Branch> = r.branches().iter().filter(|b| b.period == 1).collect();
    assert_eq!(no_roll.len(), 2, "{}", r.summary());
    let span = |b: &Branch| {
        b.points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.value), hi.max(p.value))
            })
    };
    let (first, second) = (span(no_roll[0]), span(no_roll[1]));
    assert!(first.0 <= 0.90 && first.1 < 1.0, "{first:?}");
    assert!(second.1 >= 1.10 && second.0 > 1.0, "{second:?}");
    // Each stops short of the resonance, where its pitch swing nears the spring's length
    // and the orbits grow violently unstable.
    for b in &no_roll {
        let near = b
            .points
            .iter()
            .min_by(|p, q| (p.value - 1.0).abs().total_cmp(&(q.value - 1.0).abs()))
            .unwrap();
        assert!(near.orbit.a1 > 0.9, "{}", near.orbit.a1);
    }
    for b in r.branches() {
        assert_eq!(r.branches()[b.id].id, b.id);
        if let Some(f) = b.born_at {
            assert_eq!(r.bifurcations()[f].kind, BifurcationKind::Flip);
            assert_eq!(
                r.branches()[r.bifurcations()[f].branch].period * 2,
                b.period
            );
        }
    }
}

/// Fig 1a's no-roll orbit continued over ω2 from 0.40 to 0.60, with its roll branches.
fn fig1a() -> Diagram {
    let base = RunSpec::paper(Params::default().with(Param::Omega2, 0.40), State::zeros());
    OrbitContinuationSpec::new(base, Param::Omega2, 0.40, 0.60)
        .validate()
        .unwrap()
        .run(Control::default())
        .diagram
        .unwrap()
}

/// The flips of the no-roll branch, in the order found.
fn flips_on_the_no_roll_branch(d: &Diagram) -> Vec<f64> {
    d.bifurcations
        .iter()
        .filter(|b| b.kind == BifurcationKind::Flip && b.branch == 0)
        .map(|b| b.value)
        .collect()
}

/// The first value of a tracked sweep's pass at which roll is excited.
fn first_roll(direction: Tracking, from: f64, to: f64, points: usize) -> f64 {
    let mut spec = SweepSpec::new(
        RunSpec::paper(Params::default(), State::from(IC_A)),
        ParamRange::new(Param::Omega2, from, to, points),
    );
    spec.tracking = direction;
    spec.ics = vec![NamedIc::new("B", IC_B)];
    let stop = std::sync::atomic::AtomicBool::new(false);
    let r = spec.validate().unwrap().run(Control::new(&stop));
    r.rows
        .iter()
        .find(|row| row.roll_excited)
        .map(|row| row.value)
        .expect("roll somewhere")
}

#[test]
fn tracked_sweeps_start_rolling_at_the_flips() {
    let flips = flips_on_the_no_roll_branch(&fig1a());
    // Up from the no-roll side: the no-roll orbit is followed until it loses stability at
    // the lower flip, where the sweep jumps onto the roll branch.
    let spacing = 0.002;
    let up = first_roll(Tracking::Up, 0.470, 0.510, 21);
    assert!(
        up > flips[0] && up <= flips[0] + spacing + 1e-12,
        "up: {up}, flip {}",
        flips[0]
    );
    // Down from above the band: roll sets in below the upper flip.
    let down = first_roll(Tracking::Down, 0.530, 0.550, 11);
    assert!(
        down < flips[1] && down >= flips[1] - 2.0 * spacing - 1e-12,
        "down: {down}, flip {}",
        flips[1]
    );
}

#[test]
fn stable_orbits_are_the_attractors_the_runs_find() {
    let d = fig1a();
    let system = |omega2| PitchRoll::new(Params::default().with(Param::Omega2, omega2)).unwrap();
    // The stable roll branch's orbit at ω2 = 0.46 (fig 2b's parameters), converged there
    // from the nearest branch point, against a run from IC A.
    let roll = d
        .branches
        .iter()
        .find(|b| b.period == 2 && b.points.iter().any(|p| p.orbit.stable()))
        .unwrap();
    for (omega2, branch) in [(0.46, roll), (0.50, roll), (0.45, &d.branches[0])] {
        let near = branch
            .points
            .iter()
            .min_by(|a, b| {
                (a.value - omega2)
                    .abs()
                    .total_cmp(&(b.value - omega2).abs())
            })
            .unwrap();
        let shooting = Shooting::for_step(&system(omega2), 0.01);
        let orbit = shooting
            .converge(&system(omega2), &near.orbit.point, branch.period)
            .unwrap();
        assert!(orbit.stable());
        // A run started on the orbit stays on it …
        let on = RunSpec::paper(Params::default().with(Param::Omega2, omega2), orbit.point)
            .validate()
            .unwrap()
            .diagnose(&DiagnosticsOptions::default(), &mut (), None);
        assert!(
            (on.a2 - orbit.a2).abs() < 1e-6,
            "{} against {}",
            on.a2,
            orbit.a2
        );
        let second = shooting.map(&system(omega2), &orbit.point, 1, false).state;
        for section in &on.sections {
            let off = (section.state - orbit.point)
                .amax()
                .min((section.state - second).amax());
            assert!(off < 1e-6, "ω2 = {omega2}: a section {off} off the orbit");
        }
        // … and the sweep's runs from IC A or B at that value end on it (a2 within 1e-3).
        let sweep = SweepSpec::new(
            RunSpec::paper(Params::default(), State::from(IC_A)),
            ParamRange::new(Param::Omega2, omega2, omega2, 1),
        );
        let stop = std::sync::atomic::AtomicBool::new(false);
        let rows = sweep.validate().unwrap().run(Control::new(&stop)).rows;
        assert_eq!(rows.len(), 2);
        let found = rows.iter().any(|r| (r.a2 - orbit.a2).abs() < 1e-3);
        assert!(
            found,
            "ω2 = {omega2}: no sweep run ends on a2 = {}: {rows:?}",
            orbit.a2
        );
    }
}

#[test]
fn the_sweep_beside_the_orbits_is_of_their_model() {
    // A ship's orbits with the pendulum's sweep beside them, and the pendulum's with a
    // ship's, are refused by name; the same ship's sweep is taken.
    let ship = crate::model::ship::test_ships()[0].clone();
    let base = RunSpec::paper(Params::default(), State::zeros());
    let range = ParamRange::new(Param::Omega2, 0.44, 0.52, 3);
    let sweep_of = |ship: Option<ShipSpec>| beside_sweep(base, range, true, ship).unwrap();
    let spec = |orbits: Option<ShipSpec>, sweep: Option<ShipSpec>| OrbitContinuationSpec {
        ship: orbits,
        sweep: Some(sweep_of(sweep)),
        ..OrbitContinuationSpec::new(base, Param::Omega2, 0.44, 0.52)
    };
    for (orbits, sweep) in [(Some(ship.clone()), None), (None, Some(ship.clone()))] {
        let refused = spec(orbits, sweep).validate().unwrap_err().to_string();
        assert!(
            refused.contains("with_sweep") && refused.contains("must be of their model"),
            "{refused}"
        );
    }
    assert!(spec(Some(ship.clone()), Some(ship)).validate().is_ok());
}
