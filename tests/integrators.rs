//! The second integrator, DOP853, against the paper's RK4 and against itself: on the paper's
//! periodic points the two agree on a1, a2 to 1e-7; DOP853's global error falls as its
//! tolerance does; its stroboscopic sections are the solution at θ = 2πk; its Lyapunov
//! exponent is RK4's; an experiment's DOP853 runs (off the SIMD lanes) are what one run gives;
//! and `pitchroll verify` compares the two on every point.

mod common;

use pitchroll::experiments::sweep::SweepSpec;
use pitchroll::experiments::verification::Verification;
use pitchroll::experiments::{Experiment, NamedIc, ParamRange};
use pitchroll::{
    Control, DiagnosticsOptions, Dop853, Method, Param, Params, Regime, RunSpec, SectionCollector,
    State, Tolerances, IC_A, IC_B,
};

fn dop853(rtol: f64, atol: f64) -> Method {
    Method::Dop853(Tolerances { rtol, atol })
}

fn fig3(t_end: f64, method: Method) -> RunSpec {
    RunSpec {
        t_end,
        method,
        ..RunSpec::paper(Params::default(), State::from(IC_A))
    }
}

/// Fig 1a's sweep (ω2 from 0.40 to 0.60, f1 = 0.004, Ω = 1.04, ICs A and B) by `method`.
fn fig1a_sweep(method: Method) -> pitchroll::experiments::sweep::SweepResult {
    let base = RunSpec {
        method,
        ..RunSpec::paper(Params::default(), State::from(IC_A))
    };
    let mut spec = SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.40, 0.60, 11));
    spec.ics = vec![NamedIc::new("A", IC_A), NamedIc::new("B", IC_B)];
    spec.validate().unwrap().run(Control::default())
}

#[test]
fn dop853_at_rtol_1e10_agrees_with_rk4_on_the_papers_periodic_points_to_1e7() {
    let rk4 = fig1a_sweep(Method::Rk4);
    let dop = fig1a_sweep(dop853(1e-10, 1e-12));
    assert!(rk4.completeness.is_complete() && dop.completeness.is_complete());
    let verification = Verification::between(&rk4, &dop, [Method::Rk4, dop853(1e-10, 1e-12)])
        .expect("one experiment's points");
    let mut periodic = 0;
    for (row, [a, b]) in rk4.rows.iter().zip(&verification.points) {
        if row.regime != Regime::Periodic {
            continue;
        }
        periodic += 1;
        assert!(
            (a.a1 - b.a1).abs() < 1e-7 && (a.a2 - b.a2).abs() < 1e-7,
            "{}: a1 {} against {}, a2 {} against {}",
            a.at,
            a.a1,
            b.a1,
            a.a2,
            b.a2
        );
        assert_eq!(a.fate, b.fate, "{}", a.at);
    }
    assert!(periodic >= 18, "only {periodic} of 22 points periodic");
    // Fig 3's run itself.
    let opts = DiagnosticsOptions::default();
    let a = fig3(3000.0, Method::Rk4).validate().unwrap();
    let b = fig3(3000.0, dop853(1e-10, 1e-12)).validate().unwrap();
    let (da, db) = (
        a.diagnose(&opts, &mut (), None),
        b.diagnose(&opts, &mut (), None),
    );
    assert!((da.a1 - db.a1).abs() < 1e-7, "{} against {}", da.a1, db.a1);
    assert!((da.a2 - db.a2).abs() < 1e-7, "{} against {}", da.a2, db.a2);
    assert_eq!(db.classification.period, Some(2));
}

#[test]
fn an_experiments_dop853_runs_are_what_one_run_gives() {
    // The sweep's DOP853 runs go through the plain path beside the RK4 lanes: each point is
    // the run's own diagnosis, to the bit.
    let method = dop853(1e-9, 1e-11);
    let sweep = fig1a_sweep(method);
    for row in sweep.rows.iter().step_by(5) {
        let initial = if row.ic == "A" { IC_A } else { IC_B };
        let run = RunSpec {
            method,
            ..RunSpec::paper(
                Params {
                    omega2: row.value,
                    ..Params::default()
                },
                State::from(initial),
            )
        }
        .validate()
        .unwrap();
        let d = run.diagnose(&DiagnosticsOptions::default(), &mut (), None);
        assert_eq!(
            (d.a1, d.a2),
            (row.a1, row.a2),
            "ω2 = {}, IC {}",
            row.value,
            row.ic
        );
        assert_eq!(d.classification.regime, row.regime);
    }
}

#[test]
fn dop853s_global_error_falls_as_its_tolerance_does() {
    let end = |method| {
        fig3(200.0, method)
            .validate()
            .unwrap()
            .simulate(&mut (), None)
            .last_state
    };
    let reference = end(dop853(1e-14, 1e-16));
    let mut last = f64::INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10, 1e-12] {
        let error = (end(dop853(rtol, rtol * 1e-2)) - reference).norm();
        assert!(
            error < last / 10.0,
            "rtol {rtol:e}: error {error:e} after {last:e}"
        );
        assert!(error < 1e3 * rtol, "rtol {rtol:e}: error {error:e}");
        last = error;
    }
    // And RK4 at the paper's dt is where DOP853 at about 1e-9 is: its error is dt⁴-small.
    let rk4 = (end(Method::Rk4) - reference).norm();
    assert!(rk4 < 1e-6, "RK4's error {rk4:e}");
}

#[test]
fn dop853s_sections_are_the_solution_at_theta_2_pi_k() {
    let spec = fig3(100.0, dop853(1e-12, 1e-14));
    let run = spec.validate().unwrap();
    let mut sections = SectionCollector::new(0.0, 1000);
    run.simulate(&mut sections, None);
    let sections = sections.into_sections();
    let omega = spec.params.omega;
    let period = spec.params.forcing_period();
    assert_eq!(sections.len(), (100.0 / period).floor() as usize + 1);
    let system = pitchroll::PitchRoll::new(spec.params).unwrap();
    for section in sections.iter().skip(1) {
        let theta = 2.0 * std::f64::consts::PI * section.k as f64;
        assert!(
            (omega * section.t - theta).abs() <= 1e-12 * theta,
            "section {} at θ − 2πk = {:e}",
            section.k,
            omega * section.t - theta
        );
        // An integration that ends exactly there, by its own steps, gives the same state.
        let mut solver = Dop853::new(
            &system,
            0.0,
            spec.initial,
            Tolerances {
                rtol: 1e-12,
                atol: 1e-14,
            },
            section.t,
        );
        let at_section = solver.solution_at(&system, section.t).unwrap();
        assert_eq!(solver.t(), section.t);
        let gap = (at_section - section.state).norm();
        assert!(
            gap < 1e-9,
            "section {}: {gap:e} from the solution there",
            section.k
        );
    }
}

#[test]
fn dop853s_lyapunov_exponent_is_rk4s() {
    let opts = DiagnosticsOptions {
        lyapunov: true,
        ..DiagnosticsOptions::default()
    };
    let exponent = |method| {
        let d = fig3(3000.0, method)
            .validate()
            .unwrap()
            .diagnose(&opts, &mut (), None);
        (
            d.lyapunov.unwrap(),
            d.lyapunov_convergence.unwrap().uncertainty(),
        )
    };
    let (rk4, u) = exponent(Method::Rk4);
    let (dop, _) = exponent(dop853(1e-10, 1e-12));
    assert!(
        (rk4 - dop).abs() < 0.1 * u,
        "RK4 {rk4} against DOP853 {dop} (the estimate's own uncertainty {u})"
    );
}

#[test]
fn bad_tolerances_are_refused_before_any_work() {
    for (args, needle) in [
        (vec!["--rtol", "1e-8"], "give them with --method dop853"),
        (
            vec!["--method", "dop853", "--rtol", "1e-20"],
            "invalid --rtol = 1e-20: must lie in [1e-14, 0.1]",
        ),
        (
            vec!["--method", "dop853", "--atol", "0"],
            "invalid --atol = 0: must lie in (0, 1]",
        ),
        (vec!["--method", "rk5"], "invalid value 'rk5'"),
    ] {
        let dir = common::temp_dir();
        let rrd = common::path_in(&dir, "run.rrd");
        let mut all = vec!["run", "--t-end", "10", "--rrd", rrd.to_str().unwrap()];
        all.extend(args.iter().copied());
        common::refused(&common::run(&all), needle);
        assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
    }
}

#[test]
fn a_dop853_run_says_how_it_was_integrated() {
    let dir = common::temp_dir();
    let json = common::path_in(&dir, "run.json");
    let rrd = common::path_in(&dir, "run.rrd");
    let out = common::run(&[
        "run",
        "--t-end",
        "300",
        "--method",
        "dop853",
        "--rtol",
        "1e-9",
        "--json",
        json.to_str().unwrap(),
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    common::succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("integrated by DOP853 (rtol 1e-9, atol 1e-12), sampled every dt = 0.01"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(summary["method"]["name"], "dop853");
    assert_eq!(summary["method"]["rtol"], 1e-9);
    assert_eq!(summary["steps"], 30000);
}

#[test]
fn verify_compares_a_sweep_by_both_methods_point_by_point() {
    let dir = common::temp_dir();
    let csv = common::path_in(&dir, "verify.csv");
    let out = common::run(&[
        "verify",
        "sweep",
        "--param",
        "omega2",
        "--from",
        "0.45",
        "--to",
        "0.55",
        "--points",
        "5",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    common::succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("10 points by RK4 (first) and by DOP853 (rtol 1e-10, atol 1e-12)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("0 of 10 points change their fate"),
        "{stdout}"
    );
    let largest: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("largest |Δa1| = "))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no largest |Δa1| in {stdout}"));
    assert!(largest < 1e-7, "{stdout}");
    let table = std::fs::read_to_string(&csv).unwrap();
    let mut lines = table.lines();
    assert_eq!(
        lines.next(),
        Some("point,a1_first,a1_second,a1_difference,a2_first,a2_second,a2_difference,fate_first,fate_second,changed")
    );
    assert_eq!(lines.filter(|l| l.ends_with(",false")).count(), 10);
    // The experiment's other outputs are not verify's to write.
    let refused = common::run(&[
        "verify", "sweep", "--param", "omega2", "--from", "0.45", "--to", "0.55", "--points", "5",
        "--shard", "0/2",
    ]);
    common::refused(&refused, "--shard is not taken");
}

#[test]
fn the_experiments_that_integrate_by_rk4_alone_refuse_dop853() {
    use pitchroll::experiments::orbits::OrbitContinuationSpec;
    let base = fig3(3000.0, Method::dop853());
    let e = OrbitContinuationSpec::new(base, Param::Omega2, 0.40, 0.60)
        .validate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("method") && e.contains("must be rk4"), "{e}");
}

/// Fig 2b's basin (ω2 = 0.46, f1 = 0.004) on a 6 × 6 grid of its plane, T = 3000, by
/// `method`: 31 cells reach the period-2 roll, 5 the no-roll orbit.
fn fig2b_basin(method: Method) -> pitchroll::experiments::basin::BasinResult {
    let mut spec = common::fig2b_plane(3000.0, 6, 6);
    spec.base.method = method;
    spec.validate().unwrap().run(Control::default())
}

/// `result` with its attractors renumbered, each id one higher, after a decoy given id 0: a
/// copy of its roll attractor of the same kind (regime, period, roll, settling) whose section
/// points lie 0.05 off in x — one that only the section points tell from the real one.
fn relabelled_with_a_decoy(
    result: &pitchroll::experiments::basin::BasinResult,
) -> pitchroll::experiments::basin::BasinResult {
    let mut out = result.clone();
    let new_id = |old: usize| old + 1;
    let roll = result
        .attractors
        .iter()
        .find(|a| !a.no_roll && a.settled)
        .expect("a roll attractor");
    let mut decoy = roll.clone();
    decoy.id = 0;
    decoy.cells = 0;
    for point in &mut decoy.section_points {
        point[pitchroll::X] += 0.05;
    }
    out.attractors = std::iter::once(decoy)
        .chain(result.attractors.iter().map(|a| {
            let mut a = a.clone();
            a.id = new_id(a.id);
            a.mirror_of = a.mirror_of.map(new_id);
            a
        }))
        .collect();
    for cell in &mut out.cells {
        cell.attractor = new_id(cell.attractor);
    }
    out
}

#[test]
fn verify_matches_a_basins_attractors_by_their_section_points_whatever_their_ids() {
    let methods = [Method::Rk4, Method::dop853()];
    let (rk4, dop) = (fig2b_basin(methods[0]), fig2b_basin(methods[1]));
    let v = Verification::between(&rk4, &dop, methods).unwrap();
    assert!(v.changed().is_empty(), "{}", v.summary());
    let fates: std::collections::BTreeSet<&str> =
        v.points.iter().map(|[p, _]| p.fate.as_str()).collect();
    assert_eq!(fates.len(), 2, "both attractors are reached: {fates:?}");

    // The second result's attractors renumbered: by their ids the two results would disagree
    // on every cell; matched by their section points, every cell's fate is the same as before.
    let relabelled = relabelled_with_a_decoy(&dop);
    let own_terms = pitchroll::experiments::verification::Verifiable::fates(&relabelled);
    assert!(
        v.points
            .iter()
            .zip(&own_terms)
            .all(|([p, _], q)| p.fate != q.fate),
        "the relabelling changes every cell's attractor id"
    );
    let matched = Verification::between(&rk4, &relabelled, methods).unwrap();
    assert_eq!(matched.points, v.points, "{}", matched.summary());

    // The first result's renumbered, its decoy before the real roll attractor: the second's
    // roll attractor is matched to the real one, the nearer, never to the decoy.
    let first = relabelled_with_a_decoy(&rk4);
    let matched = Verification::between(&first, &dop, methods).unwrap();
    assert!(matched.changed().is_empty(), "{}", matched.summary());
    let decoy = "attractor 0:";
    assert!(
        matched
            .points
            .iter()
            .all(|[p, q]| !p.fate.starts_with(decoy) && !q.fate.starts_with(decoy)),
        "{}",
        matched.summary()
    );
}

#[test]
fn verify_reports_a_basin_cell_whose_attractor_changes() {
    let methods = [Method::Rk4, Method::dop853()];
    let (rk4, dop) = (fig2b_basin(methods[0]), fig2b_basin(methods[1]));
    let roll = dop.attractors.iter().find(|a| !a.no_roll).unwrap().id;
    let still = dop.attractors.iter().find(|a| a.no_roll).unwrap().id;

    // One cell reaching the other attractor: that cell changes, named with both fates.
    let mut switched = dop.clone();
    let cell = switched
        .cells
        .iter()
        .position(|c| c.attractor == roll)
        .unwrap();
    switched.cells[cell].attractor = still;
    let v = Verification::between(&rk4, &switched, methods).unwrap();
    assert_eq!(v.changed(), vec![cell], "{}", v.summary());
    let [p, q] = &v.points[cell];
    let summary = v.summary();
    assert!(
        summary.contains("1 of 36 points change their fate"),
        "{summary}"
    );
    assert!(
        summary.contains(&format!("  {}: {} → {}", p.at, p.fate, q.fate)),
        "{summary}"
    );

    // The roll attractor 0.05 off where the first found it: none of its cells is matched.
    let mut moved = dop.clone();
    for point in &mut moved.attractors[roll].section_points {
        point[pitchroll::X] += 0.05;
    }
    let v = Verification::between(&rk4, &moved, methods).unwrap();
    let cells = dop.attractors[roll].cells;
    assert_eq!(v.changed().len(), cells, "{}", v.summary());
    for &i in &v.changed() {
        assert!(
            v.points[i][1].fate.starts_with("not found by the first: "),
            "{:?}",
            v.points[i]
        );
    }
}

/// The rows of a CSV file, its header first.
fn csv_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap()
        .records()
        .map(|r| r.unwrap().iter().map(str::to_owned).collect())
        .collect()
}

#[test]
fn verify_basin_writes_the_librarys_comparison_of_the_two_methods() {
    let dir = common::temp_dir();
    let csv = common::path_in(&dir, "verify.csv");
    let out = common::run(&[
        "verify",
        "basin",
        "--omega2",
        "0.46",
        "--f1",
        "0.004",
        "--res",
        "6x6",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    common::succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("0 of 36 points change their fate"),
        "{stdout}"
    );
    let methods = [Method::Rk4, Method::dop853()];
    let first = fig2b_basin(methods[0]);
    let v = Verification::between(&first, &fig2b_basin(methods[1]), methods).unwrap();
    let library = common::path_in(&dir, "library.csv");
    pitchroll::write_csv(&library, first.completeness, v.table()).unwrap();
    assert_eq!(
        std::fs::read(&csv).unwrap(),
        std::fs::read(&library).unwrap(),
        "the command's table and the library's"
    );
    let rows = csv_rows(&csv);
    assert_eq!(rows.len(), 1 + 36);
    assert!(rows[1..].iter().all(|r| r[7] == r[8] && r[9] == "false"));
}

#[test]
fn verify_bifurcation_reports_the_points_whose_fate_changes() {
    // Fig 1d's chaotic band (f1 = 0.02, ω2 from 0.41 to 0.46), 11 values from IC A: where the
    // motion is a long chaotic transient, whether a run has settled by T = 3000 is not a
    // property the two integrators agree on (REPRODUCTION.md, "A second integrator").
    let dir = common::temp_dir();
    let csv = common::path_in(&dir, "verify.csv");
    let out = common::run(&[
        "verify",
        "bifurcation",
        "--param",
        "omega2",
        "--from",
        "0.41",
        "--to",
        "0.46",
        "--points",
        "11",
        "--f1",
        "0.02",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    common::succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let rows = csv_rows(&csv);
    assert_eq!(rows.len(), 1 + 11);
    let changed: Vec<&Vec<String>> = rows[1..].iter().filter(|r| r[9] == "true").collect();
    assert!(
        !changed.is_empty(),
        "no fate changes in the chaotic band:\n{stdout}"
    );
    assert!(
        stdout.contains(&format!("{} of 11 points change their fate", changed.len())),
        "{stdout}"
    );
    for row in &changed {
        assert_ne!(row[7], row[8]);
        assert!(
            stdout.contains(&format!("  {}: {} → {}", row[0], row[7], row[8])),
            "{row:?} not in:\n{stdout}"
        );
    }
    // Every point's fate is its regime by each method, and the table is the library's.
    use pitchroll::experiments::bifurcation::BifurcationSpec;
    let by = |method| {
        let base = RunSpec {
            method,
            ..RunSpec::paper(
                Params {
                    f1: 0.02,
                    ..Params::default()
                },
                State::from(IC_A),
            )
        };
        BifurcationSpec::new(base, ParamRange::new(Param::Omega2, 0.41, 0.46, 11))
            .validate()
            .unwrap()
            .run(Control::default())
    };
    let methods = [Method::Rk4, Method::dop853()];
    let first = by(methods[0]);
    let v = Verification::between(&first, &by(methods[1]), methods).unwrap();
    let library = common::path_in(&dir, "library.csv");
    pitchroll::write_csv(&library, first.completeness, v.table()).unwrap();
    assert_eq!(
        std::fs::read(&csv).unwrap(),
        std::fs::read(&library).unwrap(),
        "the command's table and the library's"
    );
}
