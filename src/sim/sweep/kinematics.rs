//! The kinematics of [`crate::sim::kinematics`] reversed (docs/simulator.md §4, "The reverse
//! design sweep"): from the adjoints of the group poses, twists, subspaces and biases to those of
//! the prepared transforms. `X_g = G_p E_{pb,j0} Q(q) E_jb` gives the adjoints of the joint rest
//! frame and of `E_jb`, `S_g = Ad(E_jb)^{-1} S_joint` and the bias those of `E_jb`; `Q(q)` and
//! `S_joint` depend on the state only and get none.

use super::bar::{TransformBar, apply_bar, compose_bar, to_child_bar};
use super::prepared_bar::PreparedBar;
use super::workspace_bar::WorkspaceBar;
use crate::sim::data::{Prepared, Workspace};
use crate::sim::model::{Link, Model};
use crate::sim::scalar::{Dual, seeded};
use crate::sim::spatial::Force;

/// Adds the adjoints of the variables `var_k = W_g x_k` seeded with `seeds` (one world vector
/// per variable) to the group poses and the variable points.
pub(super) fn variables_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    seeds: &[[f64; 3]],
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    for (k, (v, s)) in model.variables.iter().zip(seeds).enumerate() {
        let g = prep.link_group[v.link];
        let xbar = apply_bar(
            &ws.world_from_group[g],
            &prep.group_variable_points[k],
            &(*s).into(),
            &mut bar.world_from_group[g],
        );
        adj.group_variable_points[k] += xbar;
    }
}

/// Reverse of the kinematics forward pass, groups in reverse order (children before parents):
/// `V_g = Ad(X_g)^{-1} V_p + v_J`, `W_g = W_p X_g`, then each group's `X_g`, subspaces, joint
/// twist and bias to the prepared transforms.
pub(super) fn kinematics_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    q: &[f64],
    qd: &[f64],
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    for g in (0..prep.ngroups()).rev() {
        let x = &ws.parent_from_group[g];
        let vbar = bar.velocity[g];
        let wbar = bar.world_from_group[g];
        let mut xbar = bar.parent_from_group[g];
        match prep.group_parent[g] {
            Some(p) => {
                let vp = to_child_bar(&ws.velocity[p], x, &vbar, &mut xbar);
                bar.velocity[p] = bar.velocity[p].add(&vp);
                compose_bar(
                    &ws.world_from_group[p],
                    x,
                    &wbar,
                    Some(&mut bar.world_from_group[p]),
                    Some(&mut xbar),
                );
            }
            None => xbar.add(&wbar),
        }
        let vjbar = bar.joint_velocity[g].add(&vbar);
        joint_bar(model, prep, ws, (q, qd), g, (&xbar, &vjbar), bar, adj);
    }
}

/// Reverse of one group's `X_g`, subspaces `S_k = Ad(E_jb)^{-1} S_joint,k`, joint twist
/// `v_J = Σ_k S_k qd_k` and bias, given the adjoints of `X_g` and `v_J`.
#[allow(clippy::too_many_arguments)]
fn joint_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    (q, qd): (&[f64], &[f64]),
    g: usize,
    (xbar, vjbar): (&TransformBar, &Force<f64>),
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    let root = prep.group_root[g];
    let link = &model.links[root];
    let nd = link.ndof();
    if nd == 0 {
        adj.group_parent_from_group_rest[g].add(xbar);
        return;
    }
    let o = link.dof_offset;
    let jb = &prep.joint_from_body[root];
    let jm = link.joint.motion::<f64, f64>(&q[o..o + nd], &qd[o..o + nd]);
    let rest = &prep.group_parent_from_joint_rest[g];
    let a = rest.compose(&jm.transform);
    let mut abar = TransformBar::zero();
    let jbbar = &mut adj.joint_from_body[root];
    compose_bar(&a, jb, xbar, Some(&mut abar), Some(jbbar));
    compose_bar(
        rest,
        &jm.transform,
        &abar,
        Some(&mut adj.group_parent_from_joint_rest[g]),
        None,
    );
    let jm_bias_bar = to_child_bar(&jm.bias, jb, &bar.bias[g], jbbar);
    if bar.states {
        joint_state_bar(link, ws, (q, qd), g, (&jm_bias_bar, vjbar), &mut bar.qd);
    }
    for k in 0..nd {
        let sbar = bar.subspace[g][k].add(&Force {
            n: vjbar.n * qd[o + k],
            f: vjbar.f * qd[o + k],
        });
        to_child_bar(&jm.subspace[k], jb, &sbar, jbbar);
    }
}

/// Adds the velocity adjoints of one group's joint: `v_J = Σ_k S_k qd_k` gives `S_k · v̄_J`,
/// the joint-frame bias `dS/dt qd` (a local dual over the joint's own velocities) the rest.
fn joint_state_bar(
    link: &Link,
    ws: &Workspace<f64>,
    (q, qd): (&[f64], &[f64]),
    g: usize,
    (jm_bias_bar, vjbar): (&Force<f64>, &Force<f64>),
    qd_bar: &mut [f64],
) {
    let (o, nd) = (link.dof_offset, link.ndof());
    let qdd: Vec<Dual<3>> = (0..nd).map(|k| seeded(qd[o + k], k)).collect();
    let bias = link.joint.motion::<f64, Dual<3>>(&q[o..o + nd], &qdd).bias;
    for k in 0..nd {
        let mut b = ws.subspace[g][k].dot_force(vjbar);
        for c in 0..3 {
            b += jm_bias_bar.n[c] * bias.w[c].eps[k] + jm_bias_bar.f[c] * bias.v[c].eps[k];
        }
        qd_bar[o + k] += b;
    }
}
