//! Where the commands write, and what they refuse to write over: two outputs that name one
//! file, an output that names the command's input or its checkpoint, and a bad
//! `--serve-memory-limit` are refused before any work — exit code 2, the value and what is
//! allowed in the message, no panic, nothing written and the inputs untouched; a second run
//! asked to write a recording another run is writing is refused and leaves the first's
//! recording whole; and `salvage --out` writes the salvaged recording where it says and
//! nowhere else.
//!
//! Cost: a few short runs (T ≤ 300), refusals, and one run stopped after a few seconds;
//! under 10 s.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

/// Every file under `dir` with its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap_or_default())
        })
        .collect()
}

/// Runs pitchroll with `args` in `dir`; asserts it was refused with `needle` in its message
/// and that `dir` holds exactly what it held before; the message.
fn refused_leaving_nothing(dir: &Path, args: &[&str], needle: &str) -> String {
    let before = contents(dir);
    let output = common::output_of(common::pitchroll().args(args).current_dir(dir));
    let message = common::refused(&output, needle);
    assert_eq!(
        contents(dir),
        before,
        "`pitchroll {}` wrote or changed files ({message})",
        args.join(" ")
    );
    message
}

const SWEEP: [&str; 10] = [
    "sweep", "--param", "omega2", "--from", "0.4", "--to", "0.5", "--points", "2", "--t-end",
];

#[test]
fn outputs_that_name_one_file_or_an_input_are_refused_before_any_work() {
    let dir = common::temp_dir();
    let at = dir.path();
    // An input: initial conditions for a transient study, and a recording cut short.
    std::fs::write(at.join("ics.csv"), "x,xdot,phi,phidot\n0.1,0,0.1,0\n").unwrap();
    std::fs::write(at.join("cut.rrd.partial"), b"not yet looked at").unwrap();
    std::fs::write(at.join("kept.rrd"), b"a file salvage must not replace").unwrap();
    let sweep = |rest: &[&'static str]| [&SWEEP[..], &["100"], rest].concat();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            sweep(&["--csv", "a.csv", "--png", "a.png", "--rrd", "a.csv"]),
            "--rrd and --csv name the same file a.csv",
        ),
        (
            vec![
                "basin", "--res", "2x2", "--t-end", "100", "--csv", "b.csv", "--png", "b.png",
            ]
            .into_iter()
            .chain(["--rrd", "b.attractors.csv"])
            .collect(),
            "--rrd and --csv (companion table) name the same file b.attractors.csv",
        ),
        (
            vec![
                "run", "--t-end", "10", "--rrd", "r.json", "--json", "r.json",
            ],
            "--rrd and --json name the same file r.json",
        ),
        (
            vec![
                "run",
                "--t-end",
                "10",
                "--csv",
                "c.csv",
                "--json",
                "c.sections.csv",
            ],
            "--json and --csv name the same file c.sections.csv",
        ),
        // The checkpoint beside the CSV keeps the finished units until the outputs are whole,
        // and is then removed: a recording written there would be lost.
        (
            sweep(&["--csv", "s.csv", "--png", "s.png", "--rrd", "s.checkpoint"]),
            "--rrd names the checkpoint s.checkpoint",
        ),
        // The study's table over its own initial conditions, by the same path or another.
        (
            vec![
                "transient",
                "--ics-from",
                "ics.csv",
                "--t-end",
                "100",
                "--csv",
                "ics.csv",
            ]
            .into_iter()
            .chain(["--png", "t.png", "--rrd", "t.rrd"])
            .collect(),
            "--csv and --ics-from name the same file ics.csv",
        ),
        (
            vec![
                "transient",
                "--ics-from",
                "./ics.csv",
                "--t-end",
                "100",
                "--csv",
                "t.csv",
            ]
            .into_iter()
            .chain(["--png", "t.png", "--rrd", "t.rrd", "--json", "ics.csv"])
            .collect(),
            "--json and --ics-from name the same file ./ics.csv",
        ),
        (
            vec!["salvage", "cut.rrd.partial", "--out", "cut.rrd.partial"],
            "--out cut.rrd.partial is the file being salvaged",
        ),
        (
            vec!["salvage", "cut.rrd.partial", "--out", "kept.rrd"],
            "kept.rrd already exists: salvage never replaces a file",
        ),
    ];
    for (args, needle) in cases {
        refused_leaving_nothing(at, &args, needle);
    }
}

#[test]
fn a_bad_serve_memory_limit_is_refused_naming_the_value_and_what_is_allowed() {
    let dir = common::temp_dir();
    for value in ["lots", "-5%", "1.5XB", "", "12 MB of it"] {
        for viewer in ["--serve", "--web"] {
            // (`=`: a value that starts with a hyphen is otherwise taken for a flag.)
            let limit = format!("--serve-memory-limit={value}");
            let args = [
                "run",
                "--t-end",
                "10",
                "--rrd",
                "r.rrd",
                viewer,
                "--serve-port",
                "0",
                "--web-port",
                "0",
                &limit,
            ];
            let message = refused_leaving_nothing(
                dir.path(),
                &args,
                &format!("invalid value '{value}' for '--serve-memory-limit <SIZE>'"),
            );
            let allowed =
                "a size such as 1GiB or 200MB, a share of memory such as 25%, 0 or unlimited";
            assert!(message.contains(allowed), "{message}");
        }
    }
    // A good value where no server keeps any history: it bounds nothing.
    for command in [
        &["run", "--t-end", "10", "--rrd", "r.rrd"][..],
        &["basin", "--res", "2x2"],
    ] {
        let args = [command, &["--serve-memory-limit", "200MB"]].concat();
        refused_leaving_nothing(
            dir.path(),
            &args,
            "the following required arguments were not provided:\n  <--serve|--web>",
        );
    }
}

#[test]
fn salvage_out_writes_the_whole_recording_there_and_nowhere_else() {
    let dir = common::temp_dir();
    let whole = common::path_in(&dir, "whole.rrd");
    common::succeeded(&common::run(&[
        "run",
        "--t-end",
        "300",
        "--rrd",
        whole.to_str().unwrap(),
    ]));
    // The recording cut in the middle of a message, as a kill leaves it.
    let bytes = std::fs::read(&whole).unwrap();
    let cut = common::path_in(&dir, "cut.rrd.partial");
    std::fs::write(&cut, &bytes[..bytes.len() / 2 + 7]).unwrap();
    std::fs::create_dir(dir.path().join("elsewhere")).unwrap();
    let out = dir.path().join("elsewhere/saved.rrd");
    let output = common::run(&[
        "salvage",
        cut.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    common::succeeded(&output);
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(report["file"], out.to_str().unwrap(), "{report}");
    common::assert_rerun_verifies(&out);
    // Nothing under the default name, the cut file as it was, nothing else in its folder.
    assert!(!common::path_in(&dir, "cut.rrd").exists());
    assert_eq!(std::fs::read(&cut).unwrap(), bytes[..bytes.len() / 2 + 7]);
    let mut names: Vec<String> = contents(dir.path()).into_keys().collect();
    names.sort();
    assert_eq!(names, ["cut.rrd.partial", "elsewhere", "whole.rrd"]);
    assert_eq!(contents(&dir.path().join("elsewhere")).len(), 1);
    // What it holds: the first samples of the whole run, the same numbers.
    let saved = pitchroll::recording::read_series(&out).unwrap();
    let original = pitchroll::recording::read_series(&whole).unwrap();
    let n = saved.steps.len();
    assert!(n > 1000 && n < original.steps.len(), "{n} samples salvaged");
    assert_eq!(report["run"]["samples"], n as u64, "{report}");
    assert_eq!(saved.steps[..], original.steps[..n]);
    for c in 0..4 {
        assert_eq!(saved.values[c][..], original.values[c][..n]);
    }
}

#[test]
fn a_run_asked_for_a_recording_another_run_is_writing_is_refused_and_the_first_keeps_it() {
    let dir = common::temp_dir();
    let rrd = common::path_in(&dir, "same.rrd");
    let partial = pitchroll::partial_path(&rrd);
    let first = common::pitchroll()
        .args(["run", "--t-end", "1000000", "--rrd"])
        .arg(&rrd)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    common::wait_for(common::EVENT_DEADLINE, "the first run's recording", || {
        std::fs::metadata(&partial).map_or(0, |m| m.len()) >= 100_000
    });

    let second = common::run(&["run", "--t-end", "100", "--rrd", rrd.to_str().unwrap()]);
    let message = common::refused(&second, "another process is writing it now");
    assert!(message.contains("same.rrd"), "{message}");
    assert!(
        partial.exists() && !rrd.exists(),
        "the second run took the first's file"
    );

    common::interrupt_taken(first.id());
    let ended = common::wait_at_most(first, common::COMMAND_DEADLINE);
    assert_eq!(ended.output.status.code(), Some(130), "{}", ended.stderr());
    assert!(!partial.exists());
    common::assert_rerun_verifies(&rrd);
    let series = pitchroll::recording::read_series(&rrd).unwrap();
    assert!(!series.steps.is_empty());
}
