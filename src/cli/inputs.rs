//! The inputs several subcommands share, parsed in one place: the morphology P (`--morph`) and
//! the task (`--scenario`, `--task`, `--scene`).

use std::path::PathBuf;

use crate::morph::NUM_PARAMS;
use crate::task::{Scenario, Task};

/// Parses `--morph` (or `--init-morph`): exactly [`NUM_PARAMS`] values.
pub fn parse_morph(v: &[f64]) -> anyhow::Result<[f64; NUM_PARAMS]> {
    v.try_into()
        .map_err(|_| anyhow::anyhow!("--morph needs {NUM_PARAMS} values, got {}", v.len()))
}

/// Builds the task of `--scenario`, `--task` and `--scene`.
pub fn load_task(
    scenario: &str,
    task: &Option<Vec<f64>>,
    scene: &Option<PathBuf>,
) -> anyhow::Result<Task> {
    let s = Scenario::from_name(scenario)?;
    let features = task.clone().unwrap_or_else(|| s.default_task());
    let scene = match scene {
        Some(p) => s.load_scene(p)?,
        None => s.scene()?,
    };
    Ok(Task::with_scene(s, scene, &features)?)
}
