//! Errors of training runs and experiments.

use std::path::PathBuf;

use crate::net::NetError;
use crate::report::ReportError;
use crate::task::TaskError;

/// Everything that can go wrong in a training run or an experiment.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A task, episode or co-design run failed.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// The network failed (a bad model file, a bad input).
    #[error(transparent)]
    Net(#[from] NetError),
    /// A report (CSV, PNG) could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A file could not be read or written.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A checkpoint or shard file is malformed or belongs to another run.
    #[error("{file}: {reason}")]
    File {
        /// The file.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// A result, summary or checkpoint could not be serialised.
    #[error("serialising {what}: {source}")]
    Serialise {
        /// What was being written.
        what: &'static str,
        /// The serialiser's error.
        #[source]
        source: serde_json::Error,
    },
    /// An invalid setting (the same prefix as [`TaskError::Invalid`]).
    #[error("invalid argument: {0}")]
    Invalid(String),
}

impl TrainError {
    // an Io error on `path`.
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> TrainError {
        TrainError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
