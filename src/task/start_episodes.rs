//! The episodes of a run with several starts (docs/evidence.md, "A fine-tune that never ends
//! worse than its start"): each start's observer records its episodes; once both ended, the
//! caller's observer gets all of them, in the order they ran side by side, with the kept start
//! named ([`super::EpisodeObserver::on_starts`]), so an episode log holds every episode the run
//! counts.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

use super::Task;
use super::observer::{CONTINUE, EpisodeObserver, EpisodeRecord};
use crate::morph::NUM_PARAMS;

/// The name of the joint start (controls and P from P0).
pub(crate) const JOINT: &str = "joint";
/// The name of the joint start of the `cross` schedule (controls and P from P = 1, beside the
/// controls-only start at P0; docs/mapping.md, "The cross schedule").
pub(crate) const JOINT_FROM_ONE: &str = "joint-from-p1";
/// The name of the controls-only start (P held at P0).
pub(crate) const CONTROLS_ONLY: &str = "controls-only";

/// One episode of one start.
#[derive(Clone, Debug, PartialEq)]
pub struct StartEpisode {
    /// The start that ran it (`"joint"`, `"joint-from-p1"` or `"controls-only"`).
    pub start: &'static str,
    /// Its loss.
    pub loss: f64,
    /// Its unweighted loss terms.
    pub terms: Vec<(&'static str, f64)>,
    /// Its morphology P.
    pub morph: [f64; NUM_PARAMS],
}

/// Every episode of a run with several starts and the start it kept.
#[derive(Clone, Debug, PartialEq)]
pub struct StartEpisodes {
    /// The episodes in the order they ran side by side (first of each start, then the second of
    /// each, …): the run's `episode_losses` order, so the position is the run's episode index.
    pub episodes: Vec<StartEpisode>,
    /// The start whose result the run kept.
    pub kept: &'static str,
}

/// `a` and `b` interleaved: a0, b0, a1, b1, … (the episodes of two starts run side by side).
pub(crate) fn interleave<T: Clone>(a: &[T], b: &[T]) -> Vec<T> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    for i in 0..a.len().max(b.len()) {
        out.extend(a.get(i).cloned());
        out.extend(b.get(i).cloned());
    }
    out
}

/// The observer of one start: records its episodes; with the caller's observer it passes every
/// event on and raises `stop` when that observer asks the run to stop, without one it stops its
/// start once `stop` is raised.
pub(super) struct StartObserver<'a, 'o> {
    start: &'static str,
    caller: Option<&'a mut (dyn EpisodeObserver + 'o)>,
    stop: &'a AtomicBool,
    /// The episodes seen, in order.
    pub episodes: Vec<StartEpisode>,
}

impl<'a, 'o> StartObserver<'a, 'o> {
    /// The observer of `start`, passing events to `caller` (the start the caller watches) or,
    /// without one, stopping when `stop` is raised.
    pub(crate) fn new(
        start: &'static str,
        caller: Option<&'a mut (dyn EpisodeObserver + 'o)>,
        stop: &'a AtomicBool,
    ) -> Self {
        Self {
            start,
            caller,
            stop,
            episodes: Vec::new(),
        }
    }

    // the caller's answer `f` passed on (raising the flag on Break), or, without a caller,
    // Break once the flag is raised.
    fn watch(
        &mut self,
        f: impl FnOnce(&mut dyn EpisodeObserver) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        match &mut self.caller {
            Some(c) => {
                let flow = f(&mut **c);
                if flow.is_break() {
                    self.stop.store(true, Ordering::Relaxed);
                }
                flow
            }
            None if self.stop.load(Ordering::Relaxed) => ControlFlow::Break(()),
            None => CONTINUE,
        }
    }
}

impl EpisodeObserver for StartObserver<'_, '_> {
    fn on_episode(&mut self, task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.episodes.push(StartEpisode {
            start: self.start,
            loss: ep.loss,
            terms: ep.terms.to_vec(),
            morph: *ep.morph,
        });
        self.watch(|c| c.on_episode(task, ep))
    }
    fn on_best(&mut self, task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.watch(|c| c.on_best(task, ep))
    }
    fn on_iteration(&mut self, iteration: usize, loss: f64, episodes: usize) -> ControlFlow<()> {
        self.watch(|c| c.on_iteration(iteration, loss, episodes))
    }
    fn on_iterate(
        &mut self,
        task: &Task,
        iteration: usize,
        morph: &[f64; NUM_PARAMS],
        loss: f64,
    ) -> ControlFlow<()> {
        self.watch(|c| c.on_iterate(task, iteration, morph, loss))
    }
    fn on_note(&mut self, note: &str) {
        if let Some(c) = &mut self.caller {
            c.on_note(note);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaving_keeps_every_episode_in_parallel_order() {
        assert_eq!(
            interleave(&[1.0, 2.0, 3.0], &[10.0]),
            vec![1.0, 10.0, 2.0, 3.0]
        );
        assert_eq!(interleave(&[], &[4.0, 5.0]), vec![4.0, 5.0]);
    }

    #[test]
    fn a_start_without_the_caller_stops_when_raised_and_records_its_episodes() {
        let task = Task::new(crate::task::Scenario::FlipBox, &[15.0, 0.0, 5.0, 5.0, 5.0]).unwrap();
        let stop = AtomicBool::new(false);
        let mut o = StartObserver::new(CONTROLS_ONLY, None, &stop);
        let terms = [("f_touch", 2.0)];
        let rec = EpisodeRecord {
            index: 0,
            loss: 3.0,
            terms: &terms,
            morph: &[1.0; NUM_PARAMS],
            controls: &[],
            dl_dp: &[0.0; NUM_PARAMS],
        };
        assert!(o.on_episode(&task, &rec).is_continue());
        stop.store(true, Ordering::Relaxed);
        assert!(o.on_episode(&task, &rec).is_break());
        assert_eq!(o.episodes.len(), 2);
        assert_eq!(o.episodes[0].start, CONTROLS_ONLY);
        assert_eq!(o.episodes[0].terms, terms.to_vec());
    }
}
