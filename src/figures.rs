//! PNG figures of the experiments, drawn with `plotters` on its bitmap backend, laid out like
//! the paper's panels.
//!
//! Text is rendered by plotters' pure-Rust `ab_glyph` path with the DejaVu Sans font embedded
//! from the `dejavu` crate (crates.io, the DejaVu fonts' own free licence), registered once
//! from bytes: no system fonts and no fontconfig are needed, so figures draw the same on a
//! fresh machine or CI.
//!
//! - sweeps ([`draw_sweep`]): a1 (top) and a2 (bottom) against the parameter; IC A filled dots,
//!   IC B open circles (other ICs: squares; continuation up ▲ / down ▽); colour = regime;
//! - fig 9 families ([`draw_sweep_family`]): a2 against c1, colour = f1, marker = regime;
//! - basins ([`draw_basin`]): the map coloured by attractor, the no-roll attractor yellow as
//!   in the paper, the attractor table as legend, IC A marked;
//! - bifurcation diagrams ([`draw_bifurcation`]): stroboscopic x (top) and φ (bottom) against
//!   the parameter, small dots coloured by regime;
//! - time series ([`draw_timeseries`]): x(t) (top) and φ(t) (bottom);
//! - atlases ([`draw_atlas`]): per initial condition, the regime map (periodic motion by
//!   period) and a2 (and the Lyapunov exponent) as heat maps with colour bars;
//! - safe-basin integrity ([`draw_integrity`]): the erosion curves (safe fraction, GIM, LIM,
//!   IF) against the parameter, and every value's basin map, capsized cells black;
//! - continuations of periodic orbits ([`draw_orbit_continuation`]): a1 (top) and a2
//!   (bottom) of every branch against the parameter, stable solid, unstable dashed, colour by
//!   period, bifurcations marked, and a sweep's points in grey if it has one.
//!
//! Each is drawn into memory as a [`Figure`] and written by [`write_png`] through the one
//! atomic writer of [`crate::output`].

use crate::analysis::regime::Regime;
use crate::experiments::atlas::{AtlasCell, AtlasResult, MOTION_CLASSES};
use crate::experiments::basin::{coordinate_symbol, BasinResult};
use crate::experiments::bifurcation::BifurcationResult;
use crate::experiments::family::SweepFamilyResult;
use crate::experiments::integrity::IntegrityResult;
use crate::experiments::orbit_continuation::OrbitContinuationResult;
use crate::experiments::sweep::{SweepResult, SweepRow};
use crate::experiments::timeseries::TimeSeriesResult;
use crate::model::IC_A;
use crate::output::{AtomicFile, OutputError};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// A figure drawn in memory: 8-bit RGB pixels, row by row from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 · width · height` bytes.
    pub rgb: Vec<u8>,
}

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Plotting failed.
    #[error("drawing the figure failed")]
    Draw(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The output path cannot hold a PNG.
    #[error("cannot write a figure to {}: figures are PNG files, so the name must end in .png", .0.display())]
    NotPng(std::path::PathBuf),
    /// Encoding the PNG failed.
    #[error("encoding the PNG failed")]
    Encode(#[from] png::EncodingError),
    /// Writing the file failed.
    #[error(transparent)]
    Write(#[from] OutputError),
}

/// Checks that `path` names a PNG file (`.png`, any case): the only format figures are
/// written in.
pub fn check_png_path(path: &Path) -> Result<(), FigureError> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        Ok(())
    } else {
        Err(FigureError::NotPng(path.to_owned()))
    }
}

/// Writes a figure as a PNG file, atomically.
pub fn write_png(figure: &Figure, path: &Path) -> Result<(), FigureError> {
    check_png_path(path)?;
    let mut file = AtomicFile::create(path)?;
    {
        let mut encoder = png::Encoder::new(&mut file, figure.width, figure.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&figure.rgb)?;
        writer.finish()?;
    }
    Ok(file.commit()?)
}

/// Draws a `width × height` figure with `draw`.
fn render(
    width: u32,
    height: u32,
    draw: impl FnOnce(&Area) -> DrawResult,
) -> Result<Figure, FigureError> {
    register_fonts();
    let mut rgb = vec![255u8; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&root).map_err(FigureError::Draw)?;
        root.present().map_err(|e| FigureError::Draw(Box::new(e)))?;
    }
    Ok(Figure { width, height, rgb })
}

type DrawResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

const FONT: &str = "sans-serif";
const WIDTH: u32 = 1200;

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are valid TrueType fonts; a failure would leave text undrawn, not crash.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
        let _ = plotters::style::register_font(FONT, FontStyle::Italic, dejavu::sans::oblique());
    });
}

/// The colour of a regime.
pub fn regime_colour(r: Regime) -> RGBColor {
    match r {
        Regime::Periodic => RGBColor(31, 90, 180),
        Regime::QuasiPeriodic => RGBColor(30, 150, 60),
        Regime::Chaotic => RGBColor(215, 40, 40),
        Regime::Transient => RGBColor(240, 140, 0),
        Regime::Capsized => RGBColor(0, 0, 0),
        Regime::Diverged => RGBColor(140, 140, 140),
    }
}

const REGIMES: [Regime; 6] = [
    Regime::Periodic,
    Regime::QuasiPeriodic,
    Regime::Chaotic,
    Regime::Transient,
    Regime::Capsized,
    Regime::Diverged,
];

fn font(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().into()
}

fn bold(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().style(FontStyle::Bold).into()
}

/// Splits a parameter line at "; " (or ", ") into lines of at most `max` characters.
fn wrap(text: &str, max: usize) -> Vec<String> {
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
fn title<'a>(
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

fn incomplete_note(c: &crate::experiments::Completeness) -> Option<String> {
    (!c.is_complete()).then(|| format!("INCOMPLETE: {} of {} points", c.present, c.planned))
}

/// A tick label: at most 6 decimals, no trailing zeros, no "-0".
fn tick(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{r}")
}

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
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

fn padded(lo: f64, hi: f64, frac: f64) -> std::ops::Range<f64> {
    let pad = (hi - lo) * frac;
    (lo - pad)..(hi + pad)
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    Dot,
    Ring,
    Square,
    Up,
    Down,
    Cross,
    Block,
}

fn marker<DB: DrawingBackend, CT: CoordTranslate>(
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

fn ic_shape(label: &str) -> Shape {
    match label {
        "A" => Shape::Dot,
        "B" => Shape::Ring,
        "up" => Shape::Up,
        "down" => Shape::Down,
        _ => Shape::Square,
    }
}

fn ic_legend(label: &str) -> String {
    let fmt = |s: [f64; 4]| format!("({}, {}, {}, {})", s[0], s[1], s[2], s[3]);
    match label {
        "A" => format!("IC A {}", fmt(IC_A)),
        "B" => format!("IC B {}", fmt(crate::model::IC_B)),
        "up" => "continuation, parameter increasing".into(),
        "down" => "continuation, parameter decreasing".into(),
        other => format!("IC {other}"),
    }
}

/// A horizontal legend of (marker, colour, text) entries, wrapped over lines.
fn legend(area: &Area, entries: &[(Shape, RGBColor, String)]) -> DrawResult {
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

fn legend_box(area: &Area, x: i32, y: i32, colour: RGBColor, text: &str) -> DrawResult {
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
type Line = (Vec<(f64, f64)>, RGBColor, bool);

#[allow(clippy::too_many_arguments)]
fn panel(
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

fn regimes_present(it: impl Iterator<Item = Regime>) -> Vec<Regime> {
    let seen: Vec<Regime> = it.collect();
    REGIMES
        .iter()
        .copied()
        .filter(|r| seen.contains(r))
        .collect()
}

/// Draws a frequency-response sweep: a1 (top panel) and a2 (bottom panel) against the
/// parameter; markers by IC, colour by regime.
pub fn draw_sweep(result: &SweepResult, title_text: &str) -> Result<Figure, FigureError> {
    render(WIDTH, 1000, |root| draw_sweep_on(root, result, title_text))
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
    root.fill(&WHITE)?;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let (_, h) = rest.dim_in_pixel();
    let (panels, leg) = rest.split_vertically(h - 70);
    let areas = panels.split_evenly((2, 1));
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
        panel(
            area,
            xr.clone(),
            0.0..ymax * 1.08,
            sym,
            y_desc,
            &sweep_points(&rows, a2),
            &[],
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
    legend(&leg, &entries)?;
    Ok(())
}

/// Draws a family of sweeps (fig 9): a2 against the parameter, one colour per member,
/// marker by regime (● periodic, ■ quasi-periodic, × chaotic, ▲ transient, ○ capsized).
pub fn draw_sweep_family(
    result: &SweepFamilyResult,
    title_text: &str,
) -> Result<Figure, FigureError> {
    render(WIDTH, 800, |root| draw_family_on(root, result, title_text))
}

const FAMILY_COLOURS: [RGBColor; 6] = [
    RGBColor(31, 90, 180),
    RGBColor(30, 150, 60),
    RGBColor(240, 140, 0),
    RGBColor(215, 40, 40),
    RGBColor(130, 60, 170),
    RGBColor(0, 0, 0),
];

fn regime_shape(r: Regime) -> Shape {
    match r {
        Regime::Periodic => Shape::Dot,
        Regime::QuasiPeriodic => Shape::Square,
        Regime::Chaotic => Shape::Cross,
        Regime::Transient => Shape::Up,
        Regime::Capsized | Regime::Diverged => Shape::Ring,
    }
}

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

trait RgbOf {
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

/// Draws a basin of attraction: cells coloured by attractor (the no-roll attractor yellow,
/// as in the paper), the attractor table as legend, IC A marked when it lies in the window.
pub fn draw_basin(result: &BasinResult, title_text: &str) -> Result<Figure, FigureError> {
    let legend_h = basin_legend_height(result);
    render(WIDTH, 1010 + legend_h, |root| {
        draw_basin_on(root, result, title_text)
    })
}

/// The most attractors a basin's legend lists (the ones with most cells); the others are
/// summed up in one line, and all are in the attractor table.
const LEGEND_ATTRACTORS: usize = 12;

/// The attractors the legend lists, by id, and how many are left out.
fn legend_attractors(result: &BasinResult) -> (Vec<usize>, usize) {
    let mut by_cells: Vec<usize> = (0..result.attractors.len()).collect();
    by_cells.sort_by_key(|&id| (std::cmp::Reverse(result.attractors[id].cells), id));
    by_cells.truncate(LEGEND_ATTRACTORS);
    by_cells.sort_unstable();
    let left_out = result.attractors.len() - by_cells.len();
    (by_cells, left_out)
}

fn basin_legend_height(result: &BasinResult) -> u32 {
    let (listed, left_out) = legend_attractors(result);
    20 + 28 * (listed.len() + usize::from(left_out > 0)).max(1) as u32
}

fn draw_basin_on(root: &Area, result: &BasinResult, title_text: &str) -> DrawResult {
    let legend_h = basin_legend_height(result);
    root.fill(&WHITE)?;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let (_, h) = rest.dim_in_pixel();
    let (map_area, leg) = rest.split_vertically(h - legend_h);
    let spec = &result.spec;
    let (du, dv) = (spec.u.spacing(), spec.v.spacing());
    let (u0, u1) = (
        spec.u.from.min(spec.u.to) - du.abs() / 2.0,
        spec.u.from.max(spec.u.to) + du.abs() / 2.0,
    );
    let (v0, v1) = (
        spec.v.from.min(spec.v.to) - dv.abs() / 2.0,
        spec.v.from.max(spec.v.to) + dv.abs() / 2.0,
    );
    // Square-ish map: centre a square drawing area.
    let (w, hm) = map_area.dim_in_pixel();
    let side = hm.min(w - 40);
    let left = (w - side) / 2;
    let (_, right_part) = map_area.split_horizontally(left);
    let (sq, _) = right_part.split_horizontally(side);
    let mut chart = ChartBuilder::on(&sq)
        .margin(10)
        .x_label_area_size(55)
        .y_label_area_size(90)
        .build_cartesian_2d(u0..u1, v0..v1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(coordinate_symbol(spec.u.coord))
        .y_desc(coordinate_symbol(spec.v.coord))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(font(16))
        .axis_desc_style(font(22))
        .draw()?;
    let colours: Vec<RGBColor> = result
        .attractor_colours()
        .into_iter()
        .map(|[r, g, b]| RGBColor(r, g, b))
        .collect();
    chart.draw_series(result.cells.iter().map(|c| {
        let (hu, hv) = (du.abs() / 2.0, dv.abs() / 2.0);
        Rectangle::new(
            [(c.u - hu, c.v - hv), (c.u + hu, c.v + hv)],
            colours[c.attractor].filled(),
        )
    }))?;
    // Mark IC A if the plane holds it.
    let ic_a = crate::model::State::from(IC_A);
    let others_match = (0..4)
        .filter(|&i| i != spec.u.coord && i != spec.v.coord)
        .all(|i| (spec.base.initial[i] - ic_a[i]).abs() < 1e-12);
    let (ua, va) = (ic_a[spec.u.coord], ic_a[spec.v.coord]);
    if others_match && ua >= u0 && ua <= u1 && va >= v0 && va <= v1 {
        chart.draw_series(std::iter::once(
            EmptyElement::at((ua, va))
                + Circle::new((0, 0), 7, WHITE.filled())
                + Circle::new((0, 0), 7, BLACK.stroke_width(2))
                + Text::new("A", (10, -10), bold(18).color(&BLACK)),
        ))?;
    }
    let mut y = 20;
    let (listed, left_out) = legend_attractors(result);
    for a in listed.iter().map(|&id| &result.attractors[id]) {
        let mut text = if !a.settled {
            format!("#{}: not settled (transient), mean a₂ = {:.4}", a.id, a.a2)
        } else if a.no_roll {
            format!("#{}: no roll (a₂ = 0)", a.id)
        } else {
            format!("#{}: roll, a₂ = {:.4}", a.id, a.a2)
        };
        let kind = match (a.regime, a.period) {
            (Regime::Capsized, _) => "capsized".to_string(),
            (Regime::Diverged, _) => "diverged".to_string(),
            (_, Some(p)) if a.section_points.len() == p as usize => format!("period-{p}"),
            (r, _) => r.to_string(),
        };
        text.push_str(&format!(", {kind}, a₁ = {:.4}", a.a1));
        if let Some(m) = a.mirror_of {
            text.push_str(&format!(", mirror image (φ → −φ) of #{m}"));
        }
        text.push_str(&format!(" — {:.1}% of cells", 100.0 * a.fraction));
        legend_box(&leg, 60, y, colours[a.id], &text)?;
        y += 28;
    }
    if left_out > 0 {
        let share: f64 = result
            .attractors
            .iter()
            .filter(|a| !listed.contains(&a.id))
            .map(|a| a.fraction)
            .sum();
        leg.draw(&Text::new(
            format!(
                "… and {left_out} more attractors with {:.1}% of the cells (all in the attractor table)",
                100.0 * share
            ),
            (90, y - 8),
            font(17),
        ))?;
    }
    Ok(())
}

/// Draws a stroboscopic bifurcation diagram: x (top) and φ (bottom) at t = k·2π/Ω against the
/// parameter, small dots coloured by regime.
pub fn draw_bifurcation(
    result: &BifurcationResult,
    title_text: &str,
) -> Result<Figure, FigureError> {
    render(WIDTH, 1000, |root| {
        draw_bifurcation_on(root, result, title_text)
    })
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

/// Draws a time series: x(t) (top) and φ(t) (bottom) over the recorded window.
pub fn draw_timeseries(series: &TimeSeriesResult, title_text: &str) -> Result<Figure, FigureError> {
    render(WIDTH, 900, |root| {
        draw_timeseries_on(root, series, title_text)
    })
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
    let period = s
        .period
        .map(|p| format!(", period {p}"))
        .unwrap_or_default();
    let lyap = s
        .lyapunov
        .map(|l| format!(", λ₁ = {l:.2e}"))
        .unwrap_or_default();
    info.draw(&Text::new(
        format!(
            "steady window (last {}%): a₁ = {:.4}, a₂ = {:.4}, {}{period}{lyap}",
            (s.spec.run.steady_fraction * 100.0).round(),
            s.a1,
            s.a2,
            s.regime
        ),
        (30, 8),
        font(18),
    ))?;
    Ok(())
}

/// An RGB colour of [`crate::palette`] (or the experiments' own) as plotters' colour.
fn rgb([r, g, b]: [u8; 3]) -> RGBColor {
    RGBColor(r, g, b)
}

/// Draws an atlas: for each initial condition a row of panels — the regime map, a2 as a heat
/// map, and the largest Lyapunov exponent as one when it was computed — with the axes in the
/// parameters' symbols and colour bars.
pub fn draw_atlas(result: &AtlasResult, title_text: &str) -> Result<Figure, FigureError> {
    let rows = result.labels().len().max(1) as u32;
    let panels = if result.spec.diagnostics.lyapunov {
        3
    } else {
        2
    };
    render(560 * panels, 120 + 520 * rows, |root| {
        draw_atlas_on(root, result, title_text, panels)
    })
}

fn draw_atlas_on(root: &Area, result: &AtlasResult, title_text: &str, panels: u32) -> DrawResult {
    root.fill(&WHITE)?;
    let note = incomplete_note(&result.completeness);
    let rest = title(root, title_text, note.as_deref())?;
    let labels = result.labels();
    let rows = rest.split_evenly((labels.len().max(1), 1));
    let s = &result.spec;
    let (dx, dy) = (s.x.spacing_or(1.0), s.y.spacing_or(1.0));
    let range = |r: &crate::experiments::ParamRange, d: f64| {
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
                // The colour bar, lo at the bottom.
                let (_, h) = bar.dim_in_pixel();
                let (top, bottom) = (40i32, h as i32 - 50);
                for py in top..bottom {
                    let t = f64::from(bottom - py) / f64::from(bottom - top);
                    bar.draw(&Rectangle::new(
                        [(4, py), (22, py + 1)],
                        rgb(crate::palette::heat(t)).filled(),
                    ))?;
                }
                for (t, y) in [(0.0, bottom), (0.5, (top + bottom) / 2), (1.0, top)] {
                    let v = lo + t * (hi - lo);
                    bar.draw(&Text::new(tick(v), (26, y - 6), font(12)))?;
                }
            }
        }
    }
    Ok(())
}

/// Draws a safe-basin integrity study: the erosion curves (safe fraction, GIM, LIM, IF)
/// against the parameter on top, every value's basin map below (capsizing cells black).
pub fn draw_integrity(result: &IntegrityResult, title_text: &str) -> Result<Figure, FigureError> {
    let n = result.points.len().max(1);
    let columns = n.min(8);
    let rows = n.div_ceil(columns) as u32;
    render(WIDTH, 700 + 170 * rows, |root| {
        draw_integrity_on(root, result, title_text, columns)
    })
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
    let series: Vec<(&str, RGBColor, crate::experiments::integrity::Reading)> =
        crate::experiments::integrity::MEASURE_NAMES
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

/// The parts of a polyline with `lo ≤ x ≤ hi`, cut where it crosses them.
fn clipped(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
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

/// Draws a continuation of periodic orbits: a1 (top panel) and a2 (bottom panel) of every
/// branch against the parameter, stable stretches solid and unstable ones dashed, colour by
/// period; folds ■, flips ●, Neimark–Sacker points ▲.
pub fn draw_orbit_continuation(
    result: &OrbitContinuationResult,
    title_text: &str,
) -> Result<Figure, FigureError> {
    render(WIDTH, 1000, |root| {
        draw_orbit_continuation_on(root, result, title_text)
    })
}

fn draw_orbit_continuation_on(
    root: &Area,
    result: &OrbitContinuationResult,
    title_text: &str,
) -> DrawResult {
    use crate::continuation::branch::BifurcationKind;
    root.fill(&WHITE)?;
    let note = match &result.diagram {
        Err(why) => Some(format!("no orbit at the start: {why}")),
        Ok(_) => incomplete_note(&result.completeness),
    };
    let rest = title(root, title_text, note.as_deref())?;
    let (_, h) = rest.dim_in_pixel();
    let (panels, leg) = rest.split_vertically(h - 70);
    let areas = panels.split_evenly((2, 1));
    let s = &result.spec;
    let (lo, hi) = (s.from.min(s.to), s.from.max(s.to));
    let xr = padded(lo, hi, 0.02);
    let mut periods: Vec<u32> = result.branches().iter().map(|b| b.period).collect();
    periods.sort_unstable();
    periods.dedup();
    for (k, area) in areas.iter().enumerate() {
        let pick = |o: &crate::continuation::orbit::PeriodicOrbit| if k == 0 { o.a1 } else { o.a2 };
        let mut lines = Vec::new();
        for b in result.branches() {
            let colour = rgb(crate::palette::period(b.period));
            // Stretches of one stability, each starting at the previous one's last point.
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
        // The sweep's points (if any) under the bifurcations' markers.
        let grey = RGBColor(140, 140, 140);
        let sweep_points = result.sweep.iter().flat_map(|sweep| {
            sweep.rows.iter().map(move |r| {
                let y = if k == 0 { r.a1 } else { r.a2 };
                ((r.value, y), ic_shape(&r.ic), grey, 3)
            })
        });
        let markers: Vec<((f64, f64), Shape, RGBColor, i32)> = sweep_points
            .chain(result.bifurcations().iter().map(|f| {
                let shape = match f.kind {
                    BifurcationKind::Fold => Shape::Block,
                    BifurcationKind::Flip => Shape::Dot,
                    BifurcationKind::NeimarkSacker => Shape::Up,
                };
                ((f.value, pick(&f.orbit)), shape, RGBColor(0, 0, 0), 5)
            }))
            .collect();
        // Branches are followed beyond the range (see the continuation's settings); the
        // panel shows the range.
        let inside = |v: f64| (lo..=hi).contains(&v);
        let lines: Vec<Line> = lines
            .into_iter()
            .flat_map(|(points, colour, dashed)| {
                clipped(&points, lo, hi)
                    .into_iter()
                    .map(move |part| (part, colour, dashed))
            })
            .collect();
        let markers: Vec<_> = markers.into_iter().filter(|m| inside(m.0 .0)).collect();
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
        panel(
            area,
            xr.clone(),
            0.0..ymax * 1.08,
            s.param.symbol(),
            y_desc,
            &markers,
            &lines,
        )?;
    }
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
    if let Some(sweep) = &result.sweep {
        for label in sweep.labels() {
            entries.push((
                ic_shape(&label),
                RGBColor(140, 140, 140),
                format!("sweep, {}", ic_legend(&label)),
            ));
        }
    }
    legend(&leg, &entries)?;
    Ok(())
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
    fn tick_labels_are_clean() {
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(2800.0), "2800");
        assert_eq!(tick(0.15000000000000002), "0.15");
    }
}
