//! The figure of a transient study: the survival ln P(τ > t) at every δ with the exponential
//! fitted to its tail (dashed) on top; below, the lifetimes' histogram at the reference δ and
//! the escape rate κ against δ with its bootstrap interval, beside the decay rates |μ| of the
//! attractors' orbits (a κ that follows |μ| measures the linear approach, not a saddle).

use super::{AtDistance, TransientResult};
use crate::experiments::ExperimentResult;
use crate::figures::plot::{incomplete_note, legend, padded, panel, range_of, title, Line, Shape};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

impl Draw for TransientResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 1150, |root| draw_transient_on(root, self, &title))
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
    let (_, h) = rest.dim_in_pixel();
    let (top, bottom) = rest.split_vertically(h * 11 / 20);
    let (survival, leg) = top.split_vertically(h * 11 / 20 - 60);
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
    let panels = bottom.split_evenly((1, 2));
    draw_histogram(&panels[0], result)?;
    draw_rates(&panels[1], result)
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
