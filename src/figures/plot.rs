//! The pieces figures are made of: titles, panels with axes, markers and legends, colour
//! bars, the colours of regimes and the markers of initial conditions.

use super::{Area, DrawResult, FONT};
use crate::analysis::regime::Regime;
use crate::model::{IC_A, IC_B};
use crate::work::Completeness;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// The colour of a regime.
pub(crate) fn regime_colour(r: Regime) -> RGBColor {
    match r {
        Regime::Periodic => RGBColor(31, 90, 180),
        Regime::QuasiPeriodic => RGBColor(30, 150, 60),
        Regime::Chaotic => RGBColor(215, 40, 40),
        Regime::Transient => RGBColor(240, 140, 0),
        Regime::Capsized => RGBColor(0, 0, 0),
        Regime::Diverged => RGBColor(140, 140, 140),
    }
}

pub(crate) const REGIMES: [Regime; 6] = [
    Regime::Periodic,
    Regime::QuasiPeriodic,
    Regime::Chaotic,
    Regime::Transient,
    Regime::Capsized,
    Regime::Diverged,
];

pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().into()
}

pub(crate) fn bold(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().style(FontStyle::Bold).into()
}

/// Splits a parameter line at "; " (or ", ") into lines of at most `max` characters.
pub(crate) fn wrap(text: &str, max: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for (k, part) in text.split("; ").enumerate() {
        let sep = if k == 0 { "" } else { "; " };
        if !line.is_empty() && line.chars().count() + sep.len() + part.chars().count() > max {
            lines.push(std::mem::take(&mut line) + ";");
            line.push_str(part);
        } else {
            line.push_str(sep);
            line.push_str(part);
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Draws the title (split at " — " into a bold first line and parameter lines, wrapped to the
/// figure's width) and returns the area below it.
pub(crate) fn title<'a>(
    root: &Area<'a>,
    text: &str,
    note: Option<&str>,
) -> Result<Area<'a>, Box<dyn std::error::Error + Send + Sync>> {
    let (head, params) = match text.split_once(" — ") {
        Some((h, p)) => (h, Some(p)),
        None => (text, None),
    };
    let (w, _) = root.dim_in_pixel();
    // DejaVu Sans at 19 px averages about 10 px per character.
    let max_chars = ((w - 40) / 10) as usize;
    let params = params.map(|p| wrap(p, max_chars)).unwrap_or_default();
    let lines = 1 + params.len() as u32 + note.is_some() as u32;
    let height = 16 + 30 * lines;
    let (top, rest) = root.split_vertically(height);
    top.draw(&Text::new(head.to_string(), (20, 10), bold(24)))?;
    let mut y = 44;
    for p in params {
        top.draw(&Text::new(p, (20, y), font(19)))?;
        y += 30;
    }
    if let Some(n) = note {
        top.draw(&Text::new(
            n.to_string(),
            (20, y),
            font(19).color(&RGBColor(200, 0, 0)),
        ))?;
    }
    Ok(rest)
}

/// The frame of a pitch-and-roll figure: a white figure, its title (and `note`), two panels
/// one above the other (pitch, then roll) and a legend strip below them.
pub(crate) fn two_panels<'a>(
    root: &Area<'a>,
    text: &str,
    note: Option<&str>,
) -> Result<(Vec<Area<'a>>, Area<'a>), Box<dyn std::error::Error + Send + Sync>> {
    root.fill(&WHITE)?;
    let rest = title(root, text, note)?;
    let (_, h) = rest.dim_in_pixel();
    let (panels, leg) = rest.split_vertically(h - 70);
    Ok((panels.split_evenly((2, 1)), leg))
}

/// The red note under an incomplete result's title.
pub(crate) fn incomplete_note(c: &Completeness) -> Option<String> {
    (!c.is_complete()).then(|| format!("INCOMPLETE: {} of {} points", c.present, c.planned))
}

/// A tick label: at most 6 decimals, no trailing zeros, no "-0".
pub(crate) fn tick(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{r}")
}

pub(crate) fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        let pad = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 0.5 };
        return (lo - pad, hi + pad);
    }
    (lo, hi)
}

pub(crate) fn padded(lo: f64, hi: f64, frac: f64) -> std::ops::Range<f64> {
    let pad = (hi - lo) * frac;
    (lo - pad)..(hi + pad)
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Shape {
    Dot,
    Ring,
    Square,
    Up,
    Down,
    Cross,
    Block,
}

pub(crate) fn marker<DB: DrawingBackend, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    c: CT::From,
    shape: Shape,
    colour: RGBColor,
    s: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    CT::From: Clone,
{
    let at = || EmptyElement::at(c.clone());
    let stroke = ShapeStyle::from(&colour).stroke_width(2);
    match shape {
        Shape::Dot => area.draw(&(at() + Circle::new((0, 0), s, colour.filled()))),
        Shape::Ring => area.draw(&(at() + Circle::new((0, 0), s + 2, stroke))),
        Shape::Square => area.draw(&(at() + Rectangle::new([(-s, -s), (s, s)], stroke))),
        Shape::Block => area.draw(&(at() + Rectangle::new([(-s, -s), (s, s)], colour.filled()))),
        Shape::Up => area.draw(
            &(at() + Polygon::new(vec![(0, -s - 1), (-s - 1, s), (s + 1, s)], colour.filled())),
        ),
        Shape::Down => area.draw(
            &(at()
                + PathElement::new(
                    vec![(-s - 2, -s), (s + 2, -s), (0, s + 2), (-s - 2, -s)],
                    stroke,
                )),
        ),
        Shape::Cross => area.draw(
            &(at()
                + PathElement::new(vec![(-s, -s), (s, s)], stroke)
                + PathElement::new(vec![(-s, s), (s, -s)], stroke)),
        ),
    }
}

pub(crate) fn ic_shape(label: &str) -> Shape {
    match label {
        "A" => Shape::Dot,
        "B" => Shape::Ring,
        "up" => Shape::Up,
        "down" => Shape::Down,
        _ => Shape::Square,
    }
}

pub(crate) fn ic_legend(label: &str) -> String {
    let fmt = |s: [f64; 4]| format!("({}, {}, {}, {})", s[0], s[1], s[2], s[3]);
    match label {
        "A" => format!("IC A {}", fmt(IC_A)),
        "B" => format!("IC B {}", fmt(IC_B)),
        "up" => "continuation, parameter increasing".into(),
        "down" => "continuation, parameter decreasing".into(),
        other => format!("IC {other}"),
    }
}

/// A horizontal legend of (marker, colour, text) entries, wrapped over lines.
pub(crate) fn legend(area: &Area, entries: &[(Shape, RGBColor, String)]) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let (mut x, mut y) = (30i32, 16i32);
    for (shape, colour, text) in entries {
        let est = 30 + 10 * text.chars().count() as i32;
        if x + est > w as i32 - 10 {
            x = 30;
            y += 28;
        }
        marker(area, (x, y), *shape, *colour, 5)?;
        area.draw(&Text::new(text.clone(), (x + 14, y - 10), font(17)))?;
        x += est;
    }
    Ok(())
}

pub(crate) fn legend_box(area: &Area, x: i32, y: i32, colour: RGBColor, text: &str) -> DrawResult {
    area.draw(&Rectangle::new(
        [(x, y - 8), (x + 22, y + 10)],
        colour.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x, y - 8), (x + 22, y + 10)],
        BLACK.stroke_width(1),
    ))?;
    area.draw(&Text::new(text.to_string(), (x + 30, y - 8), font(17)))?;
    Ok(())
}

/// A curve of a panel: its points, colour, and whether it is dashed.
pub(crate) type Line = (Vec<(f64, f64)>, RGBColor, bool);

#[allow(clippy::too_many_arguments)]
pub(crate) fn panel(
    area: &Area,
    xr: std::ops::Range<f64>,
    yr: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
    points: &[((f64, f64), Shape, RGBColor, i32)],
    lines: &[Line],
) -> DrawResult {
    let mut chart = ChartBuilder::on(area)
        .margin_left(10)
        .margin_right(30)
        .margin_top(10)
        .margin_bottom(5)
        .x_label_area_size(55)
        .y_label_area_size(95)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(16))
        .axis_desc_style(font(22))
        .light_line_style(RGBColor(246, 246, 246))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    for (pts, colour, dashed) in lines {
        if *dashed {
            chart.draw_series(DashedLineSeries::new(
                pts.iter().copied(),
                6,
                5,
                colour.stroke_width(2),
            ))?;
        } else {
            chart.draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))?;
        }
    }
    let plot = chart.plotting_area();
    for &(c, shape, colour, size) in points {
        marker(plot, c, shape, colour, size)?;
    }
    Ok(())
}

pub(crate) fn regimes_present(it: impl Iterator<Item = Regime>) -> Vec<Regime> {
    let seen: Vec<Regime> = it.collect();
    REGIMES
        .iter()
        .copied()
        .filter(|r| seen.contains(r))
        .collect()
}

pub(crate) fn regime_shape(r: Regime) -> Shape {
    match r {
        Regime::Periodic => Shape::Dot,
        Regime::QuasiPeriodic => Shape::Square,
        Regime::Chaotic => Shape::Cross,
        Regime::Transient => Shape::Up,
        Regime::Capsized | Regime::Diverged => Shape::Ring,
    }
}

pub(crate) trait RgbOf {
    fn rgb_color(&self) -> RGBColor;
}
impl RgbOf for RGBAColor {
    fn rgb_color(&self) -> RGBColor {
        // Blend with white by the alpha, for light lines.
        let a = self.3;
        let blend = |c: u8| (c as f64 * a + 255.0 * (1.0 - a)).round() as u8;
        RGBColor(blend(self.0), blend(self.1), blend(self.2))
    }
}

/// An RGB colour of [`crate::palette`] (or the experiments' own) as plotters' colour.
pub(crate) fn rgb([r, g, b]: [u8; 3]) -> RGBColor {
    RGBColor(r, g, b)
}

/// Draws a vertical colour bar of the heat scale ([`crate::palette::heat`]) for values from
/// `lo` (bottom) to `hi` (top) into `bar`, with ticks at round values ([`round_ticks`]).
pub(crate) fn colour_bar(bar: &Area, lo: f64, hi: f64) -> DrawResult {
    let (_, h) = bar.dim_in_pixel();
    let (top, bottom) = (40i32, h as i32 - 50);
    for py in top..bottom {
        let t = f64::from(bottom - py) / f64::from(bottom - top);
        bar.draw(&Rectangle::new(
            [(4, py), (22, py + 1)],
            rgb(crate::palette::heat(t)).filled(),
        ))?;
    }
    let mut last_label = None;
    for v in round_ticks(lo, hi, 5) {
        let label = tick(v);
        // A range narrower than the labels' resolution labels its ticks alike: once each.
        if last_label.as_ref() == Some(&label) {
            continue;
        }
        let t = (v - lo) / (hi - lo);
        let y = bottom - (t * f64::from(bottom - top)).round() as i32;
        bar.draw(&PathElement::new(
            vec![(22, y), (26, y)],
            BLACK.stroke_width(1),
        ))?;
        bar.draw(&Text::new(label.clone(), (28, y - 6), font(12)))?;
        last_label = Some(label);
    }
    Ok(())
}

/// Round values in `[lo, hi]` to tick a scale with: the multiples of the smallest step of
/// 1, 2, 2.5 or 5 × 10ᵏ that divides the range into at most `count − 1` steps.
pub(crate) fn round_ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return vec![lo];
    }
    let rough = (hi - lo) / (count.max(2) - 1) as f64;
    // Values in units of 10^e, scaled by an exact power of ten: 3 × 0.01 is written 0.03.
    let e = rough.log10().floor() as i32;
    let scaled = |units: f64| {
        if e < 0 {
            units / 10f64.powi(-e)
        } else {
            units * 10f64.powi(e)
        }
    };
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .find(|&m| scaled(m) >= rough)
        .unwrap_or(10.0);
    // A round value on a bound is a tick, whatever the last bit of its quotient.
    let first = (lo / scaled(step) - 1e-9).ceil() as i64;
    let last = (hi / scaled(step) + 1e-9).floor() as i64;
    (first..=last)
        .map(|k| scaled(k as f64 * step))
        .map(|v| if v == 0.0 { 0.0 } else { v })
        .collect()
}

/// The parts of a polyline with `lo ≤ x ≤ hi`, cut where it crosses them.
pub(crate) fn clipped(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &(f64, f64)| (lo..=hi).contains(&p.0);
    let cut =
        |a: (f64, f64), b: (f64, f64), x: f64| (x, a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0));
    let mut parts: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut part: Vec<(f64, f64)> = Vec::new();
    for (i, &p) in points.iter().enumerate() {
        let previous = i.checked_sub(1).map(|j| points[j]);
        match (previous, inside(&p)) {
            (Some(a), true) if !inside(&a) => {
                part.push(cut(a, p, if a.0 < lo { lo } else { hi }));
                part.push(p);
            }
            (_, true) => part.push(p),
            (Some(a), false) if inside(&a) => {
                part.push(cut(a, p, if p.0 < lo { lo } else { hi }));
                parts.push(std::mem::take(&mut part));
            }
            _ => {}
        }
    }
    if !part.is_empty() {
        parts.push(part);
    }
    parts
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_polyline_is_cut_where_it_leaves_the_range() {
        let parts = super::clipped(
            &[(-1.0, 0.0), (1.0, 2.0), (2.0, 2.0), (4.0, 0.0), (5.0, 1.0)],
            0.0,
            3.0,
        );
        assert_eq!(
            parts,
            vec![vec![(0.0, 1.0), (1.0, 2.0), (2.0, 2.0), (3.0, 1.0)]]
        );
        assert_eq!(super::clipped(&[(1.0, 1.0), (2.0, 2.0)], 0.0, 3.0).len(), 1);
        assert!(super::clipped(&[(4.0, 1.0), (5.0, 2.0)], 0.0, 3.0).is_empty());
    }

    use super::*;

    #[test]
    fn long_parameter_lines_wrap_at_semicolons() {
        let lines = wrap("aaaa, bbbb; cccc; dddd", 12);
        assert_eq!(lines, ["aaaa, bbbb;", "cccc; dddd"]);
        assert_eq!(wrap("short", 80), ["short"]);
    }

    #[test]
    fn colour_bars_are_ticked_at_round_values() {
        // The fig-1 atlas's a2 bar, which read 0.980887, 0.490449, 0.000012.
        assert_eq!(round_ticks(0.000012, 0.980887, 5), [0.25, 0.5, 0.75]);
        let labels: Vec<String> = round_ticks(-0.0031, 0.0012, 5)
            .into_iter()
            .map(tick)
            .collect();
        assert_eq!(labels, ["-0.002", "0"]);
        assert_eq!(round_ticks(0.0, 0.03, 5), [0.0, 0.01, 0.02, 0.03]);
        assert_eq!(round_ticks(2.0, 2.0, 5), [2.0]);
        for (lo, hi) in [(0.13, 0.91), (-7.0, 3.0), (1e-5, 3e-5), (0.4, 0.6)] {
            let ticks = round_ticks(lo, hi, 5);
            assert!((2..=5).contains(&ticks.len()), "{lo} {hi}: {ticks:?}");
            let slack = 1e-9 * (hi - lo);
            assert!(
                ticks.iter().all(|&v| v >= lo - slack && v <= hi + slack),
                "{lo} {hi}: {ticks:?}"
            );
            let steps: Vec<f64> = ticks.windows(2).map(|w| w[1] - w[0]).collect();
            let mantissa = steps[0] / 10f64.powf(steps[0].log10().floor());
            assert!(
                [1.0, 2.0, 2.5, 5.0]
                    .iter()
                    .any(|m| (m - mantissa).abs() < 1e-9),
                "{lo} {hi}: a step of {}",
                steps[0]
            );
        }
    }

    #[test]
    fn tick_labels_are_clean() {
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(2800.0), "2800");
        assert_eq!(tick(0.15000000000000002), "0.15");
    }
}
