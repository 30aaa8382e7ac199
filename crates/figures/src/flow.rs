//! The hub-height flow-field picture with the turbines drawn (the paper's Figure 2).

use super::colormap::viridis;
use super::{init_fonts, FONT};
use anyhow::{Context, Result};
use physics::dwm::FlowField;
use plotters::prelude::*;
use std::path::Path;

/// Draw the streamwise velocity of `field` as a heatmap with a colour bar, each rotor as a
/// thick segment turned by its yaw, and `title` on top; write it to `path` as PNG.
pub fn draw_flow_field(field: &FlowField, title: &str, path: &Path) -> Result<()> {
    init_fonts();
    let (nx, ny) = (field.x.len(), field.y.len());
    let (x0, x1) = (field.x[0], field.x[nx - 1]);
    let (y0, y1) = (field.y[0], field.y[ny - 1]);
    let plot_w = 1300u32;
    let plot_h = ((plot_w as f64) * (y1 - y0) / (x1 - x0)).clamp(250.0, 900.0) as u32;
    let (w, h) = (plot_w + 320, plot_h + 140);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(plot_w + 120);
    let (u_min, u_max) = field.u_range();
    let scale = |u: f64| (u - u_min) / (u_max - u_min);

    let mut chart = ChartBuilder::on(&main)
        .caption(title, (FONT, 26))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("downstream distance x (m)")
        .y_desc("lateral distance y (m)")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .draw()?;
    let dx = (x1 - x0) / (nx - 1) as f64;
    let dy = (y1 - y0) / (ny - 1) as f64;
    chart.draw_series((0..ny).flat_map(|iy| {
        (0..nx).map(move |ix| {
            let (x, y) = (field.x[ix], field.y[iy]);
            let c = viridis(scale(field.u[iy * nx + ix]));
            Rectangle::new(
                [
                    ((x - dx / 2.0).max(x0), (y - dy / 2.0).max(y0)),
                    ((x + dx / 2.0).min(x1), (y + dy / 2.0).min(y1)),
                ],
                c.filled(),
            )
        })
    }))?;
    // Rotors seen from above: a segment of length D normal to the rotor axis. γ > 0 turns
    // the axis toward −y (the wake is pushed to the right looking downstream).
    for (k, &(cx, cy)) in field.rotors.iter().enumerate() {
        let g = field.yaw_deg[k].to_radians();
        let (tx, ty) = (g.sin(), g.cos());
        let r = field.diameter / 2.0;
        let seg = vec![(cx - r * tx, cy - r * ty), (cx + r * tx, cy + r * ty)];
        chart.draw_series(LineSeries::new(seg.clone(), WHITE.stroke_width(7)))?;
        chart.draw_series(LineSeries::new(seg, BLACK.stroke_width(3)))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("WT{k}"),
            (cx + 0.3 * r, cy + 1.25 * r),
            (FONT, 18).into_font().color(&WHITE),
        )))?;
    }

    // Colour bar, labelled on its left.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(75)
        .margin_left(20)
        .margin_right(60)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, u_min..u_max)?;
    let steps = 200;
    cb.draw_series((0..steps).map(|k| {
        let a = u_min + (u_max - u_min) * k as f64 / steps as f64;
        let b = u_min + (u_max - u_min) * (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], viridis(scale(a)).filled())
    }))?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("u (m/s)")
        .y_label_formatter(&|v| super::tick_label(*v, 1))
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()?;
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
