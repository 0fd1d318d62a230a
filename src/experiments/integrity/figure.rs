//! The figure of an integrity study: the erosion curves (safe fraction, GIM, LIM, IF) against
//! the parameter on top, every value's basin map below (capsizing cells black).

use super::{IntegrityResult, Reading, MEASURE_NAMES};
use crate::analysis::regime::Regime;
use crate::experiments::ExperimentResult;
use crate::figures::plot::{
    font, incomplete_note, legend, padded, panel, range_of, tick, title, Line, Shape,
};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

impl Draw for IntegrityResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let n = self.points.len().max(1);
        let columns = n.min(8);
        let rows = n.div_ceil(columns) as u32;
        let title = self.title();
        render(WIDTH, 700 + 170 * rows, |root| {
            draw_integrity_on(root, self, &title, columns)
        })
    }
}

fn draw_integrity_on(
    root: &Area,
    result: &IntegrityResult,
    title_text: &str,
    columns: usize,
) -> DrawResult {
    root.fill(&WHITE)?;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let (curves, maps) = rest.split_vertically(560);
    let (plot, leg) = curves.split_vertically(500);
    let range = &result.spec.range;
    let (lo, hi) = (range.from.min(range.to), range.from.max(range.to));
    let colours = [
        RGBColor(90, 90, 90),
        RGBColor(31, 90, 180),
        RGBColor(215, 40, 40),
        RGBColor(30, 150, 60),
    ];
    let series: Vec<(&str, RGBColor, Reading)> = MEASURE_NAMES
        .iter()
        .zip(colours)
        .map(|(&(_, name, read), colour)| (name, colour, read))
        .collect();
    let lines: Vec<Line> = series
        .iter()
        .map(|(_, colour, pick)| {
            let points = result
                .points
                .iter()
                .map(|p| (p.value, pick(p)))
                .filter(|(_, y)| y.is_finite())
                .collect();
            (points, *colour, false)
        })
        .collect();
    let points: Vec<((f64, f64), Shape, RGBColor, i32)> = lines
        .iter()
        .flat_map(|(pts, colour, _)| pts.iter().map(move |&p| (p, Shape::Dot, *colour, 3)))
        .collect();
    let (_, ymax) = range_of(points.iter().map(|p| p.0 .1));
    panel(
        &plot,
        padded(lo, hi, 0.02),
        0.0..(ymax.max(1.0) * 1.05),
        range.param.symbol(),
        "measure (normalised at the first value)",
        &points,
        &lines,
    )?;
    let entries: Vec<(Shape, RGBColor, String)> = series
        .iter()
        .map(|(name, colour, _)| (Shape::Block, *colour, (*name).to_string()))
        .collect();
    legend(&leg, &entries)?;
    let tiles = maps.split_evenly((result.points.len().div_ceil(columns).max(1), columns));
    for (tile, p) in tiles.iter().zip(&result.points) {
        let b = &p.basin;
        let (nu, nv) = (b.spec.u.points, b.spec.v.points);
        let (w, h) = tile.dim_in_pixel();
        let side = (w.min(h.saturating_sub(24)) as usize).max(1);
        let colours = b.attractor_colours();
        let capsized: Vec<bool> = b
            .attractors
            .iter()
            .map(|a| matches!(a.regime, Regime::Capsized | Regime::Diverged))
            .collect();
        for c in &b.cells {
            let [r, g, bl] = if capsized[c.attractor] {
                [0, 0, 0]
            } else {
                colours[c.attractor]
            };
            let (x0, x1) = (c.i * side / nu, (c.i + 1) * side / nu);
            let (y0, y1) = ((nv - 1 - c.j) * side / nv, (nv - c.j) * side / nv);
            tile.draw(&Rectangle::new(
                [
                    (x0 as i32 + 4, y0 as i32 + 22),
                    (x1 as i32 + 4, y1 as i32 + 22),
                ],
                RGBColor(r, g, bl).filled(),
            ))?;
        }
        tile.draw(&Text::new(
            format!("{} = {}", range.param.symbol(), tick(p.value)),
            (4, 2),
            font(14),
        ))?;
    }
    Ok(())
}
