//! The paper's time-series figure: one row per signal (wd, ws, power, yaw), one column per
//! turbine; the true signal dashed red, the sensed one solid black, and the band of errors the
//! sensor model allows around the truth in grey. In a turning wind the wd row also shows the
//! simulator's frame direction (dotted blue).

use super::{init_fonts, FONT};
use anyhow::{Context, Result};
use env::{EpisodeTrace, ErrorConfig};
use plotters::prelude::*;
use std::path::Path;

/// One signal of one turbine over an episode.
#[derive(Debug, Clone)]
pub struct SignalTrace {
    /// Axis label, with unit.
    pub label: String,
    /// True values, one per time.
    pub truth: Vec<f64>,
    /// Sensed values, one per time.
    pub sensed: Vec<f64>,
    /// Half-width of the allowed-error band around the truth (0 draws no band).
    pub band: f64,
    /// A reference drawn beside them, one per time (the frame's wind direction; empty: none).
    pub frame: Vec<f64>,
}

/// Draw `columns[t][s]` (turbine t, signal s; every column the same signals in the same
/// order) against `time` (s) and write a PNG.
pub fn draw_time_series(
    time: &[f64],
    columns: &[Vec<SignalTrace>],
    title: &str,
    path: &Path,
) -> Result<()> {
    init_fonts();
    let rows = columns.first().map_or(0, |c| c.len());
    anyhow::ensure!(rows > 0 && !time.is_empty(), "nothing to draw");
    let (w, h) = (560 * columns.len() as u32 + 60, 230 * rows as u32 + 90);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, (FONT, 24))?;
    let cells = root.split_evenly((rows, columns.len()));
    let (t0, t1) = (time[0], time[time.len() - 1].max(time[0] + 1.0));
    let grey = RGBColor(215, 215, 215);
    let red = RGBColor(210, 30, 30);
    for (k, cell) in cells.iter().enumerate() {
        let (r, c) = (k / columns.len(), k % columns.len());
        let s = &columns[c][r];
        let vals = s
            .truth
            .iter()
            .chain(&s.sensed)
            .chain(&s.frame)
            .copied()
            .chain(s.truth.iter().flat_map(|v| [v - s.band, v + s.band]))
            .filter(|v| v.is_finite());
        let (lo, hi) = vals.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        // A signal that barely moves (the upstream wd, an unyawed turbine) still gets an axis
        // at least one display unit tall, so that its tick labels differ.
        let pad = (0.08 * (hi - lo)).max(0.5 - 0.5 * (hi - lo)).max(0.0);
        let caption = if r == 0 {
            format!("turbine {c}")
        } else {
            String::new()
        };
        let mut chart = ChartBuilder::on(cell)
            .caption(caption, (FONT, 20))
            .margin(8)
            .x_label_area_size(if r + 1 == rows { 40 } else { 22 })
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(s.label.as_str())
            .y_label_formatter(&|v| super::tick_label(*v, 1))
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .light_line_style(RGBColor(240, 240, 240));
        if r + 1 == rows {
            mesh.x_desc("time (s)");
        }
        mesh.draw()?;
        if s.band > 0.0 {
            let mut poly: Vec<(f64, f64)> = time
                .iter()
                .zip(&s.truth)
                .map(|(&t, &v)| (t, v + s.band))
                .collect();
            poly.extend(
                time.iter()
                    .zip(&s.truth)
                    .rev()
                    .map(|(&t, &v)| (t, v - s.band)),
            );
            chart.draw_series(std::iter::once(Polygon::new(poly, grey.filled())))?;
        }
        chart
            .draw_series(LineSeries::new(
                time.iter().cloned().zip(s.sensed.iter().cloned()),
                BLACK.stroke_width(2),
            ))?
            .label("sensed")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(
                time.iter().cloned().zip(s.truth.iter().cloned()),
                8,
                5,
                red.stroke_width(2),
            ))?
            .label("true")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
        if !s.frame.is_empty() {
            let blue = RGBColor(30, 80, 200);
            chart
                .draw_series(DashedLineSeries::new(
                    time.iter().cloned().zip(s.frame.iter().cloned()),
                    3,
                    4,
                    blue.stroke_width(2),
                ))?
                .label("frame")
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2))
                });
        }
        if r == 0 && c == 0 {
            super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 14)?;
        }
    }
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// The figure of one episode from its agent-step means, true vs sensed; `bands` draws the
/// allowed errors of an error model (`None` for clean sensors).
pub fn draw_episode(
    trace: &EpisodeTrace,
    bands: Option<&ErrorConfig>,
    title: &str,
    path: &Path,
) -> Result<()> {
    let time: Vec<f64> = trace.steps.iter().map(|s| s.time_s).collect();
    let n = trace.steps[0].truth.len();
    let e = bands.cloned().unwrap_or_else(ErrorConfig::zero);
    // Rows in the paper's order: wd, ws, power, yaw; the reading index and band of each. The
    // yaw sensor also carries the wd error, so its band is b_yaw + b_wd.
    let rows = [
        ("wd (°)", 1usize, e.wd.bias, 1.0),
        ("ws (m/s)", 0, e.ws.bias, 1.0),
        ("power (kW)", 3, e.power.bias, 1e-3),
        ("yaw (°)", 2, e.yaw.bias + e.wd.bias, 1.0),
    ];
    // The frame only where the wind turns (a constant wind's frame is its direction).
    let frame: Vec<f64> = trace.steps.iter().map(|s| s.wd_frame).collect();
    let turns = frame.iter().any(|&f| f != frame[0]);
    let columns: Vec<Vec<SignalTrace>> = (0..n)
        .map(|i| {
            rows.iter()
                .map(|&(label, k, band, scale)| SignalTrace {
                    label: label.to_string(),
                    truth: trace.steps.iter().map(|s| s.truth[i][k] * scale).collect(),
                    sensed: trace.steps.iter().map(|s| s.sensed[i][k] * scale).collect(),
                    band: band * scale,
                    frame: if k == 1 && turns {
                        frame.clone()
                    } else {
                        Vec::new()
                    },
                })
                .collect()
        })
        .collect();
    draw_time_series(&time, &columns, title, path)
}
