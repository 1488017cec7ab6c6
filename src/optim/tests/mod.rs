//! Tests of the bounded L-BFGS-B driver on problems with known solutions; shared problems and
//! options here, the tests by theme in the submodules.

use std::convert::Infallible;
use std::ops::ControlFlow;

use super::*;

mod convergence;
mod failures;
mod limits;
mod scipy;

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

/// The error of an objective that fails.
#[derive(Debug, PartialEq, thiserror::Error)]
#[error("simulation exploded")]
pub(super) struct Exploded;
