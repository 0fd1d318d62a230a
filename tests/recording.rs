//! Recordings read back: every logged sample of every series is in the file, equal to the
//! in-memory trajectory, and the official `rerun rrd verify` accepts the file.

mod common;

use common::{assert_rerun_verifies, path_in, temp_dir};
use pitchroll::partial_path;
use pitchroll::recording::SceneScale;
use pitchroll::recording::StreamSpec;
use pitchroll::recording::{inspect, read_series};
use pitchroll::recording::{Recording, Sinks};
use pitchroll::DiagnosticsOptions;
use pitchroll::{Ending, Observer, RunSpec};
use pitchroll::{Params, State, IC_A};
use std::sync::atomic::AtomicBool;

#[derive(Default)]
struct Trajectory(Vec<(u64, f64, State)>);

impl Observer for Trajectory {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        self.0.push((step, t, *y));
    }
}

fn options(t_end: f64, log_every: u64) -> StreamSpec {
    StreamSpec {
        run: RunSpec {
            t_end,
            ..RunSpec::paper(Params::default(), State::from(IC_A))
        },
        ramp: None,
        ship: None,
        sea: None,
        diagnostics: DiagnosticsOptions::default(),
        log_every,
        realtime: None,
        scene: SceneScale::default(),
        trail: 60.0,
    }
}

fn check_round_trip(opts: &StreamSpec) {
    let dir = temp_dir();
    let file = path_in(&dir, "run.rrd");
    let sinks = Sinks {
        rrd: Some(file.clone()),
        ..Sinks::default()
    };
    let streamed = opts.validate().unwrap();
    let recording = Recording::open(&sinks, "test").unwrap();
    let summary = streamed
        .record(Some(&recording), &mut (), None, &|_| {})
        .unwrap();
    recording.finish().into_result().unwrap();
    assert!(file.exists() && !partial_path(&file).exists());

    let mut trajectory = Trajectory::default();
    streamed.run().simulate(&mut trajectory, None);
    let expected: Vec<_> = trajectory
        .0
        .iter()
        .filter(|(step, _, _)| step % opts.log_every == 0)
        .collect();

    let recorded = read_series(&file).unwrap();
    assert_eq!(
        recorded.steps.len(),
        expected.len(),
        "every logged sample is in the file"
    );
    assert_eq!(summary.samples_logged as usize, expected.len());
    for (i, (step, t, y)) in expected.iter().enumerate() {
        assert_eq!(recorded.steps[i], *step as i64);
        assert!((recorded.times[i] - t).abs() < 1e-9, "time of step {step}");
        for c in 0..4 {
            assert_eq!(
                recorded.values[c][i], y[c],
                "series {c} at step {step} differs from the trajectory"
            );
        }
    }
    let report = inspect(&file, opts.run.steady_fraction).unwrap();
    let rows = |path: &str| {
        report
            .entities
            .iter()
            .find(|e| e.path == path)
            .map(|e| e.rows)
            .unwrap_or(0)
    };
    for path in [
        "/phase/pitch",
        "/phase/roll",
        "/world/ship",
        "/world/pendulum/arm",
    ] {
        assert_eq!(rows(path), expected.len() as u64, "{path}");
    }
    assert_eq!(rows("/poincare/pitch"), summary.sections_logged);
    let summary_doc = report
        .entities
        .iter()
        .find(|e| e.path == "/summary")
        .unwrap();
    assert_eq!(summary_doc.static_rows, 1);
    if opts.log_every == 1 {
        assert_eq!(report.a1, summary.a1);
        assert_eq!(report.a2, summary.a2);
    }
    assert_rerun_verifies(&file);
}

#[test]
fn every_sample_of_every_series_is_recorded_exactly() {
    check_round_trip(&options(300.0, 1));
}

#[test]
fn log_every_records_every_nth_step() {
    check_round_trip(&options(200.0, 7));
}

#[test]
fn an_interrupted_run_still_leaves_a_whole_recording() {
    let dir = temp_dir();
    let file = path_in(&dir, "stopped.rrd");
    let sinks = Sinks {
        rrd: Some(file.clone()),
        ..Sinks::default()
    };
    let opts = options(3000.0, 1).validate().unwrap();
    let recording = Recording::open(&sinks, "test").unwrap();
    let summary = opts
        .record(
            Some(&recording),
            &mut (),
            Some(&AtomicBool::new(true)),
            &|_| {},
        )
        .unwrap();
    recording.finish().into_result().unwrap();
    assert!(matches!(summary.ending, Ending::Interrupted { .. }));
    let recorded = read_series(&file).unwrap();
    assert_eq!(recorded.steps.len() as u64, summary.samples_logged);
    assert_eq!(*recorded.steps.last().unwrap() as u64, summary.steps);
    assert_rerun_verifies(&file);
}

#[test]
fn a_capsizing_run_is_recorded_to_the_capsize() {
    let dir = temp_dir();
    let file = path_in(&dir, "capsize.rrd");
    let sinks = Sinks {
        rrd: Some(file.clone()),
        ..Sinks::default()
    };
    let mut opts = options(500.0, 1);
    opts.run.initial = State::new(0.0, 0.0, 1.2, 1.5);
    opts.run.params.c2 = 0.0;
    let recording = Recording::open(&sinks, "test").unwrap();
    let summary = opts
        .validate()
        .unwrap()
        .record(Some(&recording), &mut (), None, &|_| {})
        .unwrap();
    recording.finish().into_result().unwrap();
    let Ending::Capsized { t } = summary.ending else {
        panic!("expected a capsize, got {:?}", summary.ending);
    };
    assert!(summary.a1.is_finite() && summary.a2.is_finite());
    let recorded = read_series(&file).unwrap();
    assert_eq!(recorded.steps.len() as u64, summary.samples_logged);
    assert!((recorded.times.last().unwrap() - t).abs() < 1e-9);
    assert!(recorded.values[2].last().unwrap().abs() > opts.run.capsize_angle);
}
