//! The results of an experiment: per test task, one run per method. A results file holds a
//! whole experiment or one shard of it; shards merge into the whole.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::morph::NUM_PARAMS;
use crate::train::TrainError;

/// The `format` field of results files.
pub const RESULTS_FORMAT: &str = "task2morph-experiment";

/// One method's run on one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodRun {
    /// Method name.
    pub method: String,
    /// Start morphology.
    pub p0: [f64; NUM_PARAMS],
    /// Final morphology.
    pub morph: [f64; NUM_PARAMS],
    /// Loss of the first episode.
    pub initial_loss: f64,
    /// Loss at the end.
    pub final_loss: f64,
    /// Loss of every episode.
    pub losses: Vec<f64>,
    /// L-BFGS-B iterations.
    pub iterations: usize,
    /// Wall time in seconds (of the longer start, for a run of two starts side by side).
    pub wall_time_s: f64,
    /// Episodes that failed (the line search backed off from them); 0 in files written before
    /// they were counted.
    #[serde(default)]
    pub failed_episodes: usize,
    /// For a run of two starts: which start's result was kept (`joint` or `controls-only`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kept_start: Option<String>,
    /// For a frozen method run from several control starts (`scatter --control-starts K`,
    /// K > 1): each start's final loss and episodes and the start kept; absent for one start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_starts: Option<super::ControlStartsRun>,
}

impl MethodRun {
    /// The best loss so far after each episode.
    pub fn best_curve(&self) -> Vec<f64> {
        let mut best = f64::INFINITY;
        self.losses
            .iter()
            .map(|l| {
                best = best.min(*l);
                best
            })
            .collect()
    }
}

/// One test task's runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskOutcome {
    /// Index in the test stream.
    pub index: usize,
    /// Task features.
    pub features: Vec<f64>,
    /// One run per method, in the experiment's method order.
    pub runs: Vec<MethodRun>,
}

/// Which experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExperimentKind {
    /// The paper's Fig. 3: loss per episode of the four methods and the schedule's control.
    Curves,
    /// The paper's Fig. 5: controls-only from the predicted P vs from P = 1.
    Scatter,
}

impl ExperimentKind {
    /// The methods it runs, in order.
    pub fn methods(self) -> &'static [&'static str] {
        match self {
            ExperimentKind::Curves => &[
                "task2morph",
                "task2morph-f",
                "diffhand",
                "diffhand-f",
                "schedule-p1",
            ],
            ExperimentKind::Scatter => &["task2morph-f", "diffhand-f"],
        }
    }

    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            ExperimentKind::Curves => "curves",
            ExperimentKind::Scatter => "scatter",
        }
    }
}

/// A results file: an experiment's settings and its task outcomes (all, or a shard's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentResults {
    /// Always [`RESULTS_FORMAT`].
    pub format: String,
    /// Which experiment.
    pub kind: ExperimentKind,
    /// Scenario name.
    pub scenario: String,
    /// Seed of the test-task stream.
    pub seed: u64,
    /// Number of test tasks of the whole experiment.
    pub tasks: usize,
    /// The model that gave the predictions (a path or `bundled:NAME`) and its provenance.
    pub model: String,
    /// The model's training command and seed.
    pub model_provenance: String,
    /// `(i, n)` when this file holds shard i of n.
    pub shard: Option<(usize, usize)>,
    /// The L-BFGS-B iteration cap of every run.
    pub max_iter: usize,
    /// How the task2morph runs protected their predicted start.
    pub start: crate::train::StartProtection,
    /// The methods run, in the experiment's order, when `--methods` chose some (absent: all of
    /// the experiment's methods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub methods: Option<Vec<String>>,
    /// The OBJ file whose convex hull replaced the scene's movable object in every task
    /// (`--object`); absent for the scene's own object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
    /// Control starts of each frozen method's run, the lowest final loss kept (`scatter
    /// --control-starts`; 1, Fig. 5's protocol, when absent).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub control_starts: usize,
    /// Whether those runs shared the iteration budget (`--split-budget`: `max_iter / K` each).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub split_budget: bool,
    /// The outcomes, by task index.
    pub outcomes: Vec<TaskOutcome>,
}

// the default control starts of a results file (Fig. 5's one).
fn one() -> usize {
    1
}

// whether a results file keeps the default of one control start (then not written).
fn is_one(k: &usize) -> bool {
    *k == 1
}

impl ExperimentResults {
    /// Whether any of its methods follows the schedule ([`Self::start`]): task2morph or
    /// schedule-p1 ([`crate::task::Method::uses_schedule`]).
    pub fn follows_schedule(&self) -> bool {
        self.method_names().iter().any(|n| {
            n.parse::<crate::task::Method>()
                .is_ok_and(crate::task::Method::uses_schedule)
        })
    }

    /// The methods of every task's runs, in order.
    pub fn method_names(&self) -> Vec<&str> {
        match &self.methods {
            Some(m) => m.iter().map(String::as_str).collect(),
            None => self.kind.methods().to_vec(),
        }
    }

    /// Saves the file atomically (JSON).
    pub fn save(&self, path: &Path) -> Result<(), TrainError> {
        let text = serde_json::to_string(self).map_err(|source| TrainError::Serialise {
            what: "results",
            source,
        })?;
        crate::fs::write_atomic(path, text.as_bytes()).map_err(|e| TrainError::io(path, e))
    }

    /// Loads and checks a results file.
    pub fn load(path: &Path) -> Result<ExperimentResults, TrainError> {
        let text = std::fs::read_to_string(path).map_err(|e| TrainError::io(path, e))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks results file text (what [`ExperimentResults::load`] reads); `file`
    /// names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<ExperimentResults, TrainError> {
        let file = file.to_string();
        let r: ExperimentResults = serde_json::from_str(text).map_err(|e| TrainError::File {
            file: file.clone(),
            reason: crate::one_line::json_error_reason(&e),
        })?;
        if r.format != RESULTS_FORMAT {
            return Err(TrainError::File {
                file,
                reason: format!("format {:?} is not {RESULTS_FORMAT:?}", r.format),
            });
        }
        if let Some(m) = r
            .method_names()
            .iter()
            .find(|m| !r.kind.methods().contains(m))
        {
            return Err(TrainError::File {
                file,
                reason: format!("method {m:?} is not part of a {} experiment", r.kind.name()),
            });
        }
        if r.kind == ExperimentKind::Scatter && r.methods.is_some() {
            return Err(TrainError::File {
                file,
                reason: "a scatter experiment runs both of its methods (no method list)".into(),
            });
        }
        let n = r.method_names().len();
        if let Some(o) = r
            .outcomes
            .iter()
            .find(|o| o.runs.len() != n || o.index >= r.tasks)
        {
            return Err(TrainError::File {
                file,
                reason: format!(
                    "task {} has {} runs (want {n}) or lies outside the {} tasks",
                    o.index,
                    o.runs.len(),
                    r.tasks
                ),
            });
        }
        Ok(r)
    }
}
