//! Errors of the morphology pipeline.

use std::path::PathBuf;

/// Everything that can go wrong while loading, checking, deforming or exporting finger geometry.
///
/// Every variant names the file, component or parameter at fault.
#[derive(Debug, thiserror::Error)]
pub enum MorphError {
    /// A file could not be read or written.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An OBJ file could not be parsed by tobj.
    #[error("cannot load OBJ {path}: {message}")]
    Obj {
        /// The OBJ file (or `<embedded>/name`).
        path: PathBuf,
        /// What tobj reported.
        message: String,
    },
    /// A mesh is not usable: empty, indices out of range, degenerate, or not closed/oriented.
    #[error("invalid mesh {name}: {reason}")]
    InvalidMesh {
        /// Mesh (component or file) name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A cage or contact text file is malformed.
    #[error("malformed file {path} (line {line}): {reason}")]
    Parse {
        /// The file concerned.
        path: PathBuf,
        /// 1-based line number (0 when the problem is the file as a whole).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A mesh vertex lies outside its rest cage.
    #[error("component {component}: vertex {vertex} at {position:?} lies outside its cage")]
    OutsideCage {
        /// Component name.
        component: String,
        /// Index of the first offending vertex.
        vertex: usize,
        /// Its position.
        position: [f64; 3],
    },
    /// A design parameter is non-finite or outside its bounds.
    #[error("design parameter P{index} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Index 0..8 of the parameter.
        index: usize,
        /// Its value.
        value: f64,
        /// Why it is rejected (non-finite, or the bounds it violates).
        reason: String,
    },
    /// A component read from a user's files is unusable (the mesh is open, outside its cage,
    /// ...): names the component and its mesh file.
    #[error("component {component} ({path}): {source}")]
    Component {
        /// Component name.
        component: String,
        /// Its mesh file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: Box<MorphError>,
    },
    /// A component required by the finger is missing from the library.
    #[error("component {0} is missing from the library")]
    MissingComponent(String),
}

impl MorphError {
    // build an Io error for a path.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        MorphError::Io {
            path: path.into(),
            source,
        }
    }
}
