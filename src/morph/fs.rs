//! Atomic file writes (the crate's [`crate::fs::write_atomic`] with a [`MorphError`]).

use std::path::Path;

use super::MorphError;

/// Writes `bytes` to `path` atomically (see [`crate::fs::write_atomic`]); missing parent
/// directories are created.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MorphError> {
    crate::fs::write_atomic(path, bytes).map_err(|e| MorphError::io(path, e))
}
