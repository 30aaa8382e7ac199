//! Clean gain against worst case found, one point per controller (`pareto.png`): where each
//! controller sits between the game's floor (the sensor-blind plan, which no sensor error moves)
//! and its clean ceiling. Up and to the right is better; below the floor line is unsafe.

use super::{init_fonts, tick_label, FONT};
use anyhow::{Context, Result};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One controller: its mean clean gain and mean worst case found (fractions), each with an
/// interval over the seeds (NaN where there is none, e.g. one seed).
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// The controller's name.
    pub label: String,
    /// Clean gain: mean, interval low, interval high.
    pub clean: [f64; 3],
    /// Worst case found: mean, interval low, interval high.
    pub worst: [f64; 3],
}

/// Draw the points with their intervals, the floor (horizontal: the worst case of a sensor-blind
/// controller) and the clean ceiling (vertical: the best clean gain), to `path`.
pub fn draw_pareto(
    points: &[ParetoPoint],
    floor: f64,
    ceiling: f64,
    title: &str,
    path: &Path,
) -> Result<()> {
    init_fonts();
    anyhow::ensure!(!points.is_empty(), "nothing to draw");
    let pct = |v: f64| 100.0 * v;
    let finite = |v: &f64| v.is_finite();
    let xs: Vec<f64> = points
        .iter()
        .flat_map(|p| p.clean)
        .chain([ceiling, 0.0])
        .filter(finite)
        .map(pct)
        .collect();
    let ys: Vec<f64> = points
        .iter()
        .flat_map(|p| p.worst)
        .chain([floor, 0.0])
        .filter(finite)
        .map(pct)
        .collect();
    let range = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let pad = 0.08 * (hi - lo).max(10.0);
        ((lo - pad).max(-100.0 - pad), hi + pad)
    };
    let ((x0, x1), (y0, y1)) = (range(&xs), range(&ys));
    let root = BitMapBackend::new(path, (1000, 760)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 22))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("clean gain G (%)")
        .y_desc("worst case found (%)")
        .x_label_formatter(&|v| tick_label(*v, 0))
        .y_label_formatter(&|v| tick_label(*v, 0))
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()?;
    let grey = RGBColor(90, 90, 90);
    // The bounds as dashed lines across the frame, each with its legend entry.
    let bounds = [
        (
            floor,
            [(x0, pct(floor)), (x1, pct(floor))],
            RGBColor(0, 130, 60),
            format!("floor: sensor-blind plan ({:+.1} %)", pct(floor)),
        ),
        (
            ceiling,
            [(pct(ceiling), y0), (pct(ceiling), y1)],
            RGBColor(30, 90, 200),
            format!("clean ceiling ({:+.1} %)", pct(ceiling)),
        ),
    ];
    for (value, line, color, label) in bounds {
        if value.is_finite() {
            chart
                .draw_series(DashedLineSeries::new(line, 10, 6, color.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
                });
        }
    }
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x0, 0.0), (x1, 0.0)],
        BLACK.mix(0.4),
    )))?;
    for p in points {
        let (x, y) = (pct(p.clean[0]), pct(p.worst[0]));
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let bars = [
            ((pct(p.clean[1]), y), (pct(p.clean[2]), y)),
            ((x, pct(p.worst[1])), (x, pct(p.worst[2]))),
        ];
        for (a, b) in bars {
            if a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite() {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![a, b],
                    grey.stroke_width(2),
                )))?;
            }
        }
        let color = if y >= pct(floor) {
            RGBColor(0, 130, 60)
        } else {
            RGBColor(200, 30, 30)
        };
        chart.draw_series(std::iter::once(Circle::new((x, y), 6, color.filled())))?;
    }
    // One label per position: controllers that coincide (the same model selected by two
    // methods) share it.
    let mut labels: Vec<((f64, f64), Vec<&str>)> = vec![];
    for p in points {
        let at = (pct(p.clean[0]), pct(p.worst[0]));
        if !(at.0.is_finite() && at.1.is_finite()) {
            continue;
        }
        match labels.iter_mut().find(|(q, _)| *q == at) {
            Some((_, names)) => names.push(&p.label),
            None => labels.push((at, vec![&p.label])),
        }
    }
    // Label boxes already placed, in data units: (x from, x to, y from, y to).
    let mut placed: Vec<(f64, f64, f64, f64)> = vec![];
    // About 7.5 px per character of the 15 px font over a plot about 880 px wide, and a line.
    let (char_w, line_h) = (7.5 / 880.0 * (x1 - x0), 0.04 * (y1 - y0));
    for ((x, y), names) in labels {
        let text = names.join(" = ");
        // Right of the point in the left half, left of it in the right half, so that a label
        // never runs off the frame; moved down a line while it would cover another label.
        let right_half = x > 0.5 * (x0 + x1);
        let width = char_w * text.chars().count() as f64;
        let (tx, h, xa, xb) = if right_half {
            let tx = x - 0.01 * (x1 - x0);
            (tx, HPos::Right, tx - width, tx)
        } else {
            let tx = x + 0.01 * (x1 - x0);
            (tx, HPos::Left, tx, tx + width)
        };
        let mut ty = y + 0.01 * (y1 - y0);
        for _ in 0..6 {
            let clash = placed
                .iter()
                .any(|&(a, b, c, d)| xa < b && a < xb && ty < d && c < ty + line_h);
            if !clash {
                break;
            }
            ty -= line_h;
        }
        placed.push((xa, xb, ty, ty + line_h));
        let style = (FONT, 15)
            .into_font()
            .into_text_style(&root)
            .pos(Pos::new(h, VPos::Bottom));
        chart.draw_series(std::iter::once(Text::new(text, (tx, ty), style)))?;
    }
    // The upper left stays empty (a worst case is never above the clean gain): the legend.
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
