//! The figure of a time series: x(t) (top) and φ(t) (bottom) over the recorded window, with
//! the steady window's measures beneath.

use super::TimeSeriesResult;
use crate::experiments::ExperimentResult;
use crate::figures::plot::{font, panel, range_of, title};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

impl Draw for TimeSeriesResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 900, |root| draw_timeseries_on(root, self, &title))
    }
}

fn draw_timeseries_on(root: &Area, s: &TimeSeriesResult, title_text: &str) -> DrawResult {
    root.fill(&WHITE)?;
    let note = if s.completeness.is_complete() {
        None
    } else {
        Some(format!("INCOMPLETE: run ended as {:?}", s.ending))
    };
    let rest = title(root, title_text, note.as_deref())?;
    let (_, h) = rest.dim_in_pixel();
    let (panels, info) = rest.split_vertically(h - 40);
    let areas = panels.split_evenly((2, 1));
    let (t0, t1) = range_of(s.t.iter().copied());
    let series: [Vec<(f64, f64)>; 2] = [s.x().collect(), s.phi().collect()];
    let colours = [RGBColor(20, 20, 20), RGBColor(200, 30, 30)];
    for (k, area) in areas.iter().enumerate() {
        let (lo, hi) = range_of(series[k].iter().map(|p| p.1));
        let m = lo.abs().max(hi.abs()).max(1e-6);
        let y_desc = if k == 0 {
            "a) pitch x(t)"
        } else {
            "b) roll φ(t)"
        };
        panel(
            area,
            t0..t1,
            -m * 1.08..m * 1.08,
            "t",
            y_desc,
            &[],
            &[(series[k].clone(), colours[k], false)],
        )?;
    }
    let lyap = s
        .lyapunov
        .map(|l| format!(", λ₁ = {l:.2e}"))
        .unwrap_or_default();
    info.draw(&Text::new(
        format!(
            "steady window (last {}%): a₁ = {:.4}, a₂ = {:.4}, {}{lyap}",
            (s.spec.run.steady_fraction * 100.0).round(),
            s.a1,
            s.a2,
            s.regime.with_period(s.period)
        ),
        (30, 8),
        font(18),
    ))?;
    Ok(())
}
