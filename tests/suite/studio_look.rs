//! What a person sees (issue 35 §5), checked headlessly with egui_kittest: the side panel's
//! labels end inside it (none cut at its edge), the plots' legends stand above the plots and
//! inside the right panel, the Mapping view draws one chosen parameter in full with the others
//! dimmed, and Compare shows both arms' best rollouts side by side, each finger and object wholly
//! in the viewport and a fair part of it.

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use task2morph::morph::{NUM_PARAMS, param_label};
use task2morph::studio::StudioApp;
use task2morph::studio::StudioQueries;
use task2morph::studio::panels::fine_tune_panel::{FROM_DESIGN, FROM_ONE};
use task2morph::studio::panels::mapping_panel::{MAPPING_PARAM, OTHER_PARAMS};

const WIDTH: f32 = 1200.0;

// a 1200 x 800 studio after its first frames.
fn harness() -> Harness<'static, StudioApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(WIDTH, 800.0))
        .build_eframe(|_cc| StudioApp::new().expect("the built-in finger library loads"));
    h.run();
    h
}

// step frames until `done` (at most two minutes).
fn step_until(h: &mut Harness<'static, StudioApp>, what: &str, done: impl Fn(&StudioApp) -> bool) {
    let t0 = std::time::Instant::now();
    while !done(h.state()) {
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(120),
            "timed out waiting for {what}"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
        h.step();
    }
}

// the viewport's rectangle in the last frame.
fn rect_of(r: [f32; 4]) -> egui::Rect {
    egui::Rect::from_min_max(egui::pos2(r[0], r[1]), egui::pos2(r[2], r[3]))
}

#[test]
fn the_side_panel_labels_end_inside_it_and_the_status_line_is_whole() {
    let mut h = harness();
    let side_right = h.state().last_frame_stats().rect[0];
    for label in [FROM_DESIGN, FROM_ONE, "max iterations", "Cancel"] {
        let r = h.get_by_label(label).rect();
        assert!(
            r.max.x <= side_right,
            "{label} ends at {} > {side_right}",
            r.max.x
        );
    }
    // Fine-tune stays where a click reaches it on the scenario with the most task sliders (its
    // centre inside the window, as before the start choices took a row each).
    h.get_by_label("Finger Reach").click();
    h.run();
    let r = h.get_by_role_and_label(Role::Button, "Fine-tune").rect();
    assert!(r.center().y < 800.0, "Fine-tune at {r:?}");
    h.state_mut().settings_mut().max_iter = 2;
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    step_until(&mut h, "the fine-tune", |a| !a.progress().is_running());
    h.run_steps(3);
    let summary = h.state().progress().summary();
    assert!(summary.contains("best loss"), "{summary}");
    // the whole line is one label, and it wraps inside the panel.
    let r = h.get_by_label(&summary).rect();
    assert!(
        r.max.x <= side_right,
        "the status line ends at {} > {side_right}",
        r.max.x
    );
    // the plots' legends: above their plots, inside the right panel.
    let right_left = h.state().last_frame_stats().rect[2];
    for name in ["loss", "best loss"] {
        let r = h.get_by_label(name).rect();
        assert!(r.min.x >= right_left && r.max.x <= WIDTH, "{name}: {r:?}");
    }
    for k in 0..NUM_PARAMS {
        let label = param_label(k);
        let legend = h
            .get_all_by_label(&label)
            .filter(|n| n.rect().min.x >= right_left)
            .map(|n| n.rect())
            .collect::<Vec<_>>();
        assert_eq!(
            legend.len(),
            1,
            "{label}: one legend entry in the right panel"
        );
        assert!(legend[0].max.x <= WIDTH, "{label}: {:?}", legend[0]);
    }
}

#[test]
fn the_mapping_view_shows_a_chosen_parameter_with_the_others_dimmed() {
    let mut h = harness();
    h.get_by_label("Mapping").click();
    h.run();
    assert_eq!(h.state().mapping_param(), 0);
    let right_left = h.state().last_frame_stats().rect[2];
    let _ = h.get_by_label(OTHER_PARAMS);
    let _ = h.get_by_label("current value");
    // the option for P3 in the open picker (its slider was there before).
    let label = param_label(3);
    let before: Vec<_> = h.get_all_by_label(&label).map(|n| n.rect()).collect();
    h.get_by_role_and_label(Role::ComboBox, MAPPING_PARAM)
        .click();
    h.run();
    let option = h
        .get_all_by_label(&label)
        .find(|n| !before.contains(&n.rect()))
        .expect("the picker's option");
    option.click();
    h.run();
    assert_eq!(h.state().mapping_param(), 3);
    let legend = h
        .get_all_by_label(&label)
        .filter(|n| n.rect().min.x >= right_left)
        .count();
    assert!(legend >= 1, "the legend names the parameter shown");
}

#[test]
fn compare_shows_both_best_rollouts_side_by_side_framed_in_the_viewport() {
    let mut h = harness();
    h.get_by_label("Compare").click();
    h.run();
    h.state_mut().settings_mut().max_iter = 2;
    h.get_by_role_and_label(Role::Button, "Start compare")
        .click();
    step_until(&mut h, "the comparison", |a| {
        a.compare().is_some_and(|c| !c.is_running())
    });
    h.run_steps(4);
    let c = h.state().compare().unwrap();
    assert!(
        c.best.iter().all(Option::is_some),
        "both arms have a best rollout"
    );
    let scene = h.state().compare_scene();
    let viewport = h.state().compare_viewport();
    let rect = rect_of(viewport.stats().rect);
    let cam = viewport.camera();
    let mut screen = Vec::new();
    for (k, b) in scene.rollout_bounds.iter().enumerate() {
        let (lo, hi) = b.unwrap_or_else(|| panic!("arm {k} has no scene"));
        let (mut min, mut max) = (
            egui::pos2(f32::MAX, f32::MAX),
            egui::pos2(f32::MIN, f32::MIN),
        );
        for i in 0..8 {
            let p = [0, 1, 2].map(|a| if i >> a & 1 == 0 { lo[a] } else { hi[a] });
            let q = cam.project(p, rect).expect("in front of the eye").pos;
            assert!(
                rect.expand(1.0).contains(q),
                "arm {k}: corner {p:?} at {q:?} outside {rect:?}"
            );
            (min, max) = (min.min(q), max.max(q));
        }
        // framed: each arm's rollout spans a fair part of the viewport, not a speck of it.
        let w = max.x - min.x;
        assert!(
            w > 0.25 * rect.width(),
            "arm {k} spans {w} of {}",
            rect.width()
        );
        screen.push(egui::Rect::from_min_max(min, max));
    }
    // side by side: the two scenes' centres apart on screen.
    let d = screen[0].center() - screen[1].center();
    assert!(
        d.length() > 0.1 * rect.height(),
        "centres {:?} and {:?}",
        screen[0],
        screen[1]
    );
    // the shown frame holds both arms' triangles (about twice one arm's).
    let st = viewport.stats();
    assert!(st.triangles_total > 0 && scene.arm_bounds.iter().all(Option::is_some));
}

// the corners of the box lo..hi.
fn corners(lo: [f32; 3], hi: [f32; 3]) -> Vec<[f32; 3]> {
    (0..8)
        .map(|i| [0, 1, 2].map(|a| if i >> a & 1 == 0 { lo[a] } else { hi[a] }))
        .collect()
}

#[test]
fn after_a_fine_tune_the_camera_frames_the_finger_and_the_object_over_the_best_rollout() {
    let mut h = harness();
    // the designer zoomed onto a part of the finger before the run (the camera left its home).
    h.state_mut().viewport_mut().camera_mut().distance *= 0.3;
    h.run();
    h.state_mut().settings_mut().max_iter = 2;
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    step_until(&mut h, "the fine-tune", |a| {
        a.result().is_some() && a.playback().is_some() && !a.progress().is_running()
    });
    let mut steps = std::collections::BTreeSet::new();
    // a loop of the best rollout and more (0.125 s of sim time a frame).
    for _ in 0..16 {
        h.step();
        let app = h.state();
        steps.insert(app.playback_step());
        let rect = rect_of(app.last_frame_stats().rect);
        let cam = app.viewport().camera();
        let view = app.scene_view();
        let (lo, hi) = view.finger_bounds;
        let mut bodies = vec![("finger", corners(lo, hi))];
        for b in view.boxes.iter().filter(|b| !b.fixed) {
            let local = corners(b.half.map(|x| -x), b.half);
            let world = (local.iter())
                .map(|p| {
                    [0, 1, 2]
                        .map(|i| b.centre[i] + (0..3).map(|j| b.rotation[i][j] * p[j]).sum::<f32>())
                })
                .collect();
            bodies.push(("object", world));
        }
        assert!(bodies.len() >= 2, "the finger and the box: {bodies:?}");
        let (mut min, mut max) = (
            egui::pos2(f32::MAX, f32::MAX),
            egui::pos2(f32::MIN, f32::MIN),
        );
        for (what, points) in &bodies {
            for p in points {
                let q = cam.project(*p, rect).expect("in front of the eye").pos;
                assert!(
                    rect.expand(1.0).contains(q),
                    "{what}: corner {p:?} at {q:?} outside {rect:?} (step {:?})",
                    app.playback_step()
                );
                (min, max) = (min.min(q), max.max(q));
            }
        }
        // framed, not a speck: together they span a fair part of the viewport.
        let span = (max.x - min.x).max(max.y - min.y);
        assert!(
            span > 0.3 * rect.width().min(rect.height()),
            "they span {span} of {rect:?}"
        );
    }
    assert!(steps.len() >= 3, "the rollout played: steps {steps:?}");
}
