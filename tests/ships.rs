//! `pitchroll run --ship FILE.toml`: a ship's righting curve and roll damping from a file. A
//! GZ table sampled from GM·sin φ every degree runs as the paper's pendulum does (a1 and a2 to
//! 1e-4); a run of a polynomial ship reports its own amplitudes and Floquet exponent; a ship
//! file with an unknown key, `--c2` beside the file's linear damping and a ramp are refused
//! before any work (exit 2, nothing written).
//!
//! `pitchroll continue --ship`: the ship's orbits continued, its no-roll orbit flipping where
//! the pendulum's does and its roll branches its own. Every experiment with `--ship`: a
//! sweep's points (the engine's lanes) are `run --ship`'s (the plain path) to rounding and
//! DOP853's to 1e-6 (`verify`); an atlas, a bifurcation diagram, a tracked sweep, the orbits
//! with their sweep, a basin, an integrity study and a transient study are the ship's own.
//! `theory` and `--overlay`, the pendulum's alone, refuse a ship by name.
//!
//! `examples/ships/box_barge.toml` is what its script computes and, up to deck-edge
//! immersion, the wall-sided formula; it runs.
//!
//! Cost: about 200 runs of T ≤ 3000 (most in the experiments of the ship and the pendulum,
//! at T = 600) and four continuations; 8 s one test at a time.

mod common;

use serde_json::Value;

/// `pitchroll run ARGS --json -` in `dir`, its summary.
fn summary(dir: &std::path::Path, args: &[&str]) -> Value {
    let output = common::output_of(
        common::pitchroll()
            .current_dir(dir)
            .args(["run", "--json", "-", "--rrd", "run.rrd"])
            .args(args),
    );
    common::succeeded(&output);
    serde_json::from_slice(&output.stdout).unwrap()
}

fn number(summary: &Value, key: &str) -> f64 {
    summary[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key}: {summary}"))
}

#[test]
fn a_gz_table_of_gm_sin_phi_runs_as_the_papers_pendulum() {
    let dir = common::temp_dir();
    let degrees: Vec<String> = (0..=90).map(|d| d.to_string()).collect();
    let gz: Vec<String> = (0..=90)
        .map(|d| format!("{:?}", 1.2 * f64::from(d).to_radians().sin()))
        .collect();
    std::fs::write(
        dir.path().join("sine.toml"),
        format!(
            "name = \"GM sin φ\"\nsource = \"sampled every degree\"\n[righting]\ngm = 1.2\n\
             heel_deg = [{}]\ngz_m = [{}]\n",
            degrees.join(", "),
            gz.join(", ")
        ),
    )
    .unwrap();
    let paper = summary(dir.path(), &[]);
    let ship = summary(dir.path(), &["--ship", "sine.toml"]);
    for key in ["a1", "a2"] {
        let (ours, theirs) = (number(&ship, key), number(&paper, key));
        assert!(
            (ours - theirs).abs() < 1e-4,
            "{key}: {ours} against the pendulum's {theirs}"
        );
    }
    assert_eq!(ship["regime"], paper["regime"]);
}

#[test]
fn a_softening_ships_roll_is_larger_and_its_orbit_has_a_floquet_exponent() {
    let dir = common::temp_dir();
    std::fs::write(
        dir.path().join("soft.toml"),
        "name = \"softening\"\nsource = \"test\"\n[righting]\npolynomial = [1.0, -0.2]\n",
    )
    .unwrap();
    let args = ["--omega2", "0.46", "--lyapunov"];
    let paper = summary(dir.path(), &args);
    let ship = summary(dir.path(), &[&args[..], &["--ship", "soft.toml"]].concat());
    assert!(
        number(&ship, "a2") > number(&paper, "a2"),
        "{} against {}",
        ship["a2"],
        paper["a2"]
    );
    assert_eq!(ship["regime"], "periodic", "{ship}");
    let (floquet, lyapunov) = (number(&ship, "floquet_exponent"), number(&ship, "lyapunov"));
    assert!(
        (floquet - lyapunov).abs() < 2e-3,
        "Floquet {floquet} against the run's Lyapunov exponent {lyapunov}"
    );
}

#[test]
fn bad_ship_files_and_flags_that_contradict_them_are_refused_before_any_work() {
    let dir = common::temp_dir();
    let damped = "name = \"d\"\nsource = \"t\"\n[righting]\npolynomial = [1.0, -0.2]\n\
                  [damping]\nlinear = 0.004\n";
    std::fs::write(dir.path().join("damped.toml"), damped).unwrap();
    std::fs::write(
        dir.path().join("unknown.toml"),
        format!("{damped}bogus = 1\n"),
    )
    .unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["--ship", "unknown.toml"], "unknown field `bogus`"),
        (
            &["--ship", "damped.toml", "--c2", "0.01"],
            "--c2 and the ship file's [damping] linear",
        ),
        (
            &["--ship", "damped.toml", "--ramp", "f1:0:0.01"],
            "holds its parameters fixed",
        ),
        (&["--ship", "missing.toml"], "missing.toml"),
    ];
    for (args, needle) in cases {
        let output = common::output_of(
            common::pitchroll()
                .current_dir(dir.path())
                .args(["run", "--t-end", "10", "--rrd", "run.rrd"])
                .args(args),
        );
        common::refused(&output, needle);
        assert!(
            !dir.path().join("run.rrd").exists(),
            "{args:?} wrote its recording"
        );
    }
}

/// The JSON of `pitchroll continue ARGS` over fig 1a's ω2 range, with its three files, in
/// `dir`.
fn continued(dir: &tempfile::TempDir, stem: &str, args: &[&str]) -> Value {
    let json = common::path_in(dir, &format!("{stem}.json"));
    let continue_args = [
        &[
            "continue", "--param", "omega2", "--from", "0.40", "--to", "0.60",
        ][..],
        &["--json", json.to_str().unwrap()],
        args,
    ]
    .concat();
    common::ExperimentFiles::new(dir, stem).write(&continue_args);
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

fn flips_of_the_no_roll_branch(document: &Value) -> Vec<f64> {
    document["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["kind"] == "flip" && b["period"] == 1)
        .map(|b| b["value"].as_f64().unwrap())
        .collect()
}

#[test]
fn a_ships_orbits_are_continued_with_their_flips_and_floquet_multipliers() {
    // The no-roll orbit (φ ≡ 0 with f2 = 0) sees the curve only through g'(0) = 1: its flips
    // are the pendulum's. Its period-2 branches are the ship's own (the library's tests check
    // them against DOP853 on the ship's equations).
    let dir = common::temp_dir();
    std::fs::write(
        dir.path().join("soft.toml"),
        "name = \"softening\"\nsource = \"test\"\n[righting]\npolynomial = [1.0, -0.2]\n\
         [damping]\nquadratic = 0.01\n",
    )
    .unwrap();
    let paper = continued(&dir, "paper", &[]);
    let file = common::path_in(&dir, "soft.toml");
    let ship = continued(&dir, "ship", &["--ship", file.to_str().unwrap()]);
    let (ours, theirs) = (
        flips_of_the_no_roll_branch(&ship),
        flips_of_the_no_roll_branch(&paper),
    );
    assert_eq!(ours.len(), 2, "{ship}");
    for (a, b) in ours.iter().zip(&theirs) {
        assert!(
            (a - b).abs() < 1e-9,
            "flip at {a} against the pendulum's {b}"
        );
    }
    let largest_roll = |document: &Value| {
        document["branches"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|b| b["period"] == 2)
            .flat_map(|b| b["points"].as_array().unwrap())
            .map(|p| p["a2"].as_f64().unwrap())
            .fold(0.0, f64::max)
    };
    assert!(
        (largest_roll(&ship) - largest_roll(&paper)).abs() > 1e-3,
        "the ship's roll branches are the pendulum's: {} against {}",
        largest_roll(&ship),
        largest_roll(&paper)
    );
    assert_eq!(ship["ship"], "softening");
    assert!(paper.get("ship").is_none(), "{paper}");
}

#[test]
fn the_first_order_theory_refuses_a_ship_by_name() {
    let dir = common::temp_dir();
    std::fs::write(
        dir.path().join("soft.toml"),
        "name = \"softening\"\nsource = \"test\"\n[righting]\npolynomial = [1.0, -0.2]\n",
    )
    .unwrap();
    let theory =
        "is the paper's pendulum's alone: its slow flow is derived for the restoring sin φ";
    let range = ["--param", "omega2", "--from", "0.44", "--to", "0.52"];
    let cases: [(Vec<&str>, &str); 3] = [
        ([&["theory"][..], &range].concat(), theory),
        (
            [&["sweep"][..], &range, &["--overlay"]].concat(),
            "the first-order theory (--overlay) is the paper pendulum's",
        ),
        ([&["continue"][..], &range, &["--overlay"]].concat(), theory),
    ];
    for (args, needle) in cases {
        let output = common::output_of(
            common::pitchroll()
                .current_dir(dir.path())
                .args(&args)
                .args(["--ship", "soft.toml"]),
        );
        common::refused(&output, needle);
        assert!(
            !dir.path().join("recordings").exists(),
            "{args:?} wrote its outputs"
        );
    }
}

/// `pitchroll ARGS --csv NAME.csv` in `dir`, the table's rows (header first).
fn table(dir: &std::path::Path, name: &str, args: &[&str]) -> Vec<Vec<String>> {
    let csv = format!("{name}.csv");
    let rrd = format!("{name}.rrd");
    let output = common::output_of(
        common::pitchroll()
            .current_dir(dir)
            .args(args)
            .args(["--csv", &csv, "--rrd", &rrd]),
    );
    common::succeeded(&output);
    std::fs::read_to_string(dir.join(&csv))
        .unwrap()
        .lines()
        .map(|line| line.split(',').map(str::to_owned).collect())
        .collect()
}

#[test]
fn a_ships_sweep_is_its_runs_and_its_other_experiments_are_its_own() {
    // The sweep's points (in the engine's lanes) against `run --ship` at each value (the
    // plain path, integrated one run at a time): the same amplitudes to rounding.
    let dir = common::temp_dir();
    std::fs::write(
        dir.path().join("soft.toml"),
        "name = \"softening\"\nsource = \"test\"\n[righting]\npolynomial = [1.0, -0.2]\n\
         [damping]\nquadratic = 0.01\n",
    )
    .unwrap();
    let ship = ["--ship", "soft.toml"];
    let sweep = [
        "sweep",
        "--param",
        "omega2",
        "--from",
        "0.44",
        "--to",
        "0.52",
        "--points",
        "3",
        "--full-length",
    ];
    let rows = table(dir.path(), "ship-sweep", &[&sweep[..], &ship].concat());
    let header = &rows[0];
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (value, ic, a1, a2) = (column("value"), column("ic"), column("a1"), column("a2"));
    let mut compared = 0;
    for row in rows[1..].iter().filter(|row| row[ic] == "A") {
        let run = summary(
            dir.path(),
            &[&["--omega2", &row[value]][..], &ship].concat(),
        );
        for (key, at) in [("a1", a1), ("a2", a2)] {
            let (lanes, plain) = (row[at].parse::<f64>().unwrap(), number(&run, key));
            assert!(
                (lanes - plain).abs() <= 1e-9 * plain.abs().max(1e-6),
                "ω2 = {}: {key} {lanes} in the sweep, {plain} by `run`",
                row[value]
            );
        }
        compared += 1;
    }
    assert_eq!(compared, 3);
    // `verify`: the ship's sweep by RK4 in the lanes and by DOP853 on the plain path.
    let verified = common::output_of(
        common::pitchroll()
            .current_dir(dir.path())
            .args([
                "verify", "sweep", "--param", "omega2", "--from", "0.44", "--to", "0.52",
            ])
            .args(["--points", "3", "--t-end", "600", "--csv", "verify.csv"])
            .args(ship),
    );
    common::succeeded(&verified);
    let said = String::from_utf8_lossy(&verified.stdout);
    assert!(said.contains("0 of 6 points change their fate"), "{said}");
    let largest = |what: &str| -> f64 {
        let line = said.lines().find(|l| l.starts_with(what)).unwrap();
        line[what.len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    for what in ["largest |Δa1| = ", "largest |Δa2| = "] {
        assert!(largest(what) < 1e-6, "{what}{}: {said}", largest(what));
    }
    let paper = table(dir.path(), "paper-sweep", &sweep);
    assert_ne!(rows, paper, "the ship's sweep is the pendulum's");
    // The atlas, the bifurcation diagram, a tracked sweep, the orbits with their sweep, a basin
    // and an integrity study run on the ship, and differ from the pendulum's.
    for args in [
        &[
            "atlas",
            "--x",
            "omega2:0.44:0.52:3",
            "--y",
            "f1:0.002:0.008:2",
        ][..],
        &[
            "bifurcation",
            "--param",
            "omega2",
            "--from",
            "0.44",
            "--to",
            "0.52",
            "--points",
            "3",
        ],
        &[&sweep[..], &["--continuation", "up"]].concat(),
        &[
            "continue",
            "--param",
            "omega2",
            "--from",
            "0.44",
            "--to",
            "0.52",
            "--with-sweep",
            "3",
        ],
        &["basin", "--res", "6x5", "--t-end", "600"],
        &[
            "integrity",
            "--param",
            "f1",
            "--from",
            "0.002",
            "--to",
            "0.01",
            "--points",
            "2",
            "--res",
            "5x4",
            "--t-end",
            "600",
        ],
        &["transient", "--n", "16", "--t-end", "600"],
    ] {
        let ours = table(dir.path(), "ship", &[args, &ship].concat());
        let theirs = table(dir.path(), "paper", args);
        assert_eq!(ours[0], theirs[0], "{args:?}: the same columns");
        assert_ne!(ours, theirs, "{args:?}: the ship's is the pendulum's");
    }
}

#[test]
fn the_example_barge_is_its_sections_exact_curve_and_runs() {
    // examples/ships/box_barge.toml is what its script computes, byte for byte …
    let root = common::repository();
    let script = root.join("examples/ships/box_barge.py");
    let output = common::output_of(std::process::Command::new("python3").arg(&script));
    common::succeeded(&output);
    let file = root.join("examples/ships/box_barge.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(String::from_utf8(output.stdout).unwrap(), text);
    // … and up to deck-edge immersion (atan(2·2/10) = 21.8°) the wall-sided formula
    // GZ = sin φ·(GM + ½·BM·tan²φ) of a 10 m wide box at 3 m draught, KG 3.8 m, to the
    // table's four decimals.
    let description = pitchroll::ShipDescription::read(&file).unwrap();
    let table: toml::Table = text.parse().unwrap();
    let column = |key: &str| -> Vec<f64> {
        table["righting"][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap())
            .collect()
    };
    let (bm, gm) = (100.0 / 36.0, 1.5 + 100.0 / 36.0 - 3.8);
    let mut checked = 0;
    for (heel, gz) in column("heel_deg").into_iter().zip(column("gz_m")) {
        if heel > 21.8 {
            continue;
        }
        let phi = heel.to_radians();
        let wall_sided = phi.sin() * (gm + 0.5 * bm * phi.tan().powi(2));
        assert!(
            (gz - wall_sided).abs() <= 5e-5,
            "{heel}°: {gz} against {wall_sided}"
        );
        checked += 1;
    }
    assert_eq!(checked, 11);
    // Its curve vanishes near 49.6°, where a run of it capsizes unless told otherwise.
    let vanishing = description.ship.capsize_angle().to_degrees();
    assert!((vanishing - 49.6).abs() < 0.1, "{vanishing}");
    let dir = common::temp_dir();
    let run = summary(
        dir.path(),
        &[
            "--ship",
            file.to_str().unwrap(),
            "--omega2",
            "0.46",
            "--t-end",
            "600",
        ],
    );
    assert!(number(&run, "a2") > 0.0 && number(&run, "a2") < vanishing.to_radians());
}
