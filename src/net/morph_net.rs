//! The task-to-morphology network of Task2Morph (docs/scenarios.md §9): task features,
//! normalised by the scenario's feature ranges, go through an MLP whose outputs are mapped into
//! the scenario's morphology bounds by a sigmoid, so every prediction is a valid morphology P.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::error::NetError;
use super::mlp::{Activations, Mlp};
use crate::morph::{DesignBounds, NUM_PARAMS};
use crate::task::Scenario;

/// Hidden layer sizes of the paper's network (`n_in -> 32 -> 32 -> 9`).
pub const DEFAULT_HIDDEN: [usize; 2] = [32, 32];

/// How a network was made: written into its model file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The command line that made it (e.g. `task2morph train --scenario flip-box …`).
    pub command: String,
    /// The training seed.
    pub seed: u64,
    /// Number of training tasks.
    pub tasks: usize,
    /// The training update rule (`regress`, `envelope`, `both`; `untrained` for a fresh net).
    pub update: String,
    /// The task2morph version that made it.
    pub project_version: String,
    /// The training logs a refit fitted it on (`refit --from`): each log's absolute path and
    /// content hash, as `PATH (fnv1a64:…)`; empty for a model `train` wrote.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub logs: Vec<String>,
    /// The model an objective-recipe training started from (`train --warm-start`): its file (or
    /// `bundled:NAME`) and the content hash of its model text, as `NAME (fnv1a64:…)`; absent
    /// for the other recipes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<String>,
}

/// The network's prediction with what its gradient needs.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// The predicted morphology P (inside the bounds).
    pub morph: [f64; NUM_PARAMS],
    /// The MLP's forward pass (on the normalised features).
    pub acts: Activations,
    /// σ(z) of every output.
    pub sigmoid: [f64; NUM_PARAMS],
}

/// The Task2Morph mapping for one scenario: features -> P.
#[derive(Clone, Debug, PartialEq)]
pub struct MorphNet {
    /// The scenario it maps tasks of.
    pub scenario: Scenario,
    /// Feature ranges `[lo, hi]` used to normalise the inputs to [−1, 1] (the scenario's).
    pub feature_ranges: Vec<(f64, f64)>,
    /// Bounds the outputs are mapped into.
    pub bounds: DesignBounds,
    /// The MLP (normalised features -> pre-sigmoid outputs): the ensemble's first member, the
    /// one online training steps ([`MorphNet::forward`] and its gradients use it alone).
    pub mlp: Mlp,
    /// The ensemble's other members (empty for a single network); a prediction is the mean of
    /// every member's P, their spread the mapping's own uncertainty (docs/mapping.md).
    pub others: Vec<Mlp>,
    /// How it was made.
    pub provenance: Provenance,
}

// σ(z) = 1 / (1 + e^-z).
fn sigmoid(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

impl MorphNet {
    /// A fresh network for `scenario` with hidden sizes `hidden`, initialised from `seed`. The
    /// last layer starts small (weights × 0.1) with its biases at σ⁻¹ of P = 1, so an untrained
    /// network predicts about P = 1, DiffHand's start.
    pub fn new(
        scenario: Scenario,
        bounds: DesignBounds,
        hidden: &[usize],
        seed: u64,
    ) -> Result<MorphNet, NetError> {
        let feats = scenario.features();
        let mut sizes = vec![feats.len()];
        sizes.extend_from_slice(hidden);
        sizes.push(NUM_PARAMS);
        let mut mlp = Mlp::new(&sizes, seed)?;
        for i in 0..NUM_PARAMS {
            let (lo, hi) = (bounds.lower[i], bounds.upper[i]);
            if lo >= hi || !lo.is_finite() || !hi.is_finite() {
                return Err(NetError::Invalid(format!(
                    "morphology bounds of P{i} [{lo}, {hi}] are not an interval"
                )));
            }
        }
        if let Some(last) = mlp.layers.last_mut() {
            last.weight *= 0.1;
            for (i, b) in last.bias.iter_mut().enumerate() {
                let (lo, hi) = (bounds.lower[i], bounds.upper[i]);
                let s = ((1.0 - lo) / (hi - lo)).clamp(0.01, 0.99);
                *b = (s / (1.0 - s)).ln();
            }
        }
        Ok(MorphNet {
            scenario,
            feature_ranges: feats.iter().map(|f| f.range).collect(),
            bounds,
            mlp,
            others: Vec::new(),
            provenance: Provenance {
                update: "untrained".into(),
                seed,
                project_version: env!("CARGO_PKG_VERSION").into(),
                ..Provenance::default()
            },
        })
    }

    /// Hidden layer sizes.
    pub fn hidden(&self) -> Vec<usize> {
        let s = self.mlp.sizes();
        s[1..s.len() - 1].to_vec()
    }

    // x̂ = 2 (x − lo) / (hi − lo) − 1.
    /// The features normalised to [−1, 1] over the feature ranges (values outside the ranges
    /// extrapolate linearly); errors on a wrong length or a non-finite value.
    pub fn normalize(&self, features: &[f64]) -> Result<DVector<f64>, NetError> {
        if features.len() != self.feature_ranges.len() {
            return Err(NetError::Input(format!(
                "{} takes {} task features, got {}",
                self.scenario,
                self.feature_ranges.len(),
                features.len()
            )));
        }
        if let Some((i, v)) = features.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(NetError::Input(format!(
                "feature {} = {v} is not a finite number",
                self.scenario.features()[i].name
            )));
        }
        Ok(DVector::from_iterator(
            features.len(),
            features
                .iter()
                .zip(&self.feature_ranges)
                .map(|(x, (lo, hi))| 2.0 * (x - lo) / (hi - lo) - 1.0),
        ))
    }

    // P_i = lo_i + (hi_i − lo_i) σ(z_i), z = MLP(x̂).
    /// The prediction for `features` with the forward pass kept for gradients.
    pub fn forward(&self, features: &[f64]) -> Result<Prediction, NetError> {
        let x = self.normalize(features)?;
        let acts = self.mlp.forward(&x);
        let z = acts.output();
        let mut morph = [0.0; NUM_PARAMS];
        let mut sig = [0.0; NUM_PARAMS];
        for i in 0..NUM_PARAMS {
            let s = sigmoid(z[i]);
            sig[i] = s;
            let (lo, hi) = (self.bounds.lower[i], self.bounds.upper[i]);
            // Clamped so that round-off never leaves the bounds.
            morph[i] = (lo + (hi - lo) * s).clamp(lo, hi);
        }
        Ok(Prediction {
            morph,
            acts,
            sigmoid: sig,
        })
    }

    /// Every member of the ensemble, [`MorphNet::mlp`] first.
    pub fn members(&self) -> impl Iterator<Item = &Mlp> {
        std::iter::once(&self.mlp).chain(&self.others)
    }

    /// Number of ensemble members (1 for a single network).
    pub fn num_members(&self) -> usize {
        1 + self.others.len()
    }

    // P_i of one member's pre-sigmoid outputs z.
    fn morph_of(&self, z: &DVector<f64>) -> [f64; NUM_PARAMS] {
        std::array::from_fn(|i| {
            let (lo, hi) = (self.bounds.lower[i], self.bounds.upper[i]);
            (lo + (hi - lo) * sigmoid(z[i])).clamp(lo, hi)
        })
    }

    // P̄ = (1/K) Σ_k P_k, s_i = √((1/K) Σ_k (P_k,i − P̄_i)²) over the K members.
    /// The ensemble's mean prediction for `features` and the spread (standard deviation over
    /// members, zero for a single network) of every component.
    pub fn predict_spread(
        &self,
        features: &[f64],
    ) -> Result<([f64; NUM_PARAMS], [f64; NUM_PARAMS]), NetError> {
        let x = self.normalize(features)?;
        let k = self.num_members() as f64;
        let mut sum = [0.0; NUM_PARAMS];
        let mut sq = [0.0; NUM_PARAMS];
        for m in self.members() {
            let p = self.morph_of(m.forward(&x).output());
            for i in 0..NUM_PARAMS {
                sum[i] += p[i];
                sq[i] += p[i] * p[i];
            }
        }
        let mean: [f64; NUM_PARAMS] =
            std::array::from_fn(|i| (sum[i] / k).clamp(self.bounds.lower[i], self.bounds.upper[i]));
        let spread = std::array::from_fn(|i| (sq[i] / k - (sum[i] / k).powi(2)).max(0.0).sqrt());
        Ok((mean, spread))
    }

    /// The prediction for `features` and its spread over the ensemble's members: exactly
    /// [`MorphNet::predict`] and zeros for a single network, [`MorphNet::predict_spread`]
    /// otherwise.
    pub fn predict_with_spread(
        &self,
        features: &[f64],
    ) -> Result<([f64; NUM_PARAMS], [f64; NUM_PARAMS]), NetError> {
        if self.num_members() == 1 {
            Ok((self.predict(features)?, [0.0; NUM_PARAMS]))
        } else {
            self.predict_spread(features)
        }
    }

    /// The predicted morphology P for `features` (the ensemble's mean), always inside
    /// [`MorphNet::bounds`].
    pub fn predict(&self, features: &[f64]) -> Result<[f64; NUM_PARAMS], NetError> {
        if self.others.is_empty() {
            return Ok(self.forward(features)?.morph);
        }
        Ok(self.predict_spread(features)?.0)
    }

    // dL/dθ = (∂P/∂θ)ᵀ dL/dP with ∂P_i/∂z_i = (hi − lo) σ (1 − σ).
    /// The vector–Jacobian product `(∂P/∂θ)ᵀ dl_dp` for a prediction: the gradient of any loss
    /// of P with respect to the weights, given its gradient `dl_dp`.
    pub fn vjp(&self, pred: &Prediction, dl_dp: &[f64; NUM_PARAMS]) -> Mlp {
        let dz = DVector::from_fn(NUM_PARAMS, |i, _| {
            let s = pred.sigmoid[i];
            dl_dp[i] * (self.bounds.upper[i] - self.bounds.lower[i]) * s * (1.0 - s)
        });
        self.mlp.backward(&pred.acts, &dz)
    }

    // MSE = (1/9) Σ_i (P_i − t_i)², dMSE/dP = 2 (P − t) / 9.
    /// The regression loss `MSE(net(features), target)` and its gradient with respect to the
    /// weights.
    pub fn mse_and_grad(
        &self,
        features: &[f64],
        target: &[f64; NUM_PARAMS],
    ) -> Result<(f64, Mlp), NetError> {
        let pred = self.forward(features)?;
        let n = NUM_PARAMS as f64;
        let mut d = [0.0; NUM_PARAMS];
        let mut mse = 0.0;
        for i in 0..NUM_PARAMS {
            let e = pred.morph[i] - target[i];
            mse += e * e / n;
            d[i] = 2.0 * e / n;
        }
        Ok((mse, self.vjp(&pred, &d)))
    }

    // θ ← θ − lr (g + λ θ) (torch.optim.SGD with weight_decay λ, no momentum).
    /// One plain SGD step with weight decay on the gradient `grad`.
    pub fn sgd_step(&mut self, grad: &Mlp, lr: f64, weight_decay: f64) {
        if weight_decay != 0.0 {
            let decay = self.mlp.clone();
            self.mlp.add_scaled(&decay, -lr * weight_decay);
        }
        self.mlp.add_scaled(grad, -lr);
    }
}
