//! Shared helpers of the integration tests: the CLI binary, scratch directories, a generic smooth
//! loss and finite-difference checks.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use task2morph::sim::{
    LossPartials, Model, NewtonPolicy, RecordOptions, Rollout, SimParamKind, simulate,
    simulate_with_params,
};

/// A smooth loss touching every partial: `Σ_t c·sin(q_t) + ½ |qd_t|² w + (var_t · d) + ½ |var_t|² + ½ |u_t|²`.
pub fn loss<const K: usize>(r: &Rollout<K>, controls: &[Vec<f64>]) -> (f64, LossPartials) {
    let mut l = 0.0;
    let mut p = LossPartials::default();
    for (t, s) in r.states.iter().enumerate() {
        let w = 0.01 * (1.0 + t as f64 / r.states.len() as f64);
        let mut dq = vec![0.0; s.q.len()];
        let mut dqd = vec![0.0; s.q.len()];
        for i in 0..s.q.len() {
            let c = 0.3 + 0.1 * i as f64;
            l += c * s.q[i].sin() + 0.5 * w * s.qd[i] * s.qd[i];
            dq[i] = c * s.q[i].cos();
            dqd[i] = w * s.qd[i];
        }
        let mut dv = Vec::new();
        for v in &s.variables {
            let d = [0.2, -0.1, 0.3];
            let mut g = [0.0; 3];
            for c in 0..3 {
                l += d[c] * v[c] + 0.05 * v[c] * v[c];
                g[c] = d[c] + 0.1 * v[c];
            }
            dv.push(g);
        }
        p.dq.push(dq);
        p.dqd.push(dqd);
        p.dvar.push(dv);
    }
    for u in controls {
        l += 0.5 * u.iter().map(|x| x * x).sum::<f64>();
        p.du.push(u.clone());
    }
    (l, p)
}

/// Seeded random controls in `[-amp, amp]`.
pub fn random_controls(steps: usize, nu: usize, amp: f64, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..steps)
        .map(|_| (0..nu).map(|_| rng.random_range(-amp..amp)).collect())
        .collect()
}

/// A seeded random unit vector.
pub fn random_direction(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let v: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    v.into_iter().map(|x| x / norm).collect()
}

/// The loss of a plain rollout.
pub fn loss_value(model: &Model, q0: &[f64], qd0: &[f64], controls: &[Vec<f64>]) -> f64 {
    let r = simulate(model, q0, qd0, controls, RecordOptions::default()).expect("rollout");
    loss(&r, controls).0
}

/// Fourth-order central difference `(8 (f(ε) - f(-ε)) - (f(2ε) - f(-2ε))) / (12 ε)`.
pub fn central_difference(f: &dyn Fn(f64) -> f64, eps: f64) -> f64 {
    (8.0 * (f(eps) - f(-eps)) - (f(2.0 * eps) - f(-2.0 * eps))) / (12.0 * eps)
}

/// Relative error `|a - b| / max(|a|, |b|, floor)`.
pub fn rel_err(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(floor)
}

/// Asserts that the Newton policy other than `model`'s (docs/simulator.md §2, "Newton") reaches
/// the same roots to the solver's tolerance and the same gradients to 1e-7 relative, and that its
/// rollouts with and without a tape follow one trajectory bit for bit.
pub fn check_other_newton_policy(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
    r: &Rollout<1>,
    g: &task2morph::sim::Gradients<1>,
) {
    let mut other = model.clone();
    other.options.newton.policy = match model.options.newton.policy {
        NewtonPolicy::Carried => NewtonPolicy::RootJacobian,
        NewtonPolicy::RootJacobian => NewtonPolicy::Carried,
    };
    let tape = RecordOptions {
        tape: true,
        ..RecordOptions::default()
    };
    let ro = simulate(&other, q0, qd0, controls, tape).expect("rollout, other Newton policy");
    let rf = simulate(&other, q0, qd0, controls, RecordOptions::default()).expect("rollout");
    assert_eq!(
        rf.states, ro.states,
        "other Newton policy: with and without a tape"
    );
    let (_, partials) = loss(&ro, controls);
    let go = ro
        .backward(&partials)
        .expect("backward, other Newton policy");
    let close = |what: &str, a: &[f64], b: &[f64], tol: f64| {
        let scale = a.iter().chain(b).fold(1e-3f64, |m, v| m.max(v.abs()));
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x - y).abs() <= tol * scale,
                "other Newton policy: {what} {x} against {y} (scale {scale})"
            );
        }
    };
    for (s, so) in r.states.iter().zip(&ro.states) {
        close("q", &s.q, &so.q, 1e-9);
        close("qd", &s.qd, &so.qd, 1e-7);
    }
    let flat = |rows: &[Vec<f64>]| rows.concat();
    close("dL/du", &flat(&g.du), &flat(&go.du), 1e-7);
    close("dL/dq0", &g.dq0, &go.dq0, 1e-7);
    close("dL/dqd0", &g.dqd0, &go.dqd0, 1e-7);
}

/// Asserts the adjoint gradient matches fourth-order central differences for controls, q0, qd0 and every
/// design kind present in the model; returns the worst relative error.
pub fn check_all_gradients(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
    eps: f64,
    tol: f64,
) -> f64 {
    let n = model.ndof;
    let tape = RecordOptions {
        tape: true,
        ..RecordOptions::default()
    };
    let r = simulate(model, q0, qd0, controls, tape).expect("rollout");
    let (_, partials) = loss(&r, controls);
    let g = r.backward(&partials).expect("backward");
    // The tape computed inline (no worker thread) gives bit-identical gradients, and a rollout
    // without the tape the same trajectory.
    let inline = RecordOptions {
        tape_worker: false,
        ..tape
    };
    let ri = simulate(model, q0, qd0, controls, inline).expect("rollout");
    assert_eq!(ri.backward(&partials).expect("backward"), g);
    let rf = simulate(model, q0, qd0, controls, RecordOptions::default()).expect("rollout");
    assert_eq!(rf.states, r.states);
    check_other_newton_policy(model, q0, qd0, controls, &r, &g);
    let mut worst: f64 = 0.0;
    // Finite differences trade truncation (and contact kinks) against round-off; the check uses
    // the best of four step sizes around `eps`, which a wrong gradient fails at all of them.
    let steps = [eps * 10.0, eps * 3.0, eps, eps / 3.0];
    let best = |an: f64, f: &dyn Fn(f64) -> f64| -> f64 {
        steps
            .iter()
            .map(|&e| central_difference(f, e))
            .min_by(|a, b| (a - an).abs().total_cmp(&(b - an).abs()))
            .unwrap_or(f64::NAN)
    };
    let mut report = |what: &str, an: f64, fd: f64| {
        // Directional derivatives below 1e-3 are compared absolutely (to tol · 1e-3).
        let e = rel_err(an, fd, 1e-3);
        eprintln!("{what}: adjoint {an:.12e} fd {fd:.12e} rel {e:.2e}");
        assert!(
            e <= tol,
            "{what}: adjoint {an} vs finite differences {fd} (relative error {e:.3e} > {tol:e})"
        );
        worst = worst.max(e);
    };
    // Controls.
    let nu = model.nu;
    if nu > 0 {
        let dir = random_direction(controls.len() * nu, 11);
        let shifted = |s: f64| -> Vec<Vec<f64>> {
            controls
                .iter()
                .enumerate()
                .map(|(t, u)| {
                    u.iter()
                        .enumerate()
                        .map(|(k, x)| x + s * dir[t * nu + k])
                        .collect()
                })
                .collect()
        };
        let an: f64 = (0..controls.len())
            .flat_map(|t| (0..nu).map(move |k| (t, k)))
            .map(|(t, k)| g.du[t][k] * dir[t * nu + k])
            .sum();
        let fd = best(an, &|s| loss_value(model, q0, qd0, &shifted(s)));
        report("dL/du", an, fd);
    }
    // Initial state.
    for (what, grad, seed) in [("dL/dq0", &g.dq0, 12u64), ("dL/dqd0", &g.dqd0, 13)] {
        let dir = random_direction(n, seed);
        let at = |s: f64| {
            let mut q = q0.to_vec();
            let mut qd = qd0.to_vec();
            let target = if what == "dL/dq0" { &mut q } else { &mut qd };
            for i in 0..n {
                target[i] += s * dir[i];
            }
            loss_value(model, &q, &qd, controls)
        };
        let an: f64 = grad.iter().zip(&dir).map(|(a, b)| a * b).sum();
        let fd = best(an, &at);
        report(what, an, fd);
    }
    // Design, one random direction per kind.
    let kinds = model.params.kinds();
    let flat = model.params.to_flat();
    for (ki, kind) in SimParamKind::ALL.iter().enumerate() {
        let idx: Vec<usize> = (0..flat.len()).filter(|&i| kinds[i] == *kind).collect();
        if idx.is_empty() {
            continue;
        }
        let d = random_direction(idx.len(), 100 + ki as u64);
        // Scale each direction to the size of its entries so that FD steps stay meaningful.
        let mut dir = vec![0.0; flat.len()];
        for (j, &i) in idx.iter().enumerate() {
            dir[i] = d[j] * flat[i].abs().max(1.0);
        }
        let tangents: Vec<[f64; 1]> = dir.iter().map(|&x| [x]).collect();
        let design = model.params.with_tangents::<1>(&tangents);
        let rd =
            simulate_with_params::<1>(model, &design, q0, qd0, controls, tape).expect("rollout");
        let (_, pd) = loss(&rd, controls);
        let gd = rd.backward(&pd).expect("backward");
        let at = |s: f64| {
            let f: Vec<f64> = flat.iter().zip(&dir).map(|(x, v)| x + s * v).collect();
            let m = model
                .with_params(model.params.from_flat_like(&f).expect("design length"))
                .expect("design");
            loss_value(&m, q0, qd0, controls)
        };
        let fd = best(gd.ddesign[0], &at);
        report(&format!("dL/dS ({kind:?})"), gd.ddesign[0], fd);
    }
    worst
}

/// The `task2morph` binary built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_task2morph"))
}

/// The words of a command line as a person types it (split at whitespace), for `Command::args`.
pub fn words(line: &str) -> std::str::SplitWhitespace<'_> {
    line.split_whitespace()
}

/// The model file at `path` as JSON without its provenance's command (a resumed run's command
/// differs from a whole run's; everything else must match).
pub fn model_without_command(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["provenance"]["command"] = serde_json::Value::Null;
    v
}

/// Runs `c`, which must succeed (else the test fails with the command and its stderr), and
/// returns its output.
pub fn ok(c: &mut Command) -> Output {
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "{c:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// A fresh, empty scratch directory `t2m_<name>_<pid>` under the system temp directory.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("t2m_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The path `file` in the scratch directory `t2m_<area>_<pid>`, which is created but not emptied
/// (several tests of one area share it; their file names differ).
pub fn scratch_file(area: &str, file: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("t2m_{area}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(file)
}

/// A small Rotate Plank network whose predictions differ from P = 1 (its last layer's biases
/// spread), for experiments on a few short tasks.
pub fn rotate_plank_net() -> task2morph::net::MorphNet {
    let mut n = task2morph::net::MorphNet::new(
        task2morph::task::Scenario::RotatePlank,
        task2morph::morph::DesignBounds::uniform(0.5, 4.0),
        &[8],
        4,
    )
    .unwrap();
    let last = n.mlp.layers.last_mut().unwrap();
    last.bias
        .iter_mut()
        .enumerate()
        .for_each(|(i, b)| *b += 0.3 * (i as f64 - 4.0));
    n
}
