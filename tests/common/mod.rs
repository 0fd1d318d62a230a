//! Helpers shared by the integration tests.
//!
//! Nothing a test waits for can hang it: every wait on a child process, on what it prints or
//! on a file has a deadline, past which the child is killed and the test fails saying what it
//! saw. Children a test signals get SIGINT and SIGTERM at their default dispositions, whatever
//! the test process inherited.
#![allow(dead_code)] // each test binary uses a different subset

use std::io::{BufRead, Read};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

/// The checkout under test: its README, docs and committed tables. Read when the test runs
/// (cargo and nextest give the test `CARGO_MANIFEST_DIR`), not when it was compiled: cargo
/// reuses a test binary built from the same sources in another clone sharing the target
/// directory, and `env!` would have it read that clone's files (gone with it, or others).
pub fn repository() -> PathBuf {
    std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")))
}

/// The longest a command a test runs to its end may take. The longest of them, the whole runs
/// the kill tests compare with (a basin of 60 × 60 runs of T = 3000), take under a minute on a
/// quiet 2-core machine; this leaves ten times that for a loaded one.
pub const COMMAND_DEADLINE: Duration = Duration::from_secs(600);

/// The longest a test waits for a line, a file or a server that a running child is to produce
/// (the first progress line of a large basin, a server coming up): seconds on a quiet machine.
pub const EVENT_DEADLINE: Duration = Duration::from_secs(120);

/// `command` with SIGINT and SIGTERM at their default dispositions in the child. A shell
/// starting the tests in the background (`… &`) ignores SIGINT, an ignored signal stays
/// ignored across `exec`, and a test that sends one to the child would never be answered.
pub fn with_default_signals(command: &mut Command) -> &mut Command {
    // SAFETY: `signal` is async-signal-safe, as a `pre_exec` hook must be.
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            libc::signal(libc::SIGTERM, libc::SIG_DFL);
            Ok(())
        });
    }
    command
}

/// The pitchroll binary under test, SIGINT and SIGTERM at their defaults (see
/// [`with_default_signals`]), working in the calling test's own folder ([`scratch_dir`]): the
/// outputs it writes by default (`recordings/run.rrd`, …) never land in the checkout, where
/// tests running side by side would write the same files at once.
pub fn pitchroll() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_pitchroll"));
    with_default_signals(&mut command);
    command.current_dir(scratch_dir());
    command
}

thread_local! {
    static SCRATCH: tempfile::TempDir = temp_dir();
}

/// The calling test's own temporary folder, removed when the test's thread ends (libtest and
/// nextest run each test on a thread of its own).
pub fn scratch_dir() -> PathBuf {
    SCRATCH.with(|dir| dir.path().to_owned())
}

/// Runs `command` to its end (at most [`COMMAND_DEADLINE`]), its standard input empty, and
/// returns its output; fails, with what it printed, if it had to be killed.
pub fn output_of(command: &mut Command) -> Output {
    let program = command.get_program().to_string_lossy().into_owned();
    let child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{program} does not start: {e}"));
    let ended = wait_at_most(child, COMMAND_DEADLINE);
    assert!(
        !ended.killed,
        "{program} {:?} ran past {COMMAND_DEADLINE:?} and was killed; it printed:\n{}{}",
        command.get_args().collect::<Vec<_>>(),
        String::from_utf8_lossy(&ended.output.stdout),
        ended.stderr()
    );
    ended.output
}

/// Runs pitchroll with `args` to its end (at most [`COMMAND_DEADLINE`]), returning its output.
pub fn run(args: &[&str]) -> Output {
    output_of(pitchroll().args(args))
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
    let output = output_of(rerun_cli().args(["rrd", "verify"]).arg(path));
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
    send("-INT", pid as libc::pid_t);
}

/// Sends SIGINT (Ctrl-C) to a process and waits (at most [`EVENT_DEADLINE`]) until it has
/// taken it: the signal no longer pending (Linux's `/proc/PID/status`). Two signals sent in a
/// row may merge into one while the first is pending; after this, the next is a second Ctrl-C.
pub fn interrupt_taken(pid: u32) {
    interrupt(pid);
    let status = format!("/proc/{pid}/status");
    let sigint = 1u64 << (libc::SIGINT - 1);
    let pending = || {
        let text = std::fs::read_to_string(&status).unwrap_or_default();
        text.lines()
            .filter_map(|l| {
                l.strip_prefix("SigPnd:")
                    .or_else(|| l.strip_prefix("ShdPnd:"))
            })
            .any(|mask| u64::from_str_radix(mask.trim(), 16).is_ok_and(|m| m & sigint != 0))
    };
    wait_for(
        EVENT_DEADLINE,
        &format!("process {pid} to take SIGINT"),
        || !pending(),
    );
}

/// Sends `sig` to the process group led by `pid`: the `rerun` command from PyPI is a wrapper
/// that starts the real binary as a child, and both must get the signal.
pub fn signal_group(sig: &str, pid: u32) {
    send(sig, -(pid as libc::pid_t));
}

/// Stops a process started in its own group (a `rerun` server or viewer): SIGINT to the group,
/// then, if it has not exited within 20 s, SIGKILL, so that a test never waits on it forever.
pub fn stop_group(child: Child) {
    end_group(child, "-INT", Duration::from_secs(20));
}

/// Sends `sig` to the group led by `child` and waits at most `grace` for `child` to exit; then
/// SIGKILL to the group, and `child` is reaped.
pub fn end_group(mut child: Child, sig: &str, grace: Duration) {
    let group = -(child.id() as libc::pid_t);
    // The group may be gone already (its leader exited): nothing to signal then.
    // SAFETY: kill only sends a signal.
    unsafe { libc::kill(group, signal_number(sig)) };
    if exited_within(&mut child, grace).is_none() {
        // SAFETY: as above.
        unsafe { libc::kill(group, libc::SIGKILL) };
        kill_and_reap(child);
    }
}

/// Polls `child` until it exits, at most `deadline`: its exit status, or `None` if it still
/// runs.
pub fn exited_within(child: &mut Child, deadline: Duration) -> Option<ExitStatus> {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("the child can be waited for") {
            return Some(status);
        }
        if started.elapsed() > deadline {
            return None;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Kills `child` with SIGKILL (if it still runs) and reaps it. A killed process exits at once
/// (it cannot catch SIGKILL); one that does not within a minute fails the test rather than
/// hang it.
pub fn kill_and_reap(mut child: Child) -> ExitStatus {
    child.kill().ok();
    exited_within(&mut child, Duration::from_secs(60))
        .unwrap_or_else(|| panic!("process {} survived SIGKILL for a minute", child.id()))
}

/// Sends `sig` (`-INT`, `-TERM`, …) to the process `pid`.
pub fn signal(sig: &str, pid: u32) {
    send(sig, pid as libc::pid_t);
}

/// The number of the signal `kill` names `sig` (`-INT`, `-TERM`, `-KILL`, `-STOP`, `-CONT`).
fn signal_number(sig: &str) -> libc::c_int {
    match sig {
        "-INT" => libc::SIGINT,
        "-TERM" => libc::SIGTERM,
        "-KILL" => libc::SIGKILL,
        "-STOP" => libc::SIGSTOP,
        "-CONT" => libc::SIGCONT,
        _ => panic!("no signal {sig} here"),
    }
}

/// Sends `sig` to `target`: a process id, or minus a process group's.
fn send(sig: &str, target: libc::pid_t) {
    // SAFETY: kill only sends a signal.
    let sent = unsafe { libc::kill(target, signal_number(sig)) };
    assert_eq!(
        sent,
        0,
        "kill {sig} {target}: {}",
        std::io::Error::last_os_error()
    );
}

/// The official `rerun` command in a process group of its own, so that [`signal_group`]
/// reaches the real binary behind PyPI's wrapper, SIGINT and SIGTERM at their defaults (see
/// [`with_default_signals`]: its stop by SIGINT must arrive).
pub fn rerun_cli_group() -> Command {
    let mut command = rerun_cli();
    command.process_group(0);
    with_default_signals(&mut command);
    command
}

/// Starts the official `rerun --serve-grpc` server on 127.0.0.1:`port`, saving what it receives
/// to `save` if given, and waits until it accepts connections. It runs in a process group of
/// its own: stop it with [`stop_group`].
pub fn start_rerun_server(port: u16, save: Option<&std::path::Path>) -> Child {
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
    let mut server = command
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the `rerun` CLI (pip install rerun-sdk==0.36.3) starts");
    let deadline = Instant::now() + EVENT_DEADLINE;
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        if let Ok(Some(status)) = server.try_wait() {
            panic!("the rerun server on port {port} ended before it listened: {status}");
        }
        if Instant::now() > deadline {
            stop_group(server);
            panic!("the rerun server did not listen on port {port} within {EVENT_DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    server
}

/// How a child process ended: its output, how long it ran, what it used of the machine, and
/// whether it had to be killed after the deadline.
pub struct Ended {
    /// Its exit status and what it printed (what it printed on a pipe left to the caller: none).
    pub output: Output,
    /// Wall time from the start of the wait to the end.
    pub elapsed: Duration,
    /// The CPU time it used, user and system, as the kernel counts it (`wait4`'s `rusage`).
    pub cpu: Duration,
    /// Its peak resident memory in bytes (the kernel's `ru_maxrss`).
    pub peak_memory: u64,
    /// `true` if it ran past the deadline and was killed.
    pub killed: bool,
}

impl Ended {
    /// Standard error as text.
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }
}

/// What a child writes on one of its pipes, read on a thread of its own as it comes: the child
/// never blocks on a full pipe, and the test never on a read.
struct Collector {
    bytes: Arc<Mutex<Vec<u8>>>,
    ended: mpsc::Receiver<()>,
}

impl Collector {
    fn of(pipe: Option<impl Read + Send + 'static>) -> Self {
        let bytes = Arc::new(Mutex::new(Vec::new()));
        let (tx, ended) = mpsc::channel();
        if let Some(mut pipe) = pipe {
            let into = Arc::clone(&bytes);
            std::thread::spawn(move || {
                let mut buffer = [0; 65536];
                while let Ok(n @ 1..) = pipe.read(&mut buffer) {
                    into.lock().unwrap().extend_from_slice(&buffer[..n]);
                }
                tx.send(()).ok();
            });
        }
        Self { bytes, ended }
    }

    /// What was read, once the pipe has ended or (a process the child started still holds it)
    /// after at most `grace`.
    fn take(self, grace: Duration) -> Vec<u8> {
        self.ended.recv_timeout(grace).ok();
        std::mem::take(&mut *self.bytes.lock().unwrap())
    }
}

/// Reaps `child` with `wait4` (which also gives what it used of the machine), waiting at most
/// `deadline`; a child still running then is killed with SIGKILL and reaped. Its exit status,
/// its usage, and whether it was killed. The child is reaped here: the caller must not wait
/// for it again.
fn reap(child: &Child, deadline: Duration) -> (ExitStatus, libc::rusage, bool) {
    let pid = child.id() as libc::pid_t;
    let started = Instant::now();
    let mut killed = false;
    loop {
        let mut status = 0;
        // SAFETY: rusage is plain data; wait4 fills it for the child started by the caller.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        let reaped = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if reaped == pid {
            return (ExitStatus::from_raw(status), usage, killed);
        }
        assert_eq!(
            reaped,
            0,
            "wait4 on {pid}: {}",
            std::io::Error::last_os_error()
        );
        if !killed && started.elapsed() > deadline {
            // SAFETY: the child is not reaped yet, so its pid is still its own.
            unsafe { libc::kill(pid, libc::SIGKILL) };
            killed = true;
        }
        assert!(
            started.elapsed() < deadline + Duration::from_secs(60),
            "process {pid} survived SIGKILL for a minute"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn cpu_time(usage: &libc::rusage) -> Duration {
    let time = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    time(usage.ru_utime) + time(usage.ru_stime)
}

/// Waits for `child` at most `deadline`, killing it if it runs longer; what it printed on the
/// pipes it was given is read as it comes.
pub fn wait_at_most(mut child: Child, deadline: Duration) -> Ended {
    let started = Instant::now();
    let stdout = Collector::of(child.stdout.take());
    let stderr = Collector::of(child.stderr.take());
    let (status, usage, killed) = reap(&child, deadline);
    let grace = Duration::from_secs(5);
    let output = Output {
        status,
        stdout: stdout.take(grace),
        stderr: stderr.take(grace),
    };
    Ended {
        output,
        elapsed: started.elapsed(),
        cpu: cpu_time(&usage),
        peak_memory: usage.ru_maxrss as u64 * 1024,
        killed,
    }
}

/// Runs pitchroll with `args`, killing it after `deadline`.
pub fn run_at_most(args: &[&str], deadline: Duration) -> Ended {
    let child = pitchroll()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("pitchroll starts");
    wait_at_most(child, deadline)
}

/// Runs `command` to its end (at most [`COMMAND_DEADLINE`]), what it prints discarded; how it
/// ended, with its peak resident memory and CPU time.
pub fn measure(command: &mut Command) -> Ended {
    let child = command
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the command starts");
    let ended = wait_at_most(child, COMMAND_DEADLINE);
    assert!(!ended.killed, "ran past {COMMAND_DEADLINE:?}");
    ended
}

/// Busy processes, two for each core, loading the machine as a parallel build does; stopped
/// when dropped.
pub struct MachineLoad(Vec<Child>);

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
        for child in self.0.drain(..) {
            kill_and_reap(child);
        }
    }
}

/// Waits until `path` exists (a run has started writing), at most `deadline`.
pub fn wait_for_file(path: &std::path::Path, deadline: Duration) {
    wait_for(deadline, &format!("{} to appear", path.display()), || {
        path.exists()
    });
}

/// Waits until the recording at `path` (a server saving what it receives) holds samples of a
/// run, at most `deadline`.
pub fn wait_for_samples(path: &std::path::Path, deadline: Duration) {
    wait_for(deadline, &format!("samples in {}", path.display()), || {
        pitchroll::recording::read_series(path).is_ok_and(|s| !s.steps.is_empty())
    });
}

/// Polls `ready` every 10 ms until it holds; fails, naming `what` was awaited, if it does not
/// within `deadline`.
pub fn wait_for(deadline: Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let started = Instant::now();
    while !ready() {
        assert!(
            started.elapsed() < deadline,
            "waited {deadline:?} for {what}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The lines a child prints on a pipe, read on a thread of its own as they come, each with the
/// instant it was read: waiting for one has a deadline.
pub struct Lines {
    lines: mpsc::Receiver<(String, Instant)>,
    seen: String,
    ended: bool,
}

impl Lines {
    /// Reads `pipe` (a child's standard error, say) line by line.
    pub fn of(pipe: impl Read + Send + 'static) -> Self {
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            let mut pipe = std::io::BufReader::new(pipe);
            let mut line = Vec::new();
            while let Ok(1..) = pipe.read_until(b'\n', &mut line) {
                let text = String::from_utf8_lossy(&line).into_owned();
                // Read on when no one listens any more: the child never blocks on its pipe.
                tx.send((text, Instant::now())).ok();
                line.clear();
            }
        });
        Self {
            lines,
            seen: String::new(),
            ended: false,
        }
    }

    /// Everything read so far.
    pub fn seen(&self) -> &str {
        &self.seen
    }

    /// Waits at most `deadline` for a line that contains `needle`; that line and when it was
    /// read. Fails, with everything read, if the pipe ends or the deadline passes first.
    pub fn until_at(&mut self, needle: &str, deadline: Duration) -> (String, Instant) {
        let until = Instant::now() + deadline;
        loop {
            let left = until.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok((line, at)) => {
                    self.seen.push_str(&line);
                    if line.contains(needle) {
                        return (line, at);
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => panic!(
                    "no line with {needle:?} within {deadline:?}; it printed:\n{}",
                    self.seen
                ),
                Err(mpsc::RecvTimeoutError::Disconnected) => panic!(
                    "it ended before printing {needle:?}; it printed:\n{}",
                    self.seen
                ),
            }
        }
    }

    /// Waits at most `deadline` for a line that contains `needle`; that line. Fails, with
    /// everything read, if the pipe ends or the deadline passes first.
    pub fn until(&mut self, needle: &str, deadline: Duration) -> String {
        self.until_at(needle, deadline).0
    }

    /// Everything read, once the pipe has ended (at most `deadline` from now; fails, with what
    /// was read, past it).
    pub fn rest(&mut self, deadline: Duration) -> &str {
        let until = Instant::now() + deadline;
        while !self.ended {
            let left = until.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok((line, _)) => self.seen.push_str(&line),
                Err(mpsc::RecvTimeoutError::Disconnected) => self.ended = true,
                Err(mpsc::RecvTimeoutError::Timeout) => panic!(
                    "the output did not end within {deadline:?}; it printed:\n{}",
                    self.seen
                ),
            }
        }
        &self.seen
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
    let output = output_of(rerun_cli().args(["rrd", "print", "-vv"]).arg(path));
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
