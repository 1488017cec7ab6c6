//! The studio's worker runs: the fine-tune (start, cancel, its events applied each frame), the
//! comparison of task2morph and diffhand, and stopping them all when the studio closes.

use super::super::compare::Compare;
use super::super::worker::{FineTuneRequest, StartFrom, WorkerEvent};
use super::StudioApp;

/// How long closing the studio waits at most for its cancelled workers to end their current
/// episode and close their recordings (an episode takes well under a second on an idle machine).
pub(crate) const EXIT_WAIT: std::time::Duration = std::time::Duration::from_secs(60);

impl StudioApp {
    // both arms on the current task: from the predicted P and from P = 1.
    /// Starts comparing task2morph (from the predicted P) and diffhand (from P = 1) on the
    /// current task, [`FineTuneSettings::max_iter`](super::super::panels::FineTuneSettings::max_iter) iterations each (cancelling one running).
    pub fn start_compare(&mut self) {
        self.cancel_compare();
        let task = self.design.task();
        let (scenario, features) = (task.scenario, &task.features);
        let (predicted, max_iter) = (*self.design.predicted(), self.settings.max_iter);
        let repaint = self.repaint.clone();
        let object = self.design.object_file();
        let session = self.session.as_ref().map(|s| &s.file);
        self.compare = Some(Compare::start(
            scenario,
            features,
            object,
            predicted,
            max_iter,
            repaint,
            session,
            &self.workers,
        ));
    }

    /// Cancels both arms of the comparison.
    pub fn cancel_compare(&mut self) {
        if let Some(c) = &mut self.compare {
            c.cancel();
        }
    }

    // start a fine-tune of the current task from the current design or P = 1.
    /// Starts a fine-tune of the current task (cancelling one that runs).
    pub fn start_fine_tune(&mut self) {
        let p = *self.design.design();
        let request = FineTuneRequest {
            scenario: self.scenario(),
            features: self.design.task().features.clone(),
            object: self.design.object_file().map(std::path::Path::to_path_buf),
            start: if self.settings.from_current {
                StartFrom::Current(p)
            } else {
                StartFrom::One
            },
            max_iter: self.settings.max_iter.max(1),
            sink: self.settings.sink(),
            session: self.session.as_ref().map(|s| s.file.run("")),
            // the spread belongs to the start only when it is the prediction.
            prediction_spread: (self.design.spread().copied())
                .filter(|_| p == *self.design.predicted()),
        };
        self.fine_tune
            .start(request, self.repaint.clone(), &self.workers);
    }

    /// Closing the studio: cancels every worker (fine-tune, comparison, ground truth) and waits
    /// at most `EXIT_WAIT` for the fine-tune to end its episode and close its Rerun recording
    /// and for the other workers to end (each joined), then ends a session being recorded (its
    /// file closed validly); whether the fine-tune ended.
    pub fn shut_down(&mut self) -> bool {
        self.cancel_compare();
        self.mapping.forget();
        let ended = self.fine_tune.shut_down(EXIT_WAIT);
        self.compare = None;
        self.workers.wait_idle(EXIT_WAIT);
        self.stop_recording();
        ended
    }

    /// The studio's worker threads: how many it spawned, runs and joined (the soak's count).
    pub fn worker_stats(&self) -> super::super::workers::WorkerStats {
        self.workers.stats()
    }

    /// Cancels the running fine-tune (what "Cancel" does); its last events still arrive.
    pub fn cancel_fine_tune(&mut self) {
        self.fine_tune.cancel();
    }

    // drain the worker's events; the finger follows each new best.
    /// Applies what the worker sent since the last frame (the UI calls it every frame).
    pub fn poll_worker(&mut self) {
        let task = self.design.task();
        let same_task = (self.fine_tune.request()).is_some_and(|r| {
            r.scenario == task.scenario
                && r.features == task.features
                && r.object.as_deref() == self.design.object_file()
        });
        let (mut best, mut finished) = (None, false);
        for e in self.fine_tune.poll() {
            match e {
                WorkerEvent::Best { morph, .. } => best = Some(morph),
                WorkerEvent::Playback(pb) if same_task => self.playback.offer(*pb),
                WorkerEvent::Finished(_) => finished = true,
                _ => {}
            }
        }
        if let Some(p) = best.filter(|_| same_task) {
            self.report(|app| app.set_design(p));
        }
        // once the run ended, the finger and the object framed over its best rollout, even
        // when the designer moved the camera (issue 35 §5; while it runs, each new best's
        // design re-frames a camera at home, as any design change).
        if same_task && finished {
            self.frame_rollout(true);
        }
    }
}
