//! The per-evaluation working data of the simulator, apart from the stages that fill it (as
//! MuJoCo's `mjData` is apart from its pipeline): [`Prepared`], what a design `S` makes of the
//! model's link tree (link groups, composite inertias, contact and variable points in group
//! frames), and [`Workspace`], the per-group scratch of one evaluation (poses, twists, joint
//! subspaces, wrenches, accelerations) written by [`kinematics`](super::kinematics),
//! [`contact`](super::contact) and [`dynamics`](super::dynamics).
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

use nalgebra::{Matrix3, Vector3};

use super::contact::ActivePoint;
use super::mixed::{cross_dt, mv_dt, scale3_td};
use super::model::Model;
use super::params::SimParams;
use super::scalar::{Mixed, Real};
use super::spatial::{Force, Motion, Transform, add3, dot, scale3, sub3};

/// Per-link geometry and per-group composite inertia prepared from a design, in scalar `T`.
#[derive(Clone, Debug)]
pub(crate) struct Prepared<T: Real> {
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

/// The link frames of a design: each link's rest joint frame in its parent's joint frame and its
/// body frame in its joint frame, and what they compose to.
struct LinkFrames<T: Real> {
    /// `E_ji`, the body frame in the joint frame.
    joint_from_body: Vec<Transform<T>>,
    /// `E_ji^-1`.
    body_from_joint: Vec<Transform<T>>,
    /// The joint rest frame in the parent body frame, `E_{pb,j0} = E_{j_p b_p}^-1 E_{pj0}`.
    parent_body_from_joint_rest: Vec<Transform<T>>,
    /// The body frame at rest in the parent body frame, `E_{pb,j0} E_ji`.
    parent_body_from_body_rest: Vec<Transform<T>>,
}

impl<T: Real> LinkFrames<T> {
    /// The frames of design `d` for `model`'s links.
    fn new(model: &Model, d: &SimParams<T>) -> Self {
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
        Self {
            joint_from_body: jb,
            body_from_joint,
            parent_body_from_joint_rest: pbj,
            parent_body_from_body_rest,
        }
    }
}

/// The link groups: `(link_group, group_from_body, group_root)`. Roots are links with dofs or
/// without a parent; fixed children join the group of their parent with the constant pose
/// `G_i = G_p E_{pb,b,i}`.
fn link_groups<T: Real>(
    model: &Model,
    frames: &LinkFrames<T>,
) -> (Vec<usize>, Vec<Transform<T>>, Vec<usize>) {
    let nl = model.links.len();
    let mut link_group = vec![0; nl];
    let mut group_from_body: Vec<Transform<T>> = Vec::with_capacity(nl);
    let mut group_root = Vec::new();
    for (i, link) in model.links.iter().enumerate() {
        match link.parent {
            Some(p) if link.ndof() == 0 => {
                link_group[i] = link_group[p];
                let g = group_from_body[p].compose(&frames.parent_body_from_body_rest[i]);
                group_from_body.push(g);
            }
            _ => {
                link_group[i] = group_root.len();
                group_root.push(i);
                group_from_body.push(Transform::identity());
            }
        }
    }
    (link_group, group_from_body, group_root)
}

/// Per group, the composite inertia `(m, h, I_O)` of its member links ([`composite_inertia`]).
#[allow(clippy::type_complexity)]
fn group_inertias<T: Real>(
    d: &SimParams<T>,
    link_group: &[usize],
    group_from_body: &[Transform<T>],
    ng: usize,
) -> (Vec<T>, Vec<Vector3<T>>, Vec<Matrix3<T>>) {
    let mut group_mass = Vec::with_capacity(ng);
    let mut group_first_moment = Vec::with_capacity(ng);
    let mut group_inertia = Vec::with_capacity(ng);
    for g in 0..ng {
        let members = (0..link_group.len())
            .filter(|&i| link_group[i] == g)
            .map(|i| (d.mass[i], &d.inertia[i], &group_from_body[i]));
        let (m, h, io) = composite_inertia(members);
        group_mass.push(m);
        group_first_moment.push(h);
        group_inertia.push(io);
    }
    (group_mass, group_first_moment, group_inertia)
}

/// The bounding sphere (centre, radius) of each link's contact points (zero for none).
fn contact_bounds(points: &[Vec<Vector3<f64>>]) -> Vec<(Vector3<f64>, f64)> {
    points
        .iter()
        .map(|pts| {
            if pts.is_empty() {
                return (Vector3::zeros(), 0.0);
            }
            let c = pts.iter().fold(Vector3::zeros(), |a, x| a + x) / pts.len() as f64;
            let r = pts.iter().map(|x| (x - c).norm()).fold(0.0, f64::max);
            (c, r)
        })
        .collect()
}

impl<T: Real> Prepared<T> {
    /// Computes the transforms, the link groups, their composite inertias and the contact
    /// bounds of a design for `model`'s link tree, in that order.
    pub(crate) fn new(model: &Model, d: &SimParams<T>) -> Self {
        let frames = LinkFrames::new(model, d);
        let (link_group, group_from_body, group_root) = link_groups(model, &frames);
        let ng = group_root.len();
        let group_parent: Vec<Option<usize>> = group_root
            .iter()
            .map(|&r| model.links[r].parent.map(|p| link_group[p]))
            .collect();
        let group_parent_from_joint_rest: Vec<Transform<T>> = group_root
            .iter()
            .map(|&r| match model.links[r].parent {
                Some(p) => group_from_body[p].compose(&frames.parent_body_from_joint_rest[r]),
                None => frames.parent_body_from_joint_rest[r],
            })
            .collect();
        let group_parent_from_group_rest = group_root
            .iter()
            .zip(&group_parent_from_joint_rest)
            .map(|(&r, x)| x.compose(&frames.joint_from_body[r]))
            .collect();
        let (group_mass, group_first_moment, group_inertia) =
            group_inertias(d, &link_group, &group_from_body, ng);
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
        let bounds = contact_bounds(&group_contact_points_re);
        let group_variable_points = model
            .variables
            .iter()
            .zip(&d.variable_points)
            .map(|(v, p)| {
                group_from_body[v.link]
                    .compose(&frames.body_from_joint[v.link])
                    .apply(p)
            })
            .collect();
        Self {
            joint_from_body: frames.joint_from_body,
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
    pub(crate) fn ngroups(&self) -> usize {
        self.group_root.len()
    }

    /// Computes `I V = (I_O w + h × v, m v - h × w)` for the spatial inertia of group `g`
    /// (RBDA eq. 2.62, motion `(w, v)`, force `(n, f)`).
    #[inline]
    pub(crate) fn inertia_times<S: Real + Mixed<T>>(&self, g: usize, m: &Motion<S>) -> Force<S> {
        let h = &self.group_first_moment[g];
        Force {
            n: add3(&mv_dt(&self.group_inertia[g], &m.w), &cross_dt(h, &m.v)),
            f: sub3(&scale3_td(&m.v, self.group_mass[g]), &cross_dt(h, &m.w)),
        }
    }
}

/// Scratch buffers of one evaluation, reused between evaluations. Every array is per group
/// (see the module doc); per-link poses come from [`link_pose`](super::kinematics::link_pose). Poses and joint subspaces are in
/// the position scalar `P`, twists and wrenches in `T` (the same unless velocities are seeded
/// alone, as for `∂r/∂qd`).
#[derive(Clone, Debug)]
pub(super) struct Workspace<T: Real, P: Real = T> {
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
    /// The active contact points of the last evaluation, in values, recorded only when `Some`
    /// (what the analytical partials of [`super::partials`] linearise).
    pub(crate) active: Option<Vec<ActivePoint>>,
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
            active: None,
        }
    }
}

/// Resizes `v` to `n` entries only when its length differs (contents are overwritten anyway).
#[inline]
pub(crate) fn fit<X: Clone>(v: &mut Vec<X>, n: usize, x: impl FnOnce() -> X) {
    if v.len() != n {
        v.resize(n, x());
    }
}
