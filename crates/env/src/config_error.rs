//! [`ConfigError`]: an invalid setting, shared by every part of the environment that checks
//! one (the configuration, the observation scale, the error models), in a module of its own so
//! that those parts need not import each other for it.

/// An invalid setting, with its key (e.g. `errors.ws.bias`) and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid `{key}`: {message}")]
pub struct ConfigError {
    /// The key as written in the configuration file.
    pub key: String,
    /// What is wrong and what would be accepted.
    pub message: String,
}

impl ConfigError {
    /// An error for `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}
