//! The revolute joint: rotation by `q` about a fixed unit axis `a`.

use nalgebra::Vector3;

use super::{JointMotion, zero_columns};
use crate::sim::scalar::Real;
use crate::sim::spatial::{Motion, Transform, exp_so3};

/// Computes `Q = (exp(q a^), 0)`, `S = [a; 0]`, bias 0 (S is constant).
pub(super) fn motion<T: Real>(axis: &Vector3<T>, q: T) -> JointMotion<T> {
    let mut subspace = zero_columns();
    subspace[0] = Motion {
        w: *axis,
        v: Vector3::zeros(),
    };
    JointMotion {
        transform: Transform {
            rot: exp_so3(&(axis * q)),
            pos: Vector3::zeros(),
        },
        subspace,
        bias: Motion::zero(),
    }
}
