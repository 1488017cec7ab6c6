//! The search for the best frozen P of one task (docs/mapping.md, "The ceiling of a fixed-P
//! mapping"): the controls-only run at P = 1 and at the prediction (exactly `diffhand-f` and
//! `task2morph-f`), then from each of them (and from random points of the box) projected,
//! normalised gradient descent on P in the box-normalised space, the gradient the envelope
//! theorem's ∂L/∂P at the run's final controls, a step kept only when the re-optimised
//! controls-only loss is lower. `experiment ceiling` runs it per validation task, the mapping's
//! ground truth (`experiment mapping --truth`, the studio's Mapping view) per swept feature value.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::morph::NUM_PARAMS;
use crate::task::{CancelFlag, ControlInit, GradientMode, Method, Task, codesign};
use crate::train::{TrainError, run_options};

/// The first step of every descent, in the box-normalised space (each component of P scaled to
/// [0, 1] over its bounds; the step is the Euclidean length of the move there).
pub(crate) const INITIAL_STEP: f64 = 0.3;

/// The longest step a descent takes (an accepted step grows the next by half).
pub(crate) const MAX_STEP: f64 = 0.6;

/// Where the best frozen P came from: the descent from P = 1.
pub(crate) const FROM_P1: &str = "p1";
/// Where the best frozen P came from: the descent from the network's prediction (random starts
/// are `random1`, `random2`, ...).
pub(crate) const FROM_PREDICTED: &str = "predicted";

/// How hard the search looks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrozenSearch {
    /// P starts: P = 1, then the prediction, then random points of the box (at least 1).
    pub starts: usize,
    /// Trial steps of each start's descent (each one controls-only run; 0: no descent).
    pub steps: usize,
    /// L-BFGS-B iteration cap of every controls-only run.
    pub max_iter: usize,
}

/// What a search found.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FrozenOptimum {
    /// The best frozen P found.
    pub p: [f64; NUM_PARAMS],
    /// Its controls-only final loss (at most `loss_p1`, and at most `loss_predicted`).
    pub loss: f64,
    /// The start whose descent found it: [`FROM_P1`], [`FROM_PREDICTED`] or `randomK`.
    pub from: String,
    /// The controls-only final loss at P = 1 (`diffhand-f`).
    pub loss_p1: f64,
    /// The controls-only final loss at the prediction (`task2morph-f`), when it was a start.
    pub loss_predicted: Option<f64>,
    /// Accepted steps over all descents.
    pub accepted_steps: usize,
    /// Episodes of the search (every controls-only run and every gradient episode).
    pub episodes: usize,
}

// a controls-only run at a fixed P: its final loss and controls, and the episodes it took.
#[derive(Clone, Debug)]
pub(crate) struct FrozenRun {
    pub(crate) p: [f64; NUM_PARAMS],
    pub(crate) loss: f64,
    controls: Vec<f64>,
    pub(crate) episodes: usize,
}

// the error of a run stopped by the cancel flag (its outcome is no optimum).
const STOPPED: &str = "stopped before the task finished";

/// The controls-only run at P from `controls` with at most `max_iter` iterations: exactly
/// `task2morph-f`'s run at that P. A raised `cancel` stops it with an error.
pub(crate) fn frozen_run(
    task: &Task,
    p: [f64; NUM_PARAMS],
    max_iter: usize,
    controls: ControlInit,
    cancel: &CancelFlag,
) -> Result<FrozenRun, TrainError> {
    let mut like = crate::train::TrainOptions::new(task.scenario);
    like.max_iter = max_iter;
    let mut options = run_options(Method::Task2MorphF, p, &like, controls);
    options.two_starts = false;
    let r = codesign(task, &options, &mut cancel.clone())?;
    if cancel.is_cancelled() {
        return Err(TrainError::Invalid(STOPPED.into()));
    }
    Ok(FrozenRun {
        p,
        loss: r.loss,
        controls: r.controls,
        episodes: r.episodes + r.failed_episodes,
    })
}

// what every run of one search shares.
struct Search<'a> {
    task: &'a Task,
    search: &'a FrozenSearch,
    controls: &'a ControlInit,
    cancel: &'a CancelFlag,
}

impl Search<'_> {
    fn run(&self, p: [f64; NUM_PARAMS]) -> Result<FrozenRun, TrainError> {
        let controls = self.controls.clone();
        frozen_run(self.task, p, self.search.max_iter, controls, self.cancel)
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
fn descend(s: &Search<'_>, first: FrozenRun) -> Result<(FrozenRun, usize, usize), TrainError> {
    let bounds = (&s.task.bounds.lower, &s.task.bounds.upper);
    let (mut current, mut step) = (first, INITIAL_STEP);
    let (mut accepted, mut episodes) = (0, 0);
    let mut grad: Option<[f64; NUM_PARAMS]> = None;
    for _ in 0..s.search.steps {
        let g = match grad {
            Some(g) => g,
            None => {
                episodes += 1;
                *grad.insert(s.envelope_gradient(&current)?)
            }
        };
        let Some(p) = projected_step(&current.p, &g, bounds, step) else {
            break;
        };
        let trial = s.run(p)?;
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

// the P starts after P = 1: the prediction, then uniform points of the box (start k drawn from
// `random_seed(k)`).
fn other_starts(
    task: &Task,
    starts: usize,
    predicted: [f64; NUM_PARAMS],
    random_seed: &dyn Fn(usize) -> u64,
) -> Vec<(String, [f64; NUM_PARAMS])> {
    let (lo, hi) = (&task.bounds.lower, &task.bounds.upper);
    let mut out = vec![(FROM_PREDICTED.to_string(), predicted)];
    for k in 1..starts.saturating_sub(1) {
        let mut rng = ChaCha8Rng::seed_from_u64(random_seed(k));
        let p = std::array::from_fn(|i| lo[i] + (hi[i] - lo[i]) * rng.random::<f64>());
        out.push((format!("random{k}"), p));
    }
    out.truncate(starts.saturating_sub(1));
    out
}

/// Searches the best frozen P of `task` (any task, in any scene) under one protocol: every
/// controls-only run from `controls` with at most `search.max_iter` iterations; the starts
/// P = 1, then `predicted`, then uniform points of the box (random start k drawn from
/// `random_seed(k)`), each descending `search.steps` trials. The best loss is never above the
/// loss at any start (a trial is kept only when it is lower). A raised `cancel` stops it at the
/// next episode with an error.
pub(crate) fn best_frozen_p(
    task: &Task,
    predicted: [f64; NUM_PARAMS],
    search: &FrozenSearch,
    controls: &ControlInit,
    random_seed: &dyn Fn(usize) -> u64,
    cancel: &CancelFlag,
) -> Result<FrozenOptimum, TrainError> {
    let s = Search {
        task,
        search,
        controls,
        cancel,
    };
    let p1 = s.run([1.0; NUM_PARAMS])?;
    let (loss_p1, mut episodes) = (p1.loss, p1.episodes);
    let (mut best, mut accepted, spent) = descend(&s, p1)?;
    let mut from = FROM_P1.to_string();
    episodes += spent;
    let mut loss_predicted = None;
    for (name, p) in other_starts(task, search.starts, predicted, random_seed) {
        let first = s.run(p)?;
        episodes += first.episodes;
        if name == FROM_PREDICTED {
            loss_predicted = Some(first.loss);
        }
        let (found, kept, spent) = descend(&s, first)?;
        (accepted, episodes) = (accepted + kept, episodes + spent);
        if found.loss < best.loss {
            (best, from) = (found, name);
        }
    }
    Ok(FrozenOptimum {
        p: best.p,
        loss: best.loss,
        from,
        loss_p1,
        loss_predicted,
        accepted_steps: accepted,
        episodes,
    })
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
