//! [`SessionRecording`]: a whole studio session as one `.rrd` (issue 35 §1; docs/studio.md,
//! "Recording a session"): on the `studio` timeline every task change with its predicted P, the
//! ensemble's spread, the design's cages and meshes (meshes only when they moved), every run
//! (the fine-tune under the paths of `design --save`, each compare arm under `compare/<method>`,
//! through [`SessionRun`]), the Mapping view's sweeps and ground truth, and the session layout.
//!
//! The file is written to a hidden sibling (`.NAME.part`) and renamed onto its name when the
//! session ends ([`SessionRecording::finish`], or dropping it): an interrupted session never
//! leaves a half-written file under the name asked for, and an existing file is replaced only
//! when asked to (`force`).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use crate::morph::{FingerGeometry, NUM_PARAMS, param_label};
use crate::task::Scenario;

use super::paths::{
    self, EPISODE_TIMELINE, MAPPING_BAND, MAPPING_SWEEP, MAPPING_TRUTH, MORPH_PARAMS, PREDICTION_P,
    PREDICTION_SPREAD, SIM_TIME_TIMELINE, STUDIO_EVENTS,
};
use super::recorder::SentMeshes;
use super::session_clock::SessionClock;
use super::{APP_ID, RecordError, Recorder, layout};

/// The task and design the studio shows after a change.
#[derive(Clone, Copy, Debug)]
pub struct TaskShown<'a> {
    /// The scenario.
    pub scenario: Scenario,
    /// Its task features (the scenario's units).
    pub features: &'a [f64],
    /// The predicted P for the task.
    pub predicted: &'a [f64; NUM_PARAMS],
    /// The ensemble's spread around it (standard deviation per parameter), if an ensemble.
    pub spread: Option<&'a [f64; NUM_PARAMS]>,
    /// The design on screen (the prediction unless edited or fine-tuned).
    pub design: &'a [f64; NUM_PARAMS],
}

/// The Mapping view's sweep: the predicted P along one feature, the others held.
#[derive(Clone, Copy, Debug)]
pub struct SweepShown<'a> {
    /// The scenario.
    pub scenario: Scenario,
    /// The swept feature (an index into the scenario's features).
    pub feature: usize,
    /// The swept values (the feature's unit).
    pub values: &'a [f64],
    /// The predicted P at each value.
    pub morphs: &'a [[f64; NUM_PARAMS]],
    /// The ensemble's spread at each value (zeros for one network).
    pub spreads: &'a [[f64; NUM_PARAMS]],
}

/// A studio session being recorded to an `.rrd` file.
pub struct SessionRecording {
    path: PathBuf,
    part: PathBuf,
    clock: SessionClock,
    meshes: SentMeshes,
    // the studio thread's recorder (the paths of `design --save`).
    recorder: Recorder,
    // series whose names were logged.
    named: HashSet<String>,
    closed: bool,
}

/// Where a run of a recorded session logs: the session's stream and clock, its entities under
/// a prefix ("" for the fine-tune, `compare/<method>` for a compare arm).
#[derive(Clone, Debug)]
pub struct SessionRun {
    clock: SessionClock,
    meshes: SentMeshes,
    prefix: String,
}

impl PartialEq for SessionRun {
    // the same session (its one mesh cache) and prefix.
    fn eq(&self, other: &Self) -> bool {
        self.prefix == other.prefix && std::sync::Arc::ptr_eq(&self.meshes, &other.meshes)
    }
}

impl SessionRun {
    /// A recorder of this run (wrap it in a [`super::RunRecorder`]).
    pub fn recorder(&self) -> Recorder {
        Recorder::in_session(self.clock.clone(), &self.prefix, self.meshes.clone())
    }

    /// The prefix of the run's entities.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// Logs `text` on the session's events at the current `studio` time of this thread.
    pub fn note(&self, text: &str) -> Result<(), RecordError> {
        note(&self.clock, text)
    }
}

// `text` at STUDIO_EVENTS, now.
fn note(clock: &SessionClock, text: &str) -> Result<(), RecordError> {
    clock.stamp();
    clock
        .stream()
        .log(STUDIO_EVENTS, &rerun::TextLog::new(text))?;
    Ok(())
}

impl SessionRecording {
    /// Starts recording a session to `path`: refuses an existing file unless `force`, writes to
    /// the hidden sibling `.NAME.part` until [`SessionRecording::finish`], and sends the session
    /// session layout first.
    pub fn create(path: &Path, force: bool) -> Result<Self, RecordError> {
        if path.is_dir() {
            return Err(RecordError::Invalid(format!(
                "{} is a directory: give the session an .rrd file name",
                path.display()
            )));
        }
        if path.exists() && !force {
            return Err(RecordError::Exists {
                path: path.display().to_string(),
            });
        }
        let name = path
            .file_name()
            .ok_or_else(|| RecordError::Invalid(format!("{} names no file", path.display())))?;
        let part = path.with_file_name(format!(".{}.part", name.to_string_lossy()));
        // Fewer, larger chunks than the default 0.2 s tick: a chunk's schema costs about 2 KB,
        // and a session logs some 60 entities per task change; at a 2 s tick the schemas were
        // 7 of a demo tour's 17.5 MB in 3 minutes (`rerun rrd stats`: docs/studio.md,
        // "Recording a session", "Size"). What is logged reaches the file when the session ends
        // (`finalize_deferred_sinks`), whatever the tick.
        let batching = rerun::log::ChunkBatcherConfig {
            flush_tick: std::time::Duration::from_secs(10),
            ..rerun::log::ChunkBatcherConfig::DEFAULT
        };
        let rec = rerun::RecordingStreamBuilder::new(APP_ID)
            .batcher_config(batching)
            .save(&part)?;
        layout::session_blueprint().send(&rec, layout::activation())?;
        let clock = SessionClock::new(rec);
        let meshes = SentMeshes::default();
        let recorder = Recorder::in_session(clock.clone(), "", meshes.clone());
        let session = Self {
            path: path.to_path_buf(),
            part,
            clock,
            meshes,
            recorder,
            named: HashSet::new(),
            closed: false,
        };
        session.note("session recording started")?;
        Ok(session)
    }

    /// The file the session is written to when it ends.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where a run of this session logs, its entities under `prefix` ("" for the paths of
    /// `design --save`; [`paths::compare_arm`] for a compare arm).
    pub fn run(&self, prefix: &str) -> SessionRun {
        SessionRun {
            clock: self.clock.clone(),
            meshes: self.meshes.clone(),
            prefix: prefix.to_string(),
        }
    }

    /// Logs `text` on the session's events now.
    pub fn note(&self, text: &str) -> Result<(), RecordError> {
        note(&self.clock, text)
    }

    /// Mesh messages the studio thread logged (full meshes and vertex updates): a task change
    /// that does not move the finger sends none.
    pub fn mesh_messages(&self) -> usize {
        self.recorder.mesh_messages()
    }

    // the series `values` at `path` named `names` (the names logged once).
    fn series(&mut self, path: &str, names: &[String], values: &[f64]) -> Result<(), RecordError> {
        let rec = self.clock.stream();
        if self.named.insert(path.to_string()) {
            rec.log_static(path, &rerun::SeriesLines::new().with_names(names.to_vec()))?;
        }
        rec.log(path, &rerun::Scalars::new(values.to_vec()))?;
        Ok(())
    }

    /// Logs the task and design shown now: the task features (`task/<scenario>`, one series per
    /// feature), the predicted P and its spread (`prediction/p`, `prediction/spread`, one series
    /// per parameter) and the design's P (`morph/p/<key>`, as a run); its finger is
    /// [`SessionRecording::log_finger`], at a lower rate.
    pub fn log_task(&mut self, shown: &TaskShown<'_>) -> Result<(), RecordError> {
        self.clock.stamp();
        let rec = self.clock.stream();
        rec.disable_timeline(EPISODE_TIMELINE);
        rec.disable_timeline(SIM_TIME_TIMELINE);
        let scenario = shown.scenario;
        let names: Vec<String> = (scenario.features().iter())
            .map(|f| format!("{scenario}: {}", f.description))
            .collect();
        self.series(&paths::task_of(scenario.name()), &names, shown.features)?;
        let labels: Vec<String> = (0..NUM_PARAMS).map(param_label).collect();
        self.series(PREDICTION_P, &labels, shown.predicted)?;
        if let Some(spread) = shown.spread {
            self.series(PREDICTION_SPREAD, &labels, spread)?;
        }
        for k in 0..NUM_PARAMS {
            let path = paths::param_child(MORPH_PARAMS, k);
            self.series(&path, &labels[k..=k], &shown.design[k..=k])?;
        }
        Ok(())
    }

    /// Logs the deformed finger of the design shown now: its cages (`world/finger/cage/..`) and
    /// meshes (`world/finger/mesh/..`, the paths of `design --save`'s finger view; a mesh only
    /// when some vertex moved by more than `MESH_TOLERANCE`, 0.02 cm).
    pub fn log_finger(&mut self, geometry: &FingerGeometry) -> Result<(), RecordError> {
        self.clock.stamp();
        let rec = self.clock.stream();
        rec.disable_timeline(EPISODE_TIMELINE);
        rec.disable_timeline(SIM_TIME_TIMELINE);
        self.recorder.log_cages_now(geometry)?;
        self.recorder.log_finger_meshes_now(geometry)
    }

    /// Logs the Mapping view's sweep: per parameter, the predicted P along the feature
    /// (normalised to its range) and the band of its ensemble's spread.
    pub fn log_sweep(&mut self, sweep: &SweepShown<'_>) -> Result<(), RecordError> {
        let Some(feature) = sweep.scenario.features().get(sweep.feature) else {
            return Err(RecordError::Invalid(format!(
                "{} has no feature {}",
                sweep.scenario, sweep.feature
            )));
        };
        self.note(&format!(
            "mapping: {} swept along {}",
            sweep.scenario, feature.description
        ))?;
        let (lo, hi) = feature.range;
        let x = |v: f64| ((v - lo) / (hi - lo).max(f64::MIN_POSITIVE)) as f32;
        let rec = self.clock.stream();
        for k in 0..NUM_PARAMS {
            let line = |off: f64| -> Vec<[f32; 2]> {
                (sweep.values.iter().zip(sweep.morphs).zip(sweep.spreads))
                    .map(|((v, p), s)| [x(*v), (p[k] + off * s[k]) as f32])
                    .collect()
            };
            let label = param_label(k);
            rec.log(
                paths::param_child(MAPPING_SWEEP, k),
                &rerun::LineStrips2D::new([line(0.0)]).with_labels([label.clone()]),
            )?;
            rec.log(
                paths::param_child(MAPPING_BAND, k),
                &rerun::LineStrips2D::new([line(-1.0), line(1.0)])
                    .with_colors([rerun::Color::from_rgb(160, 160, 160)]),
            )?;
        }
        Ok(())
    }

    /// Logs the Mapping view's ground truth computed so far: per parameter, the best frozen P
    /// at each value of the feature (normalised as in [`SessionRecording::log_sweep`]).
    pub fn log_truth(
        &mut self,
        scenario: Scenario,
        feature: usize,
        points: &[(f64, [f64; NUM_PARAMS])],
    ) -> Result<(), RecordError> {
        let Some(f) = scenario.features().get(feature) else {
            return Err(RecordError::Invalid(format!(
                "{scenario} has no feature {feature}"
            )));
        };
        self.clock.stamp();
        let (lo, hi) = f.range;
        let rec = self.clock.stream();
        for k in 0..NUM_PARAMS {
            let at: Vec<[f32; 2]> = (points.iter())
                .map(|(v, p)| [((v - lo) / (hi - lo)) as f32, p[k] as f32])
                .collect();
            rec.log(
                paths::param_child(MAPPING_TRUTH, k),
                &rerun::Points2D::new(at).with_radii([0.01]),
            )?;
        }
        Ok(())
    }

    // flush, write the footer and put the file under its name (once).
    fn close(&mut self) -> Result<(), RecordError> {
        if std::mem::replace(&mut self.closed, true) {
            return Ok(());
        }
        let ended = self.note("session recording ended");
        let rec = self.clock.stream();
        // every message of every thread in the file, its footer written: the runs still holding
        // the stream afterwards log into a memory buffer that is dropped.
        rec.finalize_deferred_sinks();
        rec.disconnect();
        ended?;
        std::fs::rename(&self.part, &self.path).map_err(|source| RecordError::Io {
            path: self.path.display().to_string(),
            source,
        })
    }

    /// Ends the session: everything logged is written, the file closed validly and renamed onto
    /// [`SessionRecording::path`]; returns that path.
    pub fn finish(mut self) -> Result<PathBuf, RecordError> {
        self.close()?;
        Ok(self.path.clone())
    }
}

impl Drop for SessionRecording {
    // a session dropped without `finish` (the studio dropped) still ends as a valid file.
    fn drop(&mut self) {
        let _ = self.close();
    }
}
