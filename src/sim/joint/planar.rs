//! The planar (two-translation) joint: `q0 a0 + q1 a1`, no rotation.

use nalgebra::Vector3;

use super::{JointMotion, zero_columns};
use crate::sim::scalar::Real;
use crate::sim::spatial::{Motion, Transform};

/// Computes `Q = (I, q0 a0 + q1 a1)`, `S = [[0; a0], [0; a1]]`, bias 0.
#[inline(always)]
pub(super) fn motion<P: Real, T: Real>(
    a0: &Vector3<P>,
    a1: &Vector3<P>,
    q0: P,
    q1: P,
) -> JointMotion<P, T> {
    let mut subspace = zero_columns();
    subspace[0] = Motion {
        w: Vector3::zeros(),
        v: *a0,
    };
    subspace[1] = Motion {
        w: Vector3::zeros(),
        v: *a1,
    };
    JointMotion {
        transform: Transform::from_translation(a0 * q0 + a1 * q1),
        subspace,
        bias: Motion::zero(),
    }
}
