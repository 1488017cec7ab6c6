//! The prismatic joint: translation by `q` along a fixed unit axis `a`.

use nalgebra::Vector3;

use super::{JointMotion, zero_columns};
use crate::sim::scalar::Real;
use crate::sim::spatial::{Motion, Transform};

/// Computes `Q = (I, q a)`, `S = [0; a]`, bias 0.
#[inline(always)]
pub(super) fn motion<P: Real, T: Real>(axis: &Vector3<P>, q: P) -> JointMotion<P, T> {
    let mut subspace = zero_columns();
    subspace[0] = Motion {
        w: Vector3::zeros(),
        v: *axis,
    };
    JointMotion {
        transform: Transform::from_translation(axis * q),
        subspace,
        bias: Motion::zero(),
    }
}
