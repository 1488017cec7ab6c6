//! Compare, the paper's claim live: task2morph (co-design from the network's predicted P) and
//! diffhand (from P = 1) on the same task and the same control start, on two worker threads
//! side by side, and which design ends lower.

use super::playback::Playback;
use super::run_progress::RunStatus;
use super::run_slot::RunSlot;
use super::worker::{FineTuneRequest, StartFrom, WorkerEvent};
use super::workers::Workers;
use crate::record::{SessionRecording, paths};
use crate::task::{Method, Scenario};

/// The two arms of a comparison, in plot order.
pub(crate) const ARMS: [&str; 2] = ["task2morph (from the prediction)", "diffhand (from P = 1)"];

/// A comparison of task2morph and diffhand on one task.
pub struct Compare {
    /// The task compared on.
    pub scenario: Scenario,
    /// Its features.
    pub features: Vec<f64>,
    /// The OBJ file in place of the scenario's movable object, if any.
    pub object: Option<std::path::PathBuf>,
    /// Per arm (`ARMS` order): its run slot (worker while it runs, and progress).
    pub runs: [RunSlot; 2],
    /// Per arm: its best rollout so far (what the viewport shows side by side).
    pub best: [Option<Playback>; 2],
}

impl Compare {
    // two workers on the same task: from the predicted P and from P = 1.
    /// Starts both arms on `features` of `scenario` (with the OBJ file `object` in place of its
    /// movable object, if any), task2morph from `predicted`, with at most `max_iter` L-BFGS-B
    /// iterations each; `repaint` is woken on their events; with a `session` recorded, each arm
    /// is recorded into it under `compare/<method>`; both run on threads of `workers`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn start(
        scenario: Scenario,
        features: &[f64],
        object: Option<&std::path::Path>,
        predicted: [f64; 9],
        max_iter: usize,
        repaint: Option<egui::Context>,
        session: Option<&SessionRecording>,
        workers: &Workers,
    ) -> Self {
        let arm = |start, method: Method| {
            let request = FineTuneRequest {
                scenario,
                features: features.to_vec(),
                object: object.map(std::path::Path::to_path_buf),
                start,
                max_iter: max_iter.max(1),
                sink: None,
                session: session.map(|s| s.run(&paths::compare_arm(method.name()))),
                prediction_spread: None,
            };
            let mut slot = RunSlot::new(scenario);
            slot.start(request, repaint.clone(), workers);
            slot
        };
        Self {
            scenario,
            features: features.to_vec(),
            object: object.map(std::path::Path::to_path_buf),
            best: [None, None],
            runs: [
                arm(StartFrom::Current(predicted), Method::Task2Morph),
                arm(StartFrom::One, Method::DiffHand),
            ],
        }
    }

    /// Applies what both workers sent since the last call; a new best rollout of an arm
    /// replaces its last.
    pub fn poll(&mut self) {
        for (slot, best) in self.runs.iter_mut().zip(&mut self.best) {
            for e in slot.poll() {
                if let WorkerEvent::Playback(pb) = e {
                    *best = Some(*pb);
                }
            }
        }
    }

    /// Cancels both arms (their last events still arrive).
    pub fn cancel(&mut self) {
        for slot in &mut self.runs {
            slot.cancel();
        }
    }

    /// Whether either arm still runs.
    pub fn is_running(&self) -> bool {
        self.runs.iter().any(RunSlot::is_running)
    }

    /// The best loss of each arm so far.
    pub fn best_losses(&self) -> [Option<f64>; 2] {
        self.runs.each_ref().map(|slot| slot.progress.best_loss())
    }

    // which arm ends lower, once both have ended.
    /// The verdict line: while running, each arm's episodes and best loss; when both have
    /// ended, which design ends lower and by how much.
    pub fn verdict(&self) -> String {
        let [a, b] = self.best_losses();
        if self.is_running() {
            let [pa, pb] = self.runs.each_ref().map(|slot| &slot.progress);
            return format!(
                "comparing: task2morph {} episodes (best {:.1}), diffhand {} episodes (best {:.1})",
                pa.points.len(),
                a.unwrap_or(f64::NAN),
                pb.points.len(),
                b.unwrap_or(f64::NAN)
            );
        }
        match (a, b) {
            (Some(a), Some(b)) if a < b => format!(
                "task2morph ends lower: {a:.1} vs diffhand {b:.1} ({:.0}% lower)",
                100.0 * (1.0 - a / b)
            ),
            (Some(a), Some(b)) if b < a => format!(
                "diffhand ends lower: {b:.1} vs task2morph {a:.1} ({:.0}% lower)",
                100.0 * (1.0 - b / a)
            ),
            (Some(a), Some(_)) => format!("both end at {a:.1}"),
            _ => {
                let why = self
                    .runs
                    .iter()
                    .find_map(|slot| match &slot.progress.status {
                        RunStatus::Failed(e) => Some(e.clone()),
                        _ => None,
                    });
                format!(
                    "no verdict: {}",
                    why.unwrap_or_else(|| "a run ended without episodes".into())
                )
            }
        }
    }
}
