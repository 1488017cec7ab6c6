//! Reference models only the unit tests use: the double pendulum with its analytic equations
//! (`physics`) and a chain with every joint kind (`partials`, `sim::sweep`'s tests).

use crate::sim::builder::{BodySpec, LinkSpec, ModelBuilder};
use crate::sim::error::SimError;
use crate::sim::finger_models::box_surface_points;
use crate::sim::joint::JointKind;
use crate::sim::model::{ContactParams, Integrator, Model, SimOptions};

/// A planar double pendulum in the x–z plane (axes about world y, θ from the x axis):
/// links of length `l1` with centre of mass offsets `c1`, `c2`, masses `m1`, `m2`, inertias about
/// the centre of mass `i1`, `i2` (about y), gravity `-g z`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn double_pendulum(
    m1: f64,
    m2: f64,
    l1: f64,
    c1: f64,
    c2: f64,
    i1: f64,
    i2: f64,
    g: f64,
    integrator: Integrator,
    h: f64,
) -> Result<Model, SimError> {
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h,
        integrator,
        gravity: [0.0, 0.0, -g],
        ..SimOptions::default()
    });
    // Rotation about -y so that positive θ lifts the x axis towards +z.
    let axis = JointKind::Revolute {
        axis: [0.0, -1.0, 0.0],
    };
    let body1 = BodySpec {
        inertia: [i1, i1, i1],
        ..BodySpec::point(m1, i1).at([c1, 0.0, 0.0])
    };
    let body2 = BodySpec {
        inertia: [i2, i2, i2],
        ..BodySpec::point(m2, i2).at([c2, 0.0, 0.0])
    };
    let l1_idx = b.add_link(LinkSpec::new("upper", None, axis.clone(), [0.0; 3], body1));
    b.add_link(LinkSpec::new(
        "lower",
        Some(l1_idx),
        axis,
        [l1, 0.0, 0.0],
        body2,
    ));
    b.build()
}

/// A chain with every joint kind (spherical-exp root, then planar, prismatic, revolute and
/// free2d links, damped), each link with 12 contact points against a ground plane at
/// `z = -0.6` that cuts through it, contact onset 0.01 (both onset branches occur).
pub(crate) fn every_joint_chain() -> Result<Model, SimError> {
    every_joint_chain_with(EveryJointChain::default())
}

/// Variations of [`every_joint_chain`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct EveryJointChain {
    /// Every link's contact scale.
    pub(crate) contact_scale: f64,
    /// A fixed link after the planar one (a composite group).
    pub(crate) fixed_link: bool,
    /// A variable on every link.
    pub(crate) variables: bool,
}

impl Default for EveryJointChain {
    fn default() -> Self {
        Self {
            contact_scale: 1.0,
            fixed_link: false,
            variables: false,
        }
    }
}

/// [`every_joint_chain`] with the variations of `v`.
pub(crate) fn every_joint_chain_with(v: EveryJointChain) -> Result<Model, SimError> {
    let mut b = ModelBuilder::new();
    b.ground([0.0, 0.0, -0.6], [0.0, 0.0, 1.0]);
    let contact = ContactParams {
        kn: 2e4,
        kt: 1e3,
        mu: 0.8,
        kd: 20.0,
        onset: 0.01,
    };
    let body = |mass: f64| BodySpec {
        mass,
        inertia: [0.05 * mass, 0.07 * mass, 0.06 * mass],
        translation: [0.2, 0.05, -0.1],
        rotation: [0.1, -0.2, 0.3],
        contact_points: box_surface_points([0.5, 0.3, 0.3], [0.0; 3], 12),
        contact_scale: v.contact_scale,
        cuboid: None,
    };
    let s = 1.0 / 3f64.sqrt();
    let mut joints = vec![
        JointKind::SphericalExp,
        JointKind::Planar {
            axis0: [1.0, 0.0, 0.0],
            axis1: [0.0, 0.6, 0.8],
        },
        JointKind::Prismatic {
            axis: [0.0, 0.0, 1.0],
        },
        JointKind::Revolute { axis: [s, -s, s] },
        JointKind::Free2d,
    ];
    if v.fixed_link {
        joints.insert(2, JointKind::Fixed);
    }
    let mut parent = None;
    for (k, joint) in joints.into_iter().enumerate() {
        let l = b.add_link(
            LinkSpec::new(
                &format!("l{k}"),
                parent,
                joint,
                [0.4, 0.1, -0.05],
                body(1.0 + 0.3 * k as f64),
            )
            .rotated([0.2, 0.1, -0.1 * k as f64])
            .damping(0.4),
        );
        b.add_ground_contact(l, contact);
        if v.variables {
            b.add_variable(&format!("v{k}"), l, [0.1, -0.2, 0.3]);
        }
        parent = Some(l);
    }
    b.build()
}
