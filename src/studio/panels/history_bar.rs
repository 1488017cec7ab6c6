//! The history bar above the viewport: "Undo" and "Redo" (also Ctrl+Z and
//! Ctrl+Shift+Z), each enabled when it has a step.

/// Label of the button that goes back one step.
pub const UNDO: &str = "Undo";
/// Label of the button that goes forward one undone step.
pub const REDO: &str = "Redo";

/// What the user did in the history bar this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HistoryBarOutput {
    /// "Undo" was clicked.
    pub undo: bool,
    /// "Redo" was clicked.
    pub redo: bool,
}

// the two buttons, enabled when they have a step.
/// Draws "Undo" (enabled when `can_undo`) and "Redo" (when `can_redo`).
pub fn history_bar_ui(ui: &mut egui::Ui, can_undo: bool, can_redo: bool) -> HistoryBarOutput {
    ui.horizontal(|ui| HistoryBarOutput {
        undo: (ui.add_enabled(can_undo, egui::Button::new(UNDO)))
            .on_hover_text("undo the last change of task, design, object or scenario (Ctrl+Z)")
            .clicked(),
        redo: (ui.add_enabled(can_redo, egui::Button::new(REDO)))
            .on_hover_text("redo the change undone last (Ctrl+Shift+Z)")
            .clicked(),
    })
    .inner
}
