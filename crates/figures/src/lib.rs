//! Figures, drawn with plotters on a bitmap and written as PNG. Text uses the vendored DejaVu
//! Sans (`assets/fonts`), so no system font is needed.

pub mod colormap;
pub mod flow;
pub mod headline;
pub mod heatmap;
pub mod labels;
pub mod pareto;
pub mod summary;
pub mod sweep;
pub mod timeseries;

use std::sync::Once;

/// A value and its interval (NaN bounds: no error bar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    /// The value (the mean).
    pub mean: f64,
    /// Lower end of its interval.
    pub lo: f64,
    /// Upper end of its interval.
    pub hi: f64,
}

/// The font family every figure uses.
pub const FONT: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Register the vendored font with plotters (idempotent).
pub fn init_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, plotters::style::FontStyle::Normal, FONT_BYTES)
            .unwrap_or_else(|_| panic!("vendored DejaVu Sans is a valid font"));
    });
}

/// The y range (in %) of a chart of gains with error bars: the `values` (means and per-seed
/// points) padded, widened to hold the interval `bounds` by at most half the values' span (at
/// least 10 points) on either side, and never below −100 % (no power at all). Returns (lo, hi,
/// whether some bound falls outside and is clipped at the frame). With two or three seeds a t
/// interval can be many times wider than the data; the data stay readable and the table holds
/// the interval's numbers.
pub fn gain_axis_range(
    values: impl IntoIterator<Item = f64>,
    bounds: impl IntoIterator<Item = f64>,
) -> (f64, f64, bool) {
    let fin = |v: f64| v.is_finite();
    let (mut lo, mut hi) = values
        .into_iter()
        .filter(|v| fin(*v))
        .fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let span = (hi - lo).max(10.0);
    let (min_lo, max_hi) = ((lo - 0.5 * span).max(-100.0), hi + 0.5 * span);
    let mut clipped = false;
    for b in bounds.into_iter().filter(|v| fin(*v)) {
        if b < min_lo || b > max_hi {
            clipped = true;
        }
        lo = lo.min(b.max(min_lo));
        hi = hi.max(b.min(max_hi));
    }
    let pad = 0.06 * (hi - lo).max(1.0);
    ((lo - pad).max(-100.0 - pad), hi + pad, clipped)
}

/// The series legend every figure draws: framed, on a nearly opaque white, in the vendored
/// font at `size` px, at `position`.
pub fn draw_legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut plotters::chart::ChartContext<'a, plotters::prelude::BitMapBackend<'a>, CT>,
    position: plotters::chart::SeriesLabelPosition,
    size: u32,
) -> anyhow::Result<()> {
    use plotters::style::{Color, BLACK, WHITE};
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, size))
        .draw()?;
    Ok(())
}

/// A tick label with `decimals` digits after the point, never `-0.0`, and a trailing space
/// that keeps a left axis' label clear of its tick mark.
pub fn tick_label(v: f64, decimals: usize) -> String {
    let scale = 10f64.powi(decimals as i32);
    // Adding +0.0 turns a rounded −0 into +0.
    let r = (v * scale).round() / scale + 0.0;
    format!("{r:.decimals$} ")
}

#[cfg(test)]
mod tests {
    #[test]
    fn tick_labels_have_no_negative_zero() {
        assert_eq!(super::tick_label(-0.01, 1), "0.0 ");
        assert_eq!(super::tick_label(-1e-17, 1), "0.0 ");
        assert_eq!(super::tick_label(-0.26, 1), "-0.3 ");
        assert_eq!(super::tick_label(6.0, 1), "6.0 ");
    }

    #[test]
    fn gain_axis_range_holds_the_data_and_clips_wide_intervals() {
        let (lo, hi, clipped) = super::gain_axis_range([-20.0, 10.0], [-25.0, 15.0]);
        assert!(lo < -25.0 && hi > 15.0 && !clipped);
        // A df = 1 interval of ±200 %: clipped to half the data's span beyond it.
        let (lo, hi, clipped) = super::gain_axis_range([-20.0, 10.0], [-220.0, 200.0]);
        assert!(
            clipped && (-40.0..-35.0).contains(&lo) && (25.0..30.0).contains(&hi),
            "{lo} {hi}"
        );
        // Never far below −100 %.
        let (lo, ..) = super::gain_axis_range([-95.0, 0.0], [-300.0]);
        assert!(lo > -110.0, "{lo}");
    }
}
