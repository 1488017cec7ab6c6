//! Result files of `design --out`, read back by `export --from`, `eval --controls` and
//! `design --from`, and the run description ([`RunSpec`]) that makes them reproduce themselves.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use crate::morph::NUM_PARAMS;
use crate::task::{ControlInit, Scenario};

/// The fields of a result file that the commands reading it use (the rest is ignored).
#[derive(Clone, Debug, Deserialize)]
pub struct ResultFile {
    /// Scenario name.
    pub scenario: String,
    /// Task features.
    pub task: Vec<f64>,
    /// Method name.
    pub method: String,
    /// The lowest loss of any episode.
    pub best_loss: f64,
    /// That episode's morphology.
    pub best_morph: [f64; NUM_PARAMS],
    /// That episode's controls.
    pub best_controls: Vec<f64>,
    /// How the run was made (absent in older result files).
    #[serde(default)]
    pub run: Option<RunSpec>,
    /// The names of its starts, for a run of two (`joint` or `joint-from-p1`, then
    /// `controls-only`).
    #[serde(default)]
    pub(crate) starts: Vec<StartName>,
}

/// The name of one start of a result file's run.
#[derive(Clone, Debug, Deserialize)]
pub(crate) struct StartName {
    /// `joint`, `joint-from-p1` or `controls-only`.
    pub name: String,
}

impl ResultFile {
    /// The schedule its starts show (`two-starts` or `cross`) for a file written before
    /// [`RunSpec::schedule`] existed; `None` for a run of one start.
    pub fn recorded_schedule(&self) -> Option<String> {
        self.starts.iter().find_map(|s| match s.name.as_str() {
            "joint" => Some(crate::train::TWO_STARTS.to_string()),
            "joint-from-p1" => Some(crate::train::CROSS.to_string()),
            _ => None,
        })
    }

    /// Reads a result file; the error names the file (and the line and column of a JSON error).
    pub fn read(path: &Path) -> anyhow::Result<ResultFile> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the result file {}", path.display()))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses result file text; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> anyhow::Result<ResultFile> {
        serde_json::from_str(text).map_err(|e| {
            anyhow::anyhow!(
                "{file} (line {}, column {}) is not a result file of `design --out`: {}",
                e.line(),
                e.column(),
                crate::one_line::json_error_message(&e)
            )
        })
    }
}

/// The scene a run used: its name, file (`None`: the scenario's embedded scene) and a hash of
/// its text.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneSpec {
    /// The scene's `name`.
    pub name: String,
    /// The `--scene` file (absolute; older result files hold the path as given); `None` for the
    /// embedded scene.
    pub file: Option<PathBuf>,
    /// The content hash of the scene text (64-bit FNV-1a, `fnv1a64:<16 hex digits>`).
    pub hash: String,
}

/// Everything a `design` run needs besides the scenario, task and method (which the result
/// file records at its top level): `design --from` re-runs it from this.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// The command line.
    pub command: String,
    /// The project version that wrote the file.
    pub version: String,
    /// The scene.
    pub scene: SceneSpec,
    /// The control start: `zeros`, `uniform:SEED` or a controls file.
    pub controls: String,
    /// The `--seed` (the control start unless `--controls` was given).
    pub seed: u64,
    /// The L-BFGS-B iteration cap.
    pub max_iter: usize,
    /// The `--init-morph`, if given.
    pub init_morph: Option<[f64; NUM_PARAMS]>,
    /// The `--model` file, if given, absolute (`None`: the bundled model, for the task2morph
    /// methods).
    pub model_file: Option<PathBuf>,
    /// The `--object` mesh, if given (absolute; older result files hold the path as given).
    #[serde(default)]
    pub object_file: Option<PathBuf>,
    /// The content hash of the `--object` mesh (absent in older result files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object_hash: Option<String>,
    /// The schedule of a run of two starts (`two-starts` or `cross`; absent for one start and
    /// in older result files, whose starts' names tell it: [`ResultFile::recorded_schedule`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<String>,
}

/// The files a result file's run used, found again: each recorded path resolved (an absolute one
/// as it is, a relative one against the result file's directory, else the working directory)
/// and the scene and object checked against their recorded hashes.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedFiles {
    /// The `--scene` file (`None`: the embedded scene).
    pub scene: Option<PathBuf>,
    /// The `--object` mesh.
    pub object: Option<PathBuf>,
    /// The `--model` file.
    pub model: Option<PathBuf>,
    /// The control start (`zeros`, `uniform:SEED` or a controls file, resolved).
    pub controls: String,
}

impl RunSpec {
    /// The files the run of the result file `result` used (its scenario `scenario`), found
    /// again; an error names `result` and the file that is missing or changed.
    pub fn recorded_files(
        &self,
        scenario: Scenario,
        result: &Path,
    ) -> anyhow::Result<RecordedFiles> {
        let find = |what: &str, p: &Path| -> anyhow::Result<PathBuf> {
            let found = recorded_path(result, p);
            anyhow::ensure!(
                found.exists(),
                "the {what} {} that {} records is missing",
                p.display(),
                result.display()
            );
            Ok(found)
        };
        let scene = self
            .scene
            .file
            .as_deref()
            .map(|p| find("scene file", p))
            .transpose()?;
        let now = scene_spec(scenario, scene.as_deref())?;
        if now.hash != self.scene.hash {
            let which = scene.as_ref().map_or_else(
                || format!("the embedded {} scene", scenario.name()),
                |f| format!("the scene file {}", f.display()),
            );
            anyhow::bail!(
                "{which} changed since {} was written (hash {} now, {} then)",
                result.display(),
                now.hash,
                self.scene.hash
            );
        }
        let object = self
            .object_file
            .as_deref()
            .map(|p| find("object file", p))
            .transpose()?;
        if let (Some(obj), Some(then)) = (&object, &self.object_hash) {
            let now = file_hash(obj)?;
            anyhow::ensure!(
                &now == then,
                "the object file {} changed since {} was written (hash {now} now, {then} then)",
                obj.display(),
                result.display()
            );
        }
        let model = self
            .model_file
            .as_deref()
            .map(|p| find("model file", p))
            .transpose()?;
        let controls = match self.controls.parse::<ControlInit>()? {
            ControlInit::File(p) => find("controls file", &p)?.display().to_string(),
            _ => self.controls.clone(),
        };
        Ok(RecordedFiles {
            scene,
            object,
            model,
            controls,
        })
    }
}

/// A path recorded in the result file `result`, to open: an absolute one as it is; a relative
/// one (older result files recorded paths as given) relative to the result file's directory,
/// or, when nothing is there, to the working directory (where the older run was made).
pub(crate) fn recorded_path(result: &Path, recorded: &Path) -> PathBuf {
    if recorded.is_absolute() {
        return recorded.to_path_buf();
    }
    let beside = result
        .parent()
        .unwrap_or_else(|| Path::new(""))
        .join(recorded);
    if beside.exists() || !recorded.exists() {
        beside
    } else {
        recorded.to_path_buf()
    }
}

/// `path` made absolute (against the working directory) for a result file to record, so that
/// it is found again from elsewhere.
pub(crate) fn absolute(path: &Path) -> anyhow::Result<PathBuf> {
    std::path::absolute(path).with_context(|| format!("the path {}", path.display()))
}

/// [`content_hash`] of the file at `path`.
pub(crate) fn file_hash(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(content_hash(&bytes))
}

/// A control start as its command-line spelling.
pub(crate) fn control_spec(c: &ControlInit) -> String {
    match c {
        ControlInit::Zeros => "zeros".to_string(),
        ControlInit::Uniform(seed) => format!("uniform:{seed}"),
        ControlInit::File(p) => p.display().to_string(),
    }
}

/// A control start as a result file records it: [`control_spec`] with a controls file's path
/// made absolute.
pub(crate) fn recorded_control_spec(c: &ControlInit) -> anyhow::Result<String> {
    Ok(match c {
        ControlInit::File(p) => absolute(p)?.display().to_string(),
        other => control_spec(other),
    })
}

pub(crate) use crate::fs::content_hash;

/// The scene of a run of `scenario` with `--scene file` (or the embedded scene); the file's
/// path is recorded absolute.
pub(crate) fn scene_spec(scenario: Scenario, file: Option<&Path>) -> anyhow::Result<SceneSpec> {
    let text = match file {
        Some(p) => std::fs::read_to_string(p)
            .with_context(|| format!("reading the scene file {}", p.display()))?,
        None => scenario.scene_text().to_string(),
    };
    let scene = match file {
        Some(p) => scenario.load_scene(p)?,
        None => scenario.scene()?,
    };
    Ok(SceneSpec {
        name: scene.name,
        file: file.map(absolute).transpose()?,
        hash: content_hash(text.as_bytes()),
    })
}

/// The command line of this process as a person types it: `task2morph` (whatever the path or
/// name of the binary that ran) and the arguments, those with spaces quoted.
pub(crate) fn command_line() -> String {
    std::iter::once("task2morph".to_string())
        .chain(
            std::env::args()
                .skip(1)
                .map(|a| if a.contains(' ') { format!("{a:?}") } else { a }),
        )
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_hash_is_fnv1a() {
        // FNV-1a 64 test vectors.
        assert_eq!(content_hash(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "fnv1a64:af63dc4c8601ec8c");
    }

    #[test]
    fn control_specs_parse_back() {
        for c in [
            ControlInit::Zeros,
            ControlInit::Uniform(7),
            ControlInit::File("c.json".into()),
        ] {
            assert_eq!(control_spec(&c).parse::<ControlInit>().unwrap(), c);
        }
    }
}
