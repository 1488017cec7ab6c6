//! The free2d joint: `q = (x, y, θ)`, translation `(x, y, 0)` and rotation `θ` about local z.

use nalgebra::{Matrix3, Vector3};

use super::JointMotion;
use crate::sim::mixed::scale3_dt;
use crate::sim::scalar::{Mixed, Real};
use crate::sim::spatial::{Motion, Transform};

/// Computes `Q = (Rz(θ), (x, y, 0))`, `S = [[0; R^T e_x], [0; R^T e_y], [e_z; 0]]` and
/// bias `dS/dt qd = [0; -ω × R^T (ẋ, ẏ, 0)]` with `ω = (0, 0, θ̇)` (since `d(R^T)/dt = -ω^ R^T`).
#[inline(always)]
pub(super) fn motion<P: Real, T: Real + Mixed<P>>(q: &[P], qd: &[T]) -> JointMotion<P, T> {
    let z = P::zero();
    let o = P::one();
    let (s, c) = q[2].sin_cos();
    let rot = Matrix3::new(c, -s, z, s, c, z, z, z, o);
    let ex = Vector3::new(c, -s, z); // R^T e_x
    let ey = Vector3::new(s, c, z); // R^T e_y
    let zero = Vector3::zeros();
    let v_lin = scale3_dt(&ex, qd[0]) + scale3_dt(&ey, qd[1]);
    let omega = Vector3::new(T::zero(), T::zero(), qd[2]);
    JointMotion {
        transform: Transform {
            rot,
            pos: Vector3::new(q[0], q[1], z),
        },
        subspace: [
            Motion { w: zero, v: ex },
            Motion { w: zero, v: ey },
            Motion {
                w: Vector3::new(z, z, o),
                v: zero,
            },
        ],
        bias: Motion {
            w: Vector3::zeros(),
            v: -omega.cross(&v_lin),
        },
    }
}
