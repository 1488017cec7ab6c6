//! Errors of the recording module.

use thiserror::Error;

/// An error while creating, writing or flushing a recording.
#[derive(Debug, Error)]
pub enum RecordError {
    /// Rerun could not create the stream or log data.
    #[error("rerun: {0}")]
    Stream(#[from] rerun::RecordingStreamError),
    /// Flushing the stream to its sink failed.
    #[error("rerun flush: {0}")]
    Flush(String),
    /// Encoding a blueprint file failed.
    #[error("encoding {path}: {message}")]
    Encode {
        /// The file being written.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file involved.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Nothing listens at a viewer address.
    #[error("no Rerun viewer listening at {addr}: {reason}")]
    NoViewer {
        /// The address as given.
        addr: String,
        /// Why the connection failed.
        reason: String,
    },
    /// The recording file exists and replacing it was not asked for.
    #[error("{path} already exists: choose another file (`--force` replaces it)")]
    Exists {
        /// The file.
        path: String,
    },
    /// The task's rollout or design could not be rebuilt for the record.
    #[error("invalid record: {0}")]
    Task(#[from] crate::task::TaskError),
    /// The finger's meshes could not be built for the record.
    #[error("invalid record: {0}")]
    Morph(#[from] crate::morph::MorphError),
    /// The data handed to the recorder is inconsistent.
    #[error("invalid record: {0}")]
    Invalid(String),
}
