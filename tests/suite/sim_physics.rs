//! Physics invariants and analytic solutions: energy of an undamped pendulum under BDF2, the
//! double pendulum's analytic equations of motion (pointwise and along a trajectory), BDF2's
//! order of convergence, the resting depth of a box on penalty contact, and the CRBA mass matrix
//! against inverse dynamics by unit accelerations.

use task2morph::sim::crba::mass_matrix;
use task2morph::sim::data::{Prepared, Workspace};
use task2morph::sim::dynamics::{EvalFlags, kinetic_energy, potential_energy, residual};
use task2morph::sim::testbeds::{box_surface_points, double_pendulum, flip_box, pendulum};
use task2morph::sim::{
    BodySpec, ContactParams, Integrator, JointKind, LinkSpec, ModelBuilder, RecordOptions,
    SimOptions, simulate,
};

#[test]
fn undamped_pendulum_keeps_energy_under_bdf2() {
    let m = pendulum(1.0, 1.0, 1e-3, 0.0, Integrator::Bdf2, 5e-3).unwrap();
    let prep = Prepared::new(&m, &m.params);
    let steps = (2.0 / 5e-3) as usize;
    let r = simulate(
        &m,
        &[1.0],
        &[0.0],
        &vec![vec![0.0]; steps],
        RecordOptions::default(),
    )
    .unwrap();
    // Energy above the lowest configuration, so that "relative" means relative to the swing.
    let floor = -9.81 * 1.0;
    let energy = |q: &[f64], qd: &[f64]| {
        kinetic_energy(&m, &prep, q, qd) + potential_energy(&m, &prep, q) - floor
    };
    let e0 = energy(&r.states[0].q, &r.states[0].qd);
    let worst = r
        .states
        .iter()
        .map(|s| ((energy(&s.q, &s.qd) - e0) / e0).abs())
        .fold(0.0, f64::max);
    eprintln!("BDF2 energy drift over 2 s: {worst:.3e}");
    assert!(worst < 1e-3, "relative energy drift {worst:.3e} ≥ 1e-3");
    // BDF1 dissipates much more: the test can tell the integrators apart.
    let m1 = pendulum(1.0, 1.0, 1e-3, 0.0, Integrator::Bdf1, 5e-3).unwrap();
    let r1 = simulate(
        &m1,
        &[1.0],
        &[0.0],
        &vec![vec![0.0]; steps],
        RecordOptions::default(),
    )
    .unwrap();
    let s = r1.states.last().unwrap();
    let drift1 = ((energy(&s.q, &s.qd) - e0) / e0).abs();
    assert!(
        drift1 > 10.0 * worst,
        "BDF1 drift {drift1:.3e} should exceed BDF2's {worst:.3e}"
    );
}

// The analytic double pendulum of docs/simulator.md §6.5 (θ1 from x, θ2 relative).
struct Analytic {
    m1: f64,
    m2: f64,
    l1: f64,
    c1: f64,
    c2: f64,
    i1: f64,
    i2: f64,
    g: f64,
}

impl Analytic {
    // Computes M(θ) of the analytic model.
    fn mass(&self, th: &[f64]) -> [[f64; 2]; 2] {
        let c = th[1].cos();
        let m12 = self.i2 + self.m2 * (self.c2 * self.c2 + self.l1 * self.c2 * c);
        [
            [
                self.i1
                    + self.i2
                    + self.m1 * self.c1 * self.c1
                    + self.m2
                        * (self.l1 * self.l1 + self.c2 * self.c2 + 2.0 * self.l1 * self.c2 * c),
                m12,
            ],
            [m12, self.i2 + self.m2 * self.c2 * self.c2],
        ]
    }

    // Computes the right-hand side f_qvv + f_g of M θ̈ = f.
    fn force(&self, th: &[f64], thd: &[f64]) -> [f64; 2] {
        let k = self.m2 * self.l1 * self.c2 * th[1].sin();
        let c1 = th[0].cos();
        let c12 = (th[0] + th[1]).cos();
        [
            k * (2.0 * thd[0] * thd[1] + thd[1] * thd[1])
                - self.g * ((self.m1 * self.c1 + self.m2 * self.l1) * c1 + self.m2 * self.c2 * c12),
            -k * thd[0] * thd[0] - self.g * self.m2 * self.c2 * c12,
        ]
    }

    // Computes θ̈ = M^-1 f.
    fn accel(&self, th: &[f64], thd: &[f64]) -> [f64; 2] {
        let m = self.mass(th);
        let f = self.force(th, thd);
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [
            (m[1][1] * f[0] - m[0][1] * f[1]) / det,
            (-m[1][0] * f[0] + m[0][0] * f[1]) / det,
        ]
    }
}

#[test]
fn double_pendulum_matches_analytic_equations() {
    let a = Analytic {
        m1: 1.2,
        m2: 0.8,
        l1: 1.1,
        c1: 0.5,
        c2: 0.45,
        i1: 0.07,
        i2: 0.04,
        g: 9.81,
    };
    let model = double_pendulum(
        a.m1,
        a.m2,
        a.l1,
        a.c1,
        a.c2,
        a.i1,
        a.i2,
        a.g,
        Integrator::Bdf2,
        1e-3,
    )
    .unwrap();
    let prep = Prepared::new(&model, &model.params);
    let mut ws = Workspace::default();
    for (th, thd) in [
        ([0.3, -0.7], [1.1, -0.4]),
        ([-1.2, 2.1], [-0.3, 2.0]),
        ([2.5, 0.2], [0.0, 0.0]),
    ] {
        let m = mass_matrix(&model, &prep, &th, &mut ws);
        let ma = a.mass(&th);
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (m[i * 2 + j] - ma[i][j]).abs() < 1e-12,
                    "M[{i}][{j}] {} vs {}",
                    m[i * 2 + j],
                    ma[i][j]
                );
            }
        }
        // ID(q, qd, 0) with gravity = -(f_qvv + f_g).
        let mut out = [0.0; 2];
        residual(
            &model,
            &prep,
            &th,
            &thd,
            &[0.0, 0.0],
            &[0.0, 0.0],
            EvalFlags::ALL,
            &mut ws,
            &mut out,
            None,
        );
        let f = a.force(&th, &thd);
        for i in 0..2 {
            assert!(
                (out[i] + f[i]).abs() < 1e-12,
                "bias force {i}: {} vs {}",
                -out[i],
                f[i]
            );
        }
    }
    // A 0.5 s trajectory against RK4 with a tiny step.
    let (mut th, mut thd) = ([0.6, -0.4], [0.0, 0.5]);
    let h_ref = 1e-5;
    let rhs = |th: [f64; 2], thd: [f64; 2]| (thd, a.accel(&th, &thd));
    for _ in 0..(0.5 / h_ref) as usize {
        let (k1x, k1v) = rhs(th, thd);
        let add = |x: [f64; 2], d: [f64; 2], s: f64| [x[0] + s * d[0], x[1] + s * d[1]];
        let (k2x, k2v) = rhs(add(th, k1x, h_ref / 2.0), add(thd, k1v, h_ref / 2.0));
        let (k3x, k3v) = rhs(add(th, k2x, h_ref / 2.0), add(thd, k2v, h_ref / 2.0));
        let (k4x, k4v) = rhs(add(th, k3x, h_ref), add(thd, k3v, h_ref));
        for i in 0..2 {
            th[i] += h_ref / 6.0 * (k1x[i] + 2.0 * k2x[i] + 2.0 * k3x[i] + k4x[i]);
            thd[i] += h_ref / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        }
    }
    let r = simulate(
        &model,
        &[0.6, -0.4],
        &[0.0, 0.5],
        &vec![vec![]; 500],
        RecordOptions::default(),
    )
    .unwrap();
    let end = r.states.last().unwrap();
    let err = ((end.q[0] - th[0]).powi(2) + (end.q[1] - th[1]).powi(2)).sqrt();
    eprintln!("double pendulum, BDF2 h=1e-3 vs RK4 after 0.5 s: {err:.3e}");
    assert!(err < 2e-4, "trajectory error {err:.3e}");
}

// Computes the self-convergence order of an integrator on the undamped pendulum over 1 s:
// log2 of the ratio of successive differences of the final angle at h, h/2, h/4.
fn self_convergence_order(integrator: Integrator) -> f64 {
    let final_q = |h: f64| {
        let m = pendulum(1.0, 1.0, 1e-3, 0.0, integrator, h).unwrap();
        let steps = (1.0 / h).round() as usize;
        let controls = vec![vec![0.0]; steps];
        let r = simulate(&m, &[1.0], &[0.0], &controls, RecordOptions::default()).unwrap();
        r.states.last().unwrap().q[0]
    };
    let (a, b, c) = (final_q(4e-3), final_q(2e-3), final_q(1e-3));
    ((a - b) / (b - c)).abs().log2()
}

#[test]
fn bdf2_converges_with_order_two() {
    let order = self_convergence_order(Integrator::Bdf2);
    eprintln!("BDF2 self-convergence order: {order:.3}");
    assert!((1.8..2.2).contains(&order), "observed order {order}");
    let order1 = self_convergence_order(Integrator::Bdf1);
    eprintln!("BDF1 self-convergence order: {order1:.3}");
    assert!((0.8..1.2).contains(&order1), "BDF1 observed order {order1}");
}

#[test]
fn box_resting_on_ground_sinks_mg_over_n_kn() {
    let (size, kn) = ([6.0, 6.0, 6.0], 5e6);
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h: 5e-3,
        integrator: Integrator::Bdf2,
        gravity: [0.0, 0.0, -980.0],
        ..SimOptions::default()
    });
    b.ground([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    let body = BodySpec::cuboid(size, 1.0);
    let mass = body.mass;
    let link = b.add_link(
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
    b.add_ground_contact(
        link,
        ContactParams {
            kn,
            kt: 5e3,
            mu: 0.8,
            kd: 300.0,
            onset: 0.0,
        },
    );
    let m = b.build().unwrap();
    crate::common::assert_rests_on_four_points(&m, mass, kn);
}

/// One body of the fixed-joint test below: its joint rest frame in the parent joint frame and
/// its body frame in its joint frame (rotation vectors and translations), mass and inertia.
#[derive(Clone, Copy)]
struct Piece {
    joint_t: [f64; 3],
    joint_r: [f64; 3],
    body_t: [f64; 3],
    body_r: [f64; 3],
    mass: f64,
    inertia: [f64; 3],
    dims: [f64; 3],
}

/// The transform `(exp(r^), t)` as an nalgebra isometry.
fn iso(r: [f64; 3], t: [f64; 3]) -> nalgebra::Isometry3<f64> {
    nalgebra::Isometry3::new(nalgebra::Vector3::from(t), nalgebra::Vector3::from(r))
}

/// The rotation vector and translation of an isometry.
fn rt_of(x: &nalgebra::Isometry3<f64>) -> ([f64; 3], [f64; 3]) {
    (x.rotation.scaled_axis().into(), x.translation.vector.into())
}

/// Merges pieces `[joint 0 piece, fixed child, fixed grandchild, ...]` into one equivalent
/// body in the first piece's joint frame (principal axes by eigen-decomposition). Returns the
/// body spec with every piece's contact points, and each piece's joint frame in that joint frame.
fn merge(pieces: &[Piece], counts: &[usize]) -> (BodySpec, Vec<nalgebra::Isometry3<f64>>) {
    use nalgebra::{Matrix3, Rotation3, Vector3};
    let mut joints = Vec::new();
    let mut chain = nalgebra::Isometry3::identity();
    for (k, p) in pieces.iter().enumerate() {
        if k > 0 {
            chain *= iso(p.joint_r, p.joint_t);
        }
        joints.push(chain);
    }
    let bodies: Vec<_> = pieces
        .iter()
        .zip(&joints)
        .map(|(p, j)| j * iso(p.body_r, p.body_t))
        .collect();
    let m: f64 = pieces.iter().map(|p| p.mass).sum();
    let c = pieces
        .iter()
        .zip(&bodies)
        .fold(Vector3::zeros(), |a, (p, b)| {
            a + b.translation.vector * p.mass
        })
        / m;
    let mut ic = Matrix3::zeros();
    for (p, b) in pieces.iter().zip(&bodies) {
        let r = b.rotation.to_rotation_matrix().into_inner();
        let d = b.translation.vector - c;
        ic += r * Matrix3::from_diagonal(&Vector3::from(p.inertia)) * r.transpose()
            + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass;
    }
    let eig = ic.symmetric_eigen();
    let mut v = eig.eigenvectors;
    if v.determinant() < 0.0 {
        v.set_column(0, &(-v.column(0)));
    }
    let frame = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::from(c),
        nalgebra::UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(v)),
    );
    let mut points = Vec::new();
    for ((p, b), &n) in pieces.iter().zip(&bodies).zip(counts) {
        for x in box_surface_points(p.dims, [0.0; 3], n) {
            let xw = b * nalgebra::Point3::from(x);
            points.push((frame.inverse() * xw).coords.into());
        }
    }
    let (rot, pos) = rt_of(&frame);
    let body = BodySpec {
        mass: m,
        inertia: eig.eigenvalues.into(),
        translation: pos,
        rotation: rot,
        contact_points: points,
        contact_scale: 1.0,
        cuboid: None,
    };
    (body, joints)
}

/// A model of a Free2d root and a revolute child, each body split into a chain of fixed-joint
/// links with offsets and rotations (`split`), or merged into single equivalent bodies; plus a
/// hinged cuboid that is itself a fixed child of its hinge link (`split`) or the hinge's body.
fn fixed_chain_model(split: bool) -> task2morph::sim::Model {
    let piece = |jt, jr, bt, br, mass, inertia, dims| Piece {
        joint_t: jt,
        joint_r: jr,
        body_t: bt,
        body_r: br,
        mass,
        inertia,
        dims,
    };
    let root = [
        piece(
            [0.0; 3],
            [1.5, 0.0, 0.0],
            [0.2, 0.1, 0.05],
            [0.1, 0.2, -0.3],
            2.0,
            [0.3, 0.4, 0.5],
            [0.4, 0.3, 0.3],
        ),
        piece(
            [0.5, 0.1, -0.2],
            [0.3, -0.2, 0.4],
            [0.3, 0.0, 0.1],
            [-0.2, 0.5, 0.1],
            1.5,
            [0.2, 0.25, 0.3],
            [0.5, 0.3, 0.3],
        ),
        piece(
            [0.6, -0.1, 0.1],
            [0.0, 0.4, 0.2],
            [0.2, 0.05, 0.0],
            [0.3, 0.0, -0.4],
            1.0,
            [0.1, 0.15, 0.12],
            [0.3, 0.3, 0.3],
        ),
    ];
    let child = [
        piece(
            [0.4, 0.0, 0.2],
            [0.1, 0.0, 0.2],
            [0.25, 0.0, 0.0],
            [0.0, 0.3, 0.2],
            0.8,
            [0.08, 0.1, 0.09],
            [0.4, 0.25, 0.25],
        ),
        piece(
            [0.45, 0.05, -0.05],
            [-0.3, 0.2, 0.1],
            [0.15, -0.05, 0.05],
            [0.2, -0.1, 0.0],
            0.6,
            [0.05, 0.07, 0.06],
            [0.3, 0.25, 0.25],
        ),
    ];
    let counts = [12, 10, 9];
    let n = 1.0 / (0.2f64 * 0.2 + 1.0 + 0.1 * 0.1).sqrt();
    let axis = [0.2 * n, n, 0.1 * n];
    let mut b = ModelBuilder::new();
    b.options(SimOptions {
        h: 2e-3,
        integrator: Integrator::Bdf2,
        gravity: [0.0, 0.0, -9.81],
        newton: task2morph::sim::NewtonOptions {
            rtol: 1e-13,
            ..Default::default()
        },
    });
    b.ground([0.0, 0.0, -0.25], [0.0, 0.0, 1.0]);
    let contact = ContactParams {
        kn: 2e4,
        kt: 1e3,
        mu: 0.8,
        kd: 20.0,
        onset: 0.0,
    };
    let spec = |p: &Piece, count: usize| BodySpec {
        mass: p.mass,
        inertia: p.inertia,
        translation: p.body_t,
        rotation: p.body_r,
        contact_points: box_surface_points(p.dims, [0.0; 3], count),
        contact_scale: 1.0,
        cuboid: None,
    };
    let revolute = JointKind::Revolute { axis };
    let hinge = JointKind::Revolute {
        axis: [0.0, -1.0, 0.0],
    };
    let size = [0.6, 0.5, 0.4];
    let centre = [0.3, 0.0, 0.2];
    let (mh, ih) = (0.7, [0.02, 0.05, 0.03]);
    let boxbody = BodySpec::cuboid(size, 2.0);
    let (boxl, vars, point_links);
    if split {
        let mut parent = None;
        let mut links = Vec::new();
        for (k, p) in root.iter().chain(&child).enumerate() {
            let joint = match k {
                0 => JointKind::Free2d,
                3 => revolute.clone(),
                _ => JointKind::Fixed,
            };
            let count = if k < 3 { counts[k] } else { counts[k - 3] };
            let l = b.add_link(
                LinkSpec::new(&format!("l{k}"), parent, joint, p.joint_t, spec(p, count))
                    .rotated(p.joint_r)
                    .damping(if k == 0 || k == 3 { 0.5 } else { 0.0 }),
            );
            links.push(l);
            parent = Some(l);
        }
        point_links = links.clone();
        // The hinge body (rotated 90° about z) and the cuboid as its fixed child at the centre.
        let h = b.add_link(
            LinkSpec::new(
                "hinge",
                None,
                hinge,
                [1.6, 0.0, -0.24],
                BodySpec {
                    rotation: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
                    inertia: ih,
                    ..BodySpec::point(mh, 1.0).at(centre)
                },
            )
            .damping(0.3),
        );
        let rho = [0.2, -0.1, 0.3];
        let t = [0.3, 0.2, -0.1];
        let body_in_joint = iso(rho, t).inverse() * iso([0.0; 3], centre);
        let (br, bt) = rt_of(&body_in_joint);
        let mut body = boxbody.clone();
        body.rotation = br;
        body.translation = bt;
        boxl = b.add_link(LinkSpec::new("box", Some(h), JointKind::Fixed, t, body).rotated(rho));
        vars = [(links[2], [0.1, 0.2, 0.3]), (links[4], [0.3, 0.0, 0.0])];
    } else {
        let (s0, j0) = merge(&root, &counts);
        let (s1, j1) = merge(&child, &counts[..2]);
        let l0 = b.add_link(
            LinkSpec::new("s0", None, JointKind::Free2d, root[0].joint_t, s0)
                .rotated(root[0].joint_r)
                .damping(0.5),
        );
        let (r1, t1) = rt_of(&(j0[2] * iso(child[0].joint_r, child[0].joint_t)));
        let l1 = b.add_link(
            LinkSpec::new("s1", Some(l0), revolute, t1, s1)
                .rotated(r1)
                .damping(0.5),
        );
        point_links = vec![l0, l1];
        let p2 = j0[2] * nalgebra::Point3::new(0.1, 0.2, 0.3);
        let p4 = j1[1] * nalgebra::Point3::new(0.3, 0.0, 0.0);
        vars = [(l0, p2.coords.into()), (l1, p4.coords.into())];
        let mut body = boxbody.clone();
        body.mass += mh;
        // R_z(90°) diag(a, b, c) R_z^T = diag(b, a, c).
        body.inertia = [
            body.inertia[0] + ih[1],
            body.inertia[1] + ih[0],
            body.inertia[2] + ih[2],
        ];
        body.translation = centre;
        boxl = b.add_link(LinkSpec::new("box", None, hinge, [1.6, 0.0, -0.24], body).damping(0.3));
    }
    for &l in &point_links {
        b.add_ground_contact(l, contact);
        b.add_cuboid_contact(l, boxl, contact);
    }
    b.add_ground_contact(boxl, contact);
    b.add_variable("a", vars[0].0, vars[0].1);
    b.add_variable("b", vars[1].0, vars[1].1);
    b.build().unwrap()
}

/// Asserts `|a - b| ≤ tol · max(1, max |a|)` entrywise.
fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = a.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("{what}: max error {err:.3e} (scale {scale:.3e})");
    assert!(err <= tol * scale, "{what}: {a:?} vs {b:?}");
}

#[test]
fn fixed_joint_chains_match_single_equivalent_bodies() {
    use task2morph::sim::kinematics::variables;
    use task2morph::sim::scalar::{Dual, seeded, tangent};
    let split = fixed_chain_model(true);
    let single = fixed_chain_model(false);
    assert_eq!(split.links.len(), 7);
    assert_eq!(single.links.len(), 3);
    let ps = Prepared::new(&split, &split.params);
    let p1 = Prepared::new(&single, &single.params);
    assert_eq!(ps.ngroups(), 3);
    let (mut ws, mut w1) = (Workspace::default(), Workspace::default());
    let q = [0.15, -0.08, -0.35, 0.4, 0.3];
    let qd = [0.7, -0.4, 1.1, -0.9, 0.6];
    let acc = [3.0, -2.0, 5.0, 1.5, -4.0];
    let tau = [0.1, 0.2, -0.3, 0.4, 0.0];
    let (mut rs, mut r1) = ([0.0; 5], [0.0; 5]);
    let (mut cs, mut c1) = (Vec::new(), Vec::new());
    residual(
        &split,
        &ps,
        &q,
        &qd,
        &acc,
        &tau,
        EvalFlags::ALL,
        &mut ws,
        &mut rs,
        Some(&mut cs),
    );
    residual(
        &single,
        &p1,
        &q,
        &qd,
        &acc,
        &tau,
        EvalFlags::ALL,
        &mut w1,
        &mut r1,
        Some(&mut c1),
    );
    // Both contact kinds are active, so the test exercises them.
    let ground = cs.iter().filter(|c| c.other.is_none()).count();
    let cuboid = cs.len() - ground;
    eprintln!("active contacts: {ground} ground, {cuboid} cuboid");
    assert!(ground > 0 && cuboid > 0);
    assert_eq!(cs.len(), c1.len());
    assert_close("residual", &r1, &rs, 1e-10);
    let sum = |c: &[task2morph::sim::contact::ContactForce]| {
        c.iter().fold([0.0; 3], |a, f| {
            [a[0] + f.force[0], a[1] + f.force[1], a[2] + f.force[2]]
        })
    };
    assert_close("total contact force", &sum(&c1), &sum(&cs), 1e-10);
    assert_close(
        "variables",
        &variables(&single, &p1, &w1)
            .iter()
            .flat_map(|v| [v.x, v.y, v.z])
            .collect::<Vec<_>>(),
        &variables(&split, &ps, &ws)
            .iter()
            .flat_map(|v| [v.x, v.y, v.z])
            .collect::<Vec<_>>(),
        1e-10,
    );
    assert_close(
        "mass matrix",
        &mass_matrix(&single, &p1, &q, &mut w1),
        &mass_matrix(&split, &ps, &q, &mut ws),
        1e-10,
    );
    assert_close(
        "energy",
        &[
            kinetic_energy(&single, &p1, &q, &qd),
            potential_energy(&single, &p1, &q),
        ],
        &[
            kinetic_energy(&split, &ps, &q, &qd),
            potential_energy(&split, &ps, &q),
        ],
        1e-10,
    );
    // The exact Jacobian dr/dq on dual numbers.
    let jac = |m: &task2morph::sim::Model| {
        let p: Prepared<Dual<10>> = Prepared::new(m, &m.params.map(|&x| Dual::<10>::from(x)));
        let q8: Vec<Dual<10>> = (0..5).map(|i| seeded(q[i], i)).collect();
        let v8: Vec<Dual<10>> = (0..5).map(|i| seeded(qd[i], i + 5)).collect();
        let a8: Vec<Dual<10>> = acc.iter().map(|&x| Dual::<10>::from(x)).collect();
        let mut out = vec![Dual::<10>::from(0.0); 5];
        let mut w = Workspace::default();
        residual(
            m,
            &p,
            &q8,
            &v8,
            &a8,
            &tau,
            EvalFlags::ALL,
            &mut w,
            &mut out,
            None,
        );
        out.iter().flat_map(tangent).collect::<Vec<f64>>()
    };
    assert_close("dr/d(q, qd)", &jac(&single), &jac(&split), 1e-10);
    // A short rollout with contact.
    let controls = vec![vec![]; 40];
    let a = simulate(&single, &q, &qd, &controls, RecordOptions::default()).unwrap();
    let b = simulate(&split, &q, &qd, &controls, RecordOptions::default()).unwrap();
    let flat = |r: &task2morph::sim::Rollout<1>| {
        r.states
            .iter()
            .flat_map(|s| {
                s.q.iter()
                    .chain(&s.qd)
                    .copied()
                    .chain(s.variables.iter().flatten().copied())
            })
            .collect::<Vec<f64>>()
    };
    assert_close("rollout", &flat(&a), &flat(&b), 1e-10);
}

// The CRBA mass matrix equals the columns ID(q, 0, e_k) of inverse dynamics without external or
// passive forces, on the Flip Box model (free2d root, revolute chain, links welded into groups, a
// second tree for the box) and on the fixed-joint chain, at seeded random configurations; and it
// is symmetric positive definite.
#[test]
fn crba_mass_matrix_matches_unit_acceleration_inverse_dynamics() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for model in [
        flip_box(15.0, 0.0, [5.0, 5.0, 5.0], 1.0).unwrap(),
        fixed_chain_model(true),
    ] {
        let n = model.ndof;
        let prep = Prepared::new(&model, &model.params);
        let mut ws = Workspace::default();
        for _ in 0..5 {
            let q: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
            let m = mass_matrix(&model, &prep, &q, &mut ws);
            let zero = vec![0.0; n];
            let scale = m.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            for k in 0..n {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                let mut col = vec![0.0; n];
                residual(
                    &model,
                    &prep,
                    &q,
                    &zero,
                    &e,
                    &[],
                    EvalFlags::INERTIAL,
                    &mut ws,
                    &mut col,
                    None,
                );
                for i in 0..n {
                    assert!(
                        (m[i * n + k] - col[i]).abs() <= 1e-12 * scale,
                        "M[{i}][{k}] = {} vs ID {}",
                        m[i * n + k],
                        col[i]
                    );
                    assert_eq!(m[i * n + k], m[k * n + i], "M not symmetric at ({i}, {k})");
                }
            }
            let mm = nalgebra::DMatrix::from_row_slice(n, n, &m);
            assert!(
                mm.cholesky().is_some(),
                "M is not positive definite at q = {q:?}"
            );
        }
    }
}
