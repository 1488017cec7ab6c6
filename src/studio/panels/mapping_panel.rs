//! The mapping view: pick a task feature, and a plot shows each predicted P component as that
//! feature sweeps its range with the others held at the current task, the current value marked
//! (the studio's side of `experiment mapping`).

use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};

use crate::experiment::MappingSweep;
use crate::morph::design::PARAM_NAMES;
use crate::task::Scenario;

/// Accessible label of the feature picker.
pub const MAPPING_FEATURE: &str = "mapping feature";

/// The plot's heading for a feature (also its accessible label).
pub fn mapping_heading(description: &str) -> String {
    format!("Predicted P along {description}")
}

// the feature picker, the heading and the nine P lines with the current value marked.
/// Draws the mapping view of `scenario` at task `features`: the picker (editing `feature`) and
/// the plot of `sweep`, or `message` when there is no sweep (no trained model).
pub fn mapping_panel_ui(
    ui: &mut egui::Ui,
    scenario: Scenario,
    features: &[f64],
    feature: &mut usize,
    sweep: Option<&MappingSweep>,
    message: &str,
) {
    let feats = scenario.features();
    *feature = (*feature).min(feats.len().saturating_sub(1));
    ui.horizontal(|ui| {
        let label = ui.label(MAPPING_FEATURE);
        egui::ComboBox::from_id_salt(MAPPING_FEATURE)
            .selected_text(feats[*feature].description)
            .show_ui(ui, |ui| {
                for (k, f) in feats.iter().enumerate() {
                    ui.selectable_value(feature, k, f.description);
                }
            })
            .response
            .labelled_by(label.id);
    });
    let f = &feats[*feature];
    ui.label(mapping_heading(f.description));
    let current = features.get(*feature).copied().unwrap_or(f64::NAN);
    ui.weak(format!(
        "others held at the current task; {} = {current:.1} {} (marked)",
        f.name, f.unit
    ));
    let Some(sweep) = sweep else {
        ui.weak(message);
        return;
    };
    Plot::new("mapping_plot")
        .height((ui.available_height() - 10.0).max(120.0))
        .legend(Legend::default())
        .x_axis_label(format!("{} [{}]", f.description, f.unit))
        .y_axis_label("predicted P")
        .show(ui, |plot| {
            for (k, name) in PARAM_NAMES.iter().enumerate() {
                let pts = PlotPoints::from_iter(
                    sweep
                        .values
                        .iter()
                        .zip(&sweep.morphs)
                        .map(|(v, m)| [*v, m[k]]),
                );
                plot.line(Line::new(*name, pts));
            }
            plot.vline(VLine::new("current value", current));
        });
}
