//! `pitchroll run` (one run streamed to Rerun) and `pitchroll inspect` (a recording read
//! back).

use super::execute::Execute;
use super::failure::{Failure, INTERRUPTED};
use super::options::{parse_ic, IntegrationArgs, MethodArgs, ModelArgs, SeaArgs, ViewerArgs};
use super::STOP;
use crate::analysis::DiagnosticsOptions;
use crate::model::forcing::Harmonic;
use crate::model::ship::ShipSpec;
use crate::model::{Ramp, State};
use crate::output;
use crate::recording::inspect as inspect_file;
use crate::recording::scene::SceneScale;
use crate::recording::{BlockObserver, RunCsv, RunSummary, Sinks, StreamSpec, SECTIONS_TABLE};
use crate::sea::save_components;
use crate::simulation::Ending;
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Integrate one run and stream it to Rerun (a file, a viewer, or a server).
#[derive(Debug, Args)]
pub(crate) struct RunCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    method: MethodArgs,
    /// Initial condition x,xdot,phi,phidot (default: the paper's IC A).
    #[arg(long, value_parser = parse_ic, default_value = "0.2,0.04,0.1,0.02", allow_hyphen_values = true)]
    ic: [f64; 4],
    /// Drift one parameter linearly over the run: PARAM (omega1, omega2, c1, c2, f1, f2 or
    /// omega) from FROM at t = 0 to TO at --t-end, e.g. f1:0:0.03. It overrides that
    /// parameter's own flag (--f1, …). A drifting omega drifts the forcing's phase θ = ∫Ω dt:
    /// the forcing is cos θ and the sections are at θ = 2πk.
    #[arg(long, value_name = "PARAM:FROM:TO", allow_hyphen_values = true)]
    ramp: Option<Ramp>,
    /// Write the recording to this `.rrd` file (default, when no sink and no --csv is named:
    /// recordings/run.rrd).
    #[arg(long)]
    rrd: Option<PathBuf>,
    #[command(flatten)]
    viewer: ViewerArgs,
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
    /// Write every logged sample to this CSV (t,x,xdot,phi,phidot), as the run goes, and its
    /// stroboscopic sections beside it (`<stem>.sections.csv`: k,t,x,xdot,phi,phidot).
    #[arg(long, value_name = "PATH")]
    csv: Option<PathBuf>,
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

/// Read a recording back without a viewer: entities, row counts, time ranges, a1 and a2.
#[derive(Debug, Args)]
pub(crate) struct InspectCommand {
    /// The `.rrd` file to read.
    file: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Fraction of the recorded time span over which a1 and a2 are recomputed.
    #[arg(long, default_value_t = 0.1)]
    steady_fraction: f64,
}

impl Execute for RunCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        run(self)
    }
}

impl Execute for InspectCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        inspect(self)
    }
}

/// Runs `pitchroll run`.
fn run(args: &RunCommand) -> Result<ExitCode, Failure> {
    let model = args.model.chosen()?;
    let sea = args
        .sea
        .chosen(model.params.omega, args.integration.t_end)?;
    let spec = StreamSpec {
        run: args.method.apply(args.integration.spec_capsizing_at(
            model.params,
            State::from(args.ic),
            model.capsize_degrees,
        ))?,
        ramp: args.ramp,
        ship: model.ship.map(ShipSpec::interned),
        sea: sea.as_ref().map(|chosen| chosen.sea.clone()),
        diagnostics: DiagnosticsOptions {
            lyapunov: args.lyapunov || args.lyapunov_spectrum,
            lyapunov_spectrum: args.lyapunov_spectrum,
            spectrum: true,
            ..DiagnosticsOptions::default()
        },
        log_every: args.log_every,
        realtime: args.realtime,
        scene: SceneScale {
            pitch_deg_per_unit_x: args.pitch_scale,
        },
        trail: args.trail,
    };
    let streamed = spec.validate()?;
    // A run names what it writes, or gets recordings/run.rrd.
    let named = args.rrd.is_some() || args.viewer.any() || args.csv.is_some();
    let sinks = args.viewer.sinks(
        args.rrd
            .clone()
            .or_else(|| (!named).then(|| PathBuf::from("recordings/run.rrd"))),
    );
    check_outputs(args, &sinks)?;
    if let (Some(path), Some(chosen)) = (&args.sea.save_components, &sea) {
        save_components(
            path,
            [(args.sea.realisation.unwrap_or(0), chosen.sea.components())],
        )
        .map_err(|e| {
            Failure::refused(format!(
                "invalid --save-components: {}",
                super::failure::chain(&e)
            ))
        })?;
    }
    let recording = (!sinks.is_empty())
        .then(|| super::open_recording(&sinks, &streamed.recording_name()))
        .transpose()?;
    // Created after the recording's checks, so that a refusal there leaves no table behind.
    let mut csv = args
        .csv
        .as_deref()
        .map(RunCsv::create)
        .transpose()
        .map_err(|e| Failure::refused(format!("invalid --csv: {}", super::failure::chain(&e))))?;
    let observer: &mut dyn BlockObserver = match &mut csv {
        Some(csv) => csv,
        None => &mut (),
    };
    let mut summary = streamed
        .record(recording.as_ref(), observer, Some(&STOP), &|warning| {
            eprintln!("warning: {warning}")
        })
        .map_err(Failure::from)?;
    let mut failure = None;
    if let Some(recording) = recording {
        super::serve_until_stopped(&recording, "run");
        let finished = recording.finish();
        for warning in &finished.warnings {
            eprintln!("warning: {warning}");
        }
        summary.viewers = finished.viewers;
        failure = finished.file.err().map(|e| {
            summary.recording = None;
            summary.recording_error = Some(super::failure::chain(&e));
            Failure::failed(&e)
        });
    }
    if let Some(csv) = csv {
        match csv.finish() {
            Ok(paths) => summary.tables = paths,
            Err(e) => {
                summary.tables_error = Some(super::failure::chain(&e));
                failure = failure.or(Some(Failure::failed(&e)));
            }
        }
    }
    let sea_state = sea.as_ref().and_then(|chosen| chosen.describe_state());
    report(&summary, sea_state.as_deref(), args.json.as_deref())?;
    if let Some(failure) = failure {
        return Err(failure);
    }
    Ok(match summary.ending {
        Ending::Interrupted { .. } => ExitCode::from(INTERRUPTED),
        _ => ExitCode::SUCCESS,
    })
}

/// Refuses, before any work, outputs that name one file twice or cannot be written.
fn check_outputs(args: &RunCommand, sinks: &Sinks) -> Result<(), Failure> {
    let json_file = args.json.as_ref().filter(|p| p.as_os_str() != "-");
    let csv_files = args
        .csv
        .as_ref()
        .map(|csv| [csv.clone(), output::companion_path(csv, SECTIONS_TABLE)]);
    let mut named: Vec<(&str, &Path)> = Vec::new();
    named.extend(sinks.rrd.as_deref().map(|p| ("--rrd", p)));
    named.extend(json_file.map(|p| ("--json", p.as_path())));
    named.extend(csv_files.iter().flatten().map(|p| ("--csv", p.as_path())));
    named.extend(
        args.sea
            .save_components
            .as_deref()
            .map(|p| ("--save-components", p)),
    );
    for (i, (flag, path)) in named.iter().enumerate() {
        if let Some((other, _)) = named[..i].iter().find(|(_, p)| p == path) {
            return Err(Failure::refused(format!(
                "{other} and {flag} name the same file {}",
                path.display()
            )));
        }
    }
    for (flag, path) in named.iter().filter(|(flag, _)| *flag != "--rrd") {
        output::check_writable(path).map_err(|e| {
            Failure::refused(format!("invalid {flag}: {}", super::failure::chain(&e)))
        })?;
    }
    Ok(())
}
/// Prints the summary (and the sea state the run's sea was drawn from), or writes it as JSON.
fn report(
    summary: &RunSummary,
    sea_state: Option<&str>,
    json: Option<&Path>,
) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(summary).map_err(|e| Failure::failed(&e))?;
    let mut out = std::io::stdout().lock();
    match json {
        Some(path) if path.as_os_str() == "-" => {
            writeln!(out, "{text}").map_err(|e| Failure::failed(&e))?;
            return Ok(());
        }
        Some(path) => {
            output::write_text(path, &format!("{text}\n")).map_err(|e| Failure::failed(&e))?
        }
        None => {}
    }
    let lines = summary_lines(summary, sea_state);
    out.write_all(lines.as_bytes())
        .map_err(|e| Failure::failed(&e))
}

fn summary_lines(summary: &RunSummary, sea_state: Option<&str>) -> String {
    let [x, xd, phi, phid] = summary.ic;
    let params = match &summary.sea {
        None => summary.params.to_string(),
        Some(_) => summary.params.except(&Harmonic::PARAMS).to_string(),
    };
    let mut text = format!(
        "{params}  ic=({x}, {xd}, {phi}, {phid})\na1 = {:.6}   a2 = {:.6} rad\n",
        summary.a1, summary.a2
    );
    if let Some(sea) = &summary.sea {
        text.push_str(&format!(
            "forcing: {}, significant amplitude 4√(Σa²/2) = {:.6}, fastest component Ω = \
             {:.6}, κ = {} on roll (no period: no sections after t = 0, no regime by period)\n",
            sea.forcing, sea.significant, sea.fastest_frequency, sea.roll_ratio
        ));
    }
    if let Some(sea_state) = sea_state {
        text.push_str(&format!("{sea_state}\n"));
    }
    if summary.method != crate::Method::Rk4 {
        text.push_str(&format!(
            "integrated by {}, sampled every dt = {}\n",
            summary.method, summary.dt
        ));
    }
    let period = summary
        .period
        .map_or(String::new(), |k| format!(" (period {k})"));
    text.push_str(&format!(
        "regime: {}{period}, roll excited: {}\n",
        summary.regime, summary.roll_excited
    ));
    if let Some(h) = &summary.harmonics {
        text.push_str(&format!(
            "harmonic amplitudes over {} forcing periods: x at Ω {:.6} (mean {:.6}), φ at Ω/2 {:.6} rad\n",
            h.periods, h.pitch, h.pitch_mean, h.roll
        ));
    }
    if let Some(l) = summary.lyapunov {
        let trust = summary
            .lyapunov_convergence
            .map_or(String::new(), |c| format!(" {c}"));
        text.push_str(&format!("largest Lyapunov exponent: {l:.6}{trust}\n"));
    }
    if let Some(spectrum) = &summary.lyapunov_spectrum {
        let exponents: Vec<String> = spectrum.iter().map(|l| format!("{l:+.6}")).collect();
        text.push_str(&format!(
            "Lyapunov spectrum (QR): {}\n",
            exponents.join(", ")
        ));
    }
    if let (Some(f), Some(k)) = (summary.floquet_exponent, summary.period) {
        text.push_str(&format!(
            "Floquet exponent of the period-{k} orbit it settled on: {f:.6} (what the exponent converges to)\n"
        ));
    }
    if let Some(f) = &summary.frequencies {
        text.push_str(&format!(
            "dominant frequencies: x {:.5}, φ {:.5}\n",
            f.x, f.phi
        ));
    }
    text.push_str(&format!(
        "{}: {} steps, {} samples logged\n",
        summary.ending, summary.steps, summary.samples_logged
    ));
    if let Some(report) = &summary.ramp {
        let Ramp { param, from, to } = report.ramp;
        text.push_str(&format!(
            "ramp: {param} from {from} at t = 0 to {to} at t = {}; events:\n",
            summary.t_end
        ));
        for e in &report.events {
            text.push_str(&format!(
                "  t = {:.1}, {param} = {:.6}: {}\n",
                e.event.t(),
                e.param_value,
                e.event
            ));
        }
    }
    if let Some(path) = &summary.recording {
        text.push_str(&format!("recording: {}\n", path.display()));
    }
    if let Some(error) = &summary.recording_error {
        text.push_str(&format!("recording FAILED: {error}\n"));
    }
    for path in &summary.tables {
        text.push_str(&format!("table: {}\n", path.display()));
    }
    if let Some(error) = &summary.tables_error {
        text.push_str(&format!("table FAILED: {error}\n"));
    }
    for viewer in &summary.viewers {
        match (&viewer.lost, viewer.lost_at_t) {
            (Some(why), at) => text.push_str(&format!(
                "viewer {}: went away{} ({why}); {} messages not delivered to it{}\n",
                viewer.url,
                at.map_or(String::new(), |t| format!(" at t = {t:.3}")),
                viewer.messages_not_delivered,
                if summary.recording.is_some() {
                    " (the recording file has everything)"
                } else {
                    ""
                }
            )),
            (None, _) => text.push_str(&format!(
                "viewer {}: {} messages delivered\n",
                viewer.url, viewer.messages_sent
            )),
        }
    }
    text
}

/// Runs `pitchroll inspect`.
fn inspect(args: &InspectCommand) -> Result<ExitCode, Failure> {
    if !(args.steady_fraction > 0.0 && args.steady_fraction <= 1.0) {
        return Err(format!(
            "invalid --steady-fraction = {}: must lie in (0, 1]",
            args.steady_fraction
        )
        .into());
    }
    let report = inspect_file(&args.file, args.steady_fraction)?;
    let mut text = String::new();
    if args.json {
        text = serde_json::to_string_pretty(&report).map_err(|e| Failure::failed(&e))? + "\n";
    } else {
        text.push_str(&format!("{}\n", report.file.display()));
        text.push_str(&format!(
            "{:<30} {:>9} {:>7}  t range\n",
            "entity", "rows", "static"
        ));
        for e in &report.entities {
            let range = e
                .t_range
                .map_or("–".to_owned(), |[a, b]| format!("{a:.3} … {b:.3}"));
            text.push_str(&format!(
                "{:<30} {:>9} {:>7}  {range}\n",
                e.path, e.rows, e.static_rows
            ));
        }
        text.push_str(&format!(
            "{} samples over t = {:.3} … {:.3}; over the last {} of it: a1 = {:.6}, a2 = {:.6}\n",
            report.samples,
            report.t_range[0],
            report.t_range[1],
            report.steady_fraction,
            report.a1,
            report.a2
        ));
    }
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(|e| Failure::failed(&e))?;
    Ok(ExitCode::SUCCESS)
}
