//! Benchmarks behind BENCHMARKS.md: `cargo bench --bench pitchroll`.
//!
//! - `rk4_step`: one RK4 step of the pitch–roll model (reported per 1000 steps).
//! - `standard_run/*`: the paper's standard run (T = 3000, dt = 0.01, every step logged):
//!   integration alone, the simulation thread's whole work (integration, diagnosis, live
//!   monitor), logging alone (a precomputed trajectory written to an `.rrd`), and the whole
//!   pipeline as `pitchroll run` does it. The pipeline costing about the larger of the two
//!   threads' work, not their sum, shows the logger overlapping the integration.
//! - `diagnostics/*`: the standard run without and with the largest Lyapunov exponent.
//! - `ensemble_64_runs_1_thread/*`: the ensemble engine against the plain path, per run on one
//!   thread (64 runs of 30 000 steps: divide by 1.92·10⁶ for the time per trajectory-step),
//!   without and with the largest Lyapunov exponent (the tangent flow), and the same runs of
//!   a ship in the lanes.
//! - `sweep_fig1a_42_runs/*`: a response curve on the engine, and on the plain path on rayon
//!   and in a serial loop.

use criterion::{criterion_group, criterion_main, Criterion};
use pitchroll::analysis::LiveMonitor;
use pitchroll::diagnose_all;
use pitchroll::experiments::sweep::SweepSpec;
use pitchroll::experiments::Experiment;
use pitchroll::experiments::ParamRange;
use pitchroll::recording::SceneScale;
use pitchroll::recording::{Logger, SampleBlock};
use pitchroll::recording::{Recording, Sinks};
use pitchroll::recording::{StreamSpec, BLOCK_SAMPLES};
use pitchroll::Control;
use pitchroll::DiagnosticsOptions;
use pitchroll::{Observer, Run, RunSpec};
use pitchroll::{Param, Params, PitchRoll, State, IC_A, IC_B};
use pitchroll::{Rk4, Stepper};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Duration;

fn standard_spec() -> RunSpec {
    RunSpec::paper(Params::default(), State::from(IC_A))
}

fn standard_run_checked() -> Run {
    standard_spec().validate().unwrap()
}

fn rk4_step(c: &mut Criterion) {
    let system = PitchRoll::new(Params::default()).unwrap();
    let mut stepper = Rk4::new(0.01);
    c.bench_function("rk4_step/1000_steps", |b| {
        b.iter(|| {
            let mut y = State::from(IC_A);
            for i in 0..1000 {
                stepper.step(&system, i as f64 * 0.01, &mut y);
            }
            black_box(y)
        })
    });
}

#[derive(Default)]
struct Blocks(Vec<SampleBlock>);

impl Observer for Blocks {
    fn on_step(&mut self, step: u64, t: f64, y: &State) {
        if self.0.last().is_none_or(|b| b.steps.len() >= BLOCK_SAMPLES) {
            self.0.push(SampleBlock::with_capacity(BLOCK_SAMPLES));
        }
        self.0.last_mut().unwrap().push(step, t, y);
    }
}

fn standard_run(c: &mut Criterion) {
    let spec = standard_spec();
    let run = standard_run_checked();
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("standard_run");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("integrate_only", |b| {
        b.iter(|| black_box(run.simulate(&mut (), None)))
    });

    // What the simulation thread of `run` does besides sending blocks: the diagnosis (window
    // amplitudes, sections, spectrum) and the live monitor.
    group.bench_function("simulation_thread", |b| {
        b.iter(|| {
            let mut monitor = LiveMonitor::new(&run);
            let opts = DiagnosticsOptions {
                spectrum: true,
                ..DiagnosticsOptions::default()
            };
            black_box(run.diagnose(&opts, &mut monitor, None))
        })
    });

    let mut blocks = Blocks::default();
    run.simulate(&mut blocks, None);
    let log_file = dir.path().join("log_only.rrd");
    group.bench_function("log_only", |b| {
        b.iter(|| {
            let sinks = Sinks {
                rrd: Some(log_file.clone()),
                ..Sinks::default()
            };
            let recording = Recording::open(&sinks, "bench").unwrap();
            let logger = Logger::new(recording.stream.clone(), SceneScale::default());
            logger.log_static_scene().unwrap();
            for block in &blocks.0 {
                logger.log_block(block).unwrap();
            }
            drop(logger);
            recording.finish().into_result().unwrap();
        })
    });

    let file = dir.path().join("run.rrd");
    let streamed = StreamSpec {
        run: spec,
        ramp: None,
        ship: None,
        sea: None,
        diagnostics: DiagnosticsOptions {
            spectrum: true,
            ..DiagnosticsOptions::default()
        },
        log_every: 1,
        realtime: None,
        scene: SceneScale::default(),
        trail: 60.0,
    }
    .validate()
    .unwrap();
    group.bench_function("recorded", |b| {
        b.iter(|| {
            let sinks = Sinks {
                rrd: Some(file.clone()),
                ..Sinks::default()
            };
            let recording = Recording::open(&sinks, "test").unwrap();
            let summary = streamed
                .record(Some(&recording), &mut (), None, &|_| {})
                .unwrap();
            recording.finish().into_result().unwrap();
            black_box(summary)
        })
    });
    group.finish();
    // Absent when a filter left the recorded benchmark out.
    if let Ok(metadata) = std::fs::metadata(&file) {
        let size = metadata.len();
        println!(
            "standard_run/recorded file size: {size} bytes ({:.1} MB) for {} samples",
            size as f64 / 1e6,
            run.steps() + 1
        );
    }
}

fn diagnostics(c: &mut Criterion) {
    let run = standard_run_checked();
    let mut group = c.benchmark_group("diagnostics");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(15));
    for (name, opts) in [
        ("plain", DiagnosticsOptions::default()),
        (
            "lyapunov",
            DiagnosticsOptions {
                lyapunov: true,
                ..DiagnosticsOptions::default()
            },
        ),
        (
            "lyapunov_spectrum",
            DiagnosticsOptions {
                lyapunov: true,
                lyapunov_spectrum: true,
                ..DiagnosticsOptions::default()
            },
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| black_box(run.diagnose(&opts, &mut (), None)))
        });
    }
    group.finish();
}

/// The ensemble engine against the plain path on one thread: 64 runs of T = 300 (30 000 steps
/// each, ω2 from 0.40 to 0.60, ICs A and B), every run to its end (no early stop).
fn ensemble(c: &mut Criterion) {
    let runs: Vec<Run> = (0..64)
        .map(|i| {
            let params = Params {
                omega2: 0.40 + 0.2 * (i / 2) as f64 / 31.0,
                ..Params::default()
            };
            let ic = if i % 2 == 0 { IC_A } else { IC_B };
            RunSpec {
                t_end: 300.0,
                ..RunSpec::paper(params, State::from(ic))
            }
            .validate()
            .unwrap()
        })
        .collect();
    let opts = DiagnosticsOptions {
        early_stop: false,
        ..DiagnosticsOptions::default()
    };
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("ensemble_64_runs_1_thread");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(15));
    group.bench_function("lanes", |b| {
        b.iter(|| one_thread.install(|| black_box(diagnose_all(&runs, &opts, &Control::default()))))
    });
    group.bench_function("plain_path", |b| {
        b.iter(|| {
            let d: Vec<_> = runs
                .iter()
                .map(|r| r.diagnose(&opts, &mut (), None))
                .collect();
            black_box(d)
        })
    });
    // The same runs of a softening ship (g(φ) = φ − 0.2·φ³, quadratic roll damping): its
    // curve evaluated lane by lane, against the pendulum's vectorised sine.
    let ship = pitchroll::ShipSpec {
        name: "softening".into(),
        source: "benchmark".into(),
        righting: pitchroll::RightingArm::polynomial(vec![1.0, -0.2]).unwrap(),
        quadratic_damping: 0.01,
        cubic_damping: 0.0,
    }
    .interned();
    let ship_runs: Vec<_> = runs.iter().map(|r| r.with_ship(ship)).collect();
    group.bench_function("lanes_ship", |b| {
        b.iter(|| {
            one_thread.install(|| black_box(diagnose_all(&ship_runs, &opts, &Control::default())))
        })
    });
    // With the largest Lyapunov exponent: the tangent flow in lanes and on the plain path.
    let with_exponent = DiagnosticsOptions {
        lyapunov: true,
        ..opts
    };
    group.bench_function("lanes_lyapunov", |b| {
        b.iter(|| {
            one_thread
                .install(|| black_box(diagnose_all(&runs, &with_exponent, &Control::default())))
        })
    });
    group.bench_function("plain_path_lyapunov", |b| {
        b.iter(|| {
            let d: Vec<_> = runs
                .iter()
                .map(|r| r.diagnose(&with_exponent, &mut (), None))
                .collect();
            black_box(d)
        })
    });
    group.finish();
}

/// The fig 1a sweep at 21 values × ICs A and B on both cores: on the engine, and on the plain
/// path on rayon and in a serial loop.
fn sweep(c: &mut Criterion) {
    let base = RunSpec::paper(Params::default(), State::from(IC_A));
    let sweep = SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.40, 0.60, 21))
        .validate()
        .unwrap();
    let mut group = c.benchmark_group("sweep_fig1a_42_runs");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("engine", |b| {
        b.iter(|| black_box(sweep.run(Control::default())))
    });
    let runs: Vec<Run> = sweep
        .values()
        .iter()
        .flat_map(|&v| (0..sweep.spec().ics.len()).map(move |ic| (v, ic)))
        .map(|(v, ic)| sweep.run_at(v, ic))
        .collect();
    group.bench_function("plain_rayon", |b| {
        b.iter(|| {
            let d: Vec<_> = runs
                .par_iter()
                .map(|r| r.diagnose(&sweep.spec().diagnostics, &mut (), None).a2)
                .collect();
            black_box(d)
        })
    });
    group.bench_function("plain_serial", |b| {
        b.iter(|| {
            let mut rows = Vec::new();
            for &value in sweep.values() {
                for ic in 0..sweep.spec().ics.len() {
                    let run = sweep.run_at(value, ic);
                    rows.push(run.diagnose(&sweep.spec().diagnostics, &mut (), None).a2);
                }
            }
            black_box(rows)
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    rk4_step,
    standard_run,
    diagnostics,
    ensemble,
    sweep
);
criterion_main!(benches);
