use super::*;
use crate::model::{Param, IC_A};
use crate::theory::{Branch, SlowFlow, TheoryBifurcationKind};

#[test]
fn the_table_has_a_row_per_fixed_point_and_the_bifurcations_beside_it() {
    let spec = TheorySpec::new(
        Params::default(),
        ParamRange::new(Param::Omega2, 0.40, 0.60, 41),
    );
    let result = spec.validate().unwrap().run(Control::default());
    assert!(result.completeness.is_complete());
    let tables = result.tables();
    let rows: Vec<Vec<String>> = tables.into_iter().next().unwrap().rows.collect();
    let expected: usize = result.points.iter().map(|p| p.fixed_points.len()).sum();
    assert_eq!(rows.len(), expected);
    assert!(rows.iter().all(|r| r.len() == 8));
    let flips = result
        .bifurcations
        .iter()
        .filter(|b| b.kind == TheoryBifurcationKind::Flip)
        .count();
    assert_eq!(flips, 2);
    assert!(result.json().is_some());
}

#[test]
fn a_bad_range_is_refused_before_any_work() {
    for range in [
        ParamRange::new(Param::Omega2, 0.4, 0.4, 3),
        ParamRange::new(Param::Omega2, -0.1, 0.6, 3),
        ParamRange::new(Param::Omega2, 0.4, 0.6, 0),
    ] {
        assert!(
            TheorySpec::new(Params::default(), range)
                .validate()
                .is_err(),
            "{range:?}"
        );
    }
}

/// Fig 3's run from IC A: the slow flow from the same initial condition settles on its stable
/// coupled fixed point, and the model's envelope on the period-2 orbit, whose harmonics are
/// within the theory's first-order error of it.
#[test]
fn the_slow_flow_beside_fig_3_settles_where_the_model_does() {
    let mut run = RunSpec::paper(Params::default(), State::from(IC_A));
    run.t_end = 6000.0;
    let result = EnvelopeSpec::new(run)
        .validate()
        .unwrap()
        .run(Control::default());
    assert!(result.completeness.is_complete());
    let flow = SlowFlow::new(&Params::default()).unwrap();
    let upper = flow
        .coupled()
        .into_iter()
        .find(|p| p.branch == Branch::CoupledUpper && p.stable())
        .unwrap();
    let (_, t1, t2) = result.theory_amplitudes().last().unwrap();
    assert!(
        (t1 - upper.a1).abs() < 1e-6 && (t2 - upper.a2).abs() < 1e-6,
        "{t1} {t2} vs {upper:?}"
    );
    let (_, m1, m2) = result.model_amplitudes().last().unwrap();
    assert!((m2 - t2).abs() < 0.05 * t2, "roll: model {m2}, theory {t2}");
    assert!(
        (m1 - t1).abs() < 0.25 * t1,
        "pitch: model {m1}, theory {t1}"
    );
    let table = result.tables().into_iter().next().unwrap();
    assert_eq!(result.samples.len(), table.rows.count());
}
