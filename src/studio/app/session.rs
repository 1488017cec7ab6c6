//! "Record session" (`studio --record FILE.rrd`): the studio recording its whole session into
//! one `.rrd` ([`crate::record::SessionRecording`]; docs/studio.md, "Recording a session"). Each
//! frame logs what changed since the last: the task and design shown, the Mapping view's sweep
//! and the ground truth points that arrived; the runs log themselves (their requests carry the
//! session).

use std::path::Path;

use super::super::error::StudioError;
use super::super::memory::RightView;
use super::super::truth::TruthKey;
use super::StudioApp;
use crate::morph::NUM_PARAMS;
use crate::record::{SessionRecording, SweepShown, TaskShown};
use crate::task::Scenario;

/// Seconds of UI time between two task changes logged into a session: a drag logs five states
/// a second, not one per frame (its last state once the interval has passed).
const TASK_INTERVAL: f64 = 0.2;
/// Seconds of UI time between two fingers (cages and meshes) of a changing design logged into a
/// session, at least. The meshes were most of what a session grew by (docs/studio.md,
/// "Recording a session": "Size").
const FINGER_INTERVAL: f64 = 3.0;
/// While the design keeps changing (a drag, the demo tour's walk, a fine-tune's new bests), its
/// finger is logged again only once some parameter of P moved by this much since the finger
/// last logged; the last design is logged once it has stood still for [`TASK_INTERVAL`].
const FINGER_STEP: f64 = 0.05;

/// A session being recorded and what of the studio it holds already.
pub(super) struct Session {
    /// The recording.
    pub(super) file: SessionRecording,
    // the task and design last logged, and the UI time they were.
    task: Option<(Scenario, Vec<f64>, [f64; NUM_PARAMS])>,
    task_time: f64,
    // the design whose finger was last logged, and the UI time it was.
    finger: Option<(Scenario, [f64; NUM_PARAMS])>,
    finger_time: f64,
    // the sweep last logged.
    sweep: Option<TruthKey>,
    // the ground truth last logged: its key and how many points.
    truth: Option<(TruthKey, usize)>,
}

impl StudioApp {
    /// Starts recording the session to `path` ("Record session", `studio --record`); an
    /// existing file is refused unless `force`. A session already recorded ends first.
    pub fn start_recording(&mut self, path: &Path, force: bool) -> Result<(), StudioError> {
        self.stop_recording();
        let file = SessionRecording::create(path, force)?;
        self.session = Some(Session {
            file,
            task: None,
            task_time: f64::NEG_INFINITY,
            finger: None,
            finger_time: f64::NEG_INFINITY,
            sweep: None,
            truth: None,
        });
        self.record_frame(f64::NEG_INFINITY);
        self.notice = Some(format!("recording the session to {}", path.display()));
        Ok(())
    }

    /// Ends the session being recorded, if any: its file is closed validly under its name.
    pub fn stop_recording(&mut self) {
        if let Some(session) = self.session.take() {
            self.notice = Some(match session.file.finish() {
                Ok(path) => format!("session recorded to {}", path.display()),
                Err(e) => format!("the session recording failed: {e}"),
            });
        }
    }

    /// The file the session is being recorded to, if one is.
    pub fn recording(&self) -> Option<&Path> {
        self.session.as_ref().map(|s| s.file.path())
    }

    /// Mesh messages the studio thread sent into the session so far (a task change that does
    /// not move the finger sends none).
    pub fn session_mesh_messages(&self) -> Option<usize> {
        self.session.as_ref().map(|s| s.file.mesh_messages())
    }

    // the "Record session" toggle: start (to the file named beside it) or stop.
    pub(super) fn toggle_recording(&mut self) {
        if self.session.is_some() {
            self.stop_recording();
        } else {
            let path = std::path::PathBuf::from(self.session_path.trim());
            self.report(|app| app.start_recording(&path, false));
        }
    }

    // log what changed since the last frame at UI time `time`: task and design (at most every
    // TASK_INTERVAL, the last state of a drag once it has passed), the finger (at most every
    // FINGER_INTERVAL, when it moved by FINGER_STEP or stood still), sweep, ground truth.
    pub(super) fn record_frame(&mut self, time: f64) {
        let Some(session) = &mut self.session else {
            return;
        };
        let task = self.design.task();
        let now = (task.scenario, task.features.clone(), *self.design.design());
        let mut result = Ok(());
        let changed = session.task.as_ref() != Some(&now);
        let due = time - session.task_time >= TASK_INTERVAL || time < session.task_time;
        let mut wait = None;
        if changed && !due {
            wait = Some(TASK_INTERVAL);
        } else if changed {
            session.task_time = time;
            let shown = TaskShown {
                scenario: now.0,
                features: &now.1,
                predicted: self.design.predicted(),
                spread: self.design.spread(),
                design: &now.2,
            };
            result = session.file.log_task(&shown);
            session.task = Some(now.clone());
        }
        let finger = (now.0, now.2);
        if session.finger != Some(finger) && result.is_ok() {
            let still = !changed && time - session.task_time >= TASK_INTERVAL;
            let moved = session.finger.is_none_or(|(scenario, last)| {
                scenario != finger.0
                    || (last.iter().zip(&finger.1)).any(|(a, b)| (a - b).abs() >= FINGER_STEP)
            });
            let finger_due = time - session.finger_time >= FINGER_INTERVAL;
            if (finger_due && (still || moved)) || time < session.finger_time {
                session.finger_time = time;
                session.finger = Some(finger);
                result = session.file.log_finger(self.design.geometry());
            } else {
                wait = Some(TASK_INTERVAL);
            }
        }
        if let (Some(wait), Some(ctx)) = (wait, &self.repaint) {
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(wait));
        }
        if self.right_view == RightView::Mapping && result.is_ok() {
            result = self.record_mapping();
        }
        if let Err(e) = result {
            self.error = Some(format!("session recording: {e}"));
        }
    }

    // the sweep shown when it changed, the ground truth when points arrived.
    fn record_mapping(&mut self) -> Result<(), crate::record::RecordError> {
        let key = self.mapping.key(self.design.task());
        let logged = self.session.as_ref().and_then(|s| s.sweep.as_ref());
        if logged != Some(&key)
            && let Some(sweep) = self.mapping.sweep(&mut self.design)
            && let Some(session) = &mut self.session
        {
            session.file.log_sweep(&SweepShown {
                scenario: key.scenario,
                feature: key.feature,
                values: &sweep.values,
                morphs: &sweep.morphs,
                spreads: &sweep.spreads,
            })?;
            session.sweep = Some(key.clone());
        }
        let points: Vec<(f64, [f64; NUM_PARAMS])> = (self.mapping.truth.entry(&key))
            .map(|e| e.done().map(|p| (p.value, p.morph)).collect())
            .unwrap_or_default();
        let Some(session) = &mut self.session else {
            return Ok(());
        };
        let seen = (key.clone(), points.len());
        if !points.is_empty() && session.truth.as_ref() != Some(&seen) {
            session.file.log_truth(key.scenario, key.feature, &points)?;
            session.truth = Some(seen);
        }
        Ok(())
    }
}
