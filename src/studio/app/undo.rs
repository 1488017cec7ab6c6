//! Undo and redo (the buttons, Ctrl+Z and Ctrl+Shift+Z) over what the designer changes: the
//! scenario, its task, its object and the design. A change is committed to the history once it
//! settles: not while a pointer is held (a drag is one step, not one per frame) nor while a
//! fine-tune runs (a run and the edits that restarted it are one step). Undo and redo stop a
//! running fine-tune: its next best would replace the design they restore.

use std::path::PathBuf;

use super::super::error::StudioError;
use super::super::run_slot::Restart;
use super::StudioApp;
use crate::morph::NUM_PARAMS;
use crate::task::Scenario;

/// What undo restores: the scenario with its task, object and design.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSnapshot {
    /// The scenario shown.
    pub scenario: Scenario,
    /// Its task features.
    pub features: Vec<f64>,
    /// The OBJ file in place of its movable object, if any.
    pub object: Option<PathBuf>,
    /// The design P.
    pub p: [f64; NUM_PARAMS],
    /// Whether the design is kept when the task changes.
    pub manual: bool,
}

impl StudioApp {
    /// The designer's state now (what undo would come back to).
    pub fn snapshot(&self) -> DesignSnapshot {
        DesignSnapshot {
            scenario: self.scenario(),
            features: self.design.task().features.clone(),
            object: self.design.object_file().map(std::path::Path::to_path_buf),
            p: *self.design.design(),
            manual: self.design.manual,
        }
    }

    // the scenario, its object, task and design of `s`; the fine-tune and playback of another
    // scenario are forgotten.
    /// Shows the state `s` (undo, redo, a reopened result); an object file that no longer loads
    /// or a design out of the task's bounds is an error.
    pub fn restore(&mut self, s: &DesignSnapshot) -> Result<(), StudioError> {
        let switched = s.scenario != self.scenario();
        if switched {
            self.fine_tune.clear(s.scenario);
            self.playback.best = None;
        }
        if self.design.object_files().get(&s.scenario) != s.object.as_ref() {
            match &s.object {
                Some(path) => self.design.load_object_into(s.scenario, path)?,
                None => self.design.unload_object_of(s.scenario)?,
            }
        }
        self.design.manual = s.manual;
        self.design.set_task(s.scenario, s.features.clone())?;
        let result = self.design.set_design(s.p);
        self.changed();
        if switched {
            self.viewport.frame(&self.staging.view);
            self.viewport.reset_view();
        }
        result
    }

    /// Goes back one step (what "Undo" and Ctrl+Z do); a running fine-tune stops.
    pub fn undo(&mut self) {
        self.step_history(true);
    }

    /// Goes forward one undone step (what "Redo" and Ctrl+Shift+Z do); a running fine-tune stops.
    pub fn redo(&mut self) {
        self.step_history(false);
    }

    /// Whether "Undo" has a step to go back to (uncommitted changes count).
    pub fn can_undo(&self) -> bool {
        self.history.can_undo() || self.settled.as_ref().is_some_and(|s| *s != self.snapshot())
    }

    /// Whether "Redo" has an undone step.
    pub fn can_redo(&self) -> bool {
        self.history.can_redo()
    }

    // commit what changed since the last step, then trade the state for the one before or after.
    fn step_history(&mut self, back: bool) {
        self.fine_tune.stop();
        self.fine_tune.restart = Restart::Off;
        let now = self.snapshot();
        if let Some(settled) = self.settled.take()
            && settled != now
        {
            self.history.record(settled);
        }
        let target = if back {
            self.history.undo(now)
        } else {
            self.history.redo(now)
        };
        if let Some(target) = target {
            self.report(|app| app.restore(&target));
        }
        self.settled = Some(self.snapshot());
    }

    // at the end of a frame: a change that settled becomes an undo step.
    pub(super) fn commit_change(&mut self, pointer_held: bool) {
        let now = self.snapshot();
        // the tour's walk is no designer's edit: while it drives, nothing becomes a step.
        let touring = self
            .demo
            .as_ref()
            .is_some_and(|d| !d.presenter_has_control());
        let busy = pointer_held || self.fine_tune.is_active() || touring;
        match self.settled.take() {
            Some(before) if before != now && !busy => {
                self.history.record(before);
                self.settled = Some(now);
            }
            Some(before) => self.settled = Some(before),
            None => self.settled = Some(now),
        }
    }

    // Ctrl+Shift+Z redoes, Ctrl+Z undoes (not while a text field has the keyboard: it has its
    // own undo).
    pub(super) fn history_shortcuts(&mut self, ui: &egui::Ui) {
        if ui.ctx().text_edit_focused() {
            return;
        }
        let (cmd, shift) = (egui::Modifiers::COMMAND, egui::Modifiers::SHIFT);
        let redo = egui::KeyboardShortcut::new(cmd | shift, egui::Key::Z);
        let undo = egui::KeyboardShortcut::new(cmd, egui::Key::Z);
        if ui.input_mut(|i| i.consume_shortcut(&redo)) {
            self.redo();
        } else if ui.input_mut(|i| i.consume_shortcut(&undo)) {
            self.undo();
        }
    }
}
