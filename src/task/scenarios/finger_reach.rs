//! Finger Reach: the fingertip visits 4 targets in turn (docs/scenarios.md §3.1, §8).

use super::term_index;
use super::{
    Admission, BundledModel, Feature, LossEval, LossTerm, ScenarioDef, StudioHandle, effort, feat,
    norm3, sub3,
};
use crate::sim::StepState;
use crate::task::Task;

/// Finger Reach.
pub(super) const DEF: ScenarioDef = ScenarioDef {
    name: "finger-reach",
    title: "Finger Reach",
    aliases: &["reach"],
    features: &FEATURES,
    loss_terms: &LOSS_TERMS,
    scene_file: "finger_reach.ron",
    scene_text: include_str!("../../../assets/scenes/finger_reach.ron"),
    default_task: &[
        10.0, -5.0, -5.0, 10.0, -5.0, 5.0, 20.0, 10.0, 10.0, 20.0, 10.0, -10.0,
    ],
    // The reference's 200 sums 120 control steps (its training runs use sub-steps 5); ours have
    // 30 (sub-steps 20, as its and DiffHand's test runs), so the same mean distance of 1.67 cm
    // per step gives 50.
    admission: Admission {
        term: "f_task",
        threshold: 50.0,
    },
    max_iter: 500,
    cross_schedule: true,
    model: Some(BundledModel {
        file: "finger_reach.json",
        text: include_str!("../../../assets/models/finger_reach.json"),
        objective: None,
    }),
    targets: &TARGETS,
    goal_angle: None,
    handles: &[StudioHandle::MoveTargets],
    task_loss,
};

/// The 4 targets `T_k`, in cm.
const FEATURES: [Feature; 12] = [
    feat("t0x", "target 0 x", -5.0, 25.0),
    feat("t0y", "target 0 y", -25.0, 25.0),
    feat("t0z", "target 0 z", -25.0, 25.0),
    feat("t1x", "target 1 x", -5.0, 25.0),
    feat("t1y", "target 1 y", -25.0, 25.0),
    feat("t1z", "target 1 z", -25.0, 25.0),
    feat("t2x", "target 2 x", -5.0, 25.0),
    feat("t2y", "target 2 y", -25.0, 25.0),
    feat("t2z", "target 2 z", -25.0, 25.0),
    feat("t3x", "target 3 x", -5.0, 25.0),
    feat("t3y", "target 3 y", -25.0, 25.0),
    feat("t3z", "target 3 z", -25.0, 25.0),
];

/// The 4 targets by their features (the studio draws them and lets them be dragged).
const TARGETS: [[&str; 3]; 4] = [
    ["t0x", "t0y", "t0z"],
    ["t1x", "t1y", "t1z"],
    ["t2x", "t2y", "t2z"],
    ["t3x", "t3y", "t3z"],
];

const LOSS_TERMS: [LossTerm; 2] = [
    effort(0.1),
    LossTerm {
        name: "f_task",
        weight: 10.0,
        description: "Σ_i |x_ee(i) − T_k(i)| (unsquared)",
    },
];

// the task term by name (`LOSS_TERMS` order).
const F_TASK: usize = term_index(&LOSS_TERMS, "f_task");

// f_task = Σ_i |x_ee(i) − T_k(i)|, target k = ⌊i·ss / 150⌋ (at most 3), and its partials.
fn task_loss(task: &Task, states: &[StepState], out: &mut LossEval) {
    let ss = task.scene.sub_steps;
    let w = LOSS_TERMS[F_TASK].weight;
    for i in 0..task.control_steps() {
        let t = (i + 1) * ss;
        let k = ((i * ss) / 150).min(3);
        let target = [
            task.features[3 * k],
            task.features[3 * k + 1],
            task.features[3 * k + 2],
        ];
        let d = sub3(&states[t].variables[0], &target);
        let dist = norm3(&d);
        out.terms[F_TASK] += dist;
        let s = w / dist.max(1e-5);
        out.dvar[t][0] = [s * d[0], s * d[1], s * d[2]];
    }
}
