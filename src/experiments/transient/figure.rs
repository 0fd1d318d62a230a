//! The figure of a transient study: on a plane, first the maps of the attractor each initial
//! condition ends on and of its lifetime; then the survival ln P(τ > t) at every δ with the exponential
//! fitted to its tail (dashed) on top; below, the lifetimes' histogram at the reference δ and
//! the escape rate κ against δ with its bootstrap interval, beside the decay rates |μ| of the
//! attractors' orbits (a κ that follows |μ| measures the linear approach, not a saddle); the
//! sprinkler's sample of the saddle in (x, φ), and each trajectory's finite-time Lyapunov
//! exponent over its transient against its lifetime, beside the orbits' Floquet rates.

use super::{AtDistance, TransientResult};
use crate::experiments::basin::{coordinate_symbol, Axis};
use crate::experiments::ExperimentResult;
use crate::figures::plot::{
    colour_bar, font, incomplete_note, legend, padded, panel, range_of, rgb, tick, title, Line,
    Shape,
};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use crate::model::{PHI, X};
use plotters::prelude::*;

impl Draw for TransientResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        let height = 1600
            + if self.plane().is_some() {
                MAPS_HEIGHT
            } else {
                0
            };
        render(WIDTH, height, |root| draw_transient_on(root, self, &title))
    }
}

/// The colours of the distances, largest δ first.
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 90, 180),
    RGBColor(30, 150, 60),
    RGBColor(240, 140, 0),
    RGBColor(215, 40, 40),
    RGBColor(130, 60, 170),
    RGBColor(0, 0, 0),
];

fn colour(d: usize) -> RGBColor {
    COLOURS[d % COLOURS.len()]
}

fn draw_transient_on(root: &Area, result: &TransientResult, title_text: &str) -> DrawResult {
    root.fill(&WHITE)?;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let rest = match result.plane() {
        Some(_) => {
            let (_, h) = rest.dim_in_pixel();
            let (maps, rest) = rest.split_vertically(MAPS_HEIGHT.min(h / 2));
            draw_maps(&maps, result)?;
            rest
        }
        None => rest,
    };
    let (_, h) = rest.dim_in_pixel();
    let (top, bottom) = rest.split_vertically(h * 2 / 5);
    let (survival, leg) = top.split_vertically(h * 2 / 5 - 60);
    draw_survival(&survival, result)?;
    let entries: Vec<(Shape, RGBColor, String)> = result
        .distances
        .iter()
        .enumerate()
        .map(|(d, at)| (Shape::Block, colour(d), format!("δ = {}", at.delta)))
        .chain([(
            Shape::Block,
            RGBColor(150, 150, 150),
            "dashed: e^(−κ t) fitted to the tail".to_owned(),
        )])
        .collect();
    legend(&leg, &entries)?;
    let panels = bottom.split_evenly((2, 2));
    draw_histogram(&panels[0], result)?;
    draw_rates(&panels[1], result)?;
    draw_saddle(&panels[2], result)?;
    draw_exponents(&panels[3], result)
}

/// The height of a plane study's row of maps.
const MAPS_HEIGHT: u32 = 620;

/// The most attractors the map's legend lists.
const LEGEND_ATTRACTORS: usize = 5;

/// The colour of a censored cell in the lifetime map.
const CENSORED: RGBColor = RGBColor(40, 40, 40);

/// A plane study's maps side by side: the attractor each cell's trajectory ends on, and its
/// lifetime at the largest δ as a heat map (censored cells dark), with its colour bar.
fn draw_maps(area: &Area, result: &TransientResult) -> DrawResult {
    let Some((u, v)) = result.plane() else {
        return Ok(());
    };
    let cells = result.cells();
    let (w, _) = area.dim_in_pixel();
    let (labels, lifetimes) = area.split_horizontally(w / 2);
    let shown = result.attractors.len().min(LEGEND_ATTRACTORS);
    let (_, h) = labels.dim_in_pixel();
    let (labels, leg) = labels.split_vertically(h - 28 * shown as u32 - 12);
    let entries: Vec<(Shape, RGBColor, String)> = result.attractors[..shown]
        .iter()
        .map(|a| {
            let text = format!("#{} {:.1} %: {}", a.id, 100.0 * a.share, a.description);
            (Shape::Block, attractor_colour(result, a.id), text)
        })
        .collect();
    legend(&leg, &entries)?;
    let (lifetimes, bar) = lifetimes.split_horizontally(w / 2 - 90);
    let t_end = result.spec.base.t_end;
    let delta = result.spec.deltas[0];
    let censored = cells.iter().filter(|c| c.lifetime.is_none()).count();
    draw_map(
        &labels,
        (u, v),
        "the attractor each initial condition ends on",
        cells
            .iter()
            .map(|c| ((c.i, c.j), attractor_colour(result, c.attractor))),
    )?;
    draw_map(
        &lifetimes,
        (u, v),
        &format!("lifetime τ at δ = {delta} (dark: censored, {censored} cells)"),
        cells.iter().map(|c| {
            let colour = c
                .lifetime
                .map_or(CENSORED, |tau| rgb(crate::palette::heat(tau / t_end)));
            ((c.i, c.j), colour)
        }),
    )?;
    colour_bar(&bar, 0.0, t_end)
}

/// A map of the plane `(u, v)`: one coloured rectangle per cell `(i, j)`.
fn draw_map(
    area: &Area,
    (u, v): (&Axis, &Axis),
    caption: &str,
    cells: impl Iterator<Item = ((usize, usize), RGBColor)>,
) -> DrawResult {
    let (du, dv) = (u.spacing().abs(), v.spacing().abs());
    let (us, vs) = (u.values(), v.values());
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(18))
        .margin(10)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (u.from - du / 2.0)..(u.to + du / 2.0),
            (v.from - dv / 2.0)..(v.to + dv / 2.0),
        )?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(coordinate_symbol(u.coord))
        .y_desc(coordinate_symbol(v.coord))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(font(14))
        .axis_desc_style(font(20))
        .draw()?;
    chart.draw_series(cells.map(|((i, j), colour)| {
        let (cu, cv) = (us[i], vs[j]);
        Rectangle::new(
            [
                (cu - du / 2.0, cv - dv / 2.0),
                (cu + du / 2.0, cv + dv / 2.0),
            ],
            colour.filled(),
        )
    }))?;
    Ok(())
}

/// The colour of attractor `id` of `result`.
fn attractor_colour(result: &TransientResult, id: usize) -> RGBColor {
    let [r, g, b] = super::attractor_colour(&result.attractors, id);
    RGBColor(r, g, b)
}

/// The sprinkler's points of the saddle in (x, φ), coloured by the attractor each trajectory
/// ends on.
fn draw_saddle(area: &Area, result: &TransientResult) -> DrawResult {
    let saddle = &result.saddle;
    let attractor: std::collections::HashMap<usize, usize> = result
        .trajectories
        .iter()
        .zip(&result.attractor_of)
        .map(|((i, _), &a)| (*i, a))
        .collect();
    let points: Vec<((f64, f64), Shape, RGBColor, i32)> = saddle
        .points
        .iter()
        .map(|(i, y)| {
            let colour = attractor_colour(result, attractor[i]);
            ((y[X], y[PHI]), Shape::Dot, colour, 2)
        })
        .collect();
    let (xlo, xhi) = range_of(points.iter().map(|p| p.0 .0));
    let (ylo, yhi) = range_of(points.iter().map(|p| p.0 .1));
    panel(
        area,
        padded(xlo.min(-0.1), xhi.max(0.1), 0.05),
        padded(ylo.min(-0.1), yhi.max(0.1), 0.05),
        &format!(
            "x at t = {:.0}: the saddle, {} trajectories alive at t = {:.0}",
            saddle.time,
            saddle.points.len(),
            2.0 * saddle.time
        ),
        "φ",
        &points,
        &[],
    )
}

/// Each trajectory's exponent over its transient against its lifetime at the largest δ
/// (coloured by attractor), and the attractors' Floquet rates μ (dashed).
fn draw_exponents(area: &Area, result: &TransientResult) -> DrawResult {
    let t_end = result.spec.base.t_end;
    let points: Vec<((f64, f64), Shape, RGBColor, i32)> = result
        .trajectories
        .iter()
        .zip(&result.attractor_of)
        .filter_map(|((_, t), &a)| {
            let ftle = t.ftle_transient?;
            let tau = t.lifetimes[0].unwrap_or(t_end);
            Some(((tau, ftle), Shape::Dot, attractor_colour(result, a), 2))
        })
        .collect();
    let lines: Vec<Line> = result
        .attractors
        .iter()
        .filter_map(|a| {
            let rate = a.floquet_rate?;
            Some((
                vec![(0.0, rate), (t_end, rate)],
                attractor_colour(result, a.id),
                true,
            ))
        })
        .collect();
    let (ylo, yhi) = range_of(
        points
            .iter()
            .map(|p| p.0 .1)
            .chain(lines.iter().map(|l| l.0[0].1))
            .chain([0.0]),
    );
    panel(
        area,
        padded(0.0, t_end, 0.01),
        padded(ylo, yhi, 0.08),
        &format!(
            "lifetime τ at δ = {} (censored at T); dashed: orbits' μ",
            result.spec.deltas[0]
        ),
        "FTLE over the transient",
        &points,
        &lines,
    )
}

/// ln P(τ > t) at every δ, with its fitted tail.
fn draw_survival(area: &Area, result: &TransientResult) -> DrawResult {
    let t_end = result.spec.base.t_end;
    let mut lines: Vec<Line> = Vec::new();
    for (d, at) in result.distances.iter().enumerate() {
        let mut stairs = vec![(0.0, 0.0)];
        for s in at.survival.iter().filter(|s| s.survival > 0.0) {
            let last = stairs[stairs.len() - 1].1;
            stairs.push((s.time, last));
            stairs.push((s.time, s.survival.ln()));
        }
        let last = stairs[stairs.len() - 1].1;
        stairs.push((t_end, last));
        lines.push((stairs, colour(d), false));
        if let Some(e) = &at.escape {
            let start =
                crate::experiments::transient::statistics::survival_at(&at.survival, e.tail_from);
            if start > 0.0 {
                let ln0 = start.ln();
                let fit = vec![
                    (e.tail_from, ln0),
                    (t_end, ln0 - e.kappa * (t_end - e.tail_from)),
                ];
                lines.push((fit, colour(d), true));
            }
        }
    }
    let (ylo, _) = range_of(lines.iter().flat_map(|(pts, ..)| pts.iter().map(|p| p.1)));
    panel(
        area,
        padded(0.0, t_end, 0.01),
        (ylo.min(-1.0) * 1.05)..0.2,
        "t",
        "ln P(τ > t)",
        &[],
        &lines,
    )
}

/// The reference distance's lifetimes: a histogram of the events.
fn draw_histogram(area: &Area, result: &TransientResult) -> DrawResult {
    let Some(at) = reference(result) else {
        return Ok(());
    };
    let t_end = result.spec.base.t_end;
    let bins = 40usize;
    let width = t_end / bins as f64;
    let mut counts = vec![0usize; bins];
    for step in &at.survival {
        let bin = ((step.time / width) as usize).min(bins - 1);
        counts[bin] += step.events;
    }
    let mut stairs = vec![(0.0, 0.0)];
    for (k, &n) in counts.iter().enumerate() {
        stairs.push((k as f64 * width, n as f64));
        stairs.push(((k + 1) as f64 * width, n as f64));
    }
    stairs.push((t_end, 0.0));
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    panel(
        area,
        padded(0.0, t_end, 0.01),
        0.0..top * 1.08,
        &format!("lifetime τ at δ = {} ({} censored)", at.delta, at.censored),
        "trajectories",
        &[],
        &[(stairs, RGBColor(60, 60, 60), false)],
    )
}

/// The distance the histogram shows: the middle one of the spec's.
fn reference(result: &TransientResult) -> Option<&AtDistance> {
    result.distances.get(result.distances.len() / 2)
}

/// κ against log₁₀ δ with its interval, and the attractors' |μ|.
fn draw_rates(area: &Area, result: &TransientResult) -> DrawResult {
    let mut points = Vec::new();
    let mut lines: Vec<Line> = Vec::new();
    for (d, at) in result.distances.iter().enumerate() {
        let Some(e) = &at.escape else { continue };
        let x = at.delta.log10();
        points.push(((x, e.kappa), Shape::Dot, colour(d), 4));
        if e.kappa_interval.iter().all(|v| v.is_finite()) {
            lines.push((
                vec![(x, e.kappa_interval[0]), (x, e.kappa_interval[1])],
                colour(d),
                false,
            ));
        }
    }
    let xs: Vec<f64> = result.spec.deltas.iter().map(|d| d.log10()).collect();
    let (xlo, xhi) = range_of(xs.iter().copied());
    for a in &result.attractors {
        if let Some(rate) = a.floquet_rate {
            lines.push((
                vec![(xlo, -rate), (xhi, -rate)],
                RGBColor(150, 150, 150),
                true,
            ));
        }
    }
    let (_, yhi) = range_of(
        lines
            .iter()
            .flat_map(|(pts, ..)| pts.iter().map(|p| p.1))
            .chain(points.iter().map(|p: &((f64, f64), _, _, _)| p.0 .1)),
    );
    panel(
        area,
        padded(xlo, xhi, 0.05),
        0.0..(yhi.max(1e-6) * 1.1),
        "log₁₀ δ",
        "escape rate κ (dashed: orbits' |μ|)",
        &points,
        &lines,
    )
}
