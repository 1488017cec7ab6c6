//! The inputs several subcommands share, parsed in one place: the morphology P (`--morph`) and
//! the task (`--scenario`, `--task`, `--scene`, `--object`).

use std::path::PathBuf;

use crate::morph::NUM_PARAMS;
use crate::task::{Scenario, Task};

/// Parses one number of a comma-separated list (`--task "15, 0, 5, 5, 5"`): spaces around it
/// are ignored.
pub(crate) fn number(s: &str) -> Result<f64, String> {
    s.trim().parse::<f64>().map_err(|e| e.to_string())
}

/// `n` followed by `noun`, plural unless `n` is 1: "1 task", "2 tasks".
pub(crate) fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// Parses a morphology flag (`--morph`, `--init-morph`: `flag` names it in the error): exactly
/// [`NUM_PARAMS`] values.
pub fn parse_morph(flag: &str, v: &[f64]) -> anyhow::Result<[f64; NUM_PARAMS]> {
    v.try_into()
        .map_err(|_| anyhow::anyhow!("{flag} needs {NUM_PARAMS} values, got {}", v.len()))
}

/// Builds the task of `--scenario`, `--task`, `--scene` and `--object` (a convex OBJ mesh in
/// place of the scene's movable object). Features outside their ranges are allowed with a
/// warning on stderr (extrapolation), printed once the task is built.
pub(crate) fn load_task(
    scenario: &str,
    task: &Option<Vec<f64>>,
    scene: &Option<PathBuf>,
    object: &Option<PathBuf>,
) -> anyhow::Result<Task> {
    let (task, warnings) = load_task_quiet(scenario, task, scene, object)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(task)
}

/// The task of the CLI's `--scenario`, `--task`, `--scene`, `--object`, without printing: the
/// task and one sentence per feature outside its range.
/// A task that cannot be built at such a feature (a box of negative size) names the feature
/// first.
pub fn load_task_quiet(
    scenario: &str,
    task: &Option<Vec<f64>>,
    scene: &Option<PathBuf>,
    object: &Option<PathBuf>,
) -> anyhow::Result<(Task, Vec<String>)> {
    let s = Scenario::from_name(scenario)?;
    let features = task.clone().unwrap_or_else(|| s.default_task());
    let mut scene = match scene {
        Some(p) => s.load_scene(p)?,
        None => s.scene()?,
    };
    if let Some(p) = object {
        scene = scene.with_object_mesh(p)?;
    }
    let outside = s.features_outside(&features);
    match Task::with_scene_extrapolating(s, scene, &features) {
        Ok(task) => Ok((task, s.extrapolated_features(&features))),
        Err(e @ crate::task::TaskError::Invalid(_)) if !outside.is_empty() => Err(anyhow::anyhow!(
            "{}, and the scene cannot be built there: {e}",
            outside.join("; ")
        )),
        Err(e) => Err(e.into()),
    }
}
