//! Helpers shared by the integration tests.
#![allow(dead_code)] // each test binary uses a different subset

use std::path::PathBuf;
use std::process::{Command, Output};

/// The pitchroll binary under test.
pub fn pitchroll() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pitchroll"))
}

/// Runs pitchroll with `args`, returning its output.
pub fn run(args: &[&str]) -> Output {
    pitchroll().args(args).output().expect("pitchroll starts")
}

/// The official `rerun` command-line tool (from `rerun-sdk==0.36.3`), which `.ci/run`
/// installs: `$RERUN_CLI` if set, else `rerun` on the PATH.
pub fn rerun_cli() -> Command {
    let program = std::env::var_os("RERUN_CLI").unwrap_or_else(|| "rerun".into());
    let mut command = Command::new(program);
    command.env("RERUN_ANALYTICS", "0");
    command
}

/// Asserts that the official `rerun rrd verify` accepts `path`.
pub fn assert_rerun_verifies(path: &std::path::Path) {
    let output = rerun_cli()
        .args(["rrd", "verify"])
        .arg(path)
        .output()
        .expect("the `rerun` CLI (pip install rerun-sdk==0.36.3; .ci/run installs it) runs");
    assert!(
        output.status.success(),
        "rerun rrd verify {} failed:\n{}{}",
        path.display(),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A fresh temporary directory.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

/// `dir/name` as a string.
pub fn path_in(dir: &tempfile::TempDir, name: &str) -> PathBuf {
    dir.path().join(name)
}

/// A free TCP port on 127.0.0.1.
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Sends SIGINT (Ctrl-C) to a process.
pub fn interrupt(pid: u32) {
    send("-INT", &pid.to_string());
}

/// Sends `sig` to the process group led by `pid`: the `rerun` command from PyPI is a wrapper
/// that starts the real binary as a child, and both must get the signal.
pub fn signal_group(sig: &str, pid: u32) {
    send(sig, &format!("-{pid}"));
}

/// Stops a process started in its own group (a `rerun` server or viewer): SIGINT to the group,
/// then, if it has not exited within 20 s, SIGKILL, so that a test never waits on it forever.
pub fn stop_group(mut child: std::process::Child) {
    signal_group("-INT", child.id());
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while child
        .try_wait()
        .expect("the child can be waited for")
        .is_none()
    {
        if std::time::Instant::now() > deadline {
            signal_group("-KILL", child.id());
            child.wait().expect("the child can be waited for");
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// Sends `sig` (`-INT`, `-TERM`, …) to the process `pid`.
pub fn signal(sig: &str, pid: u32) {
    send(sig, &pid.to_string());
}

fn send(sig: &str, target: &str) {
    let status = Command::new("kill")
        .args([sig, "--", target])
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill {sig} {target}");
}

/// The official `rerun` command in a process group of its own, so that [`signal_group`]
/// reaches the real binary behind PyPI's wrapper.
pub fn rerun_cli_group() -> Command {
    use std::os::unix::process::CommandExt;
    let mut command = rerun_cli();
    command.process_group(0);
    // A shell starting the tests in the background (`… &`) ignores SIGINT, and an ignored
    // signal stays ignored across `exec`: the stop by SIGINT would never arrive.
    // SAFETY: `signal` is async-signal-safe, as a `pre_exec` hook must be.
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        });
    }
    command
}

/// Starts the official `rerun --serve-grpc` server on 127.0.0.1:`port`, saving what it receives
/// to `save` if given, and waits until it accepts connections. It runs in a process group of
/// its own: stop it with [`stop_group`].
pub fn start_rerun_server(port: u16, save: Option<&std::path::Path>) -> std::process::Child {
    let mut command = rerun_cli_group();
    command.args([
        "--serve-grpc",
        "--bind",
        "127.0.0.1",
        "--port",
        &port.to_string(),
    ]);
    if let Some(path) = save {
        command.arg("--save").arg(path);
    }
    let server = command
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the `rerun` CLI (pip install rerun-sdk==0.36.3) starts");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            std::time::Instant::now() < deadline,
            "the rerun server did not come up"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    server
}

/// How a child process ended: its output, how long it ran, and whether it had to be killed
/// after the deadline.
pub struct Ended {
    /// Its exit status and what it printed.
    pub output: Output,
    /// Wall time from the start to the end.
    pub elapsed: std::time::Duration,
    /// `true` if it ran past the deadline and was killed.
    pub killed: bool,
}

impl Ended {
    /// Standard error as text.
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }
}

/// Waits for `child` at most `deadline`, killing it if it runs longer.
pub fn wait_at_most(mut child: std::process::Child, deadline: std::time::Duration) -> Ended {
    let started = std::time::Instant::now();
    let mut killed = false;
    loop {
        if child
            .try_wait()
            .expect("the child can be waited for")
            .is_some()
        {
            break;
        }
        if started.elapsed() > deadline {
            child.kill().ok();
            killed = true;
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let output = child
        .wait_with_output()
        .expect("the child's output is read");
    Ended {
        output,
        elapsed: started.elapsed(),
        killed,
    }
}

/// Runs pitchroll with `args`, killing it after `deadline`.
pub fn run_at_most(args: &[&str], deadline: std::time::Duration) -> Ended {
    let child = pitchroll()
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("pitchroll starts");
    wait_at_most(child, deadline)
}

/// Runs `command` to its end and returns its exit status, its peak resident memory in bytes
/// (the kernel's `ru_maxrss`) and its wall time.
pub fn peak_memory(command: &mut Command) -> (std::process::ExitStatus, u64, std::time::Duration) {
    let started = std::time::Instant::now();
    #[expect(
        clippy::zombie_processes,
        reason = "the child is reaped by wait4 in wait_with_usage, which also reads its peak memory"
    )]
    let child = command
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the command starts");
    let (status, usage) = wait_with_usage(&child);
    (status, usage.ru_maxrss as u64 * 1024, started.elapsed())
}

/// Busy processes, two for each core, loading the machine as a parallel build does; stopped
/// when dropped.
pub struct MachineLoad(Vec<std::process::Child>);

impl MachineLoad {
    /// Starts loading the machine.
    pub fn start() -> Self {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        Self(
            (0..2 * cores)
                .map(|_| {
                    Command::new("sh")
                        .args(["-c", "while :; do :; done"])
                        .spawn()
                        .expect("sh starts")
                })
                .collect(),
        )
    }
}

impl Drop for MachineLoad {
    fn drop(&mut self) {
        for child in &mut self.0 {
            child.kill().ok();
            child.wait().ok();
        }
    }
}

/// Reaps `child` (its pipes left to the caller) and returns its exit status and what it used
/// of the machine, as the kernel counts it (`wait4`'s `rusage`: CPU time, peak memory).
pub fn wait_with_usage(child: &std::process::Child) -> (std::process::ExitStatus, libc::rusage) {
    use std::os::unix::process::ExitStatusExt;
    let mut status = 0;
    // SAFETY: rusage is plain data; wait4 fills it for the child started by the caller and
    // reaped here.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as i32, "wait4 reaps the child");
    (std::process::ExitStatus::from_raw(status), usage)
}

/// Waits until `path` exists (a run has started writing), at most `deadline`.
pub fn wait_for_file(path: &std::path::Path, deadline: std::time::Duration) {
    let started = std::time::Instant::now();
    while !path.exists() {
        assert!(
            started.elapsed() < deadline,
            "{} did not appear",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Reads lines from `reader` until one contains `needle`; returns it, and everything read.
pub fn read_until(reader: &mut impl std::io::BufRead, needle: &str) -> (String, String) {
    let mut all = String::new();
    loop {
        let mut line = String::new();
        let n = reader.read_line(&mut line).expect("the output can be read");
        assert!(
            n > 0,
            "ended before printing {needle:?}; it printed:\n{all}"
        );
        all.push_str(&line);
        if line.contains(needle) {
            return (line, all);
        }
    }
}

/// Asserts that a command succeeded (its standard error in the message if not); its standard
/// error.
pub fn succeeded(output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "{stderr}");
    stderr
}

/// Asserts that a command was refused (exit code 2) with `needle` in its message, without a
/// panic; its standard error.
pub fn refused(output: &Output, needle: &str) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "not refused: {stderr}");
    assert!(stderr.contains(needle), "{needle:?} not in: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

/// The three files an experiment command writes, `STEM.csv`, `STEM.png` and `STEM.rrd` in a
/// test's folder.
pub struct ExperimentFiles {
    /// The main table.
    pub csv: PathBuf,
    /// The figure.
    pub png: PathBuf,
    /// The recording.
    pub rrd: PathBuf,
}

impl ExperimentFiles {
    /// `STEM.{csv,png,rrd}` in `dir`.
    pub fn new(dir: &tempfile::TempDir, stem: &str) -> Self {
        let at = |ext: &str| path_in(dir, &format!("{stem}.{ext}"));
        Self {
            csv: at("csv"),
            png: at("png"),
            rrd: at("rrd"),
        }
    }

    /// Runs the experiment command `args` writing these files; checks that it succeeded,
    /// that the figure is a PNG and that the recording verifies; its output and the CSV.
    pub fn write(&self, args: &[&str]) -> (Output, String) {
        let files = [
            "--csv",
            self.csv.to_str().unwrap(),
            "--png",
            self.png.to_str().unwrap(),
            "--rrd",
            self.rrd.to_str().unwrap(),
        ];
        let output = run(&[args, &files].concat());
        succeeded(&output);
        assert!(std::fs::read(&self.png).unwrap().starts_with(b"\x89PNG"));
        assert_rerun_verifies(&self.rrd);
        let csv = std::fs::read_to_string(&self.csv).unwrap();
        (output, csv)
    }
}

/// Fig 1a's parameters: ω2 = 0.5, Ω = 1.04, f1 = 0.004 (ω1 = 1, c1 = c2 = 0.005, f2 = 0).
pub fn fig1a_params() -> pitchroll::Params {
    pitchroll::Params {
        omega2: 0.5,
        omega: 1.04,
        f1: 0.004,
        ..pitchroll::Params::default()
    }
}

/// Fig 2b's basin (ω2 = 0.46, f1 = 0.004, Ω = 1.04) over (x(0), φ(0)) ∈ [−0.6, 0.6]², `n × m`
/// cells, runs of `t_end`.
pub fn fig2b_plane(t_end: f64, n: usize, m: usize) -> pitchroll::experiments::basin::BasinSpec {
    let p = pitchroll::Params {
        omega2: 0.46,
        ..fig1a_params()
    };
    let base = pitchroll::RunSpec {
        t_end,
        ..pitchroll::RunSpec::paper(p, pitchroll::State::from(pitchroll::IC_A))
    };
    pitchroll::experiments::basin::BasinSpec::paper_plane(base, (-0.6, 0.6), (-0.6, 0.6), n, m)
}

/// Every item of a recording as `rerun rrd print -vv` shows it (a store's info, a chunk, the
/// blueprint's activation: each starts on a line that starts with a capital letter), with the
/// ids that differ between any two recordings (recording, chunk and row ids) blanked, in
/// sorted order: the order in which the chunks of different entities reach the file is the
/// batcher's, and where the blueprint's items fall among the recording's is the sinks' timing.
pub fn recording_contents(path: &std::path::Path) -> Vec<String> {
    let output = rerun_cli()
        .args(["rrd", "print", "-vv"])
        .arg(path)
        .output()
        .expect("the rerun CLI runs");
    assert!(output.status.success(), "{output:?}");
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(text.lines().count() > 50, "{text}");
    let mut blanked = String::with_capacity(text.len());
    let mut rest = text.as_str();
    while let Some(at) = ["rec_", "chunk_", "row_"]
        .iter()
        .filter_map(|prefix| rest.find(prefix).map(|i| (i, prefix.len())))
        .min()
    {
        let (i, len) = at;
        blanked.push_str(&rest[..i + len]);
        rest = rest[i + len..].trim_start_matches(|c: char| c.is_ascii_alphanumeric());
        blanked.push_str("ID");
    }
    blanked.push_str(rest);
    let mut items: Vec<String> = Vec::new();
    for line in blanked.lines() {
        if items.is_empty() || line.starts_with(|c: char| c.is_ascii_uppercase()) {
            items.push(String::new());
        }
        if let Some(item) = items.last_mut() {
            item.push_str(line);
            item.push('\n');
        }
    }
    let mut items: Vec<String> = items.iter().map(|item| item.trim().to_owned()).collect();
    items.sort();
    items
}
