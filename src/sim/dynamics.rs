//! The generalized-force residual by the recursive Newton–Euler algorithm (Featherstone, RBDA
//! ch. 5, body coordinates), with gravity, joint springs and dampers, motors and penalty contact.
//!
//! `residual(q, qd, acc) = ID(q, qd, acc) - tau_passive(q, qd) - tau_motor(u)`, where the
//! inverse dynamics `ID = M(q) acc + C(q, qd) - J^T f_ext(q, qd)` includes gravity and contact.
//! An implicit step solves `residual(q, qd(q), Δ(q)/(c h²)) = 0`, which equals the RedMax form
//! `M Δ - c h² f = 0` divided by `c h²`. Evaluated on dual numbers this gives the exact Newton
//! matrix (including `dM/dq Δ`) and every partial the adjoint needs.
//!
//! RNEA runs over the link groups (composite bodies) of [`Prepared`]; see [`super::data`].

use nalgebra::Vector3;

use super::contact::{self, ContactForce};
use super::data::{Prepared, Workspace, fit};
use super::kinematics::kinematics;
use super::mixed::{
    cross_dt, dot_force_dt, force_to_parent_dt, lift, lift3, scale_motion_dt, scale3_td,
    to_child_dt,
};
use super::model::Model;
use super::scalar::{Mixed, Real};
use super::spatial::{Force, Motion, add3, mtv, sub3};

/// Which force groups a residual evaluation includes.
#[derive(Clone, Copy, Debug)]
pub(super) struct EvalFlags {
    /// Gravity and contact (external forces).
    pub external: bool,
    /// Joint springs, dampers and motors.
    pub passive: bool,
}

impl EvalFlags {
    /// Everything: the full dynamics residual.
    pub(super) const ALL: EvalFlags = EvalFlags {
        external: true,
        passive: true,
    };
    #[cfg(test)]
    /// Inertial terms only (for the mass matrix by unit accelerations).
    pub(super) const INERTIAL: EvalFlags = EvalFlags {
        external: false,
        passive: false,
    };
}

/// Computes the residual `out = ID(q, qd, acc) - tau_passive - tau_motor` (`tau_motor`: the
/// generalized motor forces of the step, see [`Model::motor_forces_with`]) by RNEA over groups
/// (RBDA eq. 5.7–5.12 with the composite inertias of eq. 2.62) and returns the force scale
/// `Σ_j |ID_j| + |tau_passive_j + tau_motor_j|` used by the relative Newton test.
#[allow(clippy::too_many_arguments)]
pub(super) fn residual<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
    model: &Model,
    prep: &Prepared<D>,
    q: &[P],
    qd: &[T],
    acc: &[T],
    tau_motor: &[f64],
    flags: EvalFlags,
    ws: &mut Workspace<T, P>,
    out: &mut [T],
    report: Option<&mut Vec<ContactForce>>,
) -> f64 {
    kinematics(model, prep, q, qd, ws);
    residual_from_kinematics(model, prep, q, qd, acc, tau_motor, flags, ws, out, report)
}

/// Computes the residual like [`residual`] from the kinematics of `(q, qd)` already in `ws`
/// (RNEA forward and backward passes only, RBDA eq. 5.7–5.12).
#[allow(clippy::too_many_arguments)]
fn residual_from_kinematics<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
    model: &Model,
    prep: &Prepared<D>,
    q: &[P],
    qd: &[T],
    acc: &[T],
    tau_motor: &[f64],
    flags: EvalFlags,
    ws: &mut Workspace<T, P>,
    out: &mut [T],
    report: Option<&mut Vec<ContactForce>>,
) -> f64 {
    let ng = prep.ngroups();
    fit(&mut ws.external, ng, Force::zero);
    if flags.external {
        // Gravity on a composite body in group coordinates: f = m g_b, n = h × g_b.
        let g = Vector3::from(model.options.gravity).map(P::cst);
        for i in 0..ng {
            let gb = mtv(&ws.world_from_group[i].rot, &g);
            let n: Vector3<P> = cross_dt(&prep.group_first_moment[i], &gb);
            let f: Vector3<P> = scale3_td(&gb, prep.group_mass[i]);
            ws.external[i] = Force {
                n: lift3(&n),
                f: lift3(&f),
            };
        }
        contact::apply_contacts(model, prep, ws, report);
    } else {
        ws.external.fill(Force::zero());
    }
    // Forward pass: accelerations and group wrenches f = I a + v ×* I v - f_ext (RBDA eq. 5.7–5.9).
    fit(&mut ws.force, ng, Force::zero);
    fit(&mut ws.accel, ng, Motion::zero);
    for g in 0..ng {
        let link = &model.links[prep.group_root[g]];
        let nd = link.ndof();
        let parent = prep.group_parent[g];
        if nd == 0 && parent.is_none() {
            // Welded to the world: no acceleration, and its wrench reaches no dof.
            ws.accel[g] = Motion::zero();
            ws.force[g] = Force::zero();
            continue;
        }
        let o = link.dof_offset;
        let mut a = match parent {
            Some(p) => to_child_dt(&ws.accel[p], &ws.parent_from_group[g]),
            None => Motion::zero(),
        };
        for k in 0..nd {
            a = a.add(&scale_motion_dt(&ws.subspace[g][k], acc[o + k]));
        }
        let v = &ws.velocity[g];
        a = a
            .add(&ws.bias[g])
            .add(&v.cross_motion(&ws.joint_velocity[g]));
        let iv = prep.inertia_times(g, v);
        let ia = prep.inertia_times(g, &a);
        let e = &ws.external[g];
        let gyro = v.cross_force(&iv);
        ws.force[g] = Force {
            n: sub3(&add3(&ia.n, &gyro.n), &e.n),
            f: sub3(&add3(&ia.f, &gyro.f), &e.f),
        };
        ws.accel[g] = a;
    }
    // Backward pass: joint forces and wrench propagation to parent groups (RBDA eq. 5.10–5.12).
    let mut scale = 0.0;
    for g in (0..ng).rev() {
        let link = &model.links[prep.group_root[g]];
        let o = link.dof_offset;
        let (head, tail) = ws.force.split_at_mut(g);
        let f = &tail[0];
        for k in 0..link.ndof() {
            let dof = o + k;
            let id = dot_force_dt(&ws.subspace[g][k], f);
            let mut passive = T::zero();
            if flags.passive {
                passive = -lift::<P, T>((q[dof] - P::cst(link.rest[k])) * P::cst(link.stiffness))
                    - qd[dof] * T::cst(link.damping);
                passive += T::cst(tau_motor[dof]);
            }
            scale += id.re().abs() + passive.re().abs();
            out[dof] = id - passive;
        }
        if let Some(p) = prep.group_parent[g] {
            let fp = force_to_parent_dt(f, &ws.parent_from_group[g]);
            head[p] = head[p].add(&fp);
        }
    }
    scale
}

#[cfg(test)]
/// Computes the kinetic energy `½ Σ_g V_g^T I_g V_g` of the state `(q, qd)` (composite spatial
/// inertias, RBDA eq. 2.62).
pub(super) fn kinetic_energy(model: &Model, prep: &Prepared<f64>, q: &[f64], qd: &[f64]) -> f64 {
    let mut ws = Workspace::default();
    kinematics(model, prep, q, qd, &mut ws);
    (0..prep.ngroups())
        .map(|g| 0.5 * ws.velocity[g].dot_force(&prep.inertia_times(g, &ws.velocity[g])))
        .sum()
}

#[cfg(test)]
/// Computes the gravitational potential energy `-Σ_g g · (m_g p_g + R_g h_g)` of the
/// configuration `q` (`m_g p_g + R_g h_g`: mass times world centre of mass of group `g`).
pub(super) fn potential_energy(model: &Model, prep: &Prepared<f64>, q: &[f64]) -> f64 {
    let mut ws = Workspace::default();
    let zero = vec![0.0; q.len()];
    kinematics(model, prep, q, &zero, &mut ws);
    let g = Vector3::from(model.options.gravity);
    (0..prep.ngroups())
        .map(|k| {
            let w = &ws.world_from_group[k];
            let moment = w.pos * prep.group_mass[k] + w.rot * prep.group_first_moment[k];
            -g.dot(&moment)
        })
        .sum()
}
