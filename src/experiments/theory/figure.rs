//! The figures of the theory: its branches' a1 (top panel) and a2 (bottom panel) against the
//! parameter — roll-free in the period-1 colour, coupled in the period-2 colour, stable solid
//! and unstable dashed, flips ●, folds ■, Hopf points ▲ — and the lines other figures draw it
//! with (`--overlay`: dashed, dark where stable); `--simulate`'s envelopes against time.

use super::{EnvelopeResult, TheoryResult};
use crate::experiments::ExperimentResult;
use crate::figures::plot::{
    incomplete_note, legend, padded, panel, range_of, rgb, two_panels, Line, Shape,
};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use crate::theory::TheoryBifurcationKind;
use plotters::prelude::*;

impl Draw for TheoryResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 1000, |root| draw_theory_on(root, self, &title))
    }
}

impl Draw for EnvelopeResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let title = self.title();
        render(WIDTH, 1000, |root| draw_envelope_on(root, self, &title))
    }
}

/// The colour of the theory's stable branches over another figure.
const OVERLAY_STABLE: RGBColor = RGBColor(40, 40, 40);

/// How a theory's lines look.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TheoryStyle {
    /// In its own figure: coloured by the model's period, unstable dashed.
    Own,
    /// Over another figure's curves: every line dashed, dark grey where stable, light where not.
    Overlay,
}

/// The theory's branches as lines of a1 (`pitch`) or a2 against the parameter: one per stretch
/// along which a branch exists and keeps its stability.
pub(crate) fn theory_lines(result: &TheoryResult, pitch: bool, style: TheoryStyle) -> Vec<Line> {
    result
        .stretches()
        .into_iter()
        .map(|stretch| {
            let colour = match style {
                TheoryStyle::Own => rgb(crate::palette::period(stretch.branch.model_period())),
                TheoryStyle::Overlay if stretch.stable => OVERLAY_STABLE,
                TheoryStyle::Overlay => RGBColor(160, 160, 160),
            };
            let dashed = style == TheoryStyle::Overlay || !stretch.stable;
            let points = stretch
                .points
                .iter()
                .map(|&(v, a1, a2)| (v, if pitch { a1 } else { a2 }))
                .collect();
            (points, colour, dashed)
        })
        .collect()
}

/// The theory over `lo..hi` of `param` (the other parameters those of `params`) as dashed
/// overlay lines of a1 (`pitch`) or a2, cut where they rise above `ymax` (the panel's top),
/// or none where the theory cannot be computed there.
pub(crate) fn overlay_lines(
    params: &crate::model::Params,
    param: crate::model::Param,
    (lo, hi): (f64, f64),
    pitch: bool,
    ymax: f64,
) -> Vec<Line> {
    use crate::experiments::{Experiment, ParamRange};
    let spec = super::TheorySpec::new(
        *params,
        ParamRange::new(param, lo, hi, super::THEORY_POINTS),
    );
    let Ok(theory) = spec.validate() else {
        return Vec::new();
    };
    let result = theory.run(crate::work::Control::default());
    let mut lines: Vec<Line> = theory_lines(&result, pitch, TheoryStyle::Overlay)
        .into_iter()
        .flat_map(|(points, colour, dashed)| {
            below(&points, ymax)
                .into_iter()
                .map(move |part| (part, colour, dashed))
        })
        .collect();
    // The stable (dark) lines over the unstable ones where they meet (coupled branches share
    // their pitch amplitude).
    lines.sort_by_key(|(_, colour, _)| *colour == OVERLAY_STABLE);
    lines
}

/// The runs of `points` at or below `ymax`.
fn below(points: &[(f64, f64)], ymax: f64) -> Vec<Vec<(f64, f64)>> {
    let mut parts = vec![Vec::new()];
    for &p in points {
        if p.1 <= ymax {
            parts.last_mut().expect("one part at least").push(p);
        } else if !parts.last().expect("one part at least").is_empty() {
            parts.push(Vec::new());
        }
    }
    parts.retain(|p| p.len() > 1);
    parts
}

/// The legend entry of an overlay.
pub(crate) fn overlay_legend() -> (Shape, RGBColor, String) {
    (
        Shape::Block,
        OVERLAY_STABLE,
        "first-order theory (harmonic amplitudes), dashed; light: unstable".into(),
    )
}

fn draw_theory_on(root: &Area, result: &TheoryResult, title_text: &str) -> DrawResult {
    let note = incomplete_note(&result.completeness);
    let (areas, leg) = two_panels(root, title_text, note.as_deref())?;
    let range = &result.spec.range;
    let (lo, hi) = (range.from.min(range.to), range.from.max(range.to));
    for (k, area) in areas.iter().enumerate() {
        let pitch = k == 0;
        let lines = theory_lines(result, pitch, TheoryStyle::Own);
        let black = RGBColor(0, 0, 0);
        let markers: Vec<((f64, f64), Shape, RGBColor, i32)> = result
            .bifurcations
            .iter()
            .map(|b| {
                let shape = match b.kind {
                    TheoryBifurcationKind::Flip => Shape::Dot,
                    TheoryBifurcationKind::Fold => Shape::Block,
                    TheoryBifurcationKind::Hopf => Shape::Up,
                };
                ((b.value, if pitch { b.a1 } else { b.a2 }), shape, black, 5)
            })
            .collect();
        let (_, ymax) = range_of(lines.iter().flat_map(|(pts, ..)| pts.iter().map(|p| p.1)));
        let ymax = if ymax <= 0.0 { 1e-3 } else { ymax };
        let y_desc = if pitch {
            "a₁ (pitch harmonic at Ω)"
        } else {
            "a₂ (roll harmonic at Ω/2)"
        };
        panel(
            area,
            padded(lo, hi, 0.02),
            0.0..ymax * 1.08,
            range.param.symbol(),
            y_desc,
            &markers,
            &lines,
        )?;
    }
    let black = RGBColor(0, 0, 0);
    legend(
        &leg,
        &[
            (
                Shape::Block,
                rgb(crate::palette::period(1)),
                "roll-free (period 1)".into(),
            ),
            (
                Shape::Block,
                rgb(crate::palette::period(2)),
                "coupled (period 2): stable solid, unstable dashed".into(),
            ),
            (Shape::Dot, black, "flip".into()),
            (Shape::Block, black, "fold".into()),
            (Shape::Up, black, "Hopf (Neimark–Sacker)".into()),
        ],
    )
}

fn draw_envelope_on(root: &Area, result: &EnvelopeResult, title_text: &str) -> DrawResult {
    let note = incomplete_note(&result.completeness);
    let (areas, leg) = two_panels(root, title_text, note.as_deref())?;
    let t_end = result.samples.last().map_or(1.0, |s| s.t.max(1e-9));
    let model_colour = rgb(crate::palette::period(1));
    let theory_colour = RGBColor(0, 0, 0);
    for (k, area) in areas.iter().enumerate() {
        let pick = |(t, a1, a2): (f64, f64, f64)| (t, if k == 0 { a1 } else { a2 });
        let model: Vec<(f64, f64)> = result.model_amplitudes().map(pick).collect();
        let theory: Vec<(f64, f64)> = result.theory_amplitudes().map(pick).collect();
        let (_, ymax) = range_of(model.iter().chain(&theory).map(|p| p.1));
        let ymax = if ymax <= 0.0 { 1e-3 } else { ymax };
        let lines: Vec<Line> = vec![(model, model_colour, false), (theory, theory_colour, true)];
        let y_desc = if k == 0 {
            "a₁ = |X| (pitch at Ω)"
        } else {
            "a₂ = |Y| (roll at Ω/2)"
        };
        panel(area, 0.0..t_end, 0.0..ymax * 1.08, "t", y_desc, &[], &lines)?;
    }
    legend(
        &leg,
        &[
            (
                Shape::Block,
                model_colour,
                "the model's envelope, at each section".into(),
            ),
            (Shape::Block, theory_colour, "the slow flow (dashed)".into()),
        ],
    )
}
