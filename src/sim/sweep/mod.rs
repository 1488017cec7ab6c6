//! The reverse design sweep (docs/simulator.md §4, "The reverse design sweep"; §9 decision 14):
//! in the backward pass, once a stage's `λ` is known, the vector-Jacobian product
//! `λᵀ ∂r/∂Prep` of the `f64` residual with respect to the design's prepared values
//! ([`Prepared`]) by hand-written reverse-mode differentiation of the kinematics, contacts and
//! RNEA, accumulated over the rollout in one [`PreparedBar`] and contracted once with the
//! tangents of `Prepared<Dual<K>>`: `dL/dP = Σ_fields P̄rep · dPrep/dP`. It replaces the tape's
//! `Dual<K>` design pass (kept as the reference behind
//! [`DesignDerivatives::Dual`](crate::sim::rollout::DesignDerivatives)).

mod bar;
mod contact;
mod kinematics;
mod prepared_bar;
mod rnea;
#[cfg(test)]
mod tests;
mod workspace_bar;

pub(crate) use prepared_bar::PreparedBar;

use workspace_bar::WorkspaceBar;

use super::data::{Prepared, Workspace};
use super::dynamics::{EvalFlags, residual};
use super::kinematics::kinematics as forward_kinematics;
use super::model::Model;
use super::scalar::Dual;

/// A stage's root: the state the residual was solved at.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct StageRoot {
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities of the stage's velocity formula.
    pub qd: Vec<f64>,
    /// Accelerations `(q − s1)/(c h²)`.
    pub acc: Vec<f64>,
    /// Generalized motor forces of the step.
    pub tau_motor: Vec<f64>,
}

/// Scratch of the sweep, reused between stages.
#[derive(Default)]
pub(crate) struct SweepScratch {
    ws: Workspace<f64>,
    bar: WorkspaceBar,
    out: Vec<f64>,
}

/// Adds to `adj` the adjoint of `seedᵀ r(root) + Σ_k var_seed_kᵀ var_k(root.q)` with respect to
/// the prepared values `prep`: the residual's reverse when `seed` is given (the RNEA, gravity and
/// contacts reversed), the variables' always when `var_seed` is given, then the kinematics'.
pub(crate) fn sweep_stage(
    model: &Model,
    prep: &Prepared<f64>,
    root: &StageRoot,
    seed: Option<&[f64]>,
    var_seed: Option<&[[f64; 3]]>,
    scratch: &mut SweepScratch,
    adj: &mut PreparedBar,
) {
    let SweepScratch { ws, bar, out } = scratch;
    match seed {
        Some(lam) => {
            out.resize(model.ndof, 0.0);
            residual(
                model,
                prep,
                &root.q,
                &root.qd,
                &root.acc,
                &root.tau_motor,
                EvalFlags::ALL,
                ws,
                out,
                None,
            );
            bar.reset(prep.ngroups(), model.ndof);
            rnea::backward_pass_bar(model, prep, ws, lam, bar);
            rnea::forward_pass_bar(model, prep, ws, &root.acc, bar, adj);
            rnea::gravity_bar(model, prep, ws, bar, adj);
            contact::contacts_bar(model, prep, ws, bar, adj);
        }
        None => {
            forward_kinematics(model, prep, &root.q, &root.qd, ws);
            bar.reset(prep.ngroups(), model.ndof);
        }
    }
    if let Some(vs) = var_seed {
        kinematics::variables_bar(model, prep, ws, vs, bar, adj);
    }
    kinematics::kinematics_bar(model, prep, ws, &root.q, &root.qd, bar, adj);
    if bar.states
        && let Some(lam) = seed
    {
        rnea::damping_bar(model, prep, lam, bar);
    }
}

/// The sweep of one rollout's backward pass: the prepared adjoint accumulated stage by stage,
/// contracted once at the end.
pub(crate) struct RolloutSweep<'a> {
    model: &'a Model,
    prep: &'a Prepared<f64>,
    adj: PreparedBar,
    scratch: SweepScratch,
    neg: Vec<f64>,
}

impl<'a> RolloutSweep<'a> {
    /// A zero adjoint for `model` at the prepared design `prep`.
    pub(super) fn new(model: &'a Model, prep: &'a Prepared<f64>) -> Self {
        Self {
            model,
            prep,
            adj: PreparedBar::zeros(prep),
            scratch: SweepScratch::default(),
            neg: Vec::new(),
        }
    }

    /// Adds a stage's `−λᵀ ∂r/∂Prep` (`P̄ −= (∂r/∂P)ᵀ λ`) and, for a stage ending a step with
    /// loss partials `var_seed` of its variables, `var_seedᵀ ∂var/∂Prep`.
    pub(super) fn stage(&mut self, root: &StageRoot, lam: &[f64], var_seed: Option<&[[f64; 3]]>) {
        self.neg.clear();
        self.neg.extend(lam.iter().map(|l| -l));
        let Self {
            model,
            prep,
            adj,
            scratch,
            neg,
        } = self;
        sweep_stage(model, prep, root, Some(neg), var_seed, scratch, adj);
    }

    /// Adds `var_seedᵀ ∂var/∂Prep` of the variables at the initial positions `q0`.
    pub(super) fn initial(&mut self, q0: &[f64], var_seed: &[[f64; 3]]) {
        let root = StageRoot {
            q: q0.to_vec(),
            qd: vec![0.0; q0.len()],
            ..StageRoot::default()
        };
        let Self {
            model,
            prep,
            adj,
            scratch,
            ..
        } = self;
        sweep_stage(model, prep, &root, None, Some(var_seed), scratch, adj);
    }

    /// The design gradient `Σ_fields P̄rep · dPrep/dP` along the tangents of `prep_k`.
    pub(super) fn finish<const K: usize>(&self, prep_k: &Prepared<Dual<K>>) -> [f64; K] {
        self.adj.contract(prep_k)
    }
}
