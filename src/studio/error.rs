//! Errors of the studio.

use std::path::PathBuf;

use crate::morph::MorphError;

/// Why the studio could not start or update.
#[derive(Debug, thiserror::Error)]
pub enum StudioError {
    /// The finger library or a design could not be built.
    #[error("morphology: {0}")]
    Morph(#[from] MorphError),
    /// A task could not be built (bad features, scene).
    #[error("task: {0}")]
    Task(#[from] crate::task::TaskError),
    /// A session recording could not be started or written (`studio --record`, "Record
    /// session").
    #[error("session recording: {0}")]
    Recording(#[from] crate::record::RecordError),
    /// The native window could not be opened.
    #[error("cannot open the studio window: {0}")]
    Window(String),
    /// A result file could not be read.
    #[error("cannot read the result file {}: {source}", path.display())]
    ReadResult {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A result file is not the JSON of a result.
    #[error("{} is not a result file of `design --out` or the studio ({reason})", path.display())]
    ParseResult {
        /// The file.
        path: PathBuf,
        /// Where and why, on one line.
        reason: String,
        /// The parser's error.
        #[source]
        source: serde_json::Error,
    },
    /// A result file does not fit the studio (unknown scenario, features out of range, controls
    /// or design that do not fit its task).
    #[error("the result file {}: {reason}", path.display())]
    ResultMismatch {
        /// The file.
        path: PathBuf,
        /// What does not fit.
        reason: String,
    },
    /// A rollout video could not be made (the rollout failed, or a size out of range).
    #[error("video {}: {reason}", path.display())]
    Video {
        /// The video file.
        path: PathBuf,
        /// Why, on one line.
        reason: String,
    },
    /// A rollout video could not be encoded or written.
    #[error("cannot write the video {}: {source}", path.display())]
    WriteVideo {
        /// The video file.
        path: PathBuf,
        /// The encoder's or the file system's error.
        #[source]
        source: gif::EncodingError,
    },
}
