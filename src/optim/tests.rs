//! Tests of the bounded L-BFGS-B driver on problems with known solutions.

use std::cell::{Cell, RefCell};
use std::convert::Infallible;
use std::ops::ControlFlow;

use super::*;

const INF: f64 = f64::INFINITY;

// Chained Rosenbrock value and gradient: sum of 100 (x[i+1] - x[i]^2)^2 + (1 - x[i])^2.
fn rosenbrock(x: &[f64]) -> Result<(f64, Vec<f64>), Infallible> {
    let mut f = 0.0;
    let mut g = vec![0.0; x.len()];
    for i in 0..x.len() - 1 {
        let a = x[i + 1] - x[i] * x[i];
        let b = 1.0 - x[i];
        f += 100.0 * a * a + b * b;
        g[i] += -400.0 * x[i] * a - 2.0 * b;
        g[i + 1] += 200.0 * a;
    }
    Ok((f, g))
}

// A callback that never stops the run.
fn keep_going(_: &IterationInfo<'_>) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

// Options with tight tolerances, so that the tests check the solution rather than the stop rule.
fn tight() -> LbfgsbOptions {
    LbfgsbOptions {
        max_iter: 1000,
        pgtol: 1e-10,
        ftol: 0.0,
        ..LbfgsbOptions::default()
    }
}

// Largest absolute difference between two vectors.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn optim_defaults_are_scipy_defaults() {
    let o = LbfgsbOptions::default();
    assert_eq!(o.memory, 10);
    assert_eq!(o.max_iter, 100);
    assert_eq!(o.max_evals, 15_000);
    assert_eq!(o.pgtol, 1e-5);
    assert!((o.ftol - 1e7 * f64::EPSILON).abs() < 1e-24);
    assert_eq!(o.max_line_search, 20);
}

#[test]
fn optim_rosenbrock_2d_unbounded_converges() {
    let calls = Cell::new(0);
    let objective = |x: &[f64]| {
        calls.set(calls.get() + 1);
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
    assert!(r.stop.is_converged(), "{}", r.stop);
    assert!(max_diff(&r.x, &[1.0, 1.0]) < 1e-7, "{:?}", r.x);
    assert!(r.f < 1e-14);
    assert_eq!(r.evaluations, calls.get());
    assert!(r.iterations > 10 && r.iterations < 100, "{}", r.iterations);
}

#[test]
fn optim_rosenbrock_10d_unbounded_converges() {
    let x0 = vec![0.0; 10];
    let r = minimize_bounded(
        rosenbrock,
        &x0,
        &[-INF; 10],
        &[INF; 10],
        &tight(),
        keep_going,
    )
    .unwrap();
    assert!(r.stop.is_converged(), "{}", r.stop);
    assert!(max_diff(&r.x, &[1.0; 10]) < 1e-6, "{:?}", r.x);
}

#[test]
fn optim_default_options_reach_rosenbrock_minimum_loosely() {
    let r = minimize_bounded(
        rosenbrock,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &LbfgsbOptions::default(),
        keep_going,
    )
    .unwrap();
    assert!(r.stop.is_converged(), "{}", r.stop);
    assert!(max_diff(&r.x, &[1.0, 1.0]) < 1e-3, "{:?}", r.x);
}

#[test]
fn optim_bounded_rosenbrock_upper_bound_active() {
    let r = minimize_bounded(
        rosenbrock,
        &[-1.2, 1.0],
        &[-INF; 2],
        &[0.5, INF],
        &tight(),
        keep_going,
    )
    .unwrap();
    assert!(r.stop.is_converged(), "{}", r.stop);
    assert!(max_diff(&r.x, &[0.5, 0.25]) < 1e-6, "{:?}", r.x);
    assert_eq!(r.x[0], 0.5, "the bound is hit exactly");
    assert!(r.x.iter().zip([0.5, INF]).all(|(x, u)| *x <= u));
}

#[test]
fn optim_quadratic_with_active_bounds_reaches_projection() {
    // f = 0.5 * sum d_i (x_i - c_i)^2: the constrained minimiser is clamp(c, lower, upper).
    let d = [1.0, 10.0, 0.1, 100.0, 3.0, 0.5];
    let c = [2.0, -3.0, 0.25, 0.7, -0.5, 9.0];
    let lower = [-1.0, -1.0, -1.0, -1.0, 0.0, -INF];
    let upper = [1.0, 1.0, 1.0, 0.5, INF, 4.0];
    let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), Infallible> {
        let f = (0..6).map(|i| 0.5 * d[i] * (x[i] - c[i]).powi(2)).sum();
        Ok((f, (0..6).map(|i| d[i] * (x[i] - c[i])).collect()))
    };
    let expected = [1.0, -1.0, 0.25, 0.5, 0.0, 4.0];
    let r = minimize_bounded(objective, &[0.0; 6], &lower, &upper, &tight(), keep_going).unwrap();
    assert!(r.stop.is_converged(), "{}", r.stop);
    assert!(max_diff(&r.x, &expected) < 1e-9, "{:?}", r.x);
    for i in [0, 1, 3, 4, 5] {
        assert_eq!(r.x[i], expected[i], "active bound {i} is hit exactly");
    }
}

#[test]
fn optim_coupled_quadratic_with_active_bounds() {
    // f = 0.5 x'Ax - b'x with A = [[2, 1], [1, 2]], b = (6, 0), x in [0, 1] x [-5, 5].
    // Unconstrained minimiser (4, -2); with x0 <= 1 active: x1 = -1/2, gradient in x0 = 1.5 < 0.
    let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), Infallible> {
        let g = vec![2.0 * x[0] + x[1] - 6.0, x[0] + 2.0 * x[1]];
        let f = 0.5 * (x[0] * (g[0] + 6.0) + x[1] * g[1]) - 6.0 * x[0];
        Ok((f, g))
    };
    let r = minimize_bounded(
        objective,
        &[0.5, 3.0],
        &[0.0, -5.0],
        &[1.0, 5.0],
        &tight(),
        keep_going,
    )
    .unwrap();
    assert!(r.stop.is_converged(), "{}", r.stop);
    assert!(max_diff(&r.x, &[1.0, -0.5]) < 1e-9, "{:?}", r.x);
}

#[derive(Debug, PartialEq, thiserror::Error)]
#[error("simulation exploded")]
struct Exploded;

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

#[test]
fn optim_relative_reduction_stop_is_reported() {
    // With pgtol 0 only the ftol test (or a line-search failure at round-off) can end the run.
    let options = LbfgsbOptions {
        pgtol: 0.0,
        ftol: 1e-6,
        max_iter: 1000,
        ..LbfgsbOptions::default()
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
    assert_eq!(r.stop, StopReason::RelativeReduction);
}

#[test]
fn optim_start_at_solution_converges_without_iterating() {
    let r = minimize_bounded(
        rosenbrock,
        &[1.0, 1.0],
        &[-INF; 2],
        &[INF; 2],
        &tight(),
        keep_going,
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::ProjectedGradient);
    assert_eq!((r.iterations, r.evaluations), (0, 1));
}

#[test]
fn optim_stop_reason_display_is_a_sentence() {
    assert_eq!(
        StopReason::ProjectedGradient.to_string(),
        "converged: the projected gradient norm fell below pgtol"
    );
    assert_eq!(
        StopReason::MaxEvaluations.to_string(),
        "stopped: the maximum number of objective evaluations was reached"
    );
    assert!(!StopReason::Callback.is_converged());
    assert!(StopReason::RelativeReduction.is_converged());
}

/// One scipy L-BFGS-B run on `scipy.optimize.rosen` and what it reported.
struct ScipyCase {
    name: &'static str,
    x0: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    max_iter: usize,
    nit: usize,
    nfev: usize,
    stop: StopReason,
    f: f64,
    x_first: f64,
}

#[test]
fn optim_matches_scipy_iteration_and_evaluation_counts() {
    // Reference figures from scipy 1.17.1 `minimize(method="L-BFGS-B", jac=True)` with default
    // options on `scipy.optimize.rosen` (its nit, nfev, message, fun and x[0]).
    let case = |name, x0, lower, upper, max_iter, nit, nfev, stop, f, x_first| ScipyCase {
        name,
        x0,
        lower,
        upper,
        max_iter,
        nit,
        nfev,
        stop,
        f,
        x_first,
    };
    use StopReason::{MaxIterations, ProjectedGradient, RelativeReduction};
    let x0b: Vec<f64> = (0..10).map(|i| 0.3 * f64::from(i) - 1.0).collect();
    let (two, ten) = (vec![-1.2, 1.0], vec![0.0; 10]);
    let cases = [
        case(
            "rosen2",
            two.clone(),
            vec![-INF; 2],
            vec![INF; 2],
            100,
            36,
            44,
            RelativeReduction,
            2.807649848771e-12,
            0.999998945349282,
        ),
        case(
            "rosen2 x0<=0.5",
            two.clone(),
            vec![-INF; 2],
            vec![0.5, INF],
            100,
            20,
            29,
            ProjectedGradient,
            0.25,
            0.5,
        ),
        case(
            "rosen10",
            ten,
            vec![-INF; 10],
            vec![INF; 10],
            100,
            58,
            77,
            RelativeReduction,
            1.291175142528e-10,
            0.9999998638218976,
        ),
        case(
            "rosen10 boxed",
            x0b,
            vec![-0.5; 10],
            vec![0.8; 10],
            100,
            25,
            30,
            RelativeReduction,
            6.001016395882,
            0.8,
        ),
        case(
            "rosen2 maxiter 5",
            two,
            vec![-INF; 2],
            vec![INF; 2],
            5,
            5,
            7,
            MaxIterations,
            4.087545016268825,
            -1.021385160033696,
        ),
    ];
    for c in cases {
        let options = LbfgsbOptions {
            max_iter: c.max_iter,
            ..LbfgsbOptions::default()
        };
        let r =
            minimize_bounded(rosenbrock, &c.x0, &c.lower, &c.upper, &options, keep_going).unwrap();
        let name = c.name;
        assert_eq!(
            (r.iterations, r.evaluations, r.stop),
            (c.nit, c.nfev, c.stop),
            "{name}"
        );
        assert!(
            (r.f - c.f).abs() <= 1e-9 * c.f.abs().max(1e-3),
            "{name}: f = {:e}",
            r.f
        );
        assert!(
            (r.x[0] - c.x_first).abs() <= 1e-9,
            "{name}: x[0] = {}",
            r.x[0]
        );
    }
}

#[test]
fn optim_wrong_gradient_gives_line_search_failure() {
    // The gradient has the wrong sign, so no step along -g decreases f.
    let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), Infallible> {
        Ok((x[0] * x[0] + x[1] * x[1], vec![-2.0 * x[0], -2.0 * x[1]]))
    };
    for (max_line_search, evaluations) in [(1, 2), (20, 17)] {
        let options = LbfgsbOptions {
            max_line_search,
            ..tight()
        };
        let r = minimize_bounded(
            objective,
            &[1.0, 2.0],
            &[-INF; 2],
            &[INF; 2],
            &options,
            keep_going,
        )
        .unwrap();
        assert_eq!(
            r.stop,
            StopReason::LineSearchFailure,
            "maxls {max_line_search}"
        );
        assert_eq!((r.iterations, r.evaluations), (0, evaluations));
        assert_eq!(r.x, vec![1.0, 2.0]);
    }
}

#[test]
fn optim_non_finite_first_evaluation_is_reported() {
    let objective = |_: &[f64]| -> Result<(f64, Vec<f64>), Infallible> { Ok((INF, vec![0.0])) };
    let r = minimize_bounded(objective, &[3.0], &[0.0], &[2.0], &tight(), keep_going).unwrap();
    assert_eq!(r.stop, StopReason::NonFiniteObjective);
    assert_eq!((r.iterations, r.evaluations), (0, 1));
    assert_eq!(r.x, vec![2.0]);
    assert_eq!(r.f, INF);
}
