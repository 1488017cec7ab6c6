//! The residual's velocity partials `∂r/∂qd` as the adjoint tape computes them — velocities seeded
//! alone on `f64` positions, so kinematics and contact geometry stay `f64` — against central
//! finite differences and against the all-dual evaluation, on a chain with every joint kind and
//! ground contact (damping and friction make the contact forces velocity dependent).

use crate::sim::Model;
use crate::sim::data::{Prepared, Workspace};
use crate::sim::dynamics::{EvalFlags, residual};
use crate::sim::scalar::{Dual, seeded};

/// Spherical-exp root, then planar, prismatic, revolute and free2d links, each with contact
/// points against a ground plane that cuts through the chain (`models`).
fn every_joint_chain() -> Model {
    super::models::every_joint_chain().expect("every-joint chain")
}

#[test]
fn velocity_partials_on_f64_positions_match_finite_differences_and_all_dual() {
    let model = every_joint_chain();
    let n = model.ndof;
    assert_eq!(n, 10);
    let prep = Prepared::new(&model, &model.params);
    let q: Vec<f64> = (0..n).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect();
    let qd: Vec<f64> = (0..n)
        .map(|i| 0.8 * ((i as f64) * 2.3 + 0.5).cos())
        .collect();
    let acc: Vec<f64> = (0..n).map(|i| 0.5 - 0.1 * i as f64).collect();
    let tau = vec![0.0; n];
    let eval = |qd: &[f64]| {
        let mut ws = Workspace::default();
        let mut out = vec![0.0; n];
        residual(
            &model,
            &prep,
            &q,
            qd,
            &acc,
            &tau,
            EvalFlags::ALL,
            &mut ws,
            &mut out,
            None,
        );
        out
    };
    // Some contact is active, so the contact terms take part.
    let mut report = Vec::new();
    let mut ws = Workspace::default();
    let mut out = vec![0.0; n];
    residual(
        &model,
        &prep,
        &q,
        &qd,
        &acc,
        &tau,
        EvalFlags::ALL,
        &mut ws,
        &mut out,
        Some(&mut report),
    );
    assert!(!report.is_empty(), "no contact is active at the test state");

    // Velocities seeded alone, positions and the design in f64.
    let qd_dual: Vec<Dual<16>> = (0..n).map(|i| seeded(qd[i], i)).collect();
    let acc_dual: Vec<Dual<16>> = acc.iter().map(|&a| Dual::constant(a)).collect();
    let mut ws_split: Workspace<Dual<16>, f64> = Workspace::default();
    let mut split = vec![Dual::<16>::constant(0.0); n];
    residual(
        &model,
        &prep,
        &q,
        &qd_dual,
        &acc_dual,
        &tau,
        EvalFlags::ALL,
        &mut ws_split,
        &mut split,
        None,
    );
    // The same on all-dual positions (constants).
    let q_dual: Vec<Dual<16>> = q.iter().map(|&x| Dual::constant(x)).collect();
    let mut ws_all: Workspace<Dual<16>> = Workspace::default();
    let mut all = vec![Dual::<16>::constant(0.0); n];
    residual(
        &model,
        &prep,
        &q_dual,
        &qd_dual,
        &acc_dual,
        &tau,
        EvalFlags::ALL,
        &mut ws_all,
        &mut all,
        None,
    );

    let scale = out.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for k in 0..n {
        let step = 1e-6 * (1.0 + qd[k].abs());
        let (mut up, mut down) = (qd.clone(), qd.clone());
        up[k] += step;
        down[k] -= step;
        let (ru, rd) = (eval(&up), eval(&down));
        for i in 0..n {
            assert!(
                (split[i].re - out[i]).abs() <= 1e-12 * scale,
                "value r[{i}]"
            );
            let fd = (ru[i] - rd[i]) / (2.0 * step);
            let d = split[i].eps[k];
            assert!(
                (d - all[i].eps[k]).abs() <= 1e-10 * (1.0 + d.abs()),
                "dr[{i}]/dqd[{k}]: split {d} vs all-dual {}",
                all[i].eps[k]
            );
            assert!(
                (d - fd).abs() <= 1e-5 * (1.0 + d.abs()),
                "dr[{i}]/dqd[{k}]: split {d} vs central difference {fd}"
            );
        }
    }
}
