//! The figure of a sweep: a1 (top panel) and a2 (bottom panel) against the parameter;
//! IC A filled dots, IC B open circles (other ICs: squares; tracking up ▲ / down ▽); colour
//! = regime; with `--overlay`, the first-order theory's branches dashed over them.

use super::{SweepResult, SweepRow};
use crate::experiments::ExperimentResult;
use crate::figures::plot::{
    ic_legend, ic_shape, incomplete_note, legend, padded, panel, range_of, regime_colour,
    regimes_present, two_panels, Shape,
};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

impl Draw for SweepResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 1000, |root| draw_sweep_on(root, self, &title))
    }
}

fn sweep_points(rows: &[&SweepRow], a2: bool) -> Vec<((f64, f64), Shape, RGBColor, i32)> {
    rows.iter()
        .map(|r| {
            let y = if a2 { r.a2 } else { r.a1 };
            ((r.value, y), ic_shape(&r.ic), regime_colour(r.regime), 3)
        })
        .collect()
}

fn draw_sweep_on(root: &Area, result: &SweepResult, title_text: &str) -> DrawResult {
    let note = incomplete_note(&result.completeness);
    let (areas, leg) = two_panels(root, title_text, note.as_deref())?;
    let range = &result.spec.range;
    let (lo, hi) = (range.from.min(range.to), range.from.max(range.to));
    let xr = padded(lo, hi, 0.02);
    let rows: Vec<&SweepRow> = result.rows.iter().collect();
    let sym = range.param.symbol();
    for (k, area) in areas.iter().enumerate() {
        let a2 = k == 1;
        let (_, ymax) = range_of(rows.iter().map(|r| if a2 { r.a2 } else { r.a1 }));
        let ymax = if ymax <= 0.0 { 1e-3 } else { ymax };
        let y_desc = if a2 {
            "a₂ (roll, max |φ|)"
        } else {
            "a₁ (pitch, max |x|)"
        };
        let overlay = if result.spec.overlay {
            crate::experiments::theory::figure::overlay_lines(
                &result.spec.base.params,
                range.param,
                (lo, hi),
                !a2,
                ymax * 1.08,
            )
        } else {
            Vec::new()
        };
        panel(
            area,
            xr.clone(),
            0.0..ymax * 1.08,
            sym,
            y_desc,
            &sweep_points(&rows, a2),
            &overlay,
        )?;
    }
    let mut entries: Vec<(Shape, RGBColor, String)> = result
        .labels()
        .iter()
        .map(|l| (ic_shape(l), RGBColor(60, 60, 60), ic_legend(l)))
        .collect();
    for r in regimes_present(result.rows.iter().map(|r| r.regime)) {
        entries.push((Shape::Block, regime_colour(r), r.to_string()));
    }
    if result.spec.overlay {
        entries.push(crate::experiments::theory::figure::overlay_legend());
    }
    legend(&leg, &entries)?;
    Ok(())
}
