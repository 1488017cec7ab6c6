//! Bounded optimisation: L-BFGS-B with the settings of scipy's `L-BFGS-B`.
//!
//! [`minimize_bounded`] minimises a smooth objective `f(x)` with an analytic gradient over a box
//! `lower <= x <= upper`. It is the optimiser of the co-design runs (controls in `[-1, 1]`,
//! morphology parameters in their ranges), so its defaults ([`LbfgsbOptions::default`]) are the
//! scipy defaults the reference relies on: memory 10, `ftol` 2.22e-9, `pgtol` 1e-5 on the
//! infinity norm of the projected gradient, 15000 evaluations, 20 evaluations per line search.
//!
//! # Algorithm: the `basin` crate
//!
//! The numerics are those of `basin` 3.2.0's `Lbfgsb`, a pure-Rust port of Nocedal and Zhu's
//! L-BFGS-B v3.0 Fortran code (the code scipy wraps): generalized Cauchy point, subspace
//! minimisation with the v3.0 bound backtracking, and the Moré–Thuente line search (`dcsrch`,
//! strong Wolfe conditions with `ftol` 1e-3 and `gtol` 0.9, as in `lnsrlb`), with the same
//! restart of the limited-memory model when a line search or a factorisation fails. Its own test
//! suite checks iteration-wise parity with the Fortran reference.
//!
//! We use it rather than writing L-BFGS-B because everything this module needs is reachable
//! through its public API: box bounds, memory size, the projected-gradient and relative-
//! reduction tests with our tolerances, the line-search evaluation cap, and a `Stepper` that
//! runs one iteration at a time and reports why it stopped. This module adds what `basin`
//! leaves to the caller:
//!
//! - one call of the user's objective per point (value and gradient together), counted by us;
//! - a hard evaluation cap: the objective is never called more than `max_evals` times (scipy
//!   only checks `maxfun` between iterations);
//! - a per-iteration callback that may stop the run;
//! - abort on an objective error; a line search that backs off from a point with a non-finite
//!   value or gradient (a failed simulation) as from a point of infinite value
//!   ([`LbfgsbResult::failed_evaluations`] counts them);
//! - a plain [`StopReason`] instead of `basin`'s detailed termination report;
//! - input validation with messages that name the offending index;
//! - an iteration whose accepted step leaves `x` bit-for-bit unchanged (basin accepts some
//!   Moré–Thuente rounding warnings with a vanishing step, where the Fortran code would go on
//!   to exhaust `maxls`) is reported as [`StopReason::LineSearchFailure`], not as an iteration
//!   that then passes the `ftol` test.
//!
//! A test checks, on bounded and unbounded Rosenbrock problems, that iteration counts,
//! evaluation counts, stop reasons and the solution agree with scipy's L-BFGS-B.
//!
//! # Semantics
//!
//! - Iterations are accepted line-search steps (scipy `nit`); evaluations are calls of the
//!   objective (scipy `nfev`), each giving value and gradient.
//! - After each iteration the stop tests run in this order: the callback, the projected-gradient
//!   test, the relative-reduction test, `max_iter`, `max_evals`.
//! - On every stop the result holds the last accepted iterate with its value and gradient.
//! - An objective error aborts the run with [`OptimError::Objective`]. A non-finite value or
//!   gradient at a line-search trial point is an infinite value: the search restarts on at most
//!   half the failed step, up to `max_line_search` times, and if no acceptable finite point is
//!   found the model is reset once before the run stops with [`StopReason::LineSearchFailure`].
//!   A non-finite value at the start ends the run with [`StopReason::NonFiniteObjective`].
//!
//! # Example
//!
//! ```
//! use std::convert::Infallible;
//! use std::ops::ControlFlow;
//! use task2morph::optim::{minimize_bounded, LbfgsbOptions, StopReason};
//!
//! // f(x) = (x0 - 2)^2 + (x1 + 1)^2 on [0, 1]^2: the solution is (1, 0).
//! let objective = |x: &[f64]| -> Result<(f64, Vec<f64>), Infallible> {
//!     let f = (x[0] - 2.0).powi(2) + (x[1] + 1.0).powi(2);
//!     Ok((f, vec![2.0 * (x[0] - 2.0), 2.0 * (x[1] + 1.0)]))
//! };
//! let options = LbfgsbOptions::default();
//! let result = minimize_bounded(objective, &[0.5, 0.5], &[0.0; 2], &[1.0; 2], &options, |_| {
//!     ControlFlow::Continue(())
//! })
//! .unwrap();
//! assert_eq!(result.x, vec![1.0, 0.0]);
//! assert_eq!(result.stop, StopReason::ProjectedGradient);
//! ```

mod adapter;
mod backoff;
mod bounds;
mod error;
mod lbfgsb;
mod options;
mod stop;
#[cfg(test)]
mod tests;

pub use error::OptimError;
pub use lbfgsb::{IterationInfo, LbfgsbResult, minimize_bounded};
pub use options::LbfgsbOptions;
pub use stop::StopReason;
