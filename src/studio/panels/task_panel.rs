//! The task panel: the scenario picker (each scenario's title) and one slider per task feature
//! (name, unit and range from the scenario table), each slider's accessible name the feature's
//! description.

use crate::task::Scenario;

/// What the user did in the task panel this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct TaskPanelOutput {
    /// Another scenario was picked.
    pub scenario_changed: bool,
    /// A feature slider moved (the features were changed in place).
    pub features_changed: bool,
    /// "Default task" was clicked.
    pub reset: bool,
}

/// Label of the button that restores the scenario's default task.
pub(crate) const DEFAULT_TASK: &str = "Default task";

// draw the scenario picker and the feature sliders of `scenario`.
/// Draws the scenario picker (editing `scenario`) and the task feature sliders (editing
/// `features`, which must have the scenario's feature count).
pub(crate) fn task_panel_ui(
    ui: &mut egui::Ui,
    scenario: &mut Scenario,
    features: &mut [f64],
) -> TaskPanelOutput {
    let mut out = TaskPanelOutput::default();
    ui.heading("Task");
    ui.horizontal_wrapped(|ui| {
        for s in Scenario::ALL {
            out.scenario_changed |= ui.selectable_value(scenario, s, s.title()).changed();
        }
    });
    if out.scenario_changed {
        return out;
    }
    for (f, v) in scenario.features().iter().zip(features.iter_mut()) {
        let (lo, hi) = f.range;
        let slider = egui::Slider::new(v, lo..=hi)
            .text(f.description)
            .suffix(format!(" {}", f.unit))
            // shown rounded, kept exact (fixed decimals would round the value every frame).
            .custom_formatter(|v, _| format!("{v:.1}"))
            .clamping(egui::SliderClamping::Always);
        out.features_changed |= ui
            .add(slider)
            .on_hover_text(format!(
                "feature {} [{}], range {lo} to {hi}",
                f.name, f.unit
            ))
            .changed();
    }
    out.reset = ui.button(DEFAULT_TASK).clicked();
    out
}
