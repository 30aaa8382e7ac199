//! Two agents on one environment (Self-Play): each has its own observation, action and reward;
//! the episode ends for both at once (PettingZoo's parallel API with two agents).
//!
//! [`SelfPlayTrainer`] runs two [`PpoLearner`]s concurrently on a shared rollout: at every step
//! both act (sampling), the environment steps once, each learner records its own reward and
//! value; after `n_steps` both compute GAE and update independently (docs/decisions.md#self-play;
//! zero-sum when the environment gives the adversary −r). A player can be frozen, then it acts with
//! its deterministic mean action and does not update (Arms-Race style training against a fixed
//! opponent).

use crate::config::PpoConfig;
use crate::env::{store_row, BoxSpace};
use crate::error::{Result, RlError};
use crate::ppo::{PpoLearner, UpdateStats};
use crate::trainer::EpisodeWindow;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// Rewards and the shared done flags of one two-player step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoPlayerStep {
    /// Reward of player 0 and player 1.
    pub rewards: [f32; 2],
    /// The episode reached a terminal state (for both players).
    pub terminated: bool,
    /// The episode was cut short (time limit), for both players.
    pub truncated: bool,
}

/// An environment with two agents acting simultaneously (player 0, player 1).
///
/// Same conventions as [`crate::Env`]: observations are written into caller buffers; on the step
/// that ends an episode they are the final observations, after which the vector resets.
pub trait TwoPlayerEnv: Send {
    /// Observation space of `player` (0 or 1).
    fn observation_space(&self, player: usize) -> BoxSpace;
    /// Action space of `player` (0 or 1); actions arrive clipped to it.
    fn action_space(&self, player: usize) -> BoxSpace;
    /// Start an episode (`Some(seed)` reseeds the environment's RNG) and write both observations.
    fn reset(&mut self, seed: Option<u64>, obs: [&mut [f32]; 2]);
    /// Apply both actions, write both next observations, return both rewards and the done flags.
    fn step(&mut self, actions: [&[f32]; 2], obs: [&mut [f32]; 2]) -> TwoPlayerStep;
    /// Serialise the complete internal state (as [`crate::Env::save_state`]); `None` = not
    /// supported, and a resumed Self-Play run then starts new episodes.
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }
    /// Restore a state produced by [`TwoPlayerEnv::save_state`].
    fn load_state(&mut self, _state: &[u8]) -> std::result::Result<(), String> {
        Err("this environment does not support state snapshots".into())
    }
}

/// The resumable state of a [`VecTwoPlayerEnv`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TwoPlayerSnapshot {
    pub(crate) env_states: Vec<Vec<u8>>,
    pub(crate) obs: [Vec<f32>; 2],
    pub(crate) ep_returns: [Vec<f64>; 2],
    pub(crate) ep_lens: Vec<u64>,
    pub(crate) steps: u64,
}

#[derive(Clone, Debug)]
struct Slot<E> {
    env: E,
    obs: [Vec<f32>; 2],
    final_obs: [Vec<f32>; 2],
    step: TwoPlayerStep,
    ep_return: [f64; 2],
    ep_len: u64,
    finished: Option<([f64; 2], u64)>,
}

impl<E: TwoPlayerEnv> Slot<E> {
    fn step(&mut self, a0: &[f32], a1: &[f32]) {
        let [o0, o1] = &mut self.obs;
        let s = self.env.step([a0, a1], [o0, o1]);
        self.step = s;
        for p in 0..2 {
            self.ep_return[p] += s.rewards[p] as f64;
        }
        self.ep_len += 1;
        self.finished = None;
        if s.terminated || s.truncated {
            for p in 0..2 {
                self.final_obs[p].copy_from_slice(&self.obs[p]);
            }
            self.finished = Some((self.ep_return, self.ep_len));
            self.ep_return = [0.0; 2];
            self.ep_len = 0;
            let [o0, o1] = &mut self.obs;
            self.env.reset(None, [o0, o1]);
        }
    }
}

/// N two-player environments stepped together with auto-reset (the two-player [`crate::VecEnv`]).
#[derive(Clone, Debug)]
pub struct VecTwoPlayerEnv<E> {
    slots: Vec<Slot<E>>,
    obs_space: [BoxSpace; 2],
    action_space: [BoxSpace; 2],
    obs: [Vec<f32>; 2],
    final_obs: [Vec<f32>; 2],
    rewards: [Vec<f32>; 2],
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    steps: u64,
    episodes: Vec<([f64; 2], u64)>,
}

impl<E: TwoPlayerEnv> VecTwoPlayerEnv<E> {
    /// Wrap `envs` and reset environment `i` with seed `seed + i`.
    pub fn new(envs: Vec<E>, seed: u64) -> Result<Self> {
        if envs.is_empty() {
            return Err(RlError::Space(
                "a VecTwoPlayerEnv needs at least one environment".into(),
            ));
        }
        let obs_space = [envs[0].observation_space(0), envs[0].observation_space(1)];
        let action_space = [envs[0].action_space(0), envs[0].action_space(1)];
        for (i, e) in envs.iter().enumerate() {
            for p in 0..2 {
                if e.observation_space(p) != obs_space[p] || e.action_space(p) != action_space[p] {
                    return Err(RlError::Space(format!(
                        "env {i} has different spaces from env 0 (player {p})"
                    )));
                }
            }
        }
        let n = envs.len();
        let od = [obs_space[0].dim(), obs_space[1].dim()];
        let slots = envs
            .into_iter()
            .map(|env| Slot {
                env,
                obs: [vec![0.0; od[0]], vec![0.0; od[1]]],
                final_obs: [vec![0.0; od[0]], vec![0.0; od[1]]],
                step: TwoPlayerStep {
                    rewards: [0.0; 2],
                    terminated: false,
                    truncated: false,
                },
                ep_return: [0.0; 2],
                ep_len: 0,
                finished: None,
            })
            .collect();
        let mut v = Self {
            slots,
            obs: [vec![0.0; n * od[0]], vec![0.0; n * od[1]]],
            final_obs: [vec![0.0; n * od[0]], vec![0.0; n * od[1]]],
            rewards: [vec![0.0; n], vec![0.0; n]],
            terminated: vec![false; n],
            truncated: vec![false; n],
            obs_space,
            action_space,
            steps: 0,
            episodes: Vec::new(),
        };
        for (i, s) in v.slots.iter_mut().enumerate() {
            let [o0, o1] = &mut s.obs;
            s.env.reset(Some(seed.wrapping_add(i as u64)), [o0, o1]);
        }
        v.gather()?;
        Ok(v)
    }

    /// Step all envs (in parallel on rayon's current pool) with each player's actions
    /// `[n_envs, action_dim_p]`. Errors on non-finite observations or rewards, naming step and env.
    pub fn step(&mut self, actions: [&[f32]; 2]) -> Result<()> {
        let ad = [self.action_space[0].dim(), self.action_space[1].dim()];
        assert_eq!(actions[0].len(), ad[0] * self.slots.len());
        assert_eq!(actions[1].len(), ad[1] * self.slots.len());
        self.slots
            .par_iter_mut()
            .zip(
                actions[0]
                    .par_chunks(ad[0])
                    .zip(actions[1].par_chunks(ad[1])),
            )
            .for_each(|(s, (a0, a1))| s.step(a0, a1));
        self.gather()?;
        self.steps += 1;
        Ok(())
    }

    fn gather(&mut self) -> Result<()> {
        for (i, s) in self.slots.iter().enumerate() {
            for p in 0..2 {
                if !s.step.rewards[p].is_finite() {
                    return Err(RlError::NonFiniteReward {
                        step: self.steps,
                        env: i,
                        value: s.step.rewards[p],
                    });
                }
                let done = s.step.terminated || s.step.truncated;
                store_row(
                    self.steps,
                    i,
                    self.obs_space[p].dim(),
                    &s.obs[p],
                    done.then_some(&s.final_obs[p][..]),
                    &mut self.obs[p],
                    &mut self.final_obs[p],
                )?;
                self.rewards[p][i] = s.step.rewards[p];
            }
            self.terminated[i] = s.step.terminated;
            self.truncated[i] = s.step.truncated;
        }
        for s in &self.slots {
            if let Some(e) = s.finished {
                self.episodes.push(e);
            }
        }
        Ok(())
    }

    /// Number of environments.
    pub fn num_envs(&self) -> usize {
        self.slots.len()
    }
    /// Observation space of `player`.
    pub fn observation_space(&self, player: usize) -> &BoxSpace {
        &self.obs_space[player]
    }
    /// Action space of `player`.
    pub fn action_space(&self, player: usize) -> &BoxSpace {
        &self.action_space[player]
    }
    /// Current observations of `player`, `[n_envs, obs_dim]`.
    pub fn observations(&self, player: usize) -> &[f32] {
        &self.obs[player]
    }
    /// Final observations of `player` (rows meaningful where the last step ended an episode).
    pub fn final_observations(&self, player: usize) -> &[f32] {
        &self.final_obs[player]
    }
    /// Rewards of `player` at the last step.
    pub fn rewards(&self, player: usize) -> &[f32] {
        &self.rewards[player]
    }
    /// Shared `terminated` flags of the last step.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }
    /// Shared `truncated` flags of the last step.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }
    /// Vectorised steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    pub(crate) fn snapshot(&self) -> Option<TwoPlayerSnapshot> {
        let mut env_states = Vec::with_capacity(self.slots.len());
        for s in &self.slots {
            env_states.push(s.env.save_state()?);
        }
        Some(TwoPlayerSnapshot {
            env_states,
            obs: self.obs.clone(),
            ep_returns: [0, 1].map(|p| self.slots.iter().map(|s| s.ep_return[p]).collect()),
            ep_lens: self.slots.iter().map(|s| s.ep_len).collect(),
            steps: self.steps,
        })
    }

    pub(crate) fn restore(&mut self, snap: &TwoPlayerSnapshot) -> std::result::Result<(), String> {
        let n = self.slots.len();
        if snap.env_states.len() != n
            || snap.ep_lens.len() != n
            || (0..2).any(|p| snap.obs[p].len() != self.obs[p].len())
        {
            return Err(format!(
                "snapshot is for {} envs, this vector has {n}",
                snap.env_states.len()
            ));
        }
        for (i, s) in self.slots.iter_mut().enumerate() {
            s.env
                .load_state(&snap.env_states[i])
                .map_err(|e| format!("env {i}: {e}"))?;
            for p in 0..2 {
                let od = self.obs_space[p].dim();
                s.obs[p].copy_from_slice(&snap.obs[p][i * od..(i + 1) * od]);
                s.ep_return[p] = snap.ep_returns[p][i];
            }
            s.ep_len = snap.ep_lens[i];
            s.finished = None;
            s.step = TwoPlayerStep {
                rewards: [0.0; 2],
                terminated: false,
                truncated: false,
            };
        }
        self.obs = snap.obs.clone();
        self.steps = snap.steps;
        self.episodes.clear();
        Ok(())
    }
}

/// What one Self-Play update did, per player (`None` for a frozen player).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SelfPlayLog {
    /// Update statistics of player 0 and player 1.
    pub stats: [Option<UpdateStats>; 2],
    /// Mean undiscounted return of each player over the last 100 episodes.
    pub mean_episode_return: [Option<f64>; 2],
    /// Episodes finished during this rollout.
    pub episodes_in_rollout: usize,
    /// Environment steps per second over rollout + updates (not deterministic).
    pub steps_per_s: f64,
}

/// Two PPO learners sharing one rollout and updating independently (concurrent Self-Play).
pub struct SelfPlayTrainer<E: TwoPlayerEnv> {
    /// Player 0 and player 1.
    pub learners: [PpoLearner; 2],
    /// The environments.
    pub envs: VecTwoPlayerEnv<E>,
    pub(crate) training: [bool; 2],
    pub(crate) windows: [EpisodeWindow; 2],
    env_actions: [Vec<f32>; 2],
}

impl<E: TwoPlayerEnv> SelfPlayTrainer<E> {
    /// Two fresh learners (player p on RNG stream p, so equal seeds still give independent
    /// agents); env `i` is reset with seed `configs[0].seed + i`. Both configs need the same
    /// `n_steps` (the rollout is shared).
    pub fn new(configs: [PpoConfig; 2], envs: Vec<E>) -> Result<Self> {
        if configs[0].n_steps != configs[1].n_steps {
            return Err(RlError::Config {
                field: "n_steps",
                reason: format!(
                    "both players share one rollout, so n_steps must be equal (got {} and {})",
                    configs[0].n_steps, configs[1].n_steps
                ),
            });
        }
        for c in &configs {
            c.validate(envs.len())?;
        }
        let envs = VecTwoPlayerEnv::new(envs, configs[0].seed)?;
        let n = envs.num_envs();
        let [c0, c1] = configs;
        let learners = [
            PpoLearner::with_stream(
                c0,
                envs.observation_space(0).clone(),
                envs.action_space(0).clone(),
                n,
                0,
            )?,
            PpoLearner::with_stream(
                c1,
                envs.observation_space(1).clone(),
                envs.action_space(1).clone(),
                n,
                1,
            )?,
        ];
        let env_actions = [
            vec![0.0; n * envs.action_space(0).dim()],
            vec![0.0; n * envs.action_space(1).dim()],
        ];
        Ok(Self {
            learners,
            envs,
            training: [true; 2],
            windows: Default::default(),
            env_actions,
        })
    }

    /// Freeze (`false`) or unfreeze a player. A frozen player acts with its deterministic mean
    /// action and is not updated.
    pub fn set_training(&mut self, player: usize, training: bool) {
        self.training[player] = training;
    }

    /// Collect one shared rollout and update every training player; returns the log.
    pub fn train_one_update(&mut self) -> Result<SelfPlayLog> {
        let start = Instant::now();
        let n_steps = self.learners[0].config().n_steps;
        let n = self.envs.num_envs();
        let mut episodes = 0;
        for _ in 0..n_steps {
            // Both players act on the same state (each from its own observation).
            for p in 0..2 {
                let obs = self.envs.observations(p);
                if self.training[p] {
                    self.learners[p].act(obs, &mut self.env_actions[p]);
                } else {
                    let (od, ad) = (
                        self.envs.observation_space(p).dim(),
                        self.envs.action_space(p).dim(),
                    );
                    for e in 0..n {
                        self.learners[p].predict(
                            &obs[e * od..(e + 1) * od],
                            &mut self.env_actions[p][e * ad..(e + 1) * ad],
                        );
                    }
                }
            }
            self.envs
                .step([&self.env_actions[0], &self.env_actions[1]])?;
            // Each training player records its own reward (and bootstraps its own value).
            for p in 0..2 {
                if self.training[p] {
                    self.learners[p].record(
                        self.envs.rewards(p),
                        self.envs.terminated(),
                        self.envs.truncated(),
                        self.envs.final_observations(p),
                    );
                }
            }
            for (ret, len) in std::mem::take(&mut self.envs.episodes) {
                for (window, r) in self.windows.iter_mut().zip(ret) {
                    window.push(r, len as f64);
                }
                episodes += 1;
            }
        }
        // GAE and the update, independently per player.
        let mut stats = [None, None];
        for (p, (learner, s)) in self.learners.iter_mut().zip(stats.iter_mut()).enumerate() {
            if self.training[p] {
                learner.finish_rollout(self.envs.observations(p));
                *s = Some(learner.update()?);
            }
        }
        let secs = start.elapsed().as_secs_f64();
        Ok(SelfPlayLog {
            stats,
            mean_episode_return: [self.windows[0].means().0, self.windows[1].means().0],
            episodes_in_rollout: episodes,
            steps_per_s: (n_steps * n) as f64 / secs.max(1e-12),
        })
    }

    /// Run `updates` rollouts + updates, calling `on_update` after each.
    pub fn train(
        &mut self,
        updates: usize,
        mut on_update: impl FnMut(&SelfPlayLog),
    ) -> Result<Vec<SelfPlayLog>> {
        let mut logs = Vec::with_capacity(updates);
        for _ in 0..updates {
            let log = self.train_one_update()?;
            on_update(&log);
            logs.push(log);
        }
        Ok(logs)
    }

    /// Whether `player` is being trained (see [`SelfPlayTrainer::set_training`]).
    pub fn is_training(&self, player: usize) -> bool {
        self.training[player]
    }

    /// Save both learners (weights, Adam, RNG, counters; `player0.` / `player1.` prefixes), the
    /// frozen/training flags and, if the environments support [`TwoPlayerEnv::save_state`], their
    /// state, at stem `path`, between updates. Load one player for inference with
    /// [`crate::FrozenPolicy::load_player`], warm-start with [`PpoLearner::load_weights`], or
    /// continue exactly with [`SelfPlayTrainer::resume`].
    pub fn save_checkpoint(&self, path: impl AsRef<Path>) -> Result<()> {
        let extra = crate::checkpoint::self_play_tensors(self);
        crate::checkpoint::write_checkpoint(
            path.as_ref(),
            "self_play_trainer",
            &[
                (&self.learners[0], "player0."),
                (&self.learners[1], "player1."),
            ],
            Some(extra),
        )
    }

    /// Continue from a [`SelfPlayTrainer::save_checkpoint`] with fresh environment objects of the
    /// same kind (restored from the file when their state was saved). Errors if spaces or the
    /// number of environments differ.
    pub fn resume(path: impl AsRef<Path>, envs: Vec<E>) -> Result<Self> {
        crate::checkpoint::resume_self_play(path.as_ref(), envs)
    }

    pub(crate) fn from_parts(learners: [PpoLearner; 2], envs: VecTwoPlayerEnv<E>) -> Self {
        let n = envs.num_envs();
        let env_actions = [
            vec![0.0; n * envs.action_space(0).dim()],
            vec![0.0; n * envs.action_space(1).dim()],
        ];
        Self {
            learners,
            envs,
            training: [true; 2],
            windows: Default::default(),
            env_actions,
        }
    }
}
