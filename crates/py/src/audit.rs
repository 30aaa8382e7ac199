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

/// `f` (observations `(n, d)` float32 → actions `(n, k)` float32) as a controller any thread
/// can call, for `n` observations at once: a best response's vector calls it once per step
/// with the observations of all its copies whose protagonist acts, an evaluation episode with
/// its one. Each call takes the GIL (the Rust work around it runs without); the first failure
/// (an exception, an array of another shape, a non-finite action) is kept, reported by the
/// audit, and later calls write zeros.
fn external(name: String, f: Py<PyAny>) -> External {
    let failure: Arc<Mutex<Option<String>>> = Arc::new(Mutex::new(None));
    let seen = failure.clone();
    let act = move |n: usize, obs: &[f32], actions: &mut [f32]| {
        if seen.lock().unwrap_or_else(|e| e.into_inner()).is_some() {
            actions.fill(0.0);
            return;
        }
        let (d, k) = (obs.len() / n, actions.len() / n);
        let called = Python::attach(|py| -> PyResult<(Vec<usize>, Vec<f32>)> {
            let o = PyArray1::from_slice(py, obs).reshape([n, d])?;
            let out = f.call1(py, (o,))?;
            let a: PyReadonlyArrayDyn<'_, f32> = out.bind(py).extract()?;
            let a = a.as_array();
            Ok((a.shape().to_vec(), a.iter().copied().collect()))
        });
        let checked = called.map_err(|e| e.to_string()).and_then(|(shape, a)| {
            if shape != [n, k] {
                let s = if n == 1 { "" } else { "s" };
                Err(format!(
                    "it returned an array of shape {} for {n} observation{s}, expected ({n}, {k})",
                    python_shape(&shape)
                ))
            } else if let Some(i) = a.iter().position(|v| !v.is_finite()) {
                Err(format!(
                    "it returned a non-finite action (row {}, entry {}: {})",
                    i / k,
                    i % k,
                    a[i]
                ))
            } else {
                Ok(a)
            }
        });
        match checked {
            Ok(a) => actions.copy_from_slice(&a),
            Err(e) => {
                seen.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
                actions.fill(0.0);
            }
        }
    };
    External::new(name, act, move || {
        failure.lock().unwrap_or_else(|e| e.into_inner()).clone()
    })
}

/// A shape as Python prints it: `(3,)`, `(1, 88)`.
fn python_shape(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Per threat model (`threat_models`: `zero`, `adversary`, `entrenched`; none: the game's own),
/// the card as JSON (schema `eval::audit::CARD_SCHEMA`) and the directory its files went to
/// (`audit.md`, `audit.json`, `audit.png`; none when `write` is false). Without `run` the
/// game is the paper's, recorded in `out`; `label` names the controller on the card in place
/// of `controller`; with `callable` (see [`external`]) that callable is audited, `controller`
/// naming it. The GIL is released while it runs (a callable takes it for each call: one per
/// vector step while a best response trains, one per step of an evaluation episode).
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
