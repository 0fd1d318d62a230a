//! A run killed with SIGKILL loses nothing it had written: `pitchroll salvage` makes its
//! `NAME.rrd.partial` a whole recording that the official reader takes, holding every sample
//! written before the kill, exactly.

mod common;

use common::{assert_rerun_verifies, path_in, pitchroll, run, succeeded, temp_dir, EVENT_DEADLINE};

#[test]
fn a_killed_runs_recording_is_salvaged_whole() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "long.rrd");
    let partial = pitchroll::partial_path(&rrd);
    let mut child = pitchroll()
        .args(["run", "--t-end", "100000", "--rrd"])
        .arg(&rrd)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Killed once a few megabytes are written: the writer is mid-stream.
    common::wait_for(EVENT_DEADLINE, "4 MB of recording", || {
        std::fs::metadata(&partial).map_or(0, |m| m.len()) >= 4_000_000
            || !matches!(child.try_wait(), Ok(None))
    });
    assert!(child.try_wait().unwrap().is_none(), "the run ended early");
    common::kill_and_reap(child);
    assert!(
        !rrd.exists() && partial.exists(),
        "a killed run leaves only the .partial"
    );

    let out = run(&["salvage", partial.to_str().unwrap(), "--json"]);
    succeeded(&out);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["file"], rrd.to_str().unwrap());
    assert!(partial.exists(), "the cut-short file is left as it was");
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(
        names.len(),
        2,
        "nothing but the input and the salvaged file: {names:?}"
    );
    assert_rerun_verifies(&rrd);
    let salvaged = pitchroll::recording::read_series(&rrd).unwrap();
    let samples = salvaged.steps.len();
    assert!(samples > 10_000, "{samples} samples salvaged");
    assert_eq!(report["run"]["samples"], samples as u64);
    // Every step from the first on, none missing: what was written, in order.
    assert!(salvaged
        .steps
        .iter()
        .enumerate()
        .all(|(i, &s)| s == i as i64));
    // The same numbers as a run that was not killed, bit for bit.
    let whole = path_in(&dir, "whole.rrd");
    succeeded(&run(&[
        "run",
        "--t-end",
        "100",
        "--rrd",
        whole.to_str().unwrap(),
    ]));
    let reference = pitchroll::recording::read_series(&whole).unwrap();
    for (column, expected) in salvaged.values.iter().zip(&reference.values) {
        assert_eq!(&column[..expected.len()], &expected[..]);
    }
    // A file cut inside a message: the torn message is dropped, the rest is whole. Cut at
    // its middle: the killed file may itself end in a torn message longer than any fixed
    // tail, which a cut near its end would not reach.
    let bytes = std::fs::read(&partial).unwrap();
    let torn = path_in(&dir, "torn.rrd.partial");
    std::fs::write(&torn, &bytes[..bytes.len() / 2 + 7]).unwrap();
    let out = run(&["salvage", torn.to_str().unwrap(), "--json"]);
    succeeded(&out);
    let cut: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(cut["messages"].as_u64().unwrap() < report["messages"].as_u64().unwrap());
    assert_rerun_verifies(&path_in(&dir, "torn.rrd"));
    // The salvaged file is never replaced, and what is not a recording is refused by name.
    let again = run(&["salvage", partial.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
    let text = path_in(&dir, "notes.rrd.partial");
    std::fs::write(&text, "not a recording").unwrap();
    let refused = run(&["salvage", text.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("notes.rrd.partial") && stderr.contains("not a Rerun recording"));
    assert!(!path_in(&dir, "notes.rrd").exists());
}
