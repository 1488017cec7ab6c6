//! The RNEA of [`crate::sim::dynamics`] reversed (docs/simulator.md §4, "The reverse design
//! sweep"): seeded with `λ`, the backward pass reversed gives the wrench adjoints
//! `ψ_g = Ad(X_g)^{-1} ψ_parent + Σ_k λ_k S_k` (so `λᵀ r = Σ_g ψ_g · f_g − λᵀ τ_passive`), the
//! forward pass reversed (`f = I a + v ×* I v − f_ext`, `a = Ad a_p + S acc + bias + v × v_J`)
//! the adjoints of the inertias (linear: closed form), accelerations, twists, subspaces and
//! external wrenches, and gravity reversed the adjoints of masses, first moments and poses.

use nalgebra::Vector3;

use super::bar::{force_to_parent_bar, outer, rotate_transposed_bar, to_child_bar};
use super::prepared_bar::PreparedBar;
use super::workspace_bar::WorkspaceBar;
use crate::sim::data::{Prepared, Workspace};
use crate::sim::model::Model;
use crate::sim::spatial::{Force, Motion, cross, mtv};

/// Whether group `g` is welded to the world (no dofs, no parent): its wrench reaches no dof.
fn welded(model: &Model, prep: &Prepared<f64>, g: usize) -> bool {
    model.links[prep.group_root[g]].ndof() == 0 && prep.group_parent[g].is_none()
}

/// Reverse of the RNEA backward pass (`out[dof] = S_k · f_g`, `f_p += Ad^T f_g`) seeded with `lam`:
/// the wrench adjoints `ψ_g`, and the adjoints of the subspaces and of `parent_from_group`.
pub(super) fn backward_pass_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    lam: &[f64],
    bar: &mut WorkspaceBar,
) {
    for g in 0..prep.ngroups() {
        if welded(model, prep, g) {
            continue;
        }
        let link = &model.links[prep.group_root[g]];
        let o = link.dof_offset;
        let f = &ws.force[g];
        let mut psi = match prep.group_parent[g] {
            Some(p) => {
                let psi_p = bar.force[p];
                force_to_parent_bar(
                    f,
                    &ws.parent_from_group[g],
                    &psi_p,
                    &mut bar.parent_from_group[g],
                )
            }
            None => Motion::zero(),
        };
        for k in 0..link.ndof() {
            let l = lam[o + k];
            psi = psi.add(&ws.subspace[g][k].scale(l));
            let sb = &mut bar.subspace[g][k];
            *sb = sb.add(&scale_force(f, l));
        }
        bar.force[g] = psi;
    }
}

/// `f s`.
fn scale_force(f: &Force<f64>, s: f64) -> Force<f64> {
    Force {
        n: f.n * s,
        f: f.f * s,
    }
}

/// Adds the inertia adjoints of the scalar `x · (I_g y)` (`I y = (I_O y_w + h × y_v,
/// m y_v − h × y_w)`): `m̄ += x_v·y_v`, `h̄ += y_v × x_w − y_w × x_v`, `Ī_O += x_w y_wᵀ`.
fn inertia_bar(adj: &mut PreparedBar, g: usize, x: &Motion<f64>, y: &Motion<f64>) {
    adj.group_mass[g] += x.v.dot(&y.v);
    adj.group_first_moment[g] += cross(&y.v, &x.w) - cross(&y.w, &x.v);
    adj.group_inertia[g] += outer(&x.w, &y.w);
}

/// Reverse of the RNEA forward pass, groups in reverse order: from `ψ_g` the adjoints of the
/// inertias, of `a_g` (then of `a_parent`, `parent_from_group`, the subspaces, the bias and
/// `v × v_J`), of the twists and of the external wrenches (`−ψ_g`).
pub(super) fn forward_pass_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    acc: &[f64],
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    for g in (0..prep.ngroups()).rev() {
        if welded(model, prep, g) {
            continue;
        }
        let psi = bar.force[g];
        let (a, v) = (&ws.accel[g], &ws.velocity[g]);
        // f = I a + v ×* (I v) − f_ext; ψ · (v ×* F) = F · μ with μ = (ψ_w × w, ψ_w × v + ψ_v × w).
        inertia_bar(adj, g, &psi, a);
        let mu = Motion {
            w: cross(&psi.w, &v.w),
            v: cross(&psi.w, &v.v) + cross(&psi.v, &v.w),
        };
        inertia_bar(adj, g, &mu, v);
        let iv = prep.inertia_times(g, v);
        let vb = bar.velocity[g].add(&Force {
            n: cross(&iv.n, &psi.w) + cross(&iv.f, &psi.v),
            f: cross(&iv.f, &psi.w),
        });
        bar.velocity[g] = vb.add(&prep.inertia_times(g, &mu));
        let ab = bar.accel[g].add(&prep.inertia_times(g, &psi));
        bar.external[g] = Motion {
            w: -psi.w,
            v: -psi.v,
        };
        accel_bar(model, prep, ws, acc, g, &ab, bar);
    }
}

/// Reverse of `a_g = Ad(X_g)^{-1} a_p + Σ_k S_k acc_k + bias_g + v_g × v_J,g` with `ab` the
/// adjoint of `a_g`.
fn accel_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    acc: &[f64],
    g: usize,
    ab: &Force<f64>,
    bar: &mut WorkspaceBar,
) {
    let link = &model.links[prep.group_root[g]];
    if let Some(p) = prep.group_parent[g] {
        let ap = to_child_bar(
            &ws.accel[p],
            &ws.parent_from_group[g],
            ab,
            &mut bar.parent_from_group[g],
        );
        bar.accel[p] = bar.accel[p].add(&ap);
    }
    for k in 0..link.ndof() {
        let sb = &mut bar.subspace[g][k];
        *sb = sb.add(&scale_force(ab, acc[link.dof_offset + k]));
        if bar.states {
            bar.acc[link.dof_offset + k] += ws.subspace[g][k].dot_force(ab);
        }
    }
    bar.bias[g] = bar.bias[g].add(ab);
    // v × v_J = (w × u_w, v × u_w + w × u_v), u = v_J.
    let (v, u) = (&ws.velocity[g], &ws.joint_velocity[g]);
    bar.velocity[g] = bar.velocity[g].add(&Force {
        n: cross(&u.w, &ab.n) + cross(&u.v, &ab.f),
        f: cross(&u.w, &ab.f),
    });
    bar.joint_velocity[g] = bar.joint_velocity[g].add(&Force {
        n: cross(&ab.n, &v.w) + cross(&ab.f, &v.v),
        f: cross(&ab.f, &v.w),
    });
}

/// Reverse of gravity on each group, `f_ext += (h × g_b, m g_b)` with `g_b = R_gᵀ g`: adjoints of
/// the masses, first moments and world rotations.
pub(super) fn gravity_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    let g = Vector3::from(model.options.gravity);
    for i in 0..prep.ngroups() {
        let e = bar.external[i];
        let rot = &ws.world_from_group[i].rot;
        let gb = mtv(rot, &g);
        adj.group_mass[i] += e.v.dot(&gb);
        adj.group_first_moment[i] += cross(&gb, &e.w);
        let gbar = cross(&e.w, &prep.group_first_moment[i]) + e.v * prep.group_mass[i];
        rotate_transposed_bar(rot, &g, &gbar, &mut bar.world_from_group[i].rot);
    }
}

/// Adds the passive damping's velocity adjoint, `out = ID − τ_passive` with
/// `τ_passive = … − c qd`: `q̇̄ += c λ` (state adjoints only).
pub(super) fn damping_bar(
    model: &Model,
    prep: &Prepared<f64>,
    lam: &[f64],
    bar: &mut WorkspaceBar,
) {
    for &root in &prep.group_root {
        let link = &model.links[root];
        for k in 0..link.ndof() {
            let dof = link.dof_offset + k;
            bar.qd[dof] += lam[dof] * link.damping;
        }
    }
}
