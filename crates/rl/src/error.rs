//! The crate's error type: every failure says what went wrong and where.

use std::path::PathBuf;

/// Errors from configuring, training, checkpointing or loading a PPO learner.
#[derive(Debug, thiserror::Error)]
pub enum RlError {
    /// A hyper-parameter is out of range; `field` is its name in [`crate::PpoConfig`].
    #[error("invalid PPO config: `{field}` {reason}")]
    Config {
        /// Name of the offending field.
        field: &'static str,
        /// What is wrong with it, and what would be valid.
        reason: String,
    },
    /// The vector of environments refused a step: a non-finite observation or reward (training
    /// stopped before it reached the networks), a refused reset or step, or unequal spaces.
    #[error(transparent)]
    Env(#[from] gym::GymError),
    /// The loss or gradient became non-finite during an update (the weights were left untouched).
    #[error(
        "non-finite loss or gradient in update {update} (epoch {epoch}); weights left unchanged"
    )]
    NonFiniteLoss {
        /// 1-based update index.
        update: u64,
        /// 0-based epoch within the update.
        epoch: usize,
    },
    /// The environments do not agree with the learner on observation/action spaces.
    #[error("space mismatch: {0}")]
    Space(String),
    /// A checkpoint was written for a different architecture, space or format.
    #[error(
        "checkpoint {path} does not match: {what} (checkpoint has {found}, expected {expected})"
    )]
    CheckpointMismatch {
        /// The checkpoint's path stem.
        path: PathBuf,
        /// Which property differs.
        what: &'static str,
        /// Value expected by the caller.
        expected: String,
        /// Value found in the checkpoint.
        found: String,
    },
    /// A checkpoint file is truncated, corrupt or inconsistent; nothing was loaded.
    #[error("checkpoint {path} is corrupt or incomplete: {reason}")]
    CorruptCheckpoint {
        /// The offending file.
        path: PathBuf,
        /// What failed to parse or check.
        reason: String,
    },
    /// A model from another library cannot be imported (`path`: the model; `what`: why).
    #[error("{path}: {what}")]
    Import {
        /// The model's file.
        path: PathBuf,
        /// What cannot be imported, or what is wrong with the file.
        what: String,
    },
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Result alias for this crate.
pub type Result<T, E = RlError> = std::result::Result<T, E>;

pub(crate) fn config_err(field: &'static str, reason: impl Into<String>) -> RlError {
    RlError::Config {
        field,
        reason: reason.into(),
    }
}
