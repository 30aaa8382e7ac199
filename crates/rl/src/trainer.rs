//! The single-agent training loop: a [`PpoLearner`] on a [`VecEnv`], rollout after rollout.

use crate::checkpoint::{
    check_spaces, corrupt, f32_tensor, f64_tensor, insert_env_states, write_checkpoint, Checkpoint,
    TensorSet, TrainerMeta,
};
use crate::config::PpoConfig;
use crate::error::Result;
use crate::error::RlError;
use crate::ppo::{PpoLearner, UpdateStats};
use gym::{Env, VecEnv, VecSnapshot};
use safetensors::tensor::Dtype;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::Path;
use std::time::Instant;

/// Completed episodes kept for the rolling mean return (SB3's `ep_info_buffer` holds 100).
pub const EPISODE_WINDOW: usize = 100;

/// Everything logged for one update (SB3's `rollout/*`, `train/*` and `time/fps`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateLog {
    /// Losses and diagnostics of the update.
    #[serde(flatten)]
    pub stats: UpdateStats,
    /// Mean undiscounted return over the last [`EPISODE_WINDOW`] completed episodes (SB3's
    /// `ep_rew_mean`); `None` until an episode has finished.
    pub mean_episode_return: Option<f64>,
    /// Mean length of the same episodes.
    pub mean_episode_length: Option<f64>,
    /// Episodes finished during this rollout.
    pub episodes_in_rollout: usize,
    /// Environment steps per second of wall time over rollout + update (not deterministic).
    pub steps_per_s: f64,
}

/// Rolling statistics of completed episodes (returns, lengths).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct EpisodeWindow {
    pub(crate) returns: VecDeque<f64>,
    pub(crate) lengths: VecDeque<f64>,
}

impl EpisodeWindow {
    pub(crate) fn push(&mut self, ret: f64, len: f64) {
        if self.returns.len() == EPISODE_WINDOW {
            self.returns.pop_front();
            self.lengths.pop_front();
        }
        self.returns.push_back(ret);
        self.lengths.push_back(len);
    }
    pub(crate) fn means(&self) -> (Option<f64>, Option<f64>) {
        if self.returns.is_empty() {
            return (None, None);
        }
        let n = self.returns.len() as f64;
        (
            Some(self.returns.iter().sum::<f64>() / n),
            Some(self.lengths.iter().sum::<f64>() / n),
        )
    }
}

/// PPO on a vector of environments: collect `n_steps × n_envs`, update, repeat.
///
/// Deterministic: the same config, seed and environments give bit-identical weights regardless
/// of the number of rayon threads (environments own their RNGs; the learner runs on one thread).
pub struct PpoTrainer<E: Env> {
    /// The agent.
    pub learner: PpoLearner,
    /// The environments.
    pub envs: VecEnv<E>,
    pub(crate) window: EpisodeWindow,
    env_actions: Vec<f32>,
}

impl<E: Env> PpoTrainer<E> {
    /// A new learner for `envs`; environment `i` is reset with seed `config.seed + i`.
    ///
    /// Errors on an invalid config (naming the field) or inconsistent spaces.
    pub fn new(config: PpoConfig, envs: Vec<E>) -> Result<Self> {
        config.validate(envs.len())?;
        let envs = VecEnv::new(envs, config.seed)?;
        Self::from_vec_env(config, envs)
    }

    /// A new learner for an existing [`VecEnv`] (e.g. one made [`VecEnv::sequential`]).
    pub fn from_vec_env(config: PpoConfig, envs: VecEnv<E>) -> Result<Self> {
        let learner = PpoLearner::new(
            config,
            envs.observation_space(0).clone(),
            envs.action_space(0).clone(),
            envs.num_envs(),
        )?;
        let env_actions = vec![0.0; envs.num_envs() * envs.action_space(0).dim()];
        Ok(Self {
            learner,
            envs,
            window: EpisodeWindow::default(),
            env_actions,
        })
    }

    /// Collect one rollout and update once; returns the log.
    pub fn train_one_update(&mut self) -> Result<UpdateLog> {
        let start = Instant::now();
        let n_steps = self.learner.config().n_steps;
        let mut episodes = 0;
        for _ in 0..n_steps {
            self.learner
                .act(self.envs.observations(0), &mut self.env_actions);
            self.envs.step([&self.env_actions])?;
            self.learner.record(
                self.envs.rewards(0),
                self.envs.terminated(),
                self.envs.truncated(),
                self.envs.final_observations(0),
            );
            for ep in self.envs.drain_episodes() {
                self.window.push(ep.episode_return[0], ep.length as f64);
                episodes += 1;
            }
        }
        self.learner.finish_rollout(self.envs.observations(0));
        let stats = self.learner.update()?;
        let (mean_episode_return, mean_episode_length) = self.window.means();
        let secs = start.elapsed().as_secs_f64();
        Ok(UpdateLog {
            stats,
            mean_episode_return,
            mean_episode_length,
            episodes_in_rollout: episodes,
            steps_per_s: (n_steps * self.envs.num_envs()) as f64 / secs.max(1e-12),
        })
    }

    /// Train until at least `total_timesteps` environment steps have been collected (whole
    /// rollouts, like SB3's `learn`), calling `on_update` after each update. Returns all logs.
    pub fn train(
        &mut self,
        total_timesteps: u64,
        mut on_update: impl FnMut(&UpdateLog),
    ) -> Result<Vec<UpdateLog>> {
        let mut logs = Vec::new();
        while self.learner.num_timesteps() < total_timesteps {
            let log = self.train_one_update()?;
            on_update(&log);
            logs.push(log);
        }
        Ok(logs)
    }
}

// Checkpoints of a trainer: its learner plus the vector environment and the episode window
// (the format is `crate::checkpoint`).

/// Tensors and metadata describing a vector of environments and the episode window.
pub(crate) fn trainer_tensors<E: Env>(
    envs: &VecEnv<E>,
    window: &EpisodeWindow,
) -> (TrainerMeta, TensorSet) {
    let mut set = TensorSet::default();
    set.insert(
        "trainer.window_returns".into(),
        f64_tensor(window.returns.iter().copied().collect()),
    );
    set.insert(
        "trainer.window_lengths".into(),
        f64_tensor(window.lengths.iter().copied().collect()),
    );
    let snap = envs.snapshot();
    let meta = TrainerMeta {
        env_states_saved: snap.is_some(),
        vec_env_steps: envs.steps(),
        n_envs: envs.num_envs(),
        training: Vec::new(),
    };
    if let Some(s) = snap {
        set.insert(
            "vec_env.obs".into(),
            f32_tensor(
                vec![envs.num_envs(), envs.observation_space(0).dim()],
                s.obs[0].iter().copied(),
            ),
        );
        set.insert(
            "vec_env.ep_returns".into(),
            f64_tensor(s.ep_returns[0].clone()),
        );
        insert_env_states(&mut set, s.env_states, &s.ep_lens);
    }
    (meta, set)
}

/// The trainer part of checkpoint `ck` for `n_envs` environments: its metadata, the vector
/// environment's snapshot (if it was saved) and the episode window.
fn trainer_state(
    ck: &Checkpoint,
    n_envs: usize,
) -> Result<(TrainerMeta, Option<VecSnapshot<1>>, EpisodeWindow)> {
    let t = ck
        .meta
        .trainer
        .clone()
        .ok_or_else(|| RlError::CheckpointMismatch {
            path: ck.path.clone(),
            what: "kind",
            expected: "a trainer checkpoint".into(),
            found: ck.meta.kind.clone(),
        })?;
    if t.n_envs != n_envs {
        return Err(RlError::CheckpointMismatch {
            path: ck.path.clone(),
            what: "number of environments",
            expected: n_envs.to_string(),
            found: t.n_envs.to_string(),
        });
    }
    let st = ck.tensors();
    let wr = ck.get_f64(
        &st,
        "trainer.window_returns",
        &[st.tensor("trainer.window_returns")
            .map(|x| x.shape()[0])
            .unwrap_or(0)],
    )?;
    let wl = ck.get_f64(&st, "trainer.window_lengths", &[wr.len()])?;
    let window = EpisodeWindow {
        returns: wr.into(),
        lengths: wl.into(),
    };
    if !t.env_states_saved {
        return Ok((t, None, window));
    }
    let od = ck.learner_meta(0)?.observation_space.dim();
    let obs = ck.get_f32(&st, "vec_env.obs", &[n_envs, od])?;
    let ep_returns = ck.get_f64(&st, "vec_env.ep_returns", &[n_envs])?;
    let ep_lens = ck
        .get_f64(&st, "vec_env.ep_lens", &[n_envs])?
        .into_iter()
        .map(|x| x as u64)
        .collect();
    let mut env_states = Vec::with_capacity(n_envs);
    for i in 0..n_envs {
        let name = format!("vec_env.env.{i}.state");
        let len = st
            .tensor(&name)
            .map(|x| x.shape()[0])
            .map_err(|_| corrupt(&ck.st_path(), format!("missing {name}")))?;
        env_states.push(ck.get(&st, &name, Dtype::U8, &[len])?);
    }
    let snap = VecSnapshot {
        env_states,
        obs: [obs],
        ep_returns: [ep_returns],
        ep_lens,
        steps: t.vec_env_steps,
    };
    Ok((t, Some(snap), window))
}

impl<E: Env> PpoTrainer<E> {
    /// Save learner and environments at stem `path`, between updates. If every environment
    /// implements [`Env::save_state`], [`PpoTrainer::resume`] continues bit-identically.
    pub fn save_checkpoint(&self, path: impl AsRef<Path>) -> Result<()> {
        let extra = trainer_tensors(&self.envs, &self.window);
        write_checkpoint(
            path.as_ref(),
            "trainer",
            &[(&self.learner, "")],
            Some(extra),
        )
    }

    /// Continue training from a checkpoint written by [`PpoTrainer::save_checkpoint`], with fresh
    /// environment objects of the same kind (their state is restored from the file if it was
    /// saved; otherwise they start new episodes). Errors if the spaces or env count differ.
    pub fn resume(path: impl AsRef<Path>, envs: Vec<E>) -> Result<Self> {
        let path = path.as_ref();
        let ck = Checkpoint::read(path)?;
        let mut learner = ck.learner(0)?;
        let n = envs.len();
        let (_, snap, window) = trainer_state(&ck, n)?;
        if let Some(e) = envs.first() {
            check_spaces(
                path,
                ck.learner_meta(0)?,
                &e.observation_space(),
                &e.action_space(),
            )?;
        }
        let mut venv = VecEnv::new(envs, learner.config.seed)?;
        match snap {
            Some(s) => venv.restore(&s).map_err(|e| corrupt(path, e))?,
            None => learner
                .last_episode_starts
                .iter_mut()
                .for_each(|s| *s = true),
        }
        let mut t = Self::from_vec_env(learner.config.clone(), venv)?;
        t.learner = learner;
        t.window = window;
        Ok(t)
    }
}
