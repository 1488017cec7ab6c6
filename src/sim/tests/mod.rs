//! Unit tests of the simulator's stages (residual, CRBA, kinematics, partials) on the reference
//! models of `testbeds`: physics invariants and analytic solutions, the composite bodies of fixed
//! joints, the tape's velocity partials. (Tests through the public API are in `tests/suite/`.)

mod fixed_chains;
pub(super) mod models;
mod partials;
mod physics;
