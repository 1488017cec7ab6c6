//! A designer's habits in the studio (egui_kittest, headless, by accessibility label): Undo and
//! Redo (buttons, Ctrl+Z, Ctrl+Shift+Z) over task and design edits, object loads and scenario
//! switches, a slider drag being one step; "Save result JSON" asking before it replaces a file;
//! "Reopen result" and `studio --from` restoring a result (scenario, task, object, best design,
//! loss curve, best rollout), a missing, bad or other-version file being one status line;
//! "Export video (GIF)" writing the last result's best rollout and never replacing a file.

use std::path::{Path, PathBuf};

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use task2morph::studio::StudioQueries;
use task2morph::studio::{RightView, StudioApp, StudioMemory, StudioStart};
use task2morph::task::Scenario;

// a 1200 x 800 studio (Flip Box, its default task, the predicted design) after its first frames.
fn harness() -> Harness<'static, StudioApp> {
    opened(StudioStart::default())
}

// the studio opened on `start`, after its first frames.
fn opened(start: StudioStart) -> Harness<'static, StudioApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(move |_cc| {
            start
                .open(StudioMemory::default())
                .expect("the studio opens")
        });
    h.run_steps(4);
    h
}

// step frames (a worker keeps requesting repaints) until `done`.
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

// click the button `label` (through AccessKit: it may be scrolled out of the side panel's
// view) and let a few frames pass (a playing rollout never lets the UI settle).
fn click(h: &mut Harness<'static, StudioApp>, label: &str) {
    h.get_by_role_and_label(Role::Button, label)
        .click_accesskit();
    h.run_steps(4);
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

#[test]
fn undo_and_redo_walk_back_and_forth_over_task_and_design_edits() {
    let mut h = harness();
    let (f0, p0) = (h.state().features().to_vec(), *h.state().design());
    assert!(!h.state().can_undo());
    h.get_by_role_and_label(Role::Slider, "box hinge x")
        .set_value_accesskit(20.0);
    h.run();
    let (f1, p1) = (h.state().features().to_vec(), *h.state().design());
    assert_eq!(f1[0], 20.0);
    assert_ne!(p1, p0, "the prediction follows the task");
    h.get_by_role_and_label(Role::Slider, "P8 phalanx 2 length")
        .set_value_accesskit(2.0);
    h.run();
    let p2 = *h.state().design();
    assert_eq!(p2[8], 2.0);
    click(&mut h, "Undo");
    assert_eq!(h.state().design(), &p1, "the design edit is undone");
    assert_eq!(h.state().features(), &f1[..]);
    click(&mut h, "Undo");
    assert_eq!(h.state().features(), &f0[..], "the task edit is undone");
    assert_eq!(h.state().design(), &p0);
    assert!(!h.state().can_undo());
    // the keyboard: Ctrl+Shift+Z redoes, Ctrl+Z undoes.
    let (cmd, shift) = (egui::Modifiers::COMMAND, egui::Modifiers::SHIFT);
    h.key_combination_modifiers(cmd | shift, &[egui::Key::Z]);
    h.run();
    assert_eq!(h.state().features(), &f1[..], "redone");
    h.key_combination_modifiers(cmd | shift, &[egui::Key::Z]);
    h.run();
    assert_eq!(h.state().design(), &p2, "redone");
    assert!(!h.state().can_redo());
    h.key_combination_modifiers(cmd, &[egui::Key::Z]);
    h.run();
    assert_eq!(h.state().design(), &p1, "undone");
    // a new edit forgets what could be redone.
    h.get_by_role_and_label(Role::Slider, "box height")
        .set_value_accesskit(8.0);
    h.run();
    assert!(!h.state().can_redo());
}

#[test]
fn a_slider_drag_is_one_undo_step() {
    let mut h = harness();
    let p0 = *h.state().design();
    let rect = h
        .get_by_role_and_label(Role::Slider, "P8 phalanx 2 length")
        .rect();
    let (from, to) = (rect.left_center(), rect.right_center());
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    let mut seen = vec![h.state().design()[8]];
    for k in 1..=6 {
        h.hover_at(from + (to - from) * (k as f32 / 6.0));
        h.run();
        seen.push(h.state().design()[8]);
    }
    h.drop_at(to);
    h.run();
    seen.dedup();
    assert!(
        seen.len() >= 3,
        "the drag moved the slider in steps: {seen:?}"
    );
    click(&mut h, "Undo");
    assert_eq!(
        h.state().design(),
        &p0,
        "one Undo takes back the whole drag"
    );
    assert!(!h.state().can_undo());
}

#[test]
fn undo_goes_back_over_a_scenario_switch_and_an_object_load() {
    let mut h = harness();
    let obj = repo("assets/objects/hex_prism.obj");
    h.state_mut().set_object_path(obj.to_str().unwrap());
    click(&mut h, "Load object...");
    assert_eq!(h.state().object_file(), Some(obj.as_path()));
    h.get_by_label("Turn Wheel").click();
    h.run();
    assert_eq!(h.state().scenario(), Scenario::TurnWheel);
    click(&mut h, "Undo");
    assert_eq!(
        h.state().scenario(),
        Scenario::FlipBox,
        "the switch is undone"
    );
    assert_eq!(h.state().object_file(), Some(obj.as_path()));
    click(&mut h, "Undo");
    assert_eq!(h.state().object_file(), None, "the load is undone");
    click(&mut h, "Redo");
    assert_eq!(
        h.state().object_file(),
        Some(obj.as_path()),
        "the load is redone"
    );
}

// a short Finger Reach fine-tune, finished.
fn fine_tuned() -> Harness<'static, StudioApp> {
    let mut h = harness();
    h.get_by_label("Finger Reach").click();
    h.run();
    h.state_mut().settings_mut().max_iter = 2;
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    h.step();
    step_until(&mut h, "the run to finish", |a| a.result().is_some());
    h
}

#[test]
fn save_asks_before_replacing_a_file_and_reopen_restores_the_result() {
    let file = crate::common::scratch_file("studio_habits", "saved.json");
    let _ = std::fs::remove_file(&file);
    let mut h = fine_tuned();
    h.state_mut().settings_mut().result_path = file.display().to_string();
    click(&mut h, "Save result JSON");
    let saved = std::fs::read_to_string(&file).expect("a new file is written at once");
    assert!(h.state().pending_replace().is_none());
    // an existing file: the studio asks; "Keep the file" writes nothing.
    std::fs::write(&file, "older work").unwrap();
    click(&mut h, "Save result JSON");
    assert_eq!(h.state().pending_replace(), Some(file.as_path()));
    let _ = h.get_by_label_contains("exists. Replace it");
    click(&mut h, "Keep the file");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "older work");
    assert!(h.state().notice().unwrap().starts_with("kept "));
    click(&mut h, "Save result JSON");
    click(&mut h, "Replace");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), saved);
    let json: serde_json::Value = serde_json::from_str(&saved).unwrap();
    assert_eq!(json["studio"]["version"], env!("CARGO_PKG_VERSION"));

    // a fresh studio on Flip Box reopens it.
    let r = h.state().result().unwrap().clone();
    let mut h = harness();
    h.state_mut().set_right_view(RightView::Mapping);
    h.state_mut().settings_mut().result_path = file.display().to_string();
    click(&mut h, "Reopen result");
    let app = h.state();
    assert_eq!(app.scenario(), Scenario::FingerReach, "{:?}", app.notice());
    assert_eq!(app.features(), &r.task[..]);
    assert_eq!(app.design(), &r.best_morph);
    let losses: Vec<f64> = app.progress().points.iter().map(|p| p.loss).collect();
    assert_eq!(losses, r.episode_losses, "the loss curve");
    assert_eq!(app.right_view(), RightView::Plots);
    let pb = app.playback().expect("the best rollout");
    assert_eq!((pb.episode, pb.morph), (r.best_episode, r.best_morph));
    assert!(app.playback_step().is_some(), "it is shown");
    let notice = h.state().notice().unwrap().to_string();
    assert!(notice.starts_with("reopened "), "{notice}");
    let _ = h.get_by_label(&notice);
    let _ = h.get_by_label_contains("· reopened ");
    // reopening is one step back.
    click(&mut h, "Undo");
    assert_eq!(h.state().scenario(), Scenario::FlipBox);
}

#[test]
fn export_video_writes_the_best_rollout_and_never_replaces_a_file() {
    let file = crate::common::scratch_file("studio_habits", "rollout.gif");
    let _ = std::fs::remove_file(&file);
    let mut h = fine_tuned();
    h.state_mut().settings_mut().video_path = file.display().to_string();
    h.state_mut().settings_mut().video_size = "200x120".into();
    click(&mut h, "Export video (GIF)");
    step_until(&mut h, "the video", |a| !a.video_export_running());
    let notice = h.state().notice().unwrap().to_string();
    assert!(notice.starts_with("wrote the video "), "{notice}");
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut d = options
        .read_info(std::fs::File::open(&file).unwrap())
        .unwrap();
    assert_eq!((d.width(), d.height()), (200, 120));
    let mut frames = 0;
    while d.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert!(
        frames > 2 && notice.contains(&format!("{frames} frames")),
        "{notice}"
    );
    // an existing file is kept, and a bad size is one line.
    std::fs::write(&file, "older work").unwrap();
    click(&mut h, "Export video (GIF)");
    assert!(!h.state().video_export_running());
    assert!(h.state().notice().unwrap().contains("exists and was kept"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "older work");
    h.state_mut().settings_mut().video_size = "wide".into();
    click(&mut h, "Export video (GIF)");
    assert!(h.state().notice().unwrap().contains("WIDTHxHEIGHT"));
}

// a `design --out` result of Flip Box with the hex prism, 2 iterations.
fn design_result(name: &str) -> PathBuf {
    let out = crate::common::scratch_file("studio_habits", name);
    let obj = repo("assets/objects/hex_prism.obj");
    crate::common::ok(
        crate::common::bin()
            .args(crate::common::words(
                "design --scenario flip-box --max-iter 2 --quiet --no-report --force --out",
            ))
            .arg(&out)
            .arg("--object")
            .arg(&obj),
    );
    out
}

// run `task2morph studio ARGS` without a display; its exit success and stderr.
fn studio(args: &[&str]) -> (bool, String) {
    let out = crate::common::bin()
        .arg("studio")
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const WINDOW: &str = "cannot open the studio window";

#[test]
fn studio_from_restores_a_design_result_and_a_bad_file_is_one_line() {
    let file = design_result("result.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let h = opened(StudioStart {
        from: Some(file.clone()),
        ..StudioStart::default()
    });
    let app = h.state();
    assert_eq!(app.scenario(), Scenario::FlipBox, "{:?}", app.notice());
    let task: Vec<f64> = serde_json::from_value(json["task"].clone()).unwrap();
    let best: [f64; 9] = serde_json::from_value(json["best_morph"].clone()).unwrap();
    assert_eq!(app.features(), &task[..]);
    assert_eq!(app.design(), &best);
    assert_eq!(
        app.object_file(),
        Some(repo("assets/objects/hex_prism.obj").as_path())
    );
    assert_eq!(
        app.progress().points.len(),
        json["episode_losses"].as_array().unwrap().len()
    );
    assert!(app.playback().is_some());
    assert!(
        !app.notice().unwrap().contains("written by"),
        "same version"
    );

    // the command line: offered by --help, the README's `studio --from result.json` gets to the
    // window, bad files do not.
    let help = crate::common::ok(crate::common::bin().args(["studio", "--help"]));
    assert!(String::from_utf8_lossy(&help.stdout).contains("--from"));
    let (ok, err) = studio(&["--from", file.to_str().unwrap()]);
    assert!(!ok && err.contains(WINDOW), "{err}");
    let missing = crate::common::scratch_file("studio_habits", "missing.json");
    let bad = crate::common::scratch_file("studio_habits", "bad.json");
    std::fs::write(&bad, "{\"scenario\": \"flip-box\", \"task\": [").unwrap();
    let mut short = json.clone();
    short["best_controls"] = serde_json::json!([0.0, 1.0]);
    let unfitting = crate::common::scratch_file("studio_habits", "unfitting.json");
    std::fs::write(&unfitting, short.to_string()).unwrap();
    for (path, what) in [
        (&missing, "missing.json"),
        (&bad, "line 1"),
        (&unfitting, "2 best controls"),
    ] {
        let (ok, err) = studio(&["--from", path.to_str().unwrap()]);
        assert!(!ok && err.contains(what) && !err.contains(WINDOW), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        // in the studio: one status line, nothing changed.
        let mut h = harness();
        h.state_mut().settings_mut().result_path = path.display().to_string();
        click(&mut h, "Reopen result");
        let notice = h.state().notice().unwrap().to_string();
        assert!(
            notice.starts_with("could not reopen") && notice.contains(what),
            "{notice}"
        );
        assert_eq!(notice.lines().count(), 1);
        assert_eq!(h.state().scenario(), Scenario::FlipBox);
        assert_eq!(h.state().features(), &Scenario::FlipBox.default_task()[..]);
        assert!(h.state().playback().is_none());
    }
    // another version's file is reopened with a note.
    let mut old = json;
    old["run"]["version"] = "0.0.1".into();
    let other = crate::common::scratch_file("studio_habits", "other_version.json");
    std::fs::write(&other, old.to_string()).unwrap();
    let mut h = harness();
    h.state_mut().settings_mut().result_path = other.display().to_string();
    click(&mut h, "Reopen result");
    let notice = h.state().notice().unwrap();
    assert!(notice.contains("written by task2morph 0.0.1"), "{notice}");
    assert_eq!(h.state().design(), &best);
}
