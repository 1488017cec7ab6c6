//! The studio app: scenario and task, the predicted (or manual) design, its finger posed in the
//! scenario's scene, the fine-tune worker with its live plots, and playback of the best rollout.

use std::collections::HashMap;
use std::time::Instant;

use super::StudioError;
use super::compare::Compare;
use super::panels::{
    FineTuneSettings, TruthState, TruthView, compare_panel_ui, design_panel_ui, fine_tune_panel_ui,
    mapping_panel_ui, plots_panel_ui, task_panel_ui,
};
use super::playback::{Playback, Player};
use super::prediction::{PredictionSource, Predictor};
use super::run_progress::{RunProgress, RunStatus};
use super::scene_view::{FingerParts, Overlay, SceneView, Stage};
use super::task_handles::{TaskDrag, TaskHandle, task_handles};
use super::truth::{MappingTruth, TruthEntry, TruthKey};
use super::viewport::{FrameStats, Viewport};
use super::worker::{FineTune, FineTuneRequest, StartFrom, WorkerEvent};
use crate::morph::design::NUM_PARAMS;
use crate::morph::{ComponentLibrary, DesignBounds, FingerGeometry, finger_geometry};
use crate::record::Pose;
use crate::record::from_sim::poses_at;
use crate::task::{CodesignResult, Scenario, Task};

/// Width of the side panel in points.
const PANEL_WIDTH: f32 = 320.0;
/// Width of the plot panel in points.
const PLOT_WIDTH: f32 = 300.0;
/// Seconds after the last task change before a cancelled fine-tune restarts.
pub const RESTART_DELAY: f64 = 0.4;
/// Label of the toggle that shows the best rollout instead of the rest pose.
pub const SHOW_PLAYBACK: &str = "Show best rollout";
/// Label of the play/pause button while paused.
pub const PLAY: &str = "Play";
/// Label of the play/pause button while playing.
pub const PAUSE: &str = "Pause";
/// Accessible label of the sim time slider.
pub const SIM_TIME: &str = "sim time";

/// Number of feature values a mapping sweep predicts at.
pub const MAPPING_POINTS: usize = 61;

/// What the right panel shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum RightView {
    /// The fine-tune's loss and morphology plots.
    #[default]
    Plots,
    /// The task-to-morphology mapping along one feature.
    Mapping,
    /// task2morph vs diffhand on the current task.
    Compare,
}

impl RightView {
    /// All views, in tab order.
    pub const ALL: [RightView; 3] = [RightView::Plots, RightView::Mapping, RightView::Compare];

    /// The tab's label (also its accessible name).
    pub fn label(self) -> &'static str {
        match self {
            RightView::Plots => "Plots",
            RightView::Mapping => "Mapping",
            RightView::Compare => "Compare",
        }
    }
}

/// What the studio remembers between launches.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct StudioMemory {
    /// The scenario's CLI name.
    pub scenario: String,
    /// Task features per scenario name.
    pub tasks: HashMap<String, Vec<f64>>,
    /// The fine-tune settings.
    pub fine_tune: FineTuneSettings,
    /// Camera yaw, pitch and distance.
    pub view: Option<[f32; 3]>,
    /// What the right panel shows.
    pub right_view: RightView,
    /// The feature the mapping view sweeps.
    pub mapping_feature: usize,
}

impl StudioMemory {
    /// The key the memory is stored under in eframe's storage.
    pub const KEY: &'static str = eframe::APP_KEY;

    /// The memory as RON text (what eframe's storage keeps).
    pub fn to_ron(&self) -> String {
        ron::to_string(self).unwrap_or_default()
    }

    // parse stored text; anything unreadable is the default memory.
    /// The memory stored as `text` ([`StudioMemory::to_ron`]); unreadable text gives the
    /// defaults (values that parse but make no sense are checked by [`StudioApp::with_memory`]).
    pub fn from_ron(text: &str) -> Self {
        ron::from_str(text).unwrap_or_default()
    }

    /// The memory in eframe's `storage` (the defaults without storage or a stored memory).
    pub fn from_storage(storage: Option<&dyn eframe::Storage>) -> Self {
        storage
            .and_then(|s| s.get_string(Self::KEY))
            .map(|text| Self::from_ron(&text))
            .unwrap_or_default()
    }
}

impl Default for StudioMemory {
    fn default() -> Self {
        Self {
            scenario: Scenario::FlipBox.name().to_string(),
            tasks: HashMap::new(),
            fine_tune: FineTuneSettings::default(),
            view: None,
            right_view: RightView::Plots,
            mapping_feature: 0,
        }
    }
}

/// Time taken by the last task or design update (prediction, deformation, posing), in ms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateTiming {
    /// Building the task (model) for new features.
    pub task_ms: f64,
    /// The prediction.
    pub predict_ms: f64,
    /// Deforming the meshes and cages.
    pub deform_ms: f64,
    /// Posing the finger and assembling the scene.
    pub scene_ms: f64,
}

impl UpdateTiming {
    /// The whole update.
    pub fn total_ms(&self) -> f64 {
        self.task_ms + self.predict_ms + self.deform_ms + self.scene_ms
    }
}

/// The studio: scenario, task, design, scene, viewport and the fine-tune worker.
///
/// Build it with [`StudioApp::new`] and run it with `eframe` (see [`super::run_native`]) or in a
/// test harness; [`StudioApp::show`] draws the whole UI into any [`egui::Ui`].
pub struct StudioApp {
    lib: &'static ComponentLibrary,
    scenes: HashMap<Scenario, crate::task::Scene>,
    task: Task,
    features: HashMap<Scenario, Vec<f64>>,
    bounds: DesignBounds,
    p: [f64; NUM_PARAMS],
    predicted: [f64; NUM_PARAMS],
    spread: Option<[f64; NUM_PARAMS]>,
    source: PredictionSource,
    manual: bool,
    predictor: Predictor,
    geometry: FingerGeometry,
    parts: FingerParts,
    stage: Stage,
    rest_poses: Vec<Pose>,
    view: SceneView,
    handles: Vec<TaskHandle>,
    drag: Option<TaskDrag>,
    revision: u64,
    viewport: Viewport,
    error: Option<String>,
    timing: UpdateTiming,
    settings: FineTuneSettings,
    run: Option<FineTune>,
    progress: RunProgress,
    result: Option<Box<CodesignResult>>,
    restart_at: Option<f64>,
    playback: Option<Playback>,
    show_playback: bool,
    player: Player,
    playback_step: Option<usize>,
    repaint: Option<egui::Context>,
    notice: Option<String>,
    right_view: RightView,
    mapping_feature: usize,
    compare: Option<Compare>,
    sweep: Option<(TruthKey, crate::experiment::MappingSweep)>,
    truth: MappingTruth,
}

impl StudioApp {
    /// The studio on Flip Box's default task, at the predicted design.
    pub fn new() -> Result<Self, StudioError> {
        Self::with_memory(&StudioMemory::default())
    }

    // the studio as it was left (scenario, tasks, settings, view), falling back to defaults.
    /// The studio restored from `memory` (unknown scenario names or bad tasks fall back to the
    /// defaults).
    pub fn with_memory(memory: &StudioMemory) -> Result<Self, StudioError> {
        let lib = ComponentLibrary::default_library()?;
        let scenario = Scenario::from_name(&memory.scenario).unwrap_or(Scenario::FlipBox);
        let mut scenes = HashMap::new();
        let mut features = HashMap::new();
        for s in Scenario::ALL {
            scenes.insert(s, s.scene().map_err(|e| StudioError::Task(e.to_string()))?);
            let f = memory
                .tasks
                .get(s.name())
                .filter(|f| s.check_features(f).is_ok())
                .cloned()
                .unwrap_or_else(|| s.default_task());
            features.insert(s, f);
        }
        let task = Task::with_scene(scenario, scenes[&scenario].clone(), &features[&scenario])
            .map_err(|e| StudioError::Task(e.to_string()))?;
        let bounds = task.bounds;
        let mut predictor = Predictor::new();
        let (p, source, spread) = predictor.predict_with_spread(scenario, &task.features, &bounds);
        let geometry = finger_geometry(&p, lib, &bounds)?;
        let mut app = Self {
            lib,
            scenes,
            task,
            features,
            bounds,
            p,
            predicted: p,
            spread,
            source,
            manual: false,
            predictor,
            parts: FingerParts::new(&geometry),
            geometry,
            stage: Stage::default(),
            rest_poses: Vec::new(),
            view: SceneView::default(),
            handles: Vec::new(),
            drag: None,
            revision: 0,
            viewport: Viewport::new(&SceneView::default()),
            error: None,
            timing: UpdateTiming::default(),
            settings: memory.fine_tune.clone(),
            run: None,
            progress: RunProgress::new(scenario),
            result: None,
            restart_at: None,
            playback: None,
            show_playback: false,
            player: Player::default(),
            playback_step: None,
            repaint: None,
            notice: None,
            right_view: memory.right_view,
            mapping_feature: memory.mapping_feature,
            compare: None,
            sweep: None,
            truth: MappingTruth::new(),
        };
        app.restage().map_err(StudioError::Task)?;
        app.viewport = Viewport::new(&app.view);
        if let Some([yaw, pitch, distance]) = memory.view {
            let cam = app.viewport.camera_mut();
            if yaw.is_finite() && pitch.is_finite() && distance.is_finite() && distance > 0.0 {
                cam.yaw = yaw;
                cam.pitch = pitch.clamp(-1.55, 1.55);
                cam.distance = distance;
                // back inside the zoom range around the framed distance.
                cam.zoom(0.0);
            }
        }
        Ok(app)
    }

    /// What the studio would remember now.
    pub fn memory(&self) -> StudioMemory {
        let cam = self.viewport.camera();
        StudioMemory {
            scenario: self.task.scenario.name().to_string(),
            tasks: self
                .features
                .iter()
                .map(|(s, f)| (s.name().to_string(), f.clone()))
                .collect(),
            fine_tune: self.settings.clone(),
            view: Some([cam.yaw, cam.pitch, cam.distance]),
            right_view: self.right_view,
            mapping_feature: self.mapping_feature,
        }
    }

    /// Wakes this context whenever the worker sends something (eframe sets it at start).
    pub fn set_repaint_context(&mut self, ctx: egui::Context) {
        self.repaint = Some(ctx);
    }

    /// The scenario shown.
    pub fn scenario(&self) -> Scenario {
        self.task.scenario
    }

    /// The current task (scenario and features).
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The current task features.
    pub fn features(&self) -> &[f64] {
        &self.task.features
    }

    /// The current design P.
    pub fn design(&self) -> &[f64; NUM_PARAMS] {
        &self.p
    }

    /// The design the predictor proposed for the current task.
    pub fn predicted(&self) -> &[f64; NUM_PARAMS] {
        &self.predicted
    }

    /// Where the prediction came from.
    pub fn prediction_source(&self) -> &PredictionSource {
        &self.source
    }

    /// The ensemble's spread around the prediction (per-component standard deviation over its
    /// members; `None` for a single network or without one).
    pub fn prediction_spread(&self) -> Option<&[f64; NUM_PARAMS]> {
        self.spread.as_ref()
    }

    // a new predictor: its designs for the current task, the mapping caches forgotten.
    /// Predicts with `predictor` from now on (a model file, or a test's network) and re-predicts
    /// the current task; the mapping view's cached sweep and ground truth are forgotten.
    pub fn set_predictor(&mut self, predictor: Predictor) -> Result<(), StudioError> {
        self.predictor = predictor;
        self.sweep = None;
        self.truth.clear();
        let features = self.task.features.clone();
        self.apply_task(self.task.scenario, features)
    }

    /// The design bounds the sliders use.
    pub fn bounds(&self) -> &DesignBounds {
        &self.bounds
    }

    /// The deformed geometry of the current design.
    pub fn geometry(&self) -> &FingerGeometry {
        &self.geometry
    }

    /// The scene the viewport draws.
    pub fn scene_view(&self) -> &SceneView {
        &self.view
    }

    /// How long the last task or design update took.
    pub fn timing(&self) -> UpdateTiming {
        self.timing
    }

    /// The last error shown (a bad design, a failed update).
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The fine-tune settings.
    pub fn settings_mut(&mut self) -> &mut FineTuneSettings {
        &mut self.settings
    }

    /// The progress of the current or last fine-tune.
    pub fn progress(&self) -> &RunProgress {
        &self.progress
    }

    /// The result of the last finished fine-tune.
    pub fn result(&self) -> Option<&CodesignResult> {
        self.result.as_deref()
    }

    /// The playback of the best rollout so far.
    pub fn playback(&self) -> Option<&Playback> {
        self.playback.as_ref()
    }

    /// The state shown during playback (`None` when the rest pose is shown).
    pub fn playback_step(&self) -> Option<usize> {
        self.playback_step
    }

    /// What the right panel shows.
    pub fn right_view(&self) -> RightView {
        self.right_view
    }

    /// Shows `view` in the right panel.
    pub fn set_right_view(&mut self, view: RightView) {
        self.right_view = view;
    }

    /// The feature the mapping view sweeps (an index into the scenario's features).
    pub fn mapping_feature(&self) -> usize {
        self.mapping_feature
            .min(self.task.scenario.features().len().saturating_sub(1))
    }

    // the sweep of the mapping feature at the current task with the scenario's network.
    /// Each predicted P as the mapping feature sweeps its range ([`MAPPING_POINTS`] values)
    /// with the other features held at the current task, and its ensemble spread; `None`
    /// without a trained model. Cached until the held task or the feature changes.
    pub fn mapping_sweep(&mut self) -> Option<crate::experiment::MappingSweep> {
        self.cached_sweep().cloned()
    }

    // the sweep of the current key, computed when the key changed.
    fn cached_sweep(&mut self) -> Option<&crate::experiment::MappingSweep> {
        let key = self.mapping_key();
        if self.sweep.as_ref().is_none_or(|(k, _)| *k != key) {
            let net = self.predictor.network(self.task.scenario)?;
            let sweep = crate::experiment::sweep_feature(
                net,
                &self.task.features,
                key.feature,
                MAPPING_POINTS,
            )
            .ok()?;
            self.sweep = Some((key, sweep));
        }
        self.sweep.as_ref().map(|(_, s)| s)
    }

    /// What the mapping view's sweep and ground truth depend on: the scenario, the feature and
    /// the other features of the current task.
    pub fn mapping_key(&self) -> TruthKey {
        TruthKey::new(
            self.task.scenario,
            &self.task.features,
            self.mapping_feature(),
        )
    }

    /// The mapping view's ground truth: its cache and worker.
    pub fn mapping_truth(&self) -> &MappingTruth {
        &self.truth
    }

    /// The mapping view's ground truth, to change its settings (iterations, delay; tests).
    pub fn mapping_truth_mut(&mut self) -> &mut MappingTruth {
        &mut self.truth
    }

    /// The ground truth computed so far for the sweep the mapping view shows.
    pub fn mapping_truth_entry(&self) -> Option<&TruthEntry> {
        self.truth.entry(&self.mapping_key())
    }

    // keep the ground truth of the shown sweep coming (or cancel it when hidden).
    fn update_truth(&mut self, now: f64) {
        let key = self.mapping_key();
        let net = if self.right_view == RightView::Mapping {
            self.predictor.network(self.task.scenario)
        } else {
            None
        };
        let want = net.map(|n| (key, n, &self.task.features[..]));
        self.truth.update(want, now, self.repaint.as_ref());
    }

    /// The comparison of task2morph and diffhand, if one was started for this task.
    pub fn compare(&self) -> Option<&Compare> {
        self.compare.as_ref()
    }

    // both arms on the current task: from the predicted P and from P = 1.
    /// Starts comparing task2morph (from the predicted P) and diffhand (from P = 1) on the
    /// current task, [`FineTuneSettings::max_iter`] iterations each (cancelling one running).
    pub fn start_compare(&mut self) {
        if let Some(c) = &mut self.compare {
            c.cancel();
        }
        self.compare = Some(Compare::start(
            self.task.scenario,
            &self.task.features,
            self.predicted,
            self.settings.max_iter,
            self.repaint.clone(),
        ));
    }

    /// Cancels both arms of the comparison.
    pub fn cancel_compare(&mut self) {
        if let Some(c) = &mut self.compare {
            c.cancel();
        }
    }

    /// Whether a fine-tune restart is pending (after a task change).
    pub fn restart_pending(&self) -> bool {
        self.restart_at.is_some()
    }

    // switch scenario: its remembered features, a new prediction and scene.
    /// Shows `scenario` with its last task; a running fine-tune is cancelled.
    pub fn set_scenario(&mut self, scenario: Scenario) -> Result<(), StudioError> {
        if scenario == self.task.scenario {
            return Ok(());
        }
        self.stop_run();
        self.restart_at = None;
        self.playback = None;
        self.progress = RunProgress::new(scenario);
        self.result = None;
        let features = self.features[&scenario].clone();
        self.apply_task(scenario, features)?;
        self.viewport.frame(&self.view);
        self.viewport.reset_view();
        Ok(())
    }

    // new features for the current scenario: rebuild the task, re-predict, redraw.
    /// Sets the task features (checked against the scenario's ranges). Unless the design is
    /// manual, the design becomes the prediction for the new task. A running fine-tune is
    /// cancelled and restarts [`RESTART_DELAY`] seconds after the last change.
    pub fn set_features(&mut self, features: &[f64]) -> Result<(), StudioError> {
        let was_running = self.progress.is_running() || self.restart_at.is_some();
        self.apply_task(self.task.scenario, features.to_vec())?;
        if was_running {
            self.stop_run();
            self.restart_at = Some(f64::NAN);
        }
        Ok(())
    }

    // build the task and prediction of (scenario, features) and redraw; on error nothing changes.
    fn apply_task(&mut self, scenario: Scenario, features: Vec<f64>) -> Result<(), StudioError> {
        let t0 = Instant::now();
        let task = Task::with_scene(scenario, self.scenes[&scenario].clone(), &features)
            .map_err(|e| StudioError::Task(e.to_string()))?;
        let t1 = Instant::now();
        let (predicted, source, spread) =
            self.predictor
                .predict_with_spread(scenario, &task.features, &task.bounds);
        let t2 = Instant::now();
        let p = if self.manual { self.p } else { predicted };
        let mut geometry = self.geometry.clone();
        geometry.update(&p, self.lib, &task.bounds)?;
        let t3 = Instant::now();
        let old = std::mem::replace(&mut self.task, task);
        self.p = p;
        self.geometry = geometry;
        if let Err(e) = self.restage() {
            self.task = old;
            return Err(StudioError::Task(e));
        }
        self.bounds = self.task.bounds;
        self.predicted = predicted;
        self.spread = spread;
        self.source = source;
        self.features.insert(scenario, features);
        self.error = None;
        self.timing = UpdateTiming {
            task_ms: ms(t1 - t0),
            predict_ms: ms(t2 - t1),
            deform_ms: ms(t3 - t2),
            scene_ms: self.timing.scene_ms,
        };
        Ok(())
    }

    // re-deform for a new design; on error P and the geometry stay as they were.
    /// Sets the design P and re-deforms the finger; an out-of-bounds or non-finite P is an error
    /// and leaves the studio unchanged.
    pub fn set_design(&mut self, p: [f64; NUM_PARAMS]) -> Result<(), StudioError> {
        let t0 = Instant::now();
        self.geometry.update(&p, self.lib, &self.bounds)?;
        let t1 = Instant::now();
        let old = self.p;
        self.p = p;
        if let Err(e) = self.restage() {
            self.p = old;
            let _ = self.geometry.update(&old, self.lib, &self.bounds);
            return Err(StudioError::Task(e));
        }
        self.error = None;
        self.timing = UpdateTiming {
            task_ms: 0.0,
            predict_ms: 0.0,
            deform_ms: ms(t1 - t0),
            scene_ms: self.timing.scene_ms,
        };
        Ok(())
    }

    // restore the predicted design.
    /// Restores the predicted design (what "Reset design" does).
    pub fn reset_design(&mut self) {
        let p = self.predicted;
        if let Err(e) = self.set_design(p) {
            self.error = Some(e.to_string());
        }
    }

    // body-frame parts, rest poses, stage and scene of the current task and design.
    fn restage(&mut self) -> Result<(), String> {
        let t0 = Instant::now();
        let task = &self.task;
        let design = task.sim_params(&self.p).map_err(|e| e.to_string())?;
        let model = task.model.with_params(design).map_err(|e| e.to_string())?;
        let mut q = vec![0.0; model.ndof];
        self.rest_poses = poses_at(&model, &q);
        // the goal pose: the scene's last joint at the scenario's goal angle.
        let ghost = task.scenario.goal_angle().and_then(|angle| {
            *q.last_mut()? = angle;
            let poses = poses_at(&model, &q);
            poses.last().map(|pose| (poses.len() - 1, *pose))
        });
        let targets = task.scenario.targets(&task.features);
        self.stage = Stage::new(&model, targets, ghost);
        self.parts = FingerParts::new(&self.geometry);
        self.playback_step = None;
        self.assemble();
        if self.viewport.needs_framing(&self.view) {
            self.viewport.frame(&self.view);
        }
        self.timing.scene_ms = ms(t0.elapsed());
        Ok(())
    }

    // assemble the scene at the rest pose or the current playback step.
    fn assemble(&mut self) {
        let step = self
            .playback
            .as_ref()
            .filter(|_| self.show_playback)
            .map(|pb| (pb.step_at(self.player.time), pb));
        match step {
            Some((t, pb)) if pb.poses.get(t).is_some() => {
                let overlay = Overlay {
                    contacts: pb.contacts_at(t),
                    force_scale: pb.force_scale,
                    trail: &pb.tip[..(t + 1).min(pb.tip.len())],
                };
                self.view
                    .assemble(&self.parts, &self.stage, &pb.poses[t], &overlay);
                self.playback_step = Some(t);
            }
            _ => {
                self.view.assemble(
                    &self.parts,
                    &self.stage,
                    &self.rest_poses,
                    &Overlay::default(),
                );
                self.playback_step = None;
            }
        }
        self.handles = task_handles(self.task.scenario, &self.view);
        self.revision += 1;
    }

    /// The task handles the viewport offers for dragging (see [`task_handles`]).
    pub fn task_handles(&self) -> &[TaskHandle] {
        &self.handles
    }

    // a drag of a task handle: grab, new features along the way (clamped), release.
    fn apply_viewport(&mut self, out: super::viewport::ViewportOutput) {
        if let Some((i, at, dir)) = out.grabbed
            && let Some(h) = self.handles.get(i)
        {
            self.drag = Some(TaskDrag::new(*h, at, dir, &self.task.features));
        }
        if let (Some(ray), Some(drag)) = (out.drag_ray, &self.drag)
            && let Some(mut f) = drag.features(&ray)
        {
            for (v, feat) in f.iter_mut().zip(self.task.scenario.features()) {
                *v = v.clamp(feat.range.0, feat.range.1);
            }
            if f != self.task.features
                && let Err(e) = self.set_features(&f)
            {
                self.error = Some(e.to_string());
            }
        }
        if out.released {
            self.drag = None;
        }
    }

    // start a fine-tune of the current task from the current design or P = 1.
    /// Starts a fine-tune of the current task (cancelling one that runs).
    pub fn start_fine_tune(&mut self) {
        self.stop_run();
        self.restart_at = None;
        let request = FineTuneRequest {
            scenario: self.task.scenario,
            features: self.task.features.clone(),
            start: if self.settings.from_current {
                StartFrom::Current(self.p)
            } else {
                StartFrom::One
            },
            max_iter: self.settings.max_iter.max(1),
            sink: self.settings.sink(),
            // the spread belongs to the start only when it is the prediction.
            prediction_spread: self.spread.filter(|_| self.p == self.predicted),
        };
        self.start_request(request);
    }

    // run a request on a worker (tests inject jobs through FineTune::spawn instead).
    fn start_request(&mut self, request: FineTuneRequest) {
        self.progress = RunProgress::new(request.scenario);
        self.progress.status = RunStatus::Running;
        self.result = None;
        self.run = Some(FineTune::start(request, self.repaint.clone()));
    }

    /// Adopts a worker started elsewhere (tests inject failing jobs with [`FineTune::spawn`]).
    pub fn adopt_run(&mut self, run: FineTune) {
        self.stop_run();
        self.progress = RunProgress::new(run.request.scenario);
        self.progress.status = RunStatus::Running;
        self.result = None;
        self.run = Some(run);
    }

    /// Cancels the running fine-tune (what "Cancel" does); its last events still arrive.
    pub fn cancel_fine_tune(&mut self) {
        self.restart_at = None;
        if let Some(run) = &self.run {
            run.cancel();
            if self.progress.is_running() {
                self.progress.status = RunStatus::Cancelling;
            }
        }
    }

    // cancel and forget the running worker (its thread ends after the current episode).
    fn stop_run(&mut self) {
        if let Some(run) = self.run.take() {
            run.cancel();
            if self.progress.is_running() {
                self.progress.status = RunStatus::Finished("cancelled".into());
            }
        }
    }

    // drain the worker's events; the finger follows each new best.
    /// Applies what the worker sent since the last frame (the UI calls it every frame).
    pub fn poll_worker(&mut self) {
        let Some(run) = &self.run else {
            return;
        };
        let same_task = run.request.scenario == self.task.scenario
            && run.request.features == self.task.features;
        let events = run.events();
        let mut best = None;
        let mut finished = false;
        for e in &events {
            self.progress.apply(e);
            match e {
                WorkerEvent::Best { morph, .. } => best = Some(*morph),
                WorkerEvent::Playback(pb) if same_task => {
                    self.playback = Some((**pb).clone());
                    if !self.show_playback {
                        self.show_playback = true;
                        self.player = Player::default();
                    }
                }
                WorkerEvent::Finished(r) => {
                    finished = true;
                    if let Ok(r) = r {
                        self.result = Some(r.clone());
                    }
                }
                _ => {}
            }
        }
        if let Some(p) = best.filter(|_| same_task)
            && let Err(e) = self.set_design(p)
        {
            self.error = Some(e.to_string());
        }
        if finished {
            self.run = None;
        }
    }

    /// Saves the last result as JSON to the chosen file (atomically).
    pub fn save_result(&mut self) {
        let Some(r) = &self.result else {
            return;
        };
        let path = std::path::PathBuf::from(&self.settings.result_path);
        let outcome = serde_json::to_string_pretty(r)
            .map_err(|e| e.to_string())
            .and_then(|text| {
                crate::fs::write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())
            });
        self.notice = Some(match outcome {
            Ok(()) => format!("wrote {}", path.display()),
            Err(e) => format!("could not write {}: {e}", path.display()),
        });
    }

    /// Exports the current design (OBJ meshes + URDF) to the chosen folder.
    pub fn export_design(&mut self) {
        let dir = std::path::PathBuf::from(&self.settings.export_dir);
        self.notice = Some(
            match crate::morph::export::export_finger(&self.p, self.lib, &self.bounds, &dir) {
                Ok(_) => format!("exported the design to {}", dir.display()),
                Err(e) => format!("could not export to {}: {e}", dir.display()),
            },
        );
    }

    /// The viewport (camera and last-frame statistics).
    pub fn viewport(&self) -> &Viewport {
        &self.viewport
    }

    /// The viewport, to move the camera programmatically.
    pub fn viewport_mut(&mut self) -> &mut Viewport {
        &mut self.viewport
    }

    /// What the viewport drew in the last frame.
    pub fn last_frame_stats(&self) -> &FrameStats {
        self.viewport.stats()
    }

    // screen positions of the cage handles drawn in the last frame.
    /// Screen positions (points) of the cage handles drawn in the last frame (see
    /// [`FrameStats::handles`]).
    pub fn drawn_handles(&self) -> Vec<[f32; 2]> {
        self.viewport.stats().handles.clone()
    }

    // one frame: worker events, panels, restart timer, playback clock and the viewport.
    /// Draws the whole studio into `ui`: task, design and fine-tune on the left, the plots on
    /// the right, the viewport with the playback bar in the middle.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        if self.repaint.is_none() {
            self.repaint = Some(ui.ctx().clone());
        }
        self.poll_worker();
        let now = ui.input(|i| i.time);
        self.side_panel_ui(ui, now);
        if let Some(at) = self.restart_at {
            if at.is_nan() {
                self.restart_at = Some(now + RESTART_DELAY);
            } else if now >= at && self.run.is_none() {
                self.start_fine_tune();
            }
            ui.ctx().request_repaint();
        }
        if let Some(c) = &mut self.compare {
            c.poll();
            if c.is_running() {
                ui.ctx().request_repaint();
            }
        }
        self.update_truth(now);
        egui::Panel::right("plots_panel")
            .resizable(false)
            .exact_size(PLOT_WIDTH)
            .show(ui, |ui| self.right_panel_ui(ui));
        egui::Panel::bottom("playback_bar").show(ui, |ui| self.playback_bar_ui(ui));
        let out = egui::CentralPanel::no_frame()
            .show(ui, |ui| {
                self.viewport
                    .ui(ui, &self.view, self.revision, &self.handles)
            })
            .inner;
        self.apply_viewport(out);
        if self.progress.is_running() {
            ui.ctx().request_repaint();
        }
    }

    // the left panel: task, design and fine-tune.
    fn side_panel_ui(&mut self, ui: &mut egui::Ui, now: f64) {
        let _ = now;
        let mut scenario = self.task.scenario;
        let mut features = self.task.features.clone();
        let mut p = self.p;
        let predicted = self.predicted;
        let spread = self.spread;
        let mut manual = self.manual;
        let has_result = self.result.is_some();
        let (task_out, design_out, tune_out) = egui::Panel::left("side_panel")
            .resizable(false)
            .exact_size(PANEL_WIDTH)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .show(ui, |ui| {
                        let task_out = task_panel_ui(ui, &mut scenario, &mut features);
                        ui.separator();
                        let design_out = design_panel_ui(
                            ui,
                            &mut p,
                            &predicted,
                            &predicted,
                            spread.as_ref(),
                            &mut manual,
                            &self.bounds,
                        );
                        ui.weak(self.source.message());
                        if let Some(e) = &self.error {
                            ui.colored_label(ui.visuals().error_fg_color, e);
                        }
                        ui.separator();
                        let tune_out =
                            fine_tune_panel_ui(ui, &mut self.settings, &self.progress, has_result);
                        if let Some(n) = &self.notice {
                            ui.label(n);
                        }
                        ui.separator();
                        let st = self.viewport.stats();
                        ui.weak(format!(
                            "{} bodies · {} of {} triangles drawn · update {:.1} ms",
                            self.geometry.bodies.len(),
                            st.triangles_drawn,
                            st.triangles_total,
                            self.timing.total_ms()
                        ));
                        (task_out, design_out, tune_out)
                    })
                    .inner
            })
            .inner;
        self.manual = manual;
        let report = |app: &mut Self, r: Result<(), StudioError>| {
            if let Err(e) = r {
                app.error = Some(e.to_string());
            }
        };
        if task_out.scenario_changed {
            let r = self.set_scenario(scenario);
            report(self, r);
        } else if task_out.reset {
            let f = self.task.scenario.default_task();
            let r = self.set_features(&f);
            report(self, r);
        } else if task_out.features_changed && features != self.task.features {
            let r = self.set_features(&features);
            report(self, r);
        }
        if design_out.reset {
            self.reset_design();
        } else if design_out.changed && p != self.p {
            let r = self.set_design(p);
            report(self, r);
        } else if design_out.manual_toggled && !self.manual {
            self.reset_design();
        }
        if tune_out.start {
            self.start_fine_tune();
        }
        if tune_out.cancel {
            self.cancel_fine_tune();
        }
        if tune_out.save_result {
            self.save_result();
        }
        if tune_out.export {
            self.export_design();
        }
    }

    // the tabs and the chosen view: run plots, mapping or compare.
    fn right_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            for v in RightView::ALL {
                ui.selectable_value(&mut self.right_view, v, v.label());
            }
        });
        ui.separator();
        match self.right_view {
            RightView::Plots => plots_panel_ui(ui, &self.progress),
            RightView::Mapping => {
                let message = self.source.message();
                let mut feature = self.mapping_feature();
                let key = self.mapping_key();
                let state = if self.truth.running_key() == Some(&key) {
                    TruthState::Running
                } else if self.truth.is_pending() {
                    TruthState::Pending
                } else if self.truth.entry(&key).is_some_and(TruthEntry::is_complete) {
                    TruthState::Done
                } else {
                    TruthState::Off
                };
                let bounds = self.bounds;
                self.cached_sweep();
                let sweep = self
                    .sweep
                    .as_ref()
                    .filter(|(k, _)| *k == key)
                    .map(|(_, s)| (s, &bounds));
                let truth = TruthView {
                    entry: self.truth.entry(&key),
                    state,
                    points: self.truth.points,
                    max_iter: self.truth.max_iter,
                };
                mapping_panel_ui(
                    ui,
                    self.task.scenario,
                    &self.task.features,
                    &mut feature,
                    sweep,
                    &truth,
                    &message,
                );
                self.mapping_feature = feature;
            }
            RightView::Compare => {
                let out = compare_panel_ui(ui, self.compare.as_ref(), self.settings.max_iter);
                if out.start {
                    self.start_compare();
                }
                if out.cancel {
                    self.cancel_compare();
                }
            }
        }
    }

    // play/pause, the sim time slider and the playback toggle.
    fn playback_bar_ui(&mut self, ui: &mut egui::Ui) {
        let dt = f64::from(ui.input(|i| i.stable_dt)).min(0.1);
        let Some(pb) = &self.playback else {
            ui.weak("Playback: fine-tune to see the best rollout with its contacts.");
            return;
        };
        let duration = pb.duration();
        let label = format!(
            "best rollout: episode {} · loss {:.4}",
            pb.episode + 1,
            pb.loss
        );
        let mut show = self.show_playback;
        let mut time = self.player.time;
        ui.horizontal(|ui| {
            ui.checkbox(&mut show, SHOW_PLAYBACK);
            let text = if self.player.playing { PAUSE } else { PLAY };
            if ui.button(text).clicked() {
                self.player.playing = !self.player.playing;
            }
            ui.add(
                egui::Slider::new(&mut time, 0.0..=duration)
                    .text(SIM_TIME)
                    .suffix(" s")
                    .fixed_decimals(3),
            );
            ui.label(label);
        });
        let scrubbed = time != self.player.time;
        self.player.time = time;
        if show && !scrubbed {
            self.player.advance(dt, duration);
        }
        let changed = show != self.show_playback;
        self.show_playback = show;
        let step = if show {
            self.playback
                .as_ref()
                .map(|pb| pb.step_at(self.player.time))
        } else {
            None
        };
        if changed || step != self.playback_step {
            self.assemble();
        }
        if show && self.player.playing {
            ui.ctx().request_repaint();
        }
    }
}

// milliseconds of a duration.
fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

impl eframe::App for StudioApp {
    // one frame of the studio.
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    // remember scenario, tasks, settings and view (eframe keeps the window itself).
    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        storage.set_string(StudioMemory::KEY, self.memory().to_ron());
    }
}
