//! `windarena audit` from Python: the robustness card of a controller that the Rust side can
//! play (a run's `DIR:P<n>` or `DIR:guarded`, `pywake`, `sensor-blind`, `greedy`, a windarena
//! policy file), as the command line computes it (`eval::audit::audit_request`), its files
//! written by `report::audit`.

use crate::setup::{chain_error, value_error};
use eval::audit::{audit_request, AuditRequest};
use eval::gauntlet::External;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// `f` (obs `(1, d)` float32 → actions, as float32 of `k` entries) as a controller any thread
/// can call: each call takes the GIL; the first failure (an exception, a wrong number of
/// actions, a non-finite one) is kept, reported by the audit, and later calls write zeros.
fn external(name: String, f: Py<PyAny>) -> External {
    let failure: Arc<Mutex<Option<String>>> = Arc::new(Mutex::new(None));
    let seen = failure.clone();
    let act = move |obs: &[f32], action: &mut [f32]| {
        if seen.lock().unwrap_or_else(|e| e.into_inner()).is_some() {
            action.fill(0.0);
            return;
        }
        let called = Python::attach(|py| -> PyResult<Vec<f32>> {
            let o = PyArray1::from_slice(py, obs).reshape([1, obs.len()])?;
            let out = f.call1(py, (o,))?;
            let a: PyReadonlyArrayDyn<'_, f32> = out.bind(py).extract()?;
            Ok(a.as_array().iter().copied().collect())
        });
        let checked = called.map_err(|e| e.to_string()).and_then(|a| {
            if a.len() != action.len() {
                Err(format!(
                    "it returned {} actions for one observation, expected {}",
                    a.len(),
                    action.len()
                ))
            } else if let Some(i) = a.iter().position(|v| !v.is_finite()) {
                Err(format!(
                    "it returned a non-finite action (entry {i}: {})",
                    a[i]
                ))
            } else {
                Ok(a)
            }
        });
        match checked {
            Ok(a) => action.copy_from_slice(&a),
            Err(e) => {
                seen.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
                action.fill(0.0);
            }
        }
    };
    External::new(name, act, move || {
        failure.lock().unwrap_or_else(|e| e.into_inner()).clone()
    })
}

/// Per threat model (`threat_models`: `zero`, `adversary`, `entrenched`; none: the game's own),
/// the card as JSON (schema `eval::audit::CARD_SCHEMA`) and the directory its files went to
/// (`audit.md`, `audit.json`, `audit.png`; none when `write` is false). Without `run` the
/// game is the paper's, recorded in `out`; `label` names the controller on the card in place
/// of `controller`; with `callable` (see [`external`]) that callable is audited, `controller`
/// naming it. The GIL is released while it runs (a callable takes it for each call).
#[pyfunction]
#[pyo3(signature = (controller, run = None, out = None, exploit_steps = None, exploit_replicates = 3, seed = None, write = true, label = None, threat_models = None, callable = None))]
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
    callable: Option<Py<PyAny>>,
) -> PyResult<Vec<(String, String)>> {
    let external = callable.map(|f| external(controller.clone(), f));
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
        external,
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
