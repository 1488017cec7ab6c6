//! Iteration and evaluation budgets, the per-iteration callback, and the projected start.

use std::cell::{Cell, RefCell};
use std::ops::ControlFlow;

use super::*;

#[test]
fn optim_max_iterations_reported() {
    let options = LbfgsbOptions {
        max_iter: 5,
        ..tight()
    };
    let r = minimize_bounded(
        rosenbrock,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &options,
        keep_going,
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::MaxIterations);
    assert_eq!(r.iterations, 5);
}

#[test]
fn optim_max_iterations_zero_evaluates_once() {
    let options = LbfgsbOptions {
        max_iter: 0,
        ..tight()
    };
    let r = minimize_bounded(
        rosenbrock,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &options,
        keep_going,
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::MaxIterations);
    assert_eq!((r.iterations, r.evaluations), (0, 1));
    assert_eq!(r.x, vec![-1.2, 1.0]);
}

#[test]
fn optim_max_evaluations_is_a_hard_cap() {
    for max_evals in [1, 2, 7, 20] {
        let calls = Cell::new(0);
        let objective = |x: &[f64]| {
            calls.set(calls.get() + 1);
            rosenbrock(x)
        };
        let options = LbfgsbOptions {
            max_evals,
            ..tight()
        };
        let r = minimize_bounded(
            objective,
            &[-1.2, 1.0],
            &[-INF; 2],
            &[INF; 2],
            &options,
            keep_going,
        )
        .unwrap();
        assert_eq!(r.stop, StopReason::MaxEvaluations, "max_evals {max_evals}");
        assert_eq!(r.evaluations, max_evals);
        assert_eq!(calls.get(), max_evals);
        assert_eq!(
            r.f,
            rosenbrock(&r.x).unwrap().0,
            "result is a consistent accepted point"
        );
    }
}

#[test]
fn optim_callback_called_once_per_iteration() {
    let seen = RefCell::new(Vec::new());
    let r = minimize_bounded(
        rosenbrock,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &tight(),
        |info| {
            seen.borrow_mut().push((
                info.iteration,
                info.evaluations,
                info.f,
                info.projected_gradient_norm,
            ));
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    let seen = seen.borrow();
    assert_eq!(seen.len(), r.iterations);
    assert!(seen.iter().enumerate().all(|(k, s)| s.0 == k + 1));
    assert!(seen.windows(2).all(|w| w[0].1 < w[1].1), "evaluations grow");
    assert!(
        seen.windows(2).all(|w| w[1].2 <= w[0].2),
        "f never increases"
    );
    assert_eq!(seen.last().unwrap().2, r.f);
    assert!(seen.last().unwrap().3 <= 1e-10);
}

#[test]
fn optim_callback_break_stops_run() {
    let r = minimize_bounded(
        rosenbrock,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &tight(),
        |info| {
            if info.iteration == 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::Callback);
    assert_eq!(r.iterations, 3);
}

#[test]
fn optim_x0_outside_bounds_is_projected() {
    let first = RefCell::new(None);
    let objective = |x: &[f64]| {
        first.borrow_mut().get_or_insert_with(|| x.to_vec());
        rosenbrock(x)
    };
    let lower = [-1.0, 0.0, -2.0];
    let upper = [0.5, 2.0, 2.0];
    let r = minimize_bounded(
        objective,
        &[-3.0, 5.0, 1.5],
        &lower,
        &upper,
        &tight(),
        keep_going,
    )
    .unwrap();
    assert_eq!(first.borrow().as_deref(), Some(&[-1.0, 2.0, 1.5][..]));
    assert!(
        r.x.iter()
            .zip(lower.iter().zip(&upper))
            .all(|(x, (l, u))| l <= x && x <= u)
    );
}
