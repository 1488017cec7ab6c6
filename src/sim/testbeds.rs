//! Small reference models of the tests and benchmarks (compiled for the crate's unit tests and
//! with the feature `testbeds`, which the integration tests and benches turn on through the
//! crate's dev-dependency on itself; no user's build has them): pendulums, a four-joint finger
//! chain above the ground, a chain with every joint kind, and the reference finger models
//! ([`flip_box`], [`finger_reach`]) that `task2morph bench` also uses.

use super::builder::{BodySpec, LinkSpec, ModelBuilder};
use super::error::SimError;
use super::joint::JointKind;
use super::model::{ContactParams, Integrator, Model, SimOptions};
use super::rollout::{RecordOptions, simulate};

use super::finger_models::box_surface_points;
pub use super::finger_models::{finger_reach, flip_box};

/// A revolute pendulum about world y: a point mass `m` at distance `l` along x, gravity `-g z`.
pub fn pendulum(
    m: f64,
    l: f64,
    inertia: f64,
    damping: f64,
    integrator: Integrator,
    h: f64,
) -> Result<Model, SimError> {
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h,
        integrator,
        gravity: [0.0, 0.0, -9.81],
        ..SimOptions::default()
    });
    let body = BodySpec::point(m, inertia).at([l, 0.0, 0.0]);
    let link = b.add_link(
        LinkSpec::new(
            "pendulum",
            None,
            JointKind::Revolute {
                axis: [0.0, 1.0, 0.0],
            },
            [0.0; 3],
            body,
        )
        .damping(damping),
    );
    b.add_motor(link, -1.0, 1.0);
    b.add_variable("bob", link, [l, 0.0, 0.0]);
    b.build()
}

/// A four-joint finger chain hanging from a fixed root at height 0 above the ground at
/// `z = -ground_depth`: revolute joints about y with damping `damping`, box links of length 2
/// with `points_per_link` contact points each, motors of range `±torque`.
pub fn finger_chain(
    points_per_link: usize,
    damping: f64,
    torque: f64,
    ground_depth: f64,
    integrator: Integrator,
) -> Result<Model, SimError> {
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h: 5e-3,
        integrator,
        gravity: [0.0, 0.0, -980.0],
        ..SimOptions::default()
    });
    b.ground([0.0, 0.0, -ground_depth], [0.0, 0.0, 1.0]);
    let contact = ContactParams {
        kn: 1e5,
        kt: 5e3,
        mu: 1.5,
        kd: 30.0,
        onset: 0.0,
    };
    let mut parent = None;
    for k in 0..4 {
        let size = [2.0, 1.0, 1.0];
        let body = BodySpec {
            contact_points: box_surface_points(size, [0.0; 3], points_per_link),
            ..BodySpec::cuboid(size, 1.0).at([1.0, 0.0, 0.0])
        };
        let body = BodySpec {
            cuboid: None,
            ..body
        };
        let axis = JointKind::Revolute {
            axis: [0.0, 1.0, 0.0],
        };
        let off = if k == 0 { [0.0; 3] } else { [2.0, 0.0, 0.0] };
        let link = b
            .add_link(LinkSpec::new(&format!("link{k}"), parent, axis, off, body).damping(damping));
        b.add_motor(link, -torque, torque);
        b.add_ground_contact(link, contact);
        parent = Some(link);
    }
    b.add_variable("tip", 3, [2.0, 0.0, 0.0]);
    b.build()
}

/// Asserts that the one prismatic dof of `m` (a body of `mass` on four contact points of
/// stiffness `kn`, released at rest) sinks to the static depth `m g / (4 kn)` within 1% after
/// 600 steps.
pub fn assert_rests_on_four_points(m: &Model, mass: f64, kn: f64) {
    let r = simulate(
        m,
        &[0.0],
        &[0.0],
        &vec![vec![]; 600],
        RecordOptions::default(),
    )
    .unwrap();
    let sink = -r.states.last().unwrap().q[0];
    let expected = mass * 980.0 / (4.0 * kn);
    eprintln!("resting depth {sink:.6e}, m g / (N kn) = {expected:.6e}");
    assert!(
        ((sink - expected) / expected).abs() < 0.01,
        "sink {sink} vs {expected}"
    );
}
