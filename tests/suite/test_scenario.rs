//! A scenario is one file and one registry line: the test-only fifth scenario `probe`
//! (`src/task/scenarios/probe.rs`, compiled with the feature `test-scenario`) is listed by
//! `task2morph scenarios`, runs `design` with its own iteration budget, and shows in the studio
//! with its target, its post and their drag handles, resolved from its handle table by feature
//! name. Run it with `cargo test --features test-scenario --test suite test_scenario`.

use task2morph::task::Scenario;

use crate::common::{bin, scratch_file};

#[test]
fn the_probe_scenario_is_listed_with_its_features() {
    let out = bin().args(["scenarios"]).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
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
}

#[test]
fn design_runs_on_the_probe_scenario_within_its_iteration_budget() {
    let out = scratch_file("test_scenario", "probe.json");
    let o = bin()
        .args([
            "design",
            "--scenario",
            "probe",
            "--task",
            "14,2,1",
            "--quiet",
            "--no-report",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let iterations = r["iterations"].as_u64().unwrap() as usize;
    assert!(iterations <= Scenario::Probe.max_iter(), "{iterations}");
    assert_eq!(task2morph::task::default_max_iter(Scenario::Probe), 20);
    assert_eq!(r["morph"].as_array().unwrap().len(), 9);
    // 200 steps at sub-steps 20: 10 control steps of the finger's 4 motors.
    assert_eq!(r["controls"].as_array().unwrap().len(), 40);
}

#[cfg(feature = "studio")]
#[test]
fn the_studio_shows_the_probe_scenario_with_its_handles() {
    use egui::accesskit::Role;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable as _;
    use task2morph::studio::StudioApp;
    use task2morph::studio::task_handles::{HandleAction, HandleShape};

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
    assert!(matches!(handles[0].shape, HandleShape::Point { .. }));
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
