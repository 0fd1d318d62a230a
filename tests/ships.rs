//! `pitchroll run --ship FILE.toml`: a ship's righting curve and roll damping from a file. A
//! GZ table sampled from GM·sin φ every degree runs as the paper's pendulum does (a1 and a2 to
//! 1e-4); a run of a polynomial ship reports its own amplitudes and Floquet exponent; a ship
//! file with an unknown key, `--c2` beside the file's linear damping and a ramp are refused
//! before any work (exit 2, nothing written).
//!
//! Cost: six runs of T ≤ 3000; under 5 s.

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
