//! A small multilayer perceptron on nalgebra: dense layers with ReLU between them and a linear
//! last layer, with a hand-written forward and backward pass (checked against central finite
//! differences in the tests).

use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::NetError;

/// One dense layer `y = W x + b`.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Weights, `(n_out, n_in)`.
    pub weight: DMatrix<f64>,
    /// Biases, `(n_out,)`.
    pub bias: DVector<f64>,
}

/// An MLP `n_in -> h_1 -> … -> n_out`: ReLU after every layer but the last.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    /// The layers, input side first.
    pub layers: Vec<Layer>,
}

/// The values a forward pass keeps for its backward pass: the input of every layer.
#[derive(Clone, Debug)]
pub struct Activations {
    /// `inputs[l]` is the input of layer `l` (after the previous ReLU); the last entry is the
    /// network's (linear) output.
    pub inputs: Vec<DVector<f64>>,
}

impl Activations {
    /// The network output.
    pub fn output(&self) -> &DVector<f64> {
        self.inputs.last().expect("a forward pass has an output")
    }
}

impl Mlp {
    // torch's default init: W, b ~ U(-1/sqrt(n_in), 1/sqrt(n_in)), drawn layer by layer.
    /// A network of layer sizes `sizes = [n_in, h_1, …, n_out]`, initialised as torch's
    /// `nn.Linear` does (uniform in ±1/√n_in) from a ChaCha8 generator seeded with `seed`.
    pub fn new(sizes: &[usize], seed: u64) -> Result<Mlp, NetError> {
        if sizes.len() < 2 || sizes.contains(&0) {
            return Err(NetError::Invalid(format!(
                "layer sizes {sizes:?}: need at least an input and an output size, none zero"
            )));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let layers = sizes
            .windows(2)
            .map(|w| {
                let (n_in, n_out) = (w[0], w[1]);
                let k = 1.0 / (n_in as f64).sqrt();
                let weight = DMatrix::from_fn(n_out, n_in, |_, _| rng.random_range(-k..k));
                let bias = DVector::from_fn(n_out, |_, _| rng.random_range(-k..k));
                Layer { weight, bias }
            })
            .collect();
        Ok(Mlp { layers })
    }

    /// Layer sizes `[n_in, h_1, …, n_out]`.
    pub fn sizes(&self) -> Vec<usize> {
        let mut s = vec![self.layers.first().map_or(0, |l| l.weight.ncols())];
        s.extend(self.layers.iter().map(|l| l.weight.nrows()));
        s
    }

    /// Number of inputs.
    pub fn n_in(&self) -> usize {
        self.layers.first().map_or(0, |l| l.weight.ncols())
    }

    /// Number of outputs.
    pub fn n_out(&self) -> usize {
        self.layers.last().map_or(0, |l| l.weight.nrows())
    }

    /// Number of trainable parameters (weights and biases).
    pub fn num_params(&self) -> usize {
        self.layers
            .iter()
            .map(|l| l.weight.len() + l.bias.len())
            .sum()
    }

    // z_{l+1} = relu(W_l z_l + b_l), the last layer linear.
    /// The forward pass, keeping every layer's input for [`Mlp::backward`].
    pub fn forward(&self, x: &DVector<f64>) -> Activations {
        let mut inputs = Vec::with_capacity(self.layers.len() + 1);
        inputs.push(x.clone());
        let last = self.layers.len() - 1;
        for (l, layer) in self.layers.iter().enumerate() {
            let mut y = &layer.weight * &inputs[l] + &layer.bias;
            if l < last {
                y.apply(|v| *v = v.max(0.0));
            }
            inputs.push(y);
        }
        Activations { inputs }
    }

    // dL/dW_l = δ_l z_lᵀ, dL/db_l = δ_l, δ_{l-1} = (W_lᵀ δ_l) ⊙ [z_l > 0] (reverse mode).
    /// The gradient of a scalar loss with respect to every parameter, given the forward pass
    /// `acts` and `dl_dout = ∂L/∂output`; returned as a network of the same shape.
    pub fn backward(&self, acts: &Activations, dl_dout: &DVector<f64>) -> Mlp {
        let mut grads: Vec<Layer> = Vec::with_capacity(self.layers.len());
        let mut delta = dl_dout.clone();
        for (l, layer) in self.layers.iter().enumerate().rev() {
            let z = &acts.inputs[l];
            grads.push(Layer {
                weight: &delta * z.transpose(),
                bias: delta.clone(),
            });
            if l > 0 {
                let mut back = layer.weight.tr_mul(&delta);
                for (b, zi) in back.iter_mut().zip(z.iter()) {
                    if *zi <= 0.0 {
                        *b = 0.0;
                    }
                }
                delta = back;
            }
        }
        grads.reverse();
        Mlp { layers: grads }
    }

    /// A network of the same shape with every parameter zero (a gradient accumulator).
    pub fn zeros_like(&self) -> Mlp {
        Mlp {
            layers: self
                .layers
                .iter()
                .map(|l| Layer {
                    weight: DMatrix::zeros(l.weight.nrows(), l.weight.ncols()),
                    bias: DVector::zeros(l.bias.len()),
                })
                .collect(),
        }
    }

    /// `self += scale · other` (same shapes).
    pub fn add_scaled(&mut self, other: &Mlp, scale: f64) {
        for (a, b) in self.layers.iter_mut().zip(&other.layers) {
            a.weight.zip_apply(&b.weight, |x, y| *x += scale * y);
            a.bias.zip_apply(&b.bias, |x, y| *x += scale * y);
        }
    }

    /// Every parameter, layer by layer (weights column-major, then biases).
    pub fn params(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.num_params());
        for l in &self.layers {
            out.extend(l.weight.iter());
            out.extend(l.bias.iter());
        }
        out
    }

    /// Sets every parameter from `params` (the order of [`Mlp::params`]).
    pub fn set_params(&mut self, params: &[f64]) -> Result<(), NetError> {
        if params.len() != self.num_params() {
            return Err(NetError::Invalid(format!(
                "expected {} parameters, got {}",
                self.num_params(),
                params.len()
            )));
        }
        let mut it = params.iter();
        for l in &mut self.layers {
            for (w, p) in l.weight.iter_mut().zip(&mut it) {
                *w = *p;
            }
            for (b, p) in l.bias.iter_mut().zip(&mut it) {
                *b = *p;
            }
        }
        Ok(())
    }

    /// Checks that consecutive layers fit and every parameter is finite; the message names the
    /// layer.
    pub fn check(&self) -> Result<(), String> {
        if self.layers.is_empty() {
            return Err("the network has no layers".into());
        }
        for (l, layer) in self.layers.iter().enumerate() {
            if layer.bias.len() != layer.weight.nrows() {
                return Err(format!(
                    "layer {l}: {} biases for {} outputs",
                    layer.bias.len(),
                    layer.weight.nrows()
                ));
            }
            if l > 0 && layer.weight.ncols() != self.layers[l - 1].weight.nrows() {
                return Err(format!(
                    "layer {l} takes {} inputs but layer {} gives {}",
                    layer.weight.ncols(),
                    l - 1,
                    self.layers[l - 1].weight.nrows()
                ));
            }
            if let Some(v) = layer
                .weight
                .iter()
                .chain(layer.bias.iter())
                .find(|v| !v.is_finite())
            {
                return Err(format!("layer {l} holds a non-finite parameter {v}"));
            }
        }
        Ok(())
    }
}
