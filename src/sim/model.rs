//! The read-only model: a joint tree with one body per joint, forces, actuators, contacts,
//! variables and options. Built once (see [`super::builder::ModelBuilder`]), shared by rollouts.

use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::convex::ConvexHull;
use super::error::{SimError, check_finite};
use super::joint::JointKind;
use super::params::SimParams;

/// One link: a joint and its child body (RedMax pairs joint `i` with body `i`).
#[derive(Clone, Debug)]
pub struct Link {
    /// Name for messages and recordings.
    pub name: String,
    /// Parent link, `None` for a root (attached to the world). Always smaller than this index.
    pub parent: Option<usize>,
    /// The joint kind.
    pub joint: JointKind,
    /// Joint stiffness `k` (spring force `-k (q - q_rest)` per dof).
    pub stiffness: f64,
    /// Joint damping `d` (force `-d qd` per dof).
    pub damping: f64,
    /// Spring rest positions, one per dof.
    pub rest: Vec<f64>,
    /// First index of this joint's dofs in `q`.
    pub dof_offset: usize,
    /// Optional cuboid shape of the body: full side lengths, centred on the body frame.
    pub cuboid: Option<[f64; 3]>,
    /// Optional convex hull shape of the body, in body coordinates.
    pub convex: Option<Arc<ConvexHull>>,
}

impl Link {
    /// The number of dofs of this link's joint.
    pub fn ndof(&self) -> usize {
        self.joint.ndof()
    }
}

/// Penalty contact parameters.
///
/// Normal force magnitude `λ = max(0, ψ(pen) (kn - kd ḋ))` with penetration
/// `pen = -d ≥ 0`, normal separation rate `ḋ` and the onset profile `ψ(pen) = pen` (sharp,
/// `onset = 0`: the Hunt–Crossley law `pen (kn - kd ḋ)`) or, with `onset = δ > 0`,
/// `ψ = pen²/(2δ)` below `δ` and `pen - δ/2` above (C1 at touch-down). Continuous at
/// touch-down and never attractive.
/// Friction is the smooth Coulomb law `f_t = -μ λ tanh(kt |a| / (μ λ)) a/|a|` on the tangential
/// relative velocity `a`: viscous `-kt a` for small slip, capped at `μ λ`; its gradient is exact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// Normal stiffness.
    pub kn: f64,
    /// Tangential (viscous) stiffness of the friction law.
    pub kt: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Depth-scaled normal damping.
    pub kd: f64,
    /// Onset smoothing depth `δ` (0 = sharp onset).
    #[serde(default)]
    pub onset: f64,
}

/// A motor: one input per joint dof, `u ∈ [-1, 1]` mapped to `[lo, hi]`.
#[derive(Clone, Debug)]
pub struct Motor {
    /// Actuated link.
    pub link: usize,
    /// Force at `u = -1`.
    pub lo: f64,
    /// Force at `u = +1`.
    pub hi: f64,
    /// First index of this motor's inputs in `u`.
    pub u_offset: usize,
}

/// Contact of a link's point set with the ground plane.
#[derive(Clone, Debug)]
pub struct GroundContact {
    /// The link carrying the points.
    pub link: usize,
    /// Parameters (the link's contact scale does not apply).
    pub params: ContactParams,
}

/// Contact of a link's point set with another link's cuboid.
#[derive(Clone, Debug)]
pub struct CuboidContact {
    /// The link carrying the points.
    pub point_link: usize,
    /// The link whose cuboid shape is the obstacle.
    pub box_link: usize,
    /// Parameters; `kn`, `kt` are multiplied by the point link's contact scale.
    pub params: ContactParams,
}

/// Contact of a link's point set with another link's convex hull.
#[derive(Clone, Debug)]
pub struct ConvexContact {
    /// The link carrying the points.
    pub point_link: usize,
    /// The link whose convex hull is the obstacle.
    pub hull_link: usize,
    /// Parameters; `kn`, `kt` are multiplied by the point link's contact scale.
    pub params: ContactParams,
}

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Backward Euler.
    Bdf1,
    /// Second-order BDF, started with one SDIRK2 step.
    Bdf2,
}

/// Newton solver options.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NewtonOptions {
    /// Relative tolerance: converged when `|r| ≤ rtol · scale`, `scale` = sum of the magnitudes
    /// of the generalized forces entering the residual.
    pub rtol: f64,
    /// Maximum Newton iterations per solve.
    pub max_iter: usize,
    /// Maximum halvings in the Armijo backtracking line search.
    pub max_line_search: usize,
    /// Which matrix a stage's chord iterations start from (docs/simulator.md §2, "Newton").
    #[serde(default)]
    pub policy: NewtonPolicy,
}

/// Which Newton matrix a stage's chord iterations start from (docs/simulator.md §2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NewtonPolicy {
    /// The previous stage's matrix, refined by Broyden updates and replaced by an exact Jacobian
    /// only when a chord step stops contracting.
    #[default]
    Carried,
    /// The exact Jacobian at the previous stage's root: evaluated once per stage after its solve
    /// (the adjoint tape's `H`, so a taped rollout pays nothing extra for it), then refined by
    /// Broyden updates within the next stage.
    RootJacobian,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-12,
            max_iter: 50,
            max_line_search: 20,
            policy: NewtonPolicy::default(),
        }
    }
}

/// Simulation options.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimOptions {
    /// Time step.
    pub h: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Gravity (world frame).
    pub gravity: [f64; 3],
    /// Newton options.
    pub newton: NewtonOptions,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            h: 5e-3,
            integrator: Integrator::Bdf2,
            gravity: [0.0, 0.0, -980.0],
            newton: NewtonOptions::default(),
        }
    }
}

/// The ground plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// A point on the plane.
    pub origin: Vector3<f64>,
    /// Unit normal (pointing out of the ground).
    pub normal: Vector3<f64>,
}

/// A variable: the world position of a point fixed in a link's joint frame, readable every step.
#[derive(Clone, Debug)]
pub struct Variable {
    /// Name for recordings.
    pub name: String,
    /// The link whose joint frame holds the point (the point itself lives in the design).
    pub link: usize,
}

/// The read-only model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Links in parent-first order.
    pub links: Vec<Link>,
    /// The simulation parameters `S` (values).
    pub params: SimParams<f64>,
    /// Motors.
    pub motors: Vec<Motor>,
    /// Ground plane, if any.
    pub ground: Option<Ground>,
    /// Ground contacts.
    pub ground_contacts: Vec<GroundContact>,
    /// Point-vs-cuboid contacts.
    pub cuboid_contacts: Vec<CuboidContact>,
    /// Point-vs-convex-hull contacts.
    pub convex_contacts: Vec<ConvexContact>,
    /// Variables.
    pub variables: Vec<Variable>,
    /// Options.
    pub options: SimOptions,
    /// Number of dofs.
    pub ndof: usize,
    /// Number of control inputs.
    pub nu: usize,
}

impl Model {
    /// Checks a design against this model's structure: lengths, finiteness, positive masses
    /// and inertias.
    pub fn validate_params(&self, d: &SimParams<f64>) -> Result<(), SimError> {
        let nl = self.links.len();
        let len = |what: &str, got: usize, expected: usize| {
            if got == expected {
                Ok(())
            } else {
                Err(SimError::WrongLength {
                    what: what.into(),
                    got,
                    expected,
                })
            }
        };
        len("joint_translation", d.joint_translation.len(), nl)?;
        len("joint_rotation", d.joint_rotation.len(), nl)?;
        len("body_translation", d.body_translation.len(), nl)?;
        len("body_rotation", d.body_rotation.len(), nl)?;
        len("mass", d.mass.len(), nl)?;
        len("inertia", d.inertia.len(), nl)?;
        len("contact_points", d.contact_points.len(), nl)?;
        len("contact_scale", d.contact_scale.len(), nl)?;
        len(
            "variable_points",
            d.variable_points.len(),
            self.variables.len(),
        )?;
        check_finite("design parameters", &d.to_flat())?;
        for (i, link) in self.links.iter().enumerate() {
            if d.mass[i] <= 0.0 {
                return Err(SimError::MalformedModel(format!(
                    "link {i} ({}) has non-positive mass {}",
                    link.name, d.mass[i]
                )));
            }
            if d.inertia[i].iter().any(|&x| x <= 0.0) {
                return Err(SimError::MalformedModel(format!(
                    "link {i} ({}) has a non-positive principal inertia {:?}",
                    link.name,
                    d.inertia[i].as_slice()
                )));
            }
            if d.contact_scale[i] < 0.0 {
                return Err(SimError::MalformedModel(format!(
                    "link {i} ({}) has a negative contact scale {}",
                    link.name, d.contact_scale[i]
                )));
            }
        }
        Ok(())
    }

    /// Returns a copy of this model with other simulation parameters (validated).
    pub fn with_params(&self, design: SimParams<f64>) -> Result<Model, SimError> {
        self.validate_params(&design)?;
        let mut m = self.clone();
        m.params = design;
        Ok(m)
    }

    /// Sets the onset smoothing depth of every contact (see [`ContactParams::onset`]).
    pub fn set_contact_onset(&mut self, onset: f64) {
        for c in &mut self.ground_contacts {
            c.params.onset = onset;
        }
        for c in &mut self.cuboid_contacts {
            c.params.onset = onset;
        }
        for c in &mut self.convex_contacts {
            c.params.onset = onset;
        }
    }

    /// The index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Computes the generalized motor forces `tau = bias + B clamp(u, -1, 1)` of inputs `u`
    /// with the map `(bias, B)` of [`Model::motor_map`], computed once per rollout.
    pub fn motor_forces_with(&self, bias: &[f64], b: &[f64], u: &[f64]) -> Vec<f64> {
        let mut tau = bias.to_vec();
        for (dof, t) in tau.iter_mut().enumerate() {
            for (k, &uk) in u.iter().enumerate().take(self.nu) {
                let coef = b[dof * self.nu + k];
                if coef != 0.0 {
                    *t += coef * uk.clamp(-1.0, 1.0);
                }
            }
        }
        tau
    }

    /// The input-to-generalized-force map: `tau_motor = bias + B u` for `|u| ≤ 1`.
    /// Returns `(bias, B)` with `B` stored row-major `ndof × nu`.
    pub fn motor_map(&self) -> (Vec<f64>, Vec<f64>) {
        let mut bias = vec![0.0; self.ndof];
        let mut b = vec![0.0; self.ndof * self.nu];
        for m in &self.motors {
            let link = &self.links[m.link];
            for k in 0..link.ndof() {
                let dof = link.dof_offset + k;
                bias[dof] += 0.5 * (m.hi + m.lo);
                b[dof * self.nu + m.u_offset + k] += 0.5 * (m.hi - m.lo);
            }
        }
        (bias, b)
    }
}
