//! The native environments behind `windarena.FarmEnv`, `windarena.ArenaEnv` and
//! `windarena.VecFarmEnv`: thin holders of the Rust environments that convert arrays and
//! release the GIL while the physics runs.

use crate::info::{env_error, info_dict};
use crate::render::flow_rgb;
use crate::setup::{
    chain_error, env_config, env_config_over, error_model, layout, run_farm, turbine, value_error,
};
use env::{
    Adversarial, EnvConfig, EnvError, ErrorModel, Expert, FarmEnv, Greedy, PyWakeExpert, StepInfo,
    TwoPlayerFarmEnv,
};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use physics::{Layout, Turbine};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The farm, its configuration and turbine from the constructor arguments: `config`,
/// `overrides`, `layout` and `turbine`, or with `run` a run directory's recorded farm and
/// settings (its evaluation episode at `standard_inflow` k, when given) with `overrides` on top.
#[allow(clippy::too_many_arguments)] // the constructors' keyword arguments, passed on
fn farm_setup(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
    layout_spec: Option<&Bound<'_, PyAny>>,
    turbine_spec: Option<&Bound<'_, PyAny>>,
    run: Option<&Path>,
    standard_inflow: Option<usize>,
    flow: bool,
) -> PyResult<(Turbine, Layout, EnvConfig)> {
    let given = |a: Option<&Bound<'_, PyAny>>| a.is_some_and(|a| !a.is_none());
    let (turbine, layout, mut config) = match run {
        None => {
            if standard_inflow.is_some() {
                return Err(value_error("standard_inflow needs a run (from_run)"));
            }
            let config = env_config(py, config, overrides)?;
            let turbine = turbine(turbine_spec)?;
            let layout = layout(layout_spec, turbine.diameter())?;
            (turbine, layout, config)
        }
        Some(dir) => {
            for (name, a) in [
                ("config", config),
                ("layout", layout_spec),
                ("turbine", turbine_spec),
            ] {
                if given(a) {
                    return Err(value_error(format!(
                        "from_run takes the {name} the run {} recorded; override single keys instead",
                        dir.display()
                    )));
                }
            }
            let farm = run_farm(dir)?;
            let base = match standard_inflow {
                None => farm.env.clone(),
                Some(k) => {
                    eval::gauntlet::standard_episode_config(&farm, k, 0).map_err(chain_error)?
                }
            };
            let config = env_config_over(&base, overrides)?;
            (farm.turbine, farm.layout, config)
        }
    };
    // Keep every wake for flow-field pictures; turbine observables are bit-identical.
    config.twin.dwm.all_wakes |= flow;
    Ok((turbine, layout, config))
}

fn lock<T>(m: &Mutex<T>) -> PyResult<MutexGuard<'_, T>> {
    m.lock()
        .map_err(|_| PyRuntimeError::new_err("the environment panicked earlier; create a new one"))
}

/// One farm environment (Rust `env::FarmEnv` with a boxed error model).
#[pyclass(module = "windarena._native", name = "FarmEnv")]
pub struct NativeFarmEnv {
    env: Mutex<FarmEnv<Box<dyn ErrorModel>>>,
    /// Observation length (88 for 2 turbines).
    #[pyo3(get, name = "observation_len")]
    obs_len: usize,
    /// Action length (one per turbine).
    #[pyo3(get, name = "action_len")]
    n_turbines: usize,
    /// The yaw change of a full action a = ±1 over one agent step (deg; paper 2°).
    #[pyo3(get)]
    max_yaw_change_deg: f64,
    /// The resolved configuration as TOML (defaults filled in).
    #[pyo3(get)]
    config_toml: String,
    /// The expert of `expert_action` for the running episode (new at every reset, as the
    /// gauntlet and `simulate` start one per episode).
    expert: Mutex<Option<(String, Box<dyn Expert>)>>,
}

#[pymethods]
impl NativeFarmEnv {
    /// Build (nothing is simulated until `reset`).
    #[new]
    #[pyo3(signature = (config=None, overrides=None, noise=None, layout=None, turbine=None, flow=false, run=None, standard_inflow=None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of a Python constructor
    fn new(
        py: Python<'_>,
        config: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
        noise: Option<&Bound<'_, PyAny>>,
        layout: Option<&Bound<'_, PyAny>>,
        turbine: Option<&Bound<'_, PyAny>>,
        flow: bool,
        run: Option<PathBuf>,
        standard_inflow: Option<usize>,
    ) -> PyResult<Self> {
        let (turbine, layout, config) = farm_setup(
            py,
            config,
            overrides,
            layout,
            turbine,
            run.as_deref(),
            standard_inflow,
            flow,
        )?;
        let model = error_model(noise, &config, layout.len(), run.as_deref())?;
        let config_toml = toml::to_string(&config).map_err(value_error)?;
        let env = FarmEnv::new(turbine, layout, config, model).map_err(value_error)?;
        Ok(Self {
            obs_len: env::Environment::observation_len(&env),
            n_turbines: env.n_turbines(),
            max_yaw_change_deg: env.max_yaw_change_deg(),
            env: Mutex::new(env),
            config_toml,
            expert: Mutex::new(None),
        })
    }

    /// Start an episode: `(observation float32 array, info dict)`; a seed reseeds every stream.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let (obs, info) = py
            .detach(|| lock(&self.env).map(|mut e| e.reset(seed)))?
            .map_err(env_error)?;
        *lock(&self.expert)? = None;
        Ok((PyArray1::from_vec(py, obs), info_dict(py, &info)?))
    }

    /// The action an expert takes now from the latest step's information (it reads the
    /// *sensed* inflow and the turbines' yaw): `pywake` (the PyWake-style expert, re-optimising
    /// every step, as `simulate --agent pywake` and the gauntlet's PyWake row) or `greedy`
    /// (aligned, the baseline).
    fn expert_action<'py>(
        &self,
        py: Python<'py>,
        kind: &str,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        if !matches!(kind, "pywake" | "greedy") {
            return Err(value_error(format!(
                "expert `{kind}`: use `pywake` or `greedy`"
            )));
        }
        let a = py.detach(|| -> PyResult<Vec<f32>> {
            let env = lock(&self.env)?;
            let info = env
                .info()
                .ok_or_else(|| PyRuntimeError::new_err("expert_action called before reset"))?;
            let mut slot = lock(&self.expert)?;
            if slot.as_ref().is_none_or(|(k, _)| k != kind) {
                let max = env.max_yaw_change_deg();
                let e: Box<dyn Expert> = match kind {
                    "pywake" => Box::new(PyWakeExpert::new(
                        env.turbine().clone(),
                        env.layout().clone(),
                        max,
                    )),
                    _ => Box::new(Greedy::new(env.n_turbines(), max)),
                };
                *slot = Some((kind.to_string(), e));
            }
            let mut a = vec![0.0f32; env.n_turbines()];
            slot.as_mut().expect("set above").1.act(&info, &mut a);
            Ok(a)
        })?;
        Ok(PyArray1::from_vec(py, a))
    }

    /// One agent step: `(obs, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let a = action.as_slice()?.to_vec();
        let r = py
            .detach(|| lock(&self.env).map(|mut e| e.step(&a)))?
            .map_err(env_error)?;
        Ok((
            PyArray1::from_vec(py, r.obs),
            r.reward,
            r.terminated,
            r.truncated,
            info_dict(py, &r.info)?,
        ))
    }

    /// The hub-height flow field of the controlled farm as an RGB array (height, width, 3),
    /// about `metres_per_pixel` m per pixel; `None` before the first reset.
    #[pyo3(signature = (metres_per_pixel=4.0))]
    fn flow_rgb<'py>(
        &self,
        py: Python<'py>,
        metres_per_pixel: f64,
    ) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let img = py.detach(|| {
            lock(&self.env).map(|e| e.twin().map(|t| flow_rgb(t.agent(), metres_per_pixel)))
        })?;
        img.map(|(h, w, px)| PyArray1::from_vec(py, px).reshape([h, w, 3]))
            .transpose()
    }

    /// Ground-frame turbine positions, (n, 2) metres.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let e = lock(&self.env)?;
        let l = e.layout();
        let flat: Vec<f64> = l
            .x()
            .iter()
            .zip(l.y())
            .flat_map(|(&x, &y)| [x, y])
            .collect();
        PyArray1::from_vec(py, flat).reshape([l.len(), 2])
    }
}

/// The two-player game, simultaneous form (Rust `env::TwoPlayerFarmEnv::step`).
#[pyclass(module = "windarena._native", name = "ArenaEnv")]
pub struct NativeArenaEnv {
    game: Mutex<TwoPlayerFarmEnv>,
    /// Observation length of either player.
    #[pyo3(get, name = "observation_len")]
    obs_len: usize,
    /// Protagonist action length (one per turbine).
    #[pyo3(get, name = "protagonist_action_len")]
    n_turbines: usize,
    /// Adversary action length (one per turbine and signal).
    #[pyo3(get)]
    adversary_action_len: usize,
}

#[pymethods]
impl NativeArenaEnv {
    /// Build; the adversary's bounds are the configuration's `errors`.
    #[new]
    #[pyo3(signature = (config=None, overrides=None, layout=None, turbine=None, run=None, standard_inflow=None))]
    fn new(
        py: Python<'_>,
        config: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
        layout: Option<&Bound<'_, PyAny>>,
        turbine: Option<&Bound<'_, PyAny>>,
        run: Option<PathBuf>,
        standard_inflow: Option<usize>,
    ) -> PyResult<Self> {
        let (turbine, layout, config) = farm_setup(
            py,
            config,
            overrides,
            layout,
            turbine,
            run.as_deref(),
            standard_inflow,
            false,
        )?;
        let game = TwoPlayerFarmEnv::new(turbine, layout, config).map_err(value_error)?;
        Ok(Self {
            obs_len: game.observation_len(),
            n_turbines: game.protagonist_action_len(),
            adversary_action_len: game.adversary_action_len(),
            game: Mutex::new(game),
        })
    }

    /// Start an episode: `(protagonist obs (sensed), adversary obs (clean), info)`.
    #[pyo3(signature = (seed=None))]
    #[allow(clippy::type_complexity)]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyDict>,
    )> {
        let ([p, a], info) = py
            .detach(|| lock(&self.game).map(|mut g| g.reset(seed)))?
            .map_err(env_error)?;
        Ok((
            PyArray1::from_vec(py, p),
            PyArray1::from_vec(py, a),
            info_dict(py, &info)?,
        ))
    }

    /// Both players move: `(protagonist obs, adversary obs, r, truncated, info)`; the
    /// protagonist's reward is r, the adversary's −r.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        protagonist: PyReadonlyArray1<'py, f32>,
        adversary: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        Bound<'py, PyDict>,
    )> {
        let (p, a) = (
            protagonist.as_slice()?.to_vec(),
            adversary.as_slice()?.to_vec(),
        );
        let s = py
            .detach(|| lock(&self.game).map(|mut g| g.step(&p, &a)))?
            .map_err(env_error)?;
        Ok((
            PyArray1::from_vec(py, s.protagonist_obs),
            PyArray1::from_vec(py, s.adversary_obs),
            s.rewards[0],
            s.truncated,
            info_dict(py, &s.info)?,
        ))
    }
}

/// N farm environments stepped in parallel on Rust threads by the one vectorised runner
/// (`gym::VecEnv`, as the learners), with same-step autoreset: a copy whose episode ends is
/// reset at once and its last observation returned as the final observation.
#[pyclass(module = "windarena._native", name = "VecFarmEnv")]
pub struct NativeVecFarmEnv {
    envs: Mutex<gym::VecEnv<FarmEnv<Box<dyn ErrorModel>>>>,
    /// Number of copies.
    #[pyo3(get, name = "num_envs")]
    n: usize,
    /// Observation length of each copy.
    #[pyo3(get, name = "observation_len")]
    obs_len: usize,
    /// Action length of each copy.
    #[pyo3(get)]
    action_len: usize,
}

/// A refusal of the runner as a Python exception: the environment's own error keeps its
/// exception type and message.
fn gym_error(e: gym::GymError) -> PyErr {
    match e {
        gym::GymError::Env { source, .. } => match source.downcast::<EnvError>() {
            Ok(e) => env_error(*e),
            Err(other) => PyRuntimeError::new_err(other.to_string()),
        },
        e => PyRuntimeError::new_err(e.to_string()),
    }
}

#[pymethods]
impl NativeVecFarmEnv {
    /// `n` copies with the same configuration (each with its own random streams).
    #[new]
    #[pyo3(signature = (n, config=None, overrides=None, noise=None, layout=None, turbine=None, run=None, standard_inflow=None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of a Python constructor
    fn new(
        py: Python<'_>,
        n: usize,
        config: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
        noise: Option<&Bound<'_, PyAny>>,
        layout: Option<&Bound<'_, PyAny>>,
        turbine: Option<&Bound<'_, PyAny>>,
        run: Option<PathBuf>,
        standard_inflow: Option<usize>,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(value_error("num_envs must be at least 1"));
        }
        let (turbine, layout, config) = farm_setup(
            py,
            config,
            overrides,
            layout,
            turbine,
            run.as_deref(),
            standard_inflow,
            false,
        )?;
        let envs = (0..n)
            .map(|_| {
                let model = error_model(noise, &config, layout.len(), run.as_deref())?;
                FarmEnv::new(turbine.clone(), layout.clone(), config.clone(), model)
                    .map_err(value_error)
            })
            .collect::<PyResult<Vec<_>>>()?;
        let (obs_len, action_len) = (
            env::Environment::observation_len(&envs[0]),
            envs[0].n_turbines(),
        );
        Ok(Self {
            envs: Mutex::new(gym::VecEnv::unstarted(envs).map_err(gym_error)?),
            n,
            obs_len,
            action_len,
        })
    }

    /// Reset every copy; copy k gets `seeds[k]` (None: its streams continue). Returns the
    /// (n, obs_len) observations.
    #[pyo3(signature = (seeds=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seeds: Option<Vec<Option<u64>>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let seeds = seeds.unwrap_or_else(|| vec![None; self.n]);
        if seeds.len() != self.n {
            return Err(value_error(format!(
                "{} seeds for {} environments",
                seeds.len(),
                self.n
            )));
        }
        let obs = py.detach(|| -> PyResult<Vec<f32>> {
            let mut envs = lock(&self.envs)?;
            envs.reset_each(&seeds).map_err(gym_error)?;
            Ok(envs.observations(0).to_vec())
        })?;
        PyArray1::from_vec(py, obs).reshape([self.n, self.obs_len])
    }

    /// Step every copy with its row of `actions` (n, action_len). Returns `(obs, rewards,
    /// terminated, truncated, final_obs, info)`: final_obs holds the last observation of the
    /// copies whose episode ended (zeros elsewhere); info a dict of per-copy arrays (`step`,
    /// `ws`, `wd`, `farm_power`, `base_farm_power`), of the finished episode for copies that
    /// ended one.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyDict>,
    )> {
        let shape = actions.shape().to_vec();
        if shape != [self.n, self.action_len] {
            return Err(value_error(format!(
                "actions have shape {shape:?}, expected [{}, {}]",
                self.n, self.action_len
            )));
        }
        let a = actions.as_slice()?.to_vec();
        let od = self.obs_len;
        type Stepped = (Vec<StepInfo>, Vec<f32>, Vec<bool>, Vec<bool>, Vec<f32>);
        let (infos, obs, terminated, truncated, fin) = py.detach(|| -> PyResult<Stepped> {
            let mut envs = lock(&self.envs)?;
            let infos = envs
                .step_inspect([&a], env::Environment::step_info)
                .map_err(gym_error)?;
            let mut fin = vec![0.0f32; self.n * od];
            for k in 0..self.n {
                if let Some(f) = envs.final_observation(0, k) {
                    fin[k * od..(k + 1) * od].copy_from_slice(f);
                }
            }
            Ok((
                infos,
                envs.observations(0).to_vec(),
                envs.terminated().to_vec(),
                envs.truncated().to_vec(),
                fin,
            ))
        })?;
        let col = |f: fn(&StepInfo) -> f64| -> Vec<f64> { infos.iter().map(f).collect() };
        let info = PyDict::new(py);
        info.set_item(
            "step",
            PyArray1::from_vec(py, infos.iter().map(|s| s.step as i64).collect()),
        )?;
        info.set_item("ws", PyArray1::from_vec(py, col(|s| s.ws)))?;
        info.set_item("wd", PyArray1::from_vec(py, col(|s| s.wd)))?;
        info.set_item("farm_power", PyArray1::from_vec(py, col(|s| s.farm_power)))?;
        info.set_item(
            "base_farm_power",
            PyArray1::from_vec(py, col(|s| s.base_farm_power)),
        )?;
        Ok((
            PyArray1::from_vec(py, obs).reshape([self.n, od])?,
            // The step's reward as the environment computed it (f64; the runner keeps f32).
            PyArray1::from_vec(py, col(|s| s.reward)),
            PyArray1::from_vec(py, terminated),
            PyArray1::from_vec(py, truncated),
            PyArray1::from_vec(py, fin).reshape([self.n, od])?,
            info,
        ))
    }
}

/// Adversary action length for `n` turbines (one per turbine and signal).
#[pyfunction]
pub fn adversary_action_len(n: usize) -> usize {
    Adversarial::action_len(n)
}
