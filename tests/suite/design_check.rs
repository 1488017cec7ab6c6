//! The design check (docs/scenarios.md §3.5): P = 1 on every scenario's default task gives no
//! warning; a finger folded into itself and an object placed over the finger do, in the library,
//! in `eval` (human and `--json`) and in `design`.

use task2morph::morph::{ComponentLibrary, finger_geometry};
use task2morph::task::LinkShapes;
use task2morph::task::{DesignWarning, check_design, check_shapes_at, check_task_design};
use task2morph::task::{Scenario, Task};

use crate::common::bin;

/// Flip Box with its tallest box (9 cm: the top 1 cm under the finger's axis) under the palm:
/// the finger starts inside the box.
const BOX_OVER_FINGER: [f64; 5] = [-2.0, 0.0, 6.0, 5.0, 9.0];

#[test]
fn p_one_on_every_scenario_gives_no_warning() {
    for s in Scenario::ALL {
        let task = Task::new(s, &s.default_task()).unwrap();
        let w = check_task_design(&task, &[1.0; 9]).unwrap();
        assert!(w.is_empty(), "{s}: {w:?}");
    }
}

#[test]
fn a_finger_folded_into_itself_gives_a_link_warning() {
    let task = Task::new(Scenario::FingerReach, &Scenario::FingerReach.default_task()).unwrap();
    let p = [1.0; 9];
    let model = task
        .model
        .with_params(task.sim_params(&p).unwrap())
        .unwrap();
    let lib = ComponentLibrary::default_library().unwrap();
    let geometry = finger_geometry(&p, lib, &task.bounds).unwrap();
    let shapes = LinkShapes::new(&model, &geometry).unwrap();
    // straight: nothing; every hinge of the finger bent by 150°: links fold into each other.
    let rest = vec![0.0; model.ndof];
    assert!(check_shapes_at(&model, &shapes, &rest).is_empty());
    let mut folded = rest.clone();
    for link in model.links.iter().take(geometry.bodies.len()).skip(1) {
        if link.ndof() == 1 {
            folded[link.dof_offset] = 2.6;
        }
    }
    let w = check_shapes_at(&model, &shapes, &folded);
    let pairs: Vec<_> = w
        .iter()
        .filter_map(|w| match w {
            DesignWarning::LinksIntersect { a, b } => Some((a.0, b.0)),
            DesignWarning::FingerInObject { .. } => None,
        })
        .collect();
    assert!(!pairs.is_empty(), "{w:?}");
    // never the two links joined at a joint.
    for (a, b) in pairs {
        assert!(
            model.links[b].parent != Some(a) && model.links[a].parent != Some(b),
            "{a} {b}"
        );
    }
    assert!(
        w[0].to_string().contains("intersect at rest") || w[0].to_string().contains("intersect"),
        "{}",
        w[0]
    );
    // the same check from the geometry gives what the shapes give at rest.
    assert!(check_design(&model, &geometry).unwrap().is_empty());
}

#[test]
fn an_object_over_the_finger_gives_a_warning() {
    let s = Scenario::FlipBox;
    let task = Task::new(s, &BOX_OVER_FINGER).unwrap();
    let w = check_task_design(&task, &[1.0; 9]).unwrap();
    assert!(
        w.iter().any(
            |w| matches!(w, DesignWarning::FingerInObject { object, .. } if object.1 == "box")
        ),
        "{w:?}"
    );
    assert!(
        w[0].to_string().contains("starts inside object \"box\""),
        "{}",
        w[0]
    );
}

// `eval` with the features `task`, human (`json` false) or `--json`: its stdout.
fn eval(task: &str, json: bool) -> String {
    let mut cmd = bin();
    cmd.args([
        "eval",
        "--scenario",
        "flip-box",
        "--task",
        task,
        "--morph",
        "1,1,1,1,1,1,1,1,1",
        "--controls",
        "zeros",
    ]);
    if json {
        cmd.arg("--json");
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn eval_prints_the_warnings_and_its_json_holds_them() {
    let over = BOX_OVER_FINGER.map(|v| v.to_string()).join(",");
    let v: serde_json::Value = serde_json::from_str(&eval(&over, true)).unwrap();
    let w = v["warnings"].as_array().expect("a warnings array");
    assert!(!w.is_empty());
    assert!(
        w[0].as_str().unwrap().contains("starts inside object"),
        "{w:?}"
    );
    let human = eval(&over, false);
    assert!(
        human
            .lines()
            .any(|l| l.starts_with("warning: finger link") && l.contains("\"box\"")),
        "{human}"
    );
    let v: serde_json::Value = serde_json::from_str(&eval("15,0,5,5,5", true)).unwrap();
    assert_eq!(v["warnings"], serde_json::json!([]));
    assert!(!eval("15,0,5,5,5", false).contains("warning:"));
}

#[test]
fn design_warns_about_its_start_and_its_result_file_holds_the_warnings() {
    let out_file = crate::common::scratch_file("design_check", "over.json");
    let over = BOX_OVER_FINGER.map(|v| v.to_string()).join(",");
    let out = bin()
        .args([
            "design",
            "--scenario",
            "flip-box",
            "--task",
            &over,
            "--max-iter",
            "1",
        ])
        .arg("--no-report")
        .arg("--quiet")
        .arg("--out")
        .arg(&out_file)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: the start design: finger link"),
        "{err}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    assert!(
        !v["warnings"].as_array().expect("warnings").is_empty(),
        "{v}"
    );
}
