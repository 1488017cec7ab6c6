//! Convergence to known minima, with and without active bounds, and the stop reasons.

use std::cell::Cell;
use std::convert::Infallible;

use super::*;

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
