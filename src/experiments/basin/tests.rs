//! A basin's own behaviour: the unsettled class, its table's columns.

use super::BasinSpec;
use crate::experiments::{Experiment, ExperimentResult};
use crate::model::{Params, State, IC_A};
use crate::output::write_csv;
use crate::simulation::RunSpec;
use crate::work::Control;

/// Fig 2b's basin (ω2 = 0.46, f1 = 0.004, Ω = 1.04) over (x(0), φ(0)) ∈ [−0.6, 0.6]², `n × n`
/// cells, runs of `t_end`.
fn fig2b_plane(t_end: f64, n: usize) -> BasinSpec {
    let params = Params {
        omega2: 0.46,
        omega: 1.04,
        f1: 0.004,
        ..Params::default()
    };
    let base = RunSpec {
        t_end,
        ..RunSpec::paper(params, State::from(IC_A))
    };
    BasinSpec::paper_plane(base, (-0.6, 0.6), (-0.6, 0.6), n, n)
}

#[test]
fn cells_that_have_not_settled_form_one_class_not_one_attractor_each() {
    // At T = 20 no cell of the fig 2b plane has settled, even after three extensions.
    let r = fig2b_plane(20.0, 8)
        .validate()
        .unwrap()
        .run(Control::default());
    assert_eq!(r.attractors.len(), 1, "{}", r.summary());
    let unsettled = &r.attractors[0];
    assert!(!unsettled.settled && !unsettled.no_roll);
    assert_eq!(unsettled.cells, 64);
    assert!(
        unsettled.description.contains("not settled by t = 80"),
        "{}",
        unsettled.description
    );
    // The unsettled class is grey in the figures and the recordings.
    #[cfg(any(feature = "figures", feature = "recording"))]
    assert_eq!(r.attractor_colours()[0], [200, 200, 200]);
    // Settled cells keep their attractors, and the unsettled class (if any) comes last.
    let settled = fig2b_plane(3000.0, 3)
        .validate()
        .unwrap()
        .run(Control::default());
    assert!(
        settled.attractors.iter().all(|a| a.settled),
        "{}",
        settled.summary()
    );
}

#[test]
fn the_grid_table_has_exactly_its_columns() {
    let mut spec = fig2b_plane(300.0, 2);
    spec.u.from = -0.1;
    spec.u.to = 0.1;
    spec.v.from = -0.1;
    spec.v.to = 0.1;
    let r = spec.validate().unwrap().run(Control::default());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("b.csv");
    let grid = r.tables().into_iter().next().unwrap();
    write_csv(&path, r.completeness, grid).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with("u,v,attractor,a2,regime,ended_at\n-0.1,-0.1,"),
        "{text}"
    );
    assert_eq!(text.lines().count(), 5);
}
