//! `pitchroll transient`: its flags, and the study they make.

use super::stream_with_cloud;
use super::{Ensemble, Transient, TransientSpec, DELTAS};
use crate::cli::execute::{run_recorded, ExperimentCommand};
use crate::cli::options::{ExperimentOptions, IntegrationArgs, ModelArgs, SeaArgs};
use crate::cli::Failure;
use crate::experiments::basin::command::PlaneArgs;
use crate::experiments::Outputs;
use crate::model::{State, IC_A};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Transients toward the attractors over an ensemble: lifetimes, their survival, escape rates.
///
/// Each trajectory ends on a stable periodic orbit (found by Newton, with its Floquet rate), a
/// capsize, or nothing yet (censored); its lifetime at each --delta is the last section time it
/// was farther than δ from its orbit. The trajectories start uniformly in a box around --ic
/// (--n, --spread, --seed), on the plane's grid (--grid, with --plane --x-range --y-range
/// --res), or from a CSV (--ics-from).
#[derive(Debug, Args)]
pub(crate) struct TransientCommand {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    sea: SeaArgs,
    #[command(flatten)]
    integration: IntegrationArgs,
    #[command(flatten)]
    plane: PlaneArgs,
    /// Trajectories drawn in the box.
    #[arg(long, default_value_t = 1000)]
    n: usize,
    /// The box's half-width around --ic: one number, or four x,xdot,phi,phidot.
    #[arg(long, default_value = "0.05", value_parser = parse_spread, allow_hyphen_values = true)]
    spread: [f64; 4],
    /// The seed of the box's draw and of the bootstrap.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Start on the grid of the plane (--plane, --x-range, --y-range, --res) instead of in a
    /// box.
    #[arg(long, conflicts_with = "ics_from")]
    grid: bool,
    /// Start from the initial conditions of a CSV file, a row x,xdot,phi,phidot each (a header
    /// line and `#` comments are skipped).
    #[arg(long, value_name = "FILE")]
    ics_from: Option<PathBuf>,
    /// The distances to the attractor the lifetimes are measured at, largest first.
    #[arg(long, value_delimiter = ',', default_values_t = DELTAS)]
    delta: Vec<f64>,
    /// Bootstrap resamples for the confidence intervals.
    #[arg(long, default_value_t = 1000)]
    resamples: usize,
    /// Where the survival's tail starts for the escape rate (default: the median lifetime).
    #[arg(long, allow_negative_numbers = true)]
    tail_from: Option<f64>,
    /// The saddle's time t_s: the sprinkler keeps the states at t_s of the trajectories still
    /// in their transient at 2·t_s (default: a quarter of --t-end).
    #[arg(long, allow_negative_numbers = true)]
    saddle_at: Option<f64>,
    /// The escape rates, attractors and counts as JSON, to this file or `-` for standard
    /// output.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Stream the ensemble's cloud — every trajectory's point at each section, in (x, φ) and
    /// (x, φ, φ̇), white in its transient and in its attractor's colour once settled — into
    /// the recording and to the viewers named (--connect, --spawn, --serve) as the study runs:
    /// the trajectories' second runs then advance together, all in memory at once.
    #[arg(long)]
    cloud: bool,
    /// With --cloud, stream the cloud at every N-th section only (a smaller recording).
    #[arg(long, value_name = "N", default_value_t = 1, requires = "cloud",
          value_parser = clap::value_parser!(u64).range(1..))]
    cloud_every: u64,
    #[command(flatten)]
    options: ExperimentOptions,
}

impl ExperimentCommand for TransientCommand {
    const NAME: &'static str = "transient";
    type Experiment = Transient;

    fn options(&self) -> &ExperimentOptions {
        &self.options
    }

    fn json(&self) -> Option<&std::path::Path> {
        self.json.as_deref()
    }

    fn inputs(&self) -> Vec<(&'static str, &std::path::Path)> {
        self.ics_from
            .iter()
            .map(|path| ("--ics-from", path.as_path()))
            .collect()
    }

    fn run_own_way(
        &self,
        study: &Transient,
        outputs: &Outputs,
        json_to_stdout: bool,
    ) -> Option<Result<ExitCode, Failure>> {
        self.cloud.then(|| {
            run_recorded(
                Self::NAME,
                study,
                outputs,
                json_to_stdout,
                &self.options.viewer,
                study.cloud_estimate(),
                |rec, ctl| {
                    stream_with_cloud(study, rec, ctl, self.cloud_every, &mut |e| {
                        eprintln!("warning: the live stream failed: {e}")
                    })
                },
            )
        })
    }

    fn experiment(&self) -> Result<Transient, Failure> {
        if self.cloud && self.options.shard.shard.is_some() {
            return Err(Failure::refused(
                "--cloud streams the whole ensemble as it runs, which a shard does not hold: \
                 run it without --shard, or shard it without --cloud",
            ));
        }
        let model = self.model.chosen()?;
        let base = self.integration.spec_of(&model, State::from(IC_A));
        let plane = self.plane.basin(base)?;
        let ensemble = if self.grid {
            Ensemble::Plane {
                u: plane.u,
                v: plane.v,
            }
        } else if let Some(path) = &self.ics_from {
            Ensemble::Given(read_ics(path)?)
        } else {
            Ensemble::Box {
                n: self.n,
                spread: self.spread,
            }
        };
        let mut spec = TransientSpec::new(plane.base, ensemble);
        spec.deltas = self.delta.clone();
        spec.resamples = self.resamples;
        spec.seed = self.seed;
        spec.tail_from = self.tail_from;
        spec.saddle_at = self.saddle_at;
        spec.ship = model.ship;
        spec.sea = self.sea.sea(model.params.omega, self.integration.t_end)?;
        Ok(spec.validate()?)
    }
}

/// `0.05` (every component) or `0.1,0,0.1,0`.
fn parse_spread(text: &str) -> Result<[f64; 4], String> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    let number = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("{s:?} is not a number (in {text:?})"))
    };
    match values[..] {
        [one] => Ok([number(one)?; 4]),
        [a, b, c, d] => Ok([number(a)?, number(b)?, number(c)?, number(d)?]),
        _ => Err(format!(
            "expected one half-width or four x,xdot,phi,phidot, got {} values in {text:?}",
            values.len()
        )),
    }
}

/// The initial conditions of a CSV file: four numbers a row; a first line that does not read
/// as numbers is a header, and `#` lines are comments.
fn read_ics(path: &std::path::Path) -> Result<Vec<[f64; 4]>, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::refused(format!("invalid --ics-from {}: {e}", path.display())))?;
    let mut ics = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        match crate::cli::options::parse_ic(line) {
            Ok(ic) => ics.push(ic),
            Err(_) if ics.is_empty() && n == 0 => continue,
            Err(why) => {
                return Err(Failure::refused(format!(
                    "invalid --ics-from {}, line {}: {why}",
                    path.display(),
                    n + 1
                )))
            }
        }
    }
    Ok(ics)
}
