//! [`WorkspaceBar`]: the per-group adjoints of one evaluation's workspace quantities (poses,
//! twists, subspaces, accelerations, wrenches), the reverse sweep's scratch.

use crate::sim::spatial::{Force, Motion};

use super::bar::TransformBar;

/// Per group: the adjoints of the [`Workspace`](crate::sim::data::Workspace) arrays of the same
/// names (twist adjoints as [`Force`], wrench adjoints as [`Motion`], see [`super::bar`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct WorkspaceBar {
    /// Adjoint of `world_from_group`.
    pub world_from_group: Vec<TransformBar>,
    /// Adjoint of `parent_from_group`.
    pub parent_from_group: Vec<TransformBar>,
    /// Adjoint of `velocity`.
    pub velocity: Vec<Force<f64>>,
    /// Adjoint of `subspace`.
    pub subspace: Vec<[Force<f64>; 3]>,
    /// Adjoint of `joint_velocity`.
    pub joint_velocity: Vec<Force<f64>>,
    /// Adjoint of `bias`.
    pub bias: Vec<Force<f64>>,
    /// Adjoint of `accel`.
    pub accel: Vec<Force<f64>>,
    /// Adjoint of `force` (the motion-like `ψ_g` of docs/simulator.md §4).
    pub force: Vec<Motion<f64>>,
    /// Adjoint of `external`.
    pub external: Vec<Motion<f64>>,
    /// Whether the sweep also computes the state adjoints `qd` and `acc` (a check of the sweep:
    /// they equal `(∂r/∂qd)ᵀ λ` and `M λ`).
    pub states: bool,
    /// Per dof: adjoint of the velocities (when `states`).
    pub qd: Vec<f64>,
    /// Per dof: adjoint of the accelerations (when `states`).
    pub acc: Vec<f64>,
}

impl WorkspaceBar {
    /// Sets every adjoint of `ng` groups and `n` dofs to zero.
    pub(super) fn reset(&mut self, ng: usize, n: usize) {
        reset(&mut self.qd, n, 0.0);
        reset(&mut self.acc, n, 0.0);
        let zt = TransformBar::zero();
        reset(&mut self.world_from_group, ng, zt);
        reset(&mut self.parent_from_group, ng, zt);
        reset(&mut self.velocity, ng, Force::zero());
        reset(&mut self.subspace, ng, [Force::zero(); 3]);
        reset(&mut self.joint_velocity, ng, Force::zero());
        reset(&mut self.bias, ng, Force::zero());
        reset(&mut self.accel, ng, Force::zero());
        reset(&mut self.force, ng, Motion::zero());
        reset(&mut self.external, ng, Motion::zero());
    }
}

/// Resizes `v` to `n` copies of `x`, reusing its allocation.
fn reset<X: Clone>(v: &mut Vec<X>, n: usize, x: X) {
    v.clear();
    v.resize(n, x);
}
