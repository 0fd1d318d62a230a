//! The recording of a transient study: `transient/survival/<δ>`, ln P(τ > t) at each distance
//! as scalars on `t` (model time, as a run's), `transient/fit/<δ>` the exponential fitted to
//! its tail, and `transient/table`, a markdown table of the escape rates and the attractors.

use super::TransientResult;
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::logger::{time_to_nanos, TIME};
use crate::recording::results::series_view;
use crate::recording::Record;
use crate::work::number;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

impl Record for TransientResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        for at in &self.distances {
            let points: Vec<(f64, f64)> = at
                .survival
                .iter()
                .filter(|s| s.survival > 0.0)
                .map(|s| (s.time, s.survival.ln()))
                .collect();
            let path = format!("transient/survival/{}", number(at.delta));
            rec.log_static(
                path.as_str(),
                &rerun::SeriesLines::new().with_names([format!("ln P(τ > t), δ = {}", at.delta)]),
            )?;
            log_against_time(rec, &path, &points)?;
            if let Some(e) = &at.escape {
                let start = super::statistics::survival_at(&at.survival, e.tail_from);
                if start > 0.0 {
                    let t_end = self.spec.base.t_end;
                    let fit = [
                        (e.tail_from, start.ln()),
                        (t_end, start.ln() - e.kappa * (t_end - e.tail_from)),
                    ];
                    let path = format!("transient/fit/{}", number(at.delta));
                    rec.log_static(
                        path.as_str(),
                        &rerun::SeriesLines::new()
                            .with_names([format!("fit, δ = {}: κ = {:.3e}", at.delta, e.kappa)])
                            .with_widths([1.0]),
                    )?;
                    log_against_time(rec, &path, &fit)?;
                }
            }
        }
        rec.log_static(
            "transient/table",
            &rerun::TextDocument::new(table(self)).with_media_type(rerun::MediaType::markdown()),
        )
    }

    fn layout(&self) -> ExperimentLayout {
        let entities: Vec<String> = vec!["transient/survival/**".into(), "transient/fit/**".into()];
        ExperimentLayout {
            timeline: TIME.to_owned(),
            views: vec![
                series_view(
                    "ln P(τ > t): the trajectories still transient at t",
                    &entities,
                ),
                ExperimentView::Document {
                    name: "Escape rates and attractors".to_owned(),
                    origin: "transient/table".to_owned(),
                },
            ],
        }
    }
}

/// Scalars `(t, y)` at `path` on the `t` timeline.
fn log_against_time(
    rec: &RecordingStream,
    path: &str,
    points: &[(f64, f64)],
) -> RecordingStreamResult<()> {
    if points.is_empty() {
        return Ok(());
    }
    rec.send_columns(
        path,
        [TimeColumn::new_duration_nanos(
            TIME,
            points.iter().map(|&(t, _)| time_to_nanos(t)),
        )],
        rerun::Scalars::new(points.iter().map(|&(_, y)| y)).columns_of_unit_batches()?,
    )
}

/// The escape rates and the attractors, as markdown.
fn table(r: &TransientResult) -> String {
    let mut text = String::from(
        "# Escape rates\n\n| δ | settled | censored | κ | 95 % | tail from | halves | KS p | median |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for d in &r.distances {
        match &d.escape {
            Some(e) => text.push_str(&format!(
                "| {} | {} | {} | {:.3e} | {:.3e} … {:.3e} | {:.0} | {:.3e} / {:.3e} | {:.2} | {:.0} |\n",
                d.delta,
                d.events,
                d.censored,
                e.kappa,
                e.kappa_interval[0],
                e.kappa_interval[1],
                e.tail_from,
                e.kappa_halves[0],
                e.kappa_halves[1],
                e.ks_p_value,
                e.median
            )),
            None => text.push_str(&format!(
                "| {} | {} | {} | too few in the tail | | | | | |\n",
                d.delta, d.events, d.censored
            )),
        }
    }
    text.push_str(
        "\n# Attractors\n\n| id | attractor | trajectories | share |\n|---|---|---|---|\n",
    );
    for a in &r.attractors {
        text.push_str(&format!(
            "| {} | {} | {} | {:.1} % |\n",
            a.id,
            a.description,
            a.trajectories,
            100.0 * a.share
        ));
    }
    text
}
