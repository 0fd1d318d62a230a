//! The figure of a bifurcation diagram: x (top) and φ (bottom) at t = k·2π/Ω against the
//! parameter, small dots coloured by regime.

use super::BifurcationResult;
use crate::experiments::ExperimentResult;
use crate::figures::plot::{
    incomplete_note, legend, padded, panel, range_of, regime_colour, regimes_present, title, Shape,
};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

impl Draw for BifurcationResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 1000, |root| draw_bifurcation_on(root, self, &title))
    }
}

fn draw_bifurcation_on(root: &Area, result: &BifurcationResult, title_text: &str) -> DrawResult {
    root.fill(&WHITE)?;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let (_, h) = rest.dim_in_pixel();
    let (panels, leg) = rest.split_vertically(h - 50);
    let areas = panels.split_evenly((2, 1));
    let range = &result.spec.range;
    let (lo, hi) = (range.from.min(range.to), range.from.max(range.to));
    let xr = padded(lo, hi, 0.02);
    for (k, area) in areas.iter().enumerate() {
        let pts: Vec<((f64, f64), Shape, RGBColor, i32)> = result
            .columns
            .iter()
            .flat_map(|c| {
                let colour = regime_colour(c.regime);
                c.points.iter().map(move |&(x, p)| {
                    ((c.value, if k == 0 { x } else { p }), Shape::Dot, colour, 2)
                })
            })
            .collect();
        let (ylo, yhi) = range_of(pts.iter().map(|p| p.0 .1));
        let y_desc = if k == 0 { "x(2πk/Ω)" } else { "φ(2πk/Ω)" };
        panel(
            area,
            xr.clone(),
            padded(ylo, yhi, 0.05),
            range.param.symbol(),
            y_desc,
            &pts,
            &[],
        )?;
    }
    let entries: Vec<(Shape, RGBColor, String)> =
        regimes_present(result.columns.iter().map(|c| c.regime))
            .into_iter()
            .map(|r| (Shape::Block, regime_colour(r), r.to_string()))
            .collect();
    legend(&leg, &entries)?;
    Ok(())
}
