//! Probe, a scenario for tests only (compiled into the library's unit tests, `cfg(test)`): the
//! fingertip reaches a point above a post. It exists to prove that a scenario is this one file and
//! one registry line: the CLI lists it and runs `design` on it, and the studio shows it with its
//! target, post and drag handles (the tests at the end of this file). Its scene is inline; it
//! ships no trained model.

use super::{Admission, Feature, LossEval, LossTerm, ScenarioDef, StudioHandle, effort, feat};
use super::{norm3, sub3, term_index};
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
    cross_schedule: false,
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

// the task term by name (`LOSS_TERMS` order).
const F_TASK: usize = term_index(&LOSS_TERMS, "f_task");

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
    let w = LOSS_TERMS[F_TASK].weight;
    let target = [task.features[0], task.features[1], task.features[2]];
    for i in 0..task.control_steps() {
        let t = (i + 1) * ss;
        let d = sub3(&states[t].variables[0], &target);
        let dist = norm3(&d);
        out.terms[F_TASK] += dist;
        let s = w / dist.max(1e-5);
        out.dvar[t][0] = [s * d[0], s * d[1], s * d[2]];
    }
}

#[cfg(test)]
mod tests {
    use crate::task::Scenario;

    #[test]
    fn the_probe_scenario_is_listed_with_its_features() {
        let args = crate::cli::scenarios::ScenariosArgs { json: false };
        let s = crate::cli::scenarios::render(&args).unwrap();
        for name in [
            "probe",
            "probe.ron",
            "probe point x",
            "probe point z",
            "f_task",
        ] {
            assert!(s.contains(name), "{name} missing from\n{s}");
        }
        assert_eq!(Scenario::ALL.last(), Some(&Scenario::Probe));
        // `scenarios --json`, which Python's `scenarios()` returns (python/src/lib.rs builds its
        // list with the same `scenario_json` over `Scenario::ALL`).
        let json =
            crate::cli::scenarios::render(&crate::cli::scenarios::ScenariosArgs { json: true })
                .unwrap();
        let all: serde_json::Value = serde_json::from_str(&json).unwrap();
        let probe = all.as_array().unwrap().last().unwrap();
        assert_eq!(probe["name"], "probe");
        assert_eq!(probe["control_dim"], 40);
        assert_eq!(probe["loss_terms"][1]["name"], "f_task");
    }

    #[test]
    fn design_runs_on_the_probe_scenario_within_its_iteration_budget() {
        use clap::Parser as _;
        let dir = std::env::temp_dir().join(format!("t2m_probe_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("probe.json");
        let cli = crate::cli::Cli::try_parse_from([
            "task2morph",
            "design",
            "--scenario",
            "probe",
            "--task",
            "14,2,1",
            "--quiet",
            "--no-report",
            "--out",
            out.to_str().unwrap(),
        ])
        .unwrap();
        crate::cli::run(cli).unwrap();
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let iterations = r["iterations"].as_u64().unwrap() as usize;
        assert!(iterations <= Scenario::Probe.max_iter(), "{iterations}");
        assert_eq!(crate::task::default_max_iter(Scenario::Probe), 20);
        assert_eq!(r["morph"].as_array().unwrap().len(), 9);
        // 200 steps at sub-steps 20: 10 control steps of the finger's 4 motors.
        assert_eq!(r["controls"].as_array().unwrap().len(), 40);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(feature = "studio")]
    #[test]
    fn the_studio_shows_the_probe_scenario_with_its_handles() {
        use crate::studio::task_handles::{HandleAction, HandleShape};
        use crate::studio::{StudioApp, StudioQueries};
        use egui::accesskit::Role;
        use egui_kittest::Harness;
        use egui_kittest::kittest::Queryable as _;

        let mut h = Harness::builder()
            .with_size(egui::vec2(1200.0, 800.0))
            .build_eframe(|_cc| StudioApp::new().expect("the built-in finger library loads"));
        h.run();
        let finger = h.state().last_frame_stats().triangles_total - 12;
        h.get_by_label("Probe").click();
        h.run();
        assert_eq!(h.state().scenario(), Scenario::Probe);
        for f in Scenario::Probe.features() {
            let _ = h.get_by_role_and_label(Role::Slider, f.description);
        }
        let _ = h.get_by_label("no trained model for this scenario: starting from P = 1");
        let st = h.state().last_frame_stats();
        assert_eq!(st.dots, 1, "the probe point");
        assert_eq!(st.triangles_total, finger + 12, "the post");
        assert_eq!(st.lines, 0, "no goal ghost");
        // the table's two handles, their features resolved by name: the point and the post move
        // (px, py).
        let handles = h.state().task_handles();
        assert_eq!(handles.len(), 2, "{handles:?}");
        assert!(matches!(handles[0].shape, HandleShape::Target(0)));
        assert!(matches!(handles[1].shape, HandleShape::Box(0)));
        for handle in handles {
            assert_eq!(handle.action, HandleAction::Move { x: 0, y: 1 });
        }
        assert_eq!(h.state().last_frame_stats().task_handles.len(), 2);
        // dragging the point moves the task in the horizontal plane.
        let f0 = h.state().features().to_vec();
        let p = h.state().last_frame_stats().task_handles[0];
        let from = egui::pos2(p[0], p[1]);
        let to = from + egui::vec2(0.0, 40.0);
        h.hover_at(from);
        h.run();
        h.drag_at(from);
        h.run();
        for k in 1..=6 {
            h.hover_at(from + (to - from) * (k as f32 / 6.0));
            h.run();
        }
        h.drop_at(to);
        h.run();
        let f1 = h.state().features().to_vec();
        assert_ne!(&f1[..2], &f0[..2], "the drag moved the point");
        assert_eq!(f1[2], f0[2], "the point's height is held");
    }
}
