//! Co-design bars: on each scenario's fixed task, `diffhand` lowers the loss by at least 50% and
//! `diffhand-f` by at least 30% within 100 L-BFGS-B iterations. The runs stop as soon as the bar
//! is passed at an accepted iterate (to keep the test short); the full runs are in the report.

use task2morph::task::{
    CodesignOptions, ControlInit, Method, NoObserver, Scenario, Task, codesign,
};

fn run(scenario: Scenario, features: &[f64], method: Method, fraction: f64) {
    run_from(scenario, features, method, fraction, ControlInit::Zeros);
}

fn run_from(
    scenario: Scenario,
    features: &[f64],
    method: Method,
    fraction: f64,
    controls: ControlInit,
) {
    let task = Task::new(scenario, features).expect("task");
    let mut options = CodesignOptions::new(method);
    options.controls = controls;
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

// From zero controls the finger starts on a plateau (the flip term has no gradient until the
// finger touches the box) and whether co-design leaves it within 100 iterations hangs on round-off;
// from the seeded U(-0.5, 0.5) starts of the reference's loss-comparison runs it does, by 80-90%.
#[test]
fn flip_diffhand_halves_the_loss() {
    let s = Scenario::FlipBox;
    for seed in [1, 2] {
        run_from(
            s,
            &s.default_task(),
            Method::DiffHand,
            0.5,
            ControlInit::Uniform(seed),
        );
    }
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
