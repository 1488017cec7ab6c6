//! Errors of the studio.

use crate::morph::MorphError;

/// Why the studio could not start or update.
#[derive(Debug, thiserror::Error)]
pub enum StudioError {
    /// The finger library or a design could not be built.
    #[error("morphology: {0}")]
    Morph(#[from] MorphError),
    /// A task could not be built (bad features, scene).
    #[error("task: {0}")]
    Task(String),
    /// The native window could not be opened.
    #[error("cannot open the studio window: {0}")]
    Window(String),
}
