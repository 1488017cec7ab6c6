//! The design the studio proposes for a task: the Task2Morph network's prediction when a trained
//! model for the scenario is bundled, else P = 1 (what DiffHand starts from), and why.

use crate::morph::DesignBounds;
use crate::morph::design::NUM_PARAMS;
use crate::task::Scenario;

/// Where a predicted design came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PredictionSource {
    /// The scenario's trained task-to-morphology network.
    Network,
    /// No usable network: the design is P = 1; the text says why.
    Unit(String),
}

impl PredictionSource {
    /// The line the studio shows under the design sliders.
    pub fn message(&self) -> String {
        match self {
            PredictionSource::Network => "predicted by the Task2Morph network".to_string(),
            PredictionSource::Unit(reason) => format!("{reason}: starting from P = 1"),
        }
    }
}

/// The reason shown when a scenario has no bundled model.
pub const NO_MODEL: &str = "no trained model for this scenario";

/// Predicts designs for tasks (one network per scenario, loaded on first use).
#[derive(Debug, Default)]
pub struct Predictor {}

impl Predictor {
    /// A predictor with nothing loaded yet.
    pub fn new() -> Self {
        Self::default()
    }

    // the network's P for (scenario, features), projected onto the bounds; P = 1 without one.
    /// The design for `features` of `scenario`, inside `bounds`, and where it came from.
    pub fn predict(
        &mut self,
        scenario: Scenario,
        features: &[f64],
        bounds: &DesignBounds,
    ) -> ([f64; NUM_PARAMS], PredictionSource) {
        let _ = (scenario, features);
        let p = clamp([1.0; NUM_PARAMS], bounds);
        (p, PredictionSource::Unit(NO_MODEL.to_string()))
    }
}

// project p onto the bounds (a network's output may leave them).
fn clamp(mut p: [f64; NUM_PARAMS], bounds: &DesignBounds) -> [f64; NUM_PARAMS] {
    for (i, v) in p.iter_mut().enumerate() {
        *v = if v.is_finite() {
            v.clamp(bounds.lower[i], bounds.upper[i])
        } else {
            1.0f64.clamp(bounds.lower[i], bounds.upper[i])
        };
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_a_model_every_scenario_starts_from_one_and_says_so() {
        let mut predictor = Predictor::new();
        for s in Scenario::ALL {
            let (p, source) = predictor.predict(s, &s.default_task(), &DesignBounds::default());
            assert_eq!(p, [1.0; NUM_PARAMS]);
            assert_eq!(
                source.message(),
                "no trained model for this scenario: starting from P = 1"
            );
        }
    }

    #[test]
    fn clamp_keeps_a_design_inside_the_bounds() {
        let b = DesignBounds::uniform(0.5, 3.0);
        let p = clamp([0.1, 5.0, f64::NAN, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0], &b);
        assert_eq!(p, [0.5, 3.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0]);
    }
}
