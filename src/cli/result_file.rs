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
}

impl ResultFile {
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
    /// The `--scene` file, as given; `None` for the embedded scene.
    pub file: Option<PathBuf>,
    /// [`content_hash`] of the scene text.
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
    /// The `--model` file, if given (`None`: the bundled model, for the task2morph methods).
    pub model_file: Option<PathBuf>,
    /// The `--object` mesh, if given.
    #[serde(default)]
    pub object_file: Option<PathBuf>,
}

/// A control start as its command-line spelling.
pub fn control_spec(c: &ControlInit) -> String {
    match c {
        ControlInit::Zeros => "zeros".to_string(),
        ControlInit::Uniform(seed) => format!("uniform:{seed}"),
        ControlInit::File(p) => p.display().to_string(),
    }
}

/// A content hash of `bytes` (64-bit FNV-1a), as `fnv1a64:<16 hex digits>`.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// The scene of a run of `scenario` with `--scene file` (or the embedded scene).
pub fn scene_spec(scenario: Scenario, file: Option<&Path>) -> anyhow::Result<SceneSpec> {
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
        file: file.map(Path::to_path_buf),
        hash: content_hash(text.as_bytes()),
    })
}

/// The command line of this process, arguments with spaces quoted.
pub fn command_line() -> String {
    std::env::args()
        .map(|a| if a.contains(' ') { format!("{a:?}") } else { a })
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
