//! The bounded L-BFGS-B driver: runs `basin`'s L-BFGS-B one iteration at a time.

use std::cell::{Cell, RefCell};
use std::ops::ControlFlow;
use std::rc::Rc;

use basin::{
    ConstraintSolveError, ConvergenceTest, Executor, FirstOrderState, GradientState, Lbfgsb,
    MoreThuente, NumericalFailure, State, StepOutcome, Termination,
};

use super::adapter::{Abort, Adapter, Evaluation};
use super::backoff::BackingOff;
use super::bounds::{project, projected_gradient_norm, validate};
use super::error::OptimError;
use super::options::LbfgsbOptions;
use super::stop::StopReason;

/// What the per-iteration callback of [`minimize_bounded`] sees after each iteration.
#[derive(Clone, Copy, Debug)]
pub struct IterationInfo<'a> {
    /// Number of completed iterations, starting at 1 for the first callback.
    pub iteration: usize,
    /// The accepted iterate.
    pub x: &'a [f64],
    /// The objective value at `x`.
    pub f: f64,
    /// The gradient at `x`.
    pub grad: &'a [f64],
    /// Infinity norm of the projected gradient at `x` (the quantity compared with `pgtol`).
    pub projected_gradient_norm: f64,
    /// Objective evaluations so far, including those of line searches.
    pub evaluations: usize,
}

/// The outcome of a bounded L-BFGS-B run that was not aborted.
#[derive(Clone, Debug, PartialEq)]
pub struct LbfgsbResult {
    /// The last accepted iterate (inside the bounds).
    pub x: Vec<f64>,
    /// The objective value at `x`.
    pub f: f64,
    /// The gradient at `x`.
    pub grad: Vec<f64>,
    /// Number of completed iterations.
    pub iterations: usize,
    /// Number of objective evaluations, including those of line searches.
    pub evaluations: usize,
    /// How many of them returned a non-finite value or gradient (failed points the line
    /// search backed off from; included in `evaluations`).
    pub failed_evaluations: usize,
    /// Why the run stopped.
    pub stop: StopReason,
}

/// Minimises `objective` over the box `lower <= x <= upper` with L-BFGS-B.
///
/// `objective(x)` returns the value and the gradient at `x`, or an error that aborts the run
/// ([`OptimError::Objective`]). `x0` is projected onto the bounds before the first evaluation;
/// infinite bounds mean "unbounded on that side". After every completed iteration `callback`
/// gets an [`IterationInfo`]; returning [`ControlFlow::Break`] stops the run with
/// [`StopReason::Callback`].
///
/// Stop tests after each iteration, in this order: the callback; the projected-gradient test
/// (`pgtol`); the relative-reduction test (`ftol`); `max_iter`; `max_evals`.
///
/// A non-finite objective value or gradient at a line-search trial point (e.g. a failed
/// simulation) counts as an infinite value: the line search restarts with at most half that
/// step (up to `max_line_search` times), and when it finds no finite acceptable point L-BFGS-B
/// resets its model and tries once more before stopping with
/// [`StopReason::LineSearchFailure`]. Such points are counted in
/// [`LbfgsbResult::failed_evaluations`]. A non-finite value at the start point stops the run
/// with [`StopReason::NonFiniteObjective`].
///
/// # Errors
///
/// Bounds of the wrong length, NaN or empty bounds, `lower > upper`, a non-finite or empty `x0`,
/// invalid options, an objective error, or a gradient of the wrong length.
pub fn minimize_bounded<E, F>(
    objective: F,
    x0: &[f64],
    lower: &[f64],
    upper: &[f64],
    options: &LbfgsbOptions,
    mut callback: impl FnMut(&IterationInfo<'_>) -> ControlFlow<()>,
) -> Result<LbfgsbResult, OptimError<E>>
where
    F: FnMut(&[f64]) -> Result<(f64, Vec<f64>), E>,
{
    validate(x0, lower, upper)?;
    validate_options(options)?;
    let n = x0.len();
    let start = project(x0, lower, upper);
    let evaluations = Rc::new(Cell::new(0_usize));
    let failed = Rc::new(Cell::new(0_usize));
    let last = Rc::new(RefCell::new(None));
    let adapter = Adapter {
        objective: RefCell::new(objective),
        lower: lower.to_vec(),
        upper: upper.to_vec(),
        max_evals: options.max_evals,
        evaluations: Rc::clone(&evaluations),
        failed: Rc::clone(&failed),
        last: Rc::clone(&last),
    };
    let executor = Executor::new(
        adapter,
        solver(options),
        FirstOrderState::new(start.clone()),
    )
    .max_iter(u64::MAX);

    // The result at `current` with the given stop reason.
    let finish = |current: Evaluation, iterations: usize, stop: StopReason| LbfgsbResult {
        x: current.x,
        f: current.f,
        grad: current.grad,
        iterations,
        evaluations: evaluations.get(),
        failed_evaluations: failed.get(),
        stop,
    };

    let mut stepper = match executor.into_stepper() {
        Ok(stepper) => stepper,
        Err(error) => {
            let stop = abort_stop(error, n)?;
            return Ok(finish(at_start(&last, start), 0, stop));
        }
    };

    let mut current = snapshot(stepper.state());
    let mut previous_f: Option<f64> = None;
    let mut iterations = 0_usize;
    let stop = loop {
        if let Some(stop) = limit_stop(
            &current,
            previous_f,
            iterations,
            evaluations.get(),
            lower,
            upper,
            options,
        ) {
            break stop;
        }
        let outcome = match stepper.step() {
            Ok(outcome) => outcome,
            Err(error) => break abort_stop(error, n)?,
        };
        let state = stepper.state();
        let completed = usize::try_from(state.iter()).unwrap_or(usize::MAX);
        if completed > iterations {
            let next = snapshot(state);
            if next.x == current.x {
                // basin accepted a line-search warning with a step too small to move x; the
                // Fortran code would have exhausted maxls here: a failed line search, not an
                // iteration.
                break StopReason::LineSearchFailure;
            }
            iterations = completed;
            previous_f = Some(current.f);
            current = next;
            let info = iteration_info(iterations, &current, lower, upper, evaluations.get());
            if callback(&info).is_break() {
                break StopReason::Callback;
            }
        }
        if let StepOutcome::Stopped(report) = outcome {
            break termination_stop(&report.termination);
        }
    };
    Ok(finish(current, iterations, stop))
}

// Nothing was accepted: the (possibly non-finite) evaluation at the start, or NaN there.
fn at_start(last: &RefCell<Option<Evaluation>>, start: Vec<f64>) -> Evaluation {
    let n = start.len();
    last.borrow_mut().take().unwrap_or(Evaluation {
        x: start,
        f: f64::NAN,
        grad: vec![f64::NAN; n],
    })
}

// basin's L-BFGS-B with the backing-off Moré–Thuente line search, as `options` set them.
fn solver(options: &LbfgsbOptions) -> Lbfgsb<Vec<f64>, f64, BackingOff> {
    let line_search = BackingOff::new(
        MoreThuente::new().maxfev(u32::try_from(options.max_line_search).unwrap_or(u32::MAX)),
        options.max_line_search,
    );
    Lbfgsb::<Vec<f64>, f64, BackingOff>::with_line_search(line_search)
        .with_m_capacity(options.memory)
        .with_absolute_projected_gradient_tolerance(options.pgtol)
        .with_relative_cost_reduction_tolerance(options.ftol)
}

// What the callback sees after iteration `iteration` accepted `current`.
fn iteration_info<'a>(
    iteration: usize,
    current: &'a Evaluation,
    lower: &[f64],
    upper: &[f64],
    evaluations: usize,
) -> IterationInfo<'a> {
    IterationInfo {
        iteration,
        x: &current.x,
        f: current.f,
        grad: &current.grad,
        projected_gradient_norm: projected_gradient_norm(&current.x, &current.grad, lower, upper),
        evaluations,
    }
}

// Rejects options the solver cannot run with, naming the field.
fn validate_options<E>(options: &LbfgsbOptions) -> Result<(), OptimError<E>> {
    let invalid = |name: &'static str, reason: &str| {
        Err(OptimError::InvalidOption {
            name,
            reason: reason.to_owned(),
        })
    };
    if options.memory == 0 {
        return invalid("memory", "must be at least 1");
    }
    if options.max_evals == 0 {
        return invalid("max_evals", "must be at least 1");
    }
    if options.max_line_search == 0 {
        return invalid("max_line_search", "must be at least 1");
    }
    if !(options.pgtol.is_finite() && options.pgtol >= 0.0) {
        return invalid(
            "pgtol",
            &format!("must be finite and >= 0, got {}", options.pgtol),
        );
    }
    if !(options.ftol.is_finite() && options.ftol >= 0.0) {
        return invalid(
            "ftol",
            &format!("must be finite and >= 0, got {}", options.ftol),
        );
    }
    Ok(())
}

// Copies the accepted iterate, its value and gradient out of basin's state.
fn snapshot(state: &FirstOrderState<Vec<f64>>) -> Evaluation {
    Evaluation {
        x: state.param().clone(),
        f: state.cost(),
        grad: state
            .gradient()
            .expect("an initialised L-BFGS-B state has a gradient")
            .clone(),
    }
}

// The stop reason at an iteration boundary where max_iter or max_evals is reached, if any;
// convergence tests take precedence over the limits, as in scipy.
fn limit_stop(
    current: &Evaluation,
    previous_f: Option<f64>,
    iterations: usize,
    evaluations: usize,
    lower: &[f64],
    upper: &[f64],
    options: &LbfgsbOptions,
) -> Option<StopReason> {
    let at_limit = iterations >= options.max_iter || evaluations >= options.max_evals;
    if !at_limit {
        return None;
    }
    if projected_gradient_norm(&current.x, &current.grad, lower, upper) <= options.pgtol {
        return Some(StopReason::ProjectedGradient);
    }
    if let Some(previous) = previous_f {
        let scale = previous.abs().max(current.f.abs()).max(1.0);
        if previous - current.f <= options.ftol * scale {
            return Some(StopReason::RelativeReduction);
        }
    }
    Some(if iterations >= options.max_iter {
        StopReason::MaxIterations
    } else {
        StopReason::MaxEvaluations
    })
}

// Maps an evaluation abort to a stop reason, or to the error that ends the run.
fn abort_stop<E>(
    error: ConstraintSolveError<Abort<E>>,
    n: usize,
) -> Result<StopReason, OptimError<E>> {
    match error {
        ConstraintSolveError::Evaluation(abort) => match abort {
            Abort::Objective { evaluation, source } => {
                Err(OptimError::Objective { evaluation, source })
            }
            Abort::GradientLength { evaluation, found } => Err(OptimError::GradientLength {
                evaluation,
                expected: n,
                found,
            }),
            Abort::NonFinite => Ok(StopReason::NonFiniteObjective),
            Abort::Budget => Ok(StopReason::MaxEvaluations),
        },
        ConstraintSolveError::InvalidConstraints(error) => {
            Err(OptimError::Solver(error.to_string()))
        }
        _ => Err(OptimError::Solver(
            "unrecognised error from basin".to_owned(),
        )),
    }
}

// Maps basin's termination report to our stop reason.
fn termination_stop(termination: &Termination) -> StopReason {
    match termination {
        Termination::Converged(convergence) => {
            let passed =
                |test: ConvergenceTest| convergence.criteria().iter().any(|c| c.test == test);
            if !passed(ConvergenceTest::BoundClippedGradient)
                && passed(ConvergenceTest::RelativeCostReduction)
            {
                StopReason::RelativeReduction
            } else {
                StopReason::ProjectedGradient
            }
        }
        Termination::Limit(_) => StopReason::MaxIterations,
        Termination::Failed(NumericalFailure::Solver { message, .. }) => {
            if message.contains("line search") {
                StopReason::LineSearchFailure
            } else if message.contains("finite") {
                StopReason::NonFiniteObjective
            } else {
                StopReason::ModelFailure
            }
        }
        _ => StopReason::LineSearchFailure,
    }
}
