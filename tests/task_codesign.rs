//! Co-design bars: on each scenario's fixed task, `diffhand` lowers the loss by at least 50% and
//! `diffhand-f` by at least 30% within 100 L-BFGS-B iterations. The runs stop as soon as the bar
//! is passed at an accepted iterate (to keep the test short); the full runs are in the report.

use task2morph::task::{CodesignOptions, Method, NoObserver, Scenario, Task, codesign};

fn run(scenario: Scenario, features: &[f64], method: Method, fraction: f64) {
    let task = Task::new(scenario, features).expect("task");
    let mut options = CodesignOptions::new(method);
    options.lbfgsb.max_iter = 100;
    options.stop_at_fraction = Some(fraction);
    let r = codesign(&task, &options, &mut NoObserver).expect("codesign");
    eprintln!(
        "{scenario} {}: {:.3} -> {:.3} ({:.1}% lower) in {} iterations, {} episodes, {} ({:.1} s)",
        method.name(),
        r.initial_loss,
        r.loss,
        100.0 * r.reduction(),
        r.iterations,
        r.episodes,
        r.stop_reason,
        r.wall_time_s
    );
    assert_eq!(r.episodes, r.episode_losses.len());
    assert!(r.iterations <= 100);
    assert!(
        r.loss <= fraction * r.initial_loss,
        "{scenario} {}: loss {} -> {} is not a {:.0}% reduction (stop: {})",
        method.name(),
        r.initial_loss,
        r.loss,
        100.0 * (1.0 - fraction),
        r.stop_message
    );
    if method == Method::DiffHandF {
        assert_eq!(r.morph, [1.0; 9]);
    } else {
        for (i, p) in r.morph.iter().enumerate() {
            assert!((task.bounds.lower[i]..=task.bounds.upper[i]).contains(p));
        }
    }
}

#[test]
fn reach_diffhand_halves_the_loss() {
    let s = Scenario::FingerReach;
    run(s, &s.default_task(), Method::DiffHand, 0.5);
}

#[test]
fn reach_diffhand_f_lowers_the_loss_by_30_percent() {
    let s = Scenario::FingerReach;
    run(s, &s.default_task(), Method::DiffHandF, 0.7);
}

#[test]
fn flip_diffhand_halves_the_loss() {
    let s = Scenario::FlipBox;
    run(s, &s.default_task(), Method::DiffHand, 0.5);
}

#[test]
fn flip_diffhand_f_lowers_the_loss_by_30_percent() {
    let s = Scenario::FlipBox;
    run(s, &s.default_task(), Method::DiffHandF, 0.7);
}

#[test]
fn rotate_diffhand_halves_the_loss() {
    let s = Scenario::RotatePlank;
    run(s, &ROTATE_TASK, Method::DiffHand, 0.5);
}

#[test]
fn rotate_diffhand_f_lowers_the_loss_by_30_percent() {
    let s = Scenario::RotatePlank;
    run(s, &ROTATE_TASK, Method::DiffHandF, 0.7);
}

// the stake straight ahead of the finger.
const ROTATE_TASK: [f64; 2] = [12.0, 0.0];
