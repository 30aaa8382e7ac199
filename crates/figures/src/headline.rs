//! The headline figure over seed replicates: per protagonist role (each method's selected
//! protagonist, P0, PyWake, the sensor-blind plan) its worst case in the zoo, its worst scripted
//! attack and its gain against its own best response — every seed as a dot, the mean as a bar
//! end, the Student-t 95 % interval as an error bar.

use super::{init_fonts, Bar, FONT};
use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// One role's value of one series over the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Per seed (NaN: none).
    pub values: Vec<f64>,
    /// Their mean and interval.
    pub bar: Bar,
}

/// Draw `headline.png`: per role (in order) its three cells (worst case in the zoo, worst
/// scripted attack, own best response), over `k` seeds.
pub fn draw_headline(roles: &[String], k: usize, cells: &[[Cell; 3]], path: &Path) -> Result<()> {
    init_fonts();
    let series: [(usize, &str, RGBColor, f64); 3] = [
        (0, "worst case in the zoo", RGBColor(30, 90, 200), -0.26),
        (1, "worst scripted attack", RGBColor(120, 60, 170), 0.0),
        (2, "own best response", RGBColor(200, 30, 30), 0.26),
    ];
    // Value range over every dot and mean, widened for the intervals (clipped if far wider).
    let (mut vals, mut bounds) = (vec![], vec![]);
    for role in &cells[..roles.len()] {
        for (m, ..) in series {
            let s = &role[m];
            vals.extend(s.values.iter().chain([&s.bar.mean]).map(|v| 100.0 * v));
            bounds.extend([100.0 * s.bar.lo, 100.0 * s.bar.hi]);
        }
    }
    let (lo, hi, clipped) = super::gain_axis_range(vals, bounds);
    // Headroom above the highest bar for the legend (upper right).
    let hi = hi + 0.2 * (hi - lo);
    let root = BitMapBackend::new(path, (1200, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let title = if k == 1 {
        "Worst-case power gain: zoo, scripted attacks and best response (one seed)".to_string()
    } else {
        format!(
            "Worst-case power gain: zoo, scripted attacks and best response, mean and 95 % t-interval over {k} seeds{}",
            if clipped { " (bars clipped)" } else { "" }
        )
    };
    let n = roles.len();
    let names = roles.to_vec();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 22))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..n as f64, lo..hi)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * n + 1)
        .x_label_formatter(&|x| {
            let i = (x - 0.5).round();
            if (x - 0.5 - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                names[i as usize].clone()
            } else {
                String::new()
            }
        })
        .y_desc("power gain G (%)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (n as f64, 0.0)],
        BLACK.mix(0.5),
    )))?;
    for (row, (m, label, color, dx)) in series.into_iter().enumerate() {
        let mut first = true;
        for (i, role) in cells[..n].iter().enumerate() {
            let s = &role[m];
            if s.bar.mean.is_nan() {
                continue;
            }
            let x = i as f64 + 0.5 + dx;
            // The mean as a bar from zero, the seeds as dots, the interval as an error bar.
            let bar = chart.draw_series(std::iter::once(Rectangle::new(
                [(x - 0.1, 0.0), (x + 0.1, 100.0 * s.bar.mean)],
                color.mix(0.35).filled(),
            )))?;
            if first {
                bar.label(label).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 18, y + 6)], color.mix(0.5).filled())
                });
                first = false;
            }
            chart.draw_series(s.values.iter().filter(|v| v.is_finite()).enumerate().map(
                |(j, v)| {
                    let jitter = 0.16 * (j as f64 - 0.5 * (k as f64 - 1.0)) / k as f64;
                    Circle::new((x + jitter, 100.0 * v), 4, color.filled())
                },
            ))?;
            if s.bar.lo.is_finite() {
                let (l, h) = (100.0 * s.bar.lo, 100.0 * s.bar.hi);
                let (lc, hc) = (l.max(lo), h.min(hi));
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, lc), (x, hc)],
                    RGBColor(70, 70, 70).stroke_width(2),
                )))?;
                // A cap where the interval ends inside the frame.
                for (v, inside) in [(lc, l >= lo), (hc, h <= hi)] {
                    if inside {
                        chart.draw_series(std::iter::once(PathElement::new(
                            vec![(x - 0.05, v), (x + 0.05, v)],
                            RGBColor(70, 70, 70).stroke_width(2),
                        )))?;
                    }
                }
            }
            // The mean's value along the bottom of the frame, under its bar, one line per
            // series so that neighbours do not overlap.
            chart.draw_series(std::iter::once(Text::new(
                format!("{:+.1} %", 100.0 * s.bar.mean),
                (x - 0.12, lo + (0.03 + 0.035 * row as f64) * (hi - lo)),
                (FONT, 13).into_font().color(&color),
            )))?;
        }
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 15)?;
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
