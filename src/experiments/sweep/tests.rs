//! A sweep's own behaviour: progress, stops, its table's columns.

use super::SweepSpec;
use crate::experiments::{Experiment, NamedIc, ParamRange};
use crate::model::{Param, Params, State, IC_A};
use crate::output::write_csv;
use crate::simulation::RunSpec;
use crate::work::{Control, FnProgress};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Fig 1a's ω2 from 0.45 to 0.55 in 9 values, ICs A and B, T = 600.
fn small_sweep() -> SweepSpec {
    let params = Params {
        omega2: 0.5,
        omega: 1.04,
        f1: 0.004,
        ..Params::default()
    };
    let base = RunSpec {
        t_end: 600.0,
        ..RunSpec::paper(params, State::from(IC_A))
    };
    SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.45, 0.55, 9))
}

#[test]
fn progress_counts_every_planned_point() {
    let stop = AtomicBool::new(false);
    let done = AtomicU64::new(0);
    let progress = FnProgress::new(|d, planned| {
        assert!(d <= planned);
        done.store(d, Ordering::Relaxed);
    });
    let r = small_sweep()
        .validate()
        .unwrap()
        .run(Control::new(&stop).with_progress(&progress));
    assert_eq!(done.load(Ordering::Relaxed), 18);
    assert_eq!(r.rows.len(), 18);
    // Rows are ordered by value, then IC.
    let labels: Vec<&str> = r.rows.iter().take(4).map(|x| x.ic.as_str()).collect();
    assert_eq!(labels, ["A", "B", "A", "B"]);
}

#[test]
fn a_stop_returns_what_finished_and_marks_the_csv() {
    // Stopped before it starts: nothing runs, the result and the CSV say so.
    let stop = AtomicBool::new(true);
    let r = small_sweep().validate().unwrap().run(Control::new(&stop));
    assert_eq!(r.rows.len(), 0);
    assert!(!r.completeness.is_complete());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.csv");
    write_csv(&path, r.completeness, r.table()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with("# incomplete: 0 of 18 points\nvalue,ic,a1,a2,pitch_harmonic,roll_harmonic,pitch_mean,regime,period,ended_at\n"),
        "{text}"
    );

    // Stopped part-way (from the progress callback after 5 points): fewer points, in order.
    let stop = AtomicBool::new(false);
    let progress = FnProgress::new(|d, _| {
        if d >= 5 {
            stop.store(true, Ordering::Relaxed);
        }
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let sweep = small_sweep().validate().unwrap();
    let r = pool.install(|| sweep.run(Control::new(&stop).with_progress(&progress)));
    let c = r.completeness;
    assert!(c.present >= 4 && c.present < 18, "{c}");
    assert_eq!(c.present, r.rows.len());
    let full = sweep.run(Control::default());
    for row in &r.rows {
        assert!(
            full.rows.contains(row),
            "a finished point equals the full run's"
        );
    }
    // No leftover temporary files.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn the_table_has_exactly_its_columns() {
    let mut spec = small_sweep();
    spec.range.points = 2;
    spec.ics = vec![NamedIc::new("A", IC_A)];
    spec.diagnostics.lyapunov = true;
    let r = spec.validate().unwrap().run(Control::default());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("l.csv");
    write_csv(&path, r.completeness, r.table()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("value,ic,a1,a2,pitch_harmonic,roll_harmonic,pitch_mean,regime,period,lyapunov,lyapunov_uncertainty,floquet_exponent,ended_at")
    );
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(first.len(), 13);
    assert_eq!(first[0], "0.45");
    assert_eq!(first[1], "A");
    // With the exponent a run goes to its end: its harmonics are its window's, summed in
    // the lanes.
    for harmonic in &first[4..7] {
        assert!(harmonic.parse::<f64>().is_ok_and(|h| h > 0.0), "{first:?}");
    }
    // The exponent and its uncertainty are the run's own (the plain path's, to the lanes'
    // rounding).
    let run = RunSpec {
        params: spec.base.params.with(Param::Omega2, 0.45),
        ..spec.base
    }
    .validate()
    .unwrap()
    .diagnose(&spec.diagnostics, &mut (), None);
    let exponent = run.lyapunov.unwrap();
    let uncertainty = run.lyapunov_convergence.unwrap().uncertainty();
    assert!(
        first[9]
            .parse::<f64>()
            .is_ok_and(|l| (l - exponent).abs() < 1e-9),
        "{first:?}: the run's exponent is {exponent}"
    );
    assert!(
        first[10]
            .parse::<f64>()
            .is_ok_and(|u| (u - uncertainty).abs() < 1e-9 && u > 0.0),
        "{first:?}: the run's uncertainty is {uncertainty}"
    );
    assert_eq!(first[12].parse::<f64>(), Ok(spec.base.t_end), "{first:?}");
}

#[test]
fn tracking_reads_and_its_serialised_name_is_that_of_earlier_parts() {
    for (text, tracking) in [
        ("none", super::Tracking::None),
        ("up", super::Tracking::Up),
        ("down", super::Tracking::Down),
        ("both", super::Tracking::Both),
    ] {
        assert_eq!(text.parse::<super::Tracking>(), Ok(tracking));
        assert_eq!(tracking.to_string(), text);
    }
    assert!("sideways".parse::<super::Tracking>().is_err());
    // Parts written before the sweep's passes were called tracking carry `continuation`:
    // the specification's JSON, and so its hash, is unchanged.
    let json = serde_json::to_value(small_sweep()).unwrap();
    assert_eq!(json["continuation"], "none");
    assert!(json.get("tracking").is_none());
}
