//! Turn Wheel: turn a wheel on a fixed horizontal axle by 90° (docs/scenarios.md §3.4).
//!
//! The wheel is a 12-sided prism (a convex hull, `sim::convex`) centred on its axle, so a push
//! through the axle does nothing: only friction at the rim turns it. The Flip Box finger pushes a
//! face with its normal force; here the tip has to press down and drag, which asks for other
//! tip widths (the contact scale multiplies the friction stiffness) and phalanx lengths.

use std::f64::consts::FRAC_PI_2;

use super::term_index;
use super::{
    Admission, BundledModel, Feature, LossEval, LossTerm, ObjectiveRefinement, ScenarioDef,
    StudioHandle, effort, feat,
};
use super::{norm3, sub3};
use crate::sim::StepState;
use crate::task::Task;

/// Turn Wheel.
pub(super) const DEF: ScenarioDef = ScenarioDef {
    name: "turn-wheel",
    title: "Turn Wheel",
    aliases: &["wheel"],
    features: &FEATURES,
    loss_terms: &LOSS_TERMS,
    scene_file: "turn_wheel.ron",
    // Flip Box's finger and ground; a 12-sided wheel of density 1 on a revolute axle along y at
    // `(x, y, r − 9)`, its rim 1 cm above the ground, damping 1e4.
    scene_text: include_str!("../../../assets/scenes/turn_wheel.ron"),
    default_task: &[15.0, 0.0, 3.0, 4.0],
    admission: Admission {
        term: "f_turn",
        threshold: 10.0,
    },
    max_iter: 40,
    cross_schedule: false,
    model: Some(BundledModel {
        file: "turn_wheel.json",
        text: include_str!("../../../assets/models/turn_wheel.json"),
        // chosen on validation seeds 1 and 2 (docs/mapping.md, "Two passes, and the judged
        // targets in a cold refit"; assets/models/README.md).
        objective: Some(ObjectiveRefinement {
            warm_start: "turn_wheel.regression.json",
            tasks: 100,
            judge_starts: 4,
            passes: 1,
        }),
    }),
    targets: &[],
    goal_angle: Some(FRAC_PI_2),
    handles: &HANDLES,
    task_loss,
};

/// The axle's position, the wheel's radius and width, in cm.
const FEATURES: [Feature; 4] = [
    feat("x", "wheel axle x", 12.0, 20.0),
    feat("y", "wheel axle y", -3.0, 3.0),
    feat("r", "wheel radius", 2.0, 4.0),
    feat("w", "wheel width (y)", 2.0, 6.0),
];

/// The wheel moves (axle x, y); its ±y faces change the width (both sides: twice the
/// displacement), its top the radius (the axle rises with it, so half the displacement).
const HANDLES: [StudioHandle; 4] = [
    StudioHandle::MoveBoxes {
        movable_only: true,
        x: "x",
        y: "y",
    },
    StudioHandle::BoxFace {
        axis: 1,
        sign: 1.0,
        feature: "w",
        gain: 2.0,
    },
    StudioHandle::BoxFace {
        axis: 1,
        sign: -1.0,
        feature: "w",
        gain: 2.0,
    },
    StudioHandle::BoxFace {
        axis: 2,
        sign: 1.0,
        feature: "r",
        gain: 0.5,
    },
];

const LOSS_TERMS: [LossTerm; 3] = [
    effort(5.0),
    LossTerm {
        name: "f_touch",
        weight: 1.0,
        description: "Σ_{i<n/2} |x_ee(i) − x_top|², x_top the wheel's top at rest",
    },
    LossTerm {
        name: "f_turn",
        weight: 50.0,
        description: "Σ_i (θ(i) − π/2)²",
    },
];

// the task terms by name (`LOSS_TERMS` order).
const F_TOUCH: usize = term_index(&LOSS_TERMS, "f_touch");
const F_TURN: usize = term_index(&LOSS_TERMS, "f_turn");

// f_touch = Σ_{i<n/2} |x_ee(i) − x_top|², f_turn = Σ_i (θ(i) − π/2)², and their partials.
fn task_loss(task: &Task, states: &[StepState], out: &mut LossEval) {
    let ss = task.scene.sub_steps;
    let n = task.control_steps();
    let nq = task.model.ndof;
    let (wt, wf) = (LOSS_TERMS[F_TOUCH].weight, LOSS_TERMS[F_TURN].weight);
    let f = &task.features;
    let top = [f[0], f[1], 2.0 * f[2] - 9.0];
    for i in 0..n {
        let t = (i + 1) * ss;
        if i < n / 2 {
            let d = sub3(&states[t].variables[0], &top);
            let dist = norm3(&d);
            out.terms[F_TOUCH] += dist * dist;
            out.dvar[t][0] = [2.0 * wt * d[0], 2.0 * wt * d[1], 2.0 * wt * d[2]];
        }
        let e = states[t].q[nq - 1] - FRAC_PI_2;
        out.terms[F_TURN] += e * e;
        out.dq[t][nq - 1] = 2.0 * wf * e;
    }
}
