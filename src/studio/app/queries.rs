//! Read access to the studio's parts for tests, benches and the window (one line each), and the
//! few setters tests use to steer it.

use super::super::compare::Compare;
use super::super::design_state::{DesignState, UpdateTiming};
use super::super::panels::FineTuneSettings;
use super::super::playback::Playback;
use super::super::prediction::PredictionSource;
use super::super::run_progress::RunProgress;
use super::super::scene_view::SceneView;
use super::super::task_handles::TaskHandle;
use super::super::truth::{MappingTruth, TruthEntry, TruthKey};
use super::super::viewport::{FrameStats, Viewport};
use super::{RightView, StudioApp};
use crate::experiment::MappingSweep;
use crate::morph::NUM_PARAMS;
use crate::morph::params_moving_body;
use crate::morph::{DesignBounds, FingerGeometry};
use crate::task::DesignWarning;
use crate::task::{CodesignResult, Scenario, Task};

impl StudioApp {
    /// The task, prediction and design.
    pub fn design_state(&self) -> &DesignState {
        &self.design
    }

    /// The scenario shown.
    pub fn scenario(&self) -> Scenario {
        self.design.task().scenario
    }

    /// The current task (scenario and features).
    pub fn task(&self) -> &Task {
        self.design.task()
    }

    /// The current task features.
    pub fn features(&self) -> &[f64] {
        &self.design.task().features
    }

    /// The current design P.
    pub fn design(&self) -> &[f64; NUM_PARAMS] {
        self.design.design()
    }

    /// The design the predictor proposed for the current task.
    pub fn predicted(&self) -> &[f64; NUM_PARAMS] {
        self.design.predicted()
    }

    /// Where the prediction came from.
    pub fn prediction_source(&self) -> &PredictionSource {
        self.design.source()
    }

    /// The ensemble's spread around the prediction (per-component standard deviation over its
    /// members; `None` for a single network or without one).
    pub fn prediction_spread(&self) -> Option<&[f64; NUM_PARAMS]> {
        self.design.spread()
    }

    /// The design bounds the sliders use.
    pub fn bounds(&self) -> &DesignBounds {
        self.design.bounds()
    }

    /// The deformed geometry of the current design.
    pub fn geometry(&self) -> &FingerGeometry {
        self.design.geometry()
    }

    /// The scene the viewport draws.
    pub fn scene_view(&self) -> &SceneView {
        &self.staging.view
    }

    /// The task handles the viewport offers for dragging (see
    /// [`super::super::task_handles::task_handles`]).
    pub fn task_handles(&self) -> &[TaskHandle] {
        &self.staging.handles
    }

    /// How long the last task or design update took.
    pub fn timing(&self) -> UpdateTiming {
        self.design.timing()
    }

    /// The finger link selected by a click in the viewport (model link index), if any.
    pub fn selected_link(&self) -> Option<usize> {
        self.selected_link
    }

    /// The name of the selected finger link ("link 12 (tip)"), if any.
    pub fn selected_link_name(&self) -> Option<String> {
        let link = self.selected_link?;
        let name = &self.design.model().links.get(link)?.name;
        Some(format!("link {link} ({name})"))
    }

    /// The design parameters highlighted in the design panel: those that move the selected
    /// link's cage ([`params_moving_body`]); empty without a selection.
    pub fn highlighted_params(&self) -> Vec<usize> {
        self.selected_link
            .map(|l| params_moving_body(l, self.design.design()))
            .unwrap_or_default()
    }

    /// The design check's warnings for the current task and design (shown in the side panel).
    pub fn design_warnings(&self) -> &[DesignWarning] {
        &self.staging.warnings
    }

    /// The OBJ file loaded in place of the current scenario's movable object, if any.
    pub fn object_file(&self) -> Option<&std::path::Path> {
        self.design.object_file()
    }

    /// Sets the text of the object path field (tests; the user types it).
    pub fn set_object_path(&mut self, path: &str) {
        self.object_path = path.to_string();
    }

    /// The last error shown (a bad design, a failed update).
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The last status line of a file action (saved, reopened, exported, or why not).
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    /// The fine-tune settings.
    pub fn settings(&self) -> &FineTuneSettings {
        &self.settings
    }

    /// The fine-tune settings, to change them.
    pub fn settings_mut(&mut self) -> &mut FineTuneSettings {
        &mut self.settings
    }

    /// The progress of the current or last fine-tune.
    pub fn progress(&self) -> &RunProgress {
        &self.fine_tune.progress
    }

    /// The result of the last finished fine-tune.
    pub fn result(&self) -> Option<&CodesignResult> {
        self.fine_tune.result.as_deref()
    }

    /// Whether a fine-tune restart is pending (after a task change).
    pub fn restart_pending(&self) -> bool {
        self.fine_tune.restart != super::Restart::Off
    }

    /// The playback of the best rollout so far.
    pub fn playback(&self) -> Option<&Playback> {
        self.playback.best.as_ref()
    }

    /// The state shown during playback (`None` when the rest pose is shown).
    pub fn playback_step(&self) -> Option<usize> {
        self.staging.step
    }

    /// What the right panel shows.
    pub fn right_view(&self) -> RightView {
        self.right_view
    }

    /// Shows `view` in the right panel (the studio bench switches views with it).
    pub fn set_right_view(&mut self, view: RightView) {
        self.right_view = view;
    }

    /// The feature the mapping view sweeps (an index into the scenario's features).
    pub fn mapping_feature(&self) -> usize {
        self.mapping.feature(self.design.task())
    }

    /// The parameter the mapping view draws in full (the others dimmed).
    pub fn mapping_param(&self) -> usize {
        self.mapping.param
    }

    /// Each predicted P as the mapping feature sweeps its range
    /// ([`super::MAPPING_POINTS`] values) with the other features held at the current task, and
    /// its ensemble spread; `None` without a trained model. Cached until the held task or the
    /// feature changes.
    pub fn mapping_sweep(&mut self) -> Option<MappingSweep> {
        self.mapping.sweep(&mut self.design).cloned()
    }

    /// What the mapping view's sweep and ground truth depend on: the scenario, the feature and
    /// the other features of the current task.
    pub fn mapping_key(&self) -> TruthKey {
        self.mapping.key(self.design.task())
    }

    /// The mapping view's ground truth: its cache and worker.
    pub fn mapping_truth(&self) -> &MappingTruth {
        &self.mapping.truth
    }

    /// The mapping view's ground truth, to change its settings (iterations, delay; tests).
    pub fn mapping_truth_mut(&mut self) -> &mut MappingTruth {
        &mut self.mapping.truth
    }

    /// The ground truth computed so far for the sweep the mapping view shows.
    pub fn mapping_truth_entry(&self) -> Option<&TruthEntry> {
        self.mapping.truth_entry(self.design.task())
    }

    /// The comparison of task2morph and diffhand, if one was started for this task.
    pub fn compare(&self) -> Option<&Compare> {
        self.compare.as_ref()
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

    /// Screen positions (points) of the cage handles drawn in the last frame (see
    /// [`FrameStats::handles`]).
    pub fn drawn_handles(&self) -> Vec<[f32; 2]> {
        self.viewport.stats().handles.clone()
    }
}
