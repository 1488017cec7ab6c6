//! The studio app composes its parts and lays them out: the design state (task, prediction,
//! design), the staged scene and its viewport, the fine-tune run slot, playback, the mapping and
//! compare views, and the side, right and bottom panels; what the studio remembers is in
//! [`super::memory`], its read access for tests and benches in `queries`, the side panels'
//! layout in `side_panels`, undo and redo in `undo`, the files it saves, reopens and exports in
//! `files`.

use super::compare::Compare;
use super::design_state::DesignState;
use super::error::StudioError;
use super::history::History;
use super::mapping_view::MappingView;
use super::panels::{FineTuneSettings, history_bar_ui, playback_bar_ui, replace_dialog_ui};
use super::playback::PlaybackState;
use super::run_slot::{Restart, RunSlot};
use super::scene_view::SceneView;
use super::staging::Staging;
use super::task_handles::TaskDrag;
use super::viewport::{Viewport, ViewportOutput};
use crate::morph::NUM_PARAMS;
use crate::task::Scenario;

mod compare_view;
mod demo_tour;
mod files;
mod framing;
mod queries;
mod runs;
mod session;
mod side_panels;
mod undo;

pub use super::mapping_view::MAPPING_POINTS;
pub use super::memory::{RightView, StudioMemory};
#[cfg(any(test, feature = "testbeds"))]
pub use queries::StudioQueries;
pub(crate) use undo::DesignSnapshot;

/// Width of the side panel in points.
const PANEL_WIDTH: f32 = 320.0;
/// Width of the plot panel in points.
const PLOT_WIDTH: f32 = 300.0;

/// The studio: scenario, task, design, scene, viewport and the fine-tune worker.
///
/// Build it with [`StudioApp::new`] and run it with `eframe` (see [`super::run_native`]) or in a
/// test harness; [`StudioApp::show`] draws the whole UI into any [`egui::Ui`].
pub struct StudioApp {
    design: DesignState,
    staging: Staging,
    viewport: Viewport,
    drag: Option<TaskDrag>,
    error: Option<String>,
    settings: FineTuneSettings,
    fine_tune: RunSlot,
    playback: PlaybackState,
    repaint: Option<egui::Context>,
    notice: Option<String>,
    right_view: RightView,
    mapping: MappingView,
    compare: Option<Compare>,
    compare_scene: super::compare_scene::CompareScene,
    object_path: String,
    selected_link: Option<usize>,
    history: History<DesignSnapshot>,
    // the state the last undo step ends in (`None` until the first frame).
    settled: Option<DesignSnapshot>,
    pending_replace: Option<std::path::PathBuf>,
    // "Export video (GIF)" running on its thread: what it will say when done.
    video_export: Option<std::sync::mpsc::Receiver<String>>,
    // the demo tour, while it runs.
    demo: Option<super::demo::DemoTour>,
    // the session being recorded ("Record session", `studio --record`), and the file the
    // toggle records to.
    session: Option<session::Session>,
    session_path: String,
    // every worker thread the studio spawns, joined once let go of (never detached).
    workers: super::workers::Workers,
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
        let scenario = Scenario::from_name(&memory.scenario).unwrap_or(Scenario::FlipBox);
        let workers = super::workers::Workers::default();
        let mut app = Self {
            design: DesignState::new(scenario, &memory.tasks)?,
            staging: Staging::default(),
            viewport: Viewport::new(&SceneView::default()),
            drag: None,
            error: None,
            settings: memory.fine_tune.clone(),
            fine_tune: RunSlot::new(scenario),
            playback: PlaybackState::default(),
            repaint: None,
            notice: None,
            right_view: memory.right_view,
            mapping: MappingView::new(memory.mapping_feature, &workers),
            compare: None,
            compare_scene: Default::default(),
            object_path: String::new(),
            selected_link: None,
            history: History::default(),
            settled: None,
            pending_replace: None,
            video_export: None,
            demo: None,
            session: None,
            session_path: "session.rrd".into(),
            workers,
        };
        // remembered objects, in scenario order; a file that no longer loads leaves the
        // scenario's own object and says so.
        let mut failed = Vec::new();
        for s in Scenario::ALL {
            if let Some(path) = memory.objects.get(s.name())
                && let Err(e) = app.design.load_object_into(s, path)
            {
                failed.push(format!("the remembered object of {s} was not loaded: {e}"));
            }
        }
        app.error = (!failed.is_empty()).then(|| failed.join("; "));
        app.restage();
        app.viewport = Viewport::new(&app.staging.view);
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
            scenario: self.scenario().name().to_string(),
            tasks: (self.design.all_features().iter())
                .map(|(s, f)| (s.name().to_string(), f.clone()))
                .collect(),
            fine_tune: self.settings.clone(),
            view: Some([cam.yaw, cam.pitch, cam.distance]),
            right_view: self.right_view,
            mapping_feature: self.mapping.feature,
            objects: (self.design.object_files().iter())
                .map(|(s, path)| (s.name().to_string(), path.clone()))
                .collect(),
        }
    }

    /// Wakes this context whenever the worker sends something (eframe sets it at start).
    pub fn set_repaint_context(&mut self, ctx: egui::Context) {
        self.repaint = Some(ctx);
    }

    // a new predictor: its designs for the current task, the mapping caches forgotten.
    /// Predicts with `predictor` from now on (a model file, or a test's network) and re-predicts
    /// the current task; the mapping view's cached sweep and ground truth are forgotten.
    pub fn set_predictor(
        &mut self,
        predictor: super::prediction::Predictor,
    ) -> Result<(), StudioError> {
        self.mapping.forget();
        self.design.set_predictor(predictor)?;
        self.changed();
        Ok(())
    }

    // switch scenario: its remembered features, a new prediction and scene.
    /// Shows `scenario` with its last task; a running fine-tune is cancelled.
    pub fn set_scenario(&mut self, scenario: Scenario) -> Result<(), StudioError> {
        if scenario == self.scenario() {
            return Ok(());
        }
        self.fine_tune.clear(scenario);
        self.playback.best = None;
        let features = self.design.features_of(scenario).to_vec();
        self.design.set_task(scenario, features)?;
        self.changed();
        self.viewport.frame(&self.staging.view);
        self.viewport.reset_view();
        Ok(())
    }

    // new features for the current scenario: rebuild the task, re-predict, redraw.
    /// Sets the task features (checked against the scenario's ranges). Unless the design is
    /// manual, the design becomes the prediction for the new task. A running fine-tune is
    /// cancelled and restarts `RESTART_DELAY` seconds after the last change.
    pub fn set_features(&mut self, features: &[f64]) -> Result<(), StudioError> {
        let was_running = self.fine_tune.is_active();
        self.design.set_task(self.scenario(), features.to_vec())?;
        self.changed();
        self.fine_tune.restart_later(was_running);
        Ok(())
    }

    /// Sets the design P and re-deforms the finger; an out-of-bounds or non-finite P is an error
    /// and leaves the studio unchanged.
    pub fn set_design(&mut self, p: [f64; NUM_PARAMS]) -> Result<(), StudioError> {
        self.design.set_design(p)?;
        self.changed();
        Ok(())
    }

    // the OBJ hull in place of the movable object; a running fine-tune restarts on it.
    /// Replaces the current scenario's movable object by the convex hull of the OBJ file `path`
    /// (what "Load object..." does, as `design --object`); a bad file shows its one-line error and
    /// keeps the previous object.
    pub fn load_object(&mut self, path: &std::path::Path) {
        let was_running = self.fine_tune.is_active();
        match self.design.load_object(path) {
            Ok(()) => {
                self.changed();
                self.fine_tune.restart_later(was_running);
            }
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    // the scene's own object back; a running fine-tune restarts on it.
    /// Puts the current scenario's own movable object back in place of a loaded hull (what
    /// "Scene's object" does).
    pub fn unload_object(&mut self) {
        let was_running = self.fine_tune.is_active();
        match self.design.unload_object() {
            Ok(()) => {
                self.changed();
                self.fine_tune.restart_later(was_running);
            }
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    /// Restores the predicted design (what "Reset design" does).
    pub fn reset_design(&mut self) {
        let p = *self.design.predicted();
        self.report(|app| app.set_design(p));
    }

    // after a task or design change: no error shown, the scene rebuilt.
    fn changed(&mut self) {
        self.error = None;
        self.restage();
    }

    // the scene of the current task and design, framed when it left the view.
    fn restage(&mut self) {
        let t0 = std::time::Instant::now();
        self.staging.restage(&self.design);
        self.assemble();
        let (lo, hi) = self.staging.view.bounds;
        self.viewport.frame_bounds(lo, hi, false);
        self.design.set_scene_ms(t0.elapsed().as_secs_f64() * 1e3);
    }

    // assemble the scene at the rest pose or the current playback step.
    fn assemble(&mut self) {
        let scenario = self.scenario();
        self.staging.assemble(scenario, self.playback.frame());
    }

    // run `change`; its error is the one shown.
    fn report(&mut self, change: impl FnOnce(&mut Self) -> Result<(), StudioError>) {
        if let Err(e) = change(self) {
            self.error = Some(e.to_string());
        }
    }

    // a drag of a task handle: grab, new features along the way (clamped), release.
    fn apply_viewport(&mut self, out: ViewportOutput) {
        let features = &self.design.task().features;
        if let Some((i, at, dir)) = out.grabbed
            && let Some(h) = self.staging.handles.get(i)
        {
            self.drag = Some(TaskDrag::new(*h, at, dir, features));
        }
        if let (Some(ray), Some(drag)) = (out.drag_ray, &self.drag)
            && let Some(mut f) = drag.features(&ray)
        {
            for (v, feat) in f.iter_mut().zip(self.scenario().features()) {
                *v = v.clamp(feat.range.0, feat.range.1);
            }
            if f != *features {
                self.report(|app| app.set_features(&f));
            }
        }
        if out.released {
            self.drag = None;
        }
        if let Some(link) = out.clicked {
            self.selected_link = link;
        }
    }

    // one frame: worker events, panels, restart timer, playback clock and the viewport.
    /// Draws the whole studio into `ui`: task, design and fine-tune on the left, the plots on
    /// the right, the viewport in the middle between Undo and Redo above and the playback bar
    /// below.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        if self.repaint.is_none() {
            self.repaint = Some(ui.ctx().clone());
        }
        self.workers.reap();
        self.poll_worker();
        self.poll_video_export();
        self.tick_demo(ui);
        self.history_shortcuts(ui);
        let now = ui.input(|i| i.time);
        self.side_panel_ui(ui);
        if self.fine_tune.restart != Restart::Off {
            if self.fine_tune.restart_due(now) {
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
        let shown = self.right_view == RightView::Mapping;
        (self.mapping).update_truth(&mut self.design, shown, now, self.repaint.as_ref());
        egui::Panel::right("plots_panel")
            .resizable(false)
            .exact_size(PLOT_WIDTH)
            .show(ui, |ui| self.right_panel_ui(ui));
        egui::Panel::bottom("playback_bar").show(ui, |ui| {
            let toggled = playback_bar_ui(ui, &mut self.playback);
            let step = self.playback.frame().map(|(pb, t)| pb.step_at(t));
            if toggled || step != self.staging.step {
                self.assemble();
            }
        });
        let (can_undo, can_redo) = (self.can_undo(), self.can_redo());
        let history = egui::Panel::top("history_bar")
            .show(ui, |ui| {
                let status = self.demo.as_ref().map(super::demo::DemoTour::status);
                let recording = self.session.is_some();
                let bar = (can_undo, can_redo, status.as_deref(), recording);
                history_bar_ui(ui, bar, &mut self.session_path)
            })
            .inner;
        if history.demo {
            self.toggle_demo();
        }
        if history.record {
            self.toggle_recording();
        }
        if history.undo {
            self.undo();
        } else if history.redo {
            self.redo();
        }
        let out = (egui::CentralPanel::no_frame().show(ui, |ui| self.viewport_ui(ui))).inner;
        self.apply_viewport(out);
        if let Some(path) = &self.pending_replace
            && let Some(replace) = replace_dialog_ui(ui.ctx(), path)
        {
            self.answer_replace(replace);
        }
        self.commit_change(ui.input(|i| i.pointer.any_down()));
        self.record_frame(now);
        if self.fine_tune.is_running() {
            ui.ctx().request_repaint();
        }
    }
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

    // the window closes: stop the workers and let a recording be closed.
    fn on_exit(&mut self, _gl: Option<&eframe::glow::Context>) {
        self.shut_down();
    }
}
