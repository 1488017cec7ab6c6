//! Co-design runs with two starts (docs/evidence.md, "A fine-tune that never ends worse than its
//! start"): the joint run from the start morphology P_start (from P = 1 in the `cross` schedule,
//! docs/mapping.md) on the calling thread, seen by the caller's observer, and a controls-only run
//! at P_start with the same controls and budget on a second thread. The lower final loss is kept,
//! so the result is never above what optimising the controls of P_start alone gives.

use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use super::Task;
use super::codesign::{CodesignOptions, CodesignResult, Method, codesign};
use super::episode::GradientMode;
use super::error::TaskError;
use super::observer::{EpisodeObserver, EpisodeRecord};
use super::start_episodes::{
    CONTROLS_ONLY, JOINT, JOINT_FROM_ONE, StartEpisodes, StartObserver, interleave,
};
use crate::morph::NUM_PARAMS;

/// One start of a run with several, as its result file records it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartOutcome {
    /// What the start optimises: `joint` (controls and P) or `controls-only` (P held at P_start).
    pub name: String,
    /// Its final loss.
    pub loss: f64,
    /// Its episodes (forward + backward simulations that gave a loss).
    pub episodes: usize,
    /// Its failed episodes.
    pub failed_episodes: usize,
    /// Its L-BFGS-B iterations.
    pub iterations: usize,
    /// Its wall time in seconds.
    pub wall_time_s: f64,
    /// Whether the run kept this start's result.
    pub kept: bool,
    /// The loss of each of its episodes, in order.
    pub episode_losses: Vec<f64>,
}

impl StartOutcome {
    // the outcome of one start's result.
    fn of(name: &str, r: &CodesignResult, kept: bool) -> Self {
        Self {
            name: name.into(),
            loss: r.loss,
            episodes: r.episodes,
            failed_episodes: r.failed_episodes,
            iterations: r.iterations,
            wall_time_s: r.wall_time_s,
            kept,
            episode_losses: r.episode_losses.clone(),
        }
    }
}

/// The frozen-morphology method of a start at the same P_start as `method` (`task2morph` ->
/// `task2morph-f`, `schedule-p1` and `diffhand` -> `diffhand-f`).
pub fn controls_only_method(method: Method) -> Method {
    match method {
        Method::Task2Morph | Method::Task2MorphF => Method::Task2MorphF,
        _ => Method::DiffHandF,
    }
}

/// The settings of the controls-only start beside a joint run of `options` from `p0` (already
/// inside the bounds): the same controls and budget, P held at `p0`.
pub(crate) fn controls_only_options(
    options: &CodesignOptions,
    p0: [f64; NUM_PARAMS],
) -> CodesignOptions {
    let mut c = CodesignOptions::new(controls_only_method(options.method));
    c.init_morph = Some(p0);
    c.controls = options.controls.clone();
    c.lbfgsb = options.lbfgsb.clone();
    c.stop_at_fraction = options.stop_at_fraction;
    c
}

/// The run of two starts side by side: the lower final loss of `joint` and `controls_only`
/// (the joint start on ties), with the episodes of both (`episode_losses` interleaved, as run in
/// parallel: a0, b0, a1, b1, …; each start's own in `starts`), their iterations and failures summed, and the wall time of the longer one (what
/// the two take side by side on idle cores; [`codesign_run`] records the measured wall time).
pub fn combine_starts(joint: CodesignResult, controls_only: CodesignResult) -> CodesignResult {
    combine_named(JOINT, joint, controls_only)
}

/// The run of the `cross` schedule's two starts side by side: as [`combine_starts`], the joint
/// start (`joint_from_one`, from P = 1) named `joint-from-p1`, and the run's P_start
/// (`init_morph`) the controls-only start's (docs/mapping.md, "The cross schedule").
pub fn combine_cross_starts(
    joint_from_one: CodesignResult,
    controls_only: CodesignResult,
) -> CodesignResult {
    combine_named(JOINT_FROM_ONE, joint_from_one, controls_only)
}

// [`combine_starts`] with the joint start named `joint_name`; the run's P_start is the
// controls-only start's (the joint start's too, except in the cross schedule).
fn combine_named(
    joint_name: &'static str,
    joint: CodesignResult,
    controls_only: CodesignResult,
) -> CodesignResult {
    let keep_second = controls_only.loss < joint.loss;
    let starts = vec![
        StartOutcome::of(joint_name, &joint, !keep_second),
        StartOutcome::of(CONTROLS_ONLY, &controls_only, keep_second),
    ];
    let losses = interleave(&joint.episode_losses, &controls_only.episode_losses);
    let (best_episode, best_loss) =
        losses
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |acc, (i, l)| {
                    if l < acc.1 { (i, l) } else { acc }
                },
            );
    let best_of = if controls_only.best_loss < joint.best_loss {
        &controls_only
    } else {
        &joint
    };
    let (best_morph, best_controls) = (best_of.best_morph, best_of.best_controls.clone());
    let episodes = joint.episodes + controls_only.episodes;
    let failed = joint.failed_episodes + controls_only.failed_episodes;
    let iterations = joint.iterations + controls_only.iterations;
    let wall = joint.wall_time_s.max(controls_only.wall_time_s);
    let (method, init_morph, initial_loss, model) = (
        joint.method.clone(),
        controls_only.init_morph,
        joint.initial_loss,
        joint.model.clone().or_else(|| controls_only.model.clone()),
    );
    let mut r = if keep_second { controls_only } else { joint };
    r.stop_message = format!(
        "{} start kept: {}",
        if keep_second {
            CONTROLS_ONLY
        } else {
            joint_name
        },
        r.stop_message
    );
    CodesignResult {
        method,
        init_morph,
        initial_loss,
        model,
        best_loss,
        best_episode,
        best_morph,
        best_controls,
        episode_losses: losses,
        episodes,
        failed_episodes: failed,
        iterations,
        wall_time_s: wall,
        starts,
        ..r
    }
}

/// A co-design run as the CLI and the studio run it: [`codesign`], or, with
/// [`CodesignOptions::two_starts`] on an unfrozen method, the joint run (seen by `observer`; from
/// P = 1 with [`CodesignOptions::joint_from_one`]) and a controls-only start at P_start on a
/// second thread, combined by [`combine_starts`] (or [`combine_cross_starts`]). When the
/// controls-only start wins, the observer sees its final point as one more episode and best (so
/// a recording or the studio ends on the kept design). Last, the observer gets every episode of
/// both starts ([`EpisodeObserver::on_starts`]; an episode log holds them instead of what it saw).
pub fn codesign_run(
    task: &Task,
    options: &CodesignOptions,
    observer: &mut dyn EpisodeObserver,
) -> Result<CodesignResult, TaskError> {
    if !options.two_starts || options.method.freezes_morphology() {
        return codesign(task, options, observer);
    }
    let mut p0 = options.init_morph.unwrap_or([1.0; NUM_PARAMS]);
    if p0.iter().any(|v| !v.is_finite()) {
        return Err(TaskError::Invalid(format!(
            "initial morphology {p0:?} is not finite"
        )));
    }
    for (i, v) in p0.iter_mut().enumerate() {
        *v = v.clamp(task.bounds.lower[i], task.bounds.upper[i]);
    }
    let second = controls_only_options(options, p0);
    let mut first = options.clone();
    let joint_name = if options.joint_from_one {
        first.init_morph = None;
        JOINT_FROM_ONE
    } else {
        JOINT
    };
    let started = std::time::Instant::now();
    let stop = AtomicBool::new(false);
    let (joint, controls_only) = std::thread::scope(|s| {
        let handle = s.spawn(|| {
            let mut watch = StartObserver::new(CONTROLS_ONLY, None, &stop);
            codesign(task, &second, &mut watch).map(|r| (r, watch.episodes))
        });
        observer.on_note(if options.joint_from_one {
            "start 1 of 2: joint from P = 1 (start 2 of 2, controls only at P_start, runs beside it)"
        } else {
            "start 1 of 2: joint from P_start (start 2 of 2, controls only at P_start, runs beside it)"
        });
        let mut watch = StartObserver::new(joint_name, Some(&mut *observer), &stop);
        let joint = codesign(task, &first, &mut watch).map(|r| (r, watch.episodes));
        if joint.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        let second = handle.join().unwrap_or_else(|_| {
            Err(TaskError::Invalid(
                "the controls-only start panicked".into(),
            ))
        });
        (joint, second)
    });
    let ((joint, joint_log), (controls_only, controls_log)) = (joint?, controls_only?);
    let joint_episodes = joint.episodes;
    let mut r = combine_named(joint_name, joint, controls_only);
    r.wall_time_s = started.elapsed().as_secs_f64();
    let controls_kept = r.starts.get(1).is_some_and(|s| s.kept);
    if controls_kept {
        observer.on_note("start 2 of 2 (controls only at P_start) ended lower: its design is kept");
        let ep = task.episode(&r.controls, &r.morph, GradientMode::Controls)?;
        let rec = EpisodeRecord {
            index: joint_episodes,
            loss: ep.loss,
            terms: &ep.terms,
            morph: &r.morph,
            controls: &r.controls,
            dl_dp: &ep.dl_dp,
        };
        let _ = observer.on_episode(task, &rec);
        let _ = observer.on_best(task, &rec);
    } else {
        observer.on_note("start 1 of 2 (joint) ended lower: its design is kept");
    }
    observer.on_starts(&StartEpisodes {
        episodes: interleave(&joint_log, &controls_log),
        kept: if controls_kept {
            CONTROLS_ONLY
        } else {
            joint_name
        },
    });
    Ok(r)
}
