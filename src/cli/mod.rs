//! The command line: `pitchroll run`, `pitchroll inspect`, the experiments, `merge`, `view`.
//!
//! Everything here is about the command line itself — flags, messages, exit codes, progress on
//! the terminal, Ctrl-C; the work is the library's. Each experiment's flags live with the
//! experiment, in its folder's `command.rs`; this module registers them ([`Command`]), and
//! every experiment command goes through one path ([`execute`]).
//!
//! - [`options`]: the options the commands share, and the one flattened set every experiment
//!   command takes (outputs, shard, viewers, how runs end);
//! - [`files`]: default output paths, refusals of unusable outputs, the memory policy;
//! - [`execute`]: running an experiment whole, live or as a shard;
//! - `merge`, `run_command` (`run` and `inspect`), `salvage`, `view`, `failure` (messages and exit codes),
//!   `progress` (the terminal's progress bar).

pub(crate) mod execute;
mod failure;
pub(crate) mod files;
mod merge;
pub(crate) mod options;
pub(crate) mod progress;
mod run_command;
mod salvage;
pub(crate) mod verify;
mod view;

pub(crate) use failure::Failure;
use failure::INTERRUPTED;

use crate::experiments;
use clap::{Parser, Subcommand};
use execute::Execute;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Integrate the pitch–roll spring-pendulum ship model, stream it to Rerun, record `.rrd`
/// files, and reproduce the paper's experiments.
#[derive(Debug, Parser)]
#[command(name = "pitchroll", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The commands, each a type whose doc comment is its help and which says what it does
/// ([`Execute`]): one line a command.
macro_rules! commands {
    ($($name:ident($command:ty),)*) => {
        /// The commands of the command line.
        #[derive(Debug, Subcommand)]
        enum Command {
            $($name(Box<$command>),)*
        }

        impl Command {
            fn execute(&self) -> Result<ExitCode, Failure> {
                match self {
                    $(Command::$name(command) => command.execute(),)*
                }
            }
        }
    };
}

commands! {
    Run(run_command::RunCommand),
    Inspect(run_command::InspectCommand),
    Salvage(salvage::SalvageCommand),
    Sweep(experiments::sweep::command::SweepCommand),
    Basin(experiments::basin::command::BasinCommand),
    Atlas(experiments::atlas::command::AtlasCommand),
    Integrity(experiments::integrity::command::IntegrityCommand),
    Bifurcation(experiments::bifurcation::command::BifurcationCommand),
    Paper(experiments::paper::command::PaperCommand),
    Continue(experiments::orbits::command::ContinueCommand),
    Theory(experiments::theory::command::TheoryCommand),
    Transient(experiments::transient::command::TransientCommand),
    Seaway(experiments::seaway::command::SeawayCommand),
    Verify(verify::VerifyCommand),
    Merge(merge::MergeCommand),
    View(view::ViewCommand),
}

/// Opens the recording's sinks (`name` is the recording's name) and says what opening them
/// found: notices, and the URL of a served stream.
fn open_recording(
    sinks: &crate::recording::Sinks,
    name: &str,
) -> Result<crate::recording::Recording, Failure> {
    let recording = crate::recording::Recording::open(sinks, name)?;
    for notice in &recording.notices {
        eprintln!("note: {notice}");
    }
    match (&recording.web, &recording.served_url) {
        (Some(web), _) => announce_web(web),
        (None, Some(url)) => eprintln!("serving on {url} — watch with: rerun --connect {url}"),
        (None, None) => {}
    }
    Ok(recording)
}

/// Prints the web viewer's URL and the `ssh -L` line that reaches it from another machine.
fn announce_web(web: &crate::recording::WebViewer) {
    if !web.local {
        eprintln!(
            "web viewer on {} — open it in a browser, here or on any machine that reaches this one",
            web.url
        );
        return;
    }
    let host = sysinfo::System::host_name().unwrap_or_else(|| "this-machine".to_owned());
    let jump = slurm_login_node(&host);
    eprintln!(
        "web viewer on {url} — open it in a browser; from another machine: {ssh}, then open \
         the same URL",
        url = web.url,
        ssh = ssh_tunnel(&host, jump.as_deref(), &[web.port, web.stream_port])
    );
}

/// Inside a Slurm job running on another machine than the one it was submitted from (a
/// compute node, usually out of a laptop's reach): that machine, the cluster's login node.
fn slurm_login_node(host: &str) -> Option<String> {
    std::env::var_os("SLURM_JOB_ID")?;
    let submitted_from = std::env::var("SLURM_SUBMIT_HOST").ok()?;
    let short = |name: &str| name.split('.').next().unwrap_or(name).to_owned();
    (short(&submitted_from) != short(host)).then_some(submitted_from)
}

/// The `ssh` command that forwards `ports` of `host`'s loopback to the same ports here,
/// through the login node `jump` when `host` is reached through one.
fn ssh_tunnel(host: &str, jump: Option<&str>, ports: &[u16]) -> String {
    let mut line = String::from("ssh -N");
    if let Some(jump) = jump {
        line += &format!(" -J {jump}");
    }
    for port in ports {
        line += &format!(" -L {port}:127.0.0.1:{port}");
    }
    line + " " + host
}

/// With a served stream, once `label`'s work is done: keeps serving until Ctrl-C (unless it
/// was given already).
fn serve_until_stopped(recording: &crate::recording::Recording, label: &str) {
    if let Some(url) = &recording.served_url {
        if !STOP.load(Ordering::SeqCst) {
            // What the batcher still holds reaches the server first: the history is whole.
            recording
                .stream
                .flush_with_timeout(crate::recording::FLUSH_TIMEOUT)
                .ok();
            let history = recording
                .served
                .as_ref()
                .map_or(String::new(), |h| format!("{}; ", h.describe()));
            eprintln!("{label} finished; {history}still serving on {url} — press Ctrl-C to stop");
            while !STOP.load(Ordering::SeqCst) {
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
        }
    }
}

/// Set by Ctrl-C (or SIGTERM): the running work stops at its next poll and keeps what it has.
pub(crate) static STOP: AtomicBool = AtomicBool::new(false);

/// The first Ctrl-C (or SIGTERM) asks the work to stop and keep what it has; a second one
/// abandons the outputs still being written, removes their temporary files and exits.
fn install_ctrl_c() {
    let result = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            crate::output::remove_temporaries();
            eprintln!("interrupted again: outputs not yet complete were abandoned");
            std::process::exit(i32::from(INTERRUPTED));
        }
    });
    if let Err(e) = result {
        eprintln!("warning: Ctrl-C will not stop the run cleanly: {e}");
    }
}

/// The `pitchroll` command line: parses the process's arguments, runs the command, and
/// returns its exit code (all that `src/main.rs` does).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    install_ctrl_c();
    match cli.command.execute() {
        Ok(code) => code,
        Err(failure) => {
            eprintln!("error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ssh_tunnel;

    #[test]
    fn the_ssh_line_forwards_every_port_through_the_login_node_if_any() {
        assert_eq!(
            ssh_tunnel("node17", None, &[9090, 9876]),
            "ssh -N -L 9090:127.0.0.1:9090 -L 9876:127.0.0.1:9876 node17"
        );
        assert_eq!(
            ssh_tunnel("node17", Some("login.hpc.example.org"), &[9090, 9876]),
            "ssh -N -J login.hpc.example.org -L 9090:127.0.0.1:9090 -L 9876:127.0.0.1:9876 node17"
        );
    }
}
