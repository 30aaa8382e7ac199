//! Clean gain against worst case found, one point per controller (`pareto.png`): where each
//! controller sits between the game's floor (the sensor-blind plan, which no sensor error moves)
//! and its clean ceiling. Up and to the right is better; below the floor line is unsafe.
//! Where several controllers crowd into a small part of the frame (the robust methods and
//! their guarded rows within two points of each other), a framed inset magnifies that part, so
//! their order and intervals can be read; the main frame marks the part with a rectangle.

use super::{init_fonts, tick_label, FONT};
use anyhow::{Context, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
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

/// A chart of gains in %, on the figure's bitmap.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// The figure's bitmap.
type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// A crowd worth an inset: at least this many points...
const CROWD_MIN: usize = 4;
/// ... within this fraction of each axis's span of one of them.
const CROWD_SPAN: f64 = 0.06;
/// The inset's size as a fraction of the plot's width and height.
const INSET_SIZE: (f64, f64) = (0.46, 0.46);

const GREEN: RGBColor = RGBColor(0, 130, 60);
const RED: RGBColor = RGBColor(200, 30, 30);
const BLUE: RGBColor = RGBColor(30, 90, 200);
const GREY: RGBColor = RGBColor(90, 90, 90);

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
    // The bounds as dashed lines across the frame, each with its legend entry.
    let legend = legend_texts(floor, ceiling);
    draw_bounds(&mut chart, floor, ceiling, Some(&legend))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x0, 0.0), (x1, 0.0)],
        BLACK.mix(0.4),
    )))?;
    draw_marks(&mut chart, points, floor, 6)?;

    let labels = coinciding(points);
    let means: Vec<(f64, f64)> = labels.iter().map(|(q, _)| *q).collect();
    let crowd = crowd(&means, (x1 - x0, y1 - y0));
    let area = pixel_area(&chart);
    let style = (FONT, 15).into_font().into_text_style(&root);
    let legend_w = legend
        .iter()
        .map(|t| text_size(&root, t, &style).map(|s| s.0))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .fold(0.0, f64::max);
    let legend_box = (area.0, area.1, area.0 + legend_w + 60.0, area.1 + 60.0);
    let mut obstacles = vec![legend_box];
    // The inset, if there is a crowd and a corner free of every point for it.
    let inset = if crowd.len() >= CROWD_MIN {
        let marks: Vec<(f64, f64)> = means.iter().map(|q| px(&chart, *q)).collect();
        inset_rect(area, &marks, legend_box).map(|r| (r, zoom_range(&crowd, &means)))
    } else {
        None
    };
    let outside: Vec<usize> = match &inset {
        Some((r, _)) => {
            obstacles.push(*r);
            (0..labels.len()).filter(|i| !crowd.contains(i)).collect()
        }
        None => (0..labels.len()).collect(),
    };
    draw_labels(&root, &chart, &labels, &outside, area, &obstacles, &style)?;
    if let Some((r, (zx, zy))) = inset {
        // The magnified part framed in the main chart, joined to the inset.
        let frame = [
            (zx.0, zy.0),
            (zx.1, zy.0),
            (zx.1, zy.1),
            (zx.0, zy.1),
            (zx.0, zy.0),
        ];
        chart.draw_series(std::iter::once(PathElement::new(frame.to_vec(), GREY)))?;
        let (a, b) = (px(&chart, (zx.0, zy.0)), px(&chart, (zx.0, zy.1)));
        // Each of the frame's left corners to the inset's right corner at its height, to the
        // top corner where the frame lies above the inset.
        for (from, to) in [(a, (r.2, r.1)), (b, (r.2, r.3))] {
            let to = if from.1 < r.1 { (r.2, r.1) } else { to };
            root.draw(&PathElement::new(vec![ipx(from), ipx(to)], GREY.mix(0.5)))?;
        }
        draw_inset(&root, r, (zx, zy), points, floor, ceiling, &labels, &crowd)?;
    }
    // The upper left stays empty (a worst case is never above the clean gain): the legend.
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 15)?;
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

fn pct(v: f64) -> f64 {
    100.0 * v
}

/// A point of the chart in the bitmap's pixels.
fn px(chart: &Chart, q: (f64, f64)) -> (f64, f64) {
    let (x, y) = chart.backend_coord(&q);
    (x as f64, y as f64)
}

fn ipx(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// The chart's plotting area in pixels.
fn pixel_area(chart: &Chart) -> crate::labels::Rect {
    let (x, y) = chart.plotting_area().get_pixel_range();
    (x.start as f64, y.start as f64, x.end as f64, y.end as f64)
}

/// A text's box in pixels, with a little room around it.
fn text_size(root: &Area, text: &str, style: &TextStyle) -> Result<(f64, f64)> {
    let (w, h) = root.estimate_text_size(text, style)?;
    Ok((w as f64 + 4.0, h as f64 + 2.0))
}

/// The floor and the ceiling as dashed lines across the chart, with their legend entries when
/// `legend` holds their texts.
fn draw_bounds(
    chart: &mut Chart,
    floor: f64,
    ceiling: f64,
    legend: Option<&[String; 2]>,
) -> Result<()> {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let bounds = [
        (floor, [(xr.start, pct(floor)), (xr.end, pct(floor))], GREEN),
        (
            ceiling,
            [(pct(ceiling), yr.start), (pct(ceiling), yr.end)],
            BLUE,
        ),
    ];
    for (i, (value, line, color)) in bounds.into_iter().enumerate() {
        let inside = if i == 0 { &yr } else { &xr };
        if !inside.contains(&pct(value)) {
            continue;
        }
        let series =
            chart.draw_series(DashedLineSeries::new(line, 10, 6, color.stroke_width(2)))?;
        if let Some(texts) = legend {
            series.label(texts[i].clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
            });
        }
    }
    Ok(())
}

/// Every point's interval bars and its marker: green on or above the floor, red below. Only
/// points inside the chart's ranges are drawn, their bars cut at the frame.
fn draw_marks(chart: &mut Chart, points: &[ParetoPoint], floor: f64, radius: i32) -> Result<()> {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let cut = |(x, y): (f64, f64)| (x.clamp(xr.start, xr.end), y.clamp(yr.start, yr.end));
    for p in points {
        let (x, y) = (pct(p.clean[0]), pct(p.worst[0]));
        if !(xr.contains(&x) && yr.contains(&y)) {
            continue;
        }
        let bars = [
            ((pct(p.clean[1]), y), (pct(p.clean[2]), y)),
            ((x, pct(p.worst[1])), (x, pct(p.worst[2]))),
        ];
        for (a, b) in bars {
            if a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite() {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![cut(a), cut(b)],
                    GREY.stroke_width(2),
                )))?;
            }
        }
        let color = if y >= pct(floor) { GREEN } else { RED };
        chart.draw_series(std::iter::once(Circle::new((x, y), radius, color.filled())))?;
    }
    Ok(())
}

/// One label per position (in %): controllers that coincide (the same model selected by two
/// methods) share it.
fn coinciding(points: &[ParetoPoint]) -> Vec<((f64, f64), Vec<&str>)> {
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
    labels
}

/// The largest set of positions within [`CROWD_SPAN`] of the axes' `spans` of one of them
/// (indices into `at`); empty when no position has [`CROWD_MIN`] − 1 such neighbours.
pub fn crowd(at: &[(f64, f64)], spans: (f64, f64)) -> Vec<usize> {
    let near = |a: (f64, f64), b: (f64, f64)| {
        (a.0 - b.0).abs() <= CROWD_SPAN * spans.0 && (a.1 - b.1).abs() <= CROWD_SPAN * spans.1
    };
    let best = (0..at.len())
        .map(|i| {
            (0..at.len())
                .filter(|&j| near(at[i], at[j]))
                .collect::<Vec<_>>()
        })
        .fold(
            vec![],
            |a: Vec<usize>, b| if b.len() > a.len() { b } else { a },
        );
    if best.len() >= CROWD_MIN {
        best
    } else {
        vec![]
    }
}

/// The part of the chart (x range, y range in %) the inset shows: the crowd's positions,
/// padded by a quarter of their extent and at least half a point.
fn zoom_range(crowd: &[usize], at: &[(f64, f64)]) -> ((f64, f64), (f64, f64)) {
    let span = |f: fn(&(f64, f64)) -> f64| {
        let v: Vec<f64> = crowd.iter().map(|&i| f(&at[i])).collect();
        let (lo, hi) = v
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let pad = (0.25 * (hi - lo)).max(0.5);
        (lo - pad, hi + pad)
    };
    (span(|q| q.0), span(|q| q.1))
}

/// Where the inset goes: the first of the plot's lower left, lower right and middle left
/// corners (a margin in from the frame) that holds no point's marker and misses the legend.
fn inset_rect(
    area: crate::labels::Rect,
    marks: &[(f64, f64)],
    legend: crate::labels::Rect,
) -> Option<crate::labels::Rect> {
    let (w, h) = (
        INSET_SIZE.0 * (area.2 - area.0),
        INSET_SIZE.1 * (area.3 - area.1),
    );
    let m = 14.0;
    let mid = 0.5 * (area.1 + area.3) - 0.5 * h;
    [
        (area.0 + m, area.3 - m - h),
        (area.2 - m - w, area.3 - m - h),
        (area.0 + m, mid),
    ]
    .into_iter()
    .map(|(l, t)| (l, t, l + w, t + h))
    .find(|r| {
        let clear = |&(x, y): &(f64, f64)| {
            x < r.0 - 10.0 || x > r.2 + 10.0 || y < r.1 - 10.0 || y > r.3 + 10.0
        };
        marks.iter().all(clear) && (legend.3 < r.1 || legend.1 > r.3 || legend.2 < r.0)
    })
}

/// The inset in `r`: the crowd's part of the chart magnified, with the bounds where they cross
/// it, every point's marks (clipped) and the crowd's labels.
#[allow(clippy::too_many_arguments)]
fn draw_inset(
    root: &Area,
    r: crate::labels::Rect,
    (zx, zy): ((f64, f64), (f64, f64)),
    points: &[ParetoPoint],
    floor: f64,
    ceiling: f64,
    labels: &[((f64, f64), Vec<&str>)],
    crowd: &[usize],
) -> Result<()> {
    let (l, t) = (r.0 as i32, r.1 as i32);
    let (w, h) = ((r.2 - r.0) as u32, (r.3 - r.1) as u32);
    let area = root.clone().shrink((l, t), (w, h));
    area.fill(&WHITE)?;
    area.draw(&Rectangle::new(
        [(0, 0), (w as i32 - 1, h as i32 - 1)],
        GREY,
    ))?;
    let mut chart = ChartBuilder::on(&area)
        .margin(8)
        .x_label_area_size(26)
        .y_label_area_size(40)
        .build_cartesian_2d(zx.0..zx.1, zy.0..zy.1)?;
    chart
        .configure_mesh()
        .x_label_formatter(&|v| tick_label(*v, 1))
        .y_label_formatter(&|v| tick_label(*v, 1))
        .x_labels(5)
        .y_labels(5)
        .label_style((FONT, 12))
        .light_line_style(RGBColor(245, 245, 245))
        .draw()?;
    draw_bounds(&mut chart, floor, ceiling, None)?;
    draw_marks(&mut chart, points, floor, 5)?;
    let style = (FONT, 13).into_font().into_text_style(root);
    let inner = pixel_area(&chart);
    draw_labels(root, &chart, labels, crowd, inner, &[], &style)
}

/// The labels `which` of `labels` placed clear of each other, of every marker and of
/// `obstacles` inside `area` (`crate::labels`), with leader lines where they moved away.
fn draw_labels(
    root: &Area,
    chart: &Chart,
    labels: &[((f64, f64), Vec<&str>)],
    which: &[usize],
    area: crate::labels::Rect,
    obstacles: &[crate::labels::Rect],
    style: &TextStyle,
) -> Result<()> {
    // Every marker in the area is an obstacle, labelled here or not.
    let all: Vec<(f64, f64)> = labels.iter().map(|(q, _)| px(chart, *q)).collect();
    let mut obstacles = obstacles.to_vec();
    obstacles.extend(
        all.iter()
            .enumerate()
            .filter(|(i, _)| !which.contains(i))
            .map(|(_, &(x, y))| (x - 7.0, y - 7.0, x + 7.0, y + 7.0)),
    );
    let texts: Vec<String> = which.iter().map(|&i| labels[i].1.join(" = ")).collect();
    let at: Vec<(f64, f64)> = which.iter().map(|&i| all[i]).collect();
    let sizes = texts
        .iter()
        .map(|t| text_size(root, t, style))
        .collect::<Result<Vec<_>>>()?;
    let placed = crate::labels::place_labels(&at, &sizes, area, &obstacles, 7.0);
    for (text, l) in texts.into_iter().zip(placed) {
        if let Some(from) = l.leader {
            let to = crate::labels::nearest_on(l.rect, from);
            root.draw(&PathElement::new(vec![ipx(from), ipx(to)], GREY.mix(0.7)))?;
        }
        let (a, b) = (ipx((l.rect.0, l.rect.1)), ipx((l.rect.2, l.rect.3)));
        root.draw(&Rectangle::new([a, b], WHITE.mix(0.75).filled()))?;
        root.draw(&Text::new(
            text,
            (a.0 + 2, a.1 + 1),
            style.pos(Pos::new(HPos::Left, VPos::Top)),
        ))?;
    }
    Ok(())
}

/// The legend's texts: the floor's and the ceiling's.
fn legend_texts(floor: f64, ceiling: f64) -> [String; 2] {
    [
        format!("floor: sensor-blind plan ({:+.1} %)", pct(floor)),
        format!("clean ceiling ({:+.1} %)", pct(ceiling)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crowd_is_four_or_more_positions_close_together_and_nothing_else() {
        let spans = (60.0, 50.0); // 6 % = 3.6 and 3.0 points
        let cluster = [(48.4, 35.5), (48.5, 35.7), (48.4, 36.7), (47.4, 36.8)];
        let mut at = cluster.to_vec();
        at.extend([(30.8, 30.8), (48.5, -4.7), (42.6, 34.8)]);
        let c = crowd(&at, spans);
        assert_eq!(c, vec![0, 1, 2, 3]);
        assert!(crowd(&at[3..], spans).is_empty());
    }

    #[test]
    fn the_figure_is_drawn_with_and_without_a_crowd() {
        let p = |l: &str, c: f64, w: f64| ParetoPoint {
            label: l.into(),
            clean: [c, c - 0.01, c + 0.01],
            worst: [w, w - 0.01, w + 0.01],
        };
        let dir = std::env::temp_dir().join(format!("windarena-pareto-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let spread = vec![p("a", 0.48, 0.36), p("b", 0.30, 0.30), p("c", 0.48, -0.05)];
        let mut crowded = spread.clone();
        for (i, d) in [0.001, 0.002, 0.004, -0.003].into_iter().enumerate() {
            crowded.push(p(&format!("m{i}"), 0.48 + d, 0.36 - d));
        }
        for (name, pts) in [("spread", spread), ("crowded", crowded)] {
            let path = dir.join(format!("{name}.png"));
            draw_pareto(&pts, 0.308, 0.485, name, &path).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 10_000);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
