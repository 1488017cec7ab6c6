//! Differentiable articulated rigid-body simulation with penalty contact.
//!
//! Reduced coordinates (RedMax, Wang et al. 2019), implicit BDF1/BDF2 integration with an
//! SDIRK2 start, Newton with the exact Jacobian, and an adjoint backward pass giving exact
//! gradients with respect to controls, the initial state and the simulation parameters.
//!
//! The API: a [`Model`] (built by [`ModelBuilder`] from [`LinkSpec`]s, or from a scene file by
//! `task`), [`simulate`] / [`simulate_with_params`] giving a [`Rollout`], and
//! [`Rollout::backward`] turning [`LossPartials`] into [`Gradients`]. The stages behind it
//! (kinematics, RNEA residual, CRBA, contact, Newton, tape, adjoint) are private files; their
//! tests are unit tests (`sim/tests/`). The test fixtures (`testbeds`, `benchmarks`) are public
//! only with the feature `testbeds` (the integration tests' and benches').

// Index loops over dofs, dual directions and xyz mirror the equations they implement.
#![allow(clippy::needless_range_loop)]
// Every `pub` item is re-exported below or marked `pub(crate)` (scripts/check_unused_pub.py).
#![deny(unreachable_pub)]

mod adjoint;
#[cfg(feature = "testbeds")]
pub mod benchmarks;
// Without the feature, the `bench` command's episodes are the crate's own (`cli::bench`).
#[cfg(not(feature = "testbeds"))]
#[allow(unreachable_pub)]
pub(crate) mod benchmarks;
mod builder;
mod contact;
mod convex;
mod convex_contact;
mod crba;
mod data;
mod dual;
mod dynamics;
mod error;
mod finger_models;
mod forward;
mod integrator;
mod joint;
mod kinematics;
mod mixed;
mod model;
mod newton;
mod object_pair;
mod params;
mod partials;
mod rollout;
mod scalar;
mod spatial;
mod sweep;
mod tape;
#[cfg(any(test, feature = "testbeds"))]
pub mod testbeds;
#[cfg(test)]
mod tests;

pub use adjoint::{Gradients, LossPartials};
pub use builder::{BodySpec, LinkSpec, ModelBuilder};
pub use contact::ContactForce;
pub use convex::{ConvexHull, HullFace, HullFeature, rotation_vector};
pub use error::SimError;
pub use joint::{JointKind, JointMotion};
pub use kinematics::world_link_poses;
pub use model::{
    ContactParams, ConvexContact, CuboidContact, GroundContact, Integrator, Link, Model, Motor,
    NewtonOptions, NewtonPolicy, SimOptions, Variable,
};
pub use params::{SimParamKind, SimParams};
pub use partials::Derivatives;
pub use rollout::{
    DesignDerivatives, RecordOptions, Rollout, RolloutStats, StepState, simulate,
    simulate_with_params,
};
pub use scalar::{Dual, Mixed, Real, from_num_dual};
pub use spatial::{Force, Motion, Transform};
