//! The paper's Figure 4: six panels against the generation n, one line per method.

use super::{init_fonts, FONT};
use crate::stats::{t_interval, Interval};
use crate::train::gauntlet::Gauntlet;
use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// Panel titles, in the order of [`series`].
pub const PANELS: [&str; 6] = [
    "P_n vs A_n",
    "P_n, clean",
    "P_n, procedural noise",
    "PyWake expert vs A_n",
    "P_n, mean over the method's adversaries",
    "all P of the method vs A_n (mean)",
];

/// The six series of one run's gauntlet, indexed by generation (gains as fractions). Rows
/// `P<n>` and columns `A<n>`, `clean`, `procedural` are looked up by name.
pub fn series(g: &Gauntlet) -> [Vec<f64>; 6] {
    let row = |name: &str| g.rows.iter().position(|r| r == name);
    let col = |name: &str| g.cols.iter().position(|c| c == name);
    let gens = (0..)
        .take_while(|n| row(&format!("P{n}")).is_some())
        .count();
    let prot: Vec<usize> = (0..gens).filter_map(|n| row(&format!("P{n}"))).collect();
    let adv: Vec<usize> = (0..gens).filter_map(|n| col(&format!("A{n}"))).collect();
    let (clean, proc_, pywake) = (col("clean"), col("procedural"), row("PyWake"));
    let mean = |v: &mut dyn Iterator<Item = f64>| {
        let (s, k) = v.fold((0.0, 0usize), |(s, k), x| (s + x, k + 1));
        if k == 0 {
            f64::NAN
        } else {
            s / k as f64
        }
    };
    let at = |r: Option<usize>, c: Option<usize>| match (r, c) {
        (Some(r), Some(c)) => g.mean(r, c),
        _ => f64::NAN,
    };
    let mut out: [Vec<f64>; 6] = Default::default();
    for n in 0..gens {
        let (p, a) = (prot.get(n).copied(), adv.get(n).copied());
        out[0].push(at(p, a));
        out[1].push(at(p, clean));
        out[2].push(at(p, proc_));
        out[3].push(at(pywake, a));
        out[4].push(mean(&mut adv.iter().map(|&c| at(p, Some(c)))));
        out[5].push(mean(&mut prot.iter().map(|&r| at(Some(r), a))));
    }
    out
}

/// The six series of one method over its seed replicates (one gauntlet per replicate): per
/// panel and generation the mean over the seeds with its Student-t 95 % interval.
pub fn series_over_seeds(gs: &[&Gauntlet]) -> [Vec<Interval>; 6] {
    let per: Vec<[Vec<f64>; 6]> = gs.iter().map(|g| series(g)).collect();
    let gens = per.iter().map(|s| s[0].len()).min().unwrap_or(0);
    std::array::from_fn(|k| {
        (0..gens)
            .map(|n| {
                let x: Vec<f64> = per
                    .iter()
                    .map(|s| s[k][n])
                    .filter(|v| !v.is_nan())
                    .collect();
                t_interval(&x, crate::replicates::LEVEL)
            })
            .collect()
    })
}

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

/// Draw Figure 4 for `runs` (name, gauntlet) to `path`.
pub fn draw_summary(runs: &[(String, &Gauntlet)], path: &Path) -> Result<()> {
    let data: Vec<(String, [Vec<Interval>; 6])> = runs
        .iter()
        .map(|(n, g)| {
            let s = series(g).map(|v| {
                v.into_iter()
                    .map(|mean| Interval {
                        mean,
                        lo: f64::NAN,
                        hi: f64::NAN,
                    })
                    .collect()
            });
            (n.clone(), s)
        })
        .collect();
    draw_summary_intervals(
        &data,
        "Power gain G by generation (mean over five inflows)",
        path,
    )
}

/// Draw Figure 4 with error bars: per method (name) and panel one value per generation, its
/// interval drawn where it has one.
pub fn draw_summary_intervals(
    data: &[(String, [Vec<Interval>; 6])],
    title: &str,
    path: &Path,
) -> Result<()> {
    init_fonts();
    let gens = data.iter().map(|d| d.1[0].len()).max().unwrap_or(0).max(1);
    let root = BitMapBackend::new(path, (1500, 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, (FONT, 24))?;
    let colors = [
        RGBColor(200, 30, 30),
        RGBColor(30, 90, 200),
        RGBColor(40, 150, 60),
        RGBColor(150, 60, 170),
    ];
    for (k, cell) in root.split_evenly((2, 3)).iter().enumerate() {
        let vals = data
            .iter()
            .flat_map(|d| d.1[k].iter().map(|i| 100.0 * i.mean));
        let bounds = data
            .iter()
            .flat_map(|d| d.1[k].iter().flat_map(|i| [100.0 * i.lo, 100.0 * i.hi]));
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
        for (m, (name, d)) in data.iter().enumerate() {
            // A run named after a method keeps that method's colour and marker in every figure;
            // the marker shapes also keep coinciding lines apart (every P_0 is the same model,
            // and a pure Nash mixture repeats an Arms Race step).
            let style = crate::train::Method::ALL
                .iter()
                .position(|k| k.name() == name)
                .unwrap_or(m);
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
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 13))
                .draw()?;
        }
    }
    root.present()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gauntlet(gens: usize, shift: f64) -> Gauntlet {
        let mut rows: Vec<String> = (0..gens).map(|n| format!("P{n}")).collect();
        rows.extend(["PyWake".to_string(), "Greedy".to_string()]);
        let mut cols = vec!["clean".to_string(), "procedural".to_string()];
        cols.extend((0..gens).map(|n| format!("A{n}")));
        let gains = (0..rows.len())
            .map(|r| {
                (0..cols.len())
                    .map(|c| {
                        let v = shift + 0.01 * r as f64 - 0.02 * c as f64;
                        [v - 0.01, v, v + 0.01, v - 0.02, v + 0.02]
                    })
                    .collect()
            })
            .collect();
        Gauntlet { rows, cols, gains }
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // n indexes the series and the gauntlet alike
    fn series_are_the_gauntlet_cells() {
        let g = gauntlet(4, 0.1);
        let s = series(&g);
        for n in 0..4 {
            // Diagonal: row P_n, column A_n (column index n + 2).
            assert!((s[0][n] - g.mean(n, n + 2)).abs() < 1e-15);
            assert!((s[1][n] - g.mean(n, 0)).abs() < 1e-15);
            assert!((s[2][n] - g.mean(n, 1)).abs() < 1e-15);
            assert!((s[3][n] - g.mean(4, n + 2)).abs() < 1e-15);
            let over_adv = (0..4).map(|k| g.mean(n, k + 2)).sum::<f64>() / 4.0;
            assert!((s[4][n] - over_adv).abs() < 1e-15);
            let over_prot = (0..4).map(|k| g.mean(k, n + 2)).sum::<f64>() / 4.0;
            assert!((s[5][n] - over_prot).abs() < 1e-15);
        }
        // Over seeds: the mean of the two replicates' series, with a t interval.
        let h = gauntlet(4, -0.05);
        let over = series_over_seeds(&[&g, &h]);
        let (sg, sh) = (series(&g), series(&h));
        for k in 0..6 {
            for n in 0..4 {
                let i = over[k][n];
                assert!((i.mean - 0.5 * (sg[k][n] + sh[k][n])).abs() < 1e-15);
                assert_eq!(i, t_interval(&[sg[k][n], sh[k][n]], 0.95));
            }
        }
        let path = std::env::temp_dir().join(format!("summary-{}.png", std::process::id()));
        draw_summary(&[("a".into(), &g), ("b".into(), &h)], &path).unwrap();
        assert_eq!(&std::fs::read(&path).unwrap()[1..4], b"PNG");
    }
}
