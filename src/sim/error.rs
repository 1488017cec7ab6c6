//! Simulation errors.

use thiserror::Error;

/// An error of model construction, input validation or time stepping.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// A model description is inconsistent.
    #[error("malformed model: {0}")]
    MalformedModel(String),
    /// A parameter, state or input holds NaN or infinity.
    #[error("non-finite value in {what} (index {index}): {value}")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// Flat index inside it.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength {
        /// Which quantity.
        what: String,
        /// Length given.
        got: usize,
        /// Length required.
        expected: usize,
    },
    /// The Newton solve of a time step did not converge.
    #[error(
        "Newton solve did not converge at step {step} ({stage}) after {iterations} iterations: residual {residual:.3e} > tolerance {tolerance:.3e}"
    )]
    NewtonFailed {
        /// Time step (1-based) whose solve failed.
        step: usize,
        /// Stage name ("BDF1", "BDF2", "SDIRK2 stage a", "SDIRK2 stage 1").
        stage: &'static str,
        /// Iterations taken.
        iterations: usize,
        /// Final residual norm.
        residual: f64,
        /// Required residual norm.
        tolerance: f64,
    },
    /// The Newton matrix was singular.
    #[error("singular Newton matrix at step {step}")]
    Singular {
        /// Time step (1-based).
        step: usize,
    },
    /// The model has more degrees of freedom than the dual-number kernels support.
    #[error("model has {0} degrees of freedom; at most 16 are supported")]
    TooManyDofs(usize),
    /// `backward` was called with partials that do not match the rollout.
    #[error("loss partials do not match the rollout: {0}")]
    BadPartials(String),
}

/// Checks that every entry of `values` is finite, naming `what` otherwise.
pub(super) fn check_finite(what: &str, values: &[f64]) -> Result<(), SimError> {
    check_finite_named(|| what.to_string(), values)
}

/// Checks that every entry of `values` is finite, naming `what()` otherwise; the name is only
/// formatted on failure (the per-step checks of a rollout and its backward pass).
pub(super) fn check_finite_named(
    what: impl FnOnce() -> String,
    values: &[f64],
) -> Result<(), SimError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SimError::NonFinite {
            what: what(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
