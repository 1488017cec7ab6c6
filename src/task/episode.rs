//! One episode: a forward simulation of (features, a, P) and its backward pass, giving the loss,
//! its named terms, dL/da and dL/dP exactly (adjoint over the simulation, forward-mode duals over
//! S = F(P)).

use super::Task;
use super::controls::check_controls;
use super::error::TaskError;
use crate::morph::{NUM_PARAMS, sim_params_with_jacobian};
use crate::sim::Dual;
use crate::sim::{
    DesignDerivatives, LossPartials, RecordOptions, Rollout, RolloutStats, SimParams, simulate,
    simulate_with_params,
};

/// Which gradients an episode computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GradientMode {
    /// The loss only (no tape).
    None,
    /// dL/da only (the morphology is frozen).
    Controls,
    /// dL/da and dL/dP.
    Full,
}

/// The outcome of one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// Total loss.
    pub loss: f64,
    /// Unweighted loss terms `(name, value)`, in [`Scenario::loss_terms`](super::Scenario::loss_terms) order.
    pub terms: Vec<(&'static str, f64)>,
    /// dL/da (empty for [`GradientMode::None`]).
    pub dl_da: Vec<f64>,
    /// dL/dP (zeros unless [`GradientMode::Full`]).
    pub dl_dp: [f64; NUM_PARAMS],
    /// The rollout's Newton statistics (iterations and exact Jacobians per stage).
    pub newton: RolloutStats,
}

impl Task {
    /// The per-simulation-step inputs u = tanh(a), each control step held for `sub_steps`.
    pub fn expand_controls(&self, a: &[f64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let nu = self.nu();
        let per_step: Vec<Vec<f64>> = a
            .chunks(nu.max(1))
            .map(|c| c.iter().map(|x| x.tanh()).collect())
            .collect();
        let mut sim = Vec::with_capacity(self.scene.horizon);
        for u in &per_step {
            for _ in 0..self.scene.sub_steps {
                sim.push(u.clone());
            }
        }
        (per_step, sim)
    }

    /// Runs one episode for controls `a` and morphology `p`.
    pub fn episode(
        &self,
        a: &[f64],
        p: &[f64; NUM_PARAMS],
        mode: GradientMode,
    ) -> Result<Episode, TaskError> {
        self.episode_with(a, p, mode, DesignDerivatives::default())
    }

    /// Runs one episode like [`Task::episode`] with `dL/dP` computed the way `derivatives` says
    /// (both exact; the dual design pass is the reference the sweep is tested against).
    pub fn episode_with(
        &self,
        a: &[f64],
        p: &[f64; NUM_PARAMS],
        mode: GradientMode,
        derivatives: DesignDerivatives,
    ) -> Result<Episode, TaskError> {
        check_controls(a, self.control_dim()).map_err(TaskError::Controls)?;
        let (u, u_sim) = self.expand_controls(a);
        let n = self.model.ndof;
        let zeros = vec![0.0; n];
        let tape = RecordOptions {
            tape: mode != GradientMode::None,
            design_derivatives: derivatives,
            ..RecordOptions::default()
        };
        match mode {
            GradientMode::Full => {
                let fsp = sim_params_with_jacobian(p, self.lib, &self.bounds)?;
                let base: SimParams<Dual<NUM_PARAMS>> =
                    self.model.params.map(|&x| Dual::<NUM_PARAMS>::from(x));
                let fsp = fsp.map(crate::sim::from_num_dual);
                let design = self.sim_params_from_finger(&base, &fsp);
                let r = simulate_with_params::<NUM_PARAMS>(
                    &self.model,
                    &design,
                    &zeros,
                    &zeros,
                    &u_sim,
                    tape,
                )?;
                self.finish(&r, &u, mode)
            }
            _ => {
                let model = self.model.with_params(self.sim_params(p)?)?;
                let r = simulate(&model, &zeros, &zeros, &u_sim, tape)?;
                self.finish(&r, &u, mode)
            }
        }
    }

    /// A display rollout (contact forces recorded, no tape) for controls `a` and morphology `p`:
    /// what a recorder shows for the best episode.
    pub fn rollout(&self, a: &[f64], p: &[f64; NUM_PARAMS]) -> Result<Rollout<1>, TaskError> {
        check_controls(a, self.control_dim()).map_err(TaskError::Controls)?;
        let (_, u_sim) = self.expand_controls(a);
        let model = self.model.with_params(self.sim_params(p)?)?;
        let zeros = vec![0.0; self.model.ndof];
        Ok(simulate(
            &model,
            &zeros,
            &zeros,
            &u_sim,
            RecordOptions {
                contacts: true,
                ..RecordOptions::default()
            },
        )?)
    }

    // loss, backward pass and the chain through the hold and tanh.
    fn finish<const K: usize>(
        &self,
        r: &Rollout<K>,
        u: &[Vec<f64>],
        mode: GradientMode,
    ) -> Result<Episode, TaskError> {
        let le = self.loss(&r.states, u);
        let names = self.scenario.loss_terms().iter().map(|t| t.name);
        let terms = names.zip(le.terms.iter().copied()).collect();
        let mut ep = Episode {
            loss: le.loss,
            terms,
            dl_da: Vec::new(),
            dl_dp: [0.0; NUM_PARAMS],
            newton: r.stats.clone(),
        };
        if mode == GradientMode::None {
            return Ok(ep);
        }
        let g = r.backward(&LossPartials {
            dq: le.dq,
            dqd: Vec::new(),
            du: Vec::new(),
            dvar: le.dvar,
        })?;
        let nu = self.nu();
        let ss = self.scene.sub_steps;
        let mut da = Vec::with_capacity(self.control_dim());
        for (i, ui) in u.iter().enumerate() {
            for (k, uk) in ui.iter().enumerate().take(nu) {
                let sum: f64 =
                    (0..ss).map(|s| g.du[i * ss + s][k]).sum::<f64>() + le.du_explicit[i][k];
                da.push((1.0 - uk * uk) * sum);
            }
        }
        ep.dl_da = da;
        if mode == GradientMode::Full {
            ep.dl_dp.copy_from_slice(&g.ddesign[..NUM_PARAMS.min(K)]);
        }
        Ok(ep)
    }
}
