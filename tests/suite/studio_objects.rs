//! Headless UI tests of the studio's objects (egui_kittest): a convex object (Turn Wheel's wheel,
//! an OBJ hull) is drawn as its hull's triangles; a loaded object is remembered between launches.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use task2morph::studio::StudioApp;
use task2morph::studio::StudioQueries;
use task2morph::task::Scenario;

// a 1200 x 800 studio after its first frames.
fn harness() -> Harness<'static, StudioApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(|_cc| StudioApp::new().expect("the built-in finger library loads"));
    h.run();
    h
}

// the world position of body point `p` of link `link` at the rest pose of `app`'s model.
fn rest_point(app: &StudioApp, link: usize, p: [f64; 3]) -> [f32; 3] {
    let model = app.design_state().model();
    let q = vec![0.0; model.ndof];
    let poses = task2morph::sim::world_link_poses(model, [&q[..]]);
    let t = &poses[0][link];
    let w = t.rot * nalgebra::Vector3::from(p) + t.pos;
    [w.x as f32, w.y as f32, w.z as f32]
}

#[test]
fn turn_wheels_wheel_is_drawn_as_its_hulls_triangles() {
    let mut h = harness();
    h.state_mut().set_scenario(Scenario::TurnWheel).unwrap();
    h.run();
    let app = h.state();
    let model = app.design_state().model();
    let (link, hull) = model
        .links
        .iter()
        .enumerate()
        .find_map(|(i, l)| l.convex.clone().map(|c| (i, c)))
        .expect("the wheel is a convex hull");
    let view = app.scene_view();
    assert_eq!(view.boxes.len(), 1, "one object");
    assert!(view.boxes[0].hull);
    let range = view.object_triangles[0].clone();
    assert_eq!(range.len(), hull.triangles().len(), "the hull's triangles");
    assert!(
        hull.triangles().len() > 12,
        "a 12-sided prism is more than a box"
    );
    assert_eq!(range.start, view.finger_triangles);
    // every drawn corner is the hull's corner at the wheel's rest pose.
    let points = hull.triangle_points();
    for (drawn, tri) in view.triangles[range].iter().zip(hull.triangles()) {
        for (&v, &i) in drawn.iter().zip(tri) {
            let want = rest_point(app, link, points[i as usize]);
            let got = view.positions[v as usize];
            let d = (0..3).map(|k| (got[k] - want[k]).abs()).fold(0.0, f32::max);
            assert!(d < 1e-4, "{got:?} vs {want:?}");
        }
    }
    let st = app.last_frame_stats();
    assert_eq!(
        st.triangles_total,
        view.triangles.len(),
        "the viewport draws them"
    );
}

fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

// the drawn triangles of the first object.
fn object_triangles(app: &StudioApp) -> usize {
    app.scene_view().object_triangles[0].len()
}

#[test]
fn load_object_replaces_the_box_by_the_hull_and_a_bad_file_keeps_it() {
    use egui::accesskit::Role;
    use task2morph::studio::panels::object_panel::{LOAD_OBJECT, OBJECT_PATH};
    let mut h = harness();
    assert_eq!(h.state().scenario(), Scenario::FlipBox);
    assert_eq!(object_triangles(h.state()), 12, "the box");
    assert!(!h.state().scene_view().boxes[0].hull);
    let hex = repo("assets/objects/hex_prism.obj");
    h.get_by_role_and_label(Role::TextInput, OBJECT_PATH)
        .click();
    h.run();
    h.get_by_role_and_label(Role::TextInput, OBJECT_PATH)
        .type_text(hex.to_str().unwrap());
    h.run();
    h.get_by_role_and_label(Role::Button, LOAD_OBJECT).click();
    h.run();
    let app = h.state();
    assert_eq!(app.error(), None);
    assert_eq!(app.object_file(), Some(hex.as_path()));
    let view = app.scene_view();
    assert!(view.boxes[0].hull, "drawn as a hull");
    // the hull of a hexagonal prism fitted to the task's box, on the same hinge: as `design
    // --object` builds it.
    let s = Scenario::FlipBox;
    let scene = s.scene().unwrap().with_object_mesh(&hex).unwrap();
    let task = task2morph::task::Task::with_scene(s, scene, app.features()).unwrap();
    let hull = (task.model.links.iter())
        .find_map(|l| l.convex.clone())
        .expect("a hull");
    assert_eq!(object_triangles(app), hull.triangles().len());
    assert_eq!(app.task().model.links.len(), task.model.links.len());
    let _ = h.get_by_label_contains("object: convex hull of");
    // a missing file: one error line, the hull stays.
    let before = object_triangles(h.state());
    let missing = repo("assets/objects/no_such_object.obj");
    h.state_mut().set_object_path(missing.to_str().unwrap());
    h.run();
    h.get_by_role_and_label(Role::Button, LOAD_OBJECT).click();
    h.run();
    let app = h.state();
    let e = app.error().expect("an error line");
    assert!(e.contains("no_such_object.obj") && !e.contains('\n'), "{e}");
    let _ = h.get_by_label_contains("no_such_object.obj");
    assert_eq!(
        app.object_file(),
        Some(hex.as_path()),
        "the object is unchanged"
    );
    assert_eq!(object_triangles(app), before);
    // a flipped file (its faces inward): refused too, the hull stays.
    let flipped = crate::common::scratch_file("studio_objects", "flipped.obj");
    let text = std::fs::read_to_string(&hex).unwrap();
    let flipped_text: String = text
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(rest) => {
                let mut v: Vec<&str> = rest.split_whitespace().collect();
                v.reverse();
                format!("f {}\n", v.join(" "))
            }
            None => format!("{l}\n"),
        })
        .collect();
    std::fs::write(&flipped, flipped_text).unwrap();
    h.state_mut().set_object_path(flipped.to_str().unwrap());
    h.run();
    h.get_by_role_and_label(Role::Button, LOAD_OBJECT).click();
    h.run();
    let e = h.state().error().expect("an error line").to_string();
    assert!(e.contains("flipped"), "{e}");
    assert_eq!(h.state().object_file(), Some(hex.as_path()));
}

// the screen position of world point `p` under the app's camera.
fn screen(app: &StudioApp, p: [f32; 3]) -> egui::Pos2 {
    let r = app.last_frame_stats().rect;
    let rect = egui::Rect::from_min_max(egui::pos2(r[0], r[1]), egui::pos2(r[2], r[3]));
    app.viewport()
        .camera()
        .project(p, rect)
        .expect("in front of the eye")
        .pos
}

// press and release at `at` without moving: a click.
fn click(h: &mut Harness<'static, StudioApp>, at: egui::Pos2) {
    h.hover_at(at);
    h.run();
    h.drag_at(at);
    h.run();
    h.drop_at(at);
    h.run();
}

#[test]
fn clicking_a_finger_link_highlights_the_parameters_that_move_it() {
    use task2morph::morph::params_moving_body;
    let mut h = harness();
    assert!(h.state().highlighted_params().is_empty());
    // the tip (link 12) and phalanx 2 (link 11): click on their body-frame origins (inside them).
    let mut selected = Vec::new();
    for link in [12usize, 11] {
        let at = screen(h.state(), rest_point(h.state(), link, [0.0; 3]));
        click(&mut h, at);
        let app = h.state();
        let want = params_moving_body(link, app.design());
        assert!(!want.is_empty());
        assert_eq!(app.selected_link(), Some(link), "the click at {at:?}");
        assert_eq!(app.highlighted_params(), want);
        selected.push(want);
    }
    assert_ne!(selected[0], selected[1], "the tip and phalanx 2 differ");
    let app = h.state();
    let link = app.selected_link_name().expect("a selection");
    assert!(link.starts_with("link 11 ("), "{link}");
    let line = task2morph::studio::panels::design_panel::selection_text(&link, &selected[1]);
    assert!(line.contains(task2morph::morph::PARAM_NAMES[8]), "{line}");
    let _ = h.get_by_label(&line);
    // a click on empty space clears the selection.
    let r = app.last_frame_stats().rect;
    click(&mut h, egui::pos2(r[2] - 5.0, r[3] - 5.0));
    assert_eq!(h.state().selected_link(), None);
    assert!(h.state().highlighted_params().is_empty());
}

#[test]
fn the_studio_shows_the_design_checks_warning() {
    let mut h = harness();
    assert!(h.state().design_warnings().is_empty(), "the default task");
    // the tallest box (9 cm: its top 1 cm under the finger's axis) under the palm.
    h.state_mut()
        .set_features(&[-2.0, 0.0, 6.0, 5.0, 9.0])
        .unwrap();
    h.run();
    let warnings = h.state().design_warnings().to_vec();
    assert!(!warnings.is_empty());
    assert!(
        warnings[0].to_string().contains("\"box\""),
        "{}",
        warnings[0]
    );
    let _ = h.get_by_label(&format!("warning: {}", warnings[0]));
    // the default task again: the line goes.
    h.state_mut()
        .set_features(&Scenario::FlipBox.default_task())
        .unwrap();
    h.run();
    assert!(h.state().design_warnings().is_empty());
    assert!(h.query_by_label_contains("warning: finger link").is_none());
}

#[test]
fn a_loaded_object_is_remembered_between_launches_and_the_scenes_object_comes_back() {
    use egui::accesskit::Role;
    use task2morph::studio::StudioMemory;
    use task2morph::studio::panels::object_panel::SCENE_OBJECT;
    let hex = repo("assets/objects/hex_prism.obj");
    let mut h = harness();
    h.state_mut().load_object(&hex);
    h.run();
    let memory = h.state().memory();
    assert_eq!(memory.objects.get("flip-box"), Some(&hex));
    // the next launch, through the stored text: the hull is back on Flip Box.
    let memory = StudioMemory::from_ron(&memory.to_ron());
    let mut h2 = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(move |_cc| StudioApp::with_memory(&memory).unwrap());
    h2.run();
    let app = h2.state();
    assert_eq!(app.error(), None);
    assert_eq!(app.object_file(), Some(hex.as_path()));
    assert!(app.scene_view().boxes[0].hull);
    assert_eq!(
        object_triangles(app),
        object_triangles(h.state()),
        "the same hull"
    );
    // "Scene's object": the box again, and nothing to remember.
    h2.get_by_role_and_label(Role::Button, SCENE_OBJECT).click();
    h2.run();
    let app = h2.state();
    assert_eq!(app.object_file(), None);
    assert_eq!(object_triangles(app), 12, "the box");
    assert!(app.memory().objects.is_empty());
    let _ = h2.get_by_label("object: the scene's own");
    // a remembered file that is gone: the scene's own box and one line naming the file.
    let mut memory = StudioMemory::default();
    let gone = repo("assets/objects/no_longer_here.obj");
    memory.objects.insert("flip-box".into(), gone);
    let app = StudioApp::with_memory(&memory).unwrap();
    let e = app.error().expect("an error line");
    assert!(
        e.contains("flip-box") && e.contains("no_longer_here.obj") && !e.contains('\n'),
        "{e}"
    );
    assert_eq!(app.object_file(), None);
    assert_eq!(object_triangles(&app), 12);
}
