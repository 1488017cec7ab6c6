//! Flip Box: flip a box hinged about an edge by 90° (docs/scenarios.md §3.2, §8).

use std::f64::consts::FRAC_PI_2;

use super::term_index;
use super::{
    Admission, BundledModel, Feature, LossEval, LossTerm, ScenarioDef, StudioHandle, effort, feat,
    sub3,
};
use crate::sim::StepState;
use crate::task::Task;

/// Flip Box.
pub(super) const DEF: ScenarioDef = ScenarioDef {
    name: "flip-box",
    title: "Flip Box",
    aliases: &["flip"],
    features: &FEATURES,
    loss_terms: &LOSS_TERMS,
    scene_file: "flip_box.ron",
    scene_text: include_str!("../../../assets/scenes/flip_box.ron"),
    default_task: &[15.0, 0.0, 5.0, 5.0, 5.0],
    admission: Admission {
        term: "f_flip",
        threshold: 30.0,
    },
    max_iter: 100,
    cross_schedule: true,
    model: Some(BundledModel {
        file: "flip_box.json",
        text: include_str!("../../../assets/models/flip_box.json"),
        objective: None,
    }),
    targets: &[],
    goal_angle: Some(FRAC_PI_2),
    handles: &HANDLES,
    task_loss,
};

/// The box's hinge position and size, in cm.
const FEATURES: [Feature; 5] = [
    feat("x", "box hinge x", -25.0, 25.0),
    feat("y", "box hinge y", -5.0, 5.0),
    feat("a", "box size along x", 2.0, 9.0),
    feat("b", "box size along y", 2.0, 9.0),
    feat("c", "box height", 2.0, 9.0),
];

/// The box moves (hinge x, y); its face handles resize it: +x the size along x, ±y the size
/// along y (both sides, so twice the displacement), the top its height. The hinge side (−x) and
/// the bottom stay.
const HANDLES: [StudioHandle; 5] = [
    StudioHandle::MoveBoxes {
        movable_only: true,
        x: "x",
        y: "y",
    },
    face(0, 1.0, "a", 1.0),
    face(1, 1.0, "b", 2.0),
    face(1, -1.0, "b", 2.0),
    face(2, 1.0, "c", 1.0),
];

// a face handle of the box.
const fn face(axis: usize, sign: f64, feature: &'static str, gain: f64) -> StudioHandle {
    StudioHandle::BoxFace {
        axis,
        sign,
        feature,
        gain,
    }
}

const LOSS_TERMS: [LossTerm; 3] = [
    effort(5.0),
    LossTerm {
        name: "f_touch",
        weight: 1.0,
        description: "Σ_{i<15} |x_ee(i) − x_box(i)|²",
    },
    LossTerm {
        name: "f_flip",
        weight: 50.0,
        description: "Σ_i (θ(i) − π/2)²",
    },
];

// the task terms by name (`LOSS_TERMS` order).
const F_TOUCH: usize = term_index(&LOSS_TERMS, "f_touch");
const F_FLIP: usize = term_index(&LOSS_TERMS, "f_flip");

// f_touch = Σ_{i<n/2} |x_ee(i) − x_box(i)|², f_flip = Σ_i (θ(i) − π/2)², and their partials.
fn task_loss(task: &Task, states: &[StepState], out: &mut LossEval) {
    let ss = task.scene.sub_steps;
    let n = task.control_steps();
    let nq = task.model.ndof;
    let (wt, wf) = (LOSS_TERMS[F_TOUCH].weight, LOSS_TERMS[F_FLIP].weight);
    for i in 0..n {
        let t = (i + 1) * ss;
        if i < n / 2 {
            let d = sub3(&states[t].variables[0], &states[t].variables[1]);
            out.terms[F_TOUCH] += d.iter().map(|x| x * x).sum::<f64>();
            out.dvar[t][0] = [2.0 * wt * d[0], 2.0 * wt * d[1], 2.0 * wt * d[2]];
            out.dvar[t][1] = [-2.0 * wt * d[0], -2.0 * wt * d[1], -2.0 * wt * d[2]];
        }
        let e = states[t].q[nq - 1] - FRAC_PI_2;
        out.terms[F_FLIP] += e * e;
        out.dq[t][nq - 1] = 2.0 * wf * e;
    }
}
