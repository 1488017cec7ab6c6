//! The dialog "Save result JSON" opens when its file exists: replace it, or keep it and save
//! nothing.

/// Label of the button that replaces the existing file.
pub(crate) const REPLACE: &str = "Replace";
/// Label of the button that keeps it.
pub(crate) const KEEP_FILE: &str = "Keep the file";

// a modal asking whether to replace `path`; the answer, once given.
/// Shows the modal question "`path` exists: replace it?"; `Some(true)` once "Replace" is
/// clicked, `Some(false)` for "Keep the file" (or Escape, or a click beside the dialog).
pub(crate) fn replace_dialog_ui(ctx: &egui::Context, path: &std::path::Path) -> Option<bool> {
    let modal = egui::Modal::new(egui::Id::unique("replace_result_dialog")).show(ctx, |ui| {
        ui.label(format!(
            "{} exists. Replace it with this result?",
            path.display()
        ));
        ui.horizontal(|ui| {
            if ui.button(REPLACE).clicked() {
                Some(true)
            } else if ui.button(KEEP_FILE).clicked() {
                Some(false)
            } else {
                None
            }
        })
        .inner
    });
    let dismissed = modal.should_close();
    modal.inner.or(dismissed.then_some(false))
}
