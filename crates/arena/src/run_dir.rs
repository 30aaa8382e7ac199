//! Files of a run directory.

use anyhow::{Context, Result};
use std::path::Path;

/// Write `bytes` to `path` atomically ([`rl::files::write_atomic`]): a kill mid-write never
/// leaves a truncated file. The error names the file.
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    rl::files::write_atomic(path, bytes.as_ref())
        .with_context(|| format!("cannot write {}", path.display()))
}
