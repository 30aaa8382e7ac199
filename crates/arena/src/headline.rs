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
    /// Gain against its own best response (NaN without one).
    #[serde(with = "nan_as_null")]
    pub best_response: f64,
    /// Worst case found: the lowest of the three, the best estimate of the true worst case.
    #[serde(with = "nan_as_null")]
    pub worst: f64,
    /// The lowest gain over its best responses at each checkpoint of their training, the end
    /// last, as (steps, gain) (`eval::exploit::BestResponses::minimum_curve`; `None` without).
    pub best_response_curve: Option<Vec<(u64, f64)>>,
}

/// Metric names in the CSVs, in the order of [`Headline::metrics`].
pub const METRICS: [&str; 6] = [
    "clean",
    "procedural",
    "zoo_worst_case",
    "scripted_worst_case",
    "best_response",
    "worst_case",
];

impl Headline {
    /// The metrics in the order of [`METRICS`].
    pub fn metrics(&self) -> [f64; 6] {
        [
            self.clean,
            self.procedural,
            self.zoo_worst,
            self.scripted_worst,
            self.best_response,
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
            } else if r == k {
                (g.rows[r].clone(), "P0".into()) // `procedural P0` unless Self-Play only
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
                best_response: c.best_response_gain(r),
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
}

impl HeadlineFile {
    /// The rows of `c`, whose first run was trained with `seed`.
    pub fn of(c: &Comparison, seed: u64) -> Self {
        Self {
            seed,
            rows: headline(c),
            inflow_plan: c.inflow_plans.as_ref().map(|p| p.mean_gain),
        }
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
