//! Figures, drawn with plotters on a bitmap and written as PNG. Text uses the vendored DejaVu
//! Sans (`assets/fonts`), so no system font is needed.

pub mod colormap;
pub mod flow;
pub mod headline;
pub mod heatmap;
pub mod summary;
pub mod sweep;
pub mod timeseries;

use std::sync::Once;

/// The font family every figure uses.
pub const FONT: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Register the vendored font with plotters (idempotent).
pub fn init_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, plotters::style::FontStyle::Normal, FONT_BYTES)
            .unwrap_or_else(|_| panic!("vendored DejaVu Sans is a valid font"));
    });
}
