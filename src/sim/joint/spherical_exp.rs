//! The spherical joint in exponential coordinates: `Q = exp(q^)`.
//!
//! The chart is singular at `|q| = 2π`; the finger tasks stay far from it.

use nalgebra::Vector3;

use super::JointMotion;
use crate::sim::scalar::Real;
use crate::sim::spatial::{Motion, Transform, exp_so3, right_jacobian_coeffs, skew};

/// Computes `Q = exp(r^)`, `S = [Jr(r); 0]` (right Jacobian of SO(3)) and the bias
/// `dJr/dt ṙ = -ȧ (r × ṙ) + ḃ r × (r × ṙ) + b ṙ × (r × ṙ)` with `ȧ = a'(θ²) 2 r·ṙ`.
pub(super) fn motion<T: Real>(q: &[T], qd: &[T]) -> JointMotion<T> {
    let r = Vector3::new(q[0], q[1], q[2]);
    let rd = Vector3::new(qd[0], qd[1], qd[2]);
    let (a, b, da, db) = right_jacobian_coeffs(r.dot(&r));
    let k = skew(&r);
    let jr = nalgebra::Matrix3::identity() - k * a + k * k * b;
    let zero = Vector3::zeros();
    let col = |i: usize| Motion {
        w: jr.column(i).into_owned(),
        v: zero,
    };
    let dth2 = r.dot(&rd) * T::cst(2.0);
    let (adot, bdot) = (da * dth2, db * dth2);
    let rxrd = r.cross(&rd);
    let bias_w = -(rxrd * adot) + r.cross(&rxrd) * bdot + rd.cross(&rxrd) * b;
    JointMotion {
        transform: Transform {
            rot: exp_so3(&r),
            pos: zero,
        },
        subspace: [col(0), col(1), col(2)],
        bias: Motion { w: bias_w, v: zero },
    }
}
