//! The recording of a continuation of periodic orbits: `continuation/branch<b>/<n>/a1` and
//! `…/a2`, the `n`-th stretch of branch `b` along which the parameter moves one way and the
//! stability stays the same (named e.g. `branch 1, period 2, stable`; unstable stretches drawn
//! thinner and lighter), on the parameter's timeline; `continuation/bifurcations/a1` and
//! `…/a2`, one point per bifurcation; `continuation/table`, a markdown table of the
//! bifurcations; with a sweep beside it, the sweep's curves as a sweep's recording has them.

use super::OrbitContinuationResult;
use crate::experiments::sweep::recording::log_sweep;
use crate::experiments::sweep::SweepResult;
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::results::{
    bifurcation_points, branch_stretch, parameter_timeline, series_view,
};
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for OrbitContinuationResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_orbit_continuation(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        orbit_continuation_layout(self)
    }
}

/// The stretches of a branch logged as one series each: `(entity, name, stable, points)`,
/// the parameter moving one way and the stability the same along each (a series is drawn in
/// the order of its timeline).
fn continuation_stretches(r: &OrbitContinuationResult) -> Vec<(String, String, bool, Vec<usize>)> {
    let mut out = Vec::new();
    for b in r.branches() {
        let stable = |i: usize| b.points[i].orbit.stable();
        let mut stretches: Vec<Vec<usize>> = Vec::new();
        let mut current = vec![0];
        for i in 1..b.points.len() {
            let last = current[current.len() - 1];
            let changed = stable(last) != stable(i);
            let turned = current.len() >= 2 && {
                let before = b.points[current[current.len() - 2]].value;
                let (at, next) = (b.points[last].value, b.points[i].value);
                (next - at) * (at - before) < 0.0
            };
            if changed || turned {
                stretches.push(std::mem::replace(&mut current, vec![last]));
            }
            current.push(i);
        }
        stretches.push(current);
        for (n, stretch) in stretches.into_iter().enumerate() {
            if stretch.is_empty() || b.points.is_empty() {
                continue;
            }
            let here = stable(stretch[stretch.len() - 1]);
            out.push((
                format!("continuation/branch{}/{n}", b.id),
                format!(
                    "branch {}, period {}, {}",
                    b.id,
                    b.period,
                    if here { "stable" } else { "unstable" }
                ),
                here,
                stretch,
            ));
        }
    }
    out
}

/// Logs a continuation's branches and bifurcations on the parameter's timeline.
fn log_orbit_continuation(
    rec: &RecordingStream,
    r: &OrbitContinuationResult,
) -> RecordingStreamResult<()> {
    let timeline = r.spec.param;
    for (entity, name, stable, indices) in continuation_stretches(r) {
        let branch: usize = entity["continuation/branch".len()..]
            .split('/')
            .next()
            .and_then(|id| id.parse().ok())
            .unwrap_or(0);
        let b = &r.branches()[branch];
        let points: Vec<(f64, f64, f64)> = indices
            .iter()
            .map(|&i| {
                let p = &b.points[i];
                (p.value, p.orbit.a1, p.orbit.a2)
            })
            .collect();
        branch_stretch(rec, &entity, (&name, b.period, stable), timeline, &points)?;
    }
    let points: Vec<(f64, f64, f64)> = r
        .bifurcations()
        .iter()
        .map(|f| (f.value, f.orbit.a1, f.orbit.a2))
        .collect();
    bifurcation_points(rec, "continuation/bifurcations", timeline, &points)?;
    if let Some(sweep) = &r.sweep {
        log_sweep(rec, sweep, "")?;
    }
    let sym = r.spec.param.symbol();
    let mut table = format!(
        "# Bifurcations\n\n| # | kind | {sym} | branch | period | a2 | multipliers |\n|---|---|---|---|---|---|---|\n"
    );
    for (i, f) in r.bifurcations().iter().enumerate() {
        let ms: Vec<String> = f
            .orbit
            .multipliers
            .iter()
            .map(|m| format!("{:.4}{:+.4}i", m.re, m.im))
            .collect();
        table.push_str(&format!(
            "| {i} | {} | {:.7} | {} | {} | {:.4} | {} |\n",
            f.kind,
            f.value,
            f.branch,
            f.period,
            f.orbit.a2,
            ms.join(", ")
        ));
    }
    table.push_str(&format!("\n```\n{}```\n", r.summary()));
    rec.log_static(
        "continuation/table",
        &rerun::TextDocument::new(table).with_media_type(rerun::MediaType::markdown()),
    )
}

/// The layout of a continuation: a1 and a2 of every branch against the parameter, and the
/// table of bifurcations.
fn orbit_continuation_layout(r: &OrbitContinuationResult) -> ExperimentLayout {
    let param = r.spec.param;
    let stretches = continuation_stretches(r);
    let labels = r
        .sweep
        .as_ref()
        .map(SweepResult::labels)
        .unwrap_or_default();
    let each = |what: &str| -> Vec<String> {
        stretches
            .iter()
            .map(|(entity, ..)| format!("{entity}/{what}"))
            .chain([format!("continuation/bifurcations/{what}")])
            .chain(labels.iter().map(|label| format!("sweep/{label}/{what}")))
            .collect()
    };
    ExperimentLayout {
        timeline: parameter_timeline(param).to_string(),
        views: vec![
            series_view(
                &format!(
                    "a1 of the periodic orbits against {}",
                    parameter_timeline(param)
                ),
                &each("a1"),
            ),
            series_view(
                &format!(
                    "a2 of the periodic orbits against {}",
                    parameter_timeline(param)
                ),
                &each("a2"),
            ),
            ExperimentView::Document {
                name: "Bifurcations".to_owned(),
                origin: "continuation/table".to_owned(),
            },
        ],
    }
}
