//! Errors of scenarios, episodes and co-design runs.

use std::path::PathBuf;

use crate::morph::MorphError;
use crate::sim::SimError;

/// Everything that can go wrong while loading a scene, building a task, running an episode or
/// a co-design run. Every variant names the file, line, feature or value at fault.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// A file could not be read or written.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A scene file is malformed (syntax, unknown field, bad value).
    #[error("malformed scene file {file} (line {line}, column {column}): {reason}")]
    Scene {
        /// The file (or `<embedded>/name.ron`).
        file: String,
        /// 1-based line (0 when the file as a whole is at fault).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// No scenario of that name.
    #[error("unknown scenario {0:?} (known: {1})")]
    UnknownScenario(String, String),
    /// A task feature vector has the wrong length.
    #[error("scenario {scenario} takes {expected} task features ({names}), got {found}")]
    FeatureCount {
        /// Scenario name.
        scenario: &'static str,
        /// Expected count.
        expected: usize,
        /// Their names.
        names: String,
        /// Number given.
        found: usize,
    },
    /// A task feature is NaN, infinite or outside its range.
    #[error("task feature {name} = {value} is invalid: {reason}")]
    Feature {
        /// Feature name.
        name: String,
        /// Its value.
        value: f64,
        /// What is wrong.
        reason: String,
    },
    /// A user's object mesh is refused (open, flipped, not convex, no faces).
    #[error("object mesh {path}: {reason}")]
    Object {
        /// The OBJ file.
        path: PathBuf,
        /// What is wrong (with the line where there is one).
        reason: String,
    },
    /// A control vector is malformed (length, non-finite entry).
    #[error("invalid controls: {0}")]
    Controls(String),
    /// An invalid option or argument.
    #[error("invalid argument: {0}")]
    Invalid(String),
    /// A scene object's convex hull could not be built.
    #[error("invalid argument: object {object:?}: {source}")]
    ObjectHull {
        /// The object's name in the scene.
        object: String,
        /// Why the hull failed.
        #[source]
        source: SimError,
    },
    /// The morphology pipeline failed (invalid P, ...).
    #[error(transparent)]
    Morph(#[from] MorphError),
    /// The simulation failed.
    #[error("simulation failed: {0}")]
    Sim(#[from] SimError),
}
