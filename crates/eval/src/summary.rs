//! The series of the paper's Figure 4 (six panels against the generation n, one line per
//! method), from gauntlets; drawn by [`figures::summary`].

use crate::gauntlet::Gauntlet;

/// The CSV column of each of [`series`]' six panels (`summary.csv`).
pub const PANEL_COLUMNS: [&str; 6] = [
    "p_vs_a",
    "p_clean",
    "p_procedural",
    "pywake_vs_a",
    "p_mean_over_adversaries",
    "all_p_vs_a",
];
use crate::run_dir::Method;
use crate::stats::{t_interval, Interval, LEVEL};
use anyhow::Result;
use figures::Bar;
use std::path::Path;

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
    let (clean, proc_, pywake) = (
        col(crate::gauntlet::CLEAN),
        col(crate::gauntlet::PROCEDURAL),
        row("PyWake"),
    );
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
                t_interval(&x, LEVEL)
            })
            .collect()
    })
}

/// Draw Figure 4 for `runs` (name, gauntlet) to `path`.
pub fn draw_summary(runs: &[(String, &Gauntlet)], path: &Path) -> Result<()> {
    let data: Vec<figures::summary::SummaryLine> = runs
        .iter()
        .map(|(n, g)| {
            let s = series(g).map(|v| {
                v.into_iter()
                    .map(|mean| Bar {
                        mean,
                        lo: f64::NAN,
                        hi: f64::NAN,
                    })
                    .collect()
            });
            (n.clone(), style(n), s)
        })
        .collect();
    figures::summary::draw_summary_intervals(
        &data,
        "Power gain G by generation (mean over five inflows)",
        path,
    )
}

/// The figure style of a line named after a method (its index in [`Method::ALL`]), so that a
/// method keeps its colour and marker in every figure; a method's run with SA-PPO
/// (`arms-race+sa-ppo`, [`crate::RunConfig::run_name`]) takes the index after all of them, and
/// its recurrent run (`arms-race+gru`) the index after those (a run with both, after that).
pub fn style(name: &str) -> Option<usize> {
    let n = Method::ALL.len();
    let (name, gru) = match name.strip_suffix(crate::run_dir::GRU_SUFFIX) {
        Some(m) => (m, 2 * n),
        None => (name, 0),
    };
    let (method, sa_ppo) = match name.strip_suffix(crate::run_dir::SA_PPO_SUFFIX) {
        Some(m) => (m, n),
        None => (name, 0),
    };
    Method::ALL
        .iter()
        .position(|k| k.name() == method)
        .map(|i| i + sa_ppo + gru)
}

impl From<Interval> for Bar {
    fn from(i: Interval) -> Self {
        Bar {
            mean: i.mean,
            lo: i.lo,
            hi: i.hi,
        }
    }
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
                        vec![v - 0.01, v, v + 0.01, v - 0.02, v + 0.02]
                    })
                    .collect()
            })
            .collect();
        Gauntlet {
            rows,
            cols,
            gains,
            case_columns: crate::gauntlet::case_columns(&crate::RunFarm::default()),
        }
    }

    #[test]
    fn a_method_keeps_its_marker_with_sa_ppo_and_memory() {
        let n = Method::ALL.len();
        assert_eq!(style("arms-race"), Some(0));
        assert_eq!(style("ssp+sa-ppo"), Some(1 + n));
        assert_eq!(style("ssp+gru"), Some(1 + 2 * n));
        assert_eq!(style("ssp+sa-ppo+gru"), Some(1 + 3 * n));
        assert_eq!(style("nobody+gru"), None);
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
