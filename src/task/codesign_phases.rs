//! The phases of a co-design run (`super::codesign()`) as a plan and one loop over it: an
//! optional controls-only phase at P_start, the joint phase over [C; P] (scaled by the morphology
//! scale for its protected iterations) and the unscaled restart, or for a frozen morphology one
//! controls-only phase (docs/scenarios.md §7; docs/decisions.md, "The start protection").
//!
//! Each phase is one L-BFGS-B run from where the previous one stopped; the episodes, the best
//! episode and the observer are shared by all of them (`RunState`).

use std::cell::RefCell;
use std::ops::ControlFlow;

use super::Task;
use super::codesign::CodesignOptions;
use super::episode::{Episode, GradientMode};
use super::error::TaskError;
use super::observer::{EpisodeObserver, EpisodeRecord};
use crate::morph::NUM_PARAMS;
use crate::optim::{LbfgsbOptions, LbfgsbResult, OptimError, StopReason, minimize_bounded};

// (a, P, terms) of every episode.
type History = Vec<(Vec<f64>, [f64; NUM_PARAMS], Vec<(&'static str, f64)>)>;

/// What the phases of one run share: the observer, every episode's loss, the best episode.
pub(super) struct RunState<'o> {
    observer: &'o mut dyn EpisodeObserver,
    /// Loss of every episode, in order.
    pub(super) losses: Vec<f64>,
    /// The lowest loss, its episode, controls and morphology.
    pub(super) best: f64,
    pub(super) best_index: usize,
    pub(super) best_a: Vec<f64>,
    pub(super) best_p: [f64; NUM_PARAMS],
    /// (a, P, terms) of every episode, to report the terms at the final iterate.
    pub(super) history: History,
    /// Failed episodes and the last failure.
    pub(super) failed: usize,
    pub(super) last_failure: Option<TaskError>,
    /// An observer asked to stop: later evaluations end the run at the last accepted iterate.
    pub(super) cancelled: bool,
}

impl<'o> RunState<'o> {
    /// No episode yet; the best is the start (a0, p0) at an infinite loss.
    pub(super) fn new(
        observer: &'o mut dyn EpisodeObserver,
        a0: &[f64],
        p0: [f64; NUM_PARAMS],
    ) -> Self {
        Self {
            observer,
            losses: Vec::new(),
            best: f64::INFINITY,
            best_index: 0,
            best_a: a0.to_vec(),
            best_p: p0,
            history: Vec::new(),
            failed: 0,
            last_failure: None,
            cancelled: false,
        }
    }
}

/// How the optimiser's vector x maps to (a, P) in one phase of a run.
#[derive(Clone, Copy)]
pub(super) struct Layout {
    nc: usize,
    // Some(P): the morphology is held at P (not part of x).
    held: Option<[f64; NUM_PARAMS]>,
    // x holds scale · P after the controls.
    scale: f64,
}

impl Layout {
    /// (a, P) of an optimiser vector.
    pub(super) fn split<'x>(&self, x: &'x [f64]) -> (&'x [f64], [f64; NUM_PARAMS]) {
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

/// One phase of a run's plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Phase {
    /// The controls alone, P held at P_start, for at most `max_iter` iterations; `note`: the
    /// observer is told (the warm phase of a co-design; a frozen run says nothing).
    Controls { max_iter: usize, note: bool },
    /// Controls and P, x holding `scale · P`, for the iterations the earlier phases left; with
    /// `protected: Some(k)` (a scale other than 1 and k below what is left) only k of them, the
    /// rest left to the `Phase::Restart`.
    Joint {
        scale: f64,
        protected: Option<usize>,
    },
    /// Controls and P unscaled, for what a protected joint phase left (none: skipped).
    Restart,
}

/// The phases of a run: a frozen morphology runs the controls alone; a co-design runs the
/// optional warm phase, the joint phase and its unscaled restart.
pub(super) fn plan(options: &CodesignOptions) -> Vec<Phase> {
    let max_iter = options.lbfgsb.max_iter;
    if options.method.freezes_morphology() {
        return vec![Phase::Controls {
            max_iter,
            note: false,
        }];
    }
    let mut plan = Vec::new();
    if options.control_phase_iters > 0 {
        plan.push(Phase::Controls {
            max_iter: options.control_phase_iters.min(max_iter),
            note: true,
        });
    }
    let scale = options.morph_scale;
    let protected = options.protected_iters.filter(|_| scale != 1.0);
    plan.push(Phase::Joint { scale, protected });
    plan.push(Phase::Restart);
    plan
}

/// Where a plan stopped: the last phase's result and layout, and the iterations of the phases
/// before it.
pub(super) struct PlanEnd {
    pub(super) layout: Layout,
    pub(super) result: LbfgsbResult,
    pub(super) iterations_before: usize,
}

/// Runs the phases of `plan` in turn from (a0, p0), each from where the previous one stopped,
/// until the plan ends or the run may not go on (`goes_on`).
pub(super) fn run_plan(
    task: &Task,
    options: &CodesignOptions,
    plan: &[Phase],
    state: &RefCell<RunState<'_>>,
    a0: Vec<f64>,
    p0: [f64; NUM_PARAMS],
) -> Result<PlanEnd, TaskError> {
    let nc = task.control_dim();
    let (mut a, mut p) = (a0, p0);
    let mut iterations_before = 0;
    let mut end: Option<(Phase, PlanEnd)> = None;
    // the iterations a protected joint phase leaves to the restart.
    let mut restart_iters = None;
    for &phase in plan {
        if let Some((prev, last)) = &end {
            let left = options
                .lbfgsb
                .max_iter
                .saturating_sub(iterations_before + last.result.iterations);
            if !goes_on(*prev, &last.result, left, state, options) {
                break;
            }
            iterations_before += last.result.iterations;
            let (a_prev, p_prev) = last.layout.split(&last.result.x);
            (a, p) = (a_prev.to_vec(), p_prev);
        }
        let left = options.lbfgsb.max_iter.saturating_sub(iterations_before);
        let (layout, max_iter) = match phase {
            Phase::Controls { max_iter, note } => {
                if note {
                    state
                        .borrow_mut()
                        .observer
                        .on_note("controls only at P_start (morphology held)");
                }
                let held = Layout {
                    nc,
                    held: Some(p0),
                    scale: options.morph_scale,
                };
                (held, max_iter)
            }
            Phase::Joint { scale, protected } => {
                let k = protected.filter(|&k| k < left);
                restart_iters = k.map(|k| left - k);
                (
                    Layout {
                        nc,
                        held: None,
                        scale,
                    },
                    k.unwrap_or(left),
                )
            }
            Phase::Restart => match restart_iters {
                Some(iters) => (
                    Layout {
                        nc,
                        held: None,
                        scale: 1.0,
                    },
                    iters,
                ),
                None => break,
            },
        };
        if layout.held.is_none() {
            state
                .borrow_mut()
                .observer
                .on_note(&joint_note(layout.scale, max_iter));
        }
        let leg = Leg::new(
            task,
            options,
            layout,
            &a,
            &p,
            max_iter,
            state.borrow().losses.len(),
        );
        let result = run_phase(
            task,
            state,
            &leg,
            options.stop_at_fraction,
            iterations_before,
        )?;
        end = Some((
            phase,
            PlanEnd {
                layout,
                result,
                iterations_before,
            },
        ));
    }
    end.map(|(_, e)| e)
        .ok_or_else(|| TaskError::Invalid("a co-design plan without a phase".into()))
}

// Whether the run goes on after `prev` stopped with `last`, `left` iterations of the budget left:
// not after a cancel or with no evaluation left; after the warm phase, not with no iteration
// left; after a joint phase, not when it stopped on the callback, a failed first episode or
// the evaluation limit.
fn goes_on(
    prev: Phase,
    last: &LbfgsbResult,
    left: usize,
    state: &RefCell<RunState<'_>>,
    options: &CodesignOptions,
) -> bool {
    let st = state.borrow();
    if st.cancelled || options.lbfgsb.max_evals <= st.losses.len() {
        return false;
    }
    match prev {
        Phase::Controls { .. } => left > 0,
        Phase::Joint { .. } | Phase::Restart => !matches!(
            last.stop,
            StopReason::Callback | StopReason::NonFiniteObjective | StopReason::MaxEvaluations
        ),
    }
}

// What the observer is told as a joint phase starts.
fn joint_note(scale: f64, iters: usize) -> String {
    if scale == 1.0 {
        "joint: controls and P".to_string()
    } else {
        format!("joint, P protected (scaled ×{scale}) for {iters} iterations")
    }
}

// One phase's L-BFGS-B run: its layout, start x0, box [lower, upper] and settings.
struct Leg {
    layout: Layout,
    x0: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    lbfgsb: LbfgsbOptions,
}

impl Leg {
    // The phase from (a, P) for at most `max_iter` iterations and the evaluations that
    // `used_evals` earlier episodes left; the controls within [-1, 1], `scale · P` within the
    // scaled bounds.
    fn new(
        task: &Task,
        options: &CodesignOptions,
        layout: Layout,
        a: &[f64],
        p: &[f64; NUM_PARAMS],
        max_iter: usize,
        used_evals: usize,
    ) -> Self {
        let nc = a.len();
        let (mut x0, mut lower, mut upper) = (a.to_vec(), vec![-1.0; nc], vec![1.0; nc]);
        if layout.held.is_none() {
            let s = layout.scale;
            x0.extend(p.iter().map(|p| p * s));
            lower.extend(task.bounds.lower.iter().map(|v| v * s));
            upper.extend(task.bounds.upper.iter().map(|v| v * s));
        }
        let mut lbfgsb = options.lbfgsb.clone();
        lbfgsb.max_iter = max_iter;
        lbfgsb.max_evals = options.lbfgsb.max_evals - used_evals;
        Self {
            layout,
            x0,
            lower,
            upper,
            lbfgsb,
        }
    }
}

// One L-BFGS-B phase of a run, after `iterations_before` iterations of earlier phases.
fn run_phase(
    task: &Task,
    state: &RefCell<RunState<'_>>,
    leg: &Leg,
    stop_at_fraction: Option<f64>,
    iterations_before: usize,
) -> Result<LbfgsbResult, TaskError> {
    let layout = leg.layout;
    let objective = |x: &[f64]| evaluate(task, state, layout, x);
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
    minimize_bounded(
        objective,
        &leg.x0,
        &leg.lower,
        &leg.upper,
        &leg.lbfgsb,
        callback,
    )
    .map_err(|e| match e {
        OptimError::Objective { source, .. } => source,
        other => TaskError::Invalid(format!("optimiser: {other}")),
    })
}

// The objective at x: one episode, logged and shown to the observer. A failed episode (the
// simulation did not converge, or a non-finite loss or gradient) is an infinite loss: the line
// search backs off from it and the run goes on.
fn evaluate(
    task: &Task,
    state: &RefCell<RunState<'_>>,
    layout: Layout,
    x: &[f64],
) -> Result<(f64, Vec<f64>), TaskError> {
    if state.borrow().cancelled {
        return Ok((f64::INFINITY, vec![0.0; x.len()]));
    }
    let (a, p) = layout.split(x);
    let failed = |why: TaskError| -> Result<(f64, Vec<f64>), TaskError> {
        let mut st = state.borrow_mut();
        st.failed += 1;
        st.last_failure = Some(why);
        Ok((f64::INFINITY, vec![0.0; x.len()]))
    };
    let mode = if layout.held.is_some() {
        GradientMode::Controls
    } else {
        GradientMode::Full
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
}

#[cfg(test)]
mod tests {
    use std::ops::ControlFlow;

    use super::{Phase, plan};
    use crate::task::{CodesignOptions, EpisodeObserver, Method, Scenario, Task, codesign};

    #[test]
    fn the_plan_of_each_method() {
        let frozen = plan(&CodesignOptions::new(Method::DiffHandF));
        assert_eq!(
            frozen,
            [Phase::Controls {
                max_iter: 100,
                note: false
            }]
        );
        let free = plan(&CodesignOptions::new(Method::DiffHand));
        let unprotected = Phase::Joint {
            scale: 1.0,
            protected: None,
        };
        assert_eq!(free, [unprotected, Phase::Restart]);
        let mut o = CodesignOptions::new(Method::Task2Morph);
        o.control_phase_iters = 200;
        let t2m = plan(&o);
        assert_eq!(
            t2m[0],
            Phase::Controls {
                max_iter: 100,
                note: true
            }
        );
        assert!(matches!(t2m[1], Phase::Joint { protected: Some(50), scale } if scale > 1.0));
        assert_eq!(t2m[2], Phase::Restart);
    }

    // counts the iterations the observers see.
    struct Count(usize);
    impl EpisodeObserver for Count {
        fn on_iteration(&mut self, iteration: usize, _: f64, _: usize) -> ControlFlow<()> {
            self.0 += 1;
            assert_eq!(
                iteration, self.0,
                "the run's iterations, counted across its phases"
            );
            ControlFlow::Continue(())
        }
    }

    #[test]
    fn a_controls_phase_that_takes_the_whole_budget_counts_its_iterations_once() {
        let task = Task::new(Scenario::Probe, &Scenario::Probe.default_task()).unwrap();
        let mut o = CodesignOptions::new(Method::DiffHand);
        o.lbfgsb.max_iter = 3;
        o.control_phase_iters = 3;
        o.controls = crate::task::ControlInit::Uniform(1);
        let mut seen = Count(0);
        let r = codesign(&task, &o, &mut seen).unwrap();
        assert!(seen.0 > 0);
        assert_eq!(r.iterations, seen.0);
        // the controls phase used the budget (P never moved: the joint phase had no iteration
        // left), or it converged first and the joint phase ran on.
        assert!(
            r.morph == [1.0; 9] || r.stop_reason != "MaxIterations",
            "{r:?}"
        );
    }
}
