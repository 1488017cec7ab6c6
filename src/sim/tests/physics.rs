//! Physics invariants and analytic solutions: energy of an undamped pendulum under BDF2, the
//! double pendulum's analytic equations of motion (pointwise and along a trajectory), BDF2's
//! order of convergence, the resting depth of a box on penalty contact, and the CRBA mass matrix
//! against inverse dynamics by unit accelerations.

use super::models::double_pendulum;
use crate::sim::crba::mass_matrix;
use crate::sim::data::{Prepared, Workspace};
use crate::sim::dynamics::{EvalFlags, kinetic_energy, potential_energy, residual};
use crate::sim::testbeds::pendulum;
use crate::sim::{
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
    crate::sim::testbeds::assert_rests_on_four_points(&m, mass, kn);
}
