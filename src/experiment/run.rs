//! Running an experiment's test tasks: each task from the test stream (never a training task),
//! every method from the same control start, tasks spread over both cores with rayon (results do
//! not depend on the spreading), a deterministic shard of the tasks on request, and a partial
//! results file after every task so that `--resume` continues a killed run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;

use super::control_starts::{ControlStartsRun, keep_lowest, per_start_iters, test_control_start};
use super::results::{ExperimentKind, ExperimentResults, MethodRun, RESULTS_FORMAT, TaskOutcome};
use crate::morph::NUM_PARAMS;
use crate::net::MorphNet;
use crate::task::{
    CancelFlag, CodesignResult, ControlInit, Method, NoObserver, Scenario, Task, codesign,
    combine_cross_starts, combine_starts, controls_only_method, default_max_iter,
};
use crate::train::{
    StartProtection, TaskStream, TrainError, control_start, run_options, sample_task,
};

/// What an experiment runs.
#[derive(Clone, Debug)]
pub struct ExperimentSpec {
    /// Which experiment.
    pub kind: ExperimentKind,
    /// The scenario.
    pub scenario: Scenario,
    /// Number of test tasks.
    pub tasks: usize,
    /// Seed of the test-task stream.
    pub seed: u64,
    /// `(i, n)`: run only the tasks with `index % n == i`.
    pub shard: Option<(usize, usize)>,
    /// L-BFGS-B iteration cap of every run (the scenario's default: [`default_max_iter`]).
    pub max_iter: usize,
    /// How task2morph runs protect their predicted start.
    pub start: StartProtection,
    /// Only these of the experiment's methods (`None`: all), e.g. to compare a task2morph
    /// variant with a baseline run once.
    pub methods: Option<Vec<Method>>,
    /// A convex OBJ mesh replacing the scene's movable object in every task (`--object`, as
    /// `design --object`).
    pub object: Option<PathBuf>,
    /// Control starts of each frozen method's run, the lowest final loss kept (scatter only;
    /// 1: Fig. 5's protocol; docs/mapping.md, "A controls optimisation less dependent on its
    /// start").
    pub control_starts: usize,
    /// Whether those runs share the iteration budget (`max_iter / control_starts` each).
    pub split_budget: bool,
}

impl ExperimentSpec {
    /// An unsharded experiment at the scenario's iteration cap.
    pub fn new(kind: ExperimentKind, scenario: Scenario, tasks: usize, seed: u64) -> Self {
        Self {
            kind,
            scenario,
            tasks,
            seed,
            shard: None,
            max_iter: default_max_iter(scenario),
            start: StartProtection::for_scenario(scenario),
            methods: None,
            object: None,
            control_starts: 1,
            split_budget: false,
        }
    }

    /// The methods each task runs, in the experiment's order.
    pub fn method_list(&self) -> Vec<Method> {
        self.kind
            .methods()
            .iter()
            .filter_map(|m| m.parse::<Method>().ok())
            .filter(|m| {
                self.methods
                    .as_ref()
                    .is_none_or(|chosen| chosen.contains(m))
            })
            .collect()
    }
}

/// The partial results file inside an output directory.
pub fn partial_path(dir: &Path) -> PathBuf {
    dir.join("results.partial.json")
}

/// The results file inside an output directory.
pub fn results_path(dir: &Path) -> PathBuf {
    dir.join("results.json")
}

// the single-start run of `method` on a task (its start protection, no second start) from
// `controls` with at most `max_iter` iterations.
fn single_run(
    task: &Task,
    method: Method,
    predicted: &[f64; NUM_PARAMS],
    spec: &ExperimentSpec,
    (controls, max_iter): (ControlInit, usize),
) -> Result<CodesignResult, TrainError> {
    let p0 = if method.uses_network() {
        *predicted
    } else {
        [1.0; 9]
    };
    let mut train_like = crate::train::TrainOptions::new(spec.scenario);
    train_like.max_iter = max_iter;
    train_like.start = spec.start;
    let mut options = run_options(method, p0, &train_like, controls);
    options.two_starts = false;
    Ok(codesign(task, &options, &mut NoObserver)?)
}

// the run of `method` on task `index`: from Fig. 5's control start with the whole budget, or for
// a frozen method with several control starts, the lowest of its runs from each
// (docs/mapping.md, "A controls optimisation less dependent on its start").
fn method_runs(
    task: &Task,
    method: Method,
    predicted: &[f64; NUM_PARAMS],
    spec: &ExperimentSpec,
    index: usize,
) -> Result<(CodesignResult, Option<ControlStartsRun>), TrainError> {
    if spec.control_starts <= 1 || !method.freezes_morphology() {
        let controls = control_start(spec.seed, TaskStream::Test, index);
        let r = single_run(task, method, predicted, spec, (controls, spec.max_iter))?;
        return Ok((r, None));
    }
    let k = spec.control_starts;
    let iters = per_start_iters(spec.max_iter, k, spec.split_budget);
    let runs = (0..k)
        .map(|s| {
            let controls = test_control_start(spec.seed, index, s);
            single_run(task, method, predicted, spec, (controls, iters))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (r, starts) = keep_lowest(runs, iters)
        .ok_or_else(|| TrainError::Invalid("no control start was run".into()))?;
    Ok((r, Some(starts)))
}

// the file form of a run.
fn method_run(method: Method, r: CodesignResult) -> MethodRun {
    MethodRun {
        method: method.name().into(),
        p0: r.init_morph,
        morph: r.morph,
        initial_loss: r.initial_loss,
        final_loss: r.loss,
        kept_start: r.starts.iter().find(|s| s.kept).map(|s| s.name.clone()),
        failed_episodes: r.failed_episodes,
        losses: r.episode_losses,
        iterations: r.iterations,
        wall_time_s: r.wall_time_s,
        control_starts: None,
    }
}

/// Runs one test task with every method of the experiment. A method with two starts
/// (`task2morph`, `schedule-p1` under [`StartProtection::two_starts`]) is its joint run combined
/// with the controls-only run at the same P_start ([`combine_starts`]); that controls-only run is the
/// very run of `task2morph-f` (or `diffhand-f`), computed once per task. Under the `cross`
/// schedule the joint run of both is schedule-p1's joint run from P = 1, computed once
/// ([`combine_cross_starts`]).
pub fn run_task(
    spec: &ExperimentSpec,
    net: &MorphNet,
    index: usize,
) -> Result<TaskOutcome, TrainError> {
    let features = sample_task(spec.scenario, spec.seed, TaskStream::Test, index);
    let task = Task::with_scene(spec.scenario, task_scene(spec)?, &features)?;
    let predicted = net.predict(&features)?;
    type Run = (CodesignResult, Option<ControlStartsRun>);
    let mut done: BTreeMap<&'static str, Run> = BTreeMap::new();
    let mut single = |m: Method| -> Result<Run, TrainError> {
        if let Some(r) = done.get(m.name()) {
            return Ok(r.clone());
        }
        let r = method_runs(&task, m, &predicted, spec, index)?;
        done.insert(m.name(), r.clone());
        Ok(r)
    };
    let mut runs = Vec::new();
    for m in spec.method_list() {
        let (r, starts) = if m.uses_schedule() && spec.start.two_starts {
            // the cross schedule's joint start from P = 1 is schedule-p1's joint start.
            let (joint_method, combine): (_, fn(_, _) -> _) = if spec.start.joint_from_one {
                (Method::ScheduleP1, combine_cross_starts)
            } else {
                (m, combine_starts)
            };
            let (joint, _) = single(joint_method)?;
            let (controls_only, _) = single(controls_only_method(m))?;
            (combine(joint, controls_only), None)
        } else {
            single(m)?
        };
        runs.push(MethodRun {
            control_starts: starts,
            ..method_run(m, r)
        });
    }
    Ok(TaskOutcome {
        index,
        features,
        runs,
    })
}

/// The scene of every task of `spec`: the scenario's, with the `--object` mesh in place of its
/// movable object ([`crate::task::Scene::with_object_mesh`], what `design --object` uses).
pub(crate) fn task_scene(spec: &ExperimentSpec) -> Result<crate::task::Scene, TrainError> {
    let scene = spec.scenario.scene()?;
    Ok(match &spec.object {
        Some(path) => scene.with_object_mesh(path)?,
        None => scene,
    })
}

/// Checks an experiment before it runs: the model is for its scenario, the shard is valid, the
/// chosen methods belong to the experiment and the `--object` mesh is a convex object for its
/// scene. [`run_experiment`] calls it first; a driver that schedules shards elsewhere calls it
/// before scheduling any.
pub fn check_spec(spec: &ExperimentSpec, net: &MorphNet) -> Result<(), TrainError> {
    task_scene(spec)?;
    if net.scenario != spec.scenario {
        return Err(TrainError::Invalid(format!(
            "the model is for {}, the experiment for {}",
            net.scenario, spec.scenario
        )));
    }
    check_control_starts(spec)?;
    if let Some((i, n)) = spec.shard
        && (n == 0 || i >= n)
    {
        return Err(TrainError::Invalid(format!(
            "shard {i}/{n}: need 0 <= i < n"
        )));
    }
    if let Some(chosen) = &spec.methods {
        let all = spec.kind.methods();
        if let Some(m) = chosen.iter().find(|m| !all.contains(&m.name())) {
            return Err(TrainError::Invalid(format!(
                "a {} experiment does not run {} (its methods: {})",
                spec.kind.name(),
                m.name(),
                all.join(", ")
            )));
        }
        if chosen.is_empty() {
            return Err(TrainError::Invalid("no method chosen".into()));
        }
        if spec.kind == ExperimentKind::Scatter {
            return Err(TrainError::Invalid(
                "a scatter experiment always runs both of its methods (a method filter applies to curves)".into(),
            ));
        }
    }
    Ok(())
}

/// Checks the control starts of `spec` ([`check_spec`] does too): at least one, more only for the
/// scatter (its methods are the frozen ones), and with a split budget at least one iteration each.
pub fn check_control_starts(spec: &ExperimentSpec) -> Result<(), TrainError> {
    let k = spec.control_starts;
    if k == 0 {
        return Err(TrainError::Invalid(
            "--control-starts must be at least 1 (1 is Fig. 5's protocol)".into(),
        ));
    }
    if k > 1 && spec.kind != ExperimentKind::Scatter {
        return Err(TrainError::Invalid(format!(
            "--control-starts {k} applies to the scatter experiment (its frozen methods), not to {}",
            spec.kind.name()
        )));
    }
    if spec.split_budget && per_start_iters(spec.max_iter, k, true) == 0 {
        return Err(TrainError::Invalid(format!(
            "--split-budget: {} iterations over {k} control starts leaves none per start",
            spec.max_iter
        )));
    }
    Ok(())
}

/// The results file of `spec` run with `net` (named `model`) before any task: the settings
/// that identify the experiment and its shard, no outcomes.
pub fn results_header(spec: &ExperimentSpec, net: &MorphNet, model: &str) -> ExperimentResults {
    let methods = spec.methods.as_ref().map(|_| {
        spec.method_list()
            .iter()
            .map(|m| m.name().to_string())
            .collect::<Vec<_>>()
    });
    let p = &net.provenance;
    ExperimentResults {
        format: RESULTS_FORMAT.into(),
        kind: spec.kind,
        scenario: spec.scenario.name().into(),
        seed: spec.seed,
        tasks: spec.tasks,
        model: model.into(),
        model_provenance: format!(
            "{} (seed {}, {}, update {})",
            p.command,
            p.seed,
            super::outputs::tasks(p.tasks),
            p.update
        ),
        shard: spec.shard,
        max_iter: spec.max_iter,
        start: spec.start,
        methods,
        object: spec.object.as_ref().map(|p| p.display().to_string()),
        control_starts: spec.control_starts,
        split_budget: spec.split_budget && spec.control_starts > 1,
        outcomes: Vec::new(),
    }
}

/// Runs the experiment (its shard) into `dir`: after every task the outcomes so far go to
/// `results.partial.json`; with `resume`, tasks already there are not run again. `progress` is
/// called once per finished task.
pub fn run_experiment(
    spec: &ExperimentSpec,
    net: &MorphNet,
    model: &str,
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<ExperimentResults, TrainError> {
    run_experiment_until(spec, net, model, dir, resume, progress, &CancelFlag::new())
}

/// [`run_experiment`] that starts no further task once `cancel` is raised (Ctrl-C): the tasks
/// running finish, and the results hold the finished ones (also in `results.partial.json`, which
/// `resume` continues).
pub fn run_experiment_until(
    spec: &ExperimentSpec,
    net: &MorphNet,
    model: &str,
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &CancelFlag,
) -> Result<ExperimentResults, TrainError> {
    check_spec(spec, net)?;
    let mut results = results_header(spec, net, model);
    let partial = partial_path(dir);
    if resume && partial.exists() {
        let done = ExperimentResults::load(&partial)?;
        if (
            done.kind,
            &done.scenario,
            done.seed,
            done.tasks,
            done.shard,
            &done.model,
            done.max_iter,
            done.start,
            &done.methods,
            &done.object,
            (done.control_starts, done.split_budget),
        ) != (
            results.kind,
            &results.scenario,
            results.seed,
            results.tasks,
            results.shard,
            &results.model,
            results.max_iter,
            results.start,
            &results.methods,
            &results.object,
            (results.control_starts, results.split_budget),
        ) {
            return Err(TrainError::File {
                file: partial.display().to_string(),
                reason: "it belongs to another experiment (kind, scenario, seed, tasks, shard, model, iteration cap, schedule, methods, object or control starts differ)".into(),
            });
        }
        results.outcomes = done.outcomes;
    }
    let todo: Vec<usize> = (0..spec.tasks)
        .filter(|i| spec.shard.is_none_or(|(k, n)| i % n == k))
        .filter(|i| !results.outcomes.iter().any(|o| o.index == *i))
        .collect();
    let shared = Mutex::new(results);
    todo.par_iter()
        .try_for_each(|&i| -> Result<(), TrainError> {
            if cancel.is_cancelled() {
                return Ok(());
            }
            let outcome = run_task(spec, net, i)?;
            let mut r = shared
                .lock()
                .map_err(|_| TrainError::Invalid("a worker panicked".into()))?;
            r.outcomes.push(outcome);
            r.save(&partial)?;
            progress(i);
            Ok(())
        })?;
    let mut results = shared
        .into_inner()
        .map_err(|_| TrainError::Invalid("a worker panicked".into()))?;
    results.outcomes.sort_by_key(|o| o.index);
    Ok(results)
}

/// Merges shard results into one (same experiment; every task exactly once).
pub fn merge(parts: Vec<ExperimentResults>) -> Result<ExperimentResults, TrainError> {
    let mut it = parts.into_iter();
    let mut all = it
        .next()
        .ok_or_else(|| TrainError::Invalid("merge needs at least one results file".into()))?;
    for p in it {
        if (
            p.kind,
            &p.scenario,
            p.seed,
            p.tasks,
            &p.model,
            p.max_iter,
            p.start,
            &p.methods,
            &p.object,
            (p.control_starts, p.split_budget),
        ) != (
            all.kind,
            &all.scenario,
            all.seed,
            all.tasks,
            &all.model,
            all.max_iter,
            all.start,
            &all.methods,
            &all.object,
            (all.control_starts, all.split_budget),
        ) {
            return Err(TrainError::Invalid(format!(
                "cannot merge a {} {} experiment (seed {}, {} tasks, model {}, object {}) into a {} {} one (seed {}, {} tasks, model {}, object {}), or their control starts differ",
                p.kind.name(),
                p.scenario,
                p.seed,
                p.tasks,
                p.model,
                p.object.as_deref().unwrap_or("the scene's"),
                all.kind.name(),
                all.scenario,
                all.seed,
                all.tasks,
                all.model,
                all.object.as_deref().unwrap_or("the scene's")
            )));
        }
        all.outcomes.extend(p.outcomes);
    }
    all.outcomes.sort_by_key(|o| o.index);
    if let Some(w) = all.outcomes.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(TrainError::Invalid(format!(
            "task {} appears in two shards",
            w[0].index
        )));
    }
    all.shard = None;
    Ok(all)
}

/// The scatter experiment (Fig. 5) inside a curves experiment: its `task2morph-f` and
/// `diffhand-f` runs, which are the very runs a scatter of the same tasks, seed and budget runs.
pub fn scatter_of(curves: &ExperimentResults) -> Result<ExperimentResults, TrainError> {
    let names = curves.method_names();
    let find = |m: &str| {
        names
            .iter()
            .position(|n| *n == m)
            .ok_or_else(|| TrainError::Invalid(format!("the curves experiment did not run {m}")))
    };
    let (f, d) = (find("task2morph-f")?, find("diffhand-f")?);
    let mut s = curves.clone();
    s.kind = ExperimentKind::Scatter;
    s.methods = None;
    for o in &mut s.outcomes {
        o.runs = vec![o.runs[f].clone(), o.runs[d].clone()];
    }
    Ok(s)
}
