//! The experiment commands as a user meets them: outputs written where asked, bad input
//! refused by name, and Ctrl-C keeping what finished, marked incomplete.

mod common;

use common::{
    interrupt, path_in, pitchroll, refused, run, succeeded, temp_dir, wait_at_most,
    ExperimentFiles, Lines, EVENT_DEADLINE,
};

#[test]
fn sweep_writes_csv_png_and_a_recording() {
    let dir = temp_dir();
    let files = ExperimentFiles::new(&dir, "s");
    let (_, text) = files.write(&[
        "sweep", "--param", "omega2", "--from", "0.44", "--to", "0.52", "--points", "5", "--t-end",
        "600",
    ]);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("value,ic,a1,a2,pitch_harmonic,roll_harmonic,pitch_mean,regime,period,ended_at")
    );
    assert_eq!(lines.count(), 10, "5 values × ICs A and B");
    let report = pitchroll::recording::inspect(&files.rrd, 0.1);
    // Not a run recording: inspect says so rather than inventing series.
    assert!(report.is_err());
}

#[test]
fn theory_writes_its_branches_and_bifurcations_and_simulate_the_envelopes() {
    let dir = temp_dir();
    let json = path_in(&dir, "t.json");
    let (output, text) = ExperimentFiles::new(&dir, "t").write(&[
        "theory",
        "--param",
        "omega",
        "--from",
        "0.85",
        "--to",
        "1.15",
        "--points",
        "121",
        "--json",
        json.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("fold at Ω = 0.85"), "{stdout}");
    assert_eq!(stdout.matches("hopf at").count(), 2, "{stdout}");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("value,branch,a1,a2,gamma1,gamma2,growth_rate,stable")
    );
    assert!(lines.any(|l| l.contains(",coupled-lower,")));
    let bifurcations = std::fs::read_to_string(path_in(&dir, "t.bifurcations.csv")).unwrap();
    assert_eq!(
        bifurcations
            .lines()
            .filter(|l| l.starts_with("flip,"))
            .count(),
        2
    );
    let document: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(document["points"].as_array().unwrap().len(), 121);

    let (output, text) =
        ExperimentFiles::new(&dir, "e").write(&["theory", "--simulate", "--t-end", "600"]);
    assert!(String::from_utf8_lossy(&output.stdout).contains("slow flow a1 ="));
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,model_a1,model_a2,theory_a1,theory_a2")
    );
    // A row per forcing period from t = 0 to 600.
    let periods = (600.0 * 1.04 / std::f64::consts::TAU).floor() as usize + 1;
    assert_eq!(lines.count(), periods);

    refused(
        &run(&[
            "theory", "--param", "omega2", "--from", "0.5", "--to", "0.5",
        ]),
        "--points",
    );
    refused(
        &run(&[
            "theory", "--param", "omega2", "--from", "0.4", "--to", "0.6", "--omega", "-1",
        ]),
        "omega",
    );
    refused(
        &run(&[
            "theory", "--param", "omega2", "--from", "0.4", "--to", "0.6", "--shard", "0/2",
        ]),
        "--shard",
    );
}

#[test]
fn overlay_draws_the_theory_over_a_sweep_and_a_continuation() {
    let dir = temp_dir();
    for (stem, args) in [
        (
            "s",
            vec![
                "sweep", "--param", "omega2", "--from", "0.44", "--to", "0.52", "--points", "3",
                "--t-end", "300",
            ],
        ),
        (
            "c",
            vec![
                "continue", "--param", "omega2", "--from", "0.44", "--to", "0.56",
            ],
        ),
    ] {
        let plain = ExperimentFiles::new(&dir, stem);
        let (_, plain_csv) = plain.write(&args);
        let overlaid = ExperimentFiles::new(&dir, &format!("{stem}-overlay"));
        let (_, overlaid_csv) = overlaid.write(&[args.as_slice(), &["--overlay"]].concat());
        // The same numbers, another figure.
        assert_eq!(plain_csv, overlaid_csv, "{stem}");
        assert_ne!(
            std::fs::read(&plain.png).unwrap(),
            std::fs::read(&overlaid.png).unwrap(),
            "{stem}"
        );
    }
}

#[test]
fn continue_writes_the_branches_as_csv_json_png_and_a_recording() {
    let dir = temp_dir();
    let json = path_in(&dir, "c.json");
    let (output, text) = ExperimentFiles::new(&dir, "c").write(&[
        "continue",
        "--param",
        "omega2",
        "--from",
        "0.40",
        "--to",
        "0.60",
        "--json",
        json.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("flip at ω₂ = 0.50"), "{stdout}");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("value,branch,period,a1,a2,pitch_harmonic,roll_harmonic,pitch_mean,stable,max_abs_multiplier,multipliers")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // The no-roll branch (0, period 1) and two roll branches (period 2).
    for (branch, period) in [("0", "1"), ("1", "2"), ("2", "2")] {
        assert!(
            rows.iter().any(|r| r[1] == branch && r[2] == period),
            "{text}"
        );
    }
    assert!(rows.iter().all(|r| r[10].split(';').count() == 4));
    let bifurcations = std::fs::read_to_string(path_in(&dir, "c.bifurcations.csv")).unwrap();
    assert_eq!(
        bifurcations
            .lines()
            .filter(|l| l.starts_with("flip,"))
            .count(),
        2
    );
    let document: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(document["param"], "omega2");
    assert_eq!(document["branches"].as_array().unwrap().len(), 3);
    let flip = &document["bifurcations"][0];
    assert_eq!(flip["kind"], "flip");
    assert_eq!(flip["period"], 1);
    assert!((flip["value"].as_f64().unwrap() - 0.501).abs() < 1e-3);
    assert_eq!(flip["multipliers"].as_array().unwrap().len(), 4);
}

#[test]
fn atlas_writes_the_grid_as_csv_png_and_a_recording() {
    let dir = temp_dir();
    let (_, text) = ExperimentFiles::new(&dir, "a").write(&[
        "atlas",
        "--x",
        "omega2:0.44:0.52:3",
        "--y",
        "f1:0.002:0.008:2",
        "--t-end",
        "300",
    ]);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,y,ic,a1,a2,regime,period"));
    assert_eq!(lines.count(), 3 * 2 * 2, "3 × 2 cells × ICs A and B");
}

#[test]
fn integrity_writes_the_erosion_curves() {
    let dir = temp_dir();
    let (_, text) = ExperimentFiles::new(&dir, "i").write(&[
        "integrity",
        "--omega2",
        "0.46",
        "--param",
        "f1",
        "--from",
        "0.004",
        "--to",
        "0.02",
        "--points",
        "3",
        "--res",
        "6x6",
        "--t-end",
        "300",
    ]);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("value,safe_fraction,gim,lim,if"));
    // A measure with no value (LIM with no safe attractor left) is an empty field.
    let number = |v: &str| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.parse().unwrap()
        }
    };
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(number).collect()).collect();
    assert_eq!(rows.len(), 3, "{text}");
    // The safe fraction at the first value is the share of the cells of the same basin, run
    // by `basin` with the study's capsize angle, that do not capsize …
    let basin_csv = path_in(&dir, "b.csv");
    succeeded(&run(&[
        "basin",
        "--omega2",
        "0.46",
        "--f1",
        "0.004",
        "--res",
        "6x6",
        "--t-end",
        "300",
        "--capsize-angle",
        "40",
        "--csv",
        basin_csv.to_str().unwrap(),
    ]));
    let basin = std::fs::read_to_string(&basin_csv).unwrap();
    let regimes: Vec<&str> = basin
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap())
        .collect();
    assert_eq!(regimes.len(), 36, "{basin}");
    let safe = regimes
        .iter()
        .filter(|r| !matches!(**r, "capsized" | "diverged"))
        .count();
    assert!(safe > 0 && safe < 36, "a basin partly safe: {regimes:?}");
    assert_eq!(rows[0][1], safe as f64 / 36.0, "{text}");
    // … the measures are normalised by the first value's (which makes its own 1), and the
    // safe area (GIM) of a grid is its safe fraction times the grid's area.
    assert_eq!(&rows[0][2..], [1.0, 1.0, 1.0], "{text}");
    for row in &rows {
        let gim = row[1] / rows[0][1];
        assert!(
            (row[2] - gim).abs() < 1e-9,
            "GIM {} against {gim}: {text}",
            row[2]
        );
    }
    // Forcing erodes it.
    assert!(rows[2][1] < rows[0][1], "{text}");
}

#[test]
fn experiments_refuse_bad_input_by_name() {
    let dir = temp_dir();
    let csv = path_in(&dir, "x.csv");
    let cases: [(&[&str], &str); 14] = [
        (
            &["sweep", "--param", "bogus", "--from", "0.4", "--to", "0.6"],
            "bogus",
        ),
        (
            &[
                "sweep", "--param", "omega2", "--from", "0.4", "--to", "0.6", "--points", "0",
            ],
            "--points",
        ),
        (
            &[
                "sweep", "--param", "omega2", "--from", "-0.4", "--to", "0.6",
            ],
            "omega2",
        ),
        (&["basin", "--plane", "x"], "--plane"),
        (&["basin", "--res", "40"], "NxM"),
        (&["basin", "--x-range", "1:0"], "lower to a higher"),
        (&["paper", "fig99"], "fig99"),
        (&["basin", "--recurrence", "--full-length"], "--full-length"),
        (
            &[
                "continue", "--param", "omega2", "--from", "0.5", "--to", "0.5",
            ],
            "--to",
        ),
        (
            &[
                "continue",
                "--param",
                "omega2",
                "--from",
                "0.4",
                "--to",
                "0.6",
                "--from-ic",
                "0.2,0.04,0.1,0.02",
                "--period",
                "0",
            ],
            "--period",
        ),
        (
            &[
                "continue", "--param", "omega2", "--from", "0.4", "--to", "0.6", "--period", "2",
            ],
            "--from-ic",
        ),
        (
            &[
                "continue",
                "--param",
                "omega2",
                "--from",
                "0.4",
                "--to",
                "0.6",
                "--with-sweep",
                "0",
            ],
            "--with-sweep",
        ),
        (
            &["atlas", "--x", "f1:0:0.01:3", "--y", "f1:0:0.02:3"],
            "--x and --y",
        ),
        // The options every experiment takes, refused where they do not apply.
        (
            &[
                "continue", "--param", "omega2", "--from", "0.4", "--to", "0.6", "--shard", "0/2",
            ],
            "continue has no --shard",
        ),
    ];
    for (args, needle) in cases {
        let mut args = args.to_vec();
        args.extend_from_slice(&["--csv", csv.to_str().unwrap()]);
        if args[0] == "paper" {
            args.truncate(2);
        }
        refused(&run(&args), needle);
    }
    assert!(!csv.exists());
}

#[test]
fn paper_list_names_every_panel() {
    let output = run(&["paper", "--list"]);
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    for id in pitchroll::experiments::paper::ids() {
        assert!(
            text.lines().any(|l| l.starts_with(id)),
            "{id} missing from:\n{text}"
        );
    }
    assert_eq!(text.lines().count(), 25);
}

#[test]
fn ctrl_c_keeps_the_finished_points_marked_incomplete() {
    // Interrupted as soon as the first point has finished (its progress line), on a job far
    // too big to end first on any machine: the test does not depend on the machine's speed.
    let dir = temp_dir();
    let csv = path_in(&dir, "b.csv");
    let mut child = pitchroll()
        .current_dir(dir.path())
        .args(["basin", "--res", "300x300", "--omega2", "0.46", "--csv"])
        .arg(&csv)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = Lines::of(child.stderr.take().unwrap());
    stderr.until("/90000 runs", EVENT_DEADLINE);
    interrupt(child.id());
    let ended = wait_at_most(child, std::time::Duration::from_secs(120));
    let rest = stderr.rest(std::time::Duration::from_secs(10));
    assert_eq!(ended.output.status.code(), Some(130), "{rest}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let first = text.lines().next().unwrap();
    assert!(first.starts_with("# incomplete:"), "{first}");
    let cells = text.lines().filter(|l| !l.starts_with('#')).count() - 1;
    assert!(cells > 0 && cells < 90_000, "{cells} cells");
    assert!(first.contains(&format!("{cells} of 90000")), "{first}");
    assert!(dir.path().join("recordings/basin.png").exists());
    common::assert_rerun_verifies(&dir.path().join("recordings/basin.rrd"));
}

#[test]
fn the_early_stop_ends_converged_runs_and_full_length_runs_every_point_to_t_end() {
    // Ten times the paper's damping: these runs converge on their orbits long before T.
    let dir = temp_dir();
    let sweep = |csv: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "sweep", "--param", "omega2", "--from", "0.48", "--to", "0.54", "--points", "3",
            "--c1", "0.05", "--c2", "0.05", "--f1", "0.02", "--csv",
        ];
        args.push(csv.to_str().unwrap());
        args.extend_from_slice(extra);
        succeeded(&run(&args));
        let text = std::fs::read_to_string(csv).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    let early = sweep(&path_in(&dir, "early.csv"), &[]);
    let full = sweep(&path_in(&dir, "full.csv"), &["--full-length"]);
    assert_eq!(early.len(), 6);
    let ended =
        |rows: &[Vec<String>]| -> Vec<f64> { rows.iter().map(|r| r[9].parse().unwrap()).collect() };
    assert!(ended(&full).iter().all(|&t| t == 3000.0), "{full:?}");
    assert!(ended(&early).iter().all(|&t| t < 1500.0), "{early:?}");
    for (e, f) in early.iter().zip(&full) {
        // Value, IC, regime and period the same; a1, a2 within 1e-4.
        assert_eq!((&e[0], &e[1], &e[7], &e[8]), (&f[0], &f[1], &f[7], &f[8]));
        for column in [2, 3] {
            let (a, b): (f64, f64) = (e[column].parse().unwrap(), f[column].parse().unwrap());
            assert!((a - b).abs() < 1e-4, "{e:?} against {f:?}");
        }
    }
}

#[test]
fn transient_writes_its_tables_json_png_and_a_recording() {
    let dir = temp_dir();
    let files = ExperimentFiles::new(&dir, "t");
    let (output, text) = files.write(&[
        "transient",
        "--n",
        "40",
        "--t-end",
        "2000",
        "--delta",
        "0.1,0.01",
        "--json",
        "-",
    ]);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("trajectory,x,xdot,phi,phidot,attractor,ended_at,tau_0.1,tau_0.01,ftle_transient,ftle_attractor,lyapunov")
    );
    assert_eq!(lines.count(), 40);
    for companion in ["attractors", "survival", "escape"] {
        let table = std::fs::read_to_string(path_in(&dir, &format!("t.{companion}.csv"))).unwrap();
        assert!(table.lines().count() > 1, "{companion}: {table}");
    }
    let saddle = std::fs::read_to_string(path_in(&dir, "t.saddle.csv")).unwrap();
    assert!(saddle.starts_with("trajectory,t,x,xdot,phi,phidot\n"));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["trajectories"], 40);
    assert_eq!(json["complete"], true);
    // Fig 3's parameters: every start near IC A ends on the period-2 roll orbit, which is
    // stable (its Floquet rate negative).
    let attractors = json["attractors"].as_array().unwrap();
    assert_eq!(attractors[0]["period"], 2, "{json}");
    assert!(attractors[0]["floquet_rate"].as_f64().unwrap() < 0.0);
    assert_eq!(json["distances"].as_array().unwrap().len(), 2);
}

#[test]
fn transient_refuses_bad_ensembles_by_name() {
    let dir = temp_dir();
    let ics = path_in(&dir, "ics.csv");
    std::fs::write(&ics, "x,xdot,phi,phidot\n0.1,0,0.1,0\n0.1,zero,0,0\n").unwrap();
    let ics = ics.to_str().unwrap();
    let cases: [(&[&str], &str); 11] = [
        (&["transient", "--saddle-at", "2000"], "--saddle-at"),
        (&["transient", "--cloud", "--shard", "1/2"], "--cloud"),
        (
            &["transient", "--cloud", "--cloud-every", "0"],
            "--cloud-every",
        ),
        (&["transient", "--cloud-every", "2"], "--cloud"),
        (&["transient", "--n", "0"], "--n"),
        (&["transient", "--resamples", "1000000"], "--resamples"),
        (&["transient", "--delta", "0.01,0.1"], "--delta"),
        (&["transient", "--spread", "0.1,0.1"], "--spread"),
        (&["transient", "--spread", "-0.1"], "--spread"),
        (&["transient", "--tail-from", "5000"], "--tail-from"),
        (&["transient", "--ics-from", ics], "line 3"),
    ];
    for (args, needle) in cases {
        refused(&run(args), needle);
    }
}
