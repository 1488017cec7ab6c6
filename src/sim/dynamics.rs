//! The generalized-force residual by the recursive Newton–Euler algorithm (Featherstone, RBDA
//! ch. 5, body coordinates), with gravity, joint springs and dampers, motors and penalty contact.
//!
//! `residual(q, qd, acc) = ID(q, qd, acc) - tau_passive(q, qd) - tau_motor(u)`, where the
//! inverse dynamics `ID = M(q) acc + C(q, qd) - J^T f_ext(q, qd)` includes gravity and contact.
//! An implicit step solves `residual(q, qd(q), Δ(q)/(c h²)) = 0`, which equals the RedMax form
//! `M Δ - c h² f = 0` divided by `c h²`. Evaluated on dual numbers this gives the exact Newton
//! matrix (including `dM/dq Δ`) and every partial the adjoint needs.
//!
//! # Composite bodies
//!
//! Links welded to their parent by a [`JointKind::Fixed`](super::joint::JointKind::Fixed) joint
//! move rigidly with it, so RNEA runs over *groups* instead of links. A group root is a link
//! with dofs or without a parent (a fixed root welded to the world is its own group with a
//! constant pose); every other link joins its parent's group. The group frame is the body frame
//! of its root. [`Prepared::new`] computes, in the design scalar (so design derivatives flow
//! through it), each link's constant pose in its group frame, each group's joint rest frame in
//! its parent group's frame, and each group's composite spatial inertia about its frame origin
//! (mass `m`, first moment `h = Σ m_k p_k`, rotational inertia `I_O`, RBDA eq. 2.62–2.63).
//! Contact points and variable points are pre-transformed into group frames, so kinematics,
//! contact and both RNEA passes touch groups only (the Flip Box finger: 14 links, 6 groups).
//! Per-link world poses are [`link_pose`] / [`link_poses`].

use nalgebra::{Matrix3, Vector3};

pub use super::crba::mass_matrix;

use super::contact::{self, ContactForce};
use super::params::SimParams;
use super::mixed::{
    apply_td, compose_dt, compose_td, cross_dt, dot_force_dt, force_to_parent_dt, lift,
    lift_transform, lift3, mv_dt, scale_motion_dt, scale3_td, to_child_dt,
};
use super::model::Model;
use super::scalar::{Mixed, Real};
use super::spatial::{Force, Motion, Transform, add3, dot, mtv, scale3, sub3};

/// Per-link geometry and per-group composite inertia prepared from a design, in scalar `T`.
#[derive(Clone, Debug)]
pub struct Prepared<T: Real> {
    /// Per link: the body frame in the joint frame, `E_ji`.
    pub joint_from_body: Vec<Transform<T>>,
    /// Per link: the index of its group.
    pub link_group: Vec<usize>,
    /// Per link: its body frame in its group frame (identity for group roots),
    /// `G_i = G_p E_{pb,j0,i} E_ji` for a fixed child `i` of `p`.
    pub group_from_body: Vec<Transform<T>>,
    /// Per group: its root link.
    pub group_root: Vec<usize>,
    /// Per group: its parent group, `None` for roots attached to the world.
    pub group_parent: Vec<Option<usize>>,
    /// Per group: the root joint's rest frame in the parent group frame (world for roots),
    /// `G_p E_{pb,j0}` with `p` the root link's parent.
    pub group_parent_from_joint_rest: Vec<Transform<T>>,
    /// Per group: the rest pose of the group frame in the parent group frame, used as the
    /// constant pose of a group without dofs (a fixed root welded to the world).
    pub group_parent_from_group_rest: Vec<Transform<T>>,
    /// Per group: composite mass `m = Σ_k m_k`.
    pub group_mass: Vec<T>,
    /// Per group: first mass moment `h = Σ_k m_k p_k` about the group frame origin (`m` times the
    /// centre of mass), group coordinates.
    pub group_first_moment: Vec<Vector3<T>>,
    /// Per group: rotational inertia about the group frame origin (symmetric),
    /// `I_O = Σ_k R_k diag(I_k) R_k^T + m_k (|p_k|² 1 - p_k p_k^T)` (RBDA eq. 2.63).
    pub group_inertia: Vec<Matrix3<T>>,
    /// Per link: contact points in its *group* coordinates.
    pub group_contact_points: Vec<Vec<Vector3<T>>>,
    /// Per link: contact points in its group coordinates, values only (for activity tests).
    pub group_contact_points_re: Vec<Vec<Vector3<f64>>>,
    /// Per link: bounding sphere (centre in group coordinates, radius) of its contact points.
    pub bounds: Vec<(Vector3<f64>, f64)>,
    /// Per link: contact stiffness scale.
    pub contact_scale: Vec<T>,
    /// Per variable: its point in the group frame of its link.
    pub group_variable_points: Vec<Vector3<T>>,
}

/// Computes the composite inertia `(m, h, I_O)` of bodies `(m_k, diag I_k)` at poses `(R_k, p_k)`
/// in a common frame (RBDA eq. 2.62–2.63: parallel-axis theorem, `I_O = Σ R_k I_k R_k^T +
/// m_k (|p_k|² 1 - p_k p_k^T)`).
fn composite_inertia<'a, T: Real>(
    bodies: impl Iterator<Item = (T, &'a Vector3<T>, &'a Transform<T>)>,
) -> (T, Vector3<T>, Matrix3<T>) {
    let mut m = T::zero();
    let mut h = Vector3::zeros();
    let mut io = Matrix3::zeros();
    for (mk, ik, x) in bodies {
        let (r, p) = (&x.rot, &x.pos);
        m += mk;
        h = add3(&h, &scale3(p, mk));
        let pp = dot(p, p);
        for a in 0..3 {
            for b in 0..3 {
                let mut e = r[(a, 0)] * r[(b, 0)] * ik[0]
                    + r[(a, 1)] * r[(b, 1)] * ik[1]
                    + r[(a, 2)] * r[(b, 2)] * ik[2]
                    - mk * p[a] * p[b];
                if a == b {
                    e += mk * pp;
                }
                io[(a, b)] += e;
            }
        }
    }
    (m, h, io)
}

impl<T: Real> Prepared<T> {
    /// Computes the transforms, the link groups, their composite inertias and the contact
    /// bounds of a design for `model`'s link tree.
    pub fn new(model: &Model, d: &SimParams<T>) -> Self {
        let nl = model.links.len();
        let pj: Vec<Transform<T>> = (0..nl)
            .map(|i| {
                Transform::from_rotvec_translation(&d.joint_rotation[i], d.joint_translation[i])
            })
            .collect();
        let jb: Vec<Transform<T>> = (0..nl)
            .map(|i| Transform::from_rotvec_translation(&d.body_rotation[i], d.body_translation[i]))
            .collect();
        let body_from_joint: Vec<Transform<T>> = jb.iter().map(|t| t.inverse()).collect();
        // The joint rest frame in the parent body frame, E_{pb,j0} = E_{j_p b_p}^-1 E_{pj0}.
        let pbj: Vec<Transform<T>> = (0..nl)
            .map(|i| match model.links[i].parent {
                Some(p) => body_from_joint[p].compose(&pj[i]),
                None => pj[i],
            })
            .collect();
        let parent_body_from_body_rest: Vec<Transform<T>> = pbj
            .iter()
            .zip(&jb)
            .map(|(a, b): (&Transform<T>, &Transform<T>)| a.compose(b))
            .collect();

        // Groups: roots are links with dofs or without a parent; fixed children join the group
        // of their parent with the constant pose G_i = G_p E_{pb,b,i}.
        let mut link_group = vec![0; nl];
        let mut group_from_body: Vec<Transform<T>> = Vec::with_capacity(nl);
        let mut group_root = Vec::new();
        for (i, link) in model.links.iter().enumerate() {
            match link.parent {
                Some(p) if link.ndof() == 0 => {
                    link_group[i] = link_group[p];
                    let g = group_from_body[p].compose(&parent_body_from_body_rest[i]);
                    group_from_body.push(g);
                }
                _ => {
                    link_group[i] = group_root.len();
                    group_root.push(i);
                    group_from_body.push(Transform::identity());
                }
            }
        }
        let ng = group_root.len();
        let group_parent: Vec<Option<usize>> = group_root
            .iter()
            .map(|&r| model.links[r].parent.map(|p| link_group[p]))
            .collect();
        let group_parent_from_joint_rest: Vec<Transform<T>> = group_root
            .iter()
            .map(|&r| match model.links[r].parent {
                Some(p) => group_from_body[p].compose(&pbj[r]),
                None => pbj[r],
            })
            .collect();
        let group_parent_from_group_rest = group_root
            .iter()
            .zip(&group_parent_from_joint_rest)
            .map(|(&r, x)| x.compose(&jb[r]))
            .collect();
        let mut group_mass = Vec::with_capacity(ng);
        let mut group_first_moment = Vec::with_capacity(ng);
        let mut group_inertia = Vec::with_capacity(ng);
        for g in 0..ng {
            let members = (0..nl)
                .filter(|&i| link_group[i] == g)
                .map(|i| (d.mass[i], &d.inertia[i], &group_from_body[i]));
            let (m, h, io) = composite_inertia(members);
            group_mass.push(m);
            group_first_moment.push(h);
            group_inertia.push(io);
        }

        let group_contact_points: Vec<Vec<Vector3<T>>> = d
            .contact_points
            .iter()
            .zip(&group_from_body)
            .map(|(pts, x)| pts.iter().map(|p| x.apply(p)).collect())
            .collect();
        let group_contact_points_re: Vec<Vec<Vector3<f64>>> = group_contact_points
            .iter()
            .map(|pts| pts.iter().map(|x| x.map(|e| e.re())).collect())
            .collect();
        let bounds = group_contact_points_re
            .iter()
            .map(|pts| {
                if pts.is_empty() {
                    return (Vector3::zeros(), 0.0);
                }
                let c = pts.iter().fold(Vector3::zeros(), |a, x| a + x) / pts.len() as f64;
                let r = pts.iter().map(|x| (x - c).norm()).fold(0.0, f64::max);
                (c, r)
            })
            .collect();
        let group_variable_points = model
            .variables
            .iter()
            .zip(&d.variable_points)
            .map(|(v, p)| {
                group_from_body[v.link]
                    .compose(&body_from_joint[v.link])
                    .apply(p)
            })
            .collect();
        Self {
            joint_from_body: jb,
            link_group,
            group_from_body,
            group_root,
            group_parent,
            group_parent_from_joint_rest,
            group_parent_from_group_rest,
            group_mass,
            group_first_moment,
            group_inertia,
            group_contact_points,
            group_contact_points_re,
            bounds,
            contact_scale: d.contact_scale.clone(),
            group_variable_points,
        }
    }

    /// The number of groups (composite bodies) RNEA runs over.
    pub fn ngroups(&self) -> usize {
        self.group_root.len()
    }

    /// Computes `I V = (I_O w + h × v, m v - h × w)` for the spatial inertia of group `g`
    /// (RBDA eq. 2.62, motion `(w, v)`, force `(n, f)`).
    #[inline]
    pub fn inertia_times<S: Real + Mixed<T>>(&self, g: usize, m: &Motion<S>) -> Force<S> {
        let h = &self.group_first_moment[g];
        Force {
            n: add3(&mv_dt(&self.group_inertia[g], &m.w), &cross_dt(h, &m.v)),
            f: sub3(&scale3_td(&m.v, self.group_mass[g]), &cross_dt(h, &m.w)),
        }
    }
}

/// Which force groups a residual evaluation includes.
#[derive(Clone, Copy, Debug)]
pub struct EvalFlags {
    /// Gravity and contact (external forces).
    pub external: bool,
    /// Joint springs, dampers and motors.
    pub passive: bool,
}

impl EvalFlags {
    /// Everything: the full dynamics residual.
    pub const ALL: EvalFlags = EvalFlags {
        external: true,
        passive: true,
    };
    /// Inertial terms only (for the mass matrix by unit accelerations).
    pub const INERTIAL: EvalFlags = EvalFlags {
        external: false,
        passive: false,
    };
}

/// Scratch buffers of one evaluation, reused between evaluations. Every array is per group
/// (see the module doc); per-link poses come from [`link_pose`]. Poses and joint subspaces are in
/// the position scalar `P`, twists and wrenches in `T` (the same unless velocities are seeded
/// alone, as for `∂r/∂qd`).
#[derive(Clone, Debug)]
pub struct Workspace<T: Real, P: Real = T> {
    /// Per group: world pose of the group frame.
    pub world_from_group: Vec<Transform<P>>,
    /// Per group: world pose of the group frame, values only.
    pub world_from_group_re: Vec<Transform<f64>>,
    /// Per group: the group frame in the parent group frame.
    pub parent_from_group: Vec<Transform<P>>,
    /// Per group: group twist (group coordinates).
    pub velocity: Vec<Motion<T>>,
    /// Per group: joint subspace columns in group coordinates.
    pub subspace: Vec<[Motion<P>; 3]>,
    /// Per group: joint twist `S qd` (group coordinates).
    pub joint_velocity: Vec<Motion<T>>,
    /// Per group: `dS/dt qd` in group coordinates.
    pub bias: Vec<Motion<T>>,
    /// Per group: external wrench (group coordinates).
    pub external: Vec<Force<T>>,
    /// Per group: wrench transmitted by the group's joint.
    pub force: Vec<Force<T>>,
    /// Per group: group acceleration.
    pub accel: Vec<Motion<T>>,
}

impl<T: Real, P: Real> Default for Workspace<T, P> {
    fn default() -> Self {
        Self {
            world_from_group: Vec::new(),
            world_from_group_re: Vec::new(),
            parent_from_group: Vec::new(),
            velocity: Vec::new(),
            subspace: Vec::new(),
            joint_velocity: Vec::new(),
            bias: Vec::new(),
            external: Vec::new(),
            force: Vec::new(),
            accel: Vec::new(),
        }
    }
}

/// Resizes `v` to `n` entries only when its length differs (contents are overwritten anyway).
#[inline]
fn fit<X: Clone>(v: &mut Vec<X>, n: usize, x: impl FnOnce() -> X) {
    if v.len() != n {
        v.resize(n, x());
    }
}

/// Computes group poses, group twists and joint subspaces for `(q, qd)` (RBDA eq. 5.14 forward
/// pass over groups): `X_g = G_p E_{pb,j0} Q_g E_jb`, `V_g = Ad(X_g^-1) V_p + S_g qd_g`.
pub fn kinematics<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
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
pub fn link_pose<D: Real, P: Real + Mixed<D>, T: Real>(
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
pub fn link_poses(prep: &Prepared<f64>, ws: &Workspace<f64>) -> Vec<Transform<f64>> {
    (0..prep.link_group.len())
        .map(|i| link_pose(prep, ws, i))
        .collect()
}

/// Computes the residual `out = ID(q, qd, acc) - tau_passive - tau_motor` (`tau_motor`: the
/// generalized motor forces of the step, see [`Model::motor_forces`]) by RNEA over groups
/// (RBDA eq. 5.7–5.12 with the composite inertias of eq. 2.62) and returns the force scale
/// `Σ_j |ID_j| + |tau_passive_j + tau_motor_j|` used by the relative Newton test.
#[allow(clippy::too_many_arguments)]
pub fn residual<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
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

/// Computes the world positions of all variables from the group poses of the last evaluation
/// (`W_g x`, with `x` pre-transformed into the group frame).
pub fn variables<D: Real, P: Real + Mixed<D>, T: Real>(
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

/// Computes the kinetic energy `½ Σ_g V_g^T I_g V_g` of the state `(q, qd)` (composite spatial
/// inertias, RBDA eq. 2.62).
pub fn kinetic_energy(model: &Model, prep: &Prepared<f64>, q: &[f64], qd: &[f64]) -> f64 {
    let mut ws = Workspace::default();
    kinematics(model, prep, q, qd, &mut ws);
    (0..prep.ngroups())
        .map(|g| 0.5 * ws.velocity[g].dot_force(&prep.inertia_times(g, &ws.velocity[g])))
        .sum()
}

/// Computes the gravitational potential energy `-Σ_g g · (m_g p_g + R_g h_g)` of the
/// configuration `q` (`m_g p_g + R_g h_g`: mass times world centre of mass of group `g`).
pub fn potential_energy(model: &Model, prep: &Prepared<f64>, q: &[f64]) -> f64 {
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
