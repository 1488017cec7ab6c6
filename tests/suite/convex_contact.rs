//! Contact against convex hulls (docs/simulator.md §3, "Convex objects"): a box-shaped hull
//! reproduces the cuboid path's rollout, adjoint gradients on a rounded cylinder (prism) task
//! agree with central differences, and a box resting on a hull sinks to `m g/(N kn)`.

use std::sync::Arc;

use crate::common::{check_all_gradients, random_controls};
use task2morph::sim::ConvexContact;
use task2morph::sim::ConvexHull;
use task2morph::sim::testbeds::flip_box;
use task2morph::sim::{
    BodySpec, ContactParams, Integrator, JointKind, LinkSpec, Model, ModelBuilder, RecordOptions,
    SimOptions, simulate,
};

/// The Flip Box testbed with its box's contacts moved to the convex path on `hull` (box body
/// coordinates).
fn with_hull(mut m: Model, hull: ConvexHull) -> Model {
    let boxl = m.link_index("box").expect("box link");
    m.links[boxl].convex = Some(Arc::new(hull));
    m.convex_contacts = m
        .cuboid_contacts
        .drain(..)
        .map(|c| ConvexContact {
            point_link: c.point_link,
            hull_link: c.box_link,
            params: c.params,
        })
        .collect();
    m
}

/// The corners of a box of `size` centred at the origin.
fn box_corners(size: [f64; 3]) -> Vec<[f64; 3]> {
    let mut pts = Vec::new();
    for sx in [-0.5, 0.5] {
        for sy in [-0.5, 0.5] {
            for sz in [-0.5, 0.5] {
                pts.push([sx * size[0], sy * size[1], sz * size[2]]);
            }
        }
    }
    pts
}

/// Controls that bend the finger down and sweep it towards the box.
fn sweep(steps: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut controls = random_controls(steps, 7, 0.1, seed);
    for u in controls.iter_mut() {
        u[0] += 0.3;
    }
    controls
}

#[test]
fn a_box_hull_gives_the_cuboid_rollout() {
    let size = [4.0, 4.0, 9.0];
    let cuboid = flip_box(19.5, 0.0, size, 0.25).unwrap();
    // The cuboid path's rounded distance is the log-sum-exp of its faces with τ = 0.1 × the
    // smallest half side; the hull path with the same smoothing computes the same function, its
    // six terms summed in parry's face order instead of the cuboid's.
    let tau = 0.1 * 2.0;
    let hull = with_hull(
        cuboid.clone(),
        ConvexHull::from_points(&box_corners(size))
            .unwrap()
            .with_smoothing(tau),
    );
    let controls = sweep(60, 3);
    let opts = RecordOptions {
        contacts: true,
        ..RecordOptions::default()
    };
    let n = cuboid.ndof;
    let clock = std::time::Instant::now();
    let a = simulate(&cuboid, &vec![0.0; n], &vec![0.0; n], &controls, opts).unwrap();
    let cuboid_s = clock.elapsed().as_secs_f64();
    let clock = std::time::Instant::now();
    let b = simulate(&hull, &vec![0.0; n], &vec![0.0; n], &controls, opts).unwrap();
    // For information only (a test build, one run each): the hull path's cost against the
    // cuboid's.
    eprintln!(
        "rollout: cuboid {cuboid_s:.4} s, box hull {:.4} s",
        clock.elapsed().as_secs_f64()
    );
    let touches: usize = b
        .contacts
        .iter()
        .map(|c| c.iter().filter(|f| f.other.is_some()).count())
        .sum();
    let angle = b.states.last().unwrap().q[n - 1];
    eprintln!("box contacts {touches}, final box angle {angle}");
    assert!(
        touches > 20 && angle.abs() > 1e-3,
        "the finger must push the box"
    );
    let mut worst: f64 = 0.0;
    for (sa, sb) in a.states.iter().zip(&b.states) {
        for (x, y) in sa.q.iter().zip(&sb.q) {
            worst = worst.max((x - y).abs());
        }
    }
    eprintln!("largest |q_cuboid − q_hull| over the rollout: {worst:.3e}");
    // Round-off in the face sums, carried through Newton's 1e-12 relative tolerance.
    assert!(worst < 1e-9, "the rollouts differ by {worst:e}");
}

#[test]
fn rounded_cylinder_task_gradients_match_central_differences() {
    // A 12-sided prism (axis along y) of radius 2 rounded by 0.2 in place of the box: points meet
    // its faces, its side edges and its vertices.
    let size = [4.0, 4.0, 4.0];
    let mut pts = Vec::new();
    for k in 0..12 {
        let t = std::f64::consts::TAU * (k as f64 + 0.5) / 12.0;
        for y in [-2.0, 2.0] {
            pts.push([1.8 * t.cos(), y, 1.8 * t.sin()]);
        }
    }
    let hull = ConvexHull::from_points(&pts).unwrap().with_radius(0.2);
    let mut m = with_hull(flip_box(18.5, 0.0, size, 0.25).unwrap(), hull);
    m.options.newton.rtol = 1e-14;
    m.options.integrator = Integrator::Bdf2;
    m.set_contact_onset(0.02);
    let n = m.ndof;
    let controls = sweep(50, 5);
    let r = simulate(
        &m,
        &vec![0.0; n],
        &vec![0.0; n],
        &controls,
        RecordOptions {
            contacts: true,
            ..Default::default()
        },
    )
    .unwrap();
    let touches: usize = r
        .contacts
        .iter()
        .map(|c| c.iter().filter(|f| f.other.is_some()).count())
        .sum();
    eprintln!("cylinder contacts {touches}");
    assert!(touches > 0, "the finger must touch the cylinder");
    let worst = check_all_gradients(&m, &vec![0.0; n], &vec![0.0; n], &controls, 5e-5, 1e-5);
    eprintln!("worst relative error {worst:.2e}");
}

#[test]
fn a_box_resting_on_a_hull_sinks_mg_over_n_kn() {
    // A fixed hexagonal slab (top face at z = 0) and a 6 × 6 × 6 box on a vertical slider
    // resting on it by its four bottom corners.
    let (size, kn) = ([6.0, 6.0, 6.0], 5e6);
    let mut slab = Vec::new();
    for k in 0..6 {
        let t = std::f64::consts::TAU * k as f64 / 6.0;
        for z in [-2.0, 0.0] {
            slab.push([12.0 * t.cos(), 12.0 * t.sin(), z]);
        }
    }
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h: 5e-3,
        integrator: Integrator::Bdf2,
        gravity: [0.0, 0.0, -980.0],
        ..SimOptions::default()
    });
    let floor = b.add_link(LinkSpec::new(
        "slab",
        None,
        JointKind::Fixed,
        [0.0; 3],
        BodySpec::point(1.0, 1.0),
    ));
    b.set_convex(floor, Arc::new(ConvexHull::from_points(&slab).unwrap()));
    let body = BodySpec::cuboid(size, 1.0);
    let mass = body.mass;
    let boxl = b.add_link(
        LinkSpec::new(
            "box",
            None,
            JointKind::Prismatic {
                axis: [0.0, 0.0, 1.0],
            },
            [0.0, 0.0, 3.0],
            body,
        )
        .damping(2e4),
    );
    b.add_convex_contact(
        boxl,
        floor,
        ContactParams {
            kn,
            kt: 5e3,
            mu: 0.8,
            kd: 300.0,
            onset: 0.0,
        },
    );
    let m = b.build().unwrap();
    task2morph::sim::testbeds::assert_rests_on_four_points(&m, mass, kn);
}
