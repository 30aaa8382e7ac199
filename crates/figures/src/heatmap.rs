//! The gauntlet heatmap (the paper's Figure 3): protagonists down, environments across, each
//! cell coloured by its mean power gain and labelled with mean ± standard error.

use super::{init_fonts, FONT};
use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// Diverging colour for gain `g` (fraction) on the symmetric scale ±`span`: red below zero,
/// white at zero, blue above.
fn diverging(g: f64, span: f64) -> RGBColor {
    let t = (g / span).clamp(-1.0, 1.0);
    let mix = |a: f64, b: f64, f: f64| (a + (b - a) * f).round() as u8;
    if t < 0.0 {
        let f = -t;
        RGBColor(
            mix(255.0, 178.0, f),
            mix(255.0, 24.0, f),
            mix(255.0, 43.0, f),
        )
    } else {
        RGBColor(
            mix(255.0, 33.0, t),
            mix(255.0, 102.0, t),
            mix(255.0, 172.0, t),
        )
    }
}

/// Width (px) of the row labels' area: room for the widest name at 16 px, its tick and the
/// axis description beside it, and never less than 110 px, so that a long name ("self-play
/// guarded") widens the figure instead of running off its left edge.
fn row_label_width(rows: &[String]) -> Result<u32> {
    let font = (FONT, 16).into_font();
    let mut widest = 0;
    for r in rows {
        let (w, _) = font
            .box_size(r)
            .map_err(|e| anyhow::anyhow!("cannot measure the label {r}: {e:?}"))?;
        widest = widest.max(w);
    }
    Ok(110.max(widest + 36))
}

/// Draw the matrix `mean[r][c]` ± `se[r][c]` (fractions) with row and column labels; a NaN
/// mean is an empty cell, drawn grey with "–".
pub fn draw_heatmap(
    rows: &[String],
    cols: &[String],
    mean: &[Vec<f64>],
    se: &[Vec<f64>],
    title: &str,
    path: &Path,
) -> Result<()> {
    init_fonts();
    let (nr, nc) = (rows.len(), cols.len());
    anyhow::ensure!(nr > 0 && nc > 0, "an empty matrix");
    let cell_w = 120u32;
    let cell_h = 60u32;
    let label_w = row_label_width(rows)?;
    let (w, h) = (nc as u32 * cell_w + label_w + 150, nr as u32 * cell_h + 250);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let span = mean
        .iter()
        .flatten()
        .filter(|g| g.is_finite())
        .map(|g| g.abs())
        .fold(0.0f64, f64::max)
        .max(0.01);
    let (top, bottom) = root.split_vertically(h - 60);
    let mut chart = ChartBuilder::on(&top)
        .caption(title, (FONT, 22))
        .margin(20)
        .x_label_area_size(40)
        .y_label_area_size(label_w)
        .build_cartesian_2d(0.0..nc as f64, 0.0..nr as f64)?;
    let rows_owned: Vec<String> = rows.to_vec();
    let cols_owned: Vec<String> = cols.to_vec();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nc * 2 + 1)
        .y_labels(nr * 2 + 1)
        .x_label_formatter(&|x| {
            let k = (x - 0.5).round();
            if (x - 0.5 - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < cols_owned.len() {
                cols_owned[k as usize].clone()
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|y| {
            let k = (y - 0.5).round();
            if (y - 0.5 - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < rows_owned.len() {
                // Row 0 at the top.
                rows_owned[rows_owned.len() - 1 - k as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc("environment")
        .y_desc("protagonist")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()?;
    for r in 0..nr {
        for c in 0..nc {
            let y0 = (nr - 1 - r) as f64;
            let g = mean[r][c];
            let fill = if g.is_finite() {
                diverging(g, span)
            } else {
                RGBColor(235, 235, 235)
            };
            chart.draw_series(std::iter::once(Rectangle::new(
                [(c as f64, y0), (c as f64 + 1.0, y0 + 1.0)],
                fill.filled(),
            )))?;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(c as f64, y0), (c as f64 + 1.0, y0 + 1.0)],
                RGBColor(200, 200, 200).stroke_width(1),
            )))?;
            if !g.is_finite() {
                chart.draw_series(std::iter::once(Text::new(
                    "–",
                    (c as f64 + 0.45, y0 + 0.55),
                    (FONT, 15).into_font().color(&BLACK),
                )))?;
                continue;
            }
            let dark = (g / span).abs() > 0.6;
            let color = if dark { WHITE } else { BLACK };
            let style = (FONT, 15).into_font().color(&color);
            chart.draw_series(std::iter::once(Text::new(
                format!("{:+.1} %", 100.0 * g),
                (c as f64 + 0.2, y0 + 0.68),
                style.clone(),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("± {:.1}", 100.0 * se[r][c]),
                (c as f64 + 0.25, y0 + 0.35),
                style,
            )))?;
        }
    }
    // Colour key along the bottom right.
    let key = bottom;
    let (kx, ky) = (w as i32 - 260, 22);
    for k in 0..100 {
        let g = span * (k as f64 / 50.0 - 1.0);
        key.draw(&Rectangle::new(
            [(kx + 2 * k, ky), (kx + 2 * k + 2, ky + 14)],
            diverging(g, span).filled(),
        ))?;
    }
    let small = (FONT, 13).into_font().color(&BLACK);
    key.draw(&Text::new(
        format!("{:+.0} %", -100.0 * span),
        (kx - 10, ky + 18),
        small.clone(),
    ))?;
    key.draw(&Text::new("0", (kx + 97, ky + 18), small.clone()))?;
    key.draw(&Text::new(
        format!("{:+.0} %", 100.0 * span),
        (kx + 180, ky + 18),
        small.clone(),
    ))?;
    key.draw(&Text::new(
        "mean power gain vs baseline",
        (kx, ky - 18),
        small,
    ))?;
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
