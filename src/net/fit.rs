//! Offline fitting of the task-to-morphology ensemble (docs/mapping.md): every member regresses
//! the clipped logit of the target morphology, `z* = logit(clip((P − lo)/(hi − lo), ε, 1 − ε))`,
//! with Adam on minibatches, holds out its own random share of the experiences and stops early
//! on the held-out loss (the weights of the best held-out epoch are kept). Members differ by
//! their initial weights, their split and their minibatch order; they are fitted in parallel and
//! the result does not depend on the thread count.

use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::error::NetError;
use super::mlp::Mlp;
use super::morph_net::MorphNet;
use crate::morph::NUM_PARAMS;

/// Settings of an offline fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitOptions {
    /// Adam step size.
    pub lr: f64,
    /// Minibatch size.
    pub batch: usize,
    /// Epoch cap.
    pub max_epochs: usize,
    /// Stop after this many epochs without a better held-out loss.
    pub patience: usize,
    /// Share of the experiences each member holds out (at least one when it holds out any).
    pub holdout: f64,
    /// Targets are clipped to `[ε, 1 − ε]` of the bounds before the logit.
    pub clip: f64,
    /// L2 weight decay (added to the gradient, as SGD's).
    pub weight_decay: f64,
}

impl Default for FitOptions {
    // the final refit of the scale recipe (docs/mapping.md has the validation numbers).
    fn default() -> Self {
        Self {
            lr: 3e-3,
            batch: 32,
            max_epochs: 1500,
            patience: 100,
            holdout: 0.2,
            clip: 0.02,
            weight_decay: 1e-4,
        }
    }
}

impl FitOptions {
    /// Checks every setting; the message names it.
    pub fn check(&self) -> Result<(), NetError> {
        let bad = |m: String| Err(NetError::Invalid(m));
        if !(self.lr.is_finite() && self.lr > 0.0) {
            return bad(format!("fit lr = {} must be a positive number", self.lr));
        }
        if self.batch == 0 || self.max_epochs == 0 {
            return bad("fit batch and max_epochs must be at least 1".into());
        }
        if !(0.0..0.9).contains(&self.holdout) {
            return bad(format!("holdout = {} must lie in [0, 0.9)", self.holdout));
        }
        if !(self.clip > 0.0 && self.clip < 0.5) {
            return bad(format!("clip = {} must lie in (0, 0.5)", self.clip));
        }
        if !(self.weight_decay.is_finite() && self.weight_decay >= 0.0) {
            return bad(format!(
                "fit weight decay = {} must be >= 0",
                self.weight_decay
            ));
        }
        Ok(())
    }
}

/// How one member's fit went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberFit {
    /// Epochs run.
    pub epochs: usize,
    /// The epoch whose weights were kept (0: the initial weights).
    pub best_epoch: usize,
    /// Experiences trained on.
    pub train: usize,
    /// Experiences held out.
    pub held_out: usize,
    /// MSE in P of the kept weights on the held-out experiences (`None` when none are held out).
    pub holdout_mse: Option<f64>,
    /// MSE in P of the kept weights on the training experiences.
    pub train_mse: f64,
}

/// One training pair: task features and the morphology they should map to.
#[derive(Clone, Debug, PartialEq)]
pub struct FitPair<'a> {
    /// Task features.
    pub features: &'a [f64],
    /// Target morphology P.
    pub morph: &'a [f64; NUM_PARAMS],
}

// the clipped-logit target of a morphology, z*_i = logit(clip((P_i − lo_i)/(hi_i − lo_i))).
fn logit_target(net: &MorphNet, p: &[f64; NUM_PARAMS], clip: f64) -> DVector<f64> {
    DVector::from_fn(NUM_PARAMS, |i, _| {
        let (lo, hi) = (net.bounds.lower[i], net.bounds.upper[i]);
        let u = ((p[i] - lo) / (hi - lo)).clamp(clip, 1.0 - clip);
        (u / (1.0 - u)).ln()
    })
}

// Adam's moments over a flat parameter vector.
struct Adam {
    m: Vec<f64>,
    v: Vec<f64>,
    t: i32,
}

impl Adam {
    // θ ← θ − lr m̂ / (√v̂ + 1e-8), m, v the bias-corrected moments (Kingma & Ba 2015, Alg. 1).
    fn step(&mut self, theta: &mut [f64], grad: &[f64], lr: f64) {
        const B1: f64 = 0.9;
        const B2: f64 = 0.999;
        self.t += 1;
        let (c1, c2) = (1.0 - B1.powi(self.t), 1.0 - B2.powi(self.t));
        for k in 0..theta.len() {
            self.m[k] = B1 * self.m[k] + (1.0 - B1) * grad[k];
            self.v[k] = B2 * self.v[k] + (1.0 - B2) * grad[k] * grad[k];
            theta[k] -= lr * (self.m[k] / c1) / ((self.v[k] / c2).sqrt() + 1e-8);
        }
    }
}

// mean over `idx` of (1/9) Σ (z − z*)², the fitted loss.
fn logit_loss(mlp: &Mlp, x: &[DVector<f64>], z: &[DVector<f64>], idx: &[usize]) -> f64 {
    let mut s = 0.0;
    for &k in idx {
        let out = mlp.forward(&x[k]);
        s += (out.output() - &z[k]).norm_squared() / NUM_PARAMS as f64;
    }
    s / idx.len().max(1) as f64
}

// the P-space MSE of a single member on `idx`.
fn member_mse(net: &MorphNet, mlp: &Mlp, pairs: &[FitPair<'_>], idx: &[usize]) -> f64 {
    if idx.is_empty() {
        return f64::NAN;
    }
    let mut single = net.clone();
    single.mlp = mlp.clone();
    single.others.clear();
    let mut s = 0.0;
    for &k in idx {
        let p = single
            .predict(pairs[k].features)
            .unwrap_or([f64::NAN; NUM_PARAMS]);
        s += p
            .iter()
            .zip(pairs[k].morph)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / NUM_PARAMS as f64;
    }
    s / idx.len() as f64
}

// fits one member from `start` on the pairs, its split and order drawn from `seed`.
fn fit_member(
    net: &MorphNet,
    start: Mlp,
    pairs: &[FitPair<'_>],
    x: &[DVector<f64>],
    z: &[DVector<f64>],
    options: &FitOptions,
    seed: u64,
) -> (Mlp, MemberFit) {
    let n = pairs.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let order = rand::seq::index::sample(&mut rng, n, n).into_vec();
    let n_hold = if n >= 5 && options.holdout > 0.0 {
        ((options.holdout * n as f64).round() as usize).clamp(1, n - 1)
    } else {
        0
    };
    let (hold, train) = order.split_at(n_hold);
    let (hold, mut train) = (hold.to_vec(), train.to_vec());
    let mut mlp = start;
    let mut theta = mlp.params();
    let mut adam = Adam {
        m: vec![0.0; theta.len()],
        v: vec![0.0; theta.len()],
        t: 0,
    };
    // the held-out loss (the training loss when nothing is held out).
    let watched = if hold.is_empty() {
        train.clone()
    } else {
        hold.clone()
    };
    let monitor = |m: &Mlp| logit_loss(m, x, z, &watched);
    let (mut best, mut best_epoch, mut best_theta) = (monitor(&mlp), 0, theta.clone());
    let mut epochs = 0;
    for epoch in 1..=options.max_epochs {
        epochs = epoch;
        // a seeded shuffle of the training indices (Fisher–Yates over the member's generator).
        let perm = rand::seq::index::sample(&mut rng, train.len(), train.len()).into_vec();
        train = perm.iter().map(|&k| train[k]).collect();
        for chunk in train.chunks(options.batch) {
            let mut grad = mlp.zeros_like();
            let w = 2.0 / (NUM_PARAMS as f64 * chunk.len() as f64);
            for &k in chunk {
                let acts = mlp.forward(&x[k]);
                let dz = (acts.output() - &z[k]) * w;
                grad.add_scaled(&mlp.backward(&acts, &dz), 1.0);
            }
            let mut g = grad.params();
            for (gk, tk) in g.iter_mut().zip(&theta) {
                *gk += options.weight_decay * tk;
            }
            adam.step(&mut theta, &g, options.lr);
            mlp.set_params(&theta).expect("same shape");
        }
        let loss = monitor(&mlp);
        if loss < best {
            (best, best_epoch, best_theta) = (loss, epoch, theta.clone());
        } else if !hold.is_empty() && epoch - best_epoch >= options.patience {
            break;
        }
    }
    mlp.set_params(&best_theta).expect("same shape");
    let fit = MemberFit {
        epochs,
        best_epoch,
        train: train.len(),
        held_out: hold.len(),
        holdout_mse: (!hold.is_empty()).then(|| member_mse(net, &mlp, pairs, &hold)),
        train_mse: member_mse(net, &mlp, pairs, &train),
    };
    (mlp, fit)
}

/// Fits an ensemble of networks of `net`'s shape on `pairs`, one per seed of `member_seeds` (the
/// caller derives them: `train::member_seeds`). With `warm`, member k starts from `net`'s member
/// k (when it has one); otherwise from fresh weights drawn from its seed (the last layer as
/// [`MorphNet::new`] sets it: P ≈ 1); its split and minibatch order are drawn from its seed too.
/// Returns the fitted network (its provenance kept) and a report per member. With no pairs, `net`
/// is returned unchanged.
pub fn fit_ensemble(
    net: &MorphNet,
    pairs: &[FitPair<'_>],
    member_seeds: &[u64],
    warm: bool,
    options: &FitOptions,
) -> Result<(MorphNet, Vec<MemberFit>), NetError> {
    options.check()?;
    if member_seeds.is_empty() {
        return Err(NetError::Invalid(
            "an ensemble needs at least 1 member".into(),
        ));
    }
    if pairs.is_empty() {
        return Ok((net.clone(), Vec::new()));
    }
    let x = pairs
        .iter()
        .map(|p| net.normalize(p.features))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(p) = pairs
        .iter()
        .find(|p| p.morph.iter().any(|v| !v.is_finite()))
    {
        return Err(NetError::Input(format!(
            "a fit target {:?} is not finite",
            p.morph
        )));
    }
    let z: Vec<DVector<f64>> = pairs
        .iter()
        .map(|p| logit_target(net, p.morph, options.clip))
        .collect();
    let current: Vec<&Mlp> = net.members().collect();
    let starts = member_seeds
        .iter()
        .enumerate()
        .map(|(k, &member_seed)| match current.get(k) {
            Some(m) if warm => Ok(((*m).clone(), member_seed)),
            _ => {
                let fresh = MorphNet::new(net.scenario, net.bounds, &net.hidden(), member_seed)?;
                Ok((fresh.mlp, member_seed))
            }
        })
        .collect::<Result<Vec<_>, NetError>>()?;
    let fitted: Vec<(Mlp, MemberFit)> = starts
        .into_par_iter()
        .map(|(start, s)| fit_member(net, start, pairs, &x, &z, options, s ^ 0x5EED))
        .collect();
    let mut out = net.clone();
    let mut it = fitted.into_iter();
    let (first, first_fit) = it.next().expect("at least one member");
    out.mlp = first;
    let mut reports = vec![first_fit];
    out.others.clear();
    for (m, f) in it {
        out.others.push(m);
        reports.push(f);
    }
    Ok((out, reports))
}
