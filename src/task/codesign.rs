//! Co-design runs (scenarios.md §7): bounded L-BFGS-B over [C; P] (`diffhand`, from P = 1 or any
//! P0) or over C alone with P frozen (`diffhand-f`). One episode is one forward + backward
//! simulation; every episode's loss is logged, and an [`EpisodeObserver`] sees each episode and
//! each new best (the hook of the Rerun recorder) and can stop the run.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::time::Instant;

use serde::Serialize;

use super::controls::ControlInit;
use super::episode::{Episode, GradientMode};
use super::error::TaskError;
use super::observer::{EpisodeObserver, EpisodeRecord};
use super::scenario::Task;
use crate::optim::{LbfgsbOptions, OptimError, StopReason, minimize_bounded};

/// A co-design method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Optimise controls and morphology [C; P] (DiffHand; Task2Morph starts it from a predicted P0).
    DiffHand,
    /// Optimise the controls only, the morphology frozen (DiffHand-F).
    DiffHandF,
}

impl Method {
    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Method::DiffHand => "diffhand",
            Method::DiffHandF => "diffhand-f",
        }
    }

    /// Whether the morphology is frozen.
    pub fn freezes_morphology(self) -> bool {
        self == Method::DiffHandF
    }
}

impl std::str::FromStr for Method {
    type Err = TaskError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "diffhand" => Ok(Method::DiffHand),
            "diffhand-f" => Ok(Method::DiffHandF),
            _ => Err(TaskError::Invalid(format!(
                "unknown method {s:?} (known: diffhand, diffhand-f)"
            ))),
        }
    }
}

/// Settings of a co-design run.
#[derive(Clone, Debug, PartialEq)]
pub struct CodesignOptions {
    /// The method.
    pub method: Method,
    /// The initial (or frozen) morphology P0; `None` = all ones. An unfrozen P0 outside the
    /// scenario's bounds is projected onto them (as L-BFGS-B does); a frozen one must be inside.
    pub init_morph: Option<[f64; 9]>,
    /// Initial controls.
    pub controls: ControlInit,
    /// L-BFGS-B settings (`max_iter` 100 by default).
    pub lbfgsb: LbfgsbOptions,
    /// Stop (reason `Callback`) after the first iteration whose loss is at most this fraction
    /// of the first episode's loss (`None`: run to the optimiser's own stop).
    pub stop_at_fraction: Option<f64>,
}

impl CodesignOptions {
    /// Defaults for `method`: P0 = 1, zero controls, scipy's L-BFGS-B settings with maxiter 100.
    pub fn new(method: Method) -> Self {
        Self {
            method,
            init_morph: None,
            controls: ControlInit::Zeros,
            lbfgsb: LbfgsbOptions::default(),
            stop_at_fraction: None,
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
    pub init_morph: [f64; 9],
    /// Optimised morphology P (the last accepted iterate).
    pub morph: [f64; 9],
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
    pub best_morph: [f64; 9],
    /// Its controls.
    pub best_controls: Vec<f64>,
    /// Loss of every episode, in order.
    pub episode_losses: Vec<f64>,
    /// Number of episodes (forward + backward simulations).
    pub episodes: usize,
    /// L-BFGS-B iterations.
    pub iterations: usize,
    /// Why the optimiser stopped (a [`StopReason`] name).
    pub stop_reason: String,
    /// The stop reason as a sentence.
    pub stop_message: String,
    /// Wall time of the run in seconds.
    pub wall_time_s: f64,
}

impl CodesignResult {
    /// Relative loss reduction `1 − loss / initial_loss`.
    pub fn reduction(&self) -> f64 {
        1.0 - self.loss / self.initial_loss
    }
}

// (x, terms) of every episode.
type History = Vec<(Vec<f64>, Vec<(&'static str, f64)>)>;

struct RunState<'o> {
    observer: &'o mut dyn EpisodeObserver,
    losses: Vec<f64>,
    best: f64,
    best_index: usize,
    best_x: Vec<f64>,
    // (x, terms) of every episode, to report the terms at the final iterate.
    history: History,
    // an observer asked to stop: later evaluations end the run at the last accepted iterate.
    cancelled: bool,
}

/// The stop reason of a run an observer stopped (`CodesignResult::stop_reason`).
pub const CANCELLED: &str = "Cancelled";

/// Runs a co-design optimisation on `task`; an observer returning `Break` stops it at the last
/// accepted iterate with stop reason [`CANCELLED`].
pub fn codesign(
    task: &Task,
    options: &CodesignOptions,
    observer: &mut dyn EpisodeObserver,
) -> Result<CodesignResult, TaskError> {
    let start = Instant::now();
    let nc = task.control_dim();
    let frozen = options.method.freezes_morphology();
    let mut p0 = options.init_morph.unwrap_or([1.0; 9]);
    if p0.iter().any(|v| !v.is_finite()) {
        return Err(TaskError::Invalid(format!(
            "initial morphology {p0:?} is not finite"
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
    let mut x0 = a0.clone();
    let mut lower = vec![-1.0; nc];
    let mut upper = vec![1.0; nc];
    if !frozen {
        x0.extend_from_slice(&p0);
        lower.extend_from_slice(&task.bounds.lower);
        upper.extend_from_slice(&task.bounds.upper);
    }
    let state = RefCell::new(RunState {
        observer,
        losses: Vec::new(),
        best: f64::INFINITY,
        best_index: 0,
        best_x: x0.clone(),
        history: Vec::new(),
        cancelled: false,
    });
    let split = |x: &[f64]| -> [f64; 9] {
        if frozen {
            p0
        } else {
            let mut p = [0.0; 9];
            p.copy_from_slice(&x[nc..nc + 9]);
            p
        }
    };
    let mode = if frozen {
        GradientMode::Controls
    } else {
        GradientMode::Full
    };
    let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), TaskError> {
        if state.borrow().cancelled {
            return Ok((f64::INFINITY, vec![0.0; x.len()]));
        }
        let p = split(x);
        let a = &x[..nc];
        let ep: Episode = match task.episode(a, &p, mode) {
            Ok(ep) => ep,
            // A failed simulation (Newton did not converge) ends the run cleanly at the last
            // accepted iterate (NonFiniteObjective) instead of aborting it.
            Err(TaskError::Sim(_)) => return Ok((f64::INFINITY, vec![0.0; x.len()])),
            Err(e) => return Err(e),
        };
        let mut grad = ep.dl_da.clone();
        if !frozen {
            grad.extend_from_slice(&ep.dl_dp);
        }
        let mut st = state.borrow_mut();
        let index = st.losses.len();
        st.losses.push(ep.loss);
        st.history.push((x.to_vec(), ep.terms.clone()));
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
            st.best_x = x.to_vec();
            if st.observer.on_best(task, &rec).is_break() {
                flow = ControlFlow::Break(());
            }
        }
        st.cancelled |= flow.is_break();
        Ok((ep.loss, grad))
    };
    let callback = |info: &crate::optim::IterationInfo<'_>| {
        let mut st = state.borrow_mut();
        let flow = st
            .observer
            .on_iteration(info.iteration, info.f, info.evaluations);
        st.cancelled |= flow.is_break();
        if st.cancelled {
            return ControlFlow::Break(());
        }
        let first = st.losses.first().copied().unwrap_or(f64::INFINITY);
        match options.stop_at_fraction {
            Some(frac) if info.f <= frac * first => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        }
    };
    let res = minimize_bounded(objective, &x0, &lower, &upper, &options.lbfgsb, callback).map_err(
        |e| match e {
            OptimError::Objective { source, .. } => source,
            other => TaskError::Invalid(format!("optimiser: {other}")),
        },
    )?;
    let st = state.into_inner();
    let terms = st
        .history
        .iter()
        .rev()
        .find(|(x, _)| *x == res.x)
        .map(|(_, t)| t.iter().map(|(n, v)| (n.to_string(), *v)).collect())
        .unwrap_or_default();
    Ok(CodesignResult {
        scenario: task.scenario.name().to_string(),
        task: task.features.clone(),
        method: options.method.name().to_string(),
        init_morph: p0,
        morph: split(&res.x),
        controls: res.x[..nc].to_vec(),
        loss: res.f,
        terms,
        initial_loss: st.losses.first().copied().unwrap_or(f64::NAN),
        best_loss: st.best,
        best_episode: st.best_index,
        best_morph: split(&st.best_x),
        best_controls: st.best_x[..nc].to_vec(),
        episodes: st.losses.len(),
        episode_losses: st.losses,
        iterations: res.iterations,
        stop_reason: if st.cancelled {
            CANCELLED.to_string()
        } else {
            format!("{:?}", res.stop)
        },
        stop_message: if st.cancelled {
            "cancelled: an observer stopped the run".to_string()
        } else {
            res.stop.to_string()
        },
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Shorthand: the stop reason is a convergence test.
pub fn converged(reason: StopReason) -> bool {
    reason.is_converged()
}
