//! Errors of the task-to-morphology network and its model files.

use std::path::PathBuf;

/// Everything that can go wrong building, evaluating, loading or saving a network.
#[derive(Debug, thiserror::Error)]
pub enum NetError {
    /// A model file could not be read or written.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A model file is malformed or does not fit (scenario, version, shapes, values).
    #[error("model file {file}: {reason}")]
    ModelFile {
        /// The file (or `<embedded>/assets/models/NAME`).
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// The input of a prediction is unusable (length, non-finite value).
    #[error("network input: {0}")]
    Input(String),
    /// An invalid network shape or training setting.
    #[error("invalid network setting: {0}")]
    Invalid(String),
}
