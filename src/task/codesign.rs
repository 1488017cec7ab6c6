//! Co-design runs (docs/scenarios.md §7): bounded L-BFGS-B over [C; P] (`diffhand`, from P = 1 or
//! any start P_start) or over C alone with P frozen (`diffhand-f`). One episode is one forward + backward
//! simulation; every episode's loss is logged, and an [`EpisodeObserver`] sees each episode and
//! each new best (the hook of the Rerun recorder) and can stop the run.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;

use super::Task;
use super::codesign_phases::{self as phases, RunState};
use super::controls::ControlInit;
use super::error::TaskError;
use super::observer::EpisodeObserver;
use crate::morph::NUM_PARAMS;
use crate::optim::{LbfgsbOptions, StopReason};

/// A co-design method (the paper's four).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Optimise controls and morphology [C; P] from the network's prediction P_pred = net(features).
    Task2Morph,
    /// Optimise the controls only, the morphology frozen at the network's prediction.
    Task2MorphF,
    /// Optimise controls and morphology [C; P] from P = 1 (DiffHand).
    DiffHand,
    /// Optimise the controls only, the morphology frozen at P = 1 (DiffHand-F).
    DiffHandF,
    /// Task2Morph's schedule (start protection and starts) from P = 1 instead of the prediction:
    /// the control that separates the schedule's gain from the prediction's (docs/evidence.md).
    ScheduleP1,
}

impl Method {
    /// Every method, in the paper's order.
    pub const ALL: [Method; 5] = [
        Method::Task2Morph,
        Method::Task2MorphF,
        Method::DiffHand,
        Method::DiffHandF,
        Method::ScheduleP1,
    ];

    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Task2Morph => "task2morph",
            Method::Task2MorphF => "task2morph-f",
            Method::DiffHand => "diffhand",
            Method::DiffHandF => "diffhand-f",
            Method::ScheduleP1 => "schedule-p1",
        }
    }

    /// Whether the run follows Task2Morph's schedule (start protection and, by default, a second
    /// controls-only start): `task2morph` and its control `schedule-p1`.
    pub fn uses_schedule(self) -> bool {
        matches!(self, Method::Task2Morph | Method::ScheduleP1)
    }

    /// Whether the morphology is frozen.
    pub fn freezes_morphology(self) -> bool {
        matches!(self, Method::DiffHandF | Method::Task2MorphF)
    }

    /// Whether the start morphology comes from the task-to-morphology network.
    pub fn uses_network(self) -> bool {
        matches!(self, Method::Task2Morph | Method::Task2MorphF)
    }
}

impl std::str::FromStr for Method {
    type Err = TaskError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                TaskError::Invalid(format!(
                    "unknown method {s:?} (known: task2morph, task2morph-f, diffhand, diffhand-f, schedule-p1)"
                ))
            })
    }
}

/// The L-BFGS-B iteration cap of a scenario's co-design runs (docs/scenarios.md §7), from its
/// definition ([`super::Scenario::max_iter`]; `design --help` lists them).
pub fn default_max_iter(scenario: super::Scenario) -> usize {
    scenario.max_iter()
}

/// Controls-only iterations at P_start before the joint phase of a `task2morph` run (measured
/// choice; docs/decisions.md, "The start protection").
pub const TASK2MORPH_CONTROL_PHASE: usize = 0;

/// The morphology scale of a `task2morph` run's joint phase (measured choice;
/// docs/decisions.md, "The start protection").
pub const TASK2MORPH_MORPH_SCALE: f64 = 30.0;

/// Joint-phase iterations of a `task2morph` run at [`TASK2MORPH_MORPH_SCALE`] before P moves
/// unscaled (measured choice; docs/decisions.md, "The start protection"; `None`: scaled
/// throughout).
pub const TASK2MORPH_PROTECTED_ITERS: Option<usize> = Some(50);

/// Whether a `task2morph` run also runs a controls-only start at P_start beside its joint start and
/// keeps the lower (measured choice; docs/evidence.md): the run then never ends above
/// `task2morph-f` from the same P_start.
pub const TASK2MORPH_TWO_STARTS: bool = true;

/// Settings of a co-design run.
#[derive(Clone, Debug, PartialEq)]
pub struct CodesignOptions {
    /// The method.
    pub method: Method,
    /// The initial (or frozen) morphology P_start; `None` = all ones. An unfrozen P_start outside the
    /// scenario's bounds is projected onto them (as L-BFGS-B does); a frozen one must be inside.
    pub init_morph: Option<[f64; NUM_PARAMS]>,
    /// Initial controls.
    pub controls: ControlInit,
    /// L-BFGS-B settings (`max_iter` 100 by default).
    pub lbfgsb: LbfgsbOptions,
    /// Stop (reason `Callback`) after the first iteration whose loss is at most this fraction
    /// of the first episode's loss (`None`: run to the optimiser's own stop).
    pub stop_at_fraction: Option<f64>,
    /// Before the joint [C; P] optimisation, this many L-BFGS-B iterations on the controls alone
    /// with P held at P_start (0: none), so that a good P_start is judged with fitted controls before the
    /// optimiser may move it. Their episodes count towards the run.
    pub control_phase_iters: usize,
    /// The optimiser sees `morph_scale · P` instead of P (1: unscaled). A scale above 1 shrinks
    /// the morphology's share of the first quasi-Newton steps, whose gradient is orders of
    /// magnitude larger than the controls'.
    pub morph_scale: f64,
    /// Joint-phase iterations at `morph_scale` before L-BFGS-B restarts with P unscaled for the
    /// rest of the budget (`None`: the whole joint phase is scaled). The scaled iterations keep
    /// the head start of a prediction P_pred; the unscaled ones let P move as freely as in `diffhand`.
    pub protected_iters: Option<usize>,
    /// Beside the (joint) run, a controls-only start at P_start with the same budget, on a second
    /// thread; the lower final loss is kept ([`crate::task::codesign_run`]). Ignored by
    /// [`codesign`] itself, which runs one start.
    pub two_starts: bool,
    /// With [`Self::two_starts`], the joint start begins from P = 1 instead of P_start (the
    /// controls-only start stays at P_start): the `cross` schedule (docs/mapping.md, "The cross
    /// schedule"); [`Self::for_scenario`] sets it from the registry.
    pub joint_from_one: bool,
}

impl CodesignOptions {
    /// Defaults for `method`: P_start = 1, zero controls, scipy's L-BFGS-B settings with maxiter 100;
    /// a `task2morph` run protects its start ([`TASK2MORPH_CONTROL_PHASE`],
    /// [`TASK2MORPH_MORPH_SCALE`] for [`TASK2MORPH_PROTECTED_ITERS`] iterations).
    pub fn new(method: Method) -> Self {
        let t2m = method.uses_schedule();
        Self {
            method,
            init_morph: None,
            controls: ControlInit::Zeros,
            lbfgsb: LbfgsbOptions::default(),
            stop_at_fraction: None,
            control_phase_iters: if t2m { TASK2MORPH_CONTROL_PHASE } else { 0 },
            morph_scale: if t2m { TASK2MORPH_MORPH_SCALE } else { 1.0 },
            protected_iters: if t2m {
                TASK2MORPH_PROTECTED_ITERS
            } else {
                None
            },
            two_starts: t2m && TASK2MORPH_TWO_STARTS,
            joint_from_one: false,
        }
    }

    /// [`Self::new`] with the schedule `scenario`'s registry line names for a `task2morph` run
    /// (the joint start from P = 1 under its `cross` schedule, [`super::Scenario::cross_schedule`]).
    pub fn for_scenario(method: Method, scenario: super::Scenario) -> Self {
        let mut o = Self::new(method);
        o.joint_from_one = o.two_starts && scenario.cross_schedule();
        o
    }
}

/// The outcome of a co-design run (the `design --out` file).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CodesignResult {
    /// Scenario name.
    pub scenario: String,
    /// Task features.
    pub task: Vec<f64>,
    /// Method name.
    pub method: String,
    /// Initial morphology (after projection onto the bounds).
    pub init_morph: [f64; NUM_PARAMS],
    /// Optimised morphology P (the last accepted iterate).
    pub morph: [f64; NUM_PARAMS],
    /// Optimised controls a (pre-tanh).
    pub controls: Vec<f64>,
    /// Loss at the optimised point.
    pub loss: f64,
    /// Unweighted terms at the optimised point.
    pub terms: BTreeMap<String, f64>,
    /// Loss of the first episode.
    pub initial_loss: f64,
    /// The lowest loss of any episode (line-search trial points included).
    pub best_loss: f64,
    /// Index of that episode.
    pub best_episode: usize,
    /// Its morphology.
    pub best_morph: [f64; NUM_PARAMS],
    /// Its controls.
    pub best_controls: Vec<f64>,
    /// Loss of every episode, in order.
    pub episode_losses: Vec<f64>,
    /// Number of episodes (forward + backward simulations) that gave a loss.
    pub episodes: usize,
    /// Number of episodes that failed (the simulation did not converge after its sub-step
    /// retries, or the loss or gradient was not finite); the line search backed off from them.
    /// They are not in `episodes` or `episode_losses`.
    pub failed_episodes: usize,
    /// L-BFGS-B iterations.
    pub iterations: usize,
    /// Why the optimiser stopped (a [`StopReason`] name).
    pub stop_reason: String,
    /// The stop reason as a sentence.
    pub stop_message: String,
    /// Wall time of the run in seconds.
    pub wall_time_s: f64,
    /// The task-to-morphology model that gave P_pred (task2morph methods): its file or bundled name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// The spread (standard deviation over the ensemble's members) of each component of the
    /// prediction P_pred (task2morph methods).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prediction_spread: Option<[f64; NUM_PARAMS]>,
    /// The starts of a run with several ([`crate::task::codesign_run`]); empty for one start.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub starts: Vec<crate::task::StartOutcome>,
}

impl CodesignResult {
    /// Relative loss reduction `1 − loss / initial_loss`.
    pub fn reduction(&self) -> f64 {
        1.0 - self.loss / self.initial_loss
    }
}

/// The stop reason of a run an observer stopped (`CodesignResult::stop_reason`).
pub const CANCELLED: &str = "Cancelled";

/// Runs a co-design optimisation on `task` (an observer returning `Break` stops it at the last
/// accepted iterate with stop reason [`CANCELLED`]): an optional controls-only phase at P_start
/// ([`CodesignOptions::control_phase_iters`]), then L-BFGS-B over [C; P] (or over C alone for a
/// frozen morphology) within one iteration and evaluation budget.
///
/// The steps: check the options and place P_start in the bounds, draw the start controls, run
/// the plan of phases (`task/codesign_phases.rs`: controls only, the protected joint
/// phase, the unscaled restart) one after the other, and report the last phase's iterate with
/// the run's episodes.
pub fn codesign(
    task: &Task,
    options: &CodesignOptions,
    observer: &mut dyn EpisodeObserver,
) -> Result<CodesignResult, TaskError> {
    let start = Instant::now();
    check_options(options)?;
    let p0 = start_morph(task, options)?;
    let a0 = options.controls.generate(task.control_dim())?;
    let state = RefCell::new(RunState::new(observer, &a0, p0));
    let plan = phases::plan(options);
    let end = phases::run_plan(task, options, &plan, &state, a0, p0)?;
    let st = state.into_inner();
    // The first episode failed: there is no point to back off to.
    if end.result.stop == StopReason::NonFiniteObjective {
        return Err(st.last_failure.unwrap_or_else(|| {
            TaskError::Invalid("the first episode's loss is not finite".into())
        }));
    }
    Ok(result(
        task,
        options,
        p0,
        st,
        end,
        start.elapsed().as_secs_f64(),
    ))
}

// The limits and the morphology scale: each at least 1 or positive (one limit per message: a
// user sets max_iter, rarely max_evals).
fn check_options(options: &CodesignOptions) -> Result<(), TaskError> {
    for (name, value) in [
        ("max_iter", options.lbfgsb.max_iter),
        ("max_evals", options.lbfgsb.max_evals),
    ] {
        if value == 0 {
            return Err(TaskError::Invalid(format!(
                "{name} must be at least 1, got 0"
            )));
        }
    }
    let scale = options.morph_scale;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(TaskError::Invalid(format!(
            "morph_scale {scale} is not a positive number"
        )));
    }
    Ok(())
}

// P_start: finite; a frozen one inside the bounds, an optimised one projected onto them.
fn start_morph(task: &Task, options: &CodesignOptions) -> Result<[f64; NUM_PARAMS], TaskError> {
    let mut p0 = options.init_morph.unwrap_or([1.0; NUM_PARAMS]);
    if p0.iter().any(|v| !v.is_finite()) {
        return Err(TaskError::Invalid(format!(
            "initial morphology {p0:?} is not finite"
        )));
    }
    if options.method.freezes_morphology() {
        task.bounds.check(&p0)?;
    } else {
        for (i, v) in p0.iter_mut().enumerate() {
            *v = v.clamp(task.bounds.lower[i], task.bounds.upper[i]);
        }
    }
    Ok(p0)
}

// The run's result: the last phase's iterate, its terms (from the episode that evaluated it),
// the best episode and every episode's loss.
fn result(
    task: &Task,
    options: &CodesignOptions,
    p0: [f64; NUM_PARAMS],
    st: RunState<'_>,
    end: phases::PlanEnd,
    wall_time_s: f64,
) -> CodesignResult {
    let res = end.result;
    let (a_final, p_final) = end.layout.split(&res.x);
    let terms = st
        .history
        .iter()
        .rev()
        .find(|(a, p, _)| a.as_slice() == a_final && *p == p_final)
        .map(|(_, _, t)| t.iter().map(|(n, v)| (n.to_string(), *v)).collect())
        .unwrap_or_default();
    CodesignResult {
        scenario: task.scenario.name().to_string(),
        task: task.features.clone(),
        method: options.method.name().to_string(),
        init_morph: p0,
        morph: p_final,
        controls: a_final.to_vec(),
        loss: res.f,
        terms,
        initial_loss: st.losses.first().copied().unwrap_or(f64::NAN),
        best_loss: st.best,
        best_episode: st.best_index,
        best_morph: st.best_p,
        best_controls: st.best_a,
        episodes: st.losses.len(),
        failed_episodes: st.failed,
        episode_losses: st.losses,
        iterations: end.iterations_before + res.iterations,
        stop_reason: if st.cancelled {
            CANCELLED.to_string()
        } else {
            res.stop.name().to_string()
        },
        stop_message: if st.cancelled {
            "cancelled: an observer stopped the run".to_string()
        } else {
            res.stop.to_string()
        },
        wall_time_s,
        model: None,
        prediction_spread: None,
        starts: Vec::new(),
    }
}
