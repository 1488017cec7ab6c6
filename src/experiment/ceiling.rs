//! The ceiling of a fixed-P mapping (docs/mapping.md, "The ceiling of a fixed-P mapping"): per
//! validation task, the controls-only run at P = 1 (exactly `diffhand-f` of Fig. 5), then a
//! search for the best fixed P under the same protocol (same control start, same iteration
//! budget): projected, normalised gradient descent on P in the box-normalised space, the gradient
//! the envelope theorem's ∂L/∂P at the run's final controls, a step kept only when the
//! re-optimised controls-only loss is lower, from several P starts (P = 1, the bundled
//! prediction, random points; the search is [`super::frozen_search`], shared with the mapping's
//! ground truth). The best P and P = 1 are then judged over several control starts. No mapping judged with one control start can beat the best P found more often than this.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::frozen_search::{FrozenSearch, best_frozen_p, frozen_run};
use crate::morph::NUM_PARAMS;
use crate::net::MorphNet;
use crate::task::{CancelFlag, ControlInit, Scenario, Task, default_max_iter};
use crate::train::{TaskStream, TrainError, derive_seed, sample_task};

/// The `format` of a ceiling rows file.
pub const CEILING_FORMAT: &str = "task2morph-ceiling-1";

/// The rows file of a ceiling run inside its output directory (written after every task; what
/// `--resume` continues).
pub const ROWS_FILE: &str = "ceiling.rows.json";

// stream word of the ceiling's random P starts (apart from the experiments' features and controls).
const RANDOM_P: u64 = 0xCE11_0000;

/// What a ceiling run searches.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CeilingSpec {
    /// The scenario (by name in the file).
    #[serde(with = "scenario_name")]
    pub scenario: Scenario,
    /// Number of validation tasks.
    pub tasks: usize,
    /// Seed of the task stream (1 or 2: validation).
    pub seed: u64,
    /// L-BFGS-B iteration cap of every controls-only run (the scenario's: [`default_max_iter`]).
    pub max_iter: usize,
    /// P starts of the search: P = 1, then the bundled prediction, then random points.
    pub starts: usize,
    /// Trial steps of each start's descent (each one controls-only run).
    pub steps: usize,
    /// Control starts over which the best P and P = 1 are judged (the first is Fig. 5's).
    pub control_starts: usize,
}

impl CeilingSpec {
    /// The defaults: the scenario's budget, 3 P starts of 4 steps, 4 control starts.
    pub fn new(scenario: Scenario, tasks: usize, seed: u64) -> Self {
        Self {
            scenario,
            tasks,
            seed,
            max_iter: default_max_iter(scenario),
            starts: 3,
            steps: 4,
            control_starts: 4,
        }
    }

    /// Checks the settings: seeds 1 and 2 only (3 is the held-out test stream), at least one
    /// task, start, control start and iteration.
    pub fn check(&self) -> Result<(), TrainError> {
        if self.seed == 3 {
            return Err(TrainError::Invalid(
                "--seed 3 is the held-out test stream: the ceiling is measured on validation only (--seed 1 or 2)".into(),
            ));
        }
        if !matches!(self.seed, 1 | 2) {
            return Err(TrainError::Invalid(format!(
                "--seed {}: the ceiling is measured on the validation seeds 1 and 2 only",
                self.seed
            )));
        }
        for (name, v) in [
            ("--tasks", self.tasks),
            ("--starts", self.starts),
            ("--control-starts", self.control_starts),
            ("--max-iter", self.max_iter),
        ] {
            if v == 0 {
                return Err(TrainError::Invalid(format!("{name} must be at least 1")));
            }
        }
        Ok(())
    }
}

// a scenario as its name in a rows file.
mod scenario_name {
    use crate::task::Scenario;
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(s: &Scenario, out: S) -> Result<S::Ok, S::Error> {
        out.serialize_str(s.name())
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Scenario, D::Error> {
        let name = String::deserialize(d)?;
        Scenario::from_name(&name).map_err(serde::de::Error::custom)
    }
}

/// One task's outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CeilingRow {
    /// Task index in the stream.
    pub index: usize,
    /// Task features.
    pub features: Vec<f64>,
    /// Final loss of the controls-only run at P = 1 (`diffhand-f`).
    pub loss_p1: f64,
    /// Final loss at the bundled prediction (`task2morph-f`), when it was a start.
    pub loss_predicted: Option<f64>,
    /// The lowest final loss found at a fixed P (at most `loss_p1`).
    pub best_loss: f64,
    /// The P of `best_loss`.
    pub best_p: [f64; NUM_PARAMS],
    /// The start whose descent found it: `p1`, `predicted` or `randomK`.
    pub best_from: String,
    /// Accepted steps over all descents.
    pub accepted_steps: usize,
    /// Final losses at P = 1 from each control start (the first is `loss_p1`).
    pub p1_by_start: Vec<f64>,
    /// Final losses at the best P from each control start (the first is `best_loss`).
    pub best_by_start: Vec<f64>,
    /// Episodes of the search (the runs at P = 1 and every trial, and the gradient episodes).
    pub episodes_search: usize,
    /// Episodes of the further control starts.
    pub episodes_eval: usize,
    /// Wall time of the task in seconds.
    pub wall_time_s: f64,
}

/// A ceiling run's record: its settings, the model of the prediction start and the rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CeilingResults {
    /// Always [`CEILING_FORMAT`].
    pub format: String,
    /// The settings.
    pub spec: CeilingSpec,
    /// The model of the prediction start (a path or `bundled:NAME`).
    pub model: String,
    /// The finished tasks, by index.
    pub rows: Vec<CeilingRow>,
}

impl CeilingResults {
    /// Saves the file atomically (JSON).
    pub fn save(&self, path: &Path) -> Result<(), TrainError> {
        let text = serde_json::to_string_pretty(self).map_err(|source| TrainError::Serialise {
            what: "ceiling rows",
            source,
        })?;
        crate::fs::write_atomic(path, text.as_bytes()).map_err(|e| TrainError::io(path, e))
    }

    /// Loads and checks a rows file.
    pub fn load(path: &Path) -> Result<CeilingResults, TrainError> {
        let text = std::fs::read_to_string(path).map_err(|e| TrainError::io(path, e))?;
        let file = path.display().to_string();
        let r: CeilingResults = serde_json::from_str(&text).map_err(|e| TrainError::File {
            file: file.clone(),
            reason: crate::one_line::json_error_reason(&e),
        })?;
        if r.format != CEILING_FORMAT {
            return Err(TrainError::File {
                file,
                reason: format!("format {:?} is not {CEILING_FORMAT:?}", r.format),
            });
        }
        Ok(r)
    }
}

// what every run of one task shares.
struct TaskContext<'a> {
    spec: &'a CeilingSpec,
    task: Task,
    index: usize,
    cancel: &'a CancelFlag,
}

impl TaskContext<'_> {
    // control start k of the task: 0 is Fig. 5's, the others drawn from their own stream (the
    // ones `experiment scatter --control-starts` uses).
    fn control_init(&self, k: usize) -> ControlInit {
        super::control_starts::test_control_start(self.spec.seed, self.index, k)
    }

    // the search's settings.
    fn search(&self) -> FrozenSearch {
        FrozenSearch {
            starts: self.spec.starts,
            steps: self.spec.steps,
            max_iter: self.spec.max_iter,
        }
    }

    // the seed of random P start k of the task.
    fn random_seed(&self, k: usize) -> u64 {
        derive_seed(
            self.spec.seed,
            TaskStream::Test,
            RANDOM_P + k as u64,
            self.index as u64,
        )
    }

    // the losses at P from every control start, start 0's (`loss0`) already known.
    fn by_start(&self, p: [f64; NUM_PARAMS], loss0: f64) -> Result<(Vec<f64>, usize), TrainError> {
        let mut losses = vec![loss0];
        let mut episodes = 0;
        for k in 1..self.spec.control_starts {
            let init = self.control_init(k);
            let r = frozen_run(&self.task, p, self.spec.max_iter, init, self.cancel)?;
            episodes += r.episodes;
            losses.push(r.loss);
        }
        Ok((losses, episodes))
    }
}

/// Runs the ceiling search of task `index` (the prediction start from `net`; the search is
/// [`best_frozen_p`] from the task's Fig. 5 control start); a raised `cancel` stops it at the
/// next episode with an error.
pub(crate) fn ceiling_task(
    spec: &CeilingSpec,
    net: &MorphNet,
    index: usize,
    cancel: &CancelFlag,
) -> Result<CeilingRow, TrainError> {
    let clock = std::time::Instant::now();
    let features = sample_task(spec.scenario, spec.seed, TaskStream::Test, index);
    let task = Task::new(spec.scenario, &features)?;
    let ctx = TaskContext {
        spec,
        task,
        index,
        cancel,
    };
    let found = best_frozen_p(
        &ctx.task,
        net.predict(&features)?,
        &ctx.search(),
        &ctx.control_init(0),
        &|k| ctx.random_seed(k),
        cancel,
    )?;
    let ones = [1.0; NUM_PARAMS];
    let (p1_by_start, eval_p1) = ctx.by_start(ones, found.loss_p1)?;
    let (best_by_start, eval_best) = if found.p == ones {
        (p1_by_start.clone(), 0)
    } else {
        ctx.by_start(found.p, found.loss)?
    };
    Ok(CeilingRow {
        index,
        features,
        loss_p1: found.loss_p1,
        loss_predicted: found.loss_predicted,
        best_loss: found.loss,
        best_p: found.p,
        best_from: found.from,
        accepted_steps: found.accepted_steps,
        p1_by_start,
        best_by_start,
        episodes_search: found.episodes,
        episodes_eval: eval_p1 + eval_best,
        wall_time_s: clock.elapsed().as_secs_f64(),
    })
}

/// The rows file of a ceiling run in `dir`.
pub fn rows_path(dir: &Path) -> PathBuf {
    dir.join(ROWS_FILE)
}

/// Runs the ceiling search of `spec` into `dir`: after every task the rows so far go to
/// [`ROWS_FILE`]; with `resume`, tasks already there are not run again (the file must hold the
/// same settings and model). Once `cancel` is raised the tasks running stop at their next
/// episode and are left out, and no task starts.
/// `progress` is called once per finished task.
pub fn run_ceiling(
    spec: &CeilingSpec,
    (net, model): (&MorphNet, &str),
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &CancelFlag,
) -> Result<CeilingResults, TrainError> {
    spec.check()?;
    if net.scenario != spec.scenario {
        return Err(TrainError::Invalid(format!(
            "the model is for {}, the ceiling run for {}",
            net.scenario, spec.scenario
        )));
    }
    let path = rows_path(dir);
    let mut results = CeilingResults {
        format: CEILING_FORMAT.into(),
        spec: spec.clone(),
        model: model.into(),
        rows: Vec::new(),
    };
    if resume && path.exists() {
        let done = CeilingResults::load(&path)?;
        if (&done.spec, &done.model) != (spec, &results.model) {
            return Err(TrainError::File {
                file: path.display().to_string(),
                reason: "it belongs to another ceiling run (scenario, tasks, seed, iteration cap, starts, steps, control starts or model differ)".into(),
            });
        }
        results.rows = done.rows;
    }
    let todo: Vec<usize> = (0..spec.tasks)
        .filter(|i| !results.rows.iter().any(|r| r.index == *i))
        .collect();
    let shared = Mutex::new(results);
    todo.par_iter()
        .try_for_each(|&i| -> Result<(), TrainError> {
            if cancel.is_cancelled() {
                return Ok(());
            }
            let row = match ceiling_task(spec, net, i, cancel) {
                Err(_) if cancel.is_cancelled() => return Ok(()),
                other => other?,
            };
            let mut r = shared
                .lock()
                .map_err(|_| TrainError::Invalid("a worker panicked".into()))?;
            r.rows.push(row);
            r.rows.sort_by_key(|row| row.index);
            r.save(&path)?;
            progress(i);
            Ok(())
        })?;
    shared
        .into_inner()
        .map_err(|_| TrainError::Invalid("a worker panicked".into()))
}
