//! Records a co-design run as it happens: an [`EpisodeObserver`] that logs every episode (loss,
//! terms, P, cages), the deformed finger meshes when a new best has moved the design by at least
//! [`RunRecorder::mesh_step`], and, when the loss improves, the best rollout so far (or, in a
//! studio session, the shapes and the best rollout once at the run's end:
//! [`RunRecorder::shapes_at_end`]).

use std::ops::ControlFlow;

use crate::morph::{FingerGeometry, NUM_PARAMS, finger_geometry};
use crate::task::{EpisodeObserver, EpisodeRecord, Task};

use super::episode::EpisodeEntry;
use super::error::RecordError;
use super::from_sim::{attach_finger_meshes, rollout_record_from_sim};
use super::recorder::Recorder;

/// Streams a co-design run to a [`Recorder`]; the first error is kept (see [`RunRecorder::finish`]).
pub struct RunRecorder {
    recorder: Recorder,
    /// Log the best rollout at most once per this many episodes (0 = on every improvement).
    pub best_interval: usize,
    /// Wait for the sink to take everything logged so far once per this many episodes (0 =
    /// never), so that a sink slower than the run (an `.rrd` file)
    /// holds at most this many episodes in memory.
    pub flush_interval: usize,
    /// Log the finger meshes on a new best only once its P differs from the last logged meshes'
    /// by at least this much in some parameter (0 = on every new best). Cages and P are logged
    /// every episode; the meshes are what makes a recording large (~0.2 MB per decimated
    /// finger).
    pub mesh_step: f64,
    /// Log the cages, the finger meshes and the best rollout once, when the run ends (its best
    /// episode's), instead of along the way: a run recorded into a studio session, which logs
    /// the design on screen itself (docs/studio.md, "Recording a session": "Size"). The loss,
    /// its terms and P are logged every episode either way.
    pub shapes_at_end: bool,
    /// Log at most this many states of a best rollout (every k-th one:
    /// [`super::RolloutRecord::decimated`]; 0 = all of them).
    pub max_rollout_states: usize,
    last_best: Option<usize>,
    pending_best: Option<(usize, Vec<f64>, [f64; 9])>,
    last_mesh: Option<[f64; 9]>,
    pending_mesh: Option<(usize, [f64; 9])>,
    // the geometry of the last episode (index), reused when it is a new best.
    last_geometry: Option<(usize, FingerGeometry)>,
    error: Option<RecordError>,
}

impl RunRecorder {
    /// Wraps a recorder.
    pub fn new(recorder: Recorder) -> Self {
        Self {
            recorder,
            best_interval: 10,
            flush_interval: 5,
            mesh_step: 0.05,
            shapes_at_end: false,
            max_rollout_states: 0,
            last_best: None,
            pending_best: None,
            last_mesh: None,
            pending_mesh: None,
            last_geometry: None,
            error: None,
        }
    }

    /// Keeps the first error.
    fn keep(&mut self, r: Result<(), RecordError>) {
        if let (Err(e), None) = (r, &self.error) {
            self.error = Some(e);
        }
    }

    /// Logs the best rollout of episode `index` with controls `a` and morphology `p`.
    fn log_best(
        &mut self,
        task: &Task,
        index: usize,
        a: &[f64],
        p: &[f64; NUM_PARAMS],
    ) -> Result<(), RecordError> {
        let rollout = task.rollout(a, p)?;
        let design = task.sim_params(p)?;
        let model = (task.model.with_params(design)).map_err(crate::task::TaskError::from)?;
        let targets = task.scenario.targets(&task.features);
        let mut record = rollout_record_from_sim(&model, &rollout, &targets)?;
        let geometry = finger_geometry(p, task.lib, &task.bounds)?;
        attach_finger_meshes(&mut record, &geometry);
        let record = record.decimated(self.max_rollout_states);
        self.recorder.log_best_rollout(index as u64, &record)
    }

    /// Logs the finger meshes of episode `index` with morphology `p`.
    fn log_meshes(&mut self, task: &Task, index: usize, p: &[f64; 9]) -> Result<(), RecordError> {
        self.last_mesh = Some(*p);
        self.pending_mesh = None;
        let geometry = match self.last_geometry.take() {
            Some((i, g)) if i == index => g,
            _ => finger_geometry(p, task.lib, &task.bounds)?,
        };
        let mut r = self.recorder.log_finger_meshes(index as u64, &geometry);
        if self.shapes_at_end && r.is_ok() {
            r = self.recorder.log_cages(index as u64, &geometry);
        }
        self.last_geometry = Some((index, geometry));
        r
    }

    /// Logs a best episode still pending, flushes, and returns the first error of the run.
    pub fn finish(mut self, task: &Task) -> Result<(), RecordError> {
        if let Some((index, p)) = self.pending_mesh.take() {
            let r = self.log_meshes(task, index, &p);
            self.keep(r);
        }
        if let Some((index, a, p)) = self.pending_best.take() {
            let r = self.log_best(task, index, &a, &p);
            self.keep(r);
        }
        let r = self.recorder.flush();
        self.keep(r);
        match self.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl EpisodeObserver for RunRecorder {
    fn on_episode(&mut self, task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        let geometry = (!self.shapes_at_end)
            .then(|| finger_geometry(ep.morph, task.lib, &task.bounds).ok())
            .flatten();
        let terms: Vec<(String, f64)> = ep.terms.iter().map(|(k, v)| (k.to_string(), *v)).collect();
        let record = EpisodeEntry {
            loss: ep.loss,
            terms: &terms,
            morph: ep.morph,
            geometry: None,
        };
        let r = self.recorder.log_episode(ep.index as u64, &record);
        self.keep(r);
        if let Some(g) = geometry {
            let r = self.recorder.log_cages(ep.index as u64, &g);
            self.keep(r);
            self.last_geometry = Some((ep.index, g));
        }
        if self.flush_interval > 0 && (ep.index + 1).is_multiple_of(self.flush_interval) {
            let r = self.recorder.flush();
            self.keep(r);
        }
        ControlFlow::Continue(())
    }

    fn on_best(&mut self, task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        if self.shapes_at_end {
            self.pending_mesh = Some((ep.index, *ep.morph));
            self.pending_best = Some((ep.index, ep.controls.to_vec(), *ep.morph));
            return ControlFlow::Continue(());
        }
        let moved = self.last_mesh.is_none_or(|last| {
            last.iter()
                .zip(ep.morph)
                .any(|(a, b)| (a - b).abs() >= self.mesh_step)
        });
        if moved {
            let r = self.log_meshes(task, ep.index, ep.morph);
            self.keep(r);
        } else {
            self.pending_mesh = Some((ep.index, *ep.morph));
        }
        let due = match self.last_best {
            None => true,
            Some(last) => ep.index >= last + self.best_interval,
        };
        if due {
            self.last_best = Some(ep.index);
            self.pending_best = None;
            let r = self.log_best(task, ep.index, ep.controls, ep.morph);
            self.keep(r);
        } else {
            self.pending_best = Some((ep.index, ep.controls.to_vec(), *ep.morph));
        }
        ControlFlow::Continue(())
    }
}
