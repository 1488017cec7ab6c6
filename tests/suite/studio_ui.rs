//! Headless UI tests of the studio with egui_kittest (no GPU, no window), by accessibility label:
//! design sliders move the cages and meshes the viewport draws and reset buttons restore them;
//! each scenario can be picked and shows its scene; a task slider re-predicts the design;
//! Fine-tune runs a short co-design on the worker (plots fill, the best loss falls, the finger
//! follows, two starts and which one was kept), Cancel stops it, a task change restarts it, and a
//! worker error shows a message; an ensemble shows its spread beside the design sliders; the
//! mapping view's ground truth arrives point by point and a task change cancels it.

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use task2morph::morph::DesignBounds;
use task2morph::morph::NUM_HANDLES;
use task2morph::morph::{NUM_PARAMS, param_label};
use task2morph::studio::StudioApp;
use task2morph::studio::StudioQueries;
use task2morph::studio::prediction::Predictor;
use task2morph::studio::run_progress::RunStatus;
use task2morph::task::Scenario;

/// Index of the tip cage among the 9 drawn cages (palm, knuckle, j0, p0, j1, p1, j2, p2, tip).
const TIP: usize = 8;
/// Index of the palm cage.
const PALM: usize = 0;

// a 1200 x 800 studio at P = 1, after its first frames.
fn harness() -> Harness<'static, StudioApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(|_cc| StudioApp::new().expect("the built-in finger library loads"));
    h.run();
    h
}

// the 14 drawn handles of cage `k`.
fn cage(handles: &[[f32; 2]], k: usize) -> &[[f32; 2]] {
    &handles[k * NUM_HANDLES..(k + 1) * NUM_HANDLES]
}

// largest screen distance between corresponding handles.
fn max_shift(a: &[[f32; 2]], b: &[[f32; 2]]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt())
        .fold(0.0, f32::max)
}

// mean of the handles of one cage.
fn mean(h: &[[f32; 2]]) -> [f32; 2] {
    let n = h.len() as f32;
    let s = h.iter().fold([0.0; 2], |s, p| [s[0] + p[0], s[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

// the screen direction (unit) of the finger's +x axis under the app's current camera.
fn screen_x_axis(app: &StudioApp) -> [f32; 2] {
    let r = app.last_frame_stats().rect;
    let rect = egui::Rect::from_min_max(egui::pos2(r[0], r[1]), egui::pos2(r[2], r[3]));
    let cam = app.viewport().camera();
    let t = cam.target;
    let a = cam.project(t, rect).expect("target visible").pos;
    let b = cam
        .project([t[0] + 1.0, t[1], t[2]], rect)
        .expect("visible")
        .pos;
    let d = b - a;
    let n = d.length();
    [d.x / n, d.y / n]
}

#[test]
fn all_nine_sliders_are_labelled_and_the_finger_is_drawn() {
    let h = harness();
    for k in 0..NUM_PARAMS {
        let _ = h.get_by_role_and_label(Role::Slider, &param_label(k));
    }
    let _ = h.get_by_label("Reset design");
    let _ = h.get_by_label("Reset view");
    let st = h.state().last_frame_stats();
    assert_eq!(st.handles.len(), 9 * NUM_HANDLES);
    assert!(
        st.handles
            .iter()
            .all(|p| p[0].is_finite() && p[1].is_finite())
    );
    assert!(
        st.triangles_total > 10_000,
        "{} triangles",
        st.triangles_total
    );
    // a closed mesh seen from outside shows roughly half its triangles.
    let frac = st.triangles_drawn as f64 / st.triangles_total as f64;
    assert!((0.3..0.7).contains(&frac), "drawn fraction {frac}");
    // the whole finger is inside the viewport.
    let b = st.mesh_bounds.expect("mesh drawn");
    assert!(
        b[0] >= st.rect[0] && b[2] <= st.rect[2],
        "{b:?} vs {:?}",
        st.rect
    );
    assert!(
        b[1] >= st.rect[1] && b[3] <= st.rect[3],
        "{b:?} vs {:?}",
        st.rect
    );
}

#[test]
fn phalanx_2_length_moves_the_tip_along_the_finger_and_not_the_palm() {
    let mut h = harness();
    // the predicted design starts well below the upper bound 3 of phalanx 2 length.
    assert!(h.state().design()[8] < 2.5, "{:?}", h.state().design());
    // a camera moved off its home stays put (at home it would re-frame the grown finger).
    h.state_mut().viewport_mut().camera_mut().yaw += 1e-4;
    h.run();
    let before = h.state().last_frame_stats().clone();
    h.get_by_role_and_label(Role::Slider, &param_label(8))
        .set_value_accesskit(3.0);
    h.run();
    let app = h.state();
    assert!((app.design()[8] - 3.0).abs() < 1e-9, "{:?}", app.design());
    let after = app.last_frame_stats();
    // the palm cage stays where it was.
    assert!(max_shift(cage(&before.handles, PALM), cage(&after.handles, PALM)) < 1e-3);
    // the tip cage moves, along the screen image of the finger's +x axis.
    let (m0, m1) = (
        mean(cage(&before.handles, TIP)),
        mean(cage(&after.handles, TIP)),
    );
    let d = [m1[0] - m0[0], m1[1] - m0[1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    assert!(len > 10.0, "tip moved only {len} points");
    let x = screen_x_axis(app);
    let cos = (d[0] * x[0] + d[1] * x[1]) / len;
    assert!(cos > 0.95, "tip moved along {d:?}, +x is {x:?}");
    // the drawn mesh grows towards the tip and its centroid moves.
    assert_ne!(before.mesh_bounds, after.mesh_bounds);
    let (c0, c1) = (before.mesh_centroid.unwrap(), after.mesh_centroid.unwrap());
    assert!((c1[0] - c0[0]).abs() + (c1[1] - c0[1]).abs() > 1.0);
}

#[test]
fn reset_design_restores_the_drawn_handles() {
    let mut h = harness();
    let before = h.state().drawn_handles();
    h.get_by_role_and_label(Role::Slider, &param_label(5))
        .set_value_accesskit(2.5);
    h.run();
    let moved = h.state().drawn_handles();
    assert!(max_shift(cage(&before, TIP), cage(&moved, TIP)) > 5.0);
    h.get_by_label("Reset design").click();
    h.run();
    assert_eq!(h.state().design(), h.state().predicted());
    assert_eq!(h.state().drawn_handles(), before);
}

#[test]
fn keyboard_moves_a_slider_and_its_cage() {
    let mut h = harness();
    let before = h.state().drawn_handles();
    let p0 = h.state().design()[0];
    h.get_by_role_and_label(Role::Slider, &param_label(0))
        .focus();
    h.run();
    for _ in 0..5 {
        h.key_press(egui::Key::ArrowRight);
        h.run();
    }
    let p = h.state().design()[0];
    assert!(p > p0, "joint 1 width is {p}, was {p0}");
    assert!(max_shift(&before, &h.state().drawn_handles()) > 0.5);
}

#[test]
fn sliders_stay_within_the_design_bounds() {
    let mut h = harness();
    h.get_by_role_and_label(Role::Slider, &param_label(6))
        .set_value_accesskit(100.0);
    h.run();
    // the slider took the input and clamped it to the upper bound (not ignored it at 1).
    let p = h.state().design()[6];
    assert_eq!(p, 3.0, "phalanx 0 length {p}");
    h.get_by_role_and_label(Role::Slider, &param_label(6))
        .set_value_accesskit(-7.0);
    h.run();
    assert_eq!(h.state().design()[6], 0.5);
    let mut app = StudioApp::new().unwrap();
    assert!(app.set_design([f64::NAN; 9]).is_err());
    assert!(app.set_design([5.0; 9]).is_err());
    assert_eq!(app.design(), app.predicted());
}

#[test]
fn dragging_orbits_and_reset_view_restores_the_camera() {
    let mut h = harness();
    let before = h.state().drawn_handles();
    let cam0 = *h.state().viewport().camera();
    let r = h.state().last_frame_stats().rect;
    let c = egui::pos2(0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3]));
    h.hover_at(c);
    h.run();
    h.drag_at(c);
    h.run();
    for k in 1..=5 {
        h.hover_at(c + egui::vec2(20.0 * k as f32, 5.0 * k as f32));
        h.run();
    }
    h.drop_at(c + egui::vec2(100.0, 25.0));
    h.run();
    let cam1 = *h.state().viewport().camera();
    assert!(cam1.yaw < cam0.yaw, "yaw {} -> {}", cam0.yaw, cam1.yaw);
    assert!(cam1.pitch > cam0.pitch);
    assert!(max_shift(cage(&before, PALM), cage(&h.state().drawn_handles(), PALM)) > 5.0);
    h.get_by_label("Reset view").click();
    h.run();
    assert_eq!(*h.state().viewport().camera(), cam0);
    assert_eq!(h.state().drawn_handles(), before);
}

#[test]
fn scroll_wheel_zooms_in() {
    let mut h = harness();
    let d0 = h.state().viewport().camera().distance;
    let r = h.state().last_frame_stats().rect;
    h.hover_at(egui::pos2(0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3])));
    h.run();
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 120.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    h.run();
    let d1 = h.state().viewport().camera().distance;
    assert!(d1 < 0.9 * d0, "distance {d0} -> {d1}");
}

#[test]
fn idle_frames_reuse_the_shaded_mesh() {
    let mut h = harness();
    let n = h.state().last_frame_stats().rebuilds;
    h.run_steps(3);
    assert_eq!(h.state().last_frame_stats().rebuilds, n);
    h.state_mut().set_design([1.2; 9]).unwrap();
    h.step();
    assert_eq!(h.state().last_frame_stats().rebuilds, n + 1);
}

// step frames (the worker keeps requesting repaints, so `run` would not settle) until `done`.
fn step_until(h: &mut Harness<'static, StudioApp>, what: &str, done: impl Fn(&StudioApp) -> bool) {
    let t0 = std::time::Instant::now();
    while !done(h.state()) {
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(120),
            "timed out waiting for {what}: {}",
            h.state().progress().summary()
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
        h.step();
    }
}

#[test]
fn each_scenario_can_be_picked_and_shows_its_scene() {
    let mut h = harness();
    h.get_by_label("Finger Reach").click();
    h.run();
    assert_eq!(h.state().scenario(), Scenario::FingerReach);
    if task2morph::net::bundled_model(Scenario::FingerReach).is_none() {
        let _ = h.get_by_label("no trained model for this scenario: starting from P = 1");
    }
    for f in Scenario::FingerReach.features() {
        let _ = h.get_by_role_and_label(Role::Slider, f.description);
    }
    let st = h.state().last_frame_stats();
    assert_eq!(st.dots, 4, "the four reach targets");
    let finger = st.triangles_total;
    h.get_by_label("Rotate Plank").click();
    h.run();
    assert_eq!(h.state().scenario(), Scenario::RotatePlank);
    let _ = h.get_by_role_and_label(Role::Slider, "stake x");
    let st = h.state().last_frame_stats();
    assert_eq!(st.triangles_total, finger + 2 * 12, "stake and plank boxes");
    assert_eq!(st.lines, 12, "the plank's target pose");
    assert_eq!(st.dots, 0);
    h.get_by_label("Flip Box").click();
    h.run();
    assert_eq!(h.state().scenario(), Scenario::FlipBox);
    for f in Scenario::FlipBox.features() {
        let _ = h.get_by_role_and_label(Role::Slider, f.description);
    }
    let st = h.state().last_frame_stats();
    assert_eq!(st.triangles_total, finger + 12, "the box");
    assert_eq!(st.lines, 12, "the box's target pose");
    // the whole scene is framed.
    let b = st.scene_bounds.expect("scene drawn");
    assert!(b[0] >= st.rect[0] && b[2] <= st.rect[2] && b[1] >= st.rect[1] && b[3] <= st.rect[3]);
}

#[test]
fn a_task_slider_moves_the_box_and_the_design_follows_the_prediction() {
    let mut h = harness();
    assert_eq!(h.state().scenario(), Scenario::FlipBox);
    let source = h.state().prediction_source().message();
    let _ = h.get_by_label(&source);
    h.get_by_role_and_label(Role::Slider, &param_label(8))
        .set_value_accesskit(2.0);
    h.run();
    assert_eq!(h.state().design()[8], 2.0);
    let before = h.state().last_frame_stats().clone();
    h.get_by_role_and_label(Role::Slider, "box hinge x")
        .set_value_accesskit(20.0);
    h.run();
    let app = h.state();
    assert_eq!(app.features()[0], 20.0);
    let (expected, _) =
        Predictor::new().predict(Scenario::FlipBox, app.features(), &DesignBounds::default());
    assert_eq!(
        app.design(),
        &expected,
        "the design is the prediction for the new task"
    );
    assert!(
        app.timing().total_ms() < 1000.0,
        "update took {} ms",
        app.timing().total_ms()
    );
    assert_ne!(
        before.scene_bounds,
        app.last_frame_stats().scene_bounds,
        "the box moved"
    );
    // a manual design survives a task change.
    h.get_by_label("Keep manual design").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, &param_label(0))
        .set_value_accesskit(1.5);
    h.run();
    h.get_by_role_and_label(Role::Slider, "box height")
        .set_value_accesskit(8.0);
    h.run();
    assert_eq!(h.state().features()[4], 8.0);
    assert_eq!(h.state().design()[0], 1.5);
}

#[test]
fn fine_tune_runs_on_the_worker_plots_and_lowers_the_best_loss() {
    let mut h = harness();
    h.get_by_label("Finger Reach").click();
    h.run();
    h.state_mut().settings_mut().max_iter = 3;
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    h.step();
    assert!(h.state().progress().is_running());
    step_until(&mut h, "the run to finish", |a| !a.progress().is_running());
    let app = h.state();
    let pr = app.progress();
    assert!(
        matches!(pr.status, RunStatus::Finished(_)),
        "{:?}",
        pr.status
    );
    assert!(pr.points.len() >= 3, "{} points", pr.points.len());
    let (first, best) = (pr.initial_loss().unwrap(), pr.best_loss().unwrap());
    assert!(best < first, "best {best} vs first {first}");
    let r = app.result().expect("a result");
    // from the predicted finger: the joint start (plotted) and a controls-only start at the same
    // design beside it; the lower is kept, so the run never ends above the controls-only one.
    assert_eq!(r.starts.len(), 2, "{:?}", r.starts);
    let controls_only_kept = r.starts[1].kept;
    assert_eq!(
        r.starts[0].episodes + usize::from(controls_only_kept),
        pr.points.len()
    );
    assert!(r.loss <= r.starts[1].loss && r.loss <= r.starts[0].loss);
    assert_eq!(
        app.design(),
        &pr.best.unwrap().1,
        "the finger shows the best design"
    );
    if controls_only_kept {
        assert_eq!(app.design(), &r.morph, "the kept design");
    }
    let _ = h.get_by_label_contains("episodes · loss");
    let _ = h.get_by_label_contains(&format!(
        "kept start {} of 2",
        if controls_only_kept { 2 } else { 1 }
    ));
    // the best rollout plays back with its fingertip trail.
    step_until(&mut h, "playback", |a| a.playback_step().is_some());
    assert!(h.state().playback().is_some());
    let _ = h.get_by_label("Show best rollout");
    let _ = h.get_by_role_and_label(Role::Slider, "sim time");
}

#[test]
fn cancel_stops_a_run_and_a_task_change_restarts_it() {
    let mut h = harness();
    h.get_by_label("Finger Reach").click();
    h.run();
    h.state_mut().settings_mut().max_iter = 1000;
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    step_until(&mut h, "an episode", |a| !a.progress().points.is_empty());
    // a task change cancels the run and restarts it after a pause.
    h.get_by_role_and_label(Role::Slider, "target 0 x")
        .set_value_accesskit(12.0);
    h.step();
    assert!(h.state().restart_pending());
    step_until(&mut h, "the restart", |a| {
        !a.restart_pending() && a.progress().is_running() && a.features()[0] == 12.0
    });
    step_until(&mut h, "an episode of the new run", |a| {
        !a.progress().points.is_empty()
    });
    h.get_by_role_and_label(Role::Button, "Cancel").click();
    step_until(&mut h, "the cancel", |a| !a.progress().is_running());
    match &h.state().progress().status {
        RunStatus::Finished(m) => assert!(m.contains("cancelled"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(h.state().result().unwrap().iterations < 1000);
}

#[test]
fn a_worker_error_shows_a_message_and_the_studio_goes_on() {
    let mut h = harness();
    {
        let s = h.state_mut().settings_mut();
        s.stream = true;
        s.rrd_path = "/nonexistent-dir/run.rrd".into();
        s.max_iter = 2;
    }
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    step_until(&mut h, "the failure", |a| !a.progress().is_running());
    // the disabled controls fade back in over a few frames.
    h.run_steps(20);
    let _ = h.get_by_label_contains("/nonexistent-dir/run.rrd");
    assert!(matches!(h.state().progress().status, RunStatus::Failed(_)));
    h.get_by_role_and_label(Role::Slider, &param_label(8))
        .set_value_accesskit(1.5);
    h.run_steps(20);
    assert_eq!(h.state().design()[8], 1.5);
}

// eframe's storage, in memory.
#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_string(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn the_studio_remembers_scenario_task_and_view_between_launches() {
    use task2morph::studio::StudioMemory;
    let mut h = harness();
    h.get_by_label("Rotate Plank").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "stake x")
        .set_value_accesskit(20.0);
    h.run();
    h.state_mut().viewport_mut().camera_mut().orbit(40.0, -10.0);
    h.state_mut().viewport_mut().camera_mut().zoom(50.0);
    h.run();
    let features = h.state().features().to_vec();
    let cam = *h.state().viewport().camera();
    // what eframe does on exit: App::save into its storage.
    let mut storage = MemoryStorage::default();
    eframe::App::save(h.state_mut(), &mut storage);
    let memory = StudioMemory::from_storage(Some(&storage));
    assert_eq!(memory, h.state().memory());
    assert_eq!(StudioMemory::from_ron(&memory.to_ron()), memory);
    // the next launch.
    let mut h2 = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(move |_cc| StudioApp::with_memory(&memory).unwrap());
    h2.run();
    let app = h2.state();
    assert_eq!(app.scenario(), Scenario::RotatePlank);
    assert_eq!(app.features(), &features[..]);
    assert_eq!(features[0], 20.0);
    let (expected, _) = Predictor::new().predict(Scenario::RotatePlank, &features, app.bounds());
    assert_eq!(app.design(), &expected);
    let cam2 = app.viewport().camera();
    assert_eq!(
        (cam2.yaw, cam2.pitch, cam2.distance),
        (cam.yaw, cam.pitch, cam.distance)
    );
    let _ = h2.get_by_role_and_label(Role::Slider, "stake y");
}

#[test]
fn stored_state_that_makes_no_sense_falls_back_to_the_defaults() {
    use task2morph::studio::StudioMemory;
    assert_eq!(
        StudioMemory::from_ron("(scenario: 3, garbage"),
        StudioMemory::default()
    );
    assert_eq!(StudioMemory::from_storage(None), StudioMemory::default());
    let fresh = StudioApp::new().unwrap();
    let mut memory = StudioMemory {
        scenario: "juggle-eggs".into(),
        view: Some([f32::NAN, 0.3, -5.0]),
        ..Default::default()
    };
    memory
        .tasks
        .insert("flip-box".into(), vec![f64::NAN, 0.0, 5.0, 5.0, 5.0]);
    memory
        .tasks
        .insert("rotate-plank".into(), vec![1000.0, 0.0]);
    memory.tasks.insert("finger-reach".into(), vec![1.0, 2.0]);
    // through RON too: NaN and out-of-range values survive the text and are refused after it.
    let memory = StudioMemory::from_ron(&memory.to_ron());
    let app = StudioApp::with_memory(&memory).unwrap();
    assert_eq!(app.scenario(), Scenario::FlipBox);
    assert_eq!(app.features(), &Scenario::FlipBox.default_task()[..]);
    assert_eq!(app.viewport().camera(), fresh.viewport().camera());
    let mut app = app;
    app.set_scenario(Scenario::RotatePlank).unwrap();
    assert_eq!(app.features(), &Scenario::RotatePlank.default_task()[..]);
    app.set_scenario(Scenario::FingerReach).unwrap();
    assert_eq!(app.features(), &Scenario::FingerReach.default_task()[..]);
}

// press at `from`, move in steps to `to` and let go.
fn drag(h: &mut Harness<'static, StudioApp>, from: egui::Pos2, to: egui::Pos2) {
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
}

#[test]
fn dragging_the_box_and_its_face_handle_changes_the_task_and_the_prediction_follows() {
    use task2morph::studio::task_handles::{HandleAction, HandleShape};
    let mut h = harness();
    assert_eq!(h.state().scenario(), Scenario::FlipBox);
    let f0 = h.state().features().to_vec();
    let cam0 = *h.state().viewport().camera();
    let at = |app: &StudioApp, want: &dyn Fn(&HandleShape, &HandleAction) -> bool| {
        let i = app
            .task_handles()
            .iter()
            .position(|t| want(&t.shape, &t.action))
            .expect("handle");
        let p = app.last_frame_stats().task_handles[i];
        egui::pos2(p[0], p[1])
    };
    // the box: drag it along the screen image of +x.
    let from = at(h.state(), &|s, _| matches!(s, HandleShape::Box(_)));
    let x = screen_x_axis(h.state());
    drag(&mut h, from, from + egui::vec2(60.0 * x[0], 60.0 * x[1]));
    let app = h.state();
    let f1 = app.features().to_vec();
    assert!(f1[0] > f0[0] + 1.0, "hinge x {} -> {}", f0[0], f1[0]);
    assert!(
        (f1[1] - f0[1]).abs() < 0.5 * (f1[0] - f0[0]),
        "{f0:?} -> {f1:?}"
    );
    assert_eq!(&f1[2..], &f0[2..], "moving keeps the size");
    let (expected, _) = Predictor::new().predict(Scenario::FlipBox, &f1, app.bounds());
    assert_eq!(app.design(), &expected, "the design is the prediction");
    let cam1 = app.viewport().camera();
    assert_eq!(
        (cam1.yaw, cam1.pitch),
        (cam0.yaw, cam0.pitch),
        "grabbing the box does not orbit"
    );
    // the +x face handle: the box grows along x, its hinge stays.
    let from = at(app, &|_, a| {
        matches!(a, HandleAction::Resize { feature: 2, .. })
    });
    drag(&mut h, from, from + egui::vec2(30.0 * x[0], 30.0 * x[1]));
    let f2 = h.state().features().to_vec();
    assert!(f2[2] > f1[2] + 0.5, "size along x {} -> {}", f1[2], f2[2]);
    assert_eq!(&f2[..2], &f1[..2]);
    let _ = h.get_by_role_and_label(Role::Slider, "box size along x");
    // the slider moves the box back: the handles follow the task.
    h.get_by_role_and_label(Role::Slider, "box hinge x")
        .set_value_accesskit(f0[0]);
    h.run();
    let back = at(h.state(), &|s, _| matches!(s, HandleShape::Box(_)));
    assert!((back - from).length() > 10.0);
}

#[test]
fn the_mapping_view_shows_each_predicted_p_along_the_chosen_feature() {
    let mut h = harness();
    h.get_by_label("Mapping").click();
    h.run();
    let _ = h.get_by_label("Predicted P along box hinge x");
    // pick "box height" in the feature picker (the option, not the task slider).
    let before: Vec<_> = h.get_all_by_label("box height").map(|n| n.rect()).collect();
    h.get_by_role_and_label(Role::ComboBox, "mapping feature")
        .click();
    h.run();
    let option = h
        .get_all_by_label("box height")
        .find(|n| !before.contains(&n.rect()))
        .expect("the picker's option");
    option.click();
    h.run();
    assert_eq!(h.state().mapping_feature(), 4);
    let _ = h.get_by_label("Predicted P along box height");
    let _ = h.get_by_label_contains("c = 5.0 cm (marked)");
    let task = h.state().features().to_vec();
    let sweep = h
        .state_mut()
        .mapping_sweep()
        .expect("a bundled Flip Box model");
    assert_eq!(sweep.feature, 4);
    assert_eq!(sweep.values.len(), task2morph::studio::app::MAPPING_POINTS);
    let (lo, hi) = Scenario::FlipBox.features()[4].range;
    assert_eq!((sweep.values[0], *sweep.values.last().unwrap()), (lo, hi));
    // each point is the network's prediction with only the swept feature changed.
    let net = task2morph::net::bundled_model(Scenario::FlipBox)
        .unwrap()
        .unwrap();
    for (v, m) in sweep.values.iter().zip(&sweep.morphs).step_by(10) {
        let mut f = task.clone();
        f[4] = *v;
        assert_eq!(&net.predict(&f).unwrap(), m);
    }
    // the nine components do not all stay flat along the box height.
    let spread = (0..9)
        .map(|k| {
            let col = sweep.morphs.iter().map(|m| m[k]);
            col.clone().fold(f64::MIN, f64::max) - col.fold(f64::MAX, f64::min)
        })
        .fold(0.0, f64::max);
    assert!(spread > 1e-3, "spread {spread}");
}

#[test]
fn compare_runs_task2morph_and_diffhand_side_by_side_and_cancel_stops_both() {
    let mut h = harness();
    h.get_by_label("Finger Reach").click();
    h.run();
    h.get_by_label("Compare").click();
    h.run();
    h.state_mut().settings_mut().max_iter = 2;
    h.get_by_role_and_label(Role::Button, "Start compare")
        .click();
    h.step();
    assert!(h.state().compare().unwrap().is_running());
    step_until(&mut h, "the comparison", |a| {
        !a.compare().unwrap().is_running()
    });
    h.run_steps(3);
    let c = h.state().compare().unwrap();
    for p in c.runs.iter().map(|slot| &slot.progress) {
        assert!(matches!(p.status, RunStatus::Finished(_)), "{:?}", p.status);
        assert!(p.points.len() >= 2, "{} points", p.points.len());
    }
    // the two arms start from different designs: the prediction and P = 1.
    let [t2m, dh] = c.runs.each_ref().map(|slot| &slot.progress.points);
    assert_ne!(t2m[0].morph, dh[0].morph);
    assert_eq!(dh[0].morph, [1.0; 9]);
    let [a, b] = c.best_losses().map(Option::unwrap);
    let verdict = if a < b {
        "task2morph ends lower"
    } else if b < a {
        "diffhand ends lower"
    } else {
        "both end at"
    };
    let _ = h.get_by_label_contains(verdict);
    let _ = h.get_by_label("Best loss per episode: task2morph vs diffhand");
    // Cancel stops both arms of a long comparison.
    h.state_mut().settings_mut().max_iter = 1000;
    h.get_by_role_and_label(Role::Button, "Start compare")
        .click();
    h.step();
    assert!(h.state().compare().unwrap().is_running());
    step_until(&mut h, "episodes of both arms", |a| {
        a.compare()
            .unwrap()
            .runs
            .iter()
            .all(|slot| !slot.progress.points.is_empty())
    });
    h.get_by_role_and_label(Role::Button, "Cancel compare")
        .click();
    step_until(&mut h, "the cancel", |a| !a.compare().unwrap().is_running());
    for slot in &h.state().compare().unwrap().runs {
        match &slot.progress.status {
            RunStatus::Finished(m) => assert!(m.contains("cancelled"), "{m}"),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn the_stake_and_a_reach_target_can_be_dragged_too() {
    let mut h = harness();
    h.get_by_label("Rotate Plank").click();
    h.run();
    let f0 = h.state().features().to_vec();
    let p = h.state().last_frame_stats().task_handles[0];
    let x = screen_x_axis(h.state());
    let from = egui::pos2(p[0], p[1]);
    drag(&mut h, from, from + egui::vec2(50.0 * x[0], 50.0 * x[1]));
    let f1 = h.state().features().to_vec();
    assert!(f1[0] > f0[0] + 1.0, "stake x {} -> {}", f0[0], f1[0]);
    h.get_by_label("Finger Reach").click();
    h.run();
    let f0 = h.state().features().to_vec();
    assert_eq!(h.state().task_handles().len(), 4, "one ring per target");
    let p = h.state().last_frame_stats().task_handles[0];
    let from = egui::pos2(p[0], p[1]);
    drag(&mut h, from, from + egui::vec2(40.0 * x[0], 40.0 * x[1]));
    let f1 = h.state().features().to_vec();
    assert!(f1[0] > f0[0] + 1.0, "target 0 x {} -> {}", f0[0], f1[0]);
    assert_eq!(f1[2], f0[2], "the target's height is held");
    assert_eq!(&f1[3..], &f0[3..], "the other targets stay");
    let (expected, _) = Predictor::new().predict(Scenario::FingerReach, &f1, h.state().bounds());
    assert_eq!(h.state().design(), &expected);
}

#[test]
fn an_ensemble_model_shows_its_spread_beside_each_design_slider() {
    use task2morph::net::MorphNet;
    use task2morph::studio::panels::design_panel::spread_text;
    let mut h = harness();
    let single = h.state().prediction_spread().is_none();
    let s = Scenario::FlipBox;
    let b = *h.state().bounds();
    let mut net = MorphNet::new(s, b, &[8], 7).unwrap();
    for seed in 8..12 {
        net.others
            .push(MorphNet::new(s, b, &[8], seed).unwrap().mlp);
    }
    // a single network shows no spread.
    if single {
        assert_eq!(h.get_all_by_label_contains("± ").count(), 0);
    }
    let (mean, spread) = net.predict_spread(h.state().features()).unwrap();
    assert!(spread.iter().any(|v| *v > 0.0), "{spread:?}");
    h.state_mut()
        .set_predictor(Predictor::new().with_model(net.clone()))
        .unwrap();
    h.run();
    assert_eq!(h.state().prediction_spread(), Some(&spread));
    assert_eq!(h.state().design(), &mean);
    for v in spread {
        assert!(h.get_all_by_label(&spread_text(v)).count() >= 1, "{v}");
    }
    assert_eq!(h.get_all_by_label_contains("± ").count(), 9);
    // beside each slider, with a changed parameter's delta, inside the left panel.
    h.get_by_role_and_label(Role::Slider, &param_label(6))
        .set_value_accesskit(2.5);
    h.run();
    let delta = format!("{:+.2}", 2.5 - mean[6]);
    let right = h.get_by_label(&delta).rect().max.x;
    assert!(right <= 316.0, "the delta ends at {right}");
    for n in h.get_all_by_label_contains("± ") {
        assert!(n.rect().max.x < right, "{:?}", n.rect());
    }
    h.get_by_label("Reset design").click();
    h.run();
    // a task change computes the spread of the new task.
    h.get_by_role_and_label(Role::Slider, "box hinge x")
        .set_value_accesskit(20.0);
    h.run();
    let (_, spread2) = net.predict_spread(h.state().features()).unwrap();
    assert_eq!(h.state().prediction_spread(), Some(&spread2));
    assert_ne!(spread2, spread);
    assert!(
        h.state().timing().predict_ms < 5.0,
        "{} ms",
        h.state().timing().predict_ms
    );
}

#[test]
fn the_mapping_ground_truth_arrives_point_by_point_and_a_task_change_cancels_it() {
    use task2morph::studio::truth::TRUTH_POINTS;
    let t0 = std::time::Instant::now();
    let mut h = harness();
    {
        // one L-BFGS-B iteration per controls-only run: the real search, fast.
        let t = h.state_mut().mapping_truth_mut();
        t.max_iter = Some(1);
        t.delay = 0.0;
    }
    h.get_by_label("Mapping").click();
    h.step();
    let key = h.state().mapping_key();
    let count = |a: &StudioApp| a.mapping_truth_entry().map_or(0, |e| e.count());
    // the points arrive one by one while the view keeps drawing: every count on the way.
    let mut seen = vec![count(h.state())];
    while count(h.state()) < 3 {
        assert!(t0.elapsed().as_secs() < 60, "truth points: {seen:?}");
        std::thread::sleep(std::time::Duration::from_millis(5));
        h.step();
        let c = count(h.state());
        if seen.last() != Some(&c) {
            seen.push(c);
        }
    }
    assert!(seen.len() >= 3, "{seen:?}");
    assert_eq!(h.state().mapping_truth().running_key(), Some(&key));
    let _ = h.get_by_label_contains("ground truth: ");
    let entry = h.state().mapping_truth_entry().unwrap().clone();
    assert_eq!(entry.values.len(), TRUTH_POINTS);
    let (lo, hi) = Scenario::FlipBox.features()[0].range;
    assert_eq!((entry.values[0], entry.values[TRUTH_POINTS - 1]), (lo, hi));
    for p in entry.done() {
        assert!(p.loss.is_finite() && p.morph.iter().all(|v| (0.5..=3.0).contains(v)));
        // the search starts at the prediction and at P = 1 and keeps only improvements.
        assert!(p.loss <= p.loss_predicted && p.loss <= p.loss_p1, "{p:?}");
    }
    let _ = h.get_by_label_contains("best frozen P at ");
    let _ = h.get_by_label("controls-only loss per value");
    // another held task (the box height; the sweep is along the hinge x): cancelled.
    let before = count(h.state());
    assert!(before < TRUTH_POINTS, "{before} points already");
    let height = h.state().features()[4];
    h.get_by_role_and_label(Role::Slider, "box height")
        .set_value_accesskit(8.0);
    h.step();
    assert_ne!(h.state().mapping_key(), key);
    assert_ne!(h.state().mapping_truth().running_key(), Some(&key));
    step_until(&mut h, "a point of the new task", |a| count(a) >= 1);
    let frozen = h.state().mapping_truth().entry(&key).unwrap().count();
    assert!(frozen < TRUTH_POINTS && frozen >= before, "{frozen}");
    // back to the first task: its points show at once and only the missing ones run.
    h.get_by_role_and_label(Role::Slider, "box height")
        .set_value_accesskit(height);
    h.step();
    assert_eq!(h.state().mapping_key(), key);
    assert!(count(h.state()) >= frozen);
    assert_eq!(h.state().mapping_truth().running_key(), Some(&key));
    // leaving the view stops the worker.
    h.get_by_label("Plots").click();
    h.step();
    h.step();
    assert!(!h.state().mapping_truth().is_running());
    assert!(t0.elapsed().as_secs() < 60, "{:?}", t0.elapsed());
}

#[test]
fn closing_the_window_cancels_the_run_and_closes_its_recording() {
    use std::io::BufReader;
    let rrd = std::env::temp_dir().join(format!("t2m_studio_exit_{}.rrd", std::process::id()));
    let _ = std::fs::remove_file(&rrd);
    let mut h = harness();
    {
        let s = h.state_mut().settings_mut();
        s.stream = true;
        s.rrd_path = rrd.to_string_lossy().into_owned();
        s.max_iter = 1000;
    }
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    step_until(&mut h, "an episode", |a| !a.progress().points.is_empty());
    // what eframe calls when the window closes.
    let start = std::time::Instant::now();
    eframe::App::on_exit(h.state_mut(), None);
    eprintln!("closing waited {:?} for the worker", start.elapsed());
    // the worker has ended (a second shut-down finds nothing running).
    assert!(h.state_mut().shut_down(), "the fine-tune worker still runs");
    let mut messages = 0;
    for msg in
        re_log_encoding::DecoderApp::decode_lazy(BufReader::new(std::fs::File::open(&rrd).unwrap()))
    {
        let _msg = msg.expect("the recording decodes to its end");
        messages += 1;
    }
    assert!(messages > 0);
    let _ = std::fs::remove_file(&rrd);
}
