//! The paper's panels as data: [`PANELS`], one row per panel with the experiment it is and its
//! parameters, and how each kind of row is made into its experiment, its title and its line of
//! `paper --list`.

use super::{PresetOptions, BASIN_CELLS, BIFURCATION_POINTS, FAMILY_POINTS, SWEEP_POINTS};
use crate::experiments::basin::BasinSpec;
use crate::experiments::bifurcation::BifurcationSpec;
use crate::experiments::family::SweepFamilySpec;
use crate::experiments::orbits::OrbitContinuationSpec;
use crate::experiments::sweep::SweepSpec;
use crate::experiments::timeseries::TimeSeriesSpec;
use crate::experiments::{AnyExperiment, ExperimentError, NamedIc, ParamRange};
use crate::model::{Param, Params, State, IC_A};
use crate::simulation::RunSpec;
use Param::{Omega, Omega2, C1, C2, F1};

/// One panel of the paper.
pub(super) struct Panel {
    /// Its id: `fig` and the figure's number and letter.
    pub id: &'static str,
    /// What it computes.
    kind: Kind,
}

/// What a panel computes.
enum Kind {
    /// a1, a2 against `param` over `[from, to]` from ICs A and B (figs 1, 6, 10, 11).
    Response {
        params: Params,
        param: Param,
        from: f64,
        to: f64,
        /// The parameters its line of `paper --list` names, besides the swept one.
        listed: &'static [Param],
        /// What its line says of where it lies (`off external resonance`), if anything.
        note: &'static str,
        /// Whether it has the continuation variant (the periodic orbits behind the curves).
        continuation: bool,
    },
    /// Basins in the plane (x(0), φ(0)) ∈ [−0.6, 0.6]² with the velocities of IC A (fig 2).
    Basin { params: Params },
    /// A time series from IC A: `t_end`, the samples kept from `from` on (figs 3, 4, 5, 7).
    Series {
        params: Params,
        t_end: f64,
        from: f64,
        what: &'static str,
    },
    /// The stroboscopic bifurcation diagram over f1 ∈ [0, 0.03] from IC A (fig 8).
    Diagram { params: Params },
    /// a2 against c1 ∈ [0.001, 0.05] from IC A, one curve per f1 (fig 9).
    Family { params: Params, f1: [f64; 4] },
}

/// The paper's parameters but those a panel sets: ω1 = 1, f2 = 0, c1 = c2 = `c`.
const fn paper(omega2: f64, omega: f64, f1: f64, c: f64) -> Params {
    Params {
        omega1: 1.0,
        omega2,
        c1: c,
        c2: c,
        f1,
        f2: 0.0,
        omega,
    }
}

/// A response curve's panel; `note` says where it lies (`off external resonance`), if
/// anywhere special; `continuation`, whether it has the continuation variant.
const fn response(
    id: &'static str,
    params: Params,
    param: Param,
    listed: &'static [Param],
    note: &'static str,
    continuation: bool,
) -> Panel {
    let (from, to) = match param {
        Param::Omega => (0.90, 1.10),
        _ => (0.40, 0.60),
    };
    Panel {
        id,
        kind: Kind::Response {
            params,
            param,
            from,
            to,
            listed,
            note,
            continuation,
        },
    }
}

const fn series(
    id: &'static str,
    params: Params,
    t_end: f64,
    from: f64,
    what: &'static str,
) -> Panel {
    Panel {
        id,
        kind: Kind::Series {
            params,
            t_end,
            from,
            what,
        },
    }
}

const fn family(id: &'static str, omega: f64, c2: f64) -> Panel {
    let mut params = paper(0.51, omega, 0.0, 0.005);
    params.c2 = c2;
    Panel {
        id,
        kind: Kind::Family {
            params,
            f1: [0.002, 0.005, 0.01, 0.02],
        },
    }
}

/// Where fig 10 lies.
const OFF_EXTERNAL: &str = " off external resonance";
/// Where fig 11 lies.
const OFF_INTERNAL: &str = " off internal resonance";

/// Every panel, in the paper's order.
pub(super) const PANELS: [Panel; 25] = [
    response(
        "fig1a",
        paper(0.5, 1.04, 0.004, 0.005),
        Omega2,
        &[Omega, F1],
        "",
        true,
    ),
    response(
        "fig1b",
        paper(0.5, 1.04, 0.006, 0.005),
        Omega2,
        &[Omega, F1],
        "",
        true,
    ),
    response(
        "fig1c",
        paper(0.5, 1.04, 0.008, 0.005),
        Omega2,
        &[Omega, F1],
        "",
        true,
    ),
    response(
        "fig1d",
        paper(0.5, 1.04, 0.02, 0.005),
        Omega2,
        &[Omega, F1],
        "",
        true,
    ),
    Panel {
        id: "fig2a",
        kind: Kind::Basin {
            params: paper(0.46, 1.04, 0.002, 0.005),
        },
    },
    Panel {
        id: "fig2b",
        kind: Kind::Basin {
            params: paper(0.46, 1.04, 0.004, 0.005),
        },
    },
    Panel {
        id: "fig2c",
        kind: Kind::Basin {
            params: paper(0.46, 1.04, 0.008, 0.005),
        },
    },
    series(
        "fig3",
        paper(0.51, 1.04, 0.004, 0.005),
        3000.0,
        2800.0,
        "periodic response",
    ),
    series(
        "fig4",
        paper(0.54, 1.04, 0.008, 0.005),
        3000.0,
        0.0,
        "slowly decaying beating",
    ),
    series(
        "fig5",
        paper(0.47, 1.04, 0.02, 0.005),
        3000.0,
        2000.0,
        "chaotic response",
    ),
    response(
        "fig6a",
        paper(0.51, 1.0, 0.001, 0.005),
        Omega,
        &[Omega2, F1],
        "",
        true,
    ),
    response(
        "fig6b",
        paper(0.51, 1.0, 0.003, 0.005),
        Omega,
        &[Omega2, F1],
        "",
        true,
    ),
    response(
        "fig6c",
        paper(0.51, 1.0, 0.006, 0.005),
        Omega,
        &[Omega2, F1],
        "",
        true,
    ),
    response(
        "fig6d",
        paper(0.51, 1.0, 0.02, 0.005),
        Omega,
        &[Omega2, F1],
        "",
        true,
    ),
    series(
        "fig7",
        paper(0.51, 1.007, 0.02, 0.005),
        20000.0,
        18000.0,
        "chaotic response, T = 20000",
    ),
    Panel {
        id: "fig8",
        kind: Kind::Diagram {
            params: paper(0.51, 0.96, 0.0, 0.005),
        },
    },
    family("fig9a", 1.02, 0.003),
    family("fig9b", 0.96, 0.003),
    family("fig9c", 0.96, 0.03),
    response(
        "fig10a",
        paper(0.5, 1.1, 0.008, 0.005),
        Omega2,
        &[Omega, C1, C2, F1],
        OFF_EXTERNAL,
        false,
    ),
    response(
        "fig10b",
        paper(0.5, 1.1, 0.02, 0.005),
        Omega2,
        &[Omega, C1, C2, F1],
        OFF_EXTERNAL,
        false,
    ),
    response(
        "fig10c",
        paper(0.5, 1.1, 0.02, 0.002),
        Omega2,
        &[Omega, C1, C2, F1],
        OFF_EXTERNAL,
        false,
    ),
    response(
        "fig11a",
        paper(0.4, 1.0, 0.001, 0.005),
        Omega,
        &[Omega2, F1],
        OFF_INTERNAL,
        false,
    ),
    response(
        "fig11b",
        paper(0.4, 1.0, 0.003, 0.005),
        Omega,
        &[Omega2, F1],
        OFF_INTERNAL,
        false,
    ),
    response(
        "fig11c",
        paper(0.4, 1.0, 0.01, 0.005),
        Omega,
        &[Omega2, F1],
        OFF_INTERNAL,
        false,
    ),
];

/// The paper's run: T = 3000, dt = 0.01, the last tenth measured, from IC A.
fn paper_run(params: Params) -> RunSpec {
    RunSpec::paper(params, State::from(IC_A))
}

/// `omega = 1.1, c1 = c2 = 0.005, f1 = 0.008`: the parameters, by name, equal neighbours
/// joined.
fn named(params: &Params, listed: &[Param]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut previous: Option<f64> = None;
    for &p in listed {
        let value = params.get(p);
        match (previous, parts.last_mut()) {
            (Some(v), Some(last)) if v == value => {
                *last = last.replace(&format!(" = {value}"), &format!(" = {p} = {value}"));
            }
            _ => parts.push(format!("{p} = {value}")),
        }
        previous = Some(value);
    }
    parts.join(", ")
}

impl Panel {
    /// The figure's number and letter: `1a`, `3`.
    fn figure(&self) -> &'static str {
        &self.id[3..]
    }

    /// Whether the panel has the continuation variant.
    pub(super) fn has_continuation(&self) -> bool {
        matches!(
            self.kind,
            Kind::Response {
                continuation: true,
                ..
            }
        )
    }

    /// Its line of `paper --list`.
    pub(super) fn description(&self) -> String {
        match &self.kind {
            Kind::Response {
                params,
                param,
                from,
                to,
                listed,
                note,
                ..
            } => format!(
                "a1, a2 vs {param} in [{from:.2}, {to:.2}]{note}, {}, ICs A and B",
                named(params, listed)
            ),
            Kind::Basin { params } => format!(
                "basins in (x(0), phi(0)), {}",
                named(params, &[Omega2, Omega, F1])
            ),
            Kind::Series { params, what, .. } => format!(
                "time series x(t), phi(t): {what}; {}",
                named(params, &[Omega2, Omega, F1])
            ),
            Kind::Diagram { params } => format!(
                "bifurcation diagrams x and phi vs {F1} in [0, 0.03] (stroboscopic), {}, IC A",
                named(params, &[Omega2, Omega])
            ),
            Kind::Family { params, f1 } => format!(
                "a2 vs {C1} in [0.001, 0.05] for {F1} = {}; {}, IC A",
                f1.map(|f| f.to_string()).join(", "),
                named(params, &[Omega2, Omega, C2])
            ),
        }
    }

    /// Its experiment, at the resolution and with the early stop `options` say.
    pub(super) fn experiment(
        &self,
        options: &PresetOptions,
    ) -> Result<Box<dyn AnyExperiment + Send>, ExperimentError> {
        let fig = self.figure();
        match &self.kind {
            Kind::Response {
                params,
                param,
                from,
                to,
                ..
            } => response_curve(fig, *params, (*param, *from, *to), options),
            Kind::Basin { params } => basin(fig, *params, options),
            Kind::Series {
                params,
                t_end,
                from,
                what,
            } => time_series(fig, *params, (*t_end, *from), what),
            Kind::Diagram { params } => bifurcation_diagram(fig, *params, options),
            Kind::Family { params, f1 } => sweep_family(fig, *params, f1, options),
        }
    }
}

/// A response curve's sweep, or (with `options.continuation`) the continuation of its
/// periodic orbits with the sweep drawn over them.
fn response_curve(
    fig: &str,
    params: Params,
    (param, from, to): (Param, f64, f64),
    options: &PresetOptions,
) -> Result<Box<dyn AnyExperiment + Send>, ExperimentError> {
    let title = format!(
        "Fig. {fig}: a₁, a₂ vs {} — {}; T = 3000, ICs A (•) and B (○)",
        param.symbol(),
        params.except(&[param])
    );
    let mut sweep = SweepSpec::new(
        paper_run(params),
        ParamRange::new(param, from, to, resolution(options, SWEEP_POINTS)),
    );
    sweep.title = Some(title);
    sweep.diagnostics.early_stop = !options.full_length;
    if !options.continuation {
        return Ok(Box::new(sweep.validate()?));
    }
    let base = paper_run(params.with(param, from));
    let mut spec = OrbitContinuationSpec::new(base, param, from, to);
    spec.title = Some(format!(
        "Fig. {fig}: periodic orbits continued in {}, the paper's runs in grey — {}; \
         T = 3000, ICs A (•) and B (○)",
        param.symbol(),
        params.except(&[param])
    ));
    spec.sweep = Some(sweep);
    Ok(Box::new(spec.validate()?))
}

/// Fig 2's basins: (x(0), φ(0)) ∈ [−0.6, 0.6]² with the velocities of IC A.
fn basin(
    fig: &str,
    params: Params,
    options: &PresetOptions,
) -> Result<Box<dyn AnyExperiment + Send>, ExperimentError> {
    let cells = resolution(options, BASIN_CELLS);
    let mut spec =
        BasinSpec::paper_plane(paper_run(params), (-0.6, 0.6), (-0.6, 0.6), cells, cells);
    spec.diagnostics.early_stop = !options.full_length;
    spec.title = Some(format!(
        "Fig. {fig}: basins of attraction in the plane (x(0), φ(0)) — {params}; \
         T = 3000; ẋ(0) = 0.04, dφ/dt(0) = 0.02 (those of IC A)"
    ));
    Ok(Box::new(spec.validate()?))
}

/// A time series from IC A to `t_end`, sampled every 0.1 from `from` on.
fn time_series(
    fig: &str,
    params: Params,
    (t_end, from): (f64, f64),
    what: &str,
) -> Result<Box<dyn AnyExperiment + Send>, ExperimentError> {
    let run = RunSpec {
        t_end,
        ..paper_run(params)
    };
    let mut spec = TimeSeriesSpec::new(run, 0.1);
    spec.record_from = from;
    spec.title = Some(format!("Fig. {fig}: {what} — {params}; IC A, T = {t_end}"));
    Ok(Box::new(spec.validate()?))
}

/// Fig 8's stroboscopic bifurcation diagram over f1 ∈ [0, 0.03].
fn bifurcation_diagram(
    fig: &str,
    params: Params,
    options: &PresetOptions,
) -> Result<Box<dyn AnyExperiment + Send>, ExperimentError> {
    let mut spec = BifurcationSpec::new(
        paper_run(params),
        ParamRange::new(F1, 0.0, 0.03, resolution(options, BIFURCATION_POINTS)),
    );
    spec.early_stop = !options.full_length;
    spec.title = Some(format!(
        "Fig. {fig}: stroboscopic x and φ vs f₁ (t = k·2π/Ω) — {}; IC A, T = 3000",
        params.except(&[F1])
    ));
    Ok(Box::new(spec.validate()?))
}

/// Fig 9's family: a2 against c1 ∈ [0.001, 0.05] from IC A, a sweep per forcing `f1`.
fn sweep_family(
    fig: &str,
    params: Params,
    f1: &[f64],
    options: &PresetOptions,
) -> Result<Box<dyn AnyExperiment + Send>, ExperimentError> {
    let members = f1
        .iter()
        .map(|&f1| {
            let mut s = SweepSpec::new(
                paper_run(params.with(F1, f1)),
                ParamRange::new(C1, 0.001, 0.05, resolution(options, FAMILY_POINTS)),
            );
            s.ics = vec![NamedIc::new(format!("A {F1}={f1}"), IC_A)];
            s.diagnostics.early_stop = !options.full_length;
            (f1, s)
        })
        .collect();
    let family = SweepFamilySpec {
        family: F1,
        members,
        title: format!(
            "Fig. {fig}: a₂ vs c₁ for several f₁ — ω₂ = 0.51, Ω = {}, c₂ = {}; ω₁ = 1, \
             f₂ = 0, T = 3000, IC A",
            params.omega, params.c2
        ),
    };
    Ok(Box::new(family.validate()?))
}

/// The panel's resolution: `options`' if given, else the panel's own `default`.
fn resolution(options: &PresetOptions, default: usize) -> usize {
    options.resolution.unwrap_or(default)
}
