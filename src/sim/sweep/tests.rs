//! The sweep's `λᵀ ∂r/∂Prep`, contracted with random design tangents, against the dual design
//! pass's `λᵀ (∂r/∂P)` (the reference, `Prepared<Dual<K>>` through the generic residual), to
//! 1e-10 relative to the largest entry, on models with every joint kind, ground, cuboid and
//! convex (smoothed and rounded) contact, sliding and sticking friction and both onset branches.

use std::sync::Arc;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{PreparedBar, StageRoot, SweepScratch, sweep_stage};
use crate::sim::contact::ContactForce;
use crate::sim::convex::ConvexHull;
use crate::sim::crba::mass_matrix;
use crate::sim::data::{Prepared, Workspace};
use crate::sim::dynamics::{EvalFlags, residual};
use crate::sim::kinematics::{kinematics, variables};
use crate::sim::model::{ConvexContact, Model};
use crate::sim::rollout::{RecordOptions, simulate};
use crate::sim::scalar::Dual;
use crate::sim::testbeds::flip_box;
use crate::sim::tests::models::{EveryJointChain, every_joint_chain_with};

const K: usize = 3;

/// The every-joint chain with a fixed link, contact scale 1.3 and a variable on every link.
fn every_joint_chain() -> Model {
    every_joint_chain_with(EveryJointChain {
        contact_scale: 1.3,
        fixed_link: true,
        variables: true,
    })
    .expect("every-joint chain")
}

/// The Flip Box testbed with its box's contacts moved to the convex path on `hull`.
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

/// The corners of a box of `size` centred at the origin (the box body frame).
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

/// States of a Flip Box rollout whose finger pushes into the box (positions and velocities).
fn flip_box_states(m: &Model) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let controls: Vec<Vec<f64>> = (0..60)
        .map(|_| {
            let mut u: Vec<f64> = (0..m.nu).map(|_| rng.random_range(-0.1..0.1)).collect();
            u[0] += 0.3;
            u
        })
        .collect();
    let n = m.ndof;
    let r = simulate(
        m,
        &vec![0.0; n],
        &vec![0.0; n],
        &controls,
        RecordOptions::default(),
    )
    .expect("rollout");
    r.states
        .iter()
        .map(|s| (s.q.clone(), s.qd.clone()))
        .collect()
}

/// Random tangents for every entry of `m`'s design.
fn tangents(m: &Model, rng: &mut ChaCha8Rng) -> Vec<[f64; K]> {
    (0..m.params.len())
        .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
        .collect()
}

/// The contacts active at `root`.
fn active(m: &Model, prep: &Prepared<f64>, root: &StageRoot) -> Vec<ContactForce> {
    let mut ws = Workspace::default();
    let mut out = vec![0.0; m.ndof];
    let mut rep = Vec::new();
    residual(
        m,
        prep,
        &root.q,
        &root.qd,
        &root.acc,
        &root.tau_motor,
        EvalFlags::ALL,
        &mut ws,
        &mut out,
        Some(&mut rep),
    );
    rep
}

/// The dual reference `λᵀ ∂r/∂P + Σ seedᵀ ∂var/∂P` along the `K` tangents of `pk`.
fn dual_reference(
    m: &Model,
    pk: &Prepared<Dual<K>>,
    root: &StageRoot,
    lam: &[f64],
    var_seed: &[[f64; 3]],
) -> [f64; K] {
    let c = |v: &[f64]| v.iter().map(|&x| Dual::<K>::from(x)).collect::<Vec<_>>();
    let mut ws = Workspace::default();
    let mut out = vec![Dual::<K>::from(0.0); m.ndof];
    residual(
        m,
        pk,
        &c(&root.q),
        &c(&root.qd),
        &c(&root.acc),
        &root.tau_motor,
        EvalFlags::ALL,
        &mut ws,
        &mut out,
        None,
    );
    let mut r = [0.0; K];
    for (o, l) in out.iter().zip(lam) {
        for k in 0..K {
            r[k] += o.eps[k] * l;
        }
    }
    kinematics(m, pk, &c(&root.q), &c(&root.qd), &mut ws);
    for (v, s) in variables(m, pk, &ws).iter().zip(var_seed) {
        for c in 0..3 {
            for k in 0..K {
                r[k] += v[c].eps[k] * s[c];
            }
        }
    }
    r
}

/// Checks the sweep against the dual reference at each state (random accelerations, `λ`,
/// variable seeds and tangents) and returns the number of active contacts seen (ground, object).
fn check_model(m: &Model, states: &[(Vec<f64>, Vec<f64>)], seed: u64) -> (usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let prep = Prepared::new(m, &m.params);
    let n = m.ndof;
    let mut seen = (0, 0);
    let mut scratch = SweepScratch::default();
    let mut worst: f64 = 0.0;
    for (q, qd) in states {
        let pk = Prepared::new(m, &m.params.with_tangents(&tangents(m, &mut rng)));
        let mut rand_vec = |len: usize, s: f64| -> Vec<f64> {
            (0..len).map(|_| rng.random_range(-s..s)).collect()
        };
        let root = StageRoot {
            q: q.clone(),
            qd: qd.clone(),
            acc: rand_vec(n, 50.0),
            tau_motor: rand_vec(n, 1.0),
        };
        let lam = rand_vec(n, 1.0);
        let vs: Vec<[f64; 3]> = (0..m.variables.len())
            .map(|_| {
                [
                    rand_vec(1, 1.0)[0],
                    rand_vec(1, 1.0)[0],
                    rand_vec(1, 1.0)[0],
                ]
            })
            .collect();
        let rep = active(m, &prep, &root);
        seen.0 += rep.iter().filter(|c| c.other.is_none()).count();
        seen.1 += rep.iter().filter(|c| c.other.is_some()).count();
        let want = dual_reference(m, &pk, &root, &lam, &vs);
        let mut adj = PreparedBar::zeros(&prep);
        sweep_stage(
            m,
            &prep,
            &root,
            Some(&lam),
            Some(&vs),
            &mut scratch,
            &mut adj,
        );
        let got = adj.contract(&pk);
        let scale = want.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for k in 0..K {
            let err = (got[k] - want[k]).abs() / scale;
            worst = worst.max(err);
            assert!(
                err < 1e-10,
                "direction {k}: sweep {} vs dual {} (relative {err:.2e}), q {q:?}",
                got[k],
                want[k]
            );
        }
    }
    eprintln!("contacts seen (ground, object) {seen:?}, worst relative error {worst:.2e}");
    seen
}

#[test]
fn sweep_matches_the_dual_design_pass_on_every_joint_kind_with_ground_contact() {
    let m = every_joint_chain();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..12)
        .map(|_| {
            let q: Vec<f64> = (0..m.ndof).map(|_| rng.random_range(-0.6..0.6)).collect();
            // Small and large velocities: sticking and sliding friction.
            let s = if rng.random_range(0.0..1.0) < 0.5 {
                1e-4
            } else {
                2.0
            };
            let qd: Vec<f64> = (0..m.ndof).map(|_| rng.random_range(-s..s)).collect();
            (q, qd)
        })
        .collect();
    let (ground, _) = check_model(&m, &states, 5);
    assert!(
        ground > 20,
        "the chain must touch the ground ({ground} contacts)"
    );
}

#[test]
fn sweep_matches_the_dual_design_pass_on_flip_box_cuboid_and_ground() {
    let m = flip_box(19.5, 0.0, [4.0, 4.0, 9.0], 0.25).unwrap();
    let states = flip_box_states(&m);
    let (ground, object) = check_model(&m, &states, 7);
    assert!(
        ground > 0 && object > 0,
        "contacts: ground {ground}, box {object}"
    );
}

#[test]
fn sweep_matches_the_dual_design_pass_on_convex_hulls() {
    let size = [4.0, 4.0, 9.0];
    let base = flip_box(19.5, 0.0, size, 0.25).unwrap();
    let smoothed = ConvexHull::from_points(&box_corners(size))
        .unwrap()
        .with_smoothing(0.2);
    let m = with_hull(base.clone(), smoothed);
    let (_, object) = check_model(&m, &flip_box_states(&m), 9);
    assert!(object > 0, "the finger must touch the smoothed hull");
    // A rounded octagonal prism (its edges and vertices give the rounded features).
    let mut pts = Vec::new();
    for k in 0..8 {
        let t = std::f64::consts::TAU * k as f64 / 8.0;
        for y in [-2.0, 2.0] {
            pts.push([2.0 * t.cos(), y, 4.5 * t.sin()]);
        }
    }
    let rounded = ConvexHull::from_points(&pts).unwrap().with_radius(0.2);
    let mut m = with_hull(flip_box(18.5, 0.0, size, 0.25).unwrap(), rounded);
    m.set_contact_onset(0.02);
    let (_, object) = check_model(&m, &flip_box_states(&m), 13);
    assert!(object > 0, "the finger must touch the rounded hull");
}

/// Checks the sweep's state adjoints against `(∂r/∂qd)ᵀ λ` (velocities seeded alone on `f64`
/// positions, as the tape's `∂r/∂qd` pass) and `M λ` (CRBA) at each state; returns the worst
/// relative error.
fn check_state_adjoints(m: &Model, states: &[(Vec<f64>, Vec<f64>)], seed: u64) -> f64 {
    const N: usize = 16;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let prep = Prepared::new(m, &m.params);
    let n = m.ndof;
    let mut scratch = SweepScratch::default();
    scratch.bar.states = true;
    let mut worst: f64 = 0.0;
    for (q, qd) in states {
        let mut rand_vec = |len: usize, s: f64| -> Vec<f64> {
            (0..len).map(|_| rng.random_range(-s..s)).collect()
        };
        let root = StageRoot {
            q: q.clone(),
            qd: qd.clone(),
            acc: rand_vec(n, 50.0),
            tau_motor: rand_vec(n, 1.0),
        };
        let lam = rand_vec(n, 1.0);
        let mut adj = PreparedBar::zeros(&prep);
        sweep_stage(m, &prep, &root, Some(&lam), None, &mut scratch, &mut adj);
        let qdd: Vec<Dual<N>> = (0..n)
            .map(|i| crate::sim::scalar::seeded(qd[i], i))
            .collect();
        let accd: Vec<Dual<N>> = root.acc.iter().map(|&a| Dual::from(a)).collect();
        let mut ws: Workspace<Dual<N>, f64> = Workspace::default();
        let mut out = vec![Dual::<N>::from(0.0); n];
        residual(
            m,
            &prep,
            q,
            &qdd,
            &accd,
            &root.tau_motor,
            EvalFlags::ALL,
            &mut ws,
            &mut out,
            None,
        );
        let rqd_lam: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| out[i].eps[j] * lam[i]).sum())
            .collect();
        let mass = mass_matrix(m, &prep, q, &mut Workspace::default());
        let m_lam: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| mass[i * n + j] * lam[i]).sum())
            .collect();
        for (got, want) in [(&scratch.bar.qd, &rqd_lam), (&scratch.bar.acc, &m_lam)] {
            let scale = want.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for j in 0..n {
                let err = (got[j] - want[j]).abs() / scale;
                worst = worst.max(err);
                assert!(
                    err < 1e-10,
                    "dof {j}: sweep {} vs {} ({err:.2e})",
                    got[j],
                    want[j]
                );
            }
        }
    }
    worst
}

#[test]
fn sweep_state_adjoints_equal_r_qd_transposed_lambda_and_m_lambda() {
    let chain = every_joint_chain();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..8)
        .map(|_| {
            let q: Vec<f64> = (0..chain.ndof)
                .map(|_| rng.random_range(-0.6..0.6))
                .collect();
            let qd: Vec<f64> = (0..chain.ndof)
                .map(|_| rng.random_range(-2.0..2.0))
                .collect();
            (q, qd)
        })
        .collect();
    let a = check_state_adjoints(&chain, &states, 19);
    let flip = flip_box(19.5, 0.0, [4.0, 4.0, 9.0], 0.25).unwrap();
    let b = check_state_adjoints(&flip, &flip_box_states(&flip), 23);
    eprintln!("state adjoints, worst relative error: chain {a:.2e}, flip box {b:.2e}");
}
