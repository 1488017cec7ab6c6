//! The reference finger models at P = 1, what `task2morph bench` times and the tests check:
//! the Flip Box scene (a 13-body finger, 363 contact points sampled on box-shaped links, a box
//! hinged about one edge) and the Finger Reach finger, built in code (the scenarios build theirs
//! from scene files, `task::scene_model`).

// `flip_box` and `finger_reach` are public through `testbeds`; without it, crate-private.
#![cfg_attr(not(any(test, feature = "testbeds")), allow(unreachable_pub))]

use std::f64::consts::PI;

use super::builder::{BodySpec, LinkSpec, ModelBuilder};
use super::error::SimError;
use super::joint::JointKind;
use super::model::{ContactParams, Integrator, Model, SimOptions};

/// Deterministic points on the surface of a box of side lengths `size` centred at `centre`
/// (a fixed low-discrepancy pattern over the six faces, area weighted).
pub(super) fn box_surface_points(size: [f64; 3], centre: [f64; 3], count: usize) -> Vec<[f64; 3]> {
    let [a, b, c] = size;
    let faces = [(0, b * c), (1, a * c), (2, a * b)];
    let total: f64 = 2.0 * faces.iter().map(|f| f.1).sum::<f64>();
    let mut pts = Vec::with_capacity(count);
    let golden = 0.618_033_988_749_895;
    for k in 0..count {
        // Pick a face by area with a van der Corput-like sequence, then a point on it.
        let t = ((k as f64 + 0.5) * golden).fract() * total;
        let mut acc = 0.0;
        let mut chosen = (0, 1.0);
        'outer: for side in [1.0, -1.0] {
            for &(axis, area) in &faces {
                acc += area;
                if t <= acc {
                    chosen = (axis, side);
                    break 'outer;
                }
            }
        }
        let (axis, side) = chosen;
        let u = ((k as f64 + 0.5) / count as f64 * 7.0).fract() - 0.5;
        let v = ((k as f64 + 0.5) * 0.754_877_666_246_692_7).fract() - 0.5;
        let mut p = [0.0; 3];
        let (i1, i2) = ((axis + 1) % 3, (axis + 2) % 3);
        p[axis] = side * 0.5 * size[axis];
        p[i1] = u * size[i1];
        p[i2] = v * size[i2];
        pts.push([p[0] + centre[0], p[1] + centre[1], p[2] + centre[2]]);
    }
    pts
}

/// Contact point counts of the 13 finger bodies (docs/scenarios.md §2.3).
const FINGER_POINT_COUNTS: [usize; 13] = [4, 6, 8, 8, 32, 57, 8, 32, 57, 8, 32, 57, 54];

/// The Flip Box scene at P = 1 with box-shaped links: a 13-body finger (free2d root rotated
/// 180° about x, knuckle abduction about z, three flexion joints about y; masses of
/// docs/scenarios.md §2.2), `points_scale` × the reference contact point counts sampled on the link
/// boxes, the ground at z = -10 and a box `(a, b, c)` hinged about its near bottom edge at
/// `(x, y, -10)`. Inputs: 7 (root 3, four joints).
pub fn flip_box(
    box_x: f64,
    box_y: f64,
    size: [f64; 3],
    points_scale: f64,
) -> Result<Model, SimError> {
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h: 5e-3,
        integrator: Integrator::Bdf2,
        gravity: [0.0, 0.0, -980.0],
        ..SimOptions::default()
    });
    b.ground([0.0, 0.0, -10.0], [0.0, 0.0, 1.0]);
    let params = |kn, kt, mu, kd| ContactParams {
        kn,
        kt,
        mu,
        kd,
        onset: 0.0,
    };
    let finger_ground = params(1e6, 5e3, 1.5, 30.0);
    let finger_box = params(5e5, 2.5e3, 1.5, 300.0);
    let box_ground = params(5e6, 5e3, 0.8, 300.0);
    let finger = add_finger(&mut b, JointKind::Free2d, [PI, 0.0, 0.0], points_scale, 1e6);
    let [a, _, c] = size;
    let boxl = b.add_link(
        LinkSpec::new(
            "box",
            None,
            JointKind::Revolute {
                axis: [0.0, -1.0, 0.0],
            },
            [box_x, box_y, -10.0],
            BodySpec::cuboid(size, 1.0).at([a / 2.0, 0.0, c / 2.0]),
        )
        .damping(1e4),
    );
    for &l in &finger {
        b.add_ground_contact(l, finger_ground);
        b.add_cuboid_contact(l, boxl, finger_box);
    }
    b.add_ground_contact(boxl, box_ground);
    b.add_variable("fingertip", finger[12], [1.105, 0.0, 1.3]);
    b.add_variable("box_point", boxl, [a, 0.0, 2.0 * c / 3.0]);
    b.build()
}

/// The Finger Reach finger at P = 1: a fixed root, four actuated joints (±6e5), no gravity,
/// no contact; the fingertip is the variable.
pub fn finger_reach() -> Result<Model, SimError> {
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h: 5e-3,
        integrator: Integrator::Bdf2,
        gravity: [0.0; 3],
        ..SimOptions::default()
    });
    let finger = add_finger(&mut b, JointKind::Fixed, [0.0; 3], 1.0, 6e5);
    b.add_variable("fingertip", finger[12], [1.105, 0.0, 1.3]);
    b.build()
}

/// Adds the 13-link finger (masses of docs/scenarios.md §2.2, box-shaped contact point sets of
/// `points_scale` × the reference counts) with the given root joint and rest rotation, and
/// motors of range `±torque` on every moving joint. Returns the link indices.
fn add_finger(
    b: &mut ModelBuilder,
    root: JointKind,
    root_rotation: [f64; 3],
    points_scale: f64,
    torque: f64,
) -> Vec<usize> {
    let rev_y = JointKind::Revolute {
        axis: [0.0, 1.0, 0.0],
    };
    let rev_z = JointKind::Revolute {
        axis: [0.0, 0.0, 1.0],
    };
    let fixed = JointKind::Fixed;
    let jp = (13.9256, [15.690, 12.769, 12.769]);
    let ph = (15.8184, [17.822, 16.129, 16.129]);
    // (name, joint, joint offset, body offset, (mass, inertia), box dimensions)
    type Row = (&'static str, JointKind, f64, f64, (f64, [f64; 3]), [f64; 3]);
    let spec: [Row; 13] = [
        (
            "palm",
            root.clone(),
            0.0,
            0.35,
            (3.6288, [3.949, 3.323, 0.922]),
            [0.7, 1.6, 3.24],
        ),
        (
            "knuckle_parent",
            fixed.clone(),
            0.7,
            0.575,
            (16.863, [18.179, 22.609, 16.824]),
            [1.15, 1.6, 3.24],
        ),
        (
            "knuckle_child",
            rev_z,
            1.15,
            0.8,
            (16.863, [18.179, 22.609, 16.824]),
            [1.6, 2.6, 2.6],
        ),
        (
            "joint_parent0",
            fixed.clone(),
            1.6,
            0.54,
            jp,
            [1.08, 2.6, 2.6],
        ),
        (
            "joint_child0",
            rev_y.clone(),
            1.08,
            0.49,
            jp,
            [0.98, 2.6, 2.6],
        ),
        ("phalanx0", fixed.clone(), 0.98, 1.17, ph, [2.34, 2.6, 2.6]),
        (
            "joint_parent1",
            fixed.clone(),
            2.34,
            0.54,
            jp,
            [1.08, 2.6, 2.6],
        ),
        (
            "joint_child1",
            rev_y.clone(),
            1.08,
            0.49,
            jp,
            [0.98, 2.6, 2.6],
        ),
        ("phalanx1", fixed.clone(), 0.98, 1.17, ph, [2.34, 2.6, 2.6]),
        (
            "joint_parent2",
            fixed.clone(),
            2.34,
            0.54,
            jp,
            [1.08, 2.6, 2.6],
        ),
        ("joint_child2", rev_y, 1.08, 0.49, jp, [0.98, 2.6, 2.6]),
        ("phalanx2", fixed.clone(), 0.98, 1.17, ph, [2.34, 2.6, 2.6]),
        (
            "tip",
            fixed,
            2.34,
            1.105,
            (14.9396, [16.832, 14.497, 14.497]),
            [2.21, 2.6, 2.6],
        ),
    ];
    let mut parent = None;
    let mut links = Vec::new();
    for (k, (name, joint, joff, boff, (mass, inertia), dims)) in spec.into_iter().enumerate() {
        let count = ((FINGER_POINT_COUNTS[k] as f64 * points_scale).round() as usize).max(1);
        let body = BodySpec {
            mass,
            inertia,
            translation: [boff, 0.0, 0.0],
            rotation: [0.0; 3],
            contact_points: box_surface_points(dims, [0.0; 3], count),
            contact_scale: 1.0,
            cuboid: None,
        };
        let moving = joint.ndof() > 0;
        let mut link = LinkSpec::new(name, parent, joint, [joff, 0.0, 0.0], body);
        if k == 0 {
            link = link.rotated(root_rotation);
            if moving {
                link = link.damping(1e4);
            }
        } else if moving {
            link = link.damping(1e5);
        }
        let idx = b.add_link(link);
        if moving {
            b.add_motor(idx, -torque, torque);
        }
        links.push(idx);
        parent = Some(idx);
    }
    links
}
