//! Objective errors, non-finite points the line search backs off from, and bad input.

use std::cell::Cell;
use std::convert::Infallible;

use super::*;

#[test]
fn optim_objective_error_aborts_with_that_error() {
    let calls = Cell::new(0);
    let objective = |x: &[f64]| {
        calls.set(calls.get() + 1);
        if calls.get() == 4 {
            return Err(Exploded);
        }
        Ok(rosenbrock(x).unwrap())
    };
    let err = minimize_bounded(
        objective,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &tight(),
        keep_going,
    )
    .unwrap_err();
    match err {
        OptimError::Objective { evaluation, source } => {
            assert_eq!(evaluation, 4);
            assert_eq!(source, Exploded);
        }
        other => panic!("unexpected error {other}"),
    }
    assert_eq!(calls.get(), 4, "no evaluation after the error");
}

#[test]
fn optim_objective_error_on_first_evaluation() {
    let objective = |_: &[f64]| -> Result<(f64, Vec<f64>), Exploded> { Err(Exploded) };
    let err =
        minimize_bounded(objective, &[1.0], &[0.0], &[2.0], &tight(), keep_going).unwrap_err();
    assert!(matches!(
        err,
        OptimError::Objective {
            evaluation: 1,
            source: Exploded
        }
    ));
    assert_eq!(err.to_string(), "the objective failed at evaluation 1");
    let source = std::error::Error::source(&err).unwrap();
    assert_eq!(source.to_string(), "simulation exploded");
}

#[test]
fn optim_non_finite_trial_point_is_backed_off() {
    // The sixth evaluation (a line-search trial) fails; the run goes on to the minimum.
    let calls = Cell::new(0);
    let objective = |x: &[f64]| {
        calls.set(calls.get() + 1);
        if calls.get() == 6 {
            return Ok((f64::NAN, vec![0.0; 2]));
        }
        rosenbrock(x)
    };
    let r = minimize_bounded(
        objective,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &tight(),
        keep_going,
    )
    .unwrap();
    assert!(r.stop.is_converged(), "{:?}", r.stop);
    assert_eq!(r.failed_evaluations, 1);
    assert_eq!(r.evaluations, calls.get());
    assert!(max_diff(&r.x, &[1.0, 1.0]) < 1e-6, "{:?}", r.x);
}

#[test]
fn optim_backs_off_from_a_failing_region() {
    // f = |x - 1|^2 on [-5, 5]^2, failing (NaN value, or an infinite gradient) where x0 > 1.5:
    // the first trial step (to the bound at 5) lands in the failing region.
    let failures = Cell::new(0);
    let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), Infallible> {
        if x[0] > 1.5 {
            failures.set(failures.get() + 1);
            return Ok(if failures.get() % 2 == 1 {
                (f64::NAN, vec![0.0; 2])
            } else {
                (1.0, vec![INF, 0.0])
            });
        }
        let f = (x[0] - 1.0).powi(2) + (x[1] - 1.0).powi(2);
        Ok((f, vec![2.0 * (x[0] - 1.0), 2.0 * (x[1] - 1.0)]))
    };
    let r = minimize_bounded(
        objective,
        &[-3.0, -3.0],
        &[-5.0; 2],
        &[5.0; 2],
        &tight(),
        keep_going,
    )
    .unwrap();
    assert!(r.stop.is_converged(), "{:?}", r.stop);
    assert!(failures.get() >= 1);
    assert_eq!(r.failed_evaluations, failures.get());
    assert!(max_diff(&r.x, &[1.0, 1.0]) < 1e-8, "{:?}", r.x);
}

#[test]
fn optim_objective_failing_everywhere_but_the_start_is_a_line_search_failure() {
    // Every point but the start fails: the searches back off, the model reset does not help,
    // and the run stops at the start with a line-search failure (not a non-finite stop).
    let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), Infallible> {
        if x == [0.0, 0.0] {
            Ok((2.0, vec![-2.0, -2.0]))
        } else {
            Ok((INF, vec![0.0; 2]))
        }
    };
    let options = tight();
    let r = minimize_bounded(
        objective,
        &[0.0, 0.0],
        &[-5.0; 2],
        &[5.0; 2],
        &options,
        keep_going,
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::LineSearchFailure);
    assert_eq!(r.x, vec![0.0, 0.0]);
    assert_eq!(r.iterations, 0);
    assert_eq!(r.failed_evaluations, r.evaluations - 1);
    assert!(r.evaluations <= 1 + 2 * (options.max_line_search + 1) * options.max_line_search);
}

#[test]
fn optim_input_errors_name_the_index() {
    let run = |x0: &[f64], lower: &[f64], upper: &[f64]| {
        minimize_bounded(rosenbrock, x0, lower, upper, &tight(), keep_going)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        run(&[0.0, 0.0], &[0.0], &[1.0, 1.0]),
        "lower bounds have 1 entries but x0 has 2"
    );
    assert_eq!(
        run(&[0.0, 0.0], &[0.0, 0.0], &[1.0; 3]),
        "upper bounds have 3 entries but x0 has 2"
    );
    assert_eq!(
        run(&[0.0, 0.0], &[0.0, 2.0], &[1.0, 1.0]),
        "lower bound 2 exceeds upper bound 1 at index 1"
    );
    assert_eq!(
        run(&[0.0, f64::NAN], &[0.0; 2], &[1.0; 2]),
        "x0[1] = NaN is not finite"
    );
    assert_eq!(
        run(&[INF, 0.0], &[0.0; 2], &[1.0; 2]),
        "x0[0] = inf is not finite"
    );
    assert_eq!(
        run(&[0.0, 0.0], &[f64::NAN, 0.0], &[1.0; 2]),
        "bounds at index 0 are invalid: lower = NaN, upper = 1"
    );
    assert_eq!(
        run(&[], &[], &[]),
        "x0 is empty: there is nothing to optimise"
    );
}

#[test]
fn optim_invalid_options_are_rejected() {
    let options = LbfgsbOptions {
        memory: 0,
        ..tight()
    };
    let err = minimize_bounded(
        rosenbrock, &[0.0; 2], &[-1.0; 2], &[1.0; 2], &options, keep_going,
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "option memory is invalid: must be at least 1"
    );
    let options = LbfgsbOptions {
        max_evals: 0,
        ..tight()
    };
    let err = minimize_bounded(
        rosenbrock, &[0.0; 2], &[-1.0; 2], &[1.0; 2], &options, keep_going,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        OptimError::InvalidOption {
            name: "max_evals",
            ..
        }
    ));
}

#[test]
fn optim_wrong_gradient_length_is_an_error() {
    let objective = |_: &[f64]| -> Result<(f64, Vec<f64>), Infallible> { Ok((0.0, vec![0.0])) };
    let err = minimize_bounded(
        objective,
        &[0.0; 2],
        &[-1.0; 2],
        &[1.0; 2],
        &tight(),
        keep_going,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        OptimError::GradientLength {
            evaluation: 1,
            expected: 2,
            found: 1
        }
    ));
}
