//! The command line: `pitchroll run`, `pitchroll inspect`, and the experiments.
//!
//! Everything here is about the command line itself — flags, messages, exit codes, progress on
//! the terminal, Ctrl-C; the work is the library's.

mod experiment_commands;
mod failure;
mod progress;
mod run_command;

pub use failure::{Failure, FAILED, INTERRUPTED, REFUSED};

use crate::model::{Params, State};
use crate::simulation::RunSpec;
use clap::{Args, Parser, Subcommand};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Integrate the pitch–roll spring-pendulum ship model, stream it to Rerun, record `.rrd`
/// files, and reproduce the paper's experiments.
#[derive(Debug, Parser)]
#[command(name = "pitchroll", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Integrate one run and stream it to Rerun (a file, a viewer, or a server).
    Run(Box<run_command::RunArgs>),
    /// Read a recording back without a viewer: entities, row counts, time ranges, a1 and a2.
    Inspect(run_command::InspectArgs),
    /// Frequency-response curves: a1, a2 (regime, period, exponent) against a parameter.
    Sweep(Box<experiment_commands::SweepArgs>),
    /// Basins of attraction on a plane of initial conditions.
    Basin(Box<experiment_commands::BasinArgs>),
    /// Regimes and amplitudes over a grid of two parameters, from each initial condition.
    Atlas(Box<experiment_commands::AtlasArgs>),
    /// Safe-basin integrity: how the non-capsizing part of a basin erodes as a parameter
    /// grows (safe fraction, GIM, LIM, IF).
    Integrity(Box<experiment_commands::IntegrityArgs>),
    /// Stroboscopic bifurcation diagrams: x and φ at t = k·2π/Ω against a parameter.
    Bifurcation(Box<experiment_commands::BifurcationArgs>),
    /// The paper's panels: `paper --list`, `paper fig1a fig3 …`, `paper all`.
    Paper(experiment_commands::PaperArgs),
    /// Periodic orbits continued through a parameter, stable and unstable, with their folds,
    /// flips and Neimark–Sacker points.
    Continue(Box<experiment_commands::ContinueArgs>),
    /// The parts of an experiment run in shards (`--shard K/N`) merged into its CSV, PNG and
    /// recording, exactly as one process writes them.
    Merge(experiment_commands::MergeArgs),
}

/// The seven model parameters, by their flag names.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Natural frequency of pitch, ω1.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub omega1: f64,
    /// Natural frequency of roll, ω2 (internal resonance at ω1 = 2·ω2).
    #[arg(long, default_value_t = 0.51, allow_negative_numbers = true)]
    pub omega2: f64,
    /// Linear damping of pitch, c1.
    #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
    pub c1: f64,
    /// Linear damping of roll, c2.
    #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
    pub c2: f64,
    /// Forcing amplitude on pitch, f1.
    #[arg(long, default_value_t = 0.004, allow_negative_numbers = true)]
    pub f1: f64,
    /// Forcing amplitude on roll, f2.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub f2: f64,
    /// Excitation (encounter) frequency, Ω.
    #[arg(long, default_value_t = 1.04, allow_negative_numbers = true)]
    pub omega: f64,
}

impl ModelArgs {
    /// The parameters as the model takes them.
    pub fn params(&self) -> Params {
        Params {
            omega1: self.omega1,
            omega2: self.omega2,
            c1: self.c1,
            c2: self.c2,
            f1: self.f1,
            f2: self.f2,
            omega: self.omega,
        }
    }
}

/// How long, how finely, and over which window a run is integrated and measured.
#[derive(Debug, Clone, Args)]
pub struct IntegrationArgs {
    /// End time of each run (model time units).
    #[arg(long, default_value_t = 3000.0, allow_negative_numbers = true)]
    pub t_end: f64,
    /// RK4 step length.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub dt: f64,
    /// Fraction of the run, at its end, that is the steady-state window.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub steady_fraction: f64,
    /// A roll angle beyond this many degrees is a capsize and stops the run (default 90°;
    /// for `integrity` 40°, the roll angle the IMO's second-generation intact stability
    /// criteria judge parametric roll by).
    #[arg(long, allow_negative_numbers = true)]
    pub capsize_angle: Option<f64>,
}

impl IntegrationArgs {
    /// The run specification for these parameters and initial state (capsize at 90° unless
    /// `--capsize-angle` says otherwise).
    pub fn spec(&self, params: Params, initial: State) -> RunSpec {
        self.spec_capsizing_at(params, initial, 90.0)
    }

    /// [`IntegrationArgs::spec`] with `degrees` as the capsize angle's default.
    pub fn spec_capsizing_at(&self, params: Params, initial: State, degrees: f64) -> RunSpec {
        RunSpec {
            params,
            initial,
            t_end: self.t_end,
            dt: self.dt,
            steady_fraction: self.steady_fraction,
            capsize_angle: self.capsize_angle.unwrap_or(degrees).to_radians(),
        }
    }
}

/// The viewers a run or an experiment streams to, live, besides its file.
#[derive(Debug, Clone, Args)]
pub struct ViewerArgs {
    /// Stream to a running Rerun viewer or server.
    #[arg(long, num_args = 0..=1, default_missing_value = crate::recording::DEFAULT_CONNECT_URL, value_name = "URL")]
    pub connect: Option<String>,
    /// Start a local Rerun viewer (the `rerun` command), bound to 127.0.0.1, and stream to it.
    #[arg(long)]
    pub spawn: bool,
    /// Port of the viewer `--spawn` starts (or finds already running).
    #[arg(long, default_value_t = 9876, value_parser = clap::value_parser!(u16).range(1..))]
    pub spawn_port: u16,
    /// Host a gRPC server on 127.0.0.1 that viewers connect to; its URL is printed. At the end
    /// the server keeps serving until Ctrl-C.
    #[arg(long)]
    pub serve: bool,
    /// Port of the `--serve` server (0: any free port, printed).
    #[arg(long, default_value_t = 9876)]
    pub serve_port: u16,
}

impl ViewerArgs {
    /// Whether any viewer is asked for.
    pub fn any(&self) -> bool {
        self.connect.is_some() || self.spawn || self.serve
    }

    /// The sinks: these viewers, and the file `rrd`.
    pub fn sinks(&self, rrd: Option<std::path::PathBuf>) -> crate::recording::Sinks {
        crate::recording::Sinks {
            rrd,
            connect: self.connect.clone(),
            spawn: self.spawn.then_some(self.spawn_port),
            serve: self.serve.then_some(self.serve_port),
        }
    }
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
    if let Some(url) = &recording.served_url {
        eprintln!("serving on {url} — watch with: rerun --connect {url}");
    }
    Ok(recording)
}

/// With a served stream, once `label`'s work is done: keeps serving until Ctrl-C (unless it
/// was given already).
fn serve_until_stopped(recording: &crate::recording::Recording, label: &str) {
    if let Some(url) = &recording.served_url {
        if !STOP.load(Ordering::SeqCst) {
            eprintln!("{label} finished; still serving on {url} — press Ctrl-C to stop");
            while !STOP.load(Ordering::SeqCst) {
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
        }
    }
}

/// Parses `x,xdot,phi,phidot` into an initial state.
pub fn parse_ic(text: &str) -> Result<[f64; 4], String> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    if values.len() != 4 {
        return Err(format!(
            "expected 4 comma-separated numbers x,xdot,phi,phidot, got {} value(s) in {text:?}",
            values.len()
        ));
    }
    let mut ic = [0.0; 4];
    for (slot, value) in ic.iter_mut().zip(&values) {
        *slot = value
            .parse()
            .map_err(|_| format!("{value:?} is not a number (in {text:?})"))?;
    }
    Ok(ic)
}

/// Set by Ctrl-C (or SIGTERM): the running work stops at its next poll and keeps what it has.
static STOP: AtomicBool = AtomicBool::new(false);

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

/// Runs the command line; the process's exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    install_ctrl_c();
    let result = match cli.command {
        Command::Run(args) => run_command::run(&args),
        Command::Inspect(args) => run_command::inspect(&args),
        Command::Sweep(args) => experiment_commands::sweep(&args),
        Command::Basin(args) => experiment_commands::basin(&args),
        Command::Atlas(args) => experiment_commands::atlas(&args),
        Command::Integrity(args) => experiment_commands::integrity(&args),
        Command::Bifurcation(args) => experiment_commands::bifurcation(&args),
        Command::Paper(args) => experiment_commands::paper(&args),
        Command::Continue(args) => experiment_commands::continue_orbits(&args),
        Command::Merge(args) => experiment_commands::merge(&args),
    };
    match result {
        Ok(code) => code,
        Err(failure) => {
            eprintln!("error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}
