//! The revolute joint: rotation by `q` about a fixed unit axis `a`.

use nalgebra::{Matrix3, Vector3};

use super::{JointMotion, zero_columns};
use crate::sim::mixed::mul_d;
use crate::sim::scalar::Real;
use crate::sim::spatial::{Motion, Transform};

/// Computes `Q = (exp(q a^), 0)` by Rodrigues' formula for a unit axis,
/// `exp(q a^) = cos q 1 + sin q a^ + (1 - cos q) a a^T`, `S = [a; 0]`, bias 0 (S is constant).
#[inline(always)]
pub(super) fn motion<P: Real, T: Real>(axis: &[f64; 3], q: P) -> JointMotion<P, T> {
    let a = axis;
    let mut subspace = zero_columns();
    subspace[0] = Motion {
        w: Vector3::new(P::cst(a[0]), P::cst(a[1]), P::cst(a[2])),
        v: Vector3::zeros(),
    };
    let (s, c) = q.sin_cos();
    let omc = P::one() - c;
    let k = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
    let rot = Matrix3::from_fn(|i, j| {
        let e = mul_d(omc, a[i] * a[j]) + mul_d(s, k[i][j]);
        if i == j { e + c } else { e }
    });
    JointMotion {
        transform: Transform {
            rot,
            pos: Vector3::zeros(),
        },
        subspace,
        bias: Motion::zero(),
    }
}
