//! The fixed joint: no motion.

use super::{JointMotion, zero_columns};
use crate::sim::scalar::Real;
use crate::sim::spatial::{Motion, Transform};

/// Computes `Q = I`, no subspace columns, zero bias.
pub(super) fn motion<P: Real, T: Real>() -> JointMotion<P, T> {
    JointMotion {
        transform: Transform::identity(),
        subspace: zero_columns(),
        bias: Motion::zero(),
    }
}
