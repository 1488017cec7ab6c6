//! Buffer admission (scenarios.md §6, §9): an optimised design enters the experience buffer when
//! the unweighted task term at the final parameters is under the scenario's threshold.

use crate::task::Scenario;

/// The task term and its admission threshold: Flip Box `f_flip <= 30`, Rotate Plank
/// `f_rotate <= 2` (|θ_T + π/2| <= 1.41 rad), as in the reference. Finger Reach: `f_task <= 50`.
/// The reference's 200 is a sum over the 120 control steps of its training runs (sub-steps 5);
/// ours have 30 control steps (sub-steps 20, as the reference's and DiffHand's test runs), so the
/// same mean distance (1.67 cm per step) gives 50.
pub fn admission(scenario: Scenario) -> (&'static str, f64) {
    match scenario {
        Scenario::FingerReach => ("f_task", 50.0),
        Scenario::FlipBox => ("f_flip", 30.0),
        Scenario::RotatePlank => ("f_rotate", 2.0),
    }
}
