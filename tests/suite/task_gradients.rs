//! Full-pipeline gradients (P → S → simulation → loss and a → u → simulation → loss) against
//! central finite differences, for every scenario (Turn Wheel: contact on a convex hull).

use crate::common::{central_difference, random_direction, rel_err};
use task2morph::task::{ControlInit, GradientMode, Scenario, Task};

/// The finite-difference step along a unit direction.
const STEP: f64 = 1e-5;
/// The largest relative difference allowed between the adjoint and the finite difference.
const TOLERANCE: f64 = 1e-6;

fn check(scenario: Scenario, features: &[f64], bias: &[f64], horizon: Option<usize>) {
    check_with(scenario, features, bias, horizon, TOLERANCE, 1e-9)
}

// `check` with the adjoint's tolerance `tol` and the tolerance `mode_tol` between the full and
// the controls-only mode's dL/da.
fn check_with(
    scenario: Scenario,
    features: &[f64],
    bias: &[f64],
    horizon: Option<usize>,
    tol: f64,
    mode_tol: f64,
) {
    let mut scene = scenario.scene().expect("scene");
    if let Some(h) = horizon {
        scene.horizon = h;
    }
    let task = Task::with_scene(scenario, scene, features).expect("task");
    // Seeded uniform controls plus a per-input bias (to drive the finger into contact).
    let a: Vec<f64> = ControlInit::Uniform(7)
        .generate(task.control_dim())
        .expect("controls")
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let scale = if bias.is_empty() { 1.0 } else { 0.2 };
            bias.get(i % task.nu()).copied().unwrap_or(0.0) + scale * x
        })
        .collect();
    let p = [1.2, 0.9, 1.1, 1.3, 0.8, 1.05, 1.4, 0.95, 1.15];
    let ep = task.episode(&a, &p, GradientMode::Full).expect("episode");
    if task.model.cuboid_contacts.is_empty() && task.model.convex_contacts.is_empty() {
        assert!(task.model.ground_contacts.is_empty());
    } else {
        let r = task.rollout(&a, &p).expect("rollout");
        let active: usize = r.contacts.iter().map(|c| c.len()).sum();
        eprintln!("{scenario}: {active} active contact-steps");
        assert!(active > 0, "the check should exercise contacts");
    }
    let loss = |a: &[f64], p: &[f64; 9]| task.episode(a, p, GradientMode::None).unwrap().loss;
    // One fixed step for every check: the 5-point central difference (error O(STEP⁴)) at 1e-5
    // is far from round-off (loss ~1e2..1e4, f64) and from contact kinks; TOLERANCE is relative.
    let fd_along = |f: &dyn Fn(f64) -> f64| -> f64 { central_difference(f, STEP) };
    // Controls: a random direction.
    let da = random_direction(a.len(), 21);
    let an: f64 = ep.dl_da.iter().zip(&da).map(|(g, d)| g * d).sum();
    let fd = fd_along(&|s| {
        let x: Vec<f64> = a.iter().zip(&da).map(|(x, d)| x + s * d).collect();
        loss(&x, &p)
    });
    let e = rel_err(an, fd, 1e-8);
    eprintln!("{scenario} dL/da: adjoint {an:.12e} fd {fd:.12e} rel {e:.2e}");
    assert!(
        e <= TOLERANCE,
        "{scenario} dL/da: {an} vs {fd} (rel {e:.3e})"
    );
    // Morphology: two random directions.
    for seed in [31, 32] {
        let dp = random_direction(9, seed);
        let an: f64 = ep.dl_dp.iter().zip(&dp).map(|(g, d)| g * d).sum();
        let fd = fd_along(&|s| {
            let mut q = p;
            for i in 0..9 {
                q[i] += s * dp[i];
            }
            loss(&a, &q)
        });
        let e = rel_err(an, fd, 1e-8);
        eprintln!("{scenario} dL/dP: adjoint {an:.12e} fd {fd:.12e} rel {e:.2e}");
        assert!(e <= tol, "{scenario} dL/dP: {an} vs {fd} (rel {e:.3e})");
    }
    // The controls-only mode gives the same dL/da.
    let ec = task.episode(&a, &p, GradientMode::Controls).unwrap();
    for (x, y) in ec.dl_da.iter().zip(&ep.dl_da) {
        assert!(rel_err(*x, *y, 1e-8) < mode_tol, "{x} vs {y}");
    }
    assert!(rel_err(ec.loss, ep.loss, 1e-12) < 1e-12);
}

#[test]
fn reach_gradient_matches_finite_differences() {
    check(
        Scenario::FingerReach,
        &Scenario::FingerReach.default_task(),
        &[],
        Some(300),
    );
}

#[test]
fn flip_gradient_matches_finite_differences() {
    check(
        Scenario::FlipBox,
        &Scenario::FlipBox.default_task(),
        &[],
        None,
    );
}

#[test]
fn rotate_gradient_matches_finite_differences() {
    // the stake in front of the finger, flexion biased downwards: the tip hits the plank.
    check(
        Scenario::RotatePlank,
        &[12.0, 0.0],
        &[0.0, 0.0, 0.0, -0.5, -0.5, -0.5],
        None,
    );
}

#[test]
fn wheel_gradient_matches_finite_differences() {
    // the 12-sided wheel (a convex hull): the tip presses on its rim.
    let r = task2morph::task::Task::new(Scenario::TurnWheel, &[14.0, 0.0, 3.0, 4.0])
        .expect("task")
        .model;
    assert!(!r.convex_contacts.is_empty());
    // The bar is 1e-5 relative; measured: 2.2e-7. The two gradient modes' dL/da differ
    // by up to 4.4e-9 relative on the hull (a component of 0.019), where the cuboid path stays
    // under 1e-9 (the same scene with `shape: Box`). The cause: the modes simulate designs that
    // differ by one ulp in three contact scales (the test below), and contact on the hull's
    // faces amplifies that more than the smooth box does.
    check_with(
        Scenario::TurnWheel,
        &[14.0, 0.0, 3.0, 4.0],
        &[0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        None,
        1e-5,
        1e-8,
    );
}

#[test]
fn the_f64_and_the_dual_design_paths_differ_only_by_one_ulp_in_the_contact_scales() {
    // `GradientMode::Full` simulates the real parts of S computed on dual numbers, the other
    // modes S computed in f64, by the same generic code. num_dual divides as `a * (1/b)`, f64 as
    // `a / b`: the contact scales (a ratio of cage areas) may differ by one ulp, nothing else.
    use task2morph::morph::{ComponentLibrary, finger_sim_params, sim_params_with_jacobian};
    let lib = ComponentLibrary::default_library().unwrap();
    let task = Task::new(Scenario::FlipBox, &Scenario::FlipBox.default_task()).unwrap();
    let p = [1.2, 0.9, 1.1, 1.3, 0.8, 1.05, 1.4, 0.95, 1.15];
    let f = finger_sim_params(&p, lib, &task.bounds).unwrap();
    let d = sim_params_with_jacobian(&p, lib, &task.bounds).unwrap();
    let three = |a: &[[f64; 3]], b: &[[num_dual::DualSVec64<9>; 3]]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| (0..3).all(|c| x[c] == y[c].re))
    };
    for i in 0..f.mass.len() {
        assert_eq!(f.mass[i], d.mass[i].re, "mass {i}");
        assert!(three(&f.inertia[i..=i], &d.inertia[i..=i]), "inertia {i}");
        assert!(three(
            &f.joint_translation[i..=i],
            &d.joint_translation[i..=i]
        ));
        assert!(three(
            &f.body_translation[i..=i],
            &d.body_translation[i..=i]
        ));
        assert!(
            three(&f.contact_points[i], &d.contact_points[i]),
            "points {i}"
        );
        let (a, b) = (f.contact_scale[i], d.contact_scale[i].re);
        assert!(
            a.to_bits().abs_diff(b.to_bits()) <= 1,
            "contact scale {i}: {a} vs {b}"
        );
    }
    let ulp_apart = (0..f.mass.len())
        .filter(|&i| f.contact_scale[i] != d.contact_scale[i].re)
        .count();
    eprintln!(
        "contact scales one ulp apart: {ulp_apart} of {}",
        f.mass.len()
    );
}

#[test]
fn the_design_sweep_and_the_dual_design_pass_agree_on_every_scenario() {
    // dL/dP by the reverse design sweep (the default) and by the tape's Dual<9> design pass (the
    // reference): the same derivative by two exact methods, equal to round-off.
    use task2morph::sim::DesignDerivatives;
    let cases: [(Scenario, Vec<f64>, Vec<f64>); 4] = [
        (
            Scenario::FingerReach,
            Scenario::FingerReach.default_task(),
            vec![],
        ),
        (Scenario::FlipBox, Scenario::FlipBox.default_task(), vec![]),
        (
            Scenario::RotatePlank,
            vec![12.0, 0.0],
            vec![0.0, 0.0, 0.0, -0.5, -0.5, -0.5],
        ),
        (
            Scenario::TurnWheel,
            vec![14.0, 0.0, 3.0, 4.0],
            vec![0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ),
    ];
    let p = [1.2, 0.9, 1.1, 1.3, 0.8, 1.05, 1.4, 0.95, 1.15];
    for (scenario, features, bias) in cases {
        let task = Task::new(scenario, &features).expect("task");
        let a: Vec<f64> = ControlInit::Uniform(7)
            .generate(task.control_dim())
            .expect("controls")
            .iter()
            .enumerate()
            .map(|(i, x)| bias.get(i % task.nu()).copied().unwrap_or(0.0) + 0.2 * x)
            .collect();
        let run = |d| {
            task.episode_with(&a, &p, GradientMode::Full, d)
                .expect("episode")
        };
        let (sweep, dual) = (run(DesignDerivatives::Sweep), run(DesignDerivatives::Dual));
        assert_eq!(
            sweep.loss, dual.loss,
            "{scenario}: the forward pass is shared"
        );
        assert_eq!(
            sweep.dl_da, dual.dl_da,
            "{scenario}: dL/da does not use the design pass"
        );
        let scale = dual.dl_dp.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = (0..9)
            .map(|k| (sweep.dl_dp[k] - dual.dl_dp[k]).abs() / scale)
            .fold(0.0f64, f64::max);
        eprintln!("{scenario}: dL/dP sweep vs dual, worst relative {worst:.2e}");
        assert!(
            worst < 1e-9,
            "{scenario}: {:?} vs {:?}",
            sweep.dl_dp,
            dual.dl_dp
        );
    }
}
