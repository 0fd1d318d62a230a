//! The command line as a user meets it: bad input gets a clear error and exit code 2, never a
//! panic; the default run writes into `recordings/`; Ctrl-C keeps what was simulated.

mod common;

use common::{
    assert_rerun_verifies, interrupt, output_of, path_in, pitchroll, refused, run, succeeded,
    temp_dir, wait_at_most, EVENT_DEADLINE,
};
use std::time::Duration;

/// Runs `pitchroll run` with a short run and `extra` flags, expecting a refusal (exit code 2)
/// that names `needle` and leaves no file.
fn run_refused(extra: &[&str], needle: &str) {
    let dir = temp_dir();
    let rrd = path_in(&dir, "out.rrd");
    let mut args = vec!["run", "--t-end", "10", "--rrd", rrd.to_str().unwrap()];
    args.extend_from_slice(extra);
    refused(&run(&args), needle);
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "{extra:?} left a file"
    );
}

#[test]
fn bad_flags_are_refused_by_name() {
    let cases: [(&[&str], &str); 29] = [
        // The step and the duration.
        (&["--dt", "0"], "--dt"),
        (&["--dt", "-0.01"], "--dt"),
        (&["--dt", "NaN"], "--dt"),
        (&["--t-end", "0"], "--t-end"),
        (&["--t-end", "-5"], "--t-end"),
        (&["--t-end", "inf"], "--t-end"),
        // The model's parameters, by name.
        (&["--omega2", "-0.5"], "--omega2"),
        (&["--omega1", "0"], "--omega1"),
        (&["--omega", "NaN"], "--omega"),
        (&["--c1", "-0.001"], "--c1"),
        (&["--c2", "nan"], "--c2"),
        (&["--f1", "-1"], "--f1"),
        (&["--f2", "inf"], "--f2"),
        (&["--omega2", "abc"], "--omega2"),
        // Initial conditions.
        (&["--ic", "0.1,0.2,0.3"], "4 comma-separated numbers"),
        (
            &["--ic", "0.1,0.2,0.3,0.4,0.5"],
            "4 comma-separated numbers",
        ),
        (&["--ic", "0.1,x,0.3,0.4"], "not a number"),
        (&["--ic", "-1,0,0,0"], "1 + x"),
        (&["--ic", "-1.5,0,0.1,0"], "1 + x"),
        (&["--ic", "0,0,nan,0"], "phi"),
        // Run settings and sinks.
        (&["--steady-fraction", "0"], "--steady-fraction"),
        (&["--steady-fraction", "1.5"], "--steady-fraction"),
        (&["--steady-fraction", "-0.1"], "--steady-fraction"),
        (&["--log-every", "0"], "--log-every"),
        (&["--realtime", "0"], "--realtime"),
        (&["--realtime", "-2"], "--realtime"),
        (&["--capsize-angle", "0"], "--capsize-angle"),
        (&["--capsize-angle", "200"], "--capsize-angle"),
        (&["--connect", "not a url"], "--connect"),
    ];
    for (flags, needle) in cases {
        run_refused(flags, needle);
    }
}

#[test]
fn unwritable_outputs_are_refused_before_any_work() {
    let dir = temp_dir();
    let blocker = path_in(&dir, "a-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let inside_a_file = blocker.join("out.rrd");
    let output = run(&[
        "run",
        "--t-end",
        "10",
        "--rrd",
        inside_a_file.to_str().unwrap(),
    ]);
    refused(&output, "cannot write the recording");

    let rrd = path_in(&dir, "fine.rrd");
    let json = blocker.join("summary.json");
    let output = run(&[
        "run",
        "--t-end",
        "10",
        "--rrd",
        rrd.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    refused(&output, "--json");
    assert!(
        !rrd.exists(),
        "nothing is recorded when the summary cannot be written"
    );
}

#[test]
fn inspect_refuses_what_is_not_a_recording() {
    let dir = temp_dir();
    let missing = path_in(&dir, "missing.rrd");
    let output = run(&["inspect", missing.to_str().unwrap()]);
    refused(&output, "cannot open");

    let junk = path_in(&dir, "junk.rrd");
    std::fs::write(&junk, "this is not a recording").unwrap();
    let output = run(&["inspect", junk.to_str().unwrap()]);
    refused(&output, "not a readable Rerun recording");
}

#[test]
fn the_default_run_writes_into_recordings_and_prints_the_summary() {
    let dir = temp_dir();
    let output = output_of(
        pitchroll()
            .current_dir(dir.path())
            .args(["run", "--t-end", "100", "--json", "-"]),
    );
    succeeded(&output);
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    for key in [
        "a1",
        "a2",
        "regime",
        "t_end",
        "dt",
        "steps",
        "samples_logged",
        "params",
        "ic",
        "ending",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}: {summary}");
    }
    for flag in ["omega1", "omega2", "c1", "c2", "f1", "f2", "omega"] {
        assert!(summary["params"][flag].is_f64(), "params lacks {flag}");
    }
    assert_eq!(summary["steps"], 10_000);
    assert_eq!(summary["samples_logged"], 10_001);
    assert_eq!(summary["ending"]["reason"], "completed");
    let file = dir.path().join("recordings/run.rrd");
    assert!(file.exists());
    assert_rerun_verifies(&file);
}

#[test]
fn a_capsize_is_reported_with_its_time_and_finite_numbers() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "capsize.rrd");
    let output = run(&[
        "run",
        "--t-end",
        "500",
        "--ic",
        "0,0,1.2,1.5",
        "--c2",
        "0",
        "--json",
        "-",
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    succeeded(&output);
    // serde_json writes a non-finite number as null: every number must be a number.
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(summary["ending"]["reason"], "capsized");
    assert_eq!(summary["regime"], "capsized");
    let t = summary["ending"]["t"].as_f64().unwrap();
    assert!(t > 0.0 && t < 500.0);
    for key in ["a1", "a2", "t_reached"] {
        assert!(
            summary[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {summary}"
        );
    }
}

#[test]
fn ctrl_c_in_a_realtime_run_keeps_everything_simulated() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "live.rrd");
    let json = path_in(&dir, "live.json");
    let csv = path_in(&dir, "live.csv");
    let child = pitchroll()
        .args(["run", "--realtime", "40", "--rrd"])
        .arg(&rrd)
        .arg("--json")
        .arg(&json)
        .arg("--csv")
        .arg(&csv)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Let it simulate a while: until the table it writes as it runs has reached t = 20 (half
    // a second at 40 time units per second).
    let written = pitchroll::partial_path(&csv);
    let reached = || {
        let table = std::fs::read_to_string(&written).unwrap_or_default();
        let whole_lines = table.rsplit_once('\n').map_or("", |(whole, _)| whole);
        whole_lines
            .lines()
            .last()
            .and_then(|row| row.split(',').next()?.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    common::wait_for(EVENT_DEADLINE, "the run to reach t = 20", || {
        reached() >= 20.0
    });
    let asked_at = reached();
    assert!(
        rrd.with_extension("rrd.partial").exists(),
        "the run is under way"
    );
    interrupt(child.id());
    let ended = wait_at_most(child, Duration::from_secs(60));
    let output = ended.output;
    assert!(
        ended.elapsed < Duration::from_secs(10),
        "the run stops promptly: {:?}",
        ended.elapsed
    );
    assert_eq!(
        output.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(summary["ending"]["reason"], "interrupted");
    // It stopped where it was when asked (its table lags behind it by a buffer's rows), and
    // not much later: at 40 time units a second, within the 10 s it had to stop.
    let t = summary["ending"]["t"].as_f64().unwrap();
    assert!(
        t >= asked_at && t < asked_at + 400.0,
        "stopped at t = {t}, asked at t = {asked_at} or a little later"
    );
    let recorded = pitchroll::recording::read_series(&rrd).unwrap();
    assert_eq!(
        recorded.steps.len() as u64,
        summary["samples_logged"].as_u64().unwrap()
    );
    assert_eq!(
        *recorded.steps.last().unwrap() as u64,
        summary["steps"].as_u64().unwrap()
    );
    assert_rerun_verifies(&rrd);
    // The CSV written as the run went holds every sample recorded, then says where it ended.
    let table = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines[0], "t,x,xdot,phi,phidot");
    assert_eq!(lines.len() - 2, recorded.steps.len());
    assert_eq!(
        *lines.last().unwrap(),
        format!(
            "# interrupted at t = {}: the run ends here",
            pitchroll::number(t)
        )
    );
    let last: Vec<f64> = lines[lines.len() - 2]
        .split(',')
        .map(|f| f.parse().unwrap())
        .collect();
    assert!((last[0] - recorded.times.last().unwrap()).abs() < 1e-9);
    assert_eq!(last[3], *recorded.values[2].last().unwrap());
    let sections = std::fs::read_to_string(dir.path().join("live.sections.csv")).unwrap();
    assert_eq!(
        sections.lines().count() - 2,
        summary["sections_logged"].as_u64().unwrap() as usize
    );
    assert_eq!(summary["tables"][0], csv.to_str().unwrap());
}

#[test]
fn spawn_without_a_viewer_says_how_to_install_one() {
    let dir = temp_dir();
    let output = output_of(
        pitchroll()
            .current_dir(dir.path())
            .env("PATH", dir.path())
            .args(["run", "--t-end", "10", "--spawn"]),
    );
    let stderr = refused(&output, "pip install rerun-sdk==0.36.3");
    assert!(stderr.contains("--spawn"), "{stderr}");
}

#[test]
fn serve_refuses_a_port_in_use() {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port().to_string();
    let dir = temp_dir();
    let output = output_of(pitchroll().current_dir(dir.path()).args([
        "run",
        "--t-end",
        "10",
        "--serve",
        "--serve-port",
        &port,
    ]));
    let stderr = refused(&output, "--serve");
    assert!(stderr.contains(&port), "{stderr}");
}

#[test]
fn outputs_that_are_not_regular_files_are_refused_not_replaced() {
    // Outputs are written to a temporary name and renamed into place; a folder, a pipe or a
    // device (such as /dev/null) must be refused rather than replaced by a plain file.
    let dir = temp_dir();
    let fifo = path_in(&dir, "pipe");
    let made = output_of(std::process::Command::new("mkfifo").arg(&fifo));
    assert!(made.status.success());
    for (flag, path) in [
        ("--rrd", dir.path().to_path_buf()),
        ("--rrd", fifo.clone()),
        ("--json", fifo.clone()),
    ] {
        let mut args = vec!["run", "--t-end", "10"];
        let path = path.to_str().unwrap().to_owned();
        args.extend([flag, path.as_str()]);
        if flag == "--json" {
            let rrd = path_in(&dir, "fine.rrd");
            let output = run(&[&args[..], &["--rrd", rrd.to_str().unwrap()]].concat());
            refused(&output, "not a regular file");
            continue;
        }
        refused(&run(&args), "not a regular file");
    }
    let meta = std::fs::symlink_metadata(&fifo).unwrap();
    assert!(!meta.is_file(), "the pipe is still a pipe");
}

#[test]
fn a_bad_ramp_is_refused_by_name_before_any_work() {
    for (ramp, needle) in [
        ("omega2:0.5:-0.1", "invalid --ramp omega2:0.5:-0.1: omega2 = -0.1 must be a finite number > 0"),
        ("f1:-0.01:0.03", "invalid --ramp f1:-0.01:0.03: f1 = -0.01 must be a finite number >= 0"),
        ("omega:1:400", "invalid --ramp omega:1:400: at omega = 400, --dt = 0.01 must be at most half the forcing period"),
        ("f1:0:1e13", "invalid --ramp = f1:0:10000000000000: both values must be finite numbers of magnitude at most 1e12"),
        ("f9:0:1", "unknown parameter \"f9\""),
        ("f1:0", "expected param:from:to"),
        ("f1:0:x", "\"x\" is not a number"),
    ] {
        run_refused(&["--ramp", ramp], needle);
    }
}

#[test]
fn a_ramp_is_recorded_against_its_parameter() {
    use pitchroll::recording::inspect;
    use rerun::dataframe::external::re_chunk_store::{ChunkStore, ChunkStoreConfig};
    use rerun::TimelineName;

    let dir = temp_dir();
    let rrd = path_in(&dir, "ramp.rrd");
    let output = run(&[
        "run",
        "--ramp",
        "f1:0:0.03",
        "--f1",
        "0.5",
        "--omega2",
        "0.51",
        "--omega",
        "0.96",
        "--t-end",
        "3000",
        "--log-every",
        "10",
        "--json",
        "-",
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    succeeded(&output);
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(summary["params"]["f1"], 0.0, "the ramp overrides --f1");
    let ramp = &summary["ramp"];
    assert_eq!(
        (&ramp["param"], &ramp["from"], &ramp["to"]),
        (&"f1".into(), &0.0.into(), &0.03.into())
    );
    let events = ramp["events"].as_array().unwrap();
    assert!(!events.is_empty(), "{summary}");
    for e in events {
        let t = e["t"].as_f64().unwrap();
        let value = e["param_value"].as_f64().unwrap();
        assert!((value - 0.03 * t / 3000.0).abs() < 1e-12, "{e}");
        assert!(e["event"].is_string(), "{e}");
    }

    let report = inspect(&rrd, 0.1).unwrap();
    let rows = |path: &str| {
        report
            .entities
            .iter()
            .find(|e| e.path == path)
            .map(|e| e.rows)
    };
    assert_eq!(rows("/series/f1"), summary["samples_logged"].as_u64());
    for path in ["/poincare/ramp/x", "/poincare/ramp/phi"] {
        assert_eq!(rows(path), summary["sections_logged"].as_u64(), "{path}");
    }
    // Everything logged over time carries the parameter's timeline, in millionths.
    let file = std::fs::File::open(&rrd).unwrap();
    let stores = ChunkStore::from_rrd_reader(
        &ChunkStoreConfig::COMPACTION_DISABLED,
        &mut std::io::BufReader::new(file),
    )
    .unwrap();
    let store = stores
        .into_values()
        .find(|s| {
            s.iter_physical_chunks()
                .any(|c| c.entity_path().to_string() == "/series/f1")
        })
        .unwrap();
    let (t_name, f1_name) = (
        TimelineName::from_static_str("t"),
        pitchroll::recording::parameter_timeline(pitchroll::Param::F1),
    );
    let mut checked = std::collections::BTreeSet::new();
    for chunk in store.iter_physical_chunks().filter(|c| !c.is_static()) {
        let path = chunk.entity_path().to_string();
        let t = chunk
            .timelines()
            .get(&t_name)
            .unwrap_or_else(|| panic!("{path} has no t"));
        let f1 = chunk
            .timelines()
            .get(&f1_name)
            .unwrap_or_else(|| panic!("{path} has no f1"));
        for (&nanos, &tick) in t.times_raw().iter().zip(f1.times_raw()) {
            let expected = (0.03 * (nanos as f64 * 1e-9) / 3000.0 * 1e6).round() as i64;
            assert!(
                (tick - expected).abs() <= 1,
                "{path}: f1 tick {tick} at t = {nanos} ns"
            );
        }
        checked.insert(path);
    }
    for path in [
        "/series/x",
        "/poincare/ramp/x",
        "/world/ship",
        "/events",
        "/diagnostics/section_step",
    ] {
        assert!(
            checked.contains(path),
            "{path} not on the f1 timeline: {checked:?}"
        );
    }
    assert_rerun_verifies(&rrd);

    // The terminal report names the parameter's value at each event.
    let output = run(&[
        "run",
        "--ramp",
        "f1:0:0.03",
        "--omega2",
        "0.51",
        "--omega",
        "0.96",
        "--t-end",
        "3000",
        "--log-every",
        "100",
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains("ramp: f1 from 0 at t = 0 to 0.03 at t = 3000; events:"),
        "{text}"
    );
    assert!(text.contains(", f1 = 0.0"), "{text}");
}
