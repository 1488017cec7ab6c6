//! The studio's parts read (and a few steered) from outside.
//!
//! Three questions the window itself asks are inherent methods (the scenario shown, the selected
//! link's name, the parameters it highlights). Everything else the kittest tests
//! (`tests/suite/studio_*.rs`, the soak) and the benches (`benches/studio.rs`, `benches/soak.rs`)
//! read or steer is [`StudioQueries`], a trait that exists only with the feature `testbeds` (or in
//! the crate's unit tests), as `sim::testbeds` does (ARCHITECTURE.md, "The public API for a
//! library user"): no user's build turns the feature on, so `cargo doc` and a library user see
//! none of these accessors, while `tests/` and `benches/` get them from the crate's
//! dev-dependency on itself. A trait because a method's visibility cannot depend on a feature
//! without writing the method twice.

use super::StudioApp;
use crate::morph::params_moving_body;
use crate::task::Scenario;
#[cfg(any(test, feature = "testbeds"))]
use {
    super::super::compare::Compare,
    super::super::design_state::{DesignState, UpdateTiming},
    super::super::panels::FineTuneSettings,
    super::super::playback::Playback,
    super::super::prediction::PredictionSource,
    super::super::run_progress::RunProgress,
    super::super::scene_view::SceneView,
    super::super::task_handles::TaskHandle,
    super::super::truth::{MappingTruth, TruthEntry, TruthKey},
    super::super::viewport::{FrameStats, Viewport},
    super::RightView,
    crate::experiment::MappingSweep,
    crate::morph::NUM_PARAMS,
    crate::morph::{DesignBounds, FingerGeometry},
    crate::task::DesignWarning,
    crate::task::{CodesignResult, Task},
};

impl StudioApp {
    /// The scenario shown.
    pub fn scenario(&self) -> Scenario {
        self.design.task().scenario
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
}

/// Read access to the studio's parts and the few setters tests use to steer it (feature
/// `testbeds`: the integration tests' and benches'; see the module doc).
#[cfg(any(test, feature = "testbeds"))]
pub trait StudioQueries {
    /// The task, prediction and design.
    fn design_state(&self) -> &DesignState;

    /// The current task (scenario and features).
    fn task(&self) -> &Task;

    /// The current task features.
    fn features(&self) -> &[f64];

    /// The current design P.
    fn design(&self) -> &[f64; NUM_PARAMS];

    /// The design the predictor proposed for the current task.
    fn predicted(&self) -> &[f64; NUM_PARAMS];

    /// Where the prediction came from.
    fn prediction_source(&self) -> &PredictionSource;

    /// The ensemble's spread around the prediction (per-component standard deviation over its
    /// members; `None` for a single network or without one).
    fn prediction_spread(&self) -> Option<&[f64; NUM_PARAMS]>;

    /// The design bounds the sliders use.
    fn bounds(&self) -> &DesignBounds;

    /// The deformed geometry of the current design.
    fn geometry(&self) -> &FingerGeometry;

    /// The scene the viewport draws.
    fn scene_view(&self) -> &SceneView;

    /// The task handles the viewport offers for dragging (see
    /// `super::super::task_handles::task_handles`).
    fn task_handles(&self) -> &[TaskHandle];

    /// How long the last task or design update took.
    fn timing(&self) -> UpdateTiming;

    /// The finger link selected by a click in the viewport (model link index), if any.
    fn selected_link(&self) -> Option<usize>;

    /// The design check's warnings for the current task and design (shown in the side panel).
    fn design_warnings(&self) -> &[DesignWarning];

    /// The OBJ file loaded in place of the current scenario's movable object, if any.
    fn object_file(&self) -> Option<&std::path::Path>;

    /// Sets the text of the object path field (tests; the user types it).
    fn set_object_path(&mut self, path: &str);

    /// The last error shown (a bad design, a failed update).
    fn error(&self) -> Option<&str>;

    /// The last status line of a file action (saved, reopened, exported, or why not).
    fn notice(&self) -> Option<&str>;

    /// The fine-tune settings.
    fn settings(&self) -> &FineTuneSettings;

    /// The fine-tune settings, to change them.
    fn settings_mut(&mut self) -> &mut FineTuneSettings;

    /// The progress of the current or last fine-tune.
    fn progress(&self) -> &RunProgress;

    /// The result of the last finished fine-tune.
    fn result(&self) -> Option<&CodesignResult>;

    /// Whether a fine-tune restart is pending (after a task change).
    fn restart_pending(&self) -> bool;

    /// The playback of the best rollout so far.
    fn playback(&self) -> Option<&Playback>;

    /// The state shown during playback (`None` when the rest pose is shown).
    fn playback_step(&self) -> Option<usize>;

    /// What the right panel shows.
    fn right_view(&self) -> RightView;

    /// Shows `view` in the right panel (the studio bench switches views with it).
    fn set_right_view(&mut self, view: RightView);

    /// The feature the mapping view sweeps (an index into the scenario's features).
    fn mapping_feature(&self) -> usize;

    /// The parameter the mapping view draws in full (the others dimmed).
    fn mapping_param(&self) -> usize;

    /// Each predicted P as the mapping feature sweeps its range
    /// ([`super::MAPPING_POINTS`] values) with the other features held at the current task, and
    /// its ensemble spread; `None` without a trained model. Cached until the held task or the
    /// feature changes.
    fn mapping_sweep(&mut self) -> Option<MappingSweep>;

    /// What the mapping view's sweep and ground truth depend on: the scenario, the feature and
    /// the other features of the current task.
    fn mapping_key(&self) -> TruthKey;

    /// The mapping view's ground truth: its cache and worker.
    fn mapping_truth(&self) -> &MappingTruth;

    /// The mapping view's ground truth, to change its settings (iterations, delay; tests).
    fn mapping_truth_mut(&mut self) -> &mut MappingTruth;

    /// The ground truth computed so far for the sweep the mapping view shows.
    fn mapping_truth_entry(&self) -> Option<&TruthEntry>;

    /// The comparison of task2morph and diffhand, if one was started for this task.
    fn compare(&self) -> Option<&Compare>;

    /// The viewport (camera and last-frame statistics).
    fn viewport(&self) -> &Viewport;

    /// The viewport, to move the camera programmatically.
    fn viewport_mut(&mut self) -> &mut Viewport;

    /// What the viewport drew in the last frame.
    fn last_frame_stats(&self) -> &FrameStats;

    /// Screen positions (points) of the cage handles drawn in the last frame (see
    /// [`FrameStats::handles`]).
    fn drawn_handles(&self) -> Vec<[f32; 2]>;
}

#[cfg(any(test, feature = "testbeds"))]
impl StudioQueries for StudioApp {
    fn design_state(&self) -> &DesignState {
        &self.design
    }

    fn task(&self) -> &Task {
        self.design.task()
    }

    fn features(&self) -> &[f64] {
        &self.design.task().features
    }

    fn design(&self) -> &[f64; NUM_PARAMS] {
        self.design.design()
    }

    fn predicted(&self) -> &[f64; NUM_PARAMS] {
        self.design.predicted()
    }

    fn prediction_source(&self) -> &PredictionSource {
        self.design.source()
    }

    fn prediction_spread(&self) -> Option<&[f64; NUM_PARAMS]> {
        self.design.spread()
    }

    fn bounds(&self) -> &DesignBounds {
        self.design.bounds()
    }

    fn geometry(&self) -> &FingerGeometry {
        self.design.geometry()
    }

    fn scene_view(&self) -> &SceneView {
        &self.staging.view
    }

    fn task_handles(&self) -> &[TaskHandle] {
        &self.staging.handles
    }

    fn timing(&self) -> UpdateTiming {
        self.design.timing()
    }

    fn selected_link(&self) -> Option<usize> {
        self.selected_link
    }

    fn design_warnings(&self) -> &[DesignWarning] {
        &self.staging.warnings
    }

    fn object_file(&self) -> Option<&std::path::Path> {
        self.design.object_file()
    }

    fn set_object_path(&mut self, path: &str) {
        self.object_path = path.to_string();
    }

    fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    fn settings(&self) -> &FineTuneSettings {
        &self.settings
    }

    fn settings_mut(&mut self) -> &mut FineTuneSettings {
        &mut self.settings
    }

    fn progress(&self) -> &RunProgress {
        &self.fine_tune.progress
    }

    fn result(&self) -> Option<&CodesignResult> {
        self.fine_tune.result.as_deref()
    }

    fn restart_pending(&self) -> bool {
        self.fine_tune.restart != super::Restart::Off
    }

    fn playback(&self) -> Option<&Playback> {
        self.playback.best.as_ref()
    }

    fn playback_step(&self) -> Option<usize> {
        self.staging.step
    }

    fn right_view(&self) -> RightView {
        self.right_view
    }

    fn set_right_view(&mut self, view: RightView) {
        self.right_view = view;
    }

    fn mapping_feature(&self) -> usize {
        self.mapping.feature(self.design.task())
    }

    fn mapping_param(&self) -> usize {
        self.mapping.param
    }

    fn mapping_sweep(&mut self) -> Option<MappingSweep> {
        self.mapping.sweep(&mut self.design).cloned()
    }

    fn mapping_key(&self) -> TruthKey {
        self.mapping.key(self.design.task())
    }

    fn mapping_truth(&self) -> &MappingTruth {
        &self.mapping.truth
    }

    fn mapping_truth_mut(&mut self) -> &mut MappingTruth {
        &mut self.mapping.truth
    }

    fn mapping_truth_entry(&self) -> Option<&TruthEntry> {
        self.mapping.truth_entry(self.design.task())
    }

    fn compare(&self) -> Option<&Compare> {
        self.compare.as_ref()
    }

    fn viewport(&self) -> &Viewport {
        &self.viewport
    }

    fn viewport_mut(&mut self) -> &mut Viewport {
        &mut self.viewport
    }

    fn last_frame_stats(&self) -> &FrameStats {
        self.viewport.stats()
    }

    fn drawn_handles(&self) -> Vec<[f32; 2]> {
        self.viewport.stats().handles.clone()
    }
}
