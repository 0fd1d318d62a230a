//! An irregular sea on the command line: `run --sea` drives one run by a realisation, which a
//! components file replays exactly; one component of the harmonic forcing's amplitude,
//! frequency and phase 0 is the regular run; every experiment built on the forcing's period
//! refuses a sea by name and writes nothing; bad sea flags are refused by name; a seaway
//! study counts its failures, and studies a ship.

mod common;

use common::{path_in, pitchroll, refused, run, succeeded, temp_dir};
use std::path::Path;

/// The samples table of a run (its first file), as bytes.
fn samples(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_sea_of_one_component_writes_the_regular_runs_samples_byte_for_byte() {
    let dir = temp_dir();
    let components = path_in(&dir, "components.csv");
    // The paper's forcing f1·cos Ωt as one component: a = f1, Ω, phase 0 (f2 = 0, κ = 0).
    std::fs::write(
        &components,
        "realisation,i,omega,amplitude,phase\n0,0,1.04,0.004,0\n",
    )
    .unwrap();
    let ship = common::repository().join("examples/ships/box_barge.toml");
    // The pendulum, and a ship (its own model in the same forcing).
    for model in [&[][..], &["--ship", ship.to_str().unwrap()][..]] {
        let regular = path_in(&dir, "regular.csv");
        let one = path_in(&dir, "one.csv");
        let common = [
            "run",
            "--t-end",
            "300",
            "--omega",
            "1.04",
            "--f1",
            "0.004",
            "--ic",
            "0,0,0.01,0",
        ];
        succeeded(&run(&[
            &common[..],
            model,
            &["--csv", regular.to_str().unwrap()],
        ]
        .concat()));
        let out = run(&[
            &common[..],
            model,
            &[
                "--sea",
                "--components-file",
                components.to_str().unwrap(),
                "--csv",
                one.to_str().unwrap(),
            ],
        ]
        .concat());
        succeeded(&out);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains(&format!(
                "forcing: an irregular sea of 1 component (realisation 0 of {})",
                components.display()
            )),
            "{stdout}"
        );
        let (a, b) = (samples(&regular), samples(&one));
        assert!(a.len() > 30_000 * 20, "{model:?}: {} bytes", a.len());
        assert!(a == b, "{model:?}: the samples differ");
        // The regular run has a section every period; the sea, none after t = 0.
        let sections = |p: &Path| {
            std::fs::read_to_string(p.with_extension("sections.csv"))
                .unwrap()
                .lines()
                .filter(|l| !l.starts_with('#'))
                .count()
        };
        assert_eq!(sections(&one), 2, "the header and the section at t = 0");
        assert!(sections(&regular) > 40);
    }
}

#[test]
fn a_drawn_sea_replays_from_its_saved_components_byte_for_byte() {
    let dir = temp_dir();
    let saved = path_in(&dir, "components.csv");
    let (drawn, replayed) = (path_in(&dir, "drawn.csv"), path_in(&dir, "replayed.csv"));
    let (drawn_rrd, replayed_rrd) = (path_in(&dir, "drawn.rrd"), path_in(&dir, "replayed.rrd"));
    let common = ["run", "--t-end", "200", "--ic", "0,0,0.01,0", "--sea"];
    let out = run(&[
        &common[..],
        &[
            "--fs",
            "0.03",
            "--peak",
            "1.0",
            "--components",
            "40",
            "--sea-seed",
            "7",
            "--realisation",
            "3",
            "--amplitudes",
            "rayleigh",
            "--save-components",
            saved.to_str().unwrap(),
            "--csv",
            drawn.to_str().unwrap(),
            "--rrd",
            drawn_rrd.to_str().unwrap(),
        ],
    ]
    .concat());
    succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("realisation 3 of seed 7")
            && stdout.contains("sea state: JONSWAP fs = 0.03, Ωp = 1, γ = 3.3")
            && stdout.contains("40 components over [0.5, 4], which keeps 0.996806 of m0"),
        "{stdout}"
    );
    let table = std::fs::read_to_string(&saved).unwrap();
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows[0], "realisation,i,omega,amplitude,phase");
    assert_eq!(rows.len(), 41);
    assert!(rows[1..].iter().all(|r| r.starts_with("3,")), "{table}");
    // The replay names the file in place of the seed, and is the same run.
    succeeded(&run(&[
        &common[..],
        &[
            "--components-file",
            saved.to_str().unwrap(),
            "--realisation",
            "3",
            "--csv",
            replayed.to_str().unwrap(),
            "--rrd",
            replayed_rrd.to_str().unwrap(),
        ],
    ]
    .concat()));
    assert!(samples(&drawn) == samples(&replayed), "the samples differ");
    // The recording has the forcing as a series of its own, at every logged sample.
    let inspected = run(&["inspect", "--json", drawn_rrd.to_str().unwrap()]);
    let report: serde_json::Value = serde_json::from_slice(&inspected.stdout).unwrap();
    let rows = |path: &str| {
        report["entities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["path"] == path)
            .unwrap_or_else(|| panic!("no {path} in {report}"))["rows"]
            .as_u64()
            .unwrap()
    };
    assert_eq!(rows("/series/forcing"), 20_001);
    assert_eq!(rows("/series/forcing"), rows("/series/x"));
}

#[test]
fn every_experiment_built_on_the_forcings_period_refuses_a_sea_by_name_and_writes_nothing() {
    let commands: [(&str, &[&str]); 11] = [
        (
            "sweep",
            &[
                "sweep", "--param", "omega2", "--from", "0.45", "--to", "0.55",
            ],
        ),
        ("basin", &["basin"]),
        (
            "atlas",
            &[
                "atlas",
                "--x",
                "omega2:0.45:0.55:3",
                "--y",
                "f1:0.002:0.004:3",
            ],
        ),
        (
            "integrity",
            &[
                "integrity",
                "--param",
                "f1",
                "--from",
                "0.002",
                "--to",
                "0.004",
            ],
        ),
        (
            "bifurcation",
            &[
                "bifurcation",
                "--param",
                "f1",
                "--from",
                "0.002",
                "--to",
                "0.004",
            ],
        ),
        (
            "continue",
            &[
                "continue", "--param", "omega2", "--from", "0.45", "--to", "0.55",
            ],
        ),
        ("transient", &["transient"]),
        (
            "theory",
            &[
                "theory", "--param", "omega2", "--from", "0.45", "--to", "0.55",
            ],
        ),
        ("theory --simulate", &["theory", "--simulate"]),
        (
            "sweep",
            &[
                "verify", "sweep", "--param", "omega2", "--from", "0.45", "--to", "0.55",
            ],
        ),
        ("basin", &["verify", "basin"]),
    ];
    for (experiment, args) in commands {
        let dir = temp_dir();
        let output = common::output_of(pitchroll().current_dir(dir.path()).args(args).args([
            "--sea",
            "--fs",
            "0.02",
            "--components",
            "30",
        ]));
        let message = refused(
            &output,
            &format!("error: invalid --sea: {experiment} needs "),
        );
        assert!(
            message.contains(
                "an irregular sea of 30 components (realisation 0 of seed 0) has no period"
            ),
            "{args:?}: {message}"
        );
        assert!(
            std::fs::read_dir(dir.path()).unwrap().next().is_none(),
            "{args:?} wrote a file"
        );
    }
}

#[test]
fn bad_sea_flags_are_refused_by_name_before_any_work() {
    let dir = temp_dir();
    let not_components = path_in(&dir, "not-components.csv");
    std::fs::write(&not_components, "t,x\n0,1\n").unwrap();
    let one = path_in(&dir, "one.csv");
    std::fs::write(&one, "realisation,i,omega,amplitude,phase\n0,0,1,0.004,0\n").unwrap();
    let (not_components, one) = (not_components.to_str().unwrap(), one.to_str().unwrap());
    let cases: [(&[&str], &str); 14] = [
        // A sea's flag without --sea (clap's refusal, naming what is missing).
        (
            &["--fs", "0.02"],
            "--fs is a setting of an irregular sea: give it with --sea",
        ),
        (&["--sea"], "an irregular sea needs --fs"),
        (&["--sea", "--fs", "0"], "invalid --fs: sea significant = 0"),
        (&["--sea", "--fs", "0.02", "--peak", "-1"], "invalid --peak"),
        (
            &["--sea", "--fs", "0.02", "--gamma", "25"],
            "invalid --gamma",
        ),
        (
            &["--sea", "--fs", "0.02", "--sigma-b", "1"],
            "invalid --sigma-b",
        ),
        (
            &["--sea", "--fs", "0.02", "--components", "0"],
            "invalid --components",
        ),
        (
            &["--sea", "--fs", "0.02", "--band", "1.5:3"],
            "invalid --band",
        ),
        (
            &["--sea", "--fs", "0.02", "--f2-ratio", "-1"],
            "invalid --f2-ratio",
        ),
        // A record that repeats within the run, a step too long for the fastest component.
        (
            &[
                "--sea",
                "--fs",
                "0.02",
                "--spacing",
                "equal",
                "--t-end",
                "400",
            ],
            "invalid --spacing equal: a sea of 200 components at the centres of equal bins",
        ),
        (&["--sea", "--fs", "0.02", "--band", "0.5:1000"], "--dt"),
        // A file that is not one, a realisation it does not hold, and a spectrum beside it.
        (
            &["--sea", "--components-file", not_components],
            "invalid --components-file: cannot read the components file",
        ),
        (
            &["--sea", "--components-file", one, "--realisation", "1"],
            "it holds no realisation 1",
        ),
        (
            &["--sea", "--components-file", one, "--gamma", "2"],
            "cannot be used with",
        ),
    ];
    for (flags, needle) in cases {
        let out_dir = temp_dir();
        let rrd = path_in(&out_dir, "out.rrd");
        let saved = path_in(&out_dir, "saved.csv");
        let mut args = vec!["run", "--rrd", rrd.to_str().unwrap()];
        if !flags.contains(&"--t-end") {
            args.extend(["--t-end", "10"]);
        }
        args.extend_from_slice(flags);
        if flags.contains(&"--sea") {
            args.extend(["--save-components", saved.to_str().unwrap()]);
        }
        refused(&run(&args), needle);
        assert!(
            std::fs::read_dir(out_dir.path()).unwrap().next().is_none(),
            "{flags:?} left a file"
        );
    }
    // A ramp drifts the harmonic forcing's parameters: refused beside a sea.
    refused(
        &run(&[
            "run",
            "--t-end",
            "10",
            "--sea",
            "--fs",
            "0.02",
            "--ramp",
            "f1:0:0.03",
        ]),
        "invalid --ramp = f1:0:0.03: drifts a parameter of a run in the harmonic forcing",
    );
}

#[test]
fn a_seaway_study_counts_its_failures_into_its_probabilities() {
    let dir = temp_dir();
    let csv = path_in(&dir, "seaway.csv");
    let out = run(&[
        "seaway",
        "--fs",
        "0.03",
        "--peak",
        "1.02",
        "--components",
        "40",
        "--realisations",
        "16",
        "--t-end",
        "400",
        "--threshold",
        "30",
        "--exposure",
        "100,400",
        "--confidence",
        "0.9",
        "--csv",
        csv.to_str().unwrap(),
        "--png",
        path_in(&dir, "seaway.png").to_str().unwrap(),
        "--rrd",
        path_in(&dir, "seaway.rrd").to_str().unwrap(),
    ]);
    succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("16 of 16 realisations, each to t = 400 or its first |φ| > 30°"),
        "{stdout}"
    );
    let rows = |name: &str| -> Vec<Vec<String>> {
        std::fs::read_to_string(dir.path().join(name))
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect()
    };
    let realisations = rows("seaway.csv");
    assert_eq!(realisations.len(), 16);
    let failures: Vec<f64> = realisations
        .iter()
        .filter(|r| !r[1].is_empty())
        .map(|r| r[1].parse().unwrap())
        .collect();
    for row in rows("seaway.exposure.csv") {
        let (t, k, n): (f64, usize, usize) = (
            row[0].parse().unwrap(),
            row[1].parse().unwrap(),
            row[2].parse().unwrap(),
        );
        assert_eq!(k, failures.iter().filter(|&&f| f <= t).count(), "{row:?}");
        assert_eq!(n, 16);
        let p: f64 = row[3].parse().unwrap();
        assert_eq!(p, k as f64 / 16.0);
        // Wilson's and Clopper–Pearson's ends hold k/n.
        let ends: Vec<f64> = row[4..8].iter().map(|v| v.parse().unwrap()).collect();
        assert!(
            ends[0] <= p && p <= ends[1] && ends[2] <= p && p <= ends[3],
            "{row:?}"
        );
        assert!(
            stdout.contains(&format!("P(failure by t = {t}) = {k}/16")),
            "{stdout}"
        );
    }
    assert!(stdout.contains("90 % Wilson"), "{stdout}");
    // Its self-check (every realisation: 16 of the default 100) and its tail rate.
    let check = rows("seaway.selfcheck.csv");
    assert_eq!(check.len(), 3);
    for row in &check {
        let z: f64 = row[4].parse().unwrap();
        assert!(z.abs() < 4.0 && row[6] == "16", "{row:?}");
    }
    assert!(
        stdout.contains("self-check on the no-roll plane (16 realisations")
            && stdout.contains(&format!("failures past t0 = 0: {} over", failures.len())),
        "{stdout}"
    );
    common::assert_rerun_verifies(&dir.path().join("seaway.rrd"));
    // Refused before any work, naming what is wrong.
    let cases: [(&[&str], &str); 10] = [
        (&[], "an irregular sea needs --fs"),
        (
            &["--fs", "0.03", "--tail-from", "400"],
            "invalid --tail-from 400",
        ),
        (
            &["--fs", "0.03", "--self-check", "-1"],
            "invalid value '-1' for '--self-check",
        ),
        (
            &["--fs", "0.03", "--levels", "20,10"],
            "invalid --levels 20,10",
        ),
        (
            &["--fs", "0.03", "--spin-up", "400"],
            "invalid --spin-up 400",
        ),
        (
            &["--fs", "0.03", "--exposure", "500"],
            "invalid --exposure 500",
        ),
        (
            &["--fs", "0.03", "--realisations", "0"],
            "invalid --realisations 0",
        ),
        (
            &["--fs", "0.03", "--full-length"],
            "seaway has no early stop",
        ),
        (
            &["--fs", "0.03", "--capsize-angle", "30"],
            "its --threshold",
        ),
        (&["--fs", "0.03", "--sea"], "--sea"),
    ];
    for (flags, needle) in cases {
        let out_dir = temp_dir();
        let output = common::output_of(
            pitchroll()
                .current_dir(out_dir.path())
                .args(["seaway", "--t-end", "400"])
                .args(flags),
        );
        refused(&output, needle);
        assert!(
            std::fs::read_dir(out_dir.path()).unwrap().next().is_none(),
            "{flags:?} wrote a file"
        );
    }
}

/// `seaway --ship`: the box barge's runs, its title naming the ship; its self-check holds,
/// the barge's pitch on the no-roll plane being the same linear oscillator.
#[test]
fn a_seaway_study_of_a_ship_runs_the_ship_and_checks_itself() {
    let dir = temp_dir();
    let ship = common::repository().join("examples/ships/box_barge.toml");
    let out = run(&[
        "seaway",
        "--ship",
        ship.to_str().unwrap(),
        "--fs",
        "0.03",
        "--components",
        "60",
        "--realisations",
        "8",
        "--t-end",
        "400",
        "--csv",
        path_in(&dir, "ship.csv").to_str().unwrap(),
        "--png",
        path_in(&dir, "ship.png").to_str().unwrap(),
        "--rrd",
        path_in(&dir, "ship.rrd").to_str().unwrap(),
    ]);
    succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("8 of 8 realisations")
            && stdout.contains("self-check on the no-roll plane (8 realisations")
            && !stdout.contains("FAILED"),
        "{stdout}"
    );
    let recording = std::fs::read(dir.path().join("ship.rrd")).unwrap();
    assert!(
        recording.windows(9).any(|w| w == b"box barge"),
        "the recording's title names the ship"
    );
    let check = std::fs::read_to_string(dir.path().join("ship.selfcheck.csv")).unwrap();
    for row in check.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let z: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
        assert!(z.abs() < 4.0, "{row}");
    }
}
