//! The single-agent training loop: a [`PpoLearner`] on a [`VecEnv`], rollout after rollout.

use crate::config::PpoConfig;
use crate::env::{Env, VecEnv};
use crate::error::Result;
use crate::ppo::{PpoLearner, UpdateStats};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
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
            envs.observation_space().clone(),
            envs.action_space().clone(),
            envs.num_envs(),
        )?;
        let env_actions = vec![0.0; envs.num_envs() * envs.action_space().dim()];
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
                .act(self.envs.observations(), &mut self.env_actions);
            self.envs.step(&self.env_actions)?;
            self.learner.record(
                self.envs.rewards(),
                self.envs.terminated(),
                self.envs.truncated(),
                self.envs.final_observations(),
            );
            for ep in self.envs.drain_episodes() {
                self.window.push(ep.episode_return, ep.length as f64);
                episodes += 1;
            }
        }
        self.learner.finish_rollout(self.envs.observations());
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
