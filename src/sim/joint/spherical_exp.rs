//! The spherical joint in exponential coordinates: `Q = exp(q^)`.
//!
//! The chart is singular at `|q| = 2π`; the finger tasks stay far from it.

use nalgebra::Vector3;

use super::JointMotion;
use crate::sim::mixed::{cross_dt, dot_dt, lift, mul_d};
use crate::sim::scalar::{Mixed, Real};
use crate::sim::spatial::{Motion, Transform, exp_so3, right_jacobian_coeffs, skew};

/// Computes `Q = exp(r^)`, `S = [Jr(r); 0]` (right Jacobian of SO(3)) and the bias
/// `dJr/dt ṙ = -ȧ (r × ṙ) + ḃ r × (r × ṙ) + b ṙ × (r × ṙ)` with `ȧ = a'(θ²) 2 r·ṙ`.
pub(super) fn motion<P: Real, T: Real + Mixed<P>>(q: &[P], qd: &[T]) -> JointMotion<P, T> {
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
    let dth2 = dot_dt(&r, &rd) * T::cst(2.0);
    let (adot, bdot) = (mul_d(dth2, da), mul_d(dth2, db));
    let rxrd = cross_dt(&r, &rd);
    let bias_w = -(rxrd * adot) + cross_dt(&r, &rxrd) * bdot + rd.cross(&rxrd) * lift::<P, T>(b);
    JointMotion {
        transform: Transform {
            rot: exp_so3(&r),
            pos: zero,
        },
        subspace: [col(0), col(1), col(2)],
        bias: Motion {
            w: bias_w,
            v: Vector3::zeros(),
        },
    }
}
