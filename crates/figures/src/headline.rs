//! The headline figure over seed replicates: per protagonist role (each method's selected
//! protagonist, P0, PyWake, the sensor-blind plan) its worst case in the zoo, its worst scripted
//! attack and its gain against its own best response — every seed as a dot, the mean as a bar
//! end, the Student-t 95 % interval as an error bar. Under the frame, each role's three means
//! (one line per series, in its colour) and its name, broken into lines that fit the role's
//! slot, so that eleven roles (a guarded run of the four methods) stay legible.

use super::{init_fonts, Bar, FONT};
use anyhow::{Context, Result};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// The figure's size (px), its margin and the width of the y axis' labels.
const SIZE: (u32, u32) = (1200, 650);
const MARGIN: u32 = 20;
const Y_LABELS: u32 = 70;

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
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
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
    // Under the frame, per role: its three means (one line per series) and its name, broken
    // into lines that fit its slot (eleven roles leave about 100 px each).
    let slot = f64::from(SIZE.0 - 2 * MARGIN - Y_LABELS) / n.max(1) as f64;
    let values: Vec<[String; 3]> = cells[..n]
        .iter()
        .map(|c| std::array::from_fn(|m| value_label(c[m].bar.mean)))
        .collect();
    let value_size = fitting_size(&root, values.iter().flatten(), slot - 6.0, 14, 10)?;
    let (name_size, names) = name_lines(&root, roles, slot - 8.0)?;
    let most_lines = names.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let (value_h, name_h) = (value_size + 3, name_size + 3);
    let strip = 6 + 3 * value_h + 6 + most_lines * name_h + 4;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 22))
        .margin(MARGIN)
        .x_label_area_size(strip)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(0.0..n as f64, lo..hi)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * n + 1)
        .x_label_formatter(&|_| String::new())
        .y_desc("power gain G (%)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (n as f64, 0.0)],
        BLACK.mix(0.5),
    )))?;
    let centre = Pos::new(HPos::Center, VPos::Top);
    for (i, (vals, lines)) in values.iter().zip(&names).enumerate() {
        let (x, y) = chart.backend_coord(&(i as f64 + 0.5, lo));
        let mut y = y + 6;
        for (m, _, color, _) in series {
            if !cells[i][m].bar.mean.is_nan() {
                let style = (FONT, value_size).into_font().color(&color).pos(centre);
                root.draw(&Text::new(vals[m].clone(), (x, y), style))?;
            }
            y += value_h as i32;
        }
        y += 6;
        for line in lines {
            let style = (FONT, name_size).into_font().color(&BLACK).pos(centre);
            root.draw(&Text::new(line.clone(), (x, y), style))?;
            y += name_h as i32;
        }
    }
    for (m, label, color, dx) in series {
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
        }
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 15)?;
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// A mean's label under the frame ("–" for none).
fn value_label(mean: f64) -> String {
    if mean.is_nan() {
        "–".into()
    } else {
        format!("{:+.1} %", 100.0 * mean)
    }
}

/// The largest font size from `max` down to `min` px at which every one of `texts` is at
/// most `width` px wide (`min` if none is).
fn fitting_size<'a>(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    texts: impl IntoIterator<Item = &'a String> + Clone,
    width: f64,
    max: u32,
    min: u32,
) -> Result<u32> {
    for size in (min..=max).rev() {
        let font = TextStyle::from((FONT, size).into_font());
        let mut fits = true;
        for t in texts.clone() {
            fits &= root.estimate_text_size(t, &font)?.0 as f64 <= width;
        }
        if fits {
            return Ok(size);
        }
    }
    Ok(min)
}

/// The roles' names as lines of at most `width` px: each name broken at its spaces, greedily,
/// at the largest size from 16 down to 11 px at which every word fits on a line of its own.
fn name_lines(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    names: &[String],
    width: f64,
) -> Result<(u32, Vec<Vec<String>>)> {
    let words: Vec<String> = names
        .iter()
        .flat_map(|n| n.split(' ').map(str::to_string))
        .collect();
    let size = fitting_size(root, &words, width, 16, 11)?;
    let font = TextStyle::from((FONT, size).into_font());
    let mut out = vec![];
    for name in names {
        let mut lines: Vec<String> = vec![];
        for word in name.split(' ') {
            match lines.last_mut() {
                Some(line)
                    if root.estimate_text_size(&format!("{line} {word}"), &font)?.0 as f64
                        <= width =>
                {
                    line.push(' ');
                    line.push_str(word);
                }
                _ => lines.push(word.to_string()),
            }
        }
        out.push(lines);
    }
    Ok((size, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The eleven roles of a guarded run of the four methods.
    fn eleven_roles() -> Vec<String> {
        let methods = ["arms-race", "ssp", "self-play", "nash"];
        let mut roles: Vec<String> = methods.map(String::from).to_vec();
        roles.extend(["procedural P0", "PyWake", "sensor-blind"].map(String::from));
        roles.extend(methods.map(|m| format!("{m} guarded")));
        roles
    }

    /// With eleven roles every name's lines fit its slot at a legible size, so no two names
    /// run into each other, and a name that fits on one line stays whole.
    #[test]
    fn eleven_role_names_fit_their_slots() {
        init_fonts();
        let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        let width = f64::from(SIZE.0 - 2 * MARGIN - Y_LABELS) / 11.0 - 8.0;
        let (size, lines) = name_lines(&root, &eleven_roles(), width).unwrap();
        assert!(size >= 13, "{size} px");
        let font = TextStyle::from((FONT, size).into_font());
        for l in lines.iter().flatten() {
            let w = root.estimate_text_size(l, &font).unwrap().0 as f64;
            assert!(w <= width, "{l}: {w} px in {width}");
        }
        assert_eq!(lines[0], ["arms-race"]);
        assert_eq!(lines[7], ["arms-race", "guarded"]);
        assert!(lines.iter().all(|l| l.len() <= 2), "{lines:?}");
    }
}
