//! The experiment commands: `sweep`, `basin`, `bifurcation` and `paper`.
//!
//! Every point is an independent run spread over all cores (rayon); the output does not
//! depend on the number of threads. A progress bar shows done/total and an ETA. Ctrl-C stops
//! starting new points and keeps what finished, marked as incomplete in every output.

use super::{check_writable, parse_ic, Failure, IntegrationArgs, ModelArgs, STOP};
use crate::experiments::basin::{run_basin, Axis, BasinSpec};
use crate::experiments::bifurcation::{run_bifurcation, BifurcationSpec};
use crate::experiments::output::{
    write_attractors_csv, write_basin_csv, write_bifurcation_csv, write_sweep_csv,
};
use crate::experiments::paper::{self, PresetResult};
use crate::experiments::sweep::{run_sweep, Continuation, SweepSpec};
use crate::experiments::{Completeness, Control, NamedIc, Preannounced};
use crate::figures;
use crate::model::{State, IC_A};
use crate::recording::experiments::{write_experiment, ExperimentData};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Where an experiment's CSV, PNG and recording go.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// The data as CSV (default: recordings/<command>.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// The figure as PNG (default: recordings/<command>.png).
    #[arg(long)]
    png: Option<PathBuf>,
    /// The Rerun recording (default: recordings/<command>.rrd).
    #[arg(long)]
    rrd: Option<PathBuf>,
}

struct Outputs {
    csv: PathBuf,
    png: PathBuf,
    rrd: PathBuf,
}

impl OutputArgs {
    fn resolve(&self, command: &str) -> Result<Outputs, Failure> {
        let default = |ext: &str| PathBuf::from(format!("recordings/{command}.{ext}"));
        let outputs = Outputs {
            csv: self.csv.clone().unwrap_or_else(|| default("csv")),
            png: self.png.clone().unwrap_or_else(|| default("png")),
            rrd: self.rrd.clone().unwrap_or_else(|| default("rrd")),
        };
        check_writable(&outputs.csv, "csv")?;
        check_writable(&outputs.png, "png")?;
        check_writable(&outputs.rrd, "rrd")?;
        Ok(outputs)
    }
}

/// `pitchroll sweep`: frequency-response curves.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// The parameter to vary: omega2, omega, f1, f2, c1, c2 or omega1.
    #[arg(long)]
    param: String,
    /// First value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    from: f64,
    /// Last value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    to: f64,
    /// Number of values, both ends included.
    #[arg(long, default_value_t = 81)]
    points: usize,
    /// An initial condition x,xdot,phi,phidot; repeat for several (default: the paper's A and
    /// B). They are labelled A, B, C, … in the outputs.
    #[arg(long, value_parser = parse_ic, allow_hyphen_values = true)]
    ic: Vec<[f64; 4]>,
    /// Start each point from the previous point's final state instead of from its IC, going
    /// up, down, or both ways (traces the hysteresis loop and its jumps).
    #[arg(long, default_value = "none", value_parser = ["none", "up", "down", "both"])]
    continuation: String,
    /// Also compute the largest Lyapunov exponent of every point.
    #[arg(long)]
    lyapunov: bool,
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll basin`: basins of attraction on a plane of initial conditions.
#[derive(Debug, Args)]
pub struct BasinArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// The plane of initial conditions: two of x, xdot, phi, phidot (horizontal, vertical).
    #[arg(long, default_value = "x,phi")]
    plane: String,
    /// Range of the horizontal coordinate, a:b.
    #[arg(long, default_value = "-0.6:0.6", allow_hyphen_values = true, value_parser = parse_range)]
    x_range: (f64, f64),
    /// Range of the vertical coordinate, c:d.
    #[arg(long, default_value = "-0.6:0.6", allow_hyphen_values = true, value_parser = parse_range)]
    y_range: (f64, f64),
    /// Grid resolution NxM (N cells across, M up).
    #[arg(long, default_value = "40x40", value_parser = parse_resolution)]
    res: (usize, usize),
    /// The initial state whose other two coordinates the plane keeps (default: IC A).
    #[arg(long, value_parser = parse_ic, default_value = "0.2,0.04,0.1,0.02", allow_hyphen_values = true)]
    ic: [f64; 4],
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll bifurcation`: stroboscopic bifurcation diagrams.
#[derive(Debug, Args)]
pub struct BifurcationArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    /// The parameter to vary: omega2, omega, f1, f2, c1, c2 or omega1.
    #[arg(long)]
    param: String,
    /// First value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    from: f64,
    /// Last value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    to: f64,
    /// Number of values, both ends included.
    #[arg(long, default_value_t = 121)]
    points: usize,
    /// The initial condition of every value (default: IC A).
    #[arg(long, value_parser = parse_ic, default_value = "0.2,0.04,0.1,0.02", allow_hyphen_values = true)]
    ic: [f64; 4],
    /// Start each value from the previous value's final state.
    #[arg(long)]
    continuation: bool,
    #[command(flatten)]
    output: OutputArgs,
}

/// `pitchroll paper`: the paper's panels, one preset each.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Name every preset with a line each, and stop.
    #[arg(long)]
    list: bool,
    /// Preset ids (fig1a … fig11c), or `all`.
    ids: Vec<String>,
    /// Folder for ID.rrd, ID.png and ID.csv.
    #[arg(long, default_value = "recordings/paper")]
    out: PathBuf,
    /// Values per sweep / bifurcation diagram and cells per basin side, instead of each
    /// preset's own (coarser is faster).
    #[arg(long)]
    resolution: Option<usize>,
}

fn parse_range(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| format!("expected a range a:b, got {text:?}"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{s:?} is not a finite number (in {text:?})"))
    };
    let (a, b) = (number(a)?, number(b)?);
    if a >= b {
        return Err(format!(
            "the range {text:?} must go from a lower to a higher value"
        ));
    }
    Ok((a, b))
}

fn parse_resolution(text: &str) -> Result<(usize, usize), String> {
    let (n, m) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected NxM, e.g. 40x40, got {text:?}"))?;
    let count = |s: &str| {
        s.trim()
            .parse::<usize>()
            .ok()
            .filter(|&v| (2..=2000).contains(&v))
            .ok_or_else(|| format!("{s:?} is not a cell count from 2 to 2000 (in {text:?})"))
    };
    Ok((count(n)?, count(m)?))
}

fn progress_bar(total: u64, message: &str) -> ProgressBar {
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg:>12} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, ETA {eta}",
        )
        .expect("the progress template is valid"),
    );
    bar.set_message(message.to_owned());
    bar
}

/// Reports the outputs written and how complete they are; the exit code.
fn finish(completeness: Completeness, written: &[&Path]) -> ExitCode {
    for path in written {
        println!("wrote {}", path.display());
    }
    if completeness.is_complete() {
        ExitCode::SUCCESS
    } else {
        eprintln!("interrupted: the outputs hold {completeness} and are marked incomplete");
        ExitCode::from(130)
    }
}

fn paper_ic_labels(ics: &[[f64; 4]]) -> Vec<NamedIc> {
    if ics.is_empty() {
        return NamedIc::paper();
    }
    ics.iter()
        .enumerate()
        .map(|(i, ic)| {
            let label = char::from(b'A' + (i % 26) as u8).to_string();
            NamedIc::new(label, *ic)
        })
        .collect()
}

/// Runs `pitchroll sweep`.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode, Failure> {
    let base = args
        .integration
        .spec(args.model.params(), State::from(IC_A));
    let mut spec = SweepSpec::new(base, &args.param, args.from, args.to, args.points)?;
    spec.ics = paper_ic_labels(&args.ic);
    spec.continuation = args.continuation.parse::<Continuation>()?;
    spec.diagnostics.lyapunov = args.lyapunov;
    spec.validate()?;
    let out = args.output.resolve("sweep")?;
    let bar = progress_bar(0, "sweep");
    let result = run_sweep(&spec, Control::new(&STOP).with_progress(&bar))?;
    bar.finish_and_clear();
    let title = figures::sweep_title(&result);
    write_sweep_csv(&out.csv, &result)?;
    figures::draw_sweep(&result, &title, &out.png)?;
    write_experiment(
        &out.rrd,
        &title,
        result.completeness,
        ExperimentData::Sweep(&result),
    )?;
    Ok(finish(result.completeness, &[&out.csv, &out.png, &out.rrd]))
}

/// Runs `pitchroll basin`.
pub fn basin(args: &BasinArgs) -> Result<ExitCode, Failure> {
    let (u, v) = args
        .plane
        .split_once(',')
        .ok_or_else(|| format!("invalid --plane {:?}: expected two of x, xdot, phi, phidot separated by a comma, e.g. x,phi", args.plane))?;
    if u.trim() == v.trim() {
        return Err(format!(
            "invalid --plane {:?}: the two coordinates must differ",
            args.plane
        )
        .into());
    }
    let base = args
        .integration
        .spec(args.model.params(), State::from(args.ic));
    let spec = BasinSpec::new(
        base,
        Axis::new(u.trim(), args.x_range.0, args.x_range.1, args.res.0)?,
        Axis::new(v.trim(), args.y_range.0, args.y_range.1, args.res.1)?,
    )?;
    let out = args.output.resolve("basin")?;
    let attractors_csv = out.csv.with_extension("attractors.csv");
    let bar = progress_bar(0, "basin");
    let result = run_basin(&spec, Control::new(&STOP).with_progress(&bar))?;
    bar.finish_and_clear();
    let title = figures::basin_title(&result);
    write_basin_csv(&out.csv, &result)?;
    write_attractors_csv(&attractors_csv, &result)?;
    figures::draw_basin(&result, &title, &out.png)?;
    write_experiment(
        &out.rrd,
        &title,
        result.completeness,
        ExperimentData::Basin(&result),
    )?;
    println!("{}", result.summary());
    Ok(finish(
        result.completeness,
        &[&out.csv, &attractors_csv, &out.png, &out.rrd],
    ))
}

/// Runs `pitchroll bifurcation`.
pub fn bifurcation(args: &BifurcationArgs) -> Result<ExitCode, Failure> {
    let base = args
        .integration
        .spec(args.model.params(), State::from(args.ic));
    let mut spec = BifurcationSpec::new(base, &args.param, args.from, args.to, args.points)?;
    spec.ic = NamedIc::new("IC", args.ic);
    spec.continuation = args.continuation;
    spec.validate()?;
    let out = args.output.resolve("bifurcation")?;
    let bar = progress_bar(0, "bifurcation");
    let result = run_bifurcation(&spec, Control::new(&STOP).with_progress(&bar))?;
    bar.finish_and_clear();
    let title = figures::bifurcation_title(&result);
    write_bifurcation_csv(&out.csv, &result)?;
    figures::draw_bifurcation(&result, &title, &out.png)?;
    write_experiment(
        &out.rrd,
        &title,
        result.completeness,
        ExperimentData::Bifurcation(&result),
    )?;
    Ok(finish(result.completeness, &[&out.csv, &out.png, &out.rrd]))
}

/// Runs `pitchroll paper`.
pub fn paper(args: &PaperArgs) -> Result<ExitCode, Failure> {
    if args.list {
        for info in paper::list() {
            println!("{:<7} {}", info.id, info.description);
        }
        return Ok(ExitCode::SUCCESS);
    }
    if args.ids.is_empty() {
        return Err(
            "name the presets to run (e.g. `paper fig1a fig3`), `paper all`, or `paper --list`"
                .into(),
        );
    }
    let ids: Vec<String> = if args.ids.iter().any(|id| id == "all") {
        paper::IDS.iter().map(|id| id.to_string()).collect()
    } else {
        args.ids.clone()
    };
    let mut presets = Vec::with_capacity(ids.len());
    for id in &ids {
        let mut preset = paper::preset(id)?;
        if let Some(points) = args.resolution {
            preset.set_resolution(points);
        }
        presets.push(preset);
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot write --out {}: {e}", args.out.display()))?;
    check_writable(&args.out.join("probe"), "out")?;
    let total: usize = presets.iter().map(|p| p.planned()).sum();
    let bar = progress_bar(total as u64, "paper");
    // The total is known up front: the presets only report finished runs.
    let progress = Preannounced(&bar);
    let started = std::time::Instant::now();
    let mut overall = Completeness {
        planned: 0,
        present: 0,
    };
    for preset in &presets {
        bar.set_message(preset.id);
        let result = preset.run(Control::new(&STOP).with_progress(&progress))?;
        write_preset(&result, &args.out)?;
        overall.planned += result.completeness.planned;
        overall.present += result.completeness.present;
        let line = format!(
            "{:<7} {:>6.1} s  {}",
            result.id,
            result.elapsed.as_secs_f64(),
            result.completeness
        );
        if bar.is_hidden() {
            eprintln!("{line}");
        } else {
            bar.println(line);
        }
        if STOP.load(std::sync::atomic::Ordering::SeqCst) {
            break;
        }
    }
    bar.finish_and_clear();
    println!(
        "{} preset(s) in {:.1} s, written to {}",
        presets.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(finish(
        Completeness {
            planned: total,
            present: overall.present,
        },
        &[],
    ))
}

fn write_preset(result: &PresetResult, dir: &Path) -> Result<(), Failure> {
    result.write_csv(dir)?;
    figures::draw_preset(result, &dir.join(format!("{}.png", result.id)))?;
    write_experiment(
        &dir.join(format!("{}.rrd", result.id)),
        &result.title,
        result.completeness,
        ExperimentData::Preset(result),
    )?;
    Ok(())
}
