//! One replicate's headline rows: each protagonist role's clean gain, procedural expectation,
//! worst cases and worst case found, taken from its comparison ([`headline`]), and the file
//! `comparison/headline.json` that holds them ([`HeadlineFile`]), which `windarena assemble`
//! puts together over seeds wherever each seed was run.

use anyhow::{Context, Result};
use eval::compare::Comparison;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A gain that may be NaN (no best response), as JSON `null`.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_nan() {
            s.serialize_none()
        } else {
            s.serialize_f64(*v)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// The metrics of one protagonist in one replicate's comparison (gains as fractions).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Headline {
    /// Role: the method's name (its selected protagonist), `procedural P0`, `PyWake` or
    /// `sensor-blind`.
    pub role: String,
    /// The model behind the role in this replicate (e.g. `P5`).
    pub model: String,
    /// Gain in the clean environment.
    #[serde(with = "nan_as_null")]
    pub clean: f64,
    /// Expected gain under procedural noise (the mean over the comparison's
    /// `eval::compare::PROCEDURAL_DRAWS` noise draws, as the worst case found takes it).
    #[serde(with = "nan_as_null")]
    pub procedural: f64,
    /// Worst case in the zoo: row minimum of the comparison matrix.
    #[serde(with = "nan_as_null")]
    pub zoo_worst: f64,
    /// Worst case among the scripted attacks.
    #[serde(with = "nan_as_null")]
    pub scripted_worst: f64,
    /// Worst case among the white-box attacks on its network (NaN where none applies, and in
    /// files written before they existed).
    #[serde(with = "nan_as_null", default = "nan")]
    pub white_box_worst: f64,
    /// Gain against its own best response (NaN without one).
    #[serde(with = "nan_as_null")]
    pub best_response: f64,
    /// The worst case found without the white-box attacks (NaN in files written before they
    /// existed, whose `worst` is this).
    #[serde(with = "nan_as_null", default = "nan")]
    pub worst_without_white_box: f64,
    /// Worst case found: the lowest of them all, the best estimate of the true worst case.
    #[serde(with = "nan_as_null")]
    pub worst: f64,
    /// The lowest gain over its best responses at each checkpoint of their training, the end
    /// last, as (steps, gain) (`eval::exploit::BestResponses::minimum_curve`; `None` without).
    pub best_response_curve: Option<Vec<(u64, f64)>>,
}

/// Metric names in the CSVs, in the order of [`Headline::metrics`].
pub const METRICS: [&str; 8] = [
    "clean",
    "procedural",
    "zoo_worst_case",
    "scripted_worst_case",
    "white_box_worst_case",
    "best_response",
    "worst_case_without_white_box",
    "worst_case",
];

fn nan() -> f64 {
    f64::NAN
}

impl Headline {
    /// The metrics in the order of [`METRICS`].
    pub fn metrics(&self) -> [f64; 8] {
        [
            self.clean,
            self.procedural,
            self.zoo_worst,
            self.scripted_worst,
            self.white_box_worst,
            self.best_response,
            self.worst_without_white_box,
            self.worst,
        ]
    }
}

/// The headline rows of one replicate's comparison: each method's selected protagonist, then
/// P0, PyWake, the sensor-blind plan and the guarded rows (whose model is what the guard chose).
pub fn headline(c: &Comparison) -> Vec<Headline> {
    let g = &c.matrix;
    let k = c.selections.len();
    (0..g.rows.len())
        .map(|r| {
            let (role, model) = if r < k {
                let s = &c.selections[r];
                (s.run.clone(), format!("P{}", s.best_protagonist))
            } else if c.p0s.iter().any(|&(row, _)| row == r) {
                (g.rows[r].clone(), "P0".into())
            } else if let Some((_, _, choice)) = c.guards.iter().find(|(row, _, _)| *row == r) {
                (g.rows[r].clone(), choice.chosen.clone())
            } else {
                (g.rows[r].clone(), g.rows[r].clone())
            };
            Headline {
                role,
                model,
                clean: g.mean(r, 0),
                procedural: c.procedural_expected(r),
                zoo_worst: c.worst_case(r),
                scripted_worst: c.scripted_worst_case(r),
                white_box_worst: c.white_box_worst_case(r),
                best_response: c.best_response_gain(r),
                worst_without_white_box: c.worst_case_found_without_white_box(r),
                worst: c.worst_case_found(r),
                best_response_curve: c.best_responses[r].minimum_curve(),
            }
        })
        .collect()
}

/// The file name of a comparison's headline rows, in its output folder (`comparison/`).
pub const HEADLINE_FILE: &str = "headline.json";

/// One comparison's headline rows, as `comparison/headline.json` holds them.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HeadlineFile {
    /// The training seed of the comparison's (first) run: the replicate's seed.
    pub seed: u64,
    /// Its headline rows ([`headline`]).
    pub rows: Vec<Headline>,
    /// The clean gain of the DWM's plan per inflow (the ceiling's reference), if computed.
    #[serde(default)]
    pub inflow_plan: Option<f64>,
    /// In a turning wind, the tracking oracle's clean gain (the ceiling's other reference).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_oracle: Option<f64>,
}

impl HeadlineFile {
    /// The rows of `c`, whose first run was trained with `seed`.
    pub fn of(c: &Comparison, seed: u64) -> Self {
        Self {
            seed,
            rows: headline(c),
            inflow_plan: c.inflow_plans.as_ref().map(|p| p.mean_gain),
            tracking_oracle: c.tracking_oracle.as_ref().map(|p| p.mean_gain),
        }
    }

    /// Add the rows of `other`, a comparison of the same seed and farm with other runs (e.g.
    /// methods trained in a separate `paper --methods` run): one table of every controller
    /// of that seed. A role in both must be the same controller measured the same way (its
    /// model, clean gain and procedural expectation equal); its worst cases are the lower of
    /// the two, as every search counts toward a worst case found. Each network row keeps its
    /// own comparison's zoo. Rows are put in [`headline`]'s order: the methods, P0, PyWake,
    /// the sensor-blind plan, the guarded rows.
    pub fn merge(&mut self, other: HeadlineFile) -> std::result::Result<(), String> {
        if other.seed != self.seed {
            return Err(format!("its seed {} is not {}", other.seed, self.seed));
        }
        match (self.inflow_plan, other.inflow_plan) {
            (Some(a), Some(b)) if !same(a, b) => {
                return Err(format!(
                    "its farm's DWM plan per inflow gains {b}, not {a}: another farm"
                ))
            }
            (None, b) => self.inflow_plan = b,
            _ => {}
        }
        if self.tracking_oracle.is_none() {
            self.tracking_oracle = other.tracking_oracle;
        }
        for row in other.rows {
            let Some(mine) = self.rows.iter_mut().find(|r| r.role == row.role) else {
                self.rows.push(row);
                continue;
            };
            if mine.model != row.model
                || !same(mine.clean, row.clean)
                || !same(mine.procedural, row.procedural)
            {
                return Err(format!(
                    "its row {} ({}: clean {}, procedural {}) is not the same controller as ({}: clean {}, procedural {})",
                    row.role, row.model, row.clean, row.procedural, mine.model, mine.clean, mine.procedural
                ));
            }
            mine.zoo_worst = lower(mine.zoo_worst, row.zoo_worst);
            mine.scripted_worst = lower(mine.scripted_worst, row.scripted_worst);
            mine.best_response = lower(mine.best_response, row.best_response);
            mine.worst = lower(mine.worst, row.worst);
            mine.best_response_curve =
                match (mine.best_response_curve.take(), row.best_response_curve) {
                    (Some(a), Some(b))
                        if a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| x.0 == y.0) =>
                    {
                        Some(
                            a.iter()
                                .zip(&b)
                                .map(|(x, y)| (x.0, lower(x.1, y.1)))
                                .collect(),
                        )
                    }
                    (a, b) => a.or(b),
                };
        }
        self.rows.sort_by_key(|r| role_rank(&r.role));
        Ok(())
    }

    /// Read `path`: a headline file, or a folder holding one (itself or its `comparison/`).
    pub fn read(path: &Path) -> Result<Self> {
        let file = if path.is_dir() {
            [path.join(HEADLINE_FILE), path.join("comparison").join(HEADLINE_FILE)]
                .into_iter()
                .find(|p| p.is_file())
                .with_context(|| {
                    format!(
                        "{} holds no {HEADLINE_FILE} (nor comparison/{HEADLINE_FILE}): run `windarena compare`, `report` or `paper` there first",
                        path.display()
                    )
                })?
        } else {
            path.to_path_buf()
        };
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("cannot read {}", file.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{} is not a headline file", file.display()))
    }
}

/// Two measurements of one gain agree (NaN, no measurement, agrees with NaN).
fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12
}

/// The lower of two worst cases, a missing one (NaN) left out.
fn lower(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else {
        a.min(b)
    }
}

/// A role's place in [`headline`]'s order: the methods' selected protagonists, P0, PyWake,
/// the sensor-blind plan, the guarded rows.
fn role_rank(role: &str) -> u8 {
    if role.ends_with(" guarded") {
        4
    } else if role == eval::gauntlet::BLIND {
        3
    } else if role == "PyWake" {
        2
    } else if role.ends_with(" P0") {
        1
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(role: &str, clean: f64, worst: f64) -> Headline {
        Headline {
            role: role.into(),
            model: "P0".into(),
            clean,
            procedural: 0.3,
            zoo_worst: worst,
            scripted_worst: 0.4,
            white_box_worst: 0.4,
            best_response: f64::NAN,
            worst_without_white_box: worst,
            worst,
            best_response_curve: Some(vec![(10, worst), (20, worst)]),
        }
    }

    fn file(rows: Vec<Headline>) -> HeadlineFile {
        HeadlineFile {
            seed: 7,
            rows,
            inflow_plan: Some(0.49),
            tracking_oracle: None,
        }
    }

    /// Two comparisons of one seed make one: new rows join in the headline's order, a shared
    /// controller keeps the lower of each worst case, and a controller measured otherwise, another
    /// seed or another farm is refused.
    #[test]
    fn merging_joins_rows_and_keeps_the_lower_worst_cases() {
        let mut a = file(vec![
            row("arms-race", 0.48, 0.25),
            row("procedural P0", 0.46, 0.35),
            row("arms-race guarded", 0.46, 0.35),
        ]);
        let mut shared = row("procedural P0", 0.46, 0.33);
        shared.best_response = 0.45;
        let b = file(vec![
            row("ssp", 0.48, 0.36),
            shared,
            row("ssp guarded", 0.46, 0.35),
        ]);
        a.merge(b).unwrap();
        let roles: Vec<&str> = a.rows.iter().map(|r| r.role.as_str()).collect();
        assert_eq!(
            roles,
            [
                "arms-race",
                "ssp",
                "procedural P0",
                "arms-race guarded",
                "ssp guarded"
            ]
        );
        let p0 = &a.rows[2];
        assert_eq!(
            (p0.zoo_worst, p0.worst, p0.best_response),
            (0.33, 0.33, 0.45)
        );
        assert_eq!(p0.best_response_curve, Some(vec![(10, 0.33), (20, 0.33)]));

        let other_clean = file(vec![row("procedural P0", 0.47, 0.3)]);
        let e = a.clone().merge(other_clean).unwrap_err();
        assert!(
            e.contains("procedural P0") && e.contains("not the same controller"),
            "{e}"
        );
        let mut other_seed = file(vec![row("nash", 0.4, 0.3)]);
        other_seed.seed = 8;
        assert!(a.clone().merge(other_seed).unwrap_err().contains("seed 8"));
        let mut other_farm = file(vec![row("nash", 0.4, 0.3)]);
        other_farm.inflow_plan = Some(0.2);
        assert!(a.merge(other_farm).unwrap_err().contains("another farm"));
    }
}
