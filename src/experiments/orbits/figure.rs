//! The figure of a continuation of periodic orbits: a1 (top panel) and a2 (bottom panel) of
//! every branch against the parameter, stable stretches solid and unstable ones dashed, colour
//! by period; folds ■, flips ●, Neimark–Sacker points ▲; a sweep's points in grey if it has
//! one; with `--overlay`, the first-order theory's branches dashed over them.

use super::OrbitContinuationResult;
use crate::continuation::branch::BifurcationKind;
use crate::continuation::orbit::PeriodicOrbit;
use crate::experiments::ExperimentResult;
use crate::figures::plot::{
    clipped, ic_legend, ic_shape, incomplete_note, legend, padded, panel, range_of, rgb,
    two_panels, Line, Shape,
};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

impl Draw for OrbitContinuationResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 1000, |root| {
            draw_orbit_continuation_on(root, self, &title)
        })
    }
}

/// A marker of a panel: where, its shape, colour and size.
type Marker = ((f64, f64), Shape, RGBColor, i32);

/// The grey of the sweep's points.
const SWEEP_GREY: RGBColor = RGBColor(140, 140, 140);

fn draw_orbit_continuation_on(
    root: &Area,
    result: &OrbitContinuationResult,
    title_text: &str,
) -> DrawResult {
    let note = match &result.diagram {
        Err(why) => Some(format!("no orbit at the start: {why}")),
        Ok(_) => incomplete_note(&result.completeness),
    };
    let (areas, leg) = two_panels(root, title_text, note.as_deref())?;
    let s = &result.spec;
    let (lo, hi) = (s.from.min(s.to), s.from.max(s.to));
    for (k, area) in areas.iter().enumerate() {
        let pick = |o: &PeriodicOrbit| if k == 0 { o.a1 } else { o.a2 };
        // Branches are followed beyond the range (see the continuation's settings); the
        // panel shows the range.
        let inside = |v: f64| (lo..=hi).contains(&v);
        let lines: Vec<Line> = branch_lines(result, &pick)
            .into_iter()
            .flat_map(|(points, colour, dashed)| {
                clipped(&points, lo, hi)
                    .into_iter()
                    .map(move |part| (part, colour, dashed))
            })
            .collect();
        let markers: Vec<Marker> = markers(result, k == 0, &pick)
            .into_iter()
            .filter(|m| inside(m.0 .0))
            .collect();
        let (_, ymax) = range_of(
            result
                .branches()
                .iter()
                .flat_map(|b| b.points.iter().filter(|p| inside(p.value)))
                .map(|p| pick(&p.orbit))
                .chain(markers.iter().map(|m| m.0 .1)),
        );
        let ymax = if ymax <= 0.0 { 1e-3 } else { ymax };
        let y_desc = if k == 0 {
            "a₁ (pitch, max |x| over the orbit)"
        } else {
            "a₂ (roll, max |φ| over the orbit)"
        };
        let mut lines = lines;
        if s.overlay {
            lines.extend(crate::experiments::theory::figure::overlay_lines(
                &s.base.params,
                s.param,
                (lo, hi),
                k == 0,
                ymax * 1.08,
            ));
        }
        panel(
            area,
            padded(lo, hi, 0.02),
            0.0..ymax * 1.08,
            s.param.symbol(),
            y_desc,
            &markers,
            &lines,
        )?;
    }
    legend(&leg, &legend_entries(result))
}

/// Every branch as lines of `pick` against the parameter: stretches of one stability, each
/// starting at the previous one's last point, unstable ones dashed.
fn branch_lines(
    result: &OrbitContinuationResult,
    pick: &dyn Fn(&PeriodicOrbit) -> f64,
) -> Vec<Line> {
    let mut lines = Vec::new();
    for b in result.branches() {
        let colour = rgb(crate::palette::period(b.period));
        let mut stretch: Vec<(f64, f64)> = Vec::new();
        let mut stable: Option<bool> = None;
        for p in &b.points {
            let here = p.orbit.stable();
            let point = (p.value, pick(&p.orbit));
            if let Some(was) = stable.filter(|&was| was != here) {
                let last = stretch[stretch.len() - 1];
                lines.push((std::mem::replace(&mut stretch, vec![last]), colour, !was));
            }
            stretch.push(point);
            stable = Some(here);
        }
        if let Some(stable) = stable {
            lines.push((stretch, colour, !stable));
        }
    }
    lines
}

/// The sweep's points (if any, a1 or a2), then the bifurcations' markers over them.
fn markers(
    result: &OrbitContinuationResult,
    a1: bool,
    pick: &dyn Fn(&PeriodicOrbit) -> f64,
) -> Vec<Marker> {
    let sweep_points = result.sweep.iter().flat_map(|sweep| {
        sweep.rows.iter().map(move |r| {
            let y = if a1 { r.a1 } else { r.a2 };
            ((r.value, y), ic_shape(&r.ic), SWEEP_GREY, 3)
        })
    });
    sweep_points
        .chain(result.bifurcations().iter().map(|f| {
            let shape = match f.kind {
                BifurcationKind::Fold => Shape::Block,
                BifurcationKind::Flip => Shape::Dot,
                BifurcationKind::NeimarkSacker => Shape::Up,
            };
            ((f.value, pick(&f.orbit)), shape, RGBColor(0, 0, 0), 5)
        }))
        .collect()
}

/// The legend: a colour per period present, the bifurcations' markers, the sweep's ICs.
fn legend_entries(result: &OrbitContinuationResult) -> Vec<(Shape, RGBColor, String)> {
    let mut periods: Vec<u32> = result.branches().iter().map(|b| b.period).collect();
    periods.sort_unstable();
    periods.dedup();
    let mut entries: Vec<(Shape, RGBColor, String)> = periods
        .iter()
        .map(|&p| {
            (
                Shape::Block,
                rgb(crate::palette::period(p)),
                format!("period {p}: stable solid, unstable dashed"),
            )
        })
        .collect();
    let black = RGBColor(0, 0, 0);
    entries.push((Shape::Block, black, "fold".into()));
    entries.push((Shape::Dot, black, "flip (period doubling)".into()));
    entries.push((Shape::Up, black, "Neimark–Sacker".into()));
    if result.spec.overlay {
        entries.push(crate::experiments::theory::figure::overlay_legend());
    }
    if let Some(sweep) = &result.sweep {
        for label in sweep.labels() {
            entries.push((
                ic_shape(&label),
                SWEEP_GREY,
                format!("sweep, {}", ic_legend(&label)),
            ));
        }
    }
    entries
}
