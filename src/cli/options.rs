//! The options the commands share: the model's parameters, how runs are integrated, the
//! viewers, and the options every experiment command takes ([`ExperimentOptions`]: where its
//! outputs go, which shard, which viewers, how its runs end); the parsers of their values.

use super::Failure;
use crate::experiments::shard::Shard;
use crate::experiments::ParamRange;
use crate::integrator::{Method, MethodError};
use crate::model::ship::ShipSpec;
use crate::model::ship_file::ShipDescription;
use crate::model::{Param, Params, State};
use crate::sea::spectrum::{DEFAULT_GAMMA, DEFAULT_SIGMA_ABOVE, DEFAULT_SIGMA_BELOW};
use crate::sea::{
    load_realisation, Amplitudes, Jonswap, Sea, SeaSpec, SeaState, Spacing, DEFAULT_COMPONENTS,
};
use crate::simulation::RunSpec;
use crate::work::number;
use clap::Args;
use std::path::PathBuf;

/// The model: the seven parameters, by their flag names (`--omega2`), each with the help and
/// the default of the model's parameter table ([`Param::description`],
/// [`Param::default_value`]), and `--ship FILE.toml`, a ship's righting curve and roll damping
/// in place of the pendulum's.
#[derive(Debug, Clone)]
pub(crate) struct ModelArgs {
    params: Params,
    /// The parameters given on the command line (the others are at their defaults).
    given: Vec<Param>,
    /// `--ship`.
    ship: Option<PathBuf>,
}

/// The flag of [`ModelArgs`]'s ship file.
const SHIP: &str = "ship";

/// The model the flags choose.
#[derive(Debug, Clone)]
pub(crate) struct ChosenModel {
    /// The parameters: `c2` from the ship file's `[damping] linear` when it has one.
    pub params: Params,
    /// The ship (`None`: the paper's pendulum).
    pub ship: Option<ShipSpec>,
    /// The capsize angle, in degrees, unless `--capsize-angle` says otherwise: 90°, or the
    /// ship's first angle of vanishing stability (180° if its curve has none).
    pub capsize_degrees: f64,
}

impl ModelArgs {
    /// The model the flags choose, the ship file read and checked; refused: an unreadable or
    /// invalid file, and `--c2` beside a file that sets c2.
    pub(crate) fn chosen(&self) -> Result<ChosenModel, Failure> {
        let mut chosen = ChosenModel {
            params: self.params,
            ship: None,
            capsize_degrees: 90.0,
        };
        let Some(path) = &self.ship else {
            return Ok(chosen);
        };
        let description = ShipDescription::read(path).map_err(|e| {
            Failure::refused(format!(
                "invalid --ship {}: {}",
                path.display(),
                super::failure::chain(&e)
            ))
        })?;
        chosen.params = description
            .params(self.params, self.given.contains(&Param::C2))
            .map_err(|e| {
                Failure::refused(format!(
                    "--c2 and the ship file's [damping] linear = {} both set c2: give one",
                    e.from_ship
                ))
            })?;
        chosen.capsize_degrees = description.ship.capsize_angle().to_degrees();
        chosen.ship = Some(description.ship);
        Ok(chosen)
    }

    /// The parameters, for a command that has the paper's pendulum only: `--ship` is refused
    /// there, `why` saying why.
    pub(crate) fn pendulum(&self, why: &str) -> Result<Params, Failure> {
        match &self.ship {
            None => Ok(self.params),
            Some(path) => Err(Failure::refused(format!(
                "invalid --ship {}: {why}; every other command takes a ship",
                path.display()
            ))),
        }
    }
}

impl clap::FromArgMatches for ModelArgs {
    fn from_arg_matches(matches: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut args = Self {
            params: Params::default(),
            given: Vec::new(),
            ship: None,
        };
        args.update_from_arg_matches(matches)?;
        Ok(args)
    }

    fn update_from_arg_matches(&mut self, matches: &clap::ArgMatches) -> Result<(), clap::Error> {
        for param in Param::ALL {
            if let Some(value) = matches.get_one::<f64>(param.name()) {
                self.params.set(param, *value);
            }
            if matches.value_source(param.name()) == Some(clap::parser::ValueSource::CommandLine)
                && !self.given.contains(&param)
            {
                self.given.push(param);
            }
        }
        if let Some(path) = matches.get_one::<PathBuf>(SHIP) {
            self.ship = Some(path.clone());
        }
        Ok(())
    }
}

impl Args for ModelArgs {
    fn augment_args(command: clap::Command) -> clap::Command {
        let command = Param::ALL.into_iter().fold(command, |command, param| {
            command.arg(
                clap::Arg::new(param.name())
                    .long(param.name())
                    .value_name(param.name().to_uppercase())
                    .value_parser(clap::value_parser!(f64))
                    .allow_negative_numbers(true)
                    .default_value(param.default_value().to_string())
                    .help(param.description()),
            )
        });
        command.arg(
            clap::Arg::new(SHIP)
                .long(SHIP)
                .value_name("FILE.toml")
                .value_parser(clap::value_parser!(PathBuf))
                .help(
                    "A ship described in this TOML file (its righting-arm curve and roll \
                     damping; see README, \"Your own ship\") in place of the paper's pendulum: \
                     every command but theory takes one. Its [damping] linear is c2 (then --c2 \
                     is refused beside it); capsize is at the curve's first angle of vanishing \
                     stability unless --capsize-angle says otherwise",
                ),
        )
    }

    fn augment_args_for_update(command: clap::Command) -> clap::Command {
        Self::augment_args(command)
    }
}

/// The forcing, when it is an irregular sea in place of the paper's `f1·cos Ωt`: `--sea` and
/// the sea state it is a realisation of, or `--components-file`.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Irregular sea")]
pub(crate) struct SeaArgs {
    /// Drive the model by one realisation of an irregular sea, f(t) = Σ aᵢ·cos(Ωᵢt + εᵢ) on
    /// pitch and --f2-ratio times it on roll, in place of f1·cos Ωt and f2·cos Ωt (--f1, --f2
    /// and --omega then do not enter the model): a JONSWAP spectrum of the forcing (--fs,
    /// --peak, --gamma) cut into --components harmonics, or the components of
    /// --components-file. `run` takes one; the experiments built on stroboscopic sections,
    /// which need the forcing's period, refuse it (`seaway` runs many realisations).
    #[arg(long)]
    pub sea: bool,
    #[command(flatten)]
    pub state: SeaStateArgs,
    /// Which realisation of the sea state (or of --components-file) drives the run (default
    /// 0).
    #[arg(long)]
    pub realisation: Option<u64>,
    /// Run exactly the components of this CSV file (realisation,i,omega,amplitude,phase, as
    /// --save-components writes it): its --realisation.
    #[arg(
        long,
        value_name = "FILE.csv",
        conflicts_with_all = ["fs", "peak", "gamma", "sigma_a", "sigma_b", "components", "band", "spacing", "amplitudes", "sea_seed", "allow_repetition"]
    )]
    pub components_file: Option<PathBuf>,
    /// Write the components of the sea that drives the run to this CSV file, to replay it
    /// exactly (--components-file).
    #[arg(long, value_name = "FILE.csv")]
    pub save_components: Option<PathBuf>,
}

/// A sea state: its spectrum of the forcing, how it is cut into components and drawn, and
/// the moment on roll.
#[derive(Debug, Clone, Args)]
pub(crate) struct SeaStateArgs {
    /// The significant forcing amplitude fs = 4√m0 (the analogue of the significant wave
    /// height, for the force on pitch), > 0.
    #[arg(long, allow_negative_numbers = true)]
    pub fs: Option<f64>,
    /// The spectrum's peak (encounter) frequency Ωp, > 0 (default: --omega's value).
    #[arg(long, allow_negative_numbers = true)]
    pub peak: Option<f64>,
    /// The peak enhancement γ, in [1, 20] (1: Pierson–Moskowitz; default 3.3, the JONSWAP
    /// mean).
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// The peak's relative width σ below Ωp, in (0, 1) (default 0.07).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma_a: Option<f64>,
    /// The peak's relative width σ above Ωp, in (0, 1) (default 0.09).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma_b: Option<f64>,
    /// The number of harmonics, 1 to 100000 (default 200).
    #[arg(long)]
    pub components: Option<usize>,
    /// The band LO:HI of frequencies the components lie in; it must hold the peak (default
    /// 0.5·Ωp:4·Ωp). The summary says which share of m0 it keeps.
    #[arg(long, value_name = "LO:HI", value_parser = parse_range)]
    pub band: Option<(f64, f64)>,
    /// How the band is cut into bins: equal-energy-jitter (bins of equal variance, each
    /// frequency uniform in its bin; the default), jitter (bins of equal width, each frequency
    /// uniform in its bin) or equal (the bins' centres: the record then repeats itself after
    /// 2π/ΔΩ, and a run longer than that is refused unless --allow-repetition).
    #[arg(long, value_enum, hide_possible_values = true)]
    pub spacing: Option<Spacing>,
    /// The components' amplitudes: deterministic, aᵢ = √(2 S(Ωᵢ) ΔΩᵢ) (the default), or
    /// rayleigh, Rayleigh distributed with that mean square (only random amplitudes make the
    /// sum a Gaussian process: Tucker, Challenor & Carter 1984).
    #[arg(long, value_enum, hide_possible_values = true)]
    pub amplitudes: Option<Amplitudes>,
    /// The seed of the sea's draws (ChaCha8; realisation r draws on the seed's stream r;
    /// default 0).
    #[arg(long)]
    pub sea_seed: Option<u64>,
    /// The moment on roll as this multiple κ ≥ 0 of the force on pitch, κ·f(t): a crude
    /// stand-in for oblique seas, not a model of them (default 0: head or following seas).
    #[arg(long, allow_negative_numbers = true)]
    pub f2_ratio: Option<f64>,
    /// Allow a run longer than the repetition period of --spacing equal's record.
    #[arg(long)]
    pub allow_repetition: bool,
}

impl SeaStateArgs {
    /// The flag of the first setting given, if any.
    fn first_given(&self) -> Option<&'static str> {
        [
            (self.fs.is_some(), "--fs"),
            (self.peak.is_some(), "--peak"),
            (self.gamma.is_some(), "--gamma"),
            (self.sigma_a.is_some(), "--sigma-a"),
            (self.sigma_b.is_some(), "--sigma-b"),
            (self.components.is_some(), "--components"),
            (self.band.is_some(), "--band"),
            (self.spacing.is_some(), "--spacing"),
            (self.amplitudes.is_some(), "--amplitudes"),
            (self.sea_seed.is_some(), "--sea-seed"),
            (self.f2_ratio.is_some(), "--f2-ratio"),
            (self.allow_repetition, "--allow-repetition"),
        ]
        .into_iter()
        .find_map(|(given, flag)| given.then_some(flag))
    }

    /// The sea state the flags set, unchecked, its peak at `omega` unless `--peak` says
    /// otherwise; refused without `--fs`.
    pub(crate) fn spec(&self, omega: f64) -> Result<SeaSpec, Failure> {
        let Some(significant) = self.fs else {
            return Err(Failure::refused(
                "an irregular sea needs --fs, the significant forcing amplitude 4√m0 (or, for \
                 run --sea, --components-file, the components of a sea)",
            ));
        };
        Ok(SeaSpec {
            spectrum: Jonswap {
                significant,
                peak: self.peak.unwrap_or(omega),
                gamma: self.gamma.unwrap_or(DEFAULT_GAMMA),
                sigma_below: self.sigma_a.unwrap_or(DEFAULT_SIGMA_BELOW),
                sigma_above: self.sigma_b.unwrap_or(DEFAULT_SIGMA_ABOVE),
            },
            components: self.components.unwrap_or(DEFAULT_COMPONENTS),
            band: self.band,
            spacing: self.spacing.unwrap_or_default(),
            amplitudes: self.amplitudes.unwrap_or_default(),
            seed: self.sea_seed.unwrap_or(0),
            roll_ratio: self.f2_ratio.unwrap_or(0.0),
        })
    }
}

impl SeaArgs {
    /// The sea the flags make (`None` without `--sea`), for a run of length `t_end` whose
    /// harmonic forcing is at `omega` (the default peak): drawn from the sea state, or read
    /// from the components file; refused, naming the flag, when a setting is bad, the file
    /// cannot be read, or the record repeats within the run.
    pub(crate) fn sea(&self, omega: f64, t_end: f64) -> Result<Option<Sea>, Failure> {
        Ok(self.chosen(omega, t_end)?.map(|chosen| chosen.sea))
    }

    /// [`SeaArgs::sea`], with the sea state it was drawn from (none for given components).
    pub(crate) fn chosen(&self, omega: f64, t_end: f64) -> Result<Option<ChosenSea>, Failure> {
        if !self.sea {
            let given = self.state.first_given().or_else(|| {
                [
                    (self.realisation.is_some(), "--realisation"),
                    (self.components_file.is_some(), "--components-file"),
                    (self.save_components.is_some(), "--save-components"),
                ]
                .into_iter()
                .find_map(|(given, flag)| given.then_some(flag))
            });
            return match given {
                Some(flag) => Err(Failure::refused(format!(
                    "{flag} is a setting of an irregular sea: give it with --sea"
                ))),
                None => Ok(None),
            };
        }
        let realisation = self.realisation.unwrap_or(0);
        let roll_ratio = self.state.f2_ratio.unwrap_or(0.0);
        if let Some(path) = &self.components_file {
            let components = load_realisation(path, realisation).map_err(|e| {
                Failure::refused(format!(
                    "invalid --components-file: {}",
                    super::failure::chain(&e)
                ))
            })?;
            let sea = Sea::from_components(components, roll_ratio).map_err(Failure::from)?;
            return Ok(Some(ChosenSea {
                sea: sea.with_label(format!("realisation {realisation} of {}", path.display())),
                state: None,
            }));
        }
        let state = self.state.spec(omega)?.validate().map_err(Failure::from)?;
        state
            .check_duration(t_end, self.state.allow_repetition)
            .map_err(Failure::from)?;
        Ok(Some(ChosenSea {
            sea: state.realisation(realisation),
            state: Some(state),
        }))
    }
}

/// The sea the flags chose.
pub(crate) struct ChosenSea {
    /// The sea.
    pub sea: Sea,
    /// The sea state it is a realisation of (`None`: given components).
    pub state: Option<SeaState>,
}

impl ChosenSea {
    /// The sea state in words, with the share of m0 its band keeps: `None` for given
    /// components.
    pub(crate) fn describe_state(&self) -> Option<String> {
        let state = self.state.as_ref()?;
        let j = state.spec().spectrum;
        let (lo, hi) = state.band();
        Some(format!(
            "sea state: JONSWAP fs = {}, Ωp = {}, γ = {}, σ = {}/{}; {} components over \
             [{}, {}], which keeps {:.6} of m0 = (fs/4)²",
            number(j.significant),
            number(j.peak),
            number(j.gamma),
            number(j.sigma_below),
            number(j.sigma_above),
            state.spec().components,
            number(lo),
            number(hi),
            state.band_share()
        ))
    }
}

/// How long, how finely, and over which window a run is integrated and measured.
#[derive(Debug, Clone, Args)]
pub(crate) struct IntegrationArgs {
    /// End time of each run (model time units).
    #[arg(long, default_value_t = 3000.0, allow_negative_numbers = true)]
    pub t_end: f64,
    /// RK4 step length.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub dt: f64,
    /// Fraction of the run, at its end, that is the steady-state window.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub steady_fraction: f64,
    /// A roll angle beyond this many degrees is a capsize and stops the run (default 90°, or
    /// the experiment's own where it judges capsize otherwise: its help says so).
    #[arg(long, allow_negative_numbers = true)]
    pub capsize_angle: Option<f64>,
}

impl IntegrationArgs {
    /// The run specification for these parameters and initial state (capsize at 90° unless
    /// `--capsize-angle` says otherwise).
    pub(crate) fn spec(&self, params: Params, initial: State) -> RunSpec {
        self.spec_capsizing_at(params, initial, 90.0)
    }

    /// The run specification for the chosen model from `initial`: its parameters, capsize at
    /// its own angle unless `--capsize-angle` says otherwise.
    pub(crate) fn spec_of(&self, model: &ChosenModel, initial: State) -> RunSpec {
        self.spec_capsizing_at(model.params, initial, model.capsize_degrees)
    }

    /// [`IntegrationArgs::spec`] with `degrees` as the capsize angle's default.
    pub(crate) fn spec_capsizing_at(
        &self,
        params: Params,
        initial: State,
        degrees: f64,
    ) -> RunSpec {
        RunSpec {
            params,
            initial,
            t_end: self.t_end,
            dt: self.dt,
            method: Method::Rk4,
            steady_fraction: self.steady_fraction,
            capsize_angle: self.capsize_angle.unwrap_or(degrees).to_radians(),
        }
    }
}

/// Which integrator runs the model: `--method`, and DOP853's tolerances.
#[derive(Debug, Clone, Args)]
pub(crate) struct MethodArgs {
    /// The integrator: rk4, the paper's classical Runge–Kutta with the fixed step --dt; or
    /// dop853, Dormand and Prince's adaptive method of order 8 with error control (--rtol,
    /// --atol), its own steps, and a dense output that samples the run every --dt (the
    /// amplitudes are measured on those samples) and gives its stroboscopic sections exactly
    /// at θ = 2πk. Runs with dop853 go one at a time rather than in SIMD lanes, to their end.
    #[arg(long, value_enum, default_value_t = MethodName::Rk4)]
    pub method: MethodName,
    /// DOP853's relative tolerance, in [1e-14, 0.1] (default 1e-10; with --method dop853).
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// DOP853's absolute tolerance, in (0, 1] (default 1e-12; with --method dop853).
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
}

/// The integrators by their `--method` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum MethodName {
    /// The paper's fixed-step RK4.
    Rk4,
    /// Adaptive DOP853 with dense output.
    Dop853,
}

impl MethodArgs {
    /// The method the flags name; tolerances given for RK4 are refused.
    pub(crate) fn method(&self) -> Result<Method, String> {
        let name = match self.method {
            MethodName::Rk4 => "rk4",
            MethodName::Dop853 => "dop853",
        };
        Method::from_name(name, self.rtol, self.atol).map_err(|e| match e {
            MethodError::TolerancesWithRk4 => "--rtol and --atol are DOP853's tolerances: give \
                                               them with --method dop853 (RK4's accuracy is set \
                                               by --dt)"
                .to_owned(),
            other => other.to_string(),
        })
    }

    /// `spec` integrated by the method the flags name.
    pub(crate) fn apply(&self, spec: RunSpec) -> Result<RunSpec, String> {
        Ok(RunSpec {
            method: self.method()?,
            ..spec
        })
    }
}

/// The viewers a run or an experiment streams to, live, besides its file.
#[derive(Debug, Clone, Args)]
#[command(group(clap::ArgGroup::new("server").args(["serve", "web"]).multiple(true)))]
pub(crate) struct ViewerArgs {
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
    /// The most history the --serve (or --web) server keeps for viewers that join late, e.g.
    /// 1GiB (the default), 200MB, 25% (of this machine's memory), 0 (none: a late viewer
    /// sees only what comes after it joins) or unlimited. Past it, the server drops the
    /// oldest data: a viewer that joins then misses the start of the stream (the summary
    /// says how much).
    #[arg(long, value_name = "SIZE", value_parser = parse_memory_limit, requires = "server")]
    pub serve_memory_limit: Option<rerun::MemoryLimit>,
    /// Host Rerun's web viewer on 127.0.0.1 (with the `--serve` server it shows): any browser
    /// opens the printed URL, nothing to install; from another machine, through the printed
    /// `ssh -L` line. At the end it keeps serving until Ctrl-C.
    #[arg(long)]
    pub web: bool,
    /// Port of the `--web` viewer's page (0: any free port, printed).
    #[arg(long, default_value_t = 9090)]
    pub web_port: u16,
    /// The address the --serve and --web servers listen on: 127.0.0.1 (this machine only;
    /// reach it from elsewhere through ssh -L) unless told; 0.0.0.0 or this machine's address
    /// lets other machines connect directly — anyone who can reach it can watch.
    #[arg(long, value_name = "ADDRESS", default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
}

impl ViewerArgs {
    /// Whether any viewer is asked for.
    pub(crate) fn any(&self) -> bool {
        self.connect.is_some() || self.spawn || self.serve || self.web
    }

    /// The sinks: these viewers, and the file `rrd`.
    pub(crate) fn sinks(&self, rrd: Option<std::path::PathBuf>) -> crate::recording::Sinks {
        crate::recording::Sinks {
            rrd,
            connect: self.connect.clone(),
            spawn: self.spawn.then_some(self.spawn_port),
            serve: (self.serve || self.web).then_some(self.serve_port),
            web: self.web.then_some(self.web_port),
            listen: listen(self.bind),
            serve_memory_limit: self.serve_memory_limit,
        }
    }
}

/// A memory limit as Rerun writes one: `1GiB`, `200MB`, `25%`, `0`, `unlimited`.
fn parse_memory_limit(text: &str) -> Result<rerun::MemoryLimit, String> {
    rerun::MemoryLimit::parse(text).map_err(|why| {
        format!(
            "{why}: a size such as 1GiB or 200MB, a share of memory such as 25%, 0 or unlimited"
        )
    })
}

/// Servers listening on `address`, named in the URLs by it or, for an unspecified one, by this
/// machine's host name.
pub(crate) fn listen(address: std::net::IpAddr) -> crate::recording::Listen {
    let host = if address.is_unspecified() {
        sysinfo::System::host_name().unwrap_or_else(|| "127.0.0.1".to_owned())
    } else {
        address.to_string()
    };
    crate::recording::Listen { address, host }
}

/// Where an experiment's CSV, PNG and recording go.
#[derive(Debug, Args)]
pub(crate) struct OutputArgs {
    /// The data as CSV (default: recordings/<command>.csv).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// The figure as PNG (default: recordings/<command>.png).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// The Rerun recording (default: recordings/<command>.rrd).
    #[arg(long)]
    pub rrd: Option<PathBuf>,
}

/// The parameter a scan varies, and its values.
#[derive(Debug, Args)]
pub(crate) struct RangeArgs {
    /// The parameter to vary.
    #[arg(long, value_enum)]
    pub param: Param,
    /// First value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    pub from: f64,
    /// Last value of the parameter.
    #[arg(long, allow_negative_numbers = true)]
    pub to: f64,
    /// Number of values, both ends included (default: 81 for a sweep, 121 for a bifurcation
    /// diagram).
    #[arg(long)]
    pub points: Option<usize>,
}

impl RangeArgs {
    /// The range, with `points` values unless `--points` says otherwise.
    pub(crate) fn range(&self, points: usize) -> ParamRange {
        ParamRange::new(
            self.param,
            self.from,
            self.to,
            self.points.unwrap_or(points),
        )
    }
}

/// How the runs of an experiment end.
#[derive(Debug, Args)]
pub(crate) struct EngineArgs {
    /// Run every point to --t-end, as the paper does. By default a run ends once it has
    /// converged on a periodic orbit (its sections repeat, contracting, with less than 1e-5
    /// left to go), after one more cycle over which its amplitudes are measured.
    #[arg(long)]
    pub full_length: bool,
}

/// Which part of an experiment this process computes.
#[derive(Debug, Args)]
pub(crate) struct ShardArgs {
    /// Compute only shard K of N (K from 0 to N-1: a Slurm array's
    /// $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT), every N-th point, and write it as a
    /// part: NAME.shard-K-of-N.{csv,rrd,part} beside --csv's NAME.csv (no figure). `pitchroll
    /// merge` makes the parts the experiment's outputs. With a viewer (--web, --serve,
    /// --connect), the shard streams its own points as they finish; its servers stop with it.
    #[arg(long)]
    pub shard: Option<Shard>,
}

/// Whether an experiment continues from its checkpoint.
#[derive(Debug, Args)]
pub(crate) struct ResumeArgs {
    /// Continue from the checkpoint an interrupted run of the same command left
    /// (NAME.checkpoint beside --csv's NAME.csv; a shard's NAME.shard-K-of-N.checkpoint): the
    /// units it holds are not run again, and the outputs are those of a run never
    /// interrupted, byte for byte. A checkpoint of another experiment or pitchroll version is
    /// refused; with no checkpoint there, the run starts afresh and says so. Every experiment
    /// keeps its finished units in its checkpoint, synced every second, and removes it once its
    /// outputs are whole; without --resume an existing checkpoint is refused, never
    /// overwritten.
    #[arg(long)]
    pub resume: bool,
}

/// The options every experiment command takes: how its runs end, the viewers it streams to
/// live, which shard of it this process computes and from which checkpoint, and where its
/// outputs go.
#[derive(Debug, Args)]
pub(crate) struct ExperimentOptions {
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub viewer: ViewerArgs,
    #[command(flatten)]
    pub shard: ShardArgs,
    #[command(flatten)]
    pub resume: ResumeArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Parses `x,xdot,phi,phidot` into an initial state.
pub(crate) fn parse_ic(text: &str) -> Result<[f64; 4], String> {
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

pub(crate) fn parse_range(text: &str) -> Result<(f64, f64), String> {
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

pub(crate) fn parse_resolution(text: &str) -> Result<(usize, usize), String> {
    let (n, m) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected NxM, e.g. 40x40, got {text:?}"))?;
    let count = |s: &str| {
        s.trim()
            .parse::<usize>()
            .map_err(|_| format!("{s:?} is not a whole number of cells (in {text:?})"))
    };
    Ok((count(n)?, count(m)?))
}

#[cfg(test)]
mod tests {
    use super::ModelArgs;
    use crate::model::{Param, Params};
    use clap::{Args, FromArgMatches};

    fn parse(flags: &[&str]) -> Result<Params, clap::Error> {
        let command = ModelArgs::augment_args(clap::Command::new("pitchroll"));
        let matches = command
            .try_get_matches_from(std::iter::once("pitchroll").chain(flags.iter().copied()))?;
        Ok(ModelArgs::from_arg_matches(&matches)?
            .pendulum("test")
            .unwrap())
    }

    #[test]
    fn the_model_flags_are_the_parameter_table() {
        // Nothing given: every default of the table.
        assert_eq!(parse(&[]).unwrap(), Params::default());
        for param in Param::ALL {
            assert_eq!(Params::default().get(param), param.default_value());
        }
        // Each flag sets its own parameter, and only it; a negative number is a value (refused
        // later by the model, with its domain), not a flag.
        for (i, param) in Param::ALL.into_iter().enumerate() {
            let value = format!("{}", -0.25 - i as f64);
            let params = parse(&[&format!("--{}", param.name()), &value]).unwrap();
            assert_eq!(
                params,
                Params::default().with(param, -0.25 - i as f64),
                "{param}"
            );
        }
        // The help of each flag is the table's description and default.
        let help = ModelArgs::augment_args(clap::Command::new("pitchroll"))
            .render_help()
            .to_string();
        for param in Param::ALL {
            let line = format!(
                "{} [default: {}]",
                param.description(),
                param.default_value()
            );
            assert!(help.contains(&line), "{line:?} not in\n{help}");
        }
        assert!(help.contains("internal resonance at ω1 = 2·ω2). [default: 0.51]"));
        // Not a number: clap's refusal, naming the flag.
        let refused = parse(&["--omega2", "abc"]).unwrap_err().to_string();
        assert!(refused.contains("--omega2"), "{refused}");
    }
}
