//! Joint types: each gives its local transform `Q(q)`, its motion subspace `S(q)` (columns map
//! `qd` to the joint frame's twist relative to its rest frame, expressed in the moving joint
//! frame, `S qd = (Q^-1 dQ/dt)^∨`) and the bias term `dS/dt · qd`.
//!
//! Derivatives of these with respect to `q` (and of everything built from them) come exactly
//! from evaluating the same code on dual numbers, so no hand-written `dS/dq` is needed.

mod fixed;
mod free2d;
mod planar;
mod prismatic;
mod revolute;
mod spherical_exp;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::scalar::{Mixed, Real};
use super::spatial::{Motion, Transform};

/// The kind of a joint, with its constant data (axes in the joint's rest frame, unit length).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JointKind {
    /// No degrees of freedom.
    Fixed,
    /// Rotation by `q` about `axis`.
    Revolute {
        /// Unit rotation axis.
        axis: [f64; 3],
    },
    /// Translation by `q` along `axis`.
    Prismatic {
        /// Unit translation axis.
        axis: [f64; 3],
    },
    /// Two translations, `q0 axis0 + q1 axis1` (no rotation).
    Planar {
        /// First unit translation axis.
        axis0: [f64; 3],
        /// Second unit translation axis.
        axis1: [f64; 3],
    },
    /// Planar rigid motion: translation `(x, y, 0)` and rotation `θ` about local z.
    Free2d,
    /// Three rotational dofs in exponential coordinates, `Q = exp(q^)`.
    SphericalExp,
}

/// The kinematic quantities of one joint at `(q, qd)`: the position-dependent ones in the scalar
/// `P` of `q`, the bias in the scalar `T` of `qd` (the same unless velocities are seeded alone).
#[derive(Clone, Copy, Debug)]
pub struct JointMotion<P: Real, T: Real = P> {
    /// `Q(q)`: the moving joint frame in its rest frame.
    pub transform: Transform<P>,
    /// Columns of `S(q)`; only the first `ndof` are meaningful.
    pub subspace: [Motion<P>; 3],
    /// `dS/dt · qd`.
    pub bias: Motion<T>,
}

impl JointKind {
    /// The number of degrees of freedom.
    pub fn ndof(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => 1,
            JointKind::Planar { .. } => 2,
            JointKind::Free2d | JointKind::SphericalExp => 3,
        }
    }

    /// The axes this joint declares (checked to be unit vectors when a model is built).
    pub fn axes(&self) -> Vec<[f64; 3]> {
        match self {
            JointKind::Revolute { axis } | JointKind::Prismatic { axis } => vec![*axis],
            JointKind::Planar { axis0, axis1 } => vec![*axis0, *axis1],
            _ => vec![],
        }
    }

    /// A short name of the kind, as used in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute { .. } => "revolute",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::Planar { .. } => "planar",
            JointKind::Free2d => "free2d",
            JointKind::SphericalExp => "spherical-exp",
        }
    }

    /// Computes `Q(q)`, `S(q)` and `dS/dt qd` for this joint (`q`, `qd` of length `ndof`).
    #[inline(always)]
    pub fn motion<P: Real, T: Real + Mixed<P>>(&self, q: &[P], qd: &[T]) -> JointMotion<P, T> {
        let axis = |a: &[f64; 3]| Vector3::new(P::cst(a[0]), P::cst(a[1]), P::cst(a[2]));
        match self {
            JointKind::Fixed => fixed::motion(),
            JointKind::Revolute { axis: a } => revolute::motion(a, q[0]),
            JointKind::Prismatic { axis: a } => prismatic::motion(&axis(a), q[0]),
            JointKind::Planar { axis0, axis1 } => {
                planar::motion(&axis(axis0), &axis(axis1), q[0], q[1])
            }
            JointKind::Free2d => free2d::motion(q, qd),
            JointKind::SphericalExp => spherical_exp::motion(q, qd),
        }
    }
}

/// Three zero twists (unused subspace columns).
fn zero_columns<T: Real>() -> [Motion<T>; 3] {
    [Motion::zero(), Motion::zero(), Motion::zero()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::spatial::Transform;
    use nalgebra::Matrix3;

    fn kinds() -> Vec<JointKind> {
        let s = 1.0 / 3f64.sqrt();
        vec![
            JointKind::Revolute { axis: [s, -s, s] },
            JointKind::Prismatic {
                axis: [0.0, 0.6, 0.8],
            },
            JointKind::Planar {
                axis0: [1.0, 0.0, 0.0],
                axis1: [0.0, 0.0, 1.0],
            },
            JointKind::Free2d,
            JointKind::SphericalExp,
        ]
    }

    fn unskew(m: &Matrix3<f64>) -> Vector3<f64> {
        Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
    }

    // Computes the twist (Q^-1 dQ/dt)^∨ by central differences along qd.
    fn fd_twist(kind: &JointKind, q: &[f64], qd: &[f64]) -> Motion<f64> {
        let eps = 1e-6;
        let at = |s: f64| -> Transform<f64> {
            let qs: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + s * b).collect();
            kind.motion(&qs, qd).transform
        };
        let q0 = kind.motion(q, qd).transform;
        let (qp, qm) = (at(eps), at(-eps));
        let drot = (qp.rot - qm.rot) / (2.0 * eps);
        let dpos = (qp.pos - qm.pos) / (2.0 * eps);
        Motion {
            w: unskew(&(q0.rot.transpose() * drot)),
            v: q0.rot.transpose() * dpos,
        }
    }

    fn s_times_qd(m: &JointMotion<f64>, qd: &[f64]) -> Motion<f64> {
        let mut out = Motion::zero();
        for (k, &v) in qd.iter().enumerate() {
            out = out.add(&m.subspace[k].scale(v));
        }
        out
    }

    #[test]
    fn subspace_matches_definition_for_every_kind() {
        for kind in kinds() {
            let n = kind.ndof();
            let q: Vec<f64> = [0.3, -0.8, 1.1][..n].to_vec();
            let qd: Vec<f64> = [0.7, 0.2, -0.5][..n].to_vec();
            let m = kind.motion(&q, &qd);
            let fd = fd_twist(&kind, &q, &qd);
            let an = s_times_qd(&m, &qd);
            assert!(
                (fd.w - an.w).norm() < 1e-8 && (fd.v - an.v).norm() < 1e-8,
                "{}: S qd mismatch",
                kind.name()
            );
        }
    }

    #[test]
    fn bias_is_time_derivative_of_subspace() {
        for kind in kinds() {
            let n = kind.ndof();
            let q: Vec<f64> = [0.3, -0.8, 1.1][..n].to_vec();
            let qd: Vec<f64> = [0.7, 0.2, -0.5][..n].to_vec();
            let eps = 1e-6;
            let sq = |s: f64| {
                let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * b).collect();
                s_times_qd(&kind.motion(&qs, &qd), &qd)
            };
            let (p, m) = (sq(eps), sq(-eps));
            let fd_w = (p.w - m.w) / (2.0 * eps);
            let fd_v = (p.v - m.v) / (2.0 * eps);
            let bias = kind.motion(&q, &qd).bias;
            assert!(
                (fd_w - bias.w).norm() < 1e-8 && (fd_v - bias.v).norm() < 1e-8,
                "{}: bias mismatch",
                kind.name()
            );
        }
    }

    #[test]
    fn rotations_stay_orthonormal() {
        for kind in kinds() {
            let n = kind.ndof();
            let q: Vec<f64> = [2.3, -1.8, 3.1][..n].to_vec();
            let r = kind.motion(&q, &q).transform.rot;
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-13);
        }
    }
}
