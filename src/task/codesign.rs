//! Co-design runs (docs/scenarios.md §7): bounded L-BFGS-B over [C; P] (`diffhand`, from P = 1 or
//! any start P_start) or over C alone with P frozen (`diffhand-f`). One episode is one forward + backward
//! simulation; every episode's loss is logged, and an [`EpisodeObserver`] sees each episode and
//! each new best (the hook of the Rerun recorder) and can stop the run.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::time::Instant;

use serde::Serialize;

use super::Task;
use super::controls::ControlInit;
use super::episode::{Episode, GradientMode};
use super::error::TaskError;
use super::observer::{EpisodeObserver, EpisodeRecord};
use crate::morph::NUM_PARAMS;
use crate::optim::{LbfgsbOptions, OptimError, StopReason, minimize_bounded};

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
/// definition: 500 for Finger Reach, 100 for Flip Box and Rotate Plank, as in DiffHand and the
/// reference.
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
        }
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

// (a, P, terms) of every episode.
type History = Vec<(Vec<f64>, [f64; NUM_PARAMS], Vec<(&'static str, f64)>)>;

struct RunState<'o> {
    observer: &'o mut dyn EpisodeObserver,
    losses: Vec<f64>,
    best: f64,
    best_index: usize,
    best_a: Vec<f64>,
    best_p: [f64; NUM_PARAMS],
    // (a, P, terms) of every episode, to report the terms at the final iterate.
    history: History,
    // failed episodes and the last failure.
    failed: usize,
    last_failure: Option<TaskError>,
    // an observer asked to stop: later evaluations end the run at the last accepted iterate.
    cancelled: bool,
}

// how the optimiser's vector x maps to (a, P) in one phase of a run.
#[derive(Clone, Copy)]
struct Layout {
    nc: usize,
    // Some(P): the morphology is held at P (not part of x).
    held: Option<[f64; NUM_PARAMS]>,
    // x holds scale · P after the controls.
    scale: f64,
}

impl Layout {
    // (a, P) of an optimiser vector.
    fn split<'x>(&self, x: &'x [f64]) -> (&'x [f64], [f64; NUM_PARAMS]) {
        let p = match self.held {
            Some(p) => p,
            None => {
                let mut p = [0.0; NUM_PARAMS];
                for (pi, xi) in p.iter_mut().zip(&x[self.nc..self.nc + NUM_PARAMS]) {
                    *pi = xi / self.scale;
                }
                p
            }
        };
        (&x[..self.nc], p)
    }
}

// one L-BFGS-B phase of a run from x0 on the box [lower, upper], after `iterations_before`
// iterations of earlier phases.
#[allow(clippy::too_many_arguments)]
fn run_phase(
    task: &Task,
    state: &RefCell<RunState<'_>>,
    layout: Layout,
    x0: &[f64],
    lower: &[f64],
    upper: &[f64],
    lbfgsb: &LbfgsbOptions,
    stop_at_fraction: Option<f64>,
    iterations_before: usize,
) -> Result<crate::optim::LbfgsbResult, TaskError> {
    let mode = if layout.held.is_some() {
        GradientMode::Controls
    } else {
        GradientMode::Full
    };
    let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), TaskError> {
        if state.borrow().cancelled {
            return Ok((f64::INFINITY, vec![0.0; x.len()]));
        }
        let (a, p) = layout.split(x);
        // A failed episode (the simulation did not converge, or a non-finite loss or gradient)
        // is an infinite loss: the line search backs off from it and the run goes on.
        let failed = |why: TaskError| -> Result<(f64, Vec<f64>), TaskError> {
            let mut st = state.borrow_mut();
            st.failed += 1;
            st.last_failure = Some(why);
            Ok((f64::INFINITY, vec![0.0; x.len()]))
        };
        let ep: Episode = match task.episode(a, &p, mode) {
            Ok(ep) => ep,
            Err(e @ TaskError::Sim(_)) => return failed(e),
            Err(e) => return Err(e),
        };
        let mut grad = ep.dl_da.clone();
        if layout.held.is_none() {
            grad.extend(ep.dl_dp.iter().map(|g| g / layout.scale));
        }
        if !ep.loss.is_finite() || grad.iter().any(|g| !g.is_finite()) {
            return failed(TaskError::Invalid(format!(
                "the episode's loss {} or its gradient is not finite",
                ep.loss
            )));
        }
        let mut st = state.borrow_mut();
        let index = st.losses.len();
        st.losses.push(ep.loss);
        st.history.push((a.to_vec(), p, ep.terms.clone()));
        let rec = EpisodeRecord {
            index,
            loss: ep.loss,
            terms: &ep.terms,
            morph: &p,
            controls: a,
            dl_dp: &ep.dl_dp,
        };
        let mut flow = st.observer.on_episode(task, &rec);
        if ep.loss < st.best {
            st.best = ep.loss;
            st.best_index = index;
            st.best_a = a.to_vec();
            st.best_p = p;
            if st.observer.on_best(task, &rec).is_break() {
                flow = ControlFlow::Break(());
            }
        }
        st.cancelled |= flow.is_break();
        Ok((ep.loss, grad))
    };
    let callback = |info: &crate::optim::IterationInfo<'_>| {
        let mut st = state.borrow_mut();
        let (_, p) = layout.split(info.x);
        let episodes = st.losses.len();
        // Observers count the run's iterations, across its phases.
        let iteration = iterations_before + info.iteration;
        let a = st.observer.on_iteration(iteration, info.f, episodes);
        let b = st.observer.on_iterate(task, iteration, &p, info.f);
        st.cancelled |= a.is_break() || b.is_break();
        if st.cancelled {
            return ControlFlow::Break(());
        }
        let first = st.losses.first().copied().unwrap_or(f64::INFINITY);
        match stop_at_fraction {
            Some(frac) if info.f <= frac * first => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        }
    };
    minimize_bounded(objective, x0, lower, upper, lbfgsb, callback).map_err(|e| match e {
        OptimError::Objective { source, .. } => source,
        other => TaskError::Invalid(format!("optimiser: {other}")),
    })
}

/// The stop reason of a run an observer stopped (`CodesignResult::stop_reason`).
pub const CANCELLED: &str = "Cancelled";

/// Runs a co-design optimisation on `task` (an observer returning `Break` stops it at the last
/// accepted iterate with stop reason [`CANCELLED`]): an optional controls-only phase at P_start
/// ([`CodesignOptions::control_phase_iters`]), then L-BFGS-B over [C; P] (or over C alone for a
/// frozen morphology) within one iteration and evaluation budget.
pub fn codesign(
    task: &Task,
    options: &CodesignOptions,
    observer: &mut dyn EpisodeObserver,
) -> Result<CodesignResult, TaskError> {
    let start = Instant::now();
    let nc = task.control_dim();
    let frozen = options.method.freezes_morphology();
    let mut p0 = options.init_morph.unwrap_or([1.0; NUM_PARAMS]);
    if p0.iter().any(|v| !v.is_finite()) {
        return Err(TaskError::Invalid(format!(
            "initial morphology {p0:?} is not finite"
        )));
    }
    // (one limit per message: a user sets max_iter, rarely max_evals)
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
    if frozen {
        task.bounds.check(&p0)?;
    } else {
        for (i, v) in p0.iter_mut().enumerate() {
            *v = v.clamp(task.bounds.lower[i], task.bounds.upper[i]);
        }
    }
    let a0 = options.controls.generate(nc)?;
    let state = RefCell::new(RunState {
        observer,
        losses: Vec::new(),
        best: f64::INFINITY,
        best_index: 0,
        best_a: a0.clone(),
        best_p: p0,
        history: Vec::new(),
        failed: 0,
        last_failure: None,
        cancelled: false,
    });
    let controls_lower = vec![-1.0; nc];
    let controls_upper = vec![1.0; nc];
    let held = Layout {
        nc,
        held: Some(p0),
        scale,
    };
    // The controls-only warm phase (co-design only).
    let mut a_start = a0;
    let mut phase_iterations = 0;
    let mut last = None;
    if !frozen && options.control_phase_iters > 0 {
        state
            .borrow_mut()
            .observer
            .on_note("controls only at P_start (morphology held)");
        let mut lb = options.lbfgsb.clone();
        lb.max_iter = options.control_phase_iters.min(options.lbfgsb.max_iter);
        let res = run_phase(
            task,
            &state,
            held,
            &a_start,
            &controls_lower,
            &controls_upper,
            &lb,
            options.stop_at_fraction,
            0,
        )?;
        a_start = res.x.clone();
        phase_iterations = res.iterations;
        last = Some(res);
    }
    let remaining_iters = options.lbfgsb.max_iter.saturating_sub(phase_iterations);
    let used_evals = state.borrow().losses.len();
    let cancelled = state.borrow().cancelled && last.is_some();
    let (layout, res) =
        if remaining_iters == 0 || options.lbfgsb.max_evals <= used_evals || cancelled {
            (held, last.expect("a controls phase ran"))
        } else if frozen {
            let res = run_phase(
                task,
                &state,
                held,
                &a_start,
                &controls_lower,
                &controls_upper,
                &options.lbfgsb,
                options.stop_at_fraction,
                0,
            )?;
            (held, res)
        } else {
            // The scaled joint phase, then (with `protected_iters`) an unscaled restart.
            let protected = options
                .protected_iters
                .filter(|&k| scale != 1.0 && k < remaining_iters);
            let mut phases = vec![(scale, protected.unwrap_or(remaining_iters))];
            if let Some(k) = protected {
                phases.push((1.0, remaining_iters - k));
            }
            let mut x_start = a_start;
            let mut p_start = p0;
            let mut done: Option<(Layout, crate::optim::LbfgsbResult)> = None;
            for (phase_scale, iters) in phases {
                if let Some((layout, prev)) = &done {
                    let used = state.borrow().losses.len();
                    if state.borrow().cancelled
                        || matches!(
                            prev.stop,
                            StopReason::Callback
                                | StopReason::NonFiniteObjective
                                | StopReason::MaxEvaluations
                        )
                        || options.lbfgsb.max_evals <= used
                    {
                        break;
                    }
                    phase_iterations += prev.iterations;
                    let (a, p) = layout.split(&prev.x);
                    x_start = a.to_vec();
                    p_start = p;
                }
                let used_evals = state.borrow().losses.len();
                state.borrow_mut().observer.on_note(&if phase_scale == 1.0 {
                    "joint: controls and P".to_string()
                } else {
                    format!("joint, P protected (scaled ×{phase_scale}) for {iters} iterations")
                });
                let joint = Layout {
                    nc,
                    held: None,
                    scale: phase_scale,
                };
                let mut x0 = x_start.clone();
                x0.extend(p_start.iter().map(|p| p * phase_scale));
                let mut lower = controls_lower.clone();
                let mut upper = controls_upper.clone();
                lower.extend(task.bounds.lower.iter().map(|v| v * phase_scale));
                upper.extend(task.bounds.upper.iter().map(|v| v * phase_scale));
                let mut lb = options.lbfgsb.clone();
                lb.max_iter = iters;
                lb.max_evals = options.lbfgsb.max_evals - used_evals;
                let res = run_phase(
                    task,
                    &state,
                    joint,
                    &x0,
                    &lower,
                    &upper,
                    &lb,
                    options.stop_at_fraction,
                    phase_iterations,
                )?;
                done = Some((joint, res));
            }
            done.expect("the joint phase ran")
        };
    let st = state.into_inner();
    // The first episode failed: there is no point to back off to.
    if res.stop == StopReason::NonFiniteObjective {
        return Err(st.last_failure.unwrap_or_else(|| {
            TaskError::Invalid("the first episode's loss is not finite".into())
        }));
    }
    let (a_final, p_final) = layout.split(&res.x);
    let terms = st
        .history
        .iter()
        .rev()
        .find(|(a, p, _)| a.as_slice() == a_final && *p == p_final)
        .map(|(_, _, t)| t.iter().map(|(n, v)| (n.to_string(), *v)).collect())
        .unwrap_or_default();
    Ok(CodesignResult {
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
        iterations: phase_iterations + res.iterations,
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
        wall_time_s: start.elapsed().as_secs_f64(),
        model: None,
        prediction_spread: None,
        starts: Vec::new(),
    })
}
