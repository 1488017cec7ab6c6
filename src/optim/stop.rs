//! Why a bounded L-BFGS-B run stopped.

use std::fmt;

/// The reason [`minimize_bounded`](super::minimize_bounded) stopped.
///
/// Whatever the reason, the returned point is the last accepted iterate, whose objective
/// value and gradient were evaluated there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// The infinity norm of the projected gradient fell to `pgtol` or below.
    ProjectedGradient,
    /// The relative reduction of the objective in one iteration fell to `ftol` or below.
    RelativeReduction,
    /// `max_iter` iterations were completed.
    MaxIterations,
    /// `max_evals` objective evaluations were used.
    MaxEvaluations,
    /// The line search found no acceptable step, even after the limited-memory model was reset.
    LineSearchFailure,
    /// The solver's limited-memory model could not be factorised, even after a reset.
    ModelFailure,
    /// The objective returned a non-finite value or gradient entry at the start point (at a
    /// line-search trial point it is backed off from instead).
    NonFiniteObjective,
    /// The per-iteration callback asked to stop.
    Callback,
}

impl StopReason {
    /// The reason's stable name, as result files record it (`stop_reason`): the variant's name,
    /// spelt out here so that renaming a variant cannot change a file format.
    pub fn name(self) -> &'static str {
        match self {
            Self::ProjectedGradient => "ProjectedGradient",
            Self::RelativeReduction => "RelativeReduction",
            Self::MaxIterations => "MaxIterations",
            Self::MaxEvaluations => "MaxEvaluations",
            Self::LineSearchFailure => "LineSearchFailure",
            Self::ModelFailure => "ModelFailure",
            Self::NonFiniteObjective => "NonFiniteObjective",
            Self::Callback => "Callback",
        }
    }

    /// Whether the run stopped because a convergence test passed.
    pub fn is_converged(self) -> bool {
        matches!(self, Self::ProjectedGradient | Self::RelativeReduction)
    }
}

impl fmt::Display for StopReason {
    // A human sentence describing the stop reason.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = match self {
            Self::ProjectedGradient => "converged: the projected gradient norm fell below pgtol",
            Self::RelativeReduction => {
                "converged: the relative reduction of the objective fell below ftol"
            }
            Self::MaxIterations => "stopped: the maximum number of iterations was reached",
            Self::MaxEvaluations => {
                "stopped: the maximum number of objective evaluations was reached"
            }
            Self::LineSearchFailure => "failed: the line search found no acceptable step",
            Self::ModelFailure => "failed: the limited-memory model could not be factorised",
            Self::NonFiniteObjective => {
                "failed: the objective returned a non-finite value or gradient"
            }
            Self::Callback => "stopped: the callback asked to stop",
        };
        f.write_str(text)
    }
}

#[cfg(test)]
mod tests {
    use super::StopReason::*;

    #[test]
    fn stop_reason_names_are_the_recorded_ones() {
        for r in [
            ProjectedGradient,
            RelativeReduction,
            MaxIterations,
            MaxEvaluations,
            LineSearchFailure,
            ModelFailure,
            NonFiniteObjective,
            Callback,
        ] {
            // result files written before `name` existed hold the Debug form.
            assert_eq!(r.name(), format!("{r:?}"));
        }
    }
}
