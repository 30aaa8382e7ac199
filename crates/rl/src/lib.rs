//! # windarena-rl: PPO for any environment
//!
//! Proximal Policy Optimisation with Stable-Baselines3's semantics and defaults, written so each
//! step can be read next to its equation (CleanRL-style). It knows nothing of wind farms: any
//! environment behind the narrow [`Env`] trait (f32 slices in and out) can be learned.
//!
//! - [`Mlp`], [`gru`], [`Adam`]: the networks and the optimiser, from `windarena-nn` (the
//!   hand-written core on `matrixmultiply`), re-exported under the same module names.
//! - [`policy`]: diagonal Gaussian with a state-independent log-std.
//! - [`RolloutBuffer`], [`compute_gae`]: rollouts and GAE(γ, λ) with truncation bootstrapping.
//! - [`sa_ppo`]: SA-PPO's state-adversarial smoothness regulariser, a term any update can carry.
//! - [`PpoLearner`]: the clipped-surrogate update; [`PpoTrainer`] runs it on a [`VecEnv`]
//!   (`gym`'s runner).
//! - [`recurrent`]: an actor with memory (observation → GRU → actor MLP), switched on by
//!   [`PpoConfig::recurrent`]; the critic stays feed-forward.
//! - [`TwoPlayerEnv`], [`SelfPlayTrainer`]: two learners on one shared rollout (Self-Play).
//! - [`checkpoint`]: safetensors + JSON, atomic, exact resume; [`FrozenPolicy`] for inference.
//! - [`files`] (atomic writes, the content hash) and [`seed`] (SplitMix64 seed derivation): the
//!   one home of each for every crate above.
//! - [`sb3`]: a Stable-Baselines3 PPO `MlpPolicy` `.zip` imported as a [`FrozenPolicy`].
//! - [`mod@bench`]: the micro-benchmarks behind `windarena bench`.
//!
//! ## Example
//!
//! ```
//! use rl::{tasks::Pendulum, PpoConfig, PpoTrainer};
//!
//! let config = PpoConfig { n_steps: 64, batch_size: 64, n_epochs: 2, seed: 1, ..Default::default() };
//! let envs = (0..2).map(|_| Pendulum::new()).collect();
//! let mut trainer = PpoTrainer::new(config, envs)?;
//! let logs = trainer.train(256, |log| eprintln!("update {}: kl {:.4}", log.stats.update, log.stats.approx_kl))?;
//! assert_eq!(logs.len(), 2);
//! # Ok::<(), rl::RlError>(())
//! ```
//!
//! ## Plugging in an environment
//!
//! Implement [`Env`] (or [`TwoPlayerEnv`] for protagonist + adversary), the contract of the
//! `gym` crate re-exported here: name your error type, report the observation and action
//! [`BoxSpace`]s, write observations into the slice `reset_into`/`step_into` are given, return
//! a [`Step`] (reward, `terminated`, `truncated`). Own your RNG and reseed it when `reset_into`
//! gets `Some(seed)`; the vector gives env `i` seed `seed + i` once and `None` afterwards. Optionally
//! implement `save_state`/`load_state` so trainer checkpoints resume bit-identically.
//! Evaluate a trained agent with [`FrozenPolicy::load`] and [`FrozenPolicy::act`] (deterministic,
//! clipped mean action).
//!
//! Determinism: a run is a pure function of the config (seed included) and the environments;
//! the number of rayon threads does not matter. Non-finite observations or rewards stop training
//! with [`gym::GymError::NonFiniteObservation`] / [`gym::GymError::NonFiniteReward`] (inside
//! [`RlError::Env`]) naming step and env.

#![warn(missing_docs)]

pub mod bench;
pub mod buffer;
pub mod checkpoint;
pub mod config;
pub mod error;
pub mod files;
pub mod frozen;
pub mod gae;
pub mod policy;
pub mod ppo;
pub mod recurrent;
mod recurrent_core;
pub mod sa_ppo;
pub mod sb3;
pub mod seed;
pub mod self_play;
pub mod tasks;
pub mod trainer;

/// The networks, their kernels and the optimiser (`windarena-nn`), under the module names
/// they had here.
pub use nn::{adam, gru, init, mlp, simd, tanh};

pub use adam::{Adam, AdamConfig};
pub use buffer::RolloutBuffer;
pub use checkpoint::Checkpoint;
pub use config::{PpoConfig, RecurrentConfig};
pub use error::{Result, RlError};
pub use frozen::FrozenPolicy;
pub use gae::compute_gae;
pub use gym::{
    BoxSpace, Env, EpisodeRecord, Step, TwoPlayerEnv, TwoPlayerStep, VecEnv, VecTwoPlayerEnv,
};
pub use mlp::{Grads, Mlp, MlpWorkspace};
pub use ppo::{Minibatch, MinibatchStats, PpoLearner, UpdateStats};
pub use recurrent::SequenceMinibatch;
pub use sa_ppo::SaPpoConfig;
pub use self_play::{SelfPlayLog, SelfPlayTrainer};
pub use tanh::tanh_fast;
pub use trainer::{PpoTrainer, UpdateLog};
