//! What the UI knows about a fine-tune: every episode's loss, weighted terms and P (for the
//! plots), the iteration count, the best loss and design, and how the run ended.

use super::result_file::SavedResult;
use super::worker::WorkerEvent;
use crate::task::{Scenario, StartOutcome};

/// How the line naming the kept start begins (the fine-tune panel and the compare view).
pub(crate) const KEPT_START: &str = "kept start";

/// One plotted episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodePoint {
    /// Episode index.
    pub index: usize,
    /// Total loss.
    pub loss: f64,
    /// Best loss up to this episode.
    pub best_loss: f64,
    /// Weighted loss terms (weight × term), in the scenario's order.
    pub weighted_terms: Vec<f64>,
    /// The morphology P.
    pub morph: [f64; 9],
}

/// The state of a run as the UI shows it.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Nothing started yet.
    Idle,
    /// The worker is running.
    Running,
    /// Cancel was asked for; waiting for the current episode to end.
    Cancelling,
    /// The run ended; the stop message.
    Finished(String),
    /// The run failed; why.
    Failed(String),
}

/// Progress of the current (or last) fine-tune.
#[derive(Clone, Debug, PartialEq)]
pub struct RunProgress {
    /// The scenario whose terms the points hold.
    pub scenario: Scenario,
    /// Every episode so far.
    pub points: Vec<EpisodePoint>,
    /// Accepted L-BFGS-B iterations.
    pub iteration: usize,
    /// The best loss and its design so far.
    pub best: Option<(f64, [f64; 9])>,
    /// The run's state.
    pub status: RunStatus,
    /// Warnings the run sent (kept until the next run).
    pub warnings: Vec<String>,
    /// The run's last phase or start note ("start 1 of 2: joint from P_start …").
    pub note: Option<String>,
    /// The starts of the finished run (empty for a single start or while it runs).
    pub starts: Vec<StartOutcome>,
}

impl RunProgress {
    /// No run yet for `scenario`.
    pub fn new(scenario: Scenario) -> Self {
        Self {
            scenario,
            points: Vec::new(),
            iteration: 0,
            best: None,
            status: RunStatus::Idle,
            warnings: Vec::new(),
            note: None,
            starts: Vec::new(),
        }
    }

    // the episode losses of a result file, as points without terms or morphology.
    /// The progress of a finished run read back from a result file (`file` names it in the
    /// status): its episode losses and running best (no loss terms or morphology per episode:
    /// the file does not keep them), its iterations, best loss and design.
    pub fn reopened(scenario: Scenario, r: &SavedResult, file: &str) -> Self {
        let mut best_loss = f64::INFINITY;
        let points = (r.episode_losses.iter().enumerate())
            .map(|(index, &loss)| {
                best_loss = best_loss.min(loss);
                EpisodePoint {
                    index,
                    loss,
                    best_loss,
                    weighted_terms: Vec::new(),
                    morph: [f64::NAN; 9],
                }
            })
            .collect();
        Self {
            points,
            iteration: r.iterations,
            best: Some((r.best_loss, r.best_morph)),
            status: RunStatus::Finished(match r.stop_message.as_str() {
                "" => format!("reopened {file}"),
                m => format!("reopened {file}: {m}"),
            }),
            ..Self::new(scenario)
        }
    }

    // fold one worker event into the progress.
    /// Applies a worker event (Playback events are the app's, not the progress's).
    pub(crate) fn apply(&mut self, event: &WorkerEvent) {
        match event {
            WorkerEvent::Episode {
                index,
                loss,
                terms,
                morph,
            } => {
                let best_loss = self.points.last().map_or(*loss, |p| p.best_loss.min(*loss));
                let weights = self.scenario.loss_terms();
                let weighted_terms = terms
                    .iter()
                    .map(|(name, v)| {
                        let w = weights
                            .iter()
                            .find(|t| t.name == *name)
                            .map_or(1.0, |t| t.weight);
                        w * v
                    })
                    .collect();
                self.points.push(EpisodePoint {
                    index: *index,
                    loss: *loss,
                    best_loss,
                    weighted_terms,
                    morph: *morph,
                });
            }
            WorkerEvent::Iteration { iteration, .. } => self.iteration = *iteration,
            WorkerEvent::Best { loss, morph, .. } => self.best = Some((*loss, *morph)),
            WorkerEvent::Warning(w) => self.warnings.push(w.clone()),
            WorkerEvent::Note(n) => self.note = Some(n.clone()),
            WorkerEvent::Finished(Ok(r)) => {
                self.status = RunStatus::Finished(r.stop_message.clone());
                self.starts = r.starts.clone();
            }
            WorkerEvent::Finished(Err(e)) => self.status = RunStatus::Failed(e.clone()),
            WorkerEvent::Playback(_) => {}
        }
    }

    /// Whether the worker is still running.
    pub fn is_running(&self) -> bool {
        matches!(self.status, RunStatus::Running | RunStatus::Cancelling)
    }

    /// The loss of the first episode.
    pub fn initial_loss(&self) -> Option<f64> {
        self.points.first().map(|p| p.loss)
    }

    /// The best loss so far.
    pub fn best_loss(&self) -> Option<f64> {
        self.best.map(|b| b.0)
    }

    // "kept start 2 of 2 (controls-only): loss 12.3 · start 1 (joint) ended at 14.0".
    /// The phase line: while the run goes, its current start and phase; once it has ended with
    /// several starts, which one was kept (`KEPT_START` …) and where the others ended.
    pub fn phase_line(&self) -> Option<String> {
        let n = self.starts.len();
        if let Some(k) = self.starts.iter().position(|s| s.kept) {
            let kept = &self.starts[k];
            let others: Vec<String> = self
                .starts
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(i, s)| format!("start {} ({}) ended at {:.4}", i + 1, s.name, s.loss))
                .collect();
            let mut line = format!(
                "{KEPT_START} {} of {n} ({}): loss {:.4}",
                k + 1,
                kept.name,
                kept.loss
            );
            for o in others {
                line.push_str(" · ");
                line.push_str(&o);
            }
            return Some(line);
        }
        self.note.clone()
    }

    /// The progress line (also the accessible text): iteration, episodes, loss, best loss.
    pub fn summary(&self) -> String {
        let state = match &self.status {
            RunStatus::Idle => return "not started".to_string(),
            RunStatus::Running => "running".to_string(),
            RunStatus::Cancelling => "cancelling".to_string(),
            RunStatus::Finished(m) => m.clone(),
            RunStatus::Failed(_) => "failed".to_string(),
        };
        let loss = self.points.last().map_or(f64::NAN, |p| p.loss);
        let best = self.best_loss().unwrap_or(f64::NAN);
        format!(
            "iteration {} · {} episodes · loss {loss:.4} · best loss {best:.4} · {state}",
            self.iteration,
            self.points.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn episodes_fold_into_points_with_a_falling_best_and_weighted_terms() {
        let mut p = RunProgress::new(Scenario::FlipBox);
        for (i, loss) in [3.0, 5.0, 2.0].into_iter().enumerate() {
            p.apply(&WorkerEvent::Episode {
                index: i,
                loss,
                terms: vec![("f_u", 1.0), ("f_touch", 2.0), ("f_flip", 0.1)],
                morph: [1.0; 9],
            });
        }
        let best: Vec<f64> = p.points.iter().map(|q| q.best_loss).collect();
        assert_eq!(best, [3.0, 3.0, 2.0]);
        assert_eq!(p.points[0].weighted_terms, [5.0, 2.0, 5.0]);
        assert_eq!(p.summary(), "not started");
        p.status = RunStatus::Running;
        p.apply(&WorkerEvent::Iteration { iteration: 2 });
        assert!(
            p.summary().starts_with("iteration 2 · 3 episodes"),
            "{}",
            p.summary()
        );
        assert_eq!(p.phase_line(), None);
        p.apply(&WorkerEvent::Note(
            "start 1 of 2: joint from P_start".into(),
        ));
        assert_eq!(
            p.phase_line().as_deref(),
            Some("start 1 of 2: joint from P_start")
        );
        p.apply(&WorkerEvent::Finished(Err("boom".into())));
        assert_eq!(p.status, RunStatus::Failed("boom".into()));
        assert!(!p.is_running());
    }
}
