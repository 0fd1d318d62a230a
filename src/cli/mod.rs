//! The command line: `pitchroll run`, `pitchroll inspect`, and the experiments.

mod experiments;

use crate::analysis::DiagnosticsOptions;
use crate::model::{Params, State};
use crate::pipeline::{record_run, recording_name, RunOptions, RunSummary};
use crate::recording::inspect::inspect;
use crate::recording::scene::SceneScale;
use crate::recording::{Recording, Sinks, DEFAULT_CONNECT_URL};
use crate::simulation::{Ending, RunSpec};
use clap::{Args, Parser, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};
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
    Run(Box<RunArgs>),
    /// Read a recording back without a viewer: entities, row counts, time ranges, a1 and a2.
    Inspect(InspectArgs),
    /// Frequency-response curves: a1, a2 (regime, period, exponent) against a parameter.
    Sweep(Box<experiments::SweepArgs>),
    /// Basins of attraction on a plane of initial conditions.
    Basin(Box<experiments::BasinArgs>),
    /// Stroboscopic bifurcation diagrams: x and φ at t = k·2π/Ω against a parameter.
    Bifurcation(Box<experiments::BifurcationArgs>),
    /// The paper's panels: `paper --list`, `paper fig1a fig3 …`, `paper all`.
    Paper(experiments::PaperArgs),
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
    /// A roll angle beyond this many degrees is a capsize and stops the run.
    #[arg(long, default_value_t = 90.0, allow_negative_numbers = true)]
    pub capsize_angle: f64,
}

impl IntegrationArgs {
    /// The run specification for these parameters and initial state.
    pub fn spec(&self, params: Params, initial: State) -> RunSpec {
        RunSpec {
            params,
            initial,
            t_end: self.t_end,
            dt: self.dt,
            steady_fraction: self.steady_fraction,
            capsize_angle: self.capsize_angle.to_radians(),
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

#[derive(Debug, Args)]
struct RunArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// Initial condition x,xdot,phi,phidot (default: the paper's IC A).
    #[arg(long, value_parser = parse_ic, default_value = "0.2,0.04,0.1,0.02", allow_hyphen_values = true)]
    ic: [f64; 4],
    /// Write the recording to this `.rrd` file (default, when no sink is named:
    /// recordings/run.rrd).
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Stream to a running Rerun viewer or server.
    #[arg(long, num_args = 0..=1, default_missing_value = DEFAULT_CONNECT_URL, value_name = "URL")]
    connect: Option<String>,
    /// Start a local Rerun viewer (the `rerun` command) and stream to it.
    #[arg(long)]
    spawn: bool,
    /// Host a gRPC server on 127.0.0.1 that viewers connect to; its URL is printed. After the
    /// run the server keeps serving until Ctrl-C.
    #[arg(long)]
    serve: bool,
    /// Port of the `--serve` server.
    #[arg(long, default_value_t = 9876)]
    serve_port: u16,
    /// Log every Nth step (the initial state is always logged).
    #[arg(long, default_value_t = 1)]
    log_every: u64,
    /// Pace the simulation at this many model time units per wall-clock second, for watching
    /// live (default: as fast as possible).
    #[arg(long, allow_negative_numbers = true)]
    realtime: Option<f64>,
    /// Write the run's summary as JSON to this file (`-` for standard output).
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
    /// Compute the largest Lyapunov exponent (tangent equations, Benettin renormalisation).
    #[arg(long)]
    lyapunov: bool,
    /// Compute all four Lyapunov exponents (QR); implies --lyapunov.
    #[arg(long)]
    lyapunov_spectrum: bool,
    /// Ship pitch in the 3D view, in degrees per unit of the pitch displacement x.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pitch_scale: f64,
    /// Length of the recent trail the phase portraits show, in model time units.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    trail: f64,
}

#[derive(Debug, Args)]
struct InspectArgs {
    /// The `.rrd` file to read.
    file: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Fraction of the recorded time span over which a1 and a2 are recomputed.
    #[arg(long, default_value_t = 0.1)]
    steady_fraction: f64,
}

/// Set by Ctrl-C: the running work stops at its next poll and keeps what it has.
static STOP: AtomicBool = AtomicBool::new(false);

fn install_ctrl_c() {
    // A second Ctrl-C ends the process at once.
    let result = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    if let Err(e) = result {
        eprintln!("warning: Ctrl-C will not stop the run cleanly: {e}");
    }
}

/// A failure reported to the user: the message, and the process's exit code.
#[derive(Debug)]
pub struct Failure {
    message: String,
    code: u8,
}

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Self {
            message: e.to_string(),
            code: 2,
        }
    }
}

/// Runs the command line; the process's exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    install_ctrl_c();
    let result = match cli.command {
        Command::Run(args) => run(&args),
        Command::Inspect(args) => run_inspect(&args),
        Command::Sweep(args) => experiments::sweep(&args),
        Command::Basin(args) => experiments::basin(&args),
        Command::Bifurcation(args) => experiments::bifurcation(&args),
        Command::Paper(args) => experiments::paper(&args),
    };
    match result {
        Ok(code) => code,
        Err(failure) => {
            eprintln!("error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}

/// Writes `text` to `path` through a temporary file, so that a half-written file never
/// stands under the final name.
pub fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    crate::recording::ensure_regular_file(path)?;
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    std::fs::write(&partial, text)?;
    std::fs::rename(&partial, path)
}

/// Checks, before any work, that a file can be written at `path`.
pub fn check_writable(path: &Path, flag: &str) -> Result<(), Failure> {
    crate::recording::ensure_regular_file(path)
        .map_err(|e| format!("cannot write --{flag} {}: {e}", path.display()))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot write --{flag} {}: {e}", path.display()))?;
    }
    let mut probe = path.as_os_str().to_owned();
    probe.push(".partial");
    std::fs::File::create(&probe)
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| Failure::from(format!("cannot write --{flag} {}: {e}", path.display())))
}

fn run(args: &RunArgs) -> Result<ExitCode, Failure> {
    let spec = args
        .integration
        .spec(args.model.params(), State::from(args.ic));
    let opts = RunOptions {
        spec,
        diagnostics: DiagnosticsOptions {
            lyapunov: args.lyapunov || args.lyapunov_spectrum,
            lyapunov_spectrum: args.lyapunov_spectrum,
            spectrum: true,
        },
        log_every: args.log_every,
        realtime: args.realtime,
        scene: SceneScale {
            pitch_deg_per_unit_x: args.pitch_scale,
        },
        trail: args.trail,
    };
    opts.validate()?;
    let named_sink = args.rrd.is_some() || args.connect.is_some() || args.spawn || args.serve;
    let sinks = Sinks {
        rrd: args
            .rrd
            .clone()
            .or_else(|| (!named_sink).then(|| PathBuf::from("recordings/run.rrd"))),
        connect: args.connect.clone(),
        spawn: args.spawn,
        serve: args.serve.then_some(args.serve_port),
    };
    let json_file = args.json.as_ref().filter(|p| p.as_os_str() != "-");
    if let Some(path) = json_file {
        check_writable(path, "json")?;
    }
    let recording = Recording::open(&sinks, &recording_name(&opts.spec))?;
    if let Some(url) = &recording.served_url {
        eprintln!("serving on {url} — watch with: rerun --connect {url}");
    }
    let summary = record_run(&opts, &recording, &STOP)?;
    if let Some(url) = &recording.served_url {
        if !STOP.load(Ordering::SeqCst) {
            eprintln!("run finished; still serving on {url} — press Ctrl-C to stop");
            while !STOP.load(Ordering::SeqCst) {
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
        }
    }
    recording.finish()?;
    report(&summary, args.json.as_deref())?;
    Ok(match summary.ending {
        Ending::Interrupted { .. } => ExitCode::from(130),
        _ => ExitCode::SUCCESS,
    })
}

fn report(summary: &RunSummary, json: Option<&Path>) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(summary)?;
    match json {
        Some(path) if path.as_os_str() == "-" => {
            let mut out = std::io::stdout().lock();
            writeln!(out, "{text}")?;
            return Ok(());
        }
        Some(path) => write_atomically(path, &format!("{text}\n"))
            .map_err(|e| format!("cannot write --json {}: {e}", path.display()))?,
        None => {}
    }
    let mut out = std::io::stdout().lock();
    let p = &summary.params;
    writeln!(
        out,
        "ω1={} ω2={} c1={} c2={} f1={} f2={} Ω={}  ic=({}, {}, {}, {})",
        p.omega1,
        p.omega2,
        p.c1,
        p.c2,
        p.f1,
        p.f2,
        p.omega,
        summary.ic[0],
        summary.ic[1],
        summary.ic[2],
        summary.ic[3]
    )?;
    writeln!(out, "a1 = {:.6}   a2 = {:.6} rad", summary.a1, summary.a2)?;
    let period = summary
        .period
        .map_or(String::new(), |k| format!(" (period {k})"));
    writeln!(
        out,
        "regime: {}{period}, roll excited: {}",
        summary.regime, summary.roll_excited
    )?;
    if let Some(l) = summary.lyapunov {
        writeln!(out, "largest Lyapunov exponent: {l:.6}")?;
    }
    if let Some(f) = &summary.frequencies {
        writeln!(out, "dominant frequencies: x {:.5}, φ {:.5}", f.x, f.phi)?;
    }
    let ending = summary.ending;
    writeln!(
        out,
        "{ending}: {} steps, {} samples logged",
        summary.steps, summary.samples_logged
    )?;
    if let Some(path) = &summary.recording {
        writeln!(out, "recording: {}", path.display())?;
    }
    Ok(())
}

fn run_inspect(args: &InspectArgs) -> Result<ExitCode, Failure> {
    if !(args.steady_fraction > 0.0 && args.steady_fraction <= 1.0) {
        return Err(format!(
            "invalid --steady-fraction = {}: must lie in (0, 1]",
            args.steady_fraction
        )
        .into());
    }
    let report = inspect(&args.file, args.steady_fraction)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(out, "{}", report.file.display())?;
    writeln!(
        out,
        "{:<30} {:>9} {:>7}  t range",
        "entity", "rows", "static"
    )?;
    for e in &report.entities {
        let range = e
            .t_range
            .map_or("–".to_owned(), |[a, b]| format!("{a:.3} … {b:.3}"));
        writeln!(
            out,
            "{:<30} {:>9} {:>7}  {range}",
            e.path, e.rows, e.static_rows
        )?;
    }
    writeln!(
        out,
        "{} samples over t = {:.3} … {:.3}; over the last {} of it: a1 = {:.6}, a2 = {:.6}",
        report.samples,
        report.t_range[0],
        report.t_range[1],
        report.steady_fraction,
        report.a1,
        report.a2
    )?;
    Ok(ExitCode::SUCCESS)
}
