//! Errors the binary reports: a usage error (bad input, exit code 2) names the argument and
//! changes nothing; anything else is a run-time failure (exit code 1).

use std::fmt;

/// Bad input from the command line or a file it names.
#[derive(Debug)]
pub struct UsageError(pub String);

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Return early with a usage error built like `format!`.
#[macro_export]
macro_rules! usage {
    ($($t:tt)*) => {
        return Err(anyhow::Error::new($crate::error::UsageError(format!($($t)*))))
    };
}
