//! The figure of a seaway study: at the top, the survival function P(no failure by t) with
//! its band of ±1.96 Greenwood standard errors; then the probability of a failure by each
//! exposure time, with Wilson's interval (solid) and Clopper–Pearson's (dashed, beside it);
//! at the bottom, the spectra on a logarithmic scale: the forcing's S(Ω), pitch's linear
//! response |H|²S seen through the estimates' window, the self-check's estimate of it, and
//! the realisations' pitch and roll.

use super::SeawayResult;
use crate::experiments::ExperimentResult;
use crate::figures::plot::{incomplete_note, legend, padded, panel, title, Line, Shape};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

const SURVIVAL: RGBColor = RGBColor(31, 119, 180);
const BAND: RGBColor = RGBColor(150, 190, 225);
const WILSON: RGBColor = RGBColor(214, 39, 40);
const EXACT: RGBColor = RGBColor(120, 120, 120);
const FORCING: RGBColor = RGBColor(120, 120, 120);
const LINEAR: RGBColor = RGBColor(44, 160, 44);
const PITCH: RGBColor = RGBColor(31, 119, 180);
const ROLL: RGBColor = RGBColor(214, 39, 40);
/// The spectra panel's depth: this many decades below the highest density.
const DECADES: f64 = 8.0;

impl Draw for SeawayResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 1400, |root| draw_on(root, self, &title))
    }
}

fn draw_on(root: &Area, r: &SeawayResult, title_text: &str) -> DrawResult {
    let note = incomplete_note(&r.completeness);
    root.fill(&WHITE)?;
    let rest = title(root, title_text, note.as_deref())?;
    let (_, h) = rest.dim_in_pixel();
    let (panels, leg) = rest.split_vertically(h - 100);
    let panels = panels.split_evenly((3, 1));
    let t_end = r.spec.base.t_end;
    let xr = padded(0.0, t_end, 0.02);
    // The survival, a staircase from (0, 1), and its band.
    let mut lines: Vec<Line> = [-1.0, 1.0]
        .into_iter()
        .map(|side| (r.survival_band(side), BAND, true))
        .collect();
    lines.push((
        r.survival_staircase(|p| Some(p.step.survival)),
        SURVIVAL,
        false,
    ));
    let lowest = lines
        .iter()
        .flat_map(|(points, ..)| points.iter().map(|p| p.1))
        .fold(1.0_f64, f64::min);
    panel(
        &panels[0],
        xr.clone(),
        padded(lowest.min(0.9), 1.0, 0.04),
        "t",
        "P(no failure by t)",
        &[],
        &lines,
    )?;
    // The probability at each exposure, with its two intervals side by side.
    let offset = 0.006 * t_end;
    let mut points = Vec::new();
    let mut bars: Vec<Line> = Vec::new();
    let mut highest: f64 = 0.0;
    for e in &r.exposures {
        let Some(p) = e.probability else { continue };
        points.push(((e.time, p), Shape::Dot, WILSON, 5));
        for (interval, colour, dashed, dx) in [
            (e.wilson, WILSON, false, -offset),
            (e.clopper_pearson, EXACT, true, offset),
        ] {
            if let Some(i) = interval {
                bars.push((
                    vec![(e.time + dx, i.lo), (e.time + dx, i.hi)],
                    colour,
                    dashed,
                ));
                highest = highest.max(i.hi);
            }
        }
    }
    panel(
        &panels[1],
        xr,
        padded(0.0, highest.max(0.01), 0.05),
        "exposure time T",
        &format!("P(failure by T), {} %", r.spec.confidence * 100.0),
        &points,
        &bars,
    )?;
    spectra_panel(&panels[2], r)?;
    let threshold = crate::work::number(r.spec.threshold_degrees());
    legend(
        &leg,
        &[
            (
                Shape::Block,
                SURVIVAL,
                format!("no |φ| > {threshold}° by t (Kaplan–Meier)"),
            ),
            (Shape::Block, BAND, "±1.96 Greenwood SE".to_owned()),
            (Shape::Dot, WILSON, "k/n, Wilson's interval".to_owned()),
            (Shape::Block, EXACT, "Clopper–Pearson's (exact)".to_owned()),
            (Shape::Block, FORCING, "forcing S(Ω) (dashed)".to_owned()),
            (
                Shape::Block,
                LINEAR,
                "|H|²S seen through the window".to_owned(),
            ),
            (Shape::Block, LINEAR, "self-check's x (dashed)".to_owned()),
            (Shape::Block, PITCH, "x".to_owned()),
            (Shape::Block, ROLL, "φ".to_owned()),
        ],
    )
}

/// The spectra, as log₁₀ of the densities, up to the band's top.
fn spectra_panel(area: &Area, r: &SeawayResult) -> DrawResult {
    let s = &r.spectra;
    let (_, top) = r.spec.sea.band();
    let curves: Vec<(&[f64], RGBColor, bool)> = [
        (Some(&s.forcing), FORCING, true),
        (s.linear_pitch_windowed.as_ref(), LINEAR, false),
        (s.check_pitch.as_ref(), LINEAR, true),
        (s.pitch.as_ref(), PITCH, false),
        (s.roll.as_ref(), ROLL, false),
    ]
    .into_iter()
    .filter_map(|(v, colour, dashed)| v.map(|v| (v.as_slice(), colour, dashed)))
    .collect();
    let highest = curves
        .iter()
        .flat_map(|(v, ..)| v.iter().copied())
        .fold(f64::MIN_POSITIVE, f64::max)
        .log10();
    let floor = highest - DECADES;
    let lines: Vec<Line> = curves
        .iter()
        .map(|(v, colour, dashed)| {
            let points = s
                .omega
                .iter()
                .zip(v.iter())
                .filter(|(w, _)| **w <= 1.05 * top)
                .map(|(&w, &d)| (w, if d > 0.0 { d.log10().max(floor) } else { floor }))
                .collect();
            (points, *colour, *dashed)
        })
        .collect();
    panel(
        area,
        padded(0.0, 1.05 * top, 0.01),
        padded(floor, highest, 0.04),
        "Ω",
        "log₁₀ spectral density",
        &[],
        &lines,
    )
}
