//! Errors of a bounded L-BFGS-B run.

/// Why [`minimize_bounded`](super::minimize_bounded) could not run or was aborted.
///
/// `E` is the objective's own error type.
#[derive(Debug, thiserror::Error)]
pub enum OptimError<E> {
    /// A bound vector's length differs from the length of `x0`.
    #[error("{side} bounds have {found} entries but x0 has {expected}")]
    BoundsLength {
        /// `"lower"` or `"upper"`.
        side: &'static str,
        /// Length of `x0`.
        expected: usize,
        /// Length of the bound vector.
        found: usize,
    },
    /// A bound is NaN, or an interval admits no finite value (lower = +inf or upper = -inf).
    #[error("bounds at index {index} are invalid: lower = {lower}, upper = {upper}")]
    InvalidBound {
        /// Index of the offending variable.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A lower bound exceeds its upper bound.
    #[error("lower bound {lower} exceeds upper bound {upper} at index {index}")]
    InvertedBounds {
        /// Index of the offending variable.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// An entry of `x0` is NaN or infinite.
    #[error("x0[{index}] = {value} is not finite")]
    NonFiniteStart {
        /// Index of the offending entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// `x0` is empty.
    #[error("x0 is empty: there is nothing to optimise")]
    EmptyStart,
    /// An option is out of range.
    #[error("option {name} is invalid: {reason}")]
    InvalidOption {
        /// Field name in [`LbfgsbOptions`](super::LbfgsbOptions).
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The objective returned a gradient of the wrong length.
    #[error(
        "the objective returned a gradient of {found} entries at evaluation {evaluation}, expected {expected}"
    )]
    GradientLength {
        /// 1-based number of the evaluation.
        evaluation: usize,
        /// Length of `x0`.
        expected: usize,
        /// Length of the returned gradient.
        found: usize,
    },
    /// The objective returned an error; the run was aborted.
    #[error("the objective failed at evaluation {evaluation}")]
    Objective {
        /// 1-based number of the failing evaluation.
        evaluation: usize,
        /// The objective's error.
        #[source]
        source: E,
    },
    /// The underlying solver rejected the problem (should not happen after validation).
    #[error("the L-BFGS-B solver rejected the problem: {0}")]
    Solver(String),
}
