//! Scene files and feature validation: clear errors naming the file, line or feature.

use task2morph::task::{Scenario, Task, TaskError};

#[test]
fn embedded_scenes_load_and_have_the_reference_sizes() {
    // (scenario, ndof, nu, variables)
    for (s, ndof, nu, nvar) in [
        (Scenario::FingerReach, 4, 4, 1),
        (Scenario::FlipBox, 8, 7, 2),
        (Scenario::RotatePlank, 7, 6, 2),
    ] {
        let t = Task::new(s, &s.default_task()).unwrap();
        assert_eq!(t.model.ndof, ndof, "{s}");
        assert_eq!(t.model.nu, nu, "{s}");
        assert_eq!(t.model.variables.len(), nvar, "{s}");
        assert_eq!(t.control_dim(), t.control_steps() * nu);
    }
    let flip = Task::new(Scenario::FlipBox, &Scenario::FlipBox.default_task()).unwrap();
    assert_eq!(flip.control_dim(), 210);
    let points: usize = flip
        .model
        .params
        .contact_points
        .iter()
        .take(13)
        .map(Vec::len)
        .sum();
    assert_eq!(points, 363);
}

#[test]
fn unknown_field_names_file_and_line() {
    let s = Scenario::FlipBox;
    let text = s
        .scene_text()
        .replace("    sub_steps: 5,", "    sub_steps: 5,\n    substeps: 5,");
    let line = text.lines().position(|l| l.contains("substeps")).unwrap() + 1;
    let err =
        task2morph::task::Scene::parse(&text, "my_scene.ron", &s.feature_names()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("my_scene.ron"), "{msg}");
    assert!(msg.contains(&format!("line {line}")), "{msg}");
    assert!(msg.contains("substeps"), "{msg}");
}

#[test]
fn syntax_error_and_bad_expression_are_reported() {
    let s = Scenario::FlipBox;
    let text = s.scene_text().replace("horizon: 150,", "horizon: 150");
    let msg = task2morph::task::Scene::parse(&text, "x.ron", &s.feature_names())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("x.ron") && msg.contains("line"), "{msg}");
    let text = s.scene_text().replace("\"a/2\"", "\"q/2\"");
    let msg = task2morph::task::Scene::parse(&text, "x.ron", &s.feature_names())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("unknown name \\\"q\\\"") || msg.contains("\"q\""),
        "{msg}"
    );
    assert!(!msg.contains("line 0"), "{msg}");
}

#[test]
fn scene_file_from_disk() {
    let dir = std::env::temp_dir().join(format!("t2m_scene_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("flip.ron");
    std::fs::write(&path, Scenario::FlipBox.scene_text()).unwrap();
    let scene = Scenario::FlipBox.load_scene(&path).unwrap();
    assert_eq!(scene, Scenario::FlipBox.scene().unwrap());
    let missing = Scenario::FlipBox
        .load_scene(&dir.join("nope.ron"))
        .unwrap_err();
    assert!(matches!(missing, TaskError::Io { .. }));
    let msg = missing.to_string();
    assert!(
        msg.contains("nope.ron"),
        "a missing scene file must be named: {msg}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_features_name_the_feature() {
    let s = Scenario::FlipBox;
    let err = Task::new(s, &[15.0, 0.0, f64::NAN, 5.0, 5.0]).unwrap_err();
    assert!(err.to_string().contains("feature a"), "{err}");
    let err = Task::new(s, &[30.0, 0.0, 5.0, 5.0, 5.0]).unwrap_err();
    assert!(
        err.to_string().contains("feature x") && err.to_string().contains("[-25, 25]"),
        "{err}"
    );
    let err = Task::new(s, &[1.0, 2.0]).unwrap_err();
    assert!(
        matches!(
            err,
            TaskError::FeatureCount {
                expected: 5,
                found: 2,
                ..
            }
        ),
        "{err}"
    );
    let err = Task::new(Scenario::RotatePlank, &[0.0, -11.0]).unwrap_err();
    assert!(err.to_string().contains("feature y"), "{err}");
    assert!(Scenario::from_name("flip_box").is_ok());
    assert!(Scenario::from_name("juggle").is_err());
}

#[test]
fn features_move_the_scene() {
    let s = Scenario::FlipBox;
    let t = Task::new(s, &[-4.0, 2.0, 4.0, 5.0, 6.0]).unwrap();
    let b = t.model.link_index("box").unwrap();
    let jt = t.model.params.joint_translation[b];
    assert_eq!([jt.x, jt.y, jt.z], [-4.0, 2.0, -10.0]);
    let bt = t.model.params.body_translation[b];
    assert_eq!([bt.x, bt.y, bt.z], [2.0, 0.0, 3.0]);
    assert_eq!(t.model.links[b].cuboid, Some([4.0, 5.0, 6.0]));
    let v = t.model.params.variable_points[1];
    assert_eq!([v.x, v.y, v.z], [4.0, 0.0, 4.0]);
    assert!((t.model.params.mass[b] - 120.0).abs() < 1e-12);
}

#[test]
fn a_scene_for_another_scenario_or_with_a_foreign_name_is_refused() {
    let dir = crate::common::scratch_dir("scene_for");
    let plank = dir.join("rotate_plank.ron");
    std::fs::write(&plank, Scenario::RotatePlank.scene_text()).unwrap();
    // the plank scene uses only x and y, which Flip Box also has: only its name tells.
    let msg = Scenario::FlipBox
        .load_scene(&plank)
        .unwrap_err()
        .to_string();
    let name_line = Scenario::RotatePlank
        .scene_text()
        .lines()
        .position(|l| l.trim_start().starts_with("name:"))
        .unwrap()
        + 1;
    assert!(
        msg.contains("rotate_plank.ron")
            && msg.contains(&format!("line {name_line}"))
            && msg.contains("\"rotate_plank\" scene")
            && msg.contains("\"flip_box\""),
        "{msg}"
    );
    let foo = dir.join("foo.ron");
    let text = Scenario::FlipBox
        .scene_text()
        .replacen("name: \"flip_box\"", "name: \"foo\"", 1);
    std::fs::write(&foo, text).unwrap();
    let msg = Scenario::FlipBox.load_scene(&foo).unwrap_err().to_string();
    assert!(msg.contains("\"foo\" scene"), "{msg}");
    for s in Scenario::ALL {
        assert_eq!(s.scene().unwrap().name, s.scene_name(), "{s}");
    }
}

#[test]
fn an_error_is_located_at_the_field_not_at_a_comment_mentioning_it() {
    let s = Scenario::FlipBox;
    let text = s.scene_text().replacen(
        "    horizon: 150,",
        "    // the horizon: 150 steps\n    horizon: 151,",
        1,
    );
    let line = text
        .lines()
        .position(|l| l.trim_start().starts_with("horizon: 151"))
        .unwrap()
        + 1;
    let msg = task2morph::task::Scene::parse(&text, "x.ron", &s.feature_names())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains(&format!("line {line}")) && msg.contains("multiple of sub_steps"),
        "{msg}"
    );
}
