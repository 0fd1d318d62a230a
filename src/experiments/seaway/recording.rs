//! The recording of a seaway study: `seaway/survival`, P(no failure by t) on `t` (model time,
//! as a run's), its Greenwood band `seaway/survival_lo` and `seaway/survival_hi`, and
//! `seaway/table`, a markdown table of the probability of a failure by each exposure time with
//! its intervals, of the upcrossing rates, the tail rate and the self-check (each realisation's
//! numbers are in the CSV).

use super::SeawayResult;
use crate::experiments::ExperimentResult;
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::logger::TIME;
use crate::recording::results::{series_view, time_series};
use crate::recording::Record;
use crate::work::number;
use rerun::{RecordingStream, RecordingStreamResult};

/// The survival function, P(no failure by t).
pub const SURVIVAL: &str = "seaway/survival";
/// The survival's band of ±1.96 Greenwood standard errors, below and above.
pub const SURVIVAL_BAND: [&str; 2] = ["seaway/survival_lo", "seaway/survival_hi"];

/// The survival and its band are staircases: logged without the viewer's aggregation of the
/// points under one pixel, which would average the two sides of a step into a saw.
impl Record for SeawayResult {
    fn record(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        rec.log_static(
            SURVIVAL,
            &rerun::SeriesLines::new()
                .with_names(["P(no failure by t)"])
                .with_aggregation_policy(rerun::components::AggregationPolicy::Off),
        )?;
        time_series(
            rec,
            SURVIVAL,
            &self.survival_staircase(|p| Some(p.step.survival)),
        )?;
        for (path, side) in SURVIVAL_BAND.into_iter().zip([-1.0, 1.0]) {
            rec.log_static(
                path,
                &rerun::SeriesLines::new()
                    .with_names([if side < 0.0 { "−1.96 SE" } else { "+1.96 SE" }])
                    .with_widths([0.5])
                    .with_aggregation_policy(rerun::components::AggregationPolicy::Off),
            )?;
            time_series(rec, path, &self.survival_band(side))?;
        }
        rec.log_static(
            "seaway/table",
            &rerun::TextDocument::new(table(self)).with_media_type(rerun::MediaType::markdown()),
        )
    }

    fn layout(&self) -> ExperimentLayout {
        let mut survival = vec![SURVIVAL.to_owned()];
        survival.extend(SURVIVAL_BAND.map(str::to_owned));
        ExperimentLayout {
            timeline: TIME.to_owned(),
            views: vec![
                series_view("P(no failure by t), with ±1.96 Greenwood SE", &survival),
                ExperimentView::Document {
                    name: "the probability of a failure".to_owned(),
                    origin: "seaway/table".to_owned(),
                },
            ],
        }
    }
}

/// The exposures as a markdown table, under the title.
fn table(r: &SeawayResult) -> String {
    let c = number(r.spec.confidence * 100.0);
    let mut text = format!(
        "# {}\n\nThe band keeps {:.6} of the sea state's m0; {} of {} realisations.\n\n\
         | exposure T | failures k | observed n | k/n | Wilson {c} % | Clopper–Pearson {c} % |\n\
         |---|---|---|---|---|---|\n",
        r.title(),
        r.band_share,
        r.completeness.present,
        r.completeness.planned,
    );
    for e in &r.exposures {
        let interval = |i: Option<super::Interval>| {
            i.map_or("–".to_owned(), |i| format!("[{:.4}, {:.4}]", i.lo, i.hi))
        };
        text.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            number(e.time),
            e.failures,
            e.observed,
            e.probability.map_or("–".to_owned(), |p| format!("{p:.4}")),
            interval(e.wilson),
            interval(e.clopper_pearson)
        ));
    }
    if !r.upcrossings.is_empty() {
        text.push_str(&format!(
            "\nUpcrossings of |φ| from t = {}, all realisations together:\n\n\
             | level | upcrossings | over time | rate | standard error |\n|---|---|---|---|---|\n",
            number(r.spec.spin_up)
        ));
        for u in &r.upcrossings {
            text.push_str(&format!(
                "| {}° | {} | {} | {} | {} |\n",
                number(u.level_degrees),
                u.count,
                number(u.time),
                u.rate.map_or("–".to_owned(), |v| format!("{v:.4e}")),
                u.standard_error
                    .map_or("–".to_owned(), |v| format!("{v:.2e}"))
            ));
        }
    }
    text.push('\n');
    text.push_str(&r.tail_report());
    if let Some(check) = &r.self_check {
        text.push_str(&format!(
            "\nSelf-check on the no-roll plane, {} realisations{}:\n\n\
             | quantity | ensemble | standard error | closed form | z | relative difference |\n\
             |---|---|---|---|---|---|\n",
            check.realisations,
            if check.passed() {
                ""
            } else {
                " — **FAILED**"
            }
        ));
        for (name, q) in check.quantities() {
            text.push_str(&format!(
                "| {name} | {:.5e} | {} | {:.5e} | {} | {:+.3} % |\n",
                q.ensemble,
                q.standard_error
                    .map_or("–".to_owned(), |v| format!("{v:.2e}")),
                q.expected,
                q.z().map_or("–".to_owned(), |z| format!("{z:+.2}")),
                100.0 * q.relative_difference()
            ));
        }
    }
    text
}
