//! The ground truth of the mapping along one feature: at a few values of the swept feature (the
//! others held at the task), the **best frozen P** found by the ceiling's search
//! ([`super::frozen_search::best_frozen_p`]: controls-only runs, P descended from P = 1 and from
//! the prediction), with its controls-only loss, and beside it the predicted P's and P = 1's
//! controls-only losses. The mapping is judged by, and trained for, the frozen outcome
//! (`task2morph-f`, issue 31), so this is the truth it should follow; where the predicted P's
//! loss is near the best one the mapping is near its ceiling. `experiment mapping --truth N`
//! writes it (`mapping_truth.csv`, the figure's markers and loss panel), the studio's Mapping
//! view shows it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::frozen_search::{FrozenSearch, best_frozen_p};
use super::mapping::checked_range;
use crate::morph::{NUM_PARAMS, PARAM_KEYS};
use crate::net::MorphNet;
use crate::report::{Panel, Series};
use crate::task::{CancelFlag, ControlInit, Scenario, Scene, Task};
use crate::train::{TaskStream, TrainError, derive_seed};

/// The ground truth's name, the same in the CLI, the CSV's header comment, the figure and the
/// studio.
pub const TRUTH_NAME: &str = "best frozen P";

/// How the ground truth is found, in words (the CLI, the figure's caption and the studio).
pub(crate) const TRUTH_HOW: &str = "controls-only search";

/// The seed of every ground-truth run's control start (`uniform:1`, `design`'s default).
pub(crate) const TRUTH_CONTROL_SEED: u64 = 1;

// stream word of the ground truth's random P starts.
const TRUTH_RANDOM_P: u64 = 0x7A17_0000;

/// The search size of the studio's ground truth and the default of `experiment mapping
/// --truth-starts/--truth-steps`: P = 1 and the prediction, one trial step each (none on Finger
/// Reach, whose runs take 500 iterations), every run at the scenario's design budget (the
/// `task2morph-f` protocol). Measured: docs/mapping.md, "The Mapping view's ground truth".
pub fn truth_search(scenario: Scenario) -> FrozenSearch {
    FrozenSearch {
        starts: 2,
        steps: if scenario == Scenario::FingerReach {
            0
        } else {
            1
        },
        max_iter: scenario.max_iter(),
    }
}

/// The ground truth of the mapping at one value of the swept feature.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TruthPoint {
    /// The swept feature's value (the other features held at the task).
    pub value: f64,
    /// The best frozen P found there.
    pub morph: [f64; NUM_PARAMS],
    /// Its controls-only final loss (at most `loss_predicted` and `loss_p1`).
    pub loss: f64,
    /// The controls-only final loss at the network's prediction (`task2morph-f`).
    pub loss_predicted: f64,
    /// The controls-only final loss at P = 1 (`diffhand-f`).
    pub loss_p1: f64,
    /// The descent that found the best: `p1`, `predicted` or `randomK`
    /// (the descent from P = 1, from the predicted P, or from the K-th random start).
    pub from: String,
    /// Episodes the search took (controls-only runs and gradient episodes).
    pub episodes: usize,
}

/// A sweep's ground truth: its points and the search that found them.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthSweep {
    /// The points, in value order.
    pub points: Vec<TruthPoint>,
    /// The search of every point.
    pub search: FrozenSearch,
}

/// `n` evenly spaced values of `range`, both ends included (its middle for `n = 1`).
pub fn truth_values(range: (f64, f64), n: usize) -> Vec<f64> {
    let (lo, hi) = range;
    match n {
        0 => Vec::new(),
        1 => vec![0.5 * (lo + hi)],
        _ => (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect(),
    }
}

// "controls-only search: 2 P starts × 1 trial step, ≤ 100 iterations per run".
/// The search in words, the same in the CLI, the figure and the studio.
pub fn search_words(search: &FrozenSearch) -> String {
    let plural = |n: usize, one: &str| {
        if n == 1 {
            format!("{n} {one}")
        } else {
            format!("{n} {one}s")
        }
    };
    format!(
        "{TRUTH_HOW}: {} × {}, ≤ {} iterations per run",
        plural(search.starts, "P start"),
        plural(search.steps, "trial step"),
        search.max_iter
    )
}

/// Checks a ground-truth search: the prediction must be a start (its loss is shown beside the
/// best), and every run needs an iteration.
pub fn check_truth_search(search: &FrozenSearch) -> Result<(), TrainError> {
    if search.starts < 2 {
        return Err(TrainError::Invalid(format!(
            "--truth-starts {}: the ground truth needs at least 2 P starts (P = 1 and the prediction)",
            search.starts
        )));
    }
    if search.max_iter == 0 {
        return Err(TrainError::Invalid(
            "--truth-iters must be at least 1".into(),
        ));
    }
    Ok(())
}

/// The ground truth at `value` of feature `feature`, the other features held at `task`, in the
/// scenario's scene (its ground truth in another scene: [`truth_points_in`]).
pub fn truth_point(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
    value: f64,
    search: &FrozenSearch,
    cancel: &CancelFlag,
) -> Result<TruthPoint, TrainError> {
    let scene = net.scenario.scene()?;
    truth_point_in(net, &scene, task, feature, value, search, cancel)
}

// P_truth(v) = argmin over the searched P of L*(P; T_v), T_v = task with feature := v, L* the
// controls-only final loss from uniform:1.
/// The ground truth at `value` of feature `feature`, the other features held at `task`, in
/// `scene` (the scenario's, or one with an OBJ hull in place of its movable object:
/// `experiment mapping --object`): [`best_frozen_p`] of that task from the network's prediction
/// with `search`, every run from the control start `uniform:1` ([`TRUTH_CONTROL_SEED`]). A
/// raised `cancel` stops it with an error (a stopped point is no optimum).
pub(crate) fn truth_point_in(
    net: &MorphNet,
    scene: &Scene,
    task: &[f64],
    feature: usize,
    value: f64,
    search: &FrozenSearch,
    cancel: &CancelFlag,
) -> Result<TruthPoint, TrainError> {
    checked_range(net, task, feature)?;
    check_truth_search(search)?;
    let mut f = task.to_vec();
    f[feature] = value;
    let t = Task::with_scene(net.scenario, scene.clone(), &f)?;
    let controls = ControlInit::Uniform(TRUTH_CONTROL_SEED);
    let random = |k: usize| {
        let what = TRUTH_RANDOM_P + k as u64;
        derive_seed(TRUTH_CONTROL_SEED, TaskStream::Test, what, value.to_bits())
    };
    let found = best_frozen_p(&t, net.predict(&f)?, search, &controls, &random, cancel)?;
    Ok(TruthPoint {
        value,
        morph: found.p,
        loss: found.loss,
        loss_predicted: found.loss_predicted.unwrap_or(f64::NAN),
        loss_p1: found.loss_p1,
        from: found.from,
        episodes: found.episodes,
    })
}

/// The ground truth at `n` evenly spaced values of feature `feature` ([`truth_values`]), the
/// other features held at `task`, each point a [`truth_point`] (the points run in parallel).
pub fn truth_points(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
    n: usize,
    search: &FrozenSearch,
) -> Result<Vec<TruthPoint>, TrainError> {
    truth_points_in(net, &net.scenario.scene()?, task, feature, n, search)
}

/// [`truth_points`] in `scene`.
pub fn truth_points_in(
    net: &MorphNet,
    scene: &Scene,
    task: &[f64],
    feature: usize,
    n: usize,
    search: &FrozenSearch,
) -> Result<Vec<TruthPoint>, TrainError> {
    let range = checked_range(net, task, feature)?;
    check_truth_search(search)?;
    let cancel = CancelFlag::new();
    truth_values(range, n)
        .into_par_iter()
        .map(|v| truth_point_in(net, scene, task, feature, v, search, &cancel))
        .collect()
}

/// The columns of `mapping_truth.csv` after the swept feature's value and the parameters.
pub const TRUTH_COLUMNS: [&str; 5] = [
    "best_loss",
    "loss_predicted",
    "loss_p1",
    "best_from",
    "episodes",
];

/// Writes the ground-truth points as `mapping_truth.csv` into `dir` (columns: the swept
/// feature's value, the best frozen P by `PARAM_KEYS`, then [`TRUTH_COLUMNS`]: its loss, the
/// predicted P's and P = 1's controls-only losses, the descent that found it, the episodes);
/// returns its path.
pub fn write_truth_csv(
    dir: &Path,
    net: &MorphNet,
    feature: usize,
    truth: &[TruthPoint],
) -> Result<PathBuf, TrainError> {
    let name = net
        .scenario
        .features()
        .get(feature)
        .map_or("value", |f| f.name);
    let mut csv = String::from(name);
    for key in PARAM_KEYS.iter().chain(&TRUTH_COLUMNS) {
        let _ = write!(csv, ",{key}");
    }
    csv.push('\n');
    for t in truth {
        let _ = write!(csv, "{}", t.value);
        for x in &t.morph {
            let _ = write!(csv, ",{x}");
        }
        let _ = writeln!(
            csv,
            ",{},{},{},{},{}",
            t.loss, t.loss_predicted, t.loss_p1, t.from, t.episodes
        );
    }
    let path = dir.join("mapping_truth.csv");
    crate::fs::write_atomic(&path, csv.as_bytes()).map_err(|e| TrainError::io(&path, e))?;
    Ok(path)
}

/// The legend entries of the loss panel: the best frozen P, the prediction, P = 1.
pub const LOSS_LEGEND: [&str; 3] = [
    TRUTH_NAME,
    "predicted P (task2morph-f)",
    "P = 1 (diffhand-f)",
];

/// The figure's second panel: the three controls-only losses of each ground-truth point against
/// the swept feature's value (`x_label`), the best as dots (drawn last), the others as lines
/// (dots too for a single point).
pub(super) fn truth_loss_panel(
    x_label: &str,
    truth: &[TruthPoint],
    search: &FrozenSearch,
) -> Panel {
    let colours = [(200, 40, 40), (31, 119, 180), (90, 90, 90)];
    // the best drawn last: on top where it equals another loss.
    let series = LOSS_LEGEND
        .iter()
        .zip(colours)
        .enumerate()
        .rev()
        .map(|(k, (label, colour))| {
            let pts = truth
                .iter()
                .map(|t| (t.value, [t.loss, t.loss_predicted, t.loss_p1][k]))
                .collect();
            if k == 0 || truth.len() < 2 {
                Series::points(*label, colour, pts)
            } else {
                Series::line(*label, colour, pts)
            }
        })
        .collect();
    Panel {
        caption: format!(
            "controls-only final loss at each value (control start uniform:{TRUTH_CONTROL_SEED}; \
             {})",
            search_words(search)
        ),
        x_label: x_label.into(),
        y_label: "final loss".into(),
        log_y: false,
        diagonal: false,
        x_integer: false,
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truth_values_are_evenly_spaced_with_both_ends() {
        assert_eq!(truth_values((2.0, 9.0), 8).len(), 8);
        assert_eq!(truth_values((0.0, 1.0), 3), vec![0.0, 0.5, 1.0]);
        assert_eq!(truth_values((0.0, 1.0), 1), vec![0.5]);
        assert!(truth_values((0.0, 1.0), 0).is_empty());
    }

    #[test]
    fn a_search_without_the_prediction_or_iterations_is_refused() {
        let mut s = truth_search(Scenario::FlipBox);
        assert_eq!(s.max_iter, 100);
        assert!(check_truth_search(&s).is_ok());
        s.starts = 1;
        let e = check_truth_search(&s).unwrap_err().to_string();
        assert!(
            e.contains("--truth-starts 1") && e.contains("the prediction"),
            "{e}"
        );
        s.starts = 2;
        s.max_iter = 0;
        assert!(check_truth_search(&s).is_err());
    }
}
