//! The figure of a family of sweeps (fig 9): a2 against the parameter, one colour per
//! member, marker by regime (● periodic, ■ quasi-periodic, × chaotic, ▲ transient, ○
//! capsized).

use super::SweepFamilyResult;
use crate::figures::plot::{
    incomplete_note, legend, padded, panel, regime_shape, regimes_present, title, RgbOf, Shape,
};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use plotters::prelude::*;

impl Draw for SweepFamilyResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        render(WIDTH, 800, |root| draw_family_on(root, self, &self.title))
    }
}

const FAMILY_COLOURS: [RGBColor; 6] = [
    RGBColor(31, 90, 180),
    RGBColor(30, 150, 60),
    RGBColor(240, 140, 0),
    RGBColor(215, 40, 40),
    RGBColor(130, 60, 170),
    RGBColor(0, 0, 0),
];

fn draw_family_on(root: &Area, result: &SweepFamilyResult, title_text: &str) -> DrawResult {
    root.fill(&WHITE)?;
    let members = &result.members;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let (_, h) = rest.dim_in_pixel();
    let (area, leg) = rest.split_vertically(h - 70);
    let Some((_, first)) = members.first() else {
        return Ok(());
    };
    let range = &first.spec.range;
    let (lo, hi) = (range.from.min(range.to), range.from.max(range.to));
    let mut points = Vec::new();
    let mut lines = Vec::new();
    let mut ymax: f64 = 1e-3;
    for (k, (_, r)) in members.iter().enumerate() {
        let colour = FAMILY_COLOURS[k % FAMILY_COLOURS.len()];
        let mut line = Vec::new();
        for row in &r.rows {
            ymax = ymax.max(row.a2);
            points.push(((row.value, row.a2), regime_shape(row.regime), colour, 4));
            line.push((row.value, row.a2));
        }
        lines.push((line, colour.mix(0.5).to_rgba().rgb_color(), false));
    }
    panel(
        &area,
        padded(lo, hi, 0.02),
        0.0..ymax * 1.08,
        range.param.symbol(),
        "a₂ (roll, max |φ|)",
        &points,
        &lines,
    )?;
    let mut entries: Vec<(Shape, RGBColor, String)> = members
        .iter()
        .enumerate()
        .map(|(k, (v, _))| {
            (
                Shape::Dot,
                FAMILY_COLOURS[k % FAMILY_COLOURS.len()],
                format!("{} = {v}", result.family.symbol()),
            )
        })
        .collect();
    let regimes = regimes_present(
        members
            .iter()
            .flat_map(|(_, r)| r.rows.iter().map(|x| x.regime)),
    );
    for r in regimes {
        entries.push((regime_shape(r), RGBColor(60, 60, 60), r.to_string()));
    }
    legend(&leg, &entries)?;
    Ok(())
}
