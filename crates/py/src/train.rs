//! Training runs from Python (`windarena.train`): what `windarena train` does, into a run
//! directory, so that seed replicates can be spread over processes or machines
//! (`windarena.distributed.ray_train`). Every run is deterministic given its seed.

use crate::setup::value_error;
use ::train::train_run;
use eval::{FarmLayout, Method, RunConfig};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Train `method` (`arms-race`, `ssp`, `self-play`, `nash`) for `generations` × `steps`
/// environment steps per model with run seed `seed` into `out` (`out/models/{P,A}{n}`) on the
/// farm of `layout` and `turbine` (as `FarmEnv` takes them; the paper's two V80s by default),
/// with SA-PPO's regulariser of weight `sa_ppo_kappa` on every protagonist (`train
/// --sa-ppo-kappa`; 0, off, by default) or, with `recurrent`, protagonists with memory (`train
/// --recurrent`: a GRU of 64, chunks of 16); rerunning with the same settings resumes after the
/// last finished model. Returns the protagonist and adversary checkpoint stems.
#[pyfunction]
#[pyo3(signature = (out, method="arms-race", generations=10, steps=250_000, seed=0, n_envs=6, n_steps=512, layout=None, turbine=None, sa_ppo_kappa=0.0, recurrent=false))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of a Python function
pub fn train(
    py: Python<'_>,
    out: PathBuf,
    method: &str,
    generations: usize,
    steps: u64,
    seed: u64,
    n_envs: usize,
    n_steps: usize,
    layout: Option<&Bound<'_, PyAny>>,
    turbine: Option<&Bound<'_, PyAny>>,
    sa_ppo_kappa: f32,
    recurrent: bool,
) -> PyResult<(Vec<String>, Vec<String>)> {
    let method = match method {
        "arms-race" => Method::ArmsRace,
        "ssp" => Method::Ssp,
        "self-play" => Method::SelfPlay,
        "nash" => Method::Nash,
        m => {
            return Err(value_error(format!(
                "method `{m}`: use arms-race, ssp, self-play or nash"
            )))
        }
    };
    let turbine = crate::setup::turbine(turbine)?;
    let layout = crate::setup::layout(layout, turbine.diameter())?;
    if generations == 0 {
        return Err(value_error("generations must be at least 1"));
    }
    if !(sa_ppo_kappa.is_finite() && sa_ppo_kappa >= 0.0) {
        return Err(value_error(format!(
            "sa_ppo_kappa must be finite and >= 0, got {sa_ppo_kappa}"
        )));
    }
    if recurrent && sa_ppo_kappa > 0.0 {
        return Err(value_error(
            "recurrent cannot be combined with sa_ppo_kappa > 0: SA-PPO's regulariser is defined for a feed-forward actor only",
        ));
    }
    let recurrent = recurrent.then(rl::RecurrentConfig::default);
    if let Some(r) = &recurrent {
        let ppo = rl::PpoConfig {
            n_steps,
            recurrent: Some(r.clone()),
            ..rl::PpoConfig::default()
        };
        ppo.validate(n_envs)
            .map_err(|e| value_error(format!("recurrent: {e}")))?;
    }
    let cfg = RunConfig {
        method,
        generations,
        steps,
        seed,
        n_envs,
        n_steps,
        layout: FarmLayout::from_layout(&layout),
        turbine,
        sa_ppo_kappa,
        recurrent,
        ..RunConfig::default()
    };
    let s = py.detach(|| train_run(&cfg, &out)).map_err(value_error)?;
    let names = |v: Vec<PathBuf>| v.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    Ok((names(s.protagonists), names(s.adversaries)))
}
