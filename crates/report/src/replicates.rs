//! The headline numbers of seed replicates (their training: `train::replicates`): every
//! replicate's headline rows ([`crate::headline`]) as mean and 95 % confidence interval over
//! the K seeds, the ranking's significance, and the files and figures that show them.
//!
//! Statistics (`docs/decisions.md`): per protagonist role (each method's selected protagonist,
//! P0, PyWake, the sensor-blind plan) the mean and Student-t 95 % interval over seeds, with the percentile bootstrap
//! beside it; the ranking of the methods by worst-case gain is tested pairwise by paired
//! t-tests over the seeds (a replicate's methods share its seed, its P0 and the comparison's
//! adversaries), Holm-adjusted; the statistics themselves are `eval::stats`.

use crate::headline::{Headline, HeadlineFile, METRICS};
use anyhow::Result;
use eval::csv_table::CsvTable;
use eval::stats::{
    bootstrap_interval, holm, paired_t_test, std_dev, t_interval, Interval, TTest, LEVEL,
};
use std::fmt::Write as _;
use std::path::Path;

/// Resamples of the percentile bootstrap.
pub const BOOTSTRAP_RESAMPLES: usize = 10_000;
/// Seed of the bootstrap's stream (fixed: the same data give the same interval).
pub const BOOTSTRAP_SEED: u64 = 0x5EED;

/// One metric of one role over the seeds.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Role (see [`Headline::role`]).
    pub role: String,
    /// Metric name (one of [`METRICS`]).
    pub metric: &'static str,
    /// The per-seed values, replicate 0 first.
    pub values: Vec<f64>,
    /// Student-t interval.
    pub t: Interval,
    /// Percentile bootstrap interval.
    pub bootstrap: Interval,
}

/// A pairwise comparison of two roles on one metric.
#[derive(Debug, Clone)]
pub struct Pair {
    /// First role (the higher mean).
    pub a: String,
    /// Second role.
    pub b: String,
    /// The paired t-test of a − b.
    pub test: TTest,
    /// Holm-adjusted p over the pairs of the same metric.
    pub p_holm: f64,
}

/// Every replicate's headline rows, and what follows from them.
pub struct Replicates {
    /// Training seed per replicate.
    pub seeds: Vec<u64>,
    /// Per replicate, its headline rows (the same roles in the same order in each).
    pub rows: Vec<Vec<Headline>>,
    /// The clean gain of the DWM's plan per inflow (`eval::gauntlet::InflowPlans`), the
    /// ceiling's reference beside the roles' clean gains (the same farm in every replicate).
    pub inflow_plan: Option<f64>,
    /// In a turning wind, the tracking oracle's clean gain, the ceiling's other reference.
    pub tracking_oracle: Option<f64>,
}

impl Replicates {
    /// The replicates of these comparisons' headline files, one per seed, in order: how
    /// `paper` and `windarena assemble` both build the table.
    pub fn from_files(files: Vec<HeadlineFile>) -> Self {
        Self {
            seeds: files.iter().map(|f| f.seed).collect(),
            inflow_plan: files.iter().find_map(|f| f.inflow_plan),
            tracking_oracle: files.iter().find_map(|f| f.tracking_oracle),
            rows: files.into_iter().map(|f| f.rows).collect(),
        }
    }

    /// The roles, in the order of the rows.
    pub fn roles(&self) -> Vec<String> {
        self.rows[0].iter().map(|h| h.role.clone()).collect()
    }

    /// Values of `metric` (index into [`METRICS`]) of role `i` over the seeds.
    pub fn values(&self, i: usize, metric: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[i].metrics()[metric]).collect()
    }

    /// Mean and intervals of every role × metric (NaN values, e.g. PyWake's best response, are
    /// left out).
    pub fn summaries(&self) -> Vec<Summary> {
        let mut out = vec![];
        for (i, role) in self.roles().into_iter().enumerate() {
            for (m, &metric) in METRICS.iter().enumerate() {
                let values = self.values(i, m);
                let x: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
                out.push(Summary {
                    role: role.clone(),
                    metric,
                    t: t_interval(&x, LEVEL),
                    bootstrap: bootstrap_interval(&x, LEVEL, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED),
                    values,
                });
            }
        }
        out
    }

    /// The trained roles (methods and P0; neither PyWake nor the sensor-blind plan learns)
    /// ranked by the mean of `metric`, best first, and the paired t-test of every pair,
    /// Holm-adjusted.
    pub fn ranking(&self, metric: usize) -> (Vec<(String, f64)>, Vec<Pair>) {
        let roles = self.roles();
        let mut ranked: Vec<(usize, f64)> = (0..roles.len())
            .filter(|&i| roles[i] != "PyWake" && roles[i] != eval::gauntlet::BLIND)
            .map(|i| (i, eval::stats::mean(&self.values(i, metric))))
            .filter(|(_, m)| !m.is_nan())
            .collect();
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut pairs = vec![];
        for x in 0..ranked.len() {
            for y in x + 1..ranked.len() {
                let (i, j) = (ranked[x].0, ranked[y].0);
                pairs.push(Pair {
                    a: roles[i].clone(),
                    b: roles[j].clone(),
                    test: paired_t_test(&self.values(i, metric), &self.values(j, metric)),
                    p_holm: f64::NAN,
                });
            }
        }
        let adj = holm(&pairs.iter().map(|p| p.test.p).collect::<Vec<_>>());
        for (p, h) in pairs.iter_mut().zip(adj) {
            p.p_holm = h;
        }
        (
            ranked
                .into_iter()
                .map(|(i, m)| (roles[i].clone(), m))
                .collect(),
            pairs,
        )
    }

    /// `replicates.csv`: one row per replicate and role with every metric.
    pub fn per_seed_csv(&self) -> String {
        let mut t = CsvTable::new();
        t.fields(["replicate", "seed", "protagonist", "model"])
            .fields(METRICS)
            .end_row();
        for (k, rows) in self.rows.iter().enumerate() {
            for h in rows {
                t.field(k)
                    .field(self.seeds[k])
                    .field(&h.role)
                    .field(&h.model);
                for v in h.metrics() {
                    t.number(v);
                }
                t.end_row();
            }
        }
        t.into_string()
    }

    /// `replicates_summary.csv`: per role and metric the number of seeds, mean, standard
    /// deviation, t interval and bootstrap interval.
    pub fn summary_csv(&self) -> String {
        let mut t = CsvTable::new();
        t.fields([
            "protagonist",
            "metric",
            "seeds",
            "mean",
            "sd",
            "t_ci_lo",
            "t_ci_hi",
            "bootstrap_ci_lo",
            "bootstrap_ci_hi",
        ])
        .end_row();
        for m in self.summaries() {
            let x: Vec<f64> = m.values.iter().copied().filter(|v| !v.is_nan()).collect();
            t.field(&m.role).field(m.metric).field(x.len());
            for v in [
                m.t.mean,
                std_dev(&x),
                m.t.lo,
                m.t.hi,
                m.bootstrap.lo,
                m.bootstrap.hi,
            ] {
                t.number(v);
            }
            t.end_row();
        }
        t.into_string()
    }

    /// `significance.csv`: the pairwise paired t-tests on the zoo worst case and on the worst
    /// case with the best response.
    pub fn significance_csv(&self) -> String {
        let mut t = CsvTable::new();
        t.fields([
            "metric",
            "a",
            "b",
            "mean_diff",
            "t",
            "df",
            "p",
            "p_holm",
            "significant",
        ])
        .end_row();
        for m in [2, 5] {
            for p in self.ranking(m).1 {
                t.field(METRICS[m]).field(&p.a).field(&p.b);
                for v in [p.test.mean_diff, p.test.t, p.test.df, p.test.p, p.p_holm] {
                    t.number(v);
                }
                t.field(p.p_holm < 1.0 - LEVEL).end_row();
            }
        }
        t.into_string()
    }

    /// The headline section of `summary.md`: the table with intervals and the significance.
    pub fn markdown(&self) -> String {
        let k = self.rows.len();
        let pct = |v: f64| format!("{:+.1} %", 100.0 * v);
        let cell = |s: &Summary| -> String {
            if s.t.mean.is_nan() {
                "–".into()
            } else if s.t.lo.is_nan() {
                pct(s.t.mean)
            } else {
                format!(
                    "{} [{:+.1}, {:+.1}]",
                    pct(s.t.mean),
                    100.0 * s.t.lo,
                    100.0 * s.t.hi
                )
            }
        };
        let mut md = String::new();
        let _ = writeln!(
            md,
            "## Headline over {k} seed{}\n",
            if k == 1 { "" } else { "s" }
        );
        let seeds: Vec<String> = self.seeds.iter().map(|s| s.to_string()).collect();
        if k == 1 {
            let _ = writeln!(md, "One training seed ({}): no confidence interval and no test; `--seeds K` runs K replicates.\n", seeds[0]);
        } else {
            let _ = writeln!(md, "{k} independent replicates (training seeds {}; the same five evaluation inflows). Each cell: mean over the seeds [Student-t 95 % confidence interval, t quantile with K − 1 = {} degree{} of freedom]. Per-seed values: `replicates.csv`; means, standard deviations, t and bootstrap intervals: `replicates_summary.csv`; figure: `headline.png`.\n", seeds.join(", "), k - 1, if k == 2 { "" } else { "s" });
        }
        let _ = writeln!(md, "| protagonist | models per seed | clean | procedural (mean of {} draws) | worst case in the zoo | worst scripted attack | worst white-box attack | best response | worst case found without white-box | worst case found |\n|---|---|---|---|---|---|---|---|---|---|", eval::compare::PROCEDURAL_DRAWS);
        let sums = self.summaries();
        for (i, role) in self.roles().iter().enumerate() {
            let models: Vec<String> = self.rows.iter().map(|r| r[i].model.clone()).collect();
            let _ = write!(md, "| {role} | {} |", models.join(", "));
            for m in 0..METRICS.len() {
                let _ = write!(md, " {} |", cell(&sums[i * METRICS.len() + m]));
            }
            md.push('\n');
        }
        md.push('\n');
        let (floor, (ceiling, whose)) = self.bounds();
        if floor.is_finite() {
            let _ = writeln!(
                md,
                "The game's bounds: the **floor** is the sensor-blind plan's {} (a fixed yaw plan chosen on training inflows; it reads no sensor, so no adversary changes it), the **clean ceiling** {} ({whose}). A protagonist that reads its sensors is safe only if its worst case found stays above the floor (`pareto.png`).\n",
                pct(floor),
                pct(ceiling)
            );
        }
        for (m, what) in [
            (2, "worst case in the zoo"),
            (
                5,
                "worst case found (zoo, scripted attacks and best response)",
            ),
        ] {
            let (ranked, pairs) = self.ranking(m);
            let order: Vec<String> = ranked
                .iter()
                .map(|(r, v)| format!("{r} ({})", pct(*v)))
                .collect();
            let _ = writeln!(md, "Ranking by {what}: {}.", order.join(" > "));
            if k < 2 {
                md.push('\n');
                continue;
            }
            let sig = |a: &str, b: &str| {
                pairs
                    .iter()
                    .find(|p| (p.a == a && p.b == b) || (p.a == b && p.b == a))
                    .map(|p| (p.p_holm < 1.0 - LEVEL, p.p_holm))
            };
            let adjacent: Vec<(String, bool, f64)> = ranked
                .windows(2)
                .map(|w| {
                    let (s, p) = sig(&w[0].0, &w[1].0).unwrap_or((false, f64::NAN));
                    (format!("{} > {}", w[0].0, w[1].0), s, p)
                })
                .collect();
            let all = adjacent.iter().all(|a| a.1);
            let _ = writeln!(
                md,
                "{} at {k} seeds (paired t-tests over the seeds, two-sided, Holm-adjusted over the {} pairs, 5 % level): {}.\n",
                if all { "The ranking is significant" } else { "The ranking is not significant" },
                pairs.len(),
                adjacent
                    .iter()
                    .map(|(s, sig, p)| format!("{s} {} (p = {p:.3})", if *sig { "significant" } else { "not significant" }))
                    .collect::<Vec<_>>()
                    .join("; ")
            );
        }
        md.push_str(&crate::br_convergence::markdown(&self.rows));
        md
    }

    /// The game's bounds over the seeds: the floor (the sensor-blind plan's mean gain, which
    /// no sensor error changes; NaN without that role) and the clean ceiling (the best mean
    /// clean gain of any role or of the DWM's plan per inflow, and whose).
    pub fn bounds(&self) -> (f64, (f64, String)) {
        let sums = self.summaries();
        let m = METRICS.len();
        let roles = self.roles();
        let floor = roles
            .iter()
            .position(|r| r == eval::gauntlet::BLIND)
            .map_or(f64::NAN, |i| sums[i * m].t.mean);
        let ceiling = (0..roles.len())
            .map(|i| (sums[i * m].t.mean, roles[i].clone()))
            .chain(
                self.inflow_plan
                    .map(|g| (g, eval::gauntlet::INFLOW_PLAN.to_string())),
            )
            .chain(
                self.tracking_oracle
                    .map(|g| (g, eval::gauntlet::TRACKING_ORACLE.to_string())),
            )
            .fold((f64::NEG_INFINITY, String::new()), |a, b| {
                if b.0 > a.0 {
                    b
                } else {
                    a
                }
            });
        (floor, ceiling)
    }

    /// Write the CSVs, `headline.png` and `pareto.png` (clean gain against worst case found,
    /// with the floor and the ceiling) into `out`.
    pub fn write(&self, out: &Path) -> Result<()> {
        std::fs::write(out.join("replicates.csv"), self.per_seed_csv())?;
        std::fs::write(out.join("replicates_summary.csv"), self.summary_csv())?;
        std::fs::write(out.join("significance.csv"), self.significance_csv())?;
        std::fs::write(
            out.join("exploit_convergence.csv"),
            crate::br_convergence::csv(&self.seeds, &self.rows),
        )?;
        let sums = self.summaries();
        let m = METRICS.len();
        // headline.png: the zoo, scripted and best-response metrics of every role.
        let shown = ["zoo_worst_case", "scripted_worst_case", "best_response"]
            .map(|name| METRICS.iter().position(|&m| m == name).expect("a metric"));
        let cells: Vec<[figures::headline::Cell; 3]> = (0..sums.len() / m)
            .map(|i| {
                std::array::from_fn(|j| {
                    let s = &sums[i * m + shown[j]];
                    figures::headline::Cell {
                        values: s.values.clone(),
                        bar: s.t.into(),
                    }
                })
            })
            .collect();
        figures::headline::draw_headline(
            &self.roles(),
            self.rows.len(),
            &cells,
            &out.join("headline.png"),
        )?;
        let worst = METRICS.len() - 1;
        let points: Vec<figures::pareto::ParetoPoint> = self
            .roles()
            .iter()
            .enumerate()
            .map(|(i, role)| {
                let (c, w) = (&sums[i * m].t, &sums[i * m + worst].t);
                figures::pareto::ParetoPoint {
                    label: role.clone(),
                    clean: [c.mean, c.lo, c.hi],
                    worst: [w.mean, w.lo, w.hi],
                }
            })
            .collect();
        let (floor, (ceiling, _)) = self.bounds();
        let k = self.rows.len();
        figures::pareto::draw_pareto(
            &points,
            floor,
            ceiling,
            &format!(
                "Clean gain and worst case found, {}",
                if k == 1 {
                    "one seed".to_string()
                } else {
                    format!("mean and 95 % t-interval over {k} seeds")
                }
            ),
            &out.join("pareto.png"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reps(worst: &[[f64; 3]]) -> Replicates {
        let row = |role: &str, w: f64| Headline {
            role: role.into(),
            model: "P1".into(),
            clean: 0.3,
            procedural: 0.1,
            zoo_worst: w,
            scripted_worst: w,
            white_box_worst: w,
            best_response: w - 0.1,
            worst_without_white_box: w - 0.1,
            worst: w - 0.1,
            best_response_curve: None,
        };
        Replicates {
            seeds: (0..worst.len() as u64).collect(),
            rows: worst
                .iter()
                .map(|w| {
                    vec![
                        row("arms-race", w[0]),
                        row("ssp", w[1]),
                        row("procedural P0", w[2]),
                        Headline {
                            white_box_worst: f64::NAN,
                            best_response: f64::NAN,
                            worst_without_white_box: 0.0,
                            worst: 0.0,
                            ..row("PyWake", 0.0)
                        },
                    ]
                })
                .collect(),
            inflow_plan: None,
            tracking_oracle: None,
        }
    }

    #[test]
    fn the_ceiling_is_the_best_clean_gain_of_a_role_or_the_inflow_plan() {
        let mut r = reps(&[[-0.3, -0.1, -0.5], [-0.2, -0.1, -0.4]]);
        r.rows[1][1].clean = 0.5; // ssp: mean clean 0.4, above every other role's 0.3
        let (_, (ceiling, whose)) = r.bounds();
        assert!(
            (ceiling - 0.4).abs() < 1e-12 && whose == "ssp",
            "{ceiling} {whose}"
        );
        r.inflow_plan = Some(0.45);
        let (_, (ceiling, whose)) = r.bounds();
        assert_eq!(
            (ceiling, whose.as_str()),
            (0.45, eval::gauntlet::INFLOW_PLAN)
        );
        r.inflow_plan = Some(0.35);
        assert_eq!(r.bounds().1 .1, "ssp");
        r.tracking_oracle = Some(0.47);
        assert_eq!(
            r.bounds().1,
            (0.47, eval::gauntlet::TRACKING_ORACLE.to_string())
        );
    }

    #[test]
    fn ranking_and_intervals_over_seeds() {
        // ssp always ~0.2 above arms-race, which is ~0.2 above P0: consistent across 4 seeds.
        let r = reps(&[
            [-0.30, -0.10, -0.50],
            [-0.28, -0.07, -0.52],
            [-0.33, -0.12, -0.49],
            [-0.29, -0.09, -0.51],
        ]);
        let (ranked, pairs) = r.ranking(2);
        let names: Vec<&str> = ranked.iter().map(|x| x.0.as_str()).collect();
        assert_eq!(
            names,
            ["ssp", "arms-race", "procedural P0"],
            "PyWake not ranked"
        );
        assert_eq!(pairs.len(), 3);
        assert!(pairs.iter().all(|p| p.p_holm < 0.05), "{pairs:?}");
        let md = r.markdown();
        assert!(md.contains("The ranking is significant at 4 seeds"), "{md}");
        let s = r.summaries();
        let ar = s
            .iter()
            .find(|s| s.role == "arms-race" && s.metric == "zoo_worst_case")
            .unwrap();
        assert_eq!(ar.t, t_interval(&[-0.30, -0.28, -0.33, -0.29], LEVEL));
        // PyWake's missing best response: no values, no interval.
        let pw = s
            .iter()
            .find(|s| s.role == "PyWake" && s.metric == "best_response")
            .unwrap();
        assert!(pw.t.mean.is_nan());
        // Reversals between seeds: not significant.
        let r = reps(&[[-0.30, -0.10, -0.5], [-0.10, -0.30, -0.5]]);
        assert!(r
            .markdown()
            .contains("The ranking is not significant at 2 seeds"));
        // CSV: one row per seed and role, the white-box attack (no network) and the missing
        // best response empty.
        let csv = r.per_seed_csv();
        assert_eq!(csv.lines().count(), 1 + 2 * 4);
        assert!(
            csv.lines().any(|l| l == "1,1,PyWake,P1,0.3,0.1,0,0,,,0,0"),
            "{csv}"
        );
    }
}
