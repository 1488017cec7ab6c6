//! The design panel: one slider per design parameter with its change from the predicted design,
//! the "Keep manual design" toggle and a "Reset design" button.

use crate::morph::DesignBounds;
use crate::morph::design::{NUM_PARAMS, PARAM_NAMES};

/// Label of the button that restores the predicted design.
pub const RESET_DESIGN: &str = "Reset design";
/// Label of the toggle that keeps a manual design when the task changes.
pub const KEEP_MANUAL: &str = "Keep manual design";

/// Colour of a delta that increases a parameter.
const UP: egui::Color32 = egui::Color32::from_rgb(110, 200, 120);
/// Colour of a delta that decreases a parameter.
const DOWN: egui::Color32 = egui::Color32::from_rgb(230, 120, 90);

/// What the user did in the design panel this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DesignPanelOutput {
    /// A slider moved (P was changed in place).
    pub changed: bool,
    /// "Reset design" was clicked.
    pub reset: bool,
    /// "Keep manual design" was toggled.
    pub manual_toggled: bool,
}

// draw the 9 design sliders (labelled with PARAM_NAMES, ranges from the bounds), each with its
// delta from `reference`, the manual toggle and the reset button.
/// Draws the design sliders into `ui`, editing `p` in place within `bounds`; beside each slider
/// its change from `reference` (the predicted or start design); the "Keep manual design" toggle
/// (`manual`) and a "Reset design" button (the caller performs the reset).
pub fn design_panel_ui(
    ui: &mut egui::Ui,
    p: &mut [f64; NUM_PARAMS],
    reference: &[f64; NUM_PARAMS],
    manual: &mut bool,
    bounds: &DesignBounds,
) -> DesignPanelOutput {
    let mut out = DesignPanelOutput::default();
    ui.heading("Design");
    ui.label("Finger morphology parameters P (scale factors of the rest cages).");
    for (i, name) in PARAM_NAMES.iter().enumerate() {
        let (lo, hi) = (bounds.lower[i], bounds.upper[i]);
        ui.horizontal(|ui| {
            let slider = egui::Slider::new(&mut p[i], lo..=hi)
                .text(*name)
                // shown rounded, kept exact (fixed decimals would round the value every frame).
                .custom_formatter(|v, _| format!("{v:.2}"))
                .clamping(egui::SliderClamping::Always);
            out.changed |= ui.add(slider).changed();
            let d = p[i] - reference[i];
            if d.abs() >= 0.005 {
                let colour = if d > 0.0 { UP } else { DOWN };
                ui.colored_label(colour, format!("{d:+.2}"));
            }
        });
    }
    out.manual_toggled = ui.checkbox(manual, KEEP_MANUAL).changed();
    out.reset = ui.button(RESET_DESIGN).clicked();
    out
}
