//! Cage-based finger morphology.
//!
//! The designer's 9 parameters P ([`DesignBounds`], [`PARAM_NAMES`]) move the 14 handles of each
//! component's box [`Cage`]; mean-value coordinates ([`CageWeights`]), computed once per
//! component, deform the component meshes ([`ComponentLibrary`]); the deformed geometry gives the
//! simulator its parameters S ([`FingerSimParams`]), exactly differentiable with dual numbers.
//! [`export_finger`] writes a deformed finger as OBJ meshes plus a URDF.

// Every `pub` item is re-exported below or marked `pub(crate)` (scripts/check_unused_pub.py).
#![deny(unreachable_pub)]

mod cage;
mod components;
mod design;
mod error;
mod export;
mod fs;
mod geometry;
mod handle_map;
mod library;
mod mesh;
mod mvc;
mod obj_io;
mod params;
mod pose;
mod scalar;

pub use cage::{CAGE_FACES, Cage, CageDims, NUM_HANDLES};
pub use design::{
    BODIES, BodyRole, FingerBody, FingerJoint, FingerSimParams, NUM_BODIES, finger_sim_params,
    sim_params_with_jacobian,
};
pub use error::MorphError;
pub use export::{END_EFFECTOR_MASS_G, export_finger};
pub use geometry::{BodyGeometry, FingerGeometry, finger_geometry};
pub use handle_map::params_moving_body;
pub use library::{Component, ComponentLibrary, parse_contacts};
pub use mesh::TriMesh;
pub use mvc::CageWeights;
pub use obj_io::{load_obj, load_obj_str, obj_string, write_obj};
pub use params::{DesignBounds, NUM_PARAMS, PARAM_KEYS, PARAM_NAMES, param_label, param_table};
pub use pose::Pose;
pub use scalar::Scalar;
