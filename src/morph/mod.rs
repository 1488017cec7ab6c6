//! Cage-based finger morphology.
//!
//! The designer's 9 parameters P ([`design`]) move the 14 handles of each component's box cage
//! ([`cage`]); mean-value coordinates ([`mvc`]), computed once per component, deform the
//! component meshes ([`components`], [`library`]); the deformed geometry gives the simulator its
//! parameters S ([`FingerSimParams`]), exactly differentiable with dual numbers. [`export`]
//! writes a deformed finger as OBJ meshes plus a URDF.

pub mod cage;
pub mod components;
pub mod design;
pub mod error;
pub mod export;
pub mod fs;
pub mod geometry;
pub mod handle_map;
pub mod library;
pub mod mesh;
pub mod mvc;
pub mod obj_io;
pub mod params;
pub mod scalar;

pub use cage::{Cage, CageDims, NUM_HANDLES};
pub use design::{FingerSimParams, finger_sim_params, sim_params_with_jacobian};
pub use error::MorphError;
pub use geometry::{BodyGeometry, FingerGeometry, finger_geometry};
pub use library::{Component, ComponentLibrary};
pub use mesh::TriMesh;
pub use mvc::CageWeights;
pub use params::{DesignBounds, NUM_PARAMS, PARAM_KEYS, PARAM_NAMES, param_label, param_table};
pub use scalar::Scalar;
