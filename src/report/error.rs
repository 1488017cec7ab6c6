//! Errors of the report module.

use std::path::PathBuf;

use thiserror::Error;

/// An error while building or writing a report.
#[derive(Debug, Error)]
pub enum ReportError {
    /// There is nothing to report (no episode was logged).
    #[error("the episode log is empty: no episode ran")]
    Empty,
    /// An episode's loss terms do not match the scenario's.
    #[error("episode {episode}: expected loss terms {expected:?}, got {got:?}")]
    Terms {
        /// Episode index.
        episode: usize,
        /// The scenario's term names.
        expected: Vec<&'static str>,
        /// The episode's term names.
        got: Vec<&'static str>,
    },
    /// Drawing or encoding the plot failed.
    #[error("drawing the loss plot: {0}")]
    Draw(String),
    /// Encoding or writing a file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
