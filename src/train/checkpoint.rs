//! Training checkpoints: after every task the whole run state — settings, network, buffer, next
//! task index (which is the generators' state, see [`Trainer`]) and log — is written atomically to
//! `DIR/checkpoint.json`, so a run killed at any moment resumes at the last finished task and ends
//! with the same model as an uninterrupted run.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::buffer::{Experience, ExperienceBuffer};
use super::error::TrainError;
use super::online::{TrainRow, Trainer};
use super::options::TrainOptions;
use crate::net::{ModelFile, MorphNet};

/// The `format` field of every checkpoint.
pub const CHECKPOINT_FORMAT: &str = "task2morph-train-checkpoint";

/// The checkpoint format version.
pub const CHECKPOINT_VERSION: u32 = 1;

/// The serialised run state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// Always [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// [`CHECKPOINT_VERSION`].
    pub version: u32,
    /// The run's settings.
    pub options: TrainOptions,
    /// Index of the next task.
    pub next_task: usize,
    /// The network.
    pub model: ModelFile,
    /// The buffer, oldest first.
    pub buffer: Vec<Experience>,
    /// The log of the finished tasks.
    pub log: Vec<TrainRow>,
    /// The scale recipe's refit reports, one list per round (absent before the recipe existed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fits: Vec<Vec<crate::net::MemberFit>>,
    /// The run's model file (`train --out`, absolute), so that `--resume DIR` alone finishes
    /// the run (absent in checkpoints written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub out: Option<PathBuf>,
}

/// The checkpoint file inside a checkpoint directory.
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join("checkpoint.json")
}

/// Writes the state of `trainer` to `DIR/checkpoint.json` atomically.
pub fn save_checkpoint(dir: &Path, trainer: &Trainer) -> Result<(), TrainError> {
    save_run_checkpoint(dir, trainer, None)
}

/// Writes the state of `trainer` to `DIR/checkpoint.json` atomically, recording the run's model
/// file `out` (made absolute) for `train --resume DIR`.
pub fn save_run_checkpoint(
    dir: &Path,
    trainer: &Trainer,
    out: Option<&Path>,
) -> Result<(), TrainError> {
    let out = out
        .map(|p| std::path::absolute(p).map_err(|e| TrainError::io(p, e)))
        .transpose()?;
    let ck = Checkpoint {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        options: trainer.options.clone(),
        next_task: trainer.next_task,
        model: ModelFile::from_net(&trainer.net),
        buffer: trainer.buffer.rows().cloned().collect(),
        log: trainer.log.clone(),
        fits: trainer.fits.clone(),
        out,
    };
    let path = checkpoint_path(dir);
    let text = serde_json::to_string(&ck).map_err(|source| TrainError::Serialise {
        what: "the checkpoint",
        source,
    })?;
    crate::fs::write_atomic(&path, text.as_bytes()).map_err(|e| TrainError::io(&path, e))
}

// the settings that differ, each as "`name` X given, Y in the checkpoint" (nested settings as
// `start.morph_scale`).
// whether `want` is the checkpoint's objective run `saved` with only more passes, as many as it
// has judged tasks for (`next_task`) at least.
fn more_passes(want: &TrainOptions, saved: &TrainOptions, next_task: usize) -> bool {
    let (Some(w), Some(s)) = (&want.objective, &saved.objective) else {
        return false;
    };
    let mut same = want.clone();
    if let Some(ob) = &mut same.objective {
        ob.passes = s.passes;
    }
    w.passes > s.passes && same == *saved && want.judged_tasks() >= next_task
}

fn differing_settings(given: &TrainOptions, saved: &TrainOptions) -> String {
    fn walk(prefix: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        use serde_json::Value;
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let name = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    let (u, v) = (
                        x.get(k).unwrap_or(&Value::Null),
                        y.get(k).unwrap_or(&Value::Null),
                    );
                    walk(&name, u, v, out);
                }
            }
            _ if a != b => out.push(format!("`{prefix}` {a} given, {b} in the checkpoint")),
            _ => {}
        }
    }
    let (Ok(a), Ok(b)) = (serde_json::to_value(given), serde_json::to_value(saved)) else {
        return "settings differ".into();
    };
    let mut out = Vec::new();
    walk("", &a, &b, &mut out);
    if out.is_empty() {
        "settings differ".into()
    } else {
        out.join("; ")
    }
}

/// The settings and the model file (`--out`, when recorded) of the run checkpointed in `DIR`,
/// read without checking the rest (what `train --resume DIR` starts from).
pub fn checkpoint_settings(dir: &Path) -> Result<(TrainOptions, Option<PathBuf>), TrainError> {
    let path = checkpoint_path(dir);
    let text = std::fs::read_to_string(&path).map_err(|e| TrainError::io(&path, e))?;
    let ck: Checkpoint = serde_json::from_str(&text).map_err(|e| TrainError::File {
        file: path.display().to_string(),
        reason: crate::one_line::json_error_reason(&e),
    })?;
    Ok((ck.options, ck.out))
}

/// Loads `DIR/checkpoint.json`; when `expected` is given, the checkpoint must belong to a run
/// with exactly these settings.
pub fn load_checkpoint(dir: &Path, expected: Option<&TrainOptions>) -> Result<Trainer, TrainError> {
    let path = checkpoint_path(dir);
    let text = std::fs::read_to_string(&path).map_err(|e| TrainError::io(&path, e))?;
    parse_checkpoint(&text, &path.display().to_string(), expected)
}

/// Parses and checks checkpoint text (what [`load_checkpoint`] reads); `file` names the source
/// in errors, `expected` as in [`load_checkpoint`].
pub fn parse_checkpoint(
    text: &str,
    file: &str,
    expected: Option<&TrainOptions>,
) -> Result<Trainer, TrainError> {
    let file = file.to_string();
    let bad = |reason: String| TrainError::File {
        file: file.clone(),
        reason,
    };
    let mut ck: Checkpoint =
        serde_json::from_str(text).map_err(|e| bad(crate::one_line::json_error_reason(&e)))?;
    if ck.format != CHECKPOINT_FORMAT || ck.version != CHECKPOINT_VERSION {
        return Err(bad(format!(
            "format {:?} version {} is not a {CHECKPOINT_FORMAT:?} version {CHECKPOINT_VERSION}",
            ck.format, ck.version
        )));
    }
    if let Some(want) = expected
        && more_passes(want, &ck.options, ck.next_task)
    {
        // a finished or running objective run goes on for more passes (docs/mapping.md,
        // "Several passes"): its passes so far are those of a run with fewer passes.
        ck.options = want.clone();
    }
    if let Some(want) = expected
        && *want != ck.options
    {
        return Err(bad(format!(
            "it belongs to another run ({}); resume with the same settings (or none: \
             `--resume DIR` alone takes the checkpoint's) or start a new checkpoint directory",
            differing_settings(want, &ck.options)
        )));
    }
    ck.options.check()?;
    if ck.next_task != ck.log.len() || ck.next_task > ck.options.judged_tasks() {
        return Err(bad(format!(
            "next task {} does not fit a log of {} tasks out of {}",
            ck.next_task,
            ck.log.len(),
            ck.options.judged_tasks()
        )));
    }
    let scenario = ck.options.scenario()?;
    let net: MorphNet = ck.model.into_net(&file, Some(scenario))?;
    if net.hidden() != ck.options.hidden {
        return Err(bad(format!(
            "its network has hidden sizes {:?}, its settings {:?}",
            net.hidden(),
            ck.options.hidden
        )));
    }
    let n_in = scenario.features().len();
    if let Some((k, e)) = ck
        .buffer
        .iter()
        .enumerate()
        .find(|(_, e)| e.features.len() != n_in || !e.morph.iter().all(|v| v.is_finite()))
    {
        return Err(bad(format!(
            "buffer entry {k} has {} features (want {n_in}) or a non-finite P {:?}",
            e.features.len(),
            e.morph
        )));
    }
    Ok(Trainer {
        buffer: ExperienceBuffer::from_rows(ck.options.capacity, ck.buffer),
        net,
        next_task: ck.next_task,
        log: ck.log,
        fits: ck.fits,
        options: ck.options,
    })
}
