//! The paper's Figure 4: six panels against the generation n, one line per method.

use super::Bar;
use super::{init_fonts, FONT};
use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// Panel titles, in the order of `eval::summary::series`.
pub const PANELS: [&str; 6] = [
    "P_n vs A_n",
    "P_n, clean",
    "P_n, procedural noise",
    "PyWake expert vs A_n",
    "P_n, mean over the method's adversaries",
    "all P of the method vs A_n (mean)",
];

/// The marker of method `m` (circle, triangle, square, diamond, repeating) as a polygon in
/// pixels around (`dx`, 0).
fn marker(m: usize, dx: i32) -> Vec<(i32, i32)> {
    let at = |pts: &[(i32, i32)]| pts.iter().map(|&(x, y)| (x + dx, y)).collect();
    match m % 4 {
        0 => at(&(0..12)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i) / 12.0;
                (
                    (4.0 * a.cos()).round() as i32,
                    (4.0 * a.sin()).round() as i32,
                )
            })
            .collect::<Vec<_>>()),
        1 => at(&[(0, -5), (5, 4), (-5, 4)]),
        2 => at(&[(-4, -4), (4, -4), (4, 4), (-4, 4)]),
        _ => at(&[(0, -5), (5, 0), (0, 5), (-5, 0)]),
    }
}

/// One line of Figure 4: its name, its style (colour and marker; `None`: by position) and per
/// panel one value per generation.
pub type SummaryLine = (String, Option<usize>, [Vec<Bar>; 6]);

/// Draw Figure 4 with error bars: per line (name, style, panels) and panel one value per
/// generation, its interval drawn where it has one; `style` picks colour and marker (by default
/// the line's position).
pub fn draw_summary_intervals(data: &[SummaryLine], title: &str, path: &Path) -> Result<()> {
    init_fonts();
    let gens = data.iter().map(|d| d.2[0].len()).max().unwrap_or(0).max(1);
    let root = BitMapBackend::new(path, (1500, 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, (FONT, 24))?;
    // The methods' colours, then lighter ones for the same methods with SA-PPO (style 4 + m:
    // `eval::summary::style`), then darker ones for their recurrent runs (style 8 + m), which
    // keep their method's marker.
    let colors = [
        RGBColor(200, 30, 30),
        RGBColor(30, 90, 200),
        RGBColor(40, 150, 60),
        RGBColor(150, 60, 170),
        RGBColor(240, 130, 120),
        RGBColor(120, 170, 240),
        RGBColor(130, 210, 140),
        RGBColor(205, 150, 220),
        RGBColor(120, 10, 10),
        RGBColor(10, 40, 120),
        RGBColor(15, 85, 30),
        RGBColor(85, 25, 100),
    ];
    for (k, cell) in root.split_evenly((2, 3)).iter().enumerate() {
        let vals = data
            .iter()
            .flat_map(|d| d.2[k].iter().map(|i| 100.0 * i.mean));
        let bounds = data
            .iter()
            .flat_map(|d| d.2[k].iter().flat_map(|i| [100.0 * i.lo, 100.0 * i.hi]));
        let (lo, hi, clipped) = super::gain_axis_range(vals, bounds);
        let mut chart = ChartBuilder::on(cell)
            .caption(
                if clipped {
                    format!("{} (bars clipped)", PANELS[k])
                } else {
                    PANELS[k].to_string()
                },
                (FONT, 18),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(55)
            .build_cartesian_2d(-0.3..(gens as f64 - 0.7), lo..hi)?;
        chart
            .configure_mesh()
            .x_labels(gens.min(12))
            .x_label_formatter(&|x| format!("{:.0}", x))
            .x_desc("generation n")
            .y_desc("G (%)")
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-0.3, 0.0), (gens as f64 - 0.7, 0.0)],
            BLACK.mix(0.4),
        )))?;
        for (m, (name, style, d)) in data.iter().enumerate() {
            // A line with a style (a method's index) keeps that method's colour and marker in
            // every figure; the marker shapes also keep coinciding lines apart (every P_0 is the
            // same model, and a pure Nash mixture repeats an Arms Race step).
            let style = style.unwrap_or(m);
            let c = colors[style % colors.len()];
            // Methods side by side within a generation, so their error bars do not overlap.
            let dx = 0.06 * (m as f64 - 0.5 * (data.len() as f64 - 1.0));
            let pts: Vec<(f64, f64)> = d[k]
                .iter()
                .enumerate()
                .filter(|(_, v)| v.mean.is_finite())
                .map(|(n, v)| (n as f64 + dx, 100.0 * v.mean))
                .collect();
            for (n, v) in d[k].iter().enumerate() {
                if v.lo.is_finite() && v.hi.is_finite() {
                    let (x, l, h) = (n as f64 + dx, 100.0 * v.lo, 100.0 * v.hi);
                    let (lc, hc) = (l.max(lo), h.min(hi));
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(x, lc), (x, hc)],
                        c.stroke_width(1),
                    )))?;
                    for (y, inside) in [(lc, l >= lo), (hc, h <= hi)] {
                        if inside {
                            chart.draw_series(std::iter::once(PathElement::new(
                                vec![(x - 0.04, y), (x + 0.04, y)],
                                c.stroke_width(1),
                            )))?;
                        }
                    }
                }
            }
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (18, 0)], c.stroke_width(2))
                        + Polygon::new(marker(style, 9), c.filled())
                });
            chart.draw_series(
                pts.iter()
                    .map(|&p| EmptyElement::at(p) + Polygon::new(marker(style, 0), c.filled())),
            )?;
        }
        if k == 0 {
            super::draw_legend(&mut chart, SeriesLabelPosition::LowerLeft, 13)?;
        }
    }
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
