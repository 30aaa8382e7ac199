//! `windarena.Policy`: a trained checkpoint (`DIR/models/P0`) as a deterministic callable,
//! obs → action (the Gaussian mean clipped to the action box), as frozen players act.

use crate::setup::{fspath, load_policy, value_error};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use rl::{BoxSpace, FrozenPolicy, PpoConfig, PpoLearner};
use std::sync::Mutex;

/// A frozen policy.
#[pyclass(module = "windarena._native", name = "Policy")]
pub struct NativePolicy {
    policy: Mutex<FrozenPolicy>,
    obs_dim: usize,
    act_dim: usize,
}

impl NativePolicy {
    fn wrap(policy: FrozenPolicy) -> Self {
        Self {
            obs_dim: policy.observation_space().dim(),
            act_dim: policy.action_space().dim(),
            policy: Mutex::new(policy),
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
        let shape = obs.shape().to_vec();
        let rows = match shape.as_slice() {
            [n] if *n == self.obs_dim => None,
            [b, n] if *n == self.obs_dim => Some(*b),
            _ => {
                return Err(value_error(format!(
                    "observation of shape {shape:?}: the policy expects ({},) or (batch, {})",
                    self.obs_dim, self.obs_dim
                )))
            }
        };
        let x = obs.as_slice()?.to_vec();
        let out = py.detach(|| -> PyResult<Vec<f32>> {
            let mut p = self
                .policy
                .lock()
                .map_err(|_| PyRuntimeError::new_err("the policy panicked earlier"))?;
            let mut out = vec![0.0f32; x.len() / self.obs_dim * width];
            for (o, y) in x.chunks(self.obs_dim).zip(out.chunks_mut(width)) {
                f(&mut p, o, y);
            }
            Ok(out)
        })?;
        let arr = PyArray1::from_vec(py, out);
        Ok(match rows {
            None => arr.into_any(),
            Some(b) => arr.reshape([b, width])?.into_any(),
        })
    }
}

#[pymethods]
impl NativePolicy {
    /// Load a checkpoint written by `windarena train` (stem or `.json`/`.safetensors` path);
    /// `index` picks the player of a two-player (Self-Play) checkpoint.
    #[staticmethod]
    #[pyo3(signature = (path, index=0))]
    fn load(path: &Bound<'_, PyAny>, index: usize) -> PyResult<Self> {
        let p = fspath(path)?;
        if index == 0 {
            return load_policy(&p).map(Self::wrap);
        }
        load_policy(&p)?;
        FrozenPolicy::load_player(&p, index)
            .map(Self::wrap)
            .map_err(|e| value_error(format!("cannot load model {}: {e}", p.display())))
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
        Ok(Self::wrap(FrozenPolicy::from_learner(&learner)))
    }

    /// Write the policy as a checkpoint at stem `path` (`path.json` + `path.safetensors`).
    fn save(&self, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = fspath(path)?;
        let policy = self
            .policy
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the policy panicked earlier"))?;
        policy
            .save(&p, &PpoConfig::default())
            .map_err(|e| value_error(format!("cannot save {}: {e}", p.display())))
    }

    /// Deterministic action(s) for `obs` (float32, (obs_dim,) or (batch, obs_dim)).
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_rows(py, obs, self.act_dim, |p, o, a| p.act(o, a))
    }

    /// The critic's value(s) V(obs).
    fn value<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArrayDyn<'py, f32>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_rows(py, obs, 1, |p, o, v| v[0] = p.value(o))
    }

    /// The log-std the policy was trained with.
    #[getter]
    fn log_std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let p = self
            .policy
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the policy panicked earlier"))?;
        Ok(PyArray1::from_slice(py, p.log_std()))
    }

    /// Observation dimension.
    #[getter]
    fn observation_dim(&self) -> usize {
        self.obs_dim
    }
    /// Action dimension.
    #[getter]
    fn action_dim(&self) -> usize {
        self.act_dim
    }
}
