//! The design the studio proposes for a task: the Task2Morph network's prediction (an
//! ensemble's mean, with its members' spread) when a trained model for the scenario is bundled,
//! else P = 1 (what DiffHand starts from), and why.

use std::collections::HashMap;

use crate::morph::DesignBounds;
use crate::morph::NUM_PARAMS;
use crate::net::{MorphNet, bundled_model};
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
pub(crate) const NO_MODEL: &str = "no trained model for this scenario";

/// Predicts designs for tasks (one network per scenario, loaded on first use).
#[derive(Debug, Default)]
pub struct Predictor {
    // per scenario: its network, or why there is none (loaded once).
    nets: HashMap<Scenario, Result<MorphNet, String>>,
}

impl Predictor {
    /// A predictor with nothing loaded yet (bundled models load on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// Uses `net` for its scenario instead of the bundled model (a model file, or a test's).
    pub fn with_model(mut self, net: MorphNet) -> Self {
        self.nets.insert(net.scenario, Ok(net));
        self
    }

    // the scenario's network, loading the bundled one on first use.
    fn net(&mut self, scenario: Scenario) -> &Result<MorphNet, String> {
        self.nets
            .entry(scenario)
            .or_insert_with(|| match bundled_model(scenario) {
                Some(Ok(net)) => Ok(net),
                Some(Err(e)) => Err(format!("the bundled model does not load ({e})")),
                None => Err(NO_MODEL.to_string()),
            })
    }

    /// The scenario's network, if a trained model loads (the bundled one unless replaced).
    pub fn network(&mut self, scenario: Scenario) -> Option<&MorphNet> {
        self.net(scenario).as_ref().ok()
    }

    // the network's P for (scenario, features), projected onto the bounds; P = 1 without one.
    /// The design for `features` of `scenario`, inside `bounds`, and where it came from.
    pub fn predict(
        &mut self,
        scenario: Scenario,
        features: &[f64],
        bounds: &DesignBounds,
    ) -> ([f64; NUM_PARAMS], PredictionSource) {
        let (p, source, _) = self.predict_with_spread(scenario, features, bounds);
        (p, source)
    }

    // one forward per ensemble member (about 1 µs each): cheap enough for every task change.
    /// [`Predictor::predict`] and the ensemble's spread around the design (standard deviation
    /// over its members, per component): `Some` only for a network with several members.
    pub fn predict_with_spread(
        &mut self,
        scenario: Scenario,
        features: &[f64],
        bounds: &DesignBounds,
    ) -> (
        [f64; NUM_PARAMS],
        PredictionSource,
        Option<[f64; NUM_PARAMS]>,
    ) {
        match self.net(scenario) {
            Ok(net) => match net.predict_with_spread(features) {
                Ok((p, spread)) => (
                    clamp(p, bounds),
                    PredictionSource::Network,
                    (net.num_members() > 1).then_some(spread),
                ),
                Err(e) => (
                    clamp([1.0; NUM_PARAMS], bounds),
                    PredictionSource::Unit(format!("the network failed ({e})")),
                    None,
                ),
            },
            Err(reason) => (
                clamp([1.0; NUM_PARAMS], bounds),
                PredictionSource::Unit(reason.clone()),
                None,
            ),
        }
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
    fn each_scenario_uses_its_bundled_model_or_starts_from_one_and_says_so() {
        let mut predictor = Predictor::new();
        for s in Scenario::ALL {
            let bounds = DesignBounds::default();
            let (p, source) = predictor.predict(s, &s.default_task(), &bounds);
            match bundled_model(s) {
                Some(net) => {
                    let expected = net.unwrap().predict(&s.default_task()).unwrap();
                    assert_eq!(source, PredictionSource::Network, "{s}");
                    assert_eq!(p, clamp(expected, &bounds), "{s}");
                }
                None => {
                    assert_eq!(p, [1.0; NUM_PARAMS], "{s}");
                    assert_eq!(
                        source.message(),
                        "no trained model for this scenario: starting from P = 1"
                    );
                }
            }
        }
    }

    #[test]
    fn a_network_predicts_the_design_inside_the_bounds() {
        let s = Scenario::FlipBox;
        let b = DesignBounds::uniform(0.5, 3.0);
        let mut net = MorphNet::new(s, b, &[8], 7).unwrap();
        // a last layer with large biases pushes the prediction away from P = 1.
        if let Some(last) = net.mlp.layers.last_mut() {
            for (i, v) in last.bias.iter_mut().enumerate() {
                *v = if i % 2 == 0 { 3.0 } else { -3.0 };
            }
        }
        let expected = net.predict(&s.default_task()).unwrap();
        let mut predictor = Predictor::new().with_model(net);
        let (p, source) = predictor.predict(s, &s.default_task(), &b);
        assert_eq!(source, PredictionSource::Network);
        assert_eq!(p, expected);
        assert!(p[0] > 1.5 && p[1] < 1.0, "{p:?}");
        // a bad feature vector falls back to P = 1 and says why.
        let (p, source) = predictor.predict(s, &[1.0], &b);
        assert_eq!(p, [1.0; NUM_PARAMS]);
        assert!(
            source.message().starts_with("the network failed"),
            "{}",
            source.message()
        );
    }

    #[test]
    fn an_ensemble_predicts_its_mean_with_a_spread_and_a_single_network_without() {
        let s = Scenario::FlipBox;
        let b = DesignBounds::uniform(0.5, 3.0);
        let single = MorphNet::new(s, b, &[8], 7).unwrap();
        let mut ens = single.clone();
        ens.others.push(MorphNet::new(s, b, &[8], 8).unwrap().mlp);
        ens.others.push(MorphNet::new(s, b, &[8], 9).unwrap().mlp);
        let f = s.default_task();
        let (mean, spread) = ens.predict_spread(&f).unwrap();
        let (p, source, sd) = Predictor::new()
            .with_model(ens)
            .predict_with_spread(s, &f, &b);
        assert_eq!(source, PredictionSource::Network);
        assert_eq!(p, mean);
        assert_eq!(sd, Some(spread));
        assert!(spread.iter().any(|v| *v > 0.0), "{spread:?}");
        let (_, _, sd) = Predictor::new()
            .with_model(single)
            .predict_with_spread(s, &f, &b);
        assert_eq!(sd, None);
    }

    #[test]
    fn clamp_keeps_a_design_inside_the_bounds() {
        let b = DesignBounds::uniform(0.5, 3.0);
        let p = clamp([0.1, 5.0, f64::NAN, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0], &b);
        assert_eq!(p, [0.5, 3.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0]);
    }
}
