//! The objective recipe of Task2Morph training (docs/mapping.md, "The objective recipe"; issue
//! 31): the mapping is trained on the outcome it is judged by, not on co-design optima. The
//! objective of a prediction P = f(T) is L*(P), the final loss of the controls-only run at P from
//! the task's control start with the scenario's design budget (exactly a `task2morph-f` run).
//!
//! Its gradient is the envelope theorem's dL*/dP = ∂L/∂P at the optimised controls: the control
//! bounds do not depend on P, so this holds with bounds active as long as the active set stays
//! (and the run converged; with a capped budget it is a direction, not an exact derivative). The
//! re-optimised outcome is rugged in P (a small step can land the controls in another basin), so
//! a step is never taken blindly: each task judges candidates by their own controls-only runs —
//! the prediction, the prediction moved by `trust` against the gradient in the pre-sigmoid space,
//! and P = 1 — and the lowest is its target. With `judge_starts` K > 1 each candidate is judged
//! by the mean of its K controls-only runs (the task's control start and K − 1 more) and the
//! envelope gradient is averaged over the prediction's K runs (docs/mapping.md, "Targets judged
//! over several control starts"). The ensemble, warm started from the bundled one,
//! is refitted warm on every target so far after each round; a target equal to the prediction
//! anchors the network where it is already good. Tasks run in parallel and are collected in task
//! order, so a seed gives one model bit for bit; a run resumes at any round boundary.

use rayon::prelude::*;

use super::buffer::Experience;
use super::error::TrainError;
use super::online::{TrainRow, Trainer, morph_mse, run_options, task_term};
use super::options::ObjectiveOptions;
use super::sampling::{TaskStream, derive_seed, member_seeds, nth_control_start, sample_task};
use crate::morph::{DesignBounds, NUM_PARAMS};
use crate::net::MemberFit;
use crate::task::{CodesignResult, ControlInit, GradientMode, Method, NoObserver, Task, codesign};

// the clip of the normalised design before its logit (as the fit's targets, docs/mapping.md).
const LOGIT_CLIP: f64 = 1e-6;

/// The morphology `p` moved by `radius` against `dl_dp` in the pre-sigmoid space of the network's
/// output, `P = lo + (hi − lo) σ(z)`: `z' = z − radius · g / |g|` with `g = dL/dz`, so the step
/// has the same length for every task and scenario whatever the loss scale, and stays inside the
/// bounds. A zero or non-finite gradient leaves `p` where it is.
pub(crate) fn trust_step(
    p: &[f64; NUM_PARAMS],
    dl_dp: &[f64; NUM_PARAMS],
    bounds: &DesignBounds,
    radius: f64,
) -> [f64; NUM_PARAMS] {
    let mut u = [0.0; NUM_PARAMS];
    let mut dl_dz = [0.0; NUM_PARAMS];
    for i in 0..NUM_PARAMS {
        let width = bounds.upper[i] - bounds.lower[i];
        u[i] = ((p[i] - bounds.lower[i]) / width).clamp(LOGIT_CLIP, 1.0 - LOGIT_CLIP);
        dl_dz[i] = dl_dp[i] * width * u[i] * (1.0 - u[i]);
    }
    let norm = dl_dz.iter().map(|g| g * g).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) || radius == 0.0 {
        return *p;
    }
    let mut out = [0.0; NUM_PARAMS];
    for i in 0..NUM_PARAMS {
        let z = (u[i] / (1.0 - u[i])).ln() - radius * dl_dz[i] / norm;
        let width = bounds.upper[i] - bounds.lower[i];
        out[i] = bounds.lower[i] + width / (1.0 + (-z).exp());
    }
    out
}

// one judged candidate: its morphology, its controls-only runs (one per judging control start,
// start 0 first) and its loss, the mean of their final losses.
struct Judged {
    morph: [f64; NUM_PARAMS],
    runs: Vec<CodesignResult>,
    loss: f64,
}

impl Judged {
    // the run from the task's own control start (start 0).
    fn first(&self) -> &CodesignResult {
        &self.runs[0]
    }

    // the episodes of all its runs.
    fn episodes(&self) -> usize {
        self.runs.iter().map(|r| r.episodes).sum()
    }
}

// a training task's target: its morphology, its loss (the mean over the judging starts) and the
// unweighted task term of its run from start 0.
#[derive(Clone, Copy)]
struct Target {
    morph: [f64; NUM_PARAMS],
    loss: f64,
    task_term: f64,
}

impl Target {
    // the target a judged candidate gives.
    fn of(judged: &Judged, scenario: crate::task::Scenario) -> Self {
        Self {
            morph: judged.morph,
            loss: judged.loss,
            task_term: task_term(scenario, judged.first()),
        }
    }
}

// the judged outcome of one training task: the prediction (its morphology and loss), the target
// and the episodes the judging took.
struct TaskOutcome {
    task: Task,
    predicted: ([f64; NUM_PARAMS], f64),
    target: Target,
    episodes: usize,
}

// stream word of the further judging control starts of a training task.
const JUDGE_CONTROLS: u64 = 0x0B7C_0000;

/// The control starts training task `index` of the stream of `seed` judges its candidates from:
/// its own control start first (what `judge_starts = 1` uses alone), then `judge_starts − 1`
/// drawn from their own stream.
pub fn judging_starts(seed: u64, index: usize, judge_starts: usize) -> Vec<ControlInit> {
    (0..judge_starts.max(1))
        .map(|k| nth_control_start(seed, TaskStream::Train, JUDGE_CONTROLS, index, k))
        .collect()
}

// the mean of the runs' final losses: the expected outcome over control starts, which a mapping
// judged from an unknown start should minimise (docs/mapping.md, "Targets judged over several
// control starts"); one run's loss as it is.
fn mean_loss(runs: &[CodesignResult]) -> f64 {
    match runs {
        [one] => one.loss,
        _ => runs.iter().map(|r| r.loss).sum::<f64>() / runs.len() as f64,
    }
}

impl Trainer {
    // the controls-only runs of `task` at `morph` from each of `controls` (`task2morph-f` runs).
    fn judge(
        &self,
        task: &Task,
        morph: [f64; NUM_PARAMS],
        controls: &[ControlInit],
    ) -> Result<Judged, TrainError> {
        let runs = controls
            .iter()
            .map(|c| {
                let options = run_options(Method::Task2MorphF, morph, &self.options, c.clone());
                codesign(task, &options, &mut NoObserver)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let loss = mean_loss(&runs);
        Ok(Judged { morph, runs, loss })
    }

    // the envelope gradient ∂L/∂P at each run's final controls, averaged over the runs (one
    // run's as it is); one adjoint episode per run.
    fn mean_envelope(&self, task: &Task, judged: &Judged) -> Result<[f64; NUM_PARAMS], TrainError> {
        let mut sum = [0.0; NUM_PARAMS];
        for (k, run) in judged.runs.iter().enumerate() {
            let g = task
                .episode(&run.controls, &judged.morph, GradientMode::Full)?
                .dl_dp;
            if k == 0 {
                sum = g;
            } else {
                sum.iter_mut().zip(g).for_each(|(s, x)| *s += x);
            }
        }
        if judged.runs.len() > 1 {
            let n = judged.runs.len() as f64;
            sum.iter_mut().for_each(|s| *s /= n);
        }
        Ok(sum)
    }

    // training task `i` judged at the prediction, at the trust step against its envelope
    // gradient and (optionally, in the first pass) at P = 1, each from the task's judging control
    // starts; the lowest mean final loss, or the task's `previous` target if that is lower still,
    // is the target. A later pass needs no run at P = 1: the previous target is at most its loss.
    fn objective_task(
        &self,
        ob: &ObjectiveOptions,
        i: usize,
        predicted: [f64; NUM_PARAMS],
        previous: Option<Target>,
    ) -> Result<TaskOutcome, TrainError> {
        let scenario = self.options.scenario()?;
        let features = sample_task(scenario, self.options.seed, TaskStream::Train, i);
        let task = Task::new(scenario, &features)?;
        let controls = judging_starts(self.options.seed, i, ob.judge_starts);
        let at_prediction = self.judge(&task, predicted, &controls)?;
        let envelope = self.mean_envelope(&task, &at_prediction)?;
        let mut episodes = at_prediction.episodes() + at_prediction.runs.len();
        let mut candidates = Vec::new();
        let stepped = trust_step(&predicted, &envelope, &self.net.bounds, ob.trust);
        if stepped != predicted {
            candidates.push(stepped);
        }
        if ob.with_p1 && previous.is_none() && predicted != [1.0; NUM_PARAMS] {
            candidates.push([1.0; NUM_PARAMS]);
        }
        let mut target = Target::of(&at_prediction, scenario);
        for morph in candidates {
            let judged = self.judge(&task, morph, &controls)?;
            episodes += judged.episodes();
            if judged.loss < target.loss {
                target = Target::of(&judged, scenario);
            }
        }
        if let Some(previous) = previous.filter(|p| p.loss < target.loss) {
            target = previous;
        }
        Ok(TaskOutcome {
            task,
            predicted: (predicted, at_prediction.loss),
            target,
            episodes,
        })
    }

    // the lowest target training task `i` has had in the passes so far (the first of equals).
    fn best_target(&self, i: usize) -> Option<Target> {
        self.log
            .iter()
            .filter(|row| row.task == i)
            .map(|row| Target {
                morph: row.morph,
                loss: row.final_loss,
                task_term: row.task_term,
            })
            .reduce(|best, t| if t.loss < best.loss { t } else { best })
    }

    /// The next round of the objective recipe: its tasks judged in parallel from the current
    /// ensemble, their log rows and targets appended in task order, then the warm refit on every
    /// target so far (after the last round with the full fit settings). Returns the round's last
    /// row.
    pub(crate) fn objective_round(&mut self) -> Result<&TrainRow, TrainError> {
        let ob = self
            .options
            .objective
            .ok_or_else(|| TrainError::Invalid("not an objective-recipe run".into()))?;
        let scenario = self.options.scenario()?;
        let tasks = self.options.tasks;
        // a round never spans two passes.
        let first = self.next_task;
        let end = (first + ob.round).min((first / tasks + 1) * tasks);
        let predicted = (first..end)
            .map(|k| {
                let features =
                    sample_task(scenario, self.options.seed, TaskStream::Train, k % tasks);
                Ok((self.net.predict(&features)?, self.best_target(k % tasks)))
            })
            .collect::<Result<Vec<_>, TrainError>>()?;
        let this = &*self;
        let outcomes = (first..end)
            .into_par_iter()
            .zip(predicted.par_iter())
            .map(|(k, (p, previous))| {
                this.objective_task(&ob, k % tasks, *p, *previous)
                    .map(|r| (k, r))
            })
            .collect::<Result<Vec<_>, TrainError>>()?;
        for (k, outcome) in outcomes {
            self.log_objective_task(k, outcome);
        }
        self.next_task = end;
        let end_of_pass = end.is_multiple_of(tasks);
        self.objective_refit(&ob, end_of_pass)?;
        Ok(self.log.last().expect("a round has at least one task"))
    }

    // the log row of judged task `k` (task `k % tasks`; P0: the prediction and its loss; P: the
    // target and its loss) and its target in the buffer: appended in the first pass, in place of
    // the task's earlier target in a later one.
    fn log_objective_task(&mut self, k: usize, outcome: TaskOutcome) {
        let TaskOutcome {
            task,
            predicted: (p0, first_loss),
            target,
            episodes,
        } = outcome;
        let i = k % self.options.tasks;
        let experience = Experience {
            features: task.features.clone(),
            morph: target.morph,
        };
        if k < self.options.tasks || !self.buffer.replace(i, experience.clone()) {
            self.buffer.push(experience);
        }
        self.log.push(TrainRow {
            task: i,
            features: task.features,
            p0,
            morph: target.morph,
            first_loss,
            final_loss: target.loss,
            task_term: target.task_term,
            admitted: true,
            net_mse: morph_mse(&p0, &target.morph),
            buffer_len: self.buffer.len(),
            episodes,
        });
    }

    // the ensemble refitted warm on every target (at most `round_epochs` epochs after a round,
    // the full fit settings after a pass's last, so a run of N passes is a run of N − 1 passes
    // and one more).
    fn objective_refit(
        &mut self,
        ob: &ObjectiveOptions,
        end_of_pass: bool,
    ) -> Result<Vec<MemberFit>, TrainError> {
        let mut fit = ob.fit;
        if !end_of_pass {
            fit.max_epochs = ob.round_epochs;
        }
        let seed = derive_seed(
            self.options.seed,
            TaskStream::Train,
            0x0B7,
            self.next_task as u64,
        );
        self.fit_buffer(&fit, &member_seeds(seed, ob.members), true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds() -> DesignBounds {
        DesignBounds::uniform(0.5, 3.0)
    }

    #[test]
    fn a_trust_step_has_its_length_in_the_pre_sigmoid_space_and_descends() {
        let p = [1.0, 1.2, 0.7, 2.0, 1.0, 1.0, 2.9, 0.6, 1.5];
        let g = [3.0, -1.0, 0.5, 0.0, 2.0, -4.0, 1.0, -1.0, 0.25];
        let b = bounds();
        let q = trust_step(&p, &g, &b, 0.5);
        let logit = |x: f64, i: usize| {
            let u = (x - b.lower[i]) / (b.upper[i] - b.lower[i]);
            (u / (1.0 - u)).ln()
        };
        let len = (0..NUM_PARAMS)
            .map(|i| (logit(q[i], i) - logit(p[i], i)).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((len - 0.5).abs() < 1e-9, "step length {len}");
        // against the gradient: the first-order change of L is negative.
        let change: f64 = (0..NUM_PARAMS).map(|i| g[i] * (q[i] - p[i])).sum();
        assert!(change < 0.0, "first-order change {change}");
        assert!(q.iter().all(|&x| x > 0.5 && x < 3.0), "{q:?}");
        assert_eq!(q[3], p[3], "a zero partial leaves its parameter");
    }

    #[test]
    fn a_zero_or_broken_gradient_or_radius_leaves_the_design() {
        let p = [1.0; NUM_PARAMS];
        let b = bounds();
        assert_eq!(trust_step(&p, &[0.0; NUM_PARAMS], &b, 0.5), p);
        let mut nan = [0.0; NUM_PARAMS];
        nan[2] = f64::NAN;
        assert_eq!(trust_step(&p, &nan, &b, 0.5), p);
        assert_eq!(trust_step(&p, &[1.0; NUM_PARAMS], &b, 0.0), p);
    }
}
