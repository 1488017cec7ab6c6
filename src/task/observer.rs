//! Observers of co-design runs: the [`EpisodeObserver`] trait (progress bars, the episode log,
//! the Rerun recorder, the studio's worker), a [`FanOut`] that hands every event to several
//! observers, and a [`CancelFlag`] that stops a run from another thread.
//!
//! Every observer method returns a [`ControlFlow`]: `Break` stops the run after the current
//! episode, and [`codesign`](fn@super::codesign) then reports the stop reason `Cancelled` at the
//! last accepted iterate.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::Task;
use super::start_episodes::StartEpisodes;
use crate::morph::NUM_PARAMS;

/// Go on with the run (what every observer method returns by default).
pub const CONTINUE: ControlFlow<()> = ControlFlow::Continue(());

/// One episode as seen by an observer.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeRecord<'a> {
    /// Episode index (0-based).
    pub index: usize,
    /// Loss.
    pub loss: f64,
    /// Unweighted loss terms.
    pub terms: &'a [(&'static str, f64)],
    /// The morphology P of the episode.
    pub morph: &'a [f64; NUM_PARAMS],
    /// The controls a of the episode.
    pub controls: &'a [f64],
    /// dL/dP (zeros when the morphology is frozen).
    pub dl_dp: &'a [f64; NUM_PARAMS],
}

/// Watches a co-design run (progress bars, the Rerun recorder, the studio). All methods default
/// to doing nothing and going on; returning `Break` stops the run (stop reason `Cancelled`).
pub trait EpisodeObserver {
    /// After every episode (forward + backward).
    fn on_episode(&mut self, _task: &Task, _episode: &EpisodeRecord<'_>) -> ControlFlow<()> {
        CONTINUE
    }
    /// When an episode has the lowest loss so far (called after `on_episode`). A recorder can
    /// replay it with [`Task::rollout`] to show poses and contacts.
    fn on_best(&mut self, _task: &Task, _episode: &EpisodeRecord<'_>) -> ControlFlow<()> {
        CONTINUE
    }
    /// After every accepted L-BFGS-B iteration.
    fn on_iteration(&mut self, _iteration: usize, _loss: f64, _episodes: usize) -> ControlFlow<()> {
        CONTINUE
    }
    /// After every accepted L-BFGS-B iteration, with its morphology iterate P (Task2Morph's
    /// online training regresses the network onto it).
    fn on_iterate(
        &mut self,
        _task: &Task,
        _iteration: usize,
        _morph: &[f64; NUM_PARAMS],
        _loss: f64,
    ) -> ControlFlow<()> {
        CONTINUE
    }
    /// A change of phase or start, as a short line ("start 1 of 2: joint from P_start, P scaled ×30"),
    /// for a progress display.
    fn on_note(&mut self, _note: &str) {}
    /// After a run of several starts ([`super::codesign_run`]), once: every episode of every
    /// start in the order they ran side by side, and the kept start. The episodes seen live
    /// were the first start's only; an episode log replaces them with these.
    fn on_starts(&mut self, _starts: &StartEpisodes) {}
}

/// An observer that does nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl EpisodeObserver for NoObserver {}

/// Several observers seen as one: every event goes to each of them in order, and the run stops
/// when any of them asks to (all of them still see the event that stopped it).
#[derive(Default)]
pub struct FanOut<'a> {
    observers: Vec<&'a mut dyn EpisodeObserver>,
}

impl<'a> FanOut<'a> {
    /// No observers yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an observer (events reach observers in the order they were added).
    pub fn with(mut self, observer: &'a mut dyn EpisodeObserver) -> Self {
        self.observers.push(observer);
        self
    }

    /// Adds an observer in place.
    pub fn push(&mut self, observer: &'a mut dyn EpisodeObserver) {
        self.observers.push(observer);
    }

    /// The number of observers.
    pub fn len(&self) -> usize {
        self.observers.len()
    }

    /// Whether there are no observers.
    pub fn is_empty(&self) -> bool {
        self.observers.is_empty()
    }

    // call `f` on every observer; Break if any returned Break.
    fn each(
        &mut self,
        mut f: impl FnMut(&mut dyn EpisodeObserver) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        let mut flow = CONTINUE;
        for o in &mut self.observers {
            if f(&mut **o).is_break() {
                flow = ControlFlow::Break(());
            }
        }
        flow
    }
}

impl EpisodeObserver for FanOut<'_> {
    fn on_episode(&mut self, task: &Task, episode: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.each(|o| o.on_episode(task, episode))
    }
    fn on_best(&mut self, task: &Task, episode: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.each(|o| o.on_best(task, episode))
    }
    fn on_iteration(&mut self, iteration: usize, loss: f64, episodes: usize) -> ControlFlow<()> {
        self.each(|o| o.on_iteration(iteration, loss, episodes))
    }
    fn on_iterate(
        &mut self,
        task: &Task,
        iteration: usize,
        morph: &[f64; NUM_PARAMS],
        loss: f64,
    ) -> ControlFlow<()> {
        self.each(|o| o.on_iterate(task, iteration, morph, loss))
    }
    fn on_note(&mut self, note: &str) {
        for o in &mut self.observers {
            o.on_note(note);
        }
    }
    fn on_starts(&mut self, starts: &StartEpisodes) {
        for o in &mut self.observers {
            o.on_starts(starts);
        }
    }
}

/// A flag that another thread raises to stop a run: as an observer it asks the run to stop at
/// the first event after [`CancelFlag::cancel`]. Clones share the flag.
#[derive(Clone, Debug, Default)]
pub struct CancelFlag(Arc<AtomicBool>);

impl CancelFlag {
    /// A flag not raised.
    pub fn new() -> Self {
        Self::default()
    }

    /// Raises the flag: the run stops after its current episode.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag was raised.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// A flag raised when `flag` is set (by a signal handler, for example).
    pub fn from_shared(flag: Arc<AtomicBool>) -> Self {
        Self(flag)
    }

    // Break once the flag is raised.
    fn flow(&self) -> ControlFlow<()> {
        if self.is_cancelled() {
            ControlFlow::Break(())
        } else {
            CONTINUE
        }
    }
}

impl EpisodeObserver for CancelFlag {
    fn on_episode(&mut self, _task: &Task, _episode: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.flow()
    }
    fn on_iteration(&mut self, _iteration: usize, _loss: f64, _episodes: usize) -> ControlFlow<()> {
        self.flow()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::Scenario;

    // counts events and breaks on the episode with index `stop_at`.
    struct Counter {
        episodes: usize,
        stop_at: Option<usize>,
    }

    impl EpisodeObserver for Counter {
        fn on_episode(&mut self, _task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
            self.episodes += 1;
            if Some(ep.index) == self.stop_at {
                ControlFlow::Break(())
            } else {
                CONTINUE
            }
        }
    }

    fn record(index: usize) -> EpisodeRecord<'static> {
        EpisodeRecord {
            index,
            loss: 1.0,
            terms: &[],
            morph: &[1.0; 9],
            controls: &[],
            dl_dp: &[0.0; 9],
        }
    }

    #[test]
    fn fan_out_reaches_every_observer_and_breaks_when_any_does() {
        let s = Scenario::RotatePlank;
        let task = Task::new(s, &s.default_task()).unwrap();
        let mut a = Counter {
            episodes: 0,
            stop_at: Some(1),
        };
        let mut b = Counter {
            episodes: 0,
            stop_at: None,
        };
        let mut fan = FanOut::new().with(&mut a).with(&mut b);
        assert_eq!(fan.len(), 2);
        assert!(fan.on_episode(&task, &record(0)).is_continue());
        assert!(fan.on_episode(&task, &record(1)).is_break());
        assert!(fan.on_best(&task, &record(1)).is_continue());
        drop(fan);
        assert_eq!((a.episodes, b.episodes), (2, 2));
    }

    #[test]
    fn cancel_flag_breaks_after_it_is_raised_in_every_clone() {
        let s = Scenario::RotatePlank;
        let task = Task::new(s, &s.default_task()).unwrap();
        let mut flag = CancelFlag::new();
        let remote = flag.clone();
        assert!(flag.on_episode(&task, &record(0)).is_continue());
        remote.cancel();
        assert!(flag.is_cancelled());
        assert!(flag.on_episode(&task, &record(1)).is_break());
        assert!(flag.on_iteration(1, 1.0, 2).is_break());
    }
}
