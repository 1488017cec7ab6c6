//! The generalized-force residual by the recursive Newton–Euler algorithm (Featherstone, RBDA
//! ch. 5, body coordinates), with gravity, joint springs and dampers, motors and penalty contact.
//!
//! `residual(q, qd, acc) = ID(q, qd, acc) - tau_passive(q, qd) - tau_motor(u)`, where the
//! inverse dynamics `ID = M(q) acc + C(q, qd) - J^T f_ext(q, qd)` includes gravity and contact.
//! An implicit step solves `residual(q, qd(q), Δ(q)/(c h²)) = 0`, which equals the RedMax form
//! `M Δ - c h² f = 0` divided by `c h²`. Evaluated on dual numbers this gives the exact Newton
//! matrix (including `dM/dq Δ`) and every partial the adjoint needs.

use nalgebra::Vector3;

use super::contact::{self, ContactForce};
use super::design::DesignParams;
use super::model::Model;
use super::scalar::Real;
use super::spatial::{Force, Motion, Transform, add3, mtv, scale3, sub3};

/// Per-link geometry and inertia prepared from a design, in scalar `T`.
#[derive(Clone, Debug)]
pub struct Prepared<T: Real> {
    /// Per link: the joint rest frame in the parent *body* frame (world for roots),
    /// `E_{pb,j0} = E_{j_p, b_p}^{-1} E_{pj0}`.
    pub parent_body_from_joint_rest: Vec<Transform<T>>,
    /// Per link: the joint rest frame in the parent *joint* frame, `E_pj0`.
    pub parent_joint_from_joint_rest: Vec<Transform<T>>,
    /// Per link: the body frame in the joint frame, `E_ji`.
    pub joint_from_body: Vec<Transform<T>>,
    /// Per link: the joint frame in the body frame, `E_ji^-1`.
    pub body_from_joint: Vec<Transform<T>>,
    /// Per link: `E_{pb,j0} E_ji`, the constant parent-body-from-body transform of fixed joints.
    pub parent_body_from_body_rest: Vec<Transform<T>>,
    /// Per link: mass.
    pub mass: Vec<T>,
    /// Per link: principal inertia.
    pub inertia: Vec<Vector3<T>>,
    /// Per link: contact points (body coordinates).
    pub contact_points: Vec<Vec<Vector3<T>>>,
    /// Per link: contact points, values only (for activity tests).
    pub contact_points_re: Vec<Vec<Vector3<f64>>>,
    /// Per link: bounding sphere (centre in body coordinates, radius) of the contact points.
    pub bounds: Vec<(Vector3<f64>, f64)>,
    /// Per link: contact stiffness scale.
    pub contact_scale: Vec<T>,
    /// Per variable: point in its link's joint frame.
    pub variable_points: Vec<Vector3<T>>,
}

impl<T: Real> Prepared<T> {
    /// Computes the transforms and bounds of a design for `model`'s link tree.
    pub fn new(model: &Model, d: &DesignParams<T>) -> Self {
        let nl = model.links.len();
        let pj: Vec<Transform<T>> = (0..nl)
            .map(|i| {
                Transform::from_rotvec_translation(&d.joint_rotation[i], d.joint_translation[i])
            })
            .collect();
        let jb: Vec<Transform<T>> = (0..nl)
            .map(|i| Transform::from_rotvec_translation(&d.body_rotation[i], d.body_translation[i]))
            .collect();
        let pbj: Vec<Transform<T>> = (0..nl)
            .map(|i| match model.links[i].parent {
                Some(p) => jb[p].inverse().compose(&pj[i]),
                None => pj[i],
            })
            .collect();
        let contact_points_re: Vec<Vec<Vector3<f64>>> = d
            .contact_points
            .iter()
            .map(|pts| pts.iter().map(|x| x.map(|e| e.re())).collect())
            .collect();
        let bounds = contact_points_re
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
        let body_from_joint = jb.iter().map(|t| t.inverse()).collect();
        let parent_body_from_body_rest = pbj
            .iter()
            .zip(&jb)
            .map(|(a, b): (&Transform<T>, &Transform<T>)| a.compose(b))
            .collect();
        Self {
            body_from_joint,
            parent_body_from_body_rest,
            parent_body_from_joint_rest: pbj,
            parent_joint_from_joint_rest: pj,
            joint_from_body: jb,
            mass: d.mass.clone(),
            inertia: d.inertia.clone(),
            contact_points: d.contact_points.clone(),
            contact_points_re,
            bounds,
            contact_scale: d.contact_scale.clone(),
            variable_points: d.variable_points.clone(),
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

/// Scratch buffers of one evaluation, reused between evaluations.
#[derive(Clone, Debug)]
pub struct Workspace<T: Real> {
    /// Per link: world pose of the body frame.
    pub world_from_body: Vec<Transform<T>>,
    /// Per link: world pose of the body frame, values only.
    pub world_from_body_re: Vec<Transform<f64>>,
    /// Per link: the body frame in the parent body frame.
    pub parent_from_body: Vec<Transform<T>>,
    /// Per link: body twist (body coordinates).
    pub velocity: Vec<Motion<T>>,
    /// Per link: joint subspace columns in body coordinates.
    pub subspace: Vec<[Motion<T>; 3]>,
    /// Per link: joint twist `S qd` (body coordinates).
    pub joint_velocity: Vec<Motion<T>>,
    /// Per link: `dS/dt qd` in body coordinates.
    pub bias: Vec<Motion<T>>,
    /// Per link: external wrench (body coordinates).
    pub external: Vec<Force<T>>,
    /// Per link: body wrench transmitted by the joint.
    pub force: Vec<Force<T>>,
    /// Per link: body acceleration.
    pub accel: Vec<Motion<T>>,
}

impl<T: Real> Default for Workspace<T> {
    fn default() -> Self {
        Self {
            world_from_body: Vec::new(),
            world_from_body_re: Vec::new(),
            parent_from_body: Vec::new(),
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

/// Computes joint and body poses, body twists and joint subspaces for `(q, qd)` (RBDA eq. 5.14
/// forward pass): `X_i = E_{pb,j0} Q_i E_ji`, `V_i = Ad(X_i^-1) V_p + S_i qd_i`.
pub fn kinematics<T: Real>(
    model: &Model,
    prep: &Prepared<T>,
    q: &[T],
    qd: &[T],
    ws: &mut Workspace<T>,
) {
    let nl = model.links.len();
    ws.world_from_body.resize(nl, Transform::identity());
    ws.world_from_body_re.resize(nl, Transform::identity());
    ws.parent_from_body.resize(nl, Transform::identity());
    ws.velocity.resize(nl, Motion::zero());
    ws.subspace.resize(nl, [Motion::zero(); 3]);
    ws.joint_velocity.resize(nl, Motion::zero());
    ws.bias.resize(nl, Motion::zero());
    for (i, link) in model.links.iter().enumerate() {
        let nd = link.ndof();
        let o = link.dof_offset;
        let jb = &prep.joint_from_body[i];
        // parent_from_body X_i: constant for fixed joints, E_{pb,j0} Q E_ji otherwise.
        let x = if nd == 0 {
            ws.subspace[i] = [Motion::zero(); 3];
            ws.joint_velocity[i] = Motion::zero();
            ws.bias[i] = Motion::zero();
            prep.parent_body_from_body_rest[i]
        } else {
            let jm = link.joint.motion(&q[o..o + nd], &qd[o..o + nd]);
            let mut vj = Motion::zero();
            for k in 0..nd {
                let s = jm.subspace[k].to_child(jb);
                ws.subspace[i][k] = s;
                vj = vj.add(&s.scale(qd[o + k]));
            }
            ws.joint_velocity[i] = vj;
            ws.bias[i] = jm.bias.to_child(jb);
            prep.parent_body_from_joint_rest[i]
                .compose(&jm.transform)
                .compose(jb)
        };
        ws.parent_from_body[i] = x;
        let (wb, v) = match link.parent {
            Some(p) => (
                ws.world_from_body[p].compose(&x),
                ws.velocity[p].to_child(&x).add(&ws.joint_velocity[i]),
            ),
            None => (x, ws.joint_velocity[i]),
        };
        ws.world_from_body[i] = wb;
        ws.world_from_body_re[i] = wb.re();
        ws.velocity[i] = v;
    }
}

/// Computes the world pose of link `i`'s joint frame from the last kinematics pass.
pub fn world_from_joint<T: Real>(prep: &Prepared<T>, ws: &Workspace<T>, i: usize) -> Transform<T> {
    ws.world_from_body[i].compose(&prep.body_from_joint[i])
}

/// Computes the residual `out = ID(q, qd, acc) - tau_passive - tau_motor` (`tau_motor`: the
/// generalized motor forces of the step, see [`Model::motor_forces`]) and returns the
/// force scale `Σ_j |ID_j| + |tau_passive_j + tau_motor_j|` used by the relative Newton test.
#[allow(clippy::too_many_arguments)]
pub fn residual<T: Real>(
    model: &Model,
    prep: &Prepared<T>,
    q: &[T],
    qd: &[T],
    acc: &[T],
    tau_motor: &[f64],
    flags: EvalFlags,
    ws: &mut Workspace<T>,
    out: &mut [T],
    report: Option<&mut Vec<ContactForce>>,
) -> f64 {
    let nl = model.links.len();
    kinematics(model, prep, q, qd, ws);
    ws.external.clear();
    ws.external.resize(nl, Force::zero());
    if flags.external {
        let g = Vector3::from(model.options.gravity).map(T::cst);
        for i in 0..nl {
            let gb = scale3(&mtv(&ws.world_from_body[i].rot, &g), prep.mass[i]);
            ws.external[i].f = add3(&ws.external[i].f, &gb);
        }
        contact::apply_contacts(model, prep, ws, report);
    }
    // Forward pass: accelerations and body wrenches (RBDA eq. 5.7–5.9).
    ws.force.clear();
    ws.force.resize(nl, Force::zero());
    ws.accel.clear();
    for (i, link) in model.links.iter().enumerate() {
        let o = link.dof_offset;
        let x = &ws.parent_from_body[i];
        let mut a = match link.parent {
            Some(p) => ws.accel[p].to_child(x),
            None => Motion::zero(),
        };
        for k in 0..link.ndof() {
            a = a.add(&ws.subspace[i][k].scale(acc[o + k]));
        }
        let v = ws.velocity[i];
        a = a
            .add(&ws.bias[i])
            .add(&v.cross_motion(&ws.joint_velocity[i]));
        let inertia = &prep.inertia[i];
        let m = prep.mass[i];
        let iv = Force {
            n: inertia.component_mul(&v.w),
            f: scale3(&v.v, m),
        };
        let ia = Force {
            n: inertia.component_mul(&a.w),
            f: scale3(&a.v, m),
        };
        let e = &ws.external[i];
        let gyro = v.cross_force(&iv);
        ws.force[i] = Force {
            n: sub3(&add3(&ia.n, &gyro.n), &e.n),
            f: sub3(&add3(&ia.f, &gyro.f), &e.f),
        };
        ws.accel.push(a);
    }
    // Backward pass: joint forces and wrench propagation to parents.
    let mut scale = 0.0;
    for i in (0..nl).rev() {
        let link = &model.links[i];
        let o = link.dof_offset;
        let f = ws.force[i];
        for k in 0..link.ndof() {
            let dof = o + k;
            let id = ws.subspace[i][k].dot_force(&f);
            let mut passive = T::zero();
            if flags.passive {
                passive = -(q[dof] - T::cst(link.rest[k])) * T::cst(link.stiffness)
                    - qd[dof] * T::cst(link.damping);
                passive += T::cst(tau_motor[dof]);
            }
            scale += id.re().abs() + passive.re().abs();
            out[dof] = id - passive;
        }
        if let Some(p) = link.parent {
            let fp = f.to_parent(&ws.parent_from_body[i]);
            ws.force[p] = ws.force[p].add(&fp);
        }
    }
    scale
}

/// Computes the world positions of all variables from the joint poses of the last evaluation.
pub fn variables<T: Real>(model: &Model, prep: &Prepared<T>, ws: &Workspace<T>) -> Vec<Vector3<T>> {
    model
        .variables
        .iter()
        .enumerate()
        .map(|(k, v)| world_from_joint(prep, ws, v.link).apply(&prep.variable_points[k]))
        .collect()
}

/// Computes the mass matrix `M(q)` column by column as `ID(q, 0, e_k)` without external or
/// passive forces (row-major `n × n`).
pub fn mass_matrix(
    model: &Model,
    prep: &Prepared<f64>,
    q: &[f64],
    ws: &mut Workspace<f64>,
) -> Vec<f64> {
    let n = model.ndof;
    let zero = vec![0.0; n];
    let mut e = vec![0.0; n];
    let mut col = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    for k in 0..n {
        e.fill(0.0);
        e[k] = 1.0;
        residual(
            model,
            prep,
            q,
            &zero,
            &e,
            &[],
            EvalFlags::INERTIAL,
            ws,
            &mut col,
            None,
        );
        for i in 0..n {
            m[i * n + k] = col[i];
        }
    }
    m
}

/// Computes the kinetic energy `½ Σ_i V_i^T Mm_i V_i` of the state `(q, qd)`.
pub fn kinetic_energy(model: &Model, prep: &Prepared<f64>, q: &[f64], qd: &[f64]) -> f64 {
    let mut ws = Workspace::default();
    kinematics(model, prep, q, qd, &mut ws);
    (0..model.links.len())
        .map(|i| {
            let v = &ws.velocity[i];
            0.5 * (prep.inertia[i].component_mul(&v.w).dot(&v.w)
                + prep.mass[i] * v.v.norm_squared())
        })
        .sum()
}

/// Computes the gravitational potential energy `-Σ_i m_i g · p_i` of the configuration `q`.
pub fn potential_energy(model: &Model, prep: &Prepared<f64>, q: &[f64]) -> f64 {
    let mut ws = Workspace::default();
    let zero = vec![0.0; q.len()];
    kinematics(model, prep, q, &zero, &mut ws);
    let g = Vector3::from(model.options.gravity);
    (0..model.links.len())
        .map(|i| -prep.mass[i] * g.dot(&ws.world_from_body[i].pos))
        .sum()
}
