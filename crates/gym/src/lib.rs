//! # windarena-gym: the environment contract and the vectorised runner
//!
//! The crate below both the wind-farm game (`env`) and the learner (`rl`), so that each speaks
//! one contract without knowing the other:
//!
//! - [`Env`]: a single-agent environment (Gymnasium's `reset`/`step`), observations written into
//!   caller-provided buffers so a step allocates nothing; [`Step`] is its reward and flags.
//! - [`TwoPlayerEnv`]: two agents acting at once on one environment (PettingZoo's parallel
//!   API with two agents), e.g. protagonist and adversary.
//! - [`VecGame`]: the one vectorised runner, N copies stepped with rayon with same-step
//!   autoreset and final observations for truncation bootstrapping; [`VecEnv`] and
//!   [`VecTwoPlayerEnv`] are its single-agent and two-player forms.
//! - [`BatchActor`]: a player outside the environments that the runner calls once per step
//!   for every copy waiting on it ([`Env::batch_player`]), e.g. a Python controller.
//! - [`RngState`]: where a ChaCha8 stream stands, as every snapshot and checkpoint stores it.
//!
//! Determinism: each copy owns its random streams (copy i is reset with `seed + i` once), so
//! results do not depend on the number of threads.

#![warn(missing_docs)]

pub mod contract;
pub mod error;
pub mod rng;
pub mod space;
pub mod vector;

pub use contract::{
    BatchActor, BatchPlayer, Env, Game, GameStep, Step, TwoPlayerEnv, TwoPlayerStep,
};
pub use error::GymError;
pub use rng::RngState;
pub use space::BoxSpace;
pub use vector::{EpisodeRecord, VecEnv, VecGame, VecSnapshot, VecTwoPlayerEnv};
