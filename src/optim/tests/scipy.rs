//! Agreement with SciPy's L-BFGS-B iteration and evaluation counts, and a wrong gradient.

use std::convert::Infallible;

use super::*;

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
