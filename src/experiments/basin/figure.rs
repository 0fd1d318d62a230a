//! The figure of a basin: the map coloured by attractor (the no-roll attractor yellow, as in
//! the paper), the attractor table as legend, IC A marked when the plane holds it.

use super::{coordinate_symbol, BasinResult};
use crate::analysis::regime::Regime;
use crate::experiments::ExperimentResult;
use crate::figures::plot::{bold, font, incomplete_note, legend_box, tick, title};
use crate::figures::{render, Area, Draw, DrawResult, Figure, FigureError, WIDTH};
use crate::model::IC_A;
use plotters::prelude::*;

impl Draw for BasinResult {
    fn figure(&self) -> Result<Figure, FigureError> {
        let legend_h = basin_legend_height(self);
        let title = self.title();
        render(WIDTH, 1010 + legend_h, |root| {
            draw_basin_on(root, self, &title)
        })
    }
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
    draw_legend(&leg, result, &colours)
}

/// The legend: a line per attractor listed (with its colour, kind, amplitudes and share), and
/// one for those left out.
fn draw_legend(leg: &Area, result: &BasinResult, colours: &[RGBColor]) -> DrawResult {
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
        legend_box(leg, 60, y, colours[a.id], &text)?;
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
