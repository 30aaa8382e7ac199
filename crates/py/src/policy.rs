//! `windarena.Policy`: a protagonist as a deterministic callable, obs → action. A trained
//! checkpoint (`DIR/models/P0`) acts as frozen players act (the Gaussian mean clipped to the
//! action box); `Policy.from_run` also gives a run's deployed controller, which may be the
//! sensor-blind plan: it acts exactly as `env::FixedPlan` in the evaluations, from where its
//! own commands have turned the turbines (the step info's `own_yaw`), never from the sensed
//! observation.

use crate::setup::{chain_error, fspath, load_policy, run_farm, value_error};
use env::FixedPlan;
use eval::exploit::Target;
use eval::gauntlet::{blind_controller, blind_plan, run_models, BLIND};
use eval::run_dir::model_stem;
use eval::ModelId;
use numpy::{
    PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rl::{BoxSpace, FrozenPolicy, Mlp, PpoConfig, PpoLearner};
use std::path::Path;
use std::sync::{Mutex, MutexGuard};

/// What acts: a network, or the sensor-blind plan.
#[allow(clippy::large_enum_variant)] // one per Policy object, never in a collection
enum Controller {
    Net(FrozenPolicy),
    Plan(FixedPlan),
}

/// A protagonist: a frozen network or the sensor-blind plan.
#[pyclass(module = "windarena._native", name = "Policy")]
pub struct NativePolicy {
    controller: Mutex<Controller>,
    /// Observation dimension.
    #[pyo3(get, name = "observation_dim")]
    obs_dim: usize,
    /// Action dimension.
    #[pyo3(get, name = "action_dim")]
    act_dim: usize,
    /// What acts: `P3` (a run's protagonist or a checkpoint's stem), `sensor-blind`, `random`.
    #[pyo3(get)]
    name: String,
}

impl NativePolicy {
    fn wrap(policy: FrozenPolicy, name: String) -> Self {
        Self {
            obs_dim: policy.observation_space().dim(),
            act_dim: policy.action_space().dim(),
            controller: Mutex::new(Controller::Net(policy)),
            name,
        }
    }

    /// `policy` loaded from `path`, refused with a `ValueError` naming the file when it is
    /// recurrent: a `Policy` acts on each observation (or batch row) on its own, with no
    /// episode to carry a memory through, so a GRU network would act on a state nobody resets.
    /// windarena's own evaluations (`gauntlet`, `compare`, `audit`, and a recurrent network as
    /// a frozen player inside them) reset it at every episode and play it correctly.
    fn feed_forward(policy: FrozenPolicy, path: &Path) -> PyResult<FrozenPolicy> {
        if policy.is_recurrent() {
            return Err(value_error(format!(
                "{} is a recurrent policy (trained with --recurrent): windarena.Policy acts on \
                 one observation at a time without an episode's memory, so it cannot play it; \
                 evaluate it with gauntlet, compare or audit, which reset its state every episode",
                path.display()
            )));
        }
        Ok(policy)
    }

    fn lock(&self) -> PyResult<MutexGuard<'_, Controller>> {
        self.controller
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the policy panicked earlier"))
    }

    /// The network, or a `TypeError` saying that the plan has no `what`.
    fn net(&self, what: &str) -> PyResult<MutexGuard<'_, Controller>> {
        let c = self.lock()?;
        match *c {
            Controller::Net(_) => Ok(c),
            Controller::Plan(_) => Err(PyTypeError::new_err(format!(
                "the sensor-blind plan is no network: it has no {what}"
            ))),
        }
    }

    /// The number of rows of `obs` ((obs_dim,): `None`; (batch, obs_dim): `Some(batch)`).
    fn rows(&self, shape: &[usize]) -> PyResult<Option<usize>> {
        match shape {
            [n] if *n == self.obs_dim => Ok(None),
            [b, n] if *n == self.obs_dim => Ok(Some(*b)),
            _ => Err(value_error(format!(
                "observation of shape {shape:?}: the policy expects ({},) or (batch, {})",
                self.obs_dim, self.obs_dim
            ))),
        }
    }

    /// Run `f` on each row of `obs` ((obs_dim,) or (batch, obs_dim) float32), collecting
    /// `width` outputs per row.
    fn map_rows<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
        width: usize,
        f: impl Fn(&mut FrozenPolicy, &[f32], &mut [f32]) + Send + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.rows(obs.shape())?;
        let x = obs.as_slice()?.to_vec();
        let out = py.detach(|| -> PyResult<Vec<f32>> {
            let mut c = self.lock()?;
            let Controller::Net(p) = &mut *c else {
                unreachable!("map_rows runs networks only")
            };
            let mut out = vec![0.0f32; x.len() / self.obs_dim * width];
            for (o, y) in x.chunks(self.obs_dim).zip(out.chunks_mut(width)) {
                f(p, o, y);
            }
            Ok(out)
        })?;
        shaped(py, out, rows, width)
    }

    /// The plan's action(s) for the turbines' yaw in `info` (one step's info dict, or one per
    /// row of a batch of observations).
    fn plan_act<'py>(
        &self,
        py: Python<'py>,
        plan: &FixedPlan,
        rows: Option<usize>,
        info: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let Some(info) = info.filter(|i| !i.is_none()) else {
            return Err(value_error(
                "the sensor-blind plan acts from where its actuators point, not from the \
                 observation: pass the step's info too, act(obs, info) (its `last` holds the yaw)",
            ));
        };
        let infos: Vec<Bound<'py, PyAny>> = match rows {
            None => vec![info.clone()],
            Some(b) => {
                let v: Vec<Bound<'py, PyAny>> = info
                    .try_iter()
                    .and_then(|it| it.collect())
                    .ok()
                    .filter(|_| !info.is_instance_of::<PyDict>())
                    .ok_or_else(|| {
                        value_error("a batch of observations needs a list of infos, one per row")
                    })?;
                if v.len() != b {
                    return Err(value_error(format!(
                        "{} infos for a batch of {b} observations",
                        v.len()
                    )));
                }
                v
            }
        };
        let mut out = vec![0.0f32; infos.len() * self.act_dim];
        for (i, a) in infos.iter().zip(out.chunks_mut(self.act_dim)) {
            let own = i.get_item("own_yaw").map_err(|_| {
                value_error(
                    "info has no `own_yaw` (where the turbines' own commands have turned them)",
                )
            })?;
            let own: PyReadonlyArray1<'py, f64> = own.extract()?;
            let own = own.as_array();
            if own.len() != self.act_dim {
                return Err(value_error(format!(
                    "info[\"own_yaw\"] has {} entries, expected {}",
                    own.len(),
                    self.act_dim
                )));
            }
            plan.act_on_yaw(own.iter().copied(), a);
        }
        shaped(py, out, rows, self.act_dim)
    }
}

/// `out` as a 1-D array, or (rows, width) for a batch.
fn shaped<'py>(
    py: Python<'py>,
    out: Vec<f32>,
    rows: Option<usize>,
    width: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let arr = PyArray1::from_vec(py, out);
    Ok(match rows {
        None => arr.into_any(),
        Some(b) => arr.reshape([b, width])?.into_any(),
    })
}

/// The deployed controller `name` of run `dir`, as the evaluations play it: `guarded` (the
/// guard's choice in `DIR/guard.json`), `sensor-blind` (the run's plan) or a protagonist `P<n>`.
fn run_controller(dir: &Path, name: &str) -> PyResult<NativePolicy> {
    let farm = run_farm(dir)?;
    let n = farm.layout.len();
    let obs_dim = farm.env.observation_len(n);
    let target = match name {
        "guarded" => eval::guard::read(dir)
            .map_err(chain_error)?
            .ok_or_else(|| {
                value_error(format!(
                    "{} has no {}: run `windarena guard {}` (or train with --guard) first",
                    dir.display(),
                    eval::guard::GUARD_FILE,
                    dir.display()
                ))
            })?
            .target(),
        BLIND => Target::Blind(blind_plan(dir, &farm).map_err(chain_error)?.targets),
        s => {
            let (protagonists, _) = run_models(dir).map_err(chain_error)?;
            match ModelId::parse(s) {
                Some(ModelId::P(k)) if k < protagonists.len() => Target::Net(k),
                _ => {
                    let names: Vec<&str> = protagonists.iter().map(|(p, _)| p.as_str()).collect();
                    return Err(value_error(format!(
                        "controller `{s}`: use `guarded`, `{BLIND}` or a protagonist of {} ({})",
                        dir.display(),
                        names.join(", ")
                    )));
                }
            }
        }
    };
    match target {
        Target::Net(k) => {
            let stem = model_stem(dir, ModelId::P(k));
            let policy = NativePolicy::feed_forward(load_policy(&stem)?, &stem)?;
            let (obs, act) = (
                BoxSpace::uniform(obs_dim, -1.0, 1.0),
                BoxSpace::uniform(n, -1.0, 1.0),
            );
            policy.expect_spaces(&obs, &act).map_err(|e| {
                value_error(format!(
                    "{} does not fit the run's farm: {e}",
                    stem.display()
                ))
            })?;
            Ok(NativePolicy::wrap(policy, format!("P{k}")))
        }
        Target::Blind(targets) => Ok(NativePolicy {
            controller: Mutex::new(Controller::Plan(blind_controller(targets))),
            obs_dim,
            act_dim: n,
            name: BLIND.to_string(),
        }),
        Target::PyWake | Target::Greedy | Target::File(_) | Target::External(_) => {
            unreachable!("the guard deploys a network or the plan")
        }
    }
}

#[pymethods]
impl NativePolicy {
    /// Load a checkpoint written by `windarena train` (stem or `.json`/`.safetensors` path);
    /// `index` picks the player of a two-player (Self-Play) checkpoint. A recurrent network
    /// (`train --recurrent`) is refused with a `ValueError` naming the file: a `Policy` has no
    /// episode to reset its memory at; windarena's evaluations play it.
    #[staticmethod]
    #[pyo3(signature = (path, index=0))]
    fn load(path: &Bound<'_, PyAny>, index: usize) -> PyResult<Self> {
        let p = fspath(path)?;
        let name = p
            .with_extension("")
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if index == 0 {
            let f = Self::feed_forward(load_policy(&p)?, &p)?;
            return Ok(Self::wrap(f, name));
        }
        load_policy(&p)?;
        let f = FrozenPolicy::load_player(&p, index)
            .map_err(|e| value_error(format!("cannot load model {}: {e}", p.display())))?;
        Ok(Self::wrap(Self::feed_forward(f, &p)?, name))
    }

    /// The controller `controller` of run `run_dir` as the evaluations play it: `guarded`
    /// (what the guard deploys, `DIR/guard.json`: a network or the sensor-blind plan),
    /// `sensor-blind` (the plan) or a protagonist `P<n>`. A bad directory or an unknown name
    /// is a `ValueError` naming it.
    #[staticmethod]
    #[pyo3(signature = (run_dir, controller="guarded"))]
    fn from_run(py: Python<'_>, run_dir: &Bound<'_, PyAny>, controller: &str) -> PyResult<Self> {
        let dir = fspath(run_dir)?;
        py.detach(|| run_controller(&dir, controller))
    }

    /// A freshly initialised (untrained) policy for observations and actions in [−1, 1], as
    /// PPO initialises it with `seed` (for tests and baselines).
    #[staticmethod]
    #[pyo3(signature = (observation_dim, action_dim, seed=0))]
    fn random(observation_dim: usize, action_dim: usize, seed: u64) -> PyResult<Self> {
        let config = PpoConfig {
            seed,
            ..PpoConfig::default()
        };
        let learner = PpoLearner::new(
            config,
            BoxSpace::uniform(observation_dim, -1.0, 1.0),
            BoxSpace::uniform(action_dim, -1.0, 1.0),
            1,
        )
        .map_err(value_error)?;
        Ok(Self::wrap(
            FrozenPolicy::from_learner(&learner),
            "random".into(),
        ))
    }

    /// A Stable-Baselines3 PPO `MlpPolicy` read from its `.zip` by windarena itself, without
    /// SB3 or torch (`rl::sb3`): what `windarena audit MODEL.zip` imports. What cannot be
    /// imported (`windarena.sb3.import_ppo`'s conditions) is a `ValueError` naming it.
    #[staticmethod]
    fn from_sb3_zip(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let p = fspath(path)?;
        let policy = rl::sb3::import_ppo(&p).map_err(|e| value_error(e.to_string()))?;
        let name = p
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(Self::wrap(policy, name))
    }

    /// A network from its layers, as PyTorch holds them: `actor` and `critic` are lists of
    /// `(weight (out, in), bias (out,))` float32 arrays, tanh between layers and none after the
    /// last (the critic's last has one output); `log_std` is the state-independent log standard
    /// deviation per action; the spaces' bounds are float32 arrays. What
    /// `windarena.sb3.import_ppo` builds a Stable-Baselines3 policy into. Inconsistent shapes
    /// are a `ValueError` naming the layer.
    #[staticmethod]
    #[pyo3(signature = (actor, critic, log_std, observation_low, observation_high, action_low, action_high, name="imported"))]
    #[allow(clippy::too_many_arguments)]
    fn from_layers(
        actor: Vec<(PyReadonlyArray2<'_, f32>, PyReadonlyArray1<'_, f32>)>,
        critic: Vec<(PyReadonlyArray2<'_, f32>, PyReadonlyArray1<'_, f32>)>,
        log_std: Vec<f32>,
        observation_low: Vec<f32>,
        observation_high: Vec<f32>,
        action_low: Vec<f32>,
        action_high: Vec<f32>,
        name: &str,
    ) -> PyResult<Self> {
        let mlp = |what: &str,
                   layers: &[(PyReadonlyArray2<'_, f32>, PyReadonlyArray1<'_, f32>)]|
         -> PyResult<Mlp> {
            if layers.is_empty() {
                return Err(value_error(format!("{what}: no layers")));
            }
            let mut sizes = vec![layers[0].0.shape()[1]];
            for (l, (w, b)) in layers.iter().enumerate() {
                let (o, i) = (w.shape()[0], w.shape()[1]);
                if i != sizes[l] || b.len() != o || o == 0 {
                    return Err(value_error(format!(
                        "{what} layer {l}: weight {:?} and bias ({},) do not follow a layer of {} outputs",
                        w.shape(),
                        b.len(),
                        sizes[l]
                    )));
                }
                sizes.push(o);
            }
            let mut m = Mlp::zeros(&sizes);
            for (l, (w, b)) in layers.iter().enumerate() {
                let w = w.as_array();
                let o = sizes[l + 1];
                let dst = m.weight_mut(l);
                for ((r, c), v) in w.indexed_iter() {
                    dst[c * o + r] = *v;
                }
                m.bias_mut(l)
                    .copy_from_slice(b.as_slice().map_err(value_error)?);
            }
            Ok(m)
        };
        let space = |what: &str, low: Vec<f32>, high: Vec<f32>| -> PyResult<BoxSpace> {
            if low.len() != high.len()
                || low
                    .iter()
                    .zip(&high)
                    .any(|(l, h)| l > h || l.is_nan() || h.is_nan())
            {
                return Err(value_error(format!(
                    "{what}: low and high must have one length and low <= high"
                )));
            }
            Ok(BoxSpace::new(low, high))
        };
        let policy = FrozenPolicy::new(
            mlp("actor", &actor)?,
            mlp("critic", &critic)?,
            log_std,
            space("observation space", observation_low, observation_high)?,
            space("action space", action_low, action_high)?,
        )
        .map_err(value_error)?;
        Ok(Self::wrap(policy, name.into()))
    }

    /// Write the policy as a checkpoint at stem `path` (`path.json` + `path.safetensors`).
    fn save(&self, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = fspath(path)?;
        let c = self.net("checkpoint")?;
        let Controller::Net(policy) = &*c else {
            unreachable!("checked by net")
        };
        policy
            .save(&p, &PpoConfig::default())
            .map_err(|e| value_error(format!("cannot save {}: {e}", p.display())))
    }

    /// Deterministic action(s) for `obs` (float32, (obs_dim,) or (batch, obs_dim)). A network
    /// reads `obs` alone; the sensor-blind plan needs the step's `info` (a list of them for a
    /// batch), whose `own_yaw` holds where its own commands have turned the turbines.
    #[pyo3(signature = (obs, info=None))]
    fn act<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
        info: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let plan = match &*self.lock()? {
            Controller::Net(_) => None,
            Controller::Plan(p) => Some(p.clone()),
        };
        match plan {
            None => self.map_rows(py, obs, self.act_dim, |p, o, a| p.act(o, a)),
            Some(plan) => {
                let rows = self.rows(obs.shape())?;
                self.plan_act(py, &plan, rows, info)
            }
        }
    }

    /// `act(obs, info)`.
    #[pyo3(signature = (obs, info=None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
        info: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.act(py, obs, info)
    }

    /// Stable-Baselines3's `predict`: `(act(obs, info), state)`; actions are deterministic.
    #[pyo3(signature = (obs, state=None, episode_start=None, deterministic=true, info=None))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
        state: Option<Bound<'py, PyAny>>,
        episode_start: Option<&Bound<'py, PyAny>>,
        deterministic: bool,
        info: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        let _ = episode_start; // no recurrent state to reset
        if !deterministic {
            return Err(value_error(
                "a frozen controller acts deterministically: predict(deterministic=True)",
            ));
        }
        Ok((self.act(py, obs, info)?, state))
    }

    /// The critic's value(s) V(obs).
    fn value<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
    ) -> PyResult<Bound<'py, PyAny>> {
        drop(self.net("critic")?);
        self.map_rows(py, obs, 1, |p, o, v| v[0] = p.value(o))
    }

    /// The log-std the policy was trained with.
    #[getter]
    fn log_std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let c = self.net("log-std")?;
        let Controller::Net(p) = &*c else {
            unreachable!("checked by net")
        };
        Ok(PyArray1::from_slice(py, p.log_std()))
    }

    /// The sensor-blind plan's target yaw per turbine (deg); `None` for a network.
    #[getter]
    fn plan(&self) -> PyResult<Option<Vec<f64>>> {
        Ok(match &*self.lock()? {
            Controller::Net(_) => None,
            Controller::Plan(p) => Some(p.targets().to_vec()),
        })
    }
}
