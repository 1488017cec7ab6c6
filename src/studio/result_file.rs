//! The result file as the studio writes it ("Save result JSON": the co-design result and, under
//! `studio`, the version and the object file of the run) and reads it back ("Reopen result",
//! `task2morph studio --from`): a studio file or a `design --out` file (whose `run` holds the
//! same two). Only the fields a reopened result shows are read; the rest is ignored.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::StudioError;
use crate::morph::NUM_PARAMS;
use crate::task::{CodesignResult, Scenario, Task};

/// The version of this studio, as result files record it.
pub(crate) const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Where a result came from: the version that wrote it and the object file of its run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultOrigin {
    /// The project version that wrote the file.
    pub version: String,
    /// The OBJ file in place of the scenario's movable object, if one was loaded.
    #[serde(default)]
    pub object_file: Option<PathBuf>,
}

/// A result file read back: what the studio restores from it.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct SavedResult {
    /// Scenario name.
    pub scenario: String,
    /// Task features.
    pub task: Vec<f64>,
    /// Method name.
    pub method: String,
    /// The lowest loss of any episode.
    pub best_loss: f64,
    /// Index of that episode.
    pub best_episode: usize,
    /// That episode's morphology.
    pub best_morph: [f64; NUM_PARAMS],
    /// That episode's controls.
    pub best_controls: Vec<f64>,
    /// Loss of every episode, in order.
    pub episode_losses: Vec<f64>,
    /// L-BFGS-B iterations.
    #[serde(default)]
    pub iterations: usize,
    /// Why the optimiser stopped, as a sentence.
    #[serde(default)]
    pub stop_message: String,
    /// A `design --out` file's run (its version and object file).
    #[serde(default)]
    run: Option<ResultOrigin>,
    /// A studio file's origin.
    #[serde(default)]
    studio: Option<ResultOrigin>,
}

impl SavedResult {
    /// Reads the result file `path`; a missing file, bad JSON (with its line and column) or an
    /// unknown scenario is an error naming the file.
    pub fn read(path: &Path) -> Result<Self, StudioError> {
        let text = std::fs::read_to_string(path).map_err(|source| StudioError::ReadResult {
            path: path.to_owned(),
            source,
        })?;
        let r: Self = serde_json::from_str(&text).map_err(|source| StudioError::ParseResult {
            path: path.to_owned(),
            reason: crate::one_line::json_error_reason(&source),
            source,
        })?;
        r.scenario_of(path)?;
        Ok(r)
    }

    /// The scenario the result is of; an unknown name is an error naming `path`.
    pub fn scenario_of(&self, path: &Path) -> Result<Scenario, StudioError> {
        Scenario::from_name(&self.scenario).map_err(|e| StudioError::ResultMismatch {
            path: path.to_owned(),
            reason: e.to_string(),
        })
    }

    // its task built, its controls and design checked against it.
    /// The result's task (its features checked against the scenario's ranges), once its best
    /// controls and design fit it; what does not fit is an error naming `path`.
    pub fn checked_task(&self, path: &Path) -> Result<Task, StudioError> {
        let mismatch = |reason: String| StudioError::ResultMismatch {
            path: path.to_owned(),
            reason,
        };
        let scenario = self.scenario_of(path)?;
        let task = Task::new(scenario, &self.task).map_err(|e| mismatch(e.to_string()))?;
        if self.best_controls.len() != task.control_dim() {
            return Err(mismatch(format!(
                "{} best controls, its {scenario} task has {}",
                self.best_controls.len(),
                task.control_dim()
            )));
        }
        (task.bounds.check(&self.best_morph)).map_err(|e| mismatch(format!("best_morph: {e}")))?;
        Ok(task)
    }

    /// Where the result came from (`None` for a file that does not say: an older version's).
    pub fn origin(&self) -> Option<&ResultOrigin> {
        self.studio.as_ref().or(self.run.as_ref())
    }

    /// The OBJ file of the run, if it had one.
    pub fn object_file(&self) -> Option<&Path> {
        self.origin().and_then(|o| o.object_file.as_deref())
    }

    /// A note when another version (or an older one that did not record it) wrote the file:
    /// its best rollout is replayed by this version's simulator.
    pub fn version_note(&self) -> Option<String> {
        match self.origin() {
            Some(o) if o.version == VERSION => None,
            Some(o) => Some(format!(
                "written by task2morph {}, replayed by {VERSION}",
                o.version
            )),
            None => Some(format!(
                "written by an older task2morph, replayed by {VERSION}"
            )),
        }
    }
}

// the result and, under `studio`, where it came from.
#[derive(Serialize)]
struct StudioResultOut<'a> {
    #[serde(flatten)]
    result: &'a CodesignResult,
    studio: ResultOrigin,
}

/// The text "Save result JSON" writes: `result` and, under `studio`, this version and the run's
/// object file `object`.
pub fn result_json(result: &CodesignResult, object: Option<&Path>) -> serde_json::Result<String> {
    serde_json::to_string_pretty(&StudioResultOut {
        result,
        studio: ResultOrigin {
            version: VERSION.to_string(),
            object_file: object.map(Path::to_path_buf),
        },
    })
}
