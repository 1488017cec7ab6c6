//! The demo tour (`studio --demo`, "Demo tour"; egui_kittest, headless): the task walks its
//! range, a fine-tune from the prediction runs and its best rollout plays, a comparison runs,
//! the next scenario comes; the walk is one undo step at most and the designer's settings stay;
//! any input gives the presenter control and the walk stops.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use task2morph::studio::StudioQueries;
use task2morph::studio::demo::DemoPhase;
use task2morph::studio::{StudioApp, StudioMemory, StudioStart};
use task2morph::task::Scenario;

// step frames until `done`, at most three minutes of wall time (also the recording-size test's).
pub(crate) fn step_until(
    h: &mut Harness<'static, StudioApp>,
    what: &str,
    done: impl Fn(&StudioApp) -> bool,
) {
    let t0 = std::time::Instant::now();
    while !done(h.state()) {
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(180),
            "timed out waiting for {what}: {:?}",
            h.state().demo().map(|d| d.status())
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
        h.step();
    }
}

#[test]
fn the_tour_walks_tunes_plays_compares_moves_on_and_yields_to_input() {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(|_cc| {
            StudioStart {
                demo: true,
                ..StudioStart::default()
            }
            .open(StudioMemory::default())
            .expect("the studio opens")
        });
    h.run_steps(2);
    let first = Scenario::ALL[0];
    assert_eq!(h.state().scenario(), first);
    let _ = h.get_by_label_contains(&format!("demo tour: {}, ", first.title()));
    let a = h.state().features().to_vec();
    h.run_steps(6);
    let b = h.state().features().to_vec();
    assert_ne!(a, b, "the task walks");
    assert!(first.check_features(&b).is_ok());
    step_until(&mut h, "the fine-tune", |app| {
        app.demo().is_some_and(|d| d.phase() == DemoPhase::Play)
    });
    let app = h.state();
    let r = app.result().expect("the tour's fine-tune finished");
    assert_eq!(r.task, app.features(), "of the task shown");
    assert!(app.playback_step().is_some(), "its best rollout plays");
    step_until(&mut h, "the comparison and the next stop", |app| {
        app.demo().is_some_and(|d| d.stops() == 1)
    });
    h.run_steps(2);
    assert_eq!(h.state().scenario(), Scenario::ALL[1], "the next scenario");
    assert_eq!(
        h.state().settings().max_iter,
        100,
        "the designer's budget is kept"
    );
    // the presenter moves the mouse: the tour waits, the task stays.
    h.hover_at(egui::pos2(600.0, 400.0));
    h.run_steps(2);
    assert!(h.state().demo().unwrap().presenter_has_control());
    let held = h.state().features().to_vec();
    h.run_steps(20);
    assert_eq!(h.state().features(), &held[..]);
    let _ = h.get_by_label_contains("demo tour: paused");
    // the tour's walk is one undo step at most: back to where it started.
    h.get_by_label("Undo").click();
    h.run_steps(2);
    assert_eq!(h.state().scenario(), first);
    assert!(!h.state().can_undo(), "no step of the walk is left");
    // the toggle stops it.
    h.get_by_label("Demo tour").click();
    h.run_steps(2);
    assert!(h.state().demo().is_none());
}
