//! Rotate Plank: rotate a plank on a stake by −90° (docs/scenarios.md §3.3, §8).

use std::f64::consts::FRAC_PI_2;

use super::term_index;
use super::{
    Admission, BundledModel, Feature, LossEval, LossTerm, ScenarioDef, StudioHandle, effort, feat,
    sub3,
};
use crate::sim::StepState;
use crate::task::Task;

/// Rotate Plank.
pub(super) const DEF: ScenarioDef = ScenarioDef {
    name: "rotate-plank",
    title: "Rotate Plank",
    aliases: &["rotate"],
    features: &FEATURES,
    loss_terms: &LOSS_TERMS,
    scene_file: "rotate_plank.ron",
    scene_text: include_str!("../../../assets/scenes/rotate_plank.ron"),
    default_task: &[8.52, -4.4],
    admission: Admission {
        term: "f_rotate",
        threshold: 2.0,
    },
    max_iter: 100,
    cross_schedule: false,
    model: Some(BundledModel {
        file: "rotate_plank.json",
        text: include_str!("../../../assets/models/rotate_plank.json"),
        objective: None,
    }),
    targets: &[],
    goal_angle: Some(-FRAC_PI_2),
    handles: &[StudioHandle::MoveBoxes {
        movable_only: false,
        x: "x",
        y: "y",
    }],
    task_loss,
};

/// The stake position, in cm.
const FEATURES: [Feature; 2] = [
    feat("x", "stake x", -5.0, 25.0),
    feat("y", "stake y", -10.0, 10.0),
];

const LOSS_TERMS: [LossTerm; 3] = [
    effort(5.0),
    LossTerm {
        name: "f_touch",
        weight: 0.1,
        description: "Σ_i |x_ee(i) − x_stake|²",
    },
    LossTerm {
        name: "f_rotate",
        weight: 1000.0,
        description: "(θ_T + π/2)²",
    },
];

// the task terms by name (`LOSS_TERMS` order).
const F_TOUCH: usize = term_index(&LOSS_TERMS, "f_touch");
const F_ROTATE: usize = term_index(&LOSS_TERMS, "f_rotate");

// f_touch = Σ_i |x_ee(i) − x_stake|², f_rotate = (θ_T + π/2)² at the last control step, and
// their partials.
fn task_loss(task: &Task, states: &[StepState], out: &mut LossEval) {
    let ss = task.scene.sub_steps;
    let n = task.control_steps();
    let nq = task.model.ndof;
    let (wt, wr) = (LOSS_TERMS[F_TOUCH].weight, LOSS_TERMS[F_ROTATE].weight);
    for i in 0..n {
        let t = (i + 1) * ss;
        let d = sub3(&states[t].variables[0], &states[t].variables[1]);
        out.terms[F_TOUCH] += d.iter().map(|x| x * x).sum::<f64>();
        out.dvar[t][0] = [2.0 * wt * d[0], 2.0 * wt * d[1], 2.0 * wt * d[2]];
        out.dvar[t][1] = [-2.0 * wt * d[0], -2.0 * wt * d[1], -2.0 * wt * d[2]];
    }
    let t = n * ss;
    let e = states[t].q[nq - 1] + FRAC_PI_2;
    out.terms[F_ROTATE] = e * e;
    out.dq[t][nq - 1] = 2.0 * wr * e;
}
