//! The recording of a transient study: `transient/survival/<δ>`, ln P(τ > t) at each distance
//! as scalars on `t` (model time, as a run's), `transient/fit/<δ>` the exponential fitted to
//! its tail, [`SADDLE`] the saddle's points, and `transient/table`, a markdown table of the
//! escape rates and the attractors. With the ensemble's cloud ([`stream_with_cloud`]):
//! [`CLOUD`] and [`CLOUD_3D`], every trajectory's point at each section on the [`SECTION`]
//! timeline (and on `t`), and [`IN_TRANSIENT`], the share still in its transient.

use super::{
    attractor_colour, Attractor, CloudPoint, CloudWatcher, MapCell, Trajectory, Transient,
    TransientResult,
};
use crate::experiments::live::Watchable;
use crate::experiments::shard::Divisible;
use crate::experiments::ExperimentResult;
use crate::model::{PHI, PHI_DOT, X};
use crate::recording::blueprint::send_experiment_layout;
use crate::recording::blueprint::{ExperimentLayout, ExperimentView};
use crate::recording::logger::TIME;
use crate::recording::results::{
    attractor_map, log_cell_labels, series_view, short, time_series, MAX_LABELLED_CELLS,
};
use crate::recording::results::{completeness_status, log_running, log_summary};
use crate::recording::Record;
use crate::work::number;
use crate::work::Control;
use rerun::{RecordingStream, RecordingStreamResult};

/// The sprinkler's sample of the saddle: points (x, φ) at the saddle's time, coloured by the
/// attractor each trajectory ends on.
pub const SADDLE: &str = "transient/saddle";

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
            time_series(rec, &path, &points)?;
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
                    time_series(rec, &path, &fit)?;
                }
            }
        }
        let saddle = &self.saddle;
        if !saddle.points.is_empty() {
            let attractor: std::collections::HashMap<usize, usize> = self
                .trajectories
                .iter()
                .zip(&self.attractor_of)
                .map(|((i, _), &a)| (*i, a))
                .collect();
            rec.log_static(
                SADDLE,
                &rerun::Points2D::new(
                    saddle
                        .points
                        .iter()
                        .map(|(_, y)| (y[X] as f32, y[PHI] as f32)),
                )
                .with_colors(saddle.points.iter().map(|(i, _)| {
                    let [r, g, b] = on_dark(attractor_colour(&self.attractors, attractor[i]));
                    rerun::Color::from_rgb(r, g, b)
                }))
                .with_radii([rerun::Radius::new_ui_points(2.0)]),
            )?;
        }
        log_maps(rec, self)?;
        rec.log_static(
            "transient/table",
            &rerun::TextDocument::new(table(self)).with_media_type(rerun::MediaType::markdown()),
        )
    }

    fn layout(&self) -> ExperimentLayout {
        let entities: Vec<String> = vec!["transient/survival/**".into(), "transient/fit/**".into()];
        let maps = self.plane().map(|_| {
            [
                ExperimentView::Spatial2D {
                    name: "the attractor each initial condition ends on".to_owned(),
                    origin: MAP.to_owned(),
                },
                ExperimentView::Spatial2D {
                    name: format!(
                        "lifetime τ at δ = {} (0 … t_end, dark: censored)",
                        self.spec.deltas[0]
                    ),
                    origin: LIFETIMES.to_owned(),
                },
            ]
        });
        ExperimentLayout {
            timeline: TIME.to_owned(),
            views: maps
                .into_iter()
                .flatten()
                .chain([
                    series_view(
                        "ln P(τ > t): the trajectories still transient at t",
                        &entities,
                    ),
                    ExperimentView::Spatial2D {
                        name: format!(
                            "the saddle in (x, φ) at t = {:.0} (y down)",
                            self.saddle.time
                        ),
                        origin: SADDLE.to_owned(),
                    },
                    ExperimentView::Document {
                        name: "Escape rates and attractors".to_owned(),
                        origin: "transient/table".to_owned(),
                    },
                ])
                .collect(),
        }
    }
}

/// A plane study's map of attractors: a segmentation image (one pixel per cell, v up), its
/// annotation context naming and colouring the attractors, its cells as labelled points.
pub const MAP: &str = "transient/map";

/// A plane study's map of lifetimes at the largest δ: an RGB heat map from 0 to `t_end`,
/// censored cells dark, with its cells as labelled points.
pub const LIFETIMES: &str = "transient/lifetime";

/// The colour of a censored cell in the lifetime map.
const CENSORED: [u8; 3] = [40, 40, 40];

/// A plane study's two maps (nothing for another ensemble).
fn log_maps(rec: &RecordingStream, r: &TransientResult) -> RecordingStreamResult<()> {
    let Some((u, v)) = r.plane() else {
        return Ok(());
    };
    let (width, height) = (u.points, v.points);
    let t_end = r.spec.base.t_end;
    let heat_of =
        |lifetime: Option<f64>| lifetime.map_or(CENSORED, |tau| crate::palette::heat(tau / t_end));
    let cells = r.cells();
    let mut heat = vec![255u8; 3 * width * height];
    for c in &cells {
        // Row 0 of the image is the top: the largest v.
        let pixel = (height - 1 - c.j) * width + c.i;
        heat[3 * pixel..3 * pixel + 3].copy_from_slice(&heat_of(c.lifetime));
    }
    let (map, annotations) = attractor_map(
        (width, height),
        cells.iter().map(|c| ((c.i, c.j), c.attractor)),
        r.attractors.iter().map(|a| {
            let label = format!("#{} {}", a.id, a.description);
            (a.id, label, attractor_colour(&r.attractors, a.id))
        }),
    );
    rec.log_static(MAP, &annotations)?;
    rec.log_static(format!("{MAP}/attractor"), &map)?;
    rec.log_static(
        format!("{LIFETIMES}/map"),
        &rerun::Image::from_rgb24(heat, [width as u32, height as u32]),
    )?;
    let (un, vn) = (u.name(), v.name());
    let (us, vs) = (u.values(), v.values());
    // The cells in the order of the trajectories present.
    let label = |c: &MapCell, t: &Trajectory| {
        let taus: Vec<String> = r
            .spec
            .deltas
            .iter()
            .zip(&t.lifetimes)
            .map(|(d, tau)| match tau {
                Some(tau) => format!("τ({d}) = {tau:.0}"),
                None => format!("τ({d}) > {t_end} (censored)"),
            })
            .collect();
        format!(
            "{un} = {}, {vn} = {}: #{} {}; {}",
            short(us[c.i]),
            short(vs[c.j]),
            c.attractor,
            r.attractors[c.attractor].description,
            taus.join(", ")
        )
    };
    let of_cells = |colour: &dyn Fn(&MapCell) -> [u8; 3]| {
        cells
            .iter()
            .zip(&r.trajectories)
            .map(|(c, (_, t))| ((c.i, c.j), colour(c), label(c, t)))
            .collect::<Vec<_>>()
    };
    if width * height <= MAX_LABELLED_CELLS {
        let attractors = of_cells(&|c| attractor_colour(&r.attractors, c.attractor));
        log_cell_labels(
            rec,
            &format!("{MAP}/cells"),
            (width, height),
            attractors.into_iter(),
        )?;
        let lifetimes = of_cells(&|c| heat_of(c.lifetime));
        log_cell_labels(
            rec,
            &format!("{LIFETIMES}/cells"),
            (width, height),
            lifetimes.into_iter(),
        )?;
    }
    Ok(())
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

/// The ensemble's cloud in the stroboscopic section: every running trajectory's (x, φ) at
/// each section, white while in its transient, in its attractor's colour once within the
/// largest δ of it.
pub const CLOUD: &str = "transient/cloud/section";

/// The cloud in (x, φ, φ̇).
pub const CLOUD_3D: &str = "transient/cloud/space";

/// The share of the trajectories present still in their transient (farther than the largest
/// δ from their attractor, not capsized) at each section: the survival as it grows.
pub const IN_TRANSIENT: &str = "transient/in_transient";

/// The sequence timeline of the cloud: the section index k (t = k·2π/Ω).
pub const SECTION: &str = "section";

/// An attractor's colour lightened to show as points on the viewer's dark background.
fn on_dark(colour: [u8; 3]) -> [u8; 3] {
    colour.map(|c| c + ((255 - c) as f32 * 0.35) as u8)
}

/// The colour of a point still in its transient.
const IN_TRANSIT: [u8; 3] = [240, 240, 240];

/// Streams the ensemble's cloud to a recording as the study runs
/// ([`super::CloudWatcher`], implemented here): the points in columns, one batch per section.
struct CloudLogger<'a> {
    rec: &'a RecordingStream,
    colours: Vec<[u8; 3]>,
    warn: &'a mut dyn FnMut(rerun::RecordingStreamError),
}

impl CloudLogger<'_> {
    fn log(
        &mut self,
        k: u64,
        t: f64,
        points: &[CloudPoint],
        present: usize,
    ) -> RecordingStreamResult<()> {
        let rec = self.rec;
        rec.set_time_sequence(SECTION, k as i64);
        rec.set_duration_secs(TIME, t);
        let colours: Vec<rerun::Color> = points
            .iter()
            .map(|p| {
                let [r, g, b] = p.settled_on.map_or(IN_TRANSIT, |a| self.colours[a]);
                rerun::Color::from_rgb(r, g, b)
            })
            .collect();
        rec.log(
            CLOUD,
            &rerun::Points2D::new(
                points
                    .iter()
                    .map(|p| (p.state[X] as f32, p.state[PHI] as f32)),
            )
            .with_colors(colours.iter().copied())
            .with_radii([rerun::Radius::new_ui_points(2.0)]),
        )?;
        rec.log(
            CLOUD_3D,
            &rerun::Points3D::new(points.iter().map(|p| {
                (
                    p.state[X] as f32,
                    p.state[PHI] as f32,
                    p.state[PHI_DOT] as f32,
                )
            }))
            .with_colors(colours)
            .with_radii([rerun::Radius::new_ui_points(2.0)]),
        )?;
        let transient = points.iter().filter(|p| p.settled_on.is_none()).count();
        rec.log(
            IN_TRANSIENT,
            &rerun::Scalars::single(transient as f64 / present.max(1) as f64),
        )?;
        rec.reset_time();
        Ok(())
    }
}

impl CloudWatcher for CloudLogger<'_> {
    fn attractors(&mut self, attractors: &[Attractor]) {
        self.colours = (0..attractors.len())
            .map(|id| on_dark(attractor_colour(attractors, id)))
            .collect();
    }

    fn section(&mut self, k: u64, t: f64, points: &[CloudPoint], present: usize) {
        if let Err(e) = self.log(k, t, points, present) {
            (self.warn)(e);
        }
    }
}

/// The views of the cloud, before a study's own.
fn cloud_views(study: &Transient) -> Vec<ExperimentView> {
    vec![
        ExperimentView::Spatial2D {
            name: "the ensemble in (x, φ) at the section (y down; white: in its transient)"
                .to_owned(),
            origin: CLOUD.to_owned(),
        },
        ExperimentView::Spatial3D {
            name: "the ensemble in (x, φ, φ̇)".to_owned(),
            origin: CLOUD_3D.to_owned(),
        },
        series_view(
            &format!(
                "share still in its transient (farther than δ = {} from its attractor)",
                study.spec().deltas[0]
            ),
            &[IN_TRANSIENT.to_owned()],
        ),
    ]
}

/// Runs `study` with its ensemble's cloud streamed to `rec` every `every` sections
/// ([`Transient::run_with_cloud`]), after the layout (the cloud's views, then the study's),
/// and then the whole result with its summary. What the stream refuses goes to `warn`.
pub fn stream_with_cloud(
    study: &Transient,
    rec: &RecordingStream,
    ctl: Control,
    every: u64,
    warn: &mut dyn FnMut(rerun::RecordingStreamError),
) -> TransientResult {
    let title = study.title();
    let send_layout = |result: &TransientResult| {
        let mut layout = result.layout();
        let mut views = cloud_views(study);
        views.append(&mut layout.views);
        layout.views = views;
        send_experiment_layout(rec, &layout)
    };
    let empty = study.assemble(&mut std::iter::repeat_with(|| None).take(study.units()));
    if let Err(e) = send_layout(&empty).and_then(|()| log_running(rec, &title, "running")) {
        warn(e);
    }
    let mut logger = CloudLogger {
        rec,
        colours: Vec::new(),
        warn,
    };
    let result = study.run_with_cloud(ctl, every, &mut logger);
    let shown = send_layout(&result)
        .and_then(|()| {
            log_summary(
                rec,
                &result.title(),
                &completeness_status(result.completeness()),
            )
        })
        .and_then(|()| result.record(rec));
    if let Err(e) = shown {
        (logger.warn)(e);
    }
    result
}
