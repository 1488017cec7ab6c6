//! Differentiable articulated rigid-body simulation with penalty contact.
//!
//! Reduced coordinates (RedMax, Wang et al. 2019), implicit BDF1/BDF2 integration with an
//! SDIRK2 start, Newton with the exact Jacobian, and an adjoint backward pass giving exact
//! gradients with respect to controls, the initial state and the simulation parameters.

// Index loops over dofs, dual directions and xyz mirror the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod adjoint;
pub mod benchmarks;
pub mod builder;
pub mod contact;
pub mod convex;
pub mod convex_contact;
pub mod crba;
pub mod data;
pub mod dual;
pub mod dynamics;
pub mod error;
mod forward;
pub mod integrator;
pub mod joint;
pub mod kinematics;
pub mod mixed;
pub mod model;
pub mod newton;
mod object_pair;
pub mod params;
pub mod partials;
pub mod rollout;
pub mod scalar;
pub mod spatial;
mod sweep;
mod tape;
pub mod testbeds;

pub use adjoint::{Gradients, LossPartials};
pub use builder::{BodySpec, LinkSpec, ModelBuilder};
pub use error::SimError;
pub use joint::JointKind;
pub use model::{ContactParams, Integrator, Model, NewtonOptions, NewtonPolicy, SimOptions};
pub use params::{SimParamKind, SimParams};
pub use partials::Derivatives;
pub use rollout::{
    DesignDerivatives, RecordOptions, Rollout, RolloutStats, StepState, simulate,
    simulate_with_params,
};
