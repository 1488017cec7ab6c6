//! One co-design run of the studio on a worker thread: the worker while it runs, the progress it
//! reported, the result it ended with, and the restart timer of a run cancelled by a task change.
//! The fine-tune is one slot; each arm of the comparison is another.

use super::run_progress::{RunProgress, RunStatus};
use super::worker::{FineTune, FineTuneRequest, WorkerEvent};
use super::workers::Workers;
use crate::task::{CodesignResult, Scenario};

/// Seconds after the last task change before a cancelled fine-tune restarts.
pub(crate) const RESTART_DELAY: f64 = 0.4;

/// When a run that a task change cancelled starts again.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Restart {
    /// No restart is due.
    #[default]
    Off,
    /// A restart was asked for; the next frame sets its time ([`RESTART_DELAY`] from then).
    Requested,
    /// The restart is due at this UI time (seconds), once no worker runs.
    At(f64),
}

/// A run slot: its worker, what it reported, its result and its restart timer.
pub struct RunSlot {
    /// The worker while it runs.
    pub(crate) worker: Option<FineTune>,
    /// What the current or last run reported.
    pub progress: RunProgress,
    /// The result of the last run that finished.
    pub result: Option<Box<CodesignResult>>,
    /// The OBJ file that run used in place of the movable object, if any.
    pub result_object: Option<std::path::PathBuf>,
    /// When the run starts again after a task change.
    pub(crate) restart: Restart,
}

impl RunSlot {
    /// An empty slot for `scenario` (no run yet).
    pub fn new(scenario: Scenario) -> Self {
        Self {
            worker: None,
            progress: RunProgress::new(scenario),
            result: None,
            result_object: None,
            restart: Restart::Off,
        }
    }

    /// Starts `request` on a worker thread of `workers` (stopping the one running); `repaint` is
    /// woken on its events.
    pub(crate) fn start(
        &mut self,
        request: FineTuneRequest,
        repaint: Option<egui::Context>,
        workers: &Workers,
    ) {
        self.stop();
        self.restart = Restart::Off;
        self.progress = RunProgress::new(request.scenario);
        self.progress.status = RunStatus::Running;
        self.result = None;
        self.worker = Some(FineTune::start(request, repaint, workers));
    }

    /// Cancels the run and its restart (what "Cancel" does); its last events still arrive.
    pub fn cancel(&mut self) {
        self.restart = Restart::Off;
        if let Some(worker) = &self.worker {
            worker.cancel();
            if self.progress.is_running() {
                self.progress.status = RunStatus::Cancelling;
            }
        }
    }

    /// Cancels and forgets the worker (its thread ends after the current episode and is joined by
    /// the registry it runs on).
    pub fn stop(&mut self) {
        if let Some(worker) = self.worker.take() {
            worker.cancel();
            if self.progress.is_running() {
                self.progress.status = RunStatus::Finished("cancelled".into());
            }
        }
    }

    /// Cancels the run and waits at most `timeout` for its worker to end (the studio closing);
    /// whether no worker runs any more.
    pub fn shut_down(&mut self, timeout: std::time::Duration) -> bool {
        self.cancel();
        self.worker.as_mut().is_none_or(|w| w.wait(timeout))
    }

    /// Stops the run and forgets it all: no restart, fresh progress for `scenario`, no result.
    pub fn clear(&mut self, scenario: Scenario) {
        self.stop();
        *self = Self::new(scenario);
    }

    /// After a task change: a running (or restart-pending) run stops and restarts
    /// [`RESTART_DELAY`] seconds after the last change.
    pub fn restart_later(&mut self, was_running: bool) {
        if was_running {
            self.stop();
            self.restart = Restart::Requested;
        }
    }

    /// Whether the run is running or restarts soon.
    pub fn is_active(&self) -> bool {
        self.progress.is_running() || self.restart != Restart::Off
    }

    /// Whether the restart is due at UI time `now` (a requested restart gets its time here).
    pub fn restart_due(&mut self, now: f64) -> bool {
        match self.restart {
            Restart::Off => false,
            Restart::Requested => {
                self.restart = Restart::At(now + RESTART_DELAY);
                false
            }
            Restart::At(at) => now >= at && self.worker.is_none(),
        }
    }

    /// Whether the run is running (or cancelling).
    pub fn is_running(&self) -> bool {
        self.progress.is_running()
    }

    /// What the running worker runs.
    pub(crate) fn request(&self) -> Option<&FineTuneRequest> {
        self.worker.as_ref().map(|w| &w.request)
    }

    // drain the worker: progress, result, and the worker dropped once it finished.
    /// Applies what the worker sent since the last call to the progress and returns it; a
    /// finished run's result is kept and its worker forgotten.
    pub(crate) fn poll(&mut self) -> Vec<WorkerEvent> {
        let Some(worker) = &self.worker else {
            return Vec::new();
        };
        let events = worker.events();
        let object = worker.request.object.clone();
        let mut finished = false;
        for e in &events {
            self.progress.apply(e);
            if let WorkerEvent::Finished(r) = e {
                finished = true;
                if let Ok(r) = r {
                    self.result = Some(r.clone());
                    self.result_object = object.clone();
                }
            }
        }
        if finished {
            self.worker = None;
        }
        events
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_requested_restart_is_due_a_delay_after_the_next_frame() {
        let mut slot = RunSlot::new(Scenario::FlipBox);
        assert!(!slot.restart_due(0.0));
        slot.restart_later(false);
        assert_eq!(slot.restart, Restart::Off);
        slot.restart_later(true);
        assert!(slot.is_active());
        assert!(!slot.restart_due(10.0));
        assert_eq!(slot.restart, Restart::At(10.0 + RESTART_DELAY));
        assert!(!slot.restart_due(10.1));
        assert!(slot.restart_due(10.0 + RESTART_DELAY));
        slot.cancel();
        assert!(!slot.is_active());
    }
}
