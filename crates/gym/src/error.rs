//! What the runner refuses, naming the step and the copy.

/// Errors of a [`crate::VecGame`].
#[derive(Debug, thiserror::Error)]
pub enum GymError {
    /// The copies disagree on their spaces, or there are none.
    #[error("space mismatch: {0}")]
    Space(String),
    /// An environment returned a NaN or infinite observation; it was not passed on.
    #[error(
        "env {env} returned a non-finite observation at step {step} (component {index} = {value}); \
         training stopped before it reached the networks"
    )]
    NonFiniteObservation {
        /// Vectorised step index (0-based, counted since the vector started).
        step: u64,
        /// Index of the environment in the vector.
        env: usize,
        /// Offending component of the observation.
        index: usize,
        /// Its value.
        value: f32,
    },
    /// An environment returned a NaN or infinite reward; it was not passed on.
    #[error(
        "env {env} returned a non-finite reward {value} at step {step}; training stopped before it \
         reached the networks"
    )]
    NonFiniteReward {
        /// Vectorised step index (0-based, counted since the vector started).
        step: u64,
        /// Index of the environment in the vector.
        env: usize,
        /// The reward.
        value: f32,
    },
    /// An environment refused a reset or a step.
    #[error("env {env} failed at step {step}: {source}")]
    Env {
        /// Vectorised step index.
        step: u64,
        /// Index of the environment in the vector.
        env: usize,
        /// The environment's own error (downcast it to recover its kind).
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}
