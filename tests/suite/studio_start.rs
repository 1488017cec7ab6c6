//! `task2morph studio --scenario --task --object`: bad start options are one line before any
//! window; good ones get as far as opening the window (here without a display, so that is where
//! they stop); the start lands in the studio's state.

use task2morph::studio::{StudioApp, StudioMemory, StudioStart};
use task2morph::task::Scenario;

// run `task2morph studio ARGS` without a display (in a scratch folder: `--record` files land
// there); its exit success and stderr.
fn studio(args: &[&str]) -> (bool, String) {
    let out = crate::common::bin()
        .current_dir(crate::common::scratch_file("studio_start", ""))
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
fn bad_start_options_are_refused_before_a_window() {
    let (ok, err) = studio(&["--scenario", "nope"]);
    assert!(
        !ok && err.contains("nope") && !err.contains(WINDOW),
        "{err}"
    );
    let missing = crate::common::scratch_file("studio_start", "missing.obj");
    let (ok, err) = studio(&["--object", missing.to_str().unwrap()]);
    assert!(
        !ok && err.contains("missing.obj") && !err.contains(WINDOW),
        "{err}"
    );
    // Flip Box's box height c is at most 9 (docs/scenarios.md).
    let (ok, err) = studio(&["--scenario", "flip-box", "--task", "15,0,5,5,99"]);
    assert!(!ok && !err.contains(WINDOW), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn an_existing_record_file_is_refused_before_a_window_unless_forced() {
    let kept = crate::common::scratch_file("studio_start", "kept.rrd");
    std::fs::write(&kept, b"a previous session").unwrap();
    let path = kept.to_str().unwrap();
    let (ok, err) = studio(&["--record", path]);
    assert!(!ok && !err.contains(WINDOW), "{err}");
    assert!(err.contains("kept.rrd") && err.contains("--force"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert_eq!(std::fs::read(&kept).unwrap(), b"a previous session");
    let (ok, err) = studio(&["--record", path, "--force"]);
    assert!(!ok && err.contains(WINDOW), "{err}");
}

#[test]
fn the_readme_studio_lines_get_to_the_window() {
    let obj = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/hex_prism.obj");
    // the README's lines, and a task vector that starts with a negative number.
    let readme = format!("--scenario flip-box --task 15,0,5,5,5 --object {obj}");
    for args in [
        "--scenario turn-wheel",
        "--demo",
        "--record session.rrd",
        &readme,
        "--scenario flip-box --task -15,0,5,5,5",
    ] {
        let argv: Vec<&str> = args.split(' ').collect();
        let (ok, err) = studio(&argv);
        assert!(!ok && err.contains(WINDOW), "{args}: {err}");
    }
}

#[test]
fn the_start_sets_the_scenario_and_its_task() {
    let task = vec![17.0, 1.0, 4.0, 6.0, 3.0];
    let start = StudioStart {
        scenario: Some(Scenario::FlipBox),
        features: Some(task.clone()),
        ..StudioStart::default()
    };
    let memory = start.applied_to(StudioMemory {
        scenario: Scenario::RotatePlank.name().to_string(),
        ..StudioMemory::default()
    });
    let app = StudioApp::with_memory(&memory).unwrap();
    let kept = app.memory();
    assert_eq!(kept.scenario, "flip-box");
    assert_eq!(kept.tasks["flip-box"], task);
}
