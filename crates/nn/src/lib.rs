//! windarena-nn: the neural-network core under windarena's learner, written by hand on
//! `matrixmultiply` (measured 5–7× faster than candle, burn or PyTorch at these sizes,
//! docs/decisions.md#hand-written-mlp-on-matrixmultiply). It knows nothing of reinforcement
//! learning or wind farms and depends on no other windarena crate; `windarena-rl` builds PPO on
//! it and re-exports every module under the same name (`rl::mlp`, `rl::gru`, …).
//!
//! - [`mlp`]: a tanh MLP with a linear head ([`Mlp`]); forward, backward ([`Grads`]) and the
//!   input gradient, strided GEMMs, GEMV at batch 1, hand-written thin heads; an f64 reference
//!   forward pass.
//! - [`gru`]: a GRU layer (PyTorch's gates) with backpropagation through time over episode
//!   resets.
//! - [`simd`]: the element-wise and thin-matrix loops, with AVX2 chosen at run time and the
//!   same bits either way.
//! - [`tanh`]: a vectorisable rational `tanh` ([`tanh_fast`]).
//! - [`init`]: standard normal samples and orthogonal initialisation from a seeded ChaCha8.
//! - [`adam`]: PyTorch's Adam ([`Adam`]).
//!
//! The modules form a DAG: `tanh` ← `simd` ← `mlp`, `gru`, `adam`; `init` ← `mlp`, `gru`.

#![warn(missing_docs)]

pub mod adam;
pub mod gru;
pub mod init;
pub mod mlp;
pub mod simd;
pub mod tanh;

pub use adam::{Adam, AdamConfig};
pub use gru::{Gru, GruWorkspace};
pub use mlp::{Grads, Mlp, MlpWorkspace};
pub use tanh::tanh_fast;
