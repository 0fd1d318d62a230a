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
    signal("-INT", &pid.to_string());
}

/// Sends `sig` to the process group led by `pid`: the `rerun` command from PyPI is a wrapper
/// that starts the real binary as a child, and both must get the signal.
pub fn signal_group(sig: &str, pid: u32) {
    signal(sig, &format!("-{pid}"));
}

fn signal(sig: &str, target: &str) {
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
    command
}

/// Starts the official `rerun --serve-grpc` server on 127.0.0.1:`port`, saving what it receives
/// to `save` if given, and waits until it accepts connections. It runs in a process group of
/// its own: stop it with [`signal_group`].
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
