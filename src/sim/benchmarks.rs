//! The benchmark episodes shared by `cargo bench` and `task2morph bench`: the Flip Box
//! rollout (13-body finger, 363 contact points against the ground and a hinged box, 150 BDF2
//! steps at h = 5e-3) and a 600-step contact-free 4-dof reach rollout, each as a forward pass
//! and as forward + backward with dL/dS along 9 design directions (as for dS/dP).

use std::f64::consts::FRAC_PI_2;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::adjoint::{Gradients, LossPartials};
use super::error::SimError;
use super::finger_models::{finger_reach, flip_box};
use super::model::Model;
use super::params::SimParams;
use super::rollout::{RecordOptions, Rollout, simulate, simulate_with_params};
use super::scalar::Dual;

/// A benchmark episode: model, controls and 9 design tangent directions.
pub struct BenchEpisode {
    /// The model.
    pub model: Model,
    /// Per-step inputs.
    pub controls: Vec<Vec<f64>>,
    /// The design with 9 seeded tangent directions.
    pub params: SimParams<Dual<9>>,
}

/// Seeded random tangents of every entry of `design` (dense, like a morphology Jacobian).
fn random_tangents(design: &SimParams<f64>, seed: u64) -> SimParams<Dual<9>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let t: Vec<[f64; 9]> = (0..design.len())
        .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0) * 1e-2))
        .collect();
    design.with_tangents(&t)
}

/// Seeded controls: each of `knots` knots held for `hold` steps, uniform in `[lo, hi]`.
fn held_controls(
    knots: usize,
    hold: usize,
    nu: usize,
    lo: f64,
    hi: f64,
    seed: u64,
) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(knots * hold);
    for _ in 0..knots {
        let u: Vec<f64> = (0..nu).map(|_| rng.random_range(lo..hi)).collect();
        for _ in 0..hold {
            out.push(u.clone());
        }
    }
    out
}

/// The Flip Box benchmark episode: box 5×5×5 hinged at (15, 0), 30 knots × 5 steps.
pub fn flip_episode() -> Result<BenchEpisode, SimError> {
    let mut model = flip_box(15.0, 0.0, [5.0, 5.0, 5.0], 1.0)?;
    model.set_contact_onset(0.01);
    let controls = held_controls(30, 5, model.nu, -0.3, 0.3, 7);
    let design = random_tangents(&model.params, 8);
    Ok(BenchEpisode {
        model,
        controls,
        params: design,
    })
}

/// The reach benchmark episode: 30 knots × 20 steps = 600 steps, 4 inputs.
pub fn reach_episode() -> Result<BenchEpisode, SimError> {
    let model = finger_reach()?;
    let controls = held_controls(30, 20, model.nu, -0.5, 0.5, 9);
    let design = random_tangents(&model.params, 10);
    Ok(BenchEpisode {
        model,
        controls,
        params: design,
    })
}

/// Computes a task-like loss and its partials: fingertip-to-variable-1 (or to a fixed target)
/// distance squared plus, with an object, `50 (θ_obj - π/2)²`, plus `5 |u|²`.
pub(crate) fn episode_loss<const K: usize>(
    r: &Rollout<K>,
    controls: &[Vec<f64>],
) -> (f64, LossPartials) {
    let mut l = 0.0;
    let mut p = LossPartials::default();
    let n = r.states[0].q.len();
    for s in &r.states {
        let mut dq = vec![0.0; n];
        let mut dv = vec![[0.0; 3]; s.variables.len()];
        let target = if s.variables.len() > 1 {
            s.variables[1]
        } else {
            [10.0, -5.0, 5.0]
        };
        for c in 0..3 {
            let d = s.variables[0][c] - target[c];
            l += d * d;
            dv[0][c] = 2.0 * d;
            if s.variables.len() > 1 {
                dv[1][c] = -2.0 * d;
            }
        }
        if s.variables.len() > 1 {
            let e = s.q[n - 1] - FRAC_PI_2;
            l += 50.0 * e * e;
            dq[n - 1] = 100.0 * e;
        }
        p.dq.push(dq);
        p.dvar.push(dv);
    }
    for u in controls {
        l += 5.0 * u.iter().map(|x| x * x).sum::<f64>();
        p.du.push(u.iter().map(|x| 10.0 * x).collect());
    }
    (l, p)
}

/// Runs the episode's forward pass only (no tape); returns the loss.
pub fn forward(e: &BenchEpisode) -> Result<f64, SimError> {
    let n = e.model.ndof;
    let r = simulate(
        &e.model,
        &vec![0.0; n],
        &vec![0.0; n],
        &e.controls,
        RecordOptions::default(),
    )?;
    Ok(episode_loss(&r, &e.controls).0)
}

/// Runs forward with the tape and the adjoint pass; returns the loss and the gradients.
pub fn forward_backward(e: &BenchEpisode) -> Result<(f64, Gradients<9>), SimError> {
    let n = e.model.ndof;
    let tape = RecordOptions {
        tape: true,
        ..RecordOptions::default()
    };
    let r = simulate_with_params::<9>(
        &e.model,
        &e.params,
        &vec![0.0; n],
        &vec![0.0; n],
        &e.controls,
        tape,
    )?;
    let (l, p) = episode_loss(&r, &e.controls);
    Ok((l, r.backward(&p)?))
}

/// Warm-up before timing: at least this many calls and this long (page-faulting the buffers in,
/// starting the tape worker's thread pool), as criterion does.
const WARM_UP_CALLS: usize = 3;
const WARM_UP_SECS: f64 = 0.2;

/// Times `f` `reps` times after a warm-up (at least 3 calls and 0.2 s) and returns the median
/// in milliseconds. Every call must succeed: the first error is returned instead of a time, so a
/// failing episode is never timed as a fast one.
pub fn median_ms<T, E>(reps: usize, mut f: impl FnMut() -> Result<T, E>) -> Result<f64, E> {
    let warm = Instant::now();
    let mut calls = 0;
    while calls < WARM_UP_CALLS || warm.elapsed().as_secs_f64() < WARM_UP_SECS {
        std::hint::black_box(f()?);
        calls += 1;
    }
    let mut t = Vec::with_capacity(reps.max(1));
    for _ in 0..reps.max(1) {
        let start = Instant::now();
        std::hint::black_box(f()?);
        t.push(start.elapsed().as_secs_f64() * 1e3);
    }
    t.sort_by(f64::total_cmp);
    Ok(t[t.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::median_ms;

    #[test]
    fn a_failing_call_is_not_timed() {
        let mut calls = 0;
        let r = median_ms(5, || {
            calls += 1;
            if calls == 6 {
                Err("episode 6 failed")
            } else {
                Ok(())
            }
        });
        assert_eq!(r, Err("episode 6 failed"));
        let ok: Result<f64, ()> = median_ms(3, || Ok(()));
        assert!(ok.unwrap() >= 0.0);
    }
}
