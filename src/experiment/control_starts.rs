//! Several control starts of a frozen method (docs/mapping.md, "A controls optimisation less
//! dependent on its start"; issue 31): `experiment scatter --control-starts K` runs each frozen
//! method's controls-only optimisation (`task2morph-f` and `diffhand-f` alike) from K control
//! starts and keeps the lowest final loss; `--split-budget` gives each run the budget / K
//! iterations, so the K runs together spend about the episodes of one. Start 0 is Fig. 5's control
//! start, the others are the ones `experiment ceiling` judges its best P on.

use serde::{Deserialize, Serialize};

use crate::task::{CodesignResult, ControlInit};
use crate::train::{TaskStream, nth_control_start};

// stream word of the further control starts (the ceiling's, so both judge on the same starts).
const EXTRA_CONTROLS: u64 = 0xCE12_0000;

/// Control start `k` of test task `index` of the stream of `seed`: 0 is Fig. 5's (the one every
/// single-start experiment uses), the others drawn from their own stream, the same for every
/// method and for `experiment ceiling`'s further starts.
pub(crate) fn test_control_start(seed: u64, index: usize, k: usize) -> ControlInit {
    nth_control_start(seed, TaskStream::Test, EXTRA_CONTROLS, index, k)
}

/// The iteration cap of each of `starts` runs: the whole `max_iter` each, or with `split` the
/// budget shared, `max_iter / starts` (rounded down) each.
pub(crate) fn per_start_iters(max_iter: usize, starts: usize, split: bool) -> usize {
    if split {
        max_iter / starts.max(1)
    } else {
        max_iter
    }
}

/// What a run from several control starts did, start by start (in a results file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlStartsRun {
    /// The final loss from each control start, start 0 first.
    pub losses: Vec<f64>,
    /// The episodes (failed ones included) of each start's run.
    pub episodes: Vec<usize>,
    /// The start whose final loss was kept: the lowest (the first of equal ones).
    pub kept: usize,
    /// The iteration cap of each start's run.
    pub max_iter: usize,
}

/// The runs of one method from several control starts, start 0 first, as one run: the kept
/// start's (lowest final loss, the first of equal ones) morphology, controls and final loss, with
/// the episodes of all runs one after the other (their losses concatenated in start order, their
/// counts, iterations and wall times summed), and what each start did. `None` for no runs.
pub(crate) fn keep_lowest(
    runs: Vec<CodesignResult>,
    max_iter: usize,
) -> Option<(CodesignResult, ControlStartsRun)> {
    let kept = (0..runs.len()).fold(None, |best: Option<usize>, k| match best {
        Some(b) if runs[b].loss <= runs[k].loss => Some(b),
        _ => Some(k),
    })?;
    let record = ControlStartsRun {
        losses: runs.iter().map(|r| r.loss).collect(),
        episodes: runs
            .iter()
            .map(|r| r.episodes + r.failed_episodes)
            .collect(),
        kept,
        max_iter,
    };
    let mut out = runs[kept].clone();
    out.initial_loss = runs[0].initial_loss;
    out.episode_losses = runs
        .iter()
        .flat_map(|r| r.episode_losses.iter().copied())
        .collect();
    out.episodes = runs.iter().map(|r| r.episodes).sum();
    out.failed_episodes = runs.iter().map(|r| r.failed_episodes).sum();
    out.iterations = runs.iter().map(|r| r.iterations).sum();
    out.wall_time_s = runs.iter().map(|r| r.wall_time_s).sum();
    Some((out, record))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::control_start;

    #[test]
    fn a_split_budget_shares_the_iterations_and_start_zero_is_fig5s() {
        assert_eq!(per_start_iters(100, 4, true), 25);
        assert_eq!(per_start_iters(100, 4, false), 100);
        assert_eq!(per_start_iters(40, 1, true), 40);
        assert_eq!(
            test_control_start(1, 7, 0),
            control_start(1, TaskStream::Test, 7)
        );
        assert_ne!(test_control_start(1, 7, 1), test_control_start(1, 7, 2));
        assert_ne!(test_control_start(1, 7, 1), test_control_start(1, 8, 1));
    }
}
