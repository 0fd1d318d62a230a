//! The recordings of the theory: `theory/<branch>/<n>/a1` and `…/a2`, the `n`-th stretch of a
//! branch along which it keeps its stability (named e.g. `coupled-upper, stable`; unstable
//! ones thinner and lighter), on the parameter's timeline; `theory/bifurcations/a1`, `…/a2`,
//! a point each; `theory/table`, the bifurcations as a markdown table. `--simulate`'s:
//! `envelope/model/a1`, `…/a2` and `envelope/theory/a1`, `…/a2` on `t`.

use super::Stretch;
use super::{EnvelopeResult, TheoryResult};
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::logger::TIME;
use crate::recording::results::{
    bifurcation_points, branch_stretch, parameter_timeline, series_view, time_series,
};
use crate::recording::Record;
use rerun::{RecordingStream, RecordingStreamResult};

impl Record for TheoryResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_theory(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        theory_layout(self)
    }
}

impl Record for EnvelopeResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        log_envelope(rec, self)
    }

    fn layout(&self) -> ExperimentLayout {
        let each = |what: &str| {
            [
                format!("envelope/model/{what}"),
                format!("envelope/theory/{what}"),
            ]
        };
        ExperimentLayout {
            timeline: TIME.to_owned(),
            views: vec![
                series_view(
                    "Pitch amplitude |X|: the model and the slow flow",
                    &each("a1"),
                ),
                series_view(
                    "Roll amplitude |Y|: the model and the slow flow",
                    &each("a2"),
                ),
            ],
        }
    }
}

/// The theory's stretches as recorded: `(entity, name, stretch)`, the `n`-th stretch of a
/// branch at `theory/<branch>/<n>`, named by its branch and stability.
fn stretches(r: &TheoryResult) -> Vec<(String, String, Stretch)> {
    let mut counts = std::collections::HashMap::new();
    r.stretches()
        .into_iter()
        .map(|stretch| {
            let n = counts.entry(stretch.branch).or_insert(0);
            let entity = format!("theory/{}/{n}", stretch.branch);
            *n += 1;
            let stability = if stretch.stable { "stable" } else { "unstable" };
            (entity, format!("{}, {stability}", stretch.branch), stretch)
        })
        .collect()
}

fn log_theory(rec: &RecordingStream, r: &TheoryResult) -> RecordingStreamResult<()> {
    let param = r.spec.range.param;
    for (entity, name, stretch) in stretches(r) {
        let style = (name.as_str(), stretch.branch.model_period(), stretch.stable);
        branch_stretch(rec, &entity, style, param, &stretch.points)?;
    }
    let points: Vec<(f64, f64, f64)> = r
        .bifurcations
        .iter()
        .map(|b| (b.value, b.a1, b.a2))
        .collect();
    bifurcation_points(rec, "theory/bifurcations", param, &points)?;
    let sym = param.symbol();
    let mut table = format!(
        "# Bifurcations of the slow flow\n\n| kind | {sym} | branch | a1 | a2 |\n|---|---|---|---|---|\n"
    );
    for b in &r.bifurcations {
        table.push_str(&format!(
            "| {} | {:.7} | {} | {:.5} | {:.5} |\n",
            b.kind, b.value, b.branch, b.a1, b.a2
        ));
    }
    rec.log_static(
        "theory/table",
        &rerun::TextDocument::new(table).with_media_type(rerun::MediaType::markdown()),
    )
}

fn theory_layout(r: &TheoryResult) -> ExperimentLayout {
    let param = r.spec.range.param;
    let all = stretches(r);
    let each = |what: &str| -> Vec<String> {
        all.iter()
            .map(|(entity, ..)| format!("{entity}/{what}"))
            .chain([format!("theory/bifurcations/{what}")])
            .collect()
    };
    let against = parameter_timeline(param);
    ExperimentLayout {
        timeline: against.to_string(),
        views: vec![
            series_view(
                &format!("a1 of the slow flow's fixed points against {against}"),
                &each("a1"),
            ),
            series_view(
                &format!("a2 of the slow flow's fixed points against {against}"),
                &each("a2"),
            ),
            ExperimentView::Document {
                name: "Bifurcations".to_owned(),
                origin: "theory/table".to_owned(),
            },
        ],
    }
}

fn log_envelope(rec: &RecordingStream, r: &EnvelopeResult) -> RecordingStreamResult<()> {
    let model_colour = crate::palette::period(1);
    for (who, name, [red, green, blue]) in [
        ("model", "the model", model_colour),
        ("theory", "the slow flow", [0, 0, 0]),
    ] {
        let amplitudes: Vec<(f64, f64, f64)> = if who == "model" {
            r.model_amplitudes().collect()
        } else {
            r.theory_amplitudes().collect()
        };
        for what in ["a1", "a2"] {
            let path = format!("envelope/{who}/{what}");
            rec.log_static(
                path.as_str(),
                &rerun::SeriesLines::new()
                    .with_names([name])
                    .with_colors([rerun::Color::from_rgb(red, green, blue)]),
            )?;
            let series: Vec<(f64, f64)> = amplitudes
                .iter()
                .map(|&(t, a1, a2)| (t, if what == "a1" { a1 } else { a2 }))
                .collect();
            time_series(rec, &path, &series)?;
        }
    }
    Ok(())
}
