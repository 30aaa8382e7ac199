//! The environment contract (Gymnasium's nouns) and a vector of environments stepped in parallel.
//!
//! [`Env`] is deliberately narrow: f32 slices in and out, written into caller-provided buffers so a
//! step allocates nothing. [`VecEnv`] steps N environments with rayon, auto-resets finished
//! episodes and keeps each final observation for truncation bootstrapping, exactly like
//! Gymnasium/SB3 vector environments. Each environment owns its RNG (seeded once, at the first
//! reset, with `seed + index`), so results do not depend on the number of threads.

use crate::error::{Result, RlError};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A box space `[low, high]` per dimension (Gymnasium's `spaces.Box`), f32.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxSpace {
    /// Lower bounds (may be −∞ for observations).
    #[serde(with = "bounds_serde")]
    pub low: Vec<f32>,
    /// Upper bounds (may be +∞ for observations).
    #[serde(with = "bounds_serde")]
    pub high: Vec<f32>,
}

impl BoxSpace {
    /// A box with the given bounds.
    ///
    /// # Panics
    /// If the lengths differ or some `low > high`.
    pub fn new(low: Vec<f32>, high: Vec<f32>) -> Self {
        assert_eq!(
            low.len(),
            high.len(),
            "BoxSpace: low and high lengths differ"
        );
        assert!(
            low.iter().zip(&high).all(|(l, h)| l <= h),
            "BoxSpace: low > high"
        );
        Self { low, high }
    }
    /// `dim` dimensions, all with bounds `[low, high]`.
    pub fn uniform(dim: usize, low: f32, high: f32) -> Self {
        Self::new(vec![low; dim], vec![high; dim])
    }
    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.low.len()
    }
}

/// What one environment step returns besides the observation (Gymnasium's
/// `(obs, reward, terminated, truncated, info)` minus the parts written into the buffer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Reward for the transition.
    pub reward: f32,
    /// The episode reached a terminal state (no bootstrapping from it).
    pub terminated: bool,
    /// The episode was cut short (time limit): PPO bootstraps from the final observation.
    pub truncated: bool,
}

/// A single-agent environment with a continuous (box) action space.
///
/// Semantics follow Gymnasium: [`Env::reset`] starts an episode and writes the first observation;
/// [`Env::step`] applies an action and writes the next observation. When a step ends the episode
/// (`terminated || truncated`), the observation written is the *final* one; [`VecEnv`] then resets.
/// `Send` so vectors of environments can be stepped on rayon's threads.
pub trait Env: Send {
    /// The observation space (its dimension is the length of every observation buffer).
    fn observation_space(&self) -> BoxSpace;
    /// The action space; actions passed to [`Env::step`] are already clipped to it.
    fn action_space(&self) -> BoxSpace;
    /// Start a new episode. `Some(seed)` reseeds the environment's own RNG (Gymnasium's
    /// `reset(seed=…)`); `None` continues its random stream.
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]);
    /// Apply `action`, write the next observation into `obs`, return reward and done flags.
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step;
    /// Serialise the complete internal state (including the RNG), for exact resumption of
    /// training from a checkpoint. The default (`None`) means "not supported": trainer
    /// checkpoints can then still be written, but a resumed run restarts these episodes.
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }
    /// Restore a state produced by [`Env::save_state`].
    fn load_state(&mut self, _state: &[u8]) -> std::result::Result<(), String> {
        Err("this environment does not support state snapshots".into())
    }
}

/// One finished episode: which environment, its undiscounted return and its length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeRecord {
    /// Environment index in the vector.
    pub env: usize,
    /// Sum of raw rewards (without the bootstrapping term PPO adds at truncation).
    pub episode_return: f64,
    /// Number of steps.
    pub length: u64,
}

#[derive(Clone, Debug)]
pub(crate) struct Slot<E> {
    pub(crate) env: E,
    pub(crate) obs: Vec<f32>,
    pub(crate) final_obs: Vec<f32>,
    pub(crate) step: Step,
    pub(crate) ep_return: f64,
    pub(crate) ep_len: u64,
    pub(crate) finished: Option<EpisodeRecord>,
}

impl<E: Env> Slot<E> {
    fn step(&mut self, index: usize, action: &[f32]) {
        let s = self.env.step(action, &mut self.obs);
        self.step = s;
        self.ep_return += s.reward as f64;
        self.ep_len += 1;
        self.finished = None;
        if s.terminated || s.truncated {
            self.final_obs.copy_from_slice(&self.obs);
            self.finished = Some(EpisodeRecord {
                env: index,
                episode_return: self.ep_return,
                length: self.ep_len,
            });
            self.ep_return = 0.0;
            self.ep_len = 0;
            self.env.reset(None, &mut self.obs);
        }
    }
}

/// Check a vector for NaN/inf: returns the first offending (index, value).
pub(crate) fn first_non_finite(xs: &[f32]) -> Option<(usize, f32)> {
    xs.iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
        .map(|(i, &v)| (i, v))
}

/// Check env `env`'s new observation (and, where its episode ended, the final one) for NaN/inf,
/// naming the step and env, then copy them into that env's row (`od` values) of the batch arrays.
pub(crate) fn store_row(
    step: u64,
    env: usize,
    od: usize,
    obs: &[f32],
    final_obs: Option<&[f32]>,
    obs_out: &mut [f32],
    final_out: &mut [f32],
) -> Result<(), RlError> {
    for o in final_obs.into_iter().chain([obs]) {
        if let Some((index, value)) = first_non_finite(o) {
            return Err(RlError::NonFiniteObservation {
                step,
                env,
                index,
                value,
            });
        }
    }
    obs_out[env * od..(env + 1) * od].copy_from_slice(obs);
    if let Some(f) = final_obs {
        final_out[env * od..(env + 1) * od].copy_from_slice(f);
    }
    Ok(())
}

/// N environments stepped together (in parallel on rayon's current pool), with auto-reset.
///
/// After [`VecEnv::step`], [`VecEnv::observations`] holds each environment's next observation — the
/// first of a new episode where one ended — and [`VecEnv::final_observation`] the last
/// observation of an episode that just ended.
#[derive(Clone, Debug)]
pub struct VecEnv<E> {
    slots: Vec<Slot<E>>,
    obs_space: BoxSpace,
    action_space: BoxSpace,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    seed: u64,
    steps: u64,
    parallel: bool,
    episodes: Vec<EpisodeRecord>,
}

impl<E: Env> VecEnv<E> {
    /// Wrap `envs` (at least one, all with the same spaces) and reset environment `i` with seed
    /// `seed + i`. Fails if the spaces differ or an initial observation is non-finite.
    pub fn new(envs: Vec<E>, seed: u64) -> Result<Self> {
        if envs.is_empty() {
            return Err(RlError::Space(
                "a VecEnv needs at least one environment".into(),
            ));
        }
        let obs_space = envs[0].observation_space();
        let action_space = envs[0].action_space();
        for (i, e) in envs.iter().enumerate() {
            if e.observation_space() != obs_space || e.action_space() != action_space {
                return Err(RlError::Space(format!(
                    "env {i} has different spaces from env 0"
                )));
            }
        }
        let (od, n) = (obs_space.dim(), envs.len());
        let slots = envs
            .into_iter()
            .map(|env| Slot {
                env,
                obs: vec![0.0; od],
                final_obs: vec![0.0; od],
                step: Step {
                    reward: 0.0,
                    terminated: false,
                    truncated: false,
                },
                ep_return: 0.0,
                ep_len: 0,
                finished: None,
            })
            .collect();
        let mut v = Self {
            slots,
            obs_space,
            action_space,
            obs: vec![0.0; n * od],
            final_obs: vec![0.0; n * od],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            seed,
            steps: 0,
            parallel: true,
            episodes: Vec::new(),
        };
        v.reset_all()?;
        Ok(v)
    }

    /// Step the environments one after another on the calling thread instead of with rayon
    /// (faster for environments that cost less than a few µs per step; same results).
    pub fn sequential(mut self) -> Self {
        self.parallel = false;
        self
    }

    /// Reset every environment with seed `seed + i` (the start of a run).
    pub fn reset_all(&mut self) -> Result<()> {
        let seed = self.seed;
        for (i, s) in self.slots.iter_mut().enumerate() {
            s.env.reset(Some(seed.wrapping_add(i as u64)), &mut s.obs);
            s.ep_return = 0.0;
            s.ep_len = 0;
            s.finished = None;
        }
        self.gather()?;
        Ok(())
    }

    /// Step every environment with its row of `actions` (`[n_envs, action_dim]`, already
    /// clipped to the action box). Errors (naming step and env) on a non-finite observation or
    /// reward; the offending data is not passed on.
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        let ad = self.action_space.dim();
        assert_eq!(
            actions.len(),
            ad * self.slots.len(),
            "VecEnv::step: actions are not [n_envs, action_dim]"
        );
        if self.parallel && self.slots.len() > 1 {
            self.slots
                .par_iter_mut()
                .zip(actions.par_chunks(ad))
                .enumerate()
                .for_each(|(i, (s, a))| s.step(i, a));
        } else {
            for (i, (s, a)) in self.slots.iter_mut().zip(actions.chunks(ad)).enumerate() {
                s.step(i, a);
            }
        }
        self.gather()?;
        self.steps += 1;
        Ok(())
    }

    /// Copy per-env results into the contiguous arrays, checking everything is finite.
    fn gather(&mut self) -> Result<()> {
        let od = self.obs_space.dim();
        for (i, s) in self.slots.iter().enumerate() {
            if !s.step.reward.is_finite() {
                return Err(RlError::NonFiniteReward {
                    step: self.steps,
                    env: i,
                    value: s.step.reward,
                });
            }
            let done = s.step.terminated || s.step.truncated;
            store_row(
                self.steps,
                i,
                od,
                &s.obs,
                done.then_some(&s.final_obs[..]),
                &mut self.obs,
                &mut self.final_obs,
            )?;
            self.rewards[i] = s.step.reward;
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
    /// The shared observation space.
    pub fn observation_space(&self) -> &BoxSpace {
        &self.obs_space
    }
    /// The shared action space.
    pub fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }
    /// Current observations, `[n_envs, obs_dim]` row-major (after auto-reset).
    pub fn observations(&self) -> &[f32] {
        &self.obs
    }
    /// Rewards of the last step.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }
    /// `terminated` flags of the last step.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }
    /// `truncated` flags of the last step.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }
    /// The last observation of the episode env `i` just finished, if its last step ended one.
    pub fn final_observation(&self, i: usize) -> Option<&[f32]> {
        let s = &self.slots[i];
        (s.step.terminated || s.step.truncated).then_some(&s.final_obs[..])
    }
    /// Final observations `[n_envs, obs_dim]`: row i is meaningful only where env i's last step
    /// ended an episode (then it is [`VecEnv::final_observation`]`(i)`).
    pub fn final_observations(&self) -> &[f32] {
        &self.final_obs
    }
    /// Vectorised steps taken since construction (or restored from a checkpoint).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Take the episodes finished since the last call, in (step, env index) order.
    pub fn drain_episodes(&mut self) -> Vec<EpisodeRecord> {
        std::mem::take(&mut self.episodes)
    }
    /// The environments themselves.
    pub fn envs(&self) -> impl Iterator<Item = &E> {
        self.slots.iter().map(|s| &s.env)
    }

    /// Snapshot for checkpoints: per env its [`Env::save_state`], current obs and episode
    /// accumulators. `None` if some environment cannot snapshot itself.
    pub(crate) fn snapshot(&self) -> Option<VecEnvSnapshot> {
        let mut env_states = Vec::with_capacity(self.slots.len());
        for s in &self.slots {
            env_states.push(s.env.save_state()?);
        }
        Some(VecEnvSnapshot {
            env_states,
            obs: self.obs.clone(),
            ep_returns: self.slots.iter().map(|s| s.ep_return).collect(),
            ep_lens: self.slots.iter().map(|s| s.ep_len).collect(),
            steps: self.steps,
        })
    }

    /// Restore a [`VecEnv::snapshot`].
    pub(crate) fn restore(&mut self, snap: &VecEnvSnapshot) -> std::result::Result<(), String> {
        if snap.env_states.len() != self.slots.len() || snap.obs.len() != self.obs.len() {
            return Err(format!(
                "snapshot is for {} envs, this VecEnv has {}",
                snap.env_states.len(),
                self.slots.len()
            ));
        }
        let od = self.obs_space.dim();
        for (i, s) in self.slots.iter_mut().enumerate() {
            s.env
                .load_state(&snap.env_states[i])
                .map_err(|e| format!("env {i}: {e}"))?;
            s.obs.copy_from_slice(&snap.obs[i * od..(i + 1) * od]);
            s.ep_return = snap.ep_returns[i];
            s.ep_len = snap.ep_lens[i];
            s.finished = None;
            s.step = Step {
                reward: 0.0,
                terminated: false,
                truncated: false,
            };
        }
        self.obs.copy_from_slice(&snap.obs);
        self.steps = snap.steps;
        self.episodes.clear();
        Ok(())
    }
}

/// The resumable state of a [`VecEnv`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct VecEnvSnapshot {
    pub(crate) env_states: Vec<Vec<u8>>,
    pub(crate) obs: Vec<f32>,
    pub(crate) ep_returns: Vec<f64>,
    pub(crate) ep_lens: Vec<u64>,
    pub(crate) steps: u64,
}

/// JSON has no ±∞: bounds are written as numbers, or the strings "inf" / "-inf".
mod bounds_serde {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Bound {
        Num(f32),
        Text(String),
    }

    pub fn serialize<S: Serializer>(v: &[f32], s: S) -> Result<S::Ok, S::Error> {
        let b: Vec<Bound> = v
            .iter()
            .map(|&x| {
                if x == f32::INFINITY {
                    Bound::Text("inf".into())
                } else if x == f32::NEG_INFINITY {
                    Bound::Text("-inf".into())
                } else {
                    Bound::Num(x)
                }
            })
            .collect();
        b.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
        let b = Vec::<Bound>::deserialize(d)?;
        b.into_iter()
            .map(|x| match x {
                Bound::Num(v) => Ok(v),
                Bound::Text(t) if t == "inf" => Ok(f32::INFINITY),
                Bound::Text(t) if t == "-inf" => Ok(f32::NEG_INFINITY),
                Bound::Text(t) => Err(serde::de::Error::custom(format!("bad bound {t:?}"))),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_space_json_roundtrip_with_infinities() {
        let b = BoxSpace::new(vec![f32::NEG_INFINITY, -1.0], vec![f32::INFINITY, 2.5]);
        let j = serde_json::to_string(&b).unwrap();
        assert!(j.contains("\"inf\""), "{j}");
        let back: BoxSpace = serde_json::from_str(&j).unwrap();
        assert_eq!(back, b);
    }
}
