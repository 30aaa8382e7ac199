//! `windarena audit` from Python: the robustness card of a controller that the Rust side can
//! play (a run's `DIR:P<n>` or `DIR:guarded`, `pywake`, `sensor-blind`, `greedy`, a windarena
//! policy file), as the command line computes it (`eval::audit::audit_request`), its files
//! written by `report::audit`.

use crate::setup::{chain_error, value_error};
use eval::audit::{audit_request, AuditRequest};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Per threat model (`threat_models`: `zero`, `adversary`, `entrenched`; none: the game's own),
/// the card as JSON (schema `eval::audit::CARD_SCHEMA`) and the directory its files went to
/// (`audit.md`, `audit.json`, `audit.png`; none when `write` is false). Without `run` the
/// game is the paper's, recorded in `out`; `label` names the controller on the card in place
/// of `controller`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (controller, run = None, out = None, exploit_steps = None, exploit_replicates = 3, seed = None, write = true, label = None, threat_models = None))]
#[allow(clippy::too_many_arguments)]
pub fn audit(
    py: Python<'_>,
    controller: String,
    run: Option<PathBuf>,
    out: Option<PathBuf>,
    exploit_steps: Option<u64>,
    exploit_replicates: usize,
    seed: Option<u64>,
    write: bool,
    label: Option<String>,
    threat_models: Option<Vec<String>>,
) -> PyResult<Vec<(String, String)>> {
    let threat_models = threat_models
        .unwrap_or_default()
        .iter()
        .map(|t| {
            serde_json::from_value::<env::ErrorStart>(serde_json::Value::String(t.clone())).map_err(
                |_| {
                    value_error(format!(
                        "threat_models: {t:?} is not zero, adversary or entrenched"
                    ))
                },
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    let req = AuditRequest {
        controller,
        label,
        run,
        game: None,
        out,
        exploit_steps,
        exploit_replicates,
        seed,
        threat_models,
    };
    py.detach(|| -> anyhow::Result<Vec<(String, String)>> {
        let mut cards = vec![];
        for (card, out) in audit_request(&req)? {
            if write {
                report::audit::write_outputs(&card, &out)?;
            }
            cards.push((
                serde_json::to_string(&card)?,
                out.to_string_lossy().into_owned(),
            ));
        }
        Ok(cards)
    })
    .map_err(chain_error)
}
