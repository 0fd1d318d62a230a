//! Live streaming: a run streamed to a real Rerun gRPC server arrives whole, and a viewer that
//! goes away mid-run costs the recorded file nothing.
//!
//! The server is the official `rerun --serve-grpc` (from `rerun-sdk==0.36.3`, installed by
//! `.ci/run`), bound to 127.0.0.1, saving what it receives to a file that the test reads back.

mod common;

use common::{
    free_port, interrupt, path_in, run, signal_group, start_rerun_server, stop_group, succeeded,
    temp_dir, wait_at_most, Lines, EVENT_DEADLINE,
};
use std::path::Path;
use std::time::Duration;

#[test]
fn every_sample_streamed_to_a_grpc_server_arrives() {
    let dir = temp_dir();
    let port = free_port();
    let received = path_in(&dir, "received.rrd");
    let server = start_rerun_server(port, Some(&received));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let output = run(&["run", "--t-end", "200", "--connect", &url, "--json", "-"]);
    succeeded(&output);
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    // The run has handed every sample to the server; the server writes them to its file on
    // its own time. Stopping it before it has written them would test the server, not us:
    // wait (at most a minute) for the file to hold what was sent.
    let sent = summary["samples_logged"].as_u64().unwrap() as usize;
    let saved = || pitchroll::recording::read_series(&received).map_or(0, |s| s.steps.len());
    stop_when(server, || saved() >= sent);
    let recorded =
        pitchroll::recording::read_series(&received).expect("the server saved what it received");
    assert_eq!(
        recorded.steps.len() as u64,
        summary["samples_logged"].as_u64().unwrap(),
        "every sample arrived"
    );
    assert_eq!(recorded.steps.len(), 20_001);
    assert!(recorded.steps.windows(2).all(|w| w[1] == w[0] + 1));
}

#[test]
fn a_viewer_that_goes_away_costs_the_file_nothing() {
    let dir = temp_dir();
    let port = free_port();
    let received = path_in(&dir, "received.rrd");
    let server = start_rerun_server(port, Some(&received));
    let rrd = path_in(&dir, "kept.rrd");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    // 150 time units at 100 a second: a second and a half of streaming.
    let child = common::pitchroll()
        .args([
            "run",
            "--t-end",
            "150",
            "--realtime",
            "100",
            "--connect",
            &url,
            "--json",
            "-",
        ])
        .arg("--rrd")
        .arg(&rrd)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Once the viewer has samples, it vanishes mid-run.
    common::wait_for_samples(&received, EVENT_DEADLINE);
    signal_group("-KILL", server.id());
    common::kill_and_reap(server);
    let ended = wait_at_most(child, Duration::from_secs(120));
    let output = ended.output;
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(summary["ending"]["reason"], "completed");
    // The viewer was lost before the run's end, and said so.
    let viewer = &summary["viewers"][0];
    assert!(viewer["lost"].is_string(), "{summary}");
    let lost_at = viewer["lost_at_t"].as_f64().unwrap();
    assert!(lost_at > 0.0 && lost_at < 150.0, "{summary}");
    let recorded = pitchroll::recording::read_series(&rrd).unwrap();
    assert_eq!(recorded.steps.len(), 15_001, "the file holds the whole run");
    common::assert_rerun_verifies(&rrd);
}

/// A run served (`--serve` at `port`, with `extra` flags, its file in `dir`), once it has
/// finished and keeps serving: the process, the rest of its standard error, and the line that
/// said it keeps serving.
fn served_run(
    dir: &tempfile::TempDir,
    port: u16,
    extra: &[&str],
) -> (std::process::Child, Lines, String) {
    let mut served = common::pitchroll()
        .args(["run", "--serve", "--serve-port"])
        .arg(port.to_string())
        .args(extra)
        .arg("--rrd")
        .arg(path_in(dir, "served.rrd"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the run to finish: the server then keeps serving until Ctrl-C.
    let mut stderr = Lines::of(served.stderr.take().unwrap());
    let line = stderr.until("still serving", EVENT_DEADLINE);
    (served, stderr, line)
}

/// The steps of the samples the official viewer, in its headless saving mode (bound to
/// 127.0.0.1 like everything here), pulls from the server at `port` into `pulled`, once
/// `enough` holds of them (at most two minutes).
fn pulled_steps(port: u16, pulled: &Path, enough: impl Fn(&[i64]) -> bool) -> Vec<i64> {
    let viewer = common::rerun_cli_group()
        .arg(format!("rerun+http://127.0.0.1:{port}/proxy"))
        .args(["--bind", "127.0.0.1", "--port"])
        .arg(free_port().to_string())
        .arg("--save")
        .arg(pulled)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let steps = || pitchroll::recording::read_series(pulled).map_or(vec![], |s| s.steps);
    stop_when(viewer, || enough(&steps()));
    steps()
}

#[test]
fn a_viewer_pulls_the_whole_run_from_the_served_grpc_server() {
    let dir = temp_dir();
    let port = free_port();
    let (served, _stderr, line) = served_run(&dir, port, &["--t-end", "50"]);
    assert!(line.contains("holds the whole stream"), "{line}");
    let pulled = path_in(&dir, "pulled.rrd");
    let steps = pulled_steps(port, &pulled, |s| s.len() >= 5001);
    assert_eq!(
        steps.len(),
        5001,
        "the viewer received every sample from the served run"
    );
    interrupt(served.id());
    let ended = wait_at_most(served, Duration::from_secs(60));
    assert!(
        ended.output.status.success(),
        "pitchroll --serve ends cleanly on Ctrl-C after the run"
    );
}

#[test]
fn a_viewer_joining_a_server_past_its_memory_limit_gets_the_end_and_is_told_what_it_missed() {
    let dir = temp_dir();
    let port = free_port();
    let (served, mut stderr, line) = served_run(
        &dir,
        port,
        &["--t-end", "1000", "--serve-memory-limit", "2MiB"],
    );
    assert!(line.contains("dropped the oldest"), "{line}");
    assert!(line.contains("--serve-memory-limit 2.0 MiB"), "{line}");
    // A viewer joining now is given the end of the run, not its start.
    let pulled = path_in(&dir, "pulled.rrd");
    let steps = pulled_steps(port, &pulled, |s| s.last() == Some(&100_000));
    assert_eq!(
        steps.last(),
        Some(&100_000),
        "the viewer got the end of the run"
    );
    assert!(
        steps[0] > 0 && steps.len() < 100_001,
        "the viewer missed the start: {} samples from step {}",
        steps.len(),
        steps[0]
    );
    interrupt(served.id());
    let ended = wait_at_most(served, Duration::from_secs(60));
    let rest = stderr.rest(Duration::from_secs(10));
    assert!(ended.output.status.success(), "{rest}");
    assert!(
        rest.contains("warning: the server dropped the oldest"),
        "the summary says it: {rest}"
    );
}

/// Waits (at most two minutes) until `ready` holds of what a server or viewer saved, then
/// stops it (what it saved is checked after: its exit code on SIGINT is its own business).
fn stop_when(server: std::process::Child, ready: impl Fn() -> bool) {
    let deadline = std::time::Instant::now() + EVENT_DEADLINE;
    while !ready() && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(200));
    }
    stop_group(server);
}

#[test]
fn a_basin_and_a_sweep_stream_live_as_their_points_finish_and_end_as_their_files() {
    use pitchroll::recording::{segmentation_images, text_documents};
    let dir = temp_dir();
    let at = |name: &str| path_in(&dir, name).to_str().unwrap().to_owned();
    // The basin, to a server saving what it receives.
    let port = free_port();
    let received = path_in(&dir, "basin-live.rrd");
    let server = start_rerun_server(port, Some(&received));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let (csv, png, rrd) = (at("basin.csv"), at("basin.png"), at("basin.rrd"));
    let output = run(&[
        "basin",
        "--omega2",
        "0.46",
        "--res",
        "24x24",
        "--t-end",
        "3000",
        "--connect",
        &url,
        "--csv",
        &csv,
        "--png",
        &png,
        "--rrd",
        &rrd,
    ]);
    succeeded(&output);
    let cells = 24 * 24;
    let complete = || {
        segmentation_images(&received, "basin/map")
            .is_ok_and(|images| images.last().is_some_and(|i| i.cells == Some(cells)))
    };
    stop_when(server, complete);
    let live = segmentation_images(&received, "basin/map").unwrap();
    let file = segmentation_images(Path::new(&rrd), "basin/map").unwrap();
    // The file: one map, the whole basin, as without a viewer.
    assert_eq!(file.len(), 1);
    assert_eq!(file[0].cells, Some(cells));
    // Live: the map filled in — at least two updates before the whole — and ended as the file.
    let partial: Vec<_> = live.iter().filter(|i| i.cells < Some(cells)).collect();
    assert!(partial.len() >= 2, "{} updates", partial.len());
    assert!(partial.windows(2).all(|w| w[0].cells < w[1].cells));
    assert!(
        partial[0].value != file[0].value,
        "the first update is not yet the whole basin"
    );
    assert_eq!(live.last(), file.last(), "the final map is the file's");
    let table = |path: &Path| text_documents(path, "basin/attractors").unwrap().pop();
    assert_eq!(
        table(&received),
        table(Path::new(&rrd)),
        "the final table is the file's"
    );
    let summary = |path: &Path| text_documents(path, "summary").unwrap().pop().unwrap();
    assert!(summary(&received).value.contains("complete: 576 points"));

    // The sweep, to another server: its file is written as without a viewer.
    let port = free_port();
    let received = path_in(&dir, "sweep-live.rrd");
    let server = start_rerun_server(port, Some(&received));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let (csv, png, rrd) = (at("sweep.csv"), at("sweep.png"), at("sweep.rrd"));
    let args = [
        "sweep", "--param", "omega2", "--from", "0.44", "--to", "0.56", "--points", "41",
        "--t-end", "1500",
    ];
    let output = run(&[
        &args[..],
        &[
            "--connect",
            &url,
            "--csv",
            &csv,
            "--png",
            &png,
            "--rrd",
            &rrd,
        ],
    ]
    .concat());
    succeeded(&output);
    let (plain_csv, plain_png) = (at("plain.csv"), at("plain.png"));
    let plain = run(&[
        &args[..],
        &[
            "--csv",
            &plain_csv,
            "--png",
            &plain_png,
            "--rrd",
            &at("plain.rrd"),
        ],
    ]
    .concat());
    assert!(plain.status.success());
    assert_eq!(
        std::fs::read(&csv).unwrap(),
        std::fs::read(&plain_csv).unwrap()
    );
    assert_eq!(
        std::fs::read(&png).unwrap(),
        std::fs::read(&plain_png).unwrap()
    );
    let done = || {
        text_documents(&received, "summary").is_ok_and(|s| {
            s.last()
                .is_some_and(|s| s.value.contains("complete: 82 points"))
        })
    };
    stop_when(server, done);
    assert!(done(), "the sweep's final summary arrived");
}

#[test]
fn an_experiment_with_no_viewer_listening_is_refused_before_any_work() {
    let dir = temp_dir();
    let csv = path_in(&dir, "b.csv");
    let url = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let output = run(&[
        "basin",
        "--res",
        "8x8",
        "--connect",
        &url,
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(2), "{output:?}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("127.0.0.1"), "{stderr}");
    assert!(!csv.exists(), "nothing written");
}

#[test]
fn a_continuation_streams_its_branches_as_they_are_followed() {
    use pitchroll::recording::{rows_logged, text_documents};
    let dir = temp_dir();
    let port = free_port();
    let received = path_in(&dir, "continue-live.rrd");
    let server = start_rerun_server(port, Some(&received));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let rrd = path_in(&dir, "c.rrd");
    let [csv, png] = ["c.csv", "c.png"].map(|n| path_in(&dir, n).to_str().unwrap().to_owned());
    let output = run(&[
        "continue",
        "--param",
        "omega2",
        "--from",
        "0.40",
        "--to",
        "0.60",
        "--connect",
        &url,
        "--csv",
        &csv,
        "--png",
        &png,
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    succeeded(&output);
    let done = || {
        text_documents(&received, "summary")
            .is_ok_and(|s| s.last().is_some_and(|s| s.value.contains("complete")))
    };
    stop_when(server, done);
    assert!(done(), "the final summary arrived");
    // The first branch went to the viewer when it was followed, and again with the rest.
    let entity = "continuation/branch0/0/a2";
    let in_file = rows_logged(&rrd, entity).unwrap();
    let streamed = rows_logged(&received, entity).unwrap();
    assert!(in_file > 10, "{in_file} rows");
    assert!(
        streamed >= 2 * in_file,
        "{streamed} rows streamed, {in_file} in the file"
    );
}

#[test]
fn a_transients_cloud_streams_section_by_section_and_ends_as_its_file() {
    use pitchroll::recording::{rows_logged, text_documents};
    let dir = temp_dir();
    let at = |name: &str| path_in(&dir, name).to_str().unwrap().to_owned();
    let port = free_port();
    let received = path_in(&dir, "cloud-live.rrd");
    let server = start_rerun_server(port, Some(&received));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let study = [
        "transient",
        "--omega2",
        "0.46",
        "--f1",
        "0.008",
        "--t-end",
        "600",
        "--n",
        "60",
        "--spread",
        "0.3,0,0.3,0",
        "--resamples",
        "20",
    ];
    let (csv, rrd) = (at("cloud.csv"), at("cloud.rrd"));
    let output = run(&[
        &study[..],
        &[
            "--cloud",
            "--cloud-every",
            "4",
            "--connect",
            &url,
            "--csv",
            &csv,
            "--png",
            &at("cloud.png"),
            "--rrd",
            &rrd,
        ],
    ]
    .concat());
    succeeded(&output);
    // Sections 0, 4, …, 96 and the last, 99 (T = 600, Ω = 1.04): 26 clouds, in 2D and 3D.
    let sections = 26;
    stop_when(server, || {
        rows_logged(&received, "transient/cloud/section").is_ok_and(|n| n == sections)
            && text_documents(&received, "summary")
                .is_ok_and(|d| d.last().is_some_and(|s| s.value.contains("complete")))
    });
    common::assert_rerun_verifies(Path::new(&rrd));
    for path in [Path::new(&rrd), received.as_path()] {
        for entity in [
            "transient/cloud/section",
            "transient/cloud/space",
            "transient/in_transient",
        ] {
            assert_eq!(rows_logged(path, entity).unwrap(), sections, "{entity}");
        }
    }
    let summary = |path: &Path| text_documents(path, "summary").unwrap().pop().unwrap();
    assert_eq!(summary(&received).value, summary(Path::new(&rrd)).value);
    assert!(summary(Path::new(&rrd))
        .value
        .contains("complete: 60 points"));
    // The tables are those of the study run without its cloud.
    let plain = at("plain.csv");
    let output = run(&[
        &study[..],
        &[
            "--csv",
            &plain,
            "--png",
            &at("plain.png"),
            "--rrd",
            &at("plain.rrd"),
        ],
    ]
    .concat());
    succeeded(&output);
    for table in ["", ".escape", ".attractors", ".survival", ".saddle"] {
        let of = |csv: &str| std::fs::read(csv.replace(".csv", &format!("{table}.csv"))).unwrap();
        assert_eq!(of(&csv), of(&plain), "{table}");
    }
}

/// `GET path` from 127.0.0.1:`port`: the status line and the body.
fn http_get(port: u16, path: &str) -> (String, Vec<u8>) {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .unwrap();
    write!(
        stream,
        "GET {path} HTTP/1.0\r\nHost: 127.0.0.1:{port}\r\n\r\n"
    )
    .unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let split = response
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("an HTTP response");
    let head = String::from_utf8_lossy(&response[..split]).into_owned();
    let status = head.lines().next().unwrap_or_default().to_owned();
    (status, response[split + 4..].to_vec())
}

#[test]
fn web_hosts_the_viewer_for_the_served_stream_until_ctrl_c() {
    let dir = temp_dir();
    let rrd = path_in(&dir, "web.rrd");
    let (web, stream) = (free_port(), free_port());
    let mut child = common::pitchroll()
        .args(["run", "--t-end", "100", "--web"])
        .args(["--web-port", &web.to_string()])
        .args(["--serve-port", &stream.to_string()])
        .arg("--rrd")
        .arg(&rrd)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = Lines::of(child.stderr.take().unwrap());
    let line = stderr.until("web viewer on", EVENT_DEADLINE);
    let url = format!("http://127.0.0.1:{web}/?url=rerun%2Bhttp://127.0.0.1:{stream}/proxy");
    assert!(line.contains(&url), "{line}");
    assert!(
        line.contains(&format!(
            "ssh -N -L {web}:127.0.0.1:{web} -L {stream}:127.0.0.1:{stream}"
        )),
        "{line}"
    );
    // The page and the viewer it loads, from the process itself.
    let (status, page) = http_get(web, "/");
    assert!(status.contains("200"), "{status}");
    assert!(String::from_utf8_lossy(&page).contains("<title>Rerun Viewer</title>"));
    let (status, wasm) = http_get(web, "/re_viewer_bg.wasm");
    assert!(status.contains("200"), "{status}");
    assert!(
        wasm.starts_with(b"\0asm") && wasm.len() > 10_000_000,
        "{} bytes",
        wasm.len()
    );
    // Once the run is done the stream stays served (for a browser that joins late) until
    // Ctrl-C, and the file is whole.
    stderr.until("still serving", EVENT_DEADLINE);
    let (status, _) = http_get(web, "/");
    assert!(status.contains("200"), "{status}");
    interrupt(child.id());
    let ended = wait_at_most(child, Duration::from_secs(60));
    assert!(
        ended.output.status.success(),
        "{}",
        stderr.rest(Duration::from_secs(10))
    );
    common::assert_rerun_verifies(&rrd);
    assert!(
        std::net::TcpListener::bind(("127.0.0.1", web)).is_ok(),
        "the page's port is free again"
    );
}

#[test]
fn a_shard_streams_its_own_cells_live_and_writes_the_part_it_writes_unwatched() {
    use pitchroll::recording::{segmentation_images, text_documents};
    let dir = temp_dir();
    let at = |name: &str| path_in(&dir, name).to_str().unwrap().to_owned();
    let basin = [
        "basin", "--omega2", "0.46", "--res", "36x36", "--t-end", "3000", "--shard", "1/3",
    ];
    let port = free_port();
    let received = path_in(&dir, "shard-live.rrd");
    let server = start_rerun_server(port, Some(&received));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    succeeded(&run(&[
        &basin[..],
        &["--connect", &url, "--csv", &at("live.csv")],
    ]
    .concat()));
    succeeded(&run(&[&basin[..], &["--csv", &at("plain.csv")]].concat()));
    // Watched or not, the shard's part and tables are the same, byte for byte.
    for file in ["part", "csv", "attractors.csv"] {
        assert_eq!(
            std::fs::read(at(&format!("live.shard-1-of-3.{file}"))).unwrap(),
            std::fs::read(at(&format!("plain.shard-1-of-3.{file}"))).unwrap(),
            "the {file} of the watched shard differs"
        );
    }
    // The shard's third of the cells: every third of a scrambled order, so none of its maps
    // so far is the whole basin.
    let part_rrd = at("live.shard-1-of-3.rrd");
    let file = segmentation_images(Path::new(&part_rrd), "basin/map").unwrap();
    let own = file[0].cells.unwrap();
    assert_eq!(own, 36 * 36 / 3);
    let complete = || {
        segmentation_images(&received, "basin/map")
            .is_ok_and(|images| images.last().is_some_and(|i| i.cells == Some(own)))
    };
    stop_when(server, complete);
    let live = segmentation_images(&received, "basin/map").unwrap();
    let partial: Vec<_> = live.iter().filter(|i| i.cells < Some(own)).collect();
    assert!(partial.len() >= 2, "{} updates", partial.len());
    assert!(partial.windows(2).all(|w| w[0].cells < w[1].cells));
    assert_eq!(live.last(), file.last(), "the final map is the part's");
    let summaries = text_documents(&received, "summary").unwrap();
    let (last, running) = summaries.split_last().unwrap();
    assert!(running.len() >= 2, "{} progress summaries", running.len());
    assert!(
        running.iter().all(|s| s.value.contains("shard 1/3:")),
        "every progress summary names the shard: {running:?}"
    );
    assert!(
        last.value.contains("part 1/3 of the experiment"),
        "the last summary is the part's: {}",
        last.value
    );
}
