//! A co-design run survives failed episodes: with the Flip Box scene's Newton cap cut from 160 to
//! 9 iterations, some line-search trial points fail (Newton does not converge even after the
//! sub-step retries); the line search backs off from them and the run goes on, reporting how many
//! failed. Before the back-off the same run stopped at its first failure with 0 iterations.

use task2morph::task::{
    CodesignOptions, ControlInit, Method, NoObserver, Scenario, Scene, Task, TaskError, codesign,
};

// the Flip Box task on its embedded scene with the Newton cap set to `cap`.
fn flip_task_with_newton_cap(cap: usize) -> Task {
    let s = Scenario::FlipBox;
    let text = s.scene_text().replace(
        "newton_max_iter: Some(160)",
        &format!("newton_max_iter: Some({cap})"),
    );
    assert!(
        text.contains(&format!("Some({cap})")),
        "the scene's Newton cap moved"
    );
    let scene = Scene::parse(&text, "flip_box_tight_newton.ron", &s.feature_names()).unwrap();
    Task::with_scene(s, scene, &s.default_task()).unwrap()
}

#[test]
fn failed_episodes_are_backed_off_and_counted() {
    let task = flip_task_with_newton_cap(9);
    let mut options = CodesignOptions::new(Method::DiffHand);
    options.controls = ControlInit::Zeros;
    options.lbfgsb.max_iter = 30;
    let r = codesign(&task, &options, &mut NoObserver).expect("the run survives failures");
    eprintln!(
        "tight Newton: loss {} -> {} in {} iterations, {} episodes, {} failed, {}",
        r.initial_loss, r.loss, r.iterations, r.episodes, r.failed_episodes, r.stop_reason
    );
    assert!(
        r.failed_episodes >= 1,
        "no episode failed: the test provokes nothing"
    );
    assert!(
        r.iterations >= 10,
        "the run stopped after {} iterations",
        r.iterations
    );
    assert!(r.loss.is_finite() && r.loss <= 0.5 * r.initial_loss);
    // failed episodes are counted apart from the logged ones.
    assert_eq!(r.episodes, r.episode_losses.len());
    assert!(r.episode_losses.iter().all(|l| l.is_finite()));
}

#[test]
fn a_failing_first_episode_is_the_simulation_error() {
    // with 2 Newton iterations not even the start converges: nothing to back off to.
    let task = flip_task_with_newton_cap(2);
    let options = CodesignOptions::new(Method::DiffHand);
    let e = codesign(&task, &options, &mut NoObserver).unwrap_err();
    assert!(matches!(e, TaskError::Sim(_)), "{e}");
    assert!(e.to_string().contains("did not converge"), "{e}");
}
