//! The environment contract: [`Env`] for one agent, [`TwoPlayerEnv`] for two acting at once,
//! and [`Game`], the form of both that the runner ([`crate::VecGame`]) steps.
//!
//! Semantics follow Gymnasium: `reset_into` starts an episode and writes the first
//! observation; `step_into` applies an action and writes the next one. When a step ends the
//! episode (`terminated || truncated`) the observation written is the *final* one; the runner
//! then resets. Rewards are f64 here, as the environment computes them; the runner stores them
//! as the learner's f32. Actions arrive as the learner sampled them and the environment clips
//! them to its action box (as Gymnasium's `ClipAction` wrapper would), so they are clipped
//! once; a deterministic policy's mean is clipped by the policy itself. Both traits are `Send` so copies can be stepped on rayon's threads.
//!
//! A single-agent environment may also wait, midway through its step, on a player outside it
//! that is best called once for all copies of a vector (a Python controller: [`BatchActor`]);
//! it then names that player ([`Env::batch_player`]) and splits its step in two
//! ([`Env::step_begin`], [`Env::step_finish`]), and the runner calls the player once per
//! vector step with the observations of every copy that waits on it.

use crate::space::BoxSpace;
use std::sync::Arc;

/// A player outside the environments of a vector that acts for many of them in one call: the
/// runner gives it the observations of every copy that waits on it, stacked, instead of each
/// copy calling it alone (one Python call per vector step instead of one per copy).
pub trait BatchActor: Send + Sync {
    /// Write the actions for `n` observations (≥ 1): `obs` is `[n, obs_dim]` and `actions`
    /// `[n, action_dim]`, row-major, row i the action for observation i.
    fn act_batch(&self, n: usize, obs: &[f32], actions: &mut [f32]);
}

/// Any `Fn(n, obs, actions)` of [`BatchActor::act_batch`]'s form is a batch actor.
impl<F: Fn(usize, &[f32], &mut [f32]) + Send + Sync> BatchActor for F {
    fn act_batch(&self, n: usize, obs: &[f32], actions: &mut [f32]) {
        self(n, obs, actions)
    }
}

/// The outside player an environment's steps wait on ([`Env::batch_player`]) and the lengths
/// of its observation and action.
#[derive(Clone)]
pub struct BatchPlayer {
    /// Who acts; every copy of a vector must name the same one (the same `Arc`).
    pub actor: Arc<dyn BatchActor>,
    /// Length of one observation it reads.
    pub obs_dim: usize,
    /// Length of one action it writes.
    pub action_dim: usize,
}

impl std::fmt::Debug for BatchPlayer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "BatchPlayer({} → {} at {:p})",
            self.obs_dim,
            self.action_dim,
            Arc::as_ptr(&self.actor)
        )
    }
}

impl BatchPlayer {
    /// Whether `other` is the same player (the same actor, the same lengths).
    pub fn same_as(&self, other: &BatchPlayer) -> bool {
        Arc::ptr_eq(&self.actor, &other.actor)
            && (self.obs_dim, self.action_dim) == (other.obs_dim, other.action_dim)
    }
}

/// What one step returns besides the observation (Gymnasium's `(obs, reward, terminated,
/// truncated, info)` minus the parts written into the buffer and the information).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Reward for the transition.
    pub reward: f64,
    /// The episode reached a terminal state (no bootstrapping from it).
    pub terminated: bool,
    /// The episode was cut short (time limit): PPO bootstraps from the final observation.
    pub truncated: bool,
}

/// A single-agent environment with a continuous (box) action space.
pub trait Env: Send {
    /// Why a reset or step was refused.
    type Error: std::error::Error + Send + Sync + 'static;
    /// The observation space (its dimension is the length of every observation buffer).
    fn observation_space(&self) -> BoxSpace;
    /// The action space. Actions passed to [`Env::step_into`] may lie outside it (a Gaussian
    /// policy's samples): the environment clips them to it, the one place they are clipped.
    fn action_space(&self) -> BoxSpace;
    /// Start a new episode and write its first observation into `obs`. `Some(seed)` reseeds
    /// the environment's own random streams (Gymnasium's `reset(seed=…)`); `None` continues them.
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), Self::Error>;
    /// Apply `action`, write the next observation into `obs`, return reward and done flags.
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Step, Self::Error>;
    /// Serialise the complete internal state (random streams included), for exact resumption
    /// from a checkpoint. `None` means "not supported": checkpoints can still be written, but a
    /// resumed run restarts these episodes.
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }
    /// Restore a state produced by [`Env::save_state`].
    fn load_state(&mut self, _state: &[u8]) -> Result<(), String> {
        Err("this environment does not support state snapshots".into())
    }
    /// The outside player this environment's steps wait on, when it is best called for all
    /// copies of a vector at once; `None` (the default) for an environment that steps alone.
    /// With `Some`, [`crate::VecGame`] steps every copy in three phases: [`Env::step_begin`],
    /// one [`BatchActor::act_batch`] with the observations of the copies that wait, then
    /// [`Env::step_finish`]. It must not change over the environment's life.
    fn batch_player(&self) -> Option<BatchPlayer> {
        None
    }
    /// The first part of a step with `action`, up to where the outside player acts: whether it
    /// acts in this step, its observation then written into `query` (`obs_dim` long). The
    /// default does nothing and returns `false` (its whole step is [`Env::step_finish`]'s).
    fn step_begin(&mut self, _action: &[f32], _query: &mut [f32]) -> Result<bool, Self::Error> {
        Ok(false)
    }
    /// The rest of the step begun by [`Env::step_begin`] with the same `action`: `reply` is the
    /// outside player's action where `step_begin` returned `true`, else `None`; writes the next
    /// observation into `obs`. The two together must equal [`Env::step_into`] in which the
    /// player is called for this observation alone. The default is [`Env::step_into`].
    fn step_finish(
        &mut self,
        action: &[f32],
        _reply: Option<&[f32]>,
        obs: &mut [f32],
    ) -> Result<Step, Self::Error> {
        self.step_into(action, obs)
    }
}

/// Rewards and the shared done flags of one two-player step.
pub type TwoPlayerStep = GameStep<2>;

/// An environment with two agents acting simultaneously (player 0, player 1), each with its
/// own observation, action and reward; the episode ends for both at once. Same conventions as
/// [`Env`].
pub trait TwoPlayerEnv: Send {
    /// Why a reset or step was refused.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Observation space of `player` (0 or 1).
    fn observation_space(&self, player: usize) -> BoxSpace;
    /// Action space of `player` (0 or 1); the environment clips actions to it, as [`Env`].
    fn action_space(&self, player: usize) -> BoxSpace;
    /// Start an episode (`Some(seed)` reseeds the random streams) and write both observations.
    fn reset_into(&mut self, seed: Option<u64>, obs: [&mut [f32]; 2]) -> Result<(), Self::Error>;
    /// Apply both actions, write both next observations, return both rewards and the flags.
    fn step_into(
        &mut self,
        actions: [&[f32]; 2],
        obs: [&mut [f32]; 2],
    ) -> Result<TwoPlayerStep, Self::Error>;
    /// As [`Env::save_state`].
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }
    /// Restore a state produced by [`TwoPlayerEnv::save_state`].
    fn load_state(&mut self, _state: &[u8]) -> Result<(), String> {
        Err("this environment does not support state snapshots".into())
    }
}

/// One step of a `P`-player game: each player's reward and the shared flags.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GameStep<const P: usize> {
    /// Reward of each player.
    pub rewards: [f64; P],
    /// The episode reached a terminal state.
    pub terminated: bool,
    /// The episode was cut short.
    pub truncated: bool,
}

/// A game of `P` players acting at once: what [`crate::VecGame`] steps. Every [`Env`] is a
/// `Game<1>` and every [`TwoPlayerEnv`] a `Game<2>`; implement those, not this. The split step
/// ([`Env::batch_player`]) is a single-agent environment's: a two-player game steps alone.
pub trait Game<const P: usize>: Send {
    /// Why a reset or step was refused.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Observation space of `player`.
    fn observation_space(&self, player: usize) -> BoxSpace;
    /// Action space of `player`.
    fn action_space(&self, player: usize) -> BoxSpace;
    /// Start an episode, writing every player's observation.
    fn reset_into(&mut self, seed: Option<u64>, obs: [&mut [f32]; P]) -> Result<(), Self::Error>;
    /// Apply every player's action, writing every next observation.
    fn step_into(
        &mut self,
        actions: [&[f32]; P],
        obs: [&mut [f32]; P],
    ) -> Result<GameStep<P>, Self::Error>;
    /// As [`Env::save_state`].
    fn save_state(&self) -> Option<Vec<u8>>;
    /// As [`Env::load_state`].
    fn load_state(&mut self, state: &[u8]) -> Result<(), String>;
    /// As [`Env::batch_player`].
    fn batch_player(&self) -> Option<BatchPlayer> {
        None
    }
    /// As [`Env::step_begin`].
    fn step_begin(
        &mut self,
        _actions: [&[f32]; P],
        _query: &mut [f32],
    ) -> Result<bool, Self::Error> {
        Ok(false)
    }
    /// As [`Env::step_finish`].
    fn step_finish(
        &mut self,
        actions: [&[f32]; P],
        _reply: Option<&[f32]>,
        obs: [&mut [f32]; P],
    ) -> Result<GameStep<P>, Self::Error> {
        self.step_into(actions, obs)
    }
}

impl<E: Env> Game<1> for E {
    type Error = E::Error;
    fn observation_space(&self, _player: usize) -> BoxSpace {
        Env::observation_space(self)
    }
    fn action_space(&self, _player: usize) -> BoxSpace {
        Env::action_space(self)
    }
    fn reset_into(&mut self, seed: Option<u64>, [obs]: [&mut [f32]; 1]) -> Result<(), E::Error> {
        Env::reset_into(self, seed, obs)
    }
    fn step_into(
        &mut self,
        [action]: [&[f32]; 1],
        [obs]: [&mut [f32]; 1],
    ) -> Result<GameStep<1>, E::Error> {
        let s = Env::step_into(self, action, obs)?;
        Ok(GameStep {
            rewards: [s.reward],
            terminated: s.terminated,
            truncated: s.truncated,
        })
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        Env::save_state(self)
    }
    fn load_state(&mut self, state: &[u8]) -> Result<(), String> {
        Env::load_state(self, state)
    }
    fn batch_player(&self) -> Option<BatchPlayer> {
        Env::batch_player(self)
    }
    fn step_begin(&mut self, [action]: [&[f32]; 1], query: &mut [f32]) -> Result<bool, E::Error> {
        Env::step_begin(self, action, query)
    }
    fn step_finish(
        &mut self,
        [action]: [&[f32]; 1],
        reply: Option<&[f32]>,
        [obs]: [&mut [f32]; 1],
    ) -> Result<GameStep<1>, E::Error> {
        let s = Env::step_finish(self, action, reply, obs)?;
        Ok(GameStep {
            rewards: [s.reward],
            terminated: s.terminated,
            truncated: s.truncated,
        })
    }
}

impl<E: TwoPlayerEnv> Game<2> for E {
    type Error = E::Error;
    fn observation_space(&self, player: usize) -> BoxSpace {
        TwoPlayerEnv::observation_space(self, player)
    }
    fn action_space(&self, player: usize) -> BoxSpace {
        TwoPlayerEnv::action_space(self, player)
    }
    fn reset_into(&mut self, seed: Option<u64>, obs: [&mut [f32]; 2]) -> Result<(), E::Error> {
        TwoPlayerEnv::reset_into(self, seed, obs)
    }
    fn step_into(
        &mut self,
        actions: [&[f32]; 2],
        obs: [&mut [f32]; 2],
    ) -> Result<GameStep<2>, E::Error> {
        TwoPlayerEnv::step_into(self, actions, obs)
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        TwoPlayerEnv::save_state(self)
    }
    fn load_state(&mut self, state: &[u8]) -> Result<(), String> {
        TwoPlayerEnv::load_state(self, state)
    }
}
