//! Every path a user can take loses nothing, hangs nowhere and stays within bounded memory:
//! write failures, viewers that are absent, go away or stall, Ctrl-C at any pace, long runs,
//! large experiments, absurd numbers, unwritable outputs, symlinks, and the servers the tool
//! starts. Each test drives the real binary.

mod common;

use common::{
    free_port, interrupt, measure, output_of, path_in, pitchroll, run, run_at_most, signal_group,
    start_rerun_server, stop_group, succeeded, temp_dir, wait_at_most, wait_for, wait_for_file,
    with_default_signals, Lines, EVENT_DEADLINE,
};
use pitchroll::partial_path;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("the JSON summary exists"))
        .expect("the JSON summary parses")
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Starts `pitchroll ARGS --rrd RRD [--json JSON]`, its standard error piped.
fn start_run(args: &[&str], rrd: &Path, json: Option<&Path>) -> Child {
    let mut command = pitchroll();
    command.args(args).arg("--rrd").arg(rrd);
    if let Some(json) = json {
        command.arg("--json").arg(json);
    }
    command
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("pitchroll starts")
}

// 1. A failed file write is never swallowed.

#[test]
fn a_failed_file_write_keeps_no_final_name_and_exits_non_zero_even_while_serving() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "big.rrd");
    let json_path = path_in(&dir, "big.json");
    let port = free_port();
    // Writes beyond 1 MiB fail with EFBIG (SIGXFSZ ignored); the run's recording is ~8 MB.
    let script = format!(
        "trap '' XFSZ; ulimit -f 1024; exec {} run --t-end 300 --rrd {} --serve --serve-port {port} --json {}",
        env!("CARGO_BIN_EXE_pitchroll"),
        rrd.display(),
        json_path.display()
    );
    let mut child = with_default_signals(std::process::Command::new("bash").args(["-c", &script]))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = Lines::of(child.stderr.take().unwrap());
    stderr.until("still serving", EVENT_DEADLINE);
    interrupt(child.id());
    let ended = wait_at_most(child, Duration::from_secs(60));
    let printed = stderr.rest(Duration::from_secs(10)).to_owned();
    let status = ended.output.status;
    assert!(!ended.killed, "Ctrl-C did not end it:\n{printed}");
    assert!(
        !status.success(),
        "exit code {status:?}; stderr:\n{printed}"
    );
    assert_ne!(status.code(), Some(130), "a failure, not an interruption");
    assert!(
        printed.contains(&rrd.display().to_string()) && printed.contains("File too large"),
        "the error names the file and the cause:\n{printed}"
    );
    assert!(
        !rrd.exists(),
        "an incomplete file never gets the final name"
    );
    let summary = json(&json_path);
    assert!(summary["recording"].is_null(), "{summary}");
    let error = summary["recording_error"].as_str().unwrap_or_default();
    assert!(error.contains("File too large"), "{summary}");
}

// 2. Viewers that are absent, go away, or stall.

/// `run --connect URL` (a short run, its recording in `dir`), refused: how long it took.
fn connect_refused(dir: &tempfile::TempDir, url: &str) -> Duration {
    let rrd = path_in(dir, "never.rrd");
    let args = ["run", "--t-end", "100", "--connect", url, "--rrd"];
    let ended = run_at_most(
        &[&args[..], &[rrd.to_str().unwrap()]].concat(),
        Duration::from_secs(60),
    );
    let stderr = ended.stderr();
    assert!(!ended.killed, "it hung");
    assert_eq!(ended.output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("no Rerun viewer or server at {url}"))
            && stderr.contains("rerun")
            && stderr.contains("--spawn"),
        "{stderr}"
    );
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
    ended.elapsed
}

/// What the command needs beside its wait for a viewer: starting and refusing take a few
/// milliseconds on a quiet machine, this much on a loaded one.
const START_ON_A_LOADED_MACHINE: Duration = Duration::from_secs(3);

#[test]
fn connect_to_an_address_where_nothing_listens_is_refused_at_once() {
    let dir = temp_dir();
    let url = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let took = connect_refused(&dir, &url);
    assert!(took < START_ON_A_LOADED_MACHINE, "{took:?}");
}

#[test]
fn connect_to_an_address_that_never_answers_is_refused_after_the_connect_timeout() {
    use std::os::fd::AsRawFd;
    let dir = temp_dir();
    // A listener whose queue of connections not yet accepted (backlog 0: one) is full: the
    // kernel drops the next connection's SYN, and a connection attempt waits, unanswered.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    // SAFETY: listen on the listener's own socket, which it keeps open.
    assert_eq!(unsafe { libc::listen(listener.as_raw_fd(), 0) }, 0);
    let address = listener.local_addr().unwrap();
    let _queued = std::net::TcpStream::connect(address).unwrap();
    let unanswered = std::net::TcpStream::connect_timeout(&address, Duration::from_millis(300));
    assert!(unanswered.is_err(), "the listener still answers");
    let url = format!("rerun+http://127.0.0.1:{}/proxy", address.port());
    let took = connect_refused(&dir, &url);
    let timeout = pitchroll::recording::CONNECT_TIMEOUT;
    assert!(
        took >= timeout && took < timeout + START_ON_A_LOADED_MACHINE,
        "refused {took:?} after the start, the connection attempt being given {timeout:?}"
    );
}

#[test]
fn a_viewer_that_goes_away_is_named_once_with_the_model_time_and_the_file_keeps_everything() {
    let dir = temp_dir();
    let port = free_port();
    let received = path_in(&dir, "received.rrd");
    let server = start_rerun_server(port, Some(&received));
    let rrd = path_in(&dir, "kept.rrd");
    let json_path = path_in(&dir, "kept.json");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    // 300 time units at 100 a second: three seconds of streaming.
    let child = start_run(
        &[
            "run",
            "--t-end",
            "300",
            "--realtime",
            "100",
            "--connect",
            &url,
        ],
        &rrd,
        Some(&json_path),
    );
    common::wait_for_samples(&received, EVENT_DEADLINE);
    signal_group("-KILL", server.id()); // the viewer vanishes mid-run
    common::kill_and_reap(server);
    let ended = wait_at_most(child, Duration::from_secs(120));
    let stderr = ended.stderr();
    assert!(ended.output.status.success(), "{stderr}");
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains(&format!("the viewer at {url} went away at t = ")))
        .collect();
    assert_eq!(warnings.len(), 1, "one warning naming it:\n{stderr}");
    let summary = json(&json_path);
    let viewer = &summary["viewers"][0];
    assert_eq!(viewer["url"], url.as_str());
    assert!(viewer["lost"].is_string(), "{summary}");
    let t = viewer["lost_at_t"].as_f64().unwrap();
    assert!(t > 0.0 && t < 300.0, "{summary}");
    assert!(
        viewer["messages_not_delivered"].as_u64().unwrap() > 0,
        "{summary}"
    );
    let recorded = pitchroll::recording::read_series(&rrd).unwrap();
    assert_eq!(recorded.steps.len(), 30_001, "the file holds the whole run");
    common::assert_rerun_verifies(&rrd);
}

#[test]
fn a_stalled_viewer_never_makes_the_run_or_its_end_hang() {
    let dir = temp_dir();
    let port = free_port();
    let server = start_rerun_server(port, None);
    let rrd = path_in(&dir, "stalled.rrd");
    let json_path = path_in(&dir, "stalled.json");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    // The standard run: 300 001 samples, about 30 MB over the wire, far more than the socket
    // buffers and the queues hold.
    let mut child = start_run(&["run", "--connect", &url], &rrd, Some(&json_path));
    let mut stderr = Lines::of(child.stderr.take().unwrap());
    wait_for_file(&partial_path(&rrd), EVENT_DEADLINE);
    signal_group("-STOP", server.id()); // the viewer stops reading, its socket stays open
    let stalled = Instant::now();
    let (_, given_up) = stderr.until_at("went away", Duration::from_secs(120));
    let ended = wait_at_most(child, Duration::from_secs(120));
    signal_group("-CONT", server.id());
    signal_group("-KILL", server.id());
    common::kill_and_reap(server);
    let stderr = stderr.rest(Duration::from_secs(10));
    assert!(
        !ended.killed,
        "the run hung behind a stalled viewer:\n{stderr}"
    );
    assert!(ended.output.status.success(), "{stderr}");
    // The run fills what waits for the viewer (its queue, the connection's buffers: a few
    // megabytes, a second's work or less on a quiet machine), then waits the stall timeout out
    // before it gives the viewer up: no sooner, and not much later.
    let held = given_up - stalled;
    let timeout = pitchroll::recording::STALL_TIMEOUT;
    assert!(
        held >= timeout && held < timeout + Duration::from_secs(30),
        "given up {held:?} after the viewer stalled, the stall timeout being {timeout:?}"
    );
    let summary = json(&json_path);
    assert!(summary["viewers"][0]["lost"].is_string(), "{summary}");
    let recorded = pitchroll::recording::read_series(&rrd).unwrap();
    assert_eq!(
        recorded.steps.len(),
        300_001,
        "the file holds the whole run"
    );
}

// 3. Ctrl-C is answered promptly.

#[test]
fn ctrl_c_is_answered_at_once_at_the_slowest_pace() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "slow.rrd");
    let json_path = path_in(&dir, "slow.json");
    // One step every 100 s of wall time: a pacing that waited for the next step, or a Ctrl-C
    // that never reached the run, would keep it going for 100 s, or until it is killed.
    let child = start_run(
        &["run", "--t-end", "10", "--realtime", "0.0001"],
        &rrd,
        Some(&json_path),
    );
    // The handler is installed before anything is written.
    wait_for_file(&partial_path(&rrd), EVENT_DEADLINE);
    let asked = Instant::now();
    interrupt(child.id());
    let ended = wait_at_most(child, Duration::from_secs(120));
    let answered = asked.elapsed();
    eprintln!("stopped, recorded and summarised {answered:?} after Ctrl-C");
    assert_eq!(ended.output.status.code(), Some(130), "{}", ended.stderr());
    // Stopping takes a slice of the pacing's wait (20 ms); finishing the file and the summary
    // (synced to disk) the rest: tens of milliseconds on a quiet machine, seconds at worst
    // beside other tests' writing.
    assert!(
        answered < Duration::from_secs(5),
        "stopped, recorded and summarised {answered:?} after Ctrl-C"
    );
    assert_eq!(json(&json_path)["ending"]["reason"], "interrupted");
    common::assert_rerun_verifies(&rrd);
}

#[test]
fn a_second_ctrl_c_abandons_the_end_but_leaves_no_temporary_file() {
    let dir = temp_dir();
    let port = free_port();
    let received = path_in(&dir, "received.rrd");
    let server = start_rerun_server(port, Some(&received));
    let rrd = path_in(&dir, "twice.rrd");
    let csv = path_in(&dir, "twice.csv");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let mut child = start_run(
        &[
            "run",
            "--t-end",
            "1000",
            "--realtime",
            "100",
            "--connect",
            &url,
            "--csv",
            csv.to_str().unwrap(),
        ],
        &rrd,
        None,
    );
    let mut stderr = Lines::of(child.stderr.take().unwrap());
    common::wait_for_samples(&received, EVENT_DEADLINE);
    // A stalled viewer holds the end of the run (the first Ctrl-C) up for up to 20 s, while
    // it is given what the run made since it stalled: a megabyte, more than the connection
    // takes on its own …
    signal_group("-STOP", server.id());
    let size = |path: &Path| std::fs::metadata(path).map_or(0, |m| m.len());
    let before = size(&partial_path(&rrd));
    wait_for(EVENT_DEADLINE, "a megabyte more in the recording", || {
        size(&partial_path(&rrd)) > before + 1_000_000
    });
    common::interrupt_taken(child.id());
    // … and a second Ctrl-C, while it still ends, its outputs still under their temporary
    // names, abandons them.
    let ending = child.try_wait().unwrap().is_none() && partial_path(&rrd).exists();
    assert!(
        ending,
        "the end did not wait for the stalled viewer:\n{}",
        stderr.seen()
    );
    interrupt(child.id());
    let ended = wait_at_most(child, Duration::from_secs(60));
    signal_group("-CONT", server.id());
    signal_group("-KILL", server.id());
    common::kill_and_reap(server);
    let stderr = stderr.rest(Duration::from_secs(10));
    assert_eq!(ended.output.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("interrupted again: outputs not yet complete were abandoned"),
        "{stderr}"
    );
    // At once, where the end would have waited 20 s for the viewer.
    assert!(
        ended.elapsed < Duration::from_secs(10),
        "ended {:?} after the second Ctrl-C",
        ended.elapsed
    );
    let left = entries(dir.path());
    assert_eq!(
        left,
        ["received.rrd"],
        "neither finished nor temporary files"
    );
}

#[test]
fn sigterm_stops_a_run_like_ctrl_c() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "term.rrd");
    let child = start_run(&["run", "--t-end", "1000", "--realtime", "50"], &rrd, None);
    // The handler is installed before anything is written.
    wait_for_file(&partial_path(&rrd), EVENT_DEADLINE);
    common::signal("-TERM", child.id());
    let ended = wait_at_most(child, Duration::from_secs(60));
    assert_eq!(ended.output.status.code(), Some(130), "{}", ended.stderr());
    common::assert_rerun_verifies(&rrd);
}

// 4. No empty `.partial` after an early failure.

#[test]
fn early_failures_leave_no_file_behind() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "early.rrd");
    let busy = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let busy_port = busy.local_addr().unwrap().port().to_string();
    let nowhere = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let free = free_port().to_string();
    let web_busy = format!("--web cannot listen on 127.0.0.1:{busy_port}");
    let cases: [(&[&str], &str); 5] = [
        (&["--serve", "--bind", "nonsense"], "--bind"),
        (&["--connect", "not a url"], "--connect"),
        (&["--connect", &nowhere], "no Rerun viewer"),
        (&["--serve", "--serve-port", &busy_port], "--serve"),
        (
            &["--web", "--web-port", &busy_port, "--serve-port", &free],
            &web_busy,
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["run", "--t-end", "10", "--rrd", rrd.to_str().unwrap()];
        args.extend_from_slice(extra);
        let output = run(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(
            entries(dir.path()).is_empty(),
            "{extra:?} left {:?}",
            entries(dir.path())
        );
    }
    // --spawn with no viewer installed.
    let output = output_of(
        pitchroll()
            .env("PATH", dir.path().join("nothing-here"))
            .args([
                "run",
                "--t-end",
                "10",
                "--spawn",
                "--spawn-port",
                &free_port().to_string(),
            ])
            .arg("--rrd")
            .arg(&rrd),
    );
    assert_eq!(output.status.code(), Some(2));
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

// 5. Long runs: bounded memory, linear time, timelines that fit.

#[test]
fn a_long_run_keeps_bounded_memory_and_takes_linear_time() {
    let dir = temp_dir();
    // Time as CPU time (the kernel's count for the process): unlike wall time, it does not
    // grow when other tests share the cores.
    let long_run = |t_end: &str| {
        let rrd = path_in(&dir, &format!("long{t_end}.rrd"));
        let ended = measure(
            pitchroll()
                .args(["run", "--t-end", t_end, "--log-every", "100000", "--rrd"])
                .arg(&rrd),
        );
        let status = ended.output.status;
        assert!(status.success(), "run --t-end {t_end}: {status:?}");
        (ended.peak_memory, ended.cpu)
    };
    let (short_peak, short_time) = long_run("200000");
    let (long_peak, long_time) = long_run("2000000");
    eprintln!(
        "t_end 2e5: {:.1} MB in {short_time:?} of CPU; t_end 2e6: {:.1} MB in {long_time:?}",
        short_peak as f64 / 1e6,
        long_peak as f64 / 1e6
    );
    assert!(long_peak < 200_000_000, "peak {long_peak} bytes");
    assert!(
        long_peak < short_peak + 20_000_000,
        "memory grows with the run: {short_peak} → {long_peak}"
    );
    let ratio = long_time.as_secs_f64() / short_time.as_secs_f64();
    assert!(
        (6.0..14.0).contains(&ratio),
        "ten times the run took {ratio:.1} times the CPU time"
    );
}

#[test]
fn timelines_past_the_i64_range_are_refused_up_front() {
    for t_end in ["1e10", "1e300"] {
        let ended = run_at_most(&["run", "--t-end", t_end], Duration::from_secs(10));
        assert!(!ended.killed, "--t-end {t_end} ran");
        assert_eq!(ended.output.status.code(), Some(2), "{}", ended.stderr());
        assert!(ended.stderr().contains("--t-end"), "{}", ended.stderr());
    }
}

// 6. Large experiments.

#[test]
fn a_basin_keeps_only_a_label_per_cell() {
    let dir = temp_dir();
    // glibc's malloc raises its mmap threshold to the largest block freed and keeps later
    // blocks of that size in its heap, where what is freed stays resident: the peak then
    // swings from run to run (270 to 300 bytes a cell in four runs of one build, 240 to 310
    // across this week's builds). A fixed threshold returns freed large blocks at once, so the
    // peak is what the basin keeps.
    let peak = |res: &str| {
        let ended = measure(
            pitchroll()
                .current_dir(dir.path())
                .env("MALLOC_MMAP_THRESHOLD_", "65536")
                .args(["basin", "--t-end", "5", "--res", res]),
        );
        let status = ended.output.status;
        assert!(status.success(), "basin --res {res}: {status:?}");
        ended.peak_memory
    };
    // Both beyond the 200 × 200 cells whose values the recording labels (a constant cost).
    // The recording in flight to its file is bounded too, by Rerun's batcher (1.5 ×
    // `BATCHER_BYTES`) and the file writer's 2 MiB queue, 8 MiB in all: it fills when the
    // disk lags (on CI, beside the kill tests' syncs) and not otherwise, and 187 500 cells
    // apart it is 45 bytes a cell at most (97 500 apart, 86 bytes: it once made a 400 × 400
    // basin look like 186 bytes a cell).
    let small = peak("250x250");
    let large = peak("500x500");
    let per_cell = (large as f64 - small as f64) / (250_000.0 - 62_500.0);
    eprintln!(
        "basin peak memory: {:.1} MB at 250x250, {:.1} MB at 500x500: {per_cell:.0} bytes a cell",
        small as f64 / 1e6,
        large as f64 / 1e6
    );
    // A cell's result (the 72 bytes the README quotes: its label, amplitudes and integrated
    // time), and the cell's index in the lists of units run and to run.
    let result = std::mem::size_of::<pitchroll::experiments::basin::BasinCell>();
    assert_eq!(result, 72, "a cell's result");
    let kept = result + 16;
    assert!(
        per_cell < 2.0 * kept as f64,
        "{per_cell:.0} bytes a cell, against the {kept} a cell's result and index take"
    );
}

#[test]
fn experiments_that_cannot_fit_are_refused_with_their_estimate() {
    let cases: [&[&str]; 3] = [
        &["basin", "--res", "100000x100000"],
        &["paper", "fig2a", "--resolution", "100000"],
        &[
            "sweep",
            "--param",
            "f1",
            "--from",
            "0",
            "--to",
            "0.1",
            "--points",
            "1000000000000",
        ],
    ];
    for args in cases {
        let dir = temp_dir();
        let mut command = pitchroll();
        command.current_dir(dir.path()).args(args);
        let child = command
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let ended = wait_at_most(child, Duration::from_secs(20));
        let stderr = ended.stderr();
        assert!(!ended.killed, "{args:?} started working");
        assert_eq!(ended.output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(
            stderr.contains("would need") || stderr.contains("--points"),
            "{args:?}: {stderr}"
        );
        assert!(entries(dir.path()).is_empty() || entries(dir.path()) == ["recordings"]);
    }
}

// 7. Numbers that panicked, overflowed or ran for ever.

#[test]
fn numbers_that_used_to_panic_or_run_forever_are_refused() {
    let cases: [(&[&str], &str); 11] = [
        (&["run", "--realtime", "1e-30"], "--realtime"),
        (&["basin", "--y-range", "-1e308:1e308"], "--y-range"),
        (&["run", "--realtime", "inf"], "--realtime"),
        (&["run", "--t-end", "1e300"], "--t-end"),
        (&["run", "--dt", "1e-12"], "--dt"),
        (&["run", "--omega", "1e6"], "--dt"),
        (&["run", "--trail", "1e300"], "--trail"),
        (&["run", "--pitch-scale", "1e300"], "--pitch-scale"),
        (&["basin", "--res", "0x5"], "--res"),
        (&["paper", "fig1a", "--resolution", "0"], "--resolution"),
        (
            &[
                "bifurcation",
                "--param",
                "f1",
                "--from",
                "0",
                "--to",
                "1e300",
            ],
            "--to",
        ),
    ];
    for (args, needle) in cases {
        let dir = temp_dir();
        let child = pitchroll()
            .current_dir(dir.path())
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let ended = wait_at_most(child, Duration::from_secs(20));
        let stderr = ended.stderr();
        assert!(!ended.killed, "{args:?} ran");
        assert_eq!(ended.output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?} should name {needle}: {stderr}"
        );
    }
}

// 8. Outputs refused before the work.

#[test]
fn unusable_outputs_are_refused_before_any_integration() {
    let dir = temp_dir();
    let in_dir = |name: &str| path_in(&dir, name).to_str().unwrap().to_owned();
    let blocker = path_in(&dir, "a-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    std::fs::create_dir(path_in(&dir, "b.attractors.csv")).unwrap();
    let under_a_file = blocker.join("x.csv").to_str().unwrap().to_owned();
    let (png_jpg, csv_b, csv_plain) = (in_dir("x.jpg"), in_dir("b.csv"), in_dir("c.csv"));
    // A basin that would take about half a minute, so that refusing after the work shows.
    let basin = ["basin", "--res", "40x40"];
    let cases: [(Vec<&str>, &str); 4] = [
        (vec!["--png", &png_jpg, "--csv", &csv_plain], ".png"),
        (vec!["--csv", &csv_b], "b.attractors.csv"),
        (vec!["--csv", ""], "--csv"),
        (vec!["--csv", &under_a_file], "--csv"),
    ];
    for (extra, needle) in cases {
        let mut args = basin.to_vec();
        args.extend(extra.iter().copied());
        let child = pitchroll()
            .current_dir(dir.path())
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let ended = wait_at_most(child, common::COMMAND_DEADLINE);
        let stderr = ended.stderr();
        assert_eq!(ended.output.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{extra:?} should name {needle}: {stderr}"
        );
        // The basin's work is about half a minute of CPU time, a refusal milliseconds.
        assert!(
            ended.cpu < Duration::from_secs(2),
            "{extra:?} did the work first: {:?} of CPU",
            ended.cpu
        );
        assert!(!path_in(&dir, "c.csv").exists() && !path_in(&dir, "b.csv").exists());
    }
}

// 9. Never through a symlink.

#[test]
fn no_output_is_written_through_a_symlink() {
    let dir = temp_dir();
    let victim = path_in(&dir, "victim");
    std::fs::write(&victim, "precious").unwrap();
    // A link at a temporary name is refused …
    let rrd = path_in(&dir, "r.rrd");
    std::os::unix::fs::symlink(&victim, partial_path(&rrd)).unwrap();
    let output = run(&["run", "--t-end", "10", "--rrd", rrd.to_str().unwrap()]);
    assert_eq!(
        output.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    std::fs::remove_file(partial_path(&rrd)).unwrap();
    // … and a link at a final name is replaced, not written through: every output goes
    // through the atomic writer (temporary file, rename).
    let names = ["s.csv", "s.png", "s.rrd"];
    for name in names {
        std::os::unix::fs::symlink(&victim, path_in(&dir, name)).unwrap();
    }
    let json_path = path_in(&dir, "r.json");
    std::os::unix::fs::symlink(&victim, &json_path).unwrap();
    let output = run(&[
        "sweep",
        "--param",
        "omega2",
        "--from",
        "0.45",
        "--to",
        "0.5",
        "--points",
        "2",
        "--t-end",
        "50",
        "--csv",
        path_in(&dir, "s.csv").to_str().unwrap(),
        "--png",
        path_in(&dir, "s.png").to_str().unwrap(),
        "--rrd",
        path_in(&dir, "s.rrd").to_str().unwrap(),
    ]);
    succeeded(&output);
    let output = run(&[
        "run",
        "--t-end",
        "10",
        "--rrd",
        rrd.to_str().unwrap(),
        "--json",
        json_path.to_str().unwrap(),
    ]);
    succeeded(&output);
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    for name in names.iter().chain(&["r.json"]) {
        let meta = std::fs::symlink_metadata(path_in(&dir, name)).unwrap();
        assert!(meta.file_type().is_file(), "{name} is now a regular file");
    }
}

// 10. The servers pitchroll starts.

#[test]
fn spawn_binds_the_viewer_to_localhost() {
    let dir = temp_dir();
    let log = path_in(&dir, "args.log");
    let pid_file = path_in(&dir, "viewer.pid");
    let real = std::env::var("RERUN_CLI").unwrap_or_else(|_| "rerun".into());
    // A `rerun` that records how it was started and runs the real one headless.
    let fake = path_in(&dir, "rerun");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\nif [ \"$1\" = --version ]; then exec {real} --version; fi\n\
             echo \"$@\" >> {log}\necho $$ > {pid}\nexec {real} --serve-grpc \"$@\" >/dev/null 2>&1\n",
            log = log.display(),
            pid = pid_file.display()
        ),
    )
    .unwrap();
    let executable = <std::fs::Permissions as std::os::unix::fs::PermissionsExt>::from_mode(0o755);
    std::fs::set_permissions(&fake, executable).unwrap();
    let port = free_port().to_string();
    let path = format!(
        "{}:{}",
        dir.path().display(),
        std::env::var("PATH").unwrap()
    );
    let ended = wait_at_most(
        pitchroll()
            .env("PATH", path)
            .env("RERUN_ANALYTICS", "0")
            .args([
                "run",
                "--t-end",
                "20",
                "--spawn",
                "--spawn-port",
                &port,
                "--json",
                "-",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
        Duration::from_secs(90),
    );
    let args = std::fs::read_to_string(&log).unwrap_or_default();
    if let Ok(pid) = std::fs::read_to_string(&pid_file) {
        signal_group("-KILL", pid.trim().parse().unwrap());
    }
    assert!(ended.output.status.success(), "{}", ended.stderr());
    assert!(args.contains("--bind=127.0.0.1"), "started with: {args}");
    assert!(
        args.contains(&format!("--port={port}")),
        "started with: {args}"
    );
}

#[test]
fn spawn_says_so_when_something_already_listens_on_its_port() {
    let dir = temp_dir();
    let port = free_port();
    let received = path_in(&dir, "received.rrd");
    let server = start_rerun_server(port, Some(&received));
    let output = run(&[
        "run",
        "--t-end",
        "20",
        "--spawn",
        "--spawn-port",
        &port.to_string(),
        "--json",
        "-",
    ]);
    stop_group(server);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("already listens on 127.0.0.1:{port}")),
        "{stderr}"
    );
}

#[test]
fn serve_port_zero_prints_the_port_it_really_listens_on() {
    let dir = temp_dir();
    let mut served = pitchroll()
        .args([
            "run",
            "--t-end",
            "20",
            "--serve",
            "--serve-port",
            "0",
            "--rrd",
        ])
        .arg(path_in(&dir, "served.rrd"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = Lines::of(served.stderr.take().unwrap());
    let line = stderr.until("serving on", EVENT_DEADLINE);
    let port: u16 = line
        .split("127.0.0.1:")
        .nth(1)
        .and_then(|rest| rest.split('/').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no port in {line:?}"));
    assert_ne!(port, 0, "{line}");
    stderr.until("still serving", EVENT_DEADLINE);
    assert!(std::net::TcpStream::connect(("127.0.0.1", port)).is_ok());
    interrupt(served.id());
    let ended = wait_at_most(served, Duration::from_secs(60));
    assert!(
        ended.output.status.success(),
        "{}",
        stderr.rest(Duration::from_secs(10))
    );
}
