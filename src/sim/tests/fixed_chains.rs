//! Fixed joints fold into composite bodies exactly: chains of fixed-joint pieces against the
//! single equivalent bodies (positions, variables, residuals, their dual derivatives), and the
//! CRBA mass matrix over those groups against inverse dynamics by unit accelerations.

use crate::sim::crba::mass_matrix;
use crate::sim::data::{Prepared, Workspace};
use crate::sim::dynamics::{EvalFlags, kinetic_energy, potential_energy, residual};
use crate::sim::finger_models::box_surface_points;
use crate::sim::testbeds::flip_box;
use crate::sim::{
    BodySpec, ContactParams, Integrator, JointKind, LinkSpec, ModelBuilder, RecordOptions,
    SimOptions, simulate,
};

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
fn fixed_chain_model(split: bool) -> crate::sim::Model {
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
        newton: crate::sim::NewtonOptions {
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
    use crate::sim::kinematics::variables;
    use crate::sim::scalar::{Dual, seeded, tangent};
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
    let sum = |c: &[crate::sim::contact::ContactForce]| {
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
    let jac = |m: &crate::sim::Model| {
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
    let flat = |r: &crate::sim::Rollout<1>| {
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
