//! Forward kinematics over link groups: group poses, twists and joint subspaces of `(q, qd)`
//! (RBDA eq. 5.14), per-link world poses and the world positions of the model's variables.
//! [`world_link_poses`] gives the link poses of a configuration for drawing.

use nalgebra::Vector3;

use super::data::{Prepared, Workspace, fit};
use super::mixed::{
    apply_td, compose_dt, compose_td, lift_transform, scale_motion_dt, to_child_dt,
};
use super::model::Model;
use super::scalar::{Mixed, Real};
use super::spatial::{Motion, Transform};

/// Computes group poses, group twists and joint subspaces for `(q, qd)` (RBDA eq. 5.14 forward
/// pass over groups): `X_g = G_p E_{pb,j0} Q_g E_jb`, `V_g = Ad(X_g^-1) V_p + S_g qd_g`.
pub(super) fn kinematics<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
    model: &Model,
    prep: &Prepared<D>,
    q: &[P],
    qd: &[T],
    ws: &mut Workspace<T, P>,
) {
    let ng = prep.ngroups();
    fit(&mut ws.world_from_group, ng, Transform::identity);
    fit(&mut ws.world_from_group_re, ng, Transform::identity);
    fit(&mut ws.parent_from_group, ng, Transform::identity);
    fit(&mut ws.velocity, ng, Motion::zero);
    fit(&mut ws.subspace, ng, || [Motion::zero(); 3]);
    fit(&mut ws.joint_velocity, ng, Motion::zero);
    fit(&mut ws.bias, ng, Motion::zero);
    for g in 0..ng {
        let root = prep.group_root[g];
        let link = &model.links[root];
        let nd = link.ndof();
        let o = link.dof_offset;
        // parent_from_group X_g: constant without dofs, G_p E_{pb,j0} Q E_jb otherwise.
        if nd == 0 {
            ws.subspace[g] = [Motion::zero(); 3];
            ws.joint_velocity[g] = Motion::zero();
            ws.bias[g] = Motion::zero();
            ws.parent_from_group[g] = lift_transform(&prep.group_parent_from_group_rest[g]);
        } else {
            let jb = &prep.joint_from_body[root];
            let jm = link.joint.motion(&q[o..o + nd], &qd[o..o + nd]);
            let mut vj = Motion::zero();
            for k in 0..nd {
                let s = to_child_dt(&jm.subspace[k], jb);
                vj = vj.add(&scale_motion_dt(&s, qd[o + k]));
                ws.subspace[g][k] = s;
            }
            ws.joint_velocity[g] = vj;
            ws.bias[g] = to_child_dt(&jm.bias, jb);
            ws.parent_from_group[g] = compose_td(
                &compose_dt(&prep.group_parent_from_joint_rest[g], &jm.transform),
                jb,
            );
        }
        let x = &ws.parent_from_group[g];
        match prep.group_parent[g] {
            Some(p) => {
                ws.world_from_group[g] = ws.world_from_group[p].compose(x);
                ws.velocity[g] = to_child_dt(&ws.velocity[p], x).add(&ws.joint_velocity[g]);
            }
            None => {
                ws.world_from_group[g] = *x;
                ws.velocity[g] = ws.joint_velocity[g];
            }
        }
        ws.world_from_group_re[g] = ws.world_from_group[g].re();
    }
}

/// Computes the world pose of link `i`'s body frame from the last kinematics pass,
/// `W_g G_i` (group pose times the link's constant pose in its group).
pub(super) fn link_pose<D: Real, P: Real + Mixed<D>, T: Real>(
    prep: &Prepared<D>,
    ws: &Workspace<T, P>,
    i: usize,
) -> Transform<P> {
    let g = prep.link_group[i];
    if prep.group_root[g] == i {
        ws.world_from_group[g]
    } else {
        compose_td(&ws.world_from_group[g], &prep.group_from_body[i])
    }
}

/// Computes the world poses of every link's body frame (values) from the last kinematics pass.
pub(super) fn link_poses(prep: &Prepared<f64>, ws: &Workspace<f64>) -> Vec<Transform<f64>> {
    (0..prep.link_group.len())
        .map(|i| link_pose(prep, ws, i))
        .collect()
}

/// Computes the world positions of all variables from the group poses of the last evaluation
/// (`W_g x`, with `x` pre-transformed into the group frame).
pub(super) fn variables<D: Real, P: Real + Mixed<D>, T: Real>(
    model: &Model,
    prep: &Prepared<D>,
    ws: &Workspace<T, P>,
) -> Vec<Vector3<P>> {
    model
        .variables
        .iter()
        .zip(&prep.group_variable_points)
        .map(|(v, x)| apply_td(&ws.world_from_group[prep.link_group[v.link]], x))
        .collect()
}

/// Computes the world pose of every link's body frame at each configuration of `qs` (for
/// drawing a rollout: `qs` are its states' positions), with the model's own parameters `S`.
pub fn world_link_poses<'a>(
    model: &Model,
    qs: impl IntoIterator<Item = &'a [f64]>,
) -> Vec<Vec<Transform<f64>>> {
    let prep = Prepared::<f64>::new(model, &model.params);
    let mut ws = Workspace::<f64>::default();
    qs.into_iter()
        .map(|q| {
            let zero = vec![0.0; q.len()];
            kinematics(model, &prep, q, &zero, &mut ws);
            link_poses(&prep, &ws)
        })
        .collect()
}
