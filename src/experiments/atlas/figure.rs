//! The figure of an atlas: per initial condition a row of panels — the regime map (periodic
//! motion by period), a2 as a heat map, and the largest Lyapunov exponent as one when it was
//! computed — with the axes in the parameters' symbols and colour bars.

use super::{AtlasCell, AtlasResult, MOTION_CLASSES};
use crate::experiments::{ExperimentResult, ParamRange};
use crate::figures::plot::{colour_bar, font, incomplete_note, range_of, rgb, tick, title};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError};
use plotters::prelude::*;

impl Draw for AtlasResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let rows = self.labels().len().max(1) as u32;
        let panels = if self.spec.diagnostics.lyapunov { 3 } else { 2 };
        let title = self.title();
        render(560 * panels, 120 + 520 * rows, |root| {
            draw_atlas_on(root, self, &title, panels)
        })
    }
}

fn draw_atlas_on(root: &Area, result: &AtlasResult, title_text: &str, panels: u32) -> DrawResult {
    root.fill(&WHITE)?;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let labels = result.labels();
    let rows = rest.split_evenly((labels.len().max(1), 1));
    let s = &result.spec;
    let (dx, dy) = (s.x.spacing_or(1.0), s.y.spacing_or(1.0));
    let range = |r: &ParamRange, d: f64| {
        (r.from.min(r.to) - d.abs() / 2.0)..(r.from.max(r.to) + d.abs() / 2.0)
    };
    let (xr, yr) = (range(&s.x, dx), range(&s.y, dy));
    for (row, label) in rows.iter().zip(&labels) {
        let cells: Vec<&AtlasCell> = result.of(label).collect();
        let areas = row.split_evenly((1, panels as usize));
        // The quantity of each panel: the regime's class, a2, λ.
        for (k, area) in areas.iter().enumerate() {
            let (map, bar) = area.split_horizontally(area.dim_in_pixel().0 - 90);
            let (caption, values): (String, Vec<f64>) = match k {
                0 => (format!("IC {label}: regime"), Vec::new()),
                1 => (
                    format!("IC {label}: a₂ = max |φ|"),
                    cells.iter().map(|c| c.a2).collect(),
                ),
                _ => (
                    format!("IC {label}: largest Lyapunov exponent"),
                    cells
                        .iter()
                        .map(|c| c.lyapunov.unwrap_or(f64::NAN))
                        .collect(),
                ),
            };
            let (lo, hi) = range_of(values.iter().copied());
            let (lo, hi) = if lo < hi { (lo, hi) } else { (lo, lo + 1e-9) };
            let mut chart = ChartBuilder::on(&map)
                .caption(caption, font(18))
                .margin(8)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(xr.clone(), yr.clone())?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(s.x.param.symbol())
                .y_desc(s.y.param.symbol())
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .label_style(font(14))
                .axis_desc_style(font(18))
                .draw()?;
            chart.draw_series(cells.iter().enumerate().map(|(n, c)| {
                let colour = if k == 0 {
                    rgb(MOTION_CLASSES[c.class()].0)
                } else {
                    rgb(crate::palette::heat((values[n] - lo) / (hi - lo)))
                };
                let (hx, hy) = (dx.abs() / 2.0, dy.abs() / 2.0);
                Rectangle::new(
                    [(c.x - hx, c.y - hy), (c.x + hx, c.y + hy)],
                    colour.filled(),
                )
            }))?;
            if k == 0 {
                // The classes present, as the bar's legend.
                let mut present: Vec<usize> = cells.iter().map(|c| c.class()).collect();
                present.sort_unstable();
                present.dedup();
                for (n, (colour, name)) in present.iter().map(|&k| MOTION_CLASSES[k]).enumerate() {
                    let y = 40 + 22 * n as i32;
                    bar.draw(&Rectangle::new(
                        [(2, y), (16, y + 14)],
                        rgb(colour).filled(),
                    ))?;
                    bar.draw(&Text::new(
                        name.replace("periodic, ", ""),
                        (20, y),
                        font(12),
                    ))?;
                }
            } else {
                colour_bar(&bar, lo, hi)?;
            }
        }
    }
    Ok(())
}
