//! Probe, a scenario for tests only (feature `test-scenario`): the fingertip reaches a point
//! above a post. It exists to prove that a scenario is this one file and one registry line: the
//! CLI lists it and runs `design` on it, and the studio shows it with its target, post and drag
//! handles (`tests/suite/test_scenario.rs`). Its scene is inline; it ships no trained model.

use super::{Admission, Feature, LossEval, LossTerm, ScenarioDef, StudioHandle, effort, feat};
use super::{norm3, sub3};
use crate::sim::StepState;
use crate::task::Task;

/// Probe.
pub(super) const DEF: ScenarioDef = ScenarioDef {
    name: "probe",
    title: "Probe",
    aliases: &["probe-point"],
    features: &FEATURES,
    loss_terms: &LOSS_TERMS,
    scene_file: "probe.ron",
    scene_text: SCENE,
    default_task: &[12.0, 0.0, 0.0],
    admission: Admission {
        term: "f_task",
        threshold: 50.0,
    },
    max_iter: 20,
    model: None,
    targets: &[["px", "py", "pz"]],
    goal_angle: None,
    handles: &[
        StudioHandle::MoveTargets,
        StudioHandle::MoveBoxes {
            movable_only: false,
            x: "px",
            y: "py",
        },
    ],
    task_loss,
};

/// The point above the post, in cm.
const FEATURES: [Feature; 3] = [
    feat("px", "probe point x", 5.0, 20.0),
    feat("py", "probe point y", -10.0, 10.0),
    feat("pz", "probe point z", -10.0, 10.0),
];

const LOSS_TERMS: [LossTerm; 2] = [
    effort(0.1),
    LossTerm {
        name: "f_task",
        weight: 10.0,
        description: "Σ_i |x_ee(i) − T| (unsquared)",
    },
];

/// Finger Reach's finger (fixed root, no gravity, no contacts) and a fixed 2x2x8 post whose top
/// is 2 cm below the point.
const SCENE: &str = r#"Scene(
    name: "probe",
    h: 0.005,
    integrator: Bdf2,
    gravity: (0.0, 0.0, 0.0),
    horizon: 200,
    sub_steps: 20,
    newton_max_iter: Some(100),
    morph_bounds: (0.5, 4.0),
    ground: None,
    finger: (
        root_joint: Fixed,
        root_translation: (0.0, 0.0, 0.0),
        root_rotation: (0.0, 0.0, 0.0),
        root_damping: 0.0,
        root_motor: None,
        joint_damping: 1e5,
        abduction_motor: Some(6e5),
        flexion_motor: 6e5,
        end_effector: TipCentreTop,
        contact_points: false,
    ),
    objects: [
        (
            name: "post",
            parent: None,
            joint: Fixed,
            translation: ("px", "py", "pz-6"),
            damping: 0.0,
            cuboid: (size: (2.0, 2.0, 8.0), density: 0.3, at: (0.0, 0.0, 0.0)),
        ),
    ],
    contacts: [],
    variables: [],
)"#;

// f_task = Σ_i |x_ee(i) − T|, and its partials.
fn task_loss(task: &Task, states: &[StepState], out: &mut LossEval) {
    let ss = task.scene.sub_steps;
    let w = LOSS_TERMS[1].weight;
    let target = [task.features[0], task.features[1], task.features[2]];
    for i in 0..task.control_steps() {
        let t = (i + 1) * ss;
        let d = sub3(&states[t].variables[0], &target);
        let dist = norm3(&d);
        out.terms[1] += dist;
        let s = w / dist.max(1e-5);
        out.dvar[t][0] = [s * d[0], s * d[1], s * d[2]];
    }
}
