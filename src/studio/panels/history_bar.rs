//! The history bar above the viewport: "Undo" and "Redo" (also Ctrl+Z and
//! Ctrl+Shift+Z), each enabled when it has a step; the "Demo tour" toggle; the "Record session"
//! toggle and the `.rrd` file it records to.

/// Label of the button that goes back one step.
pub(crate) const UNDO: &str = "Undo";
/// Label of the button that goes forward one undone step.
pub(crate) const REDO: &str = "Redo";
/// Label of the toggle that starts and stops the demo tour.
pub(crate) const DEMO_TOUR: &str = "Demo tour";
/// Label of the toggle that starts and stops recording the session.
pub(crate) const RECORD_SESSION: &str = "Record session";
/// Label of the session file's text field.
pub(crate) const SESSION_FILE: &str = "session file";

/// What the user did in the history bar this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct HistoryBarOutput {
    /// "Undo" was clicked.
    pub undo: bool,
    /// "Redo" was clicked.
    pub redo: bool,
    /// "Demo tour" was clicked (it starts or stops the tour).
    pub demo: bool,
    /// "Record session" was clicked (it starts or stops the recording).
    pub record: bool,
}

// the two buttons, enabled when they have a step; the tour's toggle and its status line.
/// Draws, for `(can_undo, can_redo, demo, recording)`: "Undo" (enabled when `can_undo`) and
/// "Redo" (when `can_redo`), then the "Demo tour" toggle, selected while `demo` (the tour's
/// status line, shown beside it) is `Some`, then the "Record session" toggle (selected while
/// `recording`) and the file it records to (`session_path`, fixed while recording).
pub(crate) fn history_bar_ui(
    ui: &mut egui::Ui,
    (can_undo, can_redo, demo, recording): (bool, bool, Option<&str>, bool),
    session_path: &mut String,
) -> HistoryBarOutput {
    ui.horizontal(|ui| {
        let undo = (ui.add_enabled(can_undo, egui::Button::new(UNDO)))
            .on_hover_text("undo the last change of task, design, object or scenario (Ctrl+Z)")
            .clicked();
        let redo = (ui.add_enabled(can_redo, egui::Button::new(REDO)))
            .on_hover_text("redo the change undone last (Ctrl+Shift+Z)")
            .clicked();
        ui.separator();
        let demo_clicked = ui
            .add(egui::Button::new(DEMO_TOUR).selected(demo.is_some()))
            .on_hover_text(
                "every scenario in turn: the task walks its range, a fine-tune, its best \
                 rollout, a comparison; any input gives you control, a minute idle gives it back",
            )
            .clicked();
        ui.separator();
        let record = ui
            .add(egui::Button::new(RECORD_SESSION).selected(recording))
            .on_hover_text(
                "record the whole session into one .rrd (tasks, predictions, runs, mapping);                  an existing file is kept: choose another name",
            )
            .clicked();
        let label = ui.label(SESSION_FILE);
        let field = egui::TextEdit::singleline(session_path).desired_width(140.0);
        (ui.add_enabled(!recording, field)).labelled_by(label.id);
        if let Some(status) = demo {
            ui.weak(status);
        }
        HistoryBarOutput {
            undo,
            redo,
            demo: demo_clicked,
            record,
        }
    })
    .inner
}
