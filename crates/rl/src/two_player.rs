//! Two agents on one environment (Self-Play): each has its own observation, action and reward;
//! the episode ends for both at once (PettingZoo's parallel API with two agents).
//!
//! [`crate::self_play::SelfPlayTrainer`] runs two [`crate::PpoLearner`]s concurrently on a shared rollout: at every step
//! both act (sampling), the environment steps once, each learner records its own reward and
//! value; after `n_steps` both compute GAE and update independently (docs/decisions.md#self-play;
//! zero-sum when the environment gives the adversary −r). A player can be frozen, then it acts with
//! its deterministic mean action and does not update (Arms-Race style training against a fixed
//! opponent).

use crate::error::{Result, RlError};
use crate::vec_env::{store_row, BoxSpace};
use rayon::prelude::*;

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
    pub(crate) episodes: Vec<([f64; 2], u64)>,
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
