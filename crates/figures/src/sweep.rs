//! Farm power against upstream yaw in both wake models (steady Gaussian and DWM).

use super::{init_fonts, FONT};
use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// One labelled curve: (yaw in degrees, farm power in W).
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
}

/// Draw the curves (power in kW) against upstream yaw and write a PNG.
pub fn draw_yaw_sweep(curves: &[Curve], title: &str, path: &Path) -> Result<()> {
    init_fonts();
    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let xs = curves.iter().flat_map(|c| c.points.iter().map(|p| p.0));
    let (x0, x1) = (
        xs.clone().fold(f64::MAX, f64::min),
        xs.fold(f64::MIN, f64::max),
    );
    let ps = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1 / 1e3));
    let (p0, p1) = (
        ps.clone().fold(f64::MAX, f64::min),
        ps.fold(f64::MIN, f64::max),
    );
    let pad = 0.05 * (p1 - p0).max(1.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 26))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, (p0 - pad)..(p1 + pad))?;
    chart
        .configure_mesh()
        .x_desc("upstream yaw γ₀ (°)")
        .y_desc("farm power (kW)")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for c in curves {
        let color = c.color;
        chart
            .draw_series(LineSeries::new(
                c.points.iter().map(|p| (p.0, p.1 / 1e3)),
                color.stroke_width(3),
            ))?
            .label(c.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 25, y)], color.stroke_width(3))
            });
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperMiddle, 18)?;
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
