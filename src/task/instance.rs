//! A task: a scenario with its task features applied (scene, simulation model at P = 1,
//! morphology bounds), the P → S adapter and the loss of a rollout.

use nalgebra::Vector3;

use super::error::TaskError;
use super::scenarios::{LossEval, Scenario};
use super::scene::{EndEffector, Scene};
use super::scene_model::build_model;
use crate::morph::NUM_BODIES;
use crate::morph::{
    ComponentLibrary, DesignBounds, FingerSimParams, NUM_PARAMS, finger_sim_params,
};
use crate::sim::Real;
use crate::sim::{Model, SimParams, StepState};

/// A scenario with its task features applied: the scene, the simulation model at P = 1 and the
/// loss. Build episodes with [`Task::episode`].
#[derive(Clone, Debug)]
pub struct Task {
    /// The scenario.
    pub scenario: Scenario,
    /// Its scene.
    pub scene: Scene,
    /// The task feature values.
    pub features: Vec<f64>,
    /// The simulation model (design at P = 1).
    pub model: Model,
    /// Bounds of the morphology parameters.
    pub bounds: DesignBounds,
    pub(crate) lib: &'static ComponentLibrary,
}

impl Task {
    /// The task with the embedded scene.
    pub fn new(scenario: Scenario, features: &[f64]) -> Result<Task, TaskError> {
        Self::with_scene(scenario, scenario.scene()?, features)
    }

    /// The task with a given scene.
    pub fn with_scene(
        scenario: Scenario,
        scene: Scene,
        features: &[f64],
    ) -> Result<Task, TaskError> {
        scenario.check_features(features)?;
        Self::build(scenario, scene, features)
    }

    /// The task with a given scene, allowing features outside their ranges (the network and the
    /// scene extrapolate; `design` and `eval` warn, training never does this). Lengths and
    /// finiteness are still checked, and so is the scene geometry (e.g. a positive box size).
    pub fn with_scene_extrapolating(
        scenario: Scenario,
        scene: Scene,
        features: &[f64],
    ) -> Result<Task, TaskError> {
        scenario.check_features_finite(features)?;
        Self::build(scenario, scene, features)
    }

    // the task of checked features.
    fn build(scenario: Scenario, scene: Scene, features: &[f64]) -> Result<Task, TaskError> {
        let lib = ComponentLibrary::default_library()?;
        let bounds = DesignBounds::uniform(scene.morph_bounds.0, scene.morph_bounds.1);
        let model = build_model(scenario, &scene, features, lib)?;
        Ok(Task {
            scenario,
            scene,
            features: features.to_vec(),
            model,
            bounds,
            lib,
        })
    }

    /// Control steps.
    pub fn control_steps(&self) -> usize {
        self.scene.horizon / self.scene.sub_steps
    }

    /// Actuated inputs per control step.
    pub fn nu(&self) -> usize {
        self.model.nu
    }

    /// Length of the control vector a (`control_steps × nu`, step-major).
    pub fn control_dim(&self) -> usize {
        self.control_steps() * self.nu()
    }

    /// The simulation parameters for finger parameters `f` (generic: f64 or duals over P), on top
    /// of `base` (the model's design in the same scalar).
    pub fn sim_params_from_finger<T: Real>(
        &self,
        base: &SimParams<T>,
        f: &FingerSimParams<T>,
    ) -> SimParams<T> {
        let mut d = base.clone();
        let root = self.scene.finger.root_translation;
        let rt = [T::cst(root.0), T::cst(root.1), T::cst(root.2)];
        let vec3 = |a: &[T; 3]| Vector3::new(a[0], a[1], a[2]);
        for i in 0..NUM_BODIES {
            let mut jt = vec3(&f.joint_translation[i]);
            if i == 0 {
                jt += vec3(&rt);
            }
            d.joint_translation[i] = jt;
            d.body_translation[i] = vec3(&f.body_translation[i]);
            d.mass[i] = f.mass[i];
            d.inertia[i] = vec3(&f.inertia[i]);
            if self.scene.finger.contact_points {
                d.contact_points[i] = f.contact_points[i].iter().map(vec3).collect();
            }
            d.contact_scale[i] = f.contact_scale[i];
        }
        d.variable_points[0] = match self.scene.finger.end_effector {
            EndEffector::TipCentreTop => vec3(&f.end_effector),
            EndEffector::TipEnd => vec3(&f.end_effector_tip_end),
        };
        d
    }

    /// The f64 simulation parameters for morphology `p` (checked against the bounds).
    pub fn sim_params(&self, p: &[f64; NUM_PARAMS]) -> Result<SimParams<f64>, TaskError> {
        let f = finger_sim_params(p, self.lib, &self.bounds)?;
        Ok(self.sim_params_from_finger(&self.model.params, &f))
    }

    /// The loss of a rollout's states given the per-control-step inputs `u` (post-tanh): the
    /// effort term `f_u` and the scenario's task terms ([`ScenarioDef::task_loss`](super::ScenarioDef::task_loss)).
    pub fn loss(&self, states: &[StepState], u: &[Vec<f64>]) -> LossEval {
        let n = self.control_steps();
        let nq = self.model.ndof;
        let nvar = self.model.variables.len();
        let terms_spec = self.scenario.loss_terms();
        let coef_u = terms_spec[0].weight;
        let mut out = LossEval {
            loss: 0.0,
            terms: vec![0.0; terms_spec.len()],
            dq: vec![vec![0.0; nq]; states.len()],
            dvar: vec![vec![[0.0; 3]; nvar]; states.len()],
            du_explicit: Vec::with_capacity(n),
        };
        for ui in u.iter().take(n) {
            out.terms[0] += ui.iter().map(|x| x * x).sum::<f64>();
            out.du_explicit
                .push(ui.iter().map(|x| 2.0 * coef_u * x).collect());
        }
        (self.scenario.def().task_loss)(self, states, &mut out);
        out.loss = out
            .terms
            .iter()
            .zip(terms_spec)
            .map(|(v, s)| v * s.weight)
            .sum();
        out
    }
}
