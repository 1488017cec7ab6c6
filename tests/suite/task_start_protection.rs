//! How a `task2morph` co-design protects its predicted start: the controls-only phase holds P at
//! P0, the scaled joint phase is the unprotected one's own path only when the scale is 1, and
//! with `protected_iters` L-BFGS-B restarts unscaled at the scaled phase's last iterate within
//! the same iteration budget, and observers count iterations across the phases.

use std::ops::ControlFlow;

use task2morph::task::CONTINUE;
use task2morph::task::{
    CodesignOptions, CodesignResult, EpisodeObserver, EpisodeRecord, Method, Scenario, Task,
    codesign,
};

// The morphology of every episode and the episode count at every accepted iteration.
#[derive(Default)]
struct Trace {
    morphs: Vec<[f64; 9]>,
    // (iteration number as reported, loss, episodes so far)
    iterations: Vec<(usize, f64, usize)>,
    // the morphology iterate of every accepted iteration
    iterates: Vec<[f64; 9]>,
}

impl EpisodeObserver for Trace {
    fn on_episode(&mut self, _task: &Task, e: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.morphs.push(*e.morph);
        CONTINUE
    }
    fn on_iteration(&mut self, iteration: usize, loss: f64, episodes: usize) -> ControlFlow<()> {
        self.iterations.push((iteration, loss, episodes));
        CONTINUE
    }
    fn on_iterate(&mut self, _: &Task, _: usize, morph: &[f64; 9], _: f64) -> ControlFlow<()> {
        self.iterates.push(*morph);
        CONTINUE
    }
}

const P0: [f64; 9] = [1.4, 0.8, 1.2, 1.6, 0.9, 1.1, 1.3, 0.7, 1.5];
const MAX_ITER: usize = 8;

// A short task2morph run on Finger Reach's fixed task from P_pred.
fn run(
    control_phase: usize,
    morph_scale: f64,
    protected: Option<usize>,
) -> (CodesignResult, Trace) {
    let s = Scenario::FingerReach;
    let task = Task::new(s, &s.default_task()).expect("task");
    let mut o = CodesignOptions::new(Method::Task2Morph);
    o.init_morph = Some(P0);
    o.lbfgsb.max_iter = MAX_ITER;
    o.control_phase_iters = control_phase;
    o.morph_scale = morph_scale;
    o.protected_iters = protected;
    let mut trace = Trace::default();
    let r = codesign(&task, &o, &mut trace).expect("codesign");
    assert_eq!(r.episodes, trace.morphs.len());
    assert!(r.iterations <= MAX_ITER, "{} iterations", r.iterations);
    // Observers count the run's iterations across its phases: 1, 2, ... without restarting.
    let numbers: Vec<usize> = trace.iterations.iter().map(|t| t.0).collect();
    assert_eq!(numbers, (1..=r.iterations).collect::<Vec<_>>());
    for (i, p) in r.morph.iter().enumerate() {
        assert!((task.bounds.lower[i]..=task.bounds.upper[i]).contains(p));
    }
    (r, trace)
}

#[test]
fn the_controls_phase_holds_p_at_p0() {
    let (r, trace) = run(3, 1.0, None);
    let phase_end = trace.iterations[2].2;
    assert!(trace.morphs[..phase_end].iter().all(|p| *p == P0));
    assert!(
        trace.morphs[phase_end..].iter().any(|p| *p != P0),
        "the joint phase never moved P"
    );
    assert_eq!(r.iterations, trace.iterations.len());
}

#[test]
fn protection_at_scale_one_is_the_unprotected_run() {
    let (free, _) = run(0, 1.0, None);
    let (protected, _) = run(0, 1.0, Some(3));
    assert_eq!(free.episode_losses, protected.episode_losses);
    assert_eq!(free.morph, protected.morph);
}

#[test]
fn a_protected_phase_as_long_as_the_budget_is_no_restart() {
    let (scaled, _) = run(0, 30.0, None);
    let (protected, _) = run(0, 30.0, Some(MAX_ITER));
    assert_eq!(scaled.episode_losses, protected.episode_losses);
}

#[test]
fn the_unscaled_restart_starts_at_the_scaled_phase_end_within_the_budget() {
    let k = 3;
    let (scaled, scaled_trace) = run(0, 30.0, None);
    let (r, trace) = run(0, 30.0, Some(k));
    // The first k iterations are the scaled run's own.
    let (_, loss_k, episodes_k) = trace.iterations[k - 1];
    assert_eq!(
        r.episode_losses[..episodes_k],
        scaled.episode_losses[..episodes_k]
    );
    assert_eq!(scaled_trace.iterations[k - 1].1, loss_k);
    // The restart evaluates the last scaled iterate first, then goes its own way.
    assert_eq!(r.episode_losses[episodes_k], loss_k);
    assert_eq!(trace.morphs[episodes_k], trace.iterates[k - 1]);
    assert_ne!(r.episode_losses, scaled.episode_losses);
    // Both phases share the budget, and the accepted iterates only go down.
    assert_eq!(r.iterations, trace.iterations.len());
    assert!(trace.iterations.windows(2).all(|w| w[1].1 <= w[0].1));
    assert!(r.loss <= loss_k);
}
