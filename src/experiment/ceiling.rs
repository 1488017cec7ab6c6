//! The ceiling of a fixed-P mapping (docs/mapping.md, "The ceiling of a fixed-P mapping"): per
//! validation task, the controls-only run at P = 1 (exactly `diffhand-f` of Fig. 5), then a
//! search for the best fixed P under the same protocol (same control start, same iteration
//! budget): projected, normalised gradient descent on P in the box-normalised space, the gradient
//! the envelope theorem's ∂L/∂P at the run's final controls, a step kept only when the
//! re-optimised controls-only loss is lower, from several P starts (P = 1, the bundled
//! prediction, random points). The best P and P = 1 are then judged over several control starts.
//! No mapping judged with one control start can beat the best P found more often than this.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::morph::NUM_PARAMS;
use crate::net::MorphNet;
use crate::task::{
    CancelFlag, ControlInit, GradientMode, Method, Scenario, Task, codesign, default_max_iter,
};
use crate::train::{TaskStream, TrainError, control_start, derive_seed, run_options, sample_task};

/// The `format` of a ceiling rows file.
pub const CEILING_FORMAT: &str = "task2morph-ceiling-1";

/// The rows file of a ceiling run inside its output directory (written after every task; what
/// `--resume` continues).
pub const ROWS_FILE: &str = "ceiling.rows.json";

/// The first step of every descent, in the box-normalised space (each component of P scaled to
/// [0, 1] over its bounds; the step is the Euclidean length of the move there).
pub const INITIAL_STEP: f64 = 0.3;

/// The longest step a descent takes (an accepted step grows the next by half).
pub const MAX_STEP: f64 = 0.6;

// stream words of the ceiling's own draws (apart from the experiments' features and controls).
const RANDOM_P: u64 = 0xCE11_0000;
const EXTRA_CONTROLS: u64 = 0xCE12_0000;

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

    pub fn serialize<S: Serializer>(s: &Scenario, out: S) -> Result<S::Ok, S::Error> {
        out.serialize_str(s.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Scenario, D::Error> {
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
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| TrainError::Invalid(format!("serialising ceiling rows: {e}")))?;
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

// a controls-only run at a fixed P: its final loss and controls, and the episodes it took.
#[derive(Clone, Debug)]
struct FrozenRun {
    p: [f64; NUM_PARAMS],
    loss: f64,
    controls: Vec<f64>,
    episodes: usize,
}

// what every run of one task shares.
struct TaskContext<'a> {
    spec: &'a CeilingSpec,
    task: Task,
    index: usize,
    cancel: &'a CancelFlag,
}

// the error of a task stopped by the cancel flag (it is left out of the rows).
const STOPPED: &str = "stopped before the task finished";

impl TaskContext<'_> {
    // control start k of the task: 0 is Fig. 5's, the others drawn from the ceiling's stream.
    fn control_init(&self, k: usize) -> ControlInit {
        if k == 0 {
            return control_start(self.spec.seed, TaskStream::Test, self.index);
        }
        let what = EXTRA_CONTROLS + k as u64;
        ControlInit::Uniform(derive_seed(
            self.spec.seed,
            TaskStream::Test,
            what,
            self.index as u64,
        ))
    }

    // the controls-only run at P from control start k (`task2morph-f`'s run at that P).
    fn frozen_run(&self, p: [f64; NUM_PARAMS], k: usize) -> Result<FrozenRun, TrainError> {
        let mut like = crate::train::TrainOptions::new(self.spec.scenario);
        like.max_iter = self.spec.max_iter;
        let mut options = run_options(Method::Task2MorphF, p, &like, self.control_init(k));
        options.two_starts = false;
        let r = codesign(&self.task, &options, &mut self.cancel.clone())?;
        if self.cancel.is_cancelled() {
            return Err(TrainError::Invalid(STOPPED.into()));
        }
        Ok(FrozenRun {
            p,
            loss: r.loss,
            controls: r.controls,
            episodes: r.episodes + r.failed_episodes,
        })
    }

    // ∂L/∂P at the run's final controls (one episode): the envelope gradient of the
    // controls-only optimum. The control bounds do not depend on P, so active bounds leave it
    // as it is; it is exact only at a converged optimum, which the budget may not reach.
    fn envelope_gradient(&self, run: &FrozenRun) -> Result<[f64; NUM_PARAMS], TrainError> {
        let ep = self
            .task
            .episode(&run.controls, &run.p, GradientMode::Full)?;
        Ok(ep.dl_dp)
    }
}

// the next P: a step of length `step` in the box-normalised space against the gradient
// projected onto the box (components at a bound that push outwards are dropped); `None` when
// the projected gradient vanishes.
fn projected_step(
    p: &[f64; NUM_PARAMS],
    grad: &[f64; NUM_PARAMS],
    (lower, upper): (&[f64; NUM_PARAMS], &[f64; NUM_PARAMS]),
    step: f64,
) -> Option<[f64; NUM_PARAMS]> {
    let mut g = [0.0; NUM_PARAMS];
    for i in 0..NUM_PARAMS {
        let width = upper[i] - lower[i];
        let at_lower = p[i] <= lower[i] && grad[i] > 0.0;
        let at_upper = p[i] >= upper[i] && grad[i] < 0.0;
        if width > 0.0 && grad[i].is_finite() && !at_lower && !at_upper {
            g[i] = grad[i] * width;
        }
    }
    let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm.is_nan() || norm <= 0.0 {
        return None;
    }
    let mut next = *p;
    for i in 0..NUM_PARAMS {
        let width = upper[i] - lower[i];
        next[i] = (p[i] - step * g[i] / norm * width).clamp(lower[i], upper[i]);
    }
    Some(next)
}

// one descent from `first` (a run at its start P): `steps` trials, each kept only when its
// re-optimised loss is lower; the step grows by half after a kept trial and halves after a
// refused one. Returns the best run, the accepted steps and the episodes spent.
fn descend(
    ctx: &TaskContext<'_>,
    first: FrozenRun,
) -> Result<(FrozenRun, usize, usize), TrainError> {
    let bounds = (&ctx.task.bounds.lower, &ctx.task.bounds.upper);
    let (mut current, mut step) = (first, INITIAL_STEP);
    let (mut accepted, mut episodes) = (0, 0);
    let mut grad: Option<[f64; NUM_PARAMS]> = None;
    for _ in 0..ctx.spec.steps {
        let g = match grad {
            Some(g) => g,
            None => {
                episodes += 1;
                *grad.insert(ctx.envelope_gradient(&current)?)
            }
        };
        let Some(p) = projected_step(&current.p, &g, bounds, step) else {
            break;
        };
        let trial = ctx.frozen_run(p, 0)?;
        episodes += trial.episodes;
        if trial.loss < current.loss {
            (current, grad, accepted) = (trial, None, accepted + 1);
            step = (step * 1.5).min(MAX_STEP);
        } else {
            step *= 0.5;
        }
    }
    Ok((current, accepted, episodes))
}

// the P starts after P = 1: the bundled prediction, then uniform points of the box.
fn other_starts(
    ctx: &TaskContext<'_>,
    predicted: [f64; NUM_PARAMS],
) -> Vec<(String, [f64; NUM_PARAMS])> {
    let (lo, hi) = (&ctx.task.bounds.lower, &ctx.task.bounds.upper);
    let mut out = vec![("predicted".to_string(), predicted)];
    for k in 1..ctx.spec.starts.saturating_sub(1) {
        let seed = derive_seed(
            ctx.spec.seed,
            TaskStream::Test,
            RANDOM_P + k as u64,
            ctx.index as u64,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let p = std::array::from_fn(|i| lo[i] + (hi[i] - lo[i]) * rng.random::<f64>());
        out.push((format!("random{k}"), p));
    }
    out.truncate(ctx.spec.starts.saturating_sub(1));
    out
}

// the losses at P from every control start, reusing the run from start 0.
fn by_start(ctx: &TaskContext<'_>, start0: &FrozenRun) -> Result<(Vec<f64>, usize), TrainError> {
    let mut losses = vec![start0.loss];
    let mut episodes = 0;
    for k in 1..ctx.spec.control_starts {
        let r = ctx.frozen_run(start0.p, k)?;
        episodes += r.episodes;
        losses.push(r.loss);
    }
    Ok((losses, episodes))
}

/// Runs the ceiling search of task `index` (the prediction start from `net`); a raised
/// `cancel` stops it at the next episode with an error.
pub fn ceiling_task(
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
    let p1 = ctx.frozen_run([1.0; NUM_PARAMS], 0)?;
    let mut episodes = p1.episodes;
    let (mut best, mut accepted, spent) = descend(&ctx, p1.clone())?;
    let mut best_from = "p1".to_string();
    episodes += spent;
    let mut loss_predicted = None;
    for (name, p) in other_starts(&ctx, net.predict(&features)?) {
        let first = ctx.frozen_run(p, 0)?;
        episodes += first.episodes;
        if name == "predicted" {
            loss_predicted = Some(first.loss);
        }
        let (found, kept, spent) = descend(&ctx, first)?;
        (accepted, episodes) = (accepted + kept, episodes + spent);
        if found.loss < best.loss {
            (best, best_from) = (found, name);
        }
    }
    let (p1_by_start, eval_p1) = by_start(&ctx, &p1)?;
    let (best_by_start, eval_best) = if best.p == p1.p {
        (p1_by_start.clone(), 0)
    } else {
        by_start(&ctx, &best)?
    };
    Ok(CeilingRow {
        index,
        features,
        loss_p1: p1.loss,
        loss_predicted,
        best_loss: best.loss,
        best_p: best.p,
        best_from,
        accepted_steps: accepted,
        p1_by_start,
        best_by_start,
        episodes_search: episodes,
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

#[cfg(test)]
mod tests {
    use super::projected_step;

    #[test]
    fn a_projected_step_has_the_asked_length_and_stays_in_the_box() {
        let (lo, hi) = ([0.5; 9], [3.0; 9]);
        let p = [1.0; 9];
        let mut g = [0.0; 9];
        g[0] = 2.0;
        g[1] = -2.0;
        let next = projected_step(&p, &g, (&lo, &hi), 0.1).unwrap();
        // against the gradient, each component moved 0.1/√2 of the box width 2.5.
        let d = 0.1 / 2f64.sqrt() * 2.5;
        assert!((next[0] - (1.0 - d)).abs() < 1e-12, "{next:?}");
        assert!((next[1] - (1.0 + d)).abs() < 1e-12, "{next:?}");
        assert_eq!(next[2..], p[2..]);
        // at the lower bound a positive gradient is dropped; nothing left: no step.
        let mut at = p;
        at[0] = 0.5;
        let only = {
            let mut g = [0.0; 9];
            g[0] = 1.0;
            g
        };
        assert!(projected_step(&at, &only, (&lo, &hi), 0.1).is_none());
        // a long step is clamped to the box.
        let far = projected_step(&p, &g, (&lo, &hi), 5.0).unwrap();
        assert_eq!((far[0], far[1]), (0.5, 3.0));
    }
}
